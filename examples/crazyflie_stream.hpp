#pragma once

// A recorded byte stream to a Crazyflie, one line per frame, for --decode: what --dry-run
// wrote, or bytes captured off the wire.

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include <sceto/sceto.hpp>

namespace sceto_examples {

enum class Framing { cpx, syslink };

namespace detail {

inline std::string stream_offset(std::size_t offset) {
  char text[24];
  std::snprintf(text, sizeof text, "%6zu  ", offset);
  return text;
}

inline std::string hex_bytes(const std::uint8_t* bytes, std::size_t size) {
  std::string text;
  char byte[4];
  for (std::size_t i = 0; i < size; ++i) {
    std::snprintf(byte, sizeof byte, i == 0 ? "%02x" : " %02x", bytes[i]);
    text += byte;
  }
  return text;
}

inline std::string describe_cpx(const sceto::crazyflie::CpxPacket& packet) {
  namespace cf = sceto::crazyflie;
  const cf::CpxHeader& header = packet.header();
  std::string text = "cpx  " + cf::cpx_target_name(header.destination) + "<-" + cf::cpx_target_name(header.source) +
                     " " + cf::cpx_function_name(header.function) + "  ";
  if (const auto crtp = cf::crtp_from_cpx(packet)) return text + cf::to_string(cf::describe(*crtp));
  text += hex_bytes(packet.data(), packet.data_size());
  if (packet == cf::cpx_route_crtp_to_link()) text += "  (route CRTP to this link)";
  if (packet == cf::cpx_client_connected()) text += "  (client connected)";
  return text;
}

}  // namespace detail

// The framing a stream starts with: syslink frames begin with 0xBC, CPX ones with 0xFF.
inline Framing detect_framing(const std::vector<std::uint8_t>& stream) {
  return !stream.empty() && stream[0] == sceto::crazyflie::syslink_start[0] ? Framing::syslink : Framing::cpx;
}

// Decodes the stream, calling emit(line) for each frame as it is found, and returns the number
// of errors (bad checksums, truncated frames, stray bytes, CRTP frames holding no CRTP packet).
// The bytes are fed in blocks, so that a long stream is printed as it goes rather than held as
// lines.
template <class Emit>
int decode_stream(const std::vector<std::uint8_t>& stream, Framing framing, Emit&& emit) {
  namespace cf = sceto::crazyflie;
  constexpr std::size_t block = 4096;
  int errors = 0;
  const auto error = [&](std::size_t offset, const std::string& message) {
    emit(detail::stream_offset(offset) + "error: " + message);
    ++errors;
  };
  const auto run = [&](auto& decoder, auto& events, auto&& describe) {
    for (std::size_t first = 0; first < stream.size(); first += block) {
      decoder.feed(stream.data() + first, std::min(block, stream.size() - first), events);
      for (const auto& event : events) describe(event);
      events.clear();
    }
    decoder.finish(events);
    for (const auto& event : events) describe(event);
  };
  if (framing == Framing::cpx) {
    cf::CpxStreamDecoder decoder;
    std::vector<cf::CpxStreamEvent> events;
    run(decoder, events, [&](const cf::CpxStreamEvent& event) {
      if (event.kind == cf::CpxStreamEvent::Kind::error) {
        error(event.offset, event.error);
      } else if (event.kind == cf::CpxStreamEvent::Kind::clear_to_send) {
        emit(detail::stream_offset(event.offset) + "clear-to-send");
      } else if (const std::string problem = cf::cpx_crtp_error(event.packet); !problem.empty()) {
        error(event.offset, problem);
      } else {
        emit(detail::stream_offset(event.offset) + detail::describe_cpx(event.packet));
      }
    });
  } else {
    cf::SyslinkStreamDecoder decoder;
    std::vector<cf::SyslinkStreamEvent> events;
    run(decoder, events, [&](const cf::SyslinkStreamEvent& event) {
      if (event.kind == cf::SyslinkStreamEvent::Kind::error) {
        error(event.offset, event.error);
      } else {
        emit(detail::stream_offset(event.offset) + "syslink  " + cf::to_string(cf::describe(event.packet)));
      }
    });
  }
  return errors;
}

}  // namespace sceto_examples
