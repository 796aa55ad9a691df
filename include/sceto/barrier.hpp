#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>
#include <variant>

#include <Eigen/Core>
#include <Eigen/LU>

#include <sceto/detail/segment_minimum.hpp>
#include <sceto/detail/validation.hpp>

namespace sceto {

// Barrier functions h over positions, h >= 0 on the safe set. Every barrier type has
//   static constexpr int dim;                         the size of its argument
//   double value(const Point& x) const;               h(x)
//   double value(const Point& x, Point& grad) const;  h(x) and dh/dx
//   const std::string& name() const;                  for messages and certificates
// and the obstacle barriers (superellipse, disk, ObstacleBarrier) also
//   double value(const Point& x, Point& grad, Hessian& hessian) const;  with d2h/dx2
//   void values(points, values, gradients, hessians) const;  the same at many points
//   double segment_minimiser(const Point& from, const Point& step) const;
//                                     the s in [0, 1] where h(from + s step) is least
// The obstacle barriers are normalised (h + 1 is a norm of the position scaled by the
// buffered size), so one DCBF rate gamma means the same for every obstacle.

// The least size plus buffer of an obstacle (half-extent or radius), in the workspace's units:
// h raises the position scaled by its inverse to the power p, and below this a point a
// workspace away would overflow a double.
inline constexpr double minimum_obstacle_size = 1e-9;

namespace detail {

// A unit of length to rescale by: positive and finite. Builds no string unless it throws, so
// that a solver's rescaled copy of its problem takes up the problem's values without allocating.
inline void require_length_unit(double length_unit, const char* what) {
  if (!(length_unit > 0.0 && std::isfinite(length_unit))) {
    throw_invalid(what, "length_unit must be positive and finite, got " + format_number(length_unit));
  }
}

// x^p for p >= 2: repeated multiplication for the integer exponents used in practice (2 and 4
// above all), pow otherwise.
inline double power(double x, double p, bool integer_exponent) {
  if (!integer_exponent) return std::pow(x, p);
  double result = 1.0;
  for (int i = 0, n = static_cast<int>(p); i < n; ++i) result *= x;
  return result;
}

// sign(v) |v|^p, with the odd powers of the usual exponents (2 and 4, so p = 1 and 3) as products.
inline double signed_power(double v, double p, bool integer_exponent) {
  if (p == 1.0) return v;
  if (p == 3.0) return v * v * v;
  return std::copysign(power(std::abs(v), p, integer_exponent), v);
}

inline double root(double x, double p, bool integer_exponent) {
  if (integer_exponent && p == 2.0) return std::sqrt(x);
  if (integer_exponent && p == 4.0) return std::sqrt(std::sqrt(x));
  return std::pow(x, 1.0 / p);
}

// The batch form of value(): h at every column of points into values and, unless they are
// empty, dh/dx into the columns of gradients and d2h/dx2 into the rows of hessians, one row per
// point with its entries column-major V x V. Each of the V^2 entries then has a contiguous
// column over the points, which a run writes whole, where a column per point took a strided
// store per point and entry. A solver evaluates every obstacle at every sample of a plan at
// once, so the shapes evaluate runs of batch_run columns as arrays, which vectorise; run(first, ...)
// evaluates the run of columns from first and returns false where it cannot (a point at the
// centre, say), and those columns and any left over are evaluated one by one.
template <int V>
using BatchPoints = Eigen::Ref<const Eigen::Matrix<double, V, Eigen::Dynamic>>;
template <int V>
using BatchGradients = Eigen::Ref<Eigen::Matrix<double, V, Eigen::Dynamic>>;
template <int V>
using BatchHessians = Eigen::Ref<Eigen::Matrix<double, Eigen::Dynamic, V * V>>;
constexpr int batch_run = 8;
using BatchRun = Eigen::Array<double, 1, batch_run>;

template <int V, class Barrier, class Run>
void evaluate_batch(const Barrier& barrier, const BatchPoints<V>& points, Eigen::Ref<Eigen::RowVectorXd> values,
                    BatchGradients<V> gradients, BatchHessians<V> hessians, const Run& run) {
  using Point = Eigen::Matrix<double, V, 1>;
  using Hessian = Eigen::Matrix<double, V, V>;
  const bool with_gradients = gradients.cols() > 0, with_hessians = hessians.rows() > 0;
  const Eigen::Index count = points.cols();
  const auto one = [&](Eigen::Index c) {
    const Point x = points.col(c);
    if (!with_gradients) {
      values[c] = barrier.value(x);
      return;
    }
    Point g;
    if (with_hessians) {
      Hessian h;
      values[c] = barrier.value(x, g, h);
      hessians.row(c) = Eigen::Map<const Eigen::Matrix<double, 1, V * V>>(h.data());
    } else {
      values[c] = barrier.value(x, g);
    }
    gradients.col(c) = g;
  };
  Eigen::Index first = 0;
  for (; first + batch_run <= count; first += batch_run) {
    if (run(first, points, values, gradients, hessians)) continue;
    for (Eigen::Index c = first; c < first + batch_run; ++c) one(c);
  }
  for (; first < count; ++first) one(first);
}

// Divides the segment a + s b by its largest coordinate's magnitude, so that powers of its
// coordinates neither overflow nor underflow; a homogeneous function's minimiser along it stays
// where it is. False, leaving them as they were, when all are zero or one is not finite.
template <int V>
bool scale_segment(Eigen::Matrix<double, V, 1>& a, Eigen::Matrix<double, V, 1>& b) {
  const double scale = std::max(a.cwiseAbs().maxCoeff(), b.cwiseAbs().maxCoeff());
  if (!(scale > 0.0) || !std::isfinite(scale) || !a.allFinite() || !b.allFinite()) return false;
  a /= scale;
  b /= scale;
  return true;
}

// The s in [0, 1] where |a + s b| is least: the projection of the origin onto the segment's
// line, clamped, from the scaled segment; 0 for a segment of zero length or with a non-finite
// coordinate.
template <int V>
double projection_parameter(Eigen::Matrix<double, V, 1> a, Eigen::Matrix<double, V, 1> b) {
  if (!scale_segment<V>(a, b)) return 0.0;
  const double length_squared = b.squaredNorm();
  return length_squared > 0.0 ? std::clamp(-a.dot(b) / length_squared, 0.0, 1.0) : 0.0;
}

// The coordinates i of a run of points from column first.
template <int V>
BatchRun batch_coordinate(const BatchPoints<V>& points, int i, Eigen::Index first) {
  BatchRun run;
  for (int c = 0; c < batch_run; ++c) run[c] = points(i, first + c);
  return run;
}

}  // namespace detail

// The SC-ETO paper's obstacle: h(x) = || R^T (x - c) / (l + b) ||_p - 1, with centre c,
// rotation R, half extents l, buffer b >= 0 and exponent p >= 2 (2 round, 4 box-like).
template <int V>
class SuperellipseBarrier {
 public:
  static constexpr int dim = V;
  using Point = Eigen::Matrix<double, V, 1>;
  using Rotation = Eigen::Matrix<double, V, V>;
  using Hessian = Eigen::Matrix<double, V, V>;

