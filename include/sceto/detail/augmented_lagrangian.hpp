#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include <Eigen/Core>

#include <sceto/detail/buffer_arena.hpp>
#include <sceto/detail/validation.hpp>
#include <sceto/solver_settings.hpp>

namespace sceto::detail {

// PHR augmented Lagrangian for  min f(z)  s.t.  c(z) = 0,  g(z) <= 0  (Hestenes, Powell,
// Rockafellar; safeguarded as in Birgin and Martinez, "Practical Augmented Lagrangian
// Methods", 2014):
//   L_A(z) = f + sum_i [lambda_i c_i + rho_i c_i^2 / 2]
//                + sum_j [max(0, mu_j + rho_j g_j)^2 - mu_j^2] / (2 rho_j).
// The second-order method smooths each inequality term with a logarithmic barrier on its slack
// s_j > 0 (g_j + s_j = 0 relaxed by the penalty), minimised over s_j in closed form:
//   psi_j(g_j) = min_s  mu_j (g_j + s) + rho_j (g_j + s)^2 / 2 - beta log s,
// which tends to the PHR term as beta -> 0. Its derivative is the multiplier estimate
// beta / s_j > 0 and its second derivative beta rho_j / (rho_j s_j^2 + beta), in (0, rho_j):
// every row is weighted a little, none switches on or off, so the Gauss-Newton steps need no
// active-set refinement while beta > 0; beta falls each outer iteration.
// The problem type Nlp provides, its vectors passed as Eigen::Ref<const Eigen::VectorXd> (in)
// and Eigen::Ref<Eigen::VectorXd> (out), so that they may live in the solver's BufferArena,
//   Eigen::Index size(), equalities(), inequalities() const;
//   double evaluate(z, gradient, eq, in);        f, grad f, c and g; keeps the Jacobians at z
//   void add_jacobian_transpose(y_eq, y_in, out); out += C^T y_eq + G^T y_in at the last evaluate
//   void add_inequality_jacobian_product(d, out);  out += G d at the last evaluate
//   void add_weighted_inequality_gram(w, d, out);  out += G^T diag(w) G d at the last evaluate
//   bool newton_direction(y_in, w_eq, w_in, delta, rhs, d);
//       solves (H + C^T W_eq C + G^T W_in G + delta I) d = rhs with its approximation H of the
//       Lagrangian's Hessian at inequality multipliers y_in, chosen so that the whole matrix is
//       positive definite; false when the matrix could not be factorised.
//   void solve_newton(rhs, d);                     d = that matrix, as last factorised, inverse times rhs
//   void apply_newton_matrix(d, out);              out = that matrix, as last factorised, times d
//   void subtract_dropped_curvature(d, out);       out -= N d, N the positive semidefinite
//       curvature that matrix leaves out of the Lagrangian's Hessian (SampleCurvature)
//   bool has_nonlinear_inequalities() const;       whether some inequality has curvature
// All work vectors are taken from one arena at construction, so an iteration allocates nothing
// the Nlp does not.
template <class Nlp>
class AugmentedLagrangian {
  using Vector = Eigen::Map<Eigen::VectorXd>;
  using ConstVector = Eigen::Ref<const Eigen::VectorXd>;

 public:
  AugmentedLagrangian(Nlp& nlp, const SolverSettings& settings)
      : nlp_(nlp),
        settings_(settings),
        keep_sample_curvature_(settings.sample_curvature == SampleCurvature::kept ||
                               (settings.sample_curvature == SampleCurvature::automatic &&
                                !nlp.has_nonlinear_inequalities())) {
    validate(settings);
    const Eigen::Index n = nlp.size(), me = nlp.equalities(), mi = nlp.inequalities();
    arena_.build([&](BufferArena& arena) {
      for (Vector* v : {&gradient_, &trial_gradient_, &guess_, &lagrangian_gradient_, &direction_, &candidate_, &step_,
                        &model_product_, &change_, &matrix_change_, &rhs_, &trial_, &rms_, &cg_residual_,
                        &cg_preconditioned_, &cg_direction_, &cg_product_, &cg_factorised_product_}) {
        arena.bind(*v, n);
      }
      for (Vector* v : {&zero_eq_, &eq_units_, &eq_, &eq_trial_, &lambda_, &rho_eq_, &y_eq_, &previous_eq_}) arena.bind(*v, me);
      for (Vector* v : {&in_units_, &in_, &in_trial_, &mu_, &rho_in_, &y_in_, &w_in_, &previous_in_, &linearised_,
                        &w_active_, &y_model_, &jacobian_change_, &weighted_, &activity_change_, &model_activity_,
                        &barrier_weight_, &slack_}) {
        arena.bind(*v, mi);
      }
      arena.bind(switching_rows_, mi);
      arena.bind(slack_products_, mi / 4);
    });
    zero_eq_.setZero();
    eq_units_.setOnes();
    in_units_.setOnes();
  }

  // The vectors refer to the arena.
  AugmentedLagrangian(const AugmentedLagrangian&) = delete;
  AugmentedLagrangian& operator=(const AugmentedLagrangian&) = delete;

  // Called with the solve's progress (see ProgressCallback); empty for none.
  void set_progress_callback(ProgressCallback callback) { progress_ = std::move(callback); }

