// The texture-space seam check (bake/seam_check.h, DESIGN.md "Verification of seam invisibility"
// item 1) on conforming two-patch atlases built here: a x1 cut (paper §4.3) and a x2 cut (Fig. 13)
// pass with the signal baked through the cut relations and quantized to 8 bits, and fail when one
// copy is changed, when the cut's texels are shifted by one, when a patch's UVs move by half a
// texel, and when a x2 midpoint is broken. Known answers for the box-filtered chain and the lookup.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <map>

#include "bake_test_util.h"
#include "rectatlas/bake/bake_image.h"
#include "rectatlas/bake/image_io.h"
#include "rectatlas/bake/seam_check.h"
#include "rectatlas/core/errors.h"

namespace rectatlas::bake {
namespace {

// A smooth signal with no linear part (so a midpoint baked on its own is not the average) and a
// gradient of tens of codes per texel on these small patches.
void signal(const glm::vec3& p, const glm::vec3&, float* out) {
  out[0] = 0.5f + 0.45f * std::sin(1.3f * p.x * p.x + 2.1f * p.y);
  out[1] = 0.5f + 0.45f * std::cos(0.7f * p.x - 1.9f * p.y * p.y);
}

// [0,2] x [0,1] in two 4 x 4 patches (5 x 5 texels) at columns 0..4 and 5..9 of a 10 x 5 image,
// both meshed 2 x 2 so the shared edge x = 1 has the same two mesh edges on each side.
BakeAtlas conformingX1Atlas() {
  BakeAtlas atlas;
  atlas.width = 10;
  atlas.height = 5;
  atlas.patches = {{0, 0, 5, 5}, {5, 0, 5, 5}};
  test::addGridPatch(atlas, 0, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0}, 4, 4, 2, 2);
  test::addGridPatch(atlas, 1, {1, 0, 0}, {1, 0, 0}, {0, 1, 0}, {5, 0}, 4, 4, 2, 2);
  return atlas;
}

// Fig. 13 meshed conformingly: a coarse 3 x 2 patch (4 x 3 texels) for [0,3] x [0,2] and a fine
// 6 x 2 patch (7 x 3 texels) for [0,3] x [2,3], both with 3 mesh columns; the shared edge y = 2 is
// coarse row 0 and fine row 5.
BakeAtlas conformingX2Atlas() {
  BakeAtlas atlas;
  atlas.width = 7;
  atlas.height = 6;
  atlas.patches = {{0, 0, 4, 3}, {0, 3, 7, 3}};
  test::addGridPatch(atlas, 0, {0, 0, 0}, {3, 0, 0}, {0, 2, 0}, {0, 0}, 3, 2, 3, 2);
  test::addGridPatch(atlas, 1, {0, 2, 0}, {3, 0, 0}, {0, 1, 0}, {0, 3}, 6, 2, 3, 1);
  return atlas;
}

StoredTexels bake8(const BakeAtlas& atlas) {
  EXPECT_EQ(atlas.validate(), "");
  const TexelSamples samples = computeTexelSamples(atlas);
  const Image image = bakeSurfaceFunction(atlas, samples, 2, signal);
  const std::vector<uint16_t> codes = quantize(image, 255, &samples);
  StoredTexels texels{atlas.width, atlas.height, 2, {}};
  for (uint16_t c : codes) texels.codes.push_back(uint8_t(c));
  return texels;
}

TEST(SeamCheck, BoxChainRoundsTiesUpAndHalvesDown) {
  StoredTexels t{3, 2, 1, {1, 2, 9, 3, 4, 9}};  // odd width: the last column is dropped
  const std::vector<StoredTexels> chain = mipChain8(t, 5);
  ASSERT_EQ(chain.size(), 2u);  // 3 x 2 -> 1 x 1, then the chain ends
  EXPECT_EQ(chain[1].width, 1u);
  EXPECT_EQ(chain[1].codes, std::vector<uint8_t>{3});  // (1 + 2 + 3 + 4 + 2) / 4
  StoredTexels tie{2, 2, 1, {0, 0, 1, 1}};             // mean 0.5 -> 1
  EXPECT_EQ(mipChain8(tie, 2)[1].codes, std::vector<uint8_t>{1});
}

TEST(SeamCheck, BilinearLookupKnownAnswers) {
  const StoredTexels t{2, 1, 1, {0, 100}};
  EXPECT_EQ(sampleBilinearCode(t, 2, 1, {0.5, 0.0}, 0, 8), 50.0);
  EXPECT_EQ(sampleBilinearCode(t, 2, 1, {0.25, 0.0}, 0, 8), 25.0);
  EXPECT_EQ(sampleBilinearCode(t, 2, 1, {-3.0, 0.0}, 0, 8), 0.0);  // clamp to edge
  EXPECT_EQ(sampleBilinearCode(t, 2, 1, {7.0, 0.0}, 0, 8), 100.0);
  // 8 sub-texel bits: 0.1 -> 26 / 256; exact: 0.1.
  EXPECT_DOUBLE_EQ(sampleBilinearCode(t, 2, 1, {0.1, 0.0}, 0, 8), 100.0 * 26 / 256);
  EXPECT_DOUBLE_EQ(sampleBilinearCode(t, 2, 1, {0.1, 0.0}, 0, 0), 10.0);
  // Sub-texel ties go to even: 256 x 1/512 = 0.5 -> 0, 256 x 3/512 = 1.5 -> 2; so mirrored
  // fractions f and 1 - f get weights summing to one (0.5 + 255.5 -> 0 + 256).
  EXPECT_EQ(sampleBilinearCode(t, 2, 1, {1.0 / 512, 0.0}, 0, 8), 0.0);
  EXPECT_EQ(sampleBilinearCode(t, 2, 1, {3.0 / 512, 0.0}, 0, 8), 100.0 * 2 / 256);
  EXPECT_EQ(sampleBilinearCode(t, 2, 1, {1.0 - 1.0 / 512, 0.0}, 0, 8), 100.0);
  // Level 1 of a 4-texel row is 2 texels: level-0 uv 1.5 is its texel-centre boundary 0.5.
  const StoredTexels level1{2, 1, 1, {10, 30}};
  EXPECT_DOUBLE_EQ(sampleBilinearCode(level1, 4, 1, {1.5, 0.0}, 0, 8), 20.0);
}

TEST(SeamCheck, SeamEdgesOfTheX1AtlasAndTheirKinds) {
  BakeAtlas atlas = conformingX1Atlas();
  std::vector<SeamEdge> edges = findSeamEdges(atlas);
  ASSERT_EQ(edges.size(), 2u);  // x = 1 meshed in two edges
  for (const SeamEdge& e : edges) {
    EXPECT_EQ(e.kind, CutKind::kVisible);
    EXPECT_EQ(e.cut, -1);
    EXPECT_FLOAT_EQ(e.length3d, 0.5f);
    EXPECT_FLOAT_EQ(e.texelsA, 2.0f);
    EXPECT_FLOAT_EQ(e.texelsB, 2.0f);
    EXPECT_FLOAT_EQ(std::abs(e.uvA0.x - e.uvB0.x), 1.0f);  // columns 4 and 5
  }
  // Two charts: the triangles of each patch (8 each), rooted at their first triangle.
  const std::vector<uint32_t> charts = uvCharts(atlas);
  ASSERT_EQ(charts.size(), 16u);
  for (uint32_t t = 0; t < 16; ++t) EXPECT_EQ(charts[t], t < 8 ? 0u : 8u) << t;
  atlas.cuts.push_back(makeX1Cut(atlas, 0, {4, 0, 0, 1, 5}, 1, {5, 0, 0, 1, 5}));
  edges = findSeamEdges(atlas);
  ASSERT_EQ(edges.size(), 2u);
  for (const SeamEdge& e : edges) {
    EXPECT_EQ(e.kind, CutKind::kInvisibleX1);
    EXPECT_EQ(e.cut, 0);
  }
}

// Two patches that meet along more than their cut: an x1 cut over the lower half of x = 1 (rows
// 0..2) takes the mesh edge along it; the upper edge (rows 2..4) touches the cut only at its end
// texel (2 of 12 votes) and is visible, as where two patches also meet along a crack of the input
// (coincident, unwelded vertices) that the atlas has no relation for. An earlier rule gave every
// edge between two patches to their only cut, and failed fg_testpilot on such a crack.
TEST(SeamCheck, OnlyTheEdgesAlongACutAreOnIt) {
  BakeAtlas atlas = conformingX1Atlas();
  atlas.cuts.push_back(makeX1Cut(atlas, 0, {4, 0, 0, 1, 3}, 1, {5, 0, 0, 1, 3}));
  const std::vector<SeamEdge> edges = findSeamEdges(atlas);
  ASSERT_EQ(edges.size(), 2u);
  for (const SeamEdge& e : edges) {
    const bool lower = std::max(e.uvA0.y, e.uvA1.y) <= 2.0f;
    EXPECT_EQ(e.kind, lower ? CutKind::kInvisibleX1 : CutKind::kVisible) << e.uvA0.y << " " << e.uvA1.y;
    EXPECT_EQ(e.cut, lower ? 0 : -1);
  }
  // The relation over the whole edge again, but split in two cuts at row 2: each edge is on the
  // cut it runs along, not on the one that only shares the node texel of row 2.
  atlas.cuts = {makeX1Cut(atlas, 0, {4, 2, 0, 1, 3}, 1, {5, 2, 0, 1, 3}),
                makeX1Cut(atlas, 0, {4, 0, 0, 1, 3}, 1, {5, 0, 0, 1, 3})};
  for (const SeamEdge& e : findSeamEdges(atlas)) {
    const bool lower = std::max(e.uvA0.y, e.uvA1.y) <= 2.0f;
    EXPECT_EQ(e.kind, CutKind::kInvisibleX1);
    EXPECT_EQ(e.cut, lower ? 1 : 0);
  }
}

TEST(SeamCheck, X1CutPassesAndEachDefectFails) {
  BakeAtlas atlas = conformingX1Atlas();
  atlas.cuts.push_back(makeX1Cut(atlas, 0, {4, 0, 0, 1, 5}, 1, {5, 0, 0, 1, 5}));
  const StoredTexels texels = bake8(atlas);
  const SeamCheckReport ok = checkSeams(atlas, texels);
  EXPECT_TRUE(ok.passed) << ok.firstFailure;
  EXPECT_EQ(ok.firstFailure, "");
  EXPECT_EQ(ok.kind(CutKind::kInvisibleX1).edges, 2u);
  EXPECT_EQ(ok.kind(CutKind::kInvisibleX1).all.samples, 32u);  // 2 edges x 2 texels x 8
  EXPECT_EQ(ok.kind(CutKind::kInvisibleX1).all.max, 0.0);
  EXPECT_EQ(ok.kind(CutKind::kVisible).edges, 0u);

  // Must-fail 1: one copy changed by 3 codes.
  {
    StoredTexels broken = texels;
    broken.codes[(size_t(2) * 10 + 5) * 2] += 3;
    const SeamCheckReport r = checkSeams(atlas, broken);
    EXPECT_FALSE(r.passed);
    // Samples sit at (s + 0.5) / 8 texels: the nearest to the changed texel has weight 15 / 16.
    EXPECT_EQ(r.kind(CutKind::kInvisibleX1).all.max, 3.0 * 15 / 16);
    EXPECT_NE(r.firstFailure.find("invisible x1 cut 0: MIP level 0"), std::string::npos) << r.firstFailure;
  }
  // Must-fail 2: the cut's texels shifted by one along the cut (texel j of column 4 paired with
  // texel j + 1 of column 5), baked through the shifted relation.
  {
    BakeAtlas shifted = conformingX1Atlas();
    shifted.cuts.push_back(makeX1Cut(shifted, 0, {4, 0, 0, 1, 4}, 1, {5, 1, 0, 1, 4}));
    const SeamCheckReport r = checkSeams(shifted, bake8(shifted));
    EXPECT_FALSE(r.passed);
    EXPECT_EQ(r.kind(CutKind::kInvisibleX1).edges, 2u);
    EXPECT_GT(r.kind(CutKind::kInvisibleX1).all.max, 1.0);
  }
  // Must-fail 3: patch 1's UVs moved by half a texel (into the patch) after the bake.
  {
    BakeAtlas moved = atlas;
    for (uint32_t t = 0; t < moved.triangleCount(); ++t)
      if (moved.trianglePatch[t] == 1)
        for (int k = 0; k < 3; ++k) moved.cornerUvs[3 * t + k].x += 0.5f;
    const SeamCheckReport r = checkSeams(moved, texels);
    EXPECT_FALSE(r.passed);
    EXPECT_EQ(r.kind(CutKind::kInvisibleX1).edges, 2u);
    EXPECT_GT(r.kind(CutKind::kInvisibleX1).all.max, 1.0);
  }
  // Without the cut the same seam is visible: reported, never failed.
  {
    const BakeAtlas plain = conformingX1Atlas();
    const SeamCheckReport r = checkSeams(plain, bake8(plain));
    EXPECT_TRUE(r.passed);
    EXPECT_EQ(r.kind(CutKind::kVisible).edges, 2u);
    EXPECT_EQ(r.kind(CutKind::kVisible).all.samples, 32u);
  }
}

TEST(SeamCheck, CutBesideItsSeamIsUnmatchedAndFails) {
  BakeAtlas atlas = conformingX1Atlas();
  // A cut between patch 0 and a patch that shares no edge with it.
  atlas.patches.push_back({9, 4, 1, 1});
  atlas.cuts.push_back(makeX1Cut(atlas, 0, {0, 0, 0, 1, 1}, 2, {9, 4, 0, 1, 1}));
  const SeamCheckReport r = checkSeams(atlas, bake8(atlas));
  EXPECT_FALSE(r.passed);
  EXPECT_EQ(r.unmatchedCuts, std::vector<uint32_t>{0});
}

TEST(SeamCheck, X2CutWithinHalfACodeAndABrokenMidpointFails) {
  BakeAtlas atlas = conformingX2Atlas();
  atlas.cuts.push_back(makeX2Cut(atlas, 0, {0, 0, 1, 0, 4}, 1, {0, 5, 1, 0, 7}));
  const StoredTexels texels = bake8(atlas);
  const SeamCheckReport ok = checkSeams(atlas, texels);
  EXPECT_TRUE(ok.passed) << ok.firstFailure;
  const KindCheck& x2 = ok.kind(CutKind::kInvisibleX2);
  EXPECT_EQ(x2.edges, 3u);
  EXPECT_EQ(x2.all.samples, 3u * 16u);  // the fine side's 2 texels per edge, 8 samples each
  EXPECT_LE(x2.all.max, 0.5);
  EXPECT_GT(x2.all.max, 0.0);  // some neighbour sums are odd
  // Must-fail: one in-between texel one code above its rounded average.
  StoredTexels broken = texels;
  broken.codes[(size_t(5) * 7 + 3) * 2 + 1] += 1;
  const SeamCheckReport r = checkSeams(atlas, broken);
  EXPECT_FALSE(r.passed);
  EXPECT_GE(r.kind(CutKind::kInvisibleX2).all.max, 1.0);
  EXPECT_NE(r.firstFailure.find("invisible x2"), std::string::npos) << r.firstFailure;
}

TEST(SeamCheck, EveryLevelIsReportedAndTheToleranceAppliesAboveLevelZero) {
  BakeAtlas atlas = conformingX1Atlas();
  atlas.cuts.push_back(makeX1Cut(atlas, 0, {4, 0, 0, 1, 5}, 1, {5, 0, 0, 1, 5}));
  const StoredTexels texels = bake8(atlas);
  SeamCheckOptions options;
  options.mipLevel = 2;
  const SeamCheckReport strict = checkSeams(atlas, texels, options);
  ASSERT_EQ(strict.levels, 3u);  // 10 x 5, 5 x 2, 2 x 1
  const KindCheck& x1 = strict.kind(CutKind::kInvisibleX1);
  ASSERT_EQ(x1.levels.size(), 3u);
  EXPECT_EQ(x1.levels[0].max, 0.0);
  // Level 1 boxes pair columns (4, 5): the box over the cut is shared, but bilinear lookups at
  // columns 4 and 5 reach the boxes (2, 3) and (6, 7) with weight 1/4: not exact.
  EXPECT_GT(x1.levels[1].max, 0.0);
  EXPECT_FALSE(strict.passed);
  options.levelTolerance = x1.levels[1].max > x1.levels[2].max ? x1.levels[1].max : x1.levels[2].max;
  EXPECT_TRUE(checkSeams(atlas, texels, options).passed);
}

TEST(SeamCheck, CornerFootprintsAreReportedApartWhenExcluded) {
  // Two 8 x 8 patches (9 x 9 texels) meshed 2 x 4: the cut x = 1 has four seam edges of 2 texels,
  // its ends at y = 0 and y = 1.
  BakeAtlas atlas;
  atlas.width = 18;
  atlas.height = 9;
  atlas.patches = {{0, 0, 9, 9}, {9, 0, 9, 9}};
  test::addGridPatch(atlas, 0, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0}, 8, 8, 2, 4);
  test::addGridPatch(atlas, 1, {1, 0, 0}, {1, 0, 0}, {0, 1, 0}, {9, 0}, 8, 8, 2, 4);
  atlas.cuts.push_back(makeX1Cut(atlas, 0, {8, 0, 0, 1, 9}, 1, {9, 0, 0, 1, 9}));
  const StoredTexels texels = bake8(atlas);
  SeamCheckOptions exclude;
  exclude.excludeCorners = true;
  ASSERT_TRUE(checkSeams(atlas, texels, exclude).passed);
  // A copy at the cut's end (row 0) changed: inside the corner footprint (2 texels at level 0).
  StoredTexels corner = texels;
  corner.codes[(size_t(0) * 18 + 9) * 2] += 5;
  EXPECT_FALSE(checkSeams(atlas, corner).passed);
  const SeamCheckReport apart = checkSeams(atlas, corner, exclude);
  EXPECT_TRUE(apart.passed) << apart.firstFailure;
  EXPECT_EQ(apart.kind(CutKind::kInvisibleX1).corners.samples, 2u * 16u);  // 2 end edges x 2 texels x 8
  EXPECT_GT(apart.kind(CutKind::kInvisibleX1).corners.max, 4.0);
  EXPECT_EQ(apart.kind(CutKind::kInvisibleX1).all.samples, 2u * 16u);
  // A copy in the middle (row 4) is not a corner: still a failure.
  StoredTexels middle = texels;
  middle.codes[(size_t(4) * 18 + 9) * 2] += 5;
  EXPECT_FALSE(checkSeams(atlas, middle, exclude).passed);
}

