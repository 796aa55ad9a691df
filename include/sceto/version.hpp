#pragma once

// sceto follows semantic versioning; the CMake package version matches these.
#define SCETO_VERSION_MAJOR 0
#define SCETO_VERSION_MINOR 1
#define SCETO_VERSION_PATCH 0

namespace sceto {

struct Version {
  int major;
  int minor;
  int patch;
};

inline constexpr Version version{SCETO_VERSION_MAJOR, SCETO_VERSION_MINOR, SCETO_VERSION_PATCH};

}  // namespace sceto
