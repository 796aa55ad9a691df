#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include <sceto/crazyflie/packet_description.hpp>

#include "bytes.hpp"

namespace cf = sceto::crazyflie;

TEST_CASE("every packet kind is described by its port, channel, type and values") {
  const auto packets = sceto_test::every_kind_of_packet();
  const std::vector<std::string> expected = {
      "port 7 ch 0  stop",
      "port 7 ch 0  position x=1 y=-2 z=0.5 yaw=90",
      "port 7 ch 0  velocity-world vx=0.25 vy=-0.5 vz=0.125 yawrate=30",
      "port 7 ch 0  hover vx=0 vy=0 yawrate=0 z=0.4",
      "port 7 ch 1  notify-setpoint-stop remain_valid_ms=250",
      "port 8 ch 0  takeoff group_mask=0 height=0.5 yaw=0 use_current_yaw=1 duration=2",
      "port 8 ch 0  land group_mask=3 height=0 yaw=1.5 use_current_yaw=0 duration=2.5",
      "port 8 ch 0  high-level-stop group_mask=1",
      "port 8 ch 0  go-to group_mask=0 relative=1 linear=0 x=1 y=-2 z=0.5 yaw=3.1415927 duration=4"};
  REQUIRE(packets.size() == expected.size());
  for (std::size_t i = 0; i < packets.size(); ++i) CHECK(cf::to_string(cf::describe(packets[i])) == expected[i]);
}

TEST_CASE("a description holds the values as numbers") {
  const auto d = cf::describe(cf::to_packet(cf::PositionSetpoint{0.1f, 2.0f, 0.4f, 0.0f}));
  CHECK(d.port == 7);
  CHECK(d.channel == 0);
  CHECK(d.type == std::optional<std::uint8_t>(7));
  CHECK(d.kind == "position");
  CHECK(d.values == std::vector<cf::PacketValue>{{"x", 0.1f}, {"y", 2.0f}, {"z", 0.4f}, {"yaw", 0.0f}});
}

TEST_CASE("an unknown packet is described by its bytes") {
  const std::uint8_t bytes[3] = {0x07, 0xAB, 0x01};  // type 7 but not the 17 bytes of a position
  const auto d = cf::describe(cf::CrtpPacket(7, 0, bytes, 3));
  CHECK(d.kind == "unknown");
  CHECK(cf::to_string(d) == "port 7 ch 0  unknown, 3 bytes: 07 ab 01");
  CHECK(cf::to_string(cf::describe(cf::CrtpPacket(15, 3, bytes, 0))) == "port 15 ch 3  unknown, 0 bytes");
}
