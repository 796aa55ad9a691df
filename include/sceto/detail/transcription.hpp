#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <sceto/detail/buffer_arena.hpp>
#include <sceto/detail/condensed_block_tridiagonal.hpp>
#include <sceto/detail/gram_rows.hpp>
#include <sceto/detail/lower_cross_product.hpp>
#include <sceto/detail/segment_minimum.hpp>
#include <sceto/detail/step_path.hpp>
#include <sceto/detail/symmetric_spectrum.hpp>
#include <sceto/metric.hpp>
#include <sceto/problem.hpp>
#include <sceto/team.hpp>

namespace sceto::detail {

// A Problem by direct transcription, in the form the augmented-Lagrangian core solves.
// Variables, one block per time step: z = [x_0 u_0 x_1 u_1 ... x_{T-1} u_{T-1}]; u_{T-1} has
// no role and stays zero. Equalities: dynamics x_{t+1} - f(x_t, u_t) for t < T-1, x_0 - start,
// and x_{T-1} - goal. Inequalities g <= 0: finite control bounds, the obstacle conditions
// (DCBF (1 - gamma) h(x_t) - h(x_{t+1}), or distance -h(x_{t+1})), and with a workspace
// constraint w - 1 and -w. With segment safety, also -min_s h((1 - s) p_t + s p_{t+1}) per
// obstacle and step, or, for a model whose path bows off the chord (detail/step_path.hpp), a
// lower bound on h along that path, which depends on u_t too (bowed_segment_row). A team of
// robots has one such set of obstacle rows per robot, and per pair of robots a separation row
// of the same kind (DCBF or distance) and, with segment safety, the separation's minimum along
// the two robots' simultaneous straight segments, which is exact in closed form (the norm of
// an affine function of the segment parameter), or its bound along bowed paths. Every term
// couples at most two consecutive blocks except the ergodic metric, whose Gauss-Newton Hessian
// 2 w_E J^T Lambda J has rank K^V; a Newton step factorises the block-tridiagonal part, with
// each step's controls condensed into its states, and adds the low-rank part by the Woodbury
// identity.
template <class Model, class Basis>
class TranscribedProblem {
 public:
  static constexpr int n = Model::state_dim;
  static constexpr int m = Model::control_dim;
  static constexpr int P = Model::position_dim;
  static constexpr int block = n + m;
  static constexpr int modes = Basis::num_modes;
  static constexpr int robots = robot_count<Model>;
  using Robot = typename RobotsOf<Model>::Robot;
  static constexpr int robot_n = Robot::state_dim;
  static constexpr int robot_m = Robot::control_dim;
  // Whether a robot's path within a step bows off the chord (detail/step_path.hpp): then the
  // segment rows follow that path and depend on the step's control too.
  static constexpr bool bowed = bows_within_step<Robot>::value;
  using ProblemType = Problem<Model, Basis>;
  using Metric = ErgodicMetric<Basis>;
  using Block = Eigen::Matrix<double, block, block>;
  using Position = Eigen::Matrix<double, P, 1>;
  using Outer = Eigen::Matrix<double, P, P>;
  using RobotControl = Eigen::Matrix<double, robot_m, 1>;
  using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  // The solver's vectors, which live in its BufferArena.
  using ConstVector = Eigen::Ref<const Eigen::VectorXd>;
  using VectorRef = Eigen::Ref<Eigen::VectorXd>;

  // With newton_curvature, evaluate() also keeps the obstacle Hessians that newton_direction()
  // weights by the multipliers; a method that never builds the Newton matrix (the first-order
  // reference) passes false and is spared them.
  explicit TranscribedProblem(const ProblemType& problem, bool newton_curvature = true)
      : problem_(problem),
        newton_curvature_(newton_curvature),
        horizon_(problem.horizon()),
        obstacles_(static_cast<int>(problem.obstacles().size())),
        barriers_(robots * obstacles_),
        capacitance_factor_(modes) {
    problem.validate();
    const int T = horizon_;
    {
      // Every row count below is an int: a horizon whose rows would not fit one is refused
      // before anything is sized.
      const long long steps = T, pairs = static_cast<long long>(robots) * (robots - 1) / 2;
      const long long rows = steps * (block + 2 * m + 2 * P * robots) + 2 * steps * (barriers_ + pairs);
      if (rows > std::numeric_limits<int>::max()) {
        throw_invalid("Solver", "the horizon " + std::to_string(T) + " needs about " + std::to_string(rows) +
                                    " rows, more than " + std::to_string(std::numeric_limits<int>::max()));
      }
    }
    for (int i = 0; i < m; ++i) {
      if (std::isfinite(problem.control_upper()[i])) bounds_.push_back({i, 1.0, problem.control_upper()[i]});
      if (std::isfinite(problem.control_lower()[i])) bounds_.push_back({i, -1.0, problem.control_lower()[i]});
    }
    layout_ = layout();
    equalities_ = (T - 1) * n + n + (problem.goal() ? n : 0);
    barrier_rows_ = problem.safety() != SafetyConstraint::none ? barriers_ * (T - 1) : 0;
    segment_rows_ = problem.segment_safety() ? barriers_ * (T - 1) : 0;
    if (problem.separation() && problem.safety() != SafetyConstraint::none) {
      for (int i = 0; i < robots; ++i) {
        for (int j = i + 1; j < robots; ++j) pairs_.emplace_back(i, j);
      }
    }
    const int pairs = static_cast<int>(pairs_.size());
    separation_rows_ = pairs * (T - 1);
    separation_segment_rows_ = problem.segment_safety() ? pairs * (T - 1) : 0;
    workspace_rows_ = problem.workspace_bound() == WorkspaceBound::constraint ? 2 * P * T * robots : 0;
    barrier_first_ = static_cast<Eigen::Index>(bounds_.size()) * (T - 1);
    segment_first_ = barrier_first_ + barrier_rows_;
    separation_first_ = segment_first_ + segment_rows_;
    workspace_first_ = separation_first_ + separation_rows_ + separation_segment_rows_;
    inequalities_ = static_cast<int>(workspace_first_) + workspace_rows_;

    const int samples = robots * T;
    arena_.build([&](BufferArena& arena) {
      arena.bind(positions_, P, samples);
      arena.bind(position_gradient_, P, samples);
      arena.bind(curvature_, P * P, samples);
      arena.bind(dropped_, P * P, samples);
      arena.bind(projection_, P * P, samples);
      arena.bind(coefficient_jacobian_, modes, P * samples);
      arena.bind(barrier_values_, barriers_, T);
      arena.bind(barrier_gradients_, P, barriers_ * T);
      arena.bind(barrier_hessians_, barrier_rows_ > 0 && newton_curvature_ ? barriers_ * T : 0, P * P);
      arena.bind(segment_from_, P, barriers_ * (T - 1));
      arena.bind(segment_to_, P, barriers_ * (T - 1));
      arena.bind(segment_bows_, P, bowed ? robots * (T - 1) : 0);
      arena.bind(segment_control_, robot_m, bowed ? segment_rows_ : 0);
      arena.bind(pair_control_, robot_m, bowed ? separation_rows_ + separation_segment_rows_ : 0);
      for (auto* gram : {&gram_now_, &gram_next_, &gram_across_}) arena.bind(*gram, P * P, (robots + pairs) * (T - 1));
      arena.bind(segment_lengths_, segment_rows_ > 0 ? robots * (T - 1) : 0);
      arena.bind(start_weights_, segment_rows_ > 0 ? T - 1 : 0);
      arena.bind(segment_directions_, P, segment_rows_ > 0 ? robots * (T - 1) : 0);
      arena.bind(separation_values_, pairs, T);
      arena.bind(separation_gradients_, P, pairs * T);
      arena.bind(pair_now_, P, separation_rows_ + separation_segment_rows_);
      arena.bind(pair_next_, P, separation_rows_ + separation_segment_rows_);
      arena.bind(weighted_rows_, inequalities_);
      arena.bind(solved_low_rank_, T * n, modes);
      arena.bind(correction_, positions_are_states ? 0 : T * block);
      arena.bind(state_correction_, positions_are_states ? 0 : T * n);
      arena.bind(solved_positions_, positions_are_states ? 0 : samples * P, modes);
      arena.bind(direction_positions_, samples * P);
      arena.bind(capacitance_, modes, modes);
      arena.bind(projected_, modes);
      arena.bind(linearisation_multipliers_, inequalities_);
    });
    projection_.setZero();
    pair_control_.setZero();
    capacitance_.setZero();
    cache_ = typename Metric::Cache(samples);
    if constexpr (bowed) bow_jacobian_ = step_bow_jacobian(robot_model(problem.model()));
    A_.resize(T - 1);
    B_.resize(T - 1);
    matrix_.resize(T);
    take_up_values();
  }

  // Before each solve, as a Solver refers to its problem, which may have changed since this
  // transcription was built: checks the problem (Problem::validate) and that what fixes the
  // rows is as it was (the horizon, goal or free end, the obstacle count, which of obstacles, segments,
  // separation and workspace are constraints, which control bounds are finite), throwing
  // std::invalid_argument otherwise, and takes up the values copied here (the control bounds'
  // values and the ergodic weight); the rest is read where it is used.
  void update_from_problem(const char* what) {
    problem_.validate();
    const Layout now = layout();
    if (!(now == layout_)) throw_invalid(what, layout_.change_to(now) + " since the solver was built; build a new Solver for it");
    take_up_values();
  }

