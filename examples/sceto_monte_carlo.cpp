// sceto-monte-carlo: the SC-ETO paper's Monte-Carlo tracking study (its Fig. 6 table; Lerch,
// Dong, Abraham, ICRA 2023) with MuJoCo in place of PyBullet. Random start/goal pairs in the
// cluttered lab are planned with SC-ETO and with the ETO baseline (distance constraints at the
// samples only), each plan is certified, then flown at 0.4 m by a simulated Crazyflie with the
// DSL PID controller at 10 Hz setpoints (slower with --time-scale); a flight succeeds when it
// touches no obstacle and stays in the workspace. Writes results.csv, summary.json, table.md
// and flights.svg.
//
// Exit codes: 0 every SC-ETO plan converged, certified and flew collision-free; 3 one did not
// (the files are written); 2 bad input, nothing written; 1 a file could not be written. Ctrl-C
// (or SIGTERM) stops the study in the trial under way, writes nothing, and ends the program by
// that signal (a shell reports 130 for Ctrl-C).

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include <unistd.h>

#include <CLI/CLI.hpp>

#include <sceto/sceto.hpp>

#include "cli_options.hpp"
#include "embedded_scenarios.hpp"
#include "exit_codes.hpp"
#include "monte_carlo_report.hpp"
#include "output_directory.hpp"
#include "random_pairs.hpp"
#include "scenario.hpp"
#include "scenario_planner.hpp"
#include "simulation/flight_simulator.hpp"
#include "stop_request.hpp"
#include "workspace_excursion.hpp"

namespace {

using sceto_examples::exit_bad_input;
using sceto_examples::exit_not_certified;
using sceto_examples::exit_success;
using sceto_examples::exit_write_failure;
using sceto_examples::SafetyMethod;

// A bar redrawn in place on a terminal; one line per trial otherwise (logs, ctest).
class ProgressBar {
 public:
  explicit ProgressBar(int total, bool quiet) : total_(total), quiet_(quiet), terminal_(isatty(2) != 0) {}

  void update(int done, int sc_eto_free, int eto_free, double elapsed_s) const {
    if (quiet_) return;
    constexpr int width = 30;
    const int filled = total_ > 0 ? done * width / total_ : width;
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.resize(width, '.');
    std::fprintf(stderr, "%s[%s] %d/%d trials  collision-free: SC-ETO %d/%d, ETO %d/%d  %.0f s%s",
                 terminal_ ? "\r" : "", bar.c_str(), done, total_, sc_eto_free, done, eto_free, done, elapsed_s,
                 terminal_ && done < total_ ? "" : "\n");
    std::fflush(stderr);
  }

  // What ends a bar left mid-line on a terminal, before another message.
  const char* line_break() const { return terminal_ && !quiet_ ? "\n" : ""; }

 private:
  int total_;
  bool quiet_;
  bool terminal_;
};

sceto_examples::TrialRecord run_trial(const sceto_examples::Scenario& lab, const sceto_examples::FlightSimulator& simulator,
                                      const sceto::SolverSettings& solver, int trial, const sceto_examples::StartGoalPair& pair,
                                      SafetyMethod method, const sceto_examples::StopConditions& stop) {
  sceto_examples::Scenario scenario = lab;
  scenario.robots.front().start = pair.start;
  scenario.robots.front().goal = pair.goal;
  scenario.method = method;
  const auto outcome = sceto_examples::make_planner(scenario)->plan(solver, stop);
  sceto_examples::TrialRecord record;
  record.trial = trial;
  record.method = method;
  record.pair = pair;
  record.converged = outcome.converged();
  record.certified = outcome.certified();
  record.min_segment = outcome.certificate.min_segment.value;
  record.segments_clear = record.min_segment >= -outcome.certificate.tolerances.barrier;
  record.min_barrier = outcome.certificate.min_barrier.value;
  record.iterations = outcome.report.inner_iterations;
  record.solve_ms = outcome.report.solve_time_ms;
  record.ergodic_metric = outcome.ergodic_metric;
  const Eigen::Matrix2Xd positions = outcome.positions();
  record.plan_clearance = sceto_examples::path_clearance(simulator.solids(), simulator.drone().collision_radius(),
                                                        positions, simulator.settings().altitude);
  record.plan_workspace_excursion = sceto_examples::farthest_excursion(scenario, outcome).distance;
  const double extent = std::max(scenario.workspace_upper[0] - scenario.workspace_lower[0],
                                 scenario.workspace_upper[1] - scenario.workspace_lower[1]);
  record.plan_leaves_workspace = record.plan_workspace_excursion > solver.feasibility_tolerance * extent;
  if (positions.cols() > 1) {
    const Eigen::VectorXd speeds =
        (positions.rightCols(positions.cols() - 1) - positions.leftCols(positions.cols() - 1)).colwise().norm() /
        scenario.dt;
    record.plan_mean_speed = speeds.mean();
    record.plan_max_speed = speeds.maxCoeff();
  }
  record.flight = simulator.fly_plan(positions, scenario.dt);
  return record;
}

}  // namespace

