// Seam consistency and dilation of baked images (bake_image.h; paper Fig. 13).
#include "rectatlas/bake/bake_image.h"

#include <algorithm>

#include "parallel_texels.h"
#include "rectatlas/core/check.h"

namespace rectatlas::bake {

namespace {

// Layered dilation: each layer is the set of unfilled texels with an allowed filled neighbour; its
// values are the mean of those neighbours (left, right, up, down order), read before the layer is
// marked filled, so the result depends on nothing but the image.
template <typename Allowed>
void dilate(const TexelSamples& s, Image& image, std::vector<uint8_t>& filled, Allowed allowed) {
  const uint32_t w = s.width, h = s.height, ch = image.channels;
  const auto neighbours = [&](uint32_t t, uint32_t out[4]) {
    uint32_t k = 0;
    const uint32_t i = t % w, j = t / w;
    if (i > 0) out[k++] = t - 1;
    if (i + 1 < w) out[k++] = t + 1;
    if (j > 0) out[k++] = t - w;
    if (j + 1 < h) out[k++] = t + w;
    return k;
  };
  std::vector<uint32_t> layer;
  for (uint32_t t = 0; t < w * h; ++t) {
    if (filled[t]) continue;
    uint32_t nb[4];
    const uint32_t k = neighbours(t, nb);
    for (uint32_t q = 0; q < k; ++q)
      if (filled[nb[q]] && allowed(t, nb[q])) {
        layer.push_back(t);
        break;
      }
  }
  std::vector<float> values;
  std::vector<uint32_t> next;
  while (!layer.empty()) {
    values.assign(layer.size() * ch, 0.0f);
    for (size_t l = 0; l < layer.size(); ++l) {
      uint32_t nb[4];
      const uint32_t k = neighbours(layer[l], nb);
      uint32_t count = 0;
      for (uint32_t q = 0; q < k; ++q) {
        if (!filled[nb[q]] || !allowed(layer[l], nb[q])) continue;
        const float* v = image.texel(nb[q]);
        for (uint32_t c = 0; c < ch; ++c) values[l * ch + c] += v[c];
        ++count;
      }
      RA_CHECK_GT(count, 0u);
      for (uint32_t c = 0; c < ch; ++c) values[l * ch + c] /= float(count);
    }
    for (size_t l = 0; l < layer.size(); ++l) {
      std::copy_n(values.data() + l * ch, ch, image.texel(layer[l]));
      filled[layer[l]] = 1;
    }
    next.clear();
    for (uint32_t t : layer) {
      uint32_t nb[4];
      const uint32_t k = neighbours(t, nb);
      for (uint32_t q = 0; q < k; ++q)
        if (!filled[nb[q]] && allowed(nb[q], t)) next.push_back(nb[q]);
    }
    std::sort(next.begin(), next.end());
    next.erase(std::unique(next.begin(), next.end()), next.end());
    layer.swap(next);
  }
}

}  // namespace

void finishTexels(const BakeAtlas& atlas, const TexelSamples& s, Image& image) {
  RA_CHECK_EQ(image.width, s.width);
  RA_CHECK_EQ(image.height, s.height);
  const uint32_t n = s.width * s.height, ch = image.channels;
  for (uint32_t t = 0; t < n; ++t)
    if (s.role[t] == TexelRole::kCopy) std::copy_n(image.texel(s.source[t]), ch, image.texel(t));
  for (const TexelMidpoint& m : s.midpoints)
    for (uint32_t c = 0; c < ch; ++c)
      image.texel(m.texel)[c] = 0.5f * (image.texel(m.a)[c] + image.texel(m.b)[c]);

  std::vector<uint32_t> owner(n, kNoPatch);
  for (uint32_t p = static_cast<uint32_t>(atlas.patches.size()); p-- > 0;) {
    const PatchRect& r = atlas.patches[p];
    for (uint32_t j = r.y; j < r.y + r.h; ++j)
      for (uint32_t i = r.x; i < r.x + r.w; ++i) owner[j * s.width + i] = p;  // first patch wins
  }
  std::vector<uint8_t> filled(n);
  for (uint32_t t = 0; t < n; ++t) filled[t] = s.role[t] != TexelRole::kEmpty;
  dilate(s, image, filled, [&](uint32_t t, uint32_t from) {
    return owner[t] != kNoPatch && owner[from] == owner[t];
  });
  dilate(s, image, filled, [](uint32_t, uint32_t) { return true; });
  // An image with no covered texel at all stays zero.
}

Image bakeSurfaceFunction(const BakeAtlas& atlas, const TexelSamples& s, uint32_t channels,
                          const SurfaceFn& fn) {
  Image image(s.width, s.height, channels);
  BakeStats stats;
  detail::forEachTexel(s.bakeList, 256, {}, stats, [&](uint32_t texel, detail::TileCounters&) {
    fn(s.position[texel], s.normal[texel], image.texel(texel));
  });
  finishTexels(atlas, s, image);
  return image;
}

void enforceMidpointCodes(const TexelSamples& s, uint32_t channels, std::vector<uint16_t>& codes) {
  for (const TexelMidpoint& m : s.midpoints)
    for (uint32_t c = 0; c < channels; ++c) {
      const uint32_t a = codes[size_t(m.a) * channels + c], b = codes[size_t(m.b) * channels + c];
      codes[size_t(m.texel) * channels + c] = static_cast<uint16_t>((a + b + 1) / 2);
    }
}

}  // namespace rectatlas::bake
