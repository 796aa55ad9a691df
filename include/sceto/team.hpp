#pragma once

#include <array>
#include <type_traits>

#include <Eigen/Core>

#include <sceto/dynamics.hpp>

namespace sceto {

// N robots of one model planned as one: the state stacks the robots' states (robot r's in
// entries r n .. r n + n - 1) and the control their controls, and each robot moves by its own
// dynamics, so A and B are block diagonal. The count is a compile-time constant, like every
// other size in sceto: a time step's variables, N (n + m) of them (16 for four planar single
// integrators, 32 for eight), then form a fixed-size block, and the solver's banded
// factorisation runs on fixed-size matrices without heap allocation. A program that plans
// teams of several sizes instantiates the sizes it supports.
//
// Everything that looks at positions (the ergodic metric, obstacles, the workspace, pairwise
// separation) reads each robot's position from the first position_dim entries of its state.
template <class Robot, int N>
class Team {
 public:
  static_assert(N >= 1, "a team has at least one robot");
  using RobotModel = Robot;
  static constexpr int robots = N;
  static constexpr int robot_state_dim = Robot::state_dim;
  static constexpr int robot_control_dim = Robot::control_dim;
  static constexpr int state_dim = N * Robot::state_dim;
  static constexpr int control_dim = N * Robot::control_dim;
  static constexpr int position_dim = Robot::position_dim;
  using State = Eigen::Matrix<double, state_dim, 1>;
  using Control = Eigen::Matrix<double, control_dim, 1>;
  using StateJacobian = Eigen::Matrix<double, state_dim, state_dim>;
  using ControlJacobian = Eigen::Matrix<double, state_dim, control_dim>;

  explicit Team(const Robot& robot) : robot_(robot) {}

  const Robot& robot() const { return robot_; }

  // Those of every robot, where the robot's model gives them (see dynamics.hpp).
  template <class R = Robot, class = decltype(R::length_state_entries())>
  static State length_state_entries() {
    return Robot::length_state_entries().replicate(N, 1);
  }
  template <class R = Robot, class = decltype(R::length_control_entries())>
  static Control length_control_entries() {
    return Robot::length_control_entries().replicate(N, 1);
  }

  State step(const State& x, const Control& u) const {
    State next;
    for (int r = 0; r < N; ++r) {
      next.template segment<robot_state_dim>(r * robot_state_dim) =
          robot_.step(x.template segment<robot_state_dim>(r * robot_state_dim),
                      u.template segment<robot_control_dim>(r * robot_control_dim));
    }
    return next;
  }

  State step(const State& x, const Control& u, StateJacobian& A, ControlJacobian& B) const {
    A.setZero();
    B.setZero();
    State next;
    typename Robot::StateJacobian robot_A;
    typename Robot::ControlJacobian robot_B;
    for (int r = 0; r < N; ++r) {
      next.template segment<robot_state_dim>(r * robot_state_dim) =
          robot_.step(x.template segment<robot_state_dim>(r * robot_state_dim),
                      u.template segment<robot_control_dim>(r * robot_control_dim), robot_A, robot_B);
      A.template block<robot_state_dim, robot_state_dim>(r * robot_state_dim, r * robot_state_dim) = robot_A;
      B.template block<robot_state_dim, robot_control_dim>(r * robot_state_dim, r * robot_control_dim) = robot_B;
    }
    return next;
  }

  // The team's state from the robots' states.
  static State stack(const std::array<typename Robot::State, N>& states) {
    State x;
    for (int r = 0; r < N; ++r) x.template segment<robot_state_dim>(r * robot_state_dim) = states[r];
    return x;
  }

 private:
  Robot robot_;
};

// How many robots a model moves (1 for every single-robot model), the model of one of them,
// and where robot r's state begins within the model's state. A model that names a RobotModel
// is taken to move its robots independently, as Team does: the solver assembles its Newton
// matrix with A and B block diagonal by robot.
template <class Model, class = void>
struct RobotsOf {
  static constexpr int count = 1;
  using Robot = Model;
};

template <class Model>
struct RobotsOf<Model, std::void_t<typename Model::RobotModel>> {
  static constexpr int count = Model::robots;
  using Robot = typename Model::RobotModel;
};

template <class Model>
constexpr int robot_count = RobotsOf<Model>::count;

template <class Model>
constexpr int robot_state_offset(int robot) {
  return robot * RobotsOf<Model>::Robot::state_dim;
}

}  // namespace sceto
