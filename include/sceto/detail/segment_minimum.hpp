#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>

namespace sceto::detail {

struct SegmentMinimum {
  double value;
  double parameter;  // the point of [0, 1] where the lowest value was found
};

// How far computed values of f may lie from its true values, and how fast it can change; the
// bound of convex_minimum_on_unit_interval holds for the true function given these. The
// default suits a function computed to a few roundings of numbers no larger than 1 or its value.
struct ValueAccuracy {
  double absolute = 4.0 * std::numeric_limits<double>::epsilon();  // |computed - true| <= absolute + relative |computed|
  double relative = 4.0 * std::numeric_limits<double>::epsilon();
  double lipschitz = std::numeric_limits<double>::infinity();  // |f(s) - f(t)| <= lipschitz |s - t|

  double error(double value) const { return absolute + relative * std::abs(value); }
};

// Values of a convex function at points of [0, 1], and the lower bound on its minimum over
// [0, 1] that they imply. On an interval between neighbouring points s_i < s_{i+1}, f lies
// above every chord's line beyond the chord: above the line through s_j < s_i and s_i, and
// above the line through s_{i+1} and s_k > s_{i+1}. All lines of one side pass through the
// same end, so only the steepest counts, and the Lipschitz constant bounds how steeply f can
// fall from either end. The chords' slopes are taken at their worst within the values'
// errors, so that rounding cannot lift the bound above the true minimum. That costs (error /
// chord length) times the interval's width, which is large where a wide interval borders only
// short chords; refinement_point() proposes where a value would cut that cost most.
class ConvexSamples {
 public:
  static constexpr int capacity = 256;

  bool full() const { return count_ == capacity; }

  void add(double s, double value) {
    if (!std::isfinite(value)) finite_ = false;
    if (count_ < capacity) points_[static_cast<std::size_t>(count_++)] = Point{s, value};
  }

  // NaN when a value is not finite (nothing can be said), minus infinity with no bound.
  double lower_bound(const ValueAccuracy& accuracy) {
    weakest_ = -1;
    if (!finite_) return std::numeric_limits<double>::quiet_NaN();
    std::sort(points_.begin(), points_.begin() + count_, [](const Point& a, const Point& b) {
      return a.s < b.s || (a.s == b.s && a.value < b.value);
    });
    n_ = 0;  // the points, each s once, keeping its lowest value
    for (int i = 0; i < count_; ++i) {
      const auto [s, value] = points_[static_cast<std::size_t>(i)];
      if (n_ > 0 && s == position_[n_ - 1]) continue;  // sorted by value within equal s
      position_[n_] = s;
      low_[n_] = value - accuracy.error(value);
      high_[n_] = value + accuracy.error(value);
      ++n_;
    }
    if (n_ == 1) return low_[0];
    const bool lipschitz = std::isfinite(accuracy.lipschitz);
    double bound = std::numeric_limits<double>::infinity();
    for (int i = 0; i + 1 < n_; ++i) {
      const double width = position_[i + 1] - position_[i];
      // Left line low_i + left_slope tau, right line low_{i+1} + right_slope (tau - width),
      // for tau = s - s_i in [0, width].
      bool has_left = lipschitz, has_right = lipschitz;
      double left_slope = -accuracy.lipschitz, right_slope = accuracy.lipschitz;
      // The nearest chords are the steepest, the longest the least affected by rounding:
      // the four nearest and then every power of two away cover both in O(log n) chords.
      for (int gap = 1; gap <= i; gap = gap < 4 ? gap + 1 : 2 * gap) {
        const int j = i - gap;
        const double slope = (low_[i] - high_[j]) / (position_[i] - position_[j]);
        left_slope = has_left ? std::max(left_slope, slope) : slope;
        has_left = true;
      }
      for (int gap = 1; i + 1 + gap < n_; gap = gap < 4 ? gap + 1 : 2 * gap) {
        const int k = i + 1 + gap;
        const double slope = (high_[k] - low_[i + 1]) / (position_[k] - position_[i + 1]);
        right_slope = has_right ? std::min(right_slope, slope) : slope;
        has_right = true;
      }
      const double a = low_[i], b = low_[i + 1];
      double lowest = -std::numeric_limits<double>::infinity();
      if (has_left && has_right) {
        // The larger of two lines is least at an end or where they cross.
        lowest = std::min(std::max(a, b - right_slope * width), std::max(a + left_slope * width, b));
        if (right_slope > left_slope) {
          const double cross = (a - b + right_slope * width) / (right_slope - left_slope);
          if (cross > 0.0 && cross < width) lowest = std::min(lowest, a + left_slope * cross);
        }
      } else if (has_left) {
        lowest = a + std::min(0.0, left_slope * width);
      } else if (has_right) {
        lowest = b - std::max(0.0, right_slope * width);
      }
      if (lowest < bound) {
        bound = lowest;
        weakest_ = i;
      }
    }
    return bound;
  }

