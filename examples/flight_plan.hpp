#pragma once

// The plan a Crazyflie flies, read from sceto-plan's plan.csv and checked in full before the
// first byte goes out: a row that cannot be flown safely is reported by its line (the header
// is line 1) and nothing is sent.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <sceto/sceto.hpp>

#include "json_reader.hpp"

namespace sceto_examples {

struct FlightSample {
  int line = 0;  // in the file, the header being line 1
  double t = 0.0;
  double x = 0.0;
  double y = 0.0;
};

// One robot's samples, in file order.
struct FlightPlan {
  std::vector<FlightSample> samples;
  double dt = 0.0;  // the spacing of t, checked to be even
  bool single_integrator = true;  // controls are velocities (no vx, vy columns)
  bool team = false;              // the file has a robot column
};

// The workspace the positions must stay in (m).
struct Geofence {
  double x_min = 0.0;
  double x_max = 0.0;
  double y_min = 0.0;
  double y_max = 0.0;
};

// The workspace of the project's default scenario (examples/data/cluttered_lab.json), the
// SC-ETO paper's cluttered lab: every sample must lie inside it unless --geofence gives another.
constexpr Geofence default_workspace{0.0, 3.5, -1.0, 3.5};

struct FlightLimits {
  Geofence geofence = default_workspace;
  bool geofence_given = false;  // --geofence, rather than the default workspace
  double max_speed = 2.0;       // m/s between consecutive samples, as flown
  // The flight runs time_scale times the plan's time (--time-scale), so its speeds are the
  // plan's divided by it.
  double time_scale = 1.0;
  // The firmware's watchdog wants setpoints at 10 Hz or faster (Bitcraze firmware/client
  // library, CRTP protocol version 12).
  double max_interval = 0.1;
};

namespace detail {

// The shortest text that reads back to the same double, so that a message never rounds a value
// onto the limit it breaks.
inline std::string format_number(double value) { return sceto::detail::format_number(value); }

// A measured value above a limit, in the fewest significant digits from 4 up that still read
// above it: 5 m/s, not the 4.999999999999999 that a division left, yet never the limit itself.
inline std::string format_above(double value, double limit) {
  char text[40];
  for (int digits = 4; digits < 17; ++digits) {
    std::snprintf(text, sizeof text, "%.*g", digits, value);
    if (std::strtod(text, nullptr) > limit) return text;
  }
  return format_number(value);
}

// A single integrator's speed is the norm of its control, so a scenario's per-axis control
// bound of at most --max-speed / sqrt(2) keeps every move of its plans below the limit (the
// paper's 6 m/s lets them reach some 3 m/s). Rounded down to centimetres per second. A double
// integrator's bound limits its acceleration, which says nothing of the speed.
inline std::string speed_advice(const FlightPlan& plan, const FlightLimits& limits) {
  const double bound = std::floor(limits.max_speed * limits.time_scale / std::sqrt(2.0) * 100.0) / 100.0;
  if (!plan.single_integrator || !(bound > 0.0)) return "";
  return std::string("; plan with ") + (plan.team ? "robots[i].control_bound " : "robot.control_bound ") +
         format_number(bound) + " or less, or pass a higher --max-speed";
}

inline std::vector<std::string> split_fields(const std::string& line) {
  std::vector<std::string> fields(1);
  for (const char c : line) {
    if (c == ',') {
      fields.emplace_back();
    } else {
      fields.back() += c;
    }
  }
  return fields;
}

inline std::string at_line(int line) { return "line " + std::to_string(line) + ": "; }

// The whole field as a finite number; empty, malformed and non-finite fields are errors.
inline double parse_number(const std::string& field, const std::string& name, int line) {
  if (field.empty()) throw InputError(at_line(line) + "missing value for " + name);
  char* end = nullptr;
  const double value = std::strtod(field.c_str(), &end);
  if (end != field.c_str() + field.size()) {
    throw InputError(at_line(line) + name + ": '" + field + "' is not a number");
  }
  if (!std::isfinite(value)) throw InputError(at_line(line) + name + " is " + field + ", not a finite number");
  return value;
}

inline long parse_integer(const std::string& field, const std::string& name, int line) {
  const double value = parse_number(field, name, line);
  if (value != std::floor(value) || value < 0 || value > 1e9) {
    throw InputError(at_line(line) + name + ": '" + field + "' is not a non-negative integer");
  }
  return static_cast<long>(value);
}

}  // namespace detail

// Reads the samples of one robot from plan.csv text: header step,t,x,y,ux,uy or
// step,t,x,y,vx,vy,ux,uy, with an optional robot column anywhere (robot 0 when there is none).
// Every row must have every field, as finite numbers, and each robot's last sample, alone, has
// empty control fields, as sceto-plan writes them; the text ends with a newline (blank lines
// after the last row are ignored, and so is a UTF-8 byte-order mark). A file cut short, at a
// row's end or inside one, so fails rather than flying part of a plan. Throws InputError naming
// the line.
inline FlightPlan read_flight_plan(const std::string& text, int robot) {
  const std::string byte_order_mark = "\xEF\xBB\xBF";
  const std::size_t first = text.compare(0, byte_order_mark.size(), byte_order_mark) == 0 ? byte_order_mark.size() : 0;
  std::vector<std::string> lines;
  std::string current;
  for (std::size_t i = first; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') {
      lines.push_back(current);
      current.clear();
    } else if (c == '\0') {
      // A message quoting the field would end at it.
      throw InputError(detail::at_line(static_cast<int>(lines.size()) + 1) + "a NUL character, which a plan cannot hold");
    } else if (c != '\r') {
      current += c;
    }
  }
  if (!current.empty()) {
    throw InputError(detail::at_line(static_cast<int>(lines.size()) + 1) +
                     "the file does not end with a newline; it may be cut short");
  }
  while (!lines.empty() && lines.back().empty()) lines.pop_back();
  if (lines.empty()) throw InputError(detail::at_line(1) + "the file is empty, expected a header");

