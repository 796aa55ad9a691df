#pragma once

// The cascaded PID position controller of gym-pybullet-drones ("DSL" PID), which the SC-ETO
// paper's simulated Crazyflie flew with. The outer loop turns the position error into a desired
// thrust vector (gravity fed forward), hence a collective PWM and a desired attitude with the
// requested yaw; the inner loop turns the attitude error into roll, pitch and yaw torques in PWM
// units, mixed onto the four rotors of the X configuration. The gains default to that
// simulator's (gym-pybullet-drones, DSLPIDControl: position P (0.4, 0.4, 1.25),
// I (0.05, 0.05, 0.05), D (0.2, 0.2, 0.5); attitude P (70000, 70000, 60000), I (0, 0, 500),
// D (20000, 20000, 12000)). Like the original, the attitude loop's derivative acts on the rate
// of the roll, pitch and yaw angles, differenced between control steps, and the target angular
// rates are zero. The target velocity defaults to zero, which makes the position loop lag a
// moving setpoint by about D / P = 0.5 s per m/s of its speed.

#include <algorithm>
#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "crazyflie_parameters.hpp"

namespace sceto_examples {

struct DslPidGains {
  Eigen::Vector3d position_p{0.4, 0.4, 1.25};
  Eigen::Vector3d position_i{0.05, 0.05, 0.05};
  Eigen::Vector3d position_d{0.2, 0.2, 0.5};
  Eigen::Vector3d attitude_p{70000.0, 70000.0, 60000.0};
  Eigen::Vector3d attitude_i{0.0, 0.0, 500.0};
  Eigen::Vector3d attitude_d{20000.0, 20000.0, 12000.0};
  // Anti-windup bounds of the integrators, as in the original.
  Eigen::Vector3d position_integral_limit{2.0, 2.0, 0.15};
  Eigen::Vector3d attitude_integral_limit{1.0, 1.0, 1500.0};
  double torque_limit = 3200.0;  // PWM units
};

// What the controller measures of the drone: world-frame position and velocity, and the
// attitude (body to world).
struct DroneState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Quaterniond attitude = Eigen::Quaterniond::Identity();
};

// Roll, pitch and yaw of R = Rz(yaw) Ry(pitch) Rx(roll).
inline Eigen::Vector3d roll_pitch_yaw(const Eigen::Matrix3d& rotation) {
  return {std::atan2(rotation(2, 1), rotation(2, 2)), std::asin(std::clamp(-rotation(2, 0), -1.0, 1.0)),
          std::atan2(rotation(1, 0), rotation(0, 0))};
}

class DslPidController {
 public:
  explicit DslPidController(const CrazyflieParameters& drone = {}, const DslPidGains& gains = {})
      : drone_(drone), gains_(gains) {}

  void reset() {
    position_integral_.setZero();
    attitude_integral_.setZero();
    last_roll_pitch_yaw_.setZero();
  }

  // Rotor speeds (rpm) for one control period of dt seconds towards target_position, moving
  // at target_velocity, with the given yaw (rad).
  Eigen::Vector4d rotor_rpm(double dt, const DroneState& state, const Eigen::Vector3d& target_position,
                            const Eigen::Vector3d& target_velocity = Eigen::Vector3d::Zero(), double target_yaw = 0.0) {
    const Eigen::Matrix3d rotation = state.attitude.toRotationMatrix();

    // Position loop: a desired thrust vector in the world frame.
    const Eigen::Vector3d position_error = target_position - state.position;
    const Eigen::Vector3d velocity_error = target_velocity - state.velocity;
    position_integral_ = (position_integral_ + position_error * dt)
                             .cwiseMax(-gains_.position_integral_limit)
                             .cwiseMin(gains_.position_integral_limit);
    const Eigen::Vector3d thrust_vector = gains_.position_p.cwiseProduct(position_error) +
                                          gains_.position_i.cwiseProduct(position_integral_) +
                                          gains_.position_d.cwiseProduct(velocity_error) +
                                          Eigen::Vector3d(0.0, 0.0, drone_.weight());
    const double collective = std::max(0.0, thrust_vector.dot(rotation.col(2)));
    const double collective_pwm =
        (std::sqrt(collective / (4.0 * drone_.thrust_coefficient)) - drone_.pwm_to_rpm_offset) /
        drone_.pwm_to_rpm_scale;

    // The attitude that points the body's z axis along the thrust vector with the target yaw.
    Eigen::Matrix3d target_rotation;
    const double thrust_norm = thrust_vector.norm();
    const Eigen::Vector3d z_axis = thrust_norm > 0.0 ? Eigen::Vector3d(thrust_vector / thrust_norm) : Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d heading(std::cos(target_yaw), std::sin(target_yaw), 0.0);
    const Eigen::Vector3d y_axis = z_axis.cross(heading).normalized();
    target_rotation.col(0) = y_axis.cross(z_axis);
    target_rotation.col(1) = y_axis;
    target_rotation.col(2) = z_axis;

    // Attitude loop: the error is the vee of the skew part of target^T R.
    const Eigen::Matrix3d skew = target_rotation.transpose() * rotation - rotation.transpose() * target_rotation;
    const Eigen::Vector3d attitude_error(skew(2, 1), skew(0, 2), skew(1, 0));
    const Eigen::Vector3d angles = roll_pitch_yaw(rotation);
    const Eigen::Vector3d rate_error = -(angles - last_roll_pitch_yaw_) / dt;
    last_roll_pitch_yaw_ = angles;
    attitude_integral_ = (attitude_integral_ - attitude_error * dt)
                             .cwiseMax(-gains_.attitude_integral_limit)
                             .cwiseMin(gains_.attitude_integral_limit);
    const Eigen::Vector3d torque = (-gains_.attitude_p.cwiseProduct(attitude_error) +
                                    gains_.attitude_d.cwiseProduct(rate_error) +
                                    gains_.attitude_i.cwiseProduct(attitude_integral_))
                                       .cwiseMax(-gains_.torque_limit)
                                       .cwiseMin(gains_.torque_limit);

    // Mixer of the X configuration: rotor i's roll and pitch shares follow from its position
    // (a rotor at body y < 0 rolls negative), its yaw share from its spin direction.
    Eigen::Vector4d rpm;
    for (int i = 0; i < 4; ++i) {
      const auto& r = drone_.rotor_positions[static_cast<std::size_t>(i)];
      const double pwm = collective_pwm + 0.5 * std::copysign(1.0, r[1]) * torque.x() -
                         0.5 * std::copysign(1.0, r[0]) * torque.y() +
                         drone_.rotor_yaw_signs[static_cast<std::size_t>(i)] * torque.z();
      rpm(i) = drone_.rpm_of_pwm(std::clamp(pwm, drone_.min_pwm, drone_.max_pwm));
    }
    return rpm;
  }

 private:
  CrazyflieParameters drone_;
  DslPidGains gains_;
  Eigen::Vector3d position_integral_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d attitude_integral_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d last_roll_pitch_yaw_ = Eigen::Vector3d::Zero();
};

}  // namespace sceto_examples
