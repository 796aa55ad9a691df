#pragma once

// CPX, the Crazyflie Packet eXchange, as a wired host speaks it over the Crazyflie's UART2
// with current firmware (Bitcraze firmware/client library, CRTP protocol version 12): frames
// of 0xFF, a length, up to 100 payload bytes and an XOR checksum; the payload starts with a
// two-byte CPX header that routes it. "FF 00" is clear-to-send: the receiver sends it after
// every frame and the sender waits for it before the next. The firmware halts on a bad
// checksum, so the encoder below is the only way frames are made.

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <sceto/crazyflie/crtp.hpp>

namespace sceto::crazyflie {

namespace cpx_target {
constexpr std::uint8_t stm32 = 1;  // the flight controller
constexpr std::uint8_t esp32 = 2;
constexpr std::uint8_t host = 3;
constexpr std::uint8_t gap8 = 4;
}  // namespace cpx_target

namespace cpx_function {
constexpr std::uint8_t system = 1;
constexpr std::uint8_t console = 2;
constexpr std::uint8_t crtp = 3;
}  // namespace cpx_function

inline std::string cpx_target_name(std::uint8_t target) {
  switch (target) {
    case cpx_target::stm32: return "STM32";
    case cpx_target::esp32: return "ESP32";
    case cpx_target::host: return "HOST";
    case cpx_target::gap8: return "GAP8";
    default: return "target" + std::to_string(target);
  }
}

inline std::string cpx_function_name(std::uint8_t function) {
  switch (function) {
    case cpx_function::system: return "SYSTEM";
    case cpx_function::console: return "CONSOLE";
    case cpx_function::crtp: return "CRTP";
    default: return "function" + std::to_string(function);
  }
}

// Byte 0: destination (bits 0-2) | source << 3 | last packet << 6; byte 1: function
// (bits 0-5) | version << 6.
struct CpxHeader {
  static constexpr std::size_t size = 2;

  std::uint8_t destination = cpx_target::stm32;
  std::uint8_t source = cpx_target::host;
  bool last_packet = false;
  std::uint8_t function = cpx_function::crtp;
  std::uint8_t version = 0;

  // Throws std::invalid_argument when a field does not fit its bits.
  std::array<std::uint8_t, size> bytes() const {
    if (destination > 7 || source > 7) throw std::invalid_argument("CPX targets are 3-bit numbers");
    if (function > 63) throw std::invalid_argument("CPX functions are 6-bit numbers");
    if (version > 3) throw std::invalid_argument("CPX versions are 2-bit numbers");
    return {static_cast<std::uint8_t>(destination | source << 3 | (last_packet ? 1 : 0) << 6),
            static_cast<std::uint8_t>(function | version << 6)};
  }
  static CpxHeader from_bytes(std::uint8_t routing, std::uint8_t function_and_version) {
    return CpxHeader{static_cast<std::uint8_t>(routing & 0x07), static_cast<std::uint8_t>(routing >> 3 & 0x07),
                     (routing & 0x40) != 0, static_cast<std::uint8_t>(function_and_version & 0x3F),
                     static_cast<std::uint8_t>(function_and_version >> 6)};
  }
  friend bool operator==(const CpxHeader& a, const CpxHeader& b) {
    return a.destination == b.destination && a.source == b.source && a.last_packet == b.last_packet &&
           a.function == b.function && a.version == b.version;
  }
};

// A CPX header and the data after it; header and data together fill at most 100 bytes.
class CpxPacket {
 public:
  static constexpr std::size_t max_payload_size = 100;
  static constexpr std::size_t max_data_size = max_payload_size - CpxHeader::size;

  CpxPacket() = default;

  template <std::size_t N>
  CpxPacket(const CpxHeader& header, const std::array<std::uint8_t, N>& data) : header_(header) {
    static_assert(N <= max_data_size, "a CPX packet holds at most 98 bytes after its header");
    std::copy(data.begin(), data.end(), data_.begin());
    size_ = N;
  }

  // Throws std::length_error for more than 98 bytes of data.
  CpxPacket(const CpxHeader& header, const std::uint8_t* data, std::size_t size) : header_(header) {
    if (size > max_data_size) {
      throw std::length_error("CPX data of " + std::to_string(size) + " bytes exceeds the limit of " +
                              std::to_string(max_data_size));
    }
    std::copy(data, data + size, data_.begin());
    size_ = size;
  }

