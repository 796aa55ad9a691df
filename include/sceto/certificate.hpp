#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include <sceto/detail/segment_minimum.hpp>
#include <sceto/detail/step_path.hpp>
#include <sceto/problem.hpp>
#include <sceto/team.hpp>

namespace sceto {

// The largest dynamics or boundary tolerance a certificate applies, as a fraction of the
// workspace's narrowest extent: the defaults hold as they are for workspaces from 1 mm across.
inline constexpr double max_tolerance_fraction = 1e-3;

// Tolerances of the certificate's checks; every default is the solver's feasibility target. The
// dynamics and boundary tolerances are in the state's units; each applies at most
// max_tolerance_fraction of the workspace's narrowest extent (Certificate::tolerances holds the
// ones applied), as in a workspace not much larger than them a plan could cross it against its
// dynamics within them.
struct CertificateTolerances {
  double dynamics = 1e-6;   // max |x_{t+1} - f(x_t, u_t)| entry-wise
  double boundary = 1e-6;   // max |x_0 - start| and |x_{T-1} - goal| entry-wise
  double controls = 1e-6;   // how far a control entry may exceed its bounds
  double barrier = 1e-6;    // how far below zero h and the DCBF margin may go
  double workspace = 1e-6;  // how far outside the unit box w may go (with a workspace constraint)
};

// Where a check is at its worst: the constraint's name, the step, and the value there.
struct CertificateEntry {
  std::string name;
  int step = -1;
  double value = 0.0;
};

// The independent safety check of a finished plan. It recomputes everything from the problem
// and the plan alone, never from solver output:
//   - h(x_t) for every obstacle and sample, and the DCBF margin h(x_{t+1}) - (1 - gamma) h(x_t)
//     for every obstacle and step;
//   - the minimum of h along the path between consecutive positions: the straight segment for
//     models that move along it (the single integrator, the unicycle), and for the double
//     integrator the parabola its constant acceleration flies (DoubleIntegrator::step_bow).
//     The obstacle barriers are norms of affine maps minus one, hence convex, so h restricted
//     to a segment is convex and a search on its values (Brent's, detail/segment_minimum.hpp)
//     bounds its minimum from below, to within 1e-10 plus a few times the rounding error of
//     h's values (bounded from the coordinates' size and the obstacle's Lipschitz constant):
//     the bound holds for the exact h, so rounding never passes a segment whose minimum is
//     below its tolerance, and the check is exact up to that; not sampled. A parabola is
//     bounded piece by piece from its chords, which it strays from by at most a quarter of
//     its bow times the piece's length squared, to within 1e-9 + 1e-3 |h|;
//   - the dynamics residual, the start and goal residuals, control-bound violations, and with a
//     workspace constraint, how far positions leave the box;
//   - for a team, all of the above per robot, and with a separation, h_ij per pair at the
//     samples, its DCBF margins, and its minimum along the paths both robots fly at once
//     (convex along segments, so the same search is exact to its tolerance; the difference of
//     two parabolas is bounded like one), searched in units of h_ij.
// certified is true only when every check holds within its tolerance. Samples must clear the
// obstacles and keep a team's separation whatever the safety mode, and so must the segments;
// the DCBF margins count only for problems in DCBF mode.
struct Certificate {
  bool certified = false;
  CertificateTolerances tolerances;  // those applied: the given ones, dynamics and boundary capped (see there)

  Eigen::MatrixXd barrier_values;   // (robots obstacles) x T: h(x_t), robot after robot
  Eigen::MatrixXd dcbf_margins;     // (robots obstacles) x (T-1)
  Eigen::MatrixXd segment_minima;   // (robots obstacles) x (T-1): lower bound of h along the path from x_t to x_{t+1}
  Eigen::VectorXd dynamics_residuals;  // T-1: max entry of |x_{t+1} - f(x_t, u_t)|
  Eigen::VectorXd control_violations;  // T-1: largest excess of u_t over its bounds (0 inside)
  double start_residual = 0.0;
  double goal_residual = 0.0;       // 0 with a free end
  double workspace_violation = 0.0;  // largest excess of w beyond [0, 1] (checked with a constraint)

  CertificateEntry min_barrier;      // smallest h(x_t)
  CertificateEntry min_dcbf_margin;  // smallest margin
  CertificateEntry min_segment;      // smallest h along a segment; step t is the segment x_t -> x_{t+1}
  CertificateEntry max_dynamics_residual;
  CertificateEntry max_control_violation;

