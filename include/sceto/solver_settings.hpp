#pragma once

#include <functional>
#include <string>
#include <vector>

#include <sceto/detail/validation.hpp>

namespace sceto {

// The inner strategy of the augmented-Lagrangian solver.
enum class InnerMethod {
  // Gauss-Newton steps on the augmented Lagrangian with an Armijo line search; the step
  // solves a time-banded system plus the low-rank ergodic term. The inequality terms are
  // smoothed by a slack barrier (initial_slack_barrier); without it, each step is refined for
  // the inequalities it would activate (active_set_iterations).
  second_order,
  // The SC-ETO reference method: one RMSProp-scaled gradient step per multiplier update, with
  // a fixed penalty (Lerch, Dong, Abraham, ICRA 2023, and its public code).
  first_order,
};

// What a second-order step does with the negative curvature of each sample's block of the
// Newton matrix (the ergodic metric's own second derivatives and the multiplier-weighted
// obstacle Hessians), which the factorised matrix drops by projecting onto the positive
// semidefinite cone: the ergodic part always, each whole block where the matrix is not
// positive definite with the obstacle Hessians as they are.
enum class SampleCurvature {
  // kept for problems without nonlinear inequality constraints (obstacle barriers, robot
  // separations), dropped otherwise: see SolverSettings::sample_curvature
  automatic,
  // every step solves the factorised matrix alone
  dropped,
  // with the slack barrier, every step is refined toward the Newton step of the whole matrix,
  // the augmented Lagrangian's Hessian (curvature_iterations)
  kept,
};

enum class SolverStatus {
  converged,           // max violation, stationarity and complementarity within tolerance
  max_iterations,      // the iteration budget ran out first
  stalled,             // no further progress: infeasible constraints, or a line search that failed
  numerical_failure,   // a non-finite value or a factorisation that regularisation could not rescue
  stopped,             // the progress callback asked the solve to stop
};

inline const char* to_string(SolverStatus status) {
  switch (status) {
    case SolverStatus::converged: return "converged";
    case SolverStatus::max_iterations: return "max_iterations";
    case SolverStatus::stalled: return "stalled";
    case SolverStatus::numerical_failure: return "numerical_failure";
    case SolverStatus::stopped: return "stopped";
  }
  return "unknown";
}

// One solve begun again after a stall: its initial penalty and slack barrier, as multiples of
// SolverSettings::initial_penalty and initial_slack_barrier.
struct StallRestart {
  double penalty_factor = 1.0;
  double barrier_factor = 1.0;
};

// Every default is documented where it is set.
struct SolverSettings {
  InnerMethod inner = InnerMethod::second_order;

  // Converged means max constraint violation <= feasibility_tolerance (dynamics, start, goal,
  // bounds, every barrier condition), max |grad_z L(z, lambda, mu)| <= k stationarity_tolerance
  // and max_j y_j |g_j| <= k stationarity_tolerance over the satisfied inequalities g_j <= 0,
  // with y the final inequality multipliers and k the objective's scale (reference_objective;
  // 1 at the paper's weights).
  double feasibility_tolerance = 1e-6;
  double stationarity_tolerance = 1e-5;

