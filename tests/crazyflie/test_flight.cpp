// The flight as sceto-crazyflie flies it, in-process: over a pseudo-terminal whose other end
// plays the Crazyflie (CPX with clear-to-send, and syslink), through the program's own serial
// port code, and against a recording link for the Ctrl-C paths.

#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdlib>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <catch2/catch.hpp>

#include <sceto/crazyflie.hpp>

#include "crazyflie_flight.hpp"
#include "crazyflie_link.hpp"
#include "serial_port.hpp"

namespace cf = sceto::crazyflie;
namespace ex = sceto_examples;
using namespace std::chrono_literals;

namespace {

const std::vector<ex::PlanPosition> test_plan = {{0.1, 0.0},  {0.2, 0.05}, {0.3, 0.1},  {0.4, 0.2},  {0.5, 0.3},
                                                 {0.6, 0.45}, {0.7, 0.6},  {0.75, 0.8}, {0.8, 1.0}, {0.85, 1.2}};
constexpr double test_altitude = 0.4;

// Both ends of a pseudo-terminal, the slave end held open (raw). SerialPort discards what
// arrived before it opened the device, so the Crazyflie's side starts writing only after that.
struct PseudoTerminal {
  int master = -1;
  int slave = -1;
  std::string slave_path;

  PseudoTerminal() {
    master = ::posix_openpt(O_RDWR | O_NOCTTY);
    REQUIRE(master >= 0);
    REQUIRE(::grantpt(master) == 0);
    REQUIRE(::unlockpt(master) == 0);
    slave_path = ::ptsname(master);
    slave = ::open(slave_path.c_str(), O_RDWR | O_NOCTTY);
    REQUIRE(slave >= 0);
    termios raw{};
    REQUIRE(::tcgetattr(slave, &raw) == 0);
    ::cfmakeraw(&raw);
    REQUIRE(::tcsetattr(slave, TCSANOW, &raw) == 0);
  }
  ~PseudoTerminal() {
    ::close(slave);
    ::close(master);
  }
  PseudoTerminal(const PseudoTerminal&) = delete;
  PseudoTerminal& operator=(const PseudoTerminal&) = delete;
};

void write_all(int fd, const std::uint8_t* bytes, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, bytes, size);
    if (n <= 0) return;
    bytes += n;
    size -= static_cast<std::size_t>(n);
  }
}

// What the Crazyflie's side of the link saw.
struct CrazyflieLog {
  std::vector<cf::CpxPacket> cpx_packets;  // every data frame, in order (CPX)
  std::vector<cf::CrtpPacket> crtp;        // the CRTP packets among them (or the syslink frames)
  int clear_to_send_from_host = 0;
  bool host_answered_before_first_frame = false;
  std::vector<std::string> errors;  // bad checksums and the like
};

// Reads the master end until notify-setpoint-stop arrives, or nothing has arrived for `quiet`,
// or 10 s have passed, so that it never hangs.
template <class OnBytes>
void read_link(int master, std::chrono::milliseconds quiet, OnBytes on_bytes) {
  using Clock = std::chrono::steady_clock;
  const auto give_up = Clock::now() + 10s;
  auto last_byte = Clock::now();
  std::uint8_t buffer[256];
  while (Clock::now() < give_up && Clock::now() - last_byte < quiet) {
    pollfd ready{master, POLLIN, 0};
    if (::poll(&ready, 1, 50) <= 0) continue;
    const ssize_t n = ::read(master, buffer, sizeof buffer);
    if (n <= 0) return;
    last_byte = Clock::now();
    if (on_bytes(buffer, static_cast<std::size_t>(n))) return;
  }
}

bool is_notify_stop(const cf::CrtpPacket& packet) { return cf::NotifySetpointStop::from_packet(packet).has_value(); }