  SuperellipseBarrier(const Point& center, const Point& half_extents, const Rotation& rotation,
                      double exponent, double buffer, std::string name = "superellipse")
      : center_(center), half_extents_(half_extents), rotation_(rotation), exponent_(exponent),
        buffer_(buffer), name_(std::move(name)) {
    const std::string what = "SuperellipseBarrier '" + name_ + "'";
    detail::require_finite(center, what, "center");
    detail::require_finite(half_extents, what, "half_extents");
    for (int i = 0; i < V; ++i) {
      if (!(half_extents[i] > 0.0)) {
        detail::throw_invalid(what, "half_extents[" + std::to_string(i) + "] must be positive, got " +
                                        detail::format_number(half_extents[i]));
      }
    }
    detail::require_finite(rotation, what, "rotation");
    const double orthogonality_error = (rotation.transpose() * rotation - Rotation::Identity()).cwiseAbs().maxCoeff();
    if (!(orthogonality_error <= 1e-9) || !(rotation.determinant() > 0.0)) {
      detail::throw_invalid(what, "rotation must be a rotation matrix (orthonormal, determinant +1)");
    }
    if (!(std::isfinite(exponent) && exponent >= 2.0)) {
      detail::throw_invalid(what, "exponent p must be finite and at least 2, got " + detail::format_number(exponent));
    }
    if (!(std::isfinite(buffer) && buffer >= 0.0)) {
      detail::throw_invalid(what, "buffer must be finite and non-negative, got " + detail::format_number(buffer));
    }
    for (int i = 0; i < V; ++i) {
      if (!(half_extents_[i] + buffer_ >= minimum_obstacle_size)) {
        detail::throw_invalid(what, "half_extents[" + std::to_string(i) + "] + buffer must be at least " +
                                        detail::format_number(minimum_obstacle_size) + ", got " +
                                        detail::format_number(half_extents_[i] + buffer_));
      }
    }
    inverse_size_ = (half_extents_.array() + buffer_).inverse().matrix();
    scaled_rotation_ = rotation_ * inverse_size_.asDiagonal();
    local_map_ = scaled_rotation_.transpose();
    integer_exponent_ = exponent_ == std::floor(exponent_) && exponent_ <= 16.0;
  }

