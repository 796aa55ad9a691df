#include <catch2/catch.hpp>

#include "simulation/flight_simulator.hpp"

using sceto_examples::FlightSimulator;
using sceto_examples::ObstacleSpec;

namespace {

ObstacleSpec box(const std::string& name, double x, double y, double half) {
  ObstacleSpec obstacle;
  obstacle.name = name;
  obstacle.centre = {x, y};
  obstacle.half_extents = {half, half};
  obstacle.p = 4.0;
  return obstacle;
}

Eigen::Matrix3Xd points(std::initializer_list<Eigen::Vector3d> list) {
  Eigen::Matrix3Xd m(3, static_cast<Eigen::Index>(list.size()));
  Eigen::Index i = 0;
  for (const auto& p : list) m.col(i++) = p;
  return m;
}

}  // namespace

TEST_CASE("the compiled model has the Crazyflie's mass and hovers at the hover speed") {
  const FlightSimulator simulator({-2, -2}, {2, 2}, {});
  CHECK(simulator.model_mass() == Approx(0.027).epsilon(1e-12));
  const double hover = simulator.drone().hover_rpm();
  CHECK(hover == Approx(14468).epsilon(1e-3));
  CHECK(std::abs(simulator.vertical_acceleration_at(hover)) < 1e-9);
  CHECK(simulator.vertical_acceleration_at(1.1 * hover) == Approx(9.8 * (1.21 - 1.0)).epsilon(1e-6));
}

TEST_CASE("hovering at 0.4 m for 5 s stays within 1 cm") {
  const FlightSimulator simulator({-2, -2}, {2, 2}, {});
  const auto flight = simulator.fly(points({{0.5, -0.5, 0.4}}), 0.1, 5.0);
  REQUIRE_FALSE(flight.collision);
  CHECK(flight.duration == Approx(5.0));
  double deviation = 0.0;
  for (Eigen::Index i = 0; i < flight.positions.cols(); ++i) {
    deviation = std::max(deviation, (flight.positions.col(i) - Eigen::Vector3d(0.5, -0.5, 0.4)).norm());
  }
  CHECK(deviation < 0.01);
}

TEST_CASE("a 0.5 m step settles within the documented time and overshoot") {
  // Measured with the DSL gains at 48 Hz: within 5 cm of the target from 0.69 s on, with the
  // peak, 6.6 % over, at 1.9 s. The position integrator, wound up during the step, decays
  // slowly (P / I = 8 s) and holds an offset of 2 to 3 cm for several seconds.
  const FlightSimulator simulator({-2, -2}, {2, 2}, {});
  const Eigen::Vector3d target(0.5, 0.0, 0.4);
  const auto flight = simulator.fly(points({{0, 0, 0.4}, target}), 1e-3, 6.0);
  REQUIRE_FALSE(flight.collision);
  double peak = 0.0, settled_after = 0.0;
  for (Eigen::Index i = 0; i < flight.positions.cols(); ++i) {
    peak = std::max(peak, flight.positions(0, i));
    if ((flight.positions.col(i) - target).norm() > 0.05) settled_after = flight.times[static_cast<std::size_t>(i)];
  }
  const double overshoot = (peak - 0.5) / 0.5;
  INFO("overshoot " << 100 * overshoot << " %, settled within 5 cm after " << settled_after << " s");
  CHECK(overshoot > 0.0);
  CHECK(overshoot < 0.10);
  CHECK(settled_after < 1.2);
  CHECK((flight.positions.rightCols<1>() - target).norm() < 0.05);
}

TEST_CASE("flying into an obstacle is a collision with it, found by MuJoCo and by the clearance") {
  const FlightSimulator simulator({-2, -2}, {2, 2}, {box("wall", 1.0, 0.0, 0.2)});
  const auto flight = simulator.fly(points({{0, 0, 0.4}, {1.0, 0, 0.4}}), 1e-3, 6.0);
  REQUIRE(flight.collision);
  CHECK_FALSE(flight.left_workspace);
  CHECK(flight.collision_with == "wall");
  // Contact begins where the sphere meets the face at x = 0.8: the centre 0.0628 m before it.
  CHECK(flight.collision_position.x() == Approx(0.8 - 0.0628).margin(0.01));
  CHECK(flight.min_clearance < 0.0);
  CHECK(flight.min_clearance > -0.01);
  CHECK(flight.closest_obstacle == "wall");
  CHECK(flight.duration < 6.0);
}

