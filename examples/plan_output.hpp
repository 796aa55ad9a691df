#pragma once

// The files sceto-plan writes for a plan: the samples as CSV and the solver's and
// certificate's findings as JSON.

#include <algorithm>
#include <cstdio>
#include <string>

#include <sceto/sceto.hpp>

#include "closest_approach.hpp"
#include "json_writer.hpp"
#include "scenario.hpp"
#include "scenario_planner.hpp"
#include "workspace_excursion.hpp"

namespace sceto_examples {

// One row per sample: step, time, the state (x, y, and vx, vy for the double integrator) and
// the control u_t applied from it. The last sample has no control (a plan of T states has T-1
// controls), so its control fields are empty. A team's plan leads with a robot column (0-based)
// and lists robot 0's samples, then robot 1's, and so on.
inline std::string plan_csv(const PlanOutcome& outcome, double dt) {
  const bool team = outcome.robots > 1;
  const bool with_velocity = outcome.robot_state_dim() == 4;
  std::string csv = team ? "robot," : "";
  csv += with_velocity ? "step,t,x,y,vx,vy,ux,uy\n" : "step,t,x,y,ux,uy\n";
  char field[40];
  const auto append = [&](double value) {
    std::snprintf(field, sizeof field, ",%.17g", value);
    csv += field;
  };
  for (int r = 0; r < outcome.robots; ++r) {
    const Eigen::MatrixXd states = outcome.robot_states(r);
    const Eigen::Matrix2Xd controls = outcome.robot_controls(r);
    for (Eigen::Index t = 0; t < states.cols(); ++t) {
      if (team) csv += std::to_string(r) + ',';
      csv += std::to_string(t);
      append(static_cast<double>(t) * dt);
      for (Eigen::Index i = 0; i < states.rows(); ++i) append(states(i, t));
      if (t < controls.cols()) {
        append(controls(0, t));
        append(controls(1, t));
      } else {
        csv += ",,";
      }
      csv += '\n';
    }
  }
  return csv;
}

// One row per report of the solver's progress: the start of each attempt (the steps counted so
// far), then every step, with the time since the solve began and where the iterate stood, for
// convergence plots.
inline std::string convergence_csv(const PlanOutcome& outcome) {
  std::string csv = "attempt,outer,step,elapsed_ms,objective,ergodic_metric,max_violation,stationarity\n";
  char row[200];
  for (const auto& progress : outcome.progress) {
    std::snprintf(row, sizeof row, "%d,%d,%d,%.17g,%.17g,%.17g,%.17g,%.17g\n", progress.attempt, progress.outer_iteration,
                  progress.inner_iterations, progress.elapsed_ms, progress.objective, progress.ergodic_metric,
                  progress.max_violation, progress.stationarity);
    csv += row;
  }
  return csv;
}

// How the solve was asked for, for the summary.
struct PlanRequest {
  std::string scenario_name;
  Scenario scenario;
  sceto::InnerMethod inner = sceto::InnerMethod::second_order;
};

inline const char* to_string(sceto::InnerMethod inner) {
  return inner == sceto::InnerMethod::second_order ? "second-order" : "first-order";
}

namespace detail {

inline void write_entry(JsonWriter& json, const char* key, const sceto::CertificateEntry& entry) {
  json.key(key);
  if (entry.step < 0) {
    json.null();  // nothing to check: no obstacles
    return;
  }
  json.begin_object().key("name").value(entry.name).key("step").value(entry.step).key("value").value(entry.value);
  json.end_object();
}

// One robot's own figures: its E as if it explored alone, its path, and its closest call with
// an obstacle at the samples and along the segments.
inline void write_robot(JsonWriter& json, const PlanOutcome& outcome, int robot, double dt) {
  const Eigen::Matrix2Xd positions = outcome.positions(robot);
  double length = 0.0, fastest = 0.0;
  for (Eigen::Index t = 0; t + 1 < positions.cols(); ++t) {
    const double step = (positions.col(t + 1) - positions.col(t)).norm();
    length += step;
    fastest = std::max(fastest, step / dt);
  }
  const sceto::Certificate& certificate = outcome.certificate;
  const Eigen::Index obstacles = certificate.barrier_values.rows() / outcome.robots;
  json.begin_object();
  json.key("robot").value(robot);
  json.key("ergodic_metric").value(outcome.robot_ergodic_metrics[static_cast<std::size_t>(robot)]);
  json.key("path_length").value(length);
  json.key("max_speed").value(fastest);
  if (obstacles > 0) {
    json.key("min_barrier").value(certificate.barrier_values.middleRows(robot * obstacles, obstacles).minCoeff());
    json.key("min_segment").value(certificate.segment_minima.middleRows(robot * obstacles, obstacles).minCoeff());
  } else {
    json.key("min_barrier").null();
    json.key("min_segment").null();
  }
  json.end_object();
}

}  // namespace detail

inline std::string summary_json(const PlanRequest& request, const PlanOutcome& outcome) {
  const Scenario& scenario = request.scenario;
  const sceto::SolverReport& report = outcome.report;
  const sceto::Certificate& certificate = outcome.certificate;
  JsonWriter json;
  json.begin_object();
  json.key("scenario").value(request.scenario_name);
  json.key("method").value(to_string(scenario.method));
  json.key("gamma").value(scenario.gamma);
  json.key("inner").value(to_string(request.inner));
  json.key("dynamics").value(to_string(scenario.robots.front().dynamics));
  json.key("robots").value(outcome.robots);
  json.key("horizon").value(scenario.horizon);
  json.key("dt").value(scenario.dt);
  json.key("modes_per_axis").value(scenario.modes_per_axis);
  json.key("status").value(sceto::to_string(report.status));
  json.key("reason").value(report.reason);
  json.key("converged").value(outcome.converged());
  json.key("certified").value(outcome.certified());
  json.key("iterations").value(report.inner_iterations);
  json.key("outer_iterations").value(report.outer_iterations);
  json.key("restarts").value(report.restarts);
  json.key("solve_ms").value(report.solve_time_ms);
  json.key("ergodic_metric").value(outcome.ergodic_metric);
  json.key("objective").value(report.objective);
  json.key("max_violation").value(report.max_violation);
  json.key("stationarity").value(report.stationarity);
  json.key("complementarity").value(report.complementarity);
  json.key("objective_scale").value(report.objective_scale);
  json.key("length_scale").value(report.length_scale);
  detail::write_entry(json, "min_barrier", certificate.min_barrier);
  detail::write_entry(json, "min_dcbf_margin", certificate.min_dcbf_margin);
  detail::write_entry(json, "min_segment", certificate.min_segment);
  detail::write_entry(json, "max_dynamics_residual", certificate.max_dynamics_residual);
  detail::write_entry(json, "max_control_violation", certificate.max_control_violation);
  json.key("start_residual").value(certificate.start_residual);
  json.key("goal_residual").value(certificate.goal_residual);
  json.key("workspace_bound").value(scenario.workspace_constraint ? "constraint" : "penalty");
  json.key("max_workspace_excursion");
  const WorkspaceExcursion excursion = farthest_excursion(scenario, outcome);
  if (excursion.step < 0) {
    json.null();  // every sample inside
  } else {
    json.begin_object().key("robot").value(excursion.robot).key("step").value(excursion.step);
    json.key("distance").value(excursion.distance).end_object();
  }
  if (outcome.robots > 1) {
    json.key("separation").value(scenario.separation);
    detail::write_entry(json, "min_separation", certificate.min_separation);
    detail::write_entry(json, "min_separation_margin", certificate.min_separation_margin);
    json.key("closest_approaches").begin_array();
    for (const ClosestApproach& closest : closest_approaches(outcome)) {
      json.begin_object().key("robots").begin_array().value(closest.robot_a).value(closest.robot_b).end_array();
      json.key("distance").value(closest.distance).key("step").value(closest.step).end_object();
    }
    json.end_array();
  }
  json.key("per_robot").begin_array();
  for (int r = 0; r < outcome.robots; ++r) detail::write_robot(json, outcome, r, scenario.dt);
  json.end_array();
  json.key("failures").begin_array();
  for (const auto& failure : certificate.failures) json.value(failure);
  json.end_array();
  json.end_object();
  return json.str();
}

}  // namespace sceto_examples
