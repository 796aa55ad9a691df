#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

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

TEST_CASE("the dynamics and boundary tolerances apply at most a thousandth of the workspace") {
  // A workspace a nanometre across: the straight line with zero controls crosses it against its
  // dynamics by far less than the default tolerance of 1e-6, but by more than 1e-12.
  OpenProblem problem(Model(0.1), sceto::Workspace<2>({0.0, 0.0}, {1e-9, 1e-9}), sceto::TargetMeasure<Basis>::uniform(), 100);
  problem.set_start({1e-10, 1e-10}).set_goal({9e-10, 9e-10});
  const sceto::Plan<Model> drifting = problem.straight_line_guess();
  sceto::Certificate certificate = sceto::certify(problem, drifting);
  CHECK(certificate.max_dynamics_residual.value < 1e-6);
  CHECK(certificate.tolerances.dynamics == Approx(1e-12));
  CHECK(certificate.tolerances.boundary == Approx(1e-12));
  CHECK(certificate.tolerances.controls == 1e-6);  // not a length: as given
  CHECK_FALSE(certificate.certified);
  REQUIRE(certificate.failures.size() == 1);
  CHECK_THAT(certificate.failures[0], Contains("dynamics residual exceeds 1.0000000000000002e-12"));

  // The plan that obeys the dynamics there passes with the defaults.
  CHECK(sceto::certify(problem, through(line({1e-10, 1e-10}, {9e-10, 9e-10}, 100))).certified);

  // From a millimetre across, the defaults apply as they are.
  OpenProblem millimetre(Model(0.1), sceto::Workspace<2>({0.0, 0.0}, {1e-3, 2e-3}), sceto::TargetMeasure<Basis>::uniform(), 20);
  millimetre.set_start({1e-4, 1e-4}).set_goal({9e-4, 9e-4});
  const sceto::Certificate wide = sceto::certify(millimetre, through(line({1e-4, 1e-4}, {9e-4, 9e-4}, 20)));
  CHECK(wide.certified);
  CHECK(wide.tolerances.dynamics == 1e-6);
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

namespace {

// The certificate of the two-sample plan from -> to past one obstacle, in a workspace wide
// enough for any coordinates used here.
sceto::Certificate certify_segment(const sceto::ObstacleBarrier<2>& obstacle, const Eigen::Vector2d& from,
                                   const Eigen::Vector2d& to) {
  OpenProblem problem(Model(0.1), sceto::Workspace<2>({-1e7, -1e7}, {1e7, 1e7}), sceto::TargetMeasure<Basis>::uniform(), 2);
  problem.set_safety(sceto::SafetyConstraint::distance, 0.2).add_obstacle(obstacle);
  problem.set_start(from).set_goal(to);
  return sceto::certify(problem, through((Eigen::Matrix2Xd(2, 2) << from, to).finished()));
}

// min over the segment of h for a disk, in long double from the differences to the centre,
// which are exact in double where the points lie within a factor of two of the centre.
double exact_disk_minimum(const Eigen::Vector2d& center, double size, const Eigen::Vector2d& from,
                          const Eigen::Vector2d& to) {
  using Long = long double;
  const Long ax = from[0] - center[0], ay = from[1] - center[1];
  const Long bx = static_cast<Long>(to[0]) - from[0], by = static_cast<Long>(to[1]) - from[1];
  const Long s = std::clamp(-(ax * bx + ay * by) / (bx * bx + by * by), Long(0), Long(1));
  const Long x = ax + s * bx, y = ay + s * by;
  return static_cast<double>(std::sqrt(x * x + y * y) / size - 1);
}

}  // namespace

// A 1 mm disk at lab coordinates, both samples on its boundary (h ~ 1e-13), the segment
// between them 4.5e-6 inside: h changes along it by less than its rounding within
// sqrt(machine epsilon) of either end, so comparisons of values there cannot see where it goes.
TEST_CASE("rounding cannot pass a segment that dips into a small obstacle") {
  const Eigen::Vector2d center(2.4823625217939482, 2.9473313773434384);
  const double radius = 0.0010135840558043844;
  const Eigen::Vector2d from(2.4815688730835279, 2.9467009216648776), to(2.481572672650298, 2.9466961679539794);
  const sceto::Certificate certificate = certify_segment(sceto::DiskBarrier<2>(center, radius, 0.0, "pin"), from, to);
  const double exact = exact_disk_minimum(center, radius, from, to);
  REQUIRE(exact == Approx(-4.506e-6).epsilon(1e-3));
  CHECK(certificate.min_barrier.value >= 0.0);
  CHECK(certificate.segment_minima(0, 0) <= exact);
  CHECK(certificate.segment_minima(0, 0) >= exact - 1e-7);
  CHECK_FALSE(certificate.certified);
  REQUIRE(certificate.failures.size() == 1);
  CHECK_THAT(certificate.failures[0], Contains("segment") && Contains("'pin' at step 0"));
}

TEST_CASE("the segment minimum never lies above the true one, for small obstacles far out too") {
  std::mt19937 random(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int passed_close = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const double scale = std::pow(10.0, std::floor(7.0 * unit(random)));      // coordinates 1 to 1e6
    const double radius = std::pow(10.0, -1.0 - 3.0 * unit(random));          // 0.1 m to 0.1 mm
    const double angle = 6.283185307179586 * unit(random);
    const Eigen::Vector2d center(scale * (1.0 + unit(random)), scale * (1.0 + unit(random)));
    const Eigen::Vector2d normal(std::cos(angle), std::sin(angle)), along(-normal[1], normal[0]);
    // A chord whose closest point lies up to 1e-5 radii either side of the boundary, its ends
    // on or just outside the disk.
    const double offset = radius * (1.0 + 2e-5 * (unit(random) - 0.5));
    const double half = radius * (0.001 + 2.0 * unit(random));
    const double reach = std::sqrt(std::max(half * half, radius * radius - offset * offset)) * (1.0 + 1e-12);
    const Eigen::Vector2d from = center + offset * normal - reach * along, to = center + offset * normal + reach * along;
    const sceto::DiskBarrier<2> disk(center, radius, 0.0, "pin");
    if (disk.value(from) < 0.0 || disk.value(to) < 0.0) continue;
    const double exact = exact_disk_minimum(center, radius, from, to);
    const sceto::Certificate certificate = certify_segment(disk, from, to);
    CAPTURE(trial, scale, radius, exact, certificate.segment_minima(0, 0));
    CHECK(certificate.segment_minima(0, 0) <= exact);
    if (certificate.certified) CHECK(exact >= -certificate.tolerances.barrier);
    // At lab scale (coordinates up to 20) the bound is tight as well.
    if (scale <= 10.0 && radius >= 1e-3) {
      CHECK(certificate.segment_minima(0, 0) >= exact - 1e-8);
      ++passed_close;
    }
  }
  CHECK(passed_close > 200);
}

TEST_CASE("a position so far out that h overflows certifies nothing") {
  // obs_4 of the lab and a plan whose second sample lies at 1e308: h there is not finite, nor
  // the DCBF margin, nor h along the segment, which runs straight through the obstacle.
  OpenProblem problem(Model(1.0), sceto::Workspace<2>({0.0, 0.0}, {4.0, 4.0}), sceto::TargetMeasure<Basis>::uniform(), 2);
  problem.add_obstacle(sceto_test::cluttered_lab_obstacles()[4]);
  problem.set_start(Eigen::Vector2d(2.5, 1.08)).set_free_end();
  Eigen::Matrix2Xd x(2, 2);
  x << 2.5, 1e308, 1.08, 1.08;
  const sceto::Certificate certificate = sceto::certify(problem, through(x, 1.0));
  CHECK_FALSE(certificate.certified);
  CHECK_FALSE(std::isfinite(certificate.min_barrier.value));
  CHECK(certificate.min_barrier.step == 1);
  REQUIRE(certificate.failures.size() == 3);
  CHECK_THAT(certificate.failures[0], Contains("h is not finite for 'obs_4' at step 1"));
  CHECK_THAT(certificate.failures[1], Contains("DCBF margin is not finite"));
  CHECK_THAT(certificate.failures[2], Contains("h along a segment is not finite"));
}

TEST_CASE("an obstacle whose centre's coordinates square beyond the doubles' range still bounds its segments") {
  // A round obstacle of radius 1e150 centred at 1e155: |c|^2 overflows, h in the workspace
  // (about 1e5) does not. The rounding allowance is sized by |c|, which must stay finite.
  OpenProblem problem = one_disk(21);
  problem.add_obstacle(sceto::SuperellipseBarrier<2>({1e155, 0.0}, {1e150, 1e150}, Eigen::Matrix2d::Identity(), 2.0,
                                                     0.0, "far"));
  problem.set_start({0.5, 1.0}).set_goal({3.5, 1.0});
  const sceto::Certificate certificate = sceto::certify(problem, through(line({0.5, 1.0}, {3.5, 1.0}, 21)));
  CHECK(certificate.certified);
  CHECK(certificate.failures.empty());
  CHECK(certificate.segment_minima.row(1).minCoeff() == Approx(1e5 - 1.0).epsilon(1e-6));
  CHECK(certificate.min_segment.name == "post");
}

TEST_CASE("the allowances' norm is exact where squares overflow or underflow") {
  using sceto::detail::finite_norm;
  CHECK(finite_norm(Eigen::Vector2d(3.0, 4.0)) == 5.0);
  CHECK(finite_norm(Eigen::Vector2d(3e200, -4e200)) == Approx(5e200).epsilon(1e-15));
  CHECK(finite_norm(Eigen::Vector2d(-3e-200, 4e-200)) == Approx(5e-200).epsilon(1e-15));
  CHECK(finite_norm(Eigen::Vector3d(0.0, 1e-320, 0.0)) == Approx(1e-320).epsilon(1e-3));
  CHECK(finite_norm(Eigen::Vector2d::Zero()) == 0.0);
  CHECK(std::isinf(finite_norm(Eigen::Vector2d(std::numeric_limits<double>::infinity(), 1.0))));
  CHECK(std::isnan(finite_norm(Eigen::Vector2d(std::numeric_limits<double>::quiet_NaN(), 1.0))));
  const Eigen::Matrix<double, 4, 1> stacked(1e300, 1e-300, -2.0, 1e300);
  CHECK(finite_norm(stacked.head<2>()) == Approx(1e300).epsilon(1e-15));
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

TEST_CASE("a team's separation is checked whatever the safety mode, as the obstacles are") {
  const Pair::State start(0.5, 2.0, 3.5, 2.0), goal(3.5, 2.0, 0.5, 2.0);
  const auto plan = team_through(line({0.5, 2.0}, {3.5, 2.0}, 20), line({3.5, 2.0}, {0.5, 2.0}, 20));
  for (const auto safety : {sceto::SafetyConstraint::distance, sceto::SafetyConstraint::none}) {
    PairProblem problem = swap(20, start, goal, 0.1);
    problem.set_safety(safety);
    const auto certificate = sceto::certify(problem, plan);
    CHECK_FALSE(certificate.certified);
    CHECK(certificate.min_separation.value == Approx(0.0).margin(1e-9));
    REQUIRE(certificate.failures.size() == 1);
    CHECK_THAT(certificate.failures[0], Contains("closer than the separation 0.1") && Contains("robots 0 and 1"));
  }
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

namespace {

using Accelerated = sceto::DoubleIntegrator<2>;
using AcceleratedProblem = sceto::Problem<Accelerated, Basis>;

// h along the path a double integrator flies from x under u over one step, sampled densely.
double sampled_flight_minimum(const sceto::DiskBarrier<2>& disk, const Accelerated::State& x,
                              const Accelerated::Control& u, double dt) {
  double lowest = 1e300;
  for (int i = 0; i <= 20000; ++i) {
    const double tau = dt * i / 20000.0;
    lowest = std::min(lowest, disk.value(Eigen::Vector2d(x.head<2>() + tau * x.tail<2>() + 0.5 * tau * tau * u)));
  }
  return lowest;
}

// The certificate of one double-integrator step from x0 under u past one obstacle, in the
// workspace [-extent, extent]^2.
sceto::Certificate certify_flight_step(const sceto::ObstacleBarrier<2>& obstacle, const Accelerated::State& x0,
                                       const Accelerated::Control& u, double dt, double extent, double control_bound,
                                       sceto::SafetyConstraint safety = sceto::SafetyConstraint::dcbf) {
  const Accelerated model(dt);
  AcceleratedProblem problem(model, sceto::Workspace<2>({-extent, -extent}, {extent, extent}),
                             sceto::TargetMeasure<Basis>::uniform(), 2);
  problem.set_safety(safety, 0.2).add_obstacle(obstacle);
  problem.set_start(x0).set_goal(model.step(x0, u)).set_control_bound(control_bound);
  sceto::Plan<Accelerated> plan{Eigen::Matrix4Xd(4, 2), Eigen::Matrix2Xd(2, 1)};
  plan.states << x0, model.step(x0, u);
  plan.controls.col(0) = u;
  return sceto::certify(problem, plan);
}

}  // namespace

// Under constant acceleration within a step a double integrator flies a parabola: here the
// chord between the samples passes 0.1 m from the disk's centre, and the path the robot
// flies runs through it.
TEST_CASE("a double integrator's segments are checked along the parabola it flies") {
  const double dt = 0.1;
  const sceto::DiskBarrier<2> disk({2.0, 2.1}, 0.05, 0.0, "disk");
  Accelerated::State x0;
  x0 << 1.9, 2.0, 2.0, 4.0;
  Accelerated::Control u;
  u << 0.0, -80.0;
  const Accelerated::State x1 = Accelerated(dt).step(x0, u);
  const sceto::Certificate certificate = certify_flight_step(disk, x0, u, dt, 10.0, 100.0);
  // The chord alone clears the disk by a wide margin: h = 0.1 / 0.05 - 1 = 1 at its closest.
  const sceto::ObstacleBarrier<2> obstacle(disk);
  CHECK(sceto::detail::convex_minimum_on_unit_interval([&](double s) {
          return obstacle.value(Eigen::Vector2d(x0.head<2>() + s * (x1.head<2>() - x0.head<2>())));
        }).value == Approx(1.0).margin(1e-9));
  CHECK(certificate.min_barrier.value > 0.0);
  CHECK_FALSE(certificate.certified);
  CHECK(certificate.segment_minima(0, 0) <= sampled_flight_minimum(disk, x0, u, dt));
  CHECK(certificate.segment_minima(0, 0) == Approx(-1.0).margin(1e-6));
  REQUIRE(certificate.failures.size() == 1);
  CHECK_THAT(certificate.failures[0], Contains("segment") && Contains("'disk' at step 0"));
}

TEST_CASE("on random double-integrator steps the path bound matches a dense sampling of the flight") {
  std::mt19937 random(5);
  std::uniform_real_distribution<double> coordinate(1.0, 3.0), velocity(-3.0, 3.0), acceleration(-60.0, 60.0);
  std::uniform_real_distribution<double> radius(0.02, 0.15);
  const double dt = 0.1;
  int unsafe = 0, certified = 0;
  std::uniform_real_distribution<double> offset(-0.25, 0.25);
  for (int trial = 0; trial < 300; ++trial) {
    Accelerated::State x0;
    x0 << coordinate(random), coordinate(random), velocity(random), velocity(random);
    const Accelerated::Control u(acceleration(random), acceleration(random));
    const Accelerated::State x1 = Accelerated(dt).step(x0, u);
    // A disk near the middle of the chord, where the path strays from it most.
    const Eigen::Vector2d middle = 0.5 * (x0.head<2>() + x1.head<2>());
    const sceto::DiskBarrier<2> disk(middle + Eigen::Vector2d(offset(random), offset(random)), radius(random), 0.0, "disk");
    if (disk.value(Eigen::Vector2d(x0.head<2>())) < 0.0 || disk.value(Eigen::Vector2d(x1.head<2>())) < 0.0) continue;
    const sceto::Certificate certificate = certify_flight_step(disk, x0, u, dt, 10.0, 100.0);
    const double sampled = sampled_flight_minimum(disk, x0, u, dt);
    CAPTURE(trial, sampled, certificate.segment_minima(0, 0));
    CHECK(certificate.segment_minima(0, 0) <= sampled);
    CHECK(certificate.segment_minima(0, 0) >= sampled - 1e-6 - 2e-3 * std::abs(sampled));
    if (sampled < -1e-6) {
      ++unsafe;
      CHECK_FALSE(certificate.certified);
    }
    if (certificate.certified) ++certified;
  }
  CHECK(unsafe > 20);
  CHECK(certified > 20);
}

namespace {

using AcceleratedPair = sceto::Team<Accelerated, 2>;

// The certificate of one step of two double integrators from a0 and b0 under ua and ub, 0.1 m
// apart at least, in the workspace [-1, 4]^2.
sceto::Certificate certify_pair_step(const Accelerated::State& a0, const Accelerated::Control& ua,
                                     const Accelerated::State& b0, const Accelerated::Control& ub, double dt) {
  const Accelerated model(dt);
  sceto::Problem<AcceleratedPair, Basis> problem(AcceleratedPair(model), sceto::Workspace<2>({-1.0, -1.0}, {4.0, 4.0}),
                                                 sceto::TargetMeasure<Basis>::uniform(), 2);
  const AcceleratedPair::State start = AcceleratedPair::stack({a0, b0});
  const AcceleratedPair::State goal = AcceleratedPair::stack({model.step(a0, ua), model.step(b0, ub)});
  problem.set_start(start).set_goal(goal).set_control_bound(100.0).set_separation(0.1);
  sceto::Plan<AcceleratedPair> plan{Eigen::MatrixXd(8, 2), Eigen::MatrixXd(4, 1)};
  plan.states << start, goal;
  plan.controls.col(0) << ua, ub;
  return sceto::certify(problem, plan);
}

}  // namespace

// Two double integrators whose chords keep 0.2 m apart at their closest while their parabolas,
// bowed towards each other, meet.
TEST_CASE("a team's separation is checked along the paths its robots fly") {
  Accelerated::State a0, b0;
  a0 << 1.0, 1.9, 0.0, 4.0;  // rising, braked by -80 m/s^2 in y
  b0 << 1.0, 2.1, 0.0, -4.0;  // falling, braked by +80
  const sceto::Certificate certificate = certify_pair_step(a0, {0.0, -80.0}, b0, {0.0, 80.0}, 0.1);
  // At the samples they are 0.2 m apart, and the positions' chords coincide; along the
  // parabolas the gap closes to 0.2 - 2 (4 t - 40 t^2) at t = 0.05: 0.
  CHECK(certificate.separation_values.minCoeff() == Approx(1.0).margin(1e-9));
  CHECK(certificate.min_separation.value == Approx(0.0).margin(1e-6));
  CHECK_FALSE(certificate.certified);
}

// A parabola from samples half a million metres out that swings back past a 0.1 mm disk near
// the origin, to h = -2e-6 inside it: the ends of the pieces it is bounded by round at the
// samples' size, which the chord's own accuracy, sized from the ends near the disk, misses.
TEST_CASE("a double integrator's path far out is bounded with its rounding") {
  Accelerated::State x0;
  x0 << -50991.364859294452, 501305.71816688962, -756152.33581192128, -2225450.9566068081;
  const Accelerated::Control u(3130827.9633326824, 4796391.8133887425);
  const sceto::Certificate certificate =
      certify_flight_step(sceto::DiskBarrier<2>({-0.83840037133903456, -0.25540048619447914}, 1e-4, 0.0, "pin"), x0, u,
                          1.0, 2e6, 1e100, sceto::SafetyConstraint::distance);
  CHECK(certificate.segment_minima(0, 0) <= -2e-6);
  CHECK_FALSE(certificate.certified);
}

// Robot 0 flies past robot 1, which holds still at the origin, along a parabola whose closest
// approach is 0.10001 m (h_01 = 1e-4) against a separation of 0.1 m: the bound is taken in
// h_01, so its tolerances do not scale with the distance.
TEST_CASE("a double-integrator pair that keeps its separation along the parabola is certified") {
  Accelerated::State passing, holding;
  passing << -0.5, 0.11001, 2.0, -0.08;
  holding << 0.0, 0.0, 0.0, 0.0;
  const sceto::Certificate certificate = certify_pair_step(passing, {0.0, 0.32}, holding, {0.0, 0.0}, 0.5);
  CHECK(certificate.separation_segment_minima(0, 0) <= 1e-4);
  CHECK(certificate.separation_segment_minima(0, 0) == Approx(1e-4).margin(1e-6));
  CHECK(certificate.min_separation.value == Approx(0.10001).margin(1e-7));
  CHECK(certificate.certified);
}
