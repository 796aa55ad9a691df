#pragma once

// Start and goal pairs drawn by the rule of the SC-ETO paper's Monte-Carlo study (Lerch, Dong,
// Abraham, ICRA 2023): uniform in the workspace, both outside every buffered obstacle, at least
// min_distance apart. A seeded std::mt19937 makes a study repeatable; the draws for trial k do
// not depend on what is planned for earlier trials.

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <sceto/sceto.hpp>

#include "scenario.hpp"

namespace sceto_examples {

struct StartGoalPair {
  Vec2 start;
  Vec2 goal;
};

// Throws std::runtime_error when no free point turns up in max_draws draws (a workspace the
// obstacles fill), rather than looping for ever.
inline std::vector<StartGoalPair> random_start_goal_pairs(const Scenario& scenario, int count, unsigned seed,
                                                          double min_distance = 0.5, int max_draws = 100000) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> x(scenario.workspace_lower[0], scenario.workspace_upper[0]);
  std::uniform_real_distribution<double> y(scenario.workspace_lower[1], scenario.workspace_upper[1]);
  std::vector<sceto::ObstacleBarrier<2>> barriers;
  for (const auto& obstacle : scenario.obstacles) barriers.push_back(obstacle_barrier(obstacle));
  const auto free_point = [&]() {
    for (int draw = 0; draw < max_draws; ++draw) {
      const Vec2 p{x(rng), y(rng)};
      bool clear = true;
      for (const auto& barrier : barriers) clear = clear && barrier.value(Eigen::Vector2d(p[0], p[1])) > 0.0;
      if (clear) return p;
    }
    throw std::runtime_error("no point outside the buffered obstacles in " + std::to_string(max_draws) + " draws");
  };
  std::vector<StartGoalPair> pairs;
  for (int k = 0; k < count; ++k) {
    StartGoalPair pair{free_point(), free_point()};
    int draws = 0;
    while (std::hypot(pair.goal[0] - pair.start[0], pair.goal[1] - pair.start[1]) < min_distance) {
      if (++draws > max_draws) throw std::runtime_error("no goal far enough from the start");
      pair.goal = free_point();
    }
    pairs.push_back(pair);
  }
  return pairs;
}

}  // namespace sceto_examples
