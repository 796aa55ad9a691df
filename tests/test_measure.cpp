#include <cmath>
#include <limits>

#include <catch2/catch.hpp>

#include <sceto/measure.hpp>

using Catch::Matchers::Contains;

namespace {

constexpr double pi = 3.141592653589793238462643383279502884;

// phi_k of an untruncated Gaussian N(mu, S) on the unit box, in closed form:
// prod_i cos(a_i) = 2^-(V-1) sum_{s, s_0 = +1} cos(sum_i s_i a_i), and
// E[cos(b . w)] = cos(b . mu) exp(-b^T S b / 2).
template <class Basis>
typename Basis::Coefficients analytic_gaussian(const Eigen::Matrix<double, Basis::dim, 1>& mu,
                                               const Eigen::Matrix<double, Basis::dim, Basis::dim>& cov) {
  const Basis basis;
  typename Basis::Coefficients phi = Basis::Coefficients::Zero();
  constexpr int V = Basis::dim;
  for (int m = 0; m < Basis::num_modes; ++m) {
    const auto k = Basis::wave_numbers(m);
    double sum = 0.0;
    for (int signs = 0; signs < (1 << (V - 1)); ++signs) {
      Eigen::Matrix<double, V, 1> b;
      for (int i = 0; i < V; ++i) b[i] = pi * k[i] * ((i > 0 && (signs >> (i - 1)) & 1) ? -1.0 : 1.0);
      sum += std::cos(b.dot(mu)) * std::exp(-0.5 * b.dot(cov * b));
    }
    phi[m] = sum / (1 << (V - 1)) / basis.normalizers()[m];
  }
  return phi;
}

// The 1-D integral of a Gaussian density times cos(k pi w) over [0, 1], by composite Simpson.
double simpson_gaussian_cosine(double mu, double sigma, int k) {
  const int n = 20000;
  double sum = 0.0;
  for (int i = 0; i <= n; ++i) {
    const double w = static_cast<double>(i) / n;
    const double f = std::exp(-0.5 * std::pow((w - mu) / sigma, 2)) * std::cos(k * pi * w);
    sum += f * (i == 0 || i == n ? 1.0 : (i % 2 ? 4.0 : 2.0));
  }
  return sum / (3.0 * n);
}

}  // namespace

TEST_CASE("the uniform measure is exact: phi_0 = 1, all others 0") {
  const auto phi = sceto::TargetMeasure<sceto::CosineBasis<2, 8>>::uniform().coefficients();
  CHECK(phi[0] == 1.0);
  CHECK(phi.tail(63).cwiseAbs().maxCoeff() == 0.0);
}

TEST_CASE("a correlated Gaussian well inside the box matches the closed form to 1e-8") {
  // Workspace of the cluttered lab; the Gaussian sits 9 standard deviations from every wall,
  // so truncation changes the coefficients by less than 1e-17.
  using Basis = sceto::CosineBasis<2, 8>;
  const sceto::Workspace<2> workspace({0.0, -1.0}, {3.5, 3.5});
  const Eigen::Vector2d mean(1.6, 1.4);
  Eigen::Matrix2d covariance;
  covariance << 0.03, 0.012, 0.012, 0.05;
  sceto::GaussianMixture<2> mixture;
  mixture.add(2.5, mean, covariance);
  const auto phi = sceto::TargetMeasure<Basis>::gaussian_mixture(mixture, workspace).coefficients();

  const Eigen::Matrix2d scaling = workspace.inverse_extent().asDiagonal();
  const auto expected = analytic_gaussian<Basis>(workspace.to_unit(mean), scaling * covariance * scaling);
  CHECK(phi[0] == Approx(1.0).margin(1e-12));
  CHECK((phi - expected).cwiseAbs().maxCoeff() < 1e-8);
}

