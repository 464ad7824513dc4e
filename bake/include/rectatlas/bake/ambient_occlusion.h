// Ambient occlusion into the atlas (bake/): for each baked texel, the fraction of cosine-weighted
// hemisphere rays around its interpolated normal that reach maxDistance unoccluded. 1 = open,
// 0 = fully occluded. Occluders are any triangle mesh (the low mesh itself or a high mesh).
//
// Deterministic: the directions of texel t's sample s come from a counter-based hash of
// (seed, t, s), never from a per-thread generator, so the image is the same bytes at any thread
// count and any tile order. Parallel over tiles of the bake list (oneTBB).
#pragma once

#include <cstdint>

#include <glm/glm.hpp>

#include "rectatlas/bake/bake_image.h"
#include "rectatlas/bake/bake_stats.h"
#include "rectatlas/bake/ray_scene.h"
#include "rectatlas/bake/texel_samples.h"

namespace rectatlas::bake {

struct AoOptions {
  uint32_t samples = 64;        // rays per texel
  float maxDistance = 0;        // world units; <= 0: kDefaultDistanceFraction x the occluders' bounding-box diagonal
  uint64_t seed = 0;            // mixed into every texel's and sample's hash
  uint32_t tileTexels = 64;     // texels per parallel task
  // Rays per Embree call: 1 (rtcOccluded1) or a packet of 4, 8, 16 (rtcOccluded4/8/16) of one
  // texel's rays (they share the origin, so packets are coherent). The image is the same values for
  // every choice; 16 is the fastest in bench_bake (1.3-2x the rays per CPU second of single rays
  // on the bunny pair with AVX-512).
  uint32_t packetSize = 16;
  // A quarter of the diagonal: nearby geometry (creases, ears against a body) occludes, the far
  // side of the object does not darken everything facing it.
  static constexpr float kDefaultDistanceFraction = 0.25f;
};

// Returns a 1-channel image with AO at every texel: baked texels computed, the rest by
// finishTexels (copies, midpoints, dilation).
// \throw core::InvalidInput when samples is 0 or packetSize is not 1, 4, 8 or 16.
Image bakeAmbientOcclusion(const BakeAtlas& atlas, const TexelSamples& samples, const RayScene& occluders,
                           const AoOptions& options = {}, BakeStats* stats = nullptr,
                           const ProgressFn& progress = {});

// The pieces of a sample direction, exposed for tests and for bench_bake's raw loop, which traces
// exactly the bake's rays. Sample s of texel i goes along
//   cosineDirection(u1, u2, t, b, n) with sampleUniforms(seed, i, s, u1, u2), frameAround(n, t, b).
// The hash behind the sample directions: two uniform numbers in [0, 1) for (seed, texel, sample).
void sampleUniforms(uint64_t seed, uint32_t texel, uint32_t sample, float& u1, float& u2);
// Unit vectors t, b with (t, b, n) right-handed and orthonormal; depends on the unit n only.
void frameAround(const glm::vec3& n, glm::vec3& t, glm::vec3& b);
// Malley's method: the point (sqrt(u1) cos 2 pi u2, sqrt(u1) sin 2 pi u2) of the unit disk lifted to
// the hemisphere around n, which is cosine-distributed. Unit within float rounding (not
// renormalized: Embree takes any length, and the rays' t then differs from distance by < 1e-6).
glm::vec3 cosineDirection(float u1, float u2, const glm::vec3& t, const glm::vec3& b, const glm::vec3& n);
// cos and sin of 2 pi turn for turn = k / 2^24 in [0, 1) (the values sampleUniforms gives; other
// values are truncated to that grid), by quadrant and Taylor polynomials in integer-exact
// arguments: within 1e-7 of the exact values, the same bits on every platform (no libm call), and
// far cheaper than sinf + cosf.
void cosTurn(float turn, float& c, float& s);

}  // namespace rectatlas::bake