// The footprint is measured along the cut, not along the sample's own edge: with seam edges of
// one texel the second edge from the end is inside the 2-texel footprint too (qf_armadillo_10k's
// x1 cut 101 at level 2: the edge before the node's short last edge read the node's texel).
// Two patches that share two cuts meeting at a node, as fg_a4f_tanker's patches 1460 and 1463
// (cuts 1931 and 1932 at node 6813): patch 0 is [0,1]^2 at z = 0 (texels 0..4 x 0..4), patch 1
// the surface (1 - t, 1 - s, s t / 2) over s, t in [0, 1] (texels 5 + 4 s, 4 t), whose side s = 0
// is patch 0's top side y = 1 (cut X: patch 0's row 0, patch 1's column 5) and whose side t = 0 is
// patch 0's right side x = 1 (cut Y: patch 0's column 4, patch 1's row 0); the corner (1, 1, 0) is
// a corner of both. Y's relations are a strip three texels wide across (at l >= 1 a cut's pads
// and the continued end units reach as far past a node), so near the node every texel that X's
// first edge brackets, on both sides, is Y's too: the votes tie (12 each). The edge runs along X
// (along u on patch 0, along v on patch 1) while Y's texels on patch 0 run along v: it is X's.
// With the tie going to the first cut (Y), the node was no end of Y, the corner samples of Y's
// first edge were gated and failed (5.25 codes at level 0 on the tanker at l = 2).
TEST(SeamCheck, OfTwoCutsMeetingAtANodeAnEdgeIsOnTheOneItRunsAlong) {
  BakeAtlas atlas;
  atlas.width = 10;
  atlas.height = 5;
  atlas.patches = {{0, 0, 5, 5}, {5, 0, 5, 5}};
  test::addGridPatch(atlas, 0, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0}, 4, 4, 2, 2);
  const uint32_t base = uint32_t(atlas.positions.size());
  for (uint32_t b = 0; b <= 2; ++b)  // t = b / 2
    for (uint32_t a = 0; a <= 2; ++a) {  // s = a / 2
      const float s = float(a) / 2, t = float(b) / 2;
      atlas.positions.push_back({1.0f - t, 1.0f - s, 0.5f * s * t});
    }
  for (uint32_t b = 0; b < 2; ++b)
    for (uint32_t a = 0; a < 2; ++a) {
      const uint32_t q[4][2] = {{a, b}, {a + 1, b}, {a + 1, b + 1}, {a, b + 1}};
      for (const auto& tri : {std::array<int, 3>{0, 1, 2}, std::array<int, 3>{0, 2, 3}}) {
        std::array<uint32_t, 3> v{};
        for (int k = 0; k < 3; ++k) {
          v[k] = base + q[tri[k]][1] * 3 + q[tri[k]][0];
          atlas.cornerUvs.push_back({5.0f + 2.0f * float(q[tri[k]][0]), 2.0f * float(q[tri[k]][1])});
          atlas.cornerNormals.push_back({0, 0, 1});
        }
        atlas.triangles.push_back(v);
        atlas.trianglePatch.push_back(1);
      }
    }
  Cut y{CutKind::kInvisibleX1, 0, 1, {}, {}, {}};
  for (uint32_t d = 0; d < 3; ++d)
    for (uint32_t k = 0; k <= 4; ++k) y.copies.push_back({atlas.texelIndex(4 - d, k), atlas.texelIndex(5 + k, d)});
  Cut x{CutKind::kInvisibleX1, 0, 1, {}, {}, {}};
  for (uint32_t k = 0; k <= 4; ++k) x.copies.push_back({atlas.texelIndex(4 - k, 0), atlas.texelIndex(5, k)});
  atlas.cuts = {y, x};
  ASSERT_EQ(atlas.validate(), "");
  const std::vector<SeamEdge> edges = findSeamEdges(atlas);
  ASSERT_EQ(edges.size(), 4u);
  int onX = 0, onY = 0;
  for (const SeamEdge& e : edges) {
    const bool aOnZero = atlas.trianglePatch[e.triangleA] == 0;
    const glm::vec2 u0 = aOnZero ? e.uvA0 : e.uvB0, u1 = aOnZero ? e.uvA1 : e.uvB1;  // on patch 0
    const bool alongRow = u0.y == 0.0f && u1.y == 0.0f;  // patch 0's top side
    EXPECT_EQ(e.kind, CutKind::kInvisibleX1);
    EXPECT_EQ(e.cut, alongRow ? 1 : 0) << "(" << u0.x << ", " << u0.y << ") -> (" << u1.x << ", " << u1.y << ")";
    (alongRow ? onX : onY) += 1;
  }
  EXPECT_EQ(onX, 2);
  EXPECT_EQ(onY, 2);
}

