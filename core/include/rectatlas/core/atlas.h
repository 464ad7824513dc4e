// Paper §4-5: the atlas of a T-layout. result = computeAtlas(layout, AtlasOptions{}) chains
//   sizing (§4.1-4.4, sizing/sizing_problem.h, sizing/integer_sizes.h)
//   -> parametrization (§5, param/rectangle_map.h)
//   -> packing (§5, pack/max_rects.h)
// and gives every local vertex its texture coordinate in the atlas:
//   u = (x + 0.5 + s') / W, v = (y + 0.5 + t') / H
// with (x, y) the patch's lower-left texel, (s', t') its patch coordinates after the packer's
// rotation ((s, t) -> (n - t, s) for a +90 degree turn), so corners and sides sit on texel centres
// (Fig. 13) and v = 0 is the image's bottom row (OBJ convention).
//
// MIP level l (§5 last paragraph, DESIGN.md "MIP level l"): sizes are solved and the rectangles
// packed at level l (targets divided by 2^l), W_l x H_l = packing.width x packing.height, and the
// atlas is scaled back by 2^l: the level-0 image is width() x height() = (2^l W_l) x (2^l H_l)
// texels, patch p occupies the level-0 rectangle patchRect0(p) = 2^l times its level-l placement,
// (m+1) 2^l x (n+1) 2^l texels (before rotation). The normalised UVs above are the same at every
// level (u = (x + 0.5 + s') / W_l = (2^l (x + 0.5 + s')) / width()), so every patch corner and
// every integer patch coordinate sits on a level-l texel centre, i.e. on the centre of a 2^l x 2^l
// block of level-0 texels: in level-0 texel-centre units (texel (i, j) centred at (i, j)) a patch
// point (s', t') is at (2^l (x + 0.5 + s') - 0.5, 2^l (y + 0.5 + t') - 0.5) = texelUv0(vertex).
// Level l's texel (i, j) is the mean of level-0 texels 2^l i .. 2^l i + 2^l - 1 (same for j), the
// box-filter MIP chain, so cuts stay invisible down to level l. At l = 0 all of this is the
// identity: width() == packing.width, patchRect0(p) == patchRect(p).
//
// Statistics (METHOD-NOTES "Statistics", DESIGN.md), on the triangles of the parametrization in
// level-0 texel space (UV scaled by width() x height(); triangles of zero 3D area left out):
//   rho = ln(A_uv / A_3d) per triangle, R_p = exp(pct_p(rho) - median(rho)) (the paper's R10,
//   R90); r_p10 / r_p90 are the area ratios normalised by the totals instead (uvmetrics.py R_p10);
//   MIPS = s1/s2 + s2/s1 per triangle (mean and 90th percentile);
//   visible_cut_ratio = 3D length of interior arcs without a kept arc constraint / 3D length of
//   all interior arcs (the mesh boundary is not a cut);
//   utilization = texels of the patch rectangles / (W x H) (every texel centre of a rectangle is
//   covered by its patch, which maps onto the whole rectangle); packing_utilization the same over
//   the placed rectangles' bounding box.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "rectatlas/core/layout.h"
#include "rectatlas/core/pack/max_rects.h"
#include "rectatlas/core/param/rectangle_map.h"
#include "rectatlas/core/sizing/integer_sizes.h"
#include "rectatlas/core/sizing/patch_splitting.h"
#include "rectatlas/core/sizing/sizing_problem.h"