  // The second-order method's penalties, slack barrier and stationarity tolerances are set for
  // objectives of the size the paper's weights give: on the straight line from start to goal,
  // flown by the controls that follow it, f is 1.9 for the cluttered lab's default pair and 0.99
  // to 15.1 for 2000 seeded start-goal pairs there (the Monte-Carlo rule; the control term is at
  // most 0.0035 of it). A much larger objective, from a larger ergodic or control weight say,
  // outweighs the first outer iterations' penalties, which then settle far from feasibility,
  // take many steps or stall. A Solver whose problem's objective on that line, f0, exceeds
  // reference_objective multiplies initial_penalty,
  // initial_slack_barrier, max_penalty, multiplier_bound, regularization and the inner and
  // stationarity tolerances by k = f0 / reference_objective, which is solving for f / k: the
  // same iterates but for rounding, with multipliers k times as large (SolverReport::
  // objective_scale). k is the
  // problem's, whatever the guess, so a warm start from a plan is judged as its first solve
  // was. The first-order reference method keeps the paper's fixed penalty, and a DenseProblem's
  // solve is never scaled (its objective may carry any offset). On 20 seeded lab pairs (the
  // Monte-Carlo rule; -O3 -march=native), ergodic weights 50, 500, 5e3, 5e4 and 5e5 converged
  // and certified 18, 8, 2, 0 and 0 plans unscaled (14 337 to 83 091 steps), and 19, 18, 19, 18
  // and 19 with 16 (9 554 to 15 391 steps) at a mean E of 0.0188, 0.0091, 0.0048, 0.0072 and
  // 0.0048, against 0.0082 at the paper's weight; the lab's default pair at 5e4 converged and
  // certified in 292 steps (E 0.0035), where unscaled it stalls. 4 converged and certified 19,
  // 20, 20, 20 and 20 (7 349 to 11 747 steps) at a mean E of 0.0136, 0.0076, 0.0044, 0.0037 and
  // 0.0046 (the default pair at 5e4: E 0.00039 in 243 steps), but the lab's free-end plan from
  // the default start stalled at weights 50 and 5e3, and it scales 35 % of the pairs at the
  // paper's weight too (those 20: 6 692 steps against 6 374, mean E 0.00827 against 0.00820);
  // 16 leaves every plan at that weight as it was. Those numbers are from an earlier version
  // of the solver. With this one, the Monte-Carlo study's first 20 pairs (seed 10; -O2
  // -march=native) converge and certify 18, 18, 17, 18 and 18 plans at ergodic weights 50 to
  // 5e5 (5 397 steps, all 20, at 5), and with the control weight raised from 0.1 to 1e5, 1e7
  // and 1e10, 20, 20 and 20 in 4 406, 1 760 and 2 528 steps, where f0 taken with zero controls
  // (which leaves the control term out, so k = 1) got 20, 12 and 0 in 12 101, 16 126 and
  // 22 347. Infinity never scales.
  double reference_objective = 16.0;

  // The second-order method's penalties, barrier, regularisation and tolerances are absolute,
  // and so set for lengths of the size the cluttered lab's have (narrowest extent 3.5 m). Its
  // solve works in lengths divided by l = the workspace's narrowest extent / reference_length,
  // which is solving the problem rescaled to the lab's size (Problem::rescaled), so that the same
  // problem in another unit of length takes the same steps (SolverReport::length_scale). Where l
  // exceeds 1, the dynamics, boundary and control-bound rows meet the feasibility tolerance in
  // the problem's units, l times finer than in the solve's. Measured on the lab with every length
  // multiplied by s (the workspace, obstacles and buffers, start, goal and control bound; the
  // control weight divided by s^2, which leaves the same problem; sceto-plan, -O2): s = 0.01, 0.1,
  // 1, 10, 100 and 1000 took 99, 99, 99, 99, 102 and 103 steps (all at E = 0.004538 within 1e-6),
  // unscaled 6252, 581, 99, 178, 165 and 1319 (E from 0.0037 to 0.0061). 0 leaves lengths
  // as they are; so do the first-order method (the paper's) and models that do not say which of
  // their entries are lengths (see dynamics.hpp).
  double reference_length = 3.5;

  // Outer (multiplier) iterations of the second-order method, and inner Gauss-Newton steps per
  // outer iteration. The default plan in the cluttered lab takes 8 outer iterations of 41, 25,
  // 11, 10, 5, 3, 2 and 2 steps (in the benchmarks' build; builds that round differently may
  // differ).
  int max_outer_iterations = 60;
  int max_inner_iterations = 2000;

