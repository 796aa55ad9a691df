// sceto-gamma-sweep: the SC-ETO paper's gamma ablation (its Fig. 4 and 5; Lerch, Dong, Abraham,
// ICRA 2023). Plans the ablation environment, compiled in from examples/data/gamma_ablation.json,
// for gamma = 0.1, 0.2, ..., 1.0 and writes gamma_sweep.csv, gamma_sweep.svg (the ten
// trajectories) and gamma_metric.svg (the ergodic metric against gamma).
//
// min_clearance in the CSV is the certificate's smallest barrier value along any straight
// segment between consecutive samples, over all obstacles: h is normalised (h + 1 is the
// p-norm of the position scaled by the buffered half extents), so 0 means touching a buffered
// boundary, and it is never above the smallest h at the samples.
//
// Exit codes: 0 every plan converged and certified; 2 bad input, nothing written; 3 some plan
// did not converge or is not certified; 1 a file could not be written.

#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include <sceto/sceto.hpp>

#include "embedded_scenarios.hpp"
#include "exit_codes.hpp"
#include "figures.hpp"
#include "output_directory.hpp"
#include "scenario.hpp"
#include "scenario_planner.hpp"

namespace {

using sceto_examples::exit_bad_input;
using sceto_examples::exit_not_certified;
using sceto_examples::exit_success;
using sceto_examples::exit_write_failure;

struct SweepRow {
  double gamma;
  sceto_examples::PlanOutcome outcome;
};

std::string sweep_csv(const std::vector<SweepRow>& rows) {
  std::string csv = "gamma,ergodic_metric,min_clearance,converged,certified,iterations,solve_ms\n";
  for (const auto& row : rows) {
    const auto& outcome = row.outcome;
    char line[256];
    std::snprintf(line, sizeof line, "%g,%.17g,%.17g,%s,%s,%d,%.17g\n", row.gamma, outcome.ergodic_metric,
                  outcome.certificate.min_segment.value, outcome.converged() ? "true" : "false",
                  outcome.certified() ? "true" : "false", outcome.report.inner_iterations,
                  outcome.report.solve_time_ms);
    csv += line;
  }
  return csv;
}

}  // namespace

int main(int argc, char** argv) {
  std::string out_option = "out";
  bool force = false;
  bool quiet = false;
  CLI::App app{"Plans the SC-ETO paper's gamma ablation environment for gamma = 0.1, 0.2, ..., 1.0 and writes\n"
               "gamma_sweep.csv, gamma_sweep.svg and gamma_metric.svg."};
  app.add_option("--out", out_option, "Directory for the output files")->capture_default_str();
  app.add_flag("--force", force, "Overwrite existing output files");
  app.add_flag("--quiet", quiet, "Print nothing but errors");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    if (error.get_exit_code() == 0) return app.exit(error);  // --help
    std::fprintf(stderr, "sceto-gamma-sweep: %s (see --help)\n", error.what());
    return exit_bad_input;
  }
  const std::filesystem::path out(out_option);

  const std::string scenario_name = "gamma_ablation.json (built in)";
  sceto_examples::Scenario scenario;
  try {
    scenario = sceto_examples::parse_scenario(sceto_examples::embedded_scenarios::gamma_ablation_json);
    sceto_examples::make_planner(scenario);
  } catch (const std::exception& error) {
    std::fprintf(stderr, "%s: %s\n", scenario_name.c_str(), error.what());
    return exit_bad_input;
  }
  sceto_examples::PreparedOutput prepared;
  try {
    prepared =
        sceto_examples::prepare_output_directory(out, {"gamma_sweep.csv", "gamma_sweep.svg", "gamma_metric.svg"}, force);
  } catch (const std::exception& error) {
    std::fprintf(stderr, "sceto-gamma-sweep: %s\n", error.what());
    return exit_bad_input;
  }

  std::vector<SweepRow> rows;
  constexpr int values = 10;
  for (int k = 1; k <= values; ++k) {
    // k / 10 rather than a running sum, so that each gamma is the double nearest its decimal.
    scenario.gamma = k / 10.0;
    rows.push_back({scenario.gamma, sceto_examples::make_planner(scenario)->plan(sceto::SolverSettings{})});
    const auto& outcome = rows.back().outcome;
    if (quiet) continue;
    std::fprintf(stderr, "[%2d/%d] gamma %.1f: %s, %s, E = %.6g, min clearance %.4g, %d iterations, %.0f ms\n", k,
                 values, scenario.gamma, sceto::to_string(outcome.report.status),
                 outcome.certified() ? "certified" : "NOT certified", outcome.ergodic_metric,
                 outcome.certificate.min_segment.value, outcome.report.inner_iterations, outcome.report.solve_time_ms);
  }

  std::vector<sceto_examples::SweepTrajectory> trajectories;
  std::vector<sceto_examples::SweepMetric> metrics;
  bool all_good = true;
  for (const auto& row : rows) {
    const auto& outcome = row.outcome;
    trajectories.push_back({row.gamma, outcome.positions(), outcome.converged(), outcome.certified()});
    metrics.push_back({row.gamma, outcome.ergodic_metric, outcome.converged(), outcome.certified()});
    all_good = all_good && outcome.converged() && outcome.certified();
  }
  try {
    sceto_examples::write_output_files(
        prepared, {{"gamma_sweep.csv", sweep_csv(rows)},
              {"gamma_sweep.svg", sceto_examples::sweep_trajectories_figure(scenario, trajectories)},
              {"gamma_metric.svg", sceto_examples::sweep_metric_figure(metrics, "SC-ETO gamma ablation")}});
  } catch (const std::exception& error) {
    std::fprintf(stderr, "sceto-gamma-sweep: %s\n", error.what());
    return exit_write_failure;
  }
  if (!quiet) {
    std::printf("sceto-gamma-sweep: wrote %s, %s, %s\n", (out / "gamma_sweep.csv").string().c_str(),
                (out / "gamma_sweep.svg").string().c_str(), (out / "gamma_metric.svg").string().c_str());
  }
  return all_good ? exit_success : exit_not_certified;
}