TEST_CASE("a mixture is the weighted average of its components, in 3-D too") {
  using Basis = sceto::CosineBasis<3, 4>;
  const sceto::Workspace<3> workspace({0.0, 0.0, 0.0}, {2.0, 2.0, 1.0});
  Eigen::Matrix3d c1 = Eigen::Vector3d(0.01, 0.02, 0.004).asDiagonal();
  Eigen::Matrix3d c2;
  // Both components lie at least 7 standard deviations inside the box, so truncation is below 1e-11.
  c2 << 0.01, -0.0025, 0.0, -0.0025, 0.0075, 0.001, 0.0, 0.001, 0.003;
  const Eigen::Vector3d m1(0.7, 1.0, 0.5), m2(1.3, 0.9, 0.45);
  sceto::GaussianMixture<3> mixture;
  mixture.add(1.0, m1, c1).add(3.0, m2, c2);
  const auto phi = sceto::TargetMeasure<Basis>::gaussian_mixture(mixture, workspace).coefficients();
  const Eigen::Matrix3d s = workspace.inverse_extent().asDiagonal();
  const Basis::Coefficients expected = (1.0 * analytic_gaussian<Basis>(workspace.to_unit(m1), s * c1 * s) +
                         3.0 * analytic_gaussian<Basis>(workspace.to_unit(m2), s * c2 * s)) / 4.0;
  CHECK((phi - expected).cwiseAbs().maxCoeff() < 1e-8);
}

TEST_CASE("a Gaussian cut off by the box is renormalised over the box") {
  // Diagonal covariance: phi_k factors into 1-D integrals, checked by an independent Simpson rule.
  using Basis = sceto::CosineBasis<2, 6>;
  const Basis basis;
  const sceto::Workspace<2> workspace({0.0, 0.0}, {1.0, 1.0});
  const Eigen::Vector2d mean(0.1, 0.8), sigma(0.3, 0.25);
  sceto::GaussianMixture<2> mixture;
  mixture.add_axis_aligned(1.0, mean, sigma);
  const auto phi = sceto::TargetMeasure<Basis>::gaussian_mixture(mixture, workspace).coefficients();
  const double mass_x = simpson_gaussian_cosine(mean[0], sigma[0], 0);
  const double mass_y = simpson_gaussian_cosine(mean[1], sigma[1], 0);
  double worst = 0.0;
  for (int m = 0; m < Basis::num_modes; ++m) {
    const auto k = Basis::wave_numbers(m);
    const double expected = simpson_gaussian_cosine(mean[0], sigma[0], k[0]) / mass_x *
                            simpson_gaussian_cosine(mean[1], sigma[1], k[1]) / mass_y / basis.normalizers()[m];
    worst = std::max(worst, std::abs(phi[m] - expected));
  }
  CHECK(worst < 1e-9);
}

TEST_CASE("a density grid is integrated exactly and normalised") {
  using Basis = sceto::CosineBasis<2, 5>;
  const Basis basis;
  SECTION("a constant grid is the uniform measure") {
    sceto::DensityGrid<2> grid{{7, 3}, std::vector<double>(21, 4.2)};
    const auto phi = sceto::TargetMeasure<Basis>::from_grid(grid).coefficients();
    CHECK(phi[0] == Approx(1.0).epsilon(1e-15));
    CHECK(phi.tail(Basis::num_modes - 1).cwiseAbs().maxCoeff() < 1e-15);
  }
  SECTION("mass in one cell gives the cell average of F_k") {
    sceto::DensityGrid<2> grid{{4, 2}, std::vector<double>(8, 0.0)};
    grid.values[1 + 4 * 1] = 3.0;  // cell x in [1/4, 1/2], y in [1/2, 1]
    const auto phi = sceto::TargetMeasure<Basis>::from_grid(grid).coefficients();
    const auto cell_mean = [](int k, double a, double b) {
      return k == 0 ? 1.0 : (std::sin(k * pi * b) - std::sin(k * pi * a)) / (k * pi * (b - a));
    };
    for (int m = 0; m < Basis::num_modes; ++m) {
      const auto k = Basis::wave_numbers(m);
      const double expected = cell_mean(k[0], 0.25, 0.5) * cell_mean(k[1], 0.5, 1.0) / basis.normalizers()[m];
      CHECK(phi[m] == Approx(expected).margin(1e-14));
    }
  }
  SECTION("values of any scale give the same measure") {
    sceto::DensityGrid<2> unit{{2, 2}, {1.0, 0.0, 0.0, 1.0}};
    const auto expected = sceto::TargetMeasure<Basis>::from_grid(unit).coefficients();
    for (const double scale : {1e-320, 1e-300, 1e300}) {
      sceto::DensityGrid<2> scaled{{2, 2}, {scale, 0.0, 0.0, scale}};
      CHECK((sceto::TargetMeasure<Basis>::from_grid(scaled).coefficients() - expected).cwiseAbs().maxCoeff() < 1e-15);
    }
  }
  SECTION("a finely sampled Gaussian approaches the Gaussian measure") {
    const sceto::Workspace<2> workspace({0.0, 0.0}, {1.0, 1.0});
    const Eigen::Vector2d mean(0.4, 0.55), sigma(0.12, 0.1);
    sceto::GaussianMixture<2> mixture;
    mixture.add_axis_aligned(1.0, mean, sigma);
    const int n = 400;
    sceto::DensityGrid<2> grid{{n, n}, std::vector<double>(n * n)};
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        const Eigen::Vector2d w((i + 0.5) / n, (j + 0.5) / n);
        grid.values[i + n * j] = std::exp(-0.5 * ((w - mean).array() / sigma.array()).square().sum());
      }
    }
    const auto from_grid = sceto::TargetMeasure<Basis>::from_grid(grid).coefficients();
    const auto exact = sceto::TargetMeasure<Basis>::gaussian_mixture(mixture, workspace).coefficients();
    CHECK((from_grid - exact).cwiseAbs().maxCoeff() < 1e-4);
  }
}

