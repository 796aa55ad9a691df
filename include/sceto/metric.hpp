#pragma once

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <sceto/basis.hpp>
#include <sceto/detail/trig.hpp>
#include <sceto/detail/validation.hpp>
#include <sceto/measure.hpp>
#include <sceto/workspace.hpp>

namespace sceto {

// The ergodic metric of a trajectory x_0..x_{T-1} (positions in metres, one per column):
//   c_k = (1/T) sum_t F_k(g(x_t)),   E = sum_k Lambda_k (c_k - phi_k)^2,
// with g the workspace's map to the unit box (Mathew & Mezic 2011; the SC-ETO paper, Sec. III).
//
// Two ways in. coefficients() and value() take one sample at a time and allocate nothing.
// evaluate() fills a Cache with per-axis tables of cos(k pi w) and its derivative for the
// whole trajectory, after which the value, gradient, and the Jacobian of c (applied or
// assembled, as a Gauss-Newton solver needs) are dense matrix products over those tables.
// A Cache allocates only when the horizon changes (Eigen keeps product scratch on the stack up
// to 128 KiB, which the tests confirm for up to 16 x 16 modes at T = 500 and 8^3 modes at
// T = 200); one Cache serves one thread.
//
// Several robots share one metric through the average of their coefficients. With equal
// horizons that average is the metric of all their samples side by side, so a joint
// trajectory is simply the robots' position matrices concatenated column-wise.
template <class Basis>
class ErgodicMetric {
 public:
  static constexpr int dim = Basis::dim;
  static constexpr int modes_per_axis = Basis::modes_per_axis;
  static constexpr int num_modes = Basis::num_modes;
  // Modes of all axes but the first: the columns of the tables' row-wise tensor product.
  static constexpr int trailing_modes = num_modes / modes_per_axis;

  using Point = Eigen::Matrix<double, dim, 1>;
  using Positions = Eigen::Matrix<double, dim, Eigen::Dynamic>;
  using Coefficients = typename Basis::Coefficients;
  // dc/dx with column dim * t + i for coordinate i of sample t (the layout of a Positions matrix).
  using CoefficientJacobian = Eigen::Matrix<double, num_modes, Eigen::Dynamic>;

  class Cache {
   public:
    explicit Cache(Eigen::Index samples = 0) { resize(samples); }

    Eigen::Index samples() const { return samples_; }
    // c_k, c_k - phi_k and E of the trajectory last passed to evaluate().
    const Coefficients& coefficients() const { return coefficients_; }
    const Coefficients& residual() const { return residual_; }
    double value() const { return value_; }

   private:
    friend class ErgodicMetric;
    // Fixed column counts let Eigen unroll the loops over modes.
    using AxisTable = Eigen::Matrix<double, Eigen::Dynamic, modes_per_axis>;
    using TrailingTable = Eigen::Matrix<double, Eigen::Dynamic, trailing_modes>;

    void resize(Eigen::Index samples) {
      samples_ = samples;
      evaluated_ = false;
      unit_.resize(samples);
      for (int a = 0; a < dim; ++a) {
        cosines_[a].resize(samples, modes_per_axis);
        derivatives_[a].resize(samples, modes_per_axis);
      }
      if constexpr (dim > 2) trailing_product_.resize(samples, trailing_modes);
      weighted_.resize(samples, trailing_modes);
      varied_.resize(dim > 2 ? samples : 0, trailing_modes);
      leading_.resize(samples, modes_per_axis);
      sample_sum_.resize(samples);
    }

    // The product over axes 1..V-1 of the cosine tables, row by row (a single column of ones
    // for V = 1, the axis-1 table itself for V = 2).
    const TrailingTable& trailing_product() const {
      if constexpr (dim == 2) {
        return cosines_[1];
      } else {
        return trailing_product_;
      }
    }

    Eigen::Index samples_ = 0;
    Eigen::VectorXd unit_;
    // cosines_[a](t, k) = cos(k pi w_a(t)); derivatives_[a](t, k) = its derivative in x_a(t).
    std::array<AxisTable, dim> cosines_, derivatives_;
    TrailingTable trailing_product_;
    // Scratch for products in the gradient and Jacobian.
    TrailingTable weighted_, varied_;
    AxisTable leading_;
    Eigen::VectorXd sample_sum_;
    Coefficients coefficients_ = Coefficients::Zero();
    Coefficients residual_ = Coefficients::Zero();
    double value_ = 0.0;
    bool evaluated_ = false;
  };