  const CpxHeader& header() const { return header_; }
  const std::uint8_t* data() const { return data_.data(); }
  std::size_t data_size() const { return size_; }

  friend bool operator==(const CpxPacket& a, const CpxPacket& b) {
    return a.header_ == b.header_ && a.size_ == b.size_ &&
           std::equal(a.data_.begin(), a.data_.begin() + static_cast<std::ptrdiff_t>(a.size_), b.data_.begin());
  }
  friend bool operator!=(const CpxPacket& a, const CpxPacket& b) { return !(a == b); }

 private:
  CpxHeader header_{};
  std::array<std::uint8_t, max_data_size> data_{};
  std::size_t size_ = 0;
};

constexpr std::uint8_t cpx_start_byte = 0xFF;
constexpr std::array<std::uint8_t, 2> cpx_clear_to_send{cpx_start_byte, 0x00};

// XOR of the start byte, the length and every payload byte.
inline std::uint8_t cpx_checksum(const std::uint8_t* payload, std::size_t size) {
  std::uint8_t checksum = static_cast<std::uint8_t>(cpx_start_byte ^ size);
  for (std::size_t i = 0; i < size; ++i) checksum = static_cast<std::uint8_t>(checksum ^ payload[i]);
  return checksum;
}

// 0xFF, length, CPX header, data, checksum.
inline std::vector<std::uint8_t> cpx_frame(const CpxPacket& packet) {
  const auto header = packet.header().bytes();
  std::array<std::uint8_t, 3 + CpxPacket::max_payload_size> bytes{};
  const std::size_t length = header.size() + packet.data_size();
  bytes[0] = cpx_start_byte;
  bytes[1] = static_cast<std::uint8_t>(length);
  bytes[2] = header[0];
  bytes[3] = header[1];
  std::copy(packet.data(), packet.data() + packet.data_size(), bytes.begin() + 4);
  bytes[2 + length] = cpx_checksum(bytes.data() + 2, length);
  return std::vector<std::uint8_t>(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(3 + length));
}

// A CRTP packet from the host to the flight controller: CPX header 0x19 0x03, the CRTP header
// byte, the CRTP payload.
inline CpxPacket cpx_packet_from_crtp(const CrtpPacket& crtp) {
  static_assert(1 + CrtpPacket::max_payload_size <= CpxPacket::max_data_size, "every CRTP packet fits CPX");
  std::array<std::uint8_t, 1 + CrtpPacket::max_payload_size> data{};
  data[0] = crtp.header();
  std::copy(crtp.payload(), crtp.payload() + crtp.payload_size(), data.begin() + 1);
  return CpxPacket(CpxHeader{cpx_target::stm32, cpx_target::host, false, cpx_function::crtp, 0}, data.data(),
                   1 + crtp.payload_size());
}

// Why a CPX packet of function CRTP holds no CRTP packet: its data has no CRTP header byte, or
// more than 30 payload bytes after it. Empty when it holds one, or is of another function.
inline std::string cpx_crtp_error(const CpxPacket& packet) {
  if (packet.header().function != cpx_function::crtp) return {};
  if (packet.data_size() == 0) return "CRTP frame without a CRTP header byte";
  if (packet.data_size() - 1 > CrtpPacket::max_payload_size) {
    return "CRTP payload of " + std::to_string(packet.data_size() - 1) + " bytes exceeds the limit of " +
           std::to_string(CrtpPacket::max_payload_size);
  }
  return {};
}

// The CRTP packet a CPX packet of function CRTP carries; std::nullopt for other functions.
// Throws std::invalid_argument with cpx_crtp_error's reason when a CRTP packet holds none.
inline std::optional<CrtpPacket> crtp_from_cpx(const CpxPacket& packet) {
  if (packet.header().function != cpx_function::crtp) return std::nullopt;
  const std::string error = cpx_crtp_error(packet);
  if (!error.empty()) throw std::invalid_argument(error);
  return CrtpPacket::from_header(packet.data()[0], packet.data() + 1, packet.data_size() - 1);
}

// The two SYSTEM packets a host sends before any CRTP traffic: route CRTP over this link, then
// a client has connected.
inline CpxPacket cpx_route_crtp_to_link() {
  return CpxPacket(CpxHeader{cpx_target::stm32, cpx_target::host, false, cpx_function::system, 0},
                   std::array<std::uint8_t, 2>{0x21, 0x01});
}
inline CpxPacket cpx_client_connected() {
  return CpxPacket(CpxHeader{cpx_target::stm32, cpx_target::host, false, cpx_function::system, 0},
                   std::array<std::uint8_t, 2>{0x20, 0x01});
}

// What a CPX byte stream holds, in order: clear-to-send tokens, packets, and errors; offset is
// the stream offset of the frame's (or the offending byte's) first byte.
struct CpxStreamEvent {
  enum class Kind { clear_to_send, packet, error };
  Kind kind = Kind::error;
  std::size_t offset = 0;
  CpxPacket packet;   // Kind::packet
  std::string error;  // Kind::error
};

// Splits a byte stream, fed in pieces of any size, into frames. Bad bytes never throw: a bad
// checksum, an oversized length, bytes between frames and a frame the stream cuts short are
// reported as errors, and decoding resumes at the next frame.
class CpxStreamDecoder {
 public:
  void feed(const std::uint8_t* bytes, std::size_t size, std::vector<CpxStreamEvent>& events) {
    for (std::size_t i = 0; i < size; ++i, ++offset_) consume(bytes[i], events);
  }

