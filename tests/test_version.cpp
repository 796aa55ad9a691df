#include <string>

#include <catch2/catch.hpp>

#include <sceto/version.hpp>

TEST_CASE("version macros match the CMake project version") {
  const std::string macros = std::to_string(SCETO_VERSION_MAJOR) + "." + std::to_string(SCETO_VERSION_MINOR) +
                             "." + std::to_string(SCETO_VERSION_PATCH);
  CHECK(macros == SCETO_PROJECT_VERSION);
  CHECK(sceto::version.major == SCETO_VERSION_MAJOR);
  CHECK(sceto::version.minor == SCETO_VERSION_MINOR);
  CHECK(sceto::version.patch == SCETO_VERSION_PATCH);
}
