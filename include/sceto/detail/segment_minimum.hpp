#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

namespace sceto::detail {

struct SegmentMinimum {
  double value;
  double parameter;  // where on [0, 1] the minimum lies
};

// A lower bound on min f over [lower, upper] for convex f, from its values at lower < x <
// upper: f lies above each chord's line outside the chord, so above the line through x and
// upper on [lower, x] and above the line through lower and x on [x, upper].
inline double convex_lower_bound(double lower, double f_lower, double x, double f_x, double upper, double f_upper) {
  double bound = f_x;
  if (upper > x) bound = std::min(bound, f_x - (x - lower) * std::max(0.0, (f_upper - f_x) / (upper - x)));
  if (x > lower) bound = std::min(bound, f_x - (upper - x) * std::max(0.0, (f_lower - f_x) / (x - lower)));
  return bound;
}

// Minimum over s in [0, 1] of a convex function from its values alone, by Brent's method
// (Algorithms for Minimization without Derivatives, 1973, chapter 5): a parabola through the
// three best points so far where its vertex falls inside the bracket and the steps shrink fast
// enough, a golden-section step where not. Near a smooth minimum the parabolas converge
// superlinearly, in about ten evaluations where golden section takes fifty; at a kink (a
// segment through an obstacle's centre) the golden steps still shrink the bracket. Most
// segments are least at an end, which golden steps would only creep up to: a convex function
// that does not fall from an end within sqrt(machine epsilon) of it is non-decreasing beyond,
// so that end is the minimum, with no search. The minimiser is found to within
// sqrt(machine epsilon) (|s| + 1) + tolerance, as closely as values can place a smooth minimum,
// whose value is then exact to rounding. The value returned is a lower bound on the minimum,
// from convexity and the values around the point found (convex_lower_bound): a long segment
// curves so fast along s that its value a sqrt(machine epsilon) away from the minimiser can be
// well above the minimum, and a safety check must not take that for the minimum. The obstacle
// barriers are norms of affine maps minus one, hence convex along any segment. It needs values
// only, which keeps it independent of any gradient code: the certificate uses it.
template <class Function>
SegmentMinimum convex_minimum_on_unit_interval(const Function& f, double tolerance = 1e-12) {
  constexpr double golden_fraction = 0.3819660112501051;  // (3 - sqrt(5)) / 2
  const double relative = std::sqrt(std::numeric_limits<double>::epsilon());
  const double at_start = f(0.0), at_end = f(1.0);
  // The minimiser lies in [0, relative]; the line through relative and 2 relative bounds f
  // there from below.
  const double near_start = f(relative);
  if (near_start >= at_start) return {std::min(at_start, 2.0 * near_start - f(2.0 * relative)), 0.0};
  const double near_end = f(1.0 - relative);
  if (near_end >= at_end) return {std::min(at_end, 2.0 * near_end - f(1.0 - 2.0 * relative)), 1.0};
  double a = 0.0, b = 1.0;
  // x the best point so far, w the second best, v the previous w.
  double x = a + golden_fraction * (b - a), w = x, v = x;
  double fx = f(x), fw = fx, fv = fx;
  double step = 0.0, previous = 0.0;  // the last step and the one before it
  for (int iteration = 0; iteration < 200; ++iteration) {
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
    const double fu = f(u);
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
  // The minimiser lies in [a, b], around x.
  const double f_a = a == 0.0 ? at_start : f(a), f_b = b == 1.0 ? at_end : f(b);
  return {std::min({convex_lower_bound(a, f_a, x, fx, b, f_b), at_start, at_end}), x};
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