// Duplicate faces of the input in two patches (fg_a4f_tanker: the quad 36862-54862-36863-10356 in
// patches 2077 and 2087, whose diagonal lay on x1 cut 3025's texels and failed it by 3.6 codes at
// level 0): the two triangles of patch 1's quad [1.5, 2] x [0, 0.5] again, on the same vertices,
// in a patch 2 with UVs 5 texels to the right, and a x1 cut between patches 1 and 2 whose copies
// cover the quad's texels. The quad's diagonal is inside both charts: a crack (visible, no cut),
// not a seam edge of the cut; the real cut x = 1 keeps its two edges. Must fail: without patch
// 2's second triangle its sheet no longer continues over the diagonal, which is the cut's.
TEST(SeamCheck, DuplicateFacesInTwoPatchesAreNoCutBetweenThem) {
  const auto build = [](bool whole) {
    BakeAtlas atlas = conformingX1Atlas();
    atlas.width = 15;
    atlas.patches.push_back({10, 0, 5, 5});
    const uint32_t n = atlas.triangleCount();
    for (uint32_t t = 0; t < n; ++t) {
      if (atlas.trianglePatch[t] != 1) continue;
      glm::vec2 lo(1e9f);
      for (int k = 0; k < 3; ++k) lo = glm::min(lo, atlas.cornerUvs[3 * t + k]);
      if (lo.x != 7.0f || lo.y != 2.0f) continue;  // the quad at u 7..9, v 2..4
      atlas.triangles.push_back(atlas.triangles[t]);
      for (int k = 0; k < 3; ++k) {
        atlas.cornerUvs.push_back(atlas.cornerUvs[3 * t + k] + glm::vec2(5.0f, 0.0f));
        atlas.cornerNormals.push_back(atlas.cornerNormals[3 * t + k]);
      }
      atlas.trianglePatch.push_back(2);
      if (!whole) break;
    }
    atlas.cuts.push_back(makeX1Cut(atlas, 0, {4, 0, 0, 1, 5}, 1, {5, 0, 0, 1, 5}));
    Cut dup{CutKind::kInvisibleX1, 1, 2, {}, {}, {}};
    for (uint32_t j = 2; j <= 4; ++j)
      for (uint32_t i = 7; i <= 9; ++i) dup.copies.push_back({atlas.texelIndex(i, j), atlas.texelIndex(i + 5, j)});
    atlas.cuts.push_back(dup);
    EXPECT_EQ(atlas.validate(), "");
    return atlas;
  };
  const BakeAtlas atlas = build(true);
  ASSERT_EQ(atlas.triangleCount(), 18u);
  int diagonal = 0, onCut = 0;
  for (const SeamEdge& e : findSeamEdges(atlas)) {
    const uint32_t pa = atlas.trianglePatch[e.triangleA], pb = atlas.trianglePatch[e.triangleB];
    if (std::min(pa, pb) == 0 && std::max(pa, pb) == 1) {
      EXPECT_EQ(e.cut, 0);
      ++onCut;
      continue;
    }
    const bool isDiagonal = e.uvA0.x != e.uvA1.x && e.uvA0.y != e.uvA1.y;
    if (!isDiagonal) continue;  // the duplicate sheet's boundary against patch 1
    ++diagonal;
    EXPECT_TRUE(e.crack);
    EXPECT_EQ(e.kind, CutKind::kVisible);
    EXPECT_EQ(e.cut, -1);
  }
  EXPECT_EQ(onCut, 2);
  EXPECT_EQ(diagonal, 2);  // patch 1's first side against each of patch 2's
  // Must fail: one triangle of the duplicate only; the diagonal is its sheet's boundary, on the cut.
  const BakeAtlas half = build(false);
  int halfDiagonal = 0;
  for (const SeamEdge& e : findSeamEdges(half))
    if (e.uvA0.x != e.uvA1.x && e.uvA0.y != e.uvA1.y) {
      ++halfDiagonal;
      EXPECT_FALSE(e.crack);
      EXPECT_EQ(e.cut, 1);
    }
  EXPECT_EQ(halfDiagonal, 1);
}

