// Texel G-buffer: exact coverage of a rectangle patch whose corners sit on texel centres (its
// boundary texels included), positions on the linear map, patch ids on both sides of a shared
// edge, and agreement with a CPU inverse map on a real mesh.
#include <cmath>
#include <cstdio>
#include <vector>

#include "rectatlas/core/io.h"
#include "rectatlas/render/texel_gbuffer.h"
#include "render_test_util.h"

namespace rectatlas::render::test {
namespace {

constexpr uint32_t kGrid = 16;

glm::vec2 texelCentre(float i, float j) { return {(i + 0.5f) / kGrid, (j + 0.5f) / kGrid}; }

// The rectangle between texel centres (i0, j0) and (i1, j1) as two triangles, position = (i, j, 1)
// at texel (i, j) so that the expected position of every texel is its own index.
void addPatch(std::vector<TexelVertex>& out, float i0, float j0, float i1, float j1, uint32_t patch) {
  auto vertex = [&](float i, float j) {
    return TexelVertex{glm::vec3(i, j, 1.0f), glm::vec3(0, 0, 1), glm::vec4(1, 0, 0, 1), texelCentre(i, j), patch};
  };
  const TexelVertex a = vertex(i0, j0), b = vertex(i1, j0), c = vertex(i1, j1), d = vertex(i0, j1);
  for (const TexelVertex& v : {a, b, c, a, c, d}) out.push_back(v);
}

class TexelTest : public TexelRasterizerTest {};

TEST_F(TexelTest, RectanglePatchCoversItsTexelsBoundaryIncluded) {
  std::vector<TexelVertex> tris;
  addPatch(tris, 2, 3, 10, 7, 5);  // 8 x 4 patch: 9 x 5 texels
  const TexelGBuffer g = rasterizeTexels(ctx, rasterizer, tris, kGrid, kGrid);
  ASSERT_TRUE(g.boundaryTexels) << "lavapipe has fillModeNonSolid";
  int covered = 0;
  for (uint32_t j = 0; j < kGrid; ++j)
    for (uint32_t i = 0; i < kGrid; ++i) {
      const glm::vec4 p = g.position.at(i, j);
      const bool inside = i >= 2 && i <= 10 && j >= 3 && j <= 7;
      ASSERT_EQ(p.w, inside ? 1.0f : 0.0f) << "texel " << i << "," << j;
      if (!inside) continue;
      ++covered;
      EXPECT_NEAR(p.x, float(i), 1e-4f) << i << "," << j;
      EXPECT_NEAR(p.y, float(j), 1e-4f) << i << "," << j;
      EXPECT_EQ(g.normal.at(i, j).w, 5.0f);
      EXPECT_NEAR(g.normal.at(i, j).z, 1.0f, 1e-6f);
    }
  EXPECT_EQ(covered, 45);
}

TEST_F(TexelTest, WithoutPointAndLinePassesBoundaryTexelsAreMissing) {
  // Must-fail for the point and line passes: the triangles alone miss texel centres on edges.
  TexelRasterizer fillOnly = rasterizer;
  fillOnly.lines = fillOnly.points = VK_NULL_HANDLE;
  std::vector<TexelVertex> tris;
  addPatch(tris, 2, 3, 10, 7, 5);
  const TexelGBuffer g = rasterizeTexels(ctx, fillOnly, tris, kGrid, kGrid);
  EXPECT_FALSE(g.boundaryTexels);
  int covered = 0;
  for (uint32_t j = 0; j < kGrid; ++j)
    for (uint32_t i = 0; i < kGrid; ++i) covered += g.position.at(i, j).w > 0.5f;
  EXPECT_LT(covered, 45);
  std::printf("fill only: %d of 45 texels\n", covered);
}

TEST_F(TexelTest, SharedEdgeIsCoveredOnceWithEqualPositions) {
  std::vector<TexelVertex> tris;
  addPatch(tris, 1, 1, 6, 9, 1);
  addPatch(tris, 6, 1, 14, 9, 2);  // shares the column of texel centres i = 6
  const TexelGBuffer g = rasterizeTexels(ctx, rasterizer, tris, kGrid, kGrid);
  for (uint32_t j = 1; j <= 9; ++j) {
    for (uint32_t i = 1; i <= 14; ++i) {
      ASSERT_EQ(g.position.at(i, j).w, 1.0f) << i << "," << j;
      EXPECT_NEAR(g.position.at(i, j).x, float(i), 1e-4f);
      if (i != 6) {
        EXPECT_EQ(g.normal.at(i, j).w, i < 6 ? 1.0f : 2.0f) << i << "," << j;
      }
    }
    const float shared = g.normal.at(6, j).w;
    EXPECT_TRUE(shared == 1.0f || shared == 2.0f);
  }
}

// CPU inverse map on a real mesh: for texel centres strictly inside one UV triangle (a margin of
// 1e-3 texel from its edges, and no other triangle claiming them), barycentric interpolation of
// the positions; the device must agree within 1e-4 of the bounding-box diagonal.
TEST_F(TexelTest, AgreesWithACpuInverseMapOnSpot) {
  const core::PolygonSoup soup = core::readMesh(std::string(RA_SOURCE_DIR) + "/scenes/spot_quadrangulated.obj");
  const DisplayMesh mesh = displayMeshFromSoup(soup);
  const std::vector<TexelVertex> tris = flatTexelVertices(mesh);
  constexpr uint32_t kSize = 256;
  const TexelGBuffer g = rasterizeTexels(ctx, rasterizer, tris, kSize, kSize);
  std::printf("spot %zu triangles, %ux%u texels: %.1f ms\n", tris.size() / 3, kSize, kSize, g.seconds * 1e3);

  std::vector<int> claims(size_t(kSize) * kSize, 0);
  std::vector<glm::vec3> expected(size_t(kSize) * kSize);
  for (size_t t = 0; t < tris.size(); t += 3) {
    const glm::dvec2 a = glm::dvec2(tris[t].uv) * double(kSize), b = glm::dvec2(tris[t + 1].uv) * double(kSize),
                     c = glm::dvec2(tris[t + 2].uv) * double(kSize);
    const double area = (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
    if (std::abs(area) < 1e-12) continue;
    const int x0 = std::max(0, int(std::floor(std::min({a.x, b.x, c.x}))));
    const int x1 = std::min(int(kSize) - 1, int(std::ceil(std::max({a.x, b.x, c.x}))));
    const int y0 = std::max(0, int(std::floor(std::min({a.y, b.y, c.y}))));
    const int y1 = std::min(int(kSize) - 1, int(std::ceil(std::max({a.y, b.y, c.y}))));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const glm::dvec2 p(x + 0.5, y + 0.5);
        const double wa = ((b.x - p.x) * (c.y - p.y) - (c.x - p.x) * (b.y - p.y)) / area;
        const double wb = ((c.x - p.x) * (a.y - p.y) - (a.x - p.x) * (c.y - p.y)) / area;
        const double wc = 1.0 - wa - wb;
        const double margin = 1e-3 / std::max({glm::length(b - a), glm::length(c - b), glm::length(a - c)});
        if (wa < -margin || wb < -margin || wc < -margin) continue;
        const size_t k = size_t(y) * kSize + x;
        claims[k] += (wa > margin && wb > margin && wc > margin) ? 1 : 2;  // on an edge: not compared
        expected[k] = glm::vec3(wa * glm::dvec3(tris[t].position) + wb * glm::dvec3(tris[t + 1].position) +
                                wc * glm::dvec3(tris[t + 2].position));
      }
  }
  const float diagonal = glm::length(mesh.hi - mesh.lo);
  double worst = 0;
  size_t compared = 0, missing = 0;
  for (size_t k = 0; k < claims.size(); ++k) {
    if (claims[k] != 1) continue;
    const glm::vec4 got = g.position.at(uint32_t(k % kSize), uint32_t(k / kSize));
    if (got.w != 1.0f) {
      ++missing;
      continue;
    }
    worst = std::max(worst, double(glm::length(glm::vec3(got) - expected[k])));
    ++compared;
  }
  EXPECT_EQ(missing, 0u);
  EXPECT_GT(compared, 1000u);
  EXPECT_LE(worst, 1e-4 * diagonal) << "diagonal " << diagonal;
  std::printf("compared %zu texels: max |device - cpu| = %.2e (%.2e of the diagonal)\n", compared, worst,
              worst / diagonal);
}

}  // namespace
}  // namespace rectatlas::render::test
