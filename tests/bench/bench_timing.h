// Timing helpers shared by the benchmarks of tests/bench: wall seconds since a time point, and
// the best of three runs (the figure a benchmark prints against its same-process baseline).
#pragma once

#include <algorithm>
#include <chrono>

namespace rectatlas::bench {

using Clock = std::chrono::steady_clock;

inline double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

template <typename Fn>
double bestOf3(Fn&& fn) {
  double best = 1e300;
  for (int r = 0; r < 3; ++r) {
    const auto t0 = Clock::now();
    fn();
    best = std::min(best, secondsSince(t0));
  }
  return best;
}

}  // namespace rectatlas::bench