  // Per row, the factor that turns a value in the units of entries scaled by state_units and
  // control_units into the original's: the dynamics and boundary rows are in the state's units,
  // the bound rows in the control's, the rest without units.
  void violation_units(const typename Model::State& state_units, const typename Model::Control& control_units,
                       Eigen::VectorXd& eq_units, Eigen::VectorXd& in_units) const {
    eq_units = state_units.replicate(equalities_ / n, 1);
    in_units.setOnes(inequalities_);
    for (int t = 0; t + 1 < horizon_; ++t) {
      for (std::size_t i = 0; i < bounds_.size(); ++i) in_units[bound_row(t, i)] = control_units[bounds_[i].index];
    }
  }

  Eigen::Index size() const { return static_cast<Eigen::Index>(horizon_) * block; }
  Eigen::Index equalities() const { return equalities_; }
  Eigen::Index inequalities() const { return inequalities_; }

  void pack(const Plan<Model>& plan, Eigen::VectorXd& z) const {
    z.resize(size());
    for (int t = 0; t < horizon_; ++t) {
      z.template segment<n>(t * block) = plan.states.col(t);
      z.template segment<m>(t * block + n) =
          t + 1 < horizon_ ? Eigen::Matrix<double, m, 1>(plan.controls.col(t)) : Eigen::Matrix<double, m, 1>::Zero();
    }
  }

  void unpack(const ConstVector& z, Plan<Model>& plan) const {
    plan.states.resize(n, horizon_);
    plan.controls.resize(m, horizon_ - 1);
    for (int t = 0; t < horizon_; ++t) {
      plan.states.col(t) = z.template segment<n>(t * block);
      if (t + 1 < horizon_) plan.controls.col(t) = z.template segment<m>(t * block + n);
    }
  }

  // The ergodic metric at the last evaluate().
  double ergodic_metric() const { return cache_.value(); }

  double evaluate(const ConstVector& z, VectorRef gradient, VectorRef eq, VectorRef in) {
    linearisation_current_ = false;
    gradient.setZero();
    const double f = objective(z, gradient);
    constraints(z, eq, in);
    return f;
  }

  // f at z alone, with its gradient; the next evaluate() linearises afresh.
  double objective_value(const ConstVector& z, VectorRef gradient) {
    linearisation_current_ = false;
    gradient.setZero();
    return objective(z, gradient);
  }

  void add_jacobian_transpose(const ConstVector& y_eq, const ConstVector& y_in, VectorRef out) const {
    const int T = horizon_;
    Eigen::Index row = 0;
    for (int t = 0; t + 1 < T; ++t, row += n) {
      const auto y = y_eq.template segment<n>(row);
      out.template segment<n>(t * block) -= A_[t].transpose() * y;
      out.template segment<m>(t * block + n) -= B_[t].transpose() * y;
      out.template segment<n>((t + 1) * block) += y;
    }
    out.template segment<n>(0) += y_eq.template segment<n>(row);
    row += n;
    if (problem_.goal()) out.template segment<n>((T - 1) * block) += y_eq.template segment<n>(row);

    add_inequality_jacobian_transpose(y_in, out);
  }

  // out += G d: the inequality Jacobian at the last evaluate() applied to a step d.
  void add_inequality_jacobian_product(const ConstVector& d, VectorRef out) const {
    add_inequality_rows(d, out, nullptr);
  }

  // out += G^T diag(w) G d, forming only the rows of G d with a non-zero weight.
  void add_weighted_inequality_gram(const ConstVector& w, const ConstVector& d, VectorRef out) {
    weighted_rows_.setZero();
    add_inequality_rows(d, weighted_rows_, &w);
    weighted_rows_.array() *= w.array();
    add_inequality_jacobian_transpose(weighted_rows_, out);
  }

  // out = M d with the Gauss-Newton matrix M of the last newton_direction().
  void apply_newton_matrix(const ConstVector& d, VectorRef out) {
    matrix_.multiply(d, out);
    if (problem_.weights().ergodic > 0.0) {
      gather_positions(d, direction_positions_);
      projected_.noalias() = ergodic_factor().transpose() * direction_positions_;
      projected_.array() *= mode_scale_.array().square();
      direction_positions_.noalias() = ergodic_factor() * projected_;
      for (int t = 0; t < horizon_; ++t) {
        for (int r = 0; r < robots; ++r) {
          out.template segment<P>(position_index(t, r)) += direction_positions_.template segment<P>(position_row(t, r));
        }
      }
    }
  }

  bool newton_direction(const ConstVector& y_in, const ConstVector& w_eq, const ConstVector& w_in,
                        double delta, const ConstVector& rhs, VectorRef direction) {
    if (!newton_curvature_) throw std::logic_error("TranscribedProblem: built without the Newton matrix's curvature");
    assemble(y_in, w_eq, w_in, delta);
    // The barrier Hessians go in as they are where the matrix stays positive definite with
    // them, and each sample's block is projected where it does not (position_curvature).
    blocks_projected_ = false;
    if (!matrix_.factorize()) {
      if (!projection_changes_) return false;
      for (int t = 0; t < horizon_; ++t) {
        for (int r = 0; r < robots; ++r) {
          matrix_.diagonal[t].template block<P, P>(r * robot_n, r * robot_n) +=
              Eigen::Map<const Eigen::Matrix<double, P, P>>(projection_.col(sample(t, r)).data());
        }
      }
      blocks_projected_ = true;
      if (!matrix_.factorize()) return false;
    }
    if (problem_.weights().ergodic > 0.0) {
      // The ergodic term is U S^2 U^T with U = J^T (ergodic_factor()) and S = diag(mode_scale_);
      // U is non-zero only on the position rows, so the Woodbury identity needs the states'
      // condensed matrix K = L L^T alone. Where the positions are the whole state (single
      // integrators and their teams), U lives on K's rows as it is, and the update is
      // symmetric: K + U S^2 U^T = L (I + V V^T) L^T with V = L^-1 U S, so the 64 columns take
      // the forward substitution only and a solve corrects between its two halves. Otherwise
      // (B + U S^2 U^T)^-1 = B^-1 - X S (I + S U^T X S)^-1 S X^T with X = B^-1 U, whose rows on
      // the controls follow from those on the states when a solve needs them, and U^T X
      // reduces to the position rows, fewer than V's. S stays on the modes' side (the 64 x 64
      // capacitance and 64-vectors), so U is the metric's Jacobian as it is, with no copy.
      // U, V and X are row-major: the banded solves run in register tiles on row-major
      // columns, and the capacitance reads both by rows.
      capacitance_.setZero();
      if constexpr (positions_are_states) {
        matrix_.forward_substitute_states(ergodic_factor(), solved_low_rank_);
        add_lower_cross_product(solved_low_rank_, solved_low_rank_, capacitance_);
      } else {
        solved_low_rank_.setZero();
        for (int t = 0; t < horizon_; ++t) {
          for (int r = 0; r < robots; ++r) {
            solved_low_rank_.template middleRows<P>(state_index(t, r)) =
                ergodic_factor().template middleRows<P>(position_row(t, r));
          }
        }
        matrix_.solve_states_in_place(solved_low_rank_);
        for (int t = 0; t < horizon_; ++t) {
          for (int r = 0; r < robots; ++r) {
            solved_positions_.template middleRows<P>(position_row(t, r)) =
                solved_low_rank_.template middleRows<P>(state_index(t, r));
          }
        }
        add_lower_cross_product(ergodic_factor(), solved_positions_, capacitance_);
      }
      // I + S (.) S on the lower triangle, which alone the factorisation reads.
      for (Eigen::Index j = 0; j < modes; ++j) {
        capacitance_.col(j).tail(modes - j).array() *= mode_scale_[j] * mode_scale_.tail(modes - j).array();
        capacitance_(j, j) += 1.0;
      }
      capacitance_factor_.compute(capacitance_);
      if (capacitance_factor_.info() != Eigen::Success) return false;
    }
    solve_newton(rhs, direction);
    return true;
  }

  // out -= N d, N the positive semidefinite curvature each sample's block lost to projections
  // in the last newton_direction(). That matrix with zero penalty weights, less N, is the
  // Hessian of f + y_in . g but for the curvature of the segment and separation rows, which is
  // never in it, and the identity block of the unused last control.
  void subtract_dropped_curvature(const ConstVector& d, VectorRef out) const {
    for (int t = 0; t < horizon_; ++t) {
      for (int r = 0; r < robots; ++r) {
        const Eigen::Index index = position_index(t, r), column = sample(t, r);
        Eigen::Matrix<double, P, P> lost = Eigen::Map<const Eigen::Matrix<double, P, P>>(dropped_.col(column).data());
        if (blocks_projected_) lost += Eigen::Map<const Eigen::Matrix<double, P, P>>(projection_.col(column).data());
        out.template segment<P>(index).noalias() -= lost * d.template segment<P>(index);
      }
    }
  }

  bool has_nonlinear_inequalities() const {
    return barrier_rows_ + segment_rows_ + separation_rows_ + separation_segment_rows_ > 0;
  }