  ErgodicMetric(const Workspace<dim>& workspace, const TargetMeasure<Basis>& target)
      : workspace_(workspace), target_(target.coefficients()) {}

  const Basis& basis() const { return basis_; }
  const Workspace<dim>& workspace() const { return workspace_; }
  const Coefficients& target() const { return target_; }

  // c_k of a trajectory, one sample at a time.
  template <class Derived>
  Coefficients coefficients(const Eigen::MatrixBase<Derived>& positions) const {
    static_assert(Derived::RowsAtCompileTime == dim || Derived::RowsAtCompileTime == Eigen::Dynamic,
                  "positions need one row per workspace dimension");
    check_samples(positions.rows(), positions.cols(), "coefficients");
    check_finite(positions, "coefficients");
    Coefficients sum = Coefficients::Zero();
    typename Basis::AxisValues cosines;
    Coefficients product;
    for (Eigen::Index t = 0; t < positions.cols(); ++t) {
      Basis::axis_values(workspace_.to_unit(positions.col(t)), cosines);
      Basis::separable_product(cosines, product);
      sum += product;
    }
    return sum.cwiseProduct(basis_.inverse_normalizers()) / static_cast<double>(positions.cols());
  }

  // The joint coefficients of several robots: the average of their own c_k.
  Coefficients coefficients(const std::vector<Positions>& robots) const {
    if (robots.empty()) detail::throw_invalid("ErgodicMetric::coefficients", "no robots given");
    Coefficients sum = Coefficients::Zero();
    for (const auto& robot : robots) sum += coefficients(robot);
    return sum / static_cast<double>(robots.size());
  }

  // E for given coefficients.
  double value(const Coefficients& coefficients) const {
    return (basis_.weights().array() * (coefficients - target_).array().square()).sum();
  }

  template <class Derived>
  double value(const Eigen::MatrixBase<Derived>& positions) const {
    return value(coefficients(positions));
  }

  // Tables, c_k, the residual and E of a trajectory; returns E.
  template <class Derived>
  double evaluate(const Eigen::MatrixBase<Derived>& positions, Cache& cache) const {
    check_samples(positions.rows(), positions.cols(), "evaluate");
    check_finite(positions, "evaluate");
    return evaluate_checked(positions, cache);
  }

  // dE/dx_t for every sample of the trajectory last evaluated in the cache: J^T (2 Lambda r).
  template <class Derived>
  void gradient(Cache& cache, const Eigen::MatrixBase<Derived>& out) const {
    const Coefficients weighted_residual = 2.0 * basis_.weights().cwiseProduct(cache.residual_);
    apply_jacobian_transpose(cache, weighted_residual, out);
  }

  template <class PositionsDerived, class GradientDerived>
  double value_and_gradient(const Eigen::MatrixBase<PositionsDerived>& positions, Cache& cache,
                            const Eigen::MatrixBase<GradientDerived>& gradient_out) const {
    const double value = evaluate(positions, cache);
    gradient(cache, gradient_out);
    return value;
  }

  // out = J^T y, with J = dc/dx of the cached trajectory.
  template <class Derived>
  void apply_jacobian_transpose(Cache& cache, const Coefficients& y, const Eigen::MatrixBase<Derived>& out) const {
    check_cache(cache, out.rows(), dim, out.cols(), cache.samples(), "apply_jacobian_transpose");
    apply_jacobian_transpose_checked(cache, y, const_cast<Eigen::MatrixBase<Derived>&>(out).derived());
  }

  // out = J v for a direction v laid out like the positions.
  template <class Derived>
  void apply_jacobian(Cache& cache, const Eigen::MatrixBase<Derived>& direction, Coefficients& out) const {
    check_cache(cache, direction.rows(), dim, direction.cols(), cache.samples(), "apply_jacobian");
    apply_jacobian_checked(cache, direction, out);
  }

