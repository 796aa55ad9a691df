#include <cmath>
#include <random>

#include <catch2/catch.hpp>

#include <sceto/basis.hpp>

#include "finite_difference.hpp"

namespace {
constexpr double pi = 3.141592653589793238462643383279502884;
}

TEST_CASE("mode numbering: K^V modes, axis 0 fastest, index inverts wave_numbers") {
  using Basis = sceto::CosineBasis<3, 4>;
  STATIC_REQUIRE(Basis::num_modes == 64);
  STATIC_REQUIRE(sceto::CosineBasis<2, 8>::num_modes == 64);
  STATIC_REQUIRE(sceto::CosineBasis<2, 16>::num_modes == 256);
  CHECK(Basis::wave_numbers(1) == std::array<int, 3>{1, 0, 0});
  CHECK(Basis::wave_numbers(4) == std::array<int, 3>{0, 1, 0});
  CHECK(Basis::wave_numbers(16 * 3 + 4 * 2 + 1) == std::array<int, 3>{1, 2, 3});
  for (int m = 0; m < Basis::num_modes; ++m) CHECK(Basis::index(Basis::wave_numbers(m)) == m);
}

TEST_CASE("h_k and Lambda_k follow the paper's definitions") {
  const sceto::CosineBasis<2, 8> basis;
  using B2 = sceto::CosineBasis<2, 8>;
  const int origin = B2::index({0, 0});
  const int axis = B2::index({3, 0});
  const int mixed = B2::index({2, 5});
  CHECK(basis.normalizers()[origin] == 1.0);
  CHECK(basis.normalizers()[axis] == Approx(std::sqrt(0.5)).epsilon(1e-15));
  CHECK(basis.normalizers()[mixed] == Approx(0.5).epsilon(1e-15));
  // Lambda_k = (1 + ||k||^2)^(-(V+1)/2).
  CHECK(basis.weights()[origin] == 1.0);
  CHECK(basis.weights()[axis] == Approx(std::pow(10.0, -1.5)).epsilon(1e-14));
  CHECK(basis.weights()[mixed] == Approx(std::pow(30.0, -1.5)).epsilon(1e-14));
  const sceto::CosineBasis<3, 4> basis3;
  using B3 = sceto::CosineBasis<3, 4>;
  CHECK(basis3.weights()[B3::index({1, 2, 3})] == Approx(1.0 / (15.0 * 15.0)).epsilon(1e-14));
  CHECK(basis3.normalizers()[B3::index({1, 2, 3})] == Approx(std::sqrt(0.125)).epsilon(1e-15));
  CHECK(basis3.normalizers()[B3::index({0, 2, 0})] == Approx(std::sqrt(0.5)).epsilon(1e-15));
}

TEMPLATE_TEST_CASE("F_k matches a direct product of cosines", "", (sceto::CosineBasis<1, 6>),
                   (sceto::CosineBasis<2, 8>), (sceto::CosineBasis<3, 5>)) {
  using Basis = TestType;
  const Basis basis;
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    // Include points outside the unit box: a solver may visit them.
    const typename Basis::Point w = sceto_test::random_vector(rng, Basis::dim, -0.5, 1.5);
    typename Basis::Coefficients values;
    basis.evaluate(w, values);
    for (int m = 0; m < Basis::num_modes; ++m) {
      const auto k = Basis::wave_numbers(m);
      double product = 1.0, h_squared = 1.0;
      for (int i = 0; i < Basis::dim; ++i) {
        product *= std::cos(k[i] * pi * w[i]);
        if (k[i] > 0) h_squared *= 0.5;
      }
      CHECK(values[m] == Approx(product / std::sqrt(h_squared)).margin(1e-12));
    }
  }
}

TEMPLATE_TEST_CASE("dF_k/dw matches central finite differences", "", (sceto::CosineBasis<1, 6>),
                   (sceto::CosineBasis<2, 8>), (sceto::CosineBasis<3, 5>)) {
  using Basis = TestType;
  const Basis basis;
  std::mt19937 rng(11);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd w = sceto_test::random_vector(rng, Basis::dim, 0.0, 1.0);
    typename Basis::Coefficients values, same_values;
    typename Basis::Gradients gradients;
    basis.evaluate(w, values, gradients);
    basis.evaluate(w, same_values);
    CHECK((values - same_values).cwiseAbs().maxCoeff() == 0.0);
    const Eigen::MatrixXd numeric = sceto_test::numeric_jacobian(
        [&](const Eigen::VectorXd& p) {
          typename Basis::Coefficients f;
          basis.evaluate(p, f);
          return Eigen::VectorXd(f);
        },
        w);
    CHECK(sceto_test::relative_error(Eigen::MatrixXd(gradients), numeric) <= 1e-6);
  }
}

TEST_CASE("the F_k are orthonormal on the unit box") {
  // The midpoint rule on N cells integrates products of cos(k pi w) with k < N exactly.
  using Basis = sceto::CosineBasis<2, 6>;
  const Basis basis;
  const int n = 16;
  Eigen::MatrixXd gram = Eigen::MatrixXd::Zero(Basis::num_modes, Basis::num_modes);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      Basis::Coefficients f;
      basis.evaluate(Basis::Point((i + 0.5) / n, (j + 0.5) / n), f);
      gram += f * f.transpose() / (n * n);
    }
  }
  CHECK((gram - Eigen::MatrixXd::Identity(Basis::num_modes, Basis::num_modes)).cwiseAbs().maxCoeff() < 1e-12);
}
