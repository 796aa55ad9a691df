#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include <sceto/barrier.hpp>
#include <sceto/basis.hpp>
#include <sceto/detail/symmetric_spectrum.hpp>
#include <sceto/detail/validation.hpp>
#include <sceto/measure.hpp>
#include <sceto/metric.hpp>
#include <sceto/team.hpp>
#include <sceto/workspace.hpp>

namespace sceto {

// The largest finite control bound: the solver's penalty squares a bound's distance to the
// control and multiplies it by the penalty, which overflows far beyond this.
inline constexpr double max_finite_control_bound = 1e100;

// The largest weight of an objective term (ergodic, workspace penalty, an entry of the control
// weight): the objective's gradient and curvature carry the weight times squared terms, which
// overflow beyond this for a plan's ordinary sizes.
inline constexpr double max_weight = 1e100;

// The largest value an obstacle's barrier may take in the workspace: its constraint rows are
// squared in the solver's penalty terms too. An obstacle this many of its sizes away from the
// workspace is none that a plan could meet.
inline constexpr double max_obstacle_barrier_value = 1e100;

// The least separation, as a fraction of the workspace's narrowest extent. h_ij's slope is one
// over the separation, and far below the workspace's size its curvature swamps the solver's
// Newton matrix: the four drones in the cluttered lab (narrowest extent 3.5 m) converged at
// separations down to 1e-7 m, though with restarts below 1e-5 m, and failed to factorise at
// 1e-8 m and below. A team that need not keep apart has no separation.
inline constexpr double min_separation_fraction = 1e-8;

// min_separation_fraction of the narrowest extent, divided rather than multiplied so that round
// extents give round limits.
inline double least_separation(double narrowest_extent) { return narrowest_extent / (1.0 / min_separation_fraction); }

template <class Model, class Basis>
class Solver;

// How obstacles constrain a plan.
enum class SafetyConstraint {
  dcbf,      // h(x_{t+1}) >= (1 - gamma) h(x_t): SC-ETO
  distance,  // h(x_t) >= 0 at the samples only: the paper's ETO baseline
  none,      // obstacles ignored
};

// How the workspace box bounds the positions.
enum class WorkspaceBound {
  penalty,     // sum_t sum_i (max(0, w_i - 1) + max(0, -w_i))^2 in the cost, as the paper does
  constraint,  // 0 <= w_i <= 1 as inequality constraints
  none,
};

// A plan over the horizon: states x_0..x_{T-1} (one per column) and controls u_0..u_{T-2},
// with x_{t+1} = f(x_t, u_t).
template <class Model>
struct Plan {
  Eigen::Matrix<double, Model::state_dim, Eigen::Dynamic> states;
  Eigen::Matrix<double, Model::control_dim, Eigen::Dynamic> controls;

  int horizon() const { return static_cast<int>(states.cols()); }
};

// The discrete SC-ETO problem of the paper (Sec. IV), by direct transcription over states and
// controls:
//   minimise    w_E E(x) + (1/(T-1)) sum_t u_t^T R u_t + w_W workspace penalty
//   subject to  x_{t+1} = f(x_t, u_t),  x_0 = start,  x_{T-1} = goal (unless the end is free),
//               lower <= u_t <= upper,  and per obstacle the DCBF or distance condition.
// Setters validate what they are given; validate() checks how the parts fit together and is
// called by the solver and the certificate.
//
// With a Team model, the obstacle conditions hold for every robot, the ergodic metric is that of
// the robots' averaged coefficients (their samples together), and set_separation adds, for
// every pair of robots, the same kind of condition (DCBF or distance) on
// h_ij = ||p_i - p_j|| / d - 1 (Lerch, Dong, Abraham, ICRA 2023, Sec. IV; every pair, where the
// authors' code constrained one).
template <class Model, class Basis>
class Problem {
 public:
  static constexpr int state_dim = Model::state_dim;
  static constexpr int control_dim = Model::control_dim;
  static constexpr int position_dim = Model::position_dim;
  static constexpr int robots = robot_count<Model>;
  static_assert(position_dim == Basis::dim, "the basis must span the model's position space");

