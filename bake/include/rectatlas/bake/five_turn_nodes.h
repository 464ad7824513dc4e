// Relation at nodes of five quarter turns (atlas_bake.h "Corners and T-nodes": such nodes get no
// corner-square relation; paper §4.3 invisible cuts, §5 MIP levels), for bakes at MIP level l >= 1:
// one patch corner C and two straight sides S1, S2 around an interior node V whose three arcs are
// x1 cuts.
//
// The texel frames: S1's covers its own half plane, S2's inside quadrant beside S1/S2 (cut S1/S2's
// end unit, offset delta_3) and C's corner quadrant (cut S1/C's end unit, delta_1); S2's likewise
// with delta_2; C's its quadrant, S1's and S2's quadrants beside C (delta_1, delta_2) and its corner
// square X (no partner, dilated without this relation). Five true quadrants, four per frame: S1's
// frame lacks S2's quadrant beside C and S2's lacks S1's. A lookup on S1/S2 within half a level-j
// texel of V (j <= l - 1: the four level-j texels around V are the nested corner blocks of the
// quadrants; j = l: V's own texel, all four P x P units) reads on S1's side
//   in_S1(beside C) + in_C + delta_1 + [terms shared with S2's side, paired by cut S1/S2]
// and on S2's side in_S2(beside C) + in_C + delta_2 + [the same]. So the sides agree at every level
// iff, leaf by leaf of the P x P end units (leaf = distance along the arc from V, layer),
//   delta_2 - delta_1 = in_S1(beside C) - in_S2(beside C).                                  (1)
// At V itself all three cuts meet: C's frame reads in_C + in_S1 + delta_1 + in_S2 + delta_2 + X,
// so X can make C's side equal S1's (X = in_S1(beside S2) + in_S2(beside S1) + delta_3 - in_S2
// (beside C) - delta_2, (2)) or S2's, and both only where (1) holds.
// e = (in_S1 - in_S2) - (t_2 - t_1), with t_1, t_2 the pads' continued-point offsets (finishTexels),
// is first order (the two frames' missing quadrants): up to 0.22 (56 codes) on t2q_bunny_hr_33k's
// node 19034, 0.095 on qf_bunny_5k's node 4137 (l = 2). (1) exactly moves e / 2 onto the end units
// of S1/C and S2/C, a bias on both sides of those cuts near V (qf_bunny_5k's cut C/S2 then failed
// verify); leaving it keeps the jump e on S1/S2 (t2q_bunny_hr_33k failed verify).
//
// The choice (least squares over the lookups): the free values delta_1, delta_2 (each one
// pointwise pad field: cuts S1/C and S2/C stay continuous along their end units) and X, leaf by
// leaf, minimize over bilinear lookups of the float box-filter chain, levels 0 .. l, at points
// on each of the three cuts' seam edges at V every quarter level-j texel from V up to two level-j
// texels (within the edge), the sum of
//   w (lookup_A - lookup_B)^2 + (bias_A)^2 + (bias_B)^2
// (bias: a side's lookup moved by its pads' change from t_1, t_2), w = kFiveTurnJumpWeight = 4,
// measured (verify --no-images, x1 band p99 margins against the interior p99 + 1/255):
// t2q_bunny_hr_33k chart 508 beside 908 and qf_bunny_5k (bake --mip-level 2 --texels 262144) charts
// 33/34 at node 4137: w = 1/2: 508 fails (0.0115 > 0.0101); w = 2: margins 0.00016 / 0.0029;
// w = 4: 0.0014 / 0.0012; w = 8: 0.0014 / qf fails (L1 0.0184 > 0.0171). A jump is seen as an
// edge, a bias of the same size is not: the jump counts more than its half-per-side share (1/2).
// plus a ridge 1e-3 (X - (2))^2 (lookups read only block sums of X's far leaves) and 1e-6 on the
// pads. The solution is linear in the image: findFiveTurnNodes computes the operator once per
// node (from the texels, channel-independent) and applyFiveTurnNodes applies it to the floats.
// The nodes come from the layout (bakeAtlasOf lists them, atlas.json keeps them).
// Stored codes (enforceFiveTurnCodes, called by quantize after enforcePadCodes): the pads' codes
// keep the pad relation by enforcePadCodes (integer offsets nearest the fitted ones, block sums
// multiples of 4^j); X's codes are then the same least squares for X alone on the stored codes of
// every other texel, rounded: the fit holds on what is stored, X within half a code of its optimum.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "rectatlas/bake/bake_image.h"
#include "rectatlas/bake/texel_grid.h"
#include "rectatlas/bake/texel_samples.h"

namespace rectatlas::bake {

inline constexpr double kFiveTurnJumpWeight = 4.0;

struct FiveTurnNode {
  uint32_t vertex = 0;  // V (the seam check's welded vertex id)
  int32_t cut = -1;     // the cut S1/S2 (index into atlas.cuts)
};
struct FiveTurnReport {
  std::vector<FiveTurnNode> nodes;  // nodes given the relation, by vertex
  uint32_t skipped = 0;   // listed (or of that shape) but not found, or an end unit or the corner
                          // square missing (left as before, counted)
  uint32_t unlisted = 0;  // found from the texels alone: the atlas lists none (findFiveTurnNodes)
};

// Every such node of atlas (mipLevel >= 1; none at l = 0) with its operators; samples: the texel
// locations and pads (markTexelRelations calls it and keeps the result in samples.fiveTurn). The
// nodes are the atlas's (atlas.fiveTurnSites: bakeAtlasOf, atlas.json "five_turn_nodes"), each
// located at the vertex where the seam edges of its three cuts meet and checked against the texels
// (the corner patch covers P x P of the 2P x 2P cells around V, the straight sides 2 P^2); skipped
// counts the listed ones not found or that disagree, and those whose end units or corner square
// are missing. An atlas that lists none (fiveTurnListed false: an older atlas.json) falls back to
// the texel shape alone at every vertex of three x1 cuts (counted in unlisted).
std::vector<FiveTurnRelation> findFiveTurnNodes(const BakeAtlas& atlas, const TexelSamples& samples,
                                                uint32_t* skipped = nullptr, uint32_t* unlisted = nullptr);

// Sets the pads of the two end units and X at every node of samples.fiveTurn, every channel, from
// the image's own values (after finishTexels: the pads at their offsets t_1, t_2, or copies).
FiveTurnReport applyFiveTurnNodes(const BakeAtlas& atlas, const TexelSamples& samples, Image& image);

// On codes quantized from image (after enforcePadCodes): X's codes from the stored codes, per node
// and channel where the float image holds the fit (X within 1e-4 of it); codes clamped to
// 0 .. maxCode. Returns the number of codes changed.
uint32_t enforceFiveTurnCodes(const TexelSamples& samples, const Image& image, uint32_t maxCode, std::vector<uint16_t>& codes);

}  // namespace rectatlas::bake
