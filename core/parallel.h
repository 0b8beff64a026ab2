// Threads for the CPU stages, and contiguous work split over them. A stage
// whose chunks each write their own results, merged in chunk order, gives
// the same output on any number of threads.
#pragma once

#include <algorithm>
#include <cstddef>
#include <exception>
#include <thread>
#include <vector>

namespace penrelief {

// The machine's hardware threads, at most 8.
inline int StageThreads() {
  return std::clamp(static_cast<int>(std::thread::hardware_concurrency()), 1, 8);
}

// One thread's results beside the others' in a vector, on cache lines of its
// own: threads appending to neighbouring vectors would otherwise bounce the
// lines that hold their sizes between the cores.
template <typename T>
struct alignas(64) PerThread {
  T value;
};

// Calls body(chunk, begin, end) for `chunks` contiguous, near-equal chunks of
// [0, n), each on its own thread (chunk 0 on the caller's). What a chunk
// throws (std::bad_alloc, say) is rethrown here once all have finished.
template <typename Body>
void ForEachChunk(size_t n, int chunks, Body&& body) {
  const size_t c =
      std::max<size_t>(1, std::min<size_t>(static_cast<size_t>(std::max(chunks, 1)), n));
  std::vector<std::exception_ptr> failed(c);
  auto run = [&body, &failed, n, c](size_t k) {
    try {
      body(k, n * k / c, n * (k + 1) / c);
    } catch (...) {
      failed[k] = std::current_exception();
    }
  };
  std::vector<std::thread> workers;
  for (size_t k = 1; k < c; ++k) workers.emplace_back(run, k);
  run(0);
  for (std::thread& t : workers) t.join();
  for (const std::exception_ptr& e : failed)
    if (e) std::rethrow_exception(e);
}

}  // namespace penrelief
