// Whole solves of the SC-ETO paper's cluttered lab: start (0.1, 0), goal (2, 3.2), gamma = 0.2,
// T = 200, dt = 0.1 s, |u| <= 6 m/s, 8 x 8 modes, uniform target (Lerch, Dong, Abraham, ICRA 2023).
#include <benchmark/benchmark.h>

#include <sceto/sceto.hpp>

#include "lab_fixture.hpp"

namespace {

using Model = sceto::SingleIntegrator<2>;
using Basis = sceto::CosineBasis<2, 8>;

sceto::Problem<Model, Basis> cluttered_lab(sceto::SafetyConstraint safety) {
  sceto::Problem<Model, Basis> problem(Model(0.1), sceto::Workspace<2>({0.0, -1.0}, {3.5, 3.5}),
                                       sceto::TargetMeasure<Basis>::uniform(), 200);
  problem.set_start({0.1, 0.0}).set_goal({2.0, 3.2}).set_control_bound(6.0).set_safety(safety, 0.2);
  for (const auto& obstacle : sceto_test::cluttered_lab_obstacles()) problem.add_obstacle(obstacle);
  return problem;
}

void solve_lab(benchmark::State& state, sceto::SafetyConstraint safety, sceto::InnerMethod inner) {
  const auto problem = cluttered_lab(safety);
  sceto::SolverSettings settings;
  settings.inner = inner;
  sceto::PlanResult<Model> result;
  for (auto _ : state) {
    result = sceto::solve(problem, settings);
    benchmark::DoNotOptimize(result.plan.states.data());
  }
  const auto certificate = sceto::certify(problem, result.plan);
  state.counters["iterations"] = result.report.inner_iterations;
  state.counters["outer"] = result.report.outer_iterations;
  state.counters["ergodic_metric"] = result.ergodic_metric;
  state.counters["max_violation"] = result.report.max_violation;
  state.counters["converged"] = result.report.status == sceto::SolverStatus::converged;
  state.counters["certified"] = certificate.certified;
}

}  // namespace

int main(int argc, char** argv) {
  const auto register_solve = [](const char* name, sceto::SafetyConstraint safety, sceto::InnerMethod inner) {
    benchmark::RegisterBenchmark(name, solve_lab, safety, inner)->Unit(benchmark::kMillisecond)->Iterations(1);
  };
  register_solve("solve/cluttered_lab/sc-eto/second-order", sceto::SafetyConstraint::dcbf, sceto::InnerMethod::second_order);
  register_solve("solve/cluttered_lab/sc-eto/first-order", sceto::SafetyConstraint::dcbf, sceto::InnerMethod::first_order);
  register_solve("solve/cluttered_lab/eto/second-order", sceto::SafetyConstraint::distance, sceto::InnerMethod::second_order);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