int main(int argc, char** argv) {
  int trials = 50;
  unsigned seed = 10;
  double gamma = 0.2;
  std::string out_option = "out";
  bool force = false;
  bool quiet = false;
  bool velocity_feedforward = false;
  std::string inner = "second-order";
  double time_scale = 1.0;
  bool workspace_constraint = false;
  CLI::App app{"The SC-ETO paper's Monte-Carlo tracking study: random start/goal pairs in the cluttered lab, planned\n"
               "with SC-ETO and with ETO (distance constraints), certified, and flown by a simulated Crazyflie in\n"
               "MuJoCo. Writes results.csv, summary.json, table.md and flights.svg."};
  app.add_option("--trials", trials, "Number of start/goal pairs, 1 to 100000")->capture_default_str()->check(sceto_examples::non_empty_value());
  app.add_option("--seed", seed, "Seed of the pair sampler (std::mt19937)")->capture_default_str()->check(sceto_examples::non_empty_value());
  app.add_option("--gamma", gamma, "DCBF rate of the SC-ETO plans, in (0, 1]")->capture_default_str()->check(sceto_examples::non_empty_value());
  app.add_option("--out", out_option, "Directory for the output files")->capture_default_str();
  app.add_flag("--velocity-feedforward", velocity_feedforward,
               "Send the plan's velocity with each position setpoint (default: positions only)");
  app.add_option("--inner", inner, "Inner solver of the augmented Lagrangian (first-order: the paper's own method)")
      ->capture_default_str()
      ->check(CLI::IsMember({"second-order", "first-order"}));
  app.add_option("--time-scale", time_scale,
                 "Fly each plan this many times slower than planned, in [1, 100] (a diagnostic of tracking lag)")
      ->capture_default_str()
      ->check(sceto_examples::non_empty_value());
  app.add_flag("--workspace-constraint", workspace_constraint,
               "Keep the plans inside the workspace by a constraint (default: the paper's penalty)");
  app.add_flag("--force", force, "Overwrite existing output files");
  app.add_flag("--quiet", quiet, "Print nothing but errors");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    if (error.get_exit_code() == 0) return app.exit(error);  // --help
    std::fprintf(stderr, "sceto-monte-carlo: %s (see --help)\n", error.what());
    return exit_bad_input;
  }
  const std::filesystem::path out(out_option);
  const std::vector<std::string> files{"results.csv", "summary.json", "table.md", "flights.svg"};

  sceto_examples::Scenario lab;
  std::vector<sceto_examples::StartGoalPair> pairs;
  std::unique_ptr<sceto_examples::FlightSimulator> simulator;
  sceto_examples::PreparedOutput prepared;
  try {
    if (trials < 1 || trials > 100000) {
      throw sceto_examples::InputError("--trials: must lie in [1, 100000], got " + std::to_string(trials));
    }
    sceto_examples::check_gamma(gamma, "--gamma");
    lab = sceto_examples::parse_scenario(sceto_examples::embedded_scenarios::cluttered_lab_json);
    lab.gamma = gamma;
    lab.workspace_constraint = workspace_constraint;
    sceto_examples::FlightSettings flight;
    flight.velocity_feedforward = velocity_feedforward;
    if (!(time_scale >= 1.0 && time_scale <= 100.0)) {
      throw sceto_examples::InputError("--time-scale: must lie in [1, 100], got " + sceto_examples::detail::format(time_scale));
    }
    flight.time_scale = time_scale;
    simulator = std::make_unique<sceto_examples::FlightSimulator>(lab.workspace_lower, lab.workspace_upper,
                                                                  lab.obstacles, sceto_examples::CrazyflieParameters{},
                                                                  flight);
    pairs = sceto_examples::random_start_goal_pairs(lab, trials, seed);
    sceto_examples::install_stop_request_handlers();
    prepared = sceto_examples::prepare_output_directory(out, files, force);
  } catch (const std::exception& error) {
    std::fprintf(stderr, "sceto-monte-carlo: %s\n", error.what());
    return exit_bad_input;
  }

  sceto::SolverSettings solver;
  solver.inner = inner == "first-order" ? sceto::InnerMethod::first_order : sceto::InnerMethod::second_order;
  const auto started = std::chrono::steady_clock::now();
  const auto elapsed = [&]() { return std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count(); };
  const ProgressBar progress(trials, quiet);
  std::vector<sceto_examples::TrialRecord> records;
  int sc_eto_free = 0, eto_free = 0;
  bool sc_eto_all_good = true;
  const sceto_examples::StopConditions stop{std::numeric_limits<double>::infinity(), &sceto_examples::stop_requested};
  for (int trial = 0; trial < trials; ++trial) {
    for (SafetyMethod method : {SafetyMethod::sc_eto, SafetyMethod::eto}) {
      records.push_back(run_trial(lab, *simulator, solver, trial, pairs[static_cast<std::size_t>(trial)], method, stop));
      if (sceto_examples::stop_requested) {
        sceto_examples::discard_prepared_output(prepared);
        std::fprintf(stderr, "%ssceto-monte-carlo: interrupted in trial %d of %d; nothing written\n",
                     progress.line_break(), trial + 1, trials);
        return sceto_examples::end_by_stop_request();
      }
      const auto& r = records.back();
      if (method == SafetyMethod::sc_eto) {
        sc_eto_free += !r.flight.collision;
        sc_eto_all_good = sc_eto_all_good && r.converged && r.certified && !r.flight.collision;
      } else {
        eto_free += !r.flight.collision;
      }
    }
    progress.update(trial + 1, sc_eto_free, eto_free, elapsed());
  }

  sceto_examples::StudySettings settings;
  settings.trials = trials;
  settings.seed = seed;
  settings.gamma = gamma;
  settings.altitude = simulator->settings().altitude;
  settings.velocity_feedforward = velocity_feedforward;
  settings.inner = solver.inner;
  settings.time_scale = time_scale;
  settings.workspace_constraint = workspace_constraint;
  settings.wall_time_s = elapsed();
  try {
    sceto_examples::write_output_files(prepared, {{"results.csv", sceto_examples::results_csv(records)},
                                             {"summary.json", sceto_examples::summary_json(records, settings)},
                                             {"table.md", sceto_examples::table_markdown(records, settings)},
                                             {"flights.svg", sceto_examples::flights_figure(lab, records)}});
  } catch (const std::exception& error) {
    std::fprintf(stderr, "sceto-monte-carlo: %s\n", error.what());
    return exit_write_failure;
  }
  if (!quiet) {
    std::printf("%s\n", sceto_examples::table_markdown(records, settings).c_str());
    std::printf("sceto-monte-carlo: %d trials in %.0f s; wrote %s, %s, %s, %s\n", trials, settings.wall_time_s,
                (out / files[0]).string().c_str(), (out / files[1]).string().c_str(), (out / files[2]).string().c_str(),
                (out / files[3]).string().c_str());
  }
  return sc_eto_all_good ? exit_success : exit_not_certified;
}