  // The planar case with the rotation given by its angle theta (radians, counter-clockwise).
  template <int W = V, std::enable_if_t<W == 2, int> = 0>
  SuperellipseBarrier(const Point& center, const Point& half_extents, double theta, double exponent,
                      double buffer, std::string name = "superellipse")
      : SuperellipseBarrier(center, half_extents, planar_rotation(theta, name), exponent, buffer, name) {}

  const Point& center() const { return center_; }
  const Point& half_extents() const { return half_extents_; }
  const Rotation& rotation() const { return rotation_; }
  double exponent() const { return exponent_; }
  double buffer() const { return buffer_; }
  const std::string& name() const { return name_; }

  // The same obstacle with lengths measured in units of length_unit (> 0): h is unchanged at
  // each point so measured. rescale() does it in place, keeping the name's storage.
  SuperellipseBarrier rescaled(double length_unit) const {
    SuperellipseBarrier scaled = *this;
    scaled.rescale(length_unit);
    return scaled;
  }
  void rescale(double length_unit) {
    detail::require_length_unit(length_unit, "SuperellipseBarrier::rescale");
    center_ /= length_unit;
    half_extents_ /= length_unit;
    buffer_ /= length_unit;
    inverse_size_ *= length_unit;
    scaled_rotation_ = rotation_ * inverse_size_.asDiagonal();
    local_map_ = scaled_rotation_.transpose();
  }

  // A bound on |grad h|: grad h = R diag(1/(l+b)) grad ||z||_p, and for p >= 2 the 2-norm of
  // grad ||z||_p is at most its dual q-norm, which is 1.
  double lipschitz_constant() const { return inverse_size_.maxCoeff(); }

  // h is convex along any line. In local coordinates the segment is a + s b, and for the
  // paper's exponents its minimiser is that of a polynomial: for p = 2 the projection of the
  // centre, for p = 4 the root in (0, 1) of q(s) = sum_i b_i (a_i + s b_i)^3, a quarter of
  // the derivative of ||a + s b||_4^4, which is non-decreasing; safeguarded Newton
  // (detail::bracketed_minimiser) finds it to rounding in a few steps, where a search on value()
  // takes a norm per step, and at the triple root of a segment through the centre its
  // bisections bound the count. Other exponents search on value()
  // (detail::convex_minimum_from_slopes).
  double segment_minimiser(const Point& from, const Point& step) const {
    Point a = local(from), b = local_map_ * step;
    if (exponent_ == 2.0) return detail::projection_parameter<V>(a, b);
    if (exponent_ == 4.0) {
      // q is homogeneous of degree 4 in (a, b), so its root survives the scaling.
      if (!detail::scale_segment<V>(a, b)) return 0.0;
      const auto slope = [&](double s, double& curvature) {
        double q = 0.0;
        curvature = 0.0;
        for (int i = 0; i < V; ++i) {
          const double z = a[i] + s * b[i], bz = b[i] * z;
          q += bz * z * z;
          curvature += bz * bz;
        }
        curvature *= 3.0;
        return q;
      };
      double curvature = 0.0;
      return detail::bracketed_minimiser(0.0, slope(0.0, curvature), 0.0, slope(1.0, curvature), slope);
    }
    Point gradient;
    const double start_value = value(from, gradient), start_slope = gradient.dot(step);
    const double end_value = value(Point(from + step), gradient), end_slope = gradient.dot(step);
    return detail::convex_minimum_from_slopes(start_value, start_slope, end_value, end_slope, [&](double s, double& slope) {
             Point g;
             const double h = value(Point(from + s * step), g);
             slope = g.dot(step);
             return h;
           }).parameter;
  }

  double value(const Point& x) const {
    const Point z = local(x);
    return norm(z) - 1.0;
  }

  double value(const Point& x, Point& gradient) const {
    const Point z = local(x);
    const double n = norm(z);
    // d||z||_p / dz_i = sign(z_i) (|z_i| / ||z||_p)^(p - 1); zero at the centre, where the
    // norm has no derivative and no solver should ever be.
    Point dz = Point::Zero();
    if (n > 0.0) {
      const Point unit = z / n;
      for (int i = 0; i < V; ++i) dz[i] = detail::signed_power(unit[i], exponent_ - 1.0, integer_exponent_);
    }
    gradient = scaled_rotation_ * dz;
    return n - 1.0;
  }

