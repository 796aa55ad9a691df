#pragma once

// The Monte-Carlo tracking study's records and what is written of them: results.csv (a row per
// trial and method), summary.json (counts and rates per method), table.md (the paper's table
// beside ours) and flights.svg (every flown path per method, collisions marked).

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "figures.hpp"
#include "json_writer.hpp"
#include "plan_output.hpp"
#include "random_pairs.hpp"
#include "scenario.hpp"
#include "scenario_planner.hpp"
#include "simulation/flight_simulator.hpp"
#include "svg.hpp"

namespace sceto_examples {

// One plan of one trial, and its flight.
struct TrialRecord {
  int trial = 0;
  SafetyMethod method = SafetyMethod::sc_eto;
  StartGoalPair pair;
  bool converged = false;
  bool certified = false;
  double min_segment = 0.0;   // the certificate's smallest h along a segment between samples
  bool segments_clear = false;  // every segment outside the buffered obstacles, within the certificate's tolerance
  // What perfect tracking would keep: the plan's own clearance from the obstacle solids for the
  // drone's sphere along its segments, and how far the plan goes outside the workspace (the
  // paper's workspace term is a penalty, so a plan may): the distance of its farthest sample
  // from the box, as sceto-plan's summary reports it. A plan leaves the workspace when it goes
  // farther out than the solver's feasibility tolerance, which applies to positions scaled to
  // the unit box.
  double plan_clearance = 0.0;
  double plan_workspace_excursion = 0.0;
  bool plan_leaves_workspace = false;
  // The plan's speed between samples, mean and largest (m/s): how fast the drone must follow.
  double plan_mean_speed = 0.0;
  double plan_max_speed = 0.0;
  double min_barrier = 0.0;   // its smallest h at a sample
  int iterations = 0;
  double solve_ms = 0.0;
  double ergodic_metric = 0.0;
  FlightRecord flight;
};

// The paper's success rates (its Fig. 6 table: 50 pairs in gym-pybullet-drones).
inline double paper_success_rate(SafetyMethod method) { return method == SafetyMethod::sc_eto ? 1.0 : 0.38; }

struct MethodTally {
  int trials = 0;
  int converged = 0;
  int certified = 0;
  int collision_free = 0;
  int segments_leave_safe_set = 0;  // plans whose straight segments enter a buffered obstacle
  int plan_collision_free = 0;      // plans that would fly collision-free if tracked perfectly
  int plan_workspace_exits = 0;     // plans that themselves leave the workspace
  int obstacle_collisions = 0;
  int workspace_exits = 0;
  double median_min_clearance = 0.0;
  double median_max_tracking_error = 0.0;
  double median_solve_ms = 0.0;
  double median_plan_mean_speed = 0.0;
  double success_rate() const { return trials > 0 ? static_cast<double>(collision_free) / trials : 0.0; }
};

namespace detail {

inline double median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

}  // namespace detail

inline MethodTally tally(const std::vector<TrialRecord>& records, SafetyMethod method) {
  MethodTally t;
  std::vector<double> clearance, tracking, solve, speed;
  for (const auto& r : records) {
    if (r.method != method) continue;
    ++t.trials;
    t.converged += r.converged;
    t.certified += r.certified;
    t.collision_free += !r.flight.collision;
    t.segments_leave_safe_set += !r.segments_clear;
    t.plan_collision_free += r.plan_clearance >= 0.0 && !r.plan_leaves_workspace;
    t.plan_workspace_exits += r.plan_leaves_workspace;
    t.obstacle_collisions += r.flight.collision && !r.flight.left_workspace;
    t.workspace_exits += r.flight.left_workspace;
    clearance.push_back(r.flight.min_clearance);
    tracking.push_back(r.flight.max_tracking_error);
    solve.push_back(r.solve_ms);
    speed.push_back(r.plan_mean_speed);
  }
  t.median_min_clearance = detail::median(clearance);
  t.median_max_tracking_error = detail::median(tracking);
  t.median_solve_ms = detail::median(solve);
  t.median_plan_mean_speed = detail::median(speed);
  return t;
}

inline std::string results_csv(const std::vector<TrialRecord>& records) {
  std::string csv =
      "trial,method,start_x,start_y,goal_x,goal_y,converged,certified,collision,collision_with,min_clearance,"
      "max_tracking_error,solve_ms,iterations,ergodic_metric,min_segment_barrier,plan_clearance,plan_workspace_excursion,"
      "plan_leaves_workspace,plan_mean_speed,plan_max_speed\n";
  for (const auto& r : records) {
    char line[512];
    std::snprintf(line, sizeof line, "%d,%s,%.17g,%.17g,%.17g,%.17g,%s,%s,%s,%s,%.17g,%.17g,%.17g,%d,%.17g,%.17g,%.17g,%.17g,%s,%.17g,%.17g\n",
                  r.trial, to_string(r.method), r.pair.start[0], r.pair.start[1], r.pair.goal[0], r.pair.goal[1],
                  r.converged ? "true" : "false", r.certified ? "true" : "false", r.flight.collision ? "true" : "false",
                  r.flight.collision_with.c_str(), r.flight.min_clearance, r.flight.max_tracking_error, r.solve_ms,
                  r.iterations, r.ergodic_metric, r.min_segment, r.plan_clearance, r.plan_workspace_excursion,
                  r.plan_leaves_workspace ? "true" : "false", r.plan_mean_speed, r.plan_max_speed);
    csv += line;
  }
  return csv;
}

// What the summary records of how the study was run.
struct StudySettings {
  int trials = 50;
  unsigned seed = 10;
  double gamma = 0.2;
  double altitude = 0.4;
  bool velocity_feedforward = false;
  sceto::InnerMethod inner = sceto::InnerMethod::second_order;
  double time_scale = 1.0;
  bool workspace_constraint = false;
  double wall_time_s = 0.0;
};

inline std::string summary_json(const std::vector<TrialRecord>& records, const StudySettings& settings) {
  JsonWriter json;
  json.begin_object();
  json.key("trials").value(settings.trials);
  json.key("seed").value(static_cast<double>(settings.seed));
  json.key("gamma").value(settings.gamma);
  json.key("altitude").value(settings.altitude);
  json.key("velocity_feedforward").value(settings.velocity_feedforward);
  json.key("inner").value(to_string(settings.inner));
  json.key("time_scale").value(settings.time_scale);
  json.key("workspace_bound").value(settings.workspace_constraint ? "constraint" : "penalty");
  json.key("wall_time_s").value(settings.wall_time_s);
  for (SafetyMethod method : {SafetyMethod::sc_eto, SafetyMethod::eto}) {
    const MethodTally t = tally(records, method);
    json.key(to_string(method)).begin_object();
    json.key("trials").value(t.trials);
    json.key("converged").value(t.converged);
    json.key("certified").value(t.certified);
    json.key("collision_free").value(t.collision_free);
    json.key("success_rate").value(t.success_rate());
    json.key("paper_success_rate").value(paper_success_rate(method));
    json.key("segments_leave_safe_set").value(t.segments_leave_safe_set);
    json.key("plan_collision_free").value(t.plan_collision_free);
    json.key("plan_workspace_exits").value(t.plan_workspace_exits);
    json.key("obstacle_collisions").value(t.obstacle_collisions);
    json.key("workspace_exits").value(t.workspace_exits);
    json.key("median_min_clearance").value(t.median_min_clearance);
    json.key("median_max_tracking_error").value(t.median_max_tracking_error);
    json.key("median_solve_ms").value(t.median_solve_ms);
    json.key("median_plan_mean_speed").value(t.median_plan_mean_speed);
    json.end_object();
  }
  json.end_object();
  return json.str();
}

inline std::string table_markdown(const std::vector<TrialRecord>& records, const StudySettings& settings) {
  char text[1024];
  std::snprintf(text, sizeof text,
                "# Monte-Carlo tracking study: collision-free flights\n\n"
                "%d random start/goal pairs in the cluttered lab (seed %u, gamma = %g), planned with the %s inner solver, "
                "each plan flown at %g m by a "
                "simulated Crazyflie (MuJoCo) with the DSL PID controller at 10 Hz setpoints%s",
                settings.trials, settings.seed, settings.gamma, to_string(settings.inner), settings.altitude,
                settings.velocity_feedforward ? " carrying the plan's velocity" : " (positions only)");
  std::string table = text;
  if (settings.time_scale != 1.0) {
    std::snprintf(text, sizeof text, ", slowed down %g times (each setpoint held %g times as long)", settings.time_scale,
                  settings.time_scale);
    table += text;
  }
  if (settings.workspace_constraint) table += ", with the workspace a constraint of the plans";
  table += ". Success = no collision (a contact with an obstacle, or leaving the workspace).\n\n";
  table +=
      "| method | paper (gym-pybullet-drones, 50 pairs) | ours, flown | collisions: obstacle / workspace | "
      "plan flown perfectly: collision-free | plan leaves the workspace | converged | certified | "
      "segments enter a buffered obstacle | median min clearance (m) | median max tracking error (m) | "
      "median solve (ms) |\n"
      "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (SafetyMethod method : {SafetyMethod::sc_eto, SafetyMethod::eto}) {
    const MethodTally t = tally(records, method);
    std::snprintf(text, sizeof text,
                  "| %s | %.0f %% | %.0f %% (%d/%d) | %d / %d | %d/%d | %d/%d | %d/%d | %d/%d | %d/%d | %.3f | %.3f | %.0f |\n",
                  method == SafetyMethod::sc_eto ? "SC-ETO" : "ETO with distance constraints",
                  100.0 * paper_success_rate(method), 100.0 * t.success_rate(), t.collision_free, t.trials,
                  t.obstacle_collisions, t.workspace_exits, t.plan_collision_free, t.trials, t.plan_workspace_exits,
                  t.trials, t.converged, t.trials,
                  t.certified, t.trials, t.segments_leave_safe_set, t.trials, t.median_min_clearance,
                  t.median_max_tracking_error, t.median_solve_ms);
    table += text;
  }
  return table;
}