  // Second derivatives: column t of out (dim * dim rows, column-major dim x dim) receives
  // sum_k y_k d^2 c_k / dx_t^2. Each c_k is a mean over samples, so its Hessian is block
  // diagonal; with y = 2 Lambda r this is the part of the Hessian of E that Gauss-Newton drops.
  // Every entry is a contraction of the tables like the gradient's, one matrix product each.
  template <class Derived>
  void add_sample_hessians(Cache& cache, const Coefficients& y, const Eigen::MatrixBase<Derived>& out) const {
    check_cache(cache, out.rows(), dim * dim, out.cols(), cache.samples(), "add_sample_hessians");
    auto& hessians = const_cast<Eigen::MatrixBase<Derived>&>(out).derived();
    constexpr double pi = 3.141592653589793238462643383279502884;
    const Coefficients scaled = scaled_by_normalizers(cache, y);
    Coefficients curved;
    for (int a = 0; a < dim; ++a) {
      // d^2/dx_a^2 cos(k pi w_a) = -(k pi / L_a)^2 cos(k pi w_a): the cosine tables serve, with
      // each weight scaled by its mode's factor on axis a.
      int stride = 1;
      for (int i = 0; i < a; ++i) stride *= modes_per_axis;
      for (int m = 0; m < num_modes; ++m) {
        const double rate = ((m / stride) % modes_per_axis) * pi * workspace_.inverse_extent()[a];
        curved[m] = -rate * rate * scaled[m];
      }
      hessians.row(a + dim * a) += contract_tables(cache, curved, -1, -1).transpose();
      for (int b = a + 1; b < dim; ++b) {
        const Eigen::VectorXd& mixed = contract_tables(cache, scaled, a, b);
        hessians.row(a + dim * b) += mixed.transpose();
        hessians.row(b + dim * a) += mixed.transpose();
      }
    }
  }

  // J = dc/dx assembled (num_modes x dim T), for solvers that form J^T Lambda J themselves.
  template <class Derived>
  void coefficient_jacobian(Cache& cache, const Eigen::MatrixBase<Derived>& jacobian) const {
    check_cache(cache, jacobian.rows(), num_modes, jacobian.cols(), dim * cache.samples(), "coefficient_jacobian");
    coefficient_jacobian_checked(cache, const_cast<Eigen::MatrixBase<Derived>&>(jacobian).derived());
  }

 private:
  double evaluate_checked(const Eigen::Ref<const Positions>& positions, Cache& cache) const {
    const Eigen::Index samples = positions.cols();
    if (cache.samples() != samples) cache.resize(samples);
    constexpr double pi = 3.141592653589793238462643383279502884;
    for (int a = 0; a < dim; ++a) {
      cache.unit_ = (positions.row(a).transpose().array() - workspace_.lower()[a]) *
                    workspace_.inverse_extent()[a];
      auto& cosines = cache.cosines_[a];
      auto& derivatives = cache.derivatives_[a];
      cosines.col(0).setOnes();
      derivatives.col(0).setZero();
      if constexpr (modes_per_axis > 1) {
        detail::sincos_pi(cache.unit_.data(), cosines.col(1).data(), derivatives.col(1).data(), samples);
        // Chebyshev recurrence down the columns: cos((k+1)x) = 2 cos(x) cos(kx) - cos((k-1)x).
        // The derivative table D_k = s_k sin(k pi w) with s_k = -k pi / L_a follows the same
        // recurrence for sin rescaled by s_{k+1} / s_k = (k+1) / k, so no separate scaling pass
        // is needed; sin(0) = 0 drops the second term for k = 1.
        const auto cos_1 = cosines.col(1);
        derivatives.col(1) *= -pi * workspace_.inverse_extent()[a];
        for (int k = 1; k + 1 < modes_per_axis; ++k) {
          cosines.col(k + 1) = 2.0 * cos_1.cwiseProduct(cosines.col(k)) - cosines.col(k - 1);
          if (k == 1) {
            derivatives.col(2) = 4.0 * cos_1.cwiseProduct(derivatives.col(1));
          } else {
            derivatives.col(k + 1) = (2.0 * (k + 1) / k) * cos_1.cwiseProduct(derivatives.col(k)) -
                                     (static_cast<double>(k + 1) / (k - 1)) * derivatives.col(k - 1);
          }
        }
      }
    }
    if constexpr (dim == 1) {
      cache.coefficients_ = cache.cosines_[0].colwise().sum().transpose();
    } else {
      if constexpr (dim > 2) build_trailing_product(cache, cache.trailing_product_, -1);
      Eigen::Map<Eigen::Matrix<double, modes_per_axis, trailing_modes>> raw(cache.coefficients_.data());
      raw.noalias() = cache.cosines_[0].transpose() * cache.trailing_product();
    }
    cache.coefficients_.array() *= basis_.inverse_normalizers().array() / static_cast<double>(samples);
    cache.residual_ = cache.coefficients_ - target_;
    cache.value_ = (basis_.weights().array() * cache.residual_.array().square()).sum();
    cache.evaluated_ = true;
    return cache.value_;
  }