  // Solves from z (overwritten with the result), with zero initial multipliers; a stalled
  // second-order solve begins again from z with the next initial penalty and slack barrier of
  // SolverSettings::stall_restarts.
  SolverReport solve(Eigen::VectorXd& z) {
    started_ = std::chrono::steady_clock::now();
    lambda_.setZero();
    mu_.setZero();
    attempt_ = 0;
    earlier_inner_ = 0;
    SolverReport report;
    objective_scale_ = settings_.inner == InnerMethod::first_order ? 1.0 : requested_objective_scale_;
    if (settings_.inner == InnerMethod::first_order) {
      report = first_order(z);
    } else {
      guess_ = z;
      int inner = 0, outer = 0;
      std::size_t scales = 0;  // of the attempt under way: 0 for the settings', i for stall_restarts[i - 1]
      for (int attempt = 0;; ++attempt) {
        attempt_ = attempt;
        earlier_inner_ = inner;
        const auto [penalty, barrier] = attempt_scales(scales);
        report = second_order(z, penalty, barrier);
        inner += report.inner_iterations;
        outer += report.outer_iterations;
        report.restarts = attempt;
        if (report.status != SolverStatus::stalled) break;
        do {
          ++scales;
        } while (scales <= settings_.stall_restarts.size() && repeats_earlier(scales));
        if (scales > settings_.stall_restarts.size()) break;
        z = guess_;
        lambda_.setZero();
        mu_.setZero();
      }
      report.inner_iterations = inner;
      report.outer_iterations = outer;
    }
    report.objective_scale = objective_scale_;
    // The reason is written once, at the end: a string built for a stall that a restart then
    // discards would allocate in the middle of the solve.
    report.reason = describe(ending_, ending_value_);
    report.solve_time_ms = elapsed_ms();
    return report;
  }

  // Every later second-order solve runs as for its objective divided by scale >= 1
  // (SolverSettings::reference_objective, which the caller applies: only it knows what the
  // objective's size is); 1 until set.
  void set_objective_scale(double scale) { requested_objective_scale_ = scale; }

  // Per row, the factor that turns its value into the problem's units, in which violations
  // meet the feasibility tolerance and are reported (a solve in a larger length unit,
  // SolverSettings::reference_length); 1 until set.
  void set_violation_units(const ConstVector& equality_units, const ConstVector& inequality_units) {
    eq_units_ = equality_units;
    in_units_ = inequality_units;
  }

  Eigen::Map<const Eigen::VectorXd> equality_multipliers() const { return {lambda_.data(), lambda_.size()}; }
  Eigen::Map<const Eigen::VectorXd> inequality_multipliers() const { return {mu_.data(), mu_.size()}; }

 private:
  // Exchanges the storage of two buffers of one size, as swap() does for vectors that own theirs.
  static void swap_storage(Vector& a, Vector& b) {
    double* const a_data = a.data();
    const Eigen::Index size = a.size();
    new (&a) Vector(b.data(), size);
    new (&b) Vector(a_data, size);
  }

  double elapsed_ms() const {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started_).count();
  }

  // The settings' penalty, multiplier bound, regularisation and tolerance on stationarity for
  // the objective as it is: those of the objective divided by objective_scale_.
  double max_penalty() const { return settings_.max_penalty * objective_scale_; }
  double multiplier_bound() const { return settings_.multiplier_bound * objective_scale_; }
  double stationarity_tolerance() const { return settings_.stationarity_tolerance * objective_scale_; }

  // The initial penalty and slack barrier of the scales' index: the settings' own for 0, those
  // of stall_restarts[i - 1] for i.
  std::pair<double, double> attempt_scales(std::size_t i) const {
    const double penalty = settings_.initial_penalty * objective_scale_;
    const double barrier = settings_.initial_slack_barrier * objective_scale_;
    if (i == 0) return {penalty, barrier};
    const StallRestart& restart = settings_.stall_restarts[i - 1];
    return {std::min(penalty * restart.penalty_factor, max_penalty()), barrier * restart.barrier_factor};
  }

  // Whether the scales of index i repeat those of an earlier index where they act: the penalty
  // on any constraint, the barrier on inequalities.
  bool repeats_earlier(std::size_t i) const {
    const bool penalised = nlp_.equalities() + nlp_.inequalities() > 0;
    const bool barriered = nlp_.inequalities() > 0;
    const auto [penalty, barrier] = attempt_scales(i);
    for (std::size_t j = 0; j < i; ++j) {
      const auto [earlier_penalty, earlier_barrier] = attempt_scales(j);
      if ((!penalised || penalty == earlier_penalty) && (!barriered || barrier == earlier_barrier)) return true;
    }
    return false;
  }

  // Tells the progress callback, if any, where the solve stands at the last evaluation; false
  // when it asks to stop.
  bool continue_after(const SolverReport& report, double f) const {
    if (!progress_) return true;
    SolverProgress progress;
    progress.method = settings_.inner;
    progress.attempt = attempt_;
    progress.outer_iteration = report.outer_iterations;
    progress.inner_iterations = earlier_inner_ + report.inner_iterations;
    progress.objective = f;
    progress.max_violation = violation(eq_, in_);
    progress.stationarity = stationarity();
    progress.elapsed_ms = elapsed_ms();
    return progress_(progress);
  }

  double violation(const ConstVector& eq, const ConstVector& in) const {
    double worst = eq.size() ? eq.cwiseAbs().cwiseProduct(eq_units_).maxCoeff() : 0.0;
    if (in.size()) worst = std::max(worst, in.cwiseProduct(in_units_).maxCoeff());
    return std::max(worst, 0.0);
  }

