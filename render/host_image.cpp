// Host images, 8-bit conversion, the exact bilinear reference and the CPU box-filter MIP chain.
#include "rectatlas/render/host_image.h"

#include <algorithm>
#include <cmath>

#include "rectatlas/core/check.h"
#include "rectatlas/render/resources.h"

namespace rectatlas::render {

HostImage::HostImage(uint32_t w, uint32_t h, glm::vec4 fill) : width(w), height(h), texels(size_t(w) * h * 4) {
  for (size_t i = 0; i < texelCount(); ++i)
    for (int c = 0; c < 4; ++c) texels[i * 4 + c] = fill[c];
}

std::vector<uint8_t> toRgba8(const HostImage& image) {
  std::vector<uint8_t> out(image.texels.size());
  for (size_t i = 0; i < out.size(); ++i) {
    const float v = std::clamp(image.texels[i], 0.0f, 1.0f);  // NaN becomes 0 below
    out[i] = static_cast<uint8_t>(std::isnan(v) ? 0.0f : std::lround(v * 255.0f));
  }
  return out;
}

HostImage fromRgba8(uint32_t width, uint32_t height, std::span<const uint8_t> rgba) {
  RA_CHECK_EQ(rgba.size(), size_t(width) * height * 4);
  HostImage image(width, height);
  for (size_t i = 0; i < rgba.size(); ++i) image.texels[i] = float(rgba[i]) / 255.0f;
  return image;
}

HostImage quantizeTo8Bit(const HostImage& image) {
  const std::vector<uint8_t> bytes = toRgba8(image);
  return fromRgba8(image.width, image.height, bytes);
}

glm::dvec4 sampleBilinear(const HostImage& image, glm::dvec2 uv) {
  RA_CHECK(image.width > 0 && image.height > 0);
  const double x = uv.x * image.width - 0.5, y = uv.y * image.height - 0.5;
  const double fx = std::floor(x), fy = std::floor(y);
  const double ax = x - fx, ay = y - fy;
  auto clampX = [&](double i) { return uint32_t(std::clamp(i, 0.0, double(image.width - 1))); };
  auto clampY = [&](double i) { return uint32_t(std::clamp(i, 0.0, double(image.height - 1))); };
  const uint32_t x0 = clampX(fx), x1 = clampX(fx + 1), y0 = clampY(fy), y1 = clampY(fy + 1);
  const glm::dvec4 t00(image.at(x0, y0)), t10(image.at(x1, y0)), t01(image.at(x0, y1)), t11(image.at(x1, y1));
  return (1 - ay) * ((1 - ax) * t00 + ax * t10) + ay * ((1 - ax) * t01 + ax * t11);
}

std::vector<HostImage> cpuMipChain(const HostImage& level0, uint32_t levels, bool roundTo8Bit) {
  const uint32_t full = mipLevelCount(level0.width, level0.height);
  if (levels == 0) levels = full;
  RA_CHECK_LE(levels, full);
  std::vector<HostImage> chain;
  chain.push_back(roundTo8Bit ? quantizeTo8Bit(level0) : level0);
  for (uint32_t l = 1; l < levels; ++l) {
    const HostImage& src = chain.back();
    HostImage dst(std::max(1u, src.width / 2), std::max(1u, src.height / 2));
    for (uint32_t y = 0; y < dst.height; ++y)
      for (uint32_t x = 0; x < dst.width; ++x) {
        const uint32_t xa = std::min(2 * x, src.width - 1), xb = std::min(2 * x + 1, src.width - 1);
        const uint32_t ya = std::min(2 * y, src.height - 1), yb = std::min(2 * y + 1, src.height - 1);
        dst.set(x, y, 0.25f * (src.at(xa, ya) + src.at(xb, ya) + src.at(xa, yb) + src.at(xb, yb)));
      }
    chain.push_back(roundTo8Bit ? quantizeTo8Bit(dst) : std::move(dst));
  }
  return chain;
}

}  // namespace rectatlas::render
