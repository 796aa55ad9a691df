#include <cmath>
#include <map>
#include <memory>
#include <utility>
#include <vector>

#include <catch2/catch.hpp>

#include <Eigen/LU>

#include <sceto/dense_problem.hpp>

using Catch::Matchers::Contains;

namespace {

// f = 1/2 x^T Q x + q^T x with linear constraints A x = b, G x <= h.
sceto::DenseProblem quadratic(const Eigen::MatrixXd& Q, const Eigen::VectorXd& q, const Eigen::MatrixXd& A,
                              const Eigen::VectorXd& b, const Eigen::MatrixXd& G, const Eigen::VectorXd& h) {
  sceto::DenseProblem problem;
  problem.variables = static_cast<int>(q.size());
  problem.equalities = static_cast<int>(b.size());
  problem.inequalities = static_cast<int>(h.size());
  problem.objective = [=](const Eigen::VectorXd& x, Eigen::VectorXd* gradient, Eigen::MatrixXd* hessian) {
    if (gradient) *gradient = Q * x + q;
    if (hessian) *hessian = Q;
    return 0.5 * x.dot(Q * x) + q.dot(x);
  };
  problem.equality = [=](const Eigen::VectorXd& x, Eigen::VectorXd& values, Eigen::MatrixXd* jacobian) {
    values = A * x - b;
    if (jacobian) *jacobian = A;
  };
  problem.inequality = [=](const Eigen::VectorXd& x, Eigen::VectorXd& values, Eigen::MatrixXd* jacobian) {
    values = G * x - h;
    if (jacobian) *jacobian = G;
  };
  return problem;
}

// The reference's toy problem: min 13 x0^2 + 10 x0 x1 + 7 x1^2 + x0 + x1 subject to
// 2 x0 - 5 x1 - 2 = 0 and x0 + x1 - 1 <= 0.
sceto::DenseProblem toy_problem() {
  Eigen::Matrix2d Q;
  Q << 26.0, 10.0, 10.0, 14.0;
  Eigen::MatrixXd A(1, 2), G(1, 2);
  A << 2.0, -5.0;
  G << 1.0, 1.0;
  return quadratic(Q, Eigen::Vector2d(1.0, 1.0), A, Eigen::VectorXd::Constant(1, 2.0), G, Eigen::VectorXd::Constant(1, 1.0));
}

// x0 + x1 = 3 and x0 + x1 <= 1 cannot both hold.
sceto::DenseProblem contradictory_problem() {
  Eigen::MatrixXd A(1, 2), G(1, 2);
  A << 1.0, 1.0;
  G << 1.0, 1.0;
  return quadratic(Eigen::Matrix2d::Identity(), Eigen::Vector2d::Zero(), A, Eigen::VectorXd::Constant(1, 3.0), G,
                   Eigen::VectorXd::Constant(1, 1.0));
}

}  // namespace

TEST_CASE("the reference's toy problem reaches its KKT point") {
  // min 13 x0^2 + 10 x0 x1 + 7 x1^2 + x0 + x1  s.t.  2 x0 - 5 x1 - 2 = 0,  x0 + x1 - 1 <= 0.
  Eigen::Matrix2d Q;
  Q << 26.0, 10.0, 10.0, 14.0;
  const Eigen::Vector2d q(1.0, 1.0);
  Eigen::MatrixXd A(1, 2), G(1, 2);
  A << 2.0, -5.0;
  G << 1.0, 1.0;
  const auto problem = quadratic(Q, q, A, Eigen::VectorXd::Constant(1, 2.0), G, Eigen::VectorXd::Constant(1, 1.0));
  // KKT: the inequality is inactive at the equality-constrained minimiser (x0 + x1 < 1), so
  // [Q A^T; A 0] [x; lambda] = [-q; b] gives the optimum.
  Eigen::MatrixXd kkt(3, 3);
  kkt << Q, A.transpose(), A, Eigen::MatrixXd::Zero(1, 1);
  const Eigen::VectorXd solution = kkt.lu().solve(Eigen::Vector3d(-1.0, -1.0, 2.0));
  REQUIRE(solution[0] + solution[1] < 1.0);
  for (const double barrier : {sceto::SolverSettings{}.initial_slack_barrier, 0.0}) {
    sceto::SolverSettings settings;
    settings.initial_slack_barrier = barrier;
    const auto result = sceto::solve(problem, Eigen::Vector2d(0.0, 0.0), settings);
    INFO("slack barrier " << barrier);
    CHECK(result.report.status == sceto::SolverStatus::converged);
    CHECK((result.x - solution.head<2>()).cwiseAbs().maxCoeff() < 1e-5);
    CHECK(result.equality_multipliers[0] == Approx(solution[2]).margin(1e-5));
    // With the slack barrier, an inactive row keeps the multiplier beta / s of the last,
    // smallest barrier; the plain PHR term gives it exactly zero.
    CHECK(result.inequality_multipliers[0] >= 0.0);
    CHECK(result.inequality_multipliers[0] <= (barrier > 0.0 ? 1e-7 : 1e-9));
    CHECK(result.report.complementarity <= settings.stationarity_tolerance);
    CHECK(result.report.max_violation <= 1e-6);
  }
}

