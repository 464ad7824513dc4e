// Dilation on the device (render/device_dilation.h, shaders/dilate.comp; issue 6 item 6) against
// bake/'s CPU dilation (bake/bake_image.h dilateTexels): known answers on 4 x 4 images written out
// by hand (one filled texel, layer by layer; two patches that must not mix), bit-identical texels
// and the same layer counts on corpus atlases (face atlases and one computed GMCG atlas, 1 and 4
// channels), a must-fail (one layer short in the first phase differs), and `rectatlas bake
// --dilation device` end to end against the CPU default.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>

#include <nlohmann/json.hpp>

#include "rectatlas/bake/atlas_bake.h"
#include "rectatlas/bake/bake_image.h"
#include "rectatlas/bake/image_io.h"
#include "rectatlas/bake/texel_samples.h"
#include "rectatlas/core/atlas.h"
#include "rectatlas/core/halfedge_mesh.h"
#include "rectatlas/core/io.h"
#include "rectatlas/core/layout.h"
#include "rectatlas/render/device_dilation.h"
#include "render_test_util.h"
#include "../scratch_dir.h"

namespace rectatlas::render::test {
namespace {

namespace fs = std::filesystem;

class DeviceDilationTest : public VulkanTest {
 protected:
  void SetUp() override {
    VulkanTest::SetUp();
    if (IsSkipped() || HasFatalFailure()) return;
    dilator = createTexelDilator(ctx);
  }
  void TearDown() override {
    if (ctx.device) destroyTexelDilator(ctx, dilator);
    VulkanTest::TearDown();
  }
  TexelDilator dilator;
};

// Texels whose values differ in any bit (floats compared as bits: -0 and NaN count too).
size_t bitDifferences(const bake::Image& a, const bake::Image& b) {
  EXPECT_EQ(a.pixels.size(), b.pixels.size());
  size_t differing = 0;
  for (size_t k = 0; k < std::min(a.pixels.size(), b.pixels.size()); ++k)
    differing += std::memcmp(&a.pixels[k], &b.pixels[k], sizeof(float)) != 0;
  return differing;
}

bake::DilationInput emptyInput(uint32_t w, uint32_t h) {
  bake::DilationInput input;
  input.width = w;
  input.height = h;
  input.filled.assign(size_t(w) * h, 0);
  input.owner.assign(size_t(w) * h, bake::kNoPatch);
  return input;
}

// One filled texel (1, 1) = 0.5 in a 4 x 4 image outside every patch: the first phase fills
// nothing, the second fills layer k = the texels at 4-neighbour distance k from (1, 1), 4 layers,
// every texel 0.5. Stopped after 2 layers, the texels at distance 3 and 4 keep their 0.
TEST_F(DeviceDilationTest, OneFilledTexelKnownAnswer) {
  bake::DilationInput input = emptyInput(4, 4);
  input.filled[1 * 4 + 1] = 1;
  bake::Image image(4, 4, 1);
  image.texel(1 * 4 + 1)[0] = 0.5f;

  bake::Image dev = image, cpu = image;
  DeviceDilationStats stats;
  dilateOnDevice(ctx, dilator, input, dev, &stats);
  const bake::DilationLayers layers = bake::dilateTexels(input, cpu);
  const std::vector<float> all(16, 0.5f);
  EXPECT_EQ(dev.pixels, all);
  EXPECT_EQ(cpu.pixels, all);
  EXPECT_EQ(stats.layers.withinPatch, 0u);
  EXPECT_EQ(stats.layers.anywhere, 4u);
  EXPECT_EQ(stats.layers.texels, 15u);
  EXPECT_EQ(layers.withinPatch, 0u);
  EXPECT_EQ(layers.anywhere, 4u);
  EXPECT_EQ(layers.texels, 15u);

  // Distances from (1, 1):  2 1 2 3 / 1 0 1 2 / 2 1 2 3 / 3 2 3 4.
  const float h = 0.5f;
  const std::vector<float> twoLayers = {h, h, h, 0,  //
                                        h, h, h, h,  //
                                        h, h, h, 0,  //
                                        0, h, 0, 0};
  bake::Image shortDev = image;
  dilateOnDevice(ctx, dilator, input, shortDev, &stats, 2);
  EXPECT_EQ(shortDev.pixels, twoLayers);
  EXPECT_EQ(stats.layers.anywhere, 2u);
  EXPECT_EQ(stats.layers.texels, 10u);
}

// Two patches, columns 0-1 and 2-3, filled at (0, 0) = 1 and (3, 3) = (2, -2) (2 channels): the
// first phase fills each patch from its own texel only (4 layers each, in parallel), so the left
// half is 1 and the right half 2 with nothing mixed; the second phase has nothing left to fill.
// Then a third "patch-less" row below (a 4 x 5 image): filled by the second phase from both sides,
// the mean of the texel above: (1, 1, 2, 2) on channel 0, one layer.
TEST_F(DeviceDilationTest, TwoPatchesKnownAnswer) {
  bake::DilationInput input = emptyInput(4, 5);
  for (uint32_t j = 0; j < 4; ++j)
    for (uint32_t i = 0; i < 4; ++i) input.owner[j * 4 + i] = i < 2 ? 0 : 1;
  input.filled[0] = 1;
  input.filled[3 * 4 + 3] = 1;
  bake::Image image(4, 5, 2);
  image.texel(0)[0] = 1.0f, image.texel(0)[1] = -1.0f;
  image.texel(3 * 4 + 3)[0] = 2.0f, image.texel(3 * 4 + 3)[1] = -2.0f;
  std::vector<float> expected;
  for (uint32_t j = 0; j < 5; ++j)
    for (uint32_t i = 0; i < 4; ++i) {
      const float v = i < 2 ? 1.0f : 2.0f;
      expected.push_back(v);
      expected.push_back(-v);
    }
  bake::Image dev = image, cpu = image;
  DeviceDilationStats stats;
  dilateOnDevice(ctx, dilator, input, dev, &stats);
  const bake::DilationLayers layers = bake::dilateTexels(input, cpu);
  EXPECT_EQ(dev.pixels, expected);
  EXPECT_EQ(cpu.pixels, expected);
  EXPECT_EQ(stats.layers.withinPatch, 4u);
  EXPECT_EQ(stats.layers.anywhere, 1u);
  EXPECT_EQ(stats.layers.texels, 18u);
  EXPECT_EQ(layers.withinPatch, 4u);
  EXPECT_EQ(layers.anywhere, 1u);
}

// A smooth, non-constant value per covered texel: its surface position's coordinates (and their
// sum, 4 channels) or the first one alone (1 channel); empty texels keep 0 until dilated.
bake::Image positionImage(const bake::BakeAtlas& atlas, const bake::TexelSamples& s, uint32_t channels) {
  bake::Image image(atlas.width, atlas.height, channels);
  for (uint32_t t = 0; t < atlas.texelCount(); ++t) {
    if (s.role[t] == bake::TexelRole::kEmpty) continue;
    const glm::vec3 p = s.position[t];
    const float v[4] = {p.x, p.y, p.z, p.x + p.y + p.z};
    for (uint32_t c = 0; c < channels; ++c) image.texel(t)[c] = v[c];
  }
  return image;
}

struct Comparison {
  size_t differing = 0, values = 0;
  bake::DilationLayers cpu, dev;
};

Comparison compareOn(Context& ctx, const TexelDilator& dilator, const std::string& what,
                     const bake::BakeAtlas& atlas, uint32_t channels, uint32_t maxLayers = ~0u) {
  const bake::TexelSamples s = bake::computeTexelSamples(atlas);
  const bake::DilationInput input = bake::dilationInput(atlas, s);
  const bake::Image image = positionImage(atlas, s, channels);
  bake::Image cpu = image, dev = image;
  Comparison c;
  const auto t0 = std::chrono::steady_clock::now();
  c.cpu = bake::dilateTexels(input, cpu);
  const double cpuSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  DeviceDilationStats stats;
  dilateOnDevice(ctx, dilator, input, dev, &stats, maxLayers);
  c.dev = stats.layers;
  c.differing = bitDifferences(cpu, dev);
  c.values = cpu.pixels.size();
  std::printf("%-36s %4ux%-4u x%u: layers cpu %u + %u, device %u + %u (%u dispatches); %zu of %zu values "
              "differ; cpu %.4f s, device %.4f s\n",
              what.c_str(), atlas.width, atlas.height, channels, c.cpu.withinPatch, c.cpu.anywhere,
              c.dev.withinPatch, c.dev.anywhere, stats.dispatches, c.differing, c.values, cpuSeconds,
              stats.seconds);
  return c;
}

// The same texels, bit for bit (lavapipe divides in IEEE float as the CPU does; see
// device_dilation.h for other devices), and the same layers, on face atlases of three corpus
// meshes and on the computed GMCG atlas of the spot control mesh (2^16 texels).
TEST_F(DeviceDilationTest, CorpusAtlasesMatchCpu) {
  struct Case {
    const char* file;
    uint32_t side, channels;
  };
  for (const Case c : {Case{"qf_bunny_5k.obj", 4, 4}, Case{"fandisk_quads.obj", 3, 1},
                       Case{"suzanne.obj", 5, 3}}) {
    const fs::path path = fs::path(RA_SHARED_DIR) / "corpus" / c.file;
    if (!fs::exists(path)) {
      std::printf("%s: no corpus mesh, skipped\n", path.c_str());
      continue;
    }
    const bake::BakeAtlas atlas = bake::facePatchAtlas(core::readMesh(path.string()), c.side);
    const Comparison r = compareOn(ctx, dilator, std::string(c.file) + " face " + std::to_string(c.side), atlas,
                                   c.channels);
    EXPECT_EQ(r.differing, 0u) << c.file;
    EXPECT_EQ(r.dev.withinPatch, r.cpu.withinPatch) << c.file;
    EXPECT_EQ(r.dev.anywhere, r.cpu.anywhere) << c.file;
    EXPECT_EQ(r.dev.texels, r.cpu.texels) << c.file;
    EXPECT_GT(r.cpu.texels, 0u) << c.file;
  }
  const core::PolygonSoup soup = core::readMesh(std::string(RA_SOURCE_DIR) + "/scenes/spot_control_mesh.obj");
  const core::HalfedgeMesh mesh = core::HalfedgeMesh::build(soup);
  const core::LayoutResult layout = core::computeLayout(mesh, {});
  core::AtlasOptions options;
  options.targets.texels = 65536;
  const core::AtlasResult result = core::computeAtlas(layout, options);
  ASSERT_EQ(result.validate(), "");
  const bake::BakeAtlas atlas = bake::bakeAtlasOf(layout, result);
  const Comparison r = compareOn(ctx, dilator, "spot_control_mesh GMCG 2^16", atlas, 4);
  EXPECT_EQ(r.differing, 0u);
  EXPECT_EQ(r.dev.withinPatch, r.cpu.withinPatch);
  EXPECT_EQ(r.dev.anywhere, r.cpu.anywhere);
  EXPECT_GT(r.cpu.withinPatch + r.cpu.anywhere, 1u);
}

// Must-fail: each phase one layer short of the first phase's layers (suzanne's face atlas: 4 layers
// inside patches, then 5 outside them) is a different dilation, and the comparison sees it.
TEST_F(DeviceDilationTest, OneLayerShortDiffers) {
  const fs::path path = fs::path(RA_SHARED_DIR) / "corpus" / "suzanne.obj";
  if (!fs::exists(path)) GTEST_SKIP() << "no corpus mesh " << path;
  const bake::BakeAtlas atlas = bake::facePatchAtlas(core::readMesh(path.string()), 5);
  const bake::TexelSamples s = bake::computeTexelSamples(atlas);
  const bake::DilationInput input = bake::dilationInput(atlas, s);
  bake::Image cpu = positionImage(atlas, s, 1);
  const bake::DilationLayers layers = bake::dilateTexels(input, cpu);
  ASSERT_GE(layers.withinPatch, 2u);
  const Comparison r = compareOn(ctx, dilator, "suzanne face 5, one layer short", atlas, 1, layers.withinPatch - 1);
  EXPECT_GT(r.differing, 0u);
  EXPECT_EQ(r.dev.withinPatch, layers.withinPatch - 1);
}

// `bake --dilation device` on the spot control mesh's face atlas (5 x 5 texels a face, empty texels
// inside patches and outside them): the report names the path and
// the maps are the CPU default's, byte for byte (analytic: bakeSurfaceFunction's dilation; ao:
// the AO bake's).
TEST_F(DeviceDilationTest, BakeCommandDevicePathMatchesCpu) {
  const std::string dir = rectatlas::test::scratchPath("rectatlas_device_dilation_bake").string();
  fs::remove_all(dir);
  std::ostringstream cpuArgs, devArgs;
  cpuArgs << "bake '" << RA_SOURCE_DIR << "/scenes/spot_control_mesh.obj' --maps analytic,ao --samples 1 "
          << "--face-atlas 5";
  devArgs << cpuArgs.str() << " --dilation device -o '" << dir << "/dev'";
  cpuArgs << " --dilation cpu -o '" << dir << "/cpu'";
  ASSERT_EQ(runCli(cpuArgs.str()), 0) << cpuArgs.str();
  ASSERT_EQ(runCli(devArgs.str()), 0) << devArgs.str();
  const nlohmann::json cpu = readJson(dir + "/cpu/report.json"), dev = readJson(dir + "/dev/report.json");
  EXPECT_EQ(cpu["dilation"]["path"], "cpu");
  EXPECT_EQ(dev["dilation"]["path"], "device");
  EXPECT_TRUE(dev["dilation"]["fallback"].is_null());
  EXPECT_EQ(dev["dilation"]["calls"], cpu["dilation"]["calls"]);
  EXPECT_GE(cpu["dilation"]["calls"].get<int>(), 2);
  std::printf("dilation cpu %.4f s, device %.4f s, %d calls\n", cpu["dilation"]["seconds"].get<double>(),
              dev["dilation"]["seconds"].get<double>(), cpu["dilation"]["calls"].get<int>());
  for (const char* map : {"analytic.png", "ao.png"}) {
    const bake::Image a = bake::readImage(dir + "/cpu/" + map), b = bake::readImage(dir + "/dev/" + map);
    EXPECT_EQ(bitDifferences(a, b), 0u) << map;
  }
}

}  // namespace
}  // namespace rectatlas::render::test