  // After lower_bound(), a point inside the interval that limits the bound, NaN if there is
  // none: from the end beside the shorter neighbouring interval, sixteen times that length or
  // half the width, whichever is less. Where short chords border a wide interval (around a
  // minimiser that the search closed in on from one side), the points so placed grow
  // geometrically into the interval, and each chord between them is long enough for the next.
  double refinement_point() const {
    if (weakest_ < 0) return std::numeric_limits<double>::quiet_NaN();
    const double lower = position_[weakest_], upper = position_[weakest_ + 1], half = 0.5 * (upper - lower);
    constexpr double infinity = std::numeric_limits<double>::infinity();
    const double before = weakest_ > 0 ? lower - position_[weakest_ - 1] : infinity;
    const double after = weakest_ + 2 < n_ ? position_[weakest_ + 2] - upper : infinity;
    const double point = after <= before ? upper - std::min(half, 16.0 * after) : lower + std::min(half, 16.0 * before);
    return point > lower && point < upper ? point : std::numeric_limits<double>::quiet_NaN();
  }

 private:
  int count_ = 0, n_ = 0, weakest_ = -1;
  bool finite_ = true;
  struct Point {
    double s, value;
  };
  // Left uninitialised: only the first count_ and n_ entries are ever read.
  std::array<Point, capacity> points_;
  std::array<double, capacity> position_, low_, high_;
};

// A lower bound on the minimum over s in [0, 1] of a convex function, from its values alone,
// with the point of the lowest value found. Brent's method (Algorithms for Minimization without
// Derivatives, 1973, chapter 5) places the points: a parabola through the three best points so
// far where its vertex falls inside the bracket and the steps shrink fast enough, a golden-
// section step where not. Near a smooth minimum the parabolas converge superlinearly, in about
// ten evaluations where golden section takes fifty; at a kink (a segment through an obstacle's
// centre) the golden steps still shrink the bracket. Most segments are least at an end, which
// golden steps would only creep up to, so the points sqrt(machine epsilon) and twice that from
// either end come first. The bound comes from every value computed (ConvexSamples) and holds
// for the true function within the accuracy given: a long segment curves so fast along s that
// the value a sqrt(machine epsilon) away from its minimiser can be well above the minimum, and
// where rounding decides which of two close values is the smaller, the search may be misled;
// neither lifts the bound. The search stops, and refines the points where the bound is weakest
// after Brent's search has ended, once the bound lies within value_tolerance plus four times
// the values' error of the lowest value. The obstacle barriers are norms of affine maps minus
// one, hence convex along any segment. It needs values only, which keeps it independent of any
// gradient code: the certificate uses it.
template <class Function>
SegmentMinimum convex_minimum_on_unit_interval(const Function& f, const ValueAccuracy& accuracy = {},
                                               double value_tolerance = 1e-12) {
  constexpr double golden_fraction = 0.3819660112501051;  // (3 - sqrt(5)) / 2
  constexpr double tolerance = 1e-12;                      // Brent's, on s
  const double relative = std::sqrt(std::numeric_limits<double>::epsilon());
  ConvexSamples samples;
  SegmentMinimum best{std::numeric_limits<double>::infinity(), 0.0};
  const auto evaluate = [&](double s) {
    const double value = f(s);
    samples.add(s, value);
    if (value < best.value) best = {value, s};
    return value;
  };
  double bound = 0.0;
  const auto tight = [&]() {
    bound = samples.lower_bound(accuracy);
    return std::isnan(bound) || best.value - bound <= value_tolerance + 4.0 * accuracy.error(best.value);
  };
  const double at_start = evaluate(0.0), at_end = evaluate(1.0);
  if (!std::isfinite(at_start) || !std::isfinite(at_end)) return {std::numeric_limits<double>::quiet_NaN(), 0.0};
  if (evaluate(relative) >= at_start - 2.0 * accuracy.error(at_start)) {
    evaluate(2.0 * relative);
    if (tight()) return {bound, best.parameter};
  }
  if (evaluate(1.0 - relative) >= at_end - 2.0 * accuracy.error(at_end)) {
    evaluate(1.0 - 2.0 * relative);
    if (tight()) return {bound, best.parameter};
  }
  double a = 0.0, b = 1.0;
  // x the best point so far, w the second best, v the previous w.
  double x = a + golden_fraction * (b - a), w = x, v = x;
  double fx = evaluate(x), fw = fx, fv = fx;
  double step = 0.0, previous = 0.0;  // the last step and the one before it
  while (!samples.full()) {
    const double middle = 0.5 * (a + b);
    const double tol = relative * std::abs(x) + tolerance, tol2 = 2.0 * tol;
    if (std::abs(x - middle) <= tol2 - 0.5 * (b - a)) break;
    bool parabolic = false;
    if (std::abs(previous) > tol) {
      // The parabola's vertex is at x + p / q.
      const double r = (x - w) * (fx - fv);
      double q = (x - v) * (fx - fw);
      double p = (x - v) * q - (x - w) * r;
      q = 2.0 * (q - r);
      if (q > 0.0) {
        p = -p;
      } else {
        q = -q;
      }
      const double before_last = previous;
      previous = step;
      if (std::abs(p) < std::abs(0.5 * q * before_last) && p > q * (a - x) && p < q * (b - x)) {
        step = p / q;
        const double u = x + step;
        if (u - a < tol2 || b - u < tol2) step = x < middle ? tol : -tol;
        parabolic = true;
      }
    }
    if (!parabolic) {
      previous = (x < middle ? b : a) - x;
      step = golden_fraction * previous;
    }
    const double u = x + (std::abs(step) >= tol ? step : (step > 0.0 ? tol : -tol));
    const double fu = evaluate(u);
    if (!std::isfinite(fu)) break;
    if (fu <= fx) {
      (u < x ? b : a) = x;
      v = w;
      fv = fw;
      w = x;
      fw = fx;
      x = u;
      fx = fu;
    } else {
      (u < x ? a : b) = u;
      if (fu <= fw || w == x) {
        v = w;
        fv = fw;
        w = u;
        fw = fu;
      } else if (fu <= fv || v == x || v == w) {
        v = u;
        fv = fu;
      }
    }
  }
  while (!tight() && !samples.full()) {
    const double point = samples.refinement_point();
    if (std::isnan(point)) break;
    evaluate(point);
  }
  return {bound, best.parameter};
}

// A local minimiser over tau in [0, 1] of a smooth phi, from its values and slopes at the ends
// and slope(tau, curvature), which returns phi'(tau) and sets phi''(tau): an end whose slope
// points outwards (the lower end where both do), else the root of phi' that the ends bracket,
// by Newton's method safeguarded with bisection. For a convex phi that is its minimiser; the
// solver's segment rows use it where phi'' has a closed form (superellipses of exponent 4, the
// bounds along a double integrator's bowed path).
template <class Slope>
double bracketed_minimiser(double start_value, double start_slope, double end_value, double end_slope,
                           Slope&& slope) {
  const bool start_rises = start_slope >= 0.0, end_falls = end_slope <= 0.0;
  if (start_rises && end_falls) return start_value <= end_value ? 0.0 : 1.0;
  if (start_rises) return 0.0;
  if (end_falls) return 1.0;
  double lower = 0.0, upper = 1.0, tau = start_slope / (start_slope - end_slope);
  for (int iteration = 0; iteration < 200; ++iteration) {
    double curvature = 0.0;
    const double q = slope(tau, curvature);
    if (q == 0.0 || !std::isfinite(q)) return tau;
    (q < 0.0 ? lower : upper) = tau;
    double next = curvature > 0.0 ? tau - q / curvature : 0.5 * (lower + upper);
    if (!(next > lower && next < upper)) next = 0.5 * (lower + upper);
    if (std::abs(next - tau) <= 1e-15 || upper - lower <= 1e-15) return next;
    tau = next;
  }
  return tau;
}

// The same minimum from slopes, given the values and slopes at both ends; slope_at(s, slope)
// returns f(s) and sets f'(s). A convex function's minimum sits at an end whose slope points
// outwards, else at the root of the non-decreasing slope, which the Illinois variant of
// regula falsi brackets superlinearly (Dowell and Jarratt, BIT 11, 1971): a handful of
// evaluations where golden section needs about fifty. The solver's segment rows use it for
// superellipses of exponents other than 2 and 4, whose minimisers have no polynomial form
// (SuperellipseBarrier::segment_minimiser). Convexity bounds the error of a point s
// inside the bracket [a, b] by |f'(s)| (b - a), so the search stops once that falls below
// value_tolerance.
template <class SlopeAt>
SegmentMinimum convex_minimum_from_slopes(double start_value, double start_slope, double end_value, double end_slope,
                                          const SlopeAt& slope_at, double value_tolerance = 1e-13) {
  if (start_slope >= 0.0) return {start_value, 0.0};
  if (end_slope <= 0.0) return {end_value, 1.0};
  double a = 0.0, b = 1.0, slope_a = start_slope, slope_b = end_slope;
  SegmentMinimum best = start_value <= end_value ? SegmentMinimum{start_value, 0.0} : SegmentMinimum{end_value, 1.0};
  int replaced_side = 0;  // which end the last step moved (-1 a, +1 b)
  for (int iteration = 0; iteration < 200; ++iteration) {
    double s = (a * slope_b - b * slope_a) / (slope_b - slope_a);
    // A slope that jumps (through an obstacle's centre) can stall the secant; bisect then.
    if (!(s > a && s < b) || iteration >= 40) s = 0.5 * (a + b);
    double slope = 0.0;
    const double value = slope_at(s, slope);
    if (value < best.value) best = {value, s};
    if (std::abs(slope) * (b - a) <= value_tolerance || !(b - a > 1e-15)) break;
    if (slope < 0.0) {
      a = s;
      slope_a = slope;
      if (replaced_side == -1) slope_b *= 0.5;
      replaced_side = -1;
    } else {
      b = s;
      slope_b = slope;
      if (replaced_side == 1) slope_a *= 0.5;
      replaced_side = 1;
    }
  }
  return best;
}

}  // namespace sceto::detail