  using ModelType = Model;
  using BasisType = Basis;
  using State = typename Model::State;
  using Control = typename Model::Control;
  using Position = Eigen::Matrix<double, position_dim, 1>;
  using Obstacle = ObstacleBarrier<position_dim>;
  using ControlWeight = Eigen::Matrix<double, control_dim, control_dim>;
  using PlanType = Plan<Model>;
  using Positions = Eigen::Matrix<double, position_dim, Eigen::Dynamic>;
  using Separation = SeparationBarrier<position_dim>;

  // Defaults are the paper's weights: 5 E (10 E for a team) + 0.1 mean(u^2) + the workspace
  // penalty, where mean(u^2) averages over all control entries, i.e. R = (0.1 / m) I.
  struct Weights {
    double ergodic = robots > 1 ? 10.0 : 5.0;
    ControlWeight control = ControlWeight::Identity() * (0.1 / control_dim);
    double workspace_penalty = 1.0;
  };

  Problem(const Model& model, const Workspace<position_dim>& workspace, const TargetMeasure<Basis>& target,
          int horizon)
      : model_(model), workspace_(workspace), target_(target), metric_(workspace, target), horizon_(horizon) {
    if (horizon < 2) {
      detail::throw_invalid("Problem", "horizon T must be at least 2, got " + std::to_string(horizon));
    }
    control_lower_.setConstant(-std::numeric_limits<double>::infinity());
    control_upper_.setConstant(std::numeric_limits<double>::infinity());
  }

  Problem& set_start(const State& start) {
    detail::require_finite(start, "Problem", "start");
    start_ = start;
    return *this;
  }

  Problem& set_goal(const State& goal) {
    detail::require_finite(goal, "Problem", "goal");
    goal_ = goal;
    return *this;
  }

  // The plan may end anywhere.
  Problem& set_free_end() {
    goal_.reset();
    return *this;
  }

  // lower <= u_t <= upper entry-wise; infinite bounds leave an entry unbounded, and a finite
  // one is at most max_finite_control_bound in magnitude.
  Problem& set_control_bounds(const Control& lower, const Control& upper) {
    for (int i = 0; i < control_dim; ++i) {
      if (std::isnan(lower[i]) || std::isnan(upper[i]) || !(lower[i] <= upper[i]) ||
          lower[i] == std::numeric_limits<double>::infinity() || upper[i] == -std::numeric_limits<double>::infinity()) {
        detail::throw_invalid("Problem", "control bounds [" + detail::format_number(lower[i]) + ", " +
                                             detail::format_number(upper[i]) + "] of entry " + std::to_string(i) +
                                             " are not an interval");
      }
      for (const double bound : {lower[i], upper[i]}) {
        if (std::isfinite(bound) && std::abs(bound) > max_finite_control_bound) {
          detail::throw_invalid("Problem", "control bound " + detail::format_number(bound) + " of entry " +
                                               std::to_string(i) + " is finite but beyond " +
                                               detail::format_number(max_finite_control_bound) +
                                               "; an infinite bound leaves the entry unbounded");
        }
      }
    }
    control_lower_ = lower;
    control_upper_ = upper;
    return *this;
  }

  // |u_i| <= bound for every entry.
  Problem& set_control_bound(double bound) {
    detail::require_positive(bound, "Problem", "control bound");
    if (std::isfinite(bound) && bound > max_finite_control_bound) {
      detail::throw_invalid("Problem", "control bound " + detail::format_number(bound) + " is beyond " +
                                           detail::format_number(max_finite_control_bound));
    }
    return set_control_bounds(Control::Constant(-bound), Control::Constant(bound));
  }

  Problem& add_obstacle(const Obstacle& obstacle) {
    obstacles_.push_back(obstacle);
    return *this;
  }

  // Every pair of robots stays minimum_distance apart (centre to centre), by the safety mode's
  // condition on h_ij; only for a Team of at least two robots, and at least
  // min_separation_fraction of the workspace's narrowest extent.
  Problem& set_separation(double minimum_distance) {
    if (robots < 2) detail::throw_invalid("Problem", "a separation needs a team of at least two robots");
    const Separation separation(minimum_distance);
    const double least = least_separation(workspace_.extent().minCoeff());
    if (minimum_distance < least) {
      detail::throw_invalid("Problem", "separation " + detail::format_number(minimum_distance) + " is below " +
                                           detail::format_number(least) + ", " +
                                           detail::format_number(min_separation_fraction) +
                                           " of the workspace's narrowest extent; a team that need not keep apart "
                                           "has no separation");
    }
    separation_ = separation;
    return *this;
  }

