// Microbenchmarks of the ergodic metric: value, and value with the gradient dE/dx_t, over
// a trajectory of T samples in the cluttered lab workspace of the SC-ETO paper.
#include <cmath>
#include <random>

#include <benchmark/benchmark.h>

#include <sceto/sceto.hpp>

namespace {

constexpr double pi = 3.141592653589793238462643383279502884;

template <int V>
sceto::Workspace<V> lab_workspace() {
  Eigen::Matrix<double, V, 1> lower = Eigen::Matrix<double, V, 1>::Zero(), upper = Eigen::Matrix<double, V, 1>::Constant(2.0);
  lower[0] = 0.0;
  upper[0] = 3.5;
  if (V > 1) {
    lower[1] = -1.0;
    upper[1] = 3.5;
  }
  return sceto::Workspace<V>(lower, upper);
}

template <int V>
Eigen::Matrix<double, V, Eigen::Dynamic> sample_trajectory(const sceto::Workspace<V>& workspace, int samples) {
  std::mt19937 rng(2023);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::Matrix<double, V, Eigen::Dynamic> x(V, samples);
  for (int t = 0; t < samples; ++t) {
    for (int i = 0; i < V; ++i) x(i, t) = workspace.lower()[i] + u(rng) * workspace.extent()[i];
  }
  return x;
}

template <int V, int K>
void metric_value_and_gradient(benchmark::State& state, int samples) {
  using Basis = sceto::CosineBasis<V, K>;
  using Metric = sceto::ErgodicMetric<Basis>;
  const auto workspace = lab_workspace<V>();
  const Metric metric(workspace, sceto::TargetMeasure<Basis>::uniform());
  const typename Metric::Positions x = sample_trajectory<V>(workspace, samples);
  typename Metric::Cache cache(samples);
  typename Metric::Positions gradient(V, samples);
  for (auto _ : state) {
    benchmark::DoNotOptimize(metric.value_and_gradient(x, cache, gradient));
    benchmark::ClobberMemory();
  }
}

template <int V, int K>
void metric_value(benchmark::State& state, int samples) {
  using Basis = sceto::CosineBasis<V, K>;
  using Metric = sceto::ErgodicMetric<Basis>;
  const auto workspace = lab_workspace<V>();
  const Metric metric(workspace, sceto::TargetMeasure<Basis>::uniform());
  const typename Metric::Positions x = sample_trajectory<V>(workspace, samples);
  typename Metric::Cache cache(samples);
  for (auto _ : state) {
    benchmark::DoNotOptimize(metric.evaluate(x, cache));
  }
}

// The straightforward evaluation the fast path is measured against: for every mode and
// sample, the cosines (and for the gradient the sines) straight from libm, as a per-mode
// vectorised array program would do.
template <int V, int K>
void metric_direct_baseline(benchmark::State& state, int samples) {
  using Basis = sceto::CosineBasis<V, K>;
  const Basis basis;
  const auto workspace = lab_workspace<V>();
  const Eigen::Matrix<double, V, Eigen::Dynamic> x = sample_trajectory<V>(workspace, samples);
  const typename Basis::Coefficients phi = sceto::TargetMeasure<Basis>::uniform().coefficients();
  Eigen::Matrix<double, V, Eigen::Dynamic> gradient(V, samples);
  for (auto _ : state) {
    typename Basis::Coefficients c;
    for (int m = 0; m < Basis::num_modes; ++m) {
      const auto k = Basis::wave_numbers(m);
      double sum = 0.0;
      for (int t = 0; t < samples; ++t) {
        double f = 1.0;
        for (int i = 0; i < V; ++i) f *= std::cos(k[i] * pi * (x(i, t) - workspace.lower()[i]) * workspace.inverse_extent()[i]);
        sum += f;
      }
      c[m] = sum / (samples * basis.normalizers()[m]);
    }
    const typename Basis::Coefficients r = c - phi;
    double value = 0.0;
    for (int m = 0; m < Basis::num_modes; ++m) value += basis.weights()[m] * r[m] * r[m];
    gradient.setZero();
    for (int m = 0; m < Basis::num_modes; ++m) {
      const auto k = Basis::wave_numbers(m);
      const double scale = 2.0 * basis.weights()[m] * r[m] / (samples * basis.normalizers()[m]);
      for (int t = 0; t < samples; ++t) {
        for (int i = 0; i < V; ++i) {
          double d = -k[i] * pi * workspace.inverse_extent()[i] *
                     std::sin(k[i] * pi * (x(i, t) - workspace.lower()[i]) * workspace.inverse_extent()[i]);
          for (int j = 0; j < V; ++j) {
            if (j != i) d *= std::cos(k[j] * pi * (x(j, t) - workspace.lower()[j]) * workspace.inverse_extent()[j]);
          }
          gradient(i, t) += scale * d;
        }
      }
    }
    benchmark::DoNotOptimize(value);
    benchmark::DoNotOptimize(gradient.data());
    benchmark::ClobberMemory();
  }
}

}  // namespace

int main(int argc, char** argv) {
  // Names state the workspace dimension V, modes per axis K and samples T.
  benchmark::RegisterBenchmark("metric_value_and_gradient/V2/K8/T200", metric_value_and_gradient<2, 8>, 200);
  benchmark::RegisterBenchmark("metric_value_and_gradient/V2/K16/T500", metric_value_and_gradient<2, 16>, 500);
  benchmark::RegisterBenchmark("metric_value_and_gradient/V3/K8/T200", metric_value_and_gradient<3, 8>, 200);
  benchmark::RegisterBenchmark("metric_value/V2/K8/T200", metric_value<2, 8>, 200);
  benchmark::RegisterBenchmark("metric_direct_baseline/V2/K8/T200", metric_direct_baseline<2, 8>, 200);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
