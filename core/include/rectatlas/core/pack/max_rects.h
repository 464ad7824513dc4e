// Paper §5, packing: the maximal-rectangles algorithm (Jylänki 2010, "A thousand ways to pack the
// bin"), best-short-side-fit, 90-degree rotation allowed. Our own implementation.
//
// Each patch of parametric size m x n occupies (m+1) x (n+1) texels (its corners and sides sit on
// texel centres, Fig. 13), so the caller passes those texel sizes and no gap is needed.
// Rectangles are placed in a fixed order (longer side descending, then shorter side, then index)
// into the free rectangle that leaves the shortest leftover side; free space is kept as the list
// of maximal free rectangles. Only the free rectangles a placement intersects are split, and only
// the new pieces are tested for containment (an old free rectangle cannot lie inside a piece of
// another one), so a placement costs O(free rectangles). Deterministic.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace rectatlas::core::pack {

struct RectSize {
  uint32_t w = 0, h = 0;  // texels, >= 1
};

struct Placement {
  uint32_t x = 0, y = 0;  // texel of the lower-left corner (y grows upwards: OBJ v)
  bool rotated = false;   // placed as h x w (rotated by +90 degrees)
};

struct PackOptions {
  bool allowRotation = true;    // 90-degree rotations (texel grids map onto themselves)
  bool powerOfTwo = true;       // atlas width and height powers of two (§5 default)
  uint32_t maxSize = 16384;     // largest atlas side (texels)
  uint32_t maxAspect = 2;       // width / height (or inverse) at most this, powers of two mode
};

struct PackResult {
  bool packed = false;          // every rectangle found a place
  uint32_t width = 0, height = 0;   // the atlas
  uint32_t usedWidth = 0, usedHeight = 0;  // bounding box of the placed rectangles
  std::vector<Placement> placements;  // per input rectangle
  uint64_t rectTexels = 0;      // sum of rectangle areas
  double packingUtilization() const {
    return usedWidth && usedHeight ? double(rectTexels) / (double(usedWidth) * usedHeight) : 0.0;
  }
  double utilization() const {
    return width && height ? double(rectTexels) / (double(width) * height) : 0.0;
  }
};

// Packs into exactly width x height; packed = false when some rectangle does not fit.
PackResult packInto(const std::vector<RectSize>& rects, uint32_t width, uint32_t height,
                    const PackOptions& options = {});

// Packs into the smallest atlas of the options' shape (powers of two with bounded aspect, or
// square-ish otherwise) that holds every rectangle, trying sizes by increasing area.
// packed = false when even maxSize x maxSize does not hold them.
PackResult packAuto(const std::vector<RectSize>& rects, const PackOptions& options = {});

// "" or the first broken invariant: a placement outside the atlas, or two that overlap.
std::string validate(const std::vector<RectSize>& rects, const PackResult& result);

}  // namespace rectatlas::core::pack
