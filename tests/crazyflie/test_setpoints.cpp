#include <catch2/catch.hpp>

#include <sceto/crazyflie/setpoints.hpp>

#include "bytes.hpp"

namespace cf = sceto::crazyflie;
using sceto_test::Bytes;
using sceto_test::payload_of;

TEST_CASE("a position setpoint is type 7 and four f32 on port 7 channel 0, yaw in degrees") {
  const cf::CrtpPacket packet = cf::to_packet(cf::PositionSetpoint{1.0f, -2.0f, 0.5f, 90.0f});
  CHECK(packet.header() == 0x7C);
  CHECK(packet.payload_size() == 17);
  CHECK(payload_of(packet) == Bytes{0x07,                     //
                                    0x00, 0x00, 0x80, 0x3F,   // x = 1
                                    0x00, 0x00, 0x00, 0xC0,   // y = -2
                                    0x00, 0x00, 0x00, 0x3F,   // z = 0.5
                                    0x00, 0x00, 0xB4, 0x42}); // yaw = 90 degrees
}

TEST_CASE("a hover setpoint is type 10: vx, vy, yaw rate, then the height") {
  const cf::CrtpPacket packet = cf::to_packet(cf::HoverSetpoint{0.0f, 0.0f, 0.0f, 0.4f});
  CHECK(packet.header() == 0x7C);
  CHECK(payload_of(packet) == Bytes{0x0A, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0xCD, 0xCC, 0xCC, 0x3E});
}

TEST_CASE("a world-frame velocity setpoint is type 8: vx, vy, vz, yaw rate") {
  const cf::CrtpPacket packet = cf::to_packet(cf::VelocityWorldSetpoint{1.0f, 0.0f, -2.0f, 0.5f});
  CHECK(packet.header() == 0x7C);
  CHECK(payload_of(packet) ==
        Bytes{0x08, 0x00, 0x00, 0x80, 0x3F, 0, 0, 0, 0, 0x00, 0x00, 0x00, 0xC0, 0x00, 0x00, 0x00, 0x3F});
}

TEST_CASE("a stop setpoint is the type byte 0 alone") {
  const cf::CrtpPacket packet = cf::to_packet(cf::StopSetpoint{});
  CHECK(packet.header() == 0x7C);
  CHECK(payload_of(packet) == Bytes{0x00});
}

TEST_CASE("notify-setpoint-stop is meta command 0 on channel 1 with a u32 in milliseconds") {
  const cf::CrtpPacket packet = cf::to_packet(cf::NotifySetpointStop{0x01020304});
  CHECK(packet.header() == 0x7D);
  CHECK(payload_of(packet) == Bytes{0x00, 0x04, 0x03, 0x02, 0x01});
  CHECK(payload_of(cf::to_packet(cf::NotifySetpointStop{})) == Bytes{0, 0, 0, 0, 0});
}

TEST_CASE("setpoints read back from their packets, and only from their own") {
  const cf::PositionSetpoint position{0.1f, 3.4f, 0.4f, -45.0f};
  const cf::HoverSetpoint hover{0.5f, -0.5f, 10.0f, 0.3f};
  const cf::VelocityWorldSetpoint velocity{0.2f, 0.3f, 0.4f, 5.0f};
  const cf::NotifySetpointStop notify{1234};
  CHECK(cf::PositionSetpoint::from_packet(cf::to_packet(position)) == position);
  CHECK(cf::HoverSetpoint::from_packet(cf::to_packet(hover)) == hover);
  CHECK(cf::VelocityWorldSetpoint::from_packet(cf::to_packet(velocity)) == velocity);
  CHECK(cf::NotifySetpointStop::from_packet(cf::to_packet(notify)) == notify);
  CHECK(cf::StopSetpoint::from_packet(cf::to_packet(cf::StopSetpoint{})).has_value());

  CHECK_FALSE(cf::HoverSetpoint::from_packet(cf::to_packet(position)).has_value());
  CHECK_FALSE(cf::PositionSetpoint::from_packet(cf::to_packet(velocity)).has_value());
  CHECK_FALSE(cf::StopSetpoint::from_packet(cf::to_packet(notify)).has_value());
  CHECK_FALSE(cf::NotifySetpointStop::from_packet(cf::to_packet(cf::StopSetpoint{})).has_value());
  const auto bytes = position.payload();
  CHECK_FALSE(cf::PositionSetpoint::from_packet(cf::CrtpPacket(7, 0, bytes.data(), 16)).has_value());
  CHECK_FALSE(cf::PositionSetpoint::from_packet(cf::CrtpPacket(8, 0, bytes)).has_value());
}
