// The atlas picture: patch rectangles in hashed colours (atlas_image.h; paper §5).
#include "rectatlas/bake/atlas_image.h"

namespace rectatlas::bake {

Image patchImage(uint32_t width, uint32_t height, const std::vector<PatchRect>& patches, uint32_t border) {
  Image image(width, height, 3);
  for (uint32_t p = 0; p < patches.size(); ++p) {
    const PatchRect& r = patches[p];
    uint32_t hash = p * 2654435761u + 0x9e3779b9u;
    hash ^= hash >> 15;
    hash *= 2246822519u;
    hash ^= hash >> 13;
    const float rgb[3] = {0.25f + 0.75f * float(hash & 255) / 255.0f,
                          0.25f + 0.75f * float((hash >> 8) & 255) / 255.0f,
                          0.25f + 0.75f * float((hash >> 16) & 255) / 255.0f};
    for (uint32_t y = 0; y < r.h && r.y + y < height; ++y)
      for (uint32_t x = 0; x < r.w && r.x + x < width; ++x) {
        const bool edge = x < border || y < border || x + border >= r.w || y + border >= r.h;
        float* texel = image.texel((r.y + y) * width + r.x + x);
        for (int c = 0; c < 3; ++c) texel[c] = edge ? 0.5f * rgb[c] : rgb[c];
      }
  }
  return image;
}

Image patchImage(const BakeAtlas& atlas) {
  return patchImage(atlas.width, atlas.height, atlas.patches, 1u << atlas.mipLevel);
}

}  // namespace rectatlas::bake