TEST_CASE("passing beside an obstacle keeps the clearance its geometry gives") {
  const FlightSimulator simulator({-2, -2}, {2, 2}, {box("post", 0.5, 0.4, 0.1)});
  const auto flight = simulator.fly(points({{0, 0, 0.4}, {1.0, 0, 0.4}}), 1e-3, 6.0);
  CHECK_FALSE(flight.collision);
  // The path runs along y = 0 (up to the controller's few millimetres), 0.3 m from the face.
  CHECK(flight.min_clearance == Approx(0.3 - 0.0628).margin(0.01));
  REQUIRE(flight.min_clearance_per_obstacle.size() == 1);
}

TEST_CASE("leaving the workspace ends the flight as a collision") {
  const FlightSimulator simulator({-1, -1}, {1, 1}, {});
  const auto flight = simulator.fly(points({{0, 0, 0.4}, {2.0, 0, 0.4}}), 1e-3, 6.0);
  REQUIRE(flight.collision);
  CHECK(flight.left_workspace);
  CHECK(flight.collision_with == "workspace boundary");
  CHECK(flight.collision_position.x() == Approx(1.0).margin(0.05));
}

TEST_CASE("a moving setpoint lags by about D / P seconds per m/s without velocity feed-forward") {
  Eigen::Matrix2Xd line(2, 60);
  for (Eigen::Index i = 0; i < line.cols(); ++i) line.col(i) << 0.05 * static_cast<double>(i), 0.0;  // 0.5 m/s
  sceto_examples::FlightSettings settings;
  const FlightSimulator positions_only({-5, -5}, {5, 5}, {}, {}, settings);
  settings.velocity_feedforward = true;
  const FlightSimulator with_velocity({-5, -5}, {5, 5}, {}, {}, settings);
  const auto lagging = positions_only.fly_plan(line, 0.1);
  const auto tracking = with_velocity.fly_plan(line, 0.1);
  CHECK(lagging.max_tracking_error == Approx(0.5 * 0.5).margin(0.02));
  CHECK(tracking.max_tracking_error < 0.5 * lagging.max_tracking_error);
}

TEST_CASE("a plan flown k times slower holds each sample k times as long and lags less") {
  Eigen::Matrix2Xd line(2, 60);
  for (Eigen::Index i = 0; i < line.cols(); ++i) line.col(i) << 0.05 * static_cast<double>(i), 0.0;  // 0.5 m/s
  sceto_examples::FlightSettings settings;
  settings.velocity_feedforward = true;  // without the hold's offset, the lag alone
  const FlightSimulator as_planned({-5, -5}, {5, 5}, {}, {}, settings);
  settings.time_scale = 4.0;
  const FlightSimulator slowed({-5, -5}, {5, 5}, {}, {}, settings);
  const auto fast = as_planned.fly_plan(line, 0.1);
  const auto slow = slowed.fly_plan(line, 0.1);
  CHECK(fast.duration == Approx(59 * 0.1 + settings.hold_time).margin(1e-9));
  CHECK(slow.duration == Approx(59 * 0.4 + settings.hold_time).margin(1e-9));
  CHECK(slow.positions.col(slow.positions.cols() - 1).x() == Approx(line(0, 59)).margin(0.01));
  CHECK(slow.max_tracking_error < 0.5 * fast.max_tracking_error);
  settings.time_scale = 0.5;
  CHECK_THROWS_WITH(FlightSimulator({-5, -5}, {5, 5}, {}, {}, settings),
                    Catch::Matchers::Equals("the time scale must lie in [1, 100], got 0.5"));
}
