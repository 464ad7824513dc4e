// The band of one kind's cuts in a verification frame (render/verify_band.h; issue 6 item 4;
// DESIGN.md "Verification of seam invisibility"; paper §4.3, §5): known answers and must-fail
// cases on synthetic frames, no device needed. Two charts meet along one patch-id boundary, the
// pixel column x = 31 | 32 of a 64 x 64 frame at 8 pixels per texel: its upper half (rows 0..31,
// texture v in [0, 4]) is an invisible x1 cut, its lower half (rows 32..63) a visible cut, as on
// vox_bunny_9k where two small patches meet along both kinds in one view. The textured lookup is
// off the reference by 0.002 everywhere (the interior error) and by 0.05 in a 4 x 16 pixel block
// beside the boundary: next to the visible part it must not fail the x1 band (it did before: the
// band was taken around every patch-id boundary), next to the x1 part it must.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "rectatlas/render/seam_errors.h"
#include "rectatlas/render/verify_band.h"

namespace rectatlas::render {
namespace {

constexpr uint32_t kSize = 64, kAtlas = 64;
constexpr float kPixelsPerTexel = 8.0f, kBase = 0.002f, kDefect = 0.05f;

// Chart 0 (x < 32) at texture u = 0..4 (texel-centre units), chart 1 (x >= 32) at u = 10..14.
glm::vec2 texelUvOf(uint32_t x, uint32_t y) {
  const float v = (float(y) + 0.5f) / kPixelsPerTexel;
  return x < 32 ? glm::vec2((float(x) + 0.5f) / kPixelsPerTexel, v) : glm::vec2(10.0f + (float(x) - 31.5f) / kPixelsPerTexel, v);
}

// The frame with the defect block at rows [defectRow, defectRow + 16) of columns 30..33.
Frame frameWithDefect(uint32_t defectRow) {
  Frame f{HostImage(kSize, kSize), HostImage(kSize, kSize), HostImage(kSize, kSize), 0.0};
  for (uint32_t y = 0; y < kSize; ++y)
    for (uint32_t x = 0; x < kSize; ++x) {
      const glm::vec2 t = texelUvOf(x, y);
      f.patch.set(x, y, glm::vec4(x < 32 ? 0.0f : 1.0f, (t.x + 0.5f) / kAtlas, (t.y + 0.5f) / kAtlas, 1.0f));
      f.analytic.set(x, y, glm::vec4(0.5f, 0.5f, 0.5f, 1.0f));
      const bool defect = x >= 30 && x <= 33 && y >= defectRow && y < defectRow + 16;
      const float e = defect ? kDefect : kBase;
      f.textured.set(x, y, glm::vec4(0.5f + e, 0.5f, 0.5f - e, 1.0f));
    }
  return f;
}

// The seam check's two classified edges, each with its side in both charts.
CutSides twoKindBoundary() {
  CutSides s(kAtlas, kAtlas);
  s.add(0, {4, 0}, {4, 4}, BandCutKind::kX1);
  s.add(1, {10, 0}, {10, 4}, BandCutKind::kX1);
  s.add(0, {4, 4}, {4, 8}, BandCutKind::kVisible);
  s.add(1, {10, 4}, {10, 8}, BandCutKind::kVisible);
  return s;
}

BandOptions optionsFor(const CutSides* sides, uint32_t kinds) {
  BandOptions o;
  o.charts = {0, 1};
  o.bandPixels = 2.0f;
  o.sides = sides;
  o.kinds = kinds;
  return o;
}

constexpr uint32_t kX1 = bandKindBit(BandCutKind::kX1), kVisible = bandKindBit(BandCutKind::kVisible);

TEST(VerifyBand, NearestSideInTextureSpace) {
  const CutSides s = twoKindBoundary();
  EXPECT_EQ(s.sideCount(), 4u);
  BandCutKind kind = BandCutKind::kX2;
  float d = -1;
  ASSERT_TRUE(s.nearest(0, {3.5f, 1.0f}, kX1, &kind, &d));
  EXPECT_EQ(kind, BandCutKind::kX1);
  EXPECT_FLOAT_EQ(d, 0.5f);
  ASSERT_TRUE(s.nearest(0, {3.5f, 6.0f}, kX1, &kind, &d));
  EXPECT_EQ(kind, BandCutKind::kVisible);
  EXPECT_FLOAT_EQ(d, 0.5f);
  ASSERT_TRUE(s.nearest(1, {10.25f, 3.9f}, kX1, &kind, &d));
  EXPECT_EQ(kind, BandCutKind::kX1);
  EXPECT_FLOAT_EQ(d, 0.25f);
  // The common end (4, 4) is as near on both sides: the preferred kind wins, either way.
  ASSERT_TRUE(s.nearest(0, {3.0f, 4.0f}, kX1, &kind, &d));
  EXPECT_EQ(kind, BandCutKind::kX1);
  ASSERT_TRUE(s.nearest(0, {3.0f, 4.0f}, kVisible, &kind, &d));
  EXPECT_EQ(kind, BandCutKind::kVisible);
  EXPECT_FLOAT_EQ(d, 1.0f);
  EXPECT_FALSE(s.nearest(2, {0.0f, 0.0f}, kX1, &kind, &d)) << "chart 2 has no side";
  EXPECT_EQ(s.texelUv((4.5f) / kAtlas, (0.5f) / kAtlas), glm::vec2(4.0f, 0.0f));
}

// Known answer: the defect beside the visible part, rows 40..55.
TEST(VerifyBand, VisibleCutBesideNoLongerPollutesTheX1Band) {
  const Frame frame = frameWithDefect(40);
  const CutSides sides = twoKindBoundary();
  // Before (every patch-id boundary of the two charts in the band): 4 columns x 64 rows, 64 of
  // them the defect; the x1 camera fails on the visible cut's error.
  const BandFigures all = analyseFrame(frame, optionsFor(nullptr, kAllBandKinds));
  EXPECT_EQ(all.band.count, 256u);
  EXPECT_FLOAT_EQ(float(all.band.p99), 0.5f + kDefect - 0.5f);
  EXPECT_FALSE(all.invisible);
  EXPECT_EQ(all.bandOtherKind, 0u);
  // Interior: columns 0..27 and 36..63 (more than 3 pixels from the cut pixels 31 and 32).
  EXPECT_EQ(all.interior.count, 56u * 64u);
  EXPECT_NEAR(all.interior.p99, kBase, 1e-6);

  // The x1 band: rows 0..31 only (row 32's texel v is 4.06, nearer the visible side).
  const BandFigures x1 = analyseFrame(frame, optionsFor(&sides, kX1));
  EXPECT_EQ(x1.band.count, 128u);
  EXPECT_EQ(x1.bandOtherKind, 128u);
  EXPECT_NEAR(x1.band.max, kBase, 1e-6);
  EXPECT_TRUE(x1.invisible);
  EXPECT_EQ(x1.interior.count, all.interior.count) << "the interior does not depend on the kinds";
  // Jumps across the cut: the pairs (31, 32) of rows 0..31, both at the base error: no jump.
  EXPECT_EQ(x1.jump.count, 32u);
  EXPECT_NEAR(x1.jump.max, 0.0, 1e-6);

  // The visible camera's band is the other half, and sees the defect.
  const BandFigures visible = analyseFrame(frame, optionsFor(&sides, kVisible));
  EXPECT_EQ(visible.band.count, 128u);
  EXPECT_NEAR(visible.band.max, kDefect, 1e-6);
  EXPECT_FALSE(visible.invisible);
}

// Must fail: the same defect beside the x1 part, rows 8..23, fails the x1 band (64 of its 128 pixels).
TEST(VerifyBand, MustFailDefectBesideTheX1Cut) {
  const Frame frame = frameWithDefect(8);
  const CutSides sides = twoKindBoundary();
  const BandFigures x1 = analyseFrame(frame, optionsFor(&sides, kX1));
  EXPECT_EQ(x1.band.count, 128u);
  EXPECT_NEAR(x1.band.p99, kDefect, 1e-6);
  EXPECT_NEAR(x1.interior.p99, kBase, 1e-6);
  EXPECT_FALSE(x1.invisible);
  // The visible band does not see it.
  const BandFigures visible = analyseFrame(frame, optionsFor(&sides, kVisible));
  EXPECT_NEAR(visible.band.max, kBase, 1e-6);
  EXPECT_TRUE(visible.invisible);
}

// Without sides, and for the camera of every kind, the band is the old one: every patch-id
// boundary of the camera's charts; a third chart's pixels are outside the band.
TEST(VerifyBand, WithoutSidesEveryBoundaryOfTheChartsCounts) {
  Frame frame = frameWithDefect(8);
  for (uint32_t y = 48; y < kSize; ++y)
    for (uint32_t x = 32; x < kSize; ++x) frame.patch.texels[(size_t(y) * kSize + x) * 4] = 2.0f;  // chart 2
  const CutSides sides = twoKindBoundary();
  const BandFigures f = analyseFrame(frame, optionsFor(&sides, kAllBandKinds));
  // Rows 0..47 of columns 30..33 (chart 0 | 1) and (31, 48), 1.41 pixels from chart 1's (32, 47);
  // nothing else around chart 2 (not the camera's).
  EXPECT_EQ(f.band.count, 4u * 48u + 1u);
  EXPECT_EQ(f.bandOtherKind, 0u);
  // The same as seamErrors' masks on a frame with the two charts only.
  const BandFigures none = analyseFrame(frameWithDefect(8), optionsFor(nullptr, kAllBandKinds));
  const SeamErrors old = seamErrors(frameWithDefect(8), 2.0f);
  EXPECT_EQ(none.band.count, old.band.count);
  EXPECT_DOUBLE_EQ(none.band.p99, old.band.p99);
}

// A patch glued to itself (vox_bunny_9k's x1 cut 4859 joins its patch's columns 310 and 251): both
// halves of the frame are chart 0, the texture jumps from u = 4 to u = 10 across the column
// 31 | 32. Without the texture-space seam the band is empty and the camera cannot fail; with it
// the band is the 4 columns beside the seam, and the defect beside its x1 part fails it.
TEST(VerifyBand, SeamInsideOneChartHasABand) {
  Frame frame = frameWithDefect(8);
  for (size_t i = 0; i < frame.patch.texelCount(); ++i) frame.patch.texels[i * 4] = 0.0f;
  CutSides sides(kAtlas, kAtlas);
  sides.add(0, {4, 0}, {4, 4}, BandCutKind::kX1);
  sides.add(0, {10, 0}, {10, 4}, BandCutKind::kX1);
  sides.add(0, {4, 4}, {4, 8}, BandCutKind::kVisible);
  sides.add(0, {10, 4}, {10, 8}, BandCutKind::kVisible);
  BandOptions o = optionsFor(&sides, kX1);
  o.charts = {0};
  const BandFigures blind = analyseFrame(frame, o);
  EXPECT_EQ(blind.band.count, 0u) << "one id: no patch-id boundary";
  EXPECT_FALSE(blind.invisible);
  o.uvJumpTexels = 1.0f;
  const BandFigures x1 = analyseFrame(frame, o);
  EXPECT_EQ(x1.band.count, 4u * 32u) << "columns 30..33 of the x1 half";
  EXPECT_EQ(x1.bandOtherKind, 4u * 32u) << "the visible half";
  EXPECT_EQ(x1.bandSameChart, 4u * 32u);
  EXPECT_NEAR(x1.band.p99, kDefect, 1e-6);
  EXPECT_FALSE(x1.invisible);
  EXPECT_EQ(x1.interior.count, 56u * 64u) << "the seam's pixels are cut pixels for the interior";
  EXPECT_EQ(x1.jump.count, 32u);
  // The same frame without the defect passes.
  Frame clean = frameWithDefect(200);
  for (size_t i = 0; i < clean.patch.texelCount(); ++i) clean.patch.texels[i * 4] = 0.0f;
  const BandFigures ok = analyseFrame(clean, o);
  EXPECT_EQ(ok.band.count, 4u * 32u);
  EXPECT_TRUE(ok.invisible);
}

// A T-node camera at MIP level l >= 1 leaves out the node's footprint (BandOptions::corners: the
// padding square outside a patch corner has no partner there, bake/atlas_bake.h; the texture-space
// check's excludeCorners). Known answer: the node at v = 2 on the x1 part (chart 0's u = 4, chart
// 1's u = 10), radius 1 texel: the band columns 30..33 lie 0.19 and 0.06 texels from the cut, so
// rows 8..23 are within the footprint, exactly the defect block: 64 pixels left out, the other 64
// pass. Must fail: the node at v = 0 (rows 0..7 left out) or the footprint on chart 0 only (its
// columns 30, 31 left out, chart 1's defect pixels kept): the defect fails the band.
TEST(VerifyBand, NodeFootprintLeftOutOfTheBand) {
  const Frame frame = frameWithDefect(8);
  const CutSides sides = twoKindBoundary();
  BandOptions o = optionsFor(&sides, kX1);
  o.corners = {{0, {4.0f, 2.0f}, 1.0f}, {1, {10.0f, 2.0f}, 1.0f}};
  const BandFigures f = analyseFrame(frame, o);
  EXPECT_EQ(f.bandCorner, 64u);
  EXPECT_EQ(f.band.count, 64u);
  EXPECT_NEAR(f.band.max, kBase, 1e-6);
  EXPECT_TRUE(f.invisible);
  EXPECT_EQ(f.bandOtherKind, 128u) << "the visible half, as without the footprint";
  EXPECT_EQ(f.interior.count, 56u * 64u) << "the interior does not change";
  ASSERT_EQ(f.pairs.size(), 2u);
  EXPECT_EQ(f.pairs[0].band.count + f.pairs[1].band.count, 64u);

  o.corners = {{0, {4.0f, 0.0f}, 1.0f}, {1, {10.0f, 0.0f}, 1.0f}};
  const BandFigures end = analyseFrame(frame, o);
  EXPECT_EQ(end.bandCorner, 32u);
  EXPECT_EQ(end.band.count, 96u);
  EXPECT_NEAR(end.band.p99, kDefect, 1e-6);
  EXPECT_FALSE(end.invisible);

  o.corners = {{0, {4.0f, 2.0f}, 1.0f}};
  const BandFigures one = analyseFrame(frame, o);
  EXPECT_EQ(one.bandCorner, 32u);
  EXPECT_NEAR(one.band.p99, kDefect, 1e-6);
  EXPECT_FALSE(one.invisible);
}

// A chart seen over itself is no seam (spot_control_mesh in 5 patches: at its T-node 3 and 32 px
// per texel the ear's edge lies over the head behind it, both one chart; the 341 pixels beside
// that silhouette, off the patch's sides, were taken as a seam's band and failed the camera with
// the grazing view's error, band p99 0.080 against interior 0.040). Columns x >= 48 of chart 1
// jump from u = 11.9 to u = 30 (20 texels from chart 1's only side, u = 10), with the defect at
// columns 46..49 beside the jump: the band is the x1 cut's alone and passes; a defect beside the
// cut still fails it.
TEST(VerifyBand, SilhouetteInsideOneChartIsNoSeam) {
  auto withSilhouette = [](Frame f) {
    for (uint32_t y = 0; y < kSize; ++y)
      for (uint32_t x = 48; x < kSize; ++x) {
        const glm::vec2 t{30.0f + (float(x) - 47.5f) / kPixelsPerTexel, (float(y) + 0.5f) / kPixelsPerTexel};
        f.patch.set(x, y, glm::vec4(1.0f, (t.x + 0.5f) / kAtlas, (t.y + 0.5f) / kAtlas, 1.0f));
      }
    return f;
  };
  Frame frame = withSilhouette(frameWithDefect(200));
  for (uint32_t y = 0; y < 16; ++y)
    for (uint32_t x = 46; x <= 49; ++x) frame.textured.set(x, y, glm::vec4(0.5f + kDefect, 0.5f, 0.5f - kDefect, 1.0f));
  const CutSides sides = twoKindBoundary();
  BandOptions o = optionsFor(&sides, kX1);
  o.uvJumpTexels = 1.0f;
  const BandFigures f = analyseFrame(frame, o);
  EXPECT_EQ(f.bandSameChart, 0u);
  EXPECT_EQ(f.band.count, 4u * 32u) << "columns 30..33 of the x1 half";
  EXPECT_NEAR(f.band.max, kBase, 1e-6);
  EXPECT_EQ(f.jump.count, 32u) << "across the x1 cut only";
  EXPECT_TRUE(f.invisible);
  // The silhouette's pixels (columns 47, 48) stay cut pixels for the interior: columns 44..51,
  // within 3 pixels of them, are not interior.
  const BandFigures noJumps = analyseFrame(frame, optionsFor(&sides, kX1));
  EXPECT_EQ(noJumps.interior.count, f.interior.count + 8u * 64u);
  // Beside the cut the defect still fails.
  const BandFigures cut = analyseFrame(withSilhouette(frameWithDefect(8)), o);
  EXPECT_NEAR(cut.band.p99, kDefect, 1e-6);
  EXPECT_FALSE(cut.invisible);
}

// A frame without an interior of its own is judged against the smaller of its camera's next lower
// magnification at the same level and the pooled median of the frames at its magnification and
// level (fg_testpilot's node of 12 charts: band 0.0097 at 256 px per texel, its neighbourhood's
// interior 0.0502 at 32, the run's median at 256 0.0073), else whichever exists, else none.
TEST(VerifyBand, DeferredFrameReference) {
  using Source = InteriorReference::Source;
  const std::vector<std::pair<uint32_t, double>> camera = {{32, 0.0503}, {64, 0.02}, {1024, 0.001}};
  InteriorReference r = deferredReference(256, camera, {0.0073, 0.009, 0.001});
  EXPECT_EQ(r.source, Source::kPooled) << "the pooled median is smaller";
  EXPECT_DOUBLE_EQ(r.p99, 0.0073);
  EXPECT_EQ(r.pixelsPerTexel, 64u) << "the next lower magnification, not the lowest";
  EXPECT_DOUBLE_EQ(r.cameraP99, 0.02);
  EXPECT_DOUBLE_EQ(r.pooledP99, 0.0073);
  r = deferredReference(256, {{32, 0.005}}, {0.0073});
  EXPECT_EQ(r.source, Source::kCamera) << "its own neighbourhood is smaller";
  EXPECT_DOUBLE_EQ(r.p99, 0.005);
  r = deferredReference(256, {{32, 0.0503}}, {});
  EXPECT_EQ(r.source, Source::kCamera) << "no pool";
  EXPECT_DOUBLE_EQ(r.p99, 0.0503);
  r = deferredReference(32, camera, {0.0073, 0.009, 0.001});
  EXPECT_EQ(r.source, Source::kPooled) << "no lower magnification of its own";
  EXPECT_EQ(r.pixelsPerTexel, 0u);
  EXPECT_DOUBLE_EQ(r.cameraP99, -1.0);
  r = deferredReference(32, {}, {});
  EXPECT_EQ(r.source, Source::kNone);
}

// Must fail: an artefact in a frame that falls back to a reference. A band 3 codes (0.0118) above
// the run's interior at testpilot's node passed against the node's stretched neighbourhood alone
// (0.0502 + 1/255); against the smaller reference it fails, and the band measured there passes.
TEST(VerifyBand, ArtefactInADeferredFrameFails) {
  const std::vector<std::pair<uint32_t, double>> node = {{32, 0.0502}};
  const std::vector<double> pool = {0.0069, 0.0059, 0.0073, 0.0589};  // fg_testpilot, 256 px per texel
  const InteriorReference r = deferredReference(256, node, pool);
  ASSERT_EQ(r.source, InteriorReference::Source::kPooled);
  EXPECT_DOUBLE_EQ(r.p99, 0.0073);
  const double artefact = 0.0073 + 3.0 / 255;
  EXPECT_GT(artefact, r.p99 + kInvisibleTolerance) << "fails";
  EXPECT_LE(artefact, r.cameraP99 + kInvisibleTolerance) << "the camera reference alone let it pass";
  EXPECT_LE(0.0097, r.p99 + kInvisibleTolerance) << "the node's measured band passes";
}


// Per-chart figures (render::judgeCharts): the defect-free frame of two charts at 8 pixels per
// texel, the band split by (chart, nearest other chart) and the texel phases of each chart's band
// and interior (known answers: chart 0's band columns 30 and 31 lie at u = 3.8125 and 3.9375,
// 0.1875 and 0.0625 from a level-0 texel centre; at level 1, u = 1.656 and 1.719: 0.344, 0.281).
TEST(VerifyBand, ChartFiguresSplitTheBandByPair) {
  const Frame frame = frameWithDefect(200);
  const CutSides sides = twoKindBoundary();
  BandOptions o = optionsFor(&sides, kAllBandKinds);
  for (uint32_t level : {0u, 1u}) {
    o.level = level;
    const BandFigures f = analyseFrame(frame, o);
    ASSERT_EQ(f.pairs.size(), 2u);
    EXPECT_EQ(f.pairs[0].chart, 0u);
    EXPECT_EQ(f.pairs[0].other, 1u);
    EXPECT_EQ(f.pairs[0].band.count, 128u);
    EXPECT_EQ(f.pairs[1].chart, 1u);
    EXPECT_EQ(f.pairs[1].other, 0u);
    EXPECT_EQ(f.pairs[1].band.count, 128u);
    ASSERT_EQ(f.charts.size(), 2u);
    EXPECT_EQ(f.charts[0].band.count + f.charts[1].band.count, f.band.count);
    EXPECT_EQ(f.charts[0].interior.count + f.charts[1].interior.count, f.interior.count);
    EXPECT_EQ(f.charts[0].interior.count, 28u * 64u) << "columns 0..27";
    EXPECT_NEAR(f.charts[0].band.p99, kBase, 1e-6);
    EXPECT_NEAR(f.charts[0].bandPhase.x, level == 0 ? 0.1875f : 0.34375f, 1e-5);
    // The interior, columns 0..27, reaches every u phase; v spans 8 texels (rows 0..63).
    EXPECT_GE(f.charts[0].interiorPhase.x, 0.43f);
    EXPECT_GE(f.charts[0].interiorPhase.y, 0.43f);
  }
}

// The band of one side against the larger of the two charts' interiors: on a continuous cut the
// value is one for both sides, between their own errors (at l >= 1 the padding is off by the mean
// of the two sides' mid-texel errors). fandisk_quads x1_0 at 32 px per texel, level 1: chart 10's
// band 0.0549 against its own interior 0.0465 and chart 7's 0.0550 passes; 2 codes above both fails.
TEST(VerifyBand, BandOfEachSideAgainstTheLargerOfItsTwoCharts) {
  BandFigures f;
  f.charts = {{7, {}, {}, {0.5f, 0.49f}, {0.49f, 0.5f}}, {10, {}, {}, {0.5f, 0.49f}, {0.49f, 0.49f}}};
  f.charts[0].interior.count = f.charts[1].interior.count = 24064;
  f.charts[0].interior.p99 = 0.0550, f.charts[1].interior.p99 = 0.0465;
  f.pairs = {{7, 10, {}}, {10, 7, {}}};
  f.pairs[0].band.count = f.pairs[1].band.count = 512;
  f.pairs[0].band.p99 = 0.0588, f.pairs[1].band.p99 = 0.0549;
  const std::vector<std::pair<uint32_t, const BandFigures*>> camera = {{32, &f}};
  std::vector<ChartVerdict> v = judgeCharts(f, 32, camera, 0.0529, 256);
  ASSERT_EQ(v.size(), 2u);
  EXPECT_EQ(v[1].chart, 10u);
  EXPECT_EQ(v[1].other, 7u);
  EXPECT_DOUBLE_EQ(v[1].chartP99, 0.0465);
  EXPECT_DOUBLE_EQ(v[1].otherP99, 0.0550);
  EXPECT_EQ(v[1].chartPixelsPerTexel, 32u);
  EXPECT_DOUBLE_EQ(v[1].referenceP99, 0.0550);
  EXPECT_TRUE(v[0].invisible);
  EXPECT_TRUE(v[1].invisible);
  EXPECT_GT(0.0549, 0.0465 + kInvisibleTolerance) << "its own interior alone would fail it";
  // Must fail: chart 10's band 2 codes above both interiors.
  f.pairs[1].band.p99 = 0.0550 + 2.0 / 255;
  v = judgeCharts(f, 32, camera, 0.0529, 256);
  EXPECT_FALSE(v[1].invisible);
  EXPECT_TRUE(v[0].invisible);
  // Too few interior pixels of its own: the frame's reference stands in (kind of magnification 0).
  f.charts[0].interior.count = 100;
  f.pairs[1].band.p99 = 0.0549;
  v = judgeCharts(f, 32, camera, 0.0529, 256);
  EXPECT_DOUBLE_EQ(v[1].otherP99, 0.0529);
  EXPECT_EQ(v[1].otherPixelsPerTexel, 0u);
  EXPECT_DOUBLE_EQ(v[1].referenceP99, 0.0529);
  EXPECT_TRUE(v[1].invisible);
  // Neither reference: not judged.
  f.charts[1].interior.count = 100;
  v = judgeCharts(f, 32, camera, -1.0, 256);
  EXPECT_LT(v[1].referenceP99, 0.0);
  EXPECT_TRUE(v[1].invisible);
}

// At l >= 1 a level-0 cut runs along texel edges (phase 0.5); at 256 px per texel the interior of
// the view, from a quarter texel off the cut, reaches only phase 0.25 across it, where the error is
// least (qf_armadillo_10k x1_1 at level 0: band 0.0195, that interior 0.0111). The chart's interior
// at 32 px per texel reaches the edge and is the reference; a band 2 codes above it still fails.
TEST(VerifyBand, InteriorMustReachTheBandsTexelPhase) {
  EXPECT_TRUE(reachesPhase({0.49f, 0.5f}, {0.5f, 0.5f}));
  EXPECT_FALSE(reachesPhase({0.25f, 0.5f}, {0.5f, 0.5f}));
  EXPECT_TRUE(reachesPhase({0.25f, 0.5f}, {0.01f, 0.5f})) << "a cut through texel centres: the least error";
  BandFigures at32, at256, at1024;
  for (BandFigures* f : {&at32, &at256, &at1024}) {
    f->charts = {{0, {}, {}, {0.5f, 0.5f}, {0.49f, 0.49f}}, {1, {}, {}, {0.5f, 0.5f}, {0.49f, 0.49f}}};
    f->charts[0].interior.count = f->charts[1].interior.count = 15872;
    f->pairs = {{0, 1, {}}, {1, 0, {}}};
    f->pairs[0].band.count = f->pairs[1].band.count = 512;
  }
  at32.charts[0].interior.p99 = 0.0180, at32.charts[1].interior.p99 = 0.0160;
  at256.charts[0].interiorPhase = at256.charts[1].interiorPhase = {0.25f, 0.49f};
  at256.charts[0].interior.p99 = 0.0111, at256.charts[1].interior.p99 = 0.0105;
  at256.pairs[0].band.p99 = 0.0195, at256.pairs[1].band.p99 = 0.0190;
  at1024.charts[0].interiorPhase = at1024.charts[1].interiorPhase = {0.40f, 0.49f};
  const std::vector<std::pair<uint32_t, const BandFigures*>> camera = {{32, &at32}, {256, &at256}, {1024, &at1024}};
  std::vector<ChartVerdict> v = judgeCharts(at256, 256, camera, 0.0111, 256);
  ASSERT_EQ(v.size(), 2u);
  EXPECT_EQ(v[0].chartPixelsPerTexel, 32u) << "not its own interior, nor the higher magnification";
  EXPECT_DOUBLE_EQ(v[0].referenceP99, 0.0180);
  EXPECT_TRUE(v[0].invisible);
  EXPECT_TRUE(v[1].invisible);
  EXPECT_GT(0.0195, 0.0111 + kInvisibleTolerance) << "its own interior would fail it";
  // At 1024 px per texel the interior reaches 0.40 (within kPhaseSlack): its own.
  v = judgeCharts(at1024, 1024, camera, 0.0, 256);
  EXPECT_EQ(v[0].chartPixelsPerTexel, 1024u);
  // Must fail: 2 codes above the 32 px per texel interior.
  at256.pairs[0].band.p99 = 0.0180 + 2.0 / 255;
  v = judgeCharts(at256, 256, camera, 0.0111, 256);
  EXPECT_FALSE(v[0].invisible);
}


// Known answers of the bound, and that it bounds the real thing: 8-bit texels of
// 0.5 + 0.5 sin(k . p) on a sheared grid (steps a, b), bilinearly interpolated at 64 x 64 points of
// 3 x 3 cells, never leave it, and come within 60% of it (the bound is not loose).
TEST(VerifyBand, BilinearErrorBoundBoundsTheBake) {
  const glm::vec3 k(3.0f, 0.0f, 0.0f);
  EXPECT_NEAR(bilinearErrorBound(k, {0.1f, 0, 0}, {0, 0.1f, 0}, 0), 0.5 * 0.09 / 8 + 0.5 / 255, 1e-7);
  EXPECT_NEAR(bilinearErrorBound(k, {0.1f, 0, 0}, {0, 0.1f, 0}, 1), 0.5 * 0.36 * (1.0 / 8 + 1.0 / 24) + 1.0 / 255, 1e-7);
  const glm::vec3 wave(120.5f, 96.4f, 72.3f), a(0.0035f, 0.0012f, -0.001f), b(-0.0004f, 0.0009f, 0.0002f);
  const double bound = bilinearErrorBound(wave, a, b, 0);
  const auto f = [&](int i, int j) {
    const float v = 0.5f + 0.5f * std::sin(glm::dot(wave, float(i) * a + float(j) * b));
    return std::round(v * 255.0f) / 255.0f;
  };
  double worst = 0;
  for (int ci = 0; ci < 3; ++ci)
    for (int cj = 0; cj < 3; ++cj)
      for (int x = 0; x < 64; ++x)
        for (int y = 0; y < 64; ++y) {
          const float s = float(x) / 63.0f, t = float(y) / 63.0f;
          const double lookup = (1 - s) * (1 - t) * f(ci, cj) + s * (1 - t) * f(ci + 1, cj) + (1 - s) * t * f(ci, cj + 1) +
                                s * t * f(ci + 1, cj + 1);
          const double exact = 0.5 + 0.5 * std::sin(glm::dot(wave, (float(ci) + s) * a + (float(cj) + t) * b));
          worst = std::max(worst, std::abs(lookup - exact));
        }
  EXPECT_LE(worst, bound);
  EXPECT_GE(worst, 0.6 * bound);
  std::printf("bilinear error %.5f, bound %.5f\n", worst, bound);
}

// A chart with no interior anywhere (fg_testpilot's T-node 4: a fan of 14 sliver charts, the
// frame at 256 px per texel all band, at 32 only 2547 interior pixels of the whole view, none of
// the charts 157 and 231) is judged against the larger of the frame's reference (the pooled 0.0071
// of the run) and its own bound: the band of 157 beside 231 (0.0155) within the bounds of their
// triangles at the node (0.0369, 0.0350), where the pooled reference alone failed it. Must fail: a
// band 2 codes above the bound; a chart with a small bound keeps the frame's reference.
TEST(VerifyBand, ChartWithoutInteriorUsesItsErrorBound) {
  BandFigures f;
  f.charts = {{157, {}, {}, {0.18f, 0.15f}, {0.0f, 0.0f}}, {231, {}, {}, {0.18f, 0.24f}, {0.0f, 0.0f}},
              {156, {}, {}, {0.19f, 0.32f}, {0.0f, 0.0f}}};
  f.pairs = {{156, 157, {}}, {157, 231, {}}};
  f.pairs[0].band.count = 240, f.pairs[0].band.p99 = 0.0060;
  f.pairs[1].band.count = 247, f.pairs[1].band.p99 = 0.0155;
  const std::vector<std::pair<uint32_t, const BandFigures*>> camera = {{256, &f}};
  const std::vector<std::pair<uint32_t, double>> bounds = {{156, 0.0035}, {157, 0.0369}, {231, 0.0350}};
  std::vector<ChartVerdict> v = judgeCharts(f, 256, camera, 0.0071, 256);
  ASSERT_EQ(v.size(), 2u);
  EXPECT_FALSE(v[1].invisible) << "against the pooled reference alone";
  v = judgeCharts(f, 256, camera, 0.0071, 256, bounds);
  EXPECT_TRUE(v[1].invisible);
  EXPECT_DOUBLE_EQ(v[1].referenceP99, 0.0369);
  EXPECT_DOUBLE_EQ(v[1].chartBound, 0.0369);
  EXPECT_DOUBLE_EQ(v[1].otherBound, 0.0350);
  EXPECT_EQ(v[1].chartPixelsPerTexel, 0u);
  // 156 beside 157: the larger of R(156) = max(0.0071, 0.0035) and R(157) = 0.0369.
  EXPECT_DOUBLE_EQ(v[0].chartP99, 0.0071);
  EXPECT_TRUE(v[0].invisible);
  // Must fail: 2 codes above the bound.
  f.pairs[1].band.p99 = 0.0369 + 2.0 / 255;
  v = judgeCharts(f, 256, camera, 0.0071, 256, bounds);
  EXPECT_FALSE(v[1].invisible);
  // A chart with an interior of its own is judged against it, not its bound.
  f.charts[1].interior.count = 1000, f.charts[1].interior.p99 = 0.0060, f.charts[1].interiorPhase = {0.5f, 0.5f};
  f.charts[0].interior.count = 1000, f.charts[0].interior.p99 = 0.0050, f.charts[0].interiorPhase = {0.5f, 0.5f};
  f.pairs[1].band.p99 = 0.0155;
  v = judgeCharts(f, 256, camera, 0.0071, 256, bounds);
  EXPECT_DOUBLE_EQ(v[1].referenceP99, 0.0060);
  EXPECT_FALSE(v[1].invisible);
}

}  // namespace
}  // namespace rectatlas::render
