#pragma once

// A CRTP packet, the Crazyflie's own packet: a port and a channel packed into one header
// byte, and up to 30 bytes of payload (Bitcraze firmware/client library, CRTP protocol
// version 12).

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace sceto::crazyflie {

// The ports this library builds packets for; the rest of the port numbers pass through as
// numbers.
namespace crtp_port {
constexpr std::uint8_t generic_setpoint = 7;
constexpr std::uint8_t high_level_commander = 8;
}  // namespace crtp_port

namespace detail {

// "0x3a", for messages about bytes on the wire.
inline std::string hex_byte(std::uint8_t byte) {
  const char* const digits = "0123456789abcdef";
  return std::string("0x") + digits[byte >> 4] + digits[byte & 0x0F];
}

}  // namespace detail

class CrtpPacket {
 public:
  static constexpr std::size_t max_payload_size = 30;
  static constexpr std::uint8_t max_port = 15;
  static constexpr std::uint8_t max_channel = 3;
  // Bits 3-2 of the header are reserved; clients set both for the legacy bootloader.
  static constexpr std::uint8_t reserved_header_bits = 0x0C;

  CrtpPacket() = default;

  // A payload whose size is known at compile time is checked at compile time.
  template <std::size_t N>
  CrtpPacket(std::uint8_t port, std::uint8_t channel, const std::array<std::uint8_t, N>& payload)
      : CrtpPacket(port, channel) {
    static_assert(N <= max_payload_size, "a CRTP payload holds at most 30 bytes");
    std::copy(payload.begin(), payload.end(), payload_.begin());
    size_ = N;
  }

  // Throws std::length_error for more than 30 bytes, std::invalid_argument for a port above 15
  // or a channel above 3.
  CrtpPacket(std::uint8_t port, std::uint8_t channel, const std::uint8_t* payload, std::size_t size)
      : CrtpPacket(port, channel) {
    if (size > max_payload_size) {
      throw std::length_error("CRTP payload of " + std::to_string(size) + " bytes exceeds the limit of " +
                              std::to_string(max_payload_size));
    }
    std::copy(payload, payload + size, payload_.begin());
    size_ = size;
  }

  // The packet a header byte and its payload describe; the reserved bits are not checked.
  static CrtpPacket from_header(std::uint8_t header, const std::uint8_t* payload, std::size_t size) {
    return CrtpPacket(static_cast<std::uint8_t>(header >> 4), static_cast<std::uint8_t>(header & 0x03), payload,
                      size);
  }

  std::uint8_t port() const { return port_; }
  std::uint8_t channel() const { return channel_; }
  std::uint8_t header() const { return static_cast<std::uint8_t>(port_ << 4 | reserved_header_bits | channel_); }
  const std::uint8_t* payload() const { return payload_.data(); }
  std::size_t payload_size() const { return size_; }

  friend bool operator==(const CrtpPacket& a, const CrtpPacket& b) {
    return a.port_ == b.port_ && a.channel_ == b.channel_ && a.size_ == b.size_ &&
           std::equal(a.payload_.begin(), a.payload_.begin() + static_cast<std::ptrdiff_t>(a.size_),
                      b.payload_.begin());
  }
  friend bool operator!=(const CrtpPacket& a, const CrtpPacket& b) { return !(a == b); }

 private:
  CrtpPacket(std::uint8_t port, std::uint8_t channel) : port_(port), channel_(channel) {
    if (port > max_port) throw std::invalid_argument("CRTP port " + std::to_string(port) + " exceeds 15");
    if (channel > max_channel) throw std::invalid_argument("CRTP channel " + std::to_string(channel) + " exceeds 3");
  }

  std::uint8_t port_ = 0;
  std::uint8_t channel_ = 0;
  std::array<std::uint8_t, max_payload_size> payload_{};
  std::size_t size_ = 0;
};

// Whether a packet carries a command of the given type: its port, channel, payload size and
// first payload byte (the command's type) all match.
template <class Command>
bool carries(const CrtpPacket& packet) {
  return packet.port() == Command::port && packet.channel() == Command::channel &&
         packet.payload_size() == Command::payload_size && packet.payload()[0] == Command::type;
}

// The packet of a command type that states its port, channel and fixed payload size, such as
// PositionSetpoint; the size is checked against the CRTP limit at compile time.
template <class Command>
CrtpPacket to_packet(const Command& command) {
  static_assert(Command::payload_size <= CrtpPacket::max_payload_size, "a CRTP payload holds at most 30 bytes");
  return CrtpPacket(Command::port, Command::channel, command.payload());
}

}  // namespace sceto::crazyflie
