// The atlas (paper §4-5): sizing -> parametrization -> packing. Exact UVs on a flat grid, six
// squares on a subdivided cube, validate() and no flip on small corpus meshes, must-fail cases.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "../mesh_builders.h"
#include "layout_fixture.h"
#include "rectatlas/core/atlas.h"
#include "rectatlas/core/errors.h"
#include "rectatlas/core/halfedge_mesh.h"
#include "rectatlas/core/io.h"
#include "rectatlas/core/layout.h"
#include "rectatlas/core/param/rectangle_map.h"

namespace rectatlas::core {
namespace {

using rectatlas::test::Built;
using rectatlas::test::layoutOf;

AtlasOptions perUnit(double texelsPerUnit) {
  AtlasOptions o;
  o.targets.texelsPerUnit = texelsPerUnit;
  return o;
}

TEST(RectangleMap, FlatGridIsTheIdentityUpToASymmetry) {
  const auto b = layoutOf(test::grid(4, 3));
  const AtlasResult A = computeAtlas(b->layout, perUnit(1));
  ASSERT_EQ(A.maps.patches.size(), 1u);
  const param::PatchMap& P = A.maps.patches[0];
  EXPECT_EQ(P.kind, param::PatchMapKind::Rectangle);
  EXPECT_EQ(std::min(P.m, P.n), 3);
  EXPECT_EQ(std::max(P.m, P.n), 4);
  EXPECT_EQ(P.vertexCount, 20u);
  EXPECT_EQ(P.triangleCount, 24u);
  EXPECT_EQ(P.flipped, 0u);
  EXPECT_EQ(param::validate(b->layout, A.sizes, A.maps), "");
  // Every vertex of a unit grid lands on an integer point (an isometry of the rectangle).
  for (uint32_t i = 0; i < P.vertexCount; ++i) {
    const Vec2d q = A.maps.uv[i];
    EXPECT_NEAR(q.x, std::round(q.x), 1e-9);
    EXPECT_NEAR(q.y, std::round(q.y), 1e-9);
  }
}

TEST(Atlas, FlatGridAtOneTexelPerUnitIsFiveByFourTexelsWithExactUvs) {
  const auto b = layoutOf(test::grid(4, 3));
  AtlasOptions o = perUnit(1);
  const AtlasResult A = computeAtlas(b->layout, o);
  EXPECT_EQ(A.validate(), "");
  ASSERT_EQ(A.rects.size(), 1u);
  const uint32_t w = A.packing.placements[0].rotated ? A.rects[0].h : A.rects[0].w;
  const uint32_t h = A.packing.placements[0].rotated ? A.rects[0].w : A.rects[0].h;
  EXPECT_EQ(std::min(w, h), 4u);
  EXPECT_EQ(std::max(w, h), 5u);
  const double W = A.packing.width, H = A.packing.height;
  EXPECT_EQ(A.stats.flipped, 0u);
  // Exact texel-centre UVs: 3D (i, j) goes to texel centre (x + 0.5 + s, y + 0.5 + t), with
  // (s, t) one of the isometries of the 4 x 3 grid onto its placed rectangle.
  const param::PatchMap& P = A.maps.patches[0];
  const pack::Placement& at = A.packing.placements[0];
  bool anyIsometry = false;
  for (int iso = 0; iso < 8 && !anyIsometry; ++iso) {
    bool all = true;
    for (uint32_t i = 0; i < P.vertexCount && all; ++i) {
      const Vec3d p = b->mesh.position(VertexId(A.maps.vertexOf[i]));
      double s = p.x, t = p.y;
      if (iso & 1) std::swap(s, t);
      if (iso & 2) s = double(w - 1) - s;
      if (iso & 4) t = double(h - 1) - t;
      const double u = (at.x + 0.5 + s) / W, v = (at.y + 0.5 + t) / H;
      all = std::abs(A.uv[i].x - u) < 1e-12 && std::abs(A.uv[i].y - v) < 1e-12;
    }
    anyIsometry = all;
  }
  EXPECT_TRUE(anyIsometry);
  EXPECT_NEAR(A.stats.r10, 1.0, 1e-9);
  EXPECT_NEAR(A.stats.r90, 1.0, 1e-9);
  EXPECT_NEAR(A.stats.mipsMean, 2.0, 1e-9);
  EXPECT_DOUBLE_EQ(A.stats.visibleCutRatio, 0.0);  // no interior arc
}

// MIP level l (§5): sizes solved and packed at level l, the atlas scaled back by 2^l. The 4 x 3
// grid at 4 texels per unit is 16 x 12 at level 0 (17 x 13 texels: the smallest power-of-two
// atlas of aspect <= 2 holding it is 32 x 16), 8 x 6 at level 1 (9 x 7 texels in 16 x 8, i.e.
// 32 x 16 at level 0, the patch 18 x 14 there), 4 x 3 at level 2 (5 x 4 in 8 x 4, 32 x 16 at
// level 0, the patch 20 x 16). Every grid vertex sits on a level-l texel centre.
TEST(Atlas, MipLevelSolvesAtLevelLAndScalesTheAtlasBackByTwoToTheL) {
  const auto b = layoutOf(test::grid(4, 3));
  const uint32_t levelW[3] = {32, 16, 8}, levelH[3] = {16, 8, 4};
  const uint32_t rectLong[3] = {17, 18, 20}, rectShort[3] = {13, 14, 16};
  for (uint32_t l = 0; l <= 2; ++l) {
    SCOPED_TRACE(l);
    AtlasOptions o = perUnit(4);
    o.targets.mipLevel = l;
    const AtlasResult A = computeAtlas(b->layout, o);
    ASSERT_EQ(A.validate(), "");
    EXPECT_EQ(A.mipLevel, l);
    EXPECT_EQ(A.levelScale(), 1u << l);
    EXPECT_EQ(A.levelWidth(), levelW[l]);
    EXPECT_EQ(A.levelHeight(), levelH[l]);
    EXPECT_EQ(A.width(), 32u);
    EXPECT_EQ(A.height(), 16u);
    ASSERT_EQ(A.patchCount(), 1u);
    const param::PatchMap& P = A.maps.patches[0];
    EXPECT_EQ(std::max(P.m, P.n), int32_t(16 >> l));
    EXPECT_EQ(std::min(P.m, P.n), int32_t(12 >> l));
    const AtlasRect r = A.patchRect(0), r0 = A.patchRect0(0);
    EXPECT_EQ(r0.x, r.x << l);
    EXPECT_EQ(r0.y, r.y << l);
    EXPECT_EQ(std::max(r0.w, r0.h), rectLong[l]);
    EXPECT_EQ(std::min(r0.w, r0.h), rectShort[l]);
    EXPECT_EQ(r0.w, uint32_t((r.rotated ? P.n : P.m) + 1) << l);
    EXPECT_EQ(r0.h, uint32_t((r.rotated ? P.m : P.n) + 1) << l);
    EXPECT_LE(r0.x + r0.w, A.width());
    EXPECT_LE(r0.y + r0.h, A.height());
    // Utilization is the same at both levels: (m+1)(n+1) 4^l / (W_l H_l 4^l).
    EXPECT_DOUBLE_EQ(A.packing.utilization(),
                     double(r0.w) * r0.h / (double(A.width()) * A.height()));
    // Every vertex (corners included) on a level-l texel centre: u W_l - 0.5 is an integer
    // inside the rectangle, and at level 0 it is the centre of a 2^l x 2^l block of texels.
    uint32_t corners = 0;
    for (uint32_t i = 0; i < P.vertexCount; ++i) {
      const double x = A.uv[i].x * A.levelWidth() - 0.5, y = A.uv[i].y * A.levelHeight() - 0.5;
      EXPECT_NEAR(x, std::round(x), 1e-9);
      EXPECT_NEAR(y, std::round(y), 1e-9);
      EXPECT_GE(std::round(x), double(r.x));
      EXPECT_LE(std::round(x), double(r.x + r.w - 1));
      const Vec2d q0 = A.texelUv0(i);
      EXPECT_NEAR(q0.x, std::ldexp(std::round(x) + 0.5, int(l)) - 0.5, 1e-9);
      EXPECT_NEAR(q0.y, std::ldexp(std::round(y) + 0.5, int(l)) - 0.5, 1e-9);
      const bool cornerX = std::round(x) == r.x || std::round(x) == r.x + r.w - 1;
      const bool cornerY = std::round(y) == r.y || std::round(y) == r.y + r.h - 1;
      if (cornerX && cornerY) {
        ++corners;
        // The corner is the centre of the corner block of the level-0 rectangle.
        const double half = std::ldexp(0.5, int(l)) - 0.5;
        EXPECT_TRUE(std::abs(q0.x - (r0.x + half)) < 1e-9 ||
                    std::abs(q0.x - (r0.x + r0.w - 1 - half)) < 1e-9);
        EXPECT_TRUE(std::abs(q0.y - (r0.y + half)) < 1e-9 ||
                    std::abs(q0.y - (r0.y + r0.h - 1 - half)) < 1e-9);
      }
    }
    EXPECT_EQ(corners, 4u);
    // Distortion is measured at level 0: the isometric grid stays perfect, density 16 / unit^2.
    EXPECT_NEAR(A.stats.mipsMean, 2.0, 1e-9);
    EXPECT_NEAR(A.stats.rMedian, 16.0, 1e-9);
    const nlohmann::json j = atlasReportJson(A);
    EXPECT_EQ(j["atlas"]["width"].get<uint32_t>(), 32u);
    EXPECT_EQ(j["atlas"]["height"].get<uint32_t>(), 16u);
    EXPECT_EQ(j["atlas"]["mip_level"].get<uint32_t>(), l);
    EXPECT_EQ(j["atlas"]["level_width"].get<uint32_t>(), levelW[l]);
  }
}

// Filling the atlas (§5 packing; AtlasFillOptions). Budget mode: an atlas of at most N_T = 1024
// texels is 32 x 32; the 4 x 3 grid keeps its aspect, so its longest side is the limit: 31 x 24
// at best (scale in [7.83, 7.875): 3 s rounds to 24 while 4 s still rounds to 31; 32 x 25 texels,
// 0.78 of the atlas), found in a bounded number of rounds.
TEST(AtlasFill, BudgetFillsTheLargestPowerOfTwoAtlasWithinTheBudget) {
  const auto b = layoutOf(test::grid(4, 3));
  AtlasOptions o;
  o.targets.texels = 1024;
  const AtlasResult A = computeAtlas(b->layout, o);
  ASSERT_EQ(A.validate(), "");
  EXPECT_EQ(A.fill.mode, AtlasFillMode::Budget);
  EXPECT_EQ(A.fill.targetWidth, 32u);
  EXPECT_EQ(A.fill.targetHeight, 32u);
  EXPECT_EQ(A.width(), 32u);
  EXPECT_EQ(A.height(), 32u);
  EXPECT_FALSE(A.fill.fallback);
  EXPECT_GE(A.fill.rounds, 2u);  // the first scale, sqrt(0.97 N_T / area), does not fit
  EXPECT_LE(A.fill.rounds, o.fill.maxRounds);
  EXPECT_EQ(A.fill.history.size(), A.fill.rounds);
  EXPECT_FALSE(A.fill.history[0].packed);
  const AtlasRect r = A.patchRect0(0);
  EXPECT_EQ(std::max(r.w, r.h), 32u);
  EXPECT_EQ(std::min(r.w, r.h), 25u);
  EXPECT_DOUBLE_EQ(A.packing.utilization(), 800.0 / 1024.0);
  EXPECT_NEAR(A.stats.mipsMean, 2.0, 0.01);  // 31 / 4 vs 24 / 3 texels per unit: 2.001
  // 2^11 texels: the largest power-of-two atlas of aspect <= 2 within it is 64 x 32.
  o.targets.texels = 2048;
  const AtlasResult B = computeAtlas(b->layout, o);
  EXPECT_EQ(B.validate(), "");
  EXPECT_EQ(B.width(), 64u);
  EXPECT_EQ(B.height(), 32u);
  // The texel scale of the old default (sqrt(N_T / area)) gives 37 x 28 texels: a 64 x 32 atlas
  // for a 1024-texel budget, the doubling the fill avoids.
  EXPECT_GT(A.targetReport.texelsPerUnit, 7.5);
  EXPECT_LT(A.targetReport.texelsPerUnit, std::sqrt(1024.0 / 12.0));
}

// Fixed mode: --atlas 40x30 is filled exactly by the 4 x 3 grid at 39 x 29 (40 x 30 texels), at
// level 0 and at MIP level 1 (19 x 14 at level 1: 20 x 15 texels, 40 x 30 at level 0).
TEST(AtlasFill, FixedAtlasIsFilledExactly) {
  const auto b = layoutOf(test::grid(4, 3));
  for (uint32_t l = 0; l <= 1; ++l) {
    SCOPED_TRACE(l);
    AtlasOptions o;
    o.fill.width = 40, o.fill.height = 30;
    o.fill.goodEnough = 1;  // only the exact fill stops the rounds early
    o.targets.mipLevel = l;
    const AtlasResult A = computeAtlas(b->layout, o);
    ASSERT_EQ(A.validate(), "");
    EXPECT_EQ(A.fill.mode, AtlasFillMode::Fixed);
    EXPECT_EQ(A.width(), 40u);
    EXPECT_EQ(A.height(), 30u);
    EXPECT_EQ(A.levelWidth(), 40u >> l);
    const AtlasRect r = A.patchRect0(0);
    EXPECT_EQ(r.w, 40u);
    EXPECT_EQ(r.h, 30u);
    EXPECT_DOUBLE_EQ(A.packing.utilization(), 1.0);
    EXPECT_LE(A.fill.rounds, o.fill.maxRounds);
  }
}

// The subdivided cube's six faces at their minimum size (1 x 1, 2 x 2 texels) tile a 6 x 4
// atlas exactly; a 4 x 4 atlas cannot hold them at any scale (SolverError), and malformed fixed
// sizes are InvalidInput.
TEST(AtlasFill, FixedAtlasAtMinimumSizesAndItsFailures) {
  LayoutOptions sixFaces;  // the traced graph's six cube faces (track removal leaves two strips)
  sixFaces.removeTracks = false;
  const auto b = layoutOf(test::subdividedCube(4), sixFaces);
  AtlasOptions o;
  o.fill.width = 6, o.fill.height = 4;
  const AtlasResult A = computeAtlas(b->layout, o);
  ASSERT_EQ(A.validate(), "");
  EXPECT_EQ(A.width(), 6u);
  EXPECT_EQ(A.height(), 4u);
  EXPECT_DOUBLE_EQ(A.packing.utilization(), 1.0);
  for (const param::PatchMap& P : A.maps.patches) {
    EXPECT_EQ(P.m, 1);
    EXPECT_EQ(P.n, 1);
  }
  o.fill.width = 4;
  EXPECT_THROW(computeAtlas(b->layout, o), SolverError);
  o.fill.width = 0;
  EXPECT_THROW(computeAtlas(b->layout, o), InvalidInput);
  o.fill.width = 1 << 15;  // above packing.maxSize (16384)
  EXPECT_THROW(computeAtlas(b->layout, o), InvalidInput);
  o.fill.width = 6, o.fill.height = 6, o.targets.mipLevel = 2;  // not multiples of 4
  EXPECT_THROW(computeAtlas(b->layout, o), InvalidInput);
  AtlasOptions s;
  s.fill.width = 64, s.fill.height = 64, s.targets.texelsPerUnit = 1;
  EXPECT_THROW(computeAtlas(b->layout, s), InvalidInput);
}

// --max-size bounds the budget atlas: at most 16 x 16 even with the default 2^20 texels, and
// SolverError when the patches cannot fit even at their minimum sizes (six 2 x 2 in 2 x 2).
TEST(AtlasFill, MaxSizeBoundsTheBudgetAtlas) {
  LayoutOptions sixFaces;  // the traced graph's six cube faces (track removal leaves two strips)
  sixFaces.removeTracks = false;
  const auto b = layoutOf(test::subdividedCube(4), sixFaces);
  AtlasOptions o;
  o.packing.maxSize = 16;
  const AtlasResult A = computeAtlas(b->layout, o);
  ASSERT_EQ(A.validate(), "");
  EXPECT_EQ(A.width(), 16u);
  EXPECT_EQ(A.height(), 16u);
  EXPECT_GE(A.packing.utilization(), 0.5);  // six equal squares: 6 x 5^2 / 16^2 at best 0.59
  o.packing.maxSize = 2;
  EXPECT_THROW(computeAtlas(b->layout, o), SolverError);
}

TEST(Atlas, SubdividedCubeGivesSixSquaresWithoutFlip) {
  LayoutOptions sixFaces;  // the traced graph's six cube faces (track removal leaves two strips)
  sixFaces.removeTracks = false;
  const auto b = layoutOf(test::subdividedCube(4), sixFaces);
  ASSERT_EQ(b->layout.patchCount(), 6u);
  const AtlasResult A = computeAtlas(b->layout, perUnit(2));
  EXPECT_EQ(A.validate(), "");
  EXPECT_EQ(A.stats.flipped, 0u);
  for (const param::PatchMap& P : A.maps.patches) {
    EXPECT_EQ(P.kind, param::PatchMapKind::Rectangle);
    EXPECT_EQ(P.m, P.n);
    EXPECT_EQ(P.m, A.maps.patches[0].m);
  }
  EXPECT_DOUBLE_EQ(A.stats.visibleCutRatio, 0.0);  // every arc constraint kept
  EXPECT_NEAR(A.stats.r10, 1.0, 1e-9);
  EXPECT_NEAR(A.stats.r90, 1.0, 1e-9);
  EXPECT_NEAR(A.stats.mipsMean, 2.0, 1e-9);
}

TEST(Atlas, MustFailWhenAUvLeavesItsRectangle) {
  const auto b = layoutOf(test::grid(4, 3));
  AtlasResult A = computeAtlas(b->layout, perUnit(1));
  ASSERT_EQ(A.validate(), "");
  A.uv[0].x += 10.0 / A.packing.width;
  EXPECT_NE(A.validate(), "");
}

TEST(RectangleMap, MustFailOnAFlippedTriangle) {
  const auto b = layoutOf(test::grid(4, 3));
  AtlasResult A = computeAtlas(b->layout, perUnit(1));
  param::RectangleMaps& M = A.maps;
  M.patches[0].flipped = 1;
  EXPECT_NE(param::validate(b->layout, A.sizes, M), "");
  EXPECT_NE(A.validate(), "");
}

// Unwelded input (issue 4: fg_testpilot, fg_a4f_tanker): a 4 x 3 grid whose columns 2 and 3
// coincide, so the middle column of quads has zero 3D width: zero-length edges on the bottom and
// top sides and between interior vertices. Spread by pure 3D length, the coincident side
// vertices got one UV (zero-area triangles, counted as flipped); every boundary edge now gets a
// positive interval and a row with a degenerate star uniform weights, so the map stays an
// embedding.
// Coincident up to rounding (1e-13 apart) is as bad: a mean-value weight of ~1e13 glued the two
// interior vertices to one UV.
class CoincidentColumns : public ::testing::TestWithParam<double> {};

TEST_P(CoincidentColumns, UnweldedInputDoesNotFlip) {
  PolygonSoup soup = test::grid(4, 3);
  for (Vec3d& p : soup.positions)
    if (p.x >= 3) p.x -= 1 - GetParam();  // x = 0, 1, 2, 2 + gap, 3 + gap
  const auto b = layoutOf(soup);
  ASSERT_EQ(b->layout.patchCount(), 1u);
  const AtlasResult A = computeAtlas(b->layout, perUnit(2));
  const param::PatchMap& P = A.maps.patches[0];
  ASSERT_EQ(P.kind, param::PatchMapKind::Rectangle);
  EXPECT_EQ(P.triangleCount, 24u);
  EXPECT_EQ(P.flipped, 0u);
  EXPECT_EQ(A.maps.flipped, 0u);
  EXPECT_EQ(param::validate(b->layout, A.sizes, A.maps), "");
  EXPECT_EQ(A.validate(), "");
  // No two of the 20 vertices share a UV, and every triangle has positive area.
  for (uint32_t i = 0; i < P.vertexCount; ++i)
    for (uint32_t j = i + 1; j < P.vertexCount; ++j)
      EXPECT_GT(std::hypot(A.maps.uv[P.firstVertex + i].x - A.maps.uv[P.firstVertex + j].x,
                           A.maps.uv[P.firstVertex + i].y - A.maps.uv[P.firstVertex + j].y),
                1e-6)
          << "local vertices " << i << " and " << j;
  for (uint32_t t = P.firstTriangle; t < P.firstTriangle + P.triangleCount; ++t) {
    const auto& tri = A.maps.triangles[t];
    const Vec2d a = A.maps.uv[tri[0]], b1 = A.maps.uv[tri[1]], c1 = A.maps.uv[tri[2]];
    EXPECT_GT((b1.x - a.x) * (c1.y - a.y) - (b1.y - a.y) * (c1.x - a.x), 1e-9) << "triangle " << t;
  }
}

INSTANTIATE_TEST_SUITE_P(RectangleMap, CoincidentColumns, ::testing::Values(0.0, 1e-13));

// validate() and no flip on small corpus meshes.
class AtlasCorpus : public ::testing::TestWithParam<const char*> {};

TEST_P(AtlasCorpus, ValidWithoutFlip) {
  const std::filesystem::path path =
      std::filesystem::path(RA_SHARED_DIR) / "corpus" / (std::string(GetParam()) + ".obj");
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no corpus mesh " << path;
  const auto b = layoutOf(readMesh(path.string()));
  AtlasOptions o;
  o.targets.texels = 1 << 18;
  const AtlasResult A = computeAtlas(b->layout, o);
  EXPECT_EQ(A.validate(), "");
  EXPECT_EQ(A.stats.flipped, 0u);
  EXPECT_EQ(A.maps.nonEmbeddable, 0u);
  if (std::string(GetParam()) == "qf_stanford_bunny_holes_4k") {
    EXPECT_GT(A.maps.boundingSquare, 0u);  // open patches that are not rectangles: no flip either
  }
  // The budget fills the largest power-of-two atlas of at most N_T texels (2^18: 512 x 512).
  EXPECT_EQ(A.fill.mode, AtlasFillMode::Budget);
  EXPECT_EQ(A.width(), 512u);
  EXPECT_EQ(A.height(), 512u);
  EXPECT_FALSE(A.fill.fallback);
  EXPECT_LE(A.fill.rounds, o.fill.maxRounds);
  EXPECT_GE(A.packing.utilization(), 0.8);
  EXPECT_GE(A.stats.r10, 0.0);
  EXPECT_LE(A.stats.r10, 1.0);
  EXPECT_GE(A.stats.r90, 1.0);
  EXPECT_GE(A.stats.mipsMean, 2.0);
}

// qf_armadillo_10k has a sizing component of ~400 merged variables: the windowed MILP solves it
// (integer_sizes.h, method (4)) where the fallback made 91-99% of the cut length visible.
TEST(AtlasCorpusLarge, ArmadilloLargeComponentKeepsItsCutsInvisible) {
  const std::filesystem::path path =
      std::filesystem::path(RA_SHARED_DIR) / "corpus" / "qf_armadillo_10k.obj";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no corpus mesh " << path;
  const auto b = layoutOf(readMesh(path.string()));
  AtlasOptions o;
  o.targets.texels = 1 << 18;
  const AtlasResult A = computeAtlas(b->layout, o);
  EXPECT_EQ(A.validate(), "");
  EXPECT_EQ(A.stats.flipped, 0u);
  EXPECT_GT(A.sizes.windowedComponents, 0u);
  EXPECT_EQ(A.sizes.fallbackComponents, 0u);
  EXPECT_NE(A.sizes.status, sizing::SolverStatus::Fallback);
  EXPECT_LT(A.stats.visibleCutRatio, 0.12);  // the paper's Table 1 figure for remeshed scans
  EXPECT_GE(A.packing.utilization(), 0.8);
}

// The atlas solves the sizes at its MIP level with SizeOptions::atMipLevel: at l = 2 (bake-all's
// default) the default is the ratio rule alone, the same drops and lengths as
// `--ratio-selection 0`; an explicit bound 2 still selects and reweights there (it keeps more
// arcs, pressing lengths to the edge of [t/2, 2t]: suzanne's patch 22 at 0.72 x 0.60 of its
// target, and its chart 21 / 22 cut then fails verify's rendered band in bake-all).
TEST(AtlasCorpusMip, LevelTwoSizesWithTheRatioRuleAloneByDefault) {
  const std::filesystem::path path = std::filesystem::path(RA_SHARED_DIR) / "corpus" / "suzanne.obj";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no corpus mesh " << path;
  const auto b = layoutOf(readMesh(path.string()));
  AtlasOptions o = perUnit(132.8376121979881);  // bake-all's scale for suzanne (512 x 512)
  o.targets.mipLevel = 2;
  const AtlasResult D = computeAtlas(b->layout, o);
  AtlasOptions rule = o;
  rule.sizes.setRatioSelection(0);
  const AtlasResult R = computeAtlas(b->layout, rule);
  AtlasOptions two = o;
  two.sizes.setRatioSelection(2);
  const AtlasResult T = computeAtlas(b->layout, two);
  for (const AtlasResult* A : {&D, &R, &T}) ASSERT_EQ(A->validate(), "");
  EXPECT_DOUBLE_EQ(D.sizes.selectionBound, 0.0);
  EXPECT_EQ(D.sizes.reweightRounds, 0u);
  EXPECT_EQ(D.sizes.relaxedSelected, 0u);
  EXPECT_GT(D.sizes.relaxedRatio, 0u);
  EXPECT_EQ(D.sizes.length, R.sizes.length);
  EXPECT_EQ(D.sizes.drop, R.sizes.drop);
  EXPECT_DOUBLE_EQ(T.sizes.selectionBound, 2.0);
  EXPECT_GT(T.sizes.reweightRounds, 0u);
  EXPECT_LT(T.sizes.relaxedArcs(), D.sizes.relaxedArcs());
  // At level 0 the default selects and reweights.
  o.targets.mipLevel = 0;
  const AtlasResult Z = computeAtlas(b->layout, o);
  ASSERT_EQ(Z.validate(), "");
  EXPECT_DOUBLE_EQ(Z.sizes.selectionBound, 2.0);
  EXPECT_GT(Z.sizes.reweightRounds, 0u);
}

INSTANTIATE_TEST_SUITE_P(Small, AtlasCorpus,
                         ::testing::Values("spot_quadrangulated", "fandisk_quads", "qf_bunny_5k",
                                           "qf_stanford_bunny_holes_4k"));

nlohmann::json readJson(const std::filesystem::path& path) {
  std::ifstream f(path);
  return nlohmann::json::parse(f);
}

// `rectatlas atlas` on spot: the report agrees with /work/shared/tools/uvmetrics.py on the
// written OBJ: flips and overlap exactly, the area-ratio percentiles (normalised by the totals)
// and the MIPS mean within 1e-9 relative (both compute them on the same triangles in texel
// space; only summation order differs).
TEST(AtlasCli, ReportAgreesWithUvmetrics) {
  namespace fs = std::filesystem;
  const fs::path mesh = fs::path(RA_SHARED_DIR) / "corpus" / "spot_quadrangulated.obj";
  const fs::path checker = fs::path(RA_SHARED_DIR) / "tools" / "uvmetrics.py";
  if (!fs::exists(mesh) || !fs::exists(checker)) GTEST_SKIP() << "no corpus mesh or checker";
  if (!fs::exists("/usr/bin/python3")) GTEST_SKIP() << "no /usr/bin/python3";
  const fs::path dir = fs::temp_directory_path() / ("rectatlas_test_atlas_cli_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const fs::path obj = dir / "spot.obj", report = dir / "spot.json", metrics = dir / "metrics.json";
  const std::string run = std::string("'") + RA_CLI + "' atlas '" + mesh.string() + "' -o '" +
                          obj.string() + "' --report '" + report.string() + "' --texels 262144 --png '" +
                          (dir / "spot.png").string() + "'";
  ASSERT_EQ(std::system(run.c_str()), 0) << run;
  const nlohmann::json r = readJson(report);
  EXPECT_TRUE(fs::exists(dir / "spot.png"));
  EXPECT_TRUE(r["atlas_valid"].get<bool>());
  EXPECT_TRUE(r["valid"].get<bool>());
  for (const char* key : {"flipped", "R10", "R90", "mips_mean", "mips_p90", "visible_cut_ratio",
                          "overlap_texels", "patches"})
    EXPECT_TRUE(r.contains(key)) << key;
  const std::string size = std::to_string(r["atlas"]["width"].get<int>()) + "x" +
                           std::to_string(r["atlas"]["height"].get<int>());
  const std::string check = "/usr/bin/python3 '" + checker.string() + "' '" + obj.string() +
                            "' --texture-size " + size + " --res 512 --overlap-res 1024 --out '" +
                            metrics.string() + "' >/dev/null";
  ASSERT_EQ(std::system(check.c_str()), 0) << check;
  const nlohmann::json m = readJson(metrics);
  EXPECT_EQ(r["flipped"].get<int>(), 0);
  EXPECT_EQ(m["flipped"].get<int>(), r["flipped"].get<int>());
  EXPECT_EQ(m["uv_negative_tris"].get<int>(), 0);
  EXPECT_EQ(m["overlap_texels"].get<int>(), r["overlap_texels"].get<int>());
  EXPECT_EQ(m["charts"].get<int>(), r["patches"].get<int>());
  EXPECT_EQ(m["triangles"].get<int>(), r["triangles"].get<int>());
  auto near = [](double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(1.0, std::abs(b)); };
  EXPECT_TRUE(near(m["R_p10"].get<double>(), r["r_p10"].get<double>()));
  EXPECT_TRUE(near(m["R_p90"].get<double>(), r["r_p90"].get<double>()));
  EXPECT_TRUE(near(m["mips_mean"].get<double>(), r["mips_mean"].get<double>()));
  fs::remove_all(dir);
}

// `--mip-level 1` on spot: the report's atlas is level 0 (twice the level-1 packing in each
// dimension) and still agrees with uvmetrics.py given that level-0 size.
TEST(AtlasCli, MipLevelOneReportsTheLevelZeroAtlas) {
  namespace fs = std::filesystem;
  const fs::path mesh = fs::path(RA_SHARED_DIR) / "corpus" / "spot_quadrangulated.obj";
  const fs::path checker = fs::path(RA_SHARED_DIR) / "tools" / "uvmetrics.py";
  if (!fs::exists(mesh) || !fs::exists(checker)) GTEST_SKIP() << "no corpus mesh or checker";
  if (!fs::exists("/usr/bin/python3")) GTEST_SKIP() << "no /usr/bin/python3";
  const fs::path dir = fs::temp_directory_path() / ("rectatlas_test_atlas_cli_mip_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const fs::path obj = dir / "spot.obj", report = dir / "spot.json", metrics = dir / "metrics.json";
  const std::string run = std::string("'") + RA_CLI + "' atlas '" + mesh.string() + "' -o '" +
                          obj.string() + "' --report '" + report.string() +
                          "' --texels 262144 --mip-level 1";
  ASSERT_EQ(std::system(run.c_str()), 0) << run;
  const nlohmann::json r = readJson(report);
  EXPECT_TRUE(r["atlas_valid"].get<bool>());
  const nlohmann::json& a = r["atlas"];
  EXPECT_EQ(a["mip_level"].get<int>(), 1);
  EXPECT_EQ(a["width"].get<int>(), 2 * a["level_width"].get<int>());
  EXPECT_EQ(a["height"].get<int>(), 2 * a["level_height"].get<int>());
  const std::string size = std::to_string(a["width"].get<int>()) + "x" +
                           std::to_string(a["height"].get<int>());
  const std::string check = "/usr/bin/python3 '" + checker.string() + "' '" + obj.string() +
                            "' --texture-size " + size + " --res 512 --overlap-res 1024 --out '" +
                            metrics.string() + "' >/dev/null";
  ASSERT_EQ(std::system(check.c_str()), 0) << check;
  const nlohmann::json m = readJson(metrics);
  EXPECT_EQ(m["flipped"].get<int>(), 0);
  EXPECT_EQ(m["overlap_texels"].get<int>(), r["overlap_texels"].get<int>());
  auto near = [](double x, double y) { return std::abs(x - y) <= 1e-9 * std::max(1.0, std::abs(y)); };
  EXPECT_TRUE(near(m["mips_mean"].get<double>(), r["mips_mean"].get<double>()));
  EXPECT_TRUE(near(m["R_p90"].get<double>(), r["r_p90"].get<double>()));
  fs::remove_all(dir);
}

// `--atlas 1000x700` on spot: exactly that (non-power-of-two) atlas, filled, and the report agrees
// with uvmetrics.py given that size (distortion in texel space of a non-square atlas); bad sizes
// and an impossible --max-size exit 1.
TEST(AtlasCli, FixedAtlasSizeIsFilledAndBadSizesExitOne) {
  namespace fs = std::filesystem;
  const fs::path mesh = fs::path(RA_SHARED_DIR) / "corpus" / "spot_quadrangulated.obj";
  const fs::path checker = fs::path(RA_SHARED_DIR) / "tools" / "uvmetrics.py";
  if (!fs::exists(mesh) || !fs::exists(checker)) GTEST_SKIP() << "no corpus mesh or checker";
  if (!fs::exists("/usr/bin/python3")) GTEST_SKIP() << "no /usr/bin/python3";
  const fs::path dir = fs::temp_directory_path() / ("rectatlas_test_atlas_cli_fixed_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const fs::path obj = dir / "spot.obj", report = dir / "spot.json", metrics = dir / "metrics.json";
  const std::string base = std::string("'") + RA_CLI + "' atlas '" + mesh.string() + "' -o '" +
                           obj.string() + "' --report '" + report.string() + "' ";
  const std::string run = base + "--atlas 1000x700";
  ASSERT_EQ(std::system(run.c_str()), 0) << run;
  const nlohmann::json r = readJson(report);
  EXPECT_TRUE(r["atlas_valid"].get<bool>());
  const nlohmann::json& a = r["atlas"];
  EXPECT_EQ(a["width"].get<int>(), 1000);
  EXPECT_EQ(a["height"].get<int>(), 700);
  EXPECT_EQ(a["fill"]["mode"].get<std::string>(), "fixed");
  EXPECT_GE(a["utilization"].get<double>(), 0.8);
  EXPECT_LE(a["fill"]["rounds"].get<int>(), 10);
  const std::string check = "/usr/bin/python3 '" + checker.string() + "' '" + obj.string() +
                            "' --texture-size 1000x700 --res 512 --overlap-res 1024 --out '" +
                            metrics.string() + "' >/dev/null";
  ASSERT_EQ(std::system(check.c_str()), 0) << check;
  const nlohmann::json m = readJson(metrics);
  EXPECT_EQ(m["flipped"].get<int>(), 0);
  EXPECT_EQ(m["overlap_texels"].get<int>(), r["overlap_texels"].get<int>());
  auto near = [](double x, double y) { return std::abs(x - y) <= 1e-9 * std::max(1.0, std::abs(y)); };
  EXPECT_TRUE(near(m["mips_mean"].get<double>(), r["mips_mean"].get<double>()));
  EXPECT_TRUE(near(m["R_p10"].get<double>(), r["r_p10"].get<double>()));
  for (const char* bad : {"--atlas 0x512", "--atlas 40000x512", "--atlas 512", "--max-size 4",
                          "--atlas 512x512 --texels 1000"}) {
    const std::string failing = base + bad + " 2>/dev/null";
    const int status = std::system(failing.c_str());
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1) << bad;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace rectatlas::core