TEST_CASE("a narrow component beside a broad one is resolved, not skipped") {
  // Two successive coarse grids could both miss the narrow peak and agree; the first grid is
  // chosen from the narrowest standard deviation so that it cannot.
  using Basis = sceto::CosineBasis<2, 6>;
  const sceto::Workspace<2> workspace({0.0, 0.0}, {1.0, 1.0});
  const Eigen::Vector2d broad_mean(0.5, 0.5), narrow_mean(0.2013, 0.7011);
  sceto::GaussianMixture<2> mixture;
  mixture.add_axis_aligned(1.0, broad_mean, Eigen::Vector2d(0.07, 0.07));
  mixture.add_axis_aligned(1.0, narrow_mean, Eigen::Vector2d(5e-3, 5e-3));
  const auto phi = sceto::TargetMeasure<Basis>::gaussian_mixture(mixture, workspace).coefficients();
  const Basis::Coefficients expected =
      0.5 * (analytic_gaussian<Basis>(broad_mean, Eigen::Matrix2d::Identity() * 0.07 * 0.07) +
             analytic_gaussian<Basis>(narrow_mean, Eigen::Matrix2d::Identity() * 2.5e-5));
  CHECK((phi - expected).cwiseAbs().maxCoeff() < 1e-8);
  // Narrower than the quadrature can resolve: an error, never the broad component alone.
  sceto::GaussianMixture<2> unresolvable;
  unresolvable.add_axis_aligned(1.0, broad_mean, Eigen::Vector2d(0.07, 0.07));
  unresolvable.add_axis_aligned(1.0, narrow_mean, Eigen::Vector2d(2e-4, 2e-4));
  CHECK_THROWS_WITH(sceto::TargetMeasure<Basis>::gaussian_mixture(unresolvable, workspace), Contains("too narrow"));
}

