#pragma once

// Syslink framing of CRTP, as firmware before 2022.09 took it over UART2 at 512 000 baud
// (Bitcraze firmware/client library, CRTP protocol version 12): 0xBC 0xCF, type 0x00 (a raw
// radio packet, that is CRTP), length = 1 + data length, the CRTP header and data, then two
// checksum bytes (c0 += b, c1 += c0, mod 256, over type, length, header and data). There is
// no flow control.

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <sceto/crazyflie/crtp.hpp>

namespace sceto::crazyflie {

constexpr std::array<std::uint8_t, 2> syslink_start{0xBC, 0xCF};
constexpr std::uint8_t syslink_radio_raw = 0x00;
// A CRTP header byte and its payload.
constexpr std::size_t syslink_max_crtp_length = 1 + CrtpPacket::max_payload_size;

// The two running sums over the bytes from type to the end of the data.
inline std::array<std::uint8_t, 2> syslink_checksum(const std::uint8_t* bytes, std::size_t size) {
  std::uint8_t c0 = 0;
  std::uint8_t c1 = 0;
  for (std::size_t i = 0; i < size; ++i) {
    c0 = static_cast<std::uint8_t>(c0 + bytes[i]);
    c1 = static_cast<std::uint8_t>(c1 + c0);
  }
  return {c0, c1};
}

inline std::vector<std::uint8_t> syslink_frame(const CrtpPacket& packet) {
  std::array<std::uint8_t, 6 + syslink_max_crtp_length> bytes{};
  const std::size_t length = 1 + packet.payload_size();
  bytes[0] = syslink_start[0];
  bytes[1] = syslink_start[1];
  bytes[2] = syslink_radio_raw;
  bytes[3] = static_cast<std::uint8_t>(length);
  bytes[4] = packet.header();
  std::copy(packet.payload(), packet.payload() + packet.payload_size(), bytes.begin() + 5);
  const auto checksum = syslink_checksum(bytes.data() + 2, 2 + length);
  bytes[4 + length] = checksum[0];
  bytes[5 + length] = checksum[1];
  return std::vector<std::uint8_t>(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(6 + length));
}

// What a syslink byte stream holds, in order: CRTP packets and errors; offset is the stream
// offset of the frame's (or the offending byte's) first byte.
struct SyslinkStreamEvent {
  enum class Kind { packet, error };
  Kind kind = Kind::error;
  std::size_t offset = 0;
  CrtpPacket packet;  // Kind::packet
  std::string error;  // Kind::error
};

// Splits a byte stream, fed in pieces of any size, into CRTP packets. Bad bytes never throw:
// a bad checksum, a frame of another type, an impossible length, bytes between frames and a
// frame the stream cuts short are reported as errors, and decoding resumes at the next frame.
class SyslinkStreamDecoder {
 public:
  void feed(const std::uint8_t* bytes, std::size_t size, std::vector<SyslinkStreamEvent>& events) {
    for (std::size_t i = 0; i < size; ++i, ++offset_) consume(bytes[i], events);
  }

  // Reports a frame the end of the stream cut short.
  void finish(std::vector<SyslinkStreamEvent>& events) {
    if (state_ == State::start) return;
    const bool length_known = state_ != State::second_start && state_ != State::type && state_ != State::length;
    error(events, frame_start_,
          "truncated frame: the stream ends " + std::to_string(offset_ - frame_start_) + " bytes into a frame" +
              (length_known ? " of " + std::to_string(6 + length_) + " bytes" : ""));
    state_ = State::start;
  }

  // Bytes fed so far.
  std::size_t offset() const { return offset_; }

 private:
  enum class State { start, second_start, type, length, data, first_checksum, second_checksum };

  void consume(std::uint8_t byte, std::vector<SyslinkStreamEvent>& events) {
    switch (state_) {
      case State::start:
        if (byte == syslink_start[0]) {
          begin_frame();
        } else if (!skipping_) {
          error(events, offset_, "byte " + detail::hex_byte(byte) + " outside a frame; skipping to the next 0xBC 0xCF");
          skipping_ = true;
        }
        return;
      case State::second_start:
        if (byte == syslink_start[1]) {
          state_ = State::type;
        } else {
          error(events, frame_start_, "0xBC not followed by 0xCF");
          if (byte == syslink_start[0]) {
            begin_frame();
          } else {
            state_ = State::start;
            skipping_ = true;
          }
        }
        return;
      case State::type:
        body_[0] = byte;
        state_ = State::length;
        return;
      case State::length:
        if (byte > syslink_max_crtp_length) {
          error(events, frame_start_,
                "frame length " + std::to_string(byte) + " exceeds " + std::to_string(syslink_max_crtp_length) +
                    " (a CRTP header and 30 bytes)");
          state_ = State::start;
          return;
        }
        body_[1] = byte;
        length_ = byte;
        received_ = 0;
        state_ = length_ == 0 ? State::first_checksum : State::data;
        return;
      case State::data:
        body_[2 + received_++] = byte;
        if (received_ == length_) state_ = State::first_checksum;
        return;
      case State::first_checksum:
        first_checksum_ = byte;
        state_ = State::second_checksum;
        return;
      case State::second_checksum:
        state_ = State::start;
        finish_frame(byte, events);
        return;
    }
  }

  void begin_frame() {
    frame_start_ = offset_;
    skipping_ = false;
    state_ = State::second_start;
  }

  void finish_frame(std::uint8_t second_checksum, std::vector<SyslinkStreamEvent>& events) {
    const auto expected = syslink_checksum(body_.data(), 2 + length_);
    if (first_checksum_ != expected[0] || second_checksum != expected[1]) {
      error(events, frame_start_,
            "bad checksum " + detail::hex_byte(first_checksum_) + " " + detail::hex_byte(second_checksum) +
                " (expected " + detail::hex_byte(expected[0]) + " " + detail::hex_byte(expected[1]) + ")");
    } else if (body_[0] != syslink_radio_raw) {
      error(events, frame_start_, "frame type " + detail::hex_byte(body_[0]) + " is not CRTP (type 0x00)");
    } else if (length_ == 0) {
      error(events, frame_start_, "empty frame has no CRTP header");
    } else {
      events.push_back({SyslinkStreamEvent::Kind::packet, frame_start_,
                        CrtpPacket::from_header(body_[2], body_.data() + 3, length_ - 1), {}});
    }
  }

  static void error(std::vector<SyslinkStreamEvent>& events, std::size_t offset, std::string message) {
    events.push_back({SyslinkStreamEvent::Kind::error, offset, {}, std::move(message)});
  }

  State state_ = State::start;
  bool skipping_ = false;
  std::size_t offset_ = 0;
  std::size_t frame_start_ = 0;
  std::size_t length_ = 0;
  std::size_t received_ = 0;
  std::uint8_t first_checksum_ = 0;
  // Type, length, CRTP header and data: the bytes the checksum covers.
  std::array<std::uint8_t, 2 + syslink_max_crtp_length> body_{};
};

}  // namespace sceto::crazyflie
