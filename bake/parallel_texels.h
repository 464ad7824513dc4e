// Private to bake/: the one parallel loop of every bake, over fixed tiles of the bake list
// (oneTBB). Tiles are fixed by the tile size alone, each texel is written by exactly one task and
// counters are integers summed at the end, so results do not depend on the thread count.
#pragma once

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <vector>

#include "rectatlas/bake/bake_stats.h"

namespace rectatlas::bake::detail {

// fn(texel, counters) runs once per texel of list; counters is a per-tile {rays, misses}.
struct TileCounters {
  uint64_t rays = 0, misses = 0;
};

template <typename Fn>
void forEachTexel(const std::vector<uint32_t>& list, uint32_t tileTexels, const ProgressFn& progress,
                  BakeStats& stats, Fn fn) {
  const auto t0 = std::chrono::steady_clock::now();
  const size_t tile = tileTexels == 0 ? 64 : tileTexels;
  const size_t tiles = (list.size() + tile - 1) / tile;
  std::atomic<uint64_t> rays{0}, misses{0};
  std::atomic<size_t> tilesDone{0};
  std::mutex progressMutex;
  size_t reportedStep = 0;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, tiles, 1), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t k = r.begin(); k != r.end(); ++k) {
      TileCounters counters;
      const size_t end = std::min(list.size(), (k + 1) * tile);
      for (size_t i = k * tile; i < end; ++i) fn(list[i], counters);
      rays += counters.rays;
      misses += counters.misses;
      const size_t done = ++tilesDone;
      if (progress) {
        const size_t step = done * 100 / tiles;
        std::lock_guard<std::mutex> lock(progressMutex);
        if (step > reportedStep) {
          reportedStep = step;
          progress(double(done) / double(tiles));
        }
      }
    }
  });
  stats.texels += list.size();
  stats.rays += rays;
  stats.misses += misses;
  stats.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace rectatlas::bake::detail