TEST_CASE("a QP with active inequalities reaches its known optimum") {
  // min |x - (2, 2, 2)|^2 / 2  s.t.  x0 + x1 + x2 = 3,  x0 <= 0.5,  x1 <= 0.25: both bounds
  // are active at the optimum x = (0.5, 0.25, 2.25), with multipliers from the KKT system.
  const Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(3, 3);
  const Eigen::VectorXd q = Eigen::VectorXd::Constant(3, -2.0);
  Eigen::MatrixXd A(1, 3), G(2, 3);
  A << 1.0, 1.0, 1.0;
  G << 1.0, 0.0, 0.0, 0.0, 1.0, 0.0;
  const auto problem = quadratic(Q, q, A, Eigen::VectorXd::Constant(1, 3.0), G, Eigen::Vector2d(0.5, 0.25));
  // With both inequalities active: [Q A^T G^T; A 0 0; G 0 0] [x; lambda; mu] = [-q; b; h].
  Eigen::MatrixXd kkt = Eigen::MatrixXd::Zero(6, 6);
  kkt.topLeftCorner(3, 3) = Q;
  kkt.block(0, 3, 3, 1) = A.transpose();
  kkt.block(0, 4, 3, 2) = G.transpose();
  kkt.block(3, 0, 1, 3) = A;
  kkt.block(4, 0, 2, 3) = G;
  Eigen::VectorXd rhs(6);
  rhs << 2.0, 2.0, 2.0, 3.0, 0.5, 0.25;
  const Eigen::VectorXd solution = kkt.lu().solve(rhs);
  REQUIRE(solution[4] > 0.0);
  REQUIRE(solution[5] > 0.0);
  // A dense problem's matrix drops no curvature: kept, the steps are the same.
  sceto::SolverSettings kept;
  kept.sample_curvature = sceto::SampleCurvature::kept;
  const auto result = sceto::solve(problem, Eigen::VectorXd::Ones(3));
  const auto with_kept = sceto::solve(problem, Eigen::VectorXd::Ones(3), kept);
  CHECK(result.report.status == sceto::SolverStatus::converged);
  CHECK((result.x - solution.head<3>()).cwiseAbs().maxCoeff() < 1e-5);
  CHECK(result.inequality_multipliers[0] == Approx(solution[4]).margin(1e-5));
  CHECK(result.inequality_multipliers[1] == Approx(solution[5]).margin(1e-5));
  CHECK(with_kept.report.inner_iterations == result.report.inner_iterations);
  CHECK((with_kept.x - result.x).cwiseAbs().maxCoeff() < 1e-12);
}

TEST_CASE("contradictory constraints end in a non-converged status") {
  const auto problem = contradictory_problem();
  for (auto inner : {sceto::InnerMethod::second_order, sceto::InnerMethod::first_order}) {
    sceto::SolverSettings settings;
    settings.inner = inner;
    const auto result = sceto::solve(problem, Eigen::Vector2d::Zero(), settings);
    CHECK(result.report.status != sceto::SolverStatus::converged);
    CHECK(result.report.max_violation > 0.5);
    CHECK_FALSE(result.report.reason.empty());
    // The second-order method begins again after its stall, and stalls again.
    const int restarts = static_cast<int>(settings.stall_restarts.size());
    CHECK(result.report.restarts == (inner == sceto::InnerMethod::second_order ? restarts : 0));
  }
  // Without the slack barrier only the restarts with a penalty not tried before change
  // anything (the default list's first two; the later ones repeat the first's penalty and scale
  // a barrier of zero), so the solve begins again twice.
  sceto::SolverSettings barrier_free;
  barrier_free.initial_slack_barrier = 0.0;
  const auto plain = sceto::solve(problem, Eigen::Vector2d::Zero(), barrier_free);
  CHECK(plain.report.status != sceto::SolverStatus::converged);
  CHECK(plain.report.restarts == 2);
}

