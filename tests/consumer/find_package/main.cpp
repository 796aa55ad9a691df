// Smallest program a user of the sceto package could write.  It touches only
// the version macros and one compile-time property of CosineBasis so that it
// keeps working as the rest of the API evolves: the point is to prove that the
// package delivers usable headers, not to test the library.
#include <sceto/sceto.hpp>

#include <cstdio>

#if !defined(SCETO_VERSION_MAJOR) || !defined(SCETO_VERSION_MINOR) || !defined(SCETO_VERSION_PATCH)
#error "<sceto/sceto.hpp> must define SCETO_VERSION_MAJOR, SCETO_VERSION_MINOR and SCETO_VERSION_PATCH"
#endif

int main() {
  int status = 0;

  // Keep in step with project(VERSION) in the top-level CMakeLists.txt.
  if (SCETO_VERSION_MAJOR != 0 || SCETO_VERSION_MINOR != 1 || SCETO_VERSION_PATCH != 0) {
    std::fprintf(stderr, "sceto.hpp reports version %d.%d.%d, expected 0.1.0\n",
                 SCETO_VERSION_MAJOR, SCETO_VERSION_MINOR, SCETO_VERSION_PATCH);
    status = 1;
  }

  // A two-dimensional basis with four modes per axis has 4 * 4 modes.
  sceto::CosineBasis<2, 4> basis;
  if (basis.num_modes != 16) {
    std::fprintf(stderr, "CosineBasis<2, 4>::num_modes is %d, expected 16\n",
                 static_cast<int>(basis.num_modes));
    status = 1;
  }

  return status;
}
