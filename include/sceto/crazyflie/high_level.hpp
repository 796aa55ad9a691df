#pragma once

// High-level commander commands (CRTP port 8, channel 0: byte 0 is the command id, then the
// packed struct), after the Bitcraze firmware/client library, CRTP protocol version 12. The
// Crazyflie plans these motions on board; unlike the generic setpoints, yaw is in RADIANS.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>

#include <sceto/crazyflie/crtp.hpp>
#include <sceto/crazyflie/little_endian.hpp>

namespace sceto::crazyflie {

// Takeoff (command 7) and land (command 8) share one layout: rise or sink to height (m) over
// duration (s), turning to yaw unless use_current_yaw. group_mask 0 addresses every Crazyflie.
template <std::uint8_t CommandId>
struct HighLevelVerticalMotion {
  static constexpr std::uint8_t port = crtp_port::high_level_commander;
  static constexpr std::uint8_t channel = 0;
  static constexpr std::uint8_t type = CommandId;
  static constexpr std::size_t payload_size = 15;

  std::uint8_t group_mask = 0;
  float height = 0.0f;
  float yaw_radians = 0.0f;
  bool use_current_yaw = false;
  float duration_seconds = 0.0f;

  std::array<std::uint8_t, payload_size> payload() const {
    std::array<std::uint8_t, payload_size> bytes{};
    bytes[0] = type;
    bytes[1] = group_mask;
    put_f32(&bytes[2], height);
    put_f32(&bytes[6], yaw_radians);
    bytes[10] = use_current_yaw ? 1 : 0;
    put_f32(&bytes[11], duration_seconds);
    return bytes;
  }
  static std::optional<HighLevelVerticalMotion> from_packet(const CrtpPacket& packet) {
    if (!carries<HighLevelVerticalMotion>(packet)) return std::nullopt;
    const std::uint8_t* p = packet.payload();
    return HighLevelVerticalMotion{p[1], get_f32(p + 2), get_f32(p + 6), p[10] != 0, get_f32(p + 11)};
  }
  friend bool operator==(const HighLevelVerticalMotion& a, const HighLevelVerticalMotion& b) {
    return a.group_mask == b.group_mask && a.height == b.height && a.yaw_radians == b.yaw_radians &&
           a.use_current_yaw == b.use_current_yaw && a.duration_seconds == b.duration_seconds;
  }
};

using HighLevelTakeoff = HighLevelVerticalMotion<7>;
using HighLevelLand = HighLevelVerticalMotion<8>;

// Command 3: stops the motors of the addressed group.
struct HighLevelStop {
  static constexpr std::uint8_t port = crtp_port::high_level_commander;
  static constexpr std::uint8_t channel = 0;
  static constexpr std::uint8_t type = 3;
  static constexpr std::size_t payload_size = 2;

  std::uint8_t group_mask = 0;

  std::array<std::uint8_t, payload_size> payload() const { return {type, group_mask}; }
  static std::optional<HighLevelStop> from_packet(const CrtpPacket& packet) {
    if (!carries<HighLevelStop>(packet)) return std::nullopt;
    return HighLevelStop{packet.payload()[1]};
  }
  friend bool operator==(const HighLevelStop& a, const HighLevelStop& b) { return a.group_mask == b.group_mask; }
};

// Command 12: fly to (x, y, z) (m) and yaw (rad) in duration (s), relative to the current
// position when relative, on a straight line when linear.
struct HighLevelGoTo {
  static constexpr std::uint8_t port = crtp_port::high_level_commander;
  static constexpr std::uint8_t channel = 0;
  static constexpr std::uint8_t type = 12;
  static constexpr std::size_t payload_size = 24;

  std::uint8_t group_mask = 0;
  bool relative = false;
  bool linear = false;
  float x = 0.0f;
  float y = 0.0f;
  float z = 0.0f;
  float yaw_radians = 0.0f;
  float duration_seconds = 0.0f;

  std::array<std::uint8_t, payload_size> payload() const {
    std::array<std::uint8_t, payload_size> bytes{};
    bytes[0] = type;
    bytes[1] = group_mask;
    bytes[2] = relative ? 1 : 0;
    bytes[3] = linear ? 1 : 0;
    put_f32(&bytes[4], x);
    put_f32(&bytes[8], y);
    put_f32(&bytes[12], z);
    put_f32(&bytes[16], yaw_radians);
    put_f32(&bytes[20], duration_seconds);
    return bytes;
  }
  static std::optional<HighLevelGoTo> from_packet(const CrtpPacket& packet) {
    if (!carries<HighLevelGoTo>(packet)) return std::nullopt;
    const std::uint8_t* p = packet.payload();
    return HighLevelGoTo{p[1],           p[2] != 0,      p[3] != 0,       get_f32(p + 4),
                         get_f32(p + 8), get_f32(p + 12), get_f32(p + 16), get_f32(p + 20)};
  }
  friend bool operator==(const HighLevelGoTo& a, const HighLevelGoTo& b) {
    return a.group_mask == b.group_mask && a.relative == b.relative && a.linear == b.linear && a.x == b.x &&
           a.y == b.y && a.z == b.z && a.yaw_radians == b.yaw_radians && a.duration_seconds == b.duration_seconds;
  }
};

}  // namespace sceto::crazyflie
