#pragma once

// Plans and certifies a Scenario behind one run-time interface, although sceto's problem types
// fix the dynamics model and the number of cosine modes per axis at compile time.

#include <csignal>
#include <limits>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include <sceto/sceto.hpp>

#include "scenario.hpp"

namespace sceto_examples {

// A finished plan with its solver report and independent certificate, in run-time sizes. A
// team's states stack the robots' (robot r's in rows r n .. r n + n - 1, its position first),
// and so do its controls.
struct PlanOutcome {
  sceto::SolverReport report;
  int robots = 1;
  Eigen::MatrixXd states;    // (robots n) x T
  Eigen::MatrixXd controls;  // (robots 2) x (T-1)
  double ergodic_metric = 0.0;  // of the robots' averaged coefficients, for a team
  std::vector<double> robot_ergodic_metrics;  // each robot's own E, as if it explored alone
  sceto::Certificate certificate;
  std::vector<sceto::SolverProgress> progress;  // the solve's start and every step, in order

  bool converged() const { return report.status == sceto::SolverStatus::converged; }
  bool certified() const { return certificate.certified; }
  Eigen::Index robot_state_dim() const { return states.rows() / robots; }
  Eigen::Matrix2Xd positions(int robot = 0) const { return states.middleRows<2>(robot * robot_state_dim()); }
  Eigen::MatrixXd robot_states(int robot) const {
    return states.middleRows(robot * robot_state_dim(), robot_state_dim());
  }
  Eigen::Matrix2Xd robot_controls(int robot) const { return controls.middleRows<2>(2 * robot); }
};

// When a solve stops early (SolverStatus::stopped, with the point reached), checked after each
// of its steps.
struct StopConditions {
  double time_limit_s = std::numeric_limits<double>::infinity();
  // Nonzero once a signal handler has asked the solve to stop; none when null.
  const volatile std::sig_atomic_t* interrupted = nullptr;
};

class ScenarioPlanner {
 public:
  virtual ~ScenarioPlanner() = default;
  virtual PlanOutcome plan(const sceto::SolverSettings& settings, const StopConditions& stop) const = 0;
  PlanOutcome plan(const sceto::SolverSettings& settings) const { return plan(settings, StopConditions{}); }
};

// Builds and validates the scenario's problem with the model and basis it names. Throws
// InputError, or std::invalid_argument from sceto for what parse_scenario() has not checked
// already (a Scenario built in code rather than read).
std::unique_ptr<ScenarioPlanner> make_planner(const Scenario& scenario);

}  // namespace sceto_examples
