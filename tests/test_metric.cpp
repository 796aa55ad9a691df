#include "eigen_malloc_guard.hpp"

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include <sceto/metric.hpp>

#include "finite_difference.hpp"

using Catch::Matchers::Contains;

namespace {

constexpr double pi = 3.141592653589793238462643383279502884;

template <int V>
Eigen::Matrix<double, V, Eigen::Dynamic> random_trajectory(std::mt19937& rng, const sceto::Workspace<V>& workspace,
                                                           int samples) {
  Eigen::Matrix<double, V, Eigen::Dynamic> x(V, samples);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int t = 0; t < samples; ++t) {
    for (int i = 0; i < V; ++i) x(i, t) = workspace.lower()[i] + u(rng) * workspace.extent()[i];
  }
  return x;
}

// E by the definition, one std::cos per axis, mode and sample.
template <class Basis>
double direct_metric(const Eigen::Matrix<double, Basis::dim, Eigen::Dynamic>& x, const sceto::Workspace<Basis::dim>& ws,
                     const typename Basis::Coefficients& phi) {
  double value = 0.0;
  for (int m = 0; m < Basis::num_modes; ++m) {
    const auto k = Basis::wave_numbers(m);
    double h_squared = 1.0, k_squared = 0.0;
    for (int i = 0; i < Basis::dim; ++i) {
      if (k[i] > 0) h_squared *= 0.5;
      k_squared += k[i] * k[i];
    }
    double c = 0.0;
    for (Eigen::Index t = 0; t < x.cols(); ++t) {
      double f = 1.0;
      for (int i = 0; i < Basis::dim; ++i) {
        f *= std::cos(k[i] * pi * (x(i, t) - ws.lower()[i]) / (ws.upper()[i] - ws.lower()[i]));
      }
      c += f / std::sqrt(h_squared);
    }
    c /= static_cast<double>(x.cols());
    value += std::pow(1.0 + k_squared, -(Basis::dim + 1) / 2.0) * (c - phi[m]) * (c - phi[m]);
  }
  return value;
}

template <int V>
sceto::Workspace<V> test_workspace() {
  Eigen::Matrix<double, V, 1> lo, hi;
  for (int i = 0; i < V; ++i) {
    lo[i] = -1.0 + 0.5 * i;
    hi[i] = 2.5 + i;
  }
  return sceto::Workspace<V>(lo, hi);
}

template <class Basis>
sceto::TargetMeasure<Basis> gaussian_target(const sceto::Workspace<Basis::dim>& ws) {
  sceto::GaussianMixture<Basis::dim> mixture;
  mixture.add_axis_aligned(1.0, ws.from_unit(Eigen::Matrix<double, Basis::dim, 1>::Constant(0.4)),
              Eigen::Matrix<double, Basis::dim, 1>(0.2 * ws.extent()));
  return sceto::TargetMeasure<Basis>::gaussian_mixture(mixture, ws);
}

}  // namespace

#define METRIC_BASES (sceto::CosineBasis<1, 6>), (sceto::CosineBasis<2, 8>), (sceto::CosineBasis<3, 4>)

TEMPLATE_TEST_CASE("c_0 = 1, E >= 0, and E equals the direct evaluation", "", METRIC_BASES) {
  using Basis = TestType;
  constexpr int V = Basis::dim;
  const auto ws = test_workspace<V>();
  std::mt19937 rng(5);
  for (const auto& target : {sceto::TargetMeasure<Basis>::uniform(), gaussian_target<Basis>(ws)}) {
    const sceto::ErgodicMetric<Basis> metric(ws, target);
    typename sceto::ErgodicMetric<Basis>::Cache cache;
    for (int samples : {1, 7, 60}) {
      const auto x = random_trajectory<V>(rng, ws, samples);
      const double direct = direct_metric<Basis>(x, ws, target.coefficients());
      const double cached = metric.evaluate(x, cache);
      CHECK(cache.coefficients()[0] == Approx(1.0).epsilon(1e-15));
      CHECK(metric.coefficients(x)[0] == Approx(1.0).epsilon(1e-15));
      CHECK(cached >= 0.0);
      CHECK(cached == Approx(direct).epsilon(1e-12));
      CHECK(metric.value(x) == Approx(direct).epsilon(1e-12));
      CHECK((metric.coefficients(x) - cache.coefficients()).cwiseAbs().maxCoeff() < 1e-13);
    }
  }
}

