#pragma once

// Generic setpoints (CRTP port 7, channel 0: byte 0 is the setpoint type, then the packed
// struct) and the meta command that ends a setpoint stream (port 7, channel 1), after the
// Bitcraze firmware/client library, CRTP protocol version 12. The firmware's watchdog levels
// the Crazyflie out when the newest setpoint is older than 500 ms and stops the motors after
// 2000 ms, so a stream must run at 10 Hz or faster.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>

#include <sceto/crazyflie/crtp.hpp>
#include <sceto/crazyflie/little_endian.hpp>

namespace sceto::crazyflie {

namespace detail {

// The payload of a setpoint made of a type byte and four f32 fields.
inline std::array<std::uint8_t, 17> four_float_payload(std::uint8_t type, float a, float b, float c, float d) {
  std::array<std::uint8_t, 17> bytes{};
  bytes[0] = type;
  put_f32(&bytes[1], a);
  put_f32(&bytes[5], b);
  put_f32(&bytes[9], c);
  put_f32(&bytes[13], d);
  return bytes;
}

}  // namespace detail

// Type 0: stops the motors at once.
struct StopSetpoint {
  static constexpr std::uint8_t port = crtp_port::generic_setpoint;
  static constexpr std::uint8_t channel = 0;
  static constexpr std::uint8_t type = 0;
  static constexpr std::size_t payload_size = 1;

  std::array<std::uint8_t, payload_size> payload() const { return {type}; }
  static std::optional<StopSetpoint> from_packet(const CrtpPacket& packet) {
    if (!carries<StopSetpoint>(packet)) return std::nullopt;
    return StopSetpoint{};
  }
  friend bool operator==(const StopSetpoint&, const StopSetpoint&) { return true; }
};

// Type 7: a position in the world frame (m) and a yaw in DEGREES.
struct PositionSetpoint {
  static constexpr std::uint8_t port = crtp_port::generic_setpoint;
  static constexpr std::uint8_t channel = 0;
  static constexpr std::uint8_t type = 7;
  static constexpr std::size_t payload_size = 17;

  float x = 0.0f;
  float y = 0.0f;
  float z = 0.0f;
  float yaw_degrees = 0.0f;

  std::array<std::uint8_t, payload_size> payload() const {
    return detail::four_float_payload(type, x, y, z, yaw_degrees);
  }
  static std::optional<PositionSetpoint> from_packet(const CrtpPacket& packet) {
    if (!carries<PositionSetpoint>(packet)) return std::nullopt;
    const std::uint8_t* p = packet.payload();
    return PositionSetpoint{get_f32(p + 1), get_f32(p + 5), get_f32(p + 9), get_f32(p + 13)};
  }
  friend bool operator==(const PositionSetpoint& a, const PositionSetpoint& b) {
    return a.x == b.x && a.y == b.y && a.z == b.z && a.yaw_degrees == b.yaw_degrees;
  }
};

// Type 8: a velocity in the world frame (m/s) and a yaw rate (deg/s).
struct VelocityWorldSetpoint {
  static constexpr std::uint8_t port = crtp_port::generic_setpoint;
  static constexpr std::uint8_t channel = 0;
  static constexpr std::uint8_t type = 8;
  static constexpr std::size_t payload_size = 17;

  float vx = 0.0f;
  float vy = 0.0f;
  float vz = 0.0f;
  float yaw_rate_degrees = 0.0f;

  std::array<std::uint8_t, payload_size> payload() const {
    return detail::four_float_payload(type, vx, vy, vz, yaw_rate_degrees);
  }
  static std::optional<VelocityWorldSetpoint> from_packet(const CrtpPacket& packet) {
    if (!carries<VelocityWorldSetpoint>(packet)) return std::nullopt;
    const std::uint8_t* p = packet.payload();
    return VelocityWorldSetpoint{get_f32(p + 1), get_f32(p + 5), get_f32(p + 9), get_f32(p + 13)};
  }
  friend bool operator==(const VelocityWorldSetpoint& a, const VelocityWorldSetpoint& b) {
    return a.vx == b.vx && a.vy == b.vy && a.vz == b.vz && a.yaw_rate_degrees == b.yaw_rate_degrees;
  }
};

// Type 10: a velocity in the body frame (m/s), a yaw rate (deg/s) and a height above the
// ground (m).
struct HoverSetpoint {
  static constexpr std::uint8_t port = crtp_port::generic_setpoint;
  static constexpr std::uint8_t channel = 0;
  static constexpr std::uint8_t type = 10;
  static constexpr std::size_t payload_size = 17;

  float vx = 0.0f;
  float vy = 0.0f;
  float yaw_rate_degrees = 0.0f;
  float z = 0.0f;

  std::array<std::uint8_t, payload_size> payload() const {
    return detail::four_float_payload(type, vx, vy, yaw_rate_degrees, z);
  }
  static std::optional<HoverSetpoint> from_packet(const CrtpPacket& packet) {
    if (!carries<HoverSetpoint>(packet)) return std::nullopt;
    const std::uint8_t* p = packet.payload();
    return HoverSetpoint{get_f32(p + 1), get_f32(p + 5), get_f32(p + 9), get_f32(p + 13)};
  }
  friend bool operator==(const HoverSetpoint& a, const HoverSetpoint& b) {
    return a.vx == b.vx && a.vy == b.vy && a.yaw_rate_degrees == b.yaw_rate_degrees && a.z == b.z;
  }
};

// Meta command 0 on channel 1: the setpoint stream has ended, and control returns to the
// high-level commander once the last setpoint has been valid for remain_valid_ms.
struct NotifySetpointStop {
  static constexpr std::uint8_t port = crtp_port::generic_setpoint;
  static constexpr std::uint8_t channel = 1;
  static constexpr std::uint8_t type = 0;
  static constexpr std::size_t payload_size = 5;

  std::uint32_t remain_valid_ms = 0;

  std::array<std::uint8_t, payload_size> payload() const {
    std::array<std::uint8_t, payload_size> bytes{};
    bytes[0] = type;
    put_u32(&bytes[1], remain_valid_ms);
    return bytes;
  }
  static std::optional<NotifySetpointStop> from_packet(const CrtpPacket& packet) {
    if (!carries<NotifySetpointStop>(packet)) return std::nullopt;
    return NotifySetpointStop{get_u32(packet.payload() + 1)};
  }
  friend bool operator==(const NotifySetpointStop& a, const NotifySetpointStop& b) {
    return a.remain_valid_ms == b.remain_valid_ms;
  }
};

}  // namespace sceto::crazyflie