  double value(const Point& x, Point& gradient, Hessian& hessian) const {
    const Point z = local(x);
    const double n = norm(z);
    // d2||z||_p / dz_i dz_j = (p - 1) / ||z||_p [delta_ij a_i^(p-2) - d_i d_j], with
    // a_i = |z_i| / ||z||_p and d = grad ||z||_p; mapped back by S = R diag(1/(l+b)), which
    // takes d to the gradient: (p - 1) / ||z||_p [S diag(a^(p-2)) S^T - grad h grad h^T].
    Point dz = Point::Zero(), curvature = Point::Zero();
    if (n > 0.0) {
      const Point unit = z / n;
      for (int i = 0; i < V; ++i) {
        dz[i] = detail::signed_power(unit[i], exponent_ - 1.0, integer_exponent_);
        curvature[i] = detail::power(std::abs(unit[i]), exponent_ - 2.0, integer_exponent_);
      }
    }
    gradient = scaled_rotation_ * dz;
    hessian.setZero();
    if (n > 0.0) {
      hessian.noalias() = scaled_rotation_ * curvature.asDiagonal() * local_map_;
      hessian.noalias() -= gradient * gradient.transpose();
      hessian *= (exponent_ - 1.0) / n;
    }
    return n - 1.0;
  }

  // value() at every column of points (see detail::evaluate_batch); the paper's exponents 2
  // and 4 as arrays.
  void values(const detail::BatchPoints<V>& points, Eigen::Ref<Eigen::RowVectorXd> values,
              detail::BatchGradients<V> gradients, detail::BatchHessians<V> hessians) const {
    const bool square = exponent_ == 2.0, fourth = exponent_ == 4.0;
    detail::evaluate_batch<V>(*this, points, values, gradients, hessians, [&](Eigen::Index first, const auto& x, auto& h,
                                                                              auto& grad, auto& hess) {
      using detail::BatchRun;
      if (!square && !fourth) return false;
      BatchRun offset[V], z[V];
      for (int i = 0; i < V; ++i) offset[i] = detail::batch_coordinate<V>(x, i, first) - center_[i];
      BatchRun largest = BatchRun::Zero();
      for (int i = 0; i < V; ++i) {
        z[i] = local_map_(i, 0) * offset[0];
        for (int j = 1; j < V; ++j) z[i] += local_map_(i, j) * offset[j];
        largest = largest.max(z[i].abs());
      }
      // Where norm() would scale: far from the direct formula's safe range.
      if (!((largest > 1e-60).all() && (largest < 1e60).all())) return false;
      BatchRun sum = BatchRun::Zero();
      for (int i = 0; i < V; ++i) {
        const BatchRun z2 = z[i].square();
        sum += square ? z2 : BatchRun(z2.square());
      }
      const BatchRun root = sum.sqrt();
      const BatchRun n = square ? root : BatchRun(root.sqrt());
      h.template segment<detail::batch_run>(first) = (n - 1.0).matrix();
      if (grad.cols() == 0) return true;
      BatchRun unit[V], dz[V];
      for (int i = 0; i < V; ++i) {
        unit[i] = z[i] / n;
        dz[i] = square ? unit[i] : unit[i] * unit[i] * unit[i];
      }
      BatchRun g[V];
      for (int a = 0; a < V; ++a) {
        g[a] = scaled_rotation_(a, 0) * dz[0];
        for (int i = 1; i < V; ++i) g[a] += scaled_rotation_(a, i) * dz[i];
        grad.row(a).template segment<detail::batch_run>(first) = g[a].matrix();
      }
      if (hess.rows() == 0) return true;
      // (p - 1) / ||z||_p [S diag(a^(p-2)) S^T - g g^T], as in value(), each entry once.
      const BatchRun scale = (exponent_ - 1.0) / n;
      for (int a = 0; a < V; ++a) {
        for (int b = 0; b <= a; ++b) {
          BatchRun entry = -g[a] * g[b];
          for (int i = 0; i < V; ++i) {
            const double product = scaled_rotation_(a, i) * scaled_rotation_(b, i);
            entry += square ? BatchRun::Constant(product) : BatchRun(product * unit[i].square());
          }
          entry *= scale;
          hess.col(a + V * b).template segment<detail::batch_run>(first) = entry.matrix().transpose();
          if (b != a) hess.col(b + V * a).template segment<detail::batch_run>(first) = entry.matrix().transpose();
        }
      }
      return true;
    });
  }

