#include <cmath>
#include <limits>

#include <catch2/catch.hpp>

#include <sceto/problem.hpp>
#include <sceto/dynamics.hpp>
#include <sceto/team.hpp>

#include "lab_fixture.hpp"

using Catch::Matchers::Contains;

namespace {

using Model = sceto::SingleIntegrator<2>;
using Basis = sceto::CosineBasis<2, 8>;
using LabProblem = sceto::Problem<Model, Basis>;

LabProblem cluttered_lab(int horizon = 200) {
  LabProblem problem(Model(0.1), sceto::Workspace<2>({0.0, -1.0}, {3.5, 3.5}), sceto::TargetMeasure<Basis>::uniform(),
                     horizon);
  problem.set_start({0.1, 0.0}).set_goal({2.0, 3.2}).set_control_bound(6.0).set_safety(sceto::SafetyConstraint::dcbf, 0.2);
  for (const auto& obstacle : sceto_test::cluttered_lab_obstacles()) problem.add_obstacle(obstacle);
  return problem;
}

}  // namespace

TEST_CASE("the paper's cluttered lab is a valid problem with the paper's defaults") {
  const LabProblem problem = cluttered_lab();
  CHECK_NOTHROW(problem.validate());
  CHECK(problem.obstacles().size() == 13);
  CHECK(problem.obstacles()[12].name() == "obs_12");
  CHECK(problem.weights().ergodic == 5.0);
  CHECK(problem.weights().control.isApprox(0.05 * Eigen::Matrix2d::Identity()));
  CHECK(problem.dcbf().gamma() == 0.2);
  CHECK(problem.control_upper().isApprox(Eigen::Vector2d(6.0, 6.0)));
}

TEST_CASE("the straight-line guess joins start and goal with zero controls") {
  const LabProblem problem = cluttered_lab(50);
  const auto guess = problem.straight_line_guess();
  REQUIRE(guess.states.cols() == 50);
  REQUIRE(guess.controls.cols() == 49);
  CHECK(guess.states.col(0).isApprox(Eigen::Vector2d(0.1, 0.0)));
  CHECK(guess.states.col(49).isApprox(Eigen::Vector2d(2.0, 3.2)));
  CHECK(guess.states.col(25).isApprox(Eigen::Vector2d(0.1 + 1.9 * 25.0 / 49.0, 3.2 * 25.0 / 49.0)));
  CHECK(guess.controls.cwiseAbs().maxCoeff() == 0.0);

  LabProblem free_end = cluttered_lab(10);
  free_end.set_free_end();
  const auto held = free_end.straight_line_guess();
  CHECK(held.states.col(9).isApprox(Eigen::Vector2d(0.1, 0.0)));
}

TEST_CASE("the initial guess bends only a line through an obstacle's centre") {
  // The gamma ablation's layout: start and goal symmetric about a square at the origin.
  using Problem = sceto::Problem<Model, Basis>;
  Problem problem(Model(0.1), sceto::Workspace<2>({-3.1, -2.1}, {3.1, 2.1}), sceto::TargetMeasure<Basis>::uniform(), 60);
  problem.set_start({-3.0, 0.0}).set_goal({3.0, 0.0});
  problem.add_obstacle(sceto::SuperellipseBarrier<2>({0.0, 0.0}, {0.5, 0.5}, 0.0, 4.0, 0.1, "square"));
  const auto straight = problem.straight_line_guess();
  const auto bent = problem.initial_guess();
  CHECK(bent.states.col(0) == straight.states.col(0));
  CHECK(bent.states.col(59) == straight.states.col(59));
  CHECK(bent.controls == straight.controls);
  CHECK((bent.states.row(0) - straight.states.row(0)).cwiseAbs().maxCoeff() < 1e-15);
  // A quarter of the buffered half extent 0.6, at the middle of the horizon.
  CHECK(bent.states.row(1).cwiseAbs().maxCoeff() == Approx(0.15).epsilon(1e-3));

  problem.set_goal({3.0, 0.3});  // past the centre: some gradient on the line points across it
  const auto off_centre = problem.initial_guess();
  CHECK(off_centre.states == problem.straight_line_guess().states);

  problem.set_goal({3.0, 0.0}).set_safety(sceto::SafetyConstraint::none);  // obstacles ignored
  CHECK(problem.initial_guess().states == problem.straight_line_guess().states);
}

