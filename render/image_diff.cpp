// Image differences, masks around cuts, heat maps and image files.
#include "rectatlas/render/image_diff.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include <OpenImageIO/imageio.h>

#include "rectatlas/core/check.h"
#include "rectatlas/core/errors.h"

namespace rectatlas::render {

ScalarImage absDifference(const HostImage& a, const HostImage& b) {
  RA_CHECK_EQ(a.width, b.width);
  RA_CHECK_EQ(a.height, b.height);
  ScalarImage d{a.width, a.height, std::vector<float>(a.texelCount())};
  for (size_t i = 0; i < d.values.size(); ++i) {
    float worst = 0;
    for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(a.texels[i * 4 + c] - b.texels[i * 4 + c]));
    d.values[i] = worst;
  }
  return d;
}

ErrorStats errorStats(const ScalarImage& values, std::span<const uint8_t> mask) {
  RA_CHECK(mask.empty() || mask.size() == values.values.size());
  std::vector<float> picked;
  for (size_t i = 0; i < values.values.size(); ++i)
    if ((mask.empty() || mask[i]) && !std::isnan(values.values[i])) picked.push_back(values.values[i]);
  ErrorStats s;
  s.count = picked.size();
  if (picked.empty()) return s;
  double sum = 0;
  for (float v : picked) sum += v;
  s.mean = sum / double(picked.size());
  const size_t rank = size_t(std::ceil(0.99 * double(picked.size())));  // 1-based
  std::nth_element(picked.begin(), picked.begin() + (rank - 1), picked.end());
  s.p99 = picked[rank - 1];
  s.max = *std::max_element(picked.begin(), picked.end());
  return s;
}

ScalarImage distanceToCut(const HostImage& patch, float maxDistance) {
  const int w = int(patch.width), h = int(patch.height);
  const int r = int(std::ceil(maxDistance));
  const float inf = std::numeric_limits<float>::infinity();
  ScalarImage d{patch.width, patch.height, std::vector<float>(patch.texelCount(), inf)};
  auto covered = [&](int x, int y) { return patch.texels[(size_t(y) * w + x) * 4 + 3] > 0.5f; };
  auto id = [&](int x, int y) { return patch.texels[(size_t(y) * w + x) * 4]; };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (!covered(x, y)) continue;
      const float mine = id(x, y);
      float best = inf;
      for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx) {
          const int qx = x + dx, qy = y + dy;
          if (qx < 0 || qy < 0 || qx >= w || qy >= h || !covered(qx, qy) || id(qx, qy) == mine) continue;
          const float dist = std::sqrt(float(dx * dx + dy * dy));
          if (dist <= maxDistance) best = std::min(best, dist);
        }
      d.values[size_t(y) * w + x] = best;
    }
  return d;
}

CutMasks cutMasks(const HostImage& patch, float bandPixels, float interiorMinPixels) {
  const float interiorFrom = std::max(bandPixels, interiorMinPixels);
  const ScalarImage d = distanceToCut(patch, interiorFrom);
  CutMasks m{std::vector<uint8_t>(d.values.size()), std::vector<uint8_t>(d.values.size())};
  for (size_t i = 0; i < d.values.size(); ++i) {
    const bool covered = patch.texels[i * 4 + 3] > 0.5f;
    m.band[i] = covered && d.values[i] <= bandPixels;
    m.interior[i] = covered && d.values[i] > interiorFrom;
  }
  return m;
}

HostImage heatMap(const ScalarImage& values, float maxValue) {
  RA_CHECK_GT(maxValue, 0.0f);
  static const glm::vec3 stops[5] = {{0, 0, 0}, {0, 0, 1}, {1, 0, 0}, {1, 1, 0}, {1, 1, 1}};
  HostImage out(values.width, values.height);
  for (size_t i = 0; i < values.values.size(); ++i) {
    const float v = values.values[i];
    glm::vec3 c(0.5f);
    if (std::isfinite(v)) {
      const float t = std::clamp(v / maxValue, 0.0f, 1.0f) * 4.0f;
      const int k = std::min(int(t), 3);
      c = glm::mix(stops[k], stops[k + 1], t - float(k));
    }
    out.set(uint32_t(i % values.width), uint32_t(i / values.width), glm::vec4(c, 1.0f));
  }
  return out;
}

void writePng(const std::string& path, const HostImage& image) {
  RA_CHECK(image.width > 0 && image.height > 0);
  const std::vector<uint8_t> bytes = toRgba8(image);
  std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create(path);
  if (!out) throw core::IoError(path + ": cannot write an image of this type (" + OIIO::geterror() + ")");
  OIIO::ImageSpec spec(int(image.width), int(image.height), 4, OIIO::TypeDesc::UINT8);
  // Texels are stored as given: no premultiplication by alpha on the way out (or in, below), so a
  // texel with alpha 0 keeps its colour (atlas padding, coverage masks).
  spec.attribute("oiio:UnassociatedAlpha", 1);
  if (!out->open(path, spec) || !out->write_image(OIIO::TypeDesc::UINT8, bytes.data()) || !out->close())
    throw core::IoError(path + ": cannot write PNG: " + out->geterror());
}

HostImage readImageFile(const std::string& path) {
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::open(path, &config);
  if (!in) throw core::IoError(path + ": cannot read image: " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0 || spec.width > 65536 || spec.height > 65536)
    throw core::IoError(path + ": image size " + std::to_string(spec.width) + "x" + std::to_string(spec.height) +
                        " is out of range");
  const int channels = spec.nchannels;
  std::vector<float> raw(size_t(spec.width) * spec.height * channels);
  if (!in->read_image(0, 0, 0, channels, OIIO::TypeDesc::FLOAT, raw.data()))
    throw core::IoError(path + ": cannot read image: " + in->geterror());
  in->close();
  HostImage image(uint32_t(spec.width), uint32_t(spec.height));
  for (size_t i = 0; i < image.texelCount(); ++i) {
    const float* p = raw.data() + i * channels;
    glm::vec4 v(1.0f);
    if (channels < 3) v = glm::vec4(glm::vec3(p[0]), channels == 2 ? p[1] : 1.0f);
    else v = glm::vec4(p[0], p[1], p[2], channels >= 4 ? p[3] : 1.0f);
    image.set(uint32_t(i % image.width), uint32_t(i / image.width), v);
  }
  return image;
}

}  // namespace rectatlas::render
