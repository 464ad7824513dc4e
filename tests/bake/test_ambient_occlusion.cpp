// Known answers of the ambient-occlusion bake (STYLE.md): an open plane bakes 1 everywhere (no
// self-intersection), a floor at the foot of a (practically) infinite wall bakes 0.5 within 3 sigma,
// and the values are the same at 1 and 2 threads and for every packet size.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <numbers>

#include "bake_test_util.h"
#include "rectatlas/bake/ambient_occlusion.h"
#include "rectatlas/bake/image_io.h"
#include "rectatlas/core/errors.h"

namespace rectatlas::bake {
namespace {

TEST(AmbientOcclusion, OpenPlaneBakesOneEverywhere) {
  // Far from the origin too, where a fixed offset would be below the coordinates' rounding.
  for (const glm::vec3 origin : {glm::vec3(0, 0, 0), glm::vec3(1000, -2000, 3000)}) {
    const BakeAtlas atlas = test::planeAtlas(15, origin, 2.0f);
    const TexelSamples s = computeTexelSamples(atlas);
    const RayScene scene(test::triangleMesh(atlas));
    AoOptions options;
    options.samples = 32;
    BakeStats stats;
    const Image ao = bakeAmbientOcclusion(atlas, s, scene, options, &stats);
    EXPECT_EQ(stats.texels, 256u);
    EXPECT_EQ(stats.rays, 256u * 32u);
    for (uint32_t t = 0; t < atlas.texelCount(); ++t) ASSERT_EQ(ao.texel(t)[0], 1.0f) << "texel " << t;
  }
}

// A 1 x 1 floor (z = 0, x in [0, 1]) meeting a wall x = 1 that is 1000 tall and 2000 wide.
struct WallScene {
  BakeAtlas atlas;
  TriangleMesh occluders;
};

WallScene wallScene(uint32_t m) {
  WallScene w;
  w.atlas = test::planeAtlas(m, {0, -0.5f, 0});
  BakeAtlas wall;
  wall.width = wall.height = 2;
  wall.patches.push_back({0, 0, 2, 2});
  test::addGridPatch(wall, 0, {1, 1000, 0}, {0, -2000, 0}, {0, 0, 1000}, {0, 0}, 1, 1, 1, 1);
  w.occluders = test::triangleMesh(w.atlas);
  const uint32_t base = static_cast<uint32_t>(w.occluders.positions.size());
  w.occluders.positions.insert(w.occluders.positions.end(), wall.positions.begin(), wall.positions.end());
  for (auto t : wall.triangles) w.occluders.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  return w;
}

TEST(AmbientOcclusion, FloorAtTheFootOfAnInfiniteWallBakesOneHalf) {
  const uint32_t m = 16;
  const WallScene w = wallScene(m);
  const TexelSamples s = computeTexelSamples(w.atlas);
  const RayScene scene(w.occluders);
  AoOptions options;
  options.samples = 256;
  const Image ao = bakeAmbientOcclusion(w.atlas, s, scene, options);
  // Columns 12..15 lie 1/4 .. 1/16 from the wall; the wall reaches 1000 up and 1000 sideways, so
  // its solid angle misses 0.5 by less than 1e-3, and the default distance (0.25 x the diagonal,
  // ~560) reaches it along all but the most grazing rays.
  const double sigma = std::sqrt(0.25 / options.samples);
  double sum = 0;
  int count = 0;
  for (uint32_t j = 0; j <= m; ++j)
    for (uint32_t i = 12; i < m; ++i) {
      const float v = ao.texel(w.atlas.texelIndex(i, j))[0];
      // Each texel within 4 sigma (p = 6e-5 each), their mean within 3 sigma of the mean.
      EXPECT_NEAR(v, 0.5, 4 * sigma) << "texel " << i << "," << j;
      sum += v;
      ++count;
    }
  const double mean = sum / count;
  std::printf("wall foot: mean AO %.4f over %d texels x %u samples (sigma of mean %.4f)\n", mean,
              count, options.samples, sigma / std::sqrt(count));
  EXPECT_NEAR(mean, 0.5, 3 * sigma / std::sqrt(count));
  // One unit from the wall (column 0) a wall this large still hides the whole +x half space.
  EXPECT_NEAR(ao.texel(w.atlas.texelIndex(0, m / 2))[0], 0.5, 4 * sigma);
}

TEST(AmbientOcclusion, SameValuesAtOneAndTwoThreadsAndEveryPacketSize) {
  const WallScene w = wallScene(24);
  const TexelSamples s = computeTexelSamples(w.atlas);
  const RayScene scene(w.occluders);
  AoOptions options;
  options.samples = 19;  // not a multiple of a packet: the last packet is partial
  options.tileTexels = 7;
  const auto bakeWith = [&](int threads, uint32_t packetSize) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    AoOptions o = options;
    o.packetSize = packetSize;
    return bakeAmbientOcclusion(w.atlas, s, scene, o).pixels;
  };
  // Float values, not codes: the same rays give the same open counts whatever the grouping.
  const std::vector<float> one = bakeWith(1, 1);
  EXPECT_EQ(one, bakeWith(2, 1));
  for (uint32_t packet : {4u, 8u, 16u}) {
    EXPECT_EQ(one, bakeWith(1, packet)) << "packets of " << packet;
    EXPECT_EQ(one, bakeWith(2, packet)) << "packets of " << packet;
  }
  options.packetSize = 3;
  EXPECT_THROW(bakeAmbientOcclusion(w.atlas, s, scene, options), core::InvalidInput);
  // And the image is not trivially constant.
  EXPECT_NE(*std::min_element(one.begin(), one.end()), *std::max_element(one.begin(), one.end()));
}

TEST(AmbientOcclusion, CosTurnAndDirectionsAreAccurate) {
  double worst = 0;
  for (uint32_t k = 0; k < (1u << 24); k += 97) {  // every 97th of the 2^24 possible turns
    const float turn = float(k) / 16777216.0f;
    float c, s;
    cosTurn(turn, c, s);
    const double a = 2 * std::numbers::pi * double(turn);
    worst = std::max({worst, std::abs(c - std::cos(a)), std::abs(s - std::sin(a))});
  }
  for (const float turn : {0.0f, 0.125f, 0.25f, 0.5f, 0.75f, 0.875f, 1.0f - 1.0f / 16777216}) {
    float c, s;
    cosTurn(turn, c, s);
    const double a = 2 * std::numbers::pi * double(turn);
    worst = std::max({worst, std::abs(c - std::cos(a)), std::abs(s - std::sin(a))});
  }
  EXPECT_LT(worst, 1e-7);
  const glm::vec3 n = glm::normalize(glm::vec3(0.3f, -0.5f, 0.8f));
  glm::vec3 t, b;
  frameAround(n, t, b);
  EXPECT_NEAR(glm::dot(glm::cross(t, b), n), 1.0, 1e-6);
  double cosMean = 0;
  const int count = 4096;
  for (int k = 0; k < count; ++k) {
    float u1, u2;
    sampleUniforms(3, 11, uint32_t(k), u1, u2);
    const glm::vec3 d = cosineDirection(u1, u2, t, b, n);
    ASSERT_NEAR(glm::length(d), 1.0, 1e-6);
    ASSERT_GE(glm::dot(d, n), 0.0f);
    cosMean += glm::dot(d, n);
  }
  // Cosine-weighted: E[cos] = 2/3, standard deviation of cos sqrt(1/2 - 4/9) = 0.236.
  EXPECT_NEAR(cosMean / count, 2.0 / 3, 4 * 0.236 / std::sqrt(count));
}

TEST(AmbientOcclusion, SampleUniformsAreUniform) {
  // Mean 1/2 and variance 1/12 of 20000 draws, within 4 standard errors.
  double m1 = 0, m2 = 0;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    float u1, u2;
    sampleUniforms(7, uint32_t(k / 64), uint32_t(k % 64), u1, u2);
    ASSERT_TRUE(u1 >= 0 && u1 < 1 && u2 >= 0 && u2 < 1);
    m1 += u1 + u2;
    m2 += double(u1) * u1 + double(u2) * u2;
  }
  m1 /= 2 * n, m2 /= 2 * n;
  EXPECT_NEAR(m1, 0.5, 4 * std::sqrt(1.0 / 12 / (2 * n)));
  EXPECT_NEAR(m2 - m1 * m1, 1.0 / 12, 0.003);
}

}  // namespace
}  // namespace rectatlas::bake