  // max_j y_j |g_j| over the satisfied inequalities: zero at a KKT point.
  double complementarity() const {
    double worst = 0.0;
    for (Eigen::Index j = 0; j < in_.size(); ++j) worst = std::max(worst, y_in_[j] * std::max(0.0, -in_[j]));
    return worst;
  }

  // Into slack, per row, the slack minimising psi_j for shifted = mu_j + rho_j g_j: the positive
  // root of rho s^2 + shifted s - beta = 0, in the form that does not cancel. Written over whole
  // arrays so that the square roots (and the callers' logarithms) run vectorised: they are
  // evaluated for every row at every line-search trial. With r = sqrt(shifted^2 + 4 beta rho)
  // and a = |shifted|, the root is 2 beta / (a + r) for shifted > 0 and (r + a) / (2 rho)
  // otherwise; both are (2 beta rho - min(shifted, 0) (a + r)) / (rho (a + r)), a sum of
  // non-negative terms over a positive denominator: one division per row and no selection
  // (Eigen 3.4 does not vectorise select(), and GCC vectorises its loop only sometimes).
  void barrier_slacks(const ConstVector& in, Vector& slack) const {
    const auto rho = rho_in_.array();
    const auto shifted = mu_.array() + rho * in.array();
    slack.array() = shifted.abs() + (shifted.square() + 4.0 * barrier_ * rho).sqrt();
    slack.array() = (2.0 * barrier_ * rho - shifted.min(0.0) * slack.array()) / (rho * slack.array());
  }

  double augmented_value(double f, const ConstVector& eq, const ConstVector& in) {
    double value = f + lambda_.dot(eq) + 0.5 * (rho_eq_.array() * eq.array().square()).sum();
    if (in.size() == 0) return value;
    const auto mu = mu_.array();
    const auto rho = rho_in_.array();
    if (barrier_ > 0.0) {
      // log of the slack itself: recovered as gap - g_j it can round to zero on a violated row.
      barrier_slacks(in, slack_);
      const auto gap = in.array() + slack_.array();
      return value + (mu * gap + 0.5 * rho * gap.square()).sum() - barrier_ * slack_log_sum();
    }
    const auto shifted = (mu + rho * in.array()).cwiseMax(0.0);
    return value + ((shifted.square() - mu.square()) / (2.0 * rho)).sum();
  }

  // sum_j log s_j over slack_, as the logarithms of products of four slacks where no product
  // leaves [1e-300, 1e300] (a logarithm is the dearest operation of a line-search trial's
  // value, one per row), and slack by slack otherwise.
  double slack_log_sum() {
    const Eigen::Index quarter = slack_.size() / 4, rest = slack_.size() - 4 * quarter;
    const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 4>> columns(slack_.data(), quarter, 4);
    slack_products_.array() = columns.col(0).array() * columns.col(1).array() * columns.col(2).array() * columns.col(3).array();
    if (quarter > 0 && !(slack_products_.minCoeff() >= 1e-300 && slack_products_.maxCoeff() <= 1e300)) {
      return slack_.array().log().sum();
    }
    return slack_products_.array().log().sum() + slack_.tail(rest).array().log().sum();
  }

  // Evaluates at z: f, and into lagrangian_gradient_ the gradient of L_A; y_eq_, y_in_ hold
  // the first-order multiplier estimates lambda + rho c and max(0, mu + rho g), or beta / s
  // with the barrier, whose curvatures go to barrier_weight_.
  double evaluate_augmented(const ConstVector& z) {
    const double f = nlp_.evaluate(z, gradient_, eq_, in_);
    augment();
    return f;
  }

  // The same from the last evaluation, after the multipliers or penalties changed.
  void augment() {
    if (barrier_ > 0.0) barrier_slacks(in_, slack_);
    augment_from_slacks();
  }

  // augment() with slack_ holding the slacks of in_ already (with the barrier).
  void augment_from_slacks() {
    y_eq_ = lambda_ + rho_eq_.cwiseProduct(eq_);
    if (barrier_ > 0.0) {
      const auto slack = slack_.array();
      y_in_.array() = barrier_ / slack;
      barrier_weight_.array() = barrier_ * rho_in_.array() / (rho_in_.array() * slack.square() + barrier_);
    } else {
      y_in_ = (mu_ + rho_in_.cwiseProduct(in_)).cwiseMax(0.0);
    }
    lagrangian_gradient_ = gradient_;
    nlp_.add_jacobian_transpose(y_eq_, y_in_, lagrangian_gradient_);
  }

  // Why a solve ended; the value is the number its description quotes.
  enum class Ending {
    converged,
    non_finite,
    not_factorised,
    infeasible,
    no_progress,
    no_decrease,
    outer_limit,
    small_change,
    iteration_limit,
    not_stationary,
    stopped,
  };

  std::string describe(Ending ending, double value) const {
    switch (ending) {
      case Ending::converged: return "converged";
      case Ending::non_finite: return "non-finite objective or gradient";
      case Ending::not_factorised: return "the Gauss-Newton matrix could not be factorised";
      case Ending::infeasible:
        return "infeasible or stalled: violation " + format_number(value) + " persists at the maximum penalty";
      case Ending::no_progress:
        return "infeasible or stalled: violation " + format_number(value) + " fell by less than a tenth in each of " +
               std::to_string(settings_.stall_outer_iterations) + " outer iterations";
      case Ending::no_decrease: return "the line search found no decrease";
      case Ending::outer_limit:
        return "no convergence within " + std::to_string(static_cast<int>(value)) + " outer iterations";
      case Ending::small_change: return "the Lagrangian changed by less than " + format_number(value);
      case Ending::iteration_limit:
        return "no convergence within " + std::to_string(static_cast<int>(value)) + " iterations";
      case Ending::not_stationary: return "final point fails the convergence test";
      case Ending::stopped: return "stopped by the progress callback";
    }
    return "unknown";
  }