// The Crazyflie's side of CPX: clear-to-send to start, the host's answer, then clear-to-send
// after each frame, for the first `frames_to_answer` frames only.
void play_cpx_crazyflie(int master, std::size_t frames_to_answer, CrazyflieLog& log) {
  write_all(master, cf::cpx_clear_to_send.data(), cf::cpx_clear_to_send.size());
  cf::CpxStreamDecoder decoder;
  std::vector<cf::CpxStreamEvent> events;
  read_link(master, 800ms, [&](const std::uint8_t* bytes, std::size_t size) {
    events.clear();
    decoder.feed(bytes, size, events);
    for (const auto& event : events) {
      if (event.kind == cf::CpxStreamEvent::Kind::clear_to_send) {
        ++log.clear_to_send_from_host;
        if (log.cpx_packets.empty()) log.host_answered_before_first_frame = true;
      } else if (event.kind == cf::CpxStreamEvent::Kind::error) {
        log.errors.push_back(event.error);
      } else {
        log.cpx_packets.push_back(event.packet);
        const std::string crtp_error = cf::cpx_crtp_error(event.packet);
        if (!crtp_error.empty()) log.errors.push_back(crtp_error);
        const auto crtp = crtp_error.empty() ? cf::crtp_from_cpx(event.packet) : std::nullopt;
        if (crtp) log.crtp.push_back(*crtp);
        if (log.cpx_packets.size() <= frames_to_answer) {
          write_all(master, cf::cpx_clear_to_send.data(), cf::cpx_clear_to_send.size());
        }
        if (crtp && is_notify_stop(*crtp)) return true;
      }
    }
    return false;
  });
}

void play_syslink_crazyflie(int master, CrazyflieLog& log) {
  cf::SyslinkStreamDecoder decoder;
  std::vector<cf::SyslinkStreamEvent> events;
  read_link(master, 800ms, [&](const std::uint8_t* bytes, std::size_t size) {
    events.clear();
    decoder.feed(bytes, size, events);
    for (const auto& event : events) {
      if (event.kind == cf::SyslinkStreamEvent::Kind::error) {
        log.errors.push_back(event.error);
      } else {
        log.crtp.push_back(event.packet);
        if (is_notify_stop(event.packet)) return true;
      }
    }
    return false;
  });
}

// Records when each packet was sent.
class TimedLink : public ex::CrtpLink {
 public:
  void send(const cf::CrtpPacket&) override { times.push_back(std::chrono::steady_clock::now()); }
  std::vector<std::chrono::steady_clock::time_point> times;
};

// A Crazyflie that sends nothing: each read waits its timeout and returns nothing; during read
// number press_during it presses Ctrl-C (counts an interrupt).
class SilentByteLink : public ex::ByteLink {
 public:
  SilentByteLink(volatile std::sig_atomic_t& interrupts, std::size_t press_during)
      : interrupts_(interrupts), press_during_(press_during) {}
  void write(const std::uint8_t*, std::size_t size) override { written += size; }
  std::size_t read(std::uint8_t*, std::size_t, std::chrono::milliseconds timeout) override {
    timeouts.push_back(timeout);
    std::this_thread::sleep_for(timeout);
    if (timeouts.size() == press_during_) interrupts_ = interrupts_ + 1;
    return 0;
  }
  std::vector<std::chrono::milliseconds> timeouts;
  std::size_t written = 0;

 private:
  volatile std::sig_atomic_t& interrupts_;
  std::size_t press_during_;
};

// Joins the Crazyflie's thread however the test leaves its scope.
struct Joined {
  std::thread thread;
  ~Joined() {
    if (thread.joinable()) thread.join();
  }
};

cf::CrtpPacket hover(float z) { return cf::to_packet(cf::HoverSetpoint{0.0f, 0.0f, 0.0f, z}); }

float landing_height(int i) { return static_cast<float>(test_altitude * (5 - i) / 5); }

// Take-off, the plan's positions in order, landing, stop, notify-setpoint-stop.
std::vector<cf::CrtpPacket> expected_flight(std::size_t plan_samples = test_plan.size()) {
  std::vector<cf::CrtpPacket> packets(15, hover(static_cast<float>(test_altitude)));
  for (std::size_t k = 0; k < plan_samples; ++k) {
    packets.push_back(cf::to_packet(cf::PositionSetpoint{static_cast<float>(test_plan[k].x),
                                                         static_cast<float>(test_plan[k].y),
                                                         static_cast<float>(test_altitude), 0.0f}));
  }
  for (int i = 0; i < 5; ++i) packets.push_back(hover(landing_height(i)));
  packets.push_back(cf::to_packet(cf::StopSetpoint{}));
  packets.push_back(cf::to_packet(cf::NotifySetpointStop{}));
  return packets;
}

