#include <vector>

#include <catch2/catch.hpp>

#include <sceto/crazyflie/setpoints.hpp>
#include <sceto/crazyflie/syslink.hpp>

#include "bytes.hpp"

namespace cf = sceto::crazyflie;
using sceto_test::Bytes;
using Kind = cf::SyslinkStreamEvent::Kind;

namespace {

std::vector<cf::SyslinkStreamEvent> decode(const Bytes& stream) {
  cf::SyslinkStreamDecoder decoder;
  std::vector<cf::SyslinkStreamEvent> events;
  decoder.feed(stream.data(), stream.size(), events);
  decoder.finish(events);
  return events;
}

}  // namespace

TEST_CASE("a stop setpoint in a syslink frame, checksum worked out by hand") {
  // Over 00 02 7C 00: c0 = 00, 02, 7E, 7E; c1 = 00, 02, 80, FE.
  CHECK(cf::syslink_frame(cf::to_packet(cf::StopSetpoint{})) == Bytes{0xBC, 0xCF, 0x00, 0x02, 0x7C, 0x00, 0x7E, 0xFE});
}

TEST_CASE("notify-setpoint-stop in a syslink frame, checksum worked out by hand") {
  // Over 00 06 7D 00 00 00 00 00: c0 = 00, 06, 83 then stays 83; c1 = 00, 06, 89, 0C, 8F, 12, 95, 18.
  CHECK(cf::syslink_frame(cf::to_packet(cf::NotifySetpointStop{})) ==
        Bytes{0xBC, 0xCF, 0x00, 0x06, 0x7D, 0x00, 0x00, 0x00, 0x00, 0x00, 0x83, 0x18});
}

TEST_CASE("every packet kind survives a round trip through syslink frames") {
  const auto packets = sceto_test::every_kind_of_packet();
  Bytes stream;
  std::vector<std::size_t> offsets;
  for (const auto& packet : packets) {
    offsets.push_back(stream.size());
    const Bytes frame = cf::syslink_frame(packet);
    stream.insert(stream.end(), frame.begin(), frame.end());
  }
  cf::SyslinkStreamDecoder decoder;
  std::vector<cf::SyslinkStreamEvent> events;
  for (const std::uint8_t byte : stream) decoder.feed(&byte, 1, events);
  decoder.finish(events);
  REQUIRE(events.size() == packets.size());
  for (std::size_t i = 0; i < packets.size(); ++i) {
    REQUIRE(events[i].kind == Kind::packet);
    CHECK(events[i].offset == offsets[i]);
    CHECK(events[i].packet == packets[i]);
  }
}

TEST_CASE("the syslink decoder reports a corrupted checksum with the frame's offset and goes on") {
  Bytes bad = cf::syslink_frame(cf::to_packet(cf::PositionSetpoint{0.1f, 0.2f, 0.4f, 0.0f}));
  bad[bad.size() - 2] ^= 0x10;
  const Bytes good = cf::syslink_frame(cf::to_packet(cf::StopSetpoint{}));
  Bytes stream = good;
  stream.insert(stream.end(), bad.begin(), bad.end());
  stream.insert(stream.end(), good.begin(), good.end());
  const auto events = decode(stream);
  REQUIRE(events.size() == 3);
  CHECK(events[0].kind == Kind::packet);
  CHECK(events[1].kind == Kind::error);
  CHECK(events[1].offset == good.size());
  CHECK_THAT(events[1].error, Catch::Contains("bad checksum"));
  CHECK(events[2].kind == Kind::packet);
  CHECK(events[2].offset == good.size() + bad.size());
}

TEST_CASE("the syslink decoder reports a frame cut short, wherever it is cut") {
  const Bytes frame = cf::syslink_frame(cf::to_packet(cf::HoverSetpoint{0, 0, 0, 0.4f}));
  for (std::size_t cut = 1; cut < frame.size(); ++cut) {
    const auto events = decode(Bytes(frame.begin(), frame.begin() + static_cast<std::ptrdiff_t>(cut)));
    REQUIRE(events.size() == 1);
    CHECK(events[0].kind == Kind::error);
    CHECK(events[0].offset == 0);
    CHECK_THAT(events[0].error, Catch::StartsWith("truncated frame"));
  }
}

TEST_CASE("the syslink decoder reports stray bytes, a lone 0xBC, other frame types and impossible lengths") {
  // 0x55 stray; BC not followed by CF; a type 0x01 frame (checksum over 01 01 05: c0 = 01 02 07, c1 = 01 03 0A);
  // a length of 32.
  const auto events = decode(Bytes{0x55, 0xBC, 0x12, 0xBC, 0xCF, 0x01, 0x01, 0x05, 0x07, 0x0A, 0xBC, 0xCF, 0x00, 0x20});
  REQUIRE(events.size() == 4);
  CHECK(events[0].offset == 0);
  CHECK_THAT(events[0].error, Catch::Contains("0x55 outside a frame"));
  CHECK(events[1].offset == 1);
  CHECK_THAT(events[1].error, Catch::Contains("0xBC not followed by 0xCF"));
  CHECK(events[2].offset == 3);
  CHECK_THAT(events[2].error, Catch::Contains("frame type 0x01 is not CRTP"));
  CHECK(events[3].offset == 10);
  CHECK_THAT(events[3].error, Catch::Contains("frame length 32 exceeds 31"));
}
