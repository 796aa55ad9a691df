#pragma once

// The example figures: a plan over its workspace, the trajectories of a gamma sweep, and the
// ergodic metric against gamma. Obstacles are drawn from their parametric form: the true shape
// (half extents) filled, and the buffered zero level set h = 0 (half extents + buffer) outlined.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "closest_approach.hpp"
#include "scenario.hpp"
#include "svg.hpp"

namespace sceto_examples {

// Points of the curve || R^T (x - c) / a ||_p = 1 with a = half extents + grow, from the
// parametrisation z = (sgn(cos s) |cos s|^(2/p), sgn(sin s) |sin s|^(2/p)); a disk is the
// case p = 2 with equal extents.
inline std::vector<Vec2> obstacle_outline(const ObstacleSpec& obstacle, double grow, int samples) {
  const double pi = std::acos(-1.0);
  const bool disk = obstacle.shape == ObstacleShape::disk;
  const double p = disk ? 2.0 : obstacle.p;
  const double a = (disk ? obstacle.radius : obstacle.half_extents[0]) + grow;
  const double b = (disk ? obstacle.radius : obstacle.half_extents[1]) + grow;
  const double c = std::cos(disk ? 0.0 : obstacle.theta), s = std::sin(disk ? 0.0 : obstacle.theta);
  std::vector<Vec2> points;
  for (int i = 0; i < samples; ++i) {
    const double angle = 2.0 * pi * i / samples;
    const double u = a * std::copysign(std::pow(std::abs(std::cos(angle)), 2.0 / p), std::cos(angle));
    const double v = b * std::copysign(std::pow(std::abs(std::sin(angle)), 2.0 / p), std::sin(angle));
    points.push_back({obstacle.centre[0] + c * u - s * v, obstacle.centre[1] + s * u + c * v});
  }
  return points;
}

namespace detail {

inline std::string short_number(double value, const char* format = "%.4g") {
  char text[32];
  std::snprintf(text, sizeof text, format, value);
  return text;
}

inline std::vector<PixelPoint> to_pixels(const PlotFrame& frame, const std::vector<Vec2>& points) {
  std::vector<PixelPoint> pixels;
  for (const auto& p : points) pixels.push_back(frame(p[0], p[1]));
  return pixels;
}

// The workspace drawn to scale (the same pixels per metre on both axes), with a legend column
// of legend_width pixels to its right.
struct WorkspaceLayout {
  SvgDocument svg;
  PlotFrame frame;
  double legend_x;
};

inline WorkspaceLayout workspace_layout(const Scenario& scenario, double legend_width) {
  const double extent_x = scenario.workspace_upper[0] - scenario.workspace_lower[0];
  const double extent_y = scenario.workspace_upper[1] - scenario.workspace_lower[1];
  const double scale = std::min(560.0 / extent_x, 560.0 / extent_y);
  const double left = 75, top = 30, width = scale * extent_x, height = scale * extent_y;
  const PlotFrame frame(scenario.workspace_lower[0], scenario.workspace_upper[0], scenario.workspace_lower[1],
                        scenario.workspace_upper[1], {left, top}, width, height);
  return {SvgDocument(left + width + 30 + legend_width, top + height + 60), frame, left + width + 30};
}

// Enough points for the outline grown by grow to be smooth in frame: one per pixel of its
// bounding box's perimeter, from 12 (a speck) to 360. A fixed 360 made a map of 20 000 small
// obstacles take 7 s to draw.
inline int outline_samples(const PlotFrame& frame, const ObstacleSpec& obstacle, double grow) {
  const bool disk = obstacle.shape == ObstacleShape::disk;
  const double a = (disk ? obstacle.radius : obstacle.half_extents[0]) + grow;
  const double b = (disk ? obstacle.radius : obstacle.half_extents[1]) + grow;
  const double pixels_per_metre = std::max(frame.width() / (frame.x_max() - frame.x_min()),
                                           frame.height() / (frame.y_max() - frame.y_min()));
  const double perimeter = 4.0 * (a + b) * pixels_per_metre;
  return static_cast<int>(std::clamp(std::ceil(perimeter), 12.0, 360.0));
}

inline void draw_obstacles(SvgDocument& svg, const PlotFrame& frame, const std::vector<ObstacleSpec>& obstacles) {
  for (const auto& obstacle : obstacles) {
    svg.polygon(to_pixels(frame, obstacle_outline(obstacle, 0.0, outline_samples(frame, obstacle, 0.0))),
                "fill=\"#8c8c8c\" stroke=\"none\"");
    svg.polygon(
        to_pixels(frame, obstacle_outline(obstacle, obstacle.buffer, outline_samples(frame, obstacle, obstacle.buffer))),
        "fill=\"none\" stroke=\"#c0392b\" stroke-width=\"1.2\" stroke-dasharray=\"5,3\"");
  }
}

inline void draw_start_goal(SvgDocument& svg, const PlotFrame& frame, const RobotSpec& robot,
                            const std::string& colour = "black") {
  svg.circle(frame(robot.start[0], robot.start[1]), 6, "fill=\"white\" stroke=\"" + colour + "\" stroke-width=\"2\"");
  const PixelPoint goal = frame(robot.goal[0], robot.goal[1]);
  svg.rect({goal.x - 6, goal.y - 6}, 12, 12, "fill=\"" + colour + "\" stroke=\"" + colour + "\"");
}

// Distinct colours for the robots of a team (the Okabe-Ito palette, readable with colour
// vision deficiencies), repeating after eight robots.
inline std::string robot_colour(int robot) {
  static const char* const palette[] = {"#0072b2", "#d55e00", "#009e73", "#cc79a7",
                                        "#e69f00", "#56b4e9", "#f0e442", "#000000"};
  return palette[robot % 8];
}

// Swatches for start, goal, obstacle and buffer, from the top y; returns the y below them.
inline double draw_shape_legend(SvgDocument& svg, double x, double y) {
  svg.circle({x + 10, y - 4}, 6, "fill=\"white\" stroke=\"black\" stroke-width=\"2\"");
  svg.text({x + 26, y}, "start");
  y += 22;
  svg.rect({x + 4, y - 10}, 12, 12, "fill=\"black\"");
  svg.text({x + 26, y}, "goal");
  y += 22;
  svg.rect({x + 2, y - 11}, 16, 14, "fill=\"#8c8c8c\"");
  svg.text({x + 26, y}, "obstacle");
  y += 22;
  svg.rect({x + 2, y - 11}, 16, 14, "fill=\"none\" stroke=\"#c0392b\" stroke-width=\"1.2\" stroke-dasharray=\"5,3\"");
  svg.text({x + 26, y}, "buffered boundary h = 0");
  return y + 22;
}

}  // namespace detail

// What the plan figure's legend states about the plan.
struct PlanFigureFacts {
  std::string title;
  double gamma = 0.0;
  bool gamma_applies = true;  // false for the ETO baseline, which has no DCBF
  double ergodic_metric = 0.0;
  bool converged = false;
  std::string status;
  bool certified = false;
};

namespace detail {

// The legend's head: the title, gamma where it applies, the given lines, and the verdict.
// Returns the y below it.
inline double draw_plan_facts(SvgDocument& svg, double x, double y, const PlanFigureFacts& facts,
                              const std::vector<std::string>& lines) {
  svg.text({x, y}, facts.title, "start", 15, "font-weight=\"bold\"");
  y += 24;
  if (facts.gamma_applies) {
    svg.text({x, y}, "\u03b3 = " + short_number(facts.gamma, "%g"));
    y += 20;
  }
  for (const std::string& line : lines) {
    svg.text({x, y}, line);
    y += 20;
  }
  svg.text({x, y}, facts.certified ? "certified" : "NOT certified", "start", 13,
           std::string("font-weight=\"bold\" fill=\"") + (facts.certified ? "#1e8449" : "#c0392b") + "\"");
  y += 20;
  if (!facts.converged) {
    svg.text({x, y}, "not converged (" + facts.status + ")", "start", 13, "font-weight=\"bold\" fill=\"#c0392b\"");
    y += 20;
  }
  return y;
}

}  // namespace detail

// The plan over its workspace, coloured by time, with the legend stating gamma, E and the verdict.
inline std::string plan_figure(const Scenario& scenario, const Eigen::Matrix2Xd& positions,
                               const PlanFigureFacts& facts) {
  auto layout = detail::workspace_layout(scenario, 250);
  SvgDocument& svg = layout.svg;
  const PlotFrame& frame = layout.frame;
  draw_axes(svg, frame, "x (m)", "y (m)");
  detail::draw_obstacles(svg, frame, scenario.obstacles);
  const Eigen::Index samples = positions.cols();
  for (Eigen::Index t = 0; t + 1 < samples; ++t) {
    const double s = samples > 2 ? static_cast<double>(t) / static_cast<double>(samples - 2) : 0.0;
    svg.line(frame(positions(0, t), positions(1, t)), frame(positions(0, t + 1), positions(1, t + 1)),
             "stroke=\"" + colour_ramp(s) + "\" stroke-width=\"2.2\" stroke-linecap=\"round\"");
  }
  detail::draw_start_goal(svg, frame, scenario.robots.front());

  const double x = layout.legend_x;
  double y = frame.top_left().y + 14;
  y = detail::draw_plan_facts(svg, x, y, facts, {"E = " + detail::short_number(facts.ergodic_metric, "%.5g")});
  y += 10;
  y = detail::draw_shape_legend(svg, x, y);

  // The time colour bar, built from the same ramp as the segments.
  const double bar_width = 160, end_time = static_cast<double>(std::max<Eigen::Index>(samples - 1, 0)) * scenario.dt;
  svg.text({x, y}, "time along the plan");
  y += 8;
  const int pieces = 32;
  for (int i = 0; i < pieces; ++i) {
    svg.rect({x + bar_width * i / pieces, y}, bar_width / pieces + 0.5, 12,
             "fill=\"" + colour_ramp((i + 0.5) / pieces) + "\" stroke=\"none\"");
  }
  svg.text({x, y + 28}, "0 s", "start", 12);
  svg.text({x + bar_width, y + 28}, detail::short_number(end_time, "%g") + " s", "end", 12);
  return svg.str();
}

// A team's plan: one colour per robot, each pair's closest approach marked by a line between
// the two robots at that moment, and the legend stating gamma, the separation, E and the verdict.
inline std::string team_plan_figure(const Scenario& scenario, const PlanOutcome& outcome, const PlanFigureFacts& facts) {
  auto layout = detail::workspace_layout(scenario, 270);
  SvgDocument& svg = layout.svg;
  const PlotFrame& frame = layout.frame;
  draw_axes(svg, frame, "x (m)", "y (m)");
  detail::draw_obstacles(svg, frame, scenario.obstacles);
  for (int r = 0; r < outcome.robots; ++r) {
    const Eigen::Matrix2Xd path = outcome.positions(r);
    std::vector<PixelPoint> points;
    for (Eigen::Index t = 0; t < path.cols(); ++t) points.push_back(frame(path(0, t), path(1, t)));
    svg.polyline(points, "stroke=\"" + detail::robot_colour(r) + "\" stroke-width=\"2\" stroke-opacity=\"0.85\"");
  }
  for (int r = 0; r < outcome.robots; ++r) {
    detail::draw_start_goal(svg, frame, scenario.robots[static_cast<std::size_t>(r)], detail::robot_colour(r));
  }
  const std::vector<ClosestApproach> approaches = closest_approaches(outcome);
  for (const ClosestApproach& closest : approaches) {
    const PixelPoint a = frame(closest.position_a.x(), closest.position_a.y());
    const PixelPoint b = frame(closest.position_b.x(), closest.position_b.y());
    svg.line(a, b, "stroke=\"black\" stroke-width=\"1.5\"");
    svg.circle(a, 3, "fill=\"" + detail::robot_colour(closest.robot_a) + "\" stroke=\"black\"");
    svg.circle(b, 3, "fill=\"" + detail::robot_colour(closest.robot_b) + "\" stroke=\"black\"");
  }

  const double x = layout.legend_x;
  double y = frame.top_left().y + 14;
  y = detail::draw_plan_facts(svg, x, y, facts,
                              {"separation " + detail::short_number(scenario.separation, "%g") + " m",
                               "joint E = " + detail::short_number(facts.ergodic_metric, "%.5g")});
  y += 10;
  for (int r = 0; r < outcome.robots; ++r) {
    svg.line({x, y - 4}, {x + 22, y - 4}, "stroke=\"" + detail::robot_colour(r) + "\" stroke-width=\"3\"");
    svg.text({x + 30, y}, "robot " + std::to_string(r) + ", own E = " +
                              detail::short_number(outcome.robot_ergodic_metrics[static_cast<std::size_t>(r)], "%.3g"));
    y += 20;
  }
  y += 6;
  svg.line({x, y - 4}, {x + 22, y - 4}, "stroke=\"black\" stroke-width=\"1.5\"");
  svg.text({x + 30, y}, "closest approach of a pair:");
  y += 20;
  for (const ClosestApproach& closest : approaches) {
    svg.text({x + 30, y}, std::to_string(closest.robot_a) + " and " + std::to_string(closest.robot_b) + ": " +
                              detail::short_number(closest.distance, "%.3f") + " m at " +
                              detail::short_number(closest.step * scenario.dt, "%.1f") + " s", "start", 12);
    y += 18;
  }
  y += 10;
  detail::draw_shape_legend(svg, x, y);
  return svg.str();
}

// One trajectory of a gamma sweep.
struct SweepTrajectory {
  double gamma;
  Eigen::Matrix2Xd positions;
  bool converged;
  bool certified;
};

inline std::string sweep_trajectories_figure(const Scenario& scenario, const std::vector<SweepTrajectory>& runs) {
  auto layout = detail::workspace_layout(scenario, 200);
  SvgDocument& svg = layout.svg;
  const PlotFrame& frame = layout.frame;
  draw_axes(svg, frame, "x (m)", "y (m)");
  detail::draw_obstacles(svg, frame, scenario.obstacles);
  const auto shade = [&](std::size_t i) { return colour_ramp(runs.size() > 1 ? double(i) / double(runs.size() - 1) : 0.0); };
  for (std::size_t i = 0; i < runs.size(); ++i) {
    std::vector<PixelPoint> points;
    for (Eigen::Index t = 0; t < runs[i].positions.cols(); ++t) {
      points.push_back(frame(runs[i].positions(0, t), runs[i].positions(1, t)));
    }
    svg.polyline(points, "stroke=\"" + shade(i) + "\" stroke-width=\"1.8\" stroke-opacity=\"0.9\"" +
                             (runs[i].certified && runs[i].converged ? "" : " stroke-dasharray=\"4,3\""));
  }
  detail::draw_start_goal(svg, frame, scenario.robots.front());

  const double x = layout.legend_x;
  double y = frame.top_left().y + 14;
  svg.text({x, y}, "\u03b3 sweep", "start", 15, "font-weight=\"bold\"");
  y += 24;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    svg.line({x, y - 4}, {x + 22, y - 4}, "stroke=\"" + shade(i) + "\" stroke-width=\"3\"");
    std::string label = "\u03b3 = " + detail::short_number(runs[i].gamma, "%g");
    if (!runs[i].converged) label += ", not converged";
    if (!runs[i].certified) label += ", NOT certified";
    svg.text({x + 30, y}, label);
    y += 20;
  }
  y += 10;
  detail::draw_shape_legend(svg, x, y);
  return svg.str();
}

