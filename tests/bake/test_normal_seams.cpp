// Tangent-space normal maps across the cuts of a real GMCG atlas (normal_map.h): the two sides of
// a cut are written in different tangent frames (a patch's u axis runs along its neighbour's v,
// the packer turns patches), so the copies of one 3D point must decode, each in its own frame, to
// the same object-space normal — not hold the same tangent-space value. A subdivided cube baked
// against its own spherified copy (smooth radial normals, different from the flat face normals
// everywhere off the face centres) gives varied values on every cut.
#include <gtest/gtest.h>

#include <cmath>

#include "../mesh_builders.h"
#include "rectatlas/bake/atlas_bake.h"
#include "rectatlas/bake/normal_map.h"
#include "rectatlas/bake/ray_scene.h"
#include "rectatlas/bake/tangent_frames.h"
#include "rectatlas/bake/texel_samples.h"
#include "rectatlas/core/atlas.h"
#include "rectatlas/core/halfedge_mesh.h"
#include "rectatlas/core/layout.h"

namespace rectatlas::bake {
namespace {

// The object-space normal a renderer decodes from an encoded tangent-space value at a texel on a
// triangle: the interpolated frame of the exported corner tangents (tangent_frames.h), computed
// here independently of the bake.
glm::vec3 decode(const float* value, const TexelSamples& s, const std::vector<glm::vec4>& tangents, uint32_t texel) {
  const uint32_t t = s.triangle[texel];
  const glm::vec3 w = s.barycentric[texel];
  const glm::vec3 n = glm::normalize(s.normal[texel]);
  const glm::vec3 ti = w.x * glm::vec3(tangents[3 * t]) + w.y * glm::vec3(tangents[3 * t + 1]) +
                       w.z * glm::vec3(tangents[3 * t + 2]);
  const glm::vec3 tan = glm::normalize(ti - n * glm::dot(n, ti));
  const glm::vec3 bit = tangents[3 * t].w * glm::cross(n, tan);
  const glm::vec3 v = 2.0f * glm::vec3(value[0], value[1], value[2]) - 1.0f;
  return glm::normalize(v.x * tan + v.y * bit + v.z * n);
}

TEST(NormalSeams, CopiesDecodeToOneObjectNormalInTheirOwnFrames) {
  const core::PolygonSoup cube = rectatlas::test::subdividedCube(4);
  const core::HalfedgeMesh mesh = core::HalfedgeMesh::build(cube);
  const core::LayoutResult layout = core::computeLayout(mesh);
  ASSERT_EQ(layout.validate(), "");
  core::AtlasOptions options;
  options.targets.texelsPerUnit = 4;
  const core::AtlasResult atlas = core::computeAtlas(layout, options);
  ASSERT_EQ(atlas.validate(), "");
  const BakeAtlas bake = bakeAtlasOf(layout, atlas);
  ASSERT_EQ(bake.validate(), "");
  const TexelSamples samples = computeTexelSamples(bake);

  // The high mesh: the same cube with every vertex pushed onto the sphere through its corners,
  // normals radial.
  TriangleMesh high;
  const glm::vec3 centre(2.0f);
  for (const glm::vec3& p : bake.positions) {
    const glm::vec3 d = glm::normalize(p - centre);
    high.positions.push_back(centre + 2.0f * std::sqrt(3.0f) * d);
    high.normals.push_back(d);
  }
  high.triangles = bake.triangles;
  const RayScene scene(std::move(high));
  NormalMapOptions nm;
  nm.cageDistance = 2.0f;
  BakeStats stats;
  const Image image = bakeNormalMap(bake, samples, scene, nm, &stats);
  EXPECT_EQ(stats.misses, 0u);

  const std::vector<glm::vec4> tangents = computeCornerTangents(bake);
  size_t pairs = 0, turnedPairs = 0;
  double worst = 0;
  for (const Cut& cut : bake.cuts) {
    if (cut.kind != CutKind::kInvisibleX1) continue;
    for (const TexelCopy& c : cut.copies) {
      if (samples.triangle[c.a] == kNoTriangle || samples.triangle[c.b] == kNoTriangle) continue;
      ++pairs;
      const glm::vec3 na = decode(image.texel(c.a), samples, tangents, c.a);
      const glm::vec3 nb = decode(image.texel(c.b), samples, tangents, c.b);
      worst = std::max(worst, double(glm::length(na - nb)));
      // Where the two frames differ, equal object normals need different tangent-space values:
      // a plain copy of the value (the bake before this test) is wrong there.
      const float* va = image.texel(c.a);
      const float* vb = image.texel(c.b);
      if (std::abs(va[0] - vb[0]) + std::abs(va[1] - vb[1]) > 0.05f) ++turnedPairs;
    }
  }
  ASSERT_GT(pairs, 100u);
  EXPECT_GT(turnedPairs, pairs / 10) << "the cube's cuts should join patches in turned frames";
  // Float image: the two decodes differ only by the interpolation of corner frames at points that
  // coincide in 3D.
  EXPECT_LT(worst, 2e-3) << pairs << " copy pairs";
}

// The flat case still holds on the real atlas: the low mesh against itself is (0.5, 0.5, 1)
// everywhere, padding and dilated texels included.
TEST(NormalSeams, MeshAgainstItselfIsFlatEverywhereAtMipLevelTwo) {
  const core::PolygonSoup cube = rectatlas::test::subdividedCube(4);
  const core::HalfedgeMesh mesh = core::HalfedgeMesh::build(cube);
  const core::LayoutResult layout = core::computeLayout(mesh);
  core::AtlasOptions options;
  options.targets.texelsPerUnit = 8;
  options.targets.mipLevel = 2;
  const core::AtlasResult atlas = core::computeAtlas(layout, options);
  const BakeAtlas bake = bakeAtlasOf(layout, atlas);
  const TexelSamples samples = computeTexelSamples(bake);
  const RayScene scene(TriangleMesh{bake.positions, bake.triangles, {}});
  const Image image = bakeNormalMap(bake, samples, scene);
  float worst = 0;
  uint32_t texelsInPatches = 0;
  for (const PatchRect& r : bake.patches)
    for (uint32_t j = r.y; j < r.y + r.h; ++j)
      for (uint32_t i = r.x; i < r.x + r.w; ++i) {
        const float* v = image.texel(bake.texelIndex(i, j));
        worst = std::max({worst, std::abs(v[0] - 0.5f), std::abs(v[1] - 0.5f), std::abs(v[2] - 1.0f)});
        ++texelsInPatches;
      }
  EXPECT_GT(texelsInPatches, 0u);
  EXPECT_LT(worst, 1.0f / 255.0f);
}

}  // namespace
}  // namespace rectatlas::bake
