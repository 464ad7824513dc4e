// High-to-low normal maps (bake/): from each baked texel of the low mesh, rays along the
// interpolated low normal, forward and backward, each up to the cage distance; the nearer hit on
// the high mesh (forward on ties) gives the high mesh's interpolated vertex normal there. Written
// in the tangent frames of tangent_frames.h (default) or in object space, encoded 0.5 n + 0.5.
// A texel with no hit within the cage is a miss: it keeps the low normal ((0.5, 0.5, 1) in tangent
// space) and is counted in BakeStats::misses.
//
// Cuts. The two sides of a cut are written in different tangent frames (a patch's u axis may run
// along its neighbour's v; the packer turns patches), so what the copies of one 3D point share is
// the high normal in OBJECT space: the bake makes the object-space normals seam-consistent
// (finishTexels), then writes every texel on a triangle in its own frame. A padding copy (no
// triangle, MIP level l >= 1) takes its source's tangent value turned from the source's frame into
// its own (dilated from its patch) about the normal, keeping the normal component: continuous
// across the cut where the box filter mixes inside and padding texels, and a flat map stays
// exactly flat. The remaining texels are dilated in tangent space within their patch.
#pragma once

#include "rectatlas/bake/bake_image.h"
#include "rectatlas/bake/bake_stats.h"
#include "rectatlas/bake/ray_scene.h"
#include "rectatlas/bake/texel_samples.h"

namespace rectatlas::bake {

enum class NormalSpace : uint8_t { kTangent, kObject };

struct NormalMapOptions {
  float cageDistance = 0;     // world units each way; <= 0: kDefaultCageFraction x the high mesh's diagonal
  NormalSpace space = NormalSpace::kTangent;
  uint32_t tileTexels = 64;   // texels per parallel task
  // 2% of the diagonal: a retopology follows its high mesh far closer than that, and a larger
  // cage starts to reach the opposite side of thin parts.
  static constexpr float kDefaultCageFraction = 0.02f;
};

// Returns a 3-channel image of encoded normals at every texel (finishTexels for the rest).
Image bakeNormalMap(const BakeAtlas& atlas, const TexelSamples& samples, const RayScene& high,
                    const NormalMapOptions& options = {}, BakeStats* stats = nullptr,
                    const ProgressFn& progress = {});

}  // namespace rectatlas::bake
