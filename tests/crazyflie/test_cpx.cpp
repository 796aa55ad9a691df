#include <cstdint>
#include <stdexcept>
#include <vector>

#include <catch2/catch.hpp>

#include <sceto/crazyflie/cpx.hpp>
#include <sceto/crazyflie/setpoints.hpp>

#include "bytes.hpp"

namespace cf = sceto::crazyflie;
using sceto_test::Bytes;
using Kind = cf::CpxStreamEvent::Kind;

namespace {

std::vector<cf::CpxStreamEvent> decode(const Bytes& stream) {
  cf::CpxStreamDecoder decoder;
  std::vector<cf::CpxStreamEvent> events;
  decoder.feed(stream.data(), stream.size(), events);
  decoder.finish(events);
  return events;
}

}  // namespace

TEST_CASE("the CPX header of a CRTP packet from the host to the flight controller is 0x19 0x03") {
  // destination STM32 (1) | source HOST (3) << 3 = 0x19; function CRTP (3), version 0.
  CHECK(sceto_test::bytes_of(cf::cpx_packet_from_crtp(cf::to_packet(cf::StopSetpoint{})).header().bytes()) ==
        Bytes{0x19, 0x03});
  CHECK(sceto_test::bytes_of(cf::CpxHeader{2, 4, true, 2, 1}.bytes()) == Bytes{0x62, 0x42});
  CHECK(cf::CpxHeader::from_bytes(0x62, 0x42) == cf::CpxHeader{2, 4, true, 2, 1});
}

TEST_CASE("a position setpoint in a CPX frame, checksum worked out by hand") {
  const Bytes frame = cf::cpx_frame(cf::cpx_packet_from_crtp(cf::to_packet(cf::PositionSetpoint{1.0f, -2.0f, 0.5f, 90.0f})));
  // XOR of FF 14 19 03 7C 07 80 3F C0 3F B4 42 (the zero bytes change nothing):
  // FF^14=EB ^19=F2 ^03=F1 ^7C=8D ^07=8A ^80=0A ^3F=35 ^C0=F5 ^3F=CA ^B4=7E ^42=3C.
  CHECK(frame == Bytes{0xFF, 0x14, 0x19, 0x03, 0x7C, 0x07, 0x00, 0x00, 0x80, 0x3F, 0x00, 0x00, 0x00,
                       0xC0, 0x00, 0x00, 0x00, 0x3F, 0x00, 0x00, 0xB4, 0x42, 0x3C});
}

TEST_CASE("the two bring-up SYSTEM packets, checksums worked out by hand") {
  // FF^04=FB ^19=E2 ^01=E3 ^21=C2 ^01=C3; with 0x20 in place of 0x21: C2.
  CHECK(cf::cpx_frame(cf::cpx_route_crtp_to_link()) == Bytes{0xFF, 0x04, 0x19, 0x01, 0x21, 0x01, 0xC3});
  CHECK(cf::cpx_frame(cf::cpx_client_connected()) == Bytes{0xFF, 0x04, 0x19, 0x01, 0x20, 0x01, 0xC2});
  CHECK(sceto_test::bytes_of(cf::cpx_clear_to_send) == Bytes{0xFF, 0x00});
}

TEST_CASE("CPX data of run-time size is limited to 98 bytes after the header") {
  const std::vector<std::uint8_t> data(99, 0);
  CHECK(cf::cpx_frame(cf::CpxPacket(cf::CpxHeader{}, data.data(), 98)).size() == 103);
  CHECK_THROWS_AS(cf::CpxPacket(cf::CpxHeader{}, data.data(), 99), std::length_error);
  CHECK_THROWS_AS((cf::CpxHeader{8, 3, false, 3, 0}.bytes()), std::invalid_argument);
}

TEST_CASE("every packet kind survives a round trip through CPX frames") {
  const auto packets = sceto_test::every_kind_of_packet();
  Bytes stream(cf::cpx_clear_to_send.begin(), cf::cpx_clear_to_send.end());
  std::vector<std::size_t> offsets;
  for (const auto& packet : packets) {
    offsets.push_back(stream.size());
    const Bytes frame = cf::cpx_frame(cf::cpx_packet_from_crtp(packet));
    stream.insert(stream.end(), frame.begin(), frame.end());
  }
  const Bytes system = cf::cpx_frame(cf::cpx_route_crtp_to_link());
  stream.insert(stream.end(), system.begin(), system.end());

  // Fed one byte at a time, as a serial port may deliver them.
  cf::CpxStreamDecoder decoder;
  std::vector<cf::CpxStreamEvent> events;
  for (const std::uint8_t byte : stream) decoder.feed(&byte, 1, events);
  decoder.finish(events);
  REQUIRE(events.size() == packets.size() + 2);
  CHECK(events[0].kind == Kind::clear_to_send);
  CHECK(events[0].offset == 0);
  for (std::size_t i = 0; i < packets.size(); ++i) {
    const auto& event = events[i + 1];
    REQUIRE(event.kind == Kind::packet);
    CHECK(event.offset == offsets[i]);
    CHECK(event.packet.header() == cf::CpxHeader{cf::cpx_target::stm32, cf::cpx_target::host, false,
                                                 cf::cpx_function::crtp, 0});
    const auto crtp = cf::crtp_from_cpx(event.packet);
    REQUIRE(crtp.has_value());
    CHECK(*crtp == packets[i]);
  }
  REQUIRE(events.back().kind == Kind::packet);
  CHECK(events.back().packet == cf::cpx_route_crtp_to_link());
  CHECK_FALSE(cf::crtp_from_cpx(events.back().packet).has_value());
}