TEST_CASE("bad problems are rejected with a message naming the problem") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  SECTION("start inside an obstacle names it and its h") {
    LabProblem problem = cluttered_lab();
    problem.set_start({1.87, 1.64});  // the centre of obs_12, where h = -1
    CHECK_THROWS_WITH(problem.validate(), Contains("start") && Contains("'obs_12'") && Contains("h = -1"));
  }
  SECTION("goal inside an obstacle") {
    LabProblem problem = cluttered_lab();
    problem.set_goal({2.5, 2.85});
    CHECK_THROWS_WITH(problem.validate(), Contains("goal") && Contains("'obs_3'"));
  }
  SECTION("start outside the workspace") {
    LabProblem problem = cluttered_lab();
    problem.set_start({-0.5, 0.0});
    CHECK_THROWS_WITH(problem.validate(), Contains("start position (-0.5, 0)") && Contains("outside the workspace"));
  }
  SECTION("an obstacle so far away that its barrier would overflow the solver") {
    LabProblem problem = cluttered_lab();
    problem.add_obstacle(sceto::SuperellipseBarrier<2>({1e155, 0.0}, {0.1, 0.1}, Eigen::Matrix2d::Identity(), 2.0,
                                                       0.0, "far"));
    CHECK_THROWS_WITH(problem.validate(), Contains("obstacle 'far' lies too far from the workspace") &&
                                              Contains("h = 1e+156") && Contains("beyond 1e+100"));
    // Ignored obstacles are not checked; a far obstacle within the range is no error.
    problem.set_safety(sceto::SafetyConstraint::none);
    CHECK_NOTHROW(problem.validate());
    LabProblem near = cluttered_lab();
    near.add_obstacle(sceto::SuperellipseBarrier<2>({1e90, 0.0}, {0.1, 0.1}, Eigen::Matrix2d::Identity(), 2.0, 0.0));
    CHECK_NOTHROW(near.validate());
  }
  SECTION("enum values that no enumerator has") {
    LabProblem problem = cluttered_lab();
    CHECK_THROWS_WITH(problem.set_safety(static_cast<sceto::SafetyConstraint>(7)),
                      Contains("safety must be SafetyConstraint::dcbf, distance or none, got the value 7"));
    CHECK(problem.safety() == sceto::SafetyConstraint::dcbf);
    CHECK_THROWS_WITH(problem.set_workspace_bound(static_cast<sceto::WorkspaceBound>(9)),
                      Contains("workspace bound must be WorkspaceBound::penalty, constraint or none, got the value 9"));
    CHECK(problem.workspace_bound() == sceto::WorkspaceBound::penalty);
  }
  SECTION("gamma outside (0, 1]") {
    LabProblem problem = cluttered_lab();
    CHECK_THROWS_WITH(problem.set_safety(sceto::SafetyConstraint::dcbf, 0.0), Contains("gamma"));
    CHECK_THROWS_WITH(problem.set_safety(sceto::SafetyConstraint::dcbf, 1.5), Contains("gamma") && Contains("1.5"));
  }
  SECTION("NaN in the goal") {
    LabProblem problem = cluttered_lab();
    CHECK_THROWS_WITH(problem.set_goal({2.0, nan}), Contains("goal[1]") && Contains("finite"));
  }
  SECTION("horizon below 2") {
    CHECK_THROWS_WITH(LabProblem(Model(0.1), sceto::Workspace<2>({0.0, 0.0}, {1.0, 1.0}),
                                 sceto::TargetMeasure<Basis>::uniform(), 1),
                      Contains("horizon T must be at least 2, got 1"));
  }
  SECTION("control bounds and weights") {
    LabProblem problem = cluttered_lab();
    CHECK_THROWS_WITH(problem.set_control_bounds({1.0, -1.0}, {2.0, -2.0}), Contains("entry 1"));
    CHECK_THROWS_WITH(problem.set_control_bound(-1.0), Contains("control bound"));
    CHECK_THROWS_WITH(problem.set_control_bound(1e160), Contains("control bound 1e+160 is beyond 1e+100"));
    CHECK_THROWS_WITH(problem.set_control_bounds({-1e160, -1.0}, {1.0, 1.0}),
                      Contains("control bound -1e+160 of entry 0 is finite but beyond 1e+100"));
    const double infinity = std::numeric_limits<double>::infinity();
    CHECK_NOTHROW(problem.set_control_bounds({-infinity, -1e100}, {infinity, 1e100}));
    LabProblem::Weights weights;
    weights.ergodic = -1.0;
    CHECK_THROWS_WITH(problem.set_weights(weights), Contains("non-negative"));
    weights = LabProblem::Weights{};
    weights.control(0, 1) = 1.0;
    CHECK_THROWS_WITH(problem.set_weights(weights), Contains("symmetric"));
    // Beyond max_weight the objective's derivatives overflow; at it the weight is taken.
    weights = LabProblem::Weights{};
    weights.ergodic = sceto::max_weight;
    CHECK_NOTHROW(problem.set_weights(weights));
    weights.ergodic = 1e101;
    CHECK_THROWS_WITH(problem.set_weights(weights), Contains("weights.ergodic 1e+101 is beyond 1e+100"));
    weights = LabProblem::Weights{};
    weights.workspace_penalty = 1e300;
    CHECK_THROWS_WITH(problem.set_weights(weights), Contains("weights.workspace_penalty 1e+300 is beyond 1e+100"));
    weights = LabProblem::Weights{};
    weights.control = 2e100 * Eigen::Matrix2d::Identity();
    CHECK_THROWS_WITH(problem.set_weights(weights), Contains("weights.control's largest entry in magnitude 2e+100 is beyond 1e+100"));
  }
  SECTION("no start, and a plan of the wrong size") {
    LabProblem problem(Model(0.1), sceto::Workspace<2>({0.0, 0.0}, {1.0, 1.0}), sceto::TargetMeasure<Basis>::uniform(), 10);
    CHECK_THROWS_WITH(problem.validate(), Contains("no start"));
    problem.set_start({0.5, 0.5});
    sceto::Plan<Model> plan{Eigen::Matrix2Xd::Zero(2, 9), Eigen::Matrix2Xd::Zero(2, 9)};
    CHECK_THROWS_WITH(problem.check_plan(plan, "solve"), Contains("9 states") && Contains("needs 10"));
  }
}