TEST_CASE("samples on a midpoint grid of the box are ergodic for the uniform measure") {
  using Basis = sceto::CosineBasis<2, 8>;
  const sceto::Workspace<2> ws({0.0, -1.0}, {3.5, 3.5});
  const sceto::ErgodicMetric<Basis> metric(ws, sceto::TargetMeasure<Basis>::uniform());
  const int n = 10;
  Eigen::Matrix2Xd x(2, n * n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) x.col(i + n * j) = ws.from_unit(Eigen::Vector2d((i + 0.5) / n, (j + 0.5) / n));
  }
  sceto::ErgodicMetric<Basis>::Cache cache;
  CHECK(metric.evaluate(x, cache) < 1e-10);
  CHECK(metric.value(x) < 1e-10);
  // The same samples bunched in one corner are far from ergodic.
  const Eigen::Matrix2Xd bunched = (0.2 * (x.colwise() - ws.lower())).colwise() + ws.lower();
  CHECK(metric.value(bunched) > 0.1);
}

TEMPLATE_TEST_CASE("dE/dx matches central finite differences", "", METRIC_BASES) {
  using Basis = TestType;
  constexpr int V = Basis::dim;
  using Metric = sceto::ErgodicMetric<Basis>;
  const auto ws = test_workspace<V>();
  std::mt19937 rng(17);
  for (const auto& target : {sceto::TargetMeasure<Basis>::uniform(), gaussian_target<Basis>(ws)}) {
    const Metric metric(ws, target);
    typename Metric::Cache cache;
    for (int trial = 0; trial < 3; ++trial) {
      const int samples = 9 + 4 * trial;
      const typename Metric::Positions x = random_trajectory<V>(rng, ws, samples);
      typename Metric::Positions gradient(V, samples);
      const double value = metric.value_and_gradient(x, cache, gradient);
      CHECK(value == Approx(metric.value(x)).epsilon(1e-13));
      const Eigen::VectorXd flat = Eigen::Map<const Eigen::VectorXd>(x.data(), x.size());
      const Eigen::VectorXd numeric = sceto_test::numeric_gradient(
          [&](const Eigen::VectorXd& p) { return metric.value(Eigen::Map<const typename Metric::Positions>(p.data(), V, samples)); },
          flat);
      CHECK(sceto_test::relative_error(Eigen::Map<const Eigen::VectorXd>(gradient.data(), gradient.size()), numeric) <= 1e-6);
    }
  }
}

TEMPLATE_TEST_CASE("the coefficient Jacobian: assembled, applied, transposed, and Gauss-Newton", "", METRIC_BASES) {
  using Basis = TestType;
  constexpr int V = Basis::dim;
  using Metric = sceto::ErgodicMetric<Basis>;
  const auto ws = test_workspace<V>();
  const auto target = gaussian_target<Basis>(ws);
  const Metric metric(ws, target);
  std::mt19937 rng(23);
  const int samples = 11;
  const typename Metric::Positions x = random_trajectory<V>(rng, ws, samples);
  typename Metric::Cache cache;
  metric.evaluate(x, cache);
  typename Metric::CoefficientJacobian jacobian(Basis::num_modes, V * samples);
  metric.coefficient_jacobian(cache, jacobian);

  const Eigen::VectorXd flat = Eigen::Map<const Eigen::VectorXd>(x.data(), x.size());
  const Eigen::MatrixXd numeric = sceto_test::numeric_jacobian(
      [&](const Eigen::VectorXd& p) {
        return Eigen::VectorXd(metric.coefficients(Eigen::Map<const typename Metric::Positions>(p.data(), V, samples)));
      },
      flat);
  CHECK(sceto_test::relative_error(Eigen::MatrixXd(jacobian), numeric) <= 1e-6);

  const typename Metric::Positions direction = random_trajectory<V>(rng, ws, samples);
  typename Metric::Coefficients applied;
  metric.apply_jacobian(cache, direction, applied);
  CHECK(sceto_test::relative_error(applied, jacobian * Eigen::Map<const Eigen::VectorXd>(direction.data(), direction.size())) < 1e-13);

  const typename Metric::Coefficients y = Eigen::VectorXd::Random(Basis::num_modes);
  typename Metric::Positions transposed(V, samples);
  metric.apply_jacobian_transpose(cache, y, transposed);
  const Eigen::VectorXd expected = jacobian.transpose() * y;
  CHECK(sceto_test::relative_error(Eigen::Map<const Eigen::VectorXd>(transposed.data(), transposed.size()), expected) < 1e-13);

  // The gradient is J^T (2 Lambda r): what a Gauss-Newton step builds on.
  typename Metric::Positions gradient(V, samples);
  metric.gradient(cache, gradient);
  const Eigen::VectorXd gauss_newton =
      jacobian.transpose() * (2.0 * metric.basis().weights().cwiseProduct(cache.residual()));
  CHECK(sceto_test::relative_error(Eigen::Map<const Eigen::VectorXd>(gradient.data(), gradient.size()), gauss_newton) < 1e-13);
}