// Two panels, SC-ETO and ETO, each with every flown path over the obstacles; a collision is a
// red cross where it happened.
inline std::string flights_figure(const Scenario& scenario, const std::vector<TrialRecord>& records) {
  const double extent_x = scenario.workspace_upper[0] - scenario.workspace_lower[0];
  const double extent_y = scenario.workspace_upper[1] - scenario.workspace_lower[1];
  const double scale = std::min(480.0 / extent_x, 480.0 / extent_y);
  const double width = scale * extent_x, height = scale * extent_y, left = 70, top = 60, gap = 90;
  SvgDocument svg(left + 2 * width + gap + 30, top + height + 90);
  const SafetyMethod methods[2] = {SafetyMethod::sc_eto, SafetyMethod::eto};
  for (int panel = 0; panel < 2; ++panel) {
    const SafetyMethod method = methods[panel];
    const PlotFrame frame(scenario.workspace_lower[0], scenario.workspace_upper[0], scenario.workspace_lower[1],
                          scenario.workspace_upper[1], {left + panel * (width + gap), top}, width, height);
    draw_axes(svg, frame, "x (m)", "y (m)");
    detail::draw_obstacles(svg, frame, scenario.obstacles);
    const MethodTally t = tally(records, method);
    char title[160];
    std::snprintf(title, sizeof title, "%s: %d/%d collision-free", method == SafetyMethod::sc_eto ? "SC-ETO" : "ETO (distance)",
                  t.collision_free, t.trials);
    svg.text({frame.top_left().x + width / 2, top - 22}, title, "middle", 15, "font-weight=\"bold\"");
    int drawn = 0;
    for (const auto& r : records) {
      if (r.method != method) continue;
      const double shade = t.trials > 1 ? static_cast<double>(drawn++) / (t.trials - 1) : 0.0;
      std::vector<PixelPoint> points;
      for (Eigen::Index i = 0; i < r.flight.positions.cols(); ++i) {
        points.push_back(frame(r.flight.positions(0, i), r.flight.positions(1, i)));
      }
      svg.polyline(points, "stroke=\"" + colour_ramp(shade) + "\" stroke-width=\"1.1\" stroke-opacity=\"0.75\"");
      const PixelPoint start = frame(r.pair.start[0], r.pair.start[1]);
      svg.circle(start, 2.5, "fill=\"white\" stroke=\"black\" stroke-width=\"1\"");
      if (r.flight.collision) {
        const PixelPoint at = frame(r.flight.collision_position.x(), r.flight.collision_position.y());
        const std::string style = "stroke=\"#e00000\" stroke-width=\"2.5\"";
        svg.line({at.x - 6, at.y - 6}, {at.x + 6, at.y + 6}, style);
        svg.line({at.x - 6, at.y + 6}, {at.x + 6, at.y - 6}, style);
      }
    }
  }
  const double legend_y = top + height + 62;
  svg.circle({left + 6, legend_y - 4}, 3, "fill=\"white\" stroke=\"black\" stroke-width=\"1\"");
  svg.text({left + 16, legend_y}, "start", "start", 12);
  const std::string cross = "stroke=\"#e00000\" stroke-width=\"2.5\"";
  svg.line({left + 70, legend_y - 10}, {left + 82, legend_y + 2}, cross);
  svg.line({left + 70, legend_y + 2}, {left + 82, legend_y - 10}, cross);
  svg.text({left + 90, legend_y}, "collision (contact with an obstacle, or the workspace left)", "start", 12);
  svg.text({left + 460, legend_y}, "grey: obstacle; dashed: buffered boundary h = 0; one colour per trial", "start", 12);
  return svg.str();
}

}  // namespace sceto_examples