std::vector<std::string> describe_all(const std::vector<cf::CrtpPacket>& packets) {
  std::vector<std::string> lines;
  for (const auto& packet : packets) lines.push_back(cf::to_string(cf::describe(packet)));
  return lines;
}

// Records packets and presses Ctrl-C (counts an interrupt) after given numbers of them.
class InterruptingLink : public ex::CrtpLink {
 public:
  InterruptingLink(volatile std::sig_atomic_t& interrupts, std::vector<std::size_t> press_after)
      : interrupts_(interrupts), press_after_(std::move(press_after)) {}
  void send(const cf::CrtpPacket& packet) override {
    packets.push_back(packet);
    for (const std::size_t n : press_after_) {
      if (packets.size() == n) interrupts_ = interrupts_ + 1;
    }
  }
  std::vector<cf::CrtpPacket> packets;

 private:
  volatile std::sig_atomic_t& interrupts_;
  std::vector<std::size_t> press_after_;
};

}  // namespace

TEST_CASE("a plan flown over CPX on a pseudo-terminal at 576000 baud") {
  PseudoTerminal pty;
  CrazyflieLog log;
  // The pty takes the rate through cfsetspeed with B576000; the port reads it back.
  ex::SerialPort port(pty.slave_path, 576000);
  CHECK(port.baud() == 576000);
  Joined crazyflie{std::thread([&] { play_cpx_crazyflie(pty.master, 1000, log); })};

  ex::CpxLink link(port, 500ms);
  volatile std::sig_atomic_t interrupts = 0;
  REQUIRE(link.connect(3000ms, interrupts));
  ex::RealTimePacer pacer(0.01);
  const auto start = std::chrono::steady_clock::now();
  const ex::FlightReport report = ex::fly_plan(link, test_plan, 0.1, ex::FlightSettings{test_altitude}, pacer, interrupts);
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  crazyflie.thread.join();

  CHECK(report.end == ex::FlightEnd::completed);
  CHECK(report.takeoff_setpoints == 15);
  CHECK(report.plan_setpoints == 10);
  CHECK(report.landing_setpoints == 5);
  // The schedule's last setpoint is at (1.5 + 10 * 0.1 + 0.5) s, scaled by 0.01.
  CHECK(elapsed >= 0.030);
  CHECK(log.errors.empty());
  CHECK(log.clear_to_send_from_host == 1);
  CHECK(log.host_answered_before_first_frame);
  REQUIRE(log.cpx_packets.size() >= 2);
  CHECK(log.cpx_packets[0] == cf::cpx_route_crtp_to_link());
  CHECK(log.cpx_packets[1] == cf::cpx_client_connected());
  CHECK(log.cpx_packets.size() == 2 + log.crtp.size());
  CHECK(describe_all(log.crtp) == describe_all(expected_flight()));
  CHECK(log.crtp == expected_flight());
}

TEST_CASE("a plan flown over syslink on a pseudo-terminal at 512000 baud") {
  PseudoTerminal pty;
  CrazyflieLog log;
  // 512000 has no Bxxx constant, so this goes through termios2 with BOTHER.
  ex::SerialPort port(pty.slave_path, 512000);
  CHECK(port.baud() == 512000);
  Joined crazyflie{std::thread([&] { play_syslink_crazyflie(pty.master, log); })};
  ex::SyslinkLink link(port);
  ex::RealTimePacer pacer(0.01);
  volatile std::sig_atomic_t interrupts = 0;
  const ex::FlightReport report = ex::fly_plan(link, test_plan, 0.1, ex::FlightSettings{test_altitude}, pacer, interrupts);
  crazyflie.thread.join();

  CHECK(report.end == ex::FlightEnd::completed);
  CHECK(log.errors.empty());
  CHECK(log.crtp == expected_flight());
}

