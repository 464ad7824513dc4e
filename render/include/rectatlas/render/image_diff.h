// Image comparison for the seam verification (DESIGN.md): per-pixel absolute difference, error
// statistics within a mask (the band around cuts against the interior of patches), the screen
// distance to the nearest cut from the patch attachment, heat maps, and PNG in and out through
// OpenImageIO.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "rectatlas/render/host_image.h"

namespace rectatlas::render {

// One float per pixel, rows top first.
struct ScalarImage {
  uint32_t width = 0, height = 0;
  std::vector<float> values;
  float at(uint32_t x, uint32_t y) const { return values[size_t(y) * width + x]; }
};

// max over R, G, B of |a - b| per pixel (alpha is coverage, not signal). Sizes must match.
ScalarImage absDifference(const HostImage& a, const HostImage& b);

struct ErrorStats {
  size_t count = 0;  // pixels in the mask
  double mean = 0;
  double p99 = 0;    // nearest rank: the ceil(0.99 n)-th smallest value
  double max = 0;
};
// Statistics of `values` over the pixels where mask != 0 (an empty mask: every pixel).
// NaN values are skipped. count = 0 gives all zeros.
ErrorStats errorStats(const ScalarImage& values, std::span<const uint8_t> mask = {});

// Distance in pixels from each pixel centre to the nearest pixel centre whose patch id differs,
// both covered (patch attachment: x = id, w = 1 covered, clear value id -1). Adjacent pixels on two
// sides of a cut both get 1. Pixels farther than maxDistance from any cut get +infinity, as do
// uncovered pixels. Cost: O(pixels * maxDistance^2).
ScalarImage distanceToCut(const HostImage& patch, float maxDistance);

// Covered pixels within bandPixels of a cut (band) and covered pixels farther than
// max(bandPixels, interiorMinPixels) from every cut (interior). Under magnification a defect in a
// boundary texel spreads one texel into the patch: an interiorMinPixels of one texel in pixels
// keeps that spread out of the interior reference.
struct CutMasks {
  std::vector<uint8_t> band;
  std::vector<uint8_t> interior;
};
CutMasks cutMasks(const HostImage& patch, float bandPixels = 2.0f, float interiorMinPixels = 0.0f);

// Colour ramp black -> blue -> red -> yellow -> white over [0, maxValue]; values above are white,
// NaN and +infinity grey. Alpha 1.
HostImage heatMap(const ScalarImage& values, float maxValue);

// 8-bit RGBA PNG, tone mapping = clamp to [0, 1], rounded (toRgba8). Throws core::IoError.
void writePng(const std::string& path, const HostImage& image);
// Any image OpenImageIO reads, as RGBA float in [0, 1] (grey -> RGB, missing alpha -> 1).
// Throws core::IoError naming the file.
HostImage readImageFile(const std::string& path);

}  // namespace rectatlas::render
