#pragma once

#include <type_traits>
#include <utility>

#include <Eigen/Core>

#include <sceto/team.hpp>

namespace sceto::detail {

// The path a robot's position takes within a step t: (1 - tau) p_t + tau p_{t+1} - tau (1 - tau)
// bow for tau in [0, 1]. Models with step_bow(u) (the double integrator, whose constant
// acceleration flies a parabola) bow by what it returns, which is linear in their control;
// models without it move along the chord, with no bow.
template <class Robot, class = void>
struct bows_within_step : std::false_type {};

template <class Robot>
struct bows_within_step<Robot, std::void_t<decltype(std::declval<const Robot&>().step_bow(
                                   std::declval<const typename Robot::Control&>()))>> : std::true_type {};

// The robot model of Model: itself, or a team's robot.
template <class Model>
const typename RobotsOf<Model>::Robot& robot_model(const Model& model) {
  if constexpr (std::is_same_v<typename RobotsOf<Model>::Robot, Model>) {
    return model;
  } else {
    return model.robot();
  }
}

// Robot r's bow over the step under the model's control u, zero for models that move along
// chords.
template <class Model>
Eigen::Matrix<double, Model::position_dim, 1> robot_step_bow(const Model& model, const typename Model::Control& u,
                                                              int robot) {
  using Robot = typename RobotsOf<Model>::Robot;
  if constexpr (bows_within_step<Robot>::value) {
    const typename Robot::Control robot_control = u.template segment<Robot::control_dim>(robot * Robot::control_dim);
    return robot_model(model).step_bow(robot_control);
  } else {
    static_cast<void>(model);
    static_cast<void>(u);
    static_cast<void>(robot);
    return Eigen::Matrix<double, Model::position_dim, 1>::Zero();
  }
}

// d bow / d u of a bowing robot model, column by column from unit controls (the bow is linear
// in the control).
template <class Robot>
Eigen::Matrix<double, Robot::position_dim, Robot::control_dim> step_bow_jacobian(const Robot& robot) {
  Eigen::Matrix<double, Robot::position_dim, Robot::control_dim> jacobian;
  for (int i = 0; i < Robot::control_dim; ++i) {
    jacobian.col(i) = robot.step_bow(Robot::Control::Unit(i));
  }
  return jacobian;
}

}  // namespace sceto::detail
