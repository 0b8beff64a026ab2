// Threads for the CPU stages, and contiguous work split over them. A stage
// whose chunks each write their own results, merged in chunk order, gives
// the same output on any number of threads.
#pragma once

#include <algorithm>
#include <cstddef>
#include <thread>
#include <vector>

namespace penrelief {

// The machine's hardware threads, at most 8.
inline int StageThreads() {
  return std::clamp(static_cast<int>(std::thread::hardware_concurrency()), 1, 8);
}

// Calls body(chunk, begin, end) for `chunks` contiguous, near-equal chunks of
// [0, n), each on its own thread (chunk 0 on the caller's). The body must not throw.
template <typename Body>
void ForEachChunk(size_t n, int chunks, Body&& body) {
  const size_t c =
      std::max<size_t>(1, std::min<size_t>(static_cast<size_t>(std::max(chunks, 1)), n));
  std::vector<std::thread> workers;
  for (size_t k = 1; k < c; ++k)
    workers.emplace_back([&body, k, n, c] { body(k, n * k / c, n * (k + 1) / c); });
  body(size_t{0}, size_t{0}, n / c);
  for (std::thread& t : workers) t.join();
}

}  // namespace penrelief
