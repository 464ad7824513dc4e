// Patch splitting (paper §4.5, Fig. 14) and the §5 parametrization energy threshold: the
// closed-form energy and incremental rounding on known answers, the Fig. 14 case (a patch whose
// west side is much shorter than its east side) split into two sub-patches joined by one x2 cut
// with exact integer sizes, must-fail cases for the x2 constraint check, and the seam threshold
// on a frustum (its four trapezoid sides lose their longest arcs).
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <nlohmann/json.hpp>
#include <vector>

#include "../mesh_builders.h"
#include "layout_fixture.h"
#include "rectatlas/core/atlas.h"
#include "rectatlas/core/halfedge_mesh.h"
#include "rectatlas/core/layout.h"
#include "rectatlas/core/sizing/patch_splitting.h"

namespace rectatlas::core {
namespace {

using rectatlas::test::Built;
using rectatlas::test::layoutOf;

// Fig. 14: a flat patch of K unit-wide columns and n rows whose vertical grid line i has height
// rail[i] (vertex (i, j) at (i, rail[i] j / n, 0)).
PolygonSoup fig14(const std::vector<double>& rail, uint32_t n) {
  PolygonSoup m;
  const uint32_t K = uint32_t(rail.size()) - 1;
  for (uint32_t j = 0; j <= n; ++j)
    for (uint32_t i = 0; i <= K; ++i) m.positions.push_back({double(i), rail[i] * j / n, 0});
  auto id = [K](uint32_t i, uint32_t j) { return j * (K + 1) + i; };
  for (uint32_t j = 0; j < n; ++j)
    for (uint32_t i = 0; i < K; ++i) m.addFace({id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
  return m;
}

const std::vector<double> kRails = {1, 1, 1, 1.2, 2, 2, 2};

AtlasOptions perUnit(double t) {
  AtlasOptions o;
  o.targets.texelsPerUnit = t;
  o.split.enabled = true;
  return o;
}

sizing::SplitOptions splitOn() {
  sizing::SplitOptions o;
  o.enabled = true;
  return o;
}

TEST(SplitEnergy, ClosedFormKnownAnswers) {
  // Strips at their own scale: no distortion.
  EXPECT_NEAR(sizing::splitEnergy({1, 2, 4}, {1, 1, 1}, {0, 1, 2}), 0, 1e-15);
  // Two equal-weight strips of extents 1 and 2 in one rectangle: r = 1, 1/2;
  // E = 1 - (3/4)^2 / (5/8) = 1 - 0.9 = 0.1.
  EXPECT_NEAR(sizing::splitEnergy({1, 2}, {0.5, 0.5}, {0, 0}), 0.1, 1e-15);
  EXPECT_NEAR(sizing::splitEnergy({1, 2}, {0.5, 0.5}, {0, 1}), 0, 1e-15);
  // Doubling every multiplier changes nothing (H absorbs it).
  EXPECT_NEAR(sizing::splitEnergy({1, 1.5, 3}, {0.2, 0.3, 0.5}, {0, 0, 1}),
              sizing::splitEnergy({1, 1.5, 3}, {0.2, 0.3, 0.5}, {1, 1, 2}), 1e-15);
}

TEST(SplitEnergy, IncrementalRoundingKnownAnswers) {
  const sizing::SplitOptions o = splitOn();
  // The Fig. 14 strips: extents 1, 1, 1.1, 1.6, 2, 2 (weights = areas). Reference: strip 4
  // (largest weight, mu 0, H = 2); strips 0, 1 and 5 round with zero error to -1, -1, 0; strip 2
  // (1.1 / 2 = 0.55) to -1 (error 0.09 against 0.82), strip 3 (0.8) to 0 (error 0.25 against
  // 0.375): one cut between strips 2 and 3.
  const std::vector<double> extent = {1, 1, 1.1, 1.6, 2, 2};
  std::vector<double> weight = extent;
  EXPECT_EQ(sizing::roundMultipliers(extent, weight, o), (std::vector<int32_t>{-1, -1, -1, 0, 0, 0}));
  // Multipliers respect x2 steps and the [1/4, 4] range: extents 1 .. 64 cannot follow.
  const std::vector<int32_t> mu =
      sizing::roundMultipliers({1, 1, 64, 64, 64, 64}, {0.1, 0.1, 0.2, 0.2, 0.2, 0.2}, o);
  for (size_t k = 0; k + 1 < mu.size(); ++k) EXPECT_LE(std::abs(mu[k] - mu[k + 1]), 1);
  for (int32_t v : mu) EXPECT_LE(std::abs(v), 2);
  // A lone narrow run is merged (minStrips 2): no sub-patch one strip wide.
  const std::vector<int32_t> narrow =
      sizing::roundMultipliers({1, 1, 1, 2, 1, 1, 1}, {1, 1, 1, 1, 1, 1, 1}, o);
  EXPECT_EQ(narrow, (std::vector<int32_t>(7, 0)));
}

TEST(PatchSplitting, Fig14SplitsIntoTwoPatchesJoinedByOneX2Cut) {
  const auto b = layoutOf(fig14(kRails, 4));
  ASSERT_EQ(b->layout.patchCount(), 1u);
  const sizing::SplitResult split = sizing::splitPatches(b->layout, splitOn());
  ASSERT_EQ(split.report.splits, 1u);
  ASSERT_EQ(split.report.cuts, 1u);
  EXPECT_EQ(split.report.rejected, 0u);
  ASSERT_TRUE(split.layout);
  EXPECT_EQ(split.layout->validate(), "");
  ASSERT_EQ(split.layout->patchCount(), 2u);
  ASSERT_EQ(split.plans.size(), 1u);
  const sizing::SplitPlan& plan = split.plans[0];
  EXPECT_EQ(plan.exponent, (std::vector<int32_t>{-1, -1, -1, 0, 0, 0}));
  EXPECT_EQ(plan.cutRails, (std::vector<uint32_t>{3}));
  EXPECT_GT(plan.energyBefore, 4 * plan.energyAfter);
  ASSERT_EQ(split.x2Cuts.size(), 1u);
  EXPECT_NEAR(split.x2Cuts[0].length, 1.2, 1e-12);  // rail 3
  // The coarse patch is the short (west) one.
  const layout::PatchLayout& L = split.layout->patches;
  EXPECT_EQ(L.patches[split.x2Cuts[0].coarse].faceCount, 3u * 4u);
  EXPECT_EQ(L.patches[split.x2Cuts[0].fine].faceCount, 3u * 4u);
  // x = 0 .. 3 is the coarse side.
  const HalfedgeMesh& m = split.layout->layoutMesh.mesh();
  const uint32_t f = L.faces[L.patches[split.x2Cuts[0].coarse].firstFace];
  EXPECT_LT(m.position(m.tail(m.halfedge(FaceId(f)))).x, 3.0);
}

TEST(PatchSplitting, Fig14ExactSizesWithTheX2Multiplier) {
  const auto b = layoutOf(fig14(kRails, 4));
  const AtlasResult A = computeAtlas(b->layout, perUnit(10));
  ASSERT_EQ(A.validate(), "");
  EXPECT_EQ(A.split.splits, 1u);
  EXPECT_EQ(A.stats.x2Cuts, 1u);
  EXPECT_NEAR(A.stats.x2CutLength, 1.2, 1e-12);
  EXPECT_EQ(A.stats.flipped, 0u);
  ASSERT_EQ(A.patchCount(), 2u);
  // Heights: targets 10.5 (west, rails 1 1 1 1.2) and 18 (east, rails 1.2 2 2 2) under
  // x_east = 2 x_west: the weighted least squares 8/10.5^2 (x - 10.5)^2 + 8/18^2 (2x - 18)^2 is
  // 0.0146 at x = 10 and 0.0204 at x = 9: 10 and 20. Widths: 3.00745 -> 30, 3.10873 -> 31.
  const sizing::X2Cut& cut = A.x2Cuts[0];
  const param::PatchMap& coarse = A.maps.patches[cut.coarse];
  const param::PatchMap& fine = A.maps.patches[cut.fine];
  EXPECT_EQ(std::min(coarse.m, coarse.n), 10);
  EXPECT_EQ(std::max(coarse.m, coarse.n), 30);
  EXPECT_EQ(std::min(fine.m, fine.n), 20);
  EXPECT_EQ(std::max(fine.m, fine.n), 31);
  // The kept x2 constraint holds exactly: 2 x coarse half-arc == fine half-arc.
  uint32_t x2 = 0;
  for (size_t c = 0; c < A.problem.arcConstraints.size(); ++c) {
    const sizing::ArcConstraint& k = A.problem.arcConstraints[c];
    if (k.multiplier != 2) continue;
    ++x2;
    EXPECT_EQ(A.sizes.drop[c], sizing::ArcDrop::Kept);
    EXPECT_EQ(A.sizes.length[k.a], 10);
    EXPECT_EQ(A.sizes.length[k.b], 20);
  }
  EXPECT_EQ(x2, 1u);
  const nlohmann::json j = atlasReportJson(A);
  EXPECT_EQ(j["splits"], 1);
  EXPECT_EQ(j["x2_cuts"], 1);
  EXPECT_TRUE(j["atlas_valid"].get<bool>());

  // Splitting lowers the distortion (the unsplit rectangle is 15 texels high for rails 1 .. 2):
  // MIPS. (Not the area ratios here: the fine side doubles the density along the cut, so for a
  // rail ratio of 2 the spread of A_uv / A_3d stays about 2 either way.)
  AtlasOptions off = perUnit(10);
  off.split.enabled = false;
  const AtlasResult U = computeAtlas(b->layout, off);
  ASSERT_EQ(U.validate(), "");
  EXPECT_EQ(U.patchCount(), 1u);
  EXPECT_EQ(U.stats.x2Cuts, 0u);
  EXPECT_LT(A.stats.mipsMean, U.stats.mipsMean - 0.05);
  EXPECT_LT(A.stats.mipsP90, U.stats.mipsP90);
}

TEST(PatchSplitting, MustFailX2ConstraintBroken) {
  const auto b = layoutOf(fig14(kRails, 4));
  AtlasResult A = computeAtlas(b->layout, perUnit(10));
  ASSERT_EQ(A.validate(), "");
  for (const sizing::ArcConstraint& c : A.problem.arcConstraints)
    if (c.multiplier == 2) A.sizes.length[c.b] += 1;  // 2 x 10 != 21 (and a rectangle breaks)
  EXPECT_NE(A.validate(), "");
  AtlasResult B = computeAtlas(b->layout, perUnit(10));
  // A multiplier-1 constraint in place of the x2 one: the x2 cut is no longer carried.
  for (sizing::ArcConstraint& c : B.problem.arcConstraints)
    if (c.multiplier == 2) c.multiplier = 1;
  EXPECT_NE(B.validate(), "");
}

TEST(PatchSplitting, EvenRailsAreNotSplit) {
  const auto b = layoutOf(test::grid(6, 4));
  const sizing::SplitResult split = sizing::splitPatches(b->layout, splitOn());
  EXPECT_EQ(split.report.candidates, 0u);
  EXPECT_EQ(split.report.splits, 0u);
  EXPECT_FALSE(split.layout);
  // Ratio below the trigger: rails 1 .. 1.9.
  const auto c = layoutOf(fig14({1, 1.3, 1.6, 1.9}, 3));
  EXPECT_EQ(sizing::splitPatches(c->layout, splitOn()).report.splits, 0u);
}

// A frustum: the cube [-1, 1]^3 with n x n quads per face, (x, y) scaled by 1 - z / 2 (top side
// 1, bottom side 3): four trapezoid patches between two squares.
PolygonSoup frustum(uint32_t n) {
  PolygonSoup m = test::subdividedCube(n);
  for (Vec3d& p : m.positions) {
    const double x = 2.0 * p.x / n - 1, y = 2.0 * p.y / n - 1, z = 2.0 * p.z / n - 1;
    const double s = 1 - z / 2;
    p = {x * s, y * s, z};
  }
  return m;
}

TEST(SeamThreshold, SquaresHaveTheIsometricEnergyAndTrapezoidsLoseTheirLongestSide) {
  LayoutOptions sixFaces;  // the traced graph's six faces (track removal leaves two strips)
  sixFaces.removeTracks = false;
  const auto cube = layoutOf(test::subdividedCube(4), sixFaces);
  AtlasOptions o = perUnit(4);
  o.seams.threshold = 4.001;
  const AtlasResult C = computeAtlas(cube->layout, o);
  ASSERT_EQ(C.validate(), "");
  EXPECT_NEAR(C.stats.maxPatchEnergy, 4.0, 1e-9);  // isometric squares: s1 = s2 = 1
  EXPECT_EQ(C.stats.seamPatches, 0u);
  EXPECT_EQ(C.stats.seamArcs, 0u);

  const auto f = layoutOf(frustum(4), sixFaces);
  ASSERT_EQ(f->layout.patchCount(), 6u);
  AtlasOptions low = perUnit(8);
  low.split.enabled = false;
  low.seams.threshold = 4.05;
  const AtlasResult F = computeAtlas(f->layout, low);
  ASSERT_EQ(F.validate(), "");
  EXPECT_GT(F.stats.maxPatchEnergy, 4.05);
  // The four trapezoids exceed it; the longest side of each is its bottom edge (length 3), the
  // arc it shares with the bottom square: four arcs made visible, the bottom square's loop.
  EXPECT_EQ(F.stats.seamArcs, 4u);
  EXPECT_EQ(F.sizes.relaxedSeam, 4u);
  EXPECT_NEAR(F.stats.visibleCutLength, 4 * 3.0, 1e-9);
  // Off (threshold 0) and at the default 50: no arc made visible.
  low.seams.threshold = 0;
  EXPECT_EQ(computeAtlas(f->layout, low).stats.seamArcs, 0u);
  low.seams.threshold = 50;
  EXPECT_EQ(computeAtlas(f->layout, low).stats.seamArcs, 0u);
}

// The layout JSON and the cuts the PNG draws (issue 4 item 6): on Fig. 14 one x2 cut whose two
// segments span 10 texels (coarse side) and 20 (fine side) of their rectangles; every other arc
// is on the mesh boundary (no cut). On the cube every arc is an invisible x1 cut.
TEST(AtlasLayoutJson, CutsByTypeWithTheirSegments) {
  const auto b = layoutOf(fig14(kRails, 4));
  const AtlasResult A = computeAtlas(b->layout, perUnit(10));
  ASSERT_EQ(A.validate(), "");
  const std::vector<AtlasCut> cuts = atlasCuts(b->layout, A);
  ASSERT_EQ(cuts.size(), 1u);
  EXPECT_EQ(cuts[0].type, CutType::X2);
  EXPECT_NEAR(cuts[0].length, 1.2, 1e-12);
  ASSERT_EQ(cuts[0].segments.size(), 2u);
  for (const AtlasCutSegment& s : cuts[0].segments) {
    const double len = std::abs(s.to.x - s.from.x) + std::abs(s.to.y - s.from.y);
    EXPECT_TRUE(s.from.x == s.to.x || s.from.y == s.to.y);  // axis-aligned
    EXPECT_EQ(len, s.patch == A.x2Cuts[0].coarse ? 10.0 : 20.0);
    // On the patch's rectangle border (level-0 texel centres of its outermost texels).
    const AtlasRect r = A.patchRect0(s.patch);
    for (const Vec2d& q : {s.from, s.to}) {
      EXPECT_TRUE(q.x == r.x || q.x == r.x + r.w - 1 || q.y == r.y || q.y == r.y + r.h - 1);
    }
  }
  const nlohmann::json j = atlasLayoutJson(b->layout, A);
  EXPECT_EQ(j["cut_counts"]["x2"], 1);
  EXPECT_EQ(j["cut_counts"]["invisible"], 0);
  EXPECT_EQ(j["cut_counts"]["visible"], 0);
  ASSERT_EQ(j["patches"].size(), 2u);
  EXPECT_EQ(j["patches"][0]["faces"].size() + j["patches"][1]["faces"].size(), 24u);
  EXPECT_EQ(j["cuts"][0]["type"], "x2");

  LayoutOptions sixFaces;
  sixFaces.removeTracks = false;
  const auto cube = layoutOf(test::subdividedCube(4), sixFaces);
  const AtlasResult C = computeAtlas(cube->layout, perUnit(2));
  const nlohmann::json jc = atlasLayoutJson(cube->layout, C);
  EXPECT_EQ(jc["cut_counts"]["invisible"], 12);  // the cube's 12 edges, all kept
  EXPECT_EQ(jc["cut_counts"]["visible"], 0);
  EXPECT_EQ(jc["cut_counts"]["x2"], 0);
  for (const auto& cut : jc["cuts"]) EXPECT_EQ(cut["segments"].size(), 2u);
}

}  // namespace
}  // namespace rectatlas::core
