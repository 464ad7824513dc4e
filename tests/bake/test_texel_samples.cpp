// Texel sample points on the patch grid (texel_samples.h) and the BakeAtlas builders and
// validation (texel_grid.h).
#include <gtest/gtest.h>

#include "bake_test_util.h"
#include "rectatlas/bake/texel_samples.h"
#include "rectatlas/core/errors.h"
#include "rectatlas/core/io.h"

namespace rectatlas::bake {
namespace {

TEST(TexelSamples, UnitPlaneAsOne8x8PatchCoversEveryTexelOnTheGrid) {
  const BakeAtlas atlas = test::planeAtlas(7);
  ASSERT_EQ(atlas.validate(), "");
  const TexelSamples s = computeTexelSamples(atlas);
  EXPECT_EQ(s.covered, 64u);
  EXPECT_EQ(s.bakeList.size(), 64u);
  for (uint32_t j = 0; j < 8; ++j)
    for (uint32_t i = 0; i < 8; ++i) {
      const uint32_t t = atlas.texelIndex(i, j);
      ASSERT_EQ(s.role[t], TexelRole::kBaked) << i << "," << j;
      // Texel (i, j) is the grid point (i / 7, 1 - j / 7): corners and boundary included.
      EXPECT_NEAR(s.position[t].x, i / 7.0f, 1e-6f);
      EXPECT_NEAR(s.position[t].y, 1.0f - j / 7.0f, 1e-6f);
      EXPECT_EQ(s.normal[t], glm::vec3(0, 0, 1));
    }
}

TEST(TexelSamples, FromObjWithUvsAndADescription) {
  // A unit quad whose vt put the texel centres of an 8 x 8 image on its corners.
  const char* obj =
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
      "vt 0.0625 0.0625\nvt 0.9375 0.0625\nvt 0.9375 0.9375\nvt 0.0625 0.9375\n"
      "f 1/1 2/2 3/3 4/4\n";
  const core::PolygonSoup soup = core::parseObj(obj, "quad.obj");
  const BakeAtlas atlas = atlasFromSoup(soup, {8, 8, {{0, 0, 8, 8}}, {}});
  ASSERT_EQ(atlas.validate(), "");
  ASSERT_EQ(atlas.triangleCount(), 2u);
  EXPECT_EQ(atlas.trianglePatch[0], 0u);
  EXPECT_EQ(atlas.cornerUvs[0], glm::vec2(0, 7));  // vt (1/16, 1/16): column 0, bottom row 7
  const TexelSamples s = computeTexelSamples(atlas);
  EXPECT_EQ(s.covered, 64u);
  EXPECT_NEAR(s.position[atlas.texelIndex(7, 0)].x, 1.0f, 1e-6f);
  EXPECT_NEAR(s.position[atlas.texelIndex(7, 0)].y, 1.0f, 1e-6f);
  EXPECT_THROW(atlasFromSoup(core::parseObj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "t.obj"), {8, 8, {}, {}}),
               core::InvalidInput);
}

TEST(TexelSamples, HalfCoveredPatchLeavesTheOtherHalfEmpty) {
  // One triangle of a 5 x 5 patch, (0,4)-(4,4)-(4,0) in UV: the texels with i + j >= 4.
  BakeAtlas atlas = test::planeAtlas(4);
  atlas.triangles.resize(1);
  atlas.cornerNormals.resize(3);
  atlas.cornerUvs = {{0, 4}, {4, 4}, {4, 0}};
  atlas.triangles[0] = {0, 2, 8};
  atlas.trianglePatch.resize(1);
  ASSERT_EQ(atlas.validate(), "");
  const TexelSamples s = computeTexelSamples(atlas);
  EXPECT_EQ(s.covered, 15u);  // 5 + 4 + 3 + 2 + 1, the diagonal included
  EXPECT_EQ(s.role[atlas.texelIndex(0, 0)], TexelRole::kEmpty);
  EXPECT_EQ(s.role[atlas.texelIndex(4, 0)], TexelRole::kBaked);
}

TEST(TexelSamples, CopiesAreBakedOnceAndMidpointsNotAtAll) {
  const BakeAtlas x1 = test::twoPatchX1Atlas();
  ASSERT_EQ(x1.validate(), "");
  const TexelSamples s1 = computeTexelSamples(x1);
  EXPECT_EQ(s1.covered, 50u);
  EXPECT_EQ(s1.bakeList.size(), 45u);
  for (uint32_t j = 0; j < 5; ++j) {
    EXPECT_EQ(s1.role[x1.texelIndex(5, j)], TexelRole::kCopy);
    EXPECT_EQ(s1.source[x1.texelIndex(5, j)], x1.texelIndex(4, j));
    // The copy's own sample point is the same 3D point, found through another triangle.
    EXPECT_NEAR(glm::length(s1.position[x1.texelIndex(5, j)] - s1.position[x1.texelIndex(4, j)]), 0.0f, 1e-6f);
  }
  const BakeAtlas x2 = test::fig13X2Atlas();
  ASSERT_EQ(x2.validate(), "");
  const TexelSamples s2 = computeTexelSamples(x2);
  EXPECT_EQ(s2.covered, 33u);
  // Fig. 13: 11 texels along the border, 4 distinct values: 4 baked, 4 copies, 3 midpoints.
  EXPECT_EQ(s2.bakeList.size(), 33u - 4u - 3u);
  EXPECT_EQ(s2.midpoints.size(), 3u);
  EXPECT_EQ(s2.role[x2.texelIndex(1, 5)], TexelRole::kMidpoint);
  EXPECT_EQ(s2.role[x2.texelIndex(2, 5)], TexelRole::kCopy);
  EXPECT_EQ(s2.source[x2.texelIndex(2, 5)], x2.texelIndex(1, 0));
}

TEST(TexelSamples, ValidateNamesTheBrokenInvariant) {
  BakeAtlas atlas = test::planeAtlas(4);
  atlas.cornerUvs[0] = {5.5f, 0};
  EXPECT_NE(atlas.validate().find("outside patch 0"), std::string::npos) << atlas.validate();
  atlas = test::fig13X2Atlas();
  atlas.cuts[0].midpoints[0].a = atlas.texelIndex(3, 5);
  EXPECT_NE(atlas.validate().find("midpoint"), std::string::npos) << atlas.validate();
}

TEST(TexelSamples, FacePatchAtlasGivesEveryFaceItsSquare) {
  core::PolygonSoup soup = test::sphereSoup(8, 4);
  const BakeAtlas atlas = facePatchAtlas(soup, 6);
  ASSERT_EQ(atlas.validate(), "");
  EXPECT_EQ(atlas.patches.size(), soup.faceCount());
  const TexelSamples s = computeTexelSamples(atlas);
  // Quads cover their 36 texels, triangles their 21 (lower-left half with the diagonal).
  EXPECT_EQ(s.covered, 16u * 36u + 16u * 21u);
}

}  // namespace
}  // namespace rectatlas::bake