TEST(SeamCheck, CornerFootprintIsMeasuredAlongTheCut) {
  // Two 8 x 8 patches meshed 2 x 8: the cut x = 1 has eight seam edges of 1 texel.
  BakeAtlas atlas;
  atlas.width = 18;
  atlas.height = 9;
  atlas.patches = {{0, 0, 9, 9}, {9, 0, 9, 9}};
  test::addGridPatch(atlas, 0, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0}, 8, 8, 2, 8);
  test::addGridPatch(atlas, 1, {1, 0, 0}, {1, 0, 0}, {0, 1, 0}, {9, 0}, 8, 8, 2, 8);
  atlas.cuts.push_back(makeX1Cut(atlas, 0, {8, 0, 0, 1, 9}, 1, {9, 0, 0, 1, 9}));
  const StoredTexels texels = bake8(atlas);
  SeamCheckOptions exclude;
  exclude.excludeCorners = true;
  const SeamCheckReport ok = checkSeams(atlas, texels, exclude);
  ASSERT_TRUE(ok.passed) << ok.firstFailure;
  EXPECT_EQ(ok.kind(CutKind::kInvisibleX1).edges, 8u);
  // Rows 0..2 and 6..8: two edges at each end, 8 samples per texel.
  EXPECT_EQ(ok.kind(CutKind::kInvisibleX1).corners.samples, 4u * 8u);
  EXPECT_EQ(ok.kind(CutKind::kInvisibleX1).all.samples, 4u * 8u);
  // A copy at row 1 (one texel from the end, read by the second edge): inside the footprint.
  StoredTexels second = texels;
  second.codes[(size_t(1) * 18 + 9) * 2] += 5;
  EXPECT_FALSE(checkSeams(atlas, second).passed);
  const SeamCheckReport apart = checkSeams(atlas, second, exclude);
  EXPECT_TRUE(apart.passed) << apart.firstFailure;
  EXPECT_EQ(apart.kind(CutKind::kInvisibleX1).corners.max, 5.0 * 15 / 16);
  // Must-fail: a copy at row 3 (three texels from the end) is read by gated samples.
  StoredTexels third = texels;
  third.codes[(size_t(3) * 18 + 9) * 2] += 5;
  const SeamCheckReport r = checkSeams(atlas, third, exclude);
  EXPECT_FALSE(r.passed);
  EXPECT_EQ(r.kind(CutKind::kInvisibleX1).all.max, 5.0 * 15 / 16);
}

