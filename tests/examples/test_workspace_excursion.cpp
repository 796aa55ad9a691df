#include <catch2/catch.hpp>

#include "workspace_excursion.hpp"

TEST_CASE("a path's workspace excursion is the Euclidean distance of its farthest sample from the box") {
  const sceto_examples::Vec2 lower{0.0, -1.0}, upper{3.5, 3.5};
  Eigen::Matrix2Xd inside(2, 3), beyond(2, 3);
  inside << 0.0, 1.0, 3.5, -1.0, 0.0, 3.5;  // touching two faces is still inside
  const sceto_examples::WorkspaceExcursion none = sceto_examples::farthest_excursion(lower, upper, inside);
  CHECK(none.step == -1);
  CHECK(none.distance == 0.0);

  beyond << 1.0, 3.56, 2.0, 0.0, 0.0, -1.02;
  sceto_examples::WorkspaceExcursion farthest = sceto_examples::farthest_excursion(lower, upper, beyond);
  CHECK(farthest.step == 1);
  CHECK(farthest.distance == Approx(0.06).margin(1e-12));

  // Beyond a corner, 0.05 m past each of two faces: 0.0707 m away, farther than the 0.06 m past
  // one face, though no face alone is passed by as much.
  beyond.col(2) << -0.05, 3.55;
  farthest = sceto_examples::farthest_excursion(lower, upper, beyond);
  CHECK(farthest.step == 2);
  CHECK(farthest.distance == Approx(0.05 * std::sqrt(2.0)).margin(1e-12));
}

TEST_CASE("a team's workspace excursion names the robot and the step of the farthest sample") {
  sceto_examples::Scenario scenario;
  scenario.workspace_lower = {0.0, 0.0};
  scenario.workspace_upper = {4.0, 4.0};
  sceto_examples::PlanOutcome outcome;
  outcome.robots = 2;
  outcome.states.resize(4, 3);  // two single integrators: (x, y) of robot 0, then of robot 1
  outcome.states << 1.0, -0.1, 2.0,  //
      1.0, 1.0, 1.0,                 //
      3.0, 3.0, 3.0,                 //
      2.0, 3.0, 4.3;
  const sceto_examples::WorkspaceExcursion farthest = sceto_examples::farthest_excursion(scenario, outcome);
  CHECK(farthest.robot == 1);
  CHECK(farthest.step == 2);
  CHECK(farthest.distance == Approx(0.3).margin(1e-12));

  outcome.states(3, 2) = 4.0;  // robot 1 back inside: robot 0's 0.1 m at step 1 is the farthest
  const sceto_examples::WorkspaceExcursion second = sceto_examples::farthest_excursion(scenario, outcome);
  CHECK(second.robot == 0);
  CHECK(second.step == 1);
  CHECK(second.distance == Approx(0.1).margin(1e-12));
}
