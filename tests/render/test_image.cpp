// Image diff, statistics, cut distance and masks, heat map and PNG round trip: exact figures on
// small synthetic images (no Vulkan), then the masks of a rendered two-patch quad.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

#include "rectatlas/core/errors.h"
#include "rectatlas/render/camera.h"
#include "rectatlas/render/image_diff.h"
#include "rectatlas/render/renderer.h"
#include "rectatlas/render/texture.h"
#include "render_test_util.h"
#include "../scratch_dir.h"

namespace rectatlas::render::test {
namespace {

// Patch attachment of W x H pixels: id 3 left of column `cut`, id 8 from it on, all covered.
HostImage twoPatches(uint32_t w, uint32_t h, uint32_t cut) {
  HostImage p(w, h);
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) p.set(x, y, glm::vec4(x < cut ? 3.0f : 8.0f, 0, 0, 1));
  return p;
}

TEST(ImageDiff, AbsDifferenceIsTheLargestColourChannel) {
  HostImage a(2, 1, glm::vec4(0.5f)), b(2, 1, glm::vec4(0.5f));
  b.set(0, 0, glm::vec4(0.25f, 0.75f, 0.5f, 0.5f));
  b.set(1, 0, glm::vec4(0.5f, 0.5f, 0.5f, 0.0f));  // alpha does not count
  const ScalarImage d = absDifference(a, b);
  EXPECT_EQ(d.at(0, 0), 0.25f);
  EXPECT_EQ(d.at(1, 0), 0.0f);
}

TEST(ImageDiff, StatisticsWithinAMask) {
  ScalarImage v{200, 1, std::vector<float>(200)};
  for (uint32_t i = 0; i < 200; ++i) v.values[i] = float(i + 1);  // 1 .. 200
  ErrorStats all = errorStats(v);
  EXPECT_EQ(all.count, 200u);
  EXPECT_EQ(all.p99, 198.0);  // ceil(0.99 * 200) = 198th smallest
  EXPECT_EQ(all.max, 200.0);
  EXPECT_DOUBLE_EQ(all.mean, 100.5);
  std::vector<uint8_t> firstHundred(200, 0);
  for (int i = 0; i < 100; ++i) firstHundred[i] = 1;
  ErrorStats some = errorStats(v, firstHundred);
  EXPECT_EQ(some.count, 100u);
  EXPECT_EQ(some.p99, 99.0);
  EXPECT_EQ(some.max, 100.0);
  EXPECT_EQ(errorStats(v, std::vector<uint8_t>(200, 0)).count, 0u);
}

TEST(ImageDiff, DistanceToCutIsExact) {
  const HostImage p = twoPatches(10, 3, 5);
  const ScalarImage d = distanceToCut(p, 3.0f);
  for (uint32_t y = 0; y < 3; ++y) {
    EXPECT_EQ(d.at(4, y), 1.0f);
    EXPECT_EQ(d.at(5, y), 1.0f);
    EXPECT_EQ(d.at(3, y), 2.0f);
    EXPECT_EQ(d.at(7, y), 3.0f);
    EXPECT_EQ(d.at(8, y), std::numeric_limits<float>::infinity());
  }
  // A single pixel of another patch at a diagonal.
  HostImage q(5, 5, glm::vec4(1, 0, 0, 1));
  q.set(4, 4, glm::vec4(2, 0, 0, 1));
  q.set(0, 4, glm::vec4(-1, 0, 0, 0));  // background is never a cut
  const ScalarImage e = distanceToCut(q, 8.0f);
  EXPECT_FLOAT_EQ(e.at(3, 3), std::sqrt(2.0f));
  EXPECT_FLOAT_EQ(e.at(0, 0), std::sqrt(32.0f));
  EXPECT_FLOAT_EQ(e.at(1, 4), 3.0f);
  EXPECT_EQ(e.at(0, 4), std::numeric_limits<float>::infinity());
}

TEST(ImageDiff, InteriorKeptAwayFromTheBand) {
  const CutMasks m = cutMasks(twoPatches(20, 1, 10), 2.0f, 4.0f);
  for (uint32_t x = 0; x < 20; ++x) {
    EXPECT_EQ(m.band[x], x >= 8 && x <= 11) << x;
    EXPECT_EQ(m.interior[x], x <= 5 || x >= 14) << x;
  }
}

TEST(ImageDiff, BandAndInteriorMasks) {
  const CutMasks m = cutMasks(twoPatches(10, 2, 5), 2.0f);
  int band = 0, interior = 0;
  for (uint32_t x = 0; x < 10; ++x) {
    const bool inBand = x >= 3 && x <= 6;
    EXPECT_EQ(m.band[x], inBand) << x;
    EXPECT_EQ(m.interior[x], !inBand) << x;
    band += m.band[x] + m.band[10 + x];
    interior += m.interior[x] + m.interior[10 + x];
  }
  EXPECT_EQ(band, 8);
  EXPECT_EQ(interior, 12);
}

TEST(ImageDiff, HeatMapRamp) {
  const ScalarImage v{4, 1, {0.0f, 0.5f, 2.0f, std::numeric_limits<float>::quiet_NaN()}};
  const HostImage h = heatMap(v, 1.0f);
  EXPECT_EQ(h.at(0, 0), glm::vec4(0, 0, 0, 1));
  EXPECT_EQ(h.at(1, 0), glm::vec4(1, 0, 0, 1));  // half way: red
  EXPECT_EQ(h.at(2, 0), glm::vec4(1, 1, 1, 1));  // above the range: white
  EXPECT_EQ(h.at(3, 0), glm::vec4(0.5f, 0.5f, 0.5f, 1));
}

TEST(ImageFiles, PngRoundTripIsExactIn8Bits) {
  HostImage image(7, 3);
  for (uint32_t y = 0; y < 3; ++y)
    for (uint32_t x = 0; x < 7; ++x)
      image.set(x, y, glm::vec4(x / 6.0f, y / 2.0f, 1.5f, -0.25f));  // out of range: clamped
  const std::string path = rectatlas::test::scratchPath("rectatlas_test_image").string() + ".png";
  writePng(path, image);
  const HostImage back = readImageFile(path);
  ASSERT_EQ(back.width, 7u);
  ASSERT_EQ(back.height, 3u);
  EXPECT_EQ(toRgba8(back), toRgba8(image));
  EXPECT_EQ(back.at(6, 2), glm::vec4(1.0f, 1.0f, 1.0f, 0.0f));
  std::filesystem::remove(path);
  EXPECT_THROW(readImageFile(path), core::IoError);
}

// The masks of a real render: a quad split at x = 0.5 in a 64 x 64 view; the band is 4 columns.
TEST_F(VulkanTest, MasksOfARenderedCut) {
  Renderer renderer = createRenderer(ctx);
  RenderTarget target = createRenderTarget(ctx, renderer, 64, 64);
  std::vector<MeshVertex> v;
  std::vector<uint32_t> idx;
  for (int side = 0; side < 2; ++side) {
    const float x0 = 0.5f * side, x1 = x0 + 0.5f;
    const uint32_t base = uint32_t(v.size());
    for (glm::vec2 p : {glm::vec2(x0, 0), glm::vec2(x1, 0), glm::vec2(x1, 1), glm::vec2(x0, 1)})
      v.push_back({glm::vec3(p, 0.0f), glm::vec2(p.x, 1.0f - p.y), uint32_t(side)});
    for (uint32_t i : {0u, 1u, 2u, 0u, 2u, 3u}) idx.push_back(base + i);
  }
  GpuMesh mesh = uploadMesh(ctx, v, idx);
  Image texture = createTexture(ctx, HostImage(2, 2, glm::vec4(0.5f)), VK_FORMAT_R8G8B8A8_UNORM, MipSource::None);
  DrawParams params;
  params.viewProjection = orthographicViewProjection(0, 1, 0, 1, -1, 1);
  const Frame frame = renderFrame(ctx, renderer, target, mesh, texture, params);
  const CutMasks m = cutMasks(frame.patch, 2.0f);
  size_t band = 0, interior = 0;
  for (uint32_t y = 0; y < 64; ++y)
    for (uint32_t x = 0; x < 64; ++x) {
      EXPECT_EQ(m.band[y * 64 + x], x >= 30 && x <= 33) << x << "," << y;
      band += m.band[y * 64 + x], interior += m.interior[y * 64 + x];
    }
  EXPECT_EQ(band, 4u * 64u);
  EXPECT_EQ(interior, 60u * 64u);
  // A constant texture against itself: zero error everywhere.
  const ErrorStats s = errorStats(absDifference(frame.textured, frame.textured), m.band);
  EXPECT_EQ(s.max, 0.0);
  destroyImage(ctx, texture);
  destroyMesh(ctx, mesh);
  destroyRenderTarget(ctx, target);
  destroyRenderer(ctx, renderer);
}

}  // namespace
}  // namespace rectatlas::render::test
