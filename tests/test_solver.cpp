#include "eigen_malloc_guard.hpp"

#include <cmath>
#include <limits>
#include <random>
#include <type_traits>
#include <vector>

#include <catch2/catch.hpp>

#include <sceto/certificate.hpp>
#include <sceto/dynamics.hpp>
#include <sceto/solver.hpp>
#include <sceto/team.hpp>

#include "lab_fixture.hpp"

using Catch::Matchers::Contains;

namespace {

using Model = sceto::SingleIntegrator<2>;
using Basis = sceto::CosineBasis<2, 8>;
using LabProblem = sceto::Problem<Model, Basis>;

// The paper's cluttered lab: T = 200, dt = 0.1, |u| <= 6, 8 x 8 modes, uniform target.
LabProblem cluttered_lab(const Eigen::Vector2d& start, const Eigen::Vector2d& goal, sceto::SafetyConstraint safety,
                         int horizon = 200, double dt = 0.1) {
  LabProblem problem(Model(dt), sceto::Workspace<2>({0.0, -1.0}, {3.5, 3.5}), sceto::TargetMeasure<Basis>::uniform(), horizon);
  problem.set_start(start).set_goal(goal).set_control_bound(6.0).set_safety(safety, 0.2);
  for (const auto& obstacle : sceto_test::cluttered_lab_obstacles()) problem.add_obstacle(obstacle);
  return problem;
}

}  // namespace

TEST_CASE("SC-ETO in the cluttered lab converges to a certified plan better than the straight line", "[lab]") {
  const LabProblem problem = cluttered_lab({0.1, 0.0}, {2.0, 3.2}, sceto::SafetyConstraint::dcbf);
  const auto result = sceto::solve(problem);
  INFO(result.report.reason);
  CHECK(result.report.status == sceto::SolverStatus::converged);
  CHECK(result.report.max_violation <= 1e-6);
  const auto certificate = sceto::certify(problem, result.plan);
  for (const auto& failure : certificate.failures) INFO(failure);
  CHECK(certificate.certified);
  CHECK(certificate.max_dynamics_residual.value <= 1e-6);
  CHECK(certificate.min_dcbf_margin.value >= -1e-6);
  const double straight = problem.metric().value(problem.straight_line_guess().states);
  CHECK(result.ergodic_metric < straight);
  CHECK(result.ergodic_metric == Approx(problem.metric().value(result.plan.states)).epsilon(1e-12));
}

TEST_CASE("the ETO baseline converges with every sample outside the obstacles", "[lab]") {
  const LabProblem problem = cluttered_lab({0.1, 0.0}, {2.0, 3.2}, sceto::SafetyConstraint::distance);
  const auto result = sceto::solve(problem);
  INFO(result.report.reason);
  CHECK(result.report.status == sceto::SolverStatus::converged);
  const auto certificate = sceto::certify(problem, result.plan);
  CHECK(certificate.min_barrier.value >= -1e-6);
  CHECK(certificate.max_dynamics_residual.value <= 1e-6);
}

TEST_CASE("seeded random start and goal pairs in the lab all converge and certify", "[lab][pairs]") {
  // Sampling rule of the paper's Monte-Carlo study: uniform in the workspace, outside every
  // buffered obstacle, at least 0.5 m apart. A short variant; the full study is an example.
  const auto obstacles = sceto_test::cluttered_lab_obstacles();
  std::mt19937 rng(10);
  std::uniform_real_distribution<double> x(0.0, 3.5), y(-1.0, 3.5);
  const auto free_point = [&]() {
    for (;;) {
      const Eigen::Vector2d p(x(rng), y(rng));
      bool clear = true;
      for (const auto& obstacle : obstacles) clear = clear && obstacle.value(p) > 0.0;
      if (clear) return p;
    }
  };
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::Vector2d start = free_point(), goal = free_point();
    while ((goal - start).norm() < 0.5) goal = free_point();
    const LabProblem problem = cluttered_lab(start, goal, sceto::SafetyConstraint::dcbf);
    const auto result = sceto::solve(problem);
    INFO("trial " << trial << ": " << start.transpose() << " -> " << goal.transpose() << ": " << result.report.reason);
    CHECK(result.report.status == sceto::SolverStatus::converged);
    CHECK(sceto::certify(problem, result.plan).certified);
  }
}

TEST_CASE("a control weight 1e11 times the paper's converges: the solver sizes the objective on the line flown", "[lab]") {
  LabProblem problem = cluttered_lab({0.1, 0.0}, {2.0, 3.2}, sceto::SafetyConstraint::dcbf);
  auto weights = problem.weights();
  weights.control *= 1e11;
  problem.set_weights(weights);
  // With zero controls, as in the initial guess, the line's objective is the ergodic term alone
  // and below the reference; flown at the velocity that follows it, the control term is 1e11
  // times the paper's too.
  const sceto::SolverSettings settings;
  const Eigen::Vector2d velocity = (*problem.goal() - *problem.start()) / ((problem.horizon() - 1) * 0.1);
  const double ergodic_term = weights.ergodic * problem.metric().value(problem.straight_line_guess().states);
  REQUIRE(ergodic_term < settings.reference_objective);
  const double scale = (ergodic_term + velocity.dot(weights.control * velocity)) / settings.reference_objective;
  REQUIRE(scale > 1e6);
  const auto result = sceto::solve(problem, settings);
  INFO(result.report.reason);
  CHECK(result.report.objective_scale == Approx(scale).epsilon(1e-12));
  CHECK(result.report.status == sceto::SolverStatus::converged);
  CHECK(result.report.max_violation <= 1e-6);
  CHECK(sceto::certify(problem, result.plan).certified);
  // Unscaled, as when the line was taken with zero controls, the solve does not converge.
  sceto::SolverSettings unscaled_settings;
  unscaled_settings.reference_objective = std::numeric_limits<double>::infinity();
  CHECK(sceto::solve(problem, unscaled_settings).report.status != sceto::SolverStatus::converged);
}

