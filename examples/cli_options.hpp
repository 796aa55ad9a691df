#pragma once

// What the example programs' command lines share beyond CLI11 itself.

#include <string>

#include <CLI/CLI.hpp>

namespace sceto_examples {

// Refuses an empty value ("--gamma ''", or an unset shell variable) for a numeric option, which
// CLI11 would read as 0 and the program then report as "got 0".
inline const CLI::Validator& non_empty_value() {
  static const CLI::Validator validator(
      [](std::string& value) { return value.empty() ? std::string("the value is empty") : std::string(); }, "", "");
  return validator;
}

}  // namespace sceto_examples
