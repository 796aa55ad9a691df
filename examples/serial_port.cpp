#include "serial_port.hpp"

#include <cerrno>
#include <cstring>
#include <optional>

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

namespace sceto_examples {

namespace {

std::string describe_errno(const std::string& what, const std::string& device) {
  return what + " " + device + ": " + std::strerror(errno);
}

// The Bxxx constant of a rate, where this system has one.
std::optional<speed_t> speed_constant(unsigned baud) {
  switch (baud) {
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
#ifdef B460800
    case 460800: return B460800;
#endif
#ifdef B500000
    case 500000: return B500000;
#endif
#ifdef B576000
    case 576000: return B576000;
#endif
#ifdef B921600
    case 921600: return B921600;
#endif
#ifdef B1000000
    case 1000000: return B1000000;
#endif
    default: return std::nullopt;
  }
}

}  // namespace

SerialPort::SerialPort(const std::string& device, unsigned baud) : device_(device) {
  fd_ = ::open(device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) throw SerialPortError(describe_errno("cannot open", device));
  try {
    if (!::isatty(fd_)) throw SerialPortError(device + " is not a serial device (not a terminal)");
    termios options{};
    if (::tcgetattr(fd_, &options) != 0) throw SerialPortError(describe_errno("cannot read the settings of", device));
    ::cfmakeraw(&options);
    options.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | PARENB | CSIZE);
    options.c_cflag |= CS8 | CLOCAL | CREAD;
#ifdef CRTSCTS
    options.c_cflag &= ~static_cast<tcflag_t>(CRTSCTS);
#endif
    options.c_cc[VMIN] = 0;
    options.c_cc[VTIME] = 0;
    const std::optional<speed_t> speed = speed_constant(baud);
    if (speed && (::cfsetispeed(&options, *speed) != 0 || ::cfsetospeed(&options, *speed) != 0)) {
      throw SerialPortError(describe_errno("cannot set " + std::to_string(baud) + " baud on", device));
    }
    if (::tcsetattr(fd_, TCSANOW, &options) != 0) throw SerialPortError(describe_errno("cannot configure", device));
    if (speed) {
      termios applied{};
      if (::tcgetattr(fd_, &applied) != 0 || ::cfgetospeed(&applied) != *speed) {
        throw SerialPortError(device + " does not accept " + std::to_string(baud) + " baud");
      }
      baud_ = baud;
    } else {
      baud_ = set_custom_baud(fd_, baud, device);
    }
    // Bytes that arrived before the port was opened are stale: an old FF 00 taken for the
    // Crazyflie's clear-to-send would send a frame it is not ready for.
    if (::tcflush(fd_, TCIFLUSH) != 0) throw SerialPortError(describe_errno("cannot discard the input of", device));
  } catch (...) {
    ::close(fd_);
    throw;
  }
}

SerialPort::~SerialPort() { ::close(fd_); }

void SerialPort::write(const std::uint8_t* bytes, std::size_t size) {
  constexpr int write_timeout_ms = 500;
  std::size_t written = 0;
  while (written < size) {
    pollfd ready{fd_, POLLOUT, 0};
    const int polled = ::poll(&ready, 1, write_timeout_ms);
    if (polled < 0 && errno == EINTR) continue;
    if (polled < 0) throw LinkLost(describe_errno("cannot write to", device_));
    if (polled == 0) throw LinkLost("cannot write to " + device_ + ": not ready within 500 ms");
    if ((ready.revents & (POLLERR | POLLHUP | POLLNVAL)) != 0 && (ready.revents & POLLOUT) == 0) {
      throw LinkLost(device_ + " closed");
    }
    const ssize_t n = ::write(fd_, bytes + written, size - written);
    if (n < 0 && (errno == EINTR || errno == EAGAIN || errno == EWOULDBLOCK)) continue;
    if (n < 0) throw LinkLost(describe_errno("cannot write to", device_));
    written += static_cast<std::size_t>(n);
  }
}

std::size_t SerialPort::read(std::uint8_t* buffer, std::size_t capacity, std::chrono::milliseconds timeout) {
  pollfd ready{fd_, POLLIN, 0};
  const int polled = ::poll(&ready, 1, static_cast<int>(timeout.count()));
  if (polled < 0 && errno == EINTR) return 0;  // a signal: the caller checks its deadline
  if (polled < 0) throw LinkLost(describe_errno("cannot read from", device_));
  if (polled == 0) return 0;
  if ((ready.revents & POLLIN) == 0) throw LinkLost(device_ + " closed");
  const ssize_t n = ::read(fd_, buffer, capacity);
  if (n < 0 && (errno == EINTR || errno == EAGAIN || errno == EWOULDBLOCK)) return 0;
  if (n < 0) throw LinkLost(describe_errno("cannot read from", device_));
  if (n == 0) throw LinkLost(device_ + " closed");
  return static_cast<std::size_t>(n);
}

}  // namespace sceto_examples
