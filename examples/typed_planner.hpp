#pragma once

// The planner for one dynamics model (a robot's, or a Team of them) and cosine basis, chosen at
// compile time. Each model's instantiations live in their own translation unit
// (single_integrator_planner.cpp, double_integrator_planner.cpp, team_planner.cpp), so that
// the solver, instantiated for every supported number of modes or robots, compiles in parallel.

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
  using Robot = typename sceto::RobotsOf<Model>::Robot;
  static constexpr int robots = sceto::robot_count<Model>;

  explicit TypedPlanner(const Scenario& scenario)
      : problem_(make_problem(scenario)) {
    problem_.validate();
  }

  using ScenarioPlanner::plan;

  PlanOutcome plan(const sceto::SolverSettings& settings, const StopConditions& stop) const override {
    PlanOutcome outcome;
    sceto::Solver<Model, Basis> solver(problem_, settings);
    solver.set_progress_callback([&outcome, &stop](const sceto::SolverProgress& progress) {
      outcome.progress.push_back(progress);
      return progress.elapsed_ms <= 1e3 * stop.time_limit_s && !(stop.interrupted && *stop.interrupted);
    });
    const sceto::PlanResult<Model> result = solver.solve();
    outcome.report = result.report;
    outcome.robots = robots;
    outcome.states = result.plan.states;
    outcome.controls = result.plan.controls;
    outcome.ergodic_metric = result.ergodic_metric;
    for (int r = 0; r < robots; ++r) {
      outcome.robot_ergodic_metrics.push_back(problem_.metric().value(
          result.plan.states.template middleRows<Robot::position_dim>(sceto::robot_state_offset<Model>(r))));
    }
    outcome.certificate = sceto::certify(problem_, result.plan);
    return outcome;
  }

 private:
  static Model make_model(double dt) {
    if constexpr (robots > 1) {
      return Model(Robot(dt));
    } else {
      return Model(dt);
    }
  }

  // The model's state with every robot at its start (or goal).
  static typename Model::State boundary_state(const Scenario& scenario, bool goal) {
    typename Model::State x;
    for (int r = 0; r < robots; ++r) {
      const RobotSpec& robot = scenario.robots[static_cast<std::size_t>(r)];
      x.template segment<Robot::state_dim>(sceto::robot_state_offset<Model>(r)) =
          goal ? robot_state<Robot>(robot.goal, robot.goal_velocity) : robot_state<Robot>(robot.start, robot.start_velocity);
    }
    return x;
  }

  static ProblemType make_problem(const Scenario& scenario) {
    if (scenario.robots.size() != static_cast<std::size_t>(robots)) {
      throw InputError("the scenario has " + std::to_string(scenario.robots.size()) + " robots, the planner " +
                       std::to_string(robots));
    }
    const sceto::Workspace<2> workspace(vector(scenario.workspace_lower), vector(scenario.workspace_upper));
    ProblemType problem(make_model(scenario.dt), workspace, target_measure<Basis>(scenario.target, workspace),
                        scenario.horizon);
    problem.set_start(boundary_state(scenario, false))
        .set_goal(boundary_state(scenario, true))
        .set_control_bound(scenario.robots.front().control_bound)
        .set_safety(scenario.method == SafetyMethod::sc_eto ? sceto::SafetyConstraint::dcbf
                                                            : sceto::SafetyConstraint::distance,
                    scenario.gamma);
    if constexpr (robots > 1) problem.set_separation(scenario.separation);
    for (const auto& obstacle : scenario.obstacles) problem.add_obstacle(obstacle_barrier(obstacle));
    typename ProblemType::Weights weights;
    weights.ergodic = scenario.weights.ergodic;
    weights.control = ProblemType::ControlWeight::Identity() * (scenario.weights.control / Model::control_dim);
    weights.workspace_penalty = scenario.weights.workspace_penalty;
    problem.set_weights(weights);
    problem.set_workspace_bound(scenario.workspace_constraint ? sceto::WorkspaceBound::constraint
                                                              : sceto::WorkspaceBound::penalty);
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
std::unique_ptr<ScenarioPlanner> make_team_planner(const Scenario& scenario);

}  // namespace sceto_examples::planner_detail
