#pragma once

// The link to a Crazyflie: a byte stream (a serial port, or a recording for --dry-run) and
// the framing on it, CPX with its clear-to-send flow control or syslink without any
// (Bitcraze firmware/client library, CRTP protocol version 12).

#include <algorithm>
#include <array>
#include <chrono>
#include <csignal>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <sceto/sceto.hpp>

namespace sceto_examples {

// The Crazyflie stopped answering, or the device failed or closed: streaming cannot go on.
class LinkLost : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class ByteLink {
 public:
  virtual ~ByteLink() = default;
  // Writes every byte or throws LinkLost.
  virtual void write(const std::uint8_t* bytes, std::size_t size) = 0;
  // Reads what arrives within timeout, at most capacity bytes; 0 when nothing did. Throws
  // LinkLost when the device fails or closes.
  virtual std::size_t read(std::uint8_t* buffer, std::size_t capacity, std::chrono::milliseconds timeout) = 0;
};

// What --dry-run writes: every byte the device would receive, from a Crazyflie that grants
// clear-to-send whenever asked.
class RecordingLink : public ByteLink {
 public:
  void write(const std::uint8_t* bytes, std::size_t size) override { bytes_.insert(bytes_.end(), bytes, bytes + size); }
  std::size_t read(std::uint8_t* buffer, std::size_t capacity, std::chrono::milliseconds) override {
    if (capacity < sceto::crazyflie::cpx_clear_to_send.size()) return 0;
    buffer[0] = sceto::crazyflie::cpx_clear_to_send[0];
    buffer[1] = sceto::crazyflie::cpx_clear_to_send[1];
    return sceto::crazyflie::cpx_clear_to_send.size();
  }
  const std::vector<std::uint8_t>& bytes() const { return bytes_; }

 private:
  std::vector<std::uint8_t> bytes_;
};

// Sends CRTP packets to the flight controller in some framing.
class CrtpLink {
 public:
  virtual ~CrtpLink() = default;
  virtual void send(const sceto::crazyflie::CrtpPacket& packet) = 0;
};

// CPX over UART2: the host waits for the Crazyflie's clear-to-send before every frame and
// answers every frame the Crazyflie sends with one of its own.
class CpxLink : public CrtpLink {
 public:
  static constexpr std::chrono::milliseconds interrupt_poll{50};

  CpxLink(ByteLink& bytes, std::chrono::milliseconds clear_to_send_timeout)
      : bytes_(bytes), clear_to_send_timeout_(clear_to_send_timeout) {}

  // The start-up: wait for the Crazyflie's FF 00 and answer FF 00, then the two SYSTEM
  // packets that route CRTP over this link and announce the client. interrupts counts Ctrl-C
  // presses; every wait here ends as soon as it is non-zero, and connect returns false then,
  // having sent nothing more. Throws LinkLost when a clear-to-send does not come in time.
  bool connect(std::chrono::milliseconds handshake_timeout, const volatile std::sig_atomic_t& interrupts) {
    if (!wait_for_clear_to_send(handshake_timeout, "after opening the link", &interrupts)) return false;
    bytes_.write(sceto::crazyflie::cpx_clear_to_send.data(), sceto::crazyflie::cpx_clear_to_send.size());
    for (const auto& packet : {sceto::crazyflie::cpx_route_crtp_to_link(), sceto::crazyflie::cpx_client_connected()}) {
      if (!wait_for_clear_to_send(clear_to_send_timeout_, nullptr, &interrupts)) return false;
      write_frame(packet);
    }
    return true;
  }

  void send(const sceto::crazyflie::CrtpPacket& packet) override {
    send(sceto::crazyflie::cpx_packet_from_crtp(packet));
  }

  void send(const sceto::crazyflie::CpxPacket& packet) {
    wait_for_clear_to_send(clear_to_send_timeout_, nullptr, nullptr);
    write_frame(packet);
  }

 private:
  void write_frame(const sceto::crazyflie::CpxPacket& packet) {
    const std::vector<std::uint8_t> frame = sceto::crazyflie::cpx_frame(packet);
    clear_to_send_ = false;
    bytes_.write(frame.data(), frame.size());
    ++frames_sent_;
  }

  // Returns true once clear-to-send has come, false as soon as *interrupts (when given) is
  // non-zero; throws LinkLost when timeout passes first. With interrupts, reads wait at most
  // 50 ms, so that a Ctrl-C landing just before a read is seen soon after all.
  bool wait_for_clear_to_send(std::chrono::milliseconds timeout, const char* when,
                              const volatile std::sig_atomic_t* interrupts) {
    using Clock = std::chrono::steady_clock;
    const Clock::time_point deadline = Clock::now() + timeout;
    std::array<std::uint8_t, 128> buffer{};
    while (!clear_to_send_) {
      if (interrupts != nullptr && *interrupts > 0) return false;
      const auto remaining = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
      if (remaining.count() <= 0) {
        throw LinkLost("no clear-to-send from the Crazyflie within " + std::to_string(timeout.count()) + " ms " +
                       (when ? std::string(when) : "after frame " + std::to_string(frames_sent_)));
      }
      const std::size_t size =
          bytes_.read(buffer.data(), buffer.size(), interrupts != nullptr ? std::min(remaining, interrupt_poll) : remaining);
      events_.clear();
      decoder_.feed(buffer.data(), size, events_);
      for (const auto& event : events_) {
        if (event.kind == sceto::crazyflie::CpxStreamEvent::Kind::clear_to_send) {
          clear_to_send_ = true;
        } else if (event.kind == sceto::crazyflie::CpxStreamEvent::Kind::packet) {
          // A frame from the Crazyflie (console text, say): let it send the next one.
          bytes_.write(sceto::crazyflie::cpx_clear_to_send.data(), sceto::crazyflie::cpx_clear_to_send.size());
        }
      }
    }
    return true;
  }

  ByteLink& bytes_;
  std::chrono::milliseconds clear_to_send_timeout_;
  sceto::crazyflie::CpxStreamDecoder decoder_;
  std::vector<sceto::crazyflie::CpxStreamEvent> events_;
  bool clear_to_send_ = false;
  std::size_t frames_sent_ = 0;
};

// Syslink over UART2 (firmware before 2022.09): frames go out as they come.
class SyslinkLink : public CrtpLink {
 public:
  explicit SyslinkLink(ByteLink& bytes) : bytes_(bytes) {}
  void send(const sceto::crazyflie::CrtpPacket& packet) override {
    const std::vector<std::uint8_t> frame = sceto::crazyflie::syslink_frame(packet);
    bytes_.write(frame.data(), frame.size());
  }

 private:
  ByteLink& bytes_;
};

}  // namespace sceto_examples