  // Also sets the default for segment safety: on for DCBF mode, off otherwise (the paper's
  // ETO baseline constrains samples only). Call set_segment_safety afterwards to override.
  Problem& set_safety(SafetyConstraint safety, double gamma = 0.2) {
    // An enum set from an integer may hold a value no enumerator has.
    if (safety != SafetyConstraint::dcbf && safety != SafetyConstraint::distance && safety != SafetyConstraint::none) {
      detail::throw_invalid("Problem", "safety must be SafetyConstraint::dcbf, distance or none, got the value " +
                                           std::to_string(static_cast<int>(safety)));
    }
    dcbf_ = Dcbf(gamma);
    safety_ = safety;
    segment_safety_ = safety == SafetyConstraint::dcbf;
    return *this;
  }

  // Whether every straight segment between consecutive positions must stay in the safe set:
  // min over s of h((1 - s) p_t + s p_{t+1}) >= 0 per obstacle and step. The DCBF holds at the
  // samples only, and at |u| = 6 m/s and dt = 0.1 s consecutive samples lie up to 0.85 m
  // apart, enough to cut an obstacle's corner; these constraints close that gap, so a
  // converged plan passes the certificate's segment check by construction.
  Problem& set_segment_safety(bool enabled) {
    segment_safety_ = enabled;
    return *this;
  }

  Problem& set_workspace_bound(WorkspaceBound bound) {
    if (bound != WorkspaceBound::penalty && bound != WorkspaceBound::constraint && bound != WorkspaceBound::none) {
      detail::throw_invalid("Problem",
                            "workspace bound must be WorkspaceBound::penalty, constraint or none, got the value " +
                                std::to_string(static_cast<int>(bound)));
    }
    workspace_bound_ = bound;
    return *this;
  }

  Problem& set_weights(const Weights& weights) {
    detail::require_finite(weights.ergodic, "Problem", "weights.ergodic");
    detail::require_finite(weights.control, "Problem", "weights.control");
    detail::require_finite(weights.workspace_penalty, "Problem", "weights.workspace_penalty");
    if (weights.ergodic < 0.0 || weights.workspace_penalty < 0.0) {
      detail::throw_invalid("Problem", "weights must be non-negative");
    }
    const auto require_at_most_max = [](double weight, const char* name) {
      if (std::abs(weight) > max_weight) {
        detail::throw_invalid("Problem", std::string(name) + " " + detail::format_number(weight) + " is beyond " +
                                             detail::format_number(max_weight));
      }
    };
    require_at_most_max(weights.ergodic, "weights.ergodic");
    require_at_most_max(weights.workspace_penalty, "weights.workspace_penalty");
    require_at_most_max(weights.control.cwiseAbs().maxCoeff(), "weights.control's largest entry in magnitude");
    const ControlWeight symmetric = 0.5 * (weights.control + weights.control.transpose());
    if ((weights.control - symmetric).cwiseAbs().maxCoeff() > 1e-12 * (1.0 + weights.control.cwiseAbs().maxCoeff()) ||
        detail::smallest_eigenvalue<control_dim>(symmetric) < 0.0) {
      detail::throw_invalid("Problem", "weights.control must be symmetric positive semidefinite");
    }
    weights_ = weights;
    return *this;
  }

  // Whether the model says which entries of its state and control are lengths, as rescaled()
  // needs (see dynamics.hpp).
  static constexpr bool rescalable = detail::HasLengthEntries<Model>::value;

  // The same problem with lengths measured in units of length_unit (> 0): the workspace, the
  // obstacles, the separation and the length entries of the start, goal and control bounds
  // divided by it, the control weight R taken to S R S with S the unit on the control's length
  // entries and 1 on the rest, so that
  // the objective, every barrier and every condition take the same values at a plan whose
  // length entries are divided likewise. The solver works in such a unit
  // (SolverSettings::reference_length).
  template <bool Rescalable = rescalable, std::enable_if_t<Rescalable, int> = 0>
  Problem rescaled(double length_unit) const {
    detail::require_length_unit(length_unit, "Problem::rescaled");
    Problem scaled(model_, Workspace<position_dim>(workspace_.lower() / length_unit, workspace_.upper() / length_unit),
                   target_, horizon_);
    scaled.take_rescaled(*this, length_unit);
    return scaled;
  }

