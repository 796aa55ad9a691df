#include <cmath>
#include <limits>

#include <catch2/catch.hpp>

#include <sceto/certificate.hpp>
#include <sceto/dynamics.hpp>
#include <sceto/team.hpp>

#include "lab_fixture.hpp"

using Catch::Matchers::Contains;

namespace {

using Model = sceto::SingleIntegrator<2>;
using Basis = sceto::CosineBasis<2, 4>;
using OpenProblem = sceto::Problem<Model, Basis>;

// One disk of radius 0.3 (buffer 0.1, so h = 0 at distance 0.4) in the middle of [0, 4]^2.
OpenProblem one_disk(int horizon, sceto::SafetyConstraint safety = sceto::SafetyConstraint::dcbf) {
  OpenProblem problem(Model(0.1), sceto::Workspace<2>({0.0, 0.0}, {4.0, 4.0}), sceto::TargetMeasure<Basis>::uniform(),
                      horizon);
  problem.set_control_bound(6.0).set_safety(safety, 0.2);
  problem.add_obstacle(sceto::DiskBarrier<2>({2.0, 2.0}, 0.3, 0.1, "post"));
  return problem;
}

// A plan through the given positions with the controls that make the dynamics exact.
sceto::Plan<Model> through(const Eigen::Matrix2Xd& positions, double dt = 0.1) {
  sceto::Plan<Model> plan{positions, Eigen::Matrix2Xd(2, positions.cols() - 1)};
  for (Eigen::Index t = 0; t + 1 < positions.cols(); ++t) plan.controls.col(t) = (positions.col(t + 1) - positions.col(t)) / dt;
  return plan;
}

Eigen::Matrix2Xd line(const Eigen::Vector2d& from, const Eigen::Vector2d& to, int samples) {
  Eigen::Matrix2Xd x(2, samples);
  for (int t = 0; t < samples; ++t) x.col(t) = from + (to - from) * (static_cast<double>(t) / (samples - 1));
  return x;
}

// Three samples: before the disk, beyond it, and on; the step from the first to the second
// jumps across the disk although both samples are safe.
OpenProblem straddling_problem() {
  OpenProblem problem = one_disk(3, sceto::SafetyConstraint::distance);
  problem.set_control_bound(100.0).set_start({1.5, 2.05}).set_goal({3.0, 2.05});
  return problem;
}

Eigen::Matrix2Xd straddling_samples() {
  Eigen::Matrix2Xd x(2, 3);
  x << 1.5, 2.5, 3.0, 2.05, 2.05, 2.05;
  return x;
}

}  // namespace

TEST_CASE("a plan that keeps clear of the obstacle and obeys the dynamics is certified") {
  OpenProblem problem = one_disk(21);
  problem.set_start({0.5, 1.0}).set_goal({3.5, 1.0});
  const auto plan = through(line({0.5, 1.0}, {3.5, 1.0}, 21));  // 1 m below the centre: h = 1.5
  const sceto::Certificate certificate = sceto::certify(problem, plan);
  CHECK(certificate.certified);
  CHECK(certificate.failures.empty());
  CHECK(certificate.min_barrier.name == "post");
  // The closest sample is below the centre, x = 2.0 at step 10.
  CHECK(certificate.min_barrier.step == 10);
  CHECK(certificate.min_barrier.value == Approx(1.0 / 0.4 - 1.0));
  CHECK(certificate.max_dynamics_residual.value < 1e-12);
  CHECK(certificate.barrier_values.rows() == 1);
  CHECK(certificate.barrier_values.cols() == 21);
  CHECK(certificate.segment_minima.cols() == 20);
}

TEST_CASE("samples that straddle an obstacle are caught on the segment between them") {
  const OpenProblem problem = straddling_problem();
  const Eigen::Matrix2Xd x = straddling_samples();
  const auto plan = through(x);
  const sceto::Certificate certificate = sceto::certify(problem, plan);
  CHECK(certificate.min_barrier.value > 0.0);
  CHECK_FALSE(certificate.certified);
  CHECK(certificate.min_segment.step == 0);
  CHECK(certificate.min_segment.name == "post");
  // The segment passes 0.05 from the centre: h = 0.05 / 0.4 - 1, found exactly.
  CHECK(certificate.min_segment.value == Approx(0.05 / 0.4 - 1.0).margin(1e-9));
  REQUIRE(certificate.failures.size() == 1);
  CHECK_THAT(certificate.failures[0], Contains("segment") && Contains("'post' at step 0"));
  // An independent dense sampling of the segment agrees with the exact minimum.
  const sceto::DiskBarrier<2> post({2.0, 2.0}, 0.3, 0.1);
  double sampled = 1e9;
  for (int i = 0; i <= 100000; ++i) {
    const double s = i / 100000.0;
    sampled = std::min(sampled, post.value(Eigen::Vector2d(x.col(0) + s * (x.col(1) - x.col(0)))));
  }
  CHECK(certificate.segment_minima(0, 0) == Approx(sampled).margin(1e-8));
  CHECK(certificate.segment_minima(0, 0) <= sampled);
}

