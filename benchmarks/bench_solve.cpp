// Whole solves of the SC-ETO paper's cluttered lab: start (0.1, 0), goal (2, 3.2), gamma = 0.2,
// T = 200, dt = 0.1 s, |u| <= 6 m/s, 8 x 8 modes, uniform target (Lerch, Dong, Abraham, ICRA 2023);
// its four-drone flight (examples/data/four_drones.json); and how a team's solve grows with its
// size: N robots on a circle in an open workspace, each flying to the opposite point; the lab's
// plan without obstacles, with and without the curvature the Gauss-Newton step drops; and the lab
// and the four drones replanned by a Solver kept from an earlier, untimed solve.
#include <algorithm>
#include <cmath>
#include <type_traits>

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

template <class Model>
void report(benchmark::State& state, const sceto::Problem<Model, Basis>& problem, const sceto::PlanResult<Model>& result) {
  const auto certificate = sceto::certify(problem, result.plan);
  state.counters["iterations"] = result.report.inner_iterations;
  state.counters["outer"] = result.report.outer_iterations;
  state.counters["ms_per_iteration"] = result.report.solve_time_ms / std::max(result.report.inner_iterations, 1);
  state.counters["ergodic_metric"] = result.ergodic_metric;
  state.counters["max_violation"] = result.report.max_violation;
  state.counters["converged"] = result.report.status == sceto::SolverStatus::converged;
  state.counters["certified"] = certificate.certified;
  if constexpr (sceto::robot_count<Model> > 1) state.counters["min_separation"] = certificate.min_separation.value;
}

// Times whole solves of problem and reports the last.
template <class Model>
void time_solves(benchmark::State& state, const sceto::Problem<Model, Basis>& problem,
                 const sceto::SolverSettings& settings = {}) {
  sceto::PlanResult<Model> result;
  for (auto _ : state) {
    result = sceto::solve(problem, settings);
    benchmark::DoNotOptimize(result.plan.states.data());
  }
  report(state, problem, result);
}

// Times solves of one Solver that has planned once before, untimed, as a planner that keeps its
// solver across replans does: its buffers are then allocated and their pages touched, which a
// fresh solve's setup pays for (see benchmarks/README.md).
template <class Model>
void time_kept_solver(benchmark::State& state, const sceto::Problem<Model, Basis>& problem) {
  sceto::Solver<Model, Basis> solver(problem);
  sceto::PlanResult<Model> result = solver.solve();
  for (auto _ : state) {
    result = solver.solve();
    benchmark::DoNotOptimize(result.plan.states.data());
  }
  report(state, problem, result);
}

void solve_lab(benchmark::State& state, sceto::SafetyConstraint safety, sceto::InnerMethod inner) {
  sceto::SolverSettings settings;
  settings.inner = inner;
  time_solves(state, cluttered_lab(safety), settings);
}

// The lab's workspace, start and goal without its obstacles: the Gauss-Newton step alone against
// the step refined with the curvature its projection drops (SampleCurvature).
void solve_lab_without_obstacles(benchmark::State& state, sceto::SampleCurvature curvature) {
  sceto::Problem<Model, Basis> problem(Model(0.1), sceto::Workspace<2>({0.0, -1.0}, {3.5, 3.5}),
                                       sceto::TargetMeasure<Basis>::uniform(), 200);
  problem.set_start({0.1, 0.0}).set_goal({2.0, 3.2}).set_control_bound(6.0);
  sceto::SolverSettings settings;
  settings.sample_curvature = curvature;
  time_solves(state, problem, settings);
}

// Where the first-order reference method ends after its 10 000 iterations in the lab: it never
// reaches the 1e-6 feasibility of a converged plan.
struct FirstOrderEnd {
  double max_violation;
  double ergodic_metric;
};

const FirstOrderEnd& first_order_end() {
  static const FirstOrderEnd end = [] {
    sceto::SolverSettings settings;
    settings.inner = sceto::InnerMethod::first_order;
    const auto result = sceto::solve(cluttered_lab(sceto::SafetyConstraint::dcbf), settings);
    return FirstOrderEnd{result.report.max_violation, result.ergodic_metric};
  }();
  return end;
}