  const Model& model() const { return model_; }
  const Workspace<position_dim>& workspace() const { return workspace_; }
  const TargetMeasure<Basis>& target() const { return target_; }
  const ErgodicMetric<Basis>& metric() const { return metric_; }
  int horizon() const { return horizon_; }
  const std::optional<State>& start() const { return start_; }
  const std::optional<State>& goal() const { return goal_; }
  const Control& control_lower() const { return control_lower_; }
  const Control& control_upper() const { return control_upper_; }
  const std::vector<Obstacle>& obstacles() const { return obstacles_; }
  SafetyConstraint safety() const { return safety_; }
  bool segment_safety() const { return segment_safety_ && safety_ != SafetyConstraint::none; }
  const Dcbf& dcbf() const { return dcbf_; }
  WorkspaceBound workspace_bound() const { return workspace_bound_; }
  const Weights& weights() const { return weights_; }
  const std::optional<Separation>& separation() const { return separation_; }

  // Robot r's position in a state.
  static Position position(const State& x, int robot = 0) {
    return x.template segment<position_dim>(robot_state_offset<Model>(robot));
  }

  // Every robot's position at every sample, robot after robot (column r T + t): the samples
  // whose ergodic metric is the team's.
  template <class Derived>
  static Positions joint_positions(const Eigen::MatrixBase<Derived>& states) {
    Positions positions(position_dim, robots * states.cols());
    joint_positions_into(states, positions);
    return positions;
  }

  // The same into positions, position_dim x robots T already, without allocating.
  template <class Derived, class Out>
  static void joint_positions_into(const Eigen::MatrixBase<Derived>& states, Eigen::MatrixBase<Out>& positions) {
    const Eigen::Index T = states.cols();
    for (int r = 0; r < robots; ++r) {
      for (Eigen::Index t = 0; t < T; ++t) positions.col(r * T + t) = position(states.col(t), r);
    }
  }

  // The label of robot r in messages: empty for a single robot.
  static std::string robot_label(int robot) { return robots > 1 ? " of robot " + std::to_string(robot) : ""; }

  // Checks that the parts fit together: a start is set, start and goal lie in the workspace
  // and outside every obstacle (naming the obstacle and its h), and no obstacle's barrier
  // exceeds max_obstacle_barrier_value in the workspace.
  void validate() const {
    if (checked_by_original_) return;
    if (!start_) detail::throw_invalid("Problem", "no start state is set");
    check_endpoint(*start_, "start");
    if (goal_) check_endpoint(*goal_, "goal");
    if (safety_ != SafetyConstraint::none) check_obstacle_range();
  }

  // The robot pairs (i, j), i < j.
  static std::vector<std::pair<int, int>> robot_pairs() {
    std::vector<std::pair<int, int>> pairs;
    for (int i = 0; i < robots; ++i) {
      for (int j = i + 1; j < robots; ++j) pairs.emplace_back(i, j);
    }
    return pairs;
  }

  // The straight line from start to goal (or the start held, with a free end) and zero
  // controls: the paper's initial guess. See also initial_guess().
  PlanType straight_line_guess() const {
    PlanType plan;
    straight_line_into(plan);
    return plan;
  }

  // The same into plan, which keeps its storage when it already has the horizon's size.
  void straight_line_into(PlanType& plan) const {
    validate();
    plan.states.resize(state_dim, horizon_);
    plan.controls.setZero(control_dim, horizon_ - 1);
    const State end = goal_ ? *goal_ : *start_;
    for (int t = 0; t < horizon_; ++t) {
      const double s = static_cast<double>(t) / (horizon_ - 1);
      plan.states.col(t) = (1.0 - s) * *start_ + s * end;
    }
  }

