// The rendered seam criterion end to end on a two-patch atlas built in the test: two 8 x 8 texel
// patches of a unit square, each with its own region of a 24 x 12 texture, the analytic signal
// baked at every texel centre (boundary texels on the patch grid, DESIGN.md). Replicated boundary
// texels make the cut invisible; a boundary column shifted by one texel must fail.
#include <cstdio>
#include <vector>

#include "rectatlas/render/analytic.h"
#include "rectatlas/render/camera.h"
#include "rectatlas/render/seam_errors.h"
#include "rectatlas/render/texture.h"
#include "render_test_util.h"

namespace rectatlas::render::test {
namespace {

constexpr uint32_t kTexW = 24, kTexH = 12, kCells = 8;
constexpr uint32_t kOriginA = 1, kOriginB = 13;  // first texel column of each patch; rows from 1
const glm::vec3 kWave(3.0f, 2.0f, 1.0f);

// Surface point of texel (i, j) of the patch whose texels start at column `origin` and which
// covers x in [x0, x0 + 0.5]: the rectangle's integer grid maps linearly onto the square.
glm::vec3 surfacePoint(float i, float j, uint32_t origin, float x0) {
  return {x0 + 0.5f * (i - float(origin)) / kCells, 1.0f - (j - 1.0f) / kCells, 0.0f};
}

// The analytic signal baked into both regions; padding texels continue each patch's map (the
// dilation a bake does), so no lookup inside a patch depends on them anyway.
HostImage bakeAtlas() {
  HostImage atlas(kTexW, kTexH);
  for (uint32_t j = 0; j < kTexH; ++j)
    for (uint32_t i = 0; i < kTexW; ++i) {
      const bool inB = i >= (kOriginA + kCells + kOriginB) / 2 + 1;  // columns 12.. belong to B
      const glm::vec3 p = inB ? surfacePoint(float(i), float(j), kOriginB, 0.5f)
                              : surfacePoint(float(i), float(j), kOriginA, 0.0f);
      atlas.set(i, j, analyticSignal(p, kWave));
    }
  return atlas;
}

// Patch quads with UVs on texel centres of their regions.
GpuMesh uploadTwoPatches(Context& ctx) {
  std::vector<MeshVertex> v;
  std::vector<uint32_t> idx;
  for (uint32_t side = 0; side < 2; ++side) {
    const float x0 = 0.5f * float(side);
    const float origin = float(side == 0 ? kOriginA : kOriginB);
    const uint32_t base = uint32_t(v.size());
    for (glm::vec2 c : {glm::vec2(0, 0), glm::vec2(1, 0), glm::vec2(1, 1), glm::vec2(0, 1)}) {
      const glm::vec3 p(x0 + 0.5f * c.x, c.y, 0.0f);
      const float ti = origin + c.x * kCells, tj = 1.0f + (1.0f - c.y) * kCells;
      v.push_back({p, glm::vec2((ti + 0.5f) / kTexW, (tj + 0.5f) / kTexH), side});
    }
    for (uint32_t i : {0u, 1u, 2u, 0u, 2u, 3u}) idx.push_back(base + i);
  }
  return uploadMesh(ctx, v, idx);
}

SeamErrors renderSeam(Context& ctx, const HostImage& atlas, float interiorMinPixels) {
  Renderer renderer = createRenderer(ctx);
  RenderTarget target = createRenderTarget(ctx, renderer, 128, 64);  // 8 pixels per texel
  GpuMesh mesh = uploadTwoPatches(ctx);
  Image texture = createTexture(ctx, atlas, VK_FORMAT_R32G32B32A32_SFLOAT, MipSource::None);
  DrawParams params;
  params.viewProjection = orthographicViewProjection(0, 1, 0, 1, -1, 1);
  params.mipLevel = 0.0f;
  params.analyticK = kWave;
  const Frame frame = renderFrame(ctx, renderer, target, mesh, texture, params);
  const SeamErrors s = seamErrors(frame, 2.0f, interiorMinPixels);
  std::printf("band p99 %.5f max %.5f (%zu px), interior p99 %.5f max %.5f (%zu px): %s\n", s.band.p99,
              s.band.max, s.band.count, s.interior.p99, s.interior.max, s.interior.count,
              s.invisible ? "invisible" : "VISIBLE");
  destroyImage(ctx, texture);
  destroyMesh(ctx, mesh);
  destroyRenderTarget(ctx, target);
  destroyRenderer(ctx, renderer);
  return s;
}

TEST_F(VulkanTest, ReplicatedBoundaryTexelsMakeTheCutInvisible) {
  for (float interiorMin : {0.0f, 8.0f}) {
    const SeamErrors s = renderSeam(ctx, bakeAtlas(), interiorMin);
    EXPECT_EQ(s.band.count, 4u * 64u);
    EXPECT_EQ(s.interior.count, (interiorMin > 0 ? 112u : 124u) * 64u);
    EXPECT_TRUE(s.invisible);
    EXPECT_LT(s.interior.max, 0.01);  // bilinear approximation of a slow wave
  }
}

TEST_F(VulkanTest, MustFailABoundaryColumnShiftedByOneTexel) {
  HostImage atlas = bakeAtlas();
  for (uint32_t j = 0; j < kTexH; ++j) atlas.set(kOriginB, j, atlas.at(kOriginB + 1, j));
  // Fails with the interior taken right next to the band, and by a wider margin with the interior
  // kept one texel (8 pixels here) away from the cut, where the shifted column cannot reach.
  const SeamErrors near = renderSeam(ctx, atlas, 0.0f);
  EXPECT_FALSE(near.invisible);
  const SeamErrors far = renderSeam(ctx, atlas, 8.0f);
  EXPECT_FALSE(far.invisible);
  EXPECT_LT(far.interior.p99, near.interior.p99);
}

}  // namespace
}  // namespace rectatlas::render::test
