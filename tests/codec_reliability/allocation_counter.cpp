// Replacement global operator new / delete that count requests (see allocation_counter.h). They
// forward to malloc / free, which the sanitizers still intercept.
#include "allocation_counter.h"

#include <atomic>
#include <cstdlib>
#include <new>

namespace {

std::atomic<uint64_t> g_total{0}, g_largest{0}, g_count{0};

void* counted_allocation(std::size_t size) {
  g_total.fetch_add(size, std::memory_order_relaxed);
  g_count.fetch_add(1, std::memory_order_relaxed);
  uint64_t largest = g_largest.load(std::memory_order_relaxed);
  while (size > largest && !g_largest.compare_exchange_weak(largest, size, std::memory_order_relaxed)) {
  }
  return std::malloc(size ? size : 1);
}

}  // namespace

namespace coddyac::test {

void reset_allocation_stats() {
  g_total = 0;
  g_largest = 0;
  g_count = 0;
}

AllocationStats allocation_stats() { return AllocationStats{g_total.load(), g_largest.load(), g_count.load()}; }

}  // namespace coddyac::test

void* operator new(std::size_t size) {
  if (void* p = counted_allocation(size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) {
  if (void* p = counted_allocation(size)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t size, const std::nothrow_t&) noexcept { return counted_allocation(size); }
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept { return counted_allocation(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