TEST_CASE("an ergodic weight 1e4 times the paper's converges once the solver scales its objective", "[lab]") {
  LabProblem problem = cluttered_lab({0.1, 0.0}, {2.0, 3.2}, sceto::SafetyConstraint::dcbf);
  // At the paper's weight the objective on the straight line is below the reference: no scaling.
  CHECK(sceto::solve(problem).report.objective_scale == 1.0);
  auto weights = problem.weights();
  weights.ergodic = 5e4;
  problem.set_weights(weights);
  // The straight line lies inside the workspace, flown at the constant velocity u that follows it:
  // f0 is the ergodic term and u^T R u.
  const sceto::SolverSettings settings;
  const Eigen::Vector2d velocity = (*problem.goal() - *problem.start()) / ((problem.horizon() - 1) * 0.1);
  const double scale = (weights.ergodic * problem.metric().value(problem.straight_line_guess().states) +
                        velocity.dot(weights.control * velocity)) /
                       settings.reference_objective;
  REQUIRE(scale > 1000.0);
  sceto::Solver<Model, Basis> solver(problem, settings);
  const auto scaled = solver.solve();
  INFO(scaled.report.reason);
  CHECK(scaled.report.objective_scale == Approx(scale).epsilon(1e-12));
  CHECK(scaled.report.status == sceto::SolverStatus::converged);
  CHECK(scaled.report.max_violation <= 1e-6);
  CHECK(scaled.report.stationarity <= scale * settings.stationarity_tolerance);
  CHECK(sceto::certify(problem, scaled.plan).certified);
  // The scale is the problem's, not the guess's: a warm start from the plan is judged as the plan was.
  const auto warm = solver.solve(scaled.plan);
  CHECK(warm.report.objective_scale == scaled.report.objective_scale);
  CHECK(warm.report.status == sceto::SolverStatus::converged);
  CHECK(warm.report.inner_iterations < scaled.report.inner_iterations);
  // Unscaled, the first penalties are negligible beside the objective and the solve stalls.
  sceto::SolverSettings unscaled_settings;
  unscaled_settings.reference_objective = std::numeric_limits<double>::infinity();
  const auto unscaled = sceto::solve(problem, unscaled_settings);
  CHECK(unscaled.report.objective_scale == 1.0);
  CHECK(unscaled.report.status != sceto::SolverStatus::converged);
  // The first-order reference method keeps the paper's fixed penalty at any weight.
  sceto::SolverSettings first_order;
  first_order.inner = sceto::InnerMethod::first_order;
  first_order.first_order_iterations = 20;
  CHECK(sceto::solve(problem, first_order).report.objective_scale == 1.0);
}

TEST_CASE("a short plan in the cluttered lab converges and certifies") {
  // Fewer, longer steps (T = 40, dt = 0.5 s): the same obstacles at a fifth of the cost.
  const LabProblem problem = cluttered_lab({0.1, 0.0}, {2.0, 3.2}, sceto::SafetyConstraint::dcbf, 40, 0.5);
  const auto result = sceto::solve(problem);
  INFO(result.report.reason);
  CHECK(result.report.status == sceto::SolverStatus::converged);
  CHECK(sceto::certify(problem, result.plan).certified);
}

TEST_CASE("a straight line through an obstacle's centre still leads to a certified plan") {
  // The gamma ablation's start, goal and central square (Lerch, Dong, Abraham, ICRA 2023), at
  // T = 40 and dt = 0.5 s: no gradient on the straight line points to either side of the square.
  LabProblem problem(Model(0.5), sceto::Workspace<2>({-3.1, -2.1}, {3.1, 2.1}), sceto::TargetMeasure<Basis>::uniform(), 40);
  problem.set_start({-3.0, 0.0}).set_goal({3.0, 0.0}).set_control_bound(6.0).set_safety(sceto::SafetyConstraint::dcbf, 0.8);
  problem.add_obstacle(sceto::SuperellipseBarrier<2>({0.0, 0.0}, {0.5, 0.5}, 0.0, 4.0, 0.1, "square"));
  const auto result = sceto::solve(problem);
  INFO(result.report.reason);
  CHECK(result.report.status == sceto::SolverStatus::converged);
  CHECK(sceto::certify(problem, result.plan).certified);
}

TEST_CASE("the first-order reference method never reports an infeasible point as converged") {
  const LabProblem problem = cluttered_lab({0.1, 0.0}, {2.0, 3.2}, sceto::SafetyConstraint::dcbf);
  sceto::SolverSettings settings;
  settings.inner = sceto::InnerMethod::first_order;
  settings.first_order_iterations = 2000;
  const auto result = sceto::solve(problem, settings);
  CHECK(result.report.inner_iterations <= 2000);
  if (result.report.max_violation > settings.feasibility_tolerance) {
    CHECK(result.report.status != sceto::SolverStatus::converged);
  }
}