namespace rectatlas::core {

// The texel scale that fills the atlas (§5 packing; issue 4: "--atlas WxH fixes the size and
// scales the texel budget to fill it; --max-size bounds it").
//
// Three modes:
// - Scale: targets.texelsPerUnit > 0 and no fixed size: that scale, packed into the smallest
//   atlas of packing's shape (powers of two, aspect <= maxAspect, sides <= maxSize).
// - Budget (the default): targets.texels = N_T means "an atlas of at most N_T level-0 texels".
//   The target atlas is the largest of packing's shape with area <= N_T (powers of two: the
//   largest 2^a x 2^b, |a - b| <= log2 maxAspect, sides <= maxSize; wider first on ties).
// - Fixed: width x height > 0 (level 0, any integers, multiples of 2^l): exactly that atlas.
// Budget and fixed fill their target atlas: solve the sizes at a scale (first round
// sqrt(fillTarget * W H / area)), pack into the target (at level l: W / 2^l x H / 2^l), and, when
// the rectangles do not fit or cover less than goodEnough of it, re-solve at a new scale: the
// measured rectangles (m+1) x (n+1) scaled by r, (m r + 1)(n r + 1), are solved for a total of
// fillTarget x the atlas area and for their longest and shortest sides to fit the atlas' sides;
// the scale is bracketed between the largest one that fitted and the smallest one that did not
// (the geometric mean when the model leaves the bracket); after a failure and before any fit the
// goal is min(fillTarget, 0.96 x the failing coverage), then halfway between the two coverages. At most maxRounds solves; the fitting
// round of most patch texels wins. When none fits and no larger atlas is allowed (fixed, or a
// budget atlas already at maxSize), shrink further (up to maxRounds more rounds) and throw
// SolverError if still nothing fits (at once when even the minimum sizes, every half-arc 1
// texel, do not fit); budget otherwise packs the last round (the only one when the minimum
// sizes do not fit the budget) into the smallest larger atlas (counted: AtlasFillReport::fallback).
struct AtlasFillOptions {
  uint32_t width = 0, height = 0;  // level-0 atlas to fill (--atlas WxH); 0 x 0: budget mode
  uint32_t maxRounds = 5;          // solves at most (>= 1)
  double fillTarget = 0.97;        // patch texels aimed at, as a fraction of the atlas
  double goodEnough = 0.90;        // a fitting round covering this fraction stops the rounds
};

// Parametrization energy threshold (§5, --seam-threshold; the paper's Table 1 uses 50): after
// each parametrization, a rectangular patch whose energy exceeds `threshold` gets the arc
// constraints of its longest side (3D length) dropped (ArcDrop::Seam: a visible cut) and the
// sizes and maps are solved again, at most `rounds` times. The energy of a patch is the 3D-area-
// weighted mean over its triangles of the symmetric Dirichlet energy s1^2 + s2^2 + s1^-2 + s2^-2
// of its map after scaling it to the patch's own mean texel density (4 for a map that is an
// isometry up to scale; a flipped or degenerate triangle counts as +infinity). threshold <= 0:
// off.
struct SeamOptions {
  double threshold = 50;
  uint32_t rounds = 3;
};

struct AtlasOptions {
  sizing::TargetOptions targets;       // texel scale and MIP level (§4.1, §5)
  sizing::SplitOptions split;          // patch splitting into x2 cuts (§4.5)
  SeamOptions seams;                   // §5 energy threshold
  sizing::SizeOptions sizes;           // integer sizes and relaxations (§4.2-4.4)
  param::RectangleMapOptions param;    // texelsPerUnit is set from the sizing scale
  pack::PackOptions packing;           // §5; maxSize is a level-0 side
  AtlasFillOptions fill;
};

enum class AtlasFillMode : uint8_t { Scale = 0, Budget = 1, Fixed = 2 };
const char* toString(AtlasFillMode mode);

struct AtlasFillRound {
  double texelsPerUnit = 0;  // level 0
  uint64_t patchTexels = 0;  // sum of (m+1)(n+1) at level l
  bool packed = false;       // fitted the target atlas
  uint32_t seamRounds = 0;   // sizing solves of this round (1 + §5 seam rounds)
  double sizingSeconds = 0;  // those solves' seconds
};

struct AtlasFillReport {
  AtlasFillMode mode = AtlasFillMode::Budget;
  uint32_t rounds = 0;                       // sizing solves (1 in scale mode)
  uint32_t targetWidth = 0, targetHeight = 0;  // level-0 atlas aimed at (0 in scale mode)
  bool fallback = false;   // budget mode: no round fitted, packed into a larger atlas
  double seconds = 0;      // all rounds (sizing, parametrization, packing)
  double sizingSeconds = 0;  // all sizing solves of all rounds
  std::vector<AtlasFillRound> history;  // per round, in order
};

struct AtlasStatistics {
  uint32_t flipped = 0;  // triangles with signed UV area <= 0 (non-embeddable patches apart)
  uint32_t triangles = 0;
  double rMedian = 0;                // exp(median rho): texels^2 per unit^2
  double r10 = 0, r90 = 0;           // exp(pct(rho) - median(rho))
  double rp10 = 0, rp90 = 0;         // pct of (A_uv / sum A_uv) / (A_3d / sum A_3d)
  double mipsMean = 0, mipsP90 = 0;
  double visibleCutRatio = 0;
  double cutLength = 0, visibleCutLength = 0;  // 3D length of interior arcs / of visible ones
  uint32_t x2Cuts = 0;       // arcs whose x2 constraint (§4.3, from splitting) was kept
  double x2CutLength = 0;    // their 3D length
  uint32_t seamPatches = 0;  // patches above the §5 energy threshold in the final maps
  uint32_t seamArcs = 0;     // arc constraints made visible by the threshold
  double maxPatchEnergy = 0; // the largest finite patch energy (SeamOptions)
};

// A placed patch rectangle in texels (lower-left texel (x, y), y up: row y is image row
// height - 1 - y when row 0 is the top); w x h as placed, i.e. after the packer's rotation.
struct AtlasRect {
  uint32_t x = 0, y = 0, w = 0, h = 0;
  bool rotated = false;  // patch coordinates (s, t) -> (n - t, s), a +90 degree turn
};

struct AtlasResult {
  // Patch splitting (§4.5): the split layout, null when nothing was split. Its layout mesh is the
  // input's (same vertices and faces), its patches are the sub-patches: everything below (maps,
  // rects, packing, the problem's half-arcs) refers to layoutOf(input).patches, and so must every
  // consumer that reads patches, sides or arcs together with this atlas (bake/atlas_bake.h).
  std::shared_ptr<const LayoutResult> splitLayout;
  std::vector<sizing::X2Cut> x2Cuts;   // arcs of layoutOf(input)
  sizing::SplitReport split;
  const LayoutResult& layoutOf(const LayoutResult& input) const {
    return splitLayout ? *splitLayout : input;
  }
  sizing::SizingProblem problem;
  sizing::TargetReport targetReport;
  sizing::SizingResult sizes;
  param::RectangleMaps maps;
  std::vector<pack::RectSize> rects;  // per patch: (m+1) x (n+1)
  pack::PackResult packing;
  std::vector<Vec2d> uv;              // per local vertex of maps: atlas texture coordinates
  AtlasStatistics stats;
  AtlasFillReport fill;
  uint32_t mipLevel = 0;              // l: sizes solved and packed at level l (§5)
  double seconds = 0, packSeconds = 0;

