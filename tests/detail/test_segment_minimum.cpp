#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <catch2/catch.hpp>

#include <Eigen/Core>

#include <sceto/barrier.hpp>
#include <sceto/detail/segment_minimum.hpp>

namespace {

// min over s of h(from + s (to - from)), sampled on a grid of `samples` intervals.
template <class Barrier>
double sampled_minimum(const Barrier& barrier, const Eigen::Vector2d& from, const Eigen::Vector2d& to, int samples) {
  double lowest = 1e300;
  for (int i = 0; i <= samples; ++i) {
    lowest = std::min(lowest, barrier.value(Eigen::Vector2d(from + (static_cast<double>(i) / samples) * (to - from))));
  }
  return lowest;
}

// Both searches along one segment; the slope form counts its evaluations.
template <class Barrier>
struct Searches {
  sceto::detail::SegmentMinimum values, slopes;
  int value_evaluations = 0, slope_evaluations = 0;

  Searches(const Barrier& barrier, const Eigen::Vector2d& from, const Eigen::Vector2d& to) {
    const Eigen::Vector2d step = to - from;
    values = sceto::detail::convex_minimum_on_unit_interval([&](double s) {
      ++value_evaluations;
      return barrier.value(Eigen::Vector2d(from + s * step));
    });
    Eigen::Vector2d g0, g1;
    const double h0 = barrier.value(from, g0), h1 = barrier.value(to, g1);
    slopes = sceto::detail::convex_minimum_from_slopes(h0, g0.dot(step), h1, g1.dot(step), [&](double s, double& slope) {
      ++slope_evaluations;
      Eigen::Vector2d g;
      const double h = barrier.value(Eigen::Vector2d(from + s * step), g);
      slope = g.dot(step);
      return h;
    });
  }
};

}  // namespace

TEST_CASE("both segment searches find the minimum of a convex function on [0, 1]") {
  const auto quadratic = [](double s) { return (s - 0.3) * (s - 0.3) - 1.0; };
  const auto values = sceto::detail::convex_minimum_on_unit_interval(quadratic);
  CHECK(values.value == Approx(-1.0).margin(1e-15));
  CHECK(values.parameter == Approx(0.3).margin(1e-6));
  const auto slopes = sceto::detail::convex_minimum_from_slopes(
      quadratic(0.0), -0.6, quadratic(1.0), 1.4, [&](double s, double& slope) {
        slope = 2.0 * (s - 0.3);
        return quadratic(s);
      });
  CHECK(slopes.value == Approx(-1.0).margin(1e-13));
  CHECK(slopes.parameter == Approx(0.3).margin(1e-6));
}

TEST_CASE("an end whose slope points outwards is the minimum, with no search") {
  int evaluations = 0;
  const auto never = [&](double, double&) {
    ++evaluations;
    return 0.0;
  };
  const auto at_start = sceto::detail::convex_minimum_from_slopes(0.5, 0.1, 2.0, 3.0, never);
  CHECK(at_start.value == 0.5);
  CHECK(at_start.parameter == 0.0);
  const auto at_end = sceto::detail::convex_minimum_from_slopes(2.0, -3.0, 0.5, -0.1, never);
  CHECK(at_end.value == 0.5);
  CHECK(at_end.parameter == 1.0);
  CHECK(evaluations == 0);
}

TEST_CASE("a kinked slope, as through an obstacle's centre, still converges") {
  // f(s) = |s - 0.4|: the slope jumps from -1 to +1, where the secant alone would stall.
  const auto kinked = sceto::detail::convex_minimum_from_slopes(0.4, -1.0, 0.6, 1.0, [](double s, double& slope) {
    slope = s < 0.4 ? -1.0 : 1.0;
    return std::abs(s - 0.4);
  });
  CHECK(kinked.value == Approx(0.0).margin(1e-12));
  CHECK(kinked.parameter == Approx(0.4).margin(1e-12));
}

TEST_CASE("the search on values alone finds a kink, and a minimum at either end") {
  const auto kinked = sceto::detail::convex_minimum_on_unit_interval([](double s) { return std::abs(s - 0.4); });
  CHECK(kinked.value <= 0.0);
  CHECK(kinked.value >= -1e-7);
  CHECK(kinked.parameter == Approx(0.4).margin(1e-8));
  const auto at_start = sceto::detail::convex_minimum_on_unit_interval([](double s) { return 2.0 + s * s + s; });
  CHECK(at_start.value <= 2.0);
  CHECK(at_start.value == Approx(2.0).margin(1e-13));
  CHECK(at_start.parameter == 0.0);
  const auto at_end = sceto::detail::convex_minimum_on_unit_interval([](double s) { return std::exp(-3.0 * s); });
  CHECK(at_end.value <= std::exp(-3.0));
  CHECK(at_end.value == Approx(std::exp(-3.0)).margin(1e-13));
  CHECK(at_end.parameter == 1.0);
}