  // The guess Solver::solve() starts from: the straight line, unless it runs through an
  // obstacle along a line of symmetry (through its centre). There every barrier gradient on
  // the line points along it, nothing pushes the path to either side, and the solver stalls;
  // such a line is bent sideways by a half sine whose amplitude is a quarter of the obstacle's
  // smallest buffered half extent (the inverse of its Lipschitz constant).
  //
  // A team's straight lines are bent the same way per robot, and where two robots' lines come
  // closer than the separation (a head-on swap, say), each of the two is bent to its own left
  // by the separation, so that the pair starts out passing each other rather than meeting.
  PlanType initial_guess() const {
    PlanType plan = straight_line_guess();
    if (!goal_ || position_dim < 2 || safety_ == SafetyConstraint::none) return plan;
    const double pi = std::acos(-1.0);
    std::vector<double> bends(robots, 0.0);
    std::vector<Position> sides(robots, Position::Zero());
    for (int r = 0; r < robots; ++r) {
      const Position line = position(*goal_, r) - position(*start_, r);
      if (!(line.norm() > 0.0)) continue;
      const Position direction = line.normalized();
      for (const auto& obstacle : obstacles_) {
        bool inside = false, along_symmetry = true;
        for (int t = 0; t < horizon_; ++t) {
          Position gradient;
          if (obstacle.value(position(plan.states.col(t), r), gradient) >= 0.0) continue;
          inside = true;
          const Position across = gradient - gradient.dot(direction) * direction;
          along_symmetry = along_symmetry && across.norm() <= 1e-2 * gradient.norm();
        }
        if (inside && along_symmetry) bends[r] = std::max(bends[r], 0.25 / obstacle.lipschitz_constant());
      }
      if (position_dim == 2) {
        sides[r][0] = -direction[1];
        sides[r][1] = direction[0];
      } else {
        int axis = 0;
        direction.cwiseAbs().minCoeff(&axis);
        sides[r] = (Position::Unit(axis) - direction[axis] * direction).normalized();
      }
    }
    if (separation_) {
      for (const auto& [i, j] : robot_pairs()) {
        double closest = std::numeric_limits<double>::infinity();
        for (int t = 0; t < horizon_; ++t) {
          closest = std::min(closest, (position(plan.states.col(t), i) - position(plan.states.col(t), j)).norm());
        }
        if (closest < separation_->minimum_distance()) {
          bends[i] = std::max(bends[i], separation_->minimum_distance());
          bends[j] = std::max(bends[j], separation_->minimum_distance());
        }
      }
    }
    for (int r = 0; r < robots; ++r) {
      if (bends[r] == 0.0) continue;
      for (int t = 1; t + 1 < horizon_; ++t) {
        plan.states.col(t).template segment<position_dim>(robot_state_offset<Model>(r)) +=
            bends[r] * std::sin(pi * t / (horizon_ - 1)) * sides[r];
      }
    }
    return plan;
  }

  // Throws unless the plan has this problem's sizes and finite entries.
  void check_plan(const PlanType& plan, const char* what) const {
    if (plan.states.cols() != horizon_ || plan.controls.cols() != horizon_ - 1) {
      detail::throw_invalid(what, "the plan has " + std::to_string(plan.states.cols()) + " states and " +
                                      std::to_string(plan.controls.cols()) + " controls; the horizon needs " +
                                      std::to_string(horizon_) + " and " + std::to_string(horizon_ - 1));
    }
    detail::require_finite(plan.states, what, "plan states");
    detail::require_finite(plan.controls, what, "plan controls");
  }

 private:
  // Allocates nothing unless it throws: a Solver checks its problem before every solve.
  void check_endpoint(const State& x, const char* which) const {
    for (int r = 0; r < robots; ++r) {
      const Position p = position(x, r);
      const auto what = [&]() { return std::string(which) + robot_label(r); };
      if (!workspace_.contains(p)) {
        detail::throw_invalid("Problem", what() + " position " + format_point(p) + " lies outside the workspace");
      }
      if (safety_ == SafetyConstraint::none) continue;
      for (const auto& obstacle : obstacles_) {
        const double h = obstacle.value(p);
        if (h < 0.0) {
          detail::throw_invalid("Problem", what() + " lies inside obstacle '" + obstacle.name() + "' (h = " +
                                               detail::format_number(h) + " < 0)");
        }
      }
    }
    if (!separation_ || safety_ == SafetyConstraint::none) return;
    for (int i = 0; i < robots; ++i) {
      for (int j = i + 1; j < robots; ++j) {
        const double distance = (position(x, i) - position(x, j)).norm();
        if (distance < separation_->minimum_distance()) {
          detail::throw_invalid("Problem", std::string(which) + "s of robots " + std::to_string(i) + " and " +
                                               std::to_string(j) + " lie " + detail::format_number(distance) +
                                               " apart, closer than the separation " +
                                               detail::format_number(separation_->minimum_distance()));
        }
      }
    }
  }