  // direction = M^-1 rhs with the matrix M of the last successful newton_direction().
  void solve_newton(const ConstVector& rhs, VectorRef direction) {
    direction = rhs;
    if (!(problem_.weights().ergodic > 0.0)) {
      matrix_.solve_in_place(direction);
      return;
    }
    if constexpr (positions_are_states) {
      // (I + V V^T)^-1 w = w - V (I + V^T V)^-1 V^T w between the substitutions.
      // With V = L^-1 U S and solved_low_rank_ = L^-1 U.
      matrix_.solve_in_place(direction, [this](Eigen::VectorXd& w) {
        projected_.noalias() = solved_low_rank_.transpose() * w;
        projected_.array() *= mode_scale_.array();
        capacitance_factor_.solveInPlace(projected_);
        projected_.array() *= mode_scale_.array();
        w.noalias() -= solved_low_rank_ * projected_;
      });
    } else {
      matrix_.solve_in_place(direction);
      gather_positions(direction, direction_positions_);
      projected_.noalias() = ergodic_factor().transpose() * direction_positions_;
      projected_.array() *= mode_scale_.array();
      capacitance_factor_.solveInPlace(projected_);
      projected_.array() *= mode_scale_.array();
      // X projected_ on the states, then on the controls from the states.
      state_correction_.noalias() = solved_low_rank_ * projected_;
      for (int t = 0; t < horizon_; ++t) correction_.template segment<n>(t * block) = state_correction_.template segment<n>(t * n);
      matrix_.controls_from_states(correction_);
      direction -= correction_;
    }
  }

 private:
  struct Bound {
    int index;
    double sign;   // +1: u - upper <= 0; -1: lower - u <= 0
    double value;
  };

  // The values copied from the problem: the finite control bounds and the ergodic weight.
  void take_up_values() {
    for (Bound& bound : bounds_) {
      bound.value = bound.sign > 0.0 ? problem_.control_upper()[bound.index] : problem_.control_lower()[bound.index];
    }
    mode_scale_ = (2.0 * problem_.weights().ergodic * problem_.metric().basis().weights()).cwiseSqrt();
  }

  // What of the problem fixes the rows and the sizes.
  struct Layout {
    int horizon = 0;
    bool goal = false;
    std::size_t obstacles = 0;
    bool barriers = false, segments = false, separation = false, workspace = false;
    std::array<bool, 2 * m> finite_bounds{};  // upper, lower of each control

    bool operator==(const Layout& other) const {
      return horizon == other.horizon && goal == other.goal && obstacles == other.obstacles && barriers == other.barriers &&
             segments == other.segments && separation == other.separation && workspace == other.workspace &&
             finite_bounds == other.finite_bounds;
    }

    // What differs from now, for the message.
    std::string change_to(const Layout& now) const {
      const auto which = [](bool constrained) { return std::string(constrained ? "constrained" : "not constrained"); };
      if (horizon != now.horizon) {
        return "the problem's horizon changed from " + std::to_string(horizon) + " to " + std::to_string(now.horizon);
      }
      if (goal != now.goal) return std::string("the problem's end changed to ") + (now.goal ? "a goal" : "free");
      if (obstacles != now.obstacles) {
        return "the problem's obstacles changed from " + std::to_string(obstacles) + " to " + std::to_string(now.obstacles);
      }
      if (barriers != now.barriers) return "the problem's obstacles became " + which(now.barriers);
      if (segments != now.segments) return "the problem's segments between samples became " + which(now.segments);
      if (separation != now.separation) return "the problem's separation became " + which(now.separation);
      if (workspace != now.workspace) return "the problem's workspace became " + which(now.workspace);
      return "the problem's control bounds changed between finite and infinite";
    }
  };

  Layout layout() const {
    Layout now;
    now.horizon = problem_.horizon();
    now.goal = problem_.goal().has_value();
    now.obstacles = problem_.obstacles().size();
    now.barriers = problem_.safety() != SafetyConstraint::none;
    now.segments = problem_.segment_safety();
    now.separation = problem_.separation().has_value() && now.barriers;
    now.workspace = problem_.workspace_bound() == WorkspaceBound::constraint;
    for (int i = 0; i < m; ++i) {
      now.finite_bounds[2 * i] = std::isfinite(problem_.control_upper()[i]);
      now.finite_bounds[2 * i + 1] = std::isfinite(problem_.control_lower()[i]);
    }
    return now;
  }

  // Where robot r's position at step t sits in z, and its column in the metric's samples. The
  // metric of all samples is that of the robots' averaged c_k in any order; time-major, the
  // samples' rows of the ergodic factor J^T are in the states' order.
  static Eigen::Index position_index(int t, int r) { return static_cast<Eigen::Index>(t) * block + r * robot_n; }
  // The same among the states alone, as the condensed matrix orders them.
  static Eigen::Index state_index(int t, int r) { return static_cast<Eigen::Index>(t) * n + r * robot_n; }
  static int sample(int t, int r) { return t * robots + r; }
  // Where robot r's control at step t sits in z.
  static Eigen::Index control_index(int t, int r) { return static_cast<Eigen::Index>(t) * block + n + r * robot_m; }
  // Robot r's position at step t among the ergodic factor's rows.
  static Eigen::Index position_row(int t, int r) { return static_cast<Eigen::Index>(sample(t, r)) * P; }
  static constexpr bool positions_are_states = n == P * robots;

  // U = J^T, the coefficient Jacobian at the last assemble() read as a row-major
  // (robots T P) x K^V matrix: its column-major columns are U's rows.
  Eigen::Map<const RowMajorMatrix> ergodic_factor() const {
    return {coefficient_jacobian_.data(), coefficient_jacobian_.cols(), coefficient_jacobian_.rows()};
  }

  // Robot r's positions over the horizon, every robots-th column of positions_.
  Eigen::Map<const typename Metric::Positions, 0, Eigen::OuterStride<>> robot_positions(int r) const {
    return {positions_.data() + static_cast<Eigen::Index>(r) * P, P, horizon_, Eigen::OuterStride<>(P * robots)};
  }

  void gather_positions(const ConstVector& z, VectorRef out) const {
    for (int t = 0; t < horizon_; ++t) {
      for (int r = 0; r < robots; ++r) out.template segment<P>(position_row(t, r)) = z.template segment<P>(position_index(t, r));
    }
  }

  // The layout of g's rows, which constraints() writes and every product with G reads: the
  // controls' bounds step by step; each obstacle's DCBF (or distance) rows, obstacle-major
  // (column k (T - 1) + t of segment_from_ and segment_to_), then their segment rows; each
  // pair's rows, pair-major, then their segment rows (the columns of pair_now_ and pair_next_);
  // the workspace rows, the upper then the lower bound of each coordinate of each sample.
  Eigen::Index bound_row(int t, std::size_t i) const { return static_cast<Eigen::Index>(t * bounds_.size() + i); }
  Eigen::Index obstacle_column(int k, int t) const { return static_cast<Eigen::Index>(k) * (horizon_ - 1) + t; }
  Eigen::Index barrier_row(int k, int t) const { return barrier_first_ + obstacle_column(k, t); }
  Eigen::Index segment_row(int k, int t) const { return segment_first_ + obstacle_column(k, t); }
  Eigen::Index pair_column(int q, int t, bool segment) const {
    return (segment ? separation_rows_ : 0) + static_cast<Eigen::Index>(q) * (horizon_ - 1) + t;
  }
  Eigen::Index separation_row(Eigen::Index column) const { return separation_first_ + column; }
  Eigen::Index workspace_row(int t, int r, int c) const {
    return workspace_first_ + 2 * ((static_cast<Eigen::Index>(t) * robots + r) * P + c);
  }
  // visit(t, r, c, row) for coordinate c of robot r's position at step t, with the workspace
  // constraint: row is its upper bound's row, row + 1 its lower bound's.
  template <class Visit>
  void for_each_workspace_row(Visit&& visit) const {
    if (workspace_rows_ == 0) return;
    for (int t = 0; t < horizon_; ++t) {
      for (int r = 0; r < robots; ++r) {
        for (int c = 0; c < P; ++c) visit(t, r, c, workspace_row(t, r, c));
      }
    }
  }

  // f at z and its gradient added to gradient; z's positions go to positions_.
  double objective(const ConstVector& z, VectorRef gradient) {
    const int T = horizon_;
    const auto& weights = problem_.weights();
    for (int t = 0; t < T; ++t) {
      for (int r = 0; r < robots; ++r) positions_.col(sample(t, r)) = z.template segment<P>(position_index(t, r));
    }
    double f = 0.0;
    if (weights.ergodic > 0.0) {
      f += weights.ergodic * problem_.metric().evaluate(positions_, cache_);
      problem_.metric().gradient(cache_, position_gradient_);
      for (int t = 0; t < T; ++t) {
        for (int r = 0; r < robots; ++r) {
          gradient.template segment<P>(position_index(t, r)) += weights.ergodic * position_gradient_.col(sample(t, r));
        }
      }
    }
    const double control_scale = 1.0 / (T - 1);
    for (int t = 0; t + 1 < T; ++t) {
      const auto u = z.template segment<m>(t * block + n);
      f += control_scale * u.dot(weights.control * u);
      gradient.template segment<m>(t * block + n) += 2.0 * control_scale * (weights.control * u);
    }
    if (problem_.workspace_bound() == WorkspaceBound::penalty && weights.workspace_penalty > 0.0) {
      const auto& ws = problem_.workspace();
      for (int t = 0; t < T; ++t) {
        for (int r = 0; r < robots; ++r) {
          for (int a = 0; a < P; ++a) {
            const Eigen::Index index = position_index(t, r) + a;
            const double w = (z[index] - ws.lower()[a]) * ws.inverse_extent()[a];
            const double outside = std::max(0.0, w - 1.0) - std::max(0.0, -w);
            f += weights.workspace_penalty * outside * outside;
            gradient[index] += 2.0 * weights.workspace_penalty * outside * ws.inverse_extent()[a];
          }
        }
      }
    }
    return f;
  }