  const std::vector<std::string> header = detail::split_fields(lines[0]);
  int robot_column = -1;
  std::vector<std::string> names;
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == "robot" && robot_column < 0) {
      robot_column = static_cast<int>(i);
    } else {
      names.push_back(header[i]);
    }
  }
  const std::vector<std::string> single = {"step", "t", "x", "y", "ux", "uy"};
  const std::vector<std::string> with_velocity = {"step", "t", "x", "y", "vx", "vy", "ux", "uy"};
  if (names != single && names != with_velocity) {
    throw InputError(detail::at_line(1) +
                     "expected the header step,t,x,y,ux,uy or step,t,x,y,vx,vy,ux,uy (with an optional robot "
                     "column), got '" + lines[0] + "'");
  }
  if (robot_column < 0 && robot != 0) {
    throw InputError("--robot " + std::to_string(robot) + ": the plan has no robot column, so its only robot is 0");
  }

  struct Row {
    FlightSample sample;
    long step = 0;
    bool has_control = false;
  };
  std::vector<Row> rows;
  std::set<long> robots;
  std::map<long, std::pair<int, bool>> last_rows;  // each robot's last line, and whether it has a control
  for (std::size_t index = 1; index < lines.size(); ++index) {
    const int line = static_cast<int>(index) + 1;
    const std::vector<std::string> fields = detail::split_fields(lines[index]);
    if (fields.size() != header.size()) {
      throw InputError(detail::at_line(line) + "expected " + std::to_string(header.size()) + " fields, got " +
                       std::to_string(fields.size()));
    }
    long row_robot = 0;
    std::vector<std::string> values;
    for (std::size_t i = 0; i < fields.size(); ++i) {
      if (static_cast<int>(i) == robot_column) {
        row_robot = detail::parse_integer(fields[i], "robot", line);
      } else {
        values.push_back(fields[i]);
      }
    }
    robots.insert(row_robot);
    Row row;
    last_rows[row_robot] = {line, false};
    row.sample.line = line;
    row.step = detail::parse_integer(values[0], "step", line);
    row.sample.t = detail::parse_number(values[1], "t", line);
    row.sample.x = detail::parse_number(values[2], "x", line);
    row.sample.y = detail::parse_number(values[3], "y", line);
    for (std::size_t i = 4; i + 2 < values.size(); ++i) detail::parse_number(values[i], names[i], line);
    const std::string& ux = values[values.size() - 2];
    const std::string& uy = values[values.size() - 1];
    row.has_control = !ux.empty() || !uy.empty();
    if (row.has_control) {
      detail::parse_number(ux, "ux", line);
      detail::parse_number(uy, "uy", line);
    }
    last_rows[row_robot].second = row.has_control;
    if (row_robot == robot) rows.push_back(row);
  }
  for (const auto& [each, last] : last_rows) {
    if (last.second) {
      throw InputError(detail::at_line(last.first) + "the last sample" +
                       (robot_column >= 0 ? " of robot " + std::to_string(each) : std::string()) +
                       " has a control, where sceto-plan leaves it empty; the file may be cut short");
    }
  }

  if (rows.empty()) {
    std::string list;
    for (const long r : robots) list += (list.empty() ? "" : ", ") + std::to_string(r);
    throw InputError("--robot " + std::to_string(robot) + ": the plan has no rows for robot " + std::to_string(robot) +
                     (list.empty() ? std::string(" (it has no rows at all)") : " (its robots are " + list + ")"));
  }
  if (rows.size() < 2) {
    throw InputError(detail::at_line(rows[0].sample.line) + "robot " + std::to_string(robot) +
                     " has a single sample; a flight needs at least two");
  }
  FlightPlan plan;
  plan.single_integrator = names == single;
  plan.team = robot_column >= 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Row& row = rows[i];
    if (i > 0 && row.step != rows[i - 1].step + 1) {
      throw InputError(detail::at_line(row.sample.line) + "step " + std::to_string(row.step) + " follows step " +
                       std::to_string(rows[i - 1].step) + "; steps must count up by one");
    }
    if (i + 1 < rows.size() && !row.has_control) {
      throw InputError(detail::at_line(row.sample.line) + "missing value for ux (only the last sample has no control)");
    }
    plan.samples.push_back(row.sample);
  }
  plan.dt = plan.samples[1].t - plan.samples[0].t;
  return plan;
}

