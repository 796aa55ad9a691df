#pragma once

#include <array>
#include <cmath>

#include <Eigen/Core>

#include <sceto/detail/trig.hpp>

namespace sceto {

namespace detail {

constexpr int integer_power(int base, int exponent) {
  int result = 1;
  for (int i = 0; i < exponent; ++i) result *= base;
  return result;
}

}  // namespace detail

// Cosine Fourier basis on the unit box [0, 1]^V with K wave numbers 0..K-1 per axis:
//   F_k(w) = prod_i cos(k_i pi w_i) / h_k,   h_k = sqrt(prod_i (k_i > 0 ? 1/2 : 1)),
// so that every F_k has unit L2 norm on the box (Mathew & Mezic 2011; the SC-ETO paper).
// Modes are numbered with axis 0 varying fastest: m = k_0 + K k_1 + K^2 k_2 + ...
template <int V, int K>
class CosineBasis {
  static_assert(V >= 1, "the workspace needs at least one dimension");
  static_assert(K >= 1, "the basis needs at least one wave number per axis");

 public:
  static constexpr int dim = V;
  static constexpr int modes_per_axis = K;
  static constexpr int num_modes = detail::integer_power(K, V);
  // Fixed-size Eigen objects live on the stack, which Eigen limits to 128 KiB each.
  static_assert(num_modes * V <= 16384, "K^V modes times V beyond 16384 do not fit fixed-size gradients");

  using Point = Eigen::Matrix<double, V, 1>;
  using WaveNumbers = std::array<int, V>;
  using Coefficients = Eigen::Matrix<double, num_modes, 1>;
  using Gradients = Eigen::Matrix<double, num_modes, V>;
  // cos(k pi w_i) for k = 0..K-1 on every axis i.
  using AxisValues = Eigen::Matrix<double, K, V>;

  CosineBasis() {
    for (int m = 0; m < num_modes; ++m) {
      const WaveNumbers k = wave_numbers(m);
      double h_squared = 1.0;
      double k_norm_squared = 0.0;
      for (int i = 0; i < V; ++i) {
        if (k[i] > 0) h_squared *= 0.5;
        k_norm_squared += static_cast<double>(k[i]) * k[i];
      }
      normalizers_[m] = std::sqrt(h_squared);
      inverse_normalizers_[m] = 1.0 / normalizers_[m];
      // Lambda_k = (1 + ||k||^2)^(-(V + 1) / 2): a Sobolev norm of negative order.
      weights_[m] = std::pow(1.0 + k_norm_squared, -0.5 * (V + 1));
    }
  }

  // Wave numbers (k_0, ..., k_{V-1}) of mode m.
  static constexpr WaveNumbers wave_numbers(int m) {
    WaveNumbers k{};
    for (int i = 0; i < V; ++i) {
      k[i] = m % K;
      m /= K;
    }
    return k;
  }

  // Flat index of the mode with wave numbers k.
  static constexpr int index(const WaveNumbers& k) {
    int m = 0;
    for (int i = V - 1; i >= 0; --i) m = m * K + k[i];
    return m;
  }

  // h_k for every mode.
  const Coefficients& normalizers() const { return normalizers_; }
  // 1 / h_k for every mode.
  const Coefficients& inverse_normalizers() const { return inverse_normalizers_; }
  // Lambda_k for every mode.
  const Coefficients& weights() const { return weights_; }

  // cos(k pi w_i) and d/dw_i cos(k pi w_i) = -k pi sin(k pi w_i) for every k and axis, by the
  // Chebyshev recurrences cos((k+1)a) = 2 cos(a) cos(ka) - cos((k-1)a) and the same for sin:
  // one cos and one sin per axis.
  static void axis_values(const Point& w, AxisValues& cosines, AxisValues* derivatives = nullptr) {
    constexpr double pi = 3.141592653589793238462643383279502884;
    for (int i = 0; i < V; ++i) {
      double cos_1 = 0.0;
      double sin_1 = 0.0;
      detail::sincos_pi(w[i], cos_1, sin_1);
      double cos_prev = 1.0, sin_prev = 0.0;
      double cos_k = cos_1, sin_k = sin_1;
      cosines(0, i) = 1.0;
      if (derivatives) (*derivatives)(0, i) = 0.0;
      for (int k = 1; k < K; ++k) {
        cosines(k, i) = cos_k;
        if (derivatives) (*derivatives)(k, i) = -k * pi * sin_k;
        const double cos_next = 2.0 * cos_1 * cos_k - cos_prev;
        const double sin_next = 2.0 * cos_1 * sin_k - sin_prev;
        cos_prev = cos_k;
        sin_prev = sin_k;
        cos_k = cos_next;
        sin_k = sin_next;
      }
    }
  }

  // F_k(w) for every mode.
  void evaluate(const Point& w, Coefficients& values) const {
    AxisValues cosines;
    axis_values(w, cosines);
    separable_product(cosines, values);
    values.array() *= inverse_normalizers_.array();
  }

  // F_k(w) and its gradient dF_k/dw (row m) for every mode.
  void evaluate(const Point& w, Coefficients& values, Gradients& gradients) const {
    AxisValues cosines;
    AxisValues derivatives;
    axis_values(w, cosines, &derivatives);
    separable_product(cosines, values);
    for (int i = 0; i < V; ++i) {
      AxisValues factors = cosines;
      factors.col(i) = derivatives.col(i);
      Coefficients column;
      separable_product(factors, column);
      gradients.col(i) = column.cwiseProduct(inverse_normalizers_);
    }
    values.array() *= inverse_normalizers_.array();
  }

  // product[m] = prod_i factors(k_i(m), i): the tensor product of the per-axis columns,
  // built axis by axis so that it costs one multiplication per mode and axis.
  static void separable_product(const AxisValues& factors, Coefficients& product) {
    product.template head<K>() = factors.col(0);
    int filled = K;
    for (int i = 1; i < V; ++i) {
      // Fill from the highest block down so that the lower blocks still hold the previous
      // axes' products when they are read.
      for (int k = K - 1; k >= 0; --k) {
        product.segment(k * filled, filled) = product.head(filled) * factors(k, i);
      }
      filled *= K;
    }
  }

 private:
  Coefficients normalizers_;
  Coefficients inverse_normalizers_;
  Coefficients weights_;
};

}  // namespace sceto