  // c and g at z, whose positions objective() has just gathered into positions_, with the
  // derivatives the Jacobian products and the next Newton matrix read.
  void constraints(const ConstVector& z, VectorRef eq, VectorRef in) {
    const int T = horizon_;
    const auto& model = problem_.model();
    Eigen::Index row = 0;
    for (int t = 0; t + 1 < T; ++t, row += n) {
      const typename Model::State x = z.template segment<n>(t * block);
      const typename Model::Control u = z.template segment<m>(t * block + n);
      const typename Model::State next = model.step(x, u, A_[t], B_[t]);
      eq.template segment<n>(row) = z.template segment<n>((t + 1) * block) - next;
    }
    eq.template segment<n>(row) = z.template segment<n>(0) - *problem_.start();
    row += n;
    if (problem_.goal()) eq.template segment<n>(row) = z.template segment<n>((T - 1) * block) - *problem_.goal();

    for (int t = 0; t + 1 < T; ++t) {
      for (std::size_t i = 0; i < bounds_.size(); ++i) {
        const Bound& bound = bounds_[i];
        in[bound_row(t, i)] = bound.sign * (z[t * block + n + bound.index] - bound.value);
      }
    }
    // The gradients at the samples serve the Jacobian and the segment minima, and the Hessians
    // the next Newton matrix (position_curvature() weights them by the multipliers).
    const auto& obstacles = problem_.obstacles();
    if (barrier_rows_ > 0 || segment_rows_ > 0) {
      const bool hessians = barrier_rows_ > 0 && newton_curvature_;
      for (int k = 0; k < barriers_; ++k) {
        const int o = k % obstacles_, r = k / obstacles_;
        obstacles[o].values(robot_positions(r), barrier_values_.row(k),
                            barrier_gradients_.middleCols(k * T, T),
                            barrier_hessians_.middleRows(hessians ? k * T : 0, hessians ? T : 0));
      }
    }
    if (barrier_rows_ > 0) {
      for (int k = 0; k < barriers_; ++k) {
        const double keep = 1.0 - problem_.dcbf().gamma();
        for (int t = 0; t + 1 < T; ++t) {
          in[barrier_row(k, t)] = problem_.safety() == SafetyConstraint::dcbf
                                      ? keep * barrier_values_(k, t) - barrier_values_(k, t + 1)
                                      : -barrier_values_(k, t + 1);
        }
      }
    }
    if constexpr (bowed) {
      if (segment_rows_ + separation_segment_rows_ > 0) {
        for (int r = 0; r < robots; ++r) {
          for (int t = 0; t + 1 < T; ++t) {
            segment_bows_.col(r * (T - 1) + t).noalias() = bow_jacobian_ * z.template segment<robot_m>(control_index(t, r));
          }
        }
      }
    }
    if (segment_rows_ > 0) {
      // Every obstacle of a robot meets the same steps, whose lengths and directions are taken
      // once.
      for (int r = 0; r < robots; ++r) {
        for (int t = 0; t + 1 < T; ++t) {
          const Position step = z.template segment<P>(position_index(t + 1, r)) - z.template segment<P>(position_index(t, r));
          const double length = step.norm();
          segment_lengths_[r * (T - 1) + t] = length;
          segment_directions_.col(r * (T - 1) + t) = length > 0.0 ? Position(step / length) : Position::Zero();
        }
      }
      for (int k = 0; k < barriers_; ++k) {
        if constexpr (bowed) {
          for (int t = 0; t + 1 < T; ++t) bowed_segment_row(k, t, z, in);
        } else {
          straight_segment_rows(k, z, in);
        }
      }
    }
    if (separation_rows_ > 0) separation_constraints(z, in);
    const auto& ws = problem_.workspace();
    for_each_workspace_row([&](int t, int r, int c, Eigen::Index row) {
      const double w = (z[position_index(t, r) + c] - ws.lower()[c]) * ws.inverse_extent()[c];
      in[row] = w - 1.0;
      in[row + 1] = -w;
    });
  }

  // The separation rows of every pair (i, j): h_ij = ||p_i - p_j|| / d - 1 in the DCBF or
  // distance form, then, with segment safety, -min_s h_ij along the simultaneous segments. Each
  // row's gradient in p_i at t and t + 1 is kept (pair_now_, pair_next_); in p_j it is the
  // negative.
  void separation_constraints(const ConstVector& z, VectorRef in) {
    const int T = horizon_;
    const auto& separation = *problem_.separation();
    const double inverse_distance = 1.0 / separation.minimum_distance();
    const double keep = 1.0 - problem_.dcbf().gamma();
    const bool dcbf = problem_.safety() == SafetyConstraint::dcbf;
    const int pairs = static_cast<int>(pairs_.size());
    for (int q = 0; q < pairs; ++q) {
      const auto [a, b] = pairs_[static_cast<std::size_t>(q)];
      for (int t = 0; t < T; ++t) {
        const Position offset = z.template segment<P>(position_index(t, a)) - z.template segment<P>(position_index(t, b));
        const double distance = offset.norm();
        separation_values_(q, t) = distance * inverse_distance - 1.0;
        separation_gradients_.col(q * T + t) =
            distance > 0.0 ? Position(offset * (inverse_distance / distance)) : Position::Zero();
      }
    }
    for (int q = 0; q < pairs; ++q) {
      for (int t = 0; t + 1 < T; ++t) {
        const Eigen::Index column = pair_column(q, t, false);
        in[separation_row(column)] =
            dcbf ? keep * separation_values_(q, t) - separation_values_(q, t + 1) : -separation_values_(q, t + 1);
        pair_now_.col(column) = dcbf ? Position(keep * separation_gradients_.col(q * T + t)) : Position::Zero();
        pair_next_.col(column) = -separation_gradients_.col(q * T + t + 1);
      }
    }
    for (int q = 0; q < pairs && separation_segment_rows_ > 0; ++q) {
      const auto [a, b] = pairs_[static_cast<std::size_t>(q)];
      for (int t = 0; t + 1 < T; ++t) {
        if constexpr (bowed) {
          bowed_separation_row(q, t, z, in);
          continue;
        }
        // The offset p_i - p_j moves linearly, r(s) = r_0 + s (r_1 - r_0); its norm is least at
        // the projection of the origin onto that segment.
        const Position from = z.template segment<P>(position_index(t, a)) - z.template segment<P>(position_index(t, b));
        const Position change =
            z.template segment<P>(position_index(t + 1, a)) - z.template segment<P>(position_index(t + 1, b)) - from;
        const double length_squared = change.squaredNorm();
        const double s = length_squared > 0.0 ? std::clamp(-from.dot(change) / length_squared, 0.0, 1.0) : 0.0;
        const Position closest = from + s * change;
        const double distance = closest.norm();
        const Eigen::Index column = pair_column(q, t, true);
        in[separation_row(column)] = 1.0 - distance * inverse_distance;
        const Position g = distance > 0.0 ? Position(closest * (inverse_distance / distance)) : Position::Zero();
        pair_now_.col(column) = -(1.0 - s) * g;
        pair_next_.col(column) = -s * g;
      }
    }
  }

  // Obstacle k's segment rows for straight segments. h is Lipschitz, so a segment's minimum is
  // at least the lower endpoint value less L |step| / 2. Far from the obstacle (that bound above
  // 1) the constraint is inactive by a wide margin, and the bound, with its own gradient, stands
  // in for the exact minimum, which would cost a line search per segment. Every row is first
  // taken as far, in one pass without branches that vectorises; the rows near the obstacle are
  // then replaced by their exact minimum.
  void straight_segment_rows(int k, const ConstVector& z, VectorRef in) {
    const int T = horizon_, r = k / obstacles_;
    const auto& obstacle = problem_.obstacles()[static_cast<std::size_t>(k % obstacles_)];
    const double half_lipschitz = 0.5 * obstacle.lipschitz_constant();
    const Eigen::Index step_column = static_cast<Eigen::Index>(r) * (T - 1);
    {
      // The far pass's restricted pointers end with it, before the near pass writes the same
      // arrays through others.
      const double* __restrict values = barrier_values_.row(k).data();
      const double* __restrict lengths = segment_lengths_.data() + step_column;
      const double* __restrict directions = segment_directions_.col(step_column).data();
      const double* __restrict gradients = barrier_gradients_.col(static_cast<Eigen::Index>(k) * T).data();
      double* __restrict from = segment_from_.col(obstacle_column(k, 0)).data();
      double* __restrict to = segment_to_.col(obstacle_column(k, 0)).data();
      double* __restrict rows = in.data() + segment_row(k, 0);
      double* __restrict start_weights = start_weights_.data();
      for (int t = 0; t + 1 < T; ++t) {
        const bool start_lower = values[t] <= values[t + 1];
        rows[t] = -((start_lower ? values[t] : values[t + 1]) - half_lipschitz * lengths[t]);
        start_weights[t] = start_lower ? 1.0 : 0.0;
      }
      // The bound's gradient: the lower sample's, less L/2 times the step's direction.
      for (int t = 0; t + 1 < T; ++t) {
        for (int c = 0; c < P; ++c) {
          const double stretch = half_lipschitz * directions[t * P + c];
          from[t * P + c] = -stretch - start_weights[t] * gradients[t * P + c];
          to[t * P + c] = stretch - (1.0 - start_weights[t]) * gradients[(t + 1) * P + c];
        }
      }
    }
    for (int t = 0; t + 1 < T; ++t) {
      double& row = in[segment_row(k, t)];
      if (-row > 1.0) continue;
      const Eigen::Index column = obstacle_column(k, t);
      const Position start = z.template segment<P>(position_index(t, r));
      const Position step = z.template segment<P>(position_index(t + 1, r)) - start;
      // g = -h(q*) at the minimiser q* = p_t + s* (p_{t+1} - p_t) (envelope theorem). A
      // convex function is least at an end whose slope points outwards, where the samples'
      // values and gradients serve.
      if (barrier_gradients_.col(k * T + t).dot(step) >= 0.0) {
        row = -barrier_values_(k, t);
        segment_from_.col(column) = -barrier_gradients_.col(k * T + t);
        segment_to_.col(column).setZero();
        continue;
      }
      if (barrier_gradients_.col(k * T + t + 1).dot(step) <= 0.0) {
        row = -barrier_values_(k, t + 1);
        segment_from_.col(column).setZero();
        segment_to_.col(column) = -barrier_gradients_.col(k * T + t + 1);
        continue;
      }
      const double s = obstacle.segment_minimiser(start, step);
      Position lowest_gradient;
      row = -obstacle.value(Position(start + s * step), lowest_gradient);
      segment_from_.col(column) = -(1.0 - s) * lowest_gradient;
      segment_to_.col(column) = -s * lowest_gradient;
    }
  }