// Checks that the plan can be flown: time increasing in even steps no longer than the
// firmware's setpoint interval, every position inside the geofence (the default workspace
// unless one is given), and every move between consecutive samples, at the flight's time
// scale, no faster than the speed limit. Throws InputError naming the line of the first sample
// that fails.
inline void check_flight_plan(const FlightPlan& plan, const FlightLimits& limits) {
  using detail::at_line;
  using detail::format_number;
  for (std::size_t i = 0; i < plan.samples.size(); ++i) {
    const FlightSample& s = plan.samples[i];
    if (i > 0) {
      const FlightSample& previous = plan.samples[i - 1];
      const double step = s.t - previous.t;
      if (!(step > 0.0)) {
        throw InputError(at_line(s.line) + "t = " + format_number(s.t) + " does not increase on the previous sample's " +
                         format_number(previous.t));
      }
      if (std::fabs(step - plan.dt) > 1e-6 * std::max(1.0, plan.dt)) {
        throw InputError(at_line(s.line) + "the time step " + format_number(step) + " s differs from the plan's first, " +
                         format_number(plan.dt) + " s; the samples must be evenly spaced");
      }
      // The same relative slack as the even spacing's, which float timestamps need.
      if (step > limits.max_interval * (1.0 + 1e-6)) {
        throw InputError(at_line(s.line) + "the time step " + format_number(step) + " s is longer than " +
                         format_number(limits.max_interval) + " s; the Crazyflie needs setpoints at 10 Hz or faster");
      }
    }
    const Geofence& g = limits.geofence;
    if (s.x < g.x_min || s.x > g.x_max || s.y < g.y_min || s.y > g.y_max) {
      throw InputError(at_line(s.line) + "(x, y) = (" + format_number(s.x) + ", " + format_number(s.y) +
                       ") lies outside the " + (limits.geofence_given ? "geofence" : "default workspace") + " x in [" +
                       format_number(g.x_min) + ", " + format_number(g.x_max) + "], y in [" + format_number(g.y_min) +
                       ", " + format_number(g.y_max) + "]" +
                       (limits.geofence_given ? "" : "; pass --geofence for another"));
    }
    if (i > 0) {
      const FlightSample& previous = plan.samples[i - 1];
      const double speed =
          std::hypot(s.x - previous.x, s.y - previous.y) / ((s.t - previous.t) * limits.time_scale);
      if (speed > limits.max_speed) {
        throw InputError(at_line(s.line) + "the move from the previous sample takes " + detail::format_above(speed, limits.max_speed) +
                         " m/s" +
                         (limits.time_scale != 1.0 ? " at --time-scale " + format_number(limits.time_scale) : "") +
                         ", faster than --max-speed " + format_number(limits.max_speed) + " m/s" +
                         detail::speed_advice(plan, limits));
      }
    }
  }
}

// "xmin,xmax,ymin,ymax" in metres; throws InputError.
inline constexpr double max_geofence_coordinate = 1e4;

inline Geofence parse_geofence(const std::string& text) {
  const std::vector<std::string> fields = detail::split_fields(text);
  if (fields.size() != 4) throw InputError("--geofence: expected xmin,xmax,ymin,ymax, got '" + text + "'");
  double v[4];
  for (int i = 0; i < 4; ++i) {
    char* end = nullptr;
    v[i] = std::strtod(fields[static_cast<std::size_t>(i)].c_str(), &end);
    if (fields[static_cast<std::size_t>(i)].empty() || *end != '\0' || !std::isfinite(v[i])) {
      throw InputError("--geofence: '" + fields[static_cast<std::size_t>(i)] + "' is not a finite number");
    }
  }
  if (!(v[0] < v[1]) || !(v[2] < v[3])) {
    throw InputError("--geofence: expected xmin < xmax and ymin < ymax, got '" + text + "'");
  }
  // Positions go out as 32-bit floats, whose spacing passes a millimetre beyond 1e4 m (and
  // which overflow beyond 3.4e38): no room needs more, and the samples lie inside.
  for (int i = 0; i < 4; ++i) {
    if (!(std::abs(v[i]) <= max_geofence_coordinate)) {
      throw InputError("--geofence: '" + fields[static_cast<std::size_t>(i)] + "' lies beyond +-" +
                       detail::format_number(max_geofence_coordinate) + " m");
    }
  }
  return Geofence{v[0], v[1], v[2], v[3]};
}

}  // namespace sceto_examples