TEMPLATE_TEST_CASE("the per-sample Hessian blocks match finite differences of the gradient", "", METRIC_BASES) {
  using Basis = TestType;
  constexpr int V = Basis::dim;
  using Metric = sceto::ErgodicMetric<Basis>;
  const auto ws = test_workspace<V>();
  const Metric metric(ws, gaussian_target<Basis>(ws));
  std::mt19937 rng(41);
  const int samples = 7;
  const typename Metric::Positions x = random_trajectory<V>(rng, ws, samples);
  typename Metric::Cache cache;
  metric.evaluate(x, cache);
  const typename Metric::Coefficients y = 2.0 * metric.basis().weights().cwiseProduct(cache.residual());
  Eigen::MatrixXd hessians = Eigen::MatrixXd::Zero(V * V, samples);
  metric.add_sample_hessians(cache, y, hessians);
  // With y = 2 Lambda r fixed, sum_k y_k grad c_k is J^T y; differentiate it numerically.
  const Eigen::VectorXd flat = Eigen::Map<const Eigen::VectorXd>(x.data(), x.size());
  const Eigen::MatrixXd numeric = sceto_test::numeric_jacobian(
      [&](const Eigen::VectorXd& p) {
        typename Metric::Cache local;
        metric.evaluate(Eigen::Map<const typename Metric::Positions>(p.data(), V, samples), local);
        typename Metric::Positions out(V, samples);
        metric.apply_jacobian_transpose(local, y, out);
        return Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(out.data(), out.size()));
      },
      flat);
  for (int t = 0; t < samples; ++t) {
    const Eigen::MatrixXd block = Eigen::Map<const Eigen::MatrixXd>(hessians.col(t).data(), V, V);
    CHECK(sceto_test::relative_error(block, numeric.block(V * t, V * t, V, V)) <= 1e-6);
  }
  // Samples do not interact: the off-diagonal blocks vanish.
  if (samples > 1) CHECK(numeric.block(V, 0, V, V).cwiseAbs().maxCoeff() < 1e-7 * (1.0 + numeric.cwiseAbs().maxCoeff()));
}

TEST_CASE("several robots share a metric through their averaged coefficients") {
  using Basis = sceto::CosineBasis<2, 8>;
  using Metric = sceto::ErgodicMetric<Basis>;
  const auto ws = test_workspace<2>();
  const Metric metric(ws, gaussian_target<Basis>(ws));
  std::mt19937 rng(29);
  std::vector<Metric::Positions> robots;
  for (int r = 0; r < 3; ++r) robots.push_back(random_trajectory<2>(rng, ws, 40));
  const Metric::Coefficients average =
      (metric.coefficients(robots[0]) + metric.coefficients(robots[1]) + metric.coefficients(robots[2])) / 3.0;
  CHECK((metric.coefficients(robots) - average).cwiseAbs().maxCoeff() < 1e-15);
  Metric::Positions joint(2, 120);
  joint << robots[0], robots[1], robots[2];
  Metric::Cache cache;
  metric.evaluate(joint, cache);
  CHECK((cache.coefficients() - average).cwiseAbs().maxCoeff() < 1e-14);
  CHECK(cache.value() == Approx(metric.value(average)).epsilon(1e-13));
  CHECK_THROWS_WITH(metric.coefficients(std::vector<Metric::Positions>{}), Contains("no robots"));
}

namespace {

// Runs every cached operation three times with Eigen's malloc guard on and operator new
// counted; returns the operator new count (Eigen's guard throws by itself).
template <int V, int K>
long allocations_in_cached_operations(int samples) {
  using Basis = sceto::CosineBasis<V, K>;
  using Metric = sceto::ErgodicMetric<Basis>;
  const auto ws = test_workspace<V>();
  const Metric metric(ws, sceto::TargetMeasure<Basis>::uniform());
  std::mt19937 rng(31);
  const typename Metric::Positions x = random_trajectory<V>(rng, ws, samples);
  typename Metric::Cache cache(samples);
  typename Metric::Positions gradient(V, samples), transposed(V, samples);
  typename Metric::CoefficientJacobian jacobian(Basis::num_modes, V * samples);
  typename Metric::Coefficients applied;
  Eigen::MatrixXd hessians = Eigen::MatrixXd::Zero(V * V, samples);
  const typename Metric::Coefficients y = Metric::Coefficients::Ones();
  return sceto_test::heap_allocations([&] {
    for (int repeat = 0; repeat < 3; ++repeat) {
      metric.value_and_gradient(x, cache, gradient);
      metric.apply_jacobian(cache, gradient, applied);
      metric.apply_jacobian_transpose(cache, y, transposed);
      metric.coefficient_jacobian(cache, jacobian);
      metric.add_sample_hessians(cache, y, hessians);
      metric.value(x);
    }
  });
}

}  // namespace