  // The convergence test: feasible, stationary and complementary within the tolerances.
  bool meets_tolerances(double worst_violation, double worst_gradient, double worst_complementarity) const {
    return worst_violation <= settings_.feasibility_tolerance && worst_gradient <= stationarity_tolerance() &&
           worst_complementarity <= stationarity_tolerance();
  }

  // max |grad_z L| at the last evaluation, where it equals the gradient of L_A.
  double stationarity() const { return lagrangian_gradient_.size() ? lagrangian_gradient_.cwiseAbs().maxCoeff() : 0.0; }

  // The convergence test at the last evaluation, with its multiplier estimates y.
  bool converged_here() const { return meets_tolerances(violation(eq_, in_), stationarity(), complementarity()); }

  SolverReport finish(SolverReport report, double f, SolverStatus status, Ending ending, double value = 0.0) {
    report.objective = f;
    report.max_violation = violation(eq_, in_);
    report.stationarity = stationarity();
    report.complementarity = complementarity();
    report.status = status;
    ending_ = ending;
    ending_value_ = value;
    // Never report convergence on a point that is not feasible and stationary.
    if (status == SolverStatus::converged &&
        !meets_tolerances(report.max_violation, report.stationarity, report.complementarity)) {
      report.status = SolverStatus::stalled;
      ending_ = Ending::not_stationary;
    }
    return report;
  }