namespace {

// Heap allocations, through operator new or Eigen's malloc, while a solver plans from guess.
long allocations_in_solve(sceto::Solver<Model, Basis>& solver, const sceto::Plan<Model>& guess,
                          sceto::PlanResult<Model>& result) {
  return sceto_test::heap_allocations([&] { solver.solve(guess, result); });
}

struct CountedSolve {
  long allocations = 0;
  sceto::PlanResult<Model> result;
};

// A solver set up for problem plans from guess into a result given its storage beforehand.
CountedSolve counted_solve(const LabProblem& problem, const sceto::Plan<Model>& guess,
                           const sceto::SolverSettings& settings = {}) {
  sceto::Solver<Model, Basis> solver(problem, settings);
  CountedSolve counted;
  counted.result.plan = guess;
  counted.allocations = allocations_in_solve(solver, guess, counted.result);
  return counted;
}

}  // namespace

TEST_CASE("a whole solve from the straight line allocates nothing once the solver is set up", "[lab]") {
  const LabProblem problem = cluttered_lab({0.1, 0.0}, {2.0, 3.2}, sceto::SafetyConstraint::dcbf);
  const sceto::Plan<Model> guess = problem.straight_line_guess();
  const CountedSolve smoothed = counted_solve(problem, guess);
  CHECK(smoothed.allocations == 0);
  INFO(smoothed.result.report.reason);
  CHECK(smoothed.result.report.status == sceto::SolverStatus::converged);
  CHECK(smoothed.result.report.inner_iterations > 50);
  // Without the slack barrier the steps run the active-set refinement and its conjugate
  // gradients, which must not allocate either.
  sceto::SolverSettings plain;
  plain.initial_slack_barrier = 0.0;
  const CountedSolve unsmoothed = counted_solve(problem, guess, plain);
  CHECK(unsmoothed.allocations == 0);
  CHECK(unsmoothed.result.report.status == sceto::SolverStatus::converged);
}

TEST_CASE("a lab plan that stalls along its first penalty path converges after restarts", "[lab]") {
  // A pair of the Monte-Carlo study's kind: from a penalty of 1 and a slack barrier of 1e-4
  // the solve ends where the path misses its start by about 4 cm.
  const LabProblem problem = cluttered_lab({1.5669810286670316, 0.25122389167833814},
                                           {1.2627636651171239, 1.7444310112121058}, sceto::SafetyConstraint::dcbf);
  sceto::SolverSettings once;
  once.stall_restarts.clear();
  const auto stalled = sceto::solve(problem, once);
  CHECK(stalled.report.status == sceto::SolverStatus::stalled);
  CHECK(stalled.report.restarts == 0);
  CHECK(stalled.report.max_violation > 0.01);
  CHECK_THAT(stalled.report.reason, Contains("fell by less than a tenth in each of 3 outer iterations"));
  CHECK_FALSE(sceto::certify(problem, stalled.plan).certified);
  // The restart begins where the stalled solve began, and allocates nothing either.
  const CountedSolve counted = counted_solve(problem, problem.initial_guess());
  CHECK(counted.allocations == 0);
  const sceto::PlanResult<Model>& restarted = counted.result;
  INFO(restarted.report.reason);
  CHECK(restarted.report.status == sceto::SolverStatus::converged);
  // The first restart (penalty 10) stalls too; the second (penalty 100, barrier 3e-4) converges.
  CHECK(restarted.report.restarts == 2);
  CHECK(restarted.report.inner_iterations > stalled.report.inner_iterations);
  CHECK(restarted.report.outer_iterations > stalled.report.outer_iterations);
  CHECK(sceto::certify(problem, restarted.plan).certified);
}

TEST_CASE("a lab plan that stalls after its first restart converges with a larger barrier", "[lab]") {
  // One of the tests' seeded pairs (the 587th drawn): from an initial penalty of 10 and then
  // 100 the solve stalls; the restart with the initial penalty and a barrier 10 times larger
  // converges. (From the default initial penalty of 1 it converges at once.)
  const LabProblem problem = cluttered_lab({1.5030529200005416, 1.6371405587535033},
                                           {1.5772476216102704, 2.9080595506004334}, sceto::SafetyConstraint::dcbf);
  sceto::SolverSettings settings;
  settings.initial_penalty = 10.0;
  settings.stall_restarts = {{10.0, 3.0}, {1.0, 10.0}, {1.0, 100.0}};
  sceto::SolverSettings first_only = settings;
  first_only.stall_restarts.resize(1);
  const auto stalled = sceto::solve(problem, first_only);
  CHECK(stalled.report.status == sceto::SolverStatus::stalled);
  CHECK(stalled.report.restarts == 1);
  CHECK_FALSE(sceto::certify(problem, stalled.plan).certified);
  const auto restarted = sceto::solve(problem, settings);
  INFO(restarted.report.reason);
  CHECK(restarted.report.status == sceto::SolverStatus::converged);
  CHECK(restarted.report.restarts == 2);
  CHECK(sceto::certify(problem, restarted.plan).certified);
}

