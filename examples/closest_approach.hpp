#pragma once

// How close the robots of a team come to each other, for the summary and the figure.

#include <algorithm>
#include <vector>

#include <Eigen/Core>

#include "scenario_planner.hpp"

namespace sceto_examples {

// Where two robots of a team come closest: the distance between their centres, and when and
// where, found exactly along the straight segments they fly at the same time.
struct ClosestApproach {
  int robot_a = 0;
  int robot_b = 0;
  double distance = 0.0;
  double step = 0.0;  // fractional: step t + s is the point s of the way along segment t
  Eigen::Vector2d position_a = Eigen::Vector2d::Zero();
  Eigen::Vector2d position_b = Eigen::Vector2d::Zero();
};

// The closest approach of every pair (a, b), a < b. Along segment t the offset between the two
// robots moves linearly, d(s) = d_t + s (d_{t+1} - d_t), so its smallest norm is at the
// projection of the origin, clamped to s in [0, 1].
inline std::vector<ClosestApproach> closest_approaches(const PlanOutcome& outcome) {
  std::vector<ClosestApproach> approaches;
  for (int a = 0; a < outcome.robots; ++a) {
    const Eigen::Matrix2Xd pa = outcome.positions(a);
    for (int b = a + 1; b < outcome.robots; ++b) {
      const Eigen::Matrix2Xd pb = outcome.positions(b);
      ClosestApproach closest{a, b, (pa.col(0) - pb.col(0)).norm(), 0.0, pa.col(0), pb.col(0)};
      for (Eigen::Index t = 0; t + 1 < pa.cols(); ++t) {
        const Eigen::Vector2d d0 = pa.col(t) - pb.col(t);
        const Eigen::Vector2d change = (pa.col(t + 1) - pb.col(t + 1)) - d0;
        const double squared = change.squaredNorm();
        const double s = squared > 0.0 ? std::clamp(-d0.dot(change) / squared, 0.0, 1.0) : 0.0;
        const double distance = (d0 + s * change).norm();
        if (distance < closest.distance) {
          closest.distance = distance;
          closest.step = static_cast<double>(t) + s;
          closest.position_a = pa.col(t) + s * (pa.col(t + 1) - pa.col(t));
          closest.position_b = pb.col(t) + s * (pb.col(t + 1) - pb.col(t));
        }
      }
      approaches.push_back(closest);
    }
  }
  return approaches;
}

}  // namespace sceto_examples
