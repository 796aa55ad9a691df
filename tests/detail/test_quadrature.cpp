#include <array>
#include <cmath>
#include <vector>

#include <catch2/catch.hpp>

#include <sceto/detail/quadrature.hpp>

TEST_CASE("Gauss-Legendre with n nodes integrates degree 2n - 1 exactly") {
  for (int n : {1, 2, 5, 8, 13}) {
    std::vector<double> nodes, weights;
    sceto::detail::gauss_legendre(n, nodes, weights);
    REQUIRE(static_cast<int>(nodes.size()) == n);
    for (int i = 0; i + 1 < n; ++i) CHECK(nodes[i] < nodes[i + 1]);
    for (int degree = 0; degree <= 2 * n - 1; ++degree) {
      double sum = 0.0;
      for (int i = 0; i < n; ++i) sum += weights[i] * std::pow(nodes[i], degree);
      const double exact = degree % 2 ? 0.0 : 2.0 / (degree + 1);
      CHECK(sum == Approx(exact).margin(1e-14));
    }
    // ... and no more: degree 2n is not exact.
    double sum = 0.0;
    for (int i = 0; i < n; ++i) sum += weights[i] * std::pow(nodes[i], 2 * n);
    CHECK(std::abs(sum - 2.0 / (2 * n + 1)) > 1e-12);
  }
}

TEST_CASE("separable contraction equals the brute-force sum") {
  const std::array<int, 3> n{4, 3, 5};
  const int modes = 2;
  Eigen::VectorXd tensor = Eigen::VectorXd::Random(n[0] * n[1] * n[2]);
  std::array<Eigen::MatrixXd, 3> factors;
  for (int a = 0; a < 3; ++a) factors[a] = Eigen::MatrixXd::Random(modes, n[a]);
  const Eigen::VectorXd result = sceto::detail::contract_separable<3>(tensor, factors);
  REQUIRE(result.size() == modes * modes * modes);
  for (int k0 = 0; k0 < modes; ++k0) {
    for (int k1 = 0; k1 < modes; ++k1) {
      for (int k2 = 0; k2 < modes; ++k2) {
        double sum = 0.0;
        for (int i0 = 0; i0 < n[0]; ++i0) {
          for (int i1 = 0; i1 < n[1]; ++i1) {
            for (int i2 = 0; i2 < n[2]; ++i2) {
              sum += tensor[i0 + n[0] * (i1 + n[1] * i2)] * factors[0](k0, i0) * factors[1](k1, i1) * factors[2](k2, i2);
            }
          }
        }
        CHECK(result[k0 + modes * (k1 + modes * k2)] == Approx(sum).margin(1e-13));
      }
    }
  }
}