TEST_CASE("the slack barrier reaches a certified lab plan in fewer steps than the plain PHR terms", "[lab]") {
  const LabProblem problem = cluttered_lab({0.1, 0.0}, {2.0, 3.2}, sceto::SafetyConstraint::dcbf);
  sceto::SolverSettings plain;
  plain.initial_slack_barrier = 0.0;
  const auto smoothed = sceto::solve(problem);
  const auto unsmoothed = sceto::solve(problem, plain);
  for (const auto* result : {&smoothed, &unsmoothed}) {
    INFO(result->report.reason);
    CHECK(result->report.status == sceto::SolverStatus::converged);
    CHECK(result->report.complementarity <= sceto::SolverSettings{}.stationarity_tolerance);
    CHECK(sceto::certify(problem, result->plan).certified);
  }
  CHECK(smoothed.report.inner_iterations < unsmoothed.report.inner_iterations);
}

TEST_CASE("without obstacles, the sample curvature kept takes a fraction of the Gauss-Newton steps", "[lab]") {
  // The lab's workspace, start and goal, nothing inside: automatic keeps the curvature.
  LabProblem problem(Model(0.1), sceto::Workspace<2>({0.0, -1.0}, {3.5, 3.5}), sceto::TargetMeasure<Basis>::uniform(), 200);
  problem.set_start({0.1, 0.0}).set_goal({2.0, 3.2}).set_control_bound(6.0);
  const CountedSolve automatic = counted_solve(problem, problem.straight_line_guess());
  CHECK(automatic.allocations == 0);
  sceto::SolverSettings settings;
  settings.sample_curvature = sceto::SampleCurvature::kept;
  const auto kept = sceto::solve(problem, settings);
  settings.sample_curvature = sceto::SampleCurvature::dropped;
  const auto dropped = sceto::solve(problem, settings);
  for (const auto* result : {&automatic.result, &dropped}) {
    INFO(result->report.reason);
    CHECK(result->report.status == sceto::SolverStatus::converged);
    CHECK(sceto::certify(problem, result->plan).certified);
  }
  CHECK(kept.plan.states == automatic.result.plan.states);
  CHECK(kept.report.inner_iterations == automatic.result.report.inner_iterations);
  CHECK(3 * kept.report.inner_iterations < dropped.report.inner_iterations);
  // Not the same local minimum, but as good a plan (E 0.00118 against 0.00115).
  CHECK(kept.ergodic_metric == Approx(dropped.ergodic_metric).epsilon(0.05));
}

TEST_CASE("with obstacles, automatic drops the sample curvature") {
  const LabProblem problem = cluttered_lab({0.1, 0.0}, {2.0, 3.2}, sceto::SafetyConstraint::dcbf, 40, 0.5);
  sceto::SolverSettings settings;
  const auto automatic = sceto::solve(problem, settings);
  settings.sample_curvature = sceto::SampleCurvature::dropped;
  const auto dropped = sceto::solve(problem, settings);
  settings.sample_curvature = sceto::SampleCurvature::kept;
  const auto kept = sceto::solve(problem, settings);
  CHECK(automatic.report.status == sceto::SolverStatus::converged);
  CHECK(automatic.plan.states == dropped.plan.states);
  CHECK(automatic.report.inner_iterations == dropped.report.inner_iterations);
  // Kept, it takes other steps to a plan that certifies as well.
  INFO(kept.report.reason);
  CHECK(kept.report.status == sceto::SolverStatus::converged);
  CHECK(sceto::certify(problem, kept.plan).certified);
  CHECK(kept.plan.states != automatic.plan.states);
}

TEST_CASE("the allocation check does see the solver's heap use") {
  // A result without storage makes the solve size its plan: that must be counted.
  const LabProblem problem = cluttered_lab({0.1, 0.0}, {2.0, 3.2}, sceto::SafetyConstraint::dcbf, 40, 0.5);
  sceto::Solver<Model, Basis> solver(problem);
  sceto::PlanResult<Model> empty;
  CHECK_THROWS_AS(allocations_in_solve(solver, problem.straight_line_guess(), empty), std::logic_error);
}

TEST_CASE("a warm start from a solution converges at once, without allocating", "[lab]") {
  const LabProblem problem = cluttered_lab({0.1, 0.0}, {2.0, 3.2}, sceto::SafetyConstraint::dcbf);
  sceto::Solver<Model, Basis> solver(problem);
  const auto first = solver.solve();
  REQUIRE(first.report.status == sceto::SolverStatus::converged);
  sceto::PlanResult<Model> again = first;
  CHECK(allocations_in_solve(solver, first.plan, again) == 0);
  CHECK(again.report.status == sceto::SolverStatus::converged);
  CHECK(again.report.inner_iterations < first.report.inner_iterations);
}

