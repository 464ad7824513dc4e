// The atlas as a picture (paper §5, packing): every patch rectangle in its own colour, hashed from
// its index (deterministic), its border (2^l level-0 texels thick at MIP level l, the level-l
// boundary texels) at half brightness, free texels black. What `rectatlas atlas --png` and
// `rectatlas bake` (DIR/atlas.png) draw.
#pragma once

#include <cstdint>
#include <vector>

#include "rectatlas/bake/bake_image.h"
#include "rectatlas/bake/texel_grid.h"

namespace rectatlas::bake {

// RGB image of width x height; patches in texel_grid.h convention (row 0 = image top).
Image patchImage(uint32_t width, uint32_t height, const std::vector<PatchRect>& patches, uint32_t border);

// patchImage of the atlas's patches with a border of 2^mipLevel texels.
Image patchImage(const BakeAtlas& atlas);

}  // namespace rectatlas::bake
