#pragma once

namespace sceto_test {

// Counts the heap allocations made through global operator new while an instance is alive.
// Only programs that link allocation_counter.cpp have the counting operator new.
class AllocationCounter {
 public:
  AllocationCounter();
  ~AllocationCounter();
  AllocationCounter(const AllocationCounter&) = delete;
  AllocationCounter& operator=(const AllocationCounter&) = delete;

  long count() const;
};

}  // namespace sceto_test
