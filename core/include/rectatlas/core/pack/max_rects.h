// Paper §5, packing: the maximal-rectangles algorithm (Jylänki 2010, "A thousand ways to pack the
// bin"), best-short-side-fit, 90-degree rotation allowed. Our own implementation.
//
// Each patch of parametric size m x n occupies (m+1) x (n+1) texels (its corners and sides sit on
// texel centres, Fig. 13), so the caller passes those texel sizes and no gap is needed.
// Rectangles are placed in a fixed order (longer side descending, then shorter side, then index)
// into the free rectangle that leaves the shortest leftover side, then the shortest longer
// leftover, then the lowest, then the leftmost position, unrotated first (so the result does not
// depend on the order of the free list: the textbook algorithm with this tie-break gives the same
// placements, tests/atlas/test_pack.cpp). Free space is kept as the list of maximal free
// rectangles, stored as arrays so the per-placement scans (scores, positions, which free
// rectangles the placement intersects or touches) are branch-free loops the compiler vectorises.
// Only the free rectangles a placement intersects are split; a new piece is tested for
// containment only against the free rectangles touching the placement (any that contains it must
// touch it) and the other pieces (an old free rectangle cannot lie inside a piece of another one);
// free rectangles smaller than every rectangle still to place are dropped (they, and anything
// inside them, can never be chosen). A placement costs O(free rectangles). Deterministic.
// bench_atlas: 1,000 rectangles of 2..41 texels in 0.6 ms against 3.8-8 ms for the previous
// version (the same process, a loaded machine), same atlas utilization.
//
// Variants (ours, for few large rectangles: coarse layouts). Jylänki's heuristics and sort orders
// each fail on some sets the others pack. When the default placement above does not fit and there
// are at most PackOptions::variantLimit rectangles, packInto retries with the other orders
// (area, shorter side, perimeter, width, height descending; ties by the longer side, then index)
// crossed with the other rules for choosing the free rectangle (best long side fit, best area fit,
// bottom-left, contact point; ties by the lowest, then the leftmost position, unrotated first):
// variant v is order v / 5 with rule v % 5 (the default order with the other rules first), tried
// in that fixed order, and keeps the first that packs (PackResult::variant counts which: a fallback). A textbook max-rects (every free
// rectangle scored, O(F^2) pruning), so O(n^2) per variant and 30 variants at most. On
// spot_quadrangulated's 14 rectangles of the shrunk merge cap (fenced_regions.h) at 86% of
// 512 x 512 the default fails and 17 of the other 29 pack (test_pack).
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
  uint32_t maxSize = 16384;     // largest atlas side (texels); packAuto caps it at 32768
  uint32_t maxAspect = 2;       // width / height (or inverse) at most this, powers of two mode
  uint32_t variantLimit = 0;    // up to this many rectangles a failing packInto tries the
                                // variants (header comment; 256 is cheap); 0 (default for now,
                                // the whole suite has not run with it): the default only
};

// The (sort order, choice rule) pairs packInto tries, variant 0 the default one.
constexpr uint32_t kPackVariants = 30;

struct PackResult {
  bool packed = false;          // every rectangle found a place
  uint32_t width = 0, height = 0;   // the atlas
  uint32_t usedWidth = 0, usedHeight = 0;  // bounding box of the placed rectangles
  std::vector<Placement> placements;  // per input rectangle
  uint64_t rectTexels = 0;      // sum of rectangle areas
  uint32_t variant = 0;         // the variant that packed (0: the default; header comment)
  double packingUtilization() const {
    return usedWidth && usedHeight ? double(rectTexels) / (double(usedWidth) * usedHeight) : 0.0;
  }
  double utilization() const {
    return width && height ? double(rectTexels) / (double(width) * height) : 0.0;
  }
};

// The order rectangles are placed in: longer side descending, then shorter side, then index.
// Exposed so that reference packers (tests, benchmarks) place in the same order.
std::vector<uint32_t> placementOrder(const std::vector<RectSize>& rects);

// The placement order of sort order `sort` (0..5: the variants' orders, 0 = placementOrder).
std::vector<uint32_t> variantOrder(const std::vector<RectSize>& rects, uint32_t sort);

// Variant `variant` (< kPackVariants: order variant / 5, rule variant % 5) of the textbook
// max-rects into exactly width x height; variant 0 places as the default (test_pack compares).
// \throw InvalidInput as packInto.
PackResult packVariant(const std::vector<RectSize>& rects, uint32_t width, uint32_t height,
                       const PackOptions& options, uint32_t variant);

// Packs into exactly width x height (the default placement, then the variants when it fails and
// there are at most options.variantLimit rectangles); packed = false when some rectangle does
// not fit.
// \throw InvalidInput when a side exceeds 32768 (the placement key packs coordinates in 15 bits).
PackResult packInto(const std::vector<RectSize>& rects, uint32_t width, uint32_t height,
                    const PackOptions& options = {});

// Packs into the smallest atlas of the options' shape (powers of two with bounded aspect, or
// square-ish otherwise) that holds every rectangle, trying sizes by increasing area.
// packed = false when even maxSize x maxSize does not hold them.
PackResult packAuto(const std::vector<RectSize>& rects, const PackOptions& options = {});

// "" or the first broken invariant: a placement outside the atlas, or two that overlap.
std::string validate(const std::vector<RectSize>& rects, const PackResult& result);

}  // namespace rectatlas::core::pack