  SolverReport second_order(Eigen::VectorXd& z, double initial_penalty, double initial_barrier) {
    SolverReport report;
    rho_eq_.setConstant(initial_penalty);
    rho_in_.setConstant(initial_penalty);
    // The model's activity serves the active-set refinement alone, which runs without the barrier.
    if (initial_barrier == 0.0) model_activity_.setZero();
    barrier_ = initial_barrier;
    double inner_tolerance = settings_.initial_inner_tolerance * objective_scale_;
    double f = evaluate_augmented(z);
    previous_eq_ = eq_.cwiseAbs().cwiseProduct(eq_units_);
    previous_in_ = in_.cwiseMax(0.0).cwiseProduct(in_units_);
    double previous_worst = violation(eq_, in_);
    int flat_outer_iterations = 0;
    int pressed_outer_iterations = 0;  // in a row, each ended by two pressed steps (below)
    report.outer_iterations = 1;
    if (!continue_after(report, f)) return finish(report, f, SolverStatus::stopped, Ending::stopped);
    for (int outer = 0; outer < settings_.max_outer_iterations; ++outer) {
      report.outer_iterations = outer + 1;
      bool line_search_failed = false;
      bool pressed_ending = false;
      // L_A at z, once known: the line search's value at the point it accepted, which holds
      // until the multipliers, penalties or barrier change at the end of the outer iteration.
      double current = std::numeric_limits<double>::quiet_NaN();
      double last_step = 1.0, last_slope = 0.0;
      for (int inner = 0; inner < settings_.max_inner_iterations; ++inner) {
        if (!std::isfinite(f) || !lagrangian_gradient_.allFinite()) {
          return finish(report, f, SolverStatus::numerical_failure, Ending::non_finite);
        }
        if (lagrangian_gradient_.cwiseAbs().maxCoeff() <= inner_tolerance) break;
        ++report.inner_iterations;
        // With the slack barrier, the factorised matrix weights every row by its curvature.
        // Without, it weights the rows active at z and those active where the last step's model
        // ended. A full step often leaves rows of its model's activity just inside
        // their nonlinear constraint (inactive at z); a matrix without them sends the next step
        // straight back across, and the steps alternate between long and short. Keeping them
        // costs nothing: the refinement's systems drop the rows it finds inactive.
        for (Eigen::Index j = 0; j < in_.size() && barrier_ == 0.0; ++j) {
          const bool weighted = y_in_[j] > 0.0 || model_activity_[j] > 0.0;
          w_in_[j] = weighted ? rho_in_[j] : 0.0;
        }
        const Vector& row_weights = barrier_ > 0.0 ? barrier_weight_ : w_in_;
        rhs_ = -lagrangian_gradient_;
        double delta = settings_.regularization * objective_scale_;
        bool factorised = nlp_.newton_direction(y_in_, rho_eq_, row_weights, delta, rhs_, direction_);
        for (int attempt = 1; attempt < 12 && !factorised; ++attempt) {
          delta *= 10.0;
          factorised = nlp_.newton_direction(y_in_, rho_eq_, row_weights, delta, rhs_, direction_);
        }
        // A step that fails is counted and reported too, at the point it leaves unchanged.
        if (!factorised || !direction_.allFinite()) {
          continue_after(report, f);
          return finish(report, f, SolverStatus::numerical_failure, Ending::not_factorised);
        }
        if (barrier_ == 0.0) {
          refine_active_set();
        } else if (keep_sample_curvature_) {
          add_sample_curvature();
        }
        const double slope = lagrangian_gradient_.dot(direction_);
        if (!(slope < 0.0)) {
          if (!continue_after(report, f)) return finish(report, f, SolverStatus::stopped, Ending::stopped);
          line_search_failed = true;
          break;
        }
        if (std::isnan(current)) current = augmented_value(f, eq_, in_);
        if (!std::isfinite(current)) {
          continue_after(report, f);
          return finish(report, f, SolverStatus::numerical_failure, Ending::non_finite);
        }
        // Each trial is evaluated with its derivatives: most first trials are accepted, and the
        // accepted one is then the next point without a second evaluation. A rejected trial
        // leaves the Nlp linearised at itself, so a line search that fails evaluates z again.
        // Plain halving from 1 is kept for what it costs in steps: on 30 seeded lab pairs (the
        // Monte-Carlo rule; one core, -O2 -march=native; an initial penalty of 10) it took
        // 10 519 steps, all converged and certified, mean E 0.0097. A first trial at twice the
        // last accepted step took 9 826 (E 0.0101) but 241 for the default pair against 122;
        // quadratic interpolation, cut to [0.1, 0.5] or [0.3, 0.5] of each rejected trial,
        // 19 725 (E 0.0080) or 11 351 (E 0.0132);
        // a first trial from a model of L_A along the step (the slack barrier's terms exact on
        // the linearised rows, the dropped curvature taken off), the largest of 2, 1, ..., 1/32
        // it predicts acceptable, 11 087. The model's minimiser among them was the accepted
        // step in all but 8 of the default pair's steps, but those were 135.
        double step = 1.0;
        bool accepted = false;
        double trial_value = current, trial_f = f;
        for (int halving = 0; halving < 40; ++halving, step *= 0.5) {
          trial_ = z + step * direction_;
          trial_f = nlp_.evaluate(trial_, trial_gradient_, eq_trial_, in_trial_);
          if (!std::isfinite(trial_f)) continue;
          trial_value = augmented_value(trial_f, eq_trial_, in_trial_);
          if (trial_value <= current + 1e-4 * step * slope) {
            accepted = true;
            break;
          }
        }
        if (!accepted) {
          f = evaluate_augmented(z);
          if (!continue_after(report, f)) return finish(report, f, SolverStatus::stopped, Ending::stopped);
          line_search_failed = true;
          break;
        }
        // Two short steps in a row along the same slope: the iterate presses against a point
        // where L_A jumps, which the model cannot see (a segment row where it changes from the
        // Lipschitz bound to the exact minimum), each step halving the distance to it without
        // passing. Left alone, the line search creeps on like that, each step dearer by one
        // more halving, until a step gets nowhere; ending the inner iteration here hands over
        // to the update of the multipliers and the barrier.
        const bool pressed = step <= pressed_step && last_step <= pressed_step &&
                             std::abs(slope - last_slope) <= 0.05 * std::abs(last_slope);
        last_step = step;
        last_slope = slope;
        z = trial_;
        current = trial_value;
        f = trial_f;
        swap_storage(gradient_, trial_gradient_);
        swap_storage(eq_, eq_trial_);
        swap_storage(in_, in_trial_);
        // The accepted trial's value took its slacks, at the same multipliers and penalties.
        augment_from_slacks();
        if (!continue_after(report, f)) return finish(report, f, SolverStatus::stopped, Ending::stopped);
        if (pressed) {
          pressed_ending = true;
          break;
        }
      }
      // The update shrinks a jump of the barrier rows (beta falls), and a later inner iteration
      // may pass it; pressed in three outer iterations in a row, it counts as a line search that
      // failed (a stall once the tolerances are final). Counting two in a row so stalled one
      // of 100 seeded lab plans, which converges this way.
      pressed_outer_iterations = pressed_ending ? pressed_outer_iterations + 1 : 0;
      if (pressed_outer_iterations >= 3) line_search_failed = true;

      // First-order multiplier update, safeguarded; then the convergence test at the new
      // multipliers, where grad L(z, lambda, mu) equals the last grad L_A.
      lambda_ = y_eq_.cwiseMax(-multiplier_bound()).cwiseMin(multiplier_bound());
      mu_ = y_in_.cwiseMin(multiplier_bound());
      const double worst = violation(eq_, in_);
      if (meets_tolerances(worst, stationarity(), complementarity())) {
        return finish(report, f, SolverStatus::converged, Ending::converged);
      }

      // Grow the penalty only where feasibility stalls.
      bool penalty_grew = false;
      bool at_max_penalty = true;
      grow_penalties(eq_.cwiseAbs().cwiseProduct(eq_units_), rho_eq_, previous_eq_, penalty_grew, at_max_penalty);
      grow_penalties(in_.cwiseMax(0.0).cwiseProduct(in_units_), rho_in_, previous_in_, penalty_grew, at_max_penalty);
      if (worst > settings_.feasibility_tolerance && at_max_penalty && !penalty_grew) {
        return finish(report, f, SolverStatus::stalled, Ending::infeasible, worst);
      }
      const bool flat = worst > settings_.feasibility_tolerance && worst > 0.9 * previous_worst && penalty_grew;
      flat_outer_iterations = flat ? flat_outer_iterations + 1 : 0;
      previous_worst = worst;
      if (flat_outer_iterations >= settings_.stall_outer_iterations) {
        return finish(report, f, SolverStatus::stalled, Ending::no_progress, worst);
      }
      if (line_search_failed && inner_tolerance <= stationarity_tolerance() && !penalty_grew) {
        return finish(report, f, SolverStatus::stalled, Ending::no_decrease);
      }
      inner_tolerance = std::max(stationarity_tolerance(), inner_tolerance * settings_.inner_tolerance_decrease);
      // The floor keeps the slacks far from underflow, where their logarithm would be infinite;
      // the complementarity it leaves (about beta) is far below any tolerance.
      barrier_ = std::max(barrier_ * settings_.slack_barrier_decrease, std::min(barrier_, minimum_barrier));
      augment();
    }
    return finish(report, f, SolverStatus::max_iterations, Ending::outer_limit, settings_.max_outer_iterations);
  }

