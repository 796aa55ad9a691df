#pragma once

#include <algorithm>
#include <cmath>
#include <optional>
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
        length_scale_(length_scale(problem, settings)),
        working_(rescaled_copy(problem, length_scale_)),
        transcription_(working_problem(), settings.inner == InnerMethod::second_order),
        core_(transcription_, per_robot(settings)),
        reference_objective_(settings.reference_objective),
        scales_objective_(settings.inner == InnerMethod::second_order) {
    z_.resize(transcription_.size());
    line_z_.resize(transcription_.size());
    line_gradient_.resize(transcription_.size());
    line_.states.resize(Model::state_dim, problem.horizon());
    line_.controls.resize(Model::control_dim, problem.horizon() - 1);
    if constexpr (ProblemType::robots > 1) joint_positions_.resize(Model::position_dim, ProblemType::robots * problem.horizon());
    if (working_) {
      working_guess_.states.resize(Model::state_dim, problem.horizon());
      working_guess_.controls.resize(Model::control_dim, problem.horizon() - 1);
    }
    // In a larger unit the length rows meet the feasibility tolerance in the problem's units; in
    // a smaller one they meet it in the solve's, and so in the problem's within it.
    if (length_scale_ > 1.0) {
      Eigen::VectorXd equality_units, inequality_units;
      transcription_.violation_units(state_unit_, control_unit_, equality_units, inequality_units);
      core_.set_violation_units(equality_units, inequality_units);
    }
  }

  // A solver refers to its problem, which must outlive it: a temporary would not.
  explicit Solver(const ProblemType&& problem, const SolverSettings& settings = {}) = delete;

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
    if constexpr (ProblemType::rescalable) {
      if (working_) {
        // The problem's own check first, so that its complaints are in the problem's units.
        problem_.validate();
        working_->take_rescaled(problem_, length_scale_);
      }
    }
    transcription_.update_from_problem("Solver::solve");
    problem_.check_plan(guess, "Solver::solve");
    core_.set_objective_scale(objective_scale());
    if (working_) {
      working_guess_.states = guess.states.cwiseQuotient(state_unit_.replicate(1, guess.states.cols()));
      working_guess_.controls = guess.controls.cwiseQuotient(control_unit_.replicate(1, guess.controls.cols()));
    }
    transcription_.pack(working_ ? working_guess_ : guess, z_);
    result.report = core_.solve(z_);
    result.report.length_scale = length_scale_;
    transcription_.unpack(z_, result.plan);
    if (working_) {
      result.plan.states.array().colwise() *= state_unit_.array();
      result.plan.controls.array().colwise() *= control_unit_.array();
    }
    if constexpr (ProblemType::robots == 1) {
      result.ergodic_metric = problem_.metric().value(result.plan.states.template topRows<Model::position_dim>());
    } else {
      ProblemType::joint_positions_into(result.plan.states, joint_positions_);
      result.ergodic_metric = problem_.metric().value(joint_positions_);
    }
  }

 private:
  // k of SolverSettings::reference_objective: f on the problem's straight line (straight_line_into),
  // flown by the controls that follow it (fly_states), over the reference, at least 1. A property
  // of the problem, not of the guess, so that a warm start from a plan is judged as the solve
  // that found it was. The first-order method keeps the paper's fixed penalty and never scales,
  // so its solves skip the evaluation.
  double objective_scale() {
    if (!scales_objective_) return 1.0;
    working_problem().straight_line_into(line_);
    fly_states(working_problem().model(), line_);
    transcription_.pack(line_, line_z_);
    const double scale = transcription_.objective_value(line_z_, line_gradient_) / reference_objective_;
    return std::isfinite(scale) ? std::max(1.0, scale) : 1.0;
  }

  // Into plan's controls, those that fly its states as nearly as the model allows: at each step
  // the least-squares solution of the dynamics linearised at zero control, exact for the
  // integrators. Zero controls would leave the control term out of the objective's size.
  static void fly_states(const Model& model, Plan<Model>& plan) {
    typename Model::StateJacobian A;
    typename Model::ControlJacobian B;
    for (Eigen::Index t = 0; t + 1 < plan.states.cols(); ++t) {
      const typename Model::State drift = model.step(plan.states.col(t), Model::Control::Zero(), A, B);
      plan.controls.col(t) = (B.transpose() * B).ldlt().solve(B.transpose() * (plan.states.col(t + 1) - drift));
    }
  }

  // The factor by which the second-order method divides lengths (SolverSettings::
  // reference_length): 1 for the first-order method, for models that do not say which of their
  // entries are lengths, and for a reference length of 0.
  static double length_scale(const ProblemType& problem, const SolverSettings& settings) {
    validate(settings);
    if (!ProblemType::rescalable || settings.inner != InnerMethod::second_order || settings.reference_length == 0.0) {
      return 1.0;
    }
    const double scale = problem.workspace().extent().minCoeff() / settings.reference_length;
    return std::isfinite(scale) && scale > 0.0 ? scale : 1.0;
  }

  // Checked first, as the transcription checks the copy, so that complaints are in the
  // problem's units.
  static std::optional<ProblemType> rescaled_copy(const ProblemType& problem, double length_scale) {
    if constexpr (ProblemType::rescalable) {
      if (length_scale != 1.0) {
        problem.validate();
        std::optional<ProblemType> copy = problem.rescaled(length_scale);
        copy->checked_by_original_ = true;
        return copy;
      }
    }
    return std::nullopt;
  }

  const ProblemType& working_problem() const { return working_ ? *working_ : problem_; }

  // The slack barrier is set per robot (see SolverSettings::initial_slack_barrier).
  static SolverSettings per_robot(SolverSettings settings) {
    settings.initial_slack_barrier /= ProblemType::robots;
    return settings;
  }

  const ProblemType& problem_;
  double length_scale_;
  // The problem in lengths divided by length_scale_, which the solve works on; none at a scale
  // of 1.
  std::optional<ProblemType> working_;
  typename ProblemType::State state_unit_ = detail::state_length_unit<Model>(length_scale_);
  typename ProblemType::Control control_unit_ = detail::control_length_unit<Model>(length_scale_);
  Plan<Model> working_guess_;
  detail::TranscribedProblem<Model, Basis> transcription_;
  detail::AugmentedLagrangian<detail::TranscribedProblem<Model, Basis>> core_;
  ProgressCallback progress_;
  double reference_objective_;
  bool scales_objective_;
  Eigen::VectorXd z_;
  Plan<Model> line_;  // the straight line that sizes the objective, and its buffers
  Eigen::VectorXd line_z_, line_gradient_;
  typename ProblemType::Positions joint_positions_;  // a team's plan as its metric's samples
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