TEST_CASE("cached evaluation allocates nothing once the cache has the horizon") {
  CHECK(allocations_in_cached_operations<1, 6>(30) == 0);
  CHECK(allocations_in_cached_operations<2, 8>(200) == 0);
  CHECK(allocations_in_cached_operations<2, 16>(500) == 0);
  CHECK(allocations_in_cached_operations<3, 4>(50) == 0);
  CHECK(allocations_in_cached_operations<3, 8>(200) == 0);
}

TEST_CASE("the malloc guard in this test does catch Eigen's heap use") {
  Eigen::internal::set_is_malloc_allowed(false);
  CHECK_THROWS_AS(Eigen::MatrixXd(10, 10), std::logic_error);
  Eigen::internal::set_is_malloc_allowed(true);
}

TEST_CASE("a cache follows a change of horizon") {
  using Basis = sceto::CosineBasis<2, 8>;
  using Metric = sceto::ErgodicMetric<Basis>;
  const auto ws = test_workspace<2>();
  const Metric metric(ws, sceto::TargetMeasure<Basis>::uniform());
  std::mt19937 rng(37);
  Metric::Cache cache;
  for (int samples : {200, 30, 200}) {
    const Metric::Positions x = random_trajectory<2>(rng, ws, samples);
    CHECK(metric.evaluate(x, cache) == Approx(metric.value(x)).epsilon(1e-12));
    CHECK(cache.samples() == samples);
  }
}

TEST_CASE("mismatched sizes, an unevaluated cache and non-finite positions are errors") {
  using Basis = sceto::CosineBasis<2, 4>;
  using Metric = sceto::ErgodicMetric<Basis>;
  const auto ws = test_workspace<2>();
  const Metric metric(ws, sceto::TargetMeasure<Basis>::uniform());
  Metric::Cache cache;
  CHECK_THROWS_WITH(metric.value(Eigen::MatrixXd::Zero(3, 10)), Contains("3 rows") && Contains("expected 2"));
  CHECK_THROWS_WITH(metric.evaluate(Eigen::MatrixXd::Zero(3, 10), cache), Contains("3 rows") && Contains("expected 2"));
  CHECK_THROWS_WITH(metric.value(Eigen::Matrix2Xd(2, 0)), Contains("empty"));
  Metric::Positions gradient(2, 10);
  CHECK_THROWS_WITH(metric.gradient(cache, gradient), Contains("call evaluate() first"));
  Eigen::Matrix2Xd x = Eigen::Matrix2Xd::Zero(2, 10);
  metric.evaluate(x, cache);
  Metric::Positions wrong(2, 9);
  CHECK_THROWS_WITH(metric.gradient(cache, wrong), Contains("2 x 9") && Contains("(2 x 10)"));
  Eigen::MatrixXd one_row(1, 10);
  CHECK_THROWS_WITH(metric.gradient(cache, one_row), Contains("1 x 10"));
  Metric::CoefficientJacobian jacobian(Basis::num_modes, 19);
  CHECK_THROWS_WITH(metric.coefficient_jacobian(cache, jacobian), Contains("16 x 19") && Contains("(16 x 20)"));
  Metric::Coefficients applied;
  CHECK_THROWS_WITH(metric.apply_jacobian(cache, Eigen::MatrixXd::Zero(3, 10), applied), Contains("3 x 10"));
#ifndef __FAST_MATH__
  x(1, 7) = std::nan("");
  CHECK_THROWS_WITH(metric.evaluate(x, cache), Contains("positions(1, 7)") && Contains("finite"));
  CHECK_THROWS_WITH(metric.value(x), Contains("ErgodicMetric::coefficients") && Contains("positions(1, 7)"));
  x(1, 7) = std::numeric_limits<double>::infinity();
  CHECK_THROWS_WITH(metric.coefficients(x), Contains("positions(1, 7) must be finite, got inf"));
#endif
}
