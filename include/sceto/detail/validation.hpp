#pragma once

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include <Eigen/Core>

namespace sceto::detail {

// Formats a value the way messages show it: full precision, so that the user can
// find the offending number in their input.
inline std::string format_number(double value) {
  std::ostringstream out;
  out.precision(17);
  out << value;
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