TEST_CASE("a Crazyflie that stops granting clear-to-send mid-flight loses the link and stops the stream") {
  PseudoTerminal pty;
  CrazyflieLog log;
  // Two bring-up frames, 15 take-off setpoints and plan samples 1 to 3 are answered; sample 4
  // arrives and is not, so sample 5 is never sent.
  const std::size_t answered = 2 + 15 + 3;
  ex::SerialPort port(pty.slave_path, 576000);
  Joined crazyflie{std::thread([&] { play_cpx_crazyflie(pty.master, answered, log); })};

  ex::CpxLink link(port, 500ms);
  volatile std::sig_atomic_t interrupts = 0;
  REQUIRE(link.connect(3000ms, interrupts));
  ex::RealTimePacer pacer(0.01);
  const auto start = std::chrono::steady_clock::now();
  std::string message;
  try {
    ex::fly_plan(link, test_plan, 0.1, ex::FlightSettings{test_altitude}, pacer, interrupts);
  } catch (const ex::LinkLost& error) {
    message = error.what();
  }
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  crazyflie.thread.join();

  CHECK_THAT(message, Catch::Contains("no clear-to-send from the Crazyflie within 500 ms"));
  CHECK_THAT(message, Catch::Contains("after frame 21; streaming stopped at plan sample 5 of 10"));
  CHECK(waited >= 0.5);
  CHECK(log.errors.empty());
  CHECK(log.cpx_packets.size() == answered + 1);
  const auto expected = expected_flight();
  CHECK(log.crtp == std::vector<cf::CrtpPacket>(expected.begin(), expected.begin() + 15 + 4));
}

TEST_CASE("no clear-to-send after opening the link fails the start-up") {
  PseudoTerminal pty;
  ex::SerialPort port(pty.slave_path, 576000);
  ex::CpxLink link(port, 500ms);
  volatile std::sig_atomic_t interrupts = 0;
  CHECK_THROWS_WITH(link.connect(100ms, interrupts), Catch::Contains("within 100 ms after opening the link"));
  pollfd sent{pty.master, POLLIN, 0};
  CHECK(::poll(&sent, 1, 0) == 0);  // the host sent nothing
}

TEST_CASE("a clear-to-send that arrived before the device was opened is stale and discarded") {
  PseudoTerminal pty;
  write_all(pty.master, cf::cpx_clear_to_send.data(), cf::cpx_clear_to_send.size());
  pollfd queued{pty.slave, POLLIN, 0};
  REQUIRE(::poll(&queued, 1, 1000) == 1);  // the FF 00 waits in the device's input queue
  ex::SerialPort port(pty.slave_path, 576000);
  ex::CpxLink link(port, 500ms);
  volatile std::sig_atomic_t interrupts = 0;
  CHECK_THROWS_WITH(link.connect(200ms, interrupts), Catch::Contains("within 200 ms after opening the link"));
  pollfd sent{pty.master, POLLIN, 0};
  CHECK(::poll(&sent, 1, 0) == 0);  // the host sent nothing
}

TEST_CASE("Ctrl-C while waiting for the first clear-to-send ends the start-up at once, sending nothing") {
  volatile std::sig_atomic_t interrupts = 0;
  // A Crazyflie that never answers; Ctrl-C comes during the third read, as a signal that
  // lands just before a read starts, so that the read does not return early.
  SilentByteLink bytes(interrupts, 3);
  ex::CpxLink link(bytes, 500ms);
  CHECK_FALSE(link.connect(5000ms, interrupts));
  CHECK(bytes.timeouts.size() == 3);
  for (const auto timeout : bytes.timeouts) CHECK(timeout <= ex::CpxLink::interrupt_poll);
  CHECK(bytes.written == 0);
}

TEST_CASE("the schedule starts with the flight, not with the pacer, so a slow start-up causes no burst") {
  ex::RealTimePacer pacer(0.1);
  std::this_thread::sleep_for(500ms);  // a handshake slower than the whole scaled flight
  TimedLink link;
  volatile std::sig_atomic_t interrupts = 0;
  ex::fly_plan(link, test_plan, 0.1, ex::FlightSettings{test_altitude}, pacer, interrupts);
  REQUIRE(link.times.size() == 15 + 10 + 5 + 2);
  // The last landing setpoint is due 1.5 + 10 * 0.1 + 0.4 = 2.9 s, 0.29 s at time scale 0.1,
  // after the first take-off setpoint (less however late that one went out); a schedule running
  // since the pacer was made would send them all at once.
  const double span = std::chrono::duration<double>(link.times[15 + 10 + 4] - link.times[0]).count();
  CHECK(span >= 0.25);
}

