#include <catch2/catch.hpp>

#include "simulation/dsl_pid_controller.hpp"

using sceto_examples::CrazyflieParameters;
using sceto_examples::DroneState;
using sceto_examples::DslPidController;

namespace {

constexpr double control_period = 1.0 / 48.0;

DroneState at_rest(const Eigen::Vector3d& position) {
  DroneState state;
  state.position = position;
  return state;
}

// Body torques (roll, pitch, yaw) and total thrust the rotor speeds produce.
Eigen::Vector4d wrench(const CrazyflieParameters& drone, const Eigen::Vector4d& rpm) {
  Eigen::Vector4d w = Eigen::Vector4d::Zero();
  for (std::size_t i = 0; i < 4; ++i) {
    const double thrust = drone.rotor_thrust(rpm(static_cast<Eigen::Index>(i)));
    w(0) += drone.rotor_positions[i][1] * thrust;
    w(1) -= drone.rotor_positions[i][0] * thrust;
    w(2) += drone.rotor_yaw_signs[i] * drone.torque_coefficient / drone.thrust_coefficient * thrust;
    w(3) += thrust;
  }
  return w;
}

}  // namespace

TEST_CASE("at its setpoint the controller holds every rotor at the hover speed") {
  const CrazyflieParameters drone;
  DslPidController controller(drone);
  const Eigen::Vector4d rpm = controller.rotor_rpm(control_period, at_rest({1, 2, 0.4}), {1, 2, 0.4});
  for (int i = 0; i < 4; ++i) CHECK(rpm(i) == Approx(drone.hover_rpm()).epsilon(1e-9));
}

TEST_CASE("a setpoint ahead in x pitches the drone towards it, one to the side rolls it") {
  const CrazyflieParameters drone;
  DslPidController ahead(drone), left(drone), above(drone);
  // Pitching about +y tilts the thrust towards +x; rolling about +x tilts it towards -y.
  const Eigen::Vector4d towards_x = wrench(drone, ahead.rotor_rpm(control_period, at_rest({0, 0, 0.4}), {0.3, 0, 0.4}));
  CHECK(towards_x(1) > 0.0);
  CHECK(std::abs(towards_x(0)) < 1e-12);
  const Eigen::Vector4d towards_y = wrench(drone, left.rotor_rpm(control_period, at_rest({0, 0, 0.4}), {0, 0.3, 0.4}));
  CHECK(towards_y(0) < 0.0);
  CHECK(std::abs(towards_y(1)) < 1e-12);
  const Eigen::Vector4d up = wrench(drone, above.rotor_rpm(control_period, at_rest({0, 0, 0.4}), {0, 0, 0.6}));
  CHECK(up(3) > drone.weight());
}

TEST_CASE("a yaw error is met by a restoring yaw torque") {
  const CrazyflieParameters drone;
  DslPidController controller(drone);
  DroneState turned = at_rest({0, 0, 0.4});
  turned.attitude = Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ());
  const Eigen::Vector4d w = wrench(drone, controller.rotor_rpm(control_period, turned, {0, 0, 0.4}));
  CHECK(w(2) < 0.0);
}

TEST_CASE("a target velocity is fed into the position loop") {
  const CrazyflieParameters drone;
  DslPidController still(drone), moving(drone);
  const Eigen::Vector4d without = wrench(drone, still.rotor_rpm(control_period, at_rest({0, 0, 0.4}), {0, 0, 0.4}));
  const Eigen::Vector4d with =
      wrench(drone, moving.rotor_rpm(control_period, at_rest({0, 0, 0.4}), {0, 0, 0.4}, {1.0, 0, 0}));
  CHECK(std::abs(without(1)) < 1e-12);
  CHECK(with(1) > 0.0);
}

TEST_CASE("rotor commands stay within the PWM range however large the error") {
  const CrazyflieParameters drone;
  DslPidController controller(drone);
  const Eigen::Vector4d rpm = controller.rotor_rpm(control_period, at_rest({0, 0, 0.4}), {50, -50, 30});
  for (int i = 0; i < 4; ++i) {
    CHECK(rpm(i) >= drone.rpm_of_pwm(drone.min_pwm) - 1e-9);
    CHECK(rpm(i) <= drone.rpm_of_pwm(drone.max_pwm) + 1e-9);
  }
}

TEST_CASE("roll, pitch and yaw are recovered from a rotation matrix") {
  const Eigen::Matrix3d rotation = (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) *
                                    Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitY()) *
                                    Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()))
                                       .toRotationMatrix();
  const Eigen::Vector3d angles = sceto_examples::roll_pitch_yaw(rotation);
  CHECK(angles(0) == Approx(0.1));
  CHECK(angles(1) == Approx(-0.2));
  CHECK(angles(2) == Approx(0.3));
}