  // The Gauss-Newton step models only the inequalities it weights (active at z or in the last
  // model), so a step that runs into others (a path pulled through an obstacle) is cut back
  // hard by the line search. The model of L_A with linearised inequalities,
  //   m(d) = b^T d + d^T M0 d / 2 + sum_j max(0, mu_j + rho_j (g_j + G_j d))^2 / (2 rho_j),
  // with b = grad f + C^T y_eq and M0 the Gauss-Newton matrix without inequality terms, is
  // piecewise quadratic and convex. This minimises it by semismooth Newton with an exact line
  // search (as QPALM does for its subproblems; Hermans, Themelis and Patrinos, 2022), from the
  // Gauss-Newton step, a descent direction of m at d = 0 (its first Newton step when the
  // weighted rows are those active at z): with the activity at the current d, solve for the
  // next, and stop once the activity repeats at a full step. Every iteration lowers m, so the
  // result descends on L_A (grad m(0) = grad L_A) and replaces the Gauss-Newton step in
  // direction_. The Newton systems differ from the factorised one only in
  // the rows whose activity changed, so conjugate gradients preconditioned by that
  // factorisation solve them in few iterations; an inexact solve only shortens the progress
  // the exact line search then makes.
  void refine_active_set() {
    if (settings_.active_set_iterations <= 0 || in_.size() == 0) return;
    step_.setZero();
    model_product_.setZero();
    linearised_ = in_;
    for (Eigen::Index j = 0; j < in_.size(); ++j) w_active_[j] = y_in_[j] > 0.0 ? rho_in_[j] : 0.0;
    candidate_ = direction_;
    for (int k = 0; k < settings_.active_set_iterations; ++k) {
      change_ = candidate_ - step_;
      apply_model_matrix(change_, matrix_change_, jacobian_change_);
      const double tau = model_step_length(change_.dot(matrix_change_),
                                           lagrangian_gradient_.dot(change_) - y_in_.dot(jacobian_change_) +
                                               model_product_.dot(change_));
      if (!(tau > 0.0)) break;
      step_ += tau * change_;
      model_product_ += tau * matrix_change_;
      linearised_ += tau * jacobian_change_;
      bool changed = false;
      for (Eigen::Index j = 0; j < in_.size(); ++j) {
        const bool active = mu_[j] + rho_in_[j] * linearised_[j] > 0.0;
        changed |= active != (w_active_[j] > 0.0);
        w_active_[j] = active ? rho_in_[j] : 0.0;
        y_model_[j] = active ? mu_[j] + rho_in_[j] * in_[j] : 0.0;
      }
      if (!changed && tau == 1.0) break;
      // The minimiser of m for the new activity: (M0 + G_A^T R_A G_A) d = -(b + G_A^T (mu + rho g)_A).
      rhs_ = gradient_;
      nlp_.add_jacobian_transpose(y_eq_, y_model_, rhs_);
      rhs_ = -rhs_;
      if (!conjugate_gradients() || !candidate_.allFinite()) break;
    }
    if (lagrangian_gradient_.dot(step_) < 0.0) direction_ = step_;
    model_activity_ = w_active_;
  }

  // The factorised matrix M leaves out the negative curvature N of each sample's block (positive
  // semidefinite); where M - N, the augmented Lagrangian's Hessian, is positive definite, its
  // Newton step converges where M's creeps. Truncated conjugate gradients on
  // (M - N) d = -grad L_A from d = 0, preconditioned by M, so that the first direction is M's own
  // step, replace direction_ by their last iterate; they stop at the tolerance, the iteration
  // limit or a direction of non-positive curvature, and every iterate before that descends
  // (Nocedal and Wright, Numerical Optimization, 2006, Algorithm 7.1).
  void add_sample_curvature() {
    candidate_.setZero();
    cg_residual_ = rhs_;
    cg_preconditioned_ = direction_;
    cg_direction_ = direction_;
    cg_factorised_product_ = rhs_;
    int updates = 0;
    conjugate_gradient_iterations(
        [&](const Vector& p, Vector& out) { nlp_.subtract_dropped_curvature(p, out); },
        settings_.curvature_iterations, settings_.curvature_tolerance, updates);
    if (updates > 0 && candidate_.allFinite()) direction_ = candidate_;
  }

  // out = M0 d, from the factorised matrix M0 + G^T W_in G; jacobian_d receives G d.
  void apply_model_matrix(const Vector& d, Vector& out, Vector& jacobian_d) {
    nlp_.apply_newton_matrix(d, out);
    jacobian_d.setZero();
    nlp_.add_inequality_jacobian_product(d, jacobian_d);
    weighted_ = -w_in_.cwiseProduct(jacobian_d);
    nlp_.add_jacobian_transpose(zero_eq_, weighted_, out);
  }

