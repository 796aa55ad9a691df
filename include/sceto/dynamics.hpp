#pragma once

#include <cmath>
#include <type_traits>

#include <Eigen/Core>

#include <sceto/detail/validation.hpp>

namespace sceto {

// Discrete-time models x+ = f(x, u) with a fixed step dt. Every model exposes its sizes as
// static constexpr members, keeps the position in the first position_dim entries of the
// state, and gives the Jacobians A = df/dx and B = df/du on request (as in Sophus and manif,
// Jacobians are optional outputs of the same call). A model may also say which entries of its
// state and control are lengths, or lengths per time (1), and which are not (0, angles say):
// static length_state_entries() and length_control_entries(), which let the solver work in
// another length unit (SolverSettings::reference_length); f must then commute with scaling
// those entries, as it does for the models here.

namespace detail {

inline double checked_time_step(double dt, const char* model) {
  require_positive(dt, model, "dt");
  return dt;
}

}  // namespace detail

// x+ = x + dt u: velocity control of a point in D dimensions.
template <int D>
class SingleIntegrator {
 public:
  static constexpr int state_dim = D;
  static constexpr int control_dim = D;
  static constexpr int position_dim = D;
  using State = Eigen::Matrix<double, state_dim, 1>;
  using Control = Eigen::Matrix<double, control_dim, 1>;
  using StateJacobian = Eigen::Matrix<double, state_dim, state_dim>;
  using ControlJacobian = Eigen::Matrix<double, state_dim, control_dim>;

  explicit SingleIntegrator(double dt) : dt_(detail::checked_time_step(dt, "SingleIntegrator")) {}

  double dt() const { return dt_; }

  static State length_state_entries() { return State::Ones(); }
  static Control length_control_entries() { return Control::Ones(); }

  State step(const State& x, const Control& u) const { return x + dt_ * u; }

  State step(const State& x, const Control& u, StateJacobian& A, ControlJacobian& B) const {
    A.setIdentity();
    B = dt_ * ControlJacobian::Identity();
    return step(x, u);
  }

 private:
  double dt_;
};

// State (p, v), control a: p+ = p + dt v + dt^2/2 a, v+ = v + dt a, the exact discretisation
// of constant acceleration over the step.
template <int D>
class DoubleIntegrator {
 public:
  static constexpr int state_dim = 2 * D;
  static constexpr int control_dim = D;
  static constexpr int position_dim = D;
  using State = Eigen::Matrix<double, state_dim, 1>;
  using Control = Eigen::Matrix<double, control_dim, 1>;
  using StateJacobian = Eigen::Matrix<double, state_dim, state_dim>;
  using ControlJacobian = Eigen::Matrix<double, state_dim, control_dim>;

  explicit DoubleIntegrator(double dt) : dt_(detail::checked_time_step(dt, "DoubleIntegrator")) {}

  double dt() const { return dt_; }

  static State length_state_entries() { return State::Ones(); }
  static Control length_control_entries() { return Control::Ones(); }

  State step(const State& x, const Control& u) const {
    State next;
    next.template head<D>() = x.template head<D>() + dt_ * x.template tail<D>() + 0.5 * dt_ * dt_ * u;
    next.template tail<D>() = x.template tail<D>() + dt_ * u;
    return next;
  }

  // Under constant acceleration the position within a step traces a parabola, not the chord
  // between the samples: (1 - tau) p_t + tau p_{t+1} - tau (1 - tau) bow for tau in [0, 1],
  // with bow = dt^2 u / 2, so it strays from the chord by at most |bow| / 4 at the middle. The
  // solver's segment rows and the certificate follow that path; models without step_bow move
  // along the chord. A model's step_bow must be linear in u (the solver takes its Jacobian from
  // unit controls).
  Eigen::Matrix<double, D, 1> step_bow(const Control& u) const { return 0.5 * dt_ * dt_ * u; }

  State step(const State& x, const Control& u, StateJacobian& A, ControlJacobian& B) const {
    A.setIdentity();
    A.template topRightCorner<D, D>() = dt_ * Eigen::Matrix<double, D, D>::Identity();
    B.template topRows<D>() = 0.5 * dt_ * dt_ * Eigen::Matrix<double, D, D>::Identity();
    B.template bottomRows<D>() = dt_ * Eigen::Matrix<double, D, D>::Identity();
    return step(x, u);
  }

 private:
  double dt_;
};

// Kinematic unicycle, state (x, y, theta), control (v, omega), forward Euler:
// x+ = x + dt v cos(theta), y+ = y + dt v sin(theta), theta+ = theta + dt omega.
class Unicycle {
 public:
  static constexpr int state_dim = 3;
  static constexpr int control_dim = 2;
  static constexpr int position_dim = 2;
  using State = Eigen::Matrix<double, state_dim, 1>;
  using Control = Eigen::Matrix<double, control_dim, 1>;
  using StateJacobian = Eigen::Matrix<double, state_dim, state_dim>;
  using ControlJacobian = Eigen::Matrix<double, state_dim, control_dim>;

  explicit Unicycle(double dt) : dt_(detail::checked_time_step(dt, "Unicycle")) {}

  double dt() const { return dt_; }

  // The heading and the turn rate are angles, the rest lengths.
  static State length_state_entries() { return State(1.0, 1.0, 0.0); }
  static Control length_control_entries() { return Control(1.0, 0.0); }

  State step(const State& x, const Control& u) const {
    return State(x[0] + dt_ * u[0] * std::cos(x[2]), x[1] + dt_ * u[0] * std::sin(x[2]),
                 x[2] + dt_ * u[1]);
  }

  State step(const State& x, const Control& u, StateJacobian& A, ControlJacobian& B) const {
    const double c = std::cos(x[2]);
    const double s = std::sin(x[2]);
    A.setIdentity();
    A(0, 2) = -dt_ * u[0] * s;
    A(1, 2) = dt_ * u[0] * c;
    B << dt_ * c, 0.0, dt_ * s, 0.0, 0.0, dt_;
    return step(x, u);
  }

 private:
  double dt_;
};

namespace detail {

// Whether a model names its length entries (see the top of this file).
template <class Model, class = void>
struct HasLengthEntries : std::false_type {};

template <class Model>
struct HasLengthEntries<Model, std::void_t<decltype(Model::length_state_entries()), decltype(Model::length_control_entries())>>
    : std::true_type {};

// Per entry, the size of length_unit in the entry's unit: length_unit where length_entries
// marks a length, 1 elsewhere.
template <class Vector>
Vector unit_on_length_entries(const Vector& length_entries, double length_unit) {
  return (length_entries.array() > 0.5).select(Vector::Constant(length_unit), Vector::Ones());
}

// The same per state or control entry of a model; 1 throughout for a model that names none.
template <class Model>
typename Model::State state_length_unit(double length_unit) {
  if constexpr (HasLengthEntries<Model>::value) {
    return unit_on_length_entries(typename Model::State(Model::length_state_entries()), length_unit);
  } else {
    return Model::State::Ones();
  }
}

template <class Model>
typename Model::Control control_length_unit(double length_unit) {
  if constexpr (HasLengthEntries<Model>::value) {
    return unit_on_length_entries(typename Model::Control(Model::length_control_entries()), length_unit);
  } else {
    return Model::Control::Ones();
  }
}

}  // namespace detail

// The position part of a state, for any model above.
template <class Model>
Eigen::Matrix<double, Model::position_dim, 1> position_of(const typename Model::State& x) {
  return x.template head<Model::position_dim>();
}

}  // namespace sceto