TEST_CASE("the lab in millimetres or centimetres takes the steps it takes in metres", "[lab]") {
  const LabProblem metres = cluttered_lab({0.1, 0.0}, {2.0, 3.2}, sceto::SafetyConstraint::dcbf);
  const auto in_metres = sceto::solve(metres);
  REQUIRE(in_metres.report.status == sceto::SolverStatus::converged);
  CHECK(in_metres.report.length_scale == 1.0);
  for (const double unit : {1e-3, 1e-2, 100.0}) {
    INFO("unit " << unit << " m");
    const LabProblem problem = metres.rescaled(unit);
    sceto::Solver<Model, Basis> solver(problem);
    const auto result = solver.solve();
    INFO(result.report.reason);
    CHECK(result.report.status == sceto::SolverStatus::converged);
    CHECK(result.report.length_scale == Approx(1.0 / unit).epsilon(1e-12));
    // At most as far off in the problem's own units as in metres.
    CHECK(result.report.max_violation <= 1e-6);
    const auto certificate = sceto::certify(problem, result.plan);
    for (const auto& failure : certificate.failures) INFO(failure);
    CHECK(certificate.certified);
    // In units larger than metres the solve runs as in metres but for rounding; in smaller ones
    // it meets the tolerance on the dynamics in those units, finer than in metres, in a few more
    // steps.
    if (unit > 1.0) {
      CHECK(std::abs(result.report.inner_iterations - in_metres.report.inner_iterations) <= 3);
    } else {
      CHECK(result.report.inner_iterations >= in_metres.report.inner_iterations - 3);
      CHECK(result.report.inner_iterations <= 1.2 * in_metres.report.inner_iterations);
    }
    CHECK(result.ergodic_metric == Approx(in_metres.ergodic_metric).epsilon(1e-3));
    CHECK((unit * result.plan.states - in_metres.plan.states).cwiseAbs().maxCoeff() <= 0.05);
    // A warm start from its own plan allocates nothing, as in metres.
    sceto::PlanResult<Model> again = result;
    CHECK(allocations_in_solve(solver, result.plan, again) == 0);
    CHECK(again.report.status == sceto::SolverStatus::converged);
  }
  // Complaints are in the problem's own units, at construction and at a solve.
  LabProblem outside = metres.rescaled(1e-3);
  outside.set_start({-500.0, 0.0});
  using LabSolver = sceto::Solver<Model, Basis>;
  CHECK_THROWS_WITH(LabSolver(outside), Contains("start position (-500, 0) lies outside the workspace"));
  LabProblem moved = metres.rescaled(1e-3);
  LabSolver kept(moved);
  moved.set_start({100.0, -2000.0});
  CHECK_THROWS_WITH(kept.solve(), Contains("start position (100, -2000) lies outside the workspace"));
  // Without the rescaling, centimetres take more steps than metres.
  sceto::SolverSettings as_given;
  as_given.reference_length = 0.0;
  const auto unscaled = sceto::solve(metres.rescaled(1e-2), as_given);
  CHECK(unscaled.report.length_scale == 1.0);
  CHECK(unscaled.report.inner_iterations > in_metres.report.inner_iterations + 20);
  sceto::SolverSettings negative;
  negative.reference_length = -1.0;
  CHECK_THROWS_WITH(LabSolver(metres, negative), Contains("SolverSettings: reference_length must be finite and non-negative (0 leaves lengths as they are), got -1"));
}

namespace {

// A single integrator that does not say which of its entries are lengths.
struct PlainIntegrator {
  static constexpr int state_dim = 2, control_dim = 2, position_dim = 2;
  using State = Eigen::Vector2d;
  using Control = Eigen::Vector2d;
  using StateJacobian = Eigen::Matrix2d;
  using ControlJacobian = Eigen::Matrix2d;
  State step(const State& x, const Control& u) const { return x + 0.1 * u; }
  State step(const State& x, const Control& u, StateJacobian& A, ControlJacobian& B) const {
    A.setIdentity();
    B = 0.1 * Eigen::Matrix2d::Identity();
    return step(x, u);
  }
};

}  // namespace

TEST_CASE("a start on the workspace's edge is planned from when the solver rescales") {
  LabProblem small(Model(0.1), sceto::Workspace<2>({0.0, 0.0}, {0.5, 0.5}), sceto::TargetMeasure<Basis>::uniform(), 30);
  small.set_start({0.5, 0.25}).set_goal({0.1, 0.1}).set_control_bound(1.0);
  const auto result = sceto::solve(small);
  INFO(result.report.reason);
  CHECK(result.report.length_scale == Approx(0.5 / 3.5).epsilon(1e-15));
  CHECK(result.report.status == sceto::SolverStatus::converged);
  CHECK(sceto::certify(small, result.plan).certified);
}

TEST_CASE("a model that does not name its length entries is solved in its own units") {
  using PlainProblem = sceto::Problem<PlainIntegrator, Basis>;
  STATIC_REQUIRE_FALSE(PlainProblem::rescalable);
  PlainProblem problem(PlainIntegrator{}, sceto::Workspace<2>({0.0, 0.0}, {4.0, 3.0}), sceto::TargetMeasure<Basis>::uniform(), 60);
  problem.set_start({0.5, 0.5}).set_goal({3.5, 2.5}).set_control_bound(6.0);
  problem.add_obstacle(sceto::DiskBarrier<2>({2.0, 1.4}, 0.3, 0.1, "post"));
  const auto result = sceto::solve(problem);
  INFO(result.report.reason);
  CHECK(result.report.status == sceto::SolverStatus::converged);
  CHECK(result.report.length_scale == 1.0);
  CHECK(sceto::certify(problem, result.plan).certified);
}