TEST_CASE("slacks whose product leaves the floating-point range still give the barrier's value") {
  // min (x - 2)^2 / 2  s.t.  x <= 0.5 and four rows x <= 1e80, far from active: their slacks are
  // about 1e80, and the product of four of them, 1e320, overflows. The barrier's sum of logarithms
  // must then be taken slack by slack, or L_A is infinite from the start (a numerical failure).
  Eigen::MatrixXd G = Eigen::MatrixXd::Ones(5, 1);
  Eigen::VectorXd h(5);
  h << 1e80, 1e80, 1e80, 1e80, 0.5;
  const auto problem = quadratic(Eigen::MatrixXd::Identity(1, 1), Eigen::VectorXd::Constant(1, -2.0),
                                 Eigen::MatrixXd::Zero(0, 1), Eigen::VectorXd::Zero(0), G, h);
  const auto result = sceto::solve(problem, Eigen::VectorXd::Zero(1));
  CHECK(result.report.status == sceto::SolverStatus::converged);
  CHECK(result.x[0] == Approx(0.5).margin(1e-6));
  CHECK(result.inequality_multipliers[4] == Approx(1.5).margin(1e-5));
}

TEST_CASE("a solve pressed against a jump of its objective ends in a few steps") {
  // f = 1e-4 (x - 3)^2, plus 0.01 from x = 1 on: a jump the derivatives do not show. From x = 0
  // the gradient, about -4e-4, stays above the final tolerances while every step across x = 1
  // raises f, so each accepted step only halves the distance to the jump.
  sceto::DenseProblem problem;
  problem.variables = 1;
  int evaluations = 0;
  problem.objective = [&evaluations](const Eigen::VectorXd& x, Eigen::VectorXd* gradient, Eigen::MatrixXd* hessian) {
    ++evaluations;
    if (gradient) *gradient = Eigen::VectorXd::Constant(1, 2e-4 * (x[0] - 3.0));
    if (hessian) *hessian = Eigen::MatrixXd::Constant(1, 1, 2e-4);
    return 1e-4 * (x[0] - 3.0) * (x[0] - 3.0) + (x[0] >= 1.0 ? 0.01 : 0.0);
  };
  const auto result = sceto::solve(problem, Eigen::VectorXd::Zero(1));
  CHECK(result.report.status == sceto::SolverStatus::stalled);
  CHECK(result.x[0] < 1.0);
  CHECK(result.x[0] > 0.9);
  // The solve ends its creep after a few short steps. Without constraints no restart would
  // change anything, and none follows. Left to creep on until a line search found no decrease,
  // it and a restart took 46 steps and 1048 evaluations.
  CHECK(result.report.restarts == 0);
  CHECK(result.report.inner_iterations <= 24);
  CHECK(evaluations <= 400);
}

TEST_CASE("the progress of a dense solve counts steps across a restart, and a callback can stop it") {
  const auto contradictory = contradictory_problem();
  std::vector<sceto::SolverProgress> seen;
  const auto record = [&](const sceto::SolverProgress& progress) {
    seen.push_back(progress);
    return true;
  };
  sceto::SolverSettings one_restart;
  one_restart.stall_restarts.resize(1);
  const auto result = sceto::solve(contradictory, Eigen::Vector2d::Zero(), one_restart, record);
  REQUIRE(result.report.restarts == 1);
  // A report at each attempt's start, then one per step; the steps count on over the restart.
  REQUIRE(seen.size() == static_cast<std::size_t>(result.report.inner_iterations + 2));
  std::size_t restart_at = 0;
  for (std::size_t i = 1; i < seen.size(); ++i) {
    if (seen[i].attempt == seen[i - 1].attempt) {
      CHECK(seen[i].inner_iterations == seen[i - 1].inner_iterations + 1);
    } else {
      CHECK(seen[i].attempt == 1);
      CHECK(seen[i].inner_iterations == seen[i - 1].inner_iterations);
      CHECK(seen[i].outer_iteration == 1);
      restart_at = i;
    }
  }
  CHECK(restart_at > 1);
  CHECK(seen.back().max_violation == result.report.max_violation);
  CHECK(seen.back().ergodic_metric == 0.0);

  // Steps the line search rejects are reported too, at the point they leave unchanged. Each
  // point first evaluated after another looks 1e-6 worse than that one, every time it is
  // evaluated, so the line search rejects every step that gains less.
  sceto::DenseProblem biased = contradictory;
  auto first_seen = std::make_shared<std::map<std::pair<double, double>, int>>();
  biased.objective = [objective = contradictory.objective, first_seen](const Eigen::VectorXd& x, Eigen::VectorXd* gradient,
                                                                       Eigen::MatrixXd* hessian) {
    const auto order = first_seen->emplace(std::make_pair(x[0], x[1]), static_cast<int>(first_seen->size())).first->second;
    return objective(x, gradient, hessian) + 1e-6 * order;
  };
  seen.clear();
  const auto rejected = sceto::solve(biased, Eigen::Vector2d::Zero(), sceto::SolverSettings{}, record);
  REQUIRE(seen.size() == static_cast<std::size_t>(rejected.report.inner_iterations + rejected.report.restarts + 1));
  int repeated_points = 0;
  for (std::size_t i = 1; i < seen.size(); ++i) {
    const bool next_step = seen[i].attempt == seen[i - 1].attempt && seen[i].inner_iterations == seen[i - 1].inner_iterations + 1;
    const bool next_attempt = seen[i].attempt == seen[i - 1].attempt + 1 && seen[i].inner_iterations == seen[i - 1].inner_iterations;
    CHECK((next_step || next_attempt));
    if (next_step && seen[i].objective == seen[i - 1].objective && seen[i].max_violation == seen[i - 1].max_violation) {
      ++repeated_points;
    }
  }
  CHECK(repeated_points > 0);
  CHECK(seen.back().inner_iterations == rejected.report.inner_iterations);

  // The toy problem, stopped after two steps: not converged, at the point reached.
  const auto toy = toy_problem();
  double violation_seen = -1.0;
  const auto stopped = sceto::solve(toy, Eigen::Vector2d(0.0, 0.0), sceto::SolverSettings{},
                                    [&](const sceto::SolverProgress& progress) {
                                      violation_seen = progress.max_violation;
                                      return progress.inner_iterations < 2;
                                    });
  CHECK(stopped.report.status == sceto::SolverStatus::stopped);
  CHECK(stopped.report.inner_iterations == 2);
  CHECK(stopped.report.max_violation == violation_seen);
  // The violation it reports belongs to the point it returns: at least the equality's residual there.
  CHECK(violation_seen > 0.0);
  CHECK(std::abs(2.0 * stopped.x[0] - 5.0 * stopped.x[1] - 2.0) <= violation_seen);
}

