#pragma once

// Eigen's own heap use (product scratch, temporaries) is caught by its runtime malloc guard,
// which reports through eigen_assert; this makes that assertion throw in every build type.
// Include it before anything that includes Eigen.
#define EIGEN_RUNTIME_NO_MALLOC
#include <stdexcept>
#define eigen_assert(condition)                                                        \
  do {                                                                                 \
    if (!(condition)) throw std::logic_error("Eigen assertion failed: " #condition);  \
  } while (false)

#include <Eigen/Core>

#include "allocation_counter.hpp"

namespace sceto_test {

// Runs f with Eigen's malloc guard on, which throws std::logic_error on Eigen's heap use, and
// returns how many allocations went through operator new meanwhile.
template <class Function>
long heap_allocations(Function&& f) {
  const AllocationCounter counter;
  Eigen::internal::set_is_malloc_allowed(false);
  try {
    f();
  } catch (...) {
    Eigen::internal::set_is_malloc_allowed(true);
    throw;
  }
  Eigen::internal::set_is_malloc_allowed(true);
  return counter.count();
}

}  // namespace sceto_test