TEST_CASE("a progress callback sees the start and every step, and can stop the solve", "[lab]") {
  const LabProblem problem = cluttered_lab({0.1, 0.0}, {2.0, 3.2}, sceto::SafetyConstraint::dcbf);
  sceto::Solver<Model, Basis> solver(problem);
  std::vector<sceto::SolverProgress> seen;
  seen.reserve(2000);
  solver.set_progress_callback([&](const sceto::SolverProgress& progress) {
    seen.push_back(progress);
    return true;
  });
  const auto result = solver.solve();
  REQUIRE(result.report.status == sceto::SolverStatus::converged);
  REQUIRE(result.report.restarts == 0);
  // Once at the start, then once per step, in order.
  REQUIRE(seen.size() == static_cast<std::size_t>(result.report.inner_iterations) + 1);
  for (std::size_t i = 0; i < seen.size(); ++i) {
    CHECK(seen[i].inner_iterations == static_cast<int>(i));
    CHECK(seen[i].method == sceto::InnerMethod::second_order);
    if (i > 0) {
      CHECK(seen[i].elapsed_ms >= seen[i - 1].elapsed_ms);
      CHECK(seen[i].outer_iteration >= seen[i - 1].outer_iteration);
    }
  }
  // The guess breaks the dynamics (its controls are zero) by at least its longest step.
  const sceto::Plan<Model> guess = problem.initial_guess();
  double residual = 0.0;
  for (int t = 0; t + 1 < problem.horizon(); ++t) {
    const Eigen::Vector2d next = guess.states.col(t) + 0.1 * guess.controls.col(t);
    residual = std::max(residual, (guess.states.col(t + 1) - next).cwiseAbs().maxCoeff());
  }
  CHECK(residual > 0.0);
  CHECK(seen.front().max_violation >= residual);
  CHECK(seen.front().ergodic_metric == Approx(problem.metric().value(guess.states)).epsilon(1e-12));
  CHECK(seen.back().outer_iteration == result.report.outer_iterations);
  CHECK(seen.back().max_violation == result.report.max_violation);
  CHECK(seen.back().objective == result.report.objective);
  CHECK(seen.back().ergodic_metric == Approx(result.ergodic_metric).epsilon(1e-12));
  CHECK(seen.back().elapsed_ms <= result.report.solve_time_ms);

  // Stopped after 10 steps: the plan is the point reached, as the callback saw it.
  solver.set_progress_callback([&](const sceto::SolverProgress& progress) { return progress.inner_iterations < 10; });
  const auto stopped = solver.solve();
  CHECK(stopped.report.status == sceto::SolverStatus::stopped);
  CHECK(stopped.report.inner_iterations == 10);
  CHECK_THAT(stopped.report.reason, Contains("stopped by the progress callback"));
  CHECK(stopped.ergodic_metric == Approx(seen[10].ergodic_metric).epsilon(1e-12));
  CHECK(stopped.report.max_violation == seen[10].max_violation);

  // Removed, it no longer runs.
  solver.set_progress_callback(nullptr);
  CHECK(solver.solve().report.inner_iterations == result.report.inner_iterations);
}

TEST_CASE("the first-order method reports its progress and stops when asked") {
  const LabProblem problem = cluttered_lab({0.1, 0.0}, {2.0, 3.2}, sceto::SafetyConstraint::dcbf, 40, 0.5);
  sceto::SolverSettings settings;
  settings.inner = sceto::InnerMethod::first_order;
  sceto::Solver<Model, Basis> solver(problem, settings);
  int calls = 0;
  double last_violation = -1.0;
  solver.set_progress_callback([&](const sceto::SolverProgress& progress) {
    CHECK(progress.method == sceto::InnerMethod::first_order);
    CHECK(progress.inner_iterations == calls);
    CHECK(progress.outer_iteration == calls);
    ++calls;
    last_violation = progress.max_violation;
    return progress.inner_iterations < 25;
  });
  const auto result = solver.solve();
  CHECK(result.report.status == sceto::SolverStatus::stopped);
  CHECK(result.report.inner_iterations == 25);
  CHECK(calls == 26);
  CHECK(result.report.max_violation == last_violation);
}

TEST_CASE("a solve with a progress callback allocates nothing once the solver is set up", "[lab]") {
  const LabProblem problem = cluttered_lab({0.1, 0.0}, {2.0, 3.2}, sceto::SafetyConstraint::dcbf);
  sceto::Solver<Model, Basis> solver(problem);
  double lowest_violation = 1e300;
  solver.set_progress_callback([&](const sceto::SolverProgress& progress) {
    lowest_violation = std::min(lowest_violation, progress.max_violation);
    return true;
  });
  const sceto::Plan<Model> guess = problem.initial_guess();
  sceto::PlanResult<Model> result;
  result.plan = guess;
  CHECK(allocations_in_solve(solver, guess, result) == 0);
  CHECK(result.report.status == sceto::SolverStatus::converged);
  CHECK(lowest_violation <= result.report.max_violation);
}

TEST_CASE("bad solver input is a clear std::invalid_argument") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  LabProblem problem = cluttered_lab({0.1, 0.0}, {2.0, 3.2}, sceto::SafetyConstraint::dcbf);
  SECTION("start inside an obstacle") {
    problem.set_start({1.87, 1.64});
    CHECK_THROWS_WITH(sceto::solve(problem), Contains("'obs_12'") && Contains("h = "));
  }
  SECTION("a guess of the wrong size or with NaN") {
    sceto::Plan<Model> guess = problem.straight_line_guess();
    guess.controls.conservativeResize(2, 150);
    CHECK_THROWS_WITH(sceto::solve(problem, guess), Contains("150 controls"));
    guess = problem.straight_line_guess();
    guess.states(0, 7) = nan;
    CHECK_THROWS_WITH(sceto::solve(problem, guess), Contains("plan states") && Contains("finite"));
  }
  SECTION("a horizon whose rows no int can count") {
    const int most = std::numeric_limits<int>::max();
    LabProblem endless(Model(0.1), sceto::Workspace<2>({0.0, -1.0}, {3.5, 3.5}), sceto::TargetMeasure<Basis>::uniform(), most);
    endless.set_start({0.1, 0.0}).set_goal({2.0, 3.2});
    using LabSolver = sceto::Solver<Model, Basis>;
    CHECK_THROWS_WITH(LabSolver(endless), Contains("the horizon 2147483647 needs about") && Contains("rows"));
  }
}