  // A team with a separation: per robot pair (in the order of Problem::robot_pairs()) h_ij at
  // the samples, its DCBF margins, and its minimum along the simultaneous segments; and the
  // smallest distance in metres between two robots over samples and segments, named
  // "robots i and j".
  Eigen::MatrixXd separation_values;          // pairs x T
  Eigen::MatrixXd separation_margins;         // pairs x (T-1)
  Eigen::MatrixXd separation_segment_minima;  // pairs x (T-1)
  CertificateEntry min_separation;
  CertificateEntry min_separation_margin;

  // One line per failed check, naming the worst entry.
  std::vector<std::string> failures;
};

namespace detail {

// A value that is not finite (a position so far away that h overflows, say) is the worst of
// all: nothing is certified from it, so it stays the entry.
inline void track_minimum(CertificateEntry& entry, const std::string& name, int step, double value) {
  if (entry.step >= 0 && !std::isfinite(entry.value)) return;
  if (entry.step < 0 || !std::isfinite(value) || value < entry.value) entry = CertificateEntry{name, step, value};
}

inline void track_maximum(CertificateEntry& entry, const std::string& name, int step, double value) {
  if (entry.step >= 0 && !std::isfinite(entry.value)) return;
  if (entry.step < 0 || !std::isfinite(value) || value > entry.value) entry = CertificateEntry{name, step, value};
}

// How closely the segment searches bound their minima, beyond rounding: far below any
// sensible barrier tolerance, and well above what rounding lets a search resolve.
inline constexpr double segment_search_tolerance = 1e-10;

// max(floor, value) that keeps a NaN, which std::max would turn into the floor.
inline double at_least(double floor, double value) { return std::isnan(value) ? value : std::max(floor, value); }

// The Euclidean norm from the plain sum of squares where that neither overflows (coordinates
// beyond about 1e150) nor underflows, else Eigen's stable norm, which is exact over the whole
// range but costs several times as much: the certificate's allowances are sized by norms, and
// an infinite allowance leaves no bound at all.
template <class Vector>
double finite_norm(const Vector& v) {
  const double squares = v.squaredNorm();
  if (squares > 1e-300 && squares < 1e300) return std::sqrt(squares);
  if (squares == 0.0 && (v.array() == 0.0).all()) return 0.0;
  return v.stableNorm();
}

// How closely h(from + s (to - from)) is computed, for the segment search's bound: the point
// carries a few roundings of the coordinates' size, and h a few of (its position relative
// to the centre) times its Lipschitz constant, in each of V dimensions, and of its value.
template <int V>
ValueAccuracy obstacle_accuracy(const ObstacleBarrier<V>& obstacle, const Eigen::Matrix<double, V, 1>& from,
                                const Eigen::Matrix<double, V, 1>& to) {
  constexpr double eps = std::numeric_limits<double>::epsilon();
  const double lipschitz = obstacle.lipschitz_constant();
  const double size = finite_norm(from) + finite_norm(to) + finite_norm(obstacle.center());
  ValueAccuracy accuracy;
  accuracy.absolute = 4.0 * (V + 1) * (V + 1) * eps * (lipschitz * size + 1.0);
  accuracy.relative = 4.0 * (V + 2) * eps;
  accuracy.lipschitz = lipschitz * finite_norm(Eigen::Matrix<double, V, 1>(to - from)) * (1.0 + 4.0 * V * eps);
  return accuracy;
}

// The same for the separation barrier |from + s (to - from)| / d - 1 of two robots, where from
// and to are differences of their positions at two steps, rounded at the size of the
// positions, whose norms add up to positions: the distance's errors over d, and the
// subtraction's.
template <class Position>
ValueAccuracy separation_accuracy(const Position& from, const Position& to, double positions, double d) {
  constexpr int V = Position::RowsAtCompileTime;
  constexpr double eps = std::numeric_limits<double>::epsilon();
  ValueAccuracy accuracy;
  accuracy.absolute =
      4.0 * (V + 1) * (V + 1) * eps * (finite_norm(from) + finite_norm(to) + positions) / d + 8.0 * (V + 2) * eps;
  accuracy.relative = 8.0 * (V + 2) * eps;
  accuracy.lipschitz = finite_norm(Position(to - from)) / d * (1.0 + 4.0 * V * eps);
  return accuracy;
}

// A lower bound on the minimum over tau in [0, 1] of g along the path (1 - tau) from + tau to
// - tau (1 - tau) bow, for g convex with the given Lipschitz constant; accuracy(a, b) is the
// accuracy of g's values along the chord from a to b. With no bow the path is that chord and
// the convex search bounds it directly. A bowed path is not convex for g, but on a piece
// [t0, t1] of it it strays from the chord between its ends by at most |bow| (t1 - t0)^2 / 4,
// so g along the piece lies at most the Lipschitz constant times that below g along the
// chord. Pieces are halved, depth first, while that allowance could hide a value more than
// 1e-9 + 1e-3 |lowest| below the lowest value found on the path, and at most 4096 of them:
// where the budget ends, the bound is only looser. The bound also allows for the rounding of
// the pieces' ends, computed at the size of from, to and bow.
template <class G, class Point, class Accuracy>
double bowed_segment_minimum(const G& g, double lipschitz, const Point& from, const Point& to, const Point& bow,
                             const Accuracy& accuracy) {
  const auto chord_minimum = [&](const Point& a, const Point& b) {
    return convex_minimum_on_unit_interval([&](double s) { return g(Point(a + s * (b - a))); }, accuracy(a, b),
                                           segment_search_tolerance)
        .value;
  };
  const double bow_size = finite_norm(bow);
  if (!(bow_size > 0.0)) return chord_minimum(from, to);
  const auto path = [&](double tau) {
    if (tau == 0.0) return from;
    if (tau == 1.0) return to;
    return Point((1.0 - tau) * from + tau * to - (tau * (1.0 - tau)) * bow);
  };
  // The piece ends are rounded at the size of from, to and bow, which the chord's accuracy,
  // sized from the ends themselves, does not see where the obstacle lies near the origin.
  const double end_rounding = lipschitz * 8.0 * std::numeric_limits<double>::epsilon() *
                              (finite_norm(from) + finite_norm(to) + bow_size);
  constexpr int stack_size = 64, piece_budget = 4096;
  std::array<std::pair<double, double>, stack_size> stack;
  int depth = 0, pieces = 0;
  stack[depth++] = {0.0, 1.0};
  double lowest = std::min(g(from), g(to)), bound = std::numeric_limits<double>::infinity();
  while (depth > 0) {
    const auto [t0, t1] = stack[static_cast<std::size_t>(--depth)];
    ++pieces;
    const Point a = path(t0), b = path(t1);
    lowest = std::min({lowest, g(a), g(b)});
    const double allowance = lipschitz * bow_size * 0.25 * (t1 - t0) * (t1 - t0) * (1.0 + 1e-12);
    const double piece_bound = chord_minimum(a, b) - allowance;
    if (std::isnan(piece_bound)) return piece_bound;
    const double middle = 0.5 * (t0 + t1);
    // Halving cannot shrink end_rounding, so it does not count towards the split.
    if (allowance > segment_search_tolerance && piece_bound < lowest - (1e-9 + 1e-3 * std::abs(lowest)) &&
        depth + 2 <= stack_size && pieces + depth + 2 <= piece_budget && middle > t0 && middle < t1) {
      stack[static_cast<std::size_t>(depth++)] = {middle, t1};
      stack[static_cast<std::size_t>(depth++)] = {t0, middle};
    } else {
      bound = std::min(bound, piece_bound - end_rounding);
    }
  }
  return bound;
}

}  // namespace detail

template <class Model, class Basis>
Certificate certify(const Problem<Model, Basis>& problem, const Plan<Model>& plan,
                    const CertificateTolerances& tolerances = {}) {
  problem.validate();
  problem.check_plan(plan, "certify");
  // A NaN tolerance would pass every check (no comparison with it fails), and an infinite or
  // negative one is no tolerance either.
  const std::pair<double, const char*> limits[] = {{tolerances.dynamics, "dynamics"},
                                                   {tolerances.boundary, "boundary"},
                                                   {tolerances.controls, "controls"},
                                                   {tolerances.barrier, "barrier"},
                                                   {tolerances.workspace, "workspace"}};
  for (const auto& [tolerance, name] : limits) {
    if (!(std::isfinite(tolerance) && tolerance >= 0.0)) {
      detail::throw_invalid("certify", std::string("CertificateTolerances::") + name +
                                           " must be finite and non-negative, got " + detail::format_number(tolerance));
    }
  }
  using ProblemType = Problem<Model, Basis>;
  using Position = typename ProblemType::Position;
  using State = typename ProblemType::State;
  using Control = typename ProblemType::Control;
  const int horizon = problem.horizon();
  const auto& obstacles = problem.obstacles();
  const int count = static_cast<int>(obstacles.size());

  Certificate certificate;
  certificate.tolerances = tolerances;
  const double narrowest = problem.workspace().extent().minCoeff();
  certificate.tolerances.dynamics = std::min(tolerances.dynamics, max_tolerance_fraction * narrowest);
  certificate.tolerances.boundary = std::min(tolerances.boundary, max_tolerance_fraction * narrowest);
  certificate.dynamics_residuals.resize(horizon - 1);
  certificate.control_violations.resize(horizon - 1);

  for (int t = 0; t + 1 < horizon; ++t) {
    const State x = plan.states.col(t);
    const Control u = plan.controls.col(t);
    const State next = plan.states.col(t + 1);
    certificate.dynamics_residuals[t] =
        (next - problem.model().step(x, u)).cwiseAbs().template maxCoeff<Eigen::PropagateNaN>();
    detail::track_maximum(certificate.max_dynamics_residual, "dynamics", t, certificate.dynamics_residuals[t]);
    const double excess = std::max((u - problem.control_upper()).template maxCoeff<Eigen::PropagateNaN>(),
                                   (problem.control_lower() - u).template maxCoeff<Eigen::PropagateNaN>());
    certificate.control_violations[t] = std::max(0.0, excess);
    detail::track_maximum(certificate.max_control_violation, "control bounds", t, certificate.control_violations[t]);
  }
  certificate.start_residual = (plan.states.col(0) - *problem.start()).cwiseAbs().maxCoeff();
  if (problem.goal()) certificate.goal_residual = (plan.states.col(horizon - 1) - *problem.goal()).cwiseAbs().maxCoeff();
  constexpr int robots = ProblemType::robots;
  for (int r = 0; r < robots; ++r) {
    for (int t = 0; t < horizon; ++t) {
      const Position w = problem.workspace().to_unit(ProblemType::position(plan.states.col(t), r));
      certificate.workspace_violation =
          std::max({certificate.workspace_violation, (w.array() - 1.0).maxCoeff(), (-w.array()).maxCoeff()});
    }
  }

  certificate.barrier_values.resize(robots * count, horizon);
  certificate.dcbf_margins.resize(robots * count, horizon - 1);
  certificate.segment_minima.resize(robots * count, horizon - 1);
  for (int r = 0; r < robots; ++r) {
    for (int i = 0; i < count; ++i) {
      const auto& obstacle = obstacles[i];
      const int row = r * count + i;
      const std::string name = robots > 1 ? obstacle.name() + " (robot " + std::to_string(r) + ")" : obstacle.name();
      for (int t = 0; t < horizon; ++t) {
        const double h = obstacle.value(ProblemType::position(plan.states.col(t), r));
        certificate.barrier_values(row, t) = h;
        detail::track_minimum(certificate.min_barrier, name, t, h);
      }
      for (int t = 0; t + 1 < horizon; ++t) {
        const double margin =
            problem.dcbf().margin(certificate.barrier_values(row, t), certificate.barrier_values(row, t + 1));
        certificate.dcbf_margins(row, t) = margin;
        detail::track_minimum(certificate.min_dcbf_margin, name, t, margin);
        const Position from = ProblemType::position(plan.states.col(t), r);
        const Position to = ProblemType::position(plan.states.col(t + 1), r);
        // A lower bound of the minimum; h + 1 is a norm, so -1 is one too.
        const double lowest = detail::at_least(
            -1.0, detail::bowed_segment_minimum([&](const Position& p) { return obstacle.value(p); },
                                                obstacle.lipschitz_constant(), from, to,
                                                detail::robot_step_bow(problem.model(), plan.controls.col(t), r),
                                                [&](const Position& a, const Position& b) {
                                                  return detail::obstacle_accuracy(obstacle, a, b);
                                                }));
        certificate.segment_minima(row, t) = lowest;
        detail::track_minimum(certificate.min_segment, name, t, lowest);
      }
    }
  }

  const auto pairs = ProblemType::robot_pairs();
  if (problem.separation()) {
    const double d = problem.separation()->minimum_distance();
    const int pair_count = static_cast<int>(pairs.size());
    certificate.separation_values.resize(pair_count, horizon);
    certificate.separation_margins.resize(pair_count, horizon - 1);
    certificate.separation_segment_minima.resize(pair_count, horizon - 1);
    for (int q = 0; q < pair_count; ++q) {
      // Named copies rather than a structured binding: C++17 lets no lambda capture a binding.
      const int a = pairs[static_cast<std::size_t>(q)].first;
      const int b = pairs[static_cast<std::size_t>(q)].second;
      const std::string name = "robots " + std::to_string(a) + " and " + std::to_string(b);
      const auto offset = [&](int t) {
        return Position(ProblemType::position(plan.states.col(t), a) - ProblemType::position(plan.states.col(t), b));
      };
      const auto positions = [&](int t) {
        return detail::finite_norm(ProblemType::position(plan.states.col(t), a)) +
               detail::finite_norm(ProblemType::position(plan.states.col(t), b));
      };
      for (int t = 0; t < horizon; ++t) {
        const double distance = offset(t).norm();
        certificate.separation_values(q, t) = distance / d - 1.0;
        detail::track_minimum(certificate.min_separation, name, t, distance);
      }
      for (int t = 0; t + 1 < horizon; ++t) {
        const double margin =
            problem.dcbf().margin(certificate.separation_values(q, t), certificate.separation_values(q, t + 1));
        certificate.separation_margins(q, t) = margin;
        detail::track_minimum(certificate.min_separation_margin, name, t, margin);
        const Position from = offset(t), to = offset(t + 1);
        const Control u = plan.controls.col(t);
        // In units of the separation barrier h_ij, so that the search's tolerances are in h.
        const double lowest = detail::at_least(
            -1.0, detail::bowed_segment_minimum(
                      [d](const Position& p) { return p.norm() / d - 1.0; }, 1.0 / d, from, to,
                      Position(detail::robot_step_bow(problem.model(), u, a) - detail::robot_step_bow(problem.model(), u, b)),
                      [&](const Position& p, const Position& q) {
                        return detail::separation_accuracy(p, q, positions(t) + positions(t + 1), d);
                      }));
        certificate.separation_segment_minima(q, t) = lowest;
        detail::track_minimum(certificate.min_separation, name, t, d * (1.0 + lowest));
      }
    }
  }

  auto& failures = certificate.failures;
  const auto entry_text = [](const CertificateEntry& e) {
    return "'" + e.name + "' at step " + std::to_string(e.step) + " (" + detail::format_number(e.value) + ")";
  };
  // A value that is not finite certifies nothing, whatever it is compared with.
  const auto above = [](double value, double limit) { return !(std::isfinite(value) && value <= limit); };
  const auto report_minimum = [&](const CertificateEntry& e, double limit, const char* quantity, const std::string& failure) {
    if (!std::isfinite(e.value)) {
      failures.push_back(std::string(quantity) + " is not finite for '" + e.name + "' at step " + std::to_string(e.step) +
                         ": a position lies too far out for a double");
    } else if (e.value < limit) {
      failures.push_back(failure + entry_text(e));
    }
  };
  if (above(certificate.max_dynamics_residual.value, certificate.tolerances.dynamics)) {
    failures.push_back("dynamics residual exceeds " + detail::format_number(certificate.tolerances.dynamics) + ": " +
                       entry_text(certificate.max_dynamics_residual));
  }
  if (above(certificate.start_residual, certificate.tolerances.boundary)) {
    failures.push_back("x_0 misses the start by " + detail::format_number(certificate.start_residual));
  }
  if (above(certificate.goal_residual, certificate.tolerances.boundary)) {
    failures.push_back("x_{T-1} misses the goal by " + detail::format_number(certificate.goal_residual));
  }
  if (above(certificate.max_control_violation.value, tolerances.controls)) {
    failures.push_back("controls exceed their bounds: " + entry_text(certificate.max_control_violation));
  }
  if (problem.workspace_bound() == WorkspaceBound::constraint &&
      above(certificate.workspace_violation, tolerances.workspace)) {
    failures.push_back("positions leave the workspace by " + detail::format_number(certificate.workspace_violation) +
                       " of its extent");
  }
  if (count > 0) {
    report_minimum(certificate.min_barrier, -tolerances.barrier, "h", "a sample lies inside obstacle ");
    if (problem.safety() == SafetyConstraint::dcbf) {
      report_minimum(certificate.min_dcbf_margin, -tolerances.barrier, "the DCBF margin",
                     "DCBF condition violated for obstacle ");
    }
    report_minimum(certificate.min_segment, -tolerances.barrier, "h along a segment",
                   "the segment after a sample crosses obstacle ");
  }
  if (problem.separation()) {
    const double d = problem.separation()->minimum_distance();
    report_minimum(certificate.min_separation, d * (1.0 - tolerances.barrier), "the distance",
                   "two robots come closer than the separation " + detail::format_number(d) + ": ");
    if (problem.safety() == SafetyConstraint::dcbf) {
      report_minimum(certificate.min_separation_margin, -tolerances.barrier, "the DCBF margin",
                     "DCBF condition violated for the separation of ");
    }
  }
  certificate.certified = failures.empty();
  return certificate;
}

}  // namespace sceto
