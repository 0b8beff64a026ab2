// Wall-clock stage timer for stats and benchmarks (never asserted on in tests).
#pragma once

#include <chrono>

namespace penrelief {

// Seconds on the monotonic clock, for deadlines and pacing.
inline double SteadySeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

class Timer {
 public:
  Timer() : start_(std::chrono::steady_clock::now()) {}
  // Seconds since construction or the last Lap().
  double Lap() {
    auto now = std::chrono::steady_clock::now();
    double s = std::chrono::duration<double>(now - start_).count();
    start_ = now;
    return s;
  }
  double Seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::chrono::steady_clock::time_point start_;
};

}  // namespace penrelief
