// Seam consistency and dilation (bake_image.h) on the hand-built atlases of paper Fig. 13: copies
// across an invisible x1 cut are bit-identical, the fine side's in-between texels of a x2 cut are
// the averages of their neighbours (exact in float, within half an LSB in 8 bit), and removing
// the relations (the must-fail case) breaks both.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "bake_test_util.h"
#include "rectatlas/bake/ambient_occlusion.h"
#include "rectatlas/bake/image_io.h"
#include "../scratch_dir.h"

namespace rectatlas::bake {
namespace {

// A smooth signal with no linear part, so a midpoint baked on its own is not the average.
void signal(const glm::vec3& p, const glm::vec3&, float* out) {
  out[0] = 0.5f + 0.45f * std::sin(1.3f * p.x * p.x + 2.1f * p.y);
  out[1] = 0.5f + 0.45f * std::cos(0.7f * p.x - 1.9f * p.y * p.y);
}

// AO with a noisy estimate (few samples, an occluder nearby): two copies of one point baked
// separately get different values because their seeds are different texels.
Image noisyAo(const BakeAtlas& atlas, const TexelSamples& s) {
  TriangleMesh mesh = test::triangleMesh(atlas);
  const uint32_t base = static_cast<uint32_t>(mesh.positions.size());
  for (glm::vec3 p : {glm::vec3(-1, -1, 0.3f), glm::vec3(3, -1, 0.3f), glm::vec3(3, 4, 0.3f)}) mesh.positions.push_back(p);
  mesh.triangles.push_back({base, base + 1, base + 2});
  const RayScene scene(mesh);
  AoOptions options;
  options.samples = 8;
  return bakeAmbientOcclusion(atlas, s, scene, options);
}

TEST(Seams, X1CopiesAreBitIdenticalAndWithoutTheCutTheyAreNot) {
  for (bool withCut : {true, false}) {
    const BakeAtlas atlas = test::twoPatchX1Atlas(withCut);
    const TexelSamples s = computeTexelSamples(atlas);
    const Image ao = noisyAo(atlas, s);
    const std::vector<uint16_t> codes = quantize(ao, 255, &s);
    int differing = 0;
    for (uint32_t j = 0; j < 5; ++j) {
      const uint32_t a = atlas.texelIndex(4, j), b = atlas.texelIndex(5, j);
      if (withCut) {
        EXPECT_EQ(ao.texel(a)[0], ao.texel(b)[0]) << "row " << j;
        EXPECT_EQ(codes[a], codes[b]) << "row " << j;
      }
      differing += codes[a] != codes[b];
    }
    if (!withCut) {
      EXPECT_GT(differing, 0) << "must-fail: without replication the copies differ";
    }
  }
}

TEST(Seams, X2MidpointsAreTheAverageOfTheirNeighbours) {
  for (bool withCut : {true, false}) {
    const BakeAtlas atlas = test::fig13X2Atlas(withCut);
    const TexelSamples s = computeTexelSamples(atlas);
    const Image image = bakeSurfaceFunction(atlas, s, 2, signal);
    for (uint32_t bits : {8u, 16u}) {
      const uint32_t maxCode = (1u << bits) - 1;
      const std::vector<uint16_t> codes = quantize(image, maxCode, &s);
      int broken = 0;
      for (uint32_t k = 0; k < 4; ++k) {  // coarse (k, 0) copies fine (2k, 5)
        const uint32_t c = atlas.texelIndex(k, 0), f = atlas.texelIndex(2 * k, 5);
        for (int ch = 0; ch < 2; ++ch) {
          if (withCut) {
            EXPECT_EQ(image.texel(c)[ch], image.texel(f)[ch]);
          }
          broken += codes[2 * c + ch] != codes[2 * f + ch];
        }
      }
      for (uint32_t k = 0; k < 3; ++k) {  // fine (2k+1, 5) between (2k, 5) and (2k+2, 5)
        const uint32_t m = atlas.texelIndex(2 * k + 1, 5), a = atlas.texelIndex(2 * k, 5),
                       b = atlas.texelIndex(2 * k + 2, 5);
        for (int ch = 0; ch < 2; ++ch) {
          const int twice = 2 * int(codes[2 * m + ch]), sum = int(codes[2 * a + ch]) + int(codes[2 * b + ch]);
          if (withCut) {
            EXPECT_EQ(image.texel(m)[ch], 0.5f * (image.texel(a)[ch] + image.texel(b)[ch]));
            // Exact when a + b is even, half an LSB above when odd.
            EXPECT_TRUE(twice == sum || twice == sum + 1) << bits << " bit, texel " << m;
          }
          broken += !(twice == sum || twice == sum + 1);
        }
      }
      if (withCut) {
        EXPECT_EQ(broken, 0);
      } else {
        EXPECT_GT(broken, 0) << "must-fail: without the x2 relations the seam is not linear";
      }
    }
  }
}

TEST(Seams, DilationDefinesEveryTexelFromItsOwnPatchFirst) {
  // Two patches with one triangle each (the other halves empty), 2 texels of gutter around them.
  BakeAtlas half;
  half.width = 14;
  half.height = 9;
  half.patches = {{2, 2, 5, 5}, {7, 2, 5, 5}};
  test::addGridPatch(half, 0, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {2, 2}, 4, 4, 1, 1);
  test::addGridPatch(half, 1, {1.5f, 0, 0}, {1, 0, 0}, {0, 1, 0}, {7, 2}, 4, 4, 1, 1);  // a visible cut
  // Keep only the first triangle (corners 0-1-2: below the diagonal in 3D) of each patch.
  half.triangles = {half.triangles[0], half.triangles[2]};
  half.cornerUvs = {half.cornerUvs[0], half.cornerUvs[1], half.cornerUvs[2],
                    half.cornerUvs[6], half.cornerUvs[7], half.cornerUvs[8]};
  half.cornerNormals.resize(6);
  half.trianglePatch = {0, 1};
  ASSERT_EQ(half.validate(), "");
  const TexelSamples s = computeTexelSamples(half);
  // Patch 0 bakes 0.25, patch 1 bakes 0.75.
  const Image image = bakeSurfaceFunction(half, s, 1, [](const glm::vec3& p, const glm::vec3&, float* out) {
    out[0] = p.x < 1.25f ? 0.25f : 0.75f;
  });
  for (uint32_t t = 0; t < half.texelCount(); ++t) ASSERT_TRUE(std::isfinite(image.texel(t)[0]));
  for (uint32_t p = 0; p < 2; ++p) {
    const PatchRect& r = half.patches[p];
    for (uint32_t j = r.y; j < r.y + r.h; ++j)
      for (uint32_t i = r.x; i < r.x + r.w; ++i)
        if (s.role[half.texelIndex(i, j)] == TexelRole::kEmpty) {
          EXPECT_EQ(image.texel(half.texelIndex(i, j))[0], p == 0 ? 0.25f : 0.75f) << i << "," << j;
      }
  }
  EXPECT_EQ(image.texel(half.texelIndex(0, 0))[0], 0.25f);
  EXPECT_EQ(image.texel(half.texelIndex(13, 8))[0], 0.75f);
}

TEST(Seams, PngRoundTripKeepsTheRelations) {
  const BakeAtlas atlas = test::fig13X2Atlas();
  const TexelSamples s = computeTexelSamples(atlas);
  const Image image = bakeSurfaceFunction(atlas, s, 3, [](const glm::vec3& p, const glm::vec3&, float* out) {
    signal(p, p, out);
    out[2] = 0.3f;
  });
  const std::filesystem::path dir = rectatlas::test::scratchPath("rectatlas_test_seams");
  std::filesystem::create_directories(dir);
  for (PixelFormat format : {PixelFormat::kUint8, PixelFormat::kUint16}) {
    const std::string path = (dir / (format == PixelFormat::kUint8 ? "x2_8.png" : "x2_16.png")).string();
    writeImage(image, path, format, &s);
    const Image back = readImage(path);
    ASSERT_EQ(back.width, 7u);
    ASSERT_EQ(back.channels, 3u);
    const uint32_t maxCode = format == PixelFormat::kUint8 ? 255 : 65535;
    const std::vector<uint16_t> expected = quantize(image, maxCode, &s);
    for (size_t k = 0; k < expected.size(); ++k)
      ASSERT_EQ(std::lround(back.pixels[k] * maxCode), expected[k]) << k;
  }
  writeImage(image, (dir / "x2.exr").string(), PixelFormat::kFloat32, &s);
  EXPECT_EQ(readImage((dir / "x2.exr").string()).pixels, image.pixels);
}

}  // namespace
}  // namespace rectatlas::bake