// Each method run only until its iterate is as feasible as the first-order method's end, with an
// ergodic metric at most 1.05 times that end's: the comparison at the feasibility the first-order
// method reaches. The progress callback stops the solve there.
void solve_lab_to_first_order_end(benchmark::State& state, sceto::InnerMethod inner) {
  const auto problem = cluttered_lab(sceto::SafetyConstraint::dcbf);
  const FirstOrderEnd& end = first_order_end();
  sceto::SolverSettings settings;
  settings.inner = inner;
  sceto::PlanResult<Model> result;
  for (auto _ : state) {
    sceto::Solver<Model, Basis> solver(problem, settings);
    solver.set_progress_callback([&](const sceto::SolverProgress& progress) {
      return !(progress.max_violation <= end.max_violation && progress.ergodic_metric <= 1.05 * end.ergodic_metric);
    });
    result = solver.solve();
    benchmark::DoNotOptimize(result.plan.states.data());
  }
  report(state, problem, result);
  state.counters["stopped_there"] = result.report.status == sceto::SolverStatus::stopped;
  state.counters["end_max_violation"] = end.max_violation;
  state.counters["end_ergodic_metric"] = end.ergodic_metric;
}

void solve_lab_kept_solver(benchmark::State& state) {
  time_kept_solver(state, cluttered_lab(sceto::SafetyConstraint::dcbf));
}

// The paper's four drones: two pairs start at opposite corners of the cluttered lab and each
// drone ends at the opposite corner, 0.1 m between centres.
sceto::Problem<sceto::Team<Model, 4>, Basis> four_drones() {
  using Team = sceto::Team<Model, 4>;
  sceto::Problem<Team, Basis> problem(Team(Model(0.1)), sceto::Workspace<2>({0.0, -1.0}, {3.5, 3.5}),
                                      sceto::TargetMeasure<Basis>::uniform(), 200);
  problem.set_start(Team::stack({Model::State(0.2, -0.8), {0.5, -0.8}, {3.3, -0.8}, {3.0, -0.8}}))
      .set_goal(Team::stack({Model::State(3.3, 3.3), {3.0, 3.3}, {0.2, 3.3}, {0.5, 3.3}}))
      .set_control_bound(6.0)
      .set_safety(sceto::SafetyConstraint::dcbf, 0.2)
      .set_separation(0.1);
  for (const auto& obstacle : sceto_test::cluttered_lab_obstacles()) problem.add_obstacle(obstacle);
  return problem;
}

void solve_four_drones(benchmark::State& state) { time_solves(state, four_drones()); }

void solve_four_drones_kept_solver(benchmark::State& state) { time_kept_solver(state, four_drones()); }

// N robots evenly on a circle of radius 1.5 m about the centre of a 4 m x 4 m room without
// obstacles, each flying to the point opposite its start, 0.1 m between centres; T = 200. The
// circle is turned by 0.3 rad: a straight line through the centre along an axis or diagonal
// is symmetric under a reflection of the room that the cosine basis shares, so the ergodic
// gradient across it vanishes and a lone robot would stay on it.
template <int N>
void solve_antipodal(benchmark::State& state) {
  using Team = std::conditional_t<N == 1, Model, sceto::Team<Model, N>>;
  const double pi = std::acos(-1.0);
  typename Team::State start, goal;
  for (int r = 0; r < N; ++r) {
    const double angle = 0.3 + 2.0 * pi * r / N;
    start.template segment<2>(2 * r) << 2.0 + 1.5 * std::cos(angle), 2.0 + 1.5 * std::sin(angle);
    goal.template segment<2>(2 * r) << 2.0 - 1.5 * std::cos(angle), 2.0 - 1.5 * std::sin(angle);
  }
  // For N = 1, Team is the robot's own model and this a copy.
  sceto::Problem<Team, Basis> problem(Team(Model(0.1)), sceto::Workspace<2>({0.0, 0.0}, {4.0, 4.0}),
                                      sceto::TargetMeasure<Basis>::uniform(), 200);
  problem.set_start(start).set_goal(goal).set_control_bound(6.0).set_safety(sceto::SafetyConstraint::dcbf, 0.2);
  if constexpr (N > 1) problem.set_separation(0.1);
  time_solves(state, problem);
}

