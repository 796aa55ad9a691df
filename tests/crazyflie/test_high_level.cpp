#include <catch2/catch.hpp>

#include <sceto/crazyflie/high_level.hpp>

#include "bytes.hpp"

namespace cf = sceto::crazyflie;
using sceto_test::Bytes;
using sceto_test::payload_of;

TEST_CASE("takeoff is command 7 on port 8: group mask, height, yaw in radians, use current yaw, duration") {
  const cf::CrtpPacket packet = cf::to_packet(cf::HighLevelTakeoff{0, 0.5f, 0.0f, true, 2.0f});
  CHECK(packet.header() == 0x8C);
  CHECK(payload_of(packet) == Bytes{0x07, 0x00,              // command, group mask
                                    0x00, 0x00, 0x00, 0x3F,  // height 0.5 m
                                    0x00, 0x00, 0x00, 0x00,  // yaw 0 rad
                                    0x01,                    // use the current yaw
                                    0x00, 0x00, 0x00, 0x40}); // 2 s
}

TEST_CASE("land is command 8 with the takeoff's layout") {
  const cf::CrtpPacket packet = cf::to_packet(cf::HighLevelLand{3, 0.0f, 1.0f, false, 0.5f});
  CHECK(packet.header() == 0x8C);
  CHECK(payload_of(packet) ==
        Bytes{0x08, 0x03, 0, 0, 0, 0, 0x00, 0x00, 0x80, 0x3F, 0x00, 0x00, 0x00, 0x00, 0x3F});
}

TEST_CASE("stop is command 3 and a group mask") {
  const cf::CrtpPacket packet = cf::to_packet(cf::HighLevelStop{5});
  CHECK(packet.header() == 0x8C);
  CHECK(payload_of(packet) == Bytes{0x03, 0x05});
}

TEST_CASE("go to is command 12: group mask, relative, linear, x, y, z, yaw in radians, duration") {
  const cf::CrtpPacket packet = cf::to_packet(cf::HighLevelGoTo{0, true, false, 1.0f, -2.0f, 0.5f, 3.14159265f, 4.0f});
  CHECK(packet.header() == 0x8C);
  CHECK(payload_of(packet) == Bytes{0x0C, 0x00, 0x01, 0x00,   // command, group mask, relative, not linear
                                    0x00, 0x00, 0x80, 0x3F,   // x = 1
                                    0x00, 0x00, 0x00, 0xC0,   // y = -2
                                    0x00, 0x00, 0x00, 0x3F,   // z = 0.5
                                    0xDB, 0x0F, 0x49, 0x40,   // yaw = pi as f32, 0x40490FDB
                                    0x00, 0x00, 0x80, 0x40}); // 4 s
}

TEST_CASE("high-level commands read back from their packets, and only from their own") {
  const cf::HighLevelTakeoff takeoff{1, 0.7f, -1.5f, false, 3.0f};
  const cf::HighLevelLand land{2, 0.05f, 0.25f, true, 1.5f};
  const cf::HighLevelGoTo go_to{4, false, true, -1.0f, 2.0f, 0.3f, 0.5f, 6.0f};
  CHECK(cf::HighLevelTakeoff::from_packet(cf::to_packet(takeoff)) == takeoff);
  CHECK(cf::HighLevelLand::from_packet(cf::to_packet(land)) == land);
  CHECK(cf::HighLevelGoTo::from_packet(cf::to_packet(go_to)) == go_to);
  CHECK(cf::HighLevelStop::from_packet(cf::to_packet(cf::HighLevelStop{9})) == cf::HighLevelStop{9});
  CHECK_FALSE(cf::HighLevelLand::from_packet(cf::to_packet(takeoff)).has_value());
  CHECK_FALSE(cf::HighLevelTakeoff::from_packet(cf::to_packet(go_to)).has_value());
}