// A segment many times longer than the obstacle curves so fast along s that a point within
// sqrt(machine epsilon) of the minimiser can lie well above the minimum: here a disk of size 1
// and a segment of 3e5 sizes passing 2e-6 inside it, its closest point within that distance of
// the start. The value reported bounds the minimum from below, so a check against it never
// passes the segment.
TEST_CASE("the search on values never reports a long segment's minimum above it") {
  const sceto::DiskBarrier<2> disk(Eigen::Vector2d::Zero(), 0.9, 0.1, "disk");
  const double relative = std::sqrt(std::numeric_limits<double>::epsilon());
  for (double length : {1e2, 1e4, 3e5}) {
    for (int i = 0; i <= 40; ++i) {
      CAPTURE(length, i);
      const Eigen::Vector2d from(-length * relative * (i / 20.0), 1.0 - 2e-6), step(length, 0.0);
      // The point from + s step rounds at the segment's length.
      sceto::detail::ValueAccuracy accuracy;
      accuracy.absolute = 16.0 * std::numeric_limits<double>::epsilon() * (from.norm() + length);
      accuracy.lipschitz = length;
      const auto lowest = sceto::detail::convex_minimum_on_unit_interval(
          [&](double s) { return disk.value(Eigen::Vector2d(from + s * step)); }, accuracy);
      CHECK(lowest.value <= -2e-6 + 1e-15);
      CHECK(lowest.value >= -2e-6 - 1e-15 * length * length);
    }
  }
}

TEST_CASE("on random segments past superellipses both searches match a fine sampling") {
  std::mt19937 random(7);
  std::uniform_real_distribution<double> coordinate(-1.5, 1.5), extent(0.05, 0.5), angle(-3.2, 3.2);
  std::uniform_real_distribution<double> exponent(2.0, 6.0);
  int total_evaluations = 0, interior = 0, value_evaluations = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const double p = trial % 3 == 0 ? 4.0 : (trial % 3 == 1 ? 2.0 : exponent(random));
    const sceto::SuperellipseBarrier<2> barrier({0.0, 0.0}, {extent(random), extent(random)}, angle(random), p, 0.1);
    const Eigen::Vector2d from(coordinate(random), coordinate(random)), to(coordinate(random), coordinate(random));
    const Searches<sceto::SuperellipseBarrier<2>> searches(barrier, from, to);
    const double sampled = sampled_minimum(barrier, from, to, 20000);
    // Grid sampling overestimates the minimum by at most O(h'' / samples^2).
    CHECK(searches.values.value <= sampled + 1e-12);
    CHECK(searches.values.value == Approx(sampled).margin(2e-8));
    CHECK(searches.slopes.value == Approx(searches.values.value).margin(1e-10));
    if (searches.slope_evaluations > 0) ++interior;
    total_evaluations += searches.slope_evaluations;
    value_evaluations += searches.value_evaluations;
  }
  // The point of the slope search: far fewer evaluations than golden section's fifty or so.
  REQUIRE(interior > 50);
  CHECK(static_cast<double>(total_evaluations) / interior < 15.0);
  // And of the parabolas: fewer evaluations than golden section alone, which takes 61 to 1e-12
  // on every segment (15 here).
  CHECK(value_evaluations / 200.0 < 20.0);
}

// Where the change of f over sqrt(machine epsilon) is below its rounding, comparing values
// that close cannot tell which way f goes: this f falls steadily to its minimum 0 at s = 0.5,
// and its values err by up to 1e-15, here against the search (low at 0, high inside). Taken at
// face value, the first two values say f rises from the start, which is its minimum.
TEST_CASE("rounding noise in the values never lifts the bound above the minimum") {
  const double noise = 1e-15;
  for (double curvature : {1e-9, 1e-8, 1e-7, 1e-6, 1.0}) {
    CAPTURE(curvature);
    const auto noisy = [&](double s) {
      const double exact = curvature * (s - 0.5) * (s - 0.5);
      return s == 0.0 ? exact - noise : exact + noise;
    };
    sceto::detail::ValueAccuracy accuracy;
    accuracy.absolute = noise;
    const auto lowest = sceto::detail::convex_minimum_on_unit_interval(noisy, accuracy);
    CHECK(lowest.value <= 0.0);
    // Close to it all the same: within the noise and what the smallest chords can resolve.
    CHECK(lowest.value >= -1e-11);
  }
  // The same values with their errors left out of account: the flat start deceives the search,
  // which is what the accuracy is there for.
  const auto deceiving = [&](double s) { return s == 0.0 ? 0.25e-9 - noise : 1e-9 * (s - 0.5) * (s - 0.5) + noise; };
  sceto::detail::ValueAccuracy exact;
  exact.absolute = 0.0;
  exact.relative = 0.0;
  CHECK(sceto::detail::convex_minimum_on_unit_interval(deceiving, exact).value > 1e-10);
}

