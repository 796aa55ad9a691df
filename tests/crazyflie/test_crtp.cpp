#include <array>
#include <cstdint>
#include <stdexcept>

#include <catch2/catch.hpp>

#include <sceto/crazyflie/crtp.hpp>

#include "bytes.hpp"

namespace cf = sceto::crazyflie;

TEST_CASE("the header byte holds the port in bits 7-4, the reserved bits 3-2 set, the channel in bits 1-0") {
  const std::array<std::uint8_t, 1> payload{0};
  CHECK(cf::CrtpPacket(7, 0, payload).header() == 0x7C);
  CHECK(cf::CrtpPacket(7, 1, payload).header() == 0x7D);
  CHECK(cf::CrtpPacket(8, 0, payload).header() == 0x8C);
  CHECK(cf::CrtpPacket(0, 0, payload).header() == 0x0C);
  CHECK(cf::CrtpPacket(15, 3, payload).header() == 0xFF);
}

TEST_CASE("a packet read from a header byte ignores the reserved bits") {
  const std::uint8_t data[2] = {0x0A, 0x0B};
  const cf::CrtpPacket packet = cf::CrtpPacket::from_header(0x71, data, 2);
  CHECK(packet.port() == 7);
  CHECK(packet.channel() == 1);
  CHECK(packet.header() == 0x7D);
  CHECK(sceto_test::payload_of(packet) == sceto_test::Bytes{0x0A, 0x0B});
}

TEST_CASE("a payload of run-time size is limited to 30 bytes") {
  const std::array<std::uint8_t, 31> data{};
  CHECK_NOTHROW(cf::CrtpPacket(7, 0, data.data(), 30));
  CHECK_THROWS_AS(cf::CrtpPacket(7, 0, data.data(), 31), std::length_error);
  CHECK_THROWS_WITH(cf::CrtpPacket(7, 0, data.data(), 31), "CRTP payload of 31 bytes exceeds the limit of 30");
}

TEST_CASE("ports above 15 and channels above 3 do not fit the header") {
  const std::array<std::uint8_t, 1> payload{0};
  CHECK_THROWS_AS(cf::CrtpPacket(16, 0, payload), std::invalid_argument);
  CHECK_THROWS_AS(cf::CrtpPacket(7, 4, payload), std::invalid_argument);
}

TEST_CASE("packets compare by port, channel and payload") {
  const std::array<std::uint8_t, 2> a{1, 2};
  const std::array<std::uint8_t, 2> b{1, 3};
  CHECK(cf::CrtpPacket(7, 0, a) == cf::CrtpPacket(7, 0, a));
  CHECK(cf::CrtpPacket(7, 0, a) != cf::CrtpPacket(7, 0, b));
  CHECK(cf::CrtpPacket(7, 0, a) != cf::CrtpPacket(7, 1, a));
  CHECK(cf::CrtpPacket(7, 0, a) != cf::CrtpPacket(7, 0, std::array<std::uint8_t, 1>{1}));
}
