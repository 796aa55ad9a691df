#pragma once

// Little-endian packing of packet fields. The Crazyflie's packet structs are packed and
// little-endian (Bitcraze firmware/client library, CRTP protocol version 12), so every field
// is built byte by byte from its bit pattern: the host's byte order and struct layout never
// reach the wire.

#include <cstdint>
#include <cstring>
#include <limits>

namespace sceto::crazyflie {

static_assert(std::numeric_limits<float>::is_iec559 && sizeof(float) == 4,
              "the Crazyflie's f32 fields are IEEE 754 binary32");

inline void put_u32(std::uint8_t* out, std::uint32_t value) {
  out[0] = static_cast<std::uint8_t>(value);
  out[1] = static_cast<std::uint8_t>(value >> 8);
  out[2] = static_cast<std::uint8_t>(value >> 16);
  out[3] = static_cast<std::uint8_t>(value >> 24);
}

inline void put_f32(std::uint8_t* out, float value) {
  std::uint32_t bits = 0;
  std::memcpy(&bits, &value, sizeof bits);
  put_u32(out, bits);
}

inline std::uint32_t get_u32(const std::uint8_t* in) {
  return static_cast<std::uint32_t>(in[0]) | static_cast<std::uint32_t>(in[1]) << 8 |
         static_cast<std::uint32_t>(in[2]) << 16 | static_cast<std::uint32_t>(in[3]) << 24;
}

inline float get_f32(const std::uint8_t* in) {
  const std::uint32_t bits = get_u32(in);
  float value = 0.0f;
  std::memcpy(&value, &bits, sizeof value);
  return value;
}

}  // namespace sceto::crazyflie