TEST_CASE("samples bound a convex function from chords and its Lipschitz constant") {
  // f(s) = |s - 0.3| at 0, 0.5 and 1: the chords through 0.5 and 1 and through 0 alone leave
  // [0, 0.5] bounded by the crossing of the line from 0 with slope -1 (Lipschitz) and the line
  // through 0.5 and 1 (slope 1), at s = 0.3 and value 0.
  sceto::detail::ConvexSamples samples;
  samples.add(1.0, 0.7);
  samples.add(0.0, 0.3);
  samples.add(0.5, 0.2);
  sceto::detail::ValueAccuracy accuracy;
  accuracy.absolute = 0.0;
  accuracy.relative = 0.0;
  accuracy.lipschitz = 1.0;
  CHECK(samples.lower_bound(accuracy) == Approx(0.0).margin(1e-15));
  // Without the Lipschitz constant nothing bounds the fall from s = 0 but the chord through
  // 0.5 and 1, extended: 0.2 - 0.5 = -0.3.
  accuracy.lipschitz = std::numeric_limits<double>::infinity();
  CHECK(samples.lower_bound(accuracy) == Approx(-0.3).margin(1e-15));
  // Each value's error lowers the bound by that much at least.
  accuracy.absolute = 0.01;
  CHECK(samples.lower_bound(accuracy) < -0.3 - 0.01);
  // A value that is not finite leaves nothing to bound.
  samples.add(0.7, std::numeric_limits<double>::quiet_NaN());
  CHECK(std::isnan(samples.lower_bound(accuracy)));
}

TEST_CASE("the search on values reports NaN when f is not finite") {
  const auto overflowing = [](double s) { return s > 0.5 ? std::numeric_limits<double>::infinity() : 1.0 - s; };
  CHECK(std::isnan(sceto::detail::convex_minimum_on_unit_interval(overflowing).value));
  const auto undefined = [](double s) { return s == 0.0 ? std::numeric_limits<double>::quiet_NaN() : s; };
  CHECK(std::isnan(sceto::detail::convex_minimum_on_unit_interval(undefined).value));
}

TEST_CASE("the bracketed minimiser finds an interior minimum, or the end a slope points out of") {
  using sceto::detail::bracketed_minimiser;
  // phi = (tau - 0.3)^4 + (tau - 0.3)^2: phi' = 4 (tau - 0.3)^3 + 2 (tau - 0.3).
  const auto quartic = [](double tau, double& curvature) {
    const double x = tau - 0.3;
    curvature = 12.0 * x * x + 2.0;
    return 4.0 * x * x * x + 2.0 * x;
  };
  double unused = 0.0;
  CHECK(bracketed_minimiser(0.0, quartic(0.0, unused), 0.0, quartic(1.0, unused), quartic) == Approx(0.3).margin(1e-14));
  // Monotone: the lower end.
  const auto rising = [](double, double& curvature) {
    curvature = 0.0;
    return 1.0;
  };
  CHECK(bracketed_minimiser(0.0, 1.0, 1.0, 1.0, rising) == 0.0);
  CHECK(bracketed_minimiser(1.0, -1.0, 0.0, -1.0, rising) == 1.0);
  // Concave, -(tau - 0.4)^2: both ends are local minima, and tau = 1 is the lower.
  CHECK(bracketed_minimiser(-0.16, 0.8, -0.36, -1.2, rising) == 1.0);
  CHECK(bracketed_minimiser(-0.36, 0.8, -0.16, -1.2, rising) == 0.0);
  // A slope whose Newton steps overshoot far from its root, tanh(20 (tau - 0.61)): the
  // bisections keep the iterates in the bracket.
  const auto steep = [](double tau, double& curvature) {
    const double slope = std::tanh(20.0 * (tau - 0.61));
    curvature = 20.0 * (1.0 - slope * slope);
    return slope;
  };
  CHECK(bracketed_minimiser(0.0, steep(0.0, unused), 0.0, steep(1.0, unused), steep) == Approx(0.61).margin(1e-12));
}