  // candidate_ ~ (M + D)^-1 rhs_ by conjugate gradients from candidate_, preconditioned by the
  // factorised matrix M = M0 + G^T W_in G, where D = G^T (W_active - W_in) G holds the rows
  // whose activity changed; false on a breakdown (no positive curvature).
  bool conjugate_gradients() {
    activity_change_ = w_active_ - w_in_;
    nlp_.apply_newton_matrix(candidate_, cg_product_);
    nlp_.add_weighted_inequality_gram(activity_change_, candidate_, cg_product_);
    cg_residual_ = rhs_ - cg_product_;
    nlp_.solve_newton(cg_residual_, cg_preconditioned_);
    cg_direction_ = cg_preconditioned_;
    cg_factorised_product_ = cg_residual_;
    int updates = 0;
    return conjugate_gradient_iterations(
        [&](const Vector& p, Vector& out) { nlp_.add_weighted_inequality_gram(activity_change_, p, out); },
        settings_.conjugate_gradient_iterations, settings_.conjugate_gradient_tolerance, updates);
  }

  // The iterations of conjugate gradients on (M + D) x = b, preconditioned by the factorised M,
  // from x in candidate_ with residual r = b - (M + D) x in cg_residual_, z = M^-1 r in
  // cg_preconditioned_ and cg_direction_, and M z in cg_factorised_product_; add_change(p, out)
  // adds D p to out. They run until r^T M^-1 r falls by tolerance^2 or for at most limit
  // iterations (true), or to a direction of non-positive curvature (false); updates counts the
  // changes of candidate_. Each search direction p = z + beta p' has M p = r + beta M p', so
  // an iteration costs one solve with the factors and the product D p.
  template <class AddChange>
  bool conjugate_gradient_iterations(const AddChange& add_change, int limit, double tolerance, int& updates) {
    double residual_dot = cg_residual_.dot(cg_preconditioned_);
    const double target = tolerance * tolerance * residual_dot;
    for (updates = 0; updates < limit && residual_dot > target; ++updates) {
      cg_product_ = cg_factorised_product_;
      add_change(cg_direction_, cg_product_);
      const double curvature = cg_direction_.dot(cg_product_);
      if (!(curvature > 0.0)) return false;
      const double alpha = residual_dot / curvature;
      candidate_ += alpha * cg_direction_;
      cg_residual_ -= alpha * cg_product_;
      nlp_.solve_newton(cg_residual_, cg_preconditioned_);
      const double next = cg_residual_.dot(cg_preconditioned_);
      const double beta = next / residual_dot;
      cg_direction_ = cg_preconditioned_ + beta * cg_direction_;
      cg_factorised_product_ = cg_residual_ + beta * cg_factorised_product_;
      residual_dot = next;
    }
    return true;
  }

  // The minimiser over tau in [0, 1] of m(step_ + tau change_), from its slope
  //   linear + tau curvature + sum_j (G change)_j max(0, mu_j + rho_j (l_j + tau (G change)_j)),
  // which is piecewise linear and non-decreasing (l: the linearised inequalities at step_).
  // Rows active at both ends add to the linear and curvature terms, rows inactive at both add
  // nothing, so only the rows that switch in between are visited per trial tau. Zero when the
  // change does not descend.
  double model_step_length(double curvature, double linear) {
    Eigen::Index switching = 0;
    for (Eigen::Index j = 0; j < in_.size(); ++j) {
      const double at_start = mu_[j] + rho_in_[j] * linearised_[j];
      const double at_end = at_start + rho_in_[j] * jacobian_change_[j];
      if (at_start > 0.0 && at_end > 0.0) {
        linear += jacobian_change_[j] * at_start;
        curvature += rho_in_[j] * jacobian_change_[j] * jacobian_change_[j];
      } else if (at_start > 0.0 || at_end > 0.0) {
        switching_rows_[switching++] = j;
      }
    }
    const auto slope_at = [&](double tau) {
      double slope = linear + tau * curvature;
      for (Eigen::Index i = 0; i < switching; ++i) {
        const Eigen::Index j = switching_rows_[i];
        const double shifted = mu_[j] + rho_in_[j] * (linearised_[j] + tau * jacobian_change_[j]);
        if (shifted > 0.0) slope += jacobian_change_[j] * shifted;
      }
      return slope;
    };
    double low = 0.0, high = 1.0, low_slope = slope_at(0.0), high_slope = slope_at(1.0);
    if (!(low_slope < 0.0)) return 0.0;
    if (high_slope <= 0.0) return 1.0;
    // Regula falsi, with a bisection every third step so that the bracket always shrinks.
    for (int i = 0; i < 60 && high - low > 1e-12; ++i) {
      double tau = (low * high_slope - high * low_slope) / (high_slope - low_slope);
      if (!(tau > low && tau < high) || i % 3 == 2) tau = 0.5 * (low + high);
      const double slope = slope_at(tau);
      if (std::abs(slope) <= 1e-12 * std::abs(low_slope)) return tau;
      if (slope < 0.0) {
        low = tau;
        low_slope = slope;
      } else {
        high = tau;
        high_slope = slope;
      }
    }
    return low;
  }