// Coincident sheets of the input on one welded edge (fg_a4f_tanker). A duplicate face on its own
// vertices over the cut x = 1 of conformingX1Atlas, whose two patches share the vertices of x = 1
// (as in the atlases of this project): its triangles come first, and comparing the first two
// sides of each welded edge paired it with patch 0 (no cut there: visible) and left the x1 cut on
// no seam edge. The two sides of the mesh's own edge are compared instead: the cut passes, and a
// changed copy still fails under the duplicate.
TEST(SeamCheck, ADuplicateFaceDoesNotHideTheCutBelowIt) {
  BakeAtlas atlas;
  atlas.width = 15;
  atlas.height = 5;
  atlas.patches = {{0, 0, 5, 5}, {5, 0, 5, 5}, {10, 0, 5, 5}};
  // Patch 2 first: [0.5, 1] x [0, 1], on its own vertices (x = 1 at the same positions).
  test::addGridPatch(atlas, 2, {0.5f, 0, 0}, {0.5f, 0, 0}, {0, 1, 0}, {10, 0}, 4, 4, 1, 2);
  const uint32_t first = atlas.triangleCount();
  test::addGridPatch(atlas, 0, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0}, 4, 4, 2, 2);
  test::addGridPatch(atlas, 1, {1, 0, 0}, {1, 0, 0}, {0, 1, 0}, {5, 0}, 4, 4, 2, 2);
  // Patch 1 takes patch 0's vertices where they coincide (x = 1).
  std::map<std::array<float, 3>, uint32_t> ofPatch0;
  for (uint32_t t = first; t < atlas.triangleCount(); ++t)
    if (atlas.trianglePatch[t] == 0)
      for (uint32_t v : atlas.triangles[t]) ofPatch0.emplace(std::array<float, 3>{atlas.positions[v].x, atlas.positions[v].y, atlas.positions[v].z}, v);
  uint32_t shared = 0;
  for (uint32_t t = first; t < atlas.triangleCount(); ++t)
    if (atlas.trianglePatch[t] == 1)
      for (uint32_t& v : atlas.triangles[t])
        if (const auto it = ofPatch0.find({atlas.positions[v].x, atlas.positions[v].y, atlas.positions[v].z}); it != ofPatch0.end())
          v = it->second, ++shared;
  ASSERT_EQ(shared, 6u);  // corners of patch 1 on x = 1 (its 3 vertices there), 3 per quad row
  atlas.cuts.push_back(makeX1Cut(atlas, 0, {4, 0, 0, 1, 5}, 1, {5, 0, 0, 1, 5}));

  uint32_t onCut = 0;
  for (const SeamEdge& e : findSeamEdges(atlas)) {
    EXPECT_FALSE(e.crack);
    if (e.cut == 0) {
      ++onCut;
      EXPECT_EQ(e.kind, CutKind::kInvisibleX1);
      EXPECT_EQ(atlas.trianglePatch[e.triangleA] + atlas.trianglePatch[e.triangleB], 1u);  // patches 0 and 1
      EXPECT_FLOAT_EQ(e.texelsA, 2.0f);
    } else {
      EXPECT_EQ(e.kind, CutKind::kVisible);  // the duplicate's left side x = 0.5 over patch 0
    }
  }
  EXPECT_EQ(onCut, 2u);
  const StoredTexels texels = bake8(atlas);
  const SeamCheckReport ok = checkSeams(atlas, texels);
  EXPECT_TRUE(ok.passed) << ok.firstFailure;
  EXPECT_TRUE(ok.unmatchedCuts.empty());
  EXPECT_EQ(ok.kind(CutKind::kInvisibleX1).edges, 2u);
  EXPECT_EQ(ok.kind(CutKind::kInvisibleX1).all.samples, 32u);
  EXPECT_EQ(ok.kind(CutKind::kInvisibleX1).all.max, 0.0);
  EXPECT_EQ(ok.crackEdges, 0u);
  // Must-fail: one copy of the cut (patch 1, row 2) changed by 3 codes.
  StoredTexels broken = texels;
  broken.codes[(size_t(2) * 15 + 5) * 2] += 3;
  const SeamCheckReport r = checkSeams(atlas, broken);
  EXPECT_FALSE(r.passed);
  EXPECT_EQ(r.kind(CutKind::kInvisibleX1).all.max, 3.0 * 15 / 16);
}

