#pragma once

#include <array>
#include <cmath>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace sceto::detail {

// Nodes and weights of the n-point Gauss-Legendre rule on [-1, 1], by Newton's method on
// the Legendre polynomial P_n from Chebyshev initial guesses (exact for degree 2n - 1).
inline void gauss_legendre(int n, std::vector<double>& nodes, std::vector<double>& weights) {
  constexpr double pi = 3.141592653589793238462643383279502884;
  nodes.assign(n, 0.0);
  weights.assign(n, 0.0);
  for (int i = 0; i < (n + 1) / 2; ++i) {
    double x = std::cos(pi * (i + 0.75) / (n + 0.5));
    double derivative = 1.0;
    for (int iteration = 0; iteration < 100; ++iteration) {
      double p_prev = 1.0;
      double p = x;
      for (int k = 2; k <= n; ++k) {
        const double p_next = ((2.0 * k - 1.0) * x * p - (k - 1.0) * p_prev) / k;
        p_prev = p;
        p = p_next;
      }
      derivative = n * (x * p - p_prev) / (x * x - 1.0);
      const double step = p / derivative;
      x -= step;
      if (std::abs(step) < 1e-16) break;
    }
    nodes[i] = -x;
    nodes[n - 1 - i] = x;
    weights[i] = weights[n - 1 - i] = 2.0 / ((1.0 - x * x) * derivative * derivative);
  }
}

// Contracts a tensor T[i_0, ..., i_{V-1}] (axis 0 fastest in `tensor`) with one matrix per
// axis, factors[a](k, i_a), into R[k_0, ..., k_{V-1}] = sum_i T[i] prod_a factors[a](k_a, i_a)
// (axis 0 fastest in the result). One axis at a time, so the cost is sum_a K n^(V-a) K^a
// instead of K^V n^V. Each step multiplies along the leading axis and transposes, which
// moves the next axis to the front and appends the new wave number at the back.
template <int V>
Eigen::VectorXd contract_separable(const Eigen::VectorXd& tensor,
                                   const std::array<Eigen::MatrixXd, V>& factors) {
  Eigen::MatrixXd current = tensor;
  for (int a = 0; a < V; ++a) {
    const Eigen::Index rows = factors[a].cols();
    const Eigen::Index cols = current.size() / rows;
    const Eigen::Map<const Eigen::MatrixXd> view(current.data(), rows, cols);
    Eigen::MatrixXd next = (factors[a] * view).transpose();
    current = std::move(next);
  }
  return Eigen::Map<const Eigen::VectorXd>(current.data(), current.size());
}

}  // namespace sceto::detail