TEST_CASE("tolerances that are NaN, infinite or negative are refused, naming the tolerance") {
  // A plan that fails its segment check: no tolerance may wave it through.
  const OpenProblem problem = straddling_problem();
  const auto plan = through(straddling_samples());
  REQUIRE_FALSE(sceto::certify(problem, plan).certified);
  const double bad[] = {std::nan(""), std::numeric_limits<double>::infinity(), -1e-6};
  for (const double value : bad) {
    sceto::CertificateTolerances tolerances;
    tolerances.barrier = value;
    CHECK_THROWS_WITH(sceto::certify(problem, plan, tolerances), Contains("CertificateTolerances::barrier"));
    tolerances = {};
    tolerances.dynamics = value;
    CHECK_THROWS_WITH(sceto::certify(problem, plan, tolerances), Contains("CertificateTolerances::dynamics"));
  }
  sceto::CertificateTolerances zero{0.0, 0.0, 0.0, 0.0, 0.0};
  CHECK_FALSE(sceto::certify(problem, plan, zero).certified);
}

TEST_CASE("the segment minimum is exact for rotated box-like obstacles of the lab") {
  const auto obstacles = sceto_test::cluttered_lab_obstacles();
  const sceto::ObstacleBarrier<2>& rotated = obstacles[4];  // obs_4, theta = -pi/4, p = 4
  const Eigen::Vector2d from(2.7, 0.7), to(3.4, 1.5);
  const double exact = sceto::detail::convex_minimum_on_unit_interval(
      [&](double s) { return rotated.value(Eigen::Vector2d(from + s * (to - from))); }).value;
  double sampled = 1e9;
  for (int i = 0; i <= 200000; ++i) {
    const double s = i / 200000.0;
    sampled = std::min(sampled, rotated.value(Eigen::Vector2d(from + s * (to - from))));
  }
  CHECK(exact == Approx(sampled).margin(1e-9));
  CHECK(exact < 0.0);
}

TEST_CASE("DCBF margins count in DCBF mode only") {
  // Approaching the post fast: h falls from 2.75 to 0.25 in one step, below (1 - 0.2) * 2.75.
  Eigen::Matrix2Xd x(2, 3);
  x << 0.5, 1.5, 1.5, 2.0, 2.0, 2.0;
  for (auto safety : {sceto::SafetyConstraint::dcbf, sceto::SafetyConstraint::distance}) {
    OpenProblem problem = one_disk(3, safety);
    problem.set_control_bound(100.0).set_start({0.5, 2.0}).set_goal({1.5, 2.0});
    const sceto::Certificate certificate = sceto::certify(problem, through(x));
    CHECK(certificate.dcbf_margins(0, 0) == Approx(0.25 - 0.8 * 2.75));
    CHECK(certificate.min_dcbf_margin.step == 0);
    CHECK(certificate.certified == (safety == sceto::SafetyConstraint::distance));
  }
}

TEST_CASE("dynamics, boundary and control-bound violations are reported by step") {
  OpenProblem problem = one_disk(11);
  problem.set_start({0.5, 1.0}).set_goal({3.5, 1.0});
  auto plan = through(line({0.5, 1.0}, {3.5, 1.0}, 11));
  SECTION("a state off the dynamics") {
    plan.states(1, 4) += 1e-3;
    const auto certificate = sceto::certify(problem, plan);
    CHECK_FALSE(certificate.certified);
    CHECK(certificate.max_dynamics_residual.value == Approx(1e-3));
    CHECK((certificate.max_dynamics_residual.step == 3 || certificate.max_dynamics_residual.step == 4));
    CHECK_THAT(certificate.failures[0], Contains("dynamics"));
  }
  SECTION("controls beyond their bounds") {
    problem.set_control_bound(2.0);  // the plan flies at 3 m/s
    const auto certificate = sceto::certify(problem, plan);
    CHECK_FALSE(certificate.certified);
    CHECK(certificate.max_control_violation.value == Approx(1.0));
    CHECK_THAT(certificate.failures[0], Contains("controls exceed"));
  }
  SECTION("missing the goal") {
    problem.set_goal({3.5, 1.1});
    const auto certificate = sceto::certify(problem, plan);
    CHECK_FALSE(certificate.certified);
    CHECK(certificate.goal_residual == Approx(0.1));
  }
  SECTION("leaving the workspace matters only with a workspace constraint") {
    problem.set_start({0.5, 0.0}).set_goal({3.5, 0.0});
    plan = through(line({0.5, 0.0}, {3.5, 0.0}, 11));
    plan.states(1, 5) = -0.2;
    plan = through(plan.states);
    CHECK(sceto::certify(problem, plan).certified);
    problem.set_workspace_bound(sceto::WorkspaceBound::constraint);
    const auto certificate = sceto::certify(problem, plan);
    CHECK_FALSE(certificate.certified);
    CHECK(certificate.workspace_violation == Approx(0.05));
  }
  SECTION("a plan of the wrong size") {
    plan.controls.conservativeResize(2, 9);
    CHECK_THROWS_WITH(sceto::certify(problem, plan), Contains("11 states and 9 controls"));
  }
}