  // The gradient in p_t and p_{t+1} of obstacle k's far bound at step t: the lower sample's h
  // less L |p_{t+1} - p_t| / 2.
  void far_segment_gradient(int k, int t, double half_lipschitz, bool start_lower) {
    const int T = horizon_, r = k / obstacles_;
    const Eigen::Index column = obstacle_column(k, t);
    const Position stretch = half_lipschitz * segment_directions_.col(static_cast<Eigen::Index>(r) * (T - 1) + t);
    segment_from_.col(column) = -stretch;
    segment_to_.col(column) = stretch;
    if (start_lower) {
      segment_from_.col(column) -= barrier_gradients_.col(k * T + t);
    } else {
      segment_to_.col(column) -= barrier_gradients_.col(k * T + t + 1);
    }
  }

  // Obstacle k's segment row of step t for a bowed path, p_t + tau step - tau (1 - tau) bow:
  // -min_tau [h(p_t + tau step) - L tau (1 - tau) |bow|], as h is L-Lipschitz a lower bound on
  // h along the path, so a plan that meets the row keeps its path clear, and, unlike h along
  // the path, convex in tau: its one minimiser moves smoothly with the plan, where the path's
  // own local minima can trade places between steps of the solver. Where the bow points at the
  // obstacle the bound is close; where it points away it gives up up to 2 L tau (1 - tau) |bow|.
  void bowed_segment_row(int k, int t, const ConstVector& z, VectorRef in) {
    const int T = horizon_, r = k / obstacles_;
    const auto& obstacle = problem_.obstacles()[static_cast<std::size_t>(k % obstacles_)];
    const Eigen::Index column = obstacle_column(k, t), step_column = static_cast<Eigen::Index>(r) * (T - 1) + t;
    const Position bow = segment_bows_.col(step_column);
    const double lipschitz = obstacle.lipschitz_constant(), bow_length = bow.norm(), sag = lipschitz * bow_length;
    const RobotControl sag_gradient =
        bow_length > 0.0 ? RobotControl((lipschitz / bow_length) * (bow_jacobian_.transpose() * bow)) : RobotControl::Zero();
    const double start_value = barrier_values_(k, t), end_value = barrier_values_(k, t + 1);
    const bool start_lower = start_value <= end_value;
    // Far from the obstacle, the lower sample's value less L (|step| / 2 + |bow| / 4) stands in,
    // as for chords.
    const double bound = std::min(start_value, end_value) - lipschitz * 0.5 * segment_lengths_[step_column] - 0.25 * sag;
    if (bound > 1.0) {
      in[segment_row(k, t)] = -bound;
      far_segment_gradient(k, t, 0.5 * lipschitz, start_lower);
      segment_control_.col(column) = 0.25 * sag_gradient;
      return;
    }
    const Position from = z.template segment<P>(position_index(t, r));
    const Position step = z.template segment<P>(position_index(t + 1, r)) - from;
    const double tau = bracketed_minimiser(start_value, barrier_gradients_.col(k * T + t).dot(step) - sag, end_value,
                                           barrier_gradients_.col(k * T + t + 1).dot(step) + sag, [&](double s, double& curvature) {
                                             Position gradient;
                                             Outer hessian;
                                             obstacle.value(Position(from + s * step), gradient, hessian);
                                             curvature = step.dot(hessian * step) + 2.0 * sag;
                                             return gradient.dot(step) - (1.0 - 2.0 * s) * sag;
                                           });
    const double weight = tau * (1.0 - tau);
    Position lowest_gradient;
    if (tau == 0.0 || tau == 1.0) {
      lowest_gradient = barrier_gradients_.col(k * T + (tau == 0.0 ? t : t + 1));
      in[segment_row(k, t)] = -(tau == 0.0 ? start_value : end_value);
    } else {
      in[segment_row(k, t)] = weight * sag - obstacle.value(Position(from + tau * step), lowest_gradient);
    }
    segment_from_.col(column) = -(1.0 - tau) * lowest_gradient;
    segment_to_.col(column) = -tau * lowest_gradient;
    segment_control_.col(column) = weight * sag_gradient;
  }

  // Pair q's segment row of step t for bowed paths: the offset p_i - p_j bows by the difference
  // of the robots' bows, and h_ij is (1 / d)-Lipschitz in it, so the row is, as for obstacles,
  // 1 - min_tau [|offset chord(tau)| - tau (1 - tau) |bow|] / d, convex in tau.
  void bowed_separation_row(int q, int t, const ConstVector& z, VectorRef in) {
    const int T = horizon_;
    const auto [a, b] = pairs_[static_cast<std::size_t>(q)];
    const double inverse_distance = 1.0 / problem_.separation()->minimum_distance();
    const Position from = z.template segment<P>(position_index(t, a)) - z.template segment<P>(position_index(t, b));
    const Position to = z.template segment<P>(position_index(t + 1, a)) - z.template segment<P>(position_index(t + 1, b));
    const Position change = to - from;
    const Position bow = segment_bows_.col(static_cast<Eigen::Index>(a) * (T - 1) + t) -
                         segment_bows_.col(static_cast<Eigen::Index>(b) * (T - 1) + t);
    const double sag = bow.norm();
    // The norm's slope along the chord, and its curvature (|change|^2 - slope^2) / |offset|;
    // where the offset vanishes the norm has no derivative, and 0 stands in for the slope.
    const auto slope_along = [&](const Position& offset, double& curvature) {
      const double length = offset.norm();
      if (!(length > 0.0)) {
        curvature = std::numeric_limits<double>::infinity();
        return 0.0;
      }
      const double slope = offset.dot(change) / length;
      curvature = std::max(change.squaredNorm() - slope * slope, 0.0) / length;
      return slope;
    };
    double unused = 0.0;
    const double tau = bracketed_minimiser(from.norm(), slope_along(from, unused) - sag, to.norm(),
                                           slope_along(to, unused) + sag, [&](double s, double& curvature) {
                                             const double slope = slope_along(Position(from + s * change), curvature);
                                             curvature += 2.0 * sag;
                                             return slope - (1.0 - 2.0 * s) * sag;
                                           });
    const double weight = tau * (1.0 - tau);
    const Position closest = from + tau * change;
    const double distance = closest.norm();
    const Eigen::Index column = pair_column(q, t, true);
    in[separation_row(column)] = 1.0 - (distance - weight * sag) * inverse_distance;
    const Position g = distance > 0.0 ? Position(closest * (inverse_distance / distance)) : Position::Zero();
    pair_now_.col(column) = -(1.0 - tau) * g;
    pair_next_.col(column) = -tau * g;
    pair_control_.col(column) = sag > 0.0 ? RobotControl((weight * inverse_distance / sag) * (bow_jacobian_.transpose() * bow))
                                          : RobotControl::Zero();
  }

