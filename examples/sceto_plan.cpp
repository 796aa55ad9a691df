// sceto-plan: plans one scenario with SC-ETO (or the ETO baseline), certifies the plan
// independently, and writes plan.csv, summary.json, plan.svg and convergence.csv.
//
// Without --scenario it plans the SC-ETO paper's cluttered lab (Lerch, Dong, Abraham,
// ICRA 2023), compiled in from examples/data/cluttered_lab.json.
//
// Exit codes: 0 converged and certified; 2 bad input (or a scenario too large for the memory),
// nothing written; 3 not converged or not certified (the files are written and say so); 1 a
// file could not be written. Ctrl-C (or SIGTERM) during the solve stops it, writes nothing, and
// ends the program by that signal (a shell reports 130 for Ctrl-C).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <limits>
#include <memory>
#include <new>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>

#include <sceto/sceto.hpp>

#include "cli_options.hpp"
#include "closest_approach.hpp"
#include "embedded_scenarios.hpp"
#include "exit_codes.hpp"
#include "figures.hpp"
#include "output_directory.hpp"
#include "plan_output.hpp"
#include "scenario.hpp"
#include "scenario_planner.hpp"
#include "stop_request.hpp"
#include "workspace_excursion.hpp"

namespace {

using sceto_examples::exit_bad_input;
using sceto_examples::exit_not_certified;
using sceto_examples::exit_success;
using sceto_examples::exit_write_failure;

struct Options {
  std::string scenario_path;
  double gamma = 0.0;
  bool gamma_given = false;
  std::string method;
  std::string inner = "second-order";
  std::string out = "out";
  bool force = false;
  bool quiet = false;
  double time_limit_s = std::numeric_limits<double>::infinity();
};

void print_summary(const sceto_examples::Scenario& scenario, const sceto_examples::PlanOutcome& outcome,
                   const std::filesystem::path& out) {
  const double dt = scenario.dt;
  const auto& report = outcome.report;
  std::printf("  status          %s", sceto::to_string(report.status));
  if (report.reason != sceto::to_string(report.status)) std::printf(": %s", report.reason.c_str());
  std::printf("\n");
  std::printf("  iterations      %d (%d outer", report.inner_iterations, report.outer_iterations);
  if (report.restarts > 0) std::printf(", %d %s after a stall", report.restarts, report.restarts == 1 ? "restart" : "restarts");
  std::printf(") in %.1f ms\n", report.solve_time_ms);
  std::printf("  ergodic metric  E = %.17g\n", outcome.ergodic_metric);
  std::printf("  max violation   %.3g\n", report.max_violation);
  if (outcome.robots > 1) {
    for (const auto& closest : sceto_examples::closest_approaches(outcome)) {
      std::printf("  robots %d and %d  closest approach %.4f m at %.1f s\n", closest.robot_a, closest.robot_b,
                  closest.distance, closest.step * dt);
    }
  }
  // Within the solver's feasibility tolerance (1e-6 of the workspace's extent) a sample counts
  // as inside.
  const double extent = std::max(scenario.workspace_upper[0] - scenario.workspace_lower[0],
                                 scenario.workspace_upper[1] - scenario.workspace_lower[1]);
  const sceto_examples::WorkspaceExcursion excursion = sceto_examples::farthest_excursion(scenario, outcome);
  if (excursion.distance > 1e-6 * extent) {
    const std::string robot = outcome.robots > 1 ? "robot " + std::to_string(excursion.robot) + " " : "";
    std::printf("  workspace       left by up to %.4g m (%sat %.1f s)%s\n", excursion.distance, robot.c_str(),
                excursion.step * dt,
                scenario.workspace_constraint ? ""
                                              : ": the workspace is a penalty in the cost, and "
                                                "\"bound\": \"constraint\" in the scenario's workspace keeps a plan in");
  }
  if (outcome.certified() && outcome.certificate.min_segment.step < 0) {
    std::printf("  certificate     certified (no obstacles)\n");
  } else if (outcome.certified()) {
    std::printf("  certificate     certified (smallest h along a segment %.6g)\n", outcome.certificate.min_segment.value);
  } else {
    std::printf("  certificate     NOT certified\n");
    for (const auto& failure : outcome.certificate.failures) std::printf("    %s\n", failure.c_str());
  }
  std::printf("  wrote           %s, %s, %s, %s\n", (out / "plan.csv").string().c_str(),
              (out / "summary.json").string().c_str(), (out / "plan.svg").string().c_str(),
              (out / "convergence.csv").string().c_str());
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  CLI::App app{"Plans an ergodic exploration path with discrete-time control barrier functions (SC-ETO),\n"
               "certifies it, and writes plan.csv, summary.json, plan.svg and convergence.csv."};
  auto* scenario_option = app.add_option("--scenario", options.scenario_path,
                 "Scenario JSON file (docs/scenario-format.md); default: the paper's cluttered lab, built in");
  auto* gamma_option = app.add_option("--gamma", options.gamma, "DCBF rate gamma in (0, 1], overrides the scenario's")
                           ->check(sceto_examples::non_empty_value());
  app.add_option("--method", options.method, "sc-eto (DCBF) or eto (distance constraints), overrides the scenario's")
      ->check(CLI::IsMember({"sc-eto", "eto"}));
  app.add_option("--inner", options.inner, "Inner solver of the augmented Lagrangian")
      ->capture_default_str()
      ->check(CLI::IsMember({"second-order", "first-order"}));
  app.add_option("--out", options.out, "Directory for the output files")->capture_default_str();
  app.add_flag("--force", options.force, "Overwrite existing output files");
  app.add_flag("--quiet", options.quiet, "Print nothing but errors");
  auto* time_limit_option = app.add_option("--time-limit", options.time_limit_s,
                                           "Stop the solve after this many seconds (checked after each step) and write the point reached")
                               ->check(sceto_examples::non_empty_value());
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    if (error.get_exit_code() == 0) return app.exit(error);  // --help
    std::fprintf(stderr, "sceto-plan: %s (see --help)\n", error.what());
    return exit_bad_input;
  }
  options.gamma_given = gamma_option->count() > 0;
  // An empty path (an unset shell variable, say) is a mistake, not a request for the built-in lab.
  if (scenario_option->count() > 0 && options.scenario_path.empty()) {
    std::fprintf(stderr, "sceto-plan: --scenario: the path is empty (see --help)\n");
    return exit_bad_input;
  }

