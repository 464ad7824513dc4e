// Ambient occlusion by cosine-weighted hemisphere rays (ambient_occlusion.h). With cosine-weighted
// directions the estimator of the cosine-weighted visibility integral is simply the fraction of
// unoccluded rays; its standard deviation is sqrt(A (1 - A) / N), at most sqrt(0.25 / N).
#include "rectatlas/bake/ambient_occlusion.h"

#include <cmath>
#include <numbers>
#include <string>

#include "parallel_texels.h"
#include "rectatlas/bake/five_turn_nodes.h"
#include "rectatlas/core/errors.h"

namespace rectatlas::bake {

namespace {

// A 64-bit finalizer (multiply-xorshift, constants of the SplitMix64 generator): every input bit
// affects every output bit, so consecutive counters give independent-looking outputs.
uint64_t mix64(uint64_t z) {
  z += 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

}  // namespace

void frameAround(const glm::vec3& n, glm::vec3& t, glm::vec3& b) {
  const glm::vec3 a = std::abs(n.z) < 0.9f ? glm::vec3(0, 0, 1) : glm::vec3(1, 0, 0);
  t = glm::normalize(glm::cross(a, n));
  b = glm::cross(n, t);
}

namespace {

// u1, u2 of sample `sample` of `texel`, from the seed already mixed once.
inline void sampleUniformsInline(uint64_t mixedSeed, uint32_t texel, uint32_t sample, float& u1, float& u2) {
  const uint64_t h = mix64(mixedSeed ^ ((uint64_t(texel) << 32) | sample));
  constexpr float kScale = 1.0f / 16777216.0f;  // 24 bits: every value exact in float, < 1
  u1 = float(h >> 40) * kScale;
  u2 = float((h >> 8) & 0xffffffu) * kScale;
}

// Inline versions for the bake's inner loop (the public functions below call them).
inline void cosTurnInline(float turn, float& c, float& s) {
  // turn = q / 4 + f / 4: theta = f pi / 2 in [-pi/4, pi/4], where the
  // Taylor series to theta^9 (sin) and theta^8 (cos) err by < 2e-9 and 3e-8, below float rounding.
  // In integers (turn = k / 2^24 exactly for the hash's values), so no libm rounding call: q the
  // nearest quarter (ties up), f = 4 turn - q in [-1/2, 1/2), both exact.
  const int64_t k = int64_t(turn * 16777216.0f);
  const int64_t q = (k + (1 << 21)) >> 22;
  const float f = float(k - (q << 22)) * (1.0f / 4194304.0f);
  const float th = f * (std::numbers::pi_v<float> / 2), t2 = th * th;
  const float sn = th * (1.0f + t2 * (-1.0f / 6 + t2 * (1.0f / 120 + t2 * (-1.0f / 5040 + t2 * (1.0f / 362880)))));
  const float cs = 1.0f + t2 * (-0.5f + t2 * (1.0f / 24 + t2 * (-1.0f / 720 + t2 * (1.0f / 40320))));
  switch (int(q) & 3) {
    case 0: c = cs, s = sn; break;
    case 1: c = -sn, s = cs; break;
    case 2: c = -cs, s = -sn; break;
    default: c = sn, s = -cs; break;
  }
}

inline glm::vec3 cosineDirectionInline(float u1, float u2, const glm::vec3& t, const glm::vec3& b,
                                       const glm::vec3& n) {
  float c, s;
  cosTurnInline(u2, c, s);
  const float r = std::sqrt(u1);
  return t * (r * c) + b * (r * s) + n * std::sqrt(1.0f - u1);
}

}  // namespace

void sampleUniforms(uint64_t seed, uint32_t texel, uint32_t sample, float& u1, float& u2) {
  sampleUniformsInline(mix64(seed), texel, sample, u1, u2);
}

void cosTurn(float turn, float& c, float& s) { cosTurnInline(turn, c, s); }

glm::vec3 cosineDirection(float u1, float u2, const glm::vec3& t, const glm::vec3& b, const glm::vec3& n) {
  return cosineDirectionInline(u1, u2, t, b, n);
}

Image bakeAmbientOcclusion(const BakeAtlas& atlas, const TexelSamples& s, const RayScene& occluders,
                           const AoOptions& options, BakeStats* statsOut, const ProgressFn& progress) {
  if (options.samples == 0) throw core::InvalidInput("ambient occlusion: samples must be at least 1");
  if (options.packetSize != 1 && options.packetSize != 4 && options.packetSize != 8 && options.packetSize != 16)
    throw core::InvalidInput("ambient occlusion: packet size " + std::to_string(options.packetSize) +
                             " is not 1, 4, 8 or 16");
  const float maxDistance = options.maxDistance > 0
                                ? options.maxDistance
                                : AoOptions::kDefaultDistanceFraction * occluders.boundsDiagonal();
  const float sceneMaxAbs = occluders.maxAbsCoordinate();
  const uint64_t mixedSeed = mix64(options.seed);
  Image image(s.width, s.height, 1);
  BakeStats stats;
  detail::forEachTexel(s.bakeList, options.tileTexels, progress, stats,
                       [&](uint32_t texel, detail::TileCounters& counters) {
    const glm::vec3 p = s.position[texel];
    const glm::vec3 n = s.normal[texel];
    // Origin: off the triangle along its geometric normal (on the shading normal's side).
    const auto& tri = atlas.triangles[s.triangle[texel]];
    glm::vec3 ng = glm::cross(atlas.positions[tri[1]] - atlas.positions[tri[0]],
                              atlas.positions[tri[2]] - atlas.positions[tri[0]]);
    const float ngLen = glm::length(ng);
    ng = ngLen > 0 ? ng / ngLen : n;
    if (glm::dot(ng, n) < 0) ng = -ng;
    const float offset = selfIntersectionOffset(p, sceneMaxAbs);
    const glm::vec3 origin = p + ng * offset;
    glm::vec3 t, b;
    frameAround(n, t, b);
    const auto direction = [&](uint32_t sample) {
      float u1, u2;
      sampleUniformsInline(mixedSeed, texel, sample, u1, u2);
      return cosineDirectionInline(u1, u2, t, b, n);
    };
    uint32_t open = 0;
    if (options.packetSize == 1) {
      for (uint32_t k = 0; k < options.samples; ++k) {
        const glm::vec3 d = direction(k);
        if (glm::dot(d, ng) <= 0) continue;  // into the surface: occluded by it
        ++counters.rays;
        if (!occluders.occluded(origin, d, offset, maxDistance)) ++open;
      }
    } else {
      // The texel's rays above its triangle, packed densely (rejected directions take no lane).
      // The count of open rays does not depend on how they are grouped.
      constexpr uint32_t kMax = RayScene::kMaxPacket;
      const uint32_t size = options.packetSize;
      glm::vec3 origins[kMax], dirs[kMax];
      int valid[kMax];
      bool hit[kMax];
      for (uint32_t q = 0; q < kMax; ++q) origins[q] = origin;
      uint32_t filled = 0;
      const auto flush = [&] {
        for (uint32_t q = 0; q < size; ++q) valid[q] = q < filled;
        occluders.occludedPacket(size, origins, dirs, valid, offset, maxDistance, hit);
        for (uint32_t q = 0; q < filled; ++q) open += uint32_t(!hit[q]);
        counters.rays += filled;
        filled = 0;
      };
      for (uint32_t k = 0; k < options.samples; ++k) {
        const glm::vec3 d = direction(k);
        if (glm::dot(d, ng) <= 0) continue;
        dirs[filled++] = d;
        if (filled == size) flush();
      }
      if (filled > 0) flush();
    }
    image.texel(texel)[0] = float(open) / float(options.samples);
  });
  finishTexels(atlas, s, image);
  // Nodes of five quarter turns (five_turn_nodes.h): the pads are copies here (t = 0), the fit the same.
  applyFiveTurnNodes(atlas, s, image);
  if (statsOut) *statsOut += stats;
  return image;
}

}  // namespace rectatlas::bake