  // PHR penalty: starts at initial_penalty for every constraint, and grows by penalty_growth,
  // up to max_penalty, only on constraints whose violation did not fall below
  // feasibility_decrease times its previous value. A small first penalty lets the first outer
  // iterations shape the path by the ergodic metric before feasibility binds it. Seeded
  // start-goal pairs in the cluttered lab (the Monte-Carlo rule; -O2 -march=native), 1 against
  // 10 (each with its restarts, below): 200 pairs took 63 385 against 67 230 steps (mean E
  // 0.00798 against 0.00778), 60 others 19 030 against 22 623 (0.00792 against 0.00776), 30
  // others 9 358 against 10 519 (0.0081 against 0.0097), all converged and certified; the ETO
  // baseline on those 30, 3 558 against 4 631 steps. Ten team problems (those of
  // initial_slack_barrier below) took 1 851 against 2 135 steps, the four drones 160 against
  // 192, though 8 antipodal robots took 335 against 32. More first attempts stall (24 of the
  // 200 against 8). 0.3 left 2 of the 60 unconverged; 3 took 18 401 steps on the 60 but ended
  // at mean E 0.0093 against 0.0078 (both with the three restarts that follow the first).
  double initial_penalty = 1.0;
  double penalty_growth = 10.0;
  double max_penalty = 1e9;
  double feasibility_decrease = 0.25;

  // After a stall, the second-order method solves again from the same guess, with zero
  // multipliers and the penalty and barrier of the next restart in this list (one that would
  // repeat an earlier attempt, with the same penalty and barrier where they act, is passed
  // over). A stall is often a point that minimises the violation only locally, reached along
  // one penalty and barrier path. A plan that nears an obstacle sooner than the DCBF's decay
  // allows from its start, say, holds its start row violated while the penalty grows; a larger
  // barrier keeps the first outer iterations from committing to such a path. The restarts
  // begin with the penalty 10 times larger and the barrier as it was, then go on as that
  // penalty's own restarts would (penalty 10 times larger and barrier 3 times, then barrier 10
  // and 100 times at the first restart's penalty). Of 800 seeded start-goal pairs in the
  // cluttered lab (the Monte-Carlo study's rule), 101 began again at least once, 44 twice, 13
  // three times and 2 four times; 798 converged and certified, the same 798 as from an initial
  // penalty of 10 with the last three restarts, in 261 537 steps against 266 893. With those
  // three restarts alone, the first penalty of 1 converged 797 (one a pair the others miss),
  // and one pair of the study's own 50 stalled after every restart. The report and the plan
  // are those of the last attempt.
  std::vector<StallRestart> stall_restarts = {{10.0, 1.0}, {100.0, 3.0}, {10.0, 10.0}, {10.0, 100.0}};
  // A second-order solve has stalled, too, when its max violation, above the tolerance, fell by
  // less than a tenth in each of this many consecutive outer iterations although the penalty
  // grew in each: in the lab, the stalls above kept their violation to three digits from the
  // first penalty to 1e8, and at the maximum penalty spent their 2000 inner steps per outer
  // iteration to no avail. Converging lab solves shrink their violation every outer iteration.
  int stall_outer_iterations = 3;

  // Inner tolerance on |grad L_A|: loose first, tightened by this factor each outer iteration
  // down to stationarity_tolerance.
  double initial_inner_tolerance = 1e-2;
  double inner_tolerance_decrease = 0.1;

  // The second-order method smooths the inequality terms of the augmented Lagrangian with a
  // logarithmic barrier beta on their slacks, beta starting at initial_slack_barrier and multiplied
  // by slack_barrier_decrease each outer iteration; 0 keeps the plain PHR terms, with the active-set
  // refinement below. The plain terms switch rows on and off, and a path pulled out of obstacles
  // slides along them in many short steps; smoothed, every row is weighted by how close it is to
  // active. On 21 plans in the cluttered lab (the default pair and 20 seeded pairs; the benchmarks'
  // build; an initial penalty of 10), 1e-4 took under half the Gauss-Newton steps of the plain terms
  // (5316 against 11938) and found plans of lower ergodic metric (mean 0.0101 against 0.0200); 3e-5
  // and 3e-4 took 6644 and 6099 steps, decreases of 0.2 and 0.03 5726 and 6278. A team of N robots
  // starts from initial_slack_barrier / N: the team's ergodic metric averages the robots'
  // coefficients, so each robot's samples weigh 1/N of a lone robot's. On 10 team problems (the four
  // drones at gamma 0.1, 0.2 and 0.3, at separations 0.15 and 0.2, and with their corners moved 0.1
  // m inward and outward along x; 2, 4 and 8 antipodal robots) that took 2121 steps in all, against
  // 3246 from 1e-4 and 2212 from 3e-5 for every team (the four drones: 202, 311 and 182; the
  // benchmarks' build; an initial penalty of 10).
  double initial_slack_barrier = 1e-4;
  double slack_barrier_decrease = 0.1;

