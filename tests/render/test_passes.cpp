// Known-answer tests of the mesh pass on a unit quad that fills the viewport under an orthographic
// camera, so pixel (i, j) sees uv = ((i + 0.5) / W, (j + 0.5) / H) and position
// (u, 1 - v, 0): the texture attachment must equal the exact bilinear lookup, the analytic one the
// CPU formula, the patch one the expected cut. A texture shifted by one texel must fail.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "rectatlas/render/analytic.h"
#include "rectatlas/render/camera.h"
#include "rectatlas/render/renderer.h"
#include "rectatlas/render/texture.h"
#include "render_test_util.h"

namespace rectatlas::render::test {
namespace {

constexpr uint32_t kSize = 64;

// Quad [x0, x1] x [0, 1] at z = 0 with uv = (x, 1 - y) and one patch id.
void addQuad(std::vector<MeshVertex>& v, std::vector<uint32_t>& idx, float x0, float x1, uint32_t patch) {
  const uint32_t base = uint32_t(v.size());
  for (glm::vec2 p : {glm::vec2(x0, 0), glm::vec2(x1, 0), glm::vec2(x1, 1), glm::vec2(x0, 1)})
    v.push_back({glm::vec3(p, 0.0f), glm::vec2(p.x, 1.0f - p.y), patch});
  for (uint32_t i : {0u, 1u, 2u, 0u, 2u, 3u}) idx.push_back(base + i);
}

// A 4x4 texture whose texels all differ in every channel.
HostImage testTexture(uint32_t size = 4) {
  HostImage image(size, size);
  for (uint32_t y = 0; y < size; ++y)
    for (uint32_t x = 0; x < size; ++x)
      image.set(x, y, glm::vec4((x * 4 + y * 1 + 1) / 17.0f, ((3 - x) * 4 + y * 3 % 4 + 0.5f) / 17.0f,
                                float((x + 2 * y) % 5) / 4.0f, 1.0f - 0.05f * float(x * y)));
  return image;
}

glm::dvec2 pixelUv(uint32_t i, uint32_t j) { return {(i + 0.5) / kSize, (j + 0.5) / kSize}; }

// Largest per-channel difference between the texture attachment and the bilinear reference.
double maxBilinearError(const Frame& frame, const HostImage& reference) {
  double worst = 0;
  for (uint32_t j = 0; j < kSize; ++j)
    for (uint32_t i = 0; i < kSize; ++i) {
      const glm::dvec4 want = sampleBilinear(reference, pixelUv(i, j));
      const glm::dvec4 got(frame.textured.at(i, j));
      for (int c = 0; c < 4; ++c) worst = std::max(worst, std::abs(got[c] - want[c]));
    }
  return worst;
}

class PassTest : public VulkanTest {
 protected:
  void SetUp() override {
    VulkanTest::SetUp();
    if (IsSkipped() || HasFatalFailure()) return;
    renderer = createRenderer(ctx);
    target = createRenderTarget(ctx, renderer, kSize, kSize);
    std::vector<MeshVertex> v;
    std::vector<uint32_t> idx;
    addQuad(v, idx, 0.0f, 0.5f, 3);
    addQuad(v, idx, 0.5f, 1.0f, 8);
    mesh = uploadMesh(ctx, v, idx);
    params.viewProjection = orthographicViewProjection(0, 1, 0, 1, -1, 1);
  }
  void TearDown() override {
    if (ctx.device) {
      destroyMesh(ctx, mesh);
      destroyRenderTarget(ctx, target);
      destroyRenderer(ctx, renderer);
    }
    VulkanTest::TearDown();
  }
  Renderer renderer;
  RenderTarget target;
  GpuMesh mesh;
  DrawParams params;
};

TEST_F(PassTest, TextureAttachmentIsTheExactBilinearLookup) {
  const HostImage texels = testTexture();
  Image texture = createTexture(ctx, texels, VK_FORMAT_R32G32B32A32_SFLOAT, MipSource::None);
  for (float level : {0.0f, -1.0f}) {  // pinned level 0 and free (magnified: level 0)
    params.mipLevel = level;
    const Frame frame = renderFrame(ctx, renderer, target, mesh, texture, params);
    EXPECT_LE(maxBilinearError(frame, texels), 1e-3) << "mip level " << level;
    std::printf("bilinear %ux%u, level %g: max error %.2e, %.1f ms\n", kSize, kSize, level,
                maxBilinearError(frame, texels), frame.seconds * 1e3);
  }
  destroyImage(ctx, texture);
}

TEST_F(PassTest, MustFailATextureShiftedByOneTexel) {
  const HostImage texels = testTexture();
  HostImage shifted(texels.width, texels.height);
  for (uint32_t y = 0; y < texels.height; ++y)
    for (uint32_t x = 0; x < texels.width; ++x) shifted.set(x, y, texels.at((x + 1) % texels.width, y));
  Image texture = createTexture(ctx, shifted, VK_FORMAT_R32G32B32A32_SFLOAT, MipSource::None);
  params.mipLevel = 0.0f;
  const Frame frame = renderFrame(ctx, renderer, target, mesh, texture, params);
  EXPECT_GT(maxBilinearError(frame, texels), 0.05);  // the check of the test above fails
  destroyImage(ctx, texture);
}

TEST_F(PassTest, PinnedLevelsSampleThatLevelOfTheChain) {
  const HostImage texels = testTexture();
  const std::vector<HostImage> chain = cpuMipChain(texels, 0, false);
  ASSERT_EQ(chain.size(), 3u);
  Image texture = createTextureFromChain(ctx, chain, VK_FORMAT_R32G32B32A32_SFLOAT);
  for (uint32_t level : {1u, 2u}) {
    params.mipLevel = float(level);
    const Frame frame = renderFrame(ctx, renderer, target, mesh, texture, params);
    EXPECT_LE(maxBilinearError(frame, chain[level]), 1e-3) << "level " << level;
    EXPECT_GT(maxBilinearError(frame, chain[level - 1]), 1e-2) << "level " << level << " is not level " << level - 1;
  }
  destroyImage(ctx, texture);
}

TEST_F(PassTest, AnalyticAttachmentIsTheCpuFormulaAtPixelCentres) {
  Image texture = createTexture(ctx, testTexture(), VK_FORMAT_R32G32B32A32_SFLOAT, MipSource::None);
  params.analyticK = glm::vec3(7.0f, -5.0f, 3.0f);
  const Frame frame = renderFrame(ctx, renderer, target, mesh, texture, params);
  double worst = 0;
  for (uint32_t j = 0; j < kSize; ++j)
    for (uint32_t i = 0; i < kSize; ++i) {
      const glm::dvec2 uv = pixelUv(i, j);
      const glm::vec4 want = analyticSignal(glm::vec3(uv.x, 1.0 - uv.y, 0.0), params.analyticK);
      const glm::vec4 got = frame.analytic.at(i, j);
      for (int c = 0; c < 4; ++c) worst = std::max(worst, double(std::abs(got[c] - want[c])));
    }
  EXPECT_LE(worst, 1e-3);
  std::printf("analytic: max error %.2e\n", worst);
  destroyImage(ctx, texture);
}

TEST_F(PassTest, PatchAttachmentHasTheCutExactlyWhereExpected) {
  Image texture = createTexture(ctx, testTexture(), VK_FORMAT_R32G32B32A32_SFLOAT, MipSource::None);
  const Frame frame = renderFrame(ctx, renderer, target, mesh, texture, params);
  // The cut x = 0.5 falls between pixel columns kSize/2 - 1 and kSize/2 (no centre lies on it).
  for (uint32_t j = 0; j < kSize; ++j)
    for (uint32_t i = 0; i < kSize; ++i) {
      ASSERT_EQ(frame.patch.at(i, j).x, i < kSize / 2 ? 3.0f : 8.0f) << "pixel " << i << "," << j;
      ASSERT_EQ(frame.patch.at(i, j).w, 1.0f);
    }
  destroyImage(ctx, texture);
}

TEST_F(PassTest, BackgroundIsMarked) {
  Image texture = createTexture(ctx, testTexture(), VK_FORMAT_R32G32B32A32_SFLOAT, MipSource::None);
  params.viewProjection = orthographicViewProjection(-1, 1, -1, 2, -1, 1);  // quad covers part
  const Frame frame = renderFrame(ctx, renderer, target, mesh, texture, params);
  EXPECT_EQ(frame.patch.at(0, 0).x, -1.0f);
  EXPECT_EQ(frame.patch.at(0, 0).w, 0.0f);
  EXPECT_EQ(frame.textured.at(0, 0), glm::vec4(0.0f));
  EXPECT_GE(frame.patch.at(kSize * 3 / 4, kSize / 2).x, 3.0f);
  destroyImage(ctx, texture);
}

}  // namespace
}  // namespace rectatlas::render::test
