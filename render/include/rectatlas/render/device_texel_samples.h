// Texel sample points found on the device (issue 6, item 6): the atlas of a bake (bake/texel_grid.h)
// rasterized in UV space into the texel G-buffer (texel_gbuffer.h) and turned into
// bake::TexelSamples, so that every bake (AO, normals, transfer, analytic) can run on sample points
// from Vulkan instead of bake/'s CPU point location (bake/texel_samples.h). Same contract as
// computeTexelSamples: texel centres on the patch grid, boundary included (DESIGN.md "Texels sit on
// the patch grid"; paper §5, Fig. 13), each texel only from triangles of the patch whose rectangle
// holds it, then the same cut relations (bake::markTexelRelations).
//
// Lives in its own library (rectatlas_render_bake) so that render/ itself keeps to core + Vulkan
// and bake/ knows no Vulkan.
#pragma once

#include <cstdint>
#include <vector>

#include "rectatlas/bake/texel_grid.h"
#include "rectatlas/bake/texel_samples.h"
#include "rectatlas/render/context.h"
#include "rectatlas/render/texel_gbuffer.h"

namespace rectatlas::render {

struct DeviceSamplesStats {
  double seconds = 0;        // the whole call: vertex lists, rasterization, read-back, conversion
  double rasterSeconds = 0;  // rasterizeTexels alone (upload, draw, read-back), summed over tiles
  uint32_t tiles = 0;        // G-buffer tiles of at most kTexelTile x kTexelTile texels
  uint32_t triangles = 0;    // triangles drawn (patch set, non-zero area in UV)
  // Texels a triangle reached outside its own patch's rectangle (UV slack up to 1e-3 texel that
  // validate() allows): dropped, as computeTexelSamples never looks there.
  uint32_t outsidePatch = 0;
  bool boundaryTexels = true;  // false: device without fillModeNonSolid, chart-edge texels missing
};

inline constexpr uint32_t kTexelTile = 1024;

// The bake atlas's triangles with a patch and non-zero UV area (computeTexelSamples skips the
// others), corners in the texel G-buffer's convention for the tile of tileWidth x tileHeight
// texels whose top-left texel is (x0, y0): uv = (uv_texel - (x0, y0) + 0.5) / (tileWidth,
// tileHeight). Only triangles whose UV box meets the tile (one texel of slack); triangleOf[k] is
// the atlas triangle of triangle k of the result. Normals are the corner normals (interpolated on
// the device), tangents zero (bakes take theirs from bake/tangent_frames.h).
std::vector<TexelVertex> bakeTexelVertices(const bake::BakeAtlas& atlas, uint32_t x0, uint32_t y0,
                                           uint32_t tileWidth, uint32_t tileHeight,
                                           std::vector<uint32_t>& triangleOf);

// computeTexelSamples on the device. Positions are the device's float interpolation, normals its
// interpolated corner normals normalized on the host (the first corner's where that is zero).
// \pre atlas.validate() is empty.
bake::TexelSamples deviceTexelSamples(Context& context, const TexelRasterizer& rasterizer,
                                      const bake::BakeAtlas& atlas, DeviceSamplesStats* stats = nullptr);

}  // namespace rectatlas::render