  // Multipliers are clipped to [-multiplier_bound, multiplier_bound] (safeguarded AL).
  double multiplier_bound = 1e10;

  // Without the slack barrier, each Gauss-Newton step is refined by up to this many semismooth
  // Newton iterations on the augmented Lagrangian's model with linearised inequalities, so that
  // a step also sees the constraints it would activate; 0 keeps the plain Gauss-Newton step. In
  // the cluttered lab, 5 cuts the Gauss-Newton steps by more than half; more iterations
  // minimise the model further than it is worth trusting.
  int active_set_iterations = 5;

  // Each of those iterations solves its Newton system by conjugate gradients preconditioned by
  // the step's factorisation (the systems differ only in rows whose activity changed), to this
  // relative residual in the preconditioner's norm or for at most this many iterations. On 21
  // plans in the cluttered lab, 1e-2 took about half the time of exact refactorisations; 3e-2
  // left one of them stalled inside an obstacle.
  int conjugate_gradient_iterations = 30;
  double conjugate_gradient_tolerance = 1e-2;

  // With the slack barrier, the negative curvature each sample's block drops (SampleCurvature) can
  // be put back: each step is then refined by up to curvature_iterations conjugate-gradient
  // iterations on the whole matrix, preconditioned by the factorised one, to a relative residual of
  // curvature_tolerance in the preconditioner's norm; they stop early at a direction of non-positive
  // curvature, where the whole matrix is indefinite. Away from obstacles this is what the
  // Gauss-Newton steps miss when they creep. Measured with an initial penalty of 10: on 31 plans in
  // the cluttered lab's workspace without its obstacles (the default pair and 30 seeded pairs, one
  // core, the benchmarks' build), kept took 1118 steps in 0.34 to 0.37 s against 6189 in 1.17 to
  // 1.19 s dropped (the default pair 27 against 155), and with the workspace as a constraint 1086
  // steps in 0.33 s against 5028 in 1.00 to 1.03 s; 5 to 50 iterations and tolerances of 1e-3 to 0.1
  // took 1145 to 1233 steps. Along obstacles and between robots it does not pay: with the obstacle
  // Hessians kept whole where the matrix factorises, the default lab plan took 138 against 123
  // steps, the four drones 250 against 202 and 20 seeded lab plans 5486 against 5193 (the
  // benchmarks' build); earlier, while every whole block was projected, 51 lab plans took 15055
  // steps in 12.9 s against 16045 in 11.4 s, and 10 team problems 1933 steps in 12.7 s against 1978
  // in 9.4 s (8 antipodal robots: 221 against 32). Hence automatic keeps it only for problems
  // without nonlinear inequality constraints.
  SampleCurvature sample_curvature = SampleCurvature::automatic;
  int curvature_iterations = 10;
  double curvature_tolerance = 1e-2;

  // Diagonal regularisation of the Gauss-Newton matrix, raised tenfold while a factorisation fails.
  double regularization = 1e-9;

