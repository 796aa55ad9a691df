#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <catch2/catch.hpp>

#include <sceto/crazyflie/little_endian.hpp>

namespace cf = sceto::crazyflie;

TEST_CASE("f32 fields are written as IEEE 754 bit patterns, least significant byte first") {
  std::uint8_t bytes[4] = {};
  cf::put_f32(bytes, 1.0f);  // 0x3F800000
  CHECK(std::vector<std::uint8_t>(bytes, bytes + 4) == std::vector<std::uint8_t>{0x00, 0x00, 0x80, 0x3F});
  cf::put_f32(bytes, -2.0f);  // 0xC0000000
  CHECK(std::vector<std::uint8_t>(bytes, bytes + 4) == std::vector<std::uint8_t>{0x00, 0x00, 0x00, 0xC0});
  cf::put_f32(bytes, 0.4f);  // 0x3ECCCCCD
  CHECK(std::vector<std::uint8_t>(bytes, bytes + 4) == std::vector<std::uint8_t>{0xCD, 0xCC, 0xCC, 0x3E});
  cf::put_f32(bytes, 90.0f);  // 1.40625 * 2^6: 0x42B40000
  CHECK(std::vector<std::uint8_t>(bytes, bytes + 4) == std::vector<std::uint8_t>{0x00, 0x00, 0xB4, 0x42});
}

TEST_CASE("u32 fields are written least significant byte first") {
  std::uint8_t bytes[4] = {};
  cf::put_u32(bytes, 0x12345678u);
  CHECK(std::vector<std::uint8_t>(bytes, bytes + 4) == std::vector<std::uint8_t>{0x78, 0x56, 0x34, 0x12});
  CHECK(cf::get_u32(bytes) == 0x12345678u);
}

TEST_CASE("f32 fields read back bit for bit") {
  for (const float value : {0.0f, -0.0f, 0.1f, -3.5e-20f, 1.0e30f, std::numeric_limits<float>::denorm_min(),
                            std::numeric_limits<float>::infinity()}) {
    std::uint8_t bytes[4] = {};
    cf::put_f32(bytes, value);
    const float back = cf::get_f32(bytes);
    CHECK(back == value);
    CHECK(std::signbit(back) == std::signbit(value));
  }
}
