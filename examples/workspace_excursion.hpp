#pragma once

// How far a plan leaves its workspace: the paper's workspace penalty lets a plan trade an
// excursion outside the box against coverage, which a user flying it in a real room must know.

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

#include "scenario.hpp"
#include "scenario_planner.hpp"

namespace sceto_examples {

// The sample farthest outside the workspace box, by its Euclidean distance to the box; step -1
// when every sample lies inside. The samples only, as the workspace penalty and constraint
// see them: a single integrator's straight segments lie no farther out than their ends (the
// distance to a box is convex), a double integrator's arcs may.
struct WorkspaceExcursion {
  int robot = 0;
  int step = -1;
  double distance = 0.0;
};

// The sample of positions (2 x T) farthest outside the box [lower, upper].
inline WorkspaceExcursion farthest_excursion(const Vec2& lower, const Vec2& upper, const Eigen::Matrix2Xd& positions) {
  WorkspaceExcursion farthest;
  for (Eigen::Index t = 0; t < positions.cols(); ++t) {
    double squares = 0.0;
    for (int i = 0; i < 2; ++i) {
      const double p = positions(i, t);
      const double outside = std::max({lower[i] - p, p - upper[i], 0.0});
      squares += outside * outside;
    }
    const double distance = std::sqrt(squares);
    if (distance > farthest.distance) farthest = {0, static_cast<int>(t), distance};
  }
  return farthest;
}

// The same over every robot of a plan, in its scenario's workspace.
inline WorkspaceExcursion farthest_excursion(const Scenario& scenario, const PlanOutcome& outcome) {
  WorkspaceExcursion farthest;
  for (int r = 0; r < outcome.robots; ++r) {
    WorkspaceExcursion robot = farthest_excursion(scenario.workspace_lower, scenario.workspace_upper, outcome.positions(r));
    robot.robot = r;
    if (robot.distance > farthest.distance) farthest = robot;
  }
  return farthest;
}

}  // namespace sceto_examples