 private:
  static Rotation planar_rotation(double theta, const std::string& name) {
    detail::require_finite(theta, "SuperellipseBarrier '" + name + "'", "theta");
    Rotation r;
    r << std::cos(theta), -std::sin(theta), std::sin(theta), std::cos(theta);
    return r;
  }

  Point local(const Point& x) const { return local_map_ * (x - center_); }

  // ||z||_p. For p = 2 and 4 (the paper's shapes) directly while z^4 stays far from overflow
  // and underflow; otherwise scaled by max |z_i| so that large p does neither.
  double norm(const Point& z) const {
    const double largest = z.cwiseAbs().maxCoeff();
    if (!(largest > 0.0)) return largest;
    if ((exponent_ == 2.0 || exponent_ == 4.0) && largest > 1e-60 && largest < 1e60) {
      const Point square = z.cwiseAbs2();
      return exponent_ == 2.0 ? std::sqrt(square.sum()) : std::sqrt(std::sqrt(square.squaredNorm()));
    }
    double sum = 0.0;
    for (int i = 0; i < V; ++i) sum += detail::power(std::abs(z[i]) / largest, exponent_, integer_exponent_);
    return largest * detail::root(sum, exponent_, integer_exponent_);
  }

  Point center_;
  Point half_extents_;
  Rotation rotation_;
  double exponent_;
  double buffer_;
  std::string name_;
  Point inverse_size_;
  // R diag(1 / (l + b)), which maps local gradients back, and its transpose, which gives the
  // local coordinates of x - c (stored: a transposed view takes a slow product without -march).
  Eigen::Matrix<double, V, V> scaled_rotation_, local_map_;
  bool integer_exponent_ = false;
};

// A round obstacle: h(x) = ||x - c|| / (r + b) - 1 (the superellipse with p = 2 and equal extents).
template <int V>
class DiskBarrier {
 public:
  static constexpr int dim = V;
  using Point = Eigen::Matrix<double, V, 1>;
  using Hessian = Eigen::Matrix<double, V, V>;

  DiskBarrier(const Point& center, double radius, double buffer, std::string name = "disk")
      : center_(center), radius_(radius), buffer_(buffer), name_(std::move(name)) {
    const std::string what = "DiskBarrier '" + name_ + "'";
    detail::require_finite(center, what, "center");
    detail::require_positive(radius, what, "radius");
    if (!(std::isfinite(buffer) && buffer >= 0.0)) {
      detail::throw_invalid(what, "buffer must be finite and non-negative, got " + detail::format_number(buffer));
    }
    if (!(radius_ + buffer_ >= minimum_obstacle_size)) {
      detail::throw_invalid(what, "radius + buffer must be at least " + detail::format_number(minimum_obstacle_size) + ", got " +
                                      detail::format_number(radius_ + buffer_));
    }
    inverse_size_ = 1.0 / (radius_ + buffer_);
  }

  const Point& center() const { return center_; }
  double radius() const { return radius_; }
  double buffer() const { return buffer_; }
  const std::string& name() const { return name_; }

  // The same obstacle with lengths measured in units of length_unit (> 0); rescale() in place.
  DiskBarrier rescaled(double length_unit) const {
    DiskBarrier scaled = *this;
    scaled.rescale(length_unit);
    return scaled;
  }
  void rescale(double length_unit) {
    detail::require_length_unit(length_unit, "DiskBarrier::rescale");
    center_ /= length_unit;
    radius_ /= length_unit;
    buffer_ /= length_unit;
    inverse_size_ *= length_unit;
  }

  // |grad h| = 1 / (r + b) away from the centre.
  double lipschitz_constant() const { return inverse_size_; }

  // The projection of the centre onto the segment's line, clamped to the segment.
  double segment_minimiser(const Point& from, const Point& step) const {
    return detail::projection_parameter<V>(from - center_, step);
  }

  double value(const Point& x) const { return (x - center_).norm() * inverse_size_ - 1.0; }

  double value(const Point& x, Point& gradient) const {
    const Point offset = x - center_;
    const double distance = offset.norm();
    gradient = distance > 0.0 ? Point(offset * (inverse_size_ / distance)) : Point::Zero();
    return distance * inverse_size_ - 1.0;
  }

  // d2h/dx2 = (I - u u^T) / ((r + b) |x - c|), u the unit offset; zero at the centre.
  double value(const Point& x, Point& gradient, Hessian& hessian) const {
    const double h = value(x, gradient);
    const double distance = (x - center_).norm();
    hessian.setZero();
    if (distance > 0.0) {
      const Point direction = gradient / inverse_size_;
      hessian = (Hessian::Identity() - direction * direction.transpose()) * (inverse_size_ / distance);
    }
    return h;
  }

