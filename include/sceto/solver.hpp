#pragma once

#include <utility>

#include <Eigen/Core>

#include <sceto/detail/augmented_lagrangian.hpp>
#include <sceto/detail/transcription.hpp>
#include <sceto/problem.hpp>
#include <sceto/solver_settings.hpp>

namespace sceto {

template <class Model>
struct PlanResult {
  SolverReport report;
  Plan<Model> plan;
  double ergodic_metric = 0.0;
};

// The built-in augmented-Lagrangian solver for a Problem. Construction sizes every buffer;
// solve() then allocates nothing while it iterates (into a preallocated PlanResult), so one
// Solver can plan again and again, for example from warm starts. It refers to the problem,
// which must outlive it; each solve takes the problem as it is then (a new start, goal,
// obstacle position or weight, say), checked as at construction, but what fixes the sizes (the
// goal or free end, the obstacle count, which constraints apply, which control bounds are
// finite) must stay as it was, or the solve throws std::invalid_argument.
template <class Model, class Basis>
class Solver {
 public:
  using ProblemType = Problem<Model, Basis>;

  explicit Solver(const ProblemType& problem, const SolverSettings& settings = {})
      : problem_(problem),
        transcription_(problem, settings.inner == InnerMethod::second_order),
        core_(transcription_, per_robot(settings)) {
    z_.resize(transcription_.size());
  }

  // The core refers to this solver's transcription, and the progress wrapper to the solver.
  Solver(const Solver&) = delete;
  Solver& operator=(const Solver&) = delete;

  // Called by every later solve with its progress (SolverProgress), the plan's ergodic metric
  // included; returning false stops it (SolverStatus::stopped). An empty callback removes it.
  // Not to be called from within the callback itself.
  void set_progress_callback(ProgressCallback callback) {
    progress_ = std::move(callback);
    if (!progress_) {
      core_.set_progress_callback(nullptr);
      return;
    }
    core_.set_progress_callback([this](const SolverProgress& progress) {
      SolverProgress with_metric = progress;
      with_metric.ergodic_metric = transcription_.ergodic_metric();
      return progress_(with_metric);
    });
  }

  // Solves from the problem's initial_guess(): the straight line, bent where it runs through an
  // obstacle's centre (and, in a team, where two robots' lines meet).
  PlanResult<Model> solve() {
    PlanResult<Model> result;
    solve(problem_.initial_guess(), result);
    return result;
  }

  // Solves from a given guess (a warm start).
  PlanResult<Model> solve(const Plan<Model>& guess) {
    PlanResult<Model> result;
    solve(guess, result);
    return result;
  }

  // Solves into result, whose plan keeps its storage when it already has the horizon's size.
  void solve(const Plan<Model>& guess, PlanResult<Model>& result) {
    transcription_.update_from_problem("Solver::solve");
    problem_.check_plan(guess, "Solver::solve");
    transcription_.pack(guess, z_);
    result.report = core_.solve(z_);
    transcription_.unpack(z_, result.plan);
    if constexpr (ProblemType::robots == 1) {
      result.ergodic_metric = problem_.metric().value(result.plan.states.template topRows<Model::position_dim>());
    } else {
      result.ergodic_metric = problem_.metric().value(ProblemType::joint_positions(result.plan.states));
    }
  }

 private:
  // The slack barrier is set per robot (see SolverSettings::initial_slack_barrier).
  static SolverSettings per_robot(SolverSettings settings) {
    settings.initial_slack_barrier /= ProblemType::robots;
    return settings;
  }

  const ProblemType& problem_;
  detail::TranscribedProblem<Model, Basis> transcription_;
  detail::AugmentedLagrangian<detail::TranscribedProblem<Model, Basis>> core_;
  ProgressCallback progress_;
  Eigen::VectorXd z_;
};

// Plans once from the problem's initial_guess().
template <class Model, class Basis>
PlanResult<Model> solve(const Problem<Model, Basis>& problem, const SolverSettings& settings = {}) {
  Solver<Model, Basis> solver(problem, settings);
  return solver.solve();
}

// Plans once from a given guess.
template <class Model, class Basis>
PlanResult<Model> solve(const Problem<Model, Basis>& problem, const Plan<Model>& guess,
                        const SolverSettings& settings = {}) {
  Solver<Model, Basis> solver(problem, settings);
  return solver.solve(guess);
}

}  // namespace sceto
