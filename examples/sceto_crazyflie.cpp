// sceto-crazyflie: flies a plan written by sceto-plan on a Crazyflie wired to a serial port
// (CPX over UART2 for current firmware, syslink for firmware before 2022.09), or writes the
// bytes it would send (--dry-run), or prints such a stream frame by frame (--decode).
//
// The whole plan is checked before the device is opened. Exit codes: 0 flown (or written, or
// decoded without errors); 2 bad input (an unreadable or unsafe plan, a bad option, a --dry-run
// FILE that exists, a stream with framing errors), nothing sent or written; 1 the device could
// not be opened or configured, or the --dry-run FILE not written; 4 the link failed (no
// clear-to-send at the handshake, or in flight) and streaming stopped. Ctrl-C, SIGTERM or a
// hang-up lands the Crazyflie (a second Ctrl-C stops the motors), or before take-off sends
// nothing; the program then ends by that signal (a shell reports 130 for Ctrl-C), whatever
// else its run met.

#include <array>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <memory>
#include <string>
#include <system_error>
#include <vector>

#include <CLI/CLI.hpp>

#include <sceto/sceto.hpp>

#include "cli_options.hpp"
#include "crazyflie_flight.hpp"
#include "crazyflie_link.hpp"
#include "crazyflie_stream.hpp"
#include "exit_codes.hpp"
#include "flight_plan.hpp"
#include "input_file.hpp"
#include "json_reader.hpp"
#include "output_directory.hpp"
#include "serial_port.hpp"
#include "stop_request.hpp"

namespace {

using namespace sceto_examples;

// Wait for clear-to-send at most this long before each frame (CPX).
constexpr std::chrono::milliseconds clear_to_send_timeout{500};
// The Crazyflie's first clear-to-send may take a moment after the port opens.
constexpr std::chrono::milliseconds handshake_timeout{3000};
constexpr unsigned cpx_baud = 576000;
constexpr unsigned syslink_baud = 512000;

volatile std::sig_atomic_t interrupt_count = 0;
// The first signal counted, which the program ends by once the Crazyflie is down.
volatile std::sig_atomic_t interrupting_signal = 0;

// The first signal lands; only a second Ctrl-C stops the motors, since a closed terminal or an
// ssh session that drops sends its hang-up more than once, and a kill may be repeated.
extern "C" void count_interrupt(int signal_number) {
  if (interrupting_signal == 0) {
    interrupting_signal = signal_number;
    interrupt_count = 1;
  } else if (signal_number == SIGINT) {
    interrupt_count = 2;
  }
}

// Counts Ctrl-C, SIGTERM and hang-ups while it lives. Each of them lands the Crazyflie: a
// terminal that closes or a kill would otherwise end the program in flight, and the firmware's
// watchdog stops the motors in the air 2 s after the last setpoint. Without SA_RESTART, so that
// a blocked read returns. A signal ignored when the program started (run with nohup, say) stays
// ignored.
class InterruptCounter {
 public:
  InterruptCounter() {
    struct sigaction action {};
    action.sa_handler = count_interrupt;
    sigemptyset(&action.sa_mask);
    for (const int signal_number : signals) sigaddset(&action.sa_mask, signal_number);
    for (std::size_t i = 0; i < signals.size(); ++i) {
      sigaction(signals[i], nullptr, &previous_[i]);
      if (previous_[i].sa_handler != SIG_IGN) sigaction(signals[i], &action, nullptr);
    }
  }
  ~InterruptCounter() {
    for (std::size_t i = 0; i < signals.size(); ++i) sigaction(signals[i], &previous_[i], nullptr);
  }
  InterruptCounter(const InterruptCounter&) = delete;
  InterruptCounter& operator=(const InterruptCounter&) = delete;