  // value() at every column of points (see detail::evaluate_batch).
  void values(const detail::BatchPoints<V>& points, Eigen::Ref<Eigen::RowVectorXd> values,
              detail::BatchGradients<V> gradients, detail::BatchHessians<V> hessians) const {
    detail::evaluate_batch<V>(*this, points, values, gradients, hessians, [&](Eigen::Index first, const auto& x, auto& h,
                                                                              auto& grad, auto& hess) {
      using detail::BatchRun;
      BatchRun offset[V];
      BatchRun squared = BatchRun::Zero();
      for (int i = 0; i < V; ++i) {
        offset[i] = detail::batch_coordinate<V>(x, i, first) - center_[i];
        squared += offset[i].square();
      }
      const BatchRun distance = squared.sqrt();
      if (grad.cols() > 0 && !(distance > 0.0).all()) return false;
      h.template segment<detail::batch_run>(first) = (distance * inverse_size_ - 1.0).matrix();
      if (grad.cols() == 0) return true;
      const BatchRun scale = inverse_size_ / distance;
      BatchRun direction[V];
      for (int i = 0; i < V; ++i) {
        const BatchRun g = offset[i] * scale;
        grad.row(i).template segment<detail::batch_run>(first) = g.matrix();
        direction[i] = g / inverse_size_;
      }
      if (hess.rows() == 0) return true;
      for (int a = 0; a < V; ++a) {
        for (int b = 0; b < V; ++b) {
          const BatchRun entry = ((a == b ? 1.0 : 0.0) - direction[a] * direction[b]) * scale;
          hess.col(a + V * b).template segment<detail::batch_run>(first) = entry.matrix().transpose();
        }
      }
      return true;
    });
  }

 private:
  Point center_;
  double radius_;
  double buffer_;
  std::string name_;
  double inverse_size_;
};

// Two robots at least d apart: h(p_i, p_j) = ||p_i - p_j|| / d - 1, over the stacked positions
// (p_i, p_j).
template <int V>
class SeparationBarrier {
 public:
  static constexpr int dim = 2 * V;
  static constexpr int position_dim = V;
  using Point = Eigen::Matrix<double, dim, 1>;

  explicit SeparationBarrier(double minimum_distance, std::string name = "separation")
      : minimum_distance_(minimum_distance), name_(std::move(name)) {
    detail::require_positive(minimum_distance, "SeparationBarrier '" + name_ + "'", "minimum_distance");
  }

  double minimum_distance() const { return minimum_distance_; }
  const std::string& name() const { return name_; }

  // The same separation with lengths measured in units of length_unit (> 0); rescale() in
  // place.
  SeparationBarrier rescaled(double length_unit) const {
    SeparationBarrier scaled = *this;
    scaled.rescale(length_unit);
    return scaled;
  }
  void rescale(double length_unit) {
    detail::require_length_unit(length_unit, "SeparationBarrier::rescale");
    minimum_distance_ /= length_unit;
  }

  double value(const Point& stacked) const {
    return (stacked.template head<V>() - stacked.template tail<V>()).norm() / minimum_distance_ - 1.0;
  }

  double value(const Point& stacked, Point& gradient) const {
    const Eigen::Matrix<double, V, 1> offset = stacked.template head<V>() - stacked.template tail<V>();
    const double distance = offset.norm();
    const Eigen::Matrix<double, V, 1> direction =
        distance > 0.0 ? Eigen::Matrix<double, V, 1>(offset / (distance * minimum_distance_))
                       : Eigen::Matrix<double, V, 1>::Zero();
    gradient << direction, -direction;
    return distance / minimum_distance_ - 1.0;
  }

 private:
  double minimum_distance_;
  std::string name_;
};

// One obstacle of a kind chosen at run time (from a scenario file, say), so that problems can
// hold obstacles of mixed shapes in one list.
template <int V>
class ObstacleBarrier {
 public:
  static constexpr int dim = V;
  using Point = Eigen::Matrix<double, V, 1>;
  using Hessian = Eigen::Matrix<double, V, V>;
  using Shape = std::variant<SuperellipseBarrier<V>, DiskBarrier<V>>;

  // Implicit, so that either shape converts where an obstacle is expected.
  ObstacleBarrier(SuperellipseBarrier<V> shape) : shape_(std::move(shape)) {}
  ObstacleBarrier(DiskBarrier<V> shape) : shape_(std::move(shape)) {}

