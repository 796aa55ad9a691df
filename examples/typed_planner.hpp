#pragma once

// The planner for one dynamics model and cosine basis, chosen at compile time. Each model's
// instantiations live in their own translation unit (single_integrator_planner.cpp,
// double_integrator_planner.cpp), so that the solver, instantiated for every supported number
// of modes, compiles in parallel.

#include <algorithm>
#include <cmath>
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
      : problem_(make_problem(scenario)), guess_bend_(guess_bend(scenario)) {
    problem_.validate();
  }

  PlanOutcome plan(const sceto::SolverSettings& settings) const override {
    const sceto::PlanResult<Model> result = sceto::solve(problem_, initial_guess(), settings);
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

  // The paper's initial guess is the straight line from start to goal. Where that line runs
  // through an obstacle's centre, every barrier gradient along it points along the line, so
  // nothing pushes the path to either side and the solver stalls (the gamma ablation's start
  // and goal are symmetric about its central square). Such a guess is bent sideways by a half
  // sine whose amplitude is a quarter of the obstacle's smallest buffered half extent.
  static double guess_bend(const Scenario& scenario) {
    const Eigen::Vector2d start = vector(scenario.robot.start), goal = vector(scenario.robot.goal);
    double bend = 0.0;
    if (start == goal) return bend;
    for (const auto& obstacle : scenario.obstacles) {
      const double size = obstacle.buffer + (obstacle.shape == ObstacleShape::disk
                                                 ? obstacle.radius
                                                 : std::min(obstacle.half_extents[0], obstacle.half_extents[1]));
      const Eigen::Vector2d centre = vector(obstacle.centre), line = goal - start;
      const double along = std::clamp((centre - start).dot(line) / line.squaredNorm(), 0.0, 1.0);
      if ((start + along * line - centre).norm() < 0.01 * size) bend = std::max(bend, 0.25 * size);
    }
    return bend;
  }

  sceto::Plan<Model> initial_guess() const {
    sceto::Plan<Model> guess = problem_.straight_line_guess();
    if (guess_bend_ == 0.0) return guess;
    const Eigen::Vector2d line = ProblemType::position(*problem_.goal()) - ProblemType::position(*problem_.start());
    const Eigen::Vector2d side = Eigen::Vector2d(-line.y(), line.x()).normalized();
    const int samples = problem_.horizon();
    const double pi = std::acos(-1.0);
    for (int t = 0; t < samples; ++t) {
      guess.states.col(t).template head<2>() += guess_bend_ * std::sin(pi * t / (samples - 1)) * side;
    }
    return guess;
  }

  ProblemType problem_;
  double guess_bend_;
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