TEST_CASE("the first-order reference method approaches the toy optimum") {
  const auto problem = toy_problem();
  sceto::SolverSettings settings;
  settings.inner = sceto::InnerMethod::first_order;
  const auto result = sceto::solve(problem, Eigen::Vector2d(0.0, 0.0), settings);
  const auto exact = sceto::solve(problem, Eigen::Vector2d(0.0, 0.0));
  CHECK(result.report.inner_iterations > 100);
  CHECK((result.x - exact.x).norm() < 0.05);
}

TEST_CASE("bad dense problems are rejected") {
  sceto::DenseProblem problem;
  CHECK_THROWS_WITH(sceto::solve(problem, Eigen::VectorXd()), Contains("at least one variable"));
  problem.variables = 2;
  CHECK_THROWS_WITH(sceto::solve(problem, Eigen::VectorXd::Zero(3)), Contains("3 entries for 2 variables"));
  CHECK_THROWS_WITH(sceto::solve(problem, Eigen::VectorXd::Zero(2)), Contains("callbacks"));
}

TEST_CASE("a callback that returns outputs of the wrong size is named with the sizes") {
  // The toy problem with one inequality row declared more than its callback fills, and then
  // with each output of the objective and the constraints cut or grown by one.
  sceto::DenseProblem problem = toy_problem();
  problem.inequalities = 2;
  CHECK_THROWS_WITH(sceto::solve(problem, Eigen::VectorXd::Zero(2)),
                    Contains("the inequality callback gave its values the size 1, expected 2"));
  problem = toy_problem();
  const auto objective = problem.objective;
  problem.objective = [objective](const Eigen::VectorXd& x, Eigen::VectorXd* gradient, Eigen::MatrixXd* hessian) {
    const double f = objective(x, gradient, hessian);
    if (gradient) gradient->conservativeResize(3);
    return f;
  };
  CHECK_THROWS_WITH(sceto::solve(problem, Eigen::VectorXd::Zero(2)),
                    Contains("the objective callback gave its gradient the size 3, expected 2"));
  problem = toy_problem();
  problem.objective = [objective](const Eigen::VectorXd& x, Eigen::VectorXd* gradient, Eigen::MatrixXd* hessian) {
    const double f = objective(x, gradient, hessian);
    if (hessian) hessian->conservativeResize(2, 1);
    return f;
  };
  CHECK_THROWS_WITH(sceto::solve(problem, Eigen::VectorXd::Zero(2)),
                    Contains("the objective callback gave its Hessian the size 2 x 1, expected 2 x 2"));
  problem = toy_problem();
  const auto equality = problem.equality;
  problem.equality = [equality](const Eigen::VectorXd& x, Eigen::VectorXd& values, Eigen::MatrixXd* jacobian) {
    equality(x, values, jacobian);
    if (jacobian) jacobian->conservativeResize(1, 3);
  };
  CHECK_THROWS_WITH(sceto::solve(problem, Eigen::VectorXd::Zero(2)),
                    Contains("the equality callback gave its Jacobian the size 1 x 3, expected 1 x 2"));
}
