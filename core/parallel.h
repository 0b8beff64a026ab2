// Threads for the CPU stages, and contiguous work split over them. A stage
// whose chunks each write their own results, merged in chunk order, gives
// the same output on any number of threads.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <functional>
#include <memory>
#include <thread>
#include <vector>

namespace penrelief {

// The machine's hardware threads, at most 8.
inline int StageThreads() {
  return std::clamp(static_cast<int>(std::thread::hardware_concurrency()), 1, 8);
}

// Threads for a pass over n independent elements: the stage's where there are
// `perThread` or more, else the caller's alone (a thread costs more than it saves).
inline int ThreadsFor(size_t n, size_t perThread = size_t{1} << 16) {
  return n < perThread ? 1 : StageThreads();
}

// The first item of each of `runs` runs of items 0..n - 1 with about equal
// weight, then n: run k is items cut[k]..cut[k + 1] - 1. weightBefore(i) is
// the weight of items 0..i - 1, nondecreasing; a run starts at the first item
// whose weight before reaches its share.
template <typename WeightBefore>
std::vector<size_t> EqualRuns(size_t n, size_t runs, WeightBefore weightBefore) {
  runs = std::max<size_t>(runs, 1);
  std::vector<size_t> cut(runs + 1, n);
  cut[0] = 0;
  const size_t total = weightBefore(n);
  for (size_t k = 1, i = 0; k < runs; ++k) {
    while (i < n && weightBefore(i) < total * k / runs) ++i;
    cut[k] = i;
  }
  return cut;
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

// Calls first() and second(): on two threads when `threads` > 1, else in
// turn on the caller's. What either throws is rethrown once both are done.
template <typename First, typename Second>
void BothOf(int threads, First&& first, Second&& second) {
  ForEachChunk(2, threads > 1 ? 2 : 1, [&](size_t, size_t begin, size_t end) {
    for (size_t part = begin; part < end; ++part) part == 0 ? first() : second();
  });
}

// Items 0..n - 1 made on `threads` threads of their own, claimed in order,
// while the caller takes them in order as they come: Wait(i) returns once
// item i is made (a consumer, say a file being written, works beside the
// makers). What make(i) throws, Wait(i) rethrows. The destructor stops the
// claiming and joins the threads.
class InOrder {
 public:
  InOrder(size_t n, int threads, std::function<void(size_t)> make)
      : make_(std::move(make)), n_(n), state_(std::make_unique<std::atomic<uint8_t>[]>(n)) {
    for (size_t i = 0; i < n; ++i) state_[i].store(kPending, std::memory_order_relaxed);
    const size_t t = std::min<size_t>(static_cast<size_t>(std::max(threads, 1)), n);
    try {
      for (size_t k = 0; k < t; ++k) workers_.emplace_back([this] { Work(); });
    } catch (...) {  // a thread that cannot start: the others are joined first
      stop_.store(true);
      for (std::thread& w : workers_) w.join();
      throw;
    }
  }
  InOrder(const InOrder&) = delete;
  InOrder& operator=(const InOrder&) = delete;
  ~InOrder() {
    stop_.store(true);
    for (std::thread& t : workers_) t.join();
  }

  void Wait(size_t i) {
    state_[i].wait(kPending, std::memory_order_acquire);
    if (state_[i].load(std::memory_order_acquire) == kFailed) std::rethrow_exception(errors_[i]);
  }

 private:
  static constexpr uint8_t kPending = 0, kMade = 1, kFailed = 2;

  void Work() {
    for (size_t i; !stop_.load(std::memory_order_relaxed) && (i = next_.fetch_add(1)) < n_;) {
      uint8_t state = kMade;
      try {
        make_(i);
      } catch (...) {
        errors_[i] = std::current_exception();
        state = kFailed;
        stop_.store(true);  // later items are not claimed; the caller stops at this one
      }
      state_[i].store(state, std::memory_order_release);
      state_[i].notify_all();
    }
  }

  std::function<void(size_t)> make_;
  size_t n_;
  std::unique_ptr<std::atomic<uint8_t>[]> state_;
  std::vector<std::exception_ptr> errors_ = std::vector<std::exception_ptr>(n_);
  std::atomic<size_t> next_{0};
  std::atomic<bool> stop_{false};
  std::vector<std::thread> workers_;
};

}  // namespace penrelief