namespace {

using Pair = sceto::Team<Model, 2>;
using PairProblem = sceto::Problem<Pair, Basis>;

PairProblem open_pair(const Pair::State& start, const Pair::State& goal) {
  PairProblem problem(Pair(Model(0.1)), sceto::Workspace<2>({-1.0, -1.0}, {1.0, 1.0}), sceto::TargetMeasure<Basis>::uniform(), 40);
  problem.set_start(start).set_goal(goal).set_control_bound(6.0).set_separation(0.1);
  return problem;
}

}  // namespace

TEST_CASE("a team's samples together give the average of the robots' coefficients") {
  const PairProblem problem = open_pair({-0.8, 0.0, 0.8, 0.0}, {0.8, 0.0, -0.8, 0.0});
  const auto plan = problem.initial_guess();
  const auto joint = PairProblem::joint_positions(plan.states);
  REQUIRE(joint.cols() == 80);
  const Eigen::Matrix2Xd first = plan.states.topRows<2>(), second = plan.states.bottomRows<2>();
  CHECK(joint.leftCols(40) == first);
  CHECK(joint.rightCols(40) == second);
  const auto& metric = problem.metric();
  const auto average = metric.coefficients(std::vector<Eigen::Matrix2Xd>{first, second});
  CHECK((metric.coefficients(joint) - average).cwiseAbs().maxCoeff() <= 1e-15);
  CHECK((average - 0.5 * (metric.coefficients(first) + metric.coefficients(second))).cwiseAbs().maxCoeff() <= 1e-15);
  CHECK(problem.weights().ergodic == 10.0);  // the paper's multi-robot weight
}

TEST_CASE("a head-on swap starts from lines bent to each robot's left") {
  const PairProblem problem = open_pair({-0.8, 0.0, 0.8, 0.0}, {0.8, 0.0, -0.8, 0.0});
  const auto straight = problem.straight_line_guess();
  const auto bent = problem.initial_guess();
  // Robot 0 flies +x and bends to +y, robot 1 flies -x and bends to -y, by the separation.
  CHECK(bent.states(1, 20) == Approx(0.1).epsilon(1e-2));
  CHECK(bent.states(3, 20) == Approx(-0.1).epsilon(1e-2));
  CHECK(bent.states.row(0) == straight.states.row(0));
  double closest = 1e9;
  for (int t = 0; t < 40; ++t) closest = std::min(closest, (bent.states.col(t).head<2>() - bent.states.col(t).tail<2>()).norm());
  CHECK(closest >= 0.1);
  // Lines that never meet stay straight.
  const PairProblem apart = open_pair({-0.8, -0.5, -0.8, 0.5}, {0.8, -0.5, 0.8, 0.5});
  CHECK(apart.initial_guess().states == apart.straight_line_guess().states);
}

