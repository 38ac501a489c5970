// Counts what the global operator new is asked for (this test binary replaces it), so that tests
// can assert that refusing a hostile file allocated next to nothing: the counts in a file must be
// checked against the bytes present *before* anything is allocated for them.
#pragma once

#include <cstddef>
#include <cstdint>

namespace coddyac::test {

struct AllocationStats {
  uint64_t total_bytes = 0;    // sum of every request since reset
  uint64_t largest_bytes = 0;  // largest single request since reset
  uint64_t count = 0;
};

void reset_allocation_stats();
AllocationStats allocation_stats();

// Runs `body` and returns what it allocated.
template <class Body>
AllocationStats measure_allocations(Body&& body) {
  reset_allocation_stats();
  body();
  return allocation_stats();
}

}  // namespace coddyac::test