  void apply_jacobian_transpose_checked(Cache& cache, const Coefficients& y, Eigen::Ref<Positions> out) const {
    const Coefficients scaled = scaled_by_normalizers(cache, y);
    const Eigen::Map<const Eigen::Matrix<double, modes_per_axis, trailing_modes>> weights(scaled.data());
    if constexpr (dim == 1) {
      // Through a contiguous buffer: a product into a strided row would need a temporary.
      cache.sample_sum_.noalias() = cache.derivatives_[0] * weights;
      out.row(0) = cache.sample_sum_.transpose();
    } else {
      // Axis 0: rowsum(D_0 .* (P W^T)).
      cache.leading_.noalias() = cache.trailing_product() * weights.transpose();
      out.row(0) = row_dots(cache.derivatives_[0], cache.leading_, cache.sample_sum_).transpose();
      // Axes a >= 1: rowsum((C_0 W) .* dP/dx_a).
      cache.weighted_.noalias() = cache.cosines_[0] * weights;
      for (int a = 1; a < dim; ++a) {
        out.row(a) = row_dots(cache.weighted_, varied_product(cache, a), cache.sample_sum_).transpose();
      }
    }
  }

  void apply_jacobian_checked(Cache& cache, const Eigen::Ref<const Positions>& direction, Coefficients& out) const {
    Eigen::Map<Eigen::Matrix<double, modes_per_axis, trailing_modes>> raw(out.data());
    if constexpr (dim == 1) {
      cache.sample_sum_ = direction.row(0).transpose();
      raw.noalias() = cache.derivatives_[0].transpose() * cache.sample_sum_;
    } else {
      // D_0^T diag(v_0) P + sum_{a >= 1} C_0^T diag(v_a) dP/dx_a.
      cache.leading_ = direction.row(0).transpose().asDiagonal() * cache.derivatives_[0];
      raw.noalias() = cache.leading_.transpose() * cache.trailing_product();
      for (int a = 1; a < dim; ++a) {
        cache.leading_ = direction.row(a).transpose().asDiagonal() * cache.cosines_[0];
        raw.noalias() += cache.leading_.transpose() * varied_product(cache, a);
      }
    }
    out = scaled_by_normalizers(cache, out);
  }

  void coefficient_jacobian_checked(Cache& cache, Eigen::Ref<CoefficientJacobian> jacobian) const {
    const Eigen::Index samples = cache.samples();
    const Coefficients scale = basis_.inverse_normalizers() / static_cast<double>(samples);
    if constexpr (dim == 1) {
      jacobian = scale.asDiagonal() * cache.derivatives_[0].transpose();
    } else {
      // Column (t, a) is the outer product of sample t's leading row (axis 0) and trailing row
      // (axes 1..V-1), with the derivative table on axis a, scaled mode by mode as it is
      // written: the Jacobian is the largest array a solver step builds, and one pass over it
      // is cheaper than two.
      const Eigen::Map<const Eigen::Matrix<double, modes_per_axis, trailing_modes>> mode_scale(scale.data());
      for (int a = 0; a < dim; ++a) {
        const auto& leading = a == 0 ? cache.derivatives_[0] : cache.cosines_[0];
        const auto& trailing = a == 0 ? cache.trailing_product() : varied_product(cache, a);
        for (Eigen::Index t = 0; t < samples; ++t) {
          Eigen::Map<Eigen::Matrix<double, modes_per_axis, trailing_modes>> column(
              jacobian.col(dim * t + a).data());
          for (int j = 0; j < trailing_modes; ++j) {
            column.col(j) = mode_scale.col(j).cwiseProduct(leading.row(t).transpose()) * trailing(t, j);
          }
        }
      }
    }
  }

  using AxisTable = typename Cache::AxisTable;
  using TrailingTable = typename Cache::TrailingTable;

  // The dot products of matching rows, sum_j a(t, j) b(t, j), accumulated column by column
  // so that the loops run down contiguous memory.
  template <class A, class B>
  static const Eigen::VectorXd& row_dots(const A& a, const B& b, Eigen::VectorXd& sum) {
    sum = a.col(0).cwiseProduct(b.col(0));
    for (Eigen::Index j = 1; j < a.cols(); ++j) sum += a.col(j).cwiseProduct(b.col(j));
    return sum;
  }