 private:
  static constexpr std::array<int, 3> signals{SIGINT, SIGTERM, SIGHUP};
  std::array<struct sigaction, signals.size()> previous_{};
};

// The program's end: by the signal that stopped the flight, once one has, whatever else the run
// met, so that a script or loop that started it stops too; with code otherwise.
int end_with(int code) { return interrupting_signal != 0 ? end_by_signal(interrupting_signal) : code; }

// How the output names what stopped the flight.
std::string interruption(int signal_number) {
  if (signal_number == SIGTERM) return "SIGTERM";
  if (signal_number == SIGHUP) return "a hang-up";
  return "Ctrl-C";
}

// A plan of 100 000 samples, the longest a scenario has, takes some 10 MB as CSV, and its stream
// less: 256 MiB is far beyond either.
constexpr std::size_t max_input_bytes = std::size_t{256} << 20;

// Whole or not at all (write_output_files), so that a failed write keeps what was there, and
// without replace so does a file that appeared during the flight.
void write_file(const std::string& path, const std::vector<std::uint8_t>& bytes, bool replace) {
  const std::filesystem::path file(path);
  const std::filesystem::path directory = file.has_parent_path() ? file.parent_path() : std::filesystem::path(".");
  sceto_examples::write_output_files(directory, {{file.filename().string(), std::string(bytes.begin(), bytes.end())}},
                                     replace);
}

struct Options {
  std::string plan;
  std::string device = "/dev/ttyUSB0";
  unsigned baud = cpx_baud;
  std::string framing = "cpx";
  double altitude = 0.4;
  int robot = 0;
  std::string geofence;
  double max_speed = 2.0;
  std::string dry_run;
  bool force = false;
  std::string decode;
  double time_scale = 1.0;
};

int decode(const Options& options, bool framing_given) {
  std::vector<std::uint8_t> stream;
  try {
    const std::string bytes = read_input_file(options.decode, max_input_bytes, "a stream");
    stream.assign(bytes.begin(), bytes.end());
  } catch (const std::exception& error) {
    std::fprintf(stderr, "sceto-crazyflie: %s: %s\n", options.decode.c_str(), error.what());
    return exit_bad_input;
  }
  const Framing framing = framing_given ? (options.framing == "syslink" ? Framing::syslink : Framing::cpx)
                                        : detect_framing(stream);
  if (stream.empty()) {
    std::fprintf(stderr, "sceto-crazyflie: %s: the stream is empty\n", options.decode.c_str());
    return exit_bad_input;
  }
  const int errors = decode_stream(stream, framing, [](const std::string& line) { std::printf("%s\n", line.c_str()); });
  if (errors > 0) {
    std::fprintf(stderr, "sceto-crazyflie: %s: %d framing error%s in %zu bytes\n", options.decode.c_str(), errors,
                 errors == 1 ? "" : "s", stream.size());
    return exit_bad_input;
  }
  return exit_success;
}

void check_options(const Options& options) {
  // Below a centimetre the drone would sit on the floor (and 1e-300 went out as 0).
  if (!(options.altitude >= 0.01 && options.altitude <= 2.0)) {
    throw InputError("--altitude: must lie in [0.01, 2] m, got " + detail::format_number(options.altitude));
  }
  if (!(options.max_speed > 0.0 && std::isfinite(options.max_speed))) {
    throw InputError("--max-speed: must be a positive number of m/s, got " + detail::format_number(options.max_speed));
  }
  if (!(options.time_scale > 0.0 && options.time_scale <= 1.0)) {
    throw InputError("--time-scale: must lie in (0, 1], got " + detail::format_number(options.time_scale));
  }
  if (options.baud == 0) throw InputError("--baud: must be positive");
  if (options.robot < 0) throw InputError("--robot: must be a robot index, 0 or more");
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  CLI::App app{"Flies a plan.csv written by sceto-plan on a Crazyflie wired to a serial port (CPX or syslink over\n"
               "UART2): take-off, the plan as position setpoints, landing. The whole plan is checked first."};
  auto* plan_option = app.add_option("--plan", options.plan, "plan.csv written by sceto-plan");
  auto* device_option = app.add_option("--device", options.device, "Serial device wired to the Crazyflie's UART2")->capture_default_str();
  auto* baud_option = app.add_option("--baud", options.baud, "Baud rate; default 576000 for cpx, 512000 for syslink")
                          ->check(sceto_examples::non_empty_value());
  auto* framing_option = app.add_option("--framing", options.framing, "cpx (current firmware) or syslink (before 2022.09)")
                             ->capture_default_str()
                             ->check(CLI::IsMember({"cpx", "syslink"}));
  auto* altitude_option = app.add_option("--altitude", options.altitude, "Flight height in m")
                              ->capture_default_str()
                              ->check(sceto_examples::non_empty_value());
  auto* robot_option = app.add_option("--robot", options.robot, "Which robot of a multi-robot plan to fly")
                           ->capture_default_str()
                           ->check(sceto_examples::non_empty_value());
  auto* geofence_option = app.add_option("--geofence", options.geofence,
                 "xmin,xmax,ymin,ymax in m: every sample must lie inside; default 0,3.5,-1,3.5, the workspace "
                 "of the default scenario (examples/data/cluttered_lab.json)");
  auto* max_speed_option =
      app.add_option("--max-speed", options.max_speed, "Fastest allowed move between samples as flown (at --time-scale), m/s")
          ->capture_default_str()
          ->check(sceto_examples::non_empty_value());
  auto* dry_run_option =
      app.add_option("--dry-run", options.dry_run, "Write the bytes the device would receive to FILE; open no device");
  auto* force_option = app.add_flag("--force", options.force, "Overwrite an existing --dry-run FILE");
  auto* decode_option = app.add_option("--decode", options.decode, "Print a recorded stream (e.g. a --dry-run FILE) frame by frame");
  auto* time_scale_option =
      app.add_option("--time-scale", options.time_scale,
                     "Multiply every wait by this factor in (0, 1], for tests; the speed check divides by it")
          ->capture_default_str()
          ->check(sceto_examples::non_empty_value());
  decode_option->excludes(plan_option)->excludes(dry_run_option);
  // Options that do nothing with --decode would otherwise be ignored without a word.
  for (auto* flight_option : {device_option, baud_option, altitude_option, robot_option, geofence_option, max_speed_option,
                              force_option, time_scale_option}) {
    decode_option->excludes(flight_option);
  }
  // --force overwrites a dry run's file alone; without --dry-run, the program would fly.
  force_option->needs(dry_run_option);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    if (error.get_exit_code() == 0) return app.exit(error);  // --help
    std::fprintf(stderr, "sceto-crazyflie: %s (see --help)\n", error.what());
    return exit_bad_input;
  }
  if (decode_option->count() > 0) return decode(options, framing_option->count() > 0);
  const bool syslink = options.framing == "syslink";
  if (baud_option->count() == 0) options.baud = syslink ? syslink_baud : cpx_baud;