  const Shape& shape() const { return shape_; }
  const std::string& name() const {
    return std::visit([](const auto& b) -> const std::string& { return b.name(); }, shape_);
  }
  double value(const Point& x) const {
    return std::visit([&](const auto& b) { return b.value(x); }, shape_);
  }
  const Point& center() const {
    return std::visit([](const auto& b) -> const Point& { return b.center(); }, shape_);
  }
  // The same obstacle with lengths measured in units of length_unit (> 0); rescale() in place.
  ObstacleBarrier rescaled(double length_unit) const {
    ObstacleBarrier scaled = *this;
    scaled.rescale(length_unit);
    return scaled;
  }
  void rescale(double length_unit) {
    std::visit([&](auto& b) { b.rescale(length_unit); }, shape_);
  }
  double lipschitz_constant() const {
    return std::visit([](const auto& b) { return b.lipschitz_constant(); }, shape_);
  }
  double segment_minimiser(const Point& from, const Point& step) const {
    return std::visit([&](const auto& b) { return b.segment_minimiser(from, step); }, shape_);
  }
  double value(const Point& x, Point& gradient) const {
    return std::visit([&](const auto& b) { return b.value(x, gradient); }, shape_);
  }
  double value(const Point& x, Point& gradient, Hessian& hessian) const {
    return std::visit([&](const auto& b) { return b.value(x, gradient, hessian); }, shape_);
  }
  // value() at every column of points (see detail::evaluate_batch).
  void values(const detail::BatchPoints<V>& points, Eigen::Ref<Eigen::RowVectorXd> values,
              detail::BatchGradients<V> gradients, detail::BatchHessians<V> hessians) const {
    std::visit([&](const auto& b) { b.values(points, values, gradients, hessians); }, shape_);
  }

 private:
  Shape shape_;
};

namespace detail {

template <bool TakeMinimum, class... Barriers>
class ExtremumBarrier {
  static_assert(sizeof...(Barriers) >= 1, "compose at least one barrier");
  using First = std::tuple_element_t<0, std::tuple<Barriers...>>;

 public:
  static constexpr int dim = First::dim;
  static_assert(((Barriers::dim == dim) && ...), "composed barriers must share their argument size");
  using Point = Eigen::Matrix<double, dim, 1>;

  explicit ExtremumBarrier(Barriers... barriers) : barriers_(std::move(barriers)...) {
    name_ = TakeMinimum ? "min(" : "max(";
    std::apply([&](const auto&... b) { ((name_ += b.name() + ", "), ...); }, barriers_);
    name_.resize(name_.size() - 2);
    name_ += ")";
  }

  const std::string& name() const { return name_; }
  const std::tuple<Barriers...>& parts() const { return barriers_; }

  double value(const Point& x) const {
    double best = 0.0;
    bool first = true;
    std::apply([&](const auto&... b) { ((take(b.value(x), best, first)), ...); }, barriers_);
    return best;
  }

  // The gradient of the extreme part (a subgradient where parts tie).
  double value(const Point& x, Point& gradient) const {
    double best = 0.0;
    bool first = true;
    Point part_gradient;
    std::apply(
        [&](const auto&... b) {
          ((take(b.value(x, part_gradient), best, first) ? void(gradient = part_gradient) : void()), ...);
        },
        barriers_);
    return best;
  }

 private:
  static bool take(double candidate, double& best, bool& first) {
    const bool better = first || (TakeMinimum ? candidate < best : candidate > best);
    if (better) best = candidate;
    first = false;
    return better;
  }

  std::tuple<Barriers...> barriers_;
  std::string name_;
};

}  // namespace detail

// h = min_i h_i: safe only where every part is safe (the union of the obstacles).
template <class... Barriers>
using MinBarrier = detail::ExtremumBarrier<true, Barriers...>;
// h = max_i h_i: safe where any part is safe (the intersection of the obstacles).
template <class... Barriers>
using MaxBarrier = detail::ExtremumBarrier<false, Barriers...>;

template <class... Barriers>
MinBarrier<Barriers...> barrier_min(Barriers... barriers) {
  return MinBarrier<Barriers...>(std::move(barriers)...);
}

template <class... Barriers>
MaxBarrier<Barriers...> barrier_max(Barriers... barriers) {
  return MaxBarrier<Barriers...>(std::move(barriers)...);
}

// The discrete-time control barrier function condition of the SC-ETO paper,
//   h(f(x, u)) - (1 - gamma) h(x) >= 0,  0 < gamma <= 1,
// which keeps h >= 0 along the whole sequence once h(x_0) >= 0, and lets h decay towards its
// boundary no faster than the rate gamma.
class Dcbf {
 public:
  explicit Dcbf(double gamma) : gamma_(gamma) {
    if (!(std::isfinite(gamma) && gamma > 0.0 && gamma <= 1.0)) {
      detail::throw_invalid("Dcbf", "gamma must lie in (0, 1], got " + detail::format_number(gamma));
    }
  }

