// Ambient occlusion into the atlas (bake/): for each baked texel, the fraction of cosine-weighted
// hemisphere rays around its interpolated normal that reach maxDistance unoccluded. 1 = open,
// 0 = fully occluded. Occluders are any triangle mesh (the low mesh itself or a high mesh).
//
// Deterministic: the directions of texel t's sample s come from a counter-based hash of
// (seed, t, s), never from a per-thread generator, so the image is the same bytes at any thread
// count and any tile order. Parallel over tiles of the bake list (oneTBB).
#pragma once

#include <cstdint>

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
  // texel's rays. bench_bake measures each; the image is the same bytes for every choice.
  uint32_t packetSize = 8;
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

// The hash behind the sample directions: two uniform numbers in [0, 1) for (seed, texel, sample).
// Exposed for tests of its distribution.
void sampleUniforms(uint64_t seed, uint32_t texel, uint32_t sample, float& u1, float& u2);

}  // namespace rectatlas::bake