  if (time_limit_option->count() > 0 && !(options.time_limit_s > 0.0 && std::isfinite(options.time_limit_s))) {
    std::fprintf(stderr, "sceto-plan: --time-limit: must be a positive number of seconds, got %s (see --help)\n",
                 sceto::detail::format_number(options.time_limit_s).c_str());
    return exit_bad_input;
  }

  if (options.gamma_given) {
    try {
      sceto_examples::check_gamma(options.gamma, "--gamma");
    } catch (const std::exception& error) {
      std::fprintf(stderr, "sceto-plan: %s (see --help)\n", error.what());
      return exit_bad_input;
    }
  }

  const bool built_in = options.scenario_path.empty();
  const std::string scenario_name = built_in ? "cluttered_lab.json (built in)" : options.scenario_path;
  const std::filesystem::path out(options.out);
  const char* const output_files[] = {"plan.csv", "summary.json", "plan.svg", "convergence.csv"};

  sceto_examples::PlanRequest request;
  request.scenario_name = scenario_name;
  request.inner = options.inner == "first-order" ? sceto::InnerMethod::first_order : sceto::InnerMethod::second_order;
  std::unique_ptr<sceto_examples::ScenarioPlanner> planner;
  try {
    const std::string text = built_in ? std::string(sceto_examples::embedded_scenarios::cluttered_lab_json)
                                      : sceto_examples::read_text_file(options.scenario_path);
    request.scenario = sceto_examples::parse_scenario(text);
    if (options.gamma_given) request.scenario.gamma = options.gamma;
    if (!options.method.empty()) {
      request.scenario.method =
          options.method == "eto" ? sceto_examples::SafetyMethod::eto : sceto_examples::SafetyMethod::sc_eto;
    }
    planner = sceto_examples::make_planner(request.scenario);
  } catch (const std::exception& error) {
    std::fprintf(stderr, "%s: %s\n", scenario_name.c_str(), error.what());
    return exit_bad_input;
  }

