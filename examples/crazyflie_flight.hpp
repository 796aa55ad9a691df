#pragma once

// A plan flown as the SC-ETO authors flew theirs (Bitcraze firmware/client library, CRTP
// protocol version 12): hover setpoints to take off, the plan's positions as position
// setpoints at the plan's rate, hover setpoints sinking to land, then a stop setpoint and
// notify-setpoint-stop. Every setpoint has its time on one absolute schedule, so waiting
// errors do not add up over a flight.

#include <chrono>
#include <csignal>
#include <cstddef>
#include <string>
#include <thread>
#include <vector>

#include <sceto/sceto.hpp>

#include "crazyflie_link.hpp"

namespace sceto_examples {

struct FlightSettings {
  double altitude = 0.4;            // m, the height of the whole flight
  double setpoint_interval = 0.1;   // s between take-off and landing setpoints, the firmware's 10 Hz
  int takeoff_setpoints = 15;       // 1.5 s
  int landing_setpoints = 5;        // 0.5 s, sinking from the altitude by equal steps
};

// Waits until a time on the flight's schedule, in seconds from its start.
class Pacer {
 public:
  virtual ~Pacer() = default;
  // Time 0 of the schedule is now: the flight starts.
  virtual void start() = 0;
  virtual void wait_until(double seconds) = 0;
};

// Real time, on the steady clock from start(); time_scale < 1 runs faster.
class RealTimePacer : public Pacer {
 public:
  explicit RealTimePacer(double time_scale = 1.0) : time_scale_(time_scale) {}
  void start() override { start_ = Clock::now(); }
  void wait_until(double seconds) override {
    std::this_thread::sleep_until(start_ + std::chrono::duration_cast<Clock::duration>(
                                               std::chrono::duration<double>(seconds * time_scale_)));
  }

 private:
  using Clock = std::chrono::steady_clock;
  double time_scale_;
  Clock::time_point start_;
};

// --dry-run: no waiting at all.
class NoPacing : public Pacer {
 public:
  void start() override {}
  void wait_until(double) override {}
};

enum class FlightEnd {
  completed,               // took off, flew every sample, landed
  landed_on_interrupt,     // Ctrl-C (or another stop signal): landed early
  stopped_on_interrupt,    // a second Ctrl-C: motors stopped where the Crazyflie was
  not_started,             // one before the first setpoint: nothing sent
};

struct FlightReport {
  FlightEnd end = FlightEnd::not_started;
  int takeoff_setpoints = 0;
  int plan_setpoints = 0;
  int landing_setpoints = 0;
};

struct PlanPosition {
  double x = 0.0;
  double y = 0.0;
};

// Flies positions, one every dt seconds, on a schedule that starts with the first take-off
// setpoint (pacer.start()), so that the time the link took to come up is not made up for by a
// burst of setpoints. interrupts is set by a signal handler, and looked at just before each
// setpoint goes out: 1 lands at once, 2 (a second Ctrl-C) stops the motors at once. Setpoints and samples are counted from 1 in messages. Throws
// LinkLost, saying where the flight was, when the link fails; nothing more is sent then.
inline FlightReport fly_plan(CrtpLink& link, const std::vector<PlanPosition>& positions, double dt,
                             const FlightSettings& settings, Pacer& pacer, const volatile std::sig_atomic_t& interrupts) {
  namespace cf = sceto::crazyflie;
  FlightReport report;
  if (interrupts > 0) return report;
  pacer.start();
  std::string phase;
  const auto send = [&](const cf::CrtpPacket& packet) {
    try {
      link.send(packet);
    } catch (const LinkLost& error) {
      throw LinkLost(std::string(error.what()) + "; streaming stopped " + phase);
    }
  };
  const auto stop = [&](FlightEnd end) {
    phase = "at the stop setpoint";
    send(cf::to_packet(cf::StopSetpoint{}));
    phase = "at notify-setpoint-stop";
    send(cf::to_packet(cf::NotifySetpointStop{}));
    report.end = end;
    return report;
  };
  const auto land = [&](double start, FlightEnd end) {
    const int n = settings.landing_setpoints;
    for (int i = 0; i < n; ++i) {
      pacer.wait_until(start + i * settings.setpoint_interval);
      if (interrupts > 1) return stop(FlightEnd::stopped_on_interrupt);
      phase = "during landing, at setpoint " + std::to_string(i + 1) + " of " + std::to_string(n);
      const auto z = static_cast<float>(settings.altitude * (n - i) / n);
      send(cf::to_packet(cf::HoverSetpoint{0.0f, 0.0f, 0.0f, z}));
      ++report.landing_setpoints;
    }
    pacer.wait_until(start + n * settings.setpoint_interval);
    return stop(interrupts > 1 ? FlightEnd::stopped_on_interrupt : end);
  };
  const auto interrupted = [&](double now) {
    return interrupts > 1 ? stop(FlightEnd::stopped_on_interrupt) : land(now, FlightEnd::landed_on_interrupt);
  };

  const auto altitude = static_cast<float>(settings.altitude);
  for (int i = 0; i < settings.takeoff_setpoints; ++i) {
    const double when = i * settings.setpoint_interval;
    pacer.wait_until(when);
    if (interrupts > 0) return i == 0 ? report : interrupted(when);
    phase = "during take-off, at setpoint " + std::to_string(i + 1) + " of " + std::to_string(settings.takeoff_setpoints);
    send(cf::to_packet(cf::HoverSetpoint{0.0f, 0.0f, 0.0f, altitude}));
    ++report.takeoff_setpoints;
  }
  const double plan_start = settings.takeoff_setpoints * settings.setpoint_interval;
  for (std::size_t k = 0; k < positions.size(); ++k) {
    const double when = plan_start + static_cast<double>(k) * dt;
    pacer.wait_until(when);
    if (interrupts > 0) return interrupted(when);
    phase = "at plan sample " + std::to_string(k + 1) + " of " + std::to_string(positions.size());
    send(cf::to_packet(cf::PositionSetpoint{static_cast<float>(positions[k].x), static_cast<float>(positions[k].y),
                                            altitude, 0.0f}));
    ++report.plan_setpoints;
  }
  return land(plan_start + static_cast<double>(positions.size()) * dt, FlightEnd::completed);
}

}  // namespace sceto_examples
