#pragma once

// A CRTP packet in words: which command it is and its field values, for checking streams in
// tests and for printing them. Layouts as in setpoints.hpp and high_level.hpp.

#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <sceto/crazyflie/crtp.hpp>
#include <sceto/crazyflie/high_level.hpp>
#include <sceto/crazyflie/setpoints.hpp>

namespace sceto::crazyflie {

struct PacketValue {
  std::string name;
  double value = 0.0;  // f32 fields convert exactly
  friend bool operator==(const PacketValue& a, const PacketValue& b) { return a.name == b.name && a.value == b.value; }
};

struct PacketDescription {
  std::uint8_t port = 0;
  std::uint8_t channel = 0;
  std::optional<std::uint8_t> type;  // byte 0, when the packet has one
  // "position", "hover", "velocity-world", "stop", "notify-setpoint-stop", "takeoff", "land",
  // "go-to", "high-level-stop", or "unknown" for any other port, type or size.
  std::string kind = "unknown";
  std::vector<PacketValue> values;  // in the order of the packet's fields
  std::vector<std::uint8_t> payload;
};

namespace detail {

inline std::vector<PacketValue> vertical_motion_values(std::uint8_t group_mask, float height, float yaw,
                                                       bool use_current_yaw, float duration) {
  return {{"group_mask", static_cast<double>(group_mask)},
          {"height", height},
          {"yaw", yaw},
          {"use_current_yaw", use_current_yaw ? 1.0 : 0.0},
          {"duration", duration}};
}

}  // namespace detail

inline PacketDescription describe(const CrtpPacket& packet) {
  PacketDescription d;
  d.port = packet.port();
  d.channel = packet.channel();
  d.payload.assign(packet.payload(), packet.payload() + packet.payload_size());
  if (packet.payload_size() > 0) d.type = packet.payload()[0];
  if (const auto s = PositionSetpoint::from_packet(packet)) {
    d.kind = "position";
    d.values = {{"x", s->x}, {"y", s->y}, {"z", s->z}, {"yaw", s->yaw_degrees}};
  } else if (const auto s = HoverSetpoint::from_packet(packet)) {
    d.kind = "hover";
    d.values = {{"vx", s->vx}, {"vy", s->vy}, {"yawrate", s->yaw_rate_degrees}, {"z", s->z}};
  } else if (const auto s = VelocityWorldSetpoint::from_packet(packet)) {
    d.kind = "velocity-world";
    d.values = {{"vx", s->vx}, {"vy", s->vy}, {"vz", s->vz}, {"yawrate", s->yaw_rate_degrees}};
  } else if (StopSetpoint::from_packet(packet)) {
    d.kind = "stop";
  } else if (const auto s = NotifySetpointStop::from_packet(packet)) {
    d.kind = "notify-setpoint-stop";
    d.values = {{"remain_valid_ms", static_cast<double>(s->remain_valid_ms)}};
  } else if (const auto s = HighLevelTakeoff::from_packet(packet)) {
    d.kind = "takeoff";
    d.values = detail::vertical_motion_values(s->group_mask, s->height, s->yaw_radians, s->use_current_yaw,
                                              s->duration_seconds);
  } else if (const auto s = HighLevelLand::from_packet(packet)) {
    d.kind = "land";
    d.values = detail::vertical_motion_values(s->group_mask, s->height, s->yaw_radians, s->use_current_yaw,
                                              s->duration_seconds);
  } else if (const auto s = HighLevelStop::from_packet(packet)) {
    d.kind = "high-level-stop";
    d.values = {{"group_mask", static_cast<double>(s->group_mask)}};
  } else if (const auto s = HighLevelGoTo::from_packet(packet)) {
    d.kind = "go-to";
    d.values = {{"group_mask", static_cast<double>(s->group_mask)},
                {"relative", s->relative ? 1.0 : 0.0},
                {"linear", s->linear ? 1.0 : 0.0},
                {"x", s->x},
                {"y", s->y},
                {"z", s->z},
                {"yaw", s->yaw_radians},
                {"duration", s->duration_seconds}};
  }
  return d;
}

// Integers as integers, anything else as the shortest text that reads back as the same f32
// (0.1f prints as 0.1, not 0.100000001).
inline std::string format_packet_value(double value) {
  if (std::isfinite(value) && value == std::floor(value) && std::fabs(value) < 1e15) {
    return std::to_string(static_cast<long long>(value));
  }
  char text[32];
  const auto result = std::to_chars(text, text + sizeof text, static_cast<float>(value));
  return std::string(text, result.ptr);
}

// "port 7 ch 0  position x=0.1 y=0 z=0.4 yaw=0"; an unknown packet lists its payload bytes.
inline std::string to_string(const PacketDescription& d) {
  std::string text = "port " + std::to_string(d.port) + " ch " + std::to_string(d.channel) + "  " + d.kind;
  if (d.kind == "unknown") {
    text += ", " + std::to_string(d.payload.size()) + " bytes";
    const char* const digits = "0123456789abcdef";
    for (std::size_t i = 0; i < d.payload.size(); ++i) {
      text += i == 0 ? ": " : " ";
      text += digits[d.payload[i] >> 4];
      text += digits[d.payload[i] & 0x0F];
    }
    return text;
  }
  for (const PacketValue& value : d.values) text += " " + value.name + "=" + format_packet_value(value.value);
  return text;
}

}  // namespace sceto::crazyflie
