// Rates without a Bxxx constant. Linux's termios2 takes any rate with BOTHER; its header
// redefines struct termios, so it lives apart from <termios.h>.

#include <cerrno>
#include <cstring>
#include <string>

#include "serial_port.hpp"

#if defined(__linux__)
#include <asm/termbits.h>
#include <sys/ioctl.h>
#endif

namespace sceto_examples {

#if defined(__linux__)

unsigned set_custom_baud(int fd, unsigned baud, const std::string& device) {
  termios2 options{};
  if (::ioctl(fd, TCGETS2, &options) != 0) {
    throw SerialPortError("cannot read the settings of " + device + ": " + std::strerror(errno));
  }
  options.c_cflag &= ~static_cast<tcflag_t>(CBAUD);
  options.c_cflag |= BOTHER;
  options.c_ispeed = baud;
  options.c_ospeed = baud;
  if (::ioctl(fd, TCSETS2, &options) != 0) {
    throw SerialPortError("cannot set " + std::to_string(baud) + " baud on " + device + ": " + std::strerror(errno));
  }
  termios2 applied{};
  if (::ioctl(fd, TCGETS2, &applied) != 0 || applied.c_ospeed != baud) {
    throw SerialPortError(device + " does not accept " + std::to_string(baud) + " baud");
  }
  return applied.c_ospeed;
}

#else

unsigned set_custom_baud(int, unsigned baud, const std::string& device) {
  throw SerialPortError(std::to_string(baud) + " baud has no Bxxx constant on this system, and rates without one "
                        "need Linux's termios2; cannot configure " + device);
}

#endif

}  // namespace sceto_examples
