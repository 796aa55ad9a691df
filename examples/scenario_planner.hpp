#pragma once

// Plans and certifies a Scenario behind one run-time interface, although sceto's problem types
// fix the dynamics model and the number of cosine modes per axis at compile time.

#include <memory>

#include <Eigen/Core>

#include <sceto/sceto.hpp>

#include "scenario.hpp"

namespace sceto_examples {

// A finished plan with its solver report and independent certificate, in run-time sizes.
struct PlanOutcome {
  sceto::SolverReport report;
  Eigen::MatrixXd states;    // state_dim x T; the first two rows are the position
  Eigen::MatrixXd controls;  // 2 x (T-1)
  double ergodic_metric = 0.0;
  sceto::Certificate certificate;

  bool converged() const { return report.status == sceto::SolverStatus::converged; }
  bool certified() const { return certificate.certified; }
  Eigen::Matrix2Xd positions() const { return states.topRows<2>(); }
};

class ScenarioPlanner {
 public:
  virtual ~ScenarioPlanner() = default;
  virtual PlanOutcome plan(const sceto::SolverSettings& settings) const = 0;
};

// Builds and validates the scenario's problem with the model and basis it names. Throws
// InputError, or std::invalid_argument from sceto (start or goal outside the workspace or
// inside an obstacle, for example).
std::unique_ptr<ScenarioPlanner> make_planner(const Scenario& scenario);

}  // namespace sceto_examples