  // The Gauss-Newton matrix of the augmented Lagrangian at the last evaluate(): its banded part
  // into matrix_, and the metric's coefficient Jacobian J, whose transpose is the ergodic factor
  // U (U S^2 U^T = 2 w_E J^T Lambda J).
  void assemble(const ConstVector& y_in, const ConstVector& w_eq, const ConstVector& w_in, double delta) {
    const int T = horizon_;
    const auto& weights = problem_.weights();
    matrix_.set_zero();
    const double control_scale = 2.0 / (T - 1);
    for (int t = 0; t < T; ++t) {
      Block& d = matrix_.diagonal[t];
      if (t + 1 < T) {
        d.template bottomRightCorner<m, m>() += control_scale * weights.control;
      } else {
        d.template bottomRightCorner<m, m>().diagonal().array() += 1.0;  // the unused u_{T-1}
      }
      d.diagonal().array() += delta;
    }
    if (problem_.workspace_bound() == WorkspaceBound::penalty && weights.workspace_penalty > 0.0) {
      const auto& ws = problem_.workspace();
      for (int t = 0; t < T; ++t) {
        for (int r = 0; r < robots; ++r) {
          for (int a = 0; a < P; ++a) {
            const double w = (positions_(a, sample(t, r)) - ws.lower()[a]) * ws.inverse_extent()[a];
            if (w > 1.0 || w < 0.0) {
              matrix_.diagonal[t](r * robot_n + a, r * robot_n + a) +=
                  2.0 * weights.workspace_penalty * ws.inverse_extent()[a] * ws.inverse_extent()[a];
            }
          }
        }
      }
    }
    Eigen::Index row = 0;
    // Each robot's dynamics rows involve its own state and control alone (a team's A and B are
    // block diagonal), so J^T W J is assembled robot by robot: N products of a robot's size in
    // place of one of the team's, N^2 times fewer multiplications.
    constexpr int robot_block = robot_n + robot_m;
    for (int t = 0; t + 1 < T; ++t, row += n) {
      for (int r = 0; r < robots; ++r) {
        const Eigen::Index first_row = row + r * robot_n, state = r * robot_n, control = n + r * robot_m;
        const auto w = w_eq.template segment<robot_n>(first_row).asDiagonal();
        Eigen::Matrix<double, robot_n, robot_block> jacobian;
        jacobian << -A_[t].template block<robot_n, robot_n>(state, state),
            -B_[t].template block<robot_n, robot_m>(state, r * robot_m);
        // J^T W J as rank-one updates over whole columns, which vectorise, where the
        // coefficient-wise product took a reduction for every entry.
        Eigen::Matrix<double, robot_block, robot_block> product = Eigen::Matrix<double, robot_block, robot_block>::Zero();
        for (int k = 0; k < robot_n; ++k) {
          const Eigen::Matrix<double, robot_block, 1> jacobian_row = jacobian.row(k).transpose();
          product.noalias() += (w_eq[first_row + k] * jacobian_row) * jacobian_row.transpose();
        }
        Block& d = matrix_.diagonal[t];
        d.template block<robot_n, robot_n>(state, state) += product.template topLeftCorner<robot_n, robot_n>();
        d.template block<robot_n, robot_m>(state, control) += product.template topRightCorner<robot_n, robot_m>();
        d.template block<robot_m, robot_n>(control, state) += product.template bottomLeftCorner<robot_m, robot_n>();
        d.template block<robot_m, robot_m>(control, control) += product.template bottomRightCorner<robot_m, robot_m>();
        matrix_.diagonal[t + 1].template block<robot_n, robot_n>(state, state) += Eigen::Matrix<double, robot_n, robot_n>(w);
        // The step's rows of block (t + 1, t): W J on the robot's state and control columns.
        const Eigen::Matrix<double, robot_n, robot_block> weighted = w * jacobian;
        auto across = matrix_.sub_diagonal[t].template middleRows<robot_n>(state);
        across.template middleCols<robot_n>(state) += weighted.template leftCols<robot_n>();
        across.template middleCols<robot_m>(control) += weighted.template rightCols<robot_m>();
      }
    }
    matrix_.diagonal[0].template topLeftCorner<n, n>() += Eigen::Matrix<double, n, n>(w_eq.template segment<n>(row).asDiagonal());
    row += n;
    if (problem_.goal()) {
      matrix_.diagonal[T - 1].template topLeftCorner<n, n>() +=
          Eigen::Matrix<double, n, n>(w_eq.template segment<n>(row).asDiagonal());
    }

    add_inequality_gram(w_in);

    // The curvature and the ergodic factor depend on the point and the multipliers only, not on
    // the weights, so the active-set refinement's solves at one point reuse them.
    if (!linearisation_current_ || y_in != linearisation_multipliers_) {
      position_curvature(y_in);
      if (weights.ergodic > 0.0) {
        problem_.metric().coefficient_jacobian(cache_, coefficient_jacobian_);
      }
      linearisation_multipliers_ = y_in;
      linearisation_current_ = true;
    }
    for (int t = 0; t < T; ++t) {
      for (int r = 0; r < robots; ++r) {
        matrix_.diagonal[t].template block<P, P>(r * robot_n, r * robot_n) +=
            Eigen::Map<const Eigen::Matrix<double, P, P>>(curvature_.col(sample(t, r)).data());
      }
    }
  }

  // out += G d by kind of row, with filter given only in the rows where (*filter)[row] is
  // non-zero.
  void add_inequality_rows(const ConstVector& d, VectorRef out, const ConstVector* filter) const {
    const int T = horizon_;
    const auto taken = [&](Eigen::Index row) { return filter == nullptr || (*filter)[row] != 0.0; };
    for (int t = 0; t + 1 < T; ++t) {
      for (std::size_t i = 0; i < bounds_.size(); ++i) {
        const Eigen::Index row = bound_row(t, i);
        if (taken(row)) out[row] += bounds_[i].sign * d[t * block + n + bounds_[i].index];
      }
    }
    const double keep = problem_.safety() == SafetyConstraint::dcbf ? 1.0 - problem_.dcbf().gamma() : 0.0;
    for (int k = 0; k < barriers_ && barrier_rows_ + segment_rows_ > 0; ++k) {
      const int r = k / std::max(obstacles_, 1);
      for (int t = 0; t + 1 < T; ++t) {
        const auto now = d.template segment<P>(position_index(t, r)), next = d.template segment<P>(position_index(t + 1, r));
        if (barrier_rows_ > 0 && taken(barrier_row(k, t))) {
          out[barrier_row(k, t)] +=
              keep * barrier_gradients_.col(k * T + t).dot(now) - barrier_gradients_.col(k * T + t + 1).dot(next);
        }
        if (segment_rows_ > 0 && taken(segment_row(k, t))) {
          const Eigen::Index column = obstacle_column(k, t);
          out[segment_row(k, t)] += segment_from_.col(column).dot(now) + segment_to_.col(column).dot(next);
          if constexpr (bowed) out[segment_row(k, t)] += segment_control_.col(column).dot(d.template segment<robot_m>(control_index(t, r)));
        }
      }
    }
    for (int q = 0; q < static_cast<int>(pairs_.size()) && separation_rows_ > 0; ++q) {
      const int a = pairs_[static_cast<std::size_t>(q)].first, b = pairs_[static_cast<std::size_t>(q)].second;
      for (int t = 0; t + 1 < T; ++t) {
        const Position now = d.template segment<P>(position_index(t, a)) - d.template segment<P>(position_index(t, b));
        const Position next =
            d.template segment<P>(position_index(t + 1, a)) - d.template segment<P>(position_index(t + 1, b));
        for (int kind = 0; kind < (separation_segment_rows_ > 0 ? 2 : 1); ++kind) {
          const Eigen::Index column = pair_column(q, t, kind == 1);
          if (taken(separation_row(column))) {
            out[separation_row(column)] += pair_now_.col(column).dot(now) + pair_next_.col(column).dot(next);
            if constexpr (bowed) {
              if (kind == 1) {
                out[separation_row(column)] += pair_control_.col(column).dot(
                    d.template segment<robot_m>(control_index(t, a)) - d.template segment<robot_m>(control_index(t, b)));
              }
            }
          }
        }
      }
    }
    const Position& scale = problem_.workspace().inverse_extent();
    for_each_workspace_row([&](int t, int r, int c, Eigen::Index row) {
      const double change = scale[c] * d[position_index(t, r) + c];
      if (taken(row)) out[row] += change;
      if (taken(row + 1)) out[row + 1] -= change;
    });
  }

  // out += G^T y, by kind of row: a row's term at p_{t+1} is carried to the next step, so that
  // each position is written once per obstacle or pair. Rows with a zero multiplier (inactive
  // ones, without the slack barrier) add nothing.
  void add_inequality_jacobian_transpose(const ConstVector& y, VectorRef out) const {
    const int T = horizon_;
    for (int t = 0; t + 1 < T; ++t) {
      for (std::size_t i = 0; i < bounds_.size(); ++i) {
        out[t * block + n + bounds_[i].index] += bounds_[i].sign * y[bound_row(t, i)];
      }
    }
    const double keep = problem_.safety() == SafetyConstraint::dcbf ? 1.0 - problem_.dcbf().gamma() : 0.0;
    for (int k = 0; k < barriers_ && barrier_rows_ + segment_rows_ > 0; ++k) {
      const int r = k / std::max(obstacles_, 1);
      Position carried = Position::Zero();
      for (int t = 0; t + 1 < T; ++t) {
        Position now = carried, next = Position::Zero();
        if (barrier_rows_ > 0 && y[barrier_row(k, t)] != 0.0) {
          const double multiplier = y[barrier_row(k, t)];
          now += multiplier * keep * barrier_gradients_.col(k * T + t);
          next -= multiplier * barrier_gradients_.col(k * T + t + 1);
        }
        if (segment_rows_ > 0 && y[segment_row(k, t)] != 0.0) {
          const double multiplier = y[segment_row(k, t)];
          const Eigen::Index column = obstacle_column(k, t);
          now += multiplier * segment_from_.col(column);
          next += multiplier * segment_to_.col(column);
          if constexpr (bowed) out.template segment<robot_m>(control_index(t, r)) += multiplier * segment_control_.col(column);
        }
        out.template segment<P>(position_index(t, r)) += now;
        carried = next;
      }
      out.template segment<P>(position_index(T - 1, r)) += carried;
    }
    for (int q = 0; q < static_cast<int>(pairs_.size()) && separation_rows_ > 0; ++q) {
      const int a = pairs_[static_cast<std::size_t>(q)].first, b = pairs_[static_cast<std::size_t>(q)].second;
      Position carried = Position::Zero();
      for (int t = 0; t + 1 < T; ++t) {
        Position now = carried, next = Position::Zero();
        for (int kind = 0; kind < (separation_segment_rows_ > 0 ? 2 : 1); ++kind) {
          const Eigen::Index column = pair_column(q, t, kind == 1);
          now += y[separation_row(column)] * pair_now_.col(column);
          next += y[separation_row(column)] * pair_next_.col(column);
          if constexpr (bowed) {
            if (kind == 1) {
              const RobotControl term = y[separation_row(column)] * pair_control_.col(column);
              out.template segment<robot_m>(control_index(t, a)) += term;
              out.template segment<robot_m>(control_index(t, b)) -= term;
            }
          }
        }
        out.template segment<P>(position_index(t, a)) += now;
        out.template segment<P>(position_index(t, b)) -= now;
        carried = next;
      }
      out.template segment<P>(position_index(T - 1, a)) += carried;
      out.template segment<P>(position_index(T - 1, b)) -= carried;
    }
    const Position& scale = problem_.workspace().inverse_extent();
    for_each_workspace_row([&](int t, int r, int c, Eigen::Index row) {
      out[position_index(t, r) + c] += (y[row] - y[row + 1]) * scale[c];
    });
  }

