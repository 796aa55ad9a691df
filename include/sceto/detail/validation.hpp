#pragma once

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <string>

#include <Eigen/Core>

namespace sceto::detail {

// Formats a value the way messages show it: the fewest significant digits that read back as
// the same double, so that a user who wrote -0.1 finds -0.1 in the message, not
// -0.10000000000000001, and two different values never print alike.
// Values from 1 to 1e17 keep all their integer digits (10, not 1e+01).
inline std::string format_number(double value) {
  std::ostringstream out;
  const int integer_digits =
      std::isfinite(value) && std::abs(value) >= 1.0 ? static_cast<int>(std::floor(std::log10(std::abs(value)))) + 1 : 0;
  for (int digits = 1; digits <= 17; ++digits) {
    out.str("");
    out.precision(integer_digits <= 17 ? std::max(digits, integer_digits) : digits);
    out << value;
    if (!std::isfinite(value) || std::strtod(out.str().c_str(), nullptr) == value) break;
  }
  return out.str();
}

[[noreturn]] inline void throw_invalid(const std::string& what, const std::string& message) {
  throw std::invalid_argument(what + ": " + message);
}

inline void require_finite(double value, const std::string& what, const std::string& name) {
  if (!std::isfinite(value)) {
    throw_invalid(what, name + " must be finite, got " + format_number(value));
  }
}

template <class Derived>
void require_finite(const Eigen::DenseBase<Derived>& values, const std::string& what,
                    const std::string& name) {
  for (Eigen::Index i = 0; i < values.size(); ++i) {
    const double value = values.derived().coeff(i);
    if (!std::isfinite(value)) {
      throw_invalid(what, name + "[" + std::to_string(i) + "] must be finite, got " +
                              format_number(value));
    }
  }
}

inline void require_positive(double value, const std::string& what, const std::string& name) {
  if (!(std::isfinite(value) && value > 0.0)) {
    throw_invalid(what, name + " must be positive and finite, got " + format_number(value));
  }
}

}  // namespace sceto::detail