  double gamma() const { return gamma_; }

  // The margin from the barrier values at x_t and x_{t+1}.
  double margin(double h_now, double h_next) const { return h_next - (1.0 - gamma_) * h_now; }

  // The margin of a barrier over the position of a model's state, with its gradients in x and u.
  template <class Barrier, class Model>
  double margin(const Barrier& barrier, const Model& model, const typename Model::State& x,
                const typename Model::Control& u,
                Eigen::Matrix<double, Model::state_dim, 1>* gradient_x = nullptr,
                Eigen::Matrix<double, Model::control_dim, 1>* gradient_u = nullptr) const {
    static_assert(Barrier::dim == Model::position_dim, "the barrier must act on the model's position");
    constexpr int P = Model::position_dim;
    if (!gradient_x && !gradient_u) {
      return margin(barrier.value(x.template head<P>()), barrier.value(model.step(x, u).template head<P>()));
    }
    typename Model::StateJacobian A;
    typename Model::ControlJacobian B;
    const typename Model::State next = model.step(x, u, A, B);
    typename Barrier::Point grad_now, grad_next;
    const double h_now = barrier.value(x.template head<P>(), grad_now);
    const double h_next = barrier.value(next.template head<P>(), grad_next);
    // d/dx [h(p(f(x, u))) - (1 - gamma) h(p(x))] = A^T S^T dh(next) - (1 - gamma) S^T dh(now),
    // with S the selection of the position from the state.
    if (gradient_x) {
      *gradient_x = A.template topRows<P>().transpose() * grad_next;
      gradient_x->template head<P>() -= (1.0 - gamma_) * grad_now;
    }
    if (gradient_u) *gradient_u = B.template topRows<P>().transpose() * grad_next;
    return margin(h_now, h_next);
  }

  // The margin of a separation barrier between two robots of the same model, with its
  // gradients in each robot's state and control.
  template <class Model>
  double margin(const SeparationBarrier<Model::position_dim>& barrier, const Model& model,
                const typename Model::State& x_i, const typename Model::Control& u_i,
                const typename Model::State& x_j, const typename Model::Control& u_j,
                Eigen::Matrix<double, Model::state_dim, 1>* gradient_x_i = nullptr,
                Eigen::Matrix<double, Model::control_dim, 1>* gradient_u_i = nullptr,
                Eigen::Matrix<double, Model::state_dim, 1>* gradient_x_j = nullptr,
                Eigen::Matrix<double, Model::control_dim, 1>* gradient_u_j = nullptr) const {
    constexpr int P = Model::position_dim;
    using Stacked = typename SeparationBarrier<P>::Point;
    typename Model::StateJacobian A_i, A_j;
    typename Model::ControlJacobian B_i, B_j;
    const typename Model::State next_i = model.step(x_i, u_i, A_i, B_i);
    const typename Model::State next_j = model.step(x_j, u_j, A_j, B_j);
    Stacked now, next, grad_now, grad_next;
    now << x_i.template head<P>(), x_j.template head<P>();
    next << next_i.template head<P>(), next_j.template head<P>();
    const double h_now = barrier.value(now, grad_now);
    const double h_next = barrier.value(next, grad_next);
    const auto state_gradient = [&](const typename Model::StateJacobian& A, int offset) {
      Eigen::Matrix<double, Model::state_dim, 1> g = A.template topRows<P>().transpose() * grad_next.segment(offset, P);
      g.template head<P>() -= (1.0 - gamma_) * grad_now.segment(offset, P);
      return g;
    };
    if (gradient_x_i) *gradient_x_i = state_gradient(A_i, 0);
    if (gradient_x_j) *gradient_x_j = state_gradient(A_j, P);
    if (gradient_u_i) *gradient_u_i = B_i.template topRows<P>().transpose() * grad_next.template head<P>();
    if (gradient_u_j) *gradient_u_j = B_j.template topRows<P>().transpose() * grad_next.template tail<P>();
    return margin(h_now, h_next);
  }

 private:
  double gamma_;
};

}  // namespace sceto