  // G^T diag(w) G into the banded matrix, by kind of row: each kind's terms sit at known
  // positions of known blocks, so the outer products go straight to their blocks (only the
  // lower sub-diagonal ones are stored).
  void add_inequality_gram(const ConstVector& w) {
    const int T = horizon_;
    for (int t = 0; t + 1 < T; ++t) {
      for (std::size_t i = 0; i < bounds_.size(); ++i) {
        const Bound& bound = bounds_[i];
        matrix_.diagonal[t](n + bound.index, n + bound.index) += w[bound_row(t, i)] * bound.sign * bound.sign;
      }
    }
    // Each obstacle's rows, its condition's and its segments', over the whole horizon in one
    // loop (add_gram_rows), and the sums over a robot's obstacles to the banded matrix in one
    // pass. A row of step t with the terms a at p_t and b at p_{t+1} adds w a a^T to block
    // (t, t), w b b^T to (t + 1, t + 1) and w b a^T to the stored (t + 1, t); gram_now_,
    // gram_next_ and gram_across_ hold their sums per robot and step.
    if (barriers_ > 0 && barrier_rows_ + segment_rows_ > 0) {
      const double keep = problem_.safety() == SafetyConstraint::dcbf ? 1.0 - problem_.dcbf().gamma() : 0.0;
      const Eigen::Index steps = T - 1;
      gram_now_.leftCols(robots * steps).setZero();
      gram_next_.leftCols(robots * steps).setZero();
      gram_across_.leftCols(robots * steps).setZero();
      for (int k = 0; k < barriers_; ++k) {
        const Eigen::Index first = static_cast<Eigen::Index>(k / obstacles_) * steps;
        // The condition's a = (1 - gamma) dh(p_t), b = -dh(p_{t+1}): the product across is
        // negative.
        const auto condition = [&] {
          const double* gradients = barrier_gradients_.col(static_cast<Eigen::Index>(k) * T).data();
          return GramRows{w.data() + barrier_row(k, 0), gradients, gradients + P, -keep};
        };
        const auto segment = [&] {
          const Eigen::Index column = obstacle_column(k, 0);
          return GramRows{w.data() + segment_row(k, 0), segment_from_.col(column).data(), segment_to_.col(column).data(), 1.0};
        };
        double* sums[] = {gram_now_.col(first).data(), gram_next_.col(first).data(), gram_across_.col(first).data()};
        if (barrier_rows_ > 0 && segment_rows_ > 0) {
          const GramRows both[] = {condition(), segment()};
          add_gram_rows<P>(steps, both, sums[0], sums[1], sums[2]);
        } else {
          const GramRows one[] = {barrier_rows_ > 0 ? condition() : segment()};
          add_gram_rows<P>(steps, one, sums[0], sums[1], sums[2]);
        }
      }
      for (int r = 0; r < robots; ++r) {
        const int at = r * robot_n;
        for (Eigen::Index t = 0; t < steps; ++t) {
          const Eigen::Index column = r * steps + t;
          matrix_.diagonal[t].template block<P, P>(at, at) += Eigen::Map<const Outer>(gram_now_.col(column).data());
          matrix_.diagonal[t + 1].template block<P, P>(at, at) += Eigen::Map<const Outer>(gram_next_.col(column).data());
          matrix_.sub_diagonal[t].template block<P, P>(at, at) += Eigen::Map<const Outer>(gram_across_.col(column).data());
        }
      }
    }
    // A pair's row has the terms c at p_a and -c at p_b for c = pair_now_ at t and pair_next_ at
    // t + 1: the same sums, with the sign of the two robots' terms, in four blocks.
    if (separation_rows_ > 0) {
      const Eigen::Index steps = T - 1, pair_first = static_cast<Eigen::Index>(robots) * steps;
      const int pairs = static_cast<int>(pairs_.size());
      gram_now_.rightCols(pairs * steps).setZero();
      gram_next_.rightCols(pairs * steps).setZero();
      gram_across_.rightCols(pairs * steps).setZero();
      for (int q = 0; q < pairs; ++q) {
        const Eigen::Index first = pair_first + q * steps;
        const auto rows = [&](bool segment) {
          const Eigen::Index column = pair_column(q, 0, segment);
          return GramRows{w.data() + separation_row(column), pair_now_.col(column).data(), pair_next_.col(column).data(), 1.0};
        };
        double* sums[] = {gram_now_.col(first).data(), gram_next_.col(first).data(), gram_across_.col(first).data()};
        if (separation_segment_rows_ > 0) {
          const GramRows both[] = {rows(false), rows(true)};
          add_gram_rows<P>(steps, both, sums[0], sums[1], sums[2]);
        } else {
          const GramRows one[] = {rows(false)};
          add_gram_rows<P>(steps, one, sums[0], sums[1], sums[2]);
        }
        const int a = pairs_[static_cast<std::size_t>(q)].first * robot_n, b = pairs_[static_cast<std::size_t>(q)].second * robot_n;
        const auto add_pair = [&](Block& block, const auto& totals, Eigen::Index t) {
          const Eigen::Map<const Outer> sum(totals.col(first + t).data());
          block.template block<P, P>(a, a) += sum;
          block.template block<P, P>(b, b) += sum;
          block.template block<P, P>(a, b) -= sum;
          block.template block<P, P>(b, a) -= sum;
        };
        for (Eigen::Index t = 0; t < steps; ++t) {
          add_pair(matrix_.diagonal[t], gram_now_, t);
          add_pair(matrix_.diagonal[t + 1], gram_next_, t);
          add_pair(matrix_.sub_diagonal[t], gram_across_, t);
        }
      }
    }
    if constexpr (bowed) add_bowed_gram(w);
    const Position& scale = problem_.workspace().inverse_extent();
    for_each_workspace_row([&](int t, int r, int c, Eigen::Index row) {
      matrix_.diagonal[t](r * robot_n + c, r * robot_n + c) += (w[row] + w[row + 1]) * scale[c] * scale[c];
    });
  }

  // The parts of G^T diag(w) G the segment rows' control terms add with bowed paths: those of
  // w v v^T that involve u_t, for each row v of step t.
  void add_bowed_gram(const ConstVector& w) {
    const int T = horizon_;
    for (int k = 0; k < barriers_ && segment_rows_ > 0; ++k) {
      const std::array<std::pair<int, double>, 1> robot{{{k / obstacles_, 1.0}}};
      for (int t = 0; t + 1 < T; ++t) {
        const Eigen::Index column = obstacle_column(k, t);
        add_control_gram(t, w[segment_row(k, t)], robot, segment_from_.col(column), segment_to_.col(column),
                         segment_control_.col(column));
      }
    }
    for (int q = 0; q < static_cast<int>(pairs_.size()) && separation_segment_rows_ > 0; ++q) {
      const std::array<std::pair<int, double>, 2> pair{
          {{pairs_[static_cast<std::size_t>(q)].first, 1.0}, {pairs_[static_cast<std::size_t>(q)].second, -1.0}}};
      for (int t = 0; t + 1 < T; ++t) {
        const Eigen::Index column = pair_column(q, t, true);
        add_control_gram(t, w[separation_row(column)], pair, pair_now_.col(column), pair_next_.col(column),
                         pair_control_.col(column));
      }
    }
  }

  // For a row whose terms are sign a at p_t, sign b at p_{t+1} and sign c at u_t of each robot
  // (robot, sign): w c c^T among the controls and w c a^T, w a c^T between controls and
  // positions in block (t, t), and w b c^T in the stored (t + 1, t).
  template <std::size_t Count>
  void add_control_gram(int t, double w, const std::array<std::pair<int, double>, Count>& terms, const Position& a,
                        const Position& b, const RobotControl& c) {
    if (w == 0.0 || c.isZero(0.0)) return;
    const RobotControl weighted = w * c;
    const Eigen::Matrix<double, robot_m, robot_m> controls = weighted * c.transpose();
    const Eigen::Matrix<double, robot_m, P> control_position = weighted * a.transpose();
    const Eigen::Matrix<double, P, robot_m> across = b * weighted.transpose();
    Block& now = matrix_.diagonal[t];
    Block& next = matrix_.sub_diagonal[t];
    for (const auto& [i, sign_i] : terms) {
      for (const auto& [j, sign_j] : terms) {
        const double sign = sign_i * sign_j;
        const int control_i = n + i * robot_m, control_j = n + j * robot_m;
        now.template block<robot_m, robot_m>(control_i, control_j) += sign * controls;
        now.template block<robot_m, P>(control_i, j * robot_n) += sign * control_position;
        now.template block<P, robot_m>(j * robot_n, control_i) += sign * control_position.transpose();
        next.template block<P, robot_m>(i * robot_n, control_j) += sign * across;
      }
    }
  }

