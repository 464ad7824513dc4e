// Known answers of the high-to-low normal bake (normal_map.h) and of the tangent frames
// (tangent_frames.h): a plane over a tilted plane gives the tilt, a sphere over a finer sphere and
// any mesh over itself give (0, 0, 1) in tangent space, i.e. (0.5, 0.5, 1) encoded.
#include <gtest/gtest.h>

#include <cmath>

#include "bake_test_util.h"
#include "rectatlas/bake/image_io.h"
#include "rectatlas/bake/normal_map.h"
#include "rectatlas/bake/tangent_frames.h"

namespace rectatlas::bake {
namespace {

glm::vec3 decode(const Image& image, uint32_t t) {
  const float* p = image.texel(t);
  return glm::vec3(p[0], p[1], p[2]) * 2.0f - 1.0f;
}

TEST(TangentFrames, PlaneFrameIsUAndUpTheImage) {
  const BakeAtlas atlas = test::planeAtlas(8);
  for (const glm::vec4& t : computeCornerTangents(atlas)) {
    EXPECT_NEAR(t.x, 1.0f, 1e-6f);
    EXPECT_NEAR(t.y, 0.0f, 1e-6f);
    EXPECT_NEAR(t.z, 0.0f, 1e-6f);
    EXPECT_EQ(t.w, 1.0f);  // bitangent = cross(n, t) = +y: up the image (rows grow down, y up)
  }
}

// A low plane z = 0 over a high plane through the origin tilted about `axis` by `degrees`.
Image bakeTilted(const BakeAtlas& atlas, const TexelSamples& s, glm::vec3 axis, float degrees,
                 NormalSpace space, BakeStats* stats) {
  const float a = glm::radians(degrees);
  const glm::vec3 k = glm::normalize(axis);
  const auto rotate = [&](glm::vec3 v) {  // Rodrigues
    return v * std::cos(a) + glm::cross(k, v) * std::sin(a) + k * glm::dot(k, v) * (1 - std::cos(a));
  };
  TriangleMesh high;
  for (glm::vec3 p : {glm::vec3(-2, -2, 0), glm::vec3(2, -2, 0), glm::vec3(2, 2, 0), glm::vec3(-2, 2, 0)})
    high.positions.push_back(rotate(p));
  high.triangles = {{0, 1, 2}, {0, 2, 3}};
  const RayScene scene(high);
  NormalMapOptions options;
  options.cageDistance = 1.0f;
  options.space = space;
  return bakeNormalMap(atlas, s, scene, options, stats);
}

TEST(NormalMap, PlaneOverATiltedPlaneGivesTheTilt) {
  const BakeAtlas atlas = test::planeAtlas(8, {-0.5f, -0.5f, 0});
  const TexelSamples s = computeTexelSamples(atlas);
  const float deg = 20.0f, sn = std::sin(glm::radians(deg)), cs = std::cos(glm::radians(deg));
  struct Case {
    glm::vec3 axis, expected;
  };
  // About +y the normal (0,0,1) turns to (sin, 0, cos); about +x to (0, -sin, cos). The low
  // frame is t = +x, b = +y, n = +z, so tangent space equals object space here.
  for (const Case& c : {Case{{0, 1, 0}, {sn, 0, cs}}, Case{{1, 0, 0}, {0, -sn, cs}}}) {
    for (NormalSpace space : {NormalSpace::kTangent, NormalSpace::kObject}) {
      BakeStats stats;
      const Image image = bakeTilted(atlas, s, c.axis, deg, space, &stats);
      EXPECT_EQ(stats.misses, 0u);
      EXPECT_EQ(stats.rays, 2u * 81u);
      for (uint32_t t = 0; t < atlas.texelCount(); ++t) {
        const glm::vec3 n = decode(image, t);
        ASSERT_NEAR(n.x, c.expected.x, 1e-5f) << t;
        ASSERT_NEAR(n.y, c.expected.y, 1e-5f) << t;
        ASSERT_NEAR(n.z, c.expected.z, 1e-5f) << t;
      }
    }
  }
}

TEST(NormalMap, MissesKeepTheLowNormalAndAreCounted) {
  const BakeAtlas atlas = test::planeAtlas(4, {-0.5f, -0.5f, 0});
  const TexelSamples s = computeTexelSamples(atlas);
  TriangleMesh far;
  far.positions = {{0, 0, 5}, {1, 0, 5}, {0, 1, 5}};
  far.triangles = {{0, 1, 2}};
  const RayScene scene(far);
  NormalMapOptions options;
  options.cageDistance = 1.0f;
  BakeStats stats;
  const Image image = bakeNormalMap(atlas, s, scene, options, &stats);
  EXPECT_EQ(stats.misses, 25u);
  for (uint32_t t = 0; t < atlas.texelCount(); ++t) EXPECT_EQ(decode(image, t), glm::vec3(0, 0, 1));
}

TEST(NormalMap, SphereOverAFinerSphereIsFlatInTangentSpace) {
  core::PolygonSoup low = test::sphereSoup(16, 8);
  test::setSphereNormals(low);
  const BakeAtlas atlas = facePatchAtlas(low, 8);
  ASSERT_EQ(atlas.validate(), "");
  const TexelSamples s = computeTexelSamples(atlas);
  const RayScene high(test::triangleMesh(test::sphereSoup(128, 64), true));
  NormalMapOptions options;
  options.cageDistance = 0.1f;
  BakeStats stats;
  const Image image = bakeNormalMap(atlas, s, high, options, &stats);
  EXPECT_EQ(stats.misses, 0u);
  float worst = 1;
  for (uint32_t t = 0; t < atlas.texelCount(); ++t) worst = std::min(worst, decode(image, t).z);
  std::printf("sphere 16x8 over 128x64: smallest tangent-space z %.6f over %u texels\n", worst,
              atlas.texelCount());
  EXPECT_GT(worst, 0.999f);
}

TEST(NormalMap, MeshBakedAgainstItselfIsFlatWithinOneLsbSeamsIncluded) {
  core::PolygonSoup low = test::sphereSoup(12, 6);
  const BakeAtlas atlas = facePatchAtlas(low, 6);  // smooth area-weighted normals
  const TexelSamples s = computeTexelSamples(atlas);
  const RayScene self(test::triangleMesh(atlas));
  BakeStats stats;
  const std::vector<uint16_t> codes = quantize(bakeNormalMap(atlas, s, self, {}, &stats), 255, &s);
  EXPECT_EQ(stats.misses, 0u);
  for (uint32_t t = 0; t < atlas.texelCount(); ++t) {
    ASSERT_NEAR(codes[3 * t + 0], 128, 1) << t;  // 0.5 x 255 = 127.5
    ASSERT_NEAR(codes[3 * t + 1], 128, 1) << t;
    ASSERT_EQ(codes[3 * t + 2], 255) << t;
  }
}

}  // namespace
}  // namespace rectatlas::bake