TEST_CASE("bad teams are rejected with a message naming the robots") {
  CHECK_THROWS_WITH(open_pair({-0.8, 0.0, -0.75, 0.0}, {0.8, 0.0, -0.8, 0.0}).validate(),
                    Contains("starts of robots 0 and 1 lie 0.05") && Contains("apart, closer than the separation 0.1"));
  CHECK_THROWS_WITH(open_pair({-0.8, 0.0, 0.8, 0.0}, {0.8, 0.0, 1.5, 0.0}).validate(),
                    Contains("goal of robot 1 position (1.5, 0) lies outside the workspace"));
  PairProblem blocked = open_pair({-0.8, 0.0, 0.8, 0.0}, {0.8, 0.0, -0.8, 0.0});
  blocked.add_obstacle(sceto::DiskBarrier<2>({0.8, 0.0}, 0.1, 0.1, "post"));
  CHECK_THROWS_WITH(blocked.validate(), Contains("start of robot 1 lies inside obstacle 'post'"));
  CHECK_THROWS_WITH(cluttered_lab().set_separation(0.1), Contains("a separation needs a team of at least two robots"));
  // The workspace is 2 m across at its narrowest: separations below 2e-8 are refused.
  PairProblem close = open_pair({-0.8, 0.0, 0.8, 0.0}, {0.8, 0.0, -0.8, 0.0});
  CHECK_THROWS_WITH(close.set_separation(1e-8), Contains("separation 1e-08 is below 2e-08, 1e-08 of the workspace's "
                                                         "narrowest extent"));
  CHECK(close.separation()->minimum_distance() == 0.1);
  CHECK_NOTHROW(close.set_separation(2e-8));
  CHECK(close.separation()->minimum_distance() == 2e-8);
  CHECK_THROWS_WITH(close.set_separation(std::nan("")), Contains("minimum_distance"));
}

TEST_CASE("a rescaled problem is the same problem in another unit of length") {
  const LabProblem metres = cluttered_lab();
  STATIC_REQUIRE(LabProblem::rescalable);
  const LabProblem millimetres = metres.rescaled(1e-3);
  CHECK(millimetres.workspace().lower().isApprox(Eigen::Vector2d(0.0, -1000.0)));
  CHECK(millimetres.workspace().upper().isApprox(Eigen::Vector2d(3500.0, 3500.0)));
  CHECK(millimetres.start()->isApprox(Eigen::Vector2d(100.0, 0.0)));
  CHECK(millimetres.goal()->isApprox(Eigen::Vector2d(2000.0, 3200.0)));
  CHECK(millimetres.control_upper().isApprox(Eigen::Vector2d(6000.0, 6000.0)));
  // u^T R u is unchanged: R in (m/s)^-2 becomes 1e-6 R in (mm/s)^-2.
  CHECK(millimetres.weights().control.isApprox(1e-6 * metres.weights().control));
  CHECK(millimetres.weights().ergodic == metres.weights().ergodic);
  CHECK(millimetres.safety() == metres.safety());
  CHECK(millimetres.dcbf().gamma() == metres.dcbf().gamma());
  REQUIRE(millimetres.obstacles().size() == 13);
  const auto line = metres.straight_line_guess();
  const Eigen::Matrix2Xd line_mm = 1e3 * line.states;
  CHECK(millimetres.metric().value(line_mm) == Approx(metres.metric().value(line.states)).epsilon(1e-12));
  for (std::size_t k = 0; k < 13; ++k) {
    CHECK(millimetres.obstacles()[k].name() == metres.obstacles()[k].name());
    for (int t = 0; t < 200; t += 7) {
      CHECK(millimetres.obstacles()[k].value(Eigen::Vector2d(line_mm.col(t))) ==
            Approx(metres.obstacles()[k].value(Eigen::Vector2d(line.states.col(t)))).epsilon(1e-12).margin(1e-12));
    }
  }
  CHECK_NOTHROW(millimetres.validate());
  CHECK_THROWS_WITH(metres.rescaled(-1.0), Contains("length_unit must be positive and finite, got -1"));
}

TEST_CASE("rescaling a unicycle's problem leaves its heading and turn rate alone") {
  using Car = sceto::Problem<sceto::Unicycle, Basis>;
  Car problem(sceto::Unicycle(0.1), sceto::Workspace<2>({0.0, 0.0}, {4.0, 3.0}), sceto::TargetMeasure<Basis>::uniform(), 50);
  problem.set_start({1.0, 2.0, 0.5}).set_goal({3.0, 1.0, -0.25}).set_control_bound(2.0);
  Car::Weights weights;
  weights.control << 0.2, 0.01, 0.01, 0.3;
  problem.set_weights(weights);
  const Car halves = problem.rescaled(0.5);
  CHECK(halves.start()->isApprox(Eigen::Vector3d(2.0, 4.0, 0.5)));
  CHECK(halves.goal()->isApprox(Eigen::Vector3d(6.0, 2.0, -0.25)));
  CHECK(halves.control_upper().isApprox(Eigen::Vector2d(4.0, 2.0)));
  Eigen::Matrix2d expected;
  expected << 0.05, 0.005, 0.005, 0.3;
  CHECK(halves.weights().control.isApprox(expected));
}
