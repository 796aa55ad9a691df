#pragma once

#include <algorithm>

namespace sceto::detail {

struct SegmentMinimum {
  double value;
  double parameter;  // where on [0, 1] the minimum lies
};

// Minimum over s in [0, 1] of a convex function, by golden-section search to `tolerance` in s.
// The obstacle barriers are norms of affine maps minus one, hence convex along any segment.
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

}  // namespace sceto::detail
