#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include <sceto/dense_problem.hpp>
#include <sceto/solver_settings.hpp>

using Catch::Matchers::Contains;

TEST_CASE("the default settings are valid") { CHECK_NOTHROW(sceto::validate(sceto::SolverSettings{})); }

TEST_CASE("a setting outside its range is a std::invalid_argument that names it and its value") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  struct Case {
    std::function<void(sceto::SolverSettings&)> spoil;
    std::string message;
  };
  const std::vector<Case> cases{
      {[](auto& s) { s.inner = static_cast<sceto::InnerMethod>(7); }, "inner must be InnerMethod::second_order or first_order, got the value 7"},
      {[](auto& s) { s.sample_curvature = static_cast<sceto::SampleCurvature>(-1); },
       "sample_curvature must be SampleCurvature::automatic, dropped or kept, got the value -1"},
      {[](auto& s) { s.feasibility_tolerance = 0.0; }, "feasibility_tolerance must be positive and finite, got 0"},
      {[&](auto& s) { s.stationarity_tolerance = nan; }, "stationarity_tolerance must be positive and finite, got nan"},
      {[](auto& s) { s.reference_objective = 0.0; }, "reference_objective must be positive (infinity never scales), got 0"},
      {[&](auto& s) { s.reference_objective = nan; }, "reference_objective must be positive (infinity never scales), got nan"},
      {[](auto& s) { s.max_outer_iterations = 0; }, "max_outer_iterations must be at least 1, got 0"},
      {[](auto& s) { s.max_inner_iterations = -3; }, "max_inner_iterations must be at least 1, got -3"},
      {[](auto& s) { s.initial_penalty = -1.0; }, "initial_penalty must be positive and finite, got -1"},
      {[](auto& s) { s.max_penalty = 0.5; }, "max_penalty 0.5 is below initial_penalty 1"},
      {[](auto& s) { s.penalty_growth = 1.0; }, "penalty_growth must exceed 1, got 1"},
      {[](auto& s) { s.feasibility_decrease = 1.5; }, "feasibility_decrease must lie in (0, 1], got 1.5"},
      {[](auto& s) { s.stall_restarts[1].penalty_factor = 0.0; }, "stall_restarts[1].penalty_factor must be positive and finite, got 0"},
      {[](auto& s) { s.stall_outer_iterations = 0; }, "stall_outer_iterations must be at least 1, got 0"},
      {[&](auto& s) { s.stall_restarts[0].barrier_factor = nan; }, "stall_restarts[0].barrier_factor must be positive and finite, got nan"},
      {[](auto& s) { s.initial_inner_tolerance = 0.0; }, "initial_inner_tolerance must be positive and finite, got 0"},
      {[](auto& s) { s.inner_tolerance_decrease = 0.0; }, "inner_tolerance_decrease must lie in (0, 1], got 0"},
      {[](auto& s) { s.initial_slack_barrier = -1e-4; }, "initial_slack_barrier must not be negative, got -0.0001"},
      {[&](auto& s) { s.initial_slack_barrier = nan; }, "initial_slack_barrier must be finite, got nan"},
      {[](auto& s) { s.slack_barrier_decrease = 1.0; }, "slack_barrier_decrease must lie in (0, 1), got 1"},
      {[](auto& s) { s.multiplier_bound = 0.0; }, "multiplier_bound must be positive and finite, got 0"},
      {[](auto& s) { s.active_set_iterations = -1; }, "active_set_iterations must be at least 0, got -1"},
      {[](auto& s) { s.conjugate_gradient_iterations = -1; }, "conjugate_gradient_iterations must be at least 0, got -1"},
      {[](auto& s) { s.conjugate_gradient_tolerance = 0.0; }, "conjugate_gradient_tolerance must be positive and finite, got 0"},
      {[](auto& s) { s.curvature_iterations = 0; }, "curvature_iterations must be at least 1, got 0"},
      {[](auto& s) { s.curvature_tolerance = 0.0; }, "curvature_tolerance must lie in (0, 1], got 0"},
      {[](auto& s) { s.regularization = -1e-9; }, "regularization must not be negative, got -1e-09"},
      {[](auto& s) { s.first_order_iterations = 0; }, "first_order_iterations must be at least 1, got 0"},
      {[](auto& s) { s.learning_rate = 0.0; }, "learning_rate must be positive and finite, got 0"},
      {[](auto& s) { s.rmsprop_decay = 1.0; }, "rmsprop_decay must lie in [0, 1), got 1"},
      {[](auto& s) { s.rmsprop_epsilon = 0.0; }, "rmsprop_epsilon must be positive and finite, got 0"},
      {[](auto& s) { s.first_order_penalty = 0.0; }, "first_order_penalty must be positive and finite, got 0"},
      {[](auto& s) { s.first_order_lagrangian_change = -1.0; }, "first_order_lagrangian_change must not be negative, got -1"},
  };
  for (const auto& c : cases) {
    sceto::SolverSettings settings;
    c.spoil(settings);
    INFO(c.message);
    CHECK_THROWS_WITH(sceto::validate(settings), "SolverSettings: " + c.message);
  }
}

TEST_CASE("a solve checks its settings before it starts") {
  // min x^2 without constraints: any valid solve succeeds, so the throw is the check's.
  sceto::DenseProblem problem;
  problem.variables = 1;
  problem.objective = [](const Eigen::VectorXd& x, Eigen::VectorXd* gradient, Eigen::MatrixXd* hessian) {
    if (gradient) *gradient = 2.0 * x;
    if (hessian) *hessian = Eigen::MatrixXd::Constant(1, 1, 2.0);
    return x.squaredNorm();
  };
  REQUIRE(sceto::solve(problem, Eigen::VectorXd::Ones(1)).report.status == sceto::SolverStatus::converged);
  sceto::SolverSettings settings;
  settings.max_outer_iterations = 0;
  CHECK_THROWS_WITH(sceto::solve(problem, Eigen::VectorXd::Ones(1), settings), Contains("max_outer_iterations"));
}