// A crack across a degenerate face inside a patch folded onto itself (fg_a4f_tanker: x1 cut 1946,
// seam edge 7378-30592). Patch 0 (4 x 5 texels) folds at texel (2, 2): the x1 self-cut pairs
// column 2 rows 2 + k and 2 - k, the fold's 3D edge p-q having rows 2..4 on one side and 2..0 on
// the other. Elsewhere in 3D, on the fold's texels, the edge S = a-b has face L on one side and
// face R on the other, R on a copy a' of a (same position, another vertex), joined by the
// zero-area triangle (a, b, a'), whose UVs give a' 0.25 texel beside a. The welded edge a-b has
// four sides: L and R (different vertices, different UVs: they differ by what the map gave the
// degenerate face), each continued by a side of (a, b, a') with its own vertices and UVs. They
// are a crack, visible, reported; the fold's own edge is the cut's and is exact.
TEST(SeamCheck, ACrackAcrossADegenerateFaceIsNotTheCutBesideIt) {
  const auto build = [](bool degenerate) {
    BakeAtlas atlas;
    atlas.width = 4;
    atlas.height = 5;
    atlas.patches = {{0, 0, 4, 5}};
    // 0 = a, 1 = b, 2 = a' (a copy of a), 3 and 4: L's and R's third corners, 5 = p, 6 = q, 7, 8.
    atlas.positions = {{0, 0, 0}, {1, 0, 0}, {0, 0, 0}, {0.5f, -1, 0}, {0.5f, 1, 0},
                       {5, 0, 0}, {5, 1, 0}, {4.5f, 0.5f, 0}, {5.5f, 0.5f, 0}};
    const auto add = [&](std::array<uint32_t, 3> ids, std::array<glm::vec2, 3> uv) {
      atlas.triangles.push_back(ids);
      atlas.trianglePatch.push_back(0);
      for (int k = 0; k < 3; ++k) {
        atlas.cornerUvs.push_back(uv[k]);
        atlas.cornerNormals.push_back({0, 0, 1});
      }
    };
    add({0, 3, 1}, {glm::vec2(2, 3), glm::vec2(1, 2), glm::vec2(2, 1)});     // L below S
    add({2, 1, 4}, {glm::vec2(2.25f, 3), glm::vec2(2, 1), glm::vec2(3, 2)});  // R above S, on a'
    add({5, 6, 7}, {glm::vec2(2, 2), glm::vec2(2, 4), glm::vec2(1, 3)});     // the fold p-q
    add({6, 5, 8}, {glm::vec2(2, 0), glm::vec2(2, 2), glm::vec2(3, 1)});
    if (degenerate) add({0, 1, 2}, {glm::vec2(2, 3), glm::vec2(2, 1), glm::vec2(2.25f, 3)});
    atlas.cuts.push_back(makeX1Cut(atlas, 0, {2, 2, 0, 1, 3}, 0, {2, 2, 0, -1, 3}));
    return atlas;
  };
  const BakeAtlas atlas = build(true);
  const std::vector<SeamEdge> edges = findSeamEdges(atlas);
  ASSERT_EQ(edges.size(), 2u);
  // Welded ids: S = 0-1 (a' welds to a), the fold p-q = 5-6.
  EXPECT_EQ(edges[0].v0, 0u);
  EXPECT_EQ(edges[0].v1, 1u);
  EXPECT_TRUE(edges[0].crack);
  EXPECT_EQ(edges[0].kind, CutKind::kVisible);
  EXPECT_EQ(edges[0].cut, -1);
  EXPECT_EQ(edges[0].triangleA, 0u);  // L and R, not the degenerate triangle
  EXPECT_EQ(edges[0].triangleB, 1u);
  EXPECT_EQ(edges[1].v0, 5u);
  EXPECT_EQ(edges[1].v1, 6u);
  EXPECT_FALSE(edges[1].crack);
  EXPECT_EQ(edges[1].kind, CutKind::kInvisibleX1);
  EXPECT_EQ(edges[1].cut, 0);
  const StoredTexels texels = bake8(atlas);
  const SeamCheckReport r = checkSeams(atlas, texels);
  EXPECT_TRUE(r.passed) << r.firstFailure;
  EXPECT_EQ(r.crackEdges, 1u);
  EXPECT_EQ(r.kind(CutKind::kInvisibleX1).edges, 1u);
  EXPECT_EQ(r.kind(CutKind::kInvisibleX1).all.max, 0.0);
  EXPECT_EQ(r.kind(CutKind::kVisible).edges, 1u);
  EXPECT_EQ(r.cracks.samples, 17u);  // 8 per texel of the longer side (R: 2.016 texels)
  // L and R really differ (a' is a quarter texel beside a): as an x1 cut this edge would fail.
  EXPECT_GT(r.cracks.max, kExactTolerance);
  // Must-fail: a copy of the fold changed (row 1, the partner of row 3) still fails.
  StoredTexels broken = texels;
  broken.codes[(size_t(1) * 4 + 2) * 2] += 3;
  EXPECT_FALSE(checkSeams(atlas, broken).passed);
  // Without the degenerate face, L and R are a crack of the input on the fold's texels with
  // nothing joining them: the texels decide (the older rule), the edge is taken as the cut's, and
  // its two different sides fail.
  const BakeAtlas open = build(false);
  const std::vector<SeamEdge> openEdges = findSeamEdges(open);
  ASSERT_EQ(openEdges.size(), 2u);
  EXPECT_FALSE(openEdges[0].crack);
  EXPECT_EQ(openEdges[0].cut, 0);
  EXPECT_FALSE(checkSeams(open, bake8(open)).passed);
}

