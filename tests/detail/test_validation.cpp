#include <cmath>
#include <cstdlib>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include <catch2/catch.hpp>

#include <Eigen/Core>

#include <sceto/detail/validation.hpp>

using Catch::Matchers::Contains;
using sceto::detail::format_number;

TEST_CASE("numbers in messages read as the user wrote them") {
  CHECK(format_number(-0.1) == "-0.1");
  CHECK(format_number(0.2) == "0.2");
  CHECK(format_number(1.5) == "1.5");
  CHECK(format_number(-1e-9) == "-1e-09");
  CHECK(format_number(0.0) == "0");
  CHECK(format_number(10.0) == "10");
  CHECK(format_number(100000.0) == "100000");
  CHECK(format_number(-2500.0) == "-2500");
  CHECK(format_number(1e20) == "1e+20");
  // A value that no short decimal gives keeps the digits that tell it apart.
  CHECK(format_number(0.1 + 0.2) == "0.30000000000000004");
  CHECK(format_number(std::numeric_limits<double>::infinity()) == "inf");
  CHECK(format_number(std::numeric_limits<double>::quiet_NaN()) == "nan");
}

TEST_CASE("every formatted number reads back as the same double") {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-300, 300);
  for (int i = 0; i < 2000; ++i) {
    const double value = std::ldexp(mantissa(rng), exponent(rng));
    const std::string text = format_number(value);
    INFO(text);
    CHECK(std::strtod(text.c_str(), nullptr) == value);
  }
  const double smallest = std::numeric_limits<double>::denorm_min();
  CHECK(std::strtod(format_number(smallest).c_str(), nullptr) == smallest);
  const double largest = std::numeric_limits<double>::max();
  CHECK(std::strtod(format_number(largest).c_str(), nullptr) == largest);
}

TEST_CASE("the checks name what they reject and the value") {
  CHECK_THROWS_WITH(sceto::detail::require_positive(-0.1, "Problem", "dt"),
                    Contains("Problem: dt must be positive") && Contains("got -0.1"));
  CHECK_THROWS_WITH(sceto::detail::require_finite(std::nan(""), "Problem", "goal"), Contains("goal must be finite, got nan"));
  const Eigen::Vector3d values(1.0, 2.0, std::numeric_limits<double>::infinity());
  CHECK_THROWS_AS(sceto::detail::require_finite(values, "Problem", "start"), std::invalid_argument);
  CHECK_THROWS_WITH(sceto::detail::require_finite(values, "Problem", "start"), Contains("start[2] must be finite, got inf"));
  CHECK_NOTHROW(sceto::detail::require_positive(0.1, "Problem", "dt"));
  CHECK_NOTHROW(sceto::detail::require_finite(Eigen::Vector3d(1.0, 2.0, 3.0), "Problem", "start"));
}