  // Level-0 geometry (what a bake at full resolution uses; see the header comment).
  uint32_t levelScale() const { return 1u << mipLevel; }           // 2^l
  uint32_t width() const { return packing.width << mipLevel; }     // level-0 image width
  uint32_t height() const { return packing.height << mipLevel; }   // level-0 image height
  uint32_t levelWidth() const { return packing.width; }            // W_l
  uint32_t levelHeight() const { return packing.height; }          // H_l
  uint32_t patchCount() const { return static_cast<uint32_t>(rects.size()); }
  AtlasRect patchRect(uint32_t p) const;   // patch p at level l (its packing placement)
  AtlasRect patchRect0(uint32_t p) const;  // patch p at level 0: patchRect(p) times 2^l
  // Local vertex i (of maps) in level-0 texel-centre units: (u width() - 0.5, v height() - 0.5),
  // v = 0 at the bottom row.
  Vec2d texelUv0(uint32_t i) const {
    return {uv[i].x * width() - 0.5, uv[i].y * height() - 0.5};
  }

  // The first broken invariant: sizing (rectangle constraints, kept arc constraints with their
  // multiplier, every x2 cut carried by a multiplier-2 constraint), the
  // parametrization (UVs inside their rectangle, no flip), packing (inside, no overlap), a UV
  // outside its placed rectangle; "" when all hold.
  std::string validate() const;
};

// One cut of the atlas (issue 4 item 6): an interior arc of layoutOf(layout) with its type —
// visible (no kept arc constraint), invisible (kept, multiplier 1) or x2 (kept, multiplier 2,
// from patch splitting §4.5) — its 3D length, and per half-arc the segment it occupies in the
// atlas, in level-0 texel-centre coordinates (texel (i, j) centred at (i, j), y up as texelUv0).
enum class CutType : uint8_t { Visible = 0, Invisible = 1, X2 = 2 };
const char* toString(CutType type);

struct AtlasCutSegment {
  uint32_t patch = 0;
  Vec2d from, to;
};

struct AtlasCut {
  uint32_t arc = 0;
  CutType type = CutType::Visible;
  double length = 0;
  std::vector<AtlasCutSegment> segments;  // one per half-arc in a rectangular patch
};

std::vector<AtlasCut> atlasCuts(const LayoutResult& layout, const AtlasResult& atlas);

// The layout of the atlas (`rectatlas atlas --layout-json`): patches {rect [x, y, w, h] (level-0
// texels, y up), size [m, n], rotated, faces (layout-mesh faces)} and cuts {type "visible" |
// "invisible" | "x2", length, arc, segments [{patch, from, to}]}, plus the counts per type.
nlohmann::json atlasLayoutJson(const LayoutResult& layout, const AtlasResult& atlas);

// \pre layout.validate() is empty. \throw InvalidInput for scale options out of range (a fixed
// size of zero, above packing.maxSize, or not a multiple of 2^l; a fixed size together with
// targets.texelsPerUnit), SolverError when the rectangles cannot be placed: within
// packing.maxSize, or in the fixed atlas even at the minimum sizes (each half-arc 1 texel).
AtlasResult computeAtlas(const LayoutResult& layout, const AtlasOptions& options = {});

// The report's atlas part: flipped, overlap_texels (level-0 texels claimed by two patch
// rectangles), atlas {width, height (level 0), mip_level, level_width, level_height (the packing
// at level l), utilization, packing_utilization, pack_variant (pack/max_rects.h: 0 the default
// placement, else the variant that packed, a fallback)},
// R10, R90, R_median, r_p10, r_p90, mips_mean, mips_p90, visible_cut_ratio, splits, x2_cuts,
// x2_cut_length, split {...}, seams {threshold, patches, arcs, max_energy}, patches by map kind,
// solver {status, relaxed_arcs, seconds}, seconds per stage, atlas.fill {mode, rounds,
// target_width, target_height, fallback, seconds}.
nlohmann::json atlasReportJson(const AtlasResult& atlas);

}  // namespace rectatlas::core