  // The curvature Gauss-Newton leaves out, per sample, into curvature_: the ergodic metric's
  // own second derivatives (block diagonal, metric.add_sample_hessians), projected onto the
  // positive semidefinite cone (with their negative curvature the banded part did not
  // factorise at any step of the lab plan: the ergodic factor that offsets it is outside), and
  // the multiplier-weighted barrier Hessians as they are. Those are negative along a chain of
  // active DCBF rows, where a sample's coefficient (1 - gamma) y_t - y_{t-1} is, and the rest
  // of the banded part often covers them; for a matrix that it does not, projection_ holds what
  // projecting each whole block adds.
  void position_curvature(const ConstVector& y_in) {
    const int T = horizon_;
    curvature_.setZero();
    dropped_.setZero();
    if (problem_.weights().ergodic > 0.0) {
      const typename Basis::Coefficients y =
          2.0 * problem_.weights().ergodic * problem_.metric().basis().weights().cwiseProduct(cache_.residual());
      problem_.metric().add_sample_hessians(cache_, y, curvature_);
      for (int column = 0; column < robots * T; ++column) {
        Eigen::Map<Eigen::Matrix<double, P, P>> block(curvature_.col(column).data());
        const Eigen::Matrix<double, P, P> whole = block;
        block = psd_projection<P>(whole);
        Eigen::Map<Eigen::Matrix<double, P, P>>(dropped_.col(column).data()) = block - whole;
      }
    }
    if (barrier_rows_ > 0) {
      const double keep = problem_.safety() == SafetyConstraint::dcbf ? 1.0 - problem_.dcbf().gamma() : 0.0;
      constexpr int entries = P * P, stride = robots * P * P;
      for (int k = 0; k < barriers_; ++k) {
        // The coefficient of h(x_t) in sum_j y_j g_j is (1 - gamma) y_t - y_{t-1} (DCBF) or
        // -y_{t-1} (distance), with no y_{-1} or y_{T-1}. Over whole runs of steps, through
        // pointers that do not overlap, the loop vectorises across steps.
        const double* __restrict y = y_in.data() + barrier_row(k, 0);
        double* __restrict curvature = curvature_.col(k / obstacles_).data();  // sample (t, r) at t robots + r
        const double* __restrict hessians[entries];
        for (int e = 0; e < entries; ++e) hessians[e] = barrier_hessians_.col(e).data() + static_cast<Eigen::Index>(k) * T;
        for (int e = 0; e < entries; ++e) curvature[e] += keep * y[0] * hessians[e][0];
        for (int t = 1; t + 1 < T; ++t) {
          const double weight = keep * y[t] - y[t - 1];
          for (int e = 0; e < entries; ++e) curvature[t * stride + e] += weight * hessians[e][t];
        }
        for (int e = 0; e < entries; ++e) curvature[(T - 1) * stride + e] -= y[T - 2] * hessians[e][T - 1];
      }
    }
    projection_changes_ = false;
    for (int column = 0; column < robots * T && barrier_rows_ > 0; ++column) {
      const Eigen::Map<const Eigen::Matrix<double, P, P>> block(curvature_.col(column).data());
      Eigen::Map<Eigen::Matrix<double, P, P>> change(projection_.col(column).data());
      change = psd_projection<P>(block) - block;
      projection_changes_ = projection_changes_ || !change.isZero(0.0);
    }
  }

  const ProblemType& problem_;
  bool newton_curvature_;
  int horizon_;
  int obstacles_;
  int barriers_;  // robot-obstacle pairs k = r * obstacles + o
  std::vector<Bound> bounds_;
  Layout layout_;  // at construction
  std::vector<std::pair<int, int>> pairs_;  // robot pairs (i, j), i < j, with a separation
  int equalities_ = 0;
  int inequalities_ = 0;
  int barrier_rows_ = 0;
  int segment_rows_ = 0;
  int separation_rows_ = 0;
  int separation_segment_rows_ = 0;
  int workspace_rows_ = 0;
  Eigen::Index barrier_first_ = 0;
  Eigen::Index segment_first_ = 0;
  Eigen::Index separation_first_ = 0;
  Eigen::Index workspace_first_ = 0;

  BufferArena arena_;  // the storage of every Map below
  Eigen::Map<typename Metric::Positions> positions_{nullptr, P, 0}, position_gradient_{nullptr, P, 0};
  Eigen::Map<Eigen::Matrix<double, P * P, Eigen::Dynamic>> curvature_{nullptr, P * P, 0};
  Eigen::Map<Eigen::Matrix<double, P * P, Eigen::Dynamic>> dropped_{nullptr, P * P, 0};  // column-major P x P, per sample
  // What projecting each sample's whole block adds (position_curvature), whether that is
  // non-zero anywhere, and whether the last newton_direction() added it.
  Eigen::Map<Eigen::Matrix<double, P * P, Eigen::Dynamic>> projection_{nullptr, P * P, 0};
  bool projection_changes_ = false;
  bool blocks_projected_ = false;
  typename Metric::Cache cache_;
  Eigen::Map<typename Metric::CoefficientJacobian> coefficient_jacobian_{nullptr, modes, 0};
  typename Basis::Coefficients mode_scale_;  // sqrt(2 w_E Lambda_k)
  Eigen::Map<RowMajorMatrix> barrier_values_{nullptr, 0, 0};  // (barrier, step)
  Eigen::Map<Eigen::Matrix<double, P, Eigen::Dynamic>> barrier_gradients_{nullptr, P, 0};
  // Per sample (row k T + t) the entries of its P x P Hessian, column-major, at the last evaluate().
  Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, P * P>> barrier_hessians_{nullptr, 0, P * P};
  // dg/dp_t and dg/dp_{t+1} of each segment constraint.
  Eigen::Map<Eigen::Matrix<double, P, Eigen::Dynamic>> segment_from_{nullptr, P, 0}, segment_to_{nullptr, P, 0};
  // With bowed paths: d bow / du of a robot, each robot's bow per step (column r (T - 1) + t),
  // and dg/du_t of each obstacle segment row and, for robot i of each pair, of each pair row
  // (columns as pair_now_'s; robot j's is the negative; only the segment rows' are non-zero).
  Eigen::Matrix<double, P, robot_m> bow_jacobian_ = Eigen::Matrix<double, P, robot_m>::Zero();
  Eigen::Map<Eigen::Matrix<double, P, Eigen::Dynamic>> segment_bows_{nullptr, P, 0};
  Eigen::Map<Eigen::Matrix<double, robot_m, Eigen::Dynamic>> segment_control_{nullptr, robot_m, 0}, pair_control_{nullptr, robot_m, 0};
  // The obstacle and separation rows' sums in blocks (t, t), (t + 1, t + 1) and (t + 1, t) of
  // each step t (add_inequality_gram): column-major P x P, a column per robot and step,
  // r (T - 1) + t, then per pair and step, (robots + q) (T - 1) + t.
  Eigen::Map<Eigen::Matrix<double, P * P, Eigen::Dynamic>> gram_now_{nullptr, P * P, 0}, gram_next_{nullptr, P * P, 0},
      gram_across_{nullptr, P * P, 0};
  Eigen::Map<Eigen::VectorXd> segment_lengths_{nullptr, 0};  // |p_{t+1} - p_t| per robot and step
  Eigen::Map<Eigen::VectorXd> start_weights_{nullptr, 0};    // 1 where a segment's start is its lower end (straight_segment_rows)
  Eigen::Map<Eigen::Matrix<double, P, Eigen::Dynamic>> segment_directions_{nullptr, P, 0};  // (p_{t+1} - p_t) / |p_{t+1} - p_t|, or zero
  // h_ij per pair and sample, dh_ij/dp_i, and each separation row's gradient in p_i at t and t + 1.
  Eigen::Map<Eigen::MatrixXd> separation_values_{nullptr, 0, 0};
  Eigen::Map<Eigen::Matrix<double, P, Eigen::Dynamic>> separation_gradients_{nullptr, P, 0}, pair_now_{nullptr, P, 0},
      pair_next_{nullptr, P, 0};
  std::vector<typename Model::StateJacobian> A_;
  std::vector<typename Model::ControlJacobian> B_;
  CondensedBlockTridiagonal<n, m> matrix_;
  // L^-1 U or X = B^-1 U on the states; X on the positions (the latter and the corrections only
  // where the positions are not the whole state).
  Eigen::Map<RowMajorMatrix> solved_low_rank_{nullptr, 0, 0}, solved_positions_{nullptr, 0, 0};
  // X (I + U^T X)^-1 U^T d of a solve
  Eigen::Map<Eigen::VectorXd> correction_{nullptr, 0}, state_correction_{nullptr, 0};
  Eigen::Map<Eigen::VectorXd> weighted_rows_{nullptr, 0};  // diag(w) G d of the weighted Gram product
  Eigen::Map<Eigen::MatrixXd> capacitance_{nullptr, 0, 0};
  Eigen::Map<Eigen::VectorXd> direction_positions_{nullptr, 0};
  Eigen::LLT<Eigen::MatrixXd> capacitance_factor_;
  Eigen::Map<Eigen::VectorXd> projected_{nullptr, 0};
  // Whether curvature_ and coefficient_jacobian_ belong to the last evaluate() and these
  // multipliers.
  bool linearisation_current_ = false;
  Eigen::Map<Eigen::VectorXd> linearisation_multipliers_{nullptr, 0};
};

}  // namespace sceto::detail