namespace {

using Pair = sceto::Team<Model, 2>;
using PairProblem = sceto::Problem<Pair, Basis>;

// Two robots swapping ends of a corridor.
PairProblem swap(int horizon, const Pair::State& start, const Pair::State& goal, double separation = 0.2) {
  PairProblem problem(Pair(Model(0.1)), sceto::Workspace<2>({0.0, 0.0}, {4.0, 4.0}), sceto::TargetMeasure<Basis>::uniform(),
                      horizon);
  problem.set_start(start).set_goal(goal).set_control_bound(20.0).set_safety(sceto::SafetyConstraint::dcbf, 1.0);
  problem.set_separation(separation);
  return problem;
}

sceto::Plan<Pair> team_through(const Eigen::Matrix2Xd& first, const Eigen::Matrix2Xd& second) {
  sceto::Plan<Pair> plan{Eigen::Matrix4Xd(4, first.cols()), Eigen::Matrix4Xd(4, first.cols() - 1)};
  plan.states << first, second;
  for (Eigen::Index t = 0; t + 1 < first.cols(); ++t) plan.controls.col(t) = (plan.states.col(t + 1) - plan.states.col(t)) / 0.1;
  return plan;
}

}  // namespace

TEST_CASE("two robots that pass each other at a distance are certified with their closest approach") {
  // Robot 0 runs along y = 1.8, robot 1 back along y = 2.2: 0.4 m apart where they pass.
  const Pair::State start(0.5, 1.8, 3.5, 2.2), goal(3.5, 1.8, 0.5, 2.2);
  const PairProblem problem = swap(21, start, goal);
  const auto certificate = sceto::certify(problem, team_through(line({0.5, 1.8}, {3.5, 1.8}, 21), line({3.5, 2.2}, {0.5, 2.2}, 21)));
  for (const auto& failure : certificate.failures) INFO(failure);
  CHECK(certificate.certified);
  CHECK(certificate.min_separation.name == "robots 0 and 1");
  CHECK(certificate.min_separation.value == Approx(0.4).margin(1e-9));
  CHECK(certificate.separation_values.rows() == 1);
  CHECK(certificate.separation_values(0, 10) == Approx(0.4 / 0.2 - 1.0).margin(1e-9));
}

TEST_CASE("robots that swap through each other between samples are caught on the segments") {
  // Head on along y = 2 with an even number of samples: at t = 9 and t = 10 they are 3 / 19 m
  // apart either side of the meeting point, beyond the 0.1 m separation at every sample, and
  // they pass through each other in between.
  const Pair::State start(0.5, 2.0, 3.5, 2.0), goal(3.5, 2.0, 0.5, 2.0);
  const PairProblem problem = swap(20, start, goal, 0.1);
  const auto plan = team_through(line({0.5, 2.0}, {3.5, 2.0}, 20), line({3.5, 2.0}, {0.5, 2.0}, 20));
  const auto certificate = sceto::certify(problem, plan);
  CHECK_FALSE(certificate.certified);
  CHECK(certificate.separation_values.minCoeff() > 0.0);
  CHECK(certificate.min_separation.value == Approx(0.0).margin(1e-9));
  CHECK(certificate.min_separation.step == 9);
  REQUIRE_FALSE(certificate.failures.empty());
  CHECK_THAT(certificate.failures.back(), Contains("robots 0 and 1") || Contains("separation"));
}

TEST_CASE("each robot of a team is checked against every obstacle") {
  Pair::State start(0.5, 2.0, 0.5, 0.5), goal(3.5, 2.0, 3.5, 0.5);
  PairProblem problem = swap(20, start, goal);
  problem.add_obstacle(sceto::DiskBarrier<2>({2.0, 2.0}, 0.3, 0.1, "post"));
  // Robot 0 flies straight through the post; robot 1 well below it.
  const auto certificate = sceto::certify(problem, team_through(line({0.5, 2.0}, {3.5, 2.0}, 20), line({0.5, 0.5}, {3.5, 0.5}, 20)));
  CHECK_FALSE(certificate.certified);
  CHECK(certificate.barrier_values.rows() == 2);
  CHECK(certificate.min_segment.name == "post (robot 0)");
  CHECK(certificate.barrier_values.row(1).minCoeff() > 0.0);
}
