// MIP chains: the device chain (linear blits) against the CPU box-filter chain. For sizes that
// halve evenly both average exactly 2x2 texels: on RGBA32F the whole chains agree within float
// rounding; on RGBA8 each device level agrees within one 8-bit step with the box filter of the
// device level above it. Lavapipe's 8-bit blit rounds up (measured: 4 * blit - sum of the four
// texels is 0..4, never negative, and 4 for 20 of 52 exact means), so over several levels the
// device chain drifts from a round-to-nearest CPU chain by about one step per level: reported,
// and the reason `verify` should upload CPU chains (MipSource::Cpu). Odd sizes differ by
// construction (a blit resamples, the box drops a row); the difference is reported, not bounded.
#include <cmath>
#include <cstdio>
#include <vector>

#include "rectatlas/render/texture.h"
#include "render_test_util.h"

namespace rectatlas::render::test {
namespace {

// Deterministic texels with every kind of neighbour difference (hash of x, y, channel).
HostImage noiseTexture(uint32_t w, uint32_t h) {
  HostImage image(w, h);
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) {
      glm::vec4 v;
      for (int c = 0; c < 4; ++c) {
        uint32_t s = x * 73856093u ^ y * 19349663u ^ uint32_t(c + 1) * 83492791u;
        s ^= s >> 13, s *= 0x5bd1e995u, s ^= s >> 15;
        v[c] = float(s % 256) / 255.0f;
      }
      image.set(x, y, v);
    }
  return image;
}

double maxDifference(const HostImage& a, const HostImage& b) {
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  double worst = 0;
  for (size_t i = 0; i < a.texels.size() && i < b.texels.size(); ++i)
    worst = std::max(worst, double(std::abs(a.texels[i] - b.texels[i])));
  return worst;
}

struct ChainDifference {
  std::vector<double> chain;  // per level: |device level - CPU chain level|, max
  std::vector<double> step;   // per level >= 1: |device level - box(device level above)|, max
};

ChainDifference compareChains(Context& ctx, const HostImage& level0, VkFormat format) {
  const bool rgba8 = format == VK_FORMAT_R8G8B8A8_UNORM;
  Image device = createTexture(ctx, level0, format, MipSource::DeviceBlit);
  const std::vector<HostImage> cpu = cpuMipChain(level0, 0, rgba8);
  EXPECT_EQ(device.levels, cpu.size());
  ChainDifference d;
  HostImage above;
  for (uint32_t l = 0; l < device.levels && l < cpu.size(); ++l) {
    const HostImage level = readTextureLevel(ctx, device, l);
    d.chain.push_back(maxDifference(level, cpu[l]));
    d.step.push_back(l == 0 ? 0.0 : maxDifference(level, cpuMipChain(above, 2, rgba8)[1]));
    above = level;
  }
  destroyImage(ctx, device);
  return d;
}

TEST_F(VulkanTest, DeviceAndCpuChainsAgreeForSizesThatHalveEvenly) {
  struct Case {
    uint32_t w, h;
  };
  for (Case c : {Case{16, 16}, Case{64, 16}, Case{8, 32}}) {
    const HostImage level0 = noiseTexture(c.w, c.h);
    const ChainDifference rgba8 = compareChains(ctx, level0, VK_FORMAT_R8G8B8A8_UNORM);
    const ChainDifference rgba32 = compareChains(ctx, level0, VK_FORMAT_R32G32B32A32_SFLOAT);
    for (size_t l = 0; l < rgba8.chain.size(); ++l) {
      // Level sizes of a non-square image stop halving in one direction at 1; both sides then
      // average 2x1 texels, still exactly.
      EXPECT_LE(rgba8.step[l], 1.0 / 255.0 + 1e-6) << c.w << "x" << c.h << " RGBA8 level " << l;
      EXPECT_LE(rgba32.chain[l], 1e-6) << c.w << "x" << c.h << " RGBA32F level " << l;
      if (l == 1) {
        EXPECT_LE(rgba8.chain[l], 1.0 / 255.0 + 1e-6);
      }
      std::printf("%ux%u level %zu: RGBA32F |device - cpu| %.2e; RGBA8 per step %.0f LSB, whole chain %.0f LSB\n",
                  c.w, c.h, l, rgba32.chain[l], rgba8.step[l] * 255.0, rgba8.chain[l] * 255.0);
    }
  }
}

TEST_F(VulkanTest, OddSizesDifferAndTheDifferenceIsReported) {
  struct Case {
    uint32_t w, h;
  };
  double worst = 0;
  for (Case c : {Case{13, 7}, Case{5, 5}}) {
    const std::vector<double> rgba32 =
        compareChains(ctx, noiseTexture(c.w, c.h), VK_FORMAT_R32G32B32A32_SFLOAT).chain;
    EXPECT_EQ(rgba32[0], 0.0);
    for (size_t l = 1; l < rgba32.size(); ++l) {
      std::printf("odd %ux%u level %zu: |device blit - cpu box| RGBA32F %.4f\n", c.w, c.h, l, rgba32[l]);
      worst = std::max(worst, rgba32[l]);
    }
  }
  // Not a bound: what the atlas avoids by sizing at MIP level l (sizes divisible by 2^l).
  EXPECT_GT(worst, 1.0 / 255.0);
}

TEST_F(VulkanTest, CpuChainOfAConstantIsConstant) {
  const HostImage flat(12, 5, glm::vec4(0.25f, 0.5f, 0.75f, 1.0f));
  for (const HostImage& level : cpuMipChain(flat, 0, true))
    for (uint32_t y = 0; y < level.height; ++y)
      for (uint32_t x = 0; x < level.width; ++x)
        ASSERT_EQ(level.at(x, y), glm::vec4(64 / 255.0f, 128 / 255.0f, 191 / 255.0f, 1.0f));
  const std::vector<HostImage> chain = cpuMipChain(flat, 0, false);
  ASSERT_EQ(chain.size(), 4u);  // 12x5, 6x2, 3x1, 1x1
  EXPECT_EQ(chain[3].width, 1u);
  EXPECT_EQ(chain[2].width, 3u);
}

}  // namespace
}  // namespace rectatlas::render::test