// One point of the metric plot.
struct SweepMetric {
  double gamma;
  double ergodic_metric;
  bool converged;
  bool certified;
};

inline std::string sweep_metric_figure(const std::vector<SweepMetric>& points, const std::string& title) {
  double highest = 0.0;
  for (const auto& p : points) highest = std::max(highest, p.ergodic_metric);
  if (!(highest > 0.0)) highest = 1.0;
  const double left = 90, top = 40, width = 520, height = 340;
  SvgDocument svg(left + width + 30, top + height + 60);
  const PlotFrame frame(0.0, 1.05, 0.0, 1.1 * highest, {left, top}, width, height);
  draw_axes(svg, frame, "\u03b3 (DCBF rate)", "ergodic metric E");
  svg.text({left + 0.5 * width, 24}, title, "middle", 15, "font-weight=\"bold\"");
  std::vector<PixelPoint> line;
  for (const auto& p : points) line.push_back(frame(p.gamma, p.ergodic_metric));
  svg.polyline(line, "stroke=\"#2c3e50\" stroke-width=\"2\"");
  bool any_failed = false;
  for (const auto& p : points) {
    const bool good = p.converged && p.certified;
    any_failed = any_failed || !good;
    svg.circle(frame(p.gamma, p.ergodic_metric), 4.5,
               good ? "fill=\"#2c3e50\"" : "fill=\"white\" stroke=\"#c0392b\" stroke-width=\"2\"");
  }
  if (any_failed) {
    svg.circle({left + 16, top + 16}, 4.5, "fill=\"white\" stroke=\"#c0392b\" stroke-width=\"2\"");
    svg.text({left + 28, top + 20}, "not converged or NOT certified");
  }
  return svg.str();
}

}  // namespace sceto_examples
