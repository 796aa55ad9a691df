#pragma once

#include <cmath>
#include <string>

#include <Eigen/Core>

#include <sceto/detail/validation.hpp>

namespace sceto {

// An axis-aligned box [lower, upper] of the workspace, in metres, and the affine map g from a
// position to the unit box [0, 1]^V on which the Fourier basis lives: w_i = (x_i - lo_i) / (hi_i - lo_i).
template <int V>
class Workspace {
  static_assert(V >= 1, "the workspace needs at least one dimension");

 public:
  static constexpr int dim = V;
  using Point = Eigen::Matrix<double, V, 1>;
  using Jacobian = Eigen::Matrix<double, V, V>;

  Workspace(const Point& lower, const Point& upper) : lower_(lower), upper_(upper) {
    detail::require_finite(lower, "Workspace", "lower");
    detail::require_finite(upper, "Workspace", "upper");
    for (int i = 0; i < V; ++i) {
      if (!(upper[i] > lower[i])) {
        detail::throw_invalid("Workspace", "upper[" + std::to_string(i) + "] = " +
                                               detail::format_number(upper[i]) +
                                               " must exceed lower[" + std::to_string(i) + "] = " +
                                               detail::format_number(lower[i]) +
                                               " (the box is empty or inverted)");
      }
    }
    extent_ = upper_ - lower_;
    inverse_extent_ = extent_.cwiseInverse();
    for (int i = 0; i < V; ++i) {
      if (!std::isfinite(extent_[i]) || !(inverse_extent_[i] > 0.0) || !std::isfinite(inverse_extent_[i])) {
        detail::throw_invalid("Workspace", "axis " + std::to_string(i) + " has extent " +
                                               detail::format_number(extent_[i]) +
                                               ", too large or too small to map to the unit box");
      }
    }
  }

  const Point& lower() const { return lower_; }
  const Point& upper() const { return upper_; }
  // upper - lower.
  const Point& extent() const { return extent_; }
  // dw_i / dx_i = 1 / (upper_i - lower_i), the diagonal of the Jacobian of g.
  const Point& inverse_extent() const { return inverse_extent_; }

  // g(x): the unit-box coordinates of a position.
  template <class Derived>
  Point to_unit(const Eigen::MatrixBase<Derived>& position) const {
    return (position - lower_).cwiseProduct(inverse_extent_);
  }

  // g^-1(w): the position of unit-box coordinates.
  template <class Derived>
  Point from_unit(const Eigen::MatrixBase<Derived>& unit) const {
    return lower_ + unit.cwiseProduct(extent_);
  }

  // dg/dx, constant because g is affine.
  Jacobian unit_jacobian() const { return inverse_extent_.asDiagonal(); }

  // dg/dx for a state whose first V entries are the position (as in every model of dynamics.hpp).
  template <int StateDim>
  Eigen::Matrix<double, V, StateDim> unit_jacobian_of_state() const {
    static_assert(StateDim >= V, "a state must contain the position");
    Eigen::Matrix<double, V, StateDim> jacobian = Eigen::Matrix<double, V, StateDim>::Zero();
    jacobian.template leftCols<V>() = unit_jacobian();
    return jacobian;
  }

  template <class Derived>
  bool contains(const Eigen::MatrixBase<Derived>& position) const {
    return (position.array() >= lower_.array()).all() && (position.array() <= upper_.array()).all();
  }

 private:
  Point lower_;
  Point upper_;
  Point extent_;
  Point inverse_extent_;
};

}  // namespace sceto