  FlightPlan plan;
  FlightLimits limits;
  try {
    if (options.plan.empty()) throw InputError("--plan FILE is required (or --decode FILE)");
    check_options(options);
    limits.max_speed = options.max_speed;
    limits.time_scale = options.time_scale;
    if (geofence_option->count() > 0) {
      limits.geofence = parse_geofence(options.geofence);
      limits.geofence_given = true;
    }
    if (dry_run_option->count() > 0 && options.dry_run.empty()) throw InputError("--dry-run: the path is empty");
  } catch (const std::exception& error) {
    std::fprintf(stderr, "sceto-crazyflie: %s\n", error.what());
    return exit_bad_input;
  }
  try {
    plan = read_flight_plan(read_input_file(options.plan, max_input_bytes, "a plan"), options.robot);
    check_flight_plan(plan, limits);
  } catch (const std::exception& error) {
    std::fprintf(stderr, "sceto-crazyflie: %s: %s\n", options.plan.c_str(), error.what());
    return exit_bad_input;
  }
  const bool dry_run = dry_run_option->count() > 0;
  if (dry_run) {
    // A symbolic link counts, even one to nothing: writing through it would create its target.
    std::error_code error;
    const auto type = std::filesystem::symlink_status(options.dry_run, error).type();
    const char* problem = nullptr;
    if (error && type != std::filesystem::file_type::not_found) {
      std::fprintf(stderr, "sceto-crazyflie: --dry-run %s: %s\n", options.dry_run.c_str(), error.message().c_str());
      return exit_bad_input;
    }
    std::filesystem::path parent = std::filesystem::path(options.dry_run).parent_path();
    if (parent.empty()) parent = ".";
    if (std::filesystem::is_directory(options.dry_run, error)) {
      problem = "is a directory";
    } else if (!std::filesystem::is_directory(parent, error)) {
      problem = "is in no directory: its parent does not exist or is not a directory";
    } else if (type != std::filesystem::file_type::not_found &&
               std::filesystem::equivalent(options.dry_run, options.plan, error)) {
      problem = "is the --plan file; the stream would overwrite the plan";
    } else if (!options.force && type != std::filesystem::file_type::not_found) {
      problem = "already exists; pass --force to overwrite it";
    }
    if (problem != nullptr) {
      std::fprintf(stderr, "sceto-crazyflie: %s %s\n", options.dry_run.c_str(), problem);
      return exit_bad_input;
    }
  }

