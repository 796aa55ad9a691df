#include "allocation_counter.hpp"

#include <atomic>
#include <cstdlib>
#include <new>

// Every non-aligned form of operator new and delete is replaced, so that each allocation and
// its release go through the same malloc and free.

namespace {
std::atomic<int> active_counters{0};
std::atomic<long> allocations{0};
}  // namespace

void* operator new(std::size_t size) {
  if (active_counters.load(std::memory_order_relaxed) > 0) allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  if (active_counters.load(std::memory_order_relaxed) > 0) allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(size == 0 ? 1 : size);
}
void* operator new[](std::size_t size, const std::nothrow_t& tag) noexcept { return operator new(size, tag); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }

namespace sceto_test {

AllocationCounter::AllocationCounter() {
  allocations = 0;
  ++active_counters;
}
AllocationCounter::~AllocationCounter() { --active_counters; }
long AllocationCounter::count() const { return allocations.load(); }

}  // namespace sceto_test