// The independent certificate of a converged plan, planned once beforehand: h, margins and
// the bound of h along every step for every robot and obstacle, and a team's separation.
template <class Model>
void time_certificate(benchmark::State& state, const sceto::Problem<Model, Basis>& problem) {
  const sceto::PlanResult<Model> result = sceto::solve(problem);
  sceto::Certificate certificate;
  for (auto _ : state) {
    certificate = sceto::certify(problem, result.plan);
    benchmark::DoNotOptimize(certificate.segment_minima.data());
  }
  state.counters["certified"] = certificate.certified;
  state.counters["min_segment"] = certificate.min_segment.value;
}

void certify_lab(benchmark::State& state) { time_certificate(state, cluttered_lab(sceto::SafetyConstraint::dcbf)); }

void certify_four_drones(benchmark::State& state) { time_certificate(state, four_drones()); }

}  // namespace

int main(int argc, char** argv) {
  const auto register_solve = [](const char* name, sceto::SafetyConstraint safety, sceto::InnerMethod inner) {
    benchmark::RegisterBenchmark(name, solve_lab, safety, inner)->Unit(benchmark::kMillisecond)->Iterations(1);
  };
  register_solve("solve/cluttered_lab/sc-eto/second-order", sceto::SafetyConstraint::dcbf, sceto::InnerMethod::second_order);
  register_solve("solve/cluttered_lab/sc-eto/first-order", sceto::SafetyConstraint::dcbf, sceto::InnerMethod::first_order);
  register_solve("solve/cluttered_lab/eto/second-order", sceto::SafetyConstraint::distance, sceto::InnerMethod::second_order);
  const auto register_to_end = [](const char* name, sceto::InnerMethod inner) {
    benchmark::RegisterBenchmark(name, solve_lab_to_first_order_end, inner)->Unit(benchmark::kMillisecond)->Iterations(1);
  };
  benchmark::RegisterBenchmark("solve/cluttered_lab/sc-eto/second-order/kept-solver", solve_lab_kept_solver)
      ->Unit(benchmark::kMillisecond)
      ->Iterations(1);
  register_to_end("solve/cluttered_lab/sc-eto/second-order/to-first-order-end", sceto::InnerMethod::second_order);
  register_to_end("solve/cluttered_lab/sc-eto/first-order/to-first-order-end", sceto::InnerMethod::first_order);
  const auto register_open = [](const char* name, sceto::SampleCurvature curvature) {
    benchmark::RegisterBenchmark(name, solve_lab_without_obstacles, curvature)->Unit(benchmark::kMillisecond)->Iterations(1);
  };
  register_open("solve/lab_without_obstacles/sample-curvature/dropped", sceto::SampleCurvature::dropped);
  register_open("solve/lab_without_obstacles/sample-curvature/kept", sceto::SampleCurvature::kept);
  const auto register_team = [](const char* name, void (*solve)(benchmark::State&)) {
    benchmark::RegisterBenchmark(name, solve)->Unit(benchmark::kMillisecond)->Iterations(1);
  };
  register_team("solve/four_drones/sc-eto", solve_four_drones);
  register_team("solve/four_drones/sc-eto/kept-solver", solve_four_drones_kept_solver);
  register_team("solve/antipodal/robots/1", solve_antipodal<1>);
  register_team("solve/antipodal/robots/2", solve_antipodal<2>);
  register_team("solve/antipodal/robots/4", solve_antipodal<4>);
  register_team("solve/antipodal/robots/8", solve_antipodal<8>);
  benchmark::RegisterBenchmark("certify/cluttered_lab/sc-eto", certify_lab)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("certify/four_drones/sc-eto", certify_four_drones)->Unit(benchmark::kMillisecond);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
