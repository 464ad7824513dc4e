// Max-rects packing (paper §5): exact layouts on small sets, rotation, power-of-two sizes, the
// no-overlap invariant on many rectangles, and must-fail cases of validate().
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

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