TEST_CASE("a solver is built from a problem that outlives it, never from a temporary") {
  using LabSolver = sceto::Solver<Model, Basis>;
  STATIC_REQUIRE(std::is_constructible_v<LabSolver, LabProblem&>);
  STATIC_REQUIRE(std::is_constructible_v<LabSolver, const LabProblem&, const sceto::SolverSettings&>);
  STATIC_REQUIRE_FALSE(std::is_constructible_v<LabSolver, LabProblem&&>);
  STATIC_REQUIRE_FALSE(std::is_constructible_v<LabSolver, LabProblem, const sceto::SolverSettings&>);
}

TEST_CASE("a solver takes up the problem's new values at each solve and refuses a new layout") {
  // In metres, and in millimetres, where the solver works on a rescaled copy of the problem.
  const double unit = GENERATE(1.0, 1e-3), per_metre = 1.0 / unit;
  INFO("unit " << unit << " m");
  LabProblem problem = cluttered_lab({0.1, 0.0}, {2.0, 3.2}, sceto::SafetyConstraint::dcbf, 40, 0.5).rescaled(unit);
  sceto::Solver<Model, Basis> solver(problem);
  SECTION("a tighter control bound and a new goal are planned for") {
    problem.set_control_bound(1.5 * per_metre).set_goal(Eigen::Vector2d(3.0, 3.0) * per_metre);
    const auto result = solver.solve();
    INFO(result.report.reason);
    CHECK(result.report.status == sceto::SolverStatus::converged);
    CHECK(result.plan.controls.cwiseAbs().maxCoeff() <= 1.5 * per_metre + 1e-6);
    CHECK((result.plan.states.col(39) - Eigen::Vector2d(3.0, 3.0) * per_metre).norm() <= 1e-6);
    CHECK(sceto::certify(problem, result.plan).certified);
  }
  SECTION("a start moved into an obstacle is refused as at construction") {
    problem.set_start(Eigen::Vector2d(1.87, 1.64) * per_metre);
    CHECK_THROWS_WITH(solver.solve(), Contains("'obs_12'") && Contains("h = "));
  }
  SECTION("a new time step, by assigning a new problem, is planned for") {
    problem = cluttered_lab({0.1, 0.0}, {2.0, 3.2}, sceto::SafetyConstraint::dcbf, 40, 0.4).rescaled(unit);
    const auto result = solver.solve();
    INFO(result.report.reason);
    CHECK(result.report.status == sceto::SolverStatus::converged);
    CHECK(sceto::certify(problem, result.plan).certified);
  }
  SECTION("a change of what fixes the rows is refused, naming it") {
    const auto refused = [&](const char* change) {
      CHECK_THROWS_AS(solver.solve(), std::invalid_argument);
      CHECK_THROWS_WITH(solver.solve(), Contains(change) && Contains("build a new Solver"));
    };
    SECTION("a free end") {
      problem.set_free_end();
      refused("end changed to free");
    }
    SECTION("an obstacle more") {
      problem.add_obstacle(sceto::DiskBarrier<2>(Eigen::Vector2d(3.0, 0.5) * per_metre, 0.2 * per_metre, 0.1 * per_metre, "late"));
      refused("obstacles changed from 13 to 14");
    }
    SECTION("obstacles ignored") {
      problem.set_safety(sceto::SafetyConstraint::none);
      refused("obstacles became not constrained");
    }
    SECTION("an unbounded control") {
      problem.set_control_bounds(Eigen::Vector2d(-6.0, -6.0) * per_metre,
                                 Eigen::Vector2d(6.0 * per_metre, std::numeric_limits<double>::infinity()));
      refused("control bounds");
    }
    SECTION("the workspace a constraint") {
      problem.set_workspace_bound(sceto::WorkspaceBound::constraint);
      refused("workspace became constrained");
    }
    SECTION("another horizon, shorter or longer, by assigning a new problem") {
      for (const int horizon : {20, 60}) {
        problem = cluttered_lab({0.1, 0.0}, {2.0, 3.2}, sceto::SafetyConstraint::dcbf, horizon, 0.5).rescaled(unit);
        refused(horizon == 20 ? "horizon changed from 40 to 20" : "horizon changed from 40 to 60");
      }
    }
  }
}

