#pragma once

// The planner for one dynamics model and cosine basis, chosen at compile time. Each model's
// instantiations live in their own translation unit (single_integrator_planner.cpp,
// double_integrator_planner.cpp), so that the solver, instantiated for every supported number
// of modes, compiles in parallel.

#include <memory>
#include <string>

#include <Eigen/Core>

#include <sceto/sceto.hpp>

#include "scenario.hpp"
#include "scenario_planner.hpp"

namespace sceto_examples::planner_detail {


inline Eigen::Vector2d vector(const Vec2& v) { return {v[0], v[1]}; }

template <class Model>
typename Model::State robot_state(const Vec2& position, const Vec2& velocity) {
  typename Model::State x;
  if constexpr (Model::state_dim == 2) {
    x << position[0], position[1];
    (void)velocity;
  } else {
    x << position[0], position[1], velocity[0], velocity[1];
  }
  return x;
}

template <class Basis>
sceto::TargetMeasure<Basis> target_measure(const TargetSpec& target, const sceto::Workspace<2>& workspace) {
  if (target.uniform) return sceto::TargetMeasure<Basis>::uniform();
  sceto::GaussianMixture<2> mixture;
  for (const auto& component : target.components) {
    Eigen::Matrix2d covariance;
    covariance << component.covariance[0][0], component.covariance[0][1], component.covariance[1][0],
        component.covariance[1][1];
    mixture.add(component.weight, vector(component.mean), covariance);
  }
  return sceto::TargetMeasure<Basis>::gaussian_mixture(mixture, workspace);
}

template <class Model, class Basis>
class TypedPlanner final : public ScenarioPlanner {
 public:
  using ProblemType = sceto::Problem<Model, Basis>;

  explicit TypedPlanner(const Scenario& scenario)
      : problem_(make_problem(scenario)) {
    problem_.validate();
  }

  PlanOutcome plan(const sceto::SolverSettings& settings) const override {
    const sceto::PlanResult<Model> result = sceto::solve(problem_, settings);
    PlanOutcome outcome;
    outcome.report = result.report;
    outcome.states = result.plan.states;
    outcome.controls = result.plan.controls;
    outcome.ergodic_metric = result.ergodic_metric;
    outcome.certificate = sceto::certify(problem_, result.plan);
    return outcome;
  }

 private:
  static ProblemType make_problem(const Scenario& scenario) {
    const sceto::Workspace<2> workspace(vector(scenario.workspace_lower), vector(scenario.workspace_upper));
    ProblemType problem(Model(scenario.dt), workspace, target_measure<Basis>(scenario.target, workspace),
                        scenario.horizon);
    const RobotSpec& robot = scenario.robot;
    problem.set_start(robot_state<Model>(robot.start, robot.start_velocity))
        .set_goal(robot_state<Model>(robot.goal, robot.goal_velocity))
        .set_control_bound(robot.control_bound)
        .set_safety(scenario.method == SafetyMethod::sc_eto ? sceto::SafetyConstraint::dcbf
                                                            : sceto::SafetyConstraint::distance,
                    scenario.gamma);
    for (const auto& obstacle : scenario.obstacles) {
      if (obstacle.shape == ObstacleShape::superellipse) {
        problem.add_obstacle(sceto::SuperellipseBarrier<2>(vector(obstacle.centre), vector(obstacle.half_extents),
                                                           obstacle.theta, obstacle.p, obstacle.buffer, obstacle.name));
      } else {
        problem.add_obstacle(
            sceto::DiskBarrier<2>(vector(obstacle.centre), obstacle.radius, obstacle.buffer, obstacle.name));
      }
    }
    typename ProblemType::Weights weights;
    weights.ergodic = scenario.weights.ergodic;
    weights.control = ProblemType::ControlWeight::Identity() * (scenario.weights.control / Model::control_dim);
    weights.workspace_penalty = scenario.weights.workspace_penalty;
    problem.set_weights(weights);
    return problem;
  }

  ProblemType problem_;
};

template <class Model>
std::unique_ptr<ScenarioPlanner> planner_for_model(const Scenario& scenario) {
  switch (scenario.modes_per_axis) {
    case 4: return std::make_unique<TypedPlanner<Model, sceto::CosineBasis<2, 4>>>(scenario);
    case 8: return std::make_unique<TypedPlanner<Model, sceto::CosineBasis<2, 8>>>(scenario);
    case 12: return std::make_unique<TypedPlanner<Model, sceto::CosineBasis<2, 12>>>(scenario);
    case 16: return std::make_unique<TypedPlanner<Model, sceto::CosineBasis<2, 16>>>(scenario);
    default: throw InputError("modes_per_axis: " + std::to_string(scenario.modes_per_axis) + " is not supported");
  }
}

std::unique_ptr<ScenarioPlanner> make_single_integrator_planner(const Scenario& scenario);
std::unique_ptr<ScenarioPlanner> make_double_integrator_planner(const Scenario& scenario);

}  // namespace sceto_examples::planner_detail
