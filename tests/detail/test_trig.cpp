#include <cmath>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include <sceto/detail/trig.hpp>

TEST_CASE("sincos_pi agrees with libm to 2e-15 over a wide range") {
  std::mt19937 rng(41);
  std::uniform_real_distribution<double> u(-50.0, 50.0);
  // 1003 values: not a multiple of any vector width, so the loop tail is exercised.
  std::vector<double> w(1003), c(w.size()), s(w.size());
  for (double& v : w) v = u(rng);
  // Points where the range reduction switches branches.
  const double special[] = {0.0, -0.0, 0.5, -0.5, 1.0, -1.0, 1.5, 2.0, 0.25, 0.75, 1e-300, 12345.5};
  for (std::size_t i = 0; i < std::size(special); ++i) w[i] = special[i];
  sceto::detail::sincos_pi(w.data(), c.data(), s.data(), static_cast<long>(w.size()));
  double worst = 0.0;
  for (std::size_t i = 0; i < w.size(); ++i) {
    // Reference: reduce exactly first, since std::cos(pi * w) itself loses accuracy for large w.
    const double r = w[i] - 2.0 * std::round(w[i] / 2.0);
    worst = std::max({worst, std::abs(c[i] - std::cos(M_PI * r)), std::abs(s[i] - std::sin(M_PI * r))});
  }
  CHECK(worst < 2e-15);
  CHECK(c[0] == 1.0);
  CHECK(s[0] == 0.0);
  CHECK(c[4] == -1.0);
  CHECK(std::abs(c[2]) < 1e-16);
  CHECK(s[2] == Approx(1.0).epsilon(1e-16));
  CHECK(s[3] == Approx(-1.0).epsilon(1e-16));
}

TEST_CASE("sincos_pi of a single value") {
  double c = 0.0, s = 0.0;
  sceto::detail::sincos_pi(1.0 / 3.0, c, s);
  CHECK(c == Approx(0.5).epsilon(1e-15));
  CHECK(s == Approx(std::sqrt(3.0) / 2.0).epsilon(1e-15));
#ifndef __FAST_MATH__
  sceto::detail::sincos_pi(std::nan(""), c, s);
  CHECK(std::isnan(c));
  CHECK(std::isnan(s));
#endif
}