TEST_CASE("a device that is not there, or not a terminal, is refused with its name") {
  CHECK_THROWS_WITH(ex::SerialPort("/nonexistent/ttyUSB9", 576000),
                    Catch::StartsWith("cannot open /nonexistent/ttyUSB9: No such file"));
  CHECK_THROWS_WITH(ex::SerialPort("/dev/null", 576000), Catch::Contains("/dev/null is not a serial device"));
}

TEST_CASE("the dry run records the host's handshake answer and the bring-up before the flight") {
  ex::RecordingLink bytes;
  ex::CpxLink link(bytes, 500ms);
  volatile std::sig_atomic_t interrupts = 0;
  REQUIRE(link.connect(500ms, interrupts));
  ex::NoPacing pacer;
  ex::fly_plan(link, test_plan, 0.1, ex::FlightSettings{test_altitude}, pacer, interrupts);
  const std::vector<std::uint8_t> start(bytes.bytes().begin(), bytes.bytes().begin() + 16);
  CHECK(start == std::vector<std::uint8_t>{0xFF, 0x00, 0xFF, 0x04, 0x19, 0x01, 0x21, 0x01, 0xC3, 0xFF, 0x04, 0x19,
                                           0x01, 0x20, 0x01, 0xC2});
  // 2 + 1 + 2 + 17 + 1 bytes per setpoint frame, 2 + 1 + 2 + 1 + 1 for stop, 2 + 1 + 2 + 5 + 1 for notify.
  CHECK(bytes.bytes().size() == 16 + 30 * 23 + 7 + 11);
}

TEST_CASE("Ctrl-C during the plan lands at once: hover setpoints sinking, then stop and notify-setpoint-stop") {
  volatile std::sig_atomic_t interrupts = 0;
  InterruptingLink link(interrupts, {15 + 3});
  ex::NoPacing pacer;
  const ex::FlightReport report = ex::fly_plan(link, test_plan, 0.1, ex::FlightSettings{test_altitude}, pacer, interrupts);
  CHECK(report.end == ex::FlightEnd::landed_on_interrupt);
  CHECK(report.plan_setpoints == 3);
  CHECK(link.packets == expected_flight(3));
}

TEST_CASE("a second Ctrl-C during the landing stops the motors at once") {
  volatile std::sig_atomic_t interrupts = 0;
  InterruptingLink link(interrupts, {15 + 3, 15 + 3 + 2});
  ex::NoPacing pacer;
  const ex::FlightReport report = ex::fly_plan(link, test_plan, 0.1, ex::FlightSettings{test_altitude}, pacer, interrupts);
  CHECK(report.end == ex::FlightEnd::stopped_on_interrupt);
  CHECK(report.landing_setpoints == 2);
  const auto full = expected_flight(3);
  std::vector<cf::CrtpPacket> expected(full.begin(), full.begin() + 15 + 3 + 2);
  expected.push_back(cf::to_packet(cf::StopSetpoint{}));
  expected.push_back(cf::to_packet(cf::NotifySetpointStop{}));
  CHECK(link.packets == expected);
}

TEST_CASE("Ctrl-C before take-off sends nothing; during take-off it lands") {
  volatile std::sig_atomic_t interrupts = 1;
  InterruptingLink untouched(interrupts, {});
  ex::NoPacing pacer;
  CHECK(ex::fly_plan(untouched, test_plan, 0.1, ex::FlightSettings{test_altitude}, pacer, interrupts).end ==
        ex::FlightEnd::not_started);
  CHECK(untouched.packets.empty());

  interrupts = 0;
  InterruptingLink link(interrupts, {4});
  const ex::FlightReport report = ex::fly_plan(link, test_plan, 0.1, ex::FlightSettings{test_altitude}, pacer, interrupts);
  CHECK(report.end == ex::FlightEnd::landed_on_interrupt);
  CHECK(report.takeoff_setpoints == 4);
  CHECK(report.plan_setpoints == 0);
  CHECK(link.packets.size() == 4 + 5 + 2);
  CHECK(link.packets[4] == hover(landing_height(0)));
}
