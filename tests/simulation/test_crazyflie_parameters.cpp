#include <catch2/catch.hpp>

#include "simulation/crazyflie_parameters.hpp"

using sceto_examples::CrazyflieParameters;

TEST_CASE("the Crazyflie's derived quantities follow from its constants") {
  const CrazyflieParameters drone;
  CHECK(drone.weight() == Approx(0.027 * 9.8));
  CHECK(drone.collision_radius() == Approx(0.0397 + 0.0231));
  // Four rotors at the hover speed carry the weight: 4 kf rpm^2 = m g.
  CHECK(4.0 * drone.rotor_thrust(drone.hover_rpm()) == Approx(drone.weight()).epsilon(1e-12));
  CHECK(drone.hover_rpm() == Approx(std::sqrt(0.027 * 9.8 / (4 * 3.16e-10))));
  // Full PWM gives 0.2685 * 65535 + 4070.3 rpm, a thrust-to-weight ratio of 2.25 (to 1 %).
  CHECK(drone.rpm_of_pwm(65535) == Approx(0.2685 * 65535 + 4070.3));
  CHECK(drone.thrust_to_weight() == Approx(2.25).epsilon(0.01));
  CHECK(drone.min_rotor_thrust() < drone.rotor_thrust(drone.hover_rpm()));
}

TEST_CASE("the rotors sit on the diagonals with alternating spin") {
  const CrazyflieParameters drone;
  double yaw_sum = 0.0;
  for (std::size_t i = 0; i < 4; ++i) {
    CHECK(std::abs(drone.rotor_positions[i][0]) == Approx(0.028));
    CHECK(std::abs(drone.rotor_positions[i][1]) == Approx(0.028));
    CHECK(std::abs(drone.rotor_yaw_signs[i]) == 1.0);
    CHECK(drone.rotor_yaw_signs[i] == -drone.rotor_yaw_signs[(i + 1) % 4]);
    yaw_sum += drone.rotor_yaw_signs[i];
  }
  CHECK(yaw_sum == 0.0);
}
