// What a bake did, for DIR/report.json and the benchmarks: counts are exact integers summed over
// texel tiles, so they are the same at any thread count; seconds is wall time of the ray phase.
#pragma once

#include <cstdint>
#include <functional>

namespace rectatlas::bake {

struct BakeStats {
  uint64_t texels = 0;   // texels computed (kBaked; copies and midpoints are not traced)
  uint64_t rays = 0;     // rays traced
  uint64_t misses = 0;   // normal bake: texels whose rays hit nothing within the cage
  double seconds = 0;    // wall time of the tracing
  double raysPerSecond() const { return seconds > 0 ? double(rays) / seconds : 0.0; }
  // Adds another bake's figures (the texels, rays, misses and seconds of both).
  BakeStats& operator+=(const BakeStats& other) {
    texels += other.texels;
    rays += other.rays;
    misses += other.misses;
    seconds += other.seconds;
    return *this;
  }
};

// Called with the fraction of texels done (0..1), from one thread at a time, at most ~100 times.
using ProgressFn = std::function<void(double)>;

}  // namespace rectatlas::bake
