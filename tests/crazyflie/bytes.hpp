#pragma once

// Byte vectors for the Crazyflie tests: literal expectations and every kind of packet sceto
// sends, for the round trips through both framings.

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <sceto/crazyflie.hpp>

namespace sceto_test {

using Bytes = std::vector<std::uint8_t>;

inline Bytes payload_of(const sceto::crazyflie::CrtpPacket& packet) {
  return Bytes(packet.payload(), packet.payload() + packet.payload_size());
}

template <std::size_t N>
Bytes bytes_of(const std::array<std::uint8_t, N>& array) {
  return Bytes(array.begin(), array.end());
}

// One packet of every command in setpoints.hpp and high_level.hpp.
inline std::vector<sceto::crazyflie::CrtpPacket> every_kind_of_packet() {
  namespace cf = sceto::crazyflie;
  return {cf::to_packet(cf::StopSetpoint{}),
          cf::to_packet(cf::PositionSetpoint{1.0f, -2.0f, 0.5f, 90.0f}),
          cf::to_packet(cf::VelocityWorldSetpoint{0.25f, -0.5f, 0.125f, 30.0f}),
          cf::to_packet(cf::HoverSetpoint{0.0f, 0.0f, 0.0f, 0.4f}),
          cf::to_packet(cf::NotifySetpointStop{250}),
          cf::to_packet(cf::HighLevelTakeoff{0, 0.5f, 0.0f, true, 2.0f}),
          cf::to_packet(cf::HighLevelLand{3, 0.0f, 1.5f, false, 2.5f}),
          cf::to_packet(cf::HighLevelStop{1}),
          cf::to_packet(cf::HighLevelGoTo{0, true, false, 1.0f, -2.0f, 0.5f, 3.14159265f, 4.0f})};
}

}  // namespace sceto_test