TEST_CASE("two robots swapping ends head on converge to a certified plan that keeps them apart") {
  using Pair = sceto::Team<Model, 2>;
  sceto::Problem<Pair, Basis> problem(Pair(Model(0.1)), sceto::Workspace<2>({-1.0, -1.0}, {1.0, 1.0}),
                                      sceto::TargetMeasure<Basis>::uniform(), 60);
  problem.set_start({-0.8, 0.0, 0.8, 0.0}).set_goal({0.8, 0.0, -0.8, 0.0}).set_control_bound(6.0);
  problem.set_safety(sceto::SafetyConstraint::dcbf, 0.2).set_separation(0.1);
  const auto result = sceto::solve(problem);
  INFO(result.report.reason);
  CHECK(result.report.status == sceto::SolverStatus::converged);
  const auto certificate = sceto::certify(problem, result.plan);
  for (const auto& failure : certificate.failures) INFO(failure);
  CHECK(certificate.certified);
  // Independently of the certificate: the distance at every sample and, finely sampled, along
  // every pair of simultaneous segments.
  double closest = 1e9;
  for (int t = 0; t + 1 < 60; ++t) {
    for (int i = 0; i <= 200; ++i) {
      const double s = i / 200.0;
      const Eigen::Vector4d x = (1.0 - s) * result.plan.states.col(t) + s * result.plan.states.col(t + 1);
      closest = std::min(closest, (x.head<2>() - x.tail<2>()).norm());
    }
  }
  CHECK(closest >= 0.1 - 1e-6);
  CHECK(certificate.min_separation.value == Approx(closest).margin(1e-6));
  CHECK(result.ergodic_metric ==
        Approx(problem.metric().value(sceto::Problem<Pair, Basis>::joint_positions(result.plan.states))).epsilon(1e-12));
}

// The team's own rows (each pair's separation at the samples and along the segments, and with
// a double integrator the bows of its paths) go through code the lone robot's solves never
// reach; none of it may allocate either.
template <class Robot>
void check_team_solve_allocates_nothing(const Robot& robot, const typename sceto::Team<Robot, 2>::State& start,
                                        const typename sceto::Team<Robot, 2>::State& goal) {
  using Pair = sceto::Team<Robot, 2>;
  sceto::Problem<Pair, Basis> problem(Pair(robot), sceto::Workspace<2>({-1.0, -1.0}, {1.0, 1.0}),
                                      sceto::TargetMeasure<Basis>::uniform(), 60);
  problem.set_start(start).set_goal(goal).set_control_bound(6.0);
  problem.set_safety(sceto::SafetyConstraint::dcbf, 0.2).set_separation(0.1);
  problem.add_obstacle(sceto::DiskBarrier<2>(Eigen::Vector2d(0.0, 0.6), 0.15, 0.05, "post"));
  sceto::Solver<Pair, Basis> solver(problem);
  const sceto::Plan<Pair> guess = problem.initial_guess();
  sceto::PlanResult<Pair> result;
  result.plan = guess;
  const long allocations = sceto_test::heap_allocations([&] { solver.solve(guess, result); });
  CHECK(allocations == 0);
  INFO(result.report.reason);
  CHECK(result.report.status == sceto::SolverStatus::converged);
  CHECK(result.report.inner_iterations > 10);
  CHECK(sceto::certify(problem, result.plan).certified);
}

TEST_CASE("a team's whole solve allocates nothing once the solver is set up") {
  SECTION("single integrators") {
    check_team_solve_allocates_nothing(Model(0.1), {-0.8, 0.0, 0.8, 0.0}, {0.8, 0.0, -0.8, 0.0});
  }
  SECTION("double integrators, whose paths bow within a step") {
    check_team_solve_allocates_nothing(sceto::DoubleIntegrator<2>(0.1), {-0.8, 0.0, 0.0, 0.0, 0.8, 0.0, 0.0, 0.0},
                                       {0.8, 0.0, 0.0, 0.0, -0.8, 0.0, 0.0, 0.0});
  }
}

// A double integrator flies a parabola within each step. At gamma = 1 its plan passes the
// obstacles closest, and segment rows that kept only the chords clear let this plan converge
// with a parabola 4e-3 inside an obstacle: the rows follow the parabola, and the plan certifies.
TEST_CASE("a double integrator's plan keeps the parabolas it flies clear", "[lab]") {
  using Accelerated = sceto::DoubleIntegrator<2>;
  sceto::Problem<Accelerated, Basis> problem(Accelerated(0.1), sceto::Workspace<2>({0.0, -1.0}, {3.5, 3.5}),
                                             sceto::TargetMeasure<Basis>::uniform(), 100);
  problem.set_start({0.1, 0.0, 0.0, 0.0}).set_goal({2.0, 3.2, 0.0, 0.0}).set_control_bound(6.0);
  problem.set_safety(sceto::SafetyConstraint::dcbf, 1.0);
  sceto::Problem<Accelerated, Basis>::Weights weights;
  weights.ergodic = 5.0;
  weights.control = 0.1 * Eigen::Matrix2d::Identity();
  problem.set_weights(weights);
  for (const auto& obstacle : sceto_test::cluttered_lab_obstacles()) problem.add_obstacle(obstacle);
  const auto result = sceto::solve(problem);
  INFO(result.report.reason);
  CHECK(result.report.status == sceto::SolverStatus::converged);
  const auto certificate = sceto::certify(problem, result.plan);
  for (const auto& failure : certificate.failures) INFO(failure);
  CHECK(certificate.certified);
  // Independently of the certificate: h along every step's parabola, finely sampled.
  double lowest = 1e9;
  for (int t = 0; t + 1 < problem.horizon(); ++t) {
    const Eigen::Vector2d from = result.plan.states.col(t).head<2>(), to = result.plan.states.col(t + 1).head<2>();
    const Eigen::Vector2d bow = problem.model().step_bow(result.plan.controls.col(t));
    for (const auto& obstacle : problem.obstacles()) {
      for (int i = 0; i <= 400; ++i) {
        const double s = i / 400.0;
        lowest = std::min(lowest, obstacle.value(Eigen::Vector2d((1.0 - s) * from + s * to - s * (1.0 - s) * bow)));
      }
    }
  }
  CHECK(lowest >= -1e-6);
}
