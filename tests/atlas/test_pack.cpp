// Max-rects packing (paper §5): exact layouts on small sets, rotation, power-of-two sizes, the
// no-overlap invariant on many rectangles, and must-fail cases of validate().
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include "rectatlas/core/errors.h"
#include "rectatlas/core/pack/max_rects.h"

namespace rectatlas::core::pack {
namespace {

std::vector<RectSize> randomRects(uint32_t n, uint32_t seed) {
  std::vector<RectSize> r;
  uint64_t s = seed;
  auto next = [&] {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    return uint32_t(s >> 33);
  };
  for (uint32_t i = 0; i < n; ++i) r.push_back({2 + next() % 40, 2 + next() % 40});
  return r;
}

TEST(Pack, OnePatchOfFiveByFourTexelsGetsAnEightByFourAtlas) {
  // A 4 x 3 patch takes 5 x 4 texels; the smallest power-of-two atlas (aspect <= 2) holding 20
  // texels with a side >= 5 is 8 x 4.
  const std::vector<RectSize> r = {{5, 4}};
  const PackResult p = packAuto(r);
  ASSERT_TRUE(p.packed);
  EXPECT_EQ(p.width, 8u);
  EXPECT_EQ(p.height, 4u);
  EXPECT_EQ(p.placements[0].x, 0u);
  EXPECT_EQ(p.placements[0].y, 0u);
  EXPECT_FALSE(p.placements[0].rotated);
  EXPECT_DOUBLE_EQ(p.packingUtilization(), 1.0);
  EXPECT_DOUBLE_EQ(p.utilization(), 20.0 / 32.0);
}

TEST(Pack, FourSquaresTileTheirSquareExactly) {
  const std::vector<RectSize> r = {{2, 2}, {2, 2}, {2, 2}, {2, 2}};
  const PackResult p = packAuto(r);
  ASSERT_TRUE(p.packed);
  EXPECT_EQ(p.width, 4u);
  EXPECT_EQ(p.height, 4u);
  EXPECT_EQ(validate(r, p), "");
  EXPECT_DOUBLE_EQ(p.utilization(), 1.0);
  // Order: equal sizes go by index; BSSF with ties on the first free rectangle: bottom row first.
  EXPECT_EQ(p.placements[0].x, 0u);
  EXPECT_EQ(p.placements[0].y, 0u);
  EXPECT_EQ(p.placements[1].x, 2u);
  EXPECT_EQ(p.placements[1].y, 0u);
}

TEST(Pack, RotationFitsATallRectangleIntoAWideBin) {
  const std::vector<RectSize> r = {{1, 4}};
  const PackResult p = packInto(r, 4, 1);
  ASSERT_TRUE(p.packed);
  EXPECT_TRUE(p.placements[0].rotated);
  PackOptions noRot;
  noRot.allowRotation = false;
  EXPECT_FALSE(packInto(r, 4, 1, noRot).packed);
}

TEST(Pack, TooLargeDoesNotPack) {
  const std::vector<RectSize> r = {{5, 5}};
  EXPECT_FALSE(packInto(r, 4, 8).packed);
}

TEST(Pack, ThousandRectanglesNeverOverlapAndPackTightly) {
  for (uint32_t seed : {1u, 2u, 3u}) {
    const std::vector<RectSize> r = randomRects(1000, seed);
    const PackResult p = packAuto(r);
    ASSERT_TRUE(p.packed);
    EXPECT_EQ(validate(r, p), "");
    EXPECT_GT(p.packingUtilization(), 0.85) << seed;
  }
}

// The fast packer (structure-of-arrays scans, free rectangles that no remaining rectangle fits
// dropped, containment tested only against the placement's neighbours) places every rectangle
// exactly where the textbook algorithm does: max_rects.h packVariant 0 (every free rectangle
// scored for every placement, every intersected one split, then every free rectangle inside
// another removed, O(F^2)).
TEST(Pack, SamePlacementsAsTheTextbookMaxRects) {
  for (uint32_t seed : {1u, 2u, 3u}) {
    const std::vector<RectSize> r = randomRects(300, seed);
    const PackResult fast = packAuto(r);
    ASSERT_TRUE(fast.packed);
    const PackResult ref = packVariant(r, fast.width, fast.height, {}, 0);
    ASSERT_TRUE(ref.packed) << seed;
    for (size_t i = 0; i < r.size(); ++i) {
      EXPECT_EQ(fast.placements[i].x, ref.placements[i].x) << seed << " " << i;
      EXPECT_EQ(fast.placements[i].y, ref.placements[i].y) << seed << " " << i;
      EXPECT_EQ(fast.placements[i].rotated, ref.placements[i].rotated) << seed << " " << i;
    }
    // A smaller atlas fails for both or for neither.
    const PackResult smaller = packInto(r, fast.width / 2, fast.height);
    EXPECT_EQ(smaller.packed, packVariant(r, fast.width / 2, fast.height, {}, 0).packed);
  }
}

// spot_quadrangulated's 14 patch rectangles (shrunk merge cap, fill round 3 at 189.806 texels per
// unit, 86.5% of 512 x 512): the default placement (longer side first, best short side fit)
// does not fit them; 17 of the other 29 variants do (max_rects.h), packInto keeping the first,
// variant 3 (longer side first, bottom-left), with variantLimit 256; with 0 (the default for
// now) it fails as before.
TEST(Pack, VariantsPackWhatTheDefaultPlacementDoesNot) {
  const std::vector<RectSize> r = {{140, 285}, {424, 224}, {88, 317}, {14, 262}, {41, 43},
                                   {56, 165}, {19, 42},   {102, 73}, {131, 64}, {50, 322},
                                   {97, 48},  {43, 41},   {56, 165}, {19, 42}};
  EXPECT_FALSE(packVariant(r, 512, 512, {}, 0).packed);
  EXPECT_FALSE(packInto(r, 512, 512).packed);  // variantLimit 0 by default
  PackOptions on;
  on.variantLimit = 256;
  const PackResult p = packInto(r, 512, 512, on);
  ASSERT_TRUE(p.packed);
  EXPECT_EQ(p.variant, 3u);
  EXPECT_EQ(validate(r, p), "");
  EXPECT_EQ(p.rectTexels, 226628u);
  uint32_t packed = 0;
  for (uint32_t v = 0; v < kPackVariants; ++v) {
    const PackResult q = packVariant(r, 512, 512, {}, v);
    if (!q.packed) continue;
    ++packed;
    EXPECT_EQ(validate(r, q), "") << v;
  }
  EXPECT_EQ(packed, 17u);
  // Must fail: 512 x 443 (226,816 texels, 0.08% more than the rectangles): no variant packs it.
  EXPECT_FALSE(packInto(r, 512, 443, on).packed);
}

// Variant 0 is the default placement: same placements as packInto where that packs; every
// variant's packing is valid (no overlap, inside) wherever it packs, and the variant orders are
// permutations.
TEST(Pack, VariantZeroIsTheDefaultAndEveryVariantIsValid) {
  for (uint32_t seed : {1u, 2u, 3u}) {
    const std::vector<RectSize> r = randomRects(60, seed);
    const PackResult fast = packAuto(r);
    ASSERT_TRUE(fast.packed);
    EXPECT_EQ(fast.variant, 0u);  // its placements are variant 0's (SamePlacementsAsTheTextbookMaxRects)
    for (uint32_t v = 0; v < kPackVariants; ++v) {
      const PackResult q = packVariant(r, fast.width, fast.height, {}, v);
      if (q.packed) {
        EXPECT_EQ(validate(r, q), "") << seed << " " << v;
      }
    }
    for (uint32_t sort = 0; sort < 6; ++sort) {
      std::vector<uint32_t> order = variantOrder(r, sort);
      std::sort(order.begin(), order.end());
      for (uint32_t i = 0; i < order.size(); ++i) EXPECT_EQ(order[i], i);
    }
  }
}

TEST(Pack, AtlasSidesAbove32768AreInvalidInput) {
  const std::vector<RectSize> r = {{2, 2}};
  EXPECT_THROW(packInto(r, 65536, 4), InvalidInput);
  PackOptions o;
  o.maxSize = 1u << 20;  // packAuto caps the candidates at 32768
  EXPECT_TRUE(packAuto(r, o).packed);
}

TEST(Pack, ValidateNamesAnOverlap) {
  const std::vector<RectSize> r = {{2, 2}, {2, 2}};
  PackResult p = packAuto(r);
  ASSERT_EQ(validate(r, p), "");
  p.placements[1] = p.placements[0];
  EXPECT_NE(validate(r, p).find("overlap"), std::string::npos);
  p.placements[1].x = p.width - 1;
  EXPECT_NE(validate(r, p).find("leaves the atlas"), std::string::npos);
}

}  // namespace
}  // namespace rectatlas::core::pack
