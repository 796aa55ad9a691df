#pragma once

#include <algorithm>
#include <cmath>

namespace sceto::detail {

struct SegmentMinimum {
  double value;
  double parameter;  // where on [0, 1] the minimum lies
};

// Minimum over s in [0, 1] of a convex function, by golden-section search to `tolerance` in s.
// The obstacle barriers are norms of affine maps minus one, hence convex along any segment.
// It needs values only, which keeps it independent of any gradient code: the certificate uses it.
template <class Function>
SegmentMinimum convex_minimum_on_unit_interval(const Function& f, double tolerance = 1e-12) {
  constexpr double inverse_golden = 0.6180339887498949;
  double a = 0.0, b = 1.0;
  double c = b - inverse_golden * (b - a), d = a + inverse_golden * (b - a);
  double fc = f(c), fd = f(d);
  while (b - a > tolerance) {
    if (fc < fd) {
      b = d;
      d = c;
      fd = fc;
      c = b - inverse_golden * (b - a);
      fc = f(c);
    } else {
      a = c;
      c = d;
      fc = fd;
      d = a + inverse_golden * (b - a);
      fd = f(d);
    }
  }
  SegmentMinimum best{fc, c};
  if (fd < best.value) best = {fd, d};
  const double at_start = f(0.0), at_end = f(1.0);
  if (at_start <= best.value) best = {at_start, 0.0};
  if (at_end < best.value) best = {at_end, 1.0};
  return best;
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