  // sum_k w_k prod_i table_i(t, k_i) for every sample t, table_i the derivative table on the
  // axes a and b (-1 for none) and the cosine table on the others; returned in sample_sum_.
  const Eigen::VectorXd& contract_tables(Cache& cache, const Coefficients& w, int a, int b) const {
    const auto derived_on = [&](int i) { return i == a || i == b; };
    if constexpr (dim == 1) {
      cache.sample_sum_.noalias() = (derived_on(0) ? cache.derivatives_[0] : cache.cosines_[0]) * w;
      return cache.sample_sum_;
    } else {
      const Eigen::Map<const Eigen::Matrix<double, modes_per_axis, trailing_modes>> weights(w.data());
      const TrailingTable* trailing = &cache.trailing_product();
      if constexpr (dim == 2) {
        if (derived_on(1)) trailing = &cache.derivatives_[1];
      } else {
        if (a > 0 || b > 0) {
          build_trailing_product(cache, cache.varied_, a > 0 ? a : -1, b > 0 ? b : -1);
          trailing = &cache.varied_;
        }
      }
      cache.leading_.noalias() = *trailing * weights.transpose();
      return row_dots(derived_on(0) ? cache.derivatives_[0] : cache.cosines_[0], cache.leading_, cache.sample_sum_);
    }
  }

  void check_samples(Eigen::Index rows, Eigen::Index cols, const char* where) const {
    if (rows != dim) {
      detail::throw_invalid(std::string("ErgodicMetric::") + where,
                            "positions have " + std::to_string(rows) + " rows, expected " +
                                std::to_string(dim));
    }
    if (cols < 1) detail::throw_invalid(std::string("ErgodicMetric::") + where, "the trajectory is empty");
  }

  template <class Derived>
  static void check_finite(const Eigen::MatrixBase<Derived>& positions, const char* where) {
    if (positions.allFinite()) return;
    for (Eigen::Index t = 0; t < positions.cols(); ++t) {
      for (Eigen::Index i = 0; i < positions.rows(); ++i) {
        if (!std::isfinite(positions(i, t))) {
          detail::throw_invalid(std::string("ErgodicMetric::") + where,
                                "positions(" + std::to_string(i) + ", " + std::to_string(t) +
                                    ") must be finite, got " + detail::format_number(positions(i, t)));
        }
      }
    }
  }

  // An argument of the cached operations must match the trajectory the cache last evaluated.
  static void check_cache(const Cache& cache, Eigen::Index rows, Eigen::Index expected_rows, Eigen::Index cols,
                          Eigen::Index expected_cols, const char* where) {
    if (!cache.evaluated_) {
      detail::throw_invalid(std::string("ErgodicMetric::") + where,
                            "the cache holds no trajectory; call evaluate() first");
    }
    if (rows != expected_rows || cols != expected_cols) {
      detail::throw_invalid(std::string("ErgodicMetric::") + where, "size " + std::to_string(rows) + " x " + std::to_string(cols) +
                                      " does not match the cached trajectory (" + std::to_string(expected_rows) +
                                      " x " + std::to_string(expected_cols) + ")");
    }
  }

  Coefficients scaled_by_normalizers(const Cache& cache, const Coefficients& y) const {
    return y.cwiseProduct(basis_.inverse_normalizers()) / static_cast<double>(cache.samples());
  }

  // Row-wise tensor product of the tables of axes 1..V-1, taking the derivative table on the
  // axes given (-1 for none): column k_1 + K k_2 + ... holds prod_a table_a(t, k_a).
  static void build_trailing_product(const Cache& cache, TrailingTable& product, int derivative_axis,
                                     int other_derivative_axis = -1) {
    const auto table = [&](int a) -> const AxisTable& {
      return a == derivative_axis || a == other_derivative_axis ? cache.derivatives_[a] : cache.cosines_[a];
    };
    product.leftCols(modes_per_axis) = table(1);
    Eigen::Index filled = modes_per_axis;
    for (int a = 2; a < dim; ++a) {
      // Highest block first, so the lower blocks still hold the previous axes when read.
      for (int k = modes_per_axis - 1; k >= 0; --k) {
        product.middleCols(k * filled, filled) =
            table(a).col(k).asDiagonal() * product.leftCols(filled);
      }
      filled *= modes_per_axis;
    }
  }

  // dP/dx_a: the trailing product with axis a's derivative table.
  static const TrailingTable& varied_product(Cache& cache, int a) {
    if constexpr (dim == 2) {
      return cache.derivatives_[1];
    } else {
      build_trailing_product(cache, cache.varied_, a);
      return cache.varied_;
    }
  }

  Basis basis_;
  Workspace<dim> workspace_;
  Coefficients target_;
};

}  // namespace sceto
