// Compiled by check_payload_limit.cmake with SCETO_CRTP_PAYLOAD and SCETO_CPX_DATA set to sizes
// at and just past the limits: a fixed-size payload over the limit must not compile.
#include <array>
#include <cstdint>

// The protocol headers alone where they exist; the single header has them inside.
#if __has_include(<sceto/crazyflie.hpp>)
#include <sceto/crazyflie.hpp>
#else
#include <sceto/sceto.hpp>
#endif

int main() {
  namespace cf = sceto::crazyflie;
  const cf::CrtpPacket crtp(7, 0, std::array<std::uint8_t, SCETO_CRTP_PAYLOAD>{});
  const cf::CpxPacket cpx(cf::CpxHeader{}, std::array<std::uint8_t, SCETO_CPX_DATA>{});
  return static_cast<int>(crtp.payload_size() + cpx.data_size()) == 0;
}
