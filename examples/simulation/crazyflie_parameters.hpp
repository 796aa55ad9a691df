#pragma once

// Physical constants of a Crazyflie 2.x, as gym-pybullet-drones models it (the simulator the
// SC-ETO paper flew its Monte-Carlo study in; Lerch, Dong, Abraham, ICRA 2023). The rotor
// speeds are in revolutions per minute, as in that simulator.

#include <array>
#include <cmath>

namespace sceto_examples {

struct CrazyflieParameters {
  double mass = 0.027;                                     // kg
  std::array<double, 3> inertia{1.4e-5, 1.4e-5, 2.17e-5};  // kg m^2, principal axes
  double arm_length = 0.0397;                              // m, centre to rotor axis
  double propeller_radius = 0.0231;                        // m
  // Rotor positions in the body frame, in the order of the DSL mixer (an X configuration).
  std::array<std::array<double, 2>, 4> rotor_positions{{{0.028, -0.028}, {-0.028, -0.028}, {-0.028, 0.028}, {0.028, 0.028}}};
  // Spin directions: +1 turns the body positive about z (rotors 1 and 3), -1 the other way.
  std::array<double, 4> rotor_yaw_signs{-1.0, 1.0, -1.0, 1.0};
  double thrust_coefficient = 3.16e-10;  // kf: thrust kf * rpm^2 in N
  double torque_coefficient = 7.94e-12;  // km: yaw torque km * rpm^2 in N m
  double gravity = 9.8;                  // m/s^2
  // The firmware's PWM command and its affine map to rotor speed (rpm = scale * pwm + offset).
  double pwm_to_rpm_scale = 0.2685;
  double pwm_to_rpm_offset = 4070.3;
  double min_pwm = 20000.0;
  double max_pwm = 65535.0;

  double weight() const { return mass * gravity; }
  double collision_radius() const { return arm_length + propeller_radius; }
  double rpm_of_pwm(double pwm) const { return pwm_to_rpm_scale * pwm + pwm_to_rpm_offset; }
  double rotor_thrust(double rpm) const { return thrust_coefficient * rpm * rpm; }
  double max_rotor_thrust() const { return rotor_thrust(rpm_of_pwm(max_pwm)); }
  double min_rotor_thrust() const { return rotor_thrust(rpm_of_pwm(min_pwm)); }
  // The speed at which four rotors carry the weight.
  double hover_rpm() const { return std::sqrt(weight() / (4.0 * thrust_coefficient)); }
  double thrust_to_weight() const { return 4.0 * max_rotor_thrust() / weight(); }
};

}  // namespace sceto_examples
