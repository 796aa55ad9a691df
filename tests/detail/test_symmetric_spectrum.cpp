#include <random>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <catch2/catch.hpp>

#include <sceto/detail/symmetric_spectrum.hpp>

namespace {

// The reference: clip the spectrum of Eigen's eigensolver.
template <int P>
Eigen::Matrix<double, P, P> clipped_spectrum(const Eigen::Matrix<double, P, P>& symmetric) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, P, P>> spectrum(symmetric);
  return spectrum.eigenvectors() * spectrum.eigenvalues().cwiseMax(0.0).asDiagonal() *
         spectrum.eigenvectors().transpose();
}

template <int P>
Eigen::Matrix<double, P, P> random_symmetric(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  Eigen::Matrix<double, P, P> a;
  for (int i = 0; i < P; ++i) {
    for (int j = 0; j < P; ++j) a(i, j) = u(rng);
  }
  return 0.5 * (a + a.transpose());
}

}  // namespace

TEST_CASE("2 x 2 projection agrees with the clipped eigen-decomposition") {
  std::mt19937 rng(7);
  int indefinite = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Eigen::Matrix2d a = random_symmetric<2>(rng);
    const Eigen::Matrix2d projected = sceto::detail::psd_projection<2>(a);
    CHECK((projected - clipped_spectrum<2>(a)).cwiseAbs().maxCoeff() < 1e-12);
    CHECK((projected - projected.transpose()).cwiseAbs().maxCoeff() < 1e-14);
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> spectrum(a);
    if (spectrum.eigenvalues()[0] < 0.0 && spectrum.eigenvalues()[1] > 0.0) ++indefinite;
  }
  // The random matrices cover the indefinite case, the only one with arithmetic in it.
  CHECK(indefinite > 500);
}

TEST_CASE("2 x 2 projection keeps definite and zeroes negative definite matrices") {
  Eigen::Matrix2d positive;
  positive << 2.0, 0.5, 0.5, 1.0;
  CHECK(sceto::detail::psd_projection<2>(positive) == positive);
  CHECK(sceto::detail::psd_projection<2>(Eigen::Matrix2d(-positive)) == Eigen::Matrix2d::Zero());
  CHECK(sceto::detail::psd_projection<2>(Eigen::Matrix2d::Zero()) == Eigen::Matrix2d::Zero());
  // A repeated eigenvalue of either sign.
  CHECK(sceto::detail::psd_projection<2>(Eigen::Matrix2d(3.0 * Eigen::Matrix2d::Identity())) ==
        Eigen::Matrix2d(3.0 * Eigen::Matrix2d::Identity()));
  CHECK(sceto::detail::psd_projection<2>(Eigen::Matrix2d(-3.0 * Eigen::Matrix2d::Identity())) ==
        Eigen::Matrix2d::Zero());
  // diag(4, -1) rotated keeps 4 along the first eigenvector.
  Eigen::Matrix2d rotation;
  rotation << 0.6, -0.8, 0.8, 0.6;
  const Eigen::Matrix2d a = rotation * Eigen::Vector2d(4.0, -1.0).asDiagonal() * rotation.transpose();
  const Eigen::Matrix2d expected = 4.0 * rotation.col(0) * rotation.col(0).transpose();
  CHECK((sceto::detail::psd_projection<2>(a) - expected).cwiseAbs().maxCoeff() < 1e-14);
}

TEST_CASE("2 x 2 spectrum holds at scales where squares overflow or underflow") {
  // diag(4, -1) rotated, scaled far beyond 1e154 (whose square overflows) and far below
  // 1e-162 (whose square underflows), and at ordinary sizes between.
  Eigen::Matrix2d rotation;
  rotation << 0.6, -0.8, 0.8, 0.6;
  const Eigen::Matrix2d unit = rotation * Eigen::Vector2d(4.0, -1.0).asDiagonal() * rotation.transpose();
  for (const double scale : {1e-300, 1e-200, 1e-155, 1e-3, 1.0, 1e3, 1e155, 1e200, 1e300}) {
    const Eigen::Matrix2d a = scale * unit;
    CHECK(sceto::detail::smallest_eigenvalue<2>(a) / scale == Approx(-1.0).epsilon(1e-14));
    const Eigen::Matrix2d expected = 4.0 * rotation.col(0) * rotation.col(0).transpose();
    CHECK((sceto::detail::psd_projection<2>(a) / scale - expected).cwiseAbs().maxCoeff() < 1e-14);
  }
}

TEST_CASE("3 x 3 projection clips the spectrum") {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Matrix3d a = random_symmetric<3>(rng);
    const Eigen::Matrix3d projected = sceto::detail::psd_projection<3>(a);
    CHECK((projected - clipped_spectrum<3>(a)).cwiseAbs().maxCoeff() < 1e-12);
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> spectrum(projected);
    CHECK(spectrum.eigenvalues().minCoeff() > -1e-12);
    // The reference above shares this size's code path, so also check what characterises the
    // nearest PSD matrix independently: A = P - N with P, N positive semidefinite and P N = 0.
    const Eigen::Matrix3d removed = projected - a;
    CHECK(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(removed).eigenvalues().minCoeff() > -1e-12);
    CHECK((projected * removed).cwiseAbs().maxCoeff() < 1e-11);
  }
}

TEST_CASE("smallest eigenvalue agrees with Eigen's eigensolver") {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 1000; ++trial) {
    const Eigen::Matrix2d a = random_symmetric<2>(rng);
    const double expected = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(a).eigenvalues().minCoeff();
    CHECK(sceto::detail::smallest_eigenvalue<2>(a) == Approx(expected).margin(1e-13));
    const Eigen::Matrix3d b = random_symmetric<3>(rng);
    CHECK(sceto::detail::smallest_eigenvalue<3>(b) ==
          Approx(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(b).eigenvalues().minCoeff()).margin(1e-13));
  }
  // Diagonal and repeated cases, where the off-diagonal entry vanishes.
  CHECK(sceto::detail::smallest_eigenvalue<2>(Eigen::Vector2d(3.0, -2.0).asDiagonal().toDenseMatrix()) == -2.0);
  CHECK(sceto::detail::smallest_eigenvalue<2>(Eigen::Matrix2d(Eigen::Matrix2d::Identity())) == 1.0);
}
