// A minimal fork-join loop for the encoder. Work items are independent and write only their own
// outputs, so results never depend on the thread count.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <thread>
#include <vector>

namespace coddyac::cooker::geometry_detail {

template <class Fn>
void parallel_for(size_t count, unsigned threads, Fn&& fn) {
  unsigned workers = unsigned(std::min<size_t>(std::max(threads, 1u), count));
  if (workers <= 1) {
    for (size_t i = 0; i < count; ++i) fn(i);
    return;
  }
  std::atomic<size_t> next{0};
  auto run = [&] {
    for (size_t i = next.fetch_add(1); i < count; i = next.fetch_add(1)) fn(i);
  };
  std::vector<std::thread> pool;
  pool.reserve(workers - 1);
  for (unsigned t = 1; t < workers; ++t) pool.emplace_back(run);
  run();
  for (std::thread& thread : pool) thread.join();
}

}  // namespace coddyac::cooker::geometry_detail