// A grid of cols x rows quads (each split along its 0-2 diagonal, as test::addGridPatch) mapping
// (a, b) in [0, 1]^2 to point(a, b) in 3D and to uv (uv0.x + a du, uv0.y + (1 - b) dv), with one
// normal for every corner (the map may be degenerate: a line or a point in 3D).
template <class Point>
void addMappedPatch(BakeAtlas& atlas, uint32_t patch, Point point, glm::vec3 normal, glm::vec2 uv0, float du, float dv,
                    uint32_t cols, uint32_t rows) {
  const uint32_t base = uint32_t(atlas.positions.size());
  for (uint32_t b = 0; b <= rows; ++b)
    for (uint32_t a = 0; a <= cols; ++a) atlas.positions.push_back(point(float(a) / float(cols), float(b) / float(rows)));
  for (uint32_t b = 0; b < rows; ++b)
    for (uint32_t a = 0; a < cols; ++a) {
      const uint32_t q[4][2] = {{a, b}, {a + 1, b}, {a + 1, b + 1}, {a, b + 1}};
      for (const auto& tri : {std::array<int, 3>{0, 1, 2}, std::array<int, 3>{0, 2, 3}}) {
        std::array<uint32_t, 3> v{};
        for (int k = 0; k < 3; ++k) {
          v[k] = base + q[tri[k]][1] * (cols + 1) + q[tri[k]][0];
          atlas.cornerNormals.push_back(normal);
          atlas.cornerUvs.push_back({uv0.x + du * float(q[tri[k]][0]) / float(cols),
                                     uv0.y + dv * (1.0f - float(q[tri[k]][1]) / float(rows))});
        }
        atlas.triangles.push_back(v);
        atlas.trianglePatch.push_back(patch);
      }
    }
}