  // Reports a frame the end of the stream cut short.
  void finish(std::vector<CpxStreamEvent>& events) {
    if (state_ == State::start) return;
    const std::string expected =
        state_ == State::length ? "its length" : std::to_string(3 + length_) + " bytes";
    error(events, frame_start_,
          "truncated frame: the stream ends " + std::to_string(offset_ - frame_start_) + " bytes into a frame of " +
              expected);
    state_ = State::start;
  }

  // Bytes fed so far.
  std::size_t offset() const { return offset_; }

 private:
  enum class State { start, length, payload, checksum };

  void consume(std::uint8_t byte, std::vector<CpxStreamEvent>& events) {
    switch (state_) {
      case State::start:
        if (byte == cpx_start_byte) {
          frame_start_ = offset_;
          skipping_ = false;
          state_ = State::length;
        } else if (!skipping_) {
          error(events, offset_, "byte " + detail::hex_byte(byte) + " outside a frame; skipping to the next 0xFF");
          skipping_ = true;
        }
        return;
      case State::length:
        if (byte == 0) {
          events.push_back({CpxStreamEvent::Kind::clear_to_send, frame_start_, {}, {}});
          state_ = State::start;
        } else if (byte > CpxPacket::max_payload_size) {
          error(events, frame_start_,
                "frame length " + std::to_string(byte) + " exceeds the CPX limit of " +
                    std::to_string(CpxPacket::max_payload_size));
          state_ = State::start;
        } else {
          length_ = byte;
          received_ = 0;
          state_ = State::payload;
        }
        return;
      case State::payload:
        payload_[received_++] = byte;
        if (received_ == length_) state_ = State::checksum;
        return;
      case State::checksum: {
        state_ = State::start;
        const std::uint8_t expected = cpx_checksum(payload_.data(), length_);
        if (byte != expected) {
          error(events, frame_start_,
                "bad checksum " + detail::hex_byte(byte) + " (expected " + detail::hex_byte(expected) + ")");
        } else if (length_ < CpxHeader::size) {
          error(events, frame_start_, "frame of 1 byte has no room for the 2-byte CPX header");
        } else {
          const CpxHeader header = CpxHeader::from_bytes(payload_[0], payload_[1]);
          events.push_back({CpxStreamEvent::Kind::packet, frame_start_,
                            CpxPacket(header, payload_.data() + CpxHeader::size, length_ - CpxHeader::size), {}});
        }
        return;
      }
    }
  }

  static void error(std::vector<CpxStreamEvent>& events, std::size_t offset, std::string message) {
    events.push_back({CpxStreamEvent::Kind::error, offset, {}, std::move(message)});
  }

  State state_ = State::start;
  bool skipping_ = false;
  std::size_t offset_ = 0;
  std::size_t frame_start_ = 0;
  std::size_t length_ = 0;
  std::size_t received_ = 0;
  std::array<std::uint8_t, CpxPacket::max_payload_size> payload_{};
};

}  // namespace sceto::crazyflie