  std::vector<PlanPosition> positions;
  for (const FlightSample& sample : plan.samples) positions.push_back({sample.x, sample.y});
  std::unique_ptr<ByteLink> bytes;
  try {
    if (dry_run) {
      bytes = std::make_unique<RecordingLink>();
    } else {
      bytes = std::make_unique<SerialPort>(options.device, options.baud);
    }
  } catch (const std::exception& error) {
    std::fprintf(stderr, "sceto-crazyflie: %s\n", error.what());
    return exit_write_failure;
  }
  // Ctrl-C is counted from before the flight is announced, so that one pressed during the
  // handshake, however early, ends the program with nothing flown.
  const InterruptCounter interrupts;
  const std::string destination =
      dry_run ? "dry run to " + options.dry_run : options.device + " at " + std::to_string(options.baud) + " baud";
  std::printf("sceto-crazyflie: %s: %zu samples of robot %d, %g s apart, at %g m; %s, %s\n", options.plan.c_str(),
              positions.size(), options.robot, plan.dt, options.altitude, syslink ? "syslink" : "cpx",
              destination.c_str());
  std::fflush(stdout);

  FlightReport report;
  {
    NoPacing no_pacing;
    RealTimePacer real_time(options.time_scale);
    Pacer& pacer = dry_run ? static_cast<Pacer&>(no_pacing) : real_time;
    try {
      std::unique_ptr<CrtpLink> link;
      bool connected = true;
      if (syslink) {
        link = std::make_unique<SyslinkLink>(*bytes);
      } else {
        auto cpx = std::make_unique<CpxLink>(*bytes, clear_to_send_timeout);
        connected = cpx->connect(handshake_timeout, interrupt_count);
        link = std::move(cpx);
      }
      // The schedule starts with the first take-off setpoint, however long the handshake took.
      if (connected) {
        report = fly_plan(*link, positions, plan.dt, FlightSettings{options.altitude}, pacer, interrupt_count);
      }
    } catch (const LinkLost& error) {
      std::fprintf(stderr, "sceto-crazyflie: link lost: %s\n", error.what());
      return end_with(exit_link_lost);
    }
  }

  if (dry_run) {
    try {
      write_file(options.dry_run, static_cast<const RecordingLink&>(*bytes).bytes(), options.force);
    } catch (const std::exception& error) {
      std::fprintf(stderr, "sceto-crazyflie: %s\n", error.what());
      return end_with(exit_write_failure);
    }
  }
  const std::string cause = interruption(interrupting_signal);
  const std::string endings[] = {"flown", "landed early on " + cause, "motors stopped on a second Ctrl-C after " + cause,
                                 "not started, " + cause + " before take-off"};
  std::printf("sceto-crazyflie: %s: %d take-off, %d position and %d landing setpoints%s\n",
              endings[static_cast<int>(report.end)].c_str(), report.takeoff_setpoints, report.plan_setpoints,
              report.landing_setpoints, report.end == FlightEnd::not_started ? "" : ", stop, notify-setpoint-stop");
  return end_with(exit_success);
}
