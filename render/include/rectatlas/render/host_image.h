// Images on the host: RGBA float texels, rows top first (row 0 is texture row v in [0, 1/h)),
// the format every render/ read-back and every CPU reference uses. Also the exact GPU bilinear
// lookup, the reference of the known-answer tests and of the texture-space seam check.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

namespace rectatlas::render {

struct HostImage {
  uint32_t width = 0, height = 0;
  std::vector<float> texels;  // 4 floats per texel, row-major, rows top first

  HostImage() = default;
  HostImage(uint32_t w, uint32_t h, glm::vec4 fill = glm::vec4(0.0f));
  glm::vec4 at(uint32_t x, uint32_t y) const {
    const float* t = texels.data() + (size_t(y) * width + x) * 4;
    return {t[0], t[1], t[2], t[3]};
  }
  void set(uint32_t x, uint32_t y, glm::vec4 v) {
    float* t = texels.data() + (size_t(y) * width + x) * 4;
    t[0] = v.x, t[1] = v.y, t[2] = v.z, t[3] = v.w;
  }
  size_t texelCount() const { return size_t(width) * height; }
};

// 8-bit UNORM conversion: round(clamp(v, 0, 1) * 255), and back as v / 255 (exact in float).
std::vector<uint8_t> toRgba8(const HostImage& image);
HostImage fromRgba8(uint32_t width, uint32_t height, std::span<const uint8_t> rgba);
// Every texel rounded to the nearest 8-bit value, as an RGBA8 texture stores it.
HostImage quantizeTo8Bit(const HostImage& image);

// The bilinear lookup a GPU performs with CLAMP_TO_EDGE and normalized coordinates, in double:
// x = u * width - 0.5, i = floor(x), a = x - i, texels i and i + 1 clamped to the edge (same in y).
glm::dvec4 sampleBilinear(const HostImage& image, glm::dvec2 uv);

// CPU MIP chain by 2x2 box filter: level n + 1 has size max(1, floor(size_n / 2)) and texel (x, y)
// is the mean of texels (2x .. 2x+1, 2y .. 2y+1) of level n, clamped to the edge. For sizes that
// halve evenly this is exactly what a linear blit to half size computes; for odd sizes it is not
// (a blit resamples at 2.5-texel steps, the box drops the last row/column) and the two differ.
// roundTo8Bit: each level is rounded to 8 bits before the next is made, as an RGBA8 chain stores it.
// levels = 0: down to 1x1.
std::vector<HostImage> cpuMipChain(const HostImage& level0, uint32_t levels, bool roundTo8Bit);

}  // namespace rectatlas::render