// fg_a4f_tanker's invisible cuts 537 .. 560 in small: the two-patch x1 atlas of the tests above
// (rows 0..4 of a 10 x 10 image, cut 0 at x = 1) and below it a patch that is a line in 3D (patch
// 3, texels 5..9 x 5..9: every row of it one point, an input face whose corners are collinear,
// zero area) whose side on row 9 is glued by x1 cut 1 to row 9 of patch 2, a fan whose bottom side
// is the single point O: a patch side of zero 3D length on both patches. No seam edge lies on cut
// 1 (every mesh edge along it welds to O); before the seam check knew cuts of zero 3D length it
// failed as 'x1 cut 1 lies on no seam edge between patches 2 and 3'. Now it is counted in
// zeroLengthCuts and passes; the real cut 0 is still checked (2 edges, 0 codes) and a changed copy
// on it still fails; and a cut on no seam edge with one side of 3D length 1 (the fan's top row)
// stays unmatched and fails.
BakeAtlas zeroLengthCutAtlas(bool fanTopRow) {
  BakeAtlas atlas;
  atlas.width = 10;
  atlas.height = 10;
  atlas.patches = {{0, 0, 5, 5}, {5, 0, 5, 5}, {0, 5, 5, 5}, {5, 5, 5, 5}};
  test::addGridPatch(atlas, 0, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0}, 4, 4, 2, 2);
  test::addGridPatch(atlas, 1, {1, 0, 0}, {1, 0, 0}, {0, 1, 0}, {5, 0}, 4, 4, 2, 2);
  const glm::vec3 o(0.0f, 0.0f, 2.0f);
  // The fan: b = 0 (row 9) is O, b = 1 (row 5) the segment O + (0, 1, 0) + a (1, 0, 0).
  addMappedPatch(atlas, 2, [o](float a, float b) { return o + b * glm::vec3(a, 1.0f, 0.0f); }, {0, 0, 1}, {0, 5}, 4, 4,
                 2, 2);
  // The line: row b is the point O + b (0, 0, 1), whatever a.
  addMappedPatch(atlas, 3, [o](float, float b) { return o + b * glm::vec3(0.0f, 0.0f, 1.0f); }, {1, 0, 0}, {5, 5}, 4,
                 4, 2, 2);
  atlas.cuts.push_back(makeX1Cut(atlas, 0, {4, 0, 0, 1, 5}, 1, {5, 0, 0, 1, 5}));
  atlas.cuts.push_back(makeX1Cut(atlas, 2, {0, fanTopRow ? 5u : 9u, 1, 0, 5}, 3, {5, 9, 1, 0, 5}));
  return atlas;
}

TEST(SeamCheck, ACutOfZero3DLengthIsCountedNotFailed) {
  const BakeAtlas atlas = zeroLengthCutAtlas(false);
  ASSERT_EQ(atlas.validate(), "");
  const StoredTexels texels = bake8(atlas);
  const SeamCheckReport r = checkSeams(atlas, texels);
  EXPECT_TRUE(r.passed) << r.firstFailure;
  EXPECT_EQ(r.zeroLengthCuts, std::vector<uint32_t>{1});
  EXPECT_TRUE(r.unmatchedCuts.empty());
  const KindCheck& x1 = r.kind(CutKind::kInvisibleX1);
  EXPECT_EQ(x1.edges, 2u);              // cut 0's two mesh edges at x = 1, none of cut 1
  EXPECT_EQ(x1.all.samples, 32u);       // 2 edges x 2 texels x 8 samples
  EXPECT_EQ(x1.all.max, 0.0);
  for (const SeamEdge& e : r.edges) EXPECT_NE(e.cut, 1) << e.v0 << "-" << e.v1;

  // Must-fail: the real cut 0 with one copy changed by 9 codes.
  StoredTexels broken = texels;
  const uint32_t b = atlas.cuts[0].copies[2].b;
  broken.codes[size_t(b) * broken.channels] = uint8_t(broken.codes[size_t(b) * broken.channels] + 9);
  const SeamCheckReport bad = checkSeams(atlas, broken);
  EXPECT_FALSE(bad.passed);
  EXPECT_GE(bad.kind(CutKind::kInvisibleX1).all.max, 4.0);
  EXPECT_EQ(bad.zeroLengthCuts, std::vector<uint32_t>{1});

  // Must-fail: cut 1 from the fan's top row (3D length 1) to the line's point: on no seam edge, one
  // side of 3D length 1: unmatched, a failure.
  const BakeAtlas beside = zeroLengthCutAtlas(true);
  const SeamCheckReport unmatched = checkSeams(beside, bake8(beside));
  EXPECT_FALSE(unmatched.passed);
  EXPECT_EQ(unmatched.unmatchedCuts, std::vector<uint32_t>{1});
  EXPECT_TRUE(unmatched.zeroLengthCuts.empty());
  EXPECT_EQ(unmatched.firstFailure, "invisible x1 cut 1 lies on no seam edge between patches 2 and 3");
}

TEST(SeamCheck, WrongSizeIsInvalidInput) {
  const BakeAtlas atlas = conformingX1Atlas();
  EXPECT_THROW(checkSeams(atlas, StoredTexels{4, 4, 1, std::vector<uint8_t>(16)}), core::InvalidInput);
}

}  // namespace
}  // namespace rectatlas::bake