  // Raises rho_i where violation v_i is above tolerance and fell by less than the required
  // fraction of its previous value, which it then replaces.
  template <class Violations>
  void grow_penalties(const Violations& violations, Vector& rho, Vector& previous, bool& grew,
                      bool& at_max_penalty) const {
    for (Eigen::Index i = 0; i < rho.size(); ++i) {
      const double v = violations.coeff(i);
      if (v > settings_.feasibility_tolerance && v > settings_.feasibility_decrease * previous[i]) {
        grew |= rho[i] < max_penalty();
        rho[i] = std::min(max_penalty(), rho[i] * settings_.penalty_growth);
      }
      if (v > settings_.feasibility_tolerance && rho[i] < max_penalty()) at_max_penalty = false;
      previous[i] = v;
    }
  }

  SolverReport first_order(Eigen::VectorXd& z) {
    SolverReport report;
    barrier_ = 0.0;
    rho_eq_.setConstant(settings_.first_order_penalty);
    rho_in_.setConstant(settings_.first_order_penalty);
    rms_.setZero();
    double f = evaluate_augmented(z);
    double previous = augmented_value(f, eq_, in_);
    if (!continue_after(report, f)) return finish(report, f, SolverStatus::stopped, Ending::stopped);
    for (int iteration = 0; iteration < settings_.first_order_iterations; ++iteration) {
      if (!std::isfinite(f) || !lagrangian_gradient_.allFinite()) {
        return finish(report, f, SolverStatus::numerical_failure, Ending::non_finite);
      }
      report.inner_iterations = report.outer_iterations = iteration + 1;
      rms_ = settings_.rmsprop_decay * rms_ + (1.0 - settings_.rmsprop_decay) * lagrangian_gradient_.cwiseAbs2();
      z.array() -= settings_.learning_rate * lagrangian_gradient_.array() / (rms_.array().sqrt() + settings_.rmsprop_epsilon);
      f = nlp_.evaluate(z, gradient_, eq_, in_);
      lambda_ += rho_eq_.cwiseProduct(eq_);
      mu_ = (mu_ + rho_in_.cwiseProduct(in_)).cwiseMax(0.0);
      augment();
      if (!continue_after(report, f)) return finish(report, f, SolverStatus::stopped, Ending::stopped);
      const double current = augmented_value(f, eq_, in_);
      // The reference stops on a small change of the Lagrangian; we also stop when converged.
      if (converged_here()) return finish(report, f, SolverStatus::converged, Ending::converged);
      if (std::abs(current - previous) < settings_.first_order_lagrangian_change) {
        return finish(report, f, SolverStatus::stalled, Ending::small_change, settings_.first_order_lagrangian_change);
      }
      previous = current;
    }
    return finish(report, f, SolverStatus::max_iterations, Ending::iteration_limit, settings_.first_order_iterations);
  }

  Nlp& nlp_;
  SolverSettings settings_;
  ProgressCallback progress_;
  bool keep_sample_curvature_;  // SolverSettings::sample_curvature, resolved for this problem
  std::chrono::steady_clock::time_point started_;
  int attempt_ = 0;        // of the second-order solve under way
  int earlier_inner_ = 0;  // inner iterations of its earlier attempts
  Ending ending_ = Ending::converged;
  double ending_value_ = 0.0;
  double barrier_ = 0.0;  // beta of the slack barrier; zero in the first-order method
  double objective_scale_ = 1.0;            // k of the solve under way
  double requested_objective_scale_ = 1.0;  // k of the second-order solves (set_objective_scale)
  static constexpr double minimum_barrier = 1e-30;
  static constexpr double pressed_step = 1.0 / 16.0;  // a step this short, twice, may be pressed
  BufferArena arena_;  // the storage of every vector below
  Vector gradient_{nullptr, 0}, trial_gradient_{nullptr, 0}, guess_{nullptr, 0}, lagrangian_gradient_{nullptr, 0};
  Vector direction_{nullptr, 0}, rhs_{nullptr, 0}, trial_{nullptr, 0}, rms_{nullptr, 0};
  Vector candidate_{nullptr, 0}, step_{nullptr, 0}, model_product_{nullptr, 0}, change_{nullptr, 0};
  Vector matrix_change_{nullptr, 0}, zero_eq_{nullptr, 0};
  Vector eq_units_{nullptr, 0}, in_units_{nullptr, 0};  // set_violation_units
  Vector eq_{nullptr, 0}, eq_trial_{nullptr, 0}, lambda_{nullptr, 0}, rho_eq_{nullptr, 0}, y_eq_{nullptr, 0};
  Vector previous_eq_{nullptr, 0};
  Vector in_{nullptr, 0}, in_trial_{nullptr, 0}, mu_{nullptr, 0}, rho_in_{nullptr, 0}, y_in_{nullptr, 0};
  Vector w_in_{nullptr, 0}, previous_in_{nullptr, 0};
  Vector linearised_{nullptr, 0}, w_active_{nullptr, 0}, y_model_{nullptr, 0}, jacobian_change_{nullptr, 0};
  Vector weighted_{nullptr, 0}, activity_change_{nullptr, 0}, model_activity_{nullptr, 0};
  // psi_j's curvature, and the slacks of the last barrier_slacks()
  Vector barrier_weight_{nullptr, 0}, slack_{nullptr, 0};
  Vector slack_products_{nullptr, 0};  // slack_log_sum()'s products of four
  Vector cg_residual_{nullptr, 0}, cg_preconditioned_{nullptr, 0}, cg_direction_{nullptr, 0};
  Vector cg_product_{nullptr, 0}, cg_factorised_product_{nullptr, 0};
  Eigen::Map<Eigen::Matrix<Eigen::Index, Eigen::Dynamic, 1>> switching_rows_{nullptr, 0};
};

}  // namespace sceto::detail