  // The first-order reference method (paper's settings).
  int first_order_iterations = 10000;
  double learning_rate = 0.01;
  double rmsprop_decay = 0.9;
  double rmsprop_epsilon = 1e-8;
  double first_order_penalty = 0.1;
  double first_order_lagrangian_change = 1e-7;
};

// What a solve reports besides its solution.
struct SolverReport {
  SolverStatus status = SolverStatus::numerical_failure;
  std::string reason;
  int outer_iterations = 0;
  int inner_iterations = 0;
  int restarts = 0;  // solves begun again after a stall (both counts above include them)
  // k of SolverSettings::reference_objective: the second-order solve ran as for its objective
  // divided by k (1 for objectives of the paper's size, the first-order method and a
  // DenseProblem)
  double objective_scale = 1.0;
  // l of SolverSettings::reference_length: the solve worked in lengths divided by it (1 for
  // the lab's size, a reference length of 0, models that do not name their length entries, the
  // first-order method and a DenseProblem). The stationarity and
  // complementarity below, and SolverProgress's, are in those units; the violation is in the
  // problem's where l > 1, and bounds it where l < 1
  double length_scale = 1.0;
  double objective = 0.0;
  double max_violation = 0.0;
  double stationarity = 0.0;
  double complementarity = 0.0;  // max_j y_j |g_j| over the satisfied inequalities, y the multipliers
  double solve_time_ms = 0.0;
};

// Where a solve stands, as its progress callback sees it: once at the start of each attempt,
// then after every step (an inner Gauss-Newton step, or a first-order step), also one the
// solver rejects, which leaves the point as it was.
struct SolverProgress {
  InnerMethod method = InnerMethod::second_order;
  int attempt = 0;            // 0, then 1, 2, ... for the solves begun again after a stall
  int outer_iteration = 0;    // under way, 1-based within the attempt; the first-order method's
                              // steps are outer and inner iterations at once (0 at its start)
  int inner_iterations = 0;   // steps so far, over every attempt (as SolverReport counts them)
  double objective = 0.0;     // f: ergodic, control and workspace-penalty terms
  double ergodic_metric = 0.0;
  double max_violation = 0.0;  // as in SolverReport, at the current point
  double stationarity = 0.0;   // max |grad L_A| at the current multipliers and penalties
  double elapsed_ms = 0.0;     // since the solve began
};

// Called with each SolverProgress; returning false stops the solve, which then reports
// SolverStatus::stopped with the point reached (a solve that fails at that step reports its
// failure instead). It runs inside the iterations, so a callback that must not disturb the
// solver's timing or its freedom from allocation should do neither; it must not replace
// itself (set_progress_callback) while it runs.
using ProgressCallback = std::function<bool(const SolverProgress&)>;

// Throws std::invalid_argument naming the first setting outside its range. Every solve checks
// its settings this way before it starts.
inline void validate(const SolverSettings& settings) {
  const std::string what = "SolverSettings";
  const auto require_at_least = [&](int value, int least, const char* name) {
    if (value < least) {
      detail::throw_invalid(what, std::string(name) + " must be at least " + std::to_string(least) + ", got " +
                                      std::to_string(value));
    }
  };
  const auto require_fraction = [&](double value, const char* name) {
    if (!(value > 0.0 && value <= 1.0)) {
      detail::throw_invalid(what, std::string(name) + " must lie in (0, 1], got " + detail::format_number(value));
    }
  };
  // An enum set from an integer may hold a value no enumerator has.
  if (settings.inner != InnerMethod::second_order && settings.inner != InnerMethod::first_order) {
    detail::throw_invalid(what, "inner must be InnerMethod::second_order or first_order, got the value " +
                                    std::to_string(static_cast<int>(settings.inner)));
  }
  if (settings.sample_curvature != SampleCurvature::automatic && settings.sample_curvature != SampleCurvature::dropped &&
      settings.sample_curvature != SampleCurvature::kept) {
    detail::throw_invalid(what, "sample_curvature must be SampleCurvature::automatic, dropped or kept, got the value " +
                                    std::to_string(static_cast<int>(settings.sample_curvature)));
  }
  detail::require_positive(settings.feasibility_tolerance, what, "feasibility_tolerance");
  detail::require_positive(settings.stationarity_tolerance, what, "stationarity_tolerance");
  if (!(settings.reference_objective > 0.0)) {
    detail::throw_invalid(what, "reference_objective must be positive (infinity never scales), got " +
                                    detail::format_number(settings.reference_objective));
  }
  if (!(settings.reference_length >= 0.0 && std::isfinite(settings.reference_length))) {
    detail::throw_invalid(what, "reference_length must be finite and non-negative (0 leaves lengths as they are), got " +
                                    detail::format_number(settings.reference_length));
  }
  require_at_least(settings.max_outer_iterations, 1, "max_outer_iterations");
  require_at_least(settings.max_inner_iterations, 1, "max_inner_iterations");
  detail::require_positive(settings.initial_penalty, what, "initial_penalty");
  detail::require_positive(settings.max_penalty, what, "max_penalty");
  if (settings.max_penalty < settings.initial_penalty) {
    detail::throw_invalid(what, "max_penalty " + detail::format_number(settings.max_penalty) +
                                    " is below initial_penalty " + detail::format_number(settings.initial_penalty));
  }
  detail::require_finite(settings.penalty_growth, what, "penalty_growth");
  if (!(settings.penalty_growth > 1.0)) {
    detail::throw_invalid(what, "penalty_growth must exceed 1, got " + detail::format_number(settings.penalty_growth));
  }
  require_fraction(settings.feasibility_decrease, "feasibility_decrease");
  for (std::size_t i = 0; i < settings.stall_restarts.size(); ++i) {
    const std::string entry = "stall_restarts[" + std::to_string(i) + "]";
    detail::require_positive(settings.stall_restarts[i].penalty_factor, what, entry + ".penalty_factor");
    detail::require_positive(settings.stall_restarts[i].barrier_factor, what, entry + ".barrier_factor");
  }
  require_at_least(settings.stall_outer_iterations, 1, "stall_outer_iterations");
  detail::require_positive(settings.initial_inner_tolerance, what, "initial_inner_tolerance");
  require_fraction(settings.inner_tolerance_decrease, "inner_tolerance_decrease");
  detail::require_finite(settings.initial_slack_barrier, what, "initial_slack_barrier");
  if (settings.initial_slack_barrier < 0.0) {
    detail::throw_invalid(what, "initial_slack_barrier must not be negative, got " +
                                    detail::format_number(settings.initial_slack_barrier));
  }
  if (!(settings.slack_barrier_decrease > 0.0 && settings.slack_barrier_decrease < 1.0)) {
    detail::throw_invalid(what, "slack_barrier_decrease must lie in (0, 1), got " +
                                    detail::format_number(settings.slack_barrier_decrease));
  }
  detail::require_positive(settings.multiplier_bound, what, "multiplier_bound");
  require_at_least(settings.active_set_iterations, 0, "active_set_iterations");
  require_at_least(settings.conjugate_gradient_iterations, 0, "conjugate_gradient_iterations");
  detail::require_positive(settings.conjugate_gradient_tolerance, what, "conjugate_gradient_tolerance");
  require_at_least(settings.curvature_iterations, 1, "curvature_iterations");
  require_fraction(settings.curvature_tolerance, "curvature_tolerance");
  detail::require_finite(settings.regularization, what, "regularization");
  if (settings.regularization < 0.0) {
    detail::throw_invalid(what, "regularization must not be negative, got " + detail::format_number(settings.regularization));
  }
  require_at_least(settings.first_order_iterations, 1, "first_order_iterations");
  detail::require_positive(settings.learning_rate, what, "learning_rate");
  if (!(settings.rmsprop_decay >= 0.0 && settings.rmsprop_decay < 1.0)) {
    detail::throw_invalid(what, "rmsprop_decay must lie in [0, 1), got " + detail::format_number(settings.rmsprop_decay));
  }
  detail::require_positive(settings.rmsprop_epsilon, what, "rmsprop_epsilon");
  detail::require_positive(settings.first_order_penalty, what, "first_order_penalty");
  detail::require_finite(settings.first_order_lagrangian_change, what, "first_order_lagrangian_change");
  if (settings.first_order_lagrangian_change < 0.0) {
    detail::throw_invalid(what, "first_order_lagrangian_change must not be negative, got " +
                                    detail::format_number(settings.first_order_lagrangian_change));
  }
}

}  // namespace sceto