  sceto_examples::install_stop_request_handlers();
  sceto_examples::PreparedOutput prepared;
  try {
    prepared = sceto_examples::prepare_output_directory(out, {std::begin(output_files), std::end(output_files)},
                                                        options.force);
  } catch (const std::exception& error) {
    std::fprintf(stderr, "sceto-plan: %s\n", error.what());
    return exit_bad_input;
  }

  const sceto_examples::Scenario& scenario = request.scenario;
  if (!options.quiet) {
    std::printf("sceto-plan: %s, %s", scenario_name.c_str(),
                scenario.method == sceto_examples::SafetyMethod::sc_eto ? "SC-ETO" : "ETO baseline");
    if (scenario.method == sceto_examples::SafetyMethod::sc_eto) std::printf(", gamma %g", scenario.gamma);
    if (scenario.robots.size() > 1) {
      std::printf(", %zu robots at least %g m apart", scenario.robots.size(), scenario.separation);
    }
    std::printf(", %s inner solver\n", sceto_examples::to_string(request.inner));
    std::fflush(stdout);
  }

  sceto::SolverSettings settings;
  settings.inner = request.inner;
  sceto_examples::PlanOutcome outcome;
  try {
    outcome = planner->plan(settings, sceto_examples::StopConditions{options.time_limit_s, &sceto_examples::stop_requested});
  } catch (const std::bad_alloc&) {
    sceto_examples::discard_prepared_output(prepared);
    std::fprintf(stderr, "%s: not enough memory to plan %d steps for %zu robot%s; nothing written\n",
                 scenario_name.c_str(), scenario.horizon, scenario.robots.size(),
                 scenario.robots.size() == 1 ? "" : "s");
    return exit_bad_input;
  }
  if (sceto_examples::stop_requested) {
    sceto_examples::discard_prepared_output(prepared);
    std::fprintf(stderr, "sceto-plan: interrupted after %d steps; nothing written\n", outcome.report.inner_iterations);
    return sceto_examples::end_by_stop_request();
  }
  // Only the time limit stops a solve now.
  if (outcome.report.status == sceto::SolverStatus::stopped) {
    outcome.report.reason = "--time-limit " + sceto::detail::format_number(options.time_limit_s) + " s reached";
  }

  sceto_examples::PlanFigureFacts facts;
  facts.title = scenario.method == sceto_examples::SafetyMethod::sc_eto ? "SC-ETO plan" : "ETO plan (distance constraints)";
  if (outcome.robots > 1) facts.title += ", " + std::to_string(outcome.robots) + " robots";
  facts.gamma = scenario.gamma;
  facts.gamma_applies = scenario.method == sceto_examples::SafetyMethod::sc_eto;
  facts.ergodic_metric = outcome.ergodic_metric;
  facts.converged = outcome.converged();
  facts.status = sceto::to_string(outcome.report.status);
  facts.certified = outcome.certified();
  try {
    sceto_examples::write_output_files(
        prepared, {{"plan.csv", sceto_examples::plan_csv(outcome, scenario.dt)},
              {"summary.json", sceto_examples::summary_json(request, outcome)},
              {"convergence.csv", sceto_examples::convergence_csv(outcome)},
              {"plan.svg", outcome.robots > 1 ? sceto_examples::team_plan_figure(scenario, outcome, facts)
                                              : sceto_examples::plan_figure(scenario, outcome.positions(), facts)}});
  } catch (const std::exception& error) {
    std::fprintf(stderr, "sceto-plan: %s\n", error.what());
    return exit_write_failure;
  }

  // A stop asked for while the files were written comes too late to keep them out.
  if (sceto_examples::stop_requested) {
    std::fprintf(stderr, "sceto-plan: interrupted once the files were written\n");
    return sceto_examples::end_by_stop_request();
  }
  if (!options.quiet) print_summary(scenario, outcome, out);
  return outcome.converged() && outcome.certified() ? exit_success : exit_not_certified;
}