TEST_CASE("the CPX decoder reports a corrupted checksum with the frame's offset and goes on") {
  Bytes stream = {0xFF, 0x00};
  const Bytes good = cf::cpx_frame(cf::cpx_client_connected());
  Bytes bad = cf::cpx_frame(cf::cpx_packet_from_crtp(cf::to_packet(cf::StopSetpoint{})));
  bad.back() ^= 0x01;
  stream.insert(stream.end(), bad.begin(), bad.end());
  stream.insert(stream.end(), good.begin(), good.end());
  const auto events = decode(stream);
  REQUIRE(events.size() == 3);
  CHECK(events[1].kind == Kind::error);
  CHECK(events[1].offset == 2);
  CHECK_THAT(events[1].error, Catch::Contains("bad checksum"));
  CHECK(events[2].kind == Kind::packet);
  CHECK(events[2].offset == 2 + bad.size());
}

TEST_CASE("the CPX decoder reports a frame cut short, wherever it is cut") {
  const Bytes frame = cf::cpx_frame(cf::cpx_packet_from_crtp(cf::to_packet(cf::HoverSetpoint{0, 0, 0, 0.4f})));
  for (std::size_t cut = 1; cut < frame.size(); ++cut) {
    Bytes stream = {0xFF, 0x00};
    stream.insert(stream.end(), frame.begin(), frame.begin() + static_cast<std::ptrdiff_t>(cut));
    const auto events = decode(stream);
    REQUIRE(events.size() == 2);
    CHECK(events[1].kind == Kind::error);
    CHECK(events[1].offset == 2);
    CHECK_THAT(events[1].error, Catch::StartsWith("truncated frame"));
  }
}

TEST_CASE("the CPX decoder reports bytes between frames, oversized lengths and headerless frames") {
  const auto events = decode(Bytes{0x41, 0x42, 0xFF, 0x00, 0xFF, 0x65, 0xFF, 0x01, 0x07, 0xF9});
  REQUIRE(events.size() == 4);
  CHECK(events[0].kind == Kind::error);
  CHECK(events[0].offset == 0);
  CHECK_THAT(events[0].error, Catch::Contains("0x41 outside a frame"));
  CHECK(events[1].kind == Kind::clear_to_send);
  CHECK(events[1].offset == 2);
  CHECK(events[2].kind == Kind::error);
  CHECK(events[2].offset == 4);
  CHECK_THAT(events[2].error, Catch::Contains("length 101 exceeds the CPX limit of 100"));
  CHECK(events[3].kind == Kind::error);  // checksum FF^01^07 = F9 is right, but no header
  CHECK(events[3].offset == 6);
  CHECK_THAT(events[3].error, Catch::Contains("no room for the 2-byte CPX header"));
}

TEST_CASE("a CPX frame of function CRTP without a CRTP header byte or with over 30 payload bytes holds no CRTP packet") {
  const cf::CpxHeader crtp_header{cf::cpx_target::stm32, cf::cpx_target::host, false, cf::cpx_function::crtp, 0};
  const std::vector<std::uint8_t> data(32, 0x7C);
  const cf::CpxPacket empty(crtp_header, data.data(), 0);
  CHECK(cf::cpx_crtp_error(empty) == "CRTP frame without a CRTP header byte");
  CHECK_THROWS_AS(cf::crtp_from_cpx(empty), std::invalid_argument);

  const cf::CpxPacket oversized(crtp_header, data.data(), 32);
  CHECK(cf::cpx_crtp_error(oversized) == "CRTP payload of 31 bytes exceeds the limit of 30");
  CHECK_THROWS_WITH(cf::crtp_from_cpx(oversized), "CRTP payload of 31 bytes exceeds the limit of 30");

  const cf::CpxPacket largest(crtp_header, data.data(), 31);
  CHECK(cf::cpx_crtp_error(largest).empty());
  REQUIRE(cf::crtp_from_cpx(largest).has_value());
  CHECK(cf::crtp_from_cpx(largest)->payload_size() == 30);

  // Other functions carry no CRTP and are no error.
  const cf::CpxHeader console_header{cf::cpx_target::host, cf::cpx_target::stm32, false, cf::cpx_function::console, 0};
  const cf::CpxPacket console(console_header, data.data(), 32);
  CHECK(cf::cpx_crtp_error(console).empty());
  CHECK_FALSE(cf::crtp_from_cpx(console).has_value());
}
