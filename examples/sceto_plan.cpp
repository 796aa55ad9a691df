// sceto-plan: the ergodic metric of sample trajectories in the SC-ETO paper's cluttered lab.
//
// The lab's workspace is [0, 3.5] x [-1, 3.5] m; its reference plan starts at (0.1, 0.0) and
// ends at (2.0, 3.2) after T = 200 steps of dt = 0.1 s, scored with 8 x 8 cosine modes
// against the uniform measure (Lerch, Dong, Abraham, ICRA 2023).
#include <algorithm>
#include <cstdio>

#include <sceto/sceto.hpp>

namespace {

using Basis = sceto::CosineBasis<2, 8>;
using Metric = sceto::ErgodicMetric<Basis>;

// Back-and-forth sweeps across the workspace, as a coverage planner without ergodic
// optimisation would fly.
Metric::Positions lawnmower(const sceto::Workspace<2>& workspace, int samples, int passes) {
  Metric::Positions x(2, samples);
  for (int t = 0; t < samples; ++t) {
    const double progress = static_cast<double>(t) / (samples - 1) * passes;
    const int pass = std::min(static_cast<int>(progress), passes - 1);
    const double along = progress - pass;
    const Eigen::Vector2d unit((pass % 2 == 0) ? along : 1.0 - along, (pass + 0.5) / passes);
    x.col(t) = workspace.from_unit(unit);
  }
  return x;
}

void report(const char* name, const Metric& metric, const Metric::Positions& x) {
  Metric::Cache cache(x.cols());
  Metric::Positions gradient(2, x.cols());
  const double value = metric.value_and_gradient(x, cache, gradient);
  std::printf("  %-34s ergodic metric E = %.6e   |dE/dx| = %.3e\n", name, value, gradient.norm());
}

}  // namespace

int main() {
  const sceto::Workspace<2> workspace(Eigen::Vector2d(0.0, -1.0), Eigen::Vector2d(3.5, 3.5));
  const Metric metric(workspace, sceto::TargetMeasure<Basis>::uniform());
  const int samples = 200;
  const Eigen::Vector2d start(0.1, 0.0), goal(2.0, 3.2);

  Metric::Positions straight(2, samples);
  for (int t = 0; t < samples; ++t) {
    straight.col(t) = start + (goal - start) * (static_cast<double>(t) / (samples - 1));
  }

  std::printf("sceto %d.%d.%d: cluttered lab, workspace [0, 3.5] x [-1, 3.5] m, %d samples, %d x %d modes\n",
              SCETO_VERSION_MAJOR, SCETO_VERSION_MINOR, SCETO_VERSION_PATCH, samples, Basis::modes_per_axis,
              Basis::modes_per_axis);
  report("straight line (0.1, 0) -> (2, 3.2)", metric, straight);
  report("lawnmower, 8 passes", metric, lawnmower(workspace, samples, 8));
  std::printf("Lower E is better coverage of the uniform target.\n");
  return 0;
}
