#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include <sceto/detail/segment_minimum.hpp>
#include <sceto/problem.hpp>

namespace sceto {

// Tolerances of the certificate's checks; every default is the solver's feasibility target.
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
//   - the minimum of h along each straight segment between consecutive positions. The
//     obstacle barriers are norms of affine maps minus one, hence convex, so h restricted to a
//     segment is convex and a search on its values (Brent's, detail/segment_minimum.hpp)
//     bounds its minimum from below, within rounding of it where the minimum is smooth and
//     within about 1e-8 of the segment's change of h at a kink: the segment check is exact up
//     to that, and never passes a segment whose minimum is below its tolerance; not sampled;
//   - the dynamics residual, the start and goal residuals, control-bound violations, and with a
//     workspace constraint, how far positions leave the box;
//   - for a team, all of the above per robot, and with a separation, h_ij per pair at the
//     samples, its DCBF margins, and its minimum along the segments both robots fly at once
//     (also convex, so the same search is exact to its tolerance).
// certified is true only when every check holds within its tolerance. Samples must clear the
// obstacles whatever the safety mode, and so must the segments; the DCBF margins count only
// for problems in DCBF mode.
struct Certificate {
  bool certified = false;
  CertificateTolerances tolerances;

  Eigen::MatrixXd barrier_values;   // (robots obstacles) x T: h(x_t), robot after robot
  Eigen::MatrixXd dcbf_margins;     // (robots obstacles) x (T-1)
  Eigen::MatrixXd segment_minima;   // (robots obstacles) x (T-1): min over the segment from x_t to x_{t+1}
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

inline void track_minimum(CertificateEntry& entry, const std::string& name, int step, double value) {
  if (entry.step < 0 || value < entry.value) entry = CertificateEntry{name, step, value};
}

inline void track_maximum(CertificateEntry& entry, const std::string& name, int step, double value) {
  if (entry.step < 0 || value > entry.value) entry = CertificateEntry{name, step, value};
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
  certificate.dynamics_residuals.resize(horizon - 1);
  certificate.control_violations.resize(horizon - 1);

  for (int t = 0; t + 1 < horizon; ++t) {
    const State x = plan.states.col(t);
    const Control u = plan.controls.col(t);
    const State next = plan.states.col(t + 1);
    certificate.dynamics_residuals[t] = (next - problem.model().step(x, u)).cwiseAbs().maxCoeff();
    detail::track_maximum(certificate.max_dynamics_residual, "dynamics", t, certificate.dynamics_residuals[t]);
    const double excess = std::max((u - problem.control_upper()).maxCoeff(), (problem.control_lower() - u).maxCoeff());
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
        // Lower bounds of the minimum; h + 1 is a norm, so -1 is one too.
        const double lowest = std::max(-1.0, detail::convex_minimum_on_unit_interval([&](double s) {
                                                return obstacle.value(Position(from + s * (to - from)));
                                              }).value);
        certificate.segment_minima(row, t) = lowest;
        detail::track_minimum(certificate.min_segment, name, t, lowest);
      }
    }
  }

  const auto pairs = ProblemType::robot_pairs();
  const bool separated = problem.separation().has_value() && problem.safety() != SafetyConstraint::none;
  if (separated) {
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
        const double closest = std::max(0.0, detail::convex_minimum_on_unit_interval([&](double s) {
                                                return Position(from + s * (to - from)).norm();
                                              }).value);
        certificate.separation_segment_minima(q, t) = closest / d - 1.0;
        detail::track_minimum(certificate.min_separation, name, t, closest);
      }
    }
  }

  auto& failures = certificate.failures;
  const auto entry_text = [](const CertificateEntry& e) {
    return "'" + e.name + "' at step " + std::to_string(e.step) + " (" + detail::format_number(e.value) + ")";
  };
  if (certificate.max_dynamics_residual.value > tolerances.dynamics) {
    failures.push_back("dynamics residual exceeds " + detail::format_number(tolerances.dynamics) + ": " +
                       entry_text(certificate.max_dynamics_residual));
  }
  if (certificate.start_residual > tolerances.boundary) {
    failures.push_back("x_0 misses the start by " + detail::format_number(certificate.start_residual));
  }
  if (certificate.goal_residual > tolerances.boundary) {
    failures.push_back("x_{T-1} misses the goal by " + detail::format_number(certificate.goal_residual));
  }
  if (certificate.max_control_violation.value > tolerances.controls) {
    failures.push_back("controls exceed their bounds: " + entry_text(certificate.max_control_violation));
  }
  if (problem.workspace_bound() == WorkspaceBound::constraint && certificate.workspace_violation > tolerances.workspace) {
    failures.push_back("positions leave the workspace by " + detail::format_number(certificate.workspace_violation) +
                       " of its extent");
  }
  if (count > 0) {
    if (certificate.min_barrier.value < -tolerances.barrier) {
      failures.push_back("a sample lies inside obstacle " + entry_text(certificate.min_barrier));
    }
    if (problem.safety() == SafetyConstraint::dcbf && certificate.min_dcbf_margin.value < -tolerances.barrier) {
      failures.push_back("DCBF condition violated for obstacle " + entry_text(certificate.min_dcbf_margin));
    }
    if (certificate.min_segment.value < -tolerances.barrier) {
      failures.push_back("the segment after a sample crosses obstacle " + entry_text(certificate.min_segment));
    }
  }
  if (separated) {
    const double d = problem.separation()->minimum_distance();
    if (certificate.min_separation.value < d * (1.0 - tolerances.barrier)) {
      failures.push_back("two robots come closer than the separation " + detail::format_number(d) + ": " +
                         entry_text(certificate.min_separation));
    }
    if (problem.safety() == SafetyConstraint::dcbf && certificate.min_separation_margin.value < -tolerances.barrier) {
      failures.push_back("DCBF condition violated for the separation of " + entry_text(certificate.min_separation_margin));
    }
  }
  certificate.certified = failures.empty();
  return certificate;
}

}  // namespace sceto
