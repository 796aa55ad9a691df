#pragma once

#include <algorithm>
#include <cmath>

namespace sceto::detail {

// cos(pi w) and sin(pi w) for n values at once. The ergodic metric needs one such pair per
// axis and sample, and libm's scalar sin and cos dominated its cost. This loop has no
// branches, so compilers vectorise it (at -O3, or -O2 -ftree-vectorize).
inline void sincos_pi(const double* w, double* cos_pi, double* sin_pi, long n) {
  constexpr double pi = 3.141592653589793238462643383279502884;
  for (long i = 0; i < n; ++i) {
    const double value = w[i];
    // r = w - 2 round(w / 2) lies in [-1, 1] and a = |r| in [0, 1]; folding a onto
    // [0, 1/2] by cos(pi a) = -cos(pi (1 - a)), sin(pi a) = sin(pi (1 - a)) leaves both
    // results non-negative, so their signs come back with copysign.
    // nearbyint, unlike an add-and-subtract rounding trick, survives -ffast-math, and
    // compiles to a vector rounding instruction where the target has one (SSE4.1 and later).
    const double r = value - 2.0 * std::nearbyint(0.5 * value);
    const double a = std::fabs(r);
    const double x = pi * std::min(a, 1.0 - a);
    const double x2 = x * x;
    // Taylor series on [0, pi/2] through x^21 and x^22: the first omitted terms are below
    // 2e-18, so the results agree with libm to a few ulps.
    const double sin_x =
        x * (1.0 + x2 * (-1.0 / 6.0 + x2 * (1.0 / 120.0 + x2 * (-1.0 / 5040.0 +
        x2 * (1.0 / 362880.0 + x2 * (-1.0 / 39916800.0 + x2 * (1.0 / 6227020800.0 +
        x2 * (-1.0 / 1307674368000.0 + x2 * (1.0 / 355687428096000.0 +
        x2 * (-1.0 / 121645100408832000.0 + x2 * (1.0 / 51090942171709440000.0)))))))))));
    const double cos_x =
        1.0 + x2 * (-1.0 / 2.0 + x2 * (1.0 / 24.0 + x2 * (-1.0 / 720.0 + x2 * (1.0 / 40320.0 +
        x2 * (-1.0 / 3628800.0 + x2 * (1.0 / 479001600.0 + x2 * (-1.0 / 87178291200.0 +
        x2 * (1.0 / 20922789888000.0 + x2 * (-1.0 / 6402373705728000.0 +
        x2 * (1.0 / 2432902008176640000.0 + x2 * (-1.0 / 1124000727777607680000.0)))))))))));
    cos_pi[i] = std::copysign(cos_x, 0.5 - a);
    sin_pi[i] = std::copysign(sin_x, r);
  }
}

// The same for a single value, for code that handles one point at a time.
inline void sincos_pi(double w, double& cos_pi, double& sin_pi) { sincos_pi(&w, &cos_pi, &sin_pi, 1); }

}  // namespace sceto::detail
