#pragma once

// A planning scenario as read from a JSON file (the format is described in
// docs/scenario-format.md): plain data, checked for types and ranges, and for how its parts
// fit together as sceto::Problem::validate() will check them (starts and goals inside the
// workspace, clear of every buffered obstacle, a team's robots the separation apart, every
// obstacle's barrier within sceto::max_obstacle_barrier_value over the workspace), with the
// JSON path of every complaint.

#include <algorithm>
#include <array>
#include <cmath>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <sceto/sceto.hpp>

#include "input_file.hpp"
#include "json_reader.hpp"

namespace sceto_examples {

using Vec2 = std::array<double, 2>;

enum class ObstacleShape { superellipse, disk };

struct ObstacleSpec {
  std::string name;
  ObstacleShape shape = ObstacleShape::superellipse;
  Vec2 centre{};
  Vec2 half_extents{};  // superellipse only
  double theta = 0.0;   // superellipse only, radians counter-clockwise
  double p = 4.0;       // superellipse only
  double radius = 0.0;  // disk only
  double buffer = 0.1;
};

enum class DynamicsKind { single_integrator, double_integrator };

// One robot's model and boundary conditions, kept together so that a list of robots can hold them.
struct RobotSpec {
  DynamicsKind dynamics = DynamicsKind::single_integrator;
  Vec2 start{};
  Vec2 goal{};
  Vec2 start_velocity{};  // double integrator only
  Vec2 goal_velocity{};   // double integrator only
  double control_bound = 6.0;
};

enum class SafetyMethod { sc_eto, eto };

struct GaussianComponentSpec {
  double weight = 1.0;
  Vec2 mean{};
  std::array<Vec2, 2> covariance{};
};

struct TargetSpec {
  bool uniform = true;
  std::vector<GaussianComponentSpec> components;  // when not uniform
};

struct WeightsSpec {
  double ergodic = 5.0;
  double control = 0.1;  // on the mean of u^2 over all control entries and steps
  double workspace_penalty = 1.0;
};

struct Scenario {
  std::string description;
  std::string source;
  Vec2 workspace_lower{};
  Vec2 workspace_upper{};
  // The paper keeps positions in the workspace by a penalty in the cost, which plans may trade
  // against coverage; a constraint keeps every sample inside.
  bool workspace_constraint = false;
  std::vector<ObstacleSpec> obstacles;
  // One robot, or a team: every robot of a team has the same dynamics and control bound.
  std::vector<RobotSpec> robots;
  // Least distance between any two robots' centres, in metres; teams only (0 for one robot).
  double separation = 0.0;
  int horizon = 200;
  double dt = 0.1;
  SafetyMethod method = SafetyMethod::sc_eto;
  double gamma = 0.2;
  int modes_per_axis = 8;
  TargetSpec target;
  WeightsSpec weights;
};

// Modes per axis that the programs are compiled for (each is a CosineBasis<2, K>).
inline const std::vector<int>& supported_modes_per_axis() {
  static const std::vector<int> modes{4, 8, 12, 16};
  return modes;
}

// Team sizes that the programs are compiled for: a Team<Robot, N> of single integrators with
// the default 8 x 8 modes for every N in [2, max_team_size]. Each size instantiates the whole
// solver, so the programs carry the sizes the shipped scenarios and benchmarks use rather than
// every combination of model, modes and N; a library user instantiates any other directly.
constexpr int max_team_size = 4;
constexpr int team_modes_per_axis = 8;

// A horizon beyond this is almost surely a typing mistake, and would take very long to plan.
constexpr int max_horizon = 100000;

inline const char* to_string(SafetyMethod method) { return method == SafetyMethod::sc_eto ? "sc-eto" : "eto"; }

inline const char* to_string(DynamicsKind dynamics) {
  return dynamics == DynamicsKind::single_integrator ? "single_integrator" : "double_integrator";
}

// Throws InputError unless gamma lies in (0, 1], the range of the DCBF rate.
inline void check_gamma(double gamma, const std::string& what) {
  if (!(std::isfinite(gamma) && gamma > 0.0 && gamma <= 1.0)) {
    throw InputError(what + ": gamma must lie in (0, 1], got " + sceto::detail::format_number(gamma));
  }
}

// The obstacle as a problem takes it: the barrier of its shape with its buffer.
inline sceto::ObstacleBarrier<2> obstacle_barrier(const ObstacleSpec& obstacle) {
  const Eigen::Vector2d centre(obstacle.centre[0], obstacle.centre[1]);
  if (obstacle.shape == ObstacleShape::superellipse) {
    return sceto::SuperellipseBarrier<2>(centre, Eigen::Vector2d(obstacle.half_extents[0], obstacle.half_extents[1]),
                                         obstacle.theta, obstacle.p, obstacle.buffer, obstacle.name);
  }
  return sceto::DiskBarrier<2>(centre, obstacle.radius, obstacle.buffer, obstacle.name);
}

namespace detail {

// As the user wrote it: the shortest text that reads back to the same double.
inline std::string format(double value) { return sceto::detail::format_number(value); }

inline Vec2 read_vec2(const JsonValue& value) {
  const auto entries = value.elements(2);
  return {entries[0].number(), entries[1].number()};
}

inline double read_positive(const JsonValue& value) {
  const double x = value.number();
  if (!(x > 0.0)) value.fail("must be positive, got " + format(x));
  return x;
}

inline double read_non_negative(const JsonValue& value) {
  const double x = value.number();
  if (!(x >= 0.0)) value.fail("must be non-negative, got " + format(x));
  return x;
}

inline ObstacleSpec read_obstacle(const JsonValue& value, std::size_t index) {
  value.expect_object({"name", "shape", "centre", "half_extents", "theta", "p", "radius", "buffer"});
  ObstacleSpec obstacle;
  obstacle.name = value.has("name") ? value.at("name").string() : "obstacle_" + std::to_string(index);
  if (obstacle.name.empty()) value.at("name").fail("must not be empty");
  obstacle.shape = value.at("shape").one_of({"superellipse", "disk"}) == "superellipse" ? ObstacleShape::superellipse
                                                                                          : ObstacleShape::disk;
  obstacle.centre = read_vec2(value.at("centre"));
  if (value.has("buffer")) obstacle.buffer = read_non_negative(value.at("buffer"));
  const auto forbid = [&](const char* key, const char* shape) {
    if (value.has(key)) value.at(key).fail(std::string("does not apply to a ") + shape);
  };
  if (obstacle.shape == ObstacleShape::superellipse) {
    forbid("radius", "superellipse");
    const JsonValue extents = value.at("half_extents");
    const auto entries = extents.elements(2);
    for (std::size_t i = 0; i < 2; ++i) obstacle.half_extents[i] = read_positive(entries[i]);
    if (value.has("theta")) obstacle.theta = value.at("theta").number();
    if (value.has("p")) {
      obstacle.p = value.at("p").number();
      if (!(obstacle.p >= 2.0)) value.at("p").fail("must be at least 2, got " + format(obstacle.p));
    }
  } else {
    forbid("half_extents", "disk");
    forbid("theta", "disk");
    forbid("p", "disk");
    obstacle.radius = read_positive(value.at("radius"));
  }
  return obstacle;
}

// What a sceto error says after the name of the function that threw it.
inline std::string reason_of(const std::invalid_argument& error) {
  const std::string message = error.what();
  const std::size_t reason = message.find(": ");
  return reason == std::string::npos ? message : message.substr(reason + 2);
}

inline std::string format_point(const Vec2& p) { return "(" + format(p[0]) + ", " + format(p[1]) + ")"; }

// Every obstacle's barrier at most sceto::max_obstacle_barrier_value over the workspace (h is
// convex, so at the corners); each robot's start and goal inside the workspace and clear of
// every buffered obstacle; in a team the robots' starts (and goals) at least the separation
// apart. robots, obstacles and barriers hold the JSON values the robots and obstacles were read
// from and the obstacles' barriers, in order.
inline void check_fit(const Scenario& scenario, const std::vector<JsonValue>& robots,
                      const std::vector<JsonValue>& obstacles, const std::vector<sceto::ObstacleBarrier<2>>& barriers) {
  const sceto::Workspace<2> workspace(Eigen::Vector2d(scenario.workspace_lower[0], scenario.workspace_lower[1]),
                                      Eigen::Vector2d(scenario.workspace_upper[0], scenario.workspace_upper[1]));
  for (std::size_t i = 0; i < barriers.size(); ++i) {
    for (const double x : {scenario.workspace_lower[0], scenario.workspace_upper[0]}) {
      for (const double y : {scenario.workspace_lower[1], scenario.workspace_upper[1]}) {
        const double h = barriers[i].value(Eigen::Vector2d(x, y));
        if (!(h <= sceto::max_obstacle_barrier_value)) {
          obstacles[i].fail("obstacle '" + scenario.obstacles[i].name + "' lies too far from the workspace: h = " +
                            format(h) + " at its corner " + format_point({x, y}) + ", beyond " +
                            format(sceto::max_obstacle_barrier_value) + "; move it nearer or leave it out");
        }
      }
    }
  }
  for (const char* key : {"start", "goal"}) {
    const bool goal = std::string(key) == "goal";
    for (std::size_t r = 0; r < robots.size(); ++r) {
      const JsonValue value = robots[r].at(key);
      const Vec2& p = goal ? scenario.robots[r].goal : scenario.robots[r].start;
      const Eigen::Vector2d position(p[0], p[1]);
      if (!workspace.contains(position)) {
        value.fail(format_point(p) + " lies outside the workspace [" + format(scenario.workspace_lower[0]) + ", " +
                   format(scenario.workspace_upper[0]) + "] x [" + format(scenario.workspace_lower[1]) + ", " +
                   format(scenario.workspace_upper[1]) + "]");
      }
      for (std::size_t i = 0; i < barriers.size(); ++i) {
        const double h = barriers[i].value(position);
        if (h < 0.0) {
          value.fail(format_point(p) + " lies inside obstacle '" + scenario.obstacles[i].name + "' (" +
                     obstacles[i].path() + ") or its buffer: h = " + format(h) + " < 0");
        }
      }
      for (std::size_t other = 0; other < r; ++other) {
        const Vec2& q = goal ? scenario.robots[other].goal : scenario.robots[other].start;
        const double distance = std::hypot(p[0] - q[0], p[1] - q[1]);
        if (distance < scenario.separation) {
          value.fail(format_point(p) + " lies " + format(distance) + " from " + robots[other].at(key).path() +
                     ", closer than the separation " + format(scenario.separation));
        }
      }
    }
  }
}

inline RobotSpec read_robot(const JsonValue& value) {
  value.expect_object({"dynamics", "start", "goal", "start_velocity", "goal_velocity", "control_bound"});
  RobotSpec robot;
  if (value.has("dynamics")) {
    robot.dynamics = value.at("dynamics").one_of({"single_integrator", "double_integrator"}) == "single_integrator"
                         ? DynamicsKind::single_integrator
                         : DynamicsKind::double_integrator;
  }
  robot.start = read_vec2(value.at("start"));
  robot.goal = read_vec2(value.at("goal"));
  for (const char* key : {"start_velocity", "goal_velocity"}) {
    if (!value.has(key)) continue;
    if (robot.dynamics != DynamicsKind::double_integrator) value.at(key).fail("applies to the double integrator only");
    (std::string(key) == "start_velocity" ? robot.start_velocity : robot.goal_velocity) = read_vec2(value.at(key));
  }
  if (value.has("control_bound")) {
    robot.control_bound = read_positive(value.at("control_bound"));
    if (robot.control_bound > sceto::max_finite_control_bound) {
      value.at("control_bound").fail("must be at most " + format(sceto::max_finite_control_bound) + ", got " +
                                     format(robot.control_bound));
    }
  }
  return robot;
}

inline TargetSpec read_target(const JsonValue& value) {
  value.expect_object({"type", "components"});
  TargetSpec target;
  target.uniform = value.at("type").one_of({"uniform", "gaussian_mixture"}) == "uniform";
  if (target.uniform) {
    if (value.has("components")) value.at("components").fail("does not apply to the uniform measure");
    return target;
  }
  const auto components = value.at("components").elements();
  if (components.empty()) value.at("components").fail("must hold at least one component");
  // Checked as the mixture will take it, so that a covariance it refuses is named by its path.
  sceto::GaussianMixture<2> mixture;
  for (const auto& component : components) {
    component.expect_object({"weight", "mean", "covariance"});
    GaussianComponentSpec spec;
    spec.weight = read_positive(component.at("weight"));
    spec.mean = read_vec2(component.at("mean"));
    const auto rows = component.at("covariance").elements(2);
    spec.covariance = {read_vec2(rows[0]), read_vec2(rows[1])};
    Eigen::Matrix2d covariance;
    covariance << spec.covariance[0][0], spec.covariance[0][1], spec.covariance[1][0], spec.covariance[1][1];
    try {
      mixture.add(spec.weight, Eigen::Vector2d(spec.mean[0], spec.mean[1]), covariance);
    } catch (const std::invalid_argument& error) {
      component.at("covariance").fail(reason_of(error));
    }
    target.components.push_back(spec);
  }
  return target;
}

inline WeightsSpec read_weights(const JsonValue& value, WeightsSpec weights) {
  value.expect_object({"ergodic", "control", "workspace_penalty"});
  const auto read_weight = [](const JsonValue& weight) {
    const double read = read_non_negative(weight);
    if (read > sceto::max_weight) weight.fail("must be at most " + format(sceto::max_weight) + ", got " + format(read));
    return read;
  };
  if (value.has("ergodic")) weights.ergodic = read_weight(value.at("ergodic"));
  if (value.has("control")) weights.control = read_weight(value.at("control"));
  if (value.has("workspace_penalty")) weights.workspace_penalty = read_weight(value.at("workspace_penalty"));
  return weights;
}

}  // namespace detail

// Reads a scenario from JSON text; throws InputError naming what is wrong and where.
inline Scenario parse_scenario(const std::string& text) {
  const nlohmann::json document = parse_json(text);
  const JsonValue root(document, "");
  root.expect_object({"description", "source", "workspace", "obstacles", "robot", "robots", "separation", "horizon",
                      "dt", "safety", "modes_per_axis", "target", "weights"});
  Scenario scenario;
  if (root.has("description")) scenario.description = root.at("description").string();
  if (root.has("source")) scenario.source = root.at("source").string();

  const JsonValue workspace = root.at("workspace");
  workspace.expect_object({"lower", "upper", "bound"});
  scenario.workspace_lower = detail::read_vec2(workspace.at("lower"));
  scenario.workspace_upper = detail::read_vec2(workspace.at("upper"));
  if (workspace.has("bound")) {
    scenario.workspace_constraint = workspace.at("bound").one_of({"penalty", "constraint"}) == "constraint";
  }
  for (int i = 0; i < 2; ++i) {
    if (!(scenario.workspace_upper[i] > scenario.workspace_lower[i])) {
      workspace.fail("upper[" + std::to_string(i) + "] = " + detail::format(scenario.workspace_upper[i]) +
                     " must exceed lower[" + std::to_string(i) + "] = " + detail::format(scenario.workspace_lower[i]));
    }
  }

  std::vector<JsonValue> obstacles;
  std::vector<sceto::ObstacleBarrier<2>> barriers;
  if (root.has("obstacles")) {
    std::set<std::string> names;
    obstacles = root.at("obstacles").elements();
    for (std::size_t i = 0; i < obstacles.size(); ++i) {
      scenario.obstacles.push_back(detail::read_obstacle(obstacles[i], i));
      if (!names.insert(scenario.obstacles.back().name).second) {
        obstacles[i].fail("the name '" + scenario.obstacles.back().name + "' is already taken by another obstacle");
      }
      // Built here as the planner will build it, so that a shape it refuses is named by its path.
      try {
        barriers.push_back(obstacle_barrier(scenario.obstacles.back()));
      } catch (const std::invalid_argument& error) {
        obstacles[i].fail(detail::reason_of(error));
      }
    }
  }

  if (root.has("robot") == root.has("robots")) {
    root.fail(root.has("robot") ? "give either 'robot' or 'robots', not both"
                                : "missing 'robot' (one robot) or 'robots' (a team)");
  }
  std::vector<JsonValue> entries;
  if (root.has("robot")) {
    entries.push_back(root.at("robot"));
    scenario.robots.push_back(detail::read_robot(entries.front()));
  } else {
    const JsonValue robots = root.at("robots");
    entries = robots.elements();
    if (entries.empty()) robots.fail("must hold at least one robot");
    for (std::size_t i = 0; i < entries.size(); ++i) {
      scenario.robots.push_back(detail::read_robot(entries[i]));
      const RobotSpec& first = scenario.robots.front();
      const RobotSpec& robot = scenario.robots.back();
      if (robot.dynamics != first.dynamics) {
        entries[i].fail(std::string("dynamics ") + to_string(robot.dynamics) + " differs from robots[0]'s " +
                        to_string(first.dynamics) + "; a team's robots share one model");
      }
      if (robot.control_bound != first.control_bound) {
        entries[i].fail("control_bound " + detail::format(robot.control_bound) + " differs from robots[0]'s " +
                        detail::format(first.control_bound) + "; a team's robots share one bound");
      }
    }
  }
  const int team_size = static_cast<int>(scenario.robots.size());
  if (root.has("separation")) {
    const JsonValue separation = root.at("separation");
    if (team_size < 2) separation.fail("applies to a team of at least two robots");
    scenario.separation = detail::read_positive(separation);
    const double narrowest = std::min(scenario.workspace_upper[0] - scenario.workspace_lower[0],
                                      scenario.workspace_upper[1] - scenario.workspace_lower[1]);
    const double least = sceto::least_separation(narrowest);
    if (scenario.separation < least) {
      separation.fail("must be at least " + detail::format(least) + ", " + detail::format(sceto::min_separation_fraction) +
                      " of the workspace's narrowest extent, got " + detail::format(scenario.separation));
    }
  } else if (team_size >= 2) {
    root.fail("a team of " + std::to_string(team_size) +
              " robots needs 'separation', the least distance in metres between two robots' centres");
  }
  detail::check_fit(scenario, entries, obstacles, barriers);

  if (root.has("horizon")) {
    const JsonValue horizon = root.at("horizon");
    scenario.horizon = static_cast<int>(horizon.integer_in(2, max_horizon));
  }
  if (root.has("dt")) scenario.dt = detail::read_positive(root.at("dt"));

  if (root.has("safety")) {
    const JsonValue safety = root.at("safety");
    safety.expect_object({"method", "gamma"});
    if (safety.has("method")) {
      scenario.method = safety.at("method").one_of({"sc-eto", "eto"}) == "sc-eto" ? SafetyMethod::sc_eto : SafetyMethod::eto;
    }
    if (safety.has("gamma")) {
      const JsonValue gamma = safety.at("gamma");
      scenario.gamma = gamma.number();
      check_gamma(scenario.gamma, gamma.path());
    }
  }

  if (root.has("modes_per_axis")) {
    const JsonValue modes = root.at("modes_per_axis");
    const long long k = modes.integer();
    const auto& supported = supported_modes_per_axis();
    if (std::find(supported.begin(), supported.end(), k) == supported.end()) {
      std::string list;
      for (int m : supported) list += (list.empty() ? "" : ", ") + std::to_string(m);
      modes.fail("must be one of " + list + ", got " + std::to_string(k));
    }
    scenario.modes_per_axis = static_cast<int>(k);
  }

  if (team_size >= 2) {
    const JsonValue robots = root.at("robots");
    if (team_size > max_team_size) {
      robots.fail("holds " + std::to_string(team_size) + " robots; the programs plan teams of at most " +
                  std::to_string(max_team_size));
    }
    if (scenario.robots.front().dynamics != DynamicsKind::single_integrator) {
      robots.fail("the programs plan teams of single integrators only");
    }
    if (scenario.modes_per_axis != team_modes_per_axis) {
      root.at("modes_per_axis")
          .fail("the programs plan teams with " + std::to_string(team_modes_per_axis) + " modes per axis only, got " +
                std::to_string(scenario.modes_per_axis));
    }
    // The paper weighs the ergodic metric twice as much for a team: 10 E against 5 E for one
    // robot (Lerch, Dong, Abraham, ICRA 2023, and its public code).
    scenario.weights.ergodic = 10.0;
  }

  if (root.has("target")) scenario.target = detail::read_target(root.at("target"));
  if (root.has("weights")) scenario.weights = detail::read_weights(root.at("weights"), scenario.weights);
  return scenario;
}

// The text of a scenario file; throws InputError when it cannot be read or is far larger than
// any scenario (64 MiB holds hundreds of thousands of obstacles).
inline std::string read_text_file(const std::string& path) {
  return read_input_file(path, std::size_t{64} << 20, "a scenario file");
}

}  // namespace sceto_examples
