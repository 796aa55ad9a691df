#pragma once

// A serial device opened raw, 8N1, at any baud rate the driver accepts, with reads and writes
// that time out instead of blocking (POSIX termios; rates without a Bxxx constant, such as the
// 512 000 baud of syslink, through Linux termios2).

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "crazyflie_link.hpp"

namespace sceto_examples {

// The device cannot be opened or configured.
class SerialPortError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class SerialPort : public ByteLink {
 public:
  // Opens and configures the device and discards what it had received before. Throws
  // SerialPortError naming the device and the reason.
  SerialPort(const std::string& device, unsigned baud);
  ~SerialPort() override;
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;

  void write(const std::uint8_t* bytes, std::size_t size) override;
  std::size_t read(std::uint8_t* buffer, std::size_t capacity, std::chrono::milliseconds timeout) override;

  // The output rate the driver reports after configuration.
  unsigned baud() const { return baud_; }

 private:
  std::string device_;
  int fd_ = -1;
  unsigned baud_ = 0;
};

// Sets a baud rate that has no Bxxx constant on an open terminal; returns the rate the driver
// reports afterwards, or throws SerialPortError. Kept apart from serial_port.cpp because
// Linux's termios2 header and <termios.h> cannot share a translation unit.
unsigned set_custom_baud(int fd, unsigned baud, const std::string& device);

}  // namespace sceto_examples