TEST_CASE("bad measures are rejected with a message naming the problem") {
  using Measure = sceto::TargetMeasure<sceto::CosineBasis<2, 4>>;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  SECTION("grid") {
    sceto::DensityGrid<2> grid{{2, 2}, {1.0, 1.0, -0.5, 1.0}};
    CHECK_THROWS_WITH(Measure::from_grid(grid), Contains("cell (0, 1)") && Contains("-0.5"));
    grid.values[2] = nan;
    CHECK_THROWS_WITH(Measure::from_grid(grid), Contains("cell (0, 1)") && Contains("finite"));
    grid.values = {0.0, 0.0, 0.0, 0.0};
    CHECK_THROWS_WITH(Measure::from_grid(grid), Contains("zero total mass"));
    grid.values = {1.0, 1.0, 1.0};
    grid.values = {1.0, 2.0, 3.0};
    CHECK_THROWS_WITH(Measure::from_grid(grid), Contains("3 values") && Contains("need 4"));
    grid.cells = {0, 3};
    CHECK_THROWS_WITH(Measure::from_grid(grid), Contains("cells[0]"));
    const int most = std::numeric_limits<int>::max();
    sceto::DensityGrid<3> huge{{most, most, most}, {1.0}};
    using Measure3 = sceto::TargetMeasure<sceto::CosineBasis<3, 2>>;
    CHECK_THROWS_WITH(Measure3::from_grid(huge), Contains("multiply to more than"));
  }
  SECTION("mixture") {
    sceto::GaussianMixture<2> mixture;
    const sceto::Workspace<2> workspace({0.0, 0.0}, {1.0, 1.0});
    CHECK_THROWS_WITH(Measure::gaussian_mixture(mixture, workspace), Contains("no components"));
    CHECK_THROWS_WITH(mixture.add_axis_aligned(0.0, Eigen::Vector2d(0.5, 0.5), Eigen::Vector2d(0.1, 0.1)),
                      Contains("component 0") && Contains("weight"));
    CHECK_THROWS_WITH(mixture.add_axis_aligned(1.0, Eigen::Vector2d(nan, 0.5), Eigen::Vector2d(0.1, 0.1)),
                      Contains("mean[0]"));
    CHECK_THROWS_WITH(mixture.add_axis_aligned(1.0, Eigen::Vector2d(0.5, 0.5), Eigen::Vector2d(0.1, -0.1)),
                      Contains("standard_deviation[1]"));
    Eigen::Matrix2d indefinite;
    indefinite << 1.0, 2.0, 2.0, 1.0;
    CHECK_THROWS_WITH(mixture.add(1.0, Eigen::Vector2d(0.5, 0.5), indefinite), Contains("positive definite"));
    Eigen::Matrix2d asymmetric;
    asymmetric << 1.0, 0.1, 0.0, 1.0;
    CHECK_THROWS_WITH(mixture.add(1.0, Eigen::Vector2d(0.5, 0.5), asymmetric), Contains("symmetric"));
    CHECK(mixture.components().empty());
    mixture.add_axis_aligned(1.0, Eigen::Vector2d(0.5, 0.5), Eigen::Vector2d(1e-6, 1e-6));
    CHECK_THROWS_WITH(Measure::gaussian_mixture(mixture, workspace), Contains("too narrow"));
    // Only the weights' ratios matter, at any scale a double holds: their sum neither
    // overflows nor underflows.
    const auto two_bumps = [&](double first, double second) {
      sceto::GaussianMixture<2> bumps;
      bumps.add_axis_aligned(first, Eigen::Vector2d(0.5, 0.5), Eigen::Vector2d(0.1, 0.1));
      bumps.add_axis_aligned(second, Eigen::Vector2d(0.6, 0.5), Eigen::Vector2d(0.1, 0.1));
      return Measure::gaussian_mixture(bumps, workspace).coefficients();
    };
    const Measure::Coefficients even = two_bumps(1.0, 1.0), lopsided = two_bumps(2.0, 1.0);
    CHECK((two_bumps(1e308, 1e308) - even).cwiseAbs().maxCoeff() < 1e-12);
    CHECK((two_bumps(1e-315, 1e-315) - even).cwiseAbs().maxCoeff() < 1e-12);
    CHECK((two_bumps(2e300, 1e300) - lopsided).cwiseAbs().maxCoeff() < 1e-12);
    CHECK((lopsided - even).cwiseAbs().maxCoeff() > 1e-3);
    sceto::GaussianMixture<2> outside;
    outside.add_axis_aligned(1.0, Eigen::Vector2d(5.0, 5.0), Eigen::Vector2d(0.1, 0.1));
    CHECK_THROWS_WITH(Measure::gaussian_mixture(outside, workspace), Contains("no mass inside the workspace"));
  }
  SECTION("coefficients") {
    Measure::Coefficients phi = Measure::Coefficients::Zero();
    phi[3] = nan;
    CHECK_THROWS_WITH(Measure::from_coefficients(phi), Contains("coefficients[3]"));
    phi = Measure::uniform().coefficients();
    phi[0] = 0.0;
    CHECK_THROWS_WITH(Measure::from_coefficients(phi), Contains("coefficients[0] must be 1") && Contains("got 0"));
    phi[0] = 1.0;
    phi[5] = 1e300;
    CHECK_THROWS_WITH(Measure::from_coefficients(phi), Contains("coefficients[5] = 1e+300 exceeds 1 / h_k"));
    // A measure's own coefficients are accepted as they are.
    sceto::GaussianMixture<2> mixture;
    mixture.add_axis_aligned(1.0, Eigen::Vector2d(0.3, 0.4), Eigen::Vector2d(0.05, 0.05));
    const auto peaked = Measure::gaussian_mixture(mixture, sceto::Workspace<2>({0.0, 0.0}, {1.0, 1.0})).coefficients();
    CHECK(Measure::from_coefficients(peaked).coefficients() == peaked);
  }
}
