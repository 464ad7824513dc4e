// Texture transfer (bake/, issue 5 item 5; paper §6.1 "Texture Reduction", Fig. 21): resamples
// the base-colour texture of an existing textured mesh OLD into the atlas, so that a mesh whose UV
// layout wastes texture space (Fig. 21: 64.3% of the old texture under a triangle) gets the same
// colours in the new atlas (97.9%).
//
// Correspondence: from each baked texel's surface point p, rays along the interpolated normal n,
// forward and backward, each up to the cage distance; the nearer hit on OLD (forward on ties) is
// the point whose colour the texel takes, exactly as the normal bake finds the high mesh
// (normal_map.h). Rays, not the closest point, because (1) a texel then reads the same OLD point
// that its normal-map texel reads, so colour and relief stay registered; (2) on convex parts the
// closest point of a coarser OLD piles many texels onto one edge or vertex, while the normal
// projection spreads them as the surfaces do. Only when both rays miss (OLD further away than the
// cage, or a hole in OLD) the texel falls back to the closest point of OLD (rtcPointQuery, no
// distance limit); every such fallback is counted in misses.
//
// Lookup: OLD's texture coordinates interpolated with the hit's barycentrics are OBJ vt (v = 0 at
// the image's bottom row), sampled bilinearly at texel coordinates (u W - 0.5, (1 - v) H - 0.5)
// with wrap mode repeat as OBJ viewers do (clamp to edge when the MTL says map_Kd -clamp on). The
// stored values are interpolated as they are (sRGB-encoded bytes stay encoded), as a GPU filters a
// UNORM texture. Then finishTexels makes the result seam-consistent and fully defined.
#pragma once

#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "rectatlas/bake/bake_image.h"
#include "rectatlas/bake/bake_stats.h"
#include "rectatlas/bake/ray_scene.h"
#include "rectatlas/bake/texel_samples.h"

namespace rectatlas::bake {

// The mesh whose texture is transferred.
struct TexturedMesh {
  TriangleMesh mesh;                     // positions and triangles (polygons fanned from corner 0)
  std::vector<glm::vec2> cornerTexcoords;  // 3 per triangle, OBJ convention (v = 0 at the bottom)
  Image texture;                         // base colour, row 0 = top row of the file
  bool clamp = false;                    // clamp texture coordinates to [0, 1] instead of repeating
  std::string texturePath;               // where the texture came from (messages, report)
};

// Reads OLD from an OBJ with texture coordinates: its mtllib's map_Kd (paths relative to the OBJ's
// and the MTL's folders) or, when texturePath is not empty, that image instead. All faces must use
// one base-colour texture.
// \throw core::InvalidInput naming the OBJ when it has no vt, no mtllib / no map_Kd (and no
//        texturePath is given), or its materials use more than one map_Kd.
// \throw core::IoError naming the file when the OBJ, the MTL or the texture cannot be read.
TexturedMesh readTexturedObj(const std::string& objPath, const std::string& texturePath = "");

struct TransferOptions {
  float cageDistance = 0;    // world units each way; <= 0: kDefaultCageFraction x OLD's diagonal
  uint32_t tileTexels = 64;  // texels per parallel task
  // The normal bake's default (normal_map.h): a remesh follows its original closer than that.
  static constexpr float kDefaultCageFraction = 0.02f;
};

struct TransferResult {
  Image image;               // OLD's channel count, every texel defined
  double oldOccupancy = 0;   // fraction of OLD's texels whose centre lies under a triangle of OLD
  double newOccupancy = 0;   // fraction of the atlas's texels on a triangle (TexelSamples::covered)
  BakeStats stats;           // texels, rays (2 per texel), misses (closest-point fallbacks), seconds
};

// \pre atlas.validate() is empty, samples = computeTexelSamples(atlas).
// \throw core::InvalidInput when OLD has no triangle, its arrays disagree or its texture is empty.
TransferResult transferTexture(const BakeAtlas& atlas, const TexelSamples& samples, const TexturedMesh& old,
                               const TransferOptions& options = {}, const ProgressFn& progress = {});

// Bilinear lookup of image at OBJ texture coordinate uv (v = 0 at the bottom row), repeat or
// clamp-to-edge wrapping; writes image.channels values.
void sampleBilinear(const Image& image, glm::dvec2 uv, bool clamp, float* out);

// Fraction of the width x height texels whose centre ((i + 0.5) / W, 1 - (j + 0.5) / H) lies in
// some triangle of corner texture coordinates (3 per triangle, OBJ convention), boundary included
// (1e-4 texel slack), with texture coordinates outside [0, 1] wrapping (repeat) or, when clamp,
// ignored beyond the image. Cost: the texels of each triangle's bounding box, at most 64 tiles of
// the image per triangle.
double textureOccupancy(const std::vector<glm::vec2>& cornerTexcoords, uint32_t width, uint32_t height,
                        bool clamp = false);

}  // namespace rectatlas::bake