  // Everything of from that a Solver's solve takes up, in lengths divided by length_unit, into
  // this problem, an earlier rescaled copy of from: unlike rescaled() it keeps the storage, but
  // where a problem assigned to from brought another model, horizon, workspace or target it
  // builds afresh.
  friend class Solver<Model, Basis>;
  void take_rescaled(const Problem& from, double length_unit) {
    const Workspace<position_dim> workspace(from.workspace_.lower() / length_unit, from.workspace_.upper() / length_unit);
    const bool checked = checked_by_original_;
    if (from.horizon_ != horizon_ || workspace.lower() != workspace_.lower() || workspace.upper() != workspace_.upper() ||
        from.target_.coefficients() != target_.coefficients()) {
      *this = Problem(from.model_, workspace, from.target_, from.horizon_);
      checked_by_original_ = checked;
    }
    model_ = from.model_;
    const State state_unit = detail::state_length_unit<Model>(length_unit);
    const Control control_unit = detail::control_length_unit<Model>(length_unit);
    start_.reset();
    if (from.start_) start_ = from.start_->cwiseQuotient(state_unit);
    goal_.reset();
    if (from.goal_) goal_ = from.goal_->cwiseQuotient(state_unit);
    control_lower_ = from.control_lower_.cwiseQuotient(control_unit);
    control_upper_ = from.control_upper_.cwiseQuotient(control_unit);
    // Assigned over the obstacles already here, which keeps their storage.
    obstacles_ = from.obstacles_;
    for (auto& obstacle : obstacles_) obstacle.rescale(length_unit);
    safety_ = from.safety_;
    segment_safety_ = from.segment_safety_;
    dcbf_ = from.dcbf_;
    workspace_bound_ = from.workspace_bound_;
    weights_ = from.weights_;
    weights_.control = control_unit.asDiagonal() * from.weights_.control * control_unit.asDiagonal();
    separation_ = from.separation_;
    if (separation_) separation_->rescale(length_unit);
  }

  // h is convex, so its largest value over the workspace box is at a corner.
  void check_obstacle_range() const {
    for (const auto& obstacle : obstacles_) {
      for (int corner = 0; corner < (1 << position_dim); ++corner) {
        Position p;
        for (int i = 0; i < position_dim; ++i) {
          p[i] = (corner >> i) & 1 ? workspace_.upper()[i] : workspace_.lower()[i];
        }
        const double h = obstacle.value(p);
        if (!(h <= max_obstacle_barrier_value)) {
          detail::throw_invalid("Problem", "obstacle '" + obstacle.name() + "' lies too far from the workspace: h = " +
                                               detail::format_number(h) + " at its corner " + format_point(p) +
                                               ", beyond " + detail::format_number(max_obstacle_barrier_value) +
                                               "; move it nearer or leave it out");
        }
      }
    }
  }

  static std::string format_point(const Position& p) {
    std::string text = "(";
    for (int i = 0; i < position_dim; ++i) text += (i > 0 ? ", " : "") + detail::format_number(p[i]);
    return text + ")";
  }

  Model model_;
  Workspace<position_dim> workspace_;
  TargetMeasure<Basis> target_;
  ErgodicMetric<Basis> metric_;
  int horizon_;
  std::optional<State> start_;
  std::optional<State> goal_;
  Control control_lower_;
  Control control_upper_;
  std::vector<Obstacle> obstacles_;
  SafetyConstraint safety_ = SafetyConstraint::dcbf;
  bool segment_safety_ = true;
  Dcbf dcbf_{0.2};
  WorkspaceBound workspace_bound_ = WorkspaceBound::penalty;
  Weights weights_{};
  std::optional<Separation> separation_;
  // A Solver's rescaled working copy, whose validate() leaves the checks to the original:
  // rounding in the rescaling could move a case on a boundary across it, and complaints belong
  // in the original's units.
  bool checked_by_original_ = false;
};

}  // namespace sceto
