// The texture-space seam check (DESIGN.md "Verification of seam invisibility", item 1; paper §4.3
// and Fig. 13): on the STORED 8-bit texels of a baked map, every UV seam edge of the atlas (a 3D
// edge whose two triangles have different UVs) is sampled on both of its sides at 8 points per
// level-0 texel along it, with the bilinear arithmetic of a GPU, at MIP levels 0..l; the difference
// of the two lookups is what a renderer shows as a seam.
//
// What is assumed, and why:
// - Bilinear lookup as Vulkan specifies it for CLAMP_TO_EDGE with normalized coordinates:
//   x = u_n * size - 0.5, i = floor(x), a = x - i, texels i and i + 1 clamped to the edge (same in
//   y), with the fractions a rounded to subTexelBits bits (Vulkan's subTexelPrecisionBits; 8 on
//   lavapipe and on most GPUs; 0 keeps them exact), to nearest with ties to even: the IEEE
//   default of a float-to-fixed conversion (llvmpipe's cvtps2dq), and the one rounding under
//   which mirrored fractions f and 1 - f (the two sides of a cut run in opposite directions)
//   always get weights that sum to one. The sum is evaluated in double on the codes.
// - UVs of the atlas are texel-centre units (texel_grid.h): u_n = (u + 0.5) / width at level 0,
//   v likewise with v = 0 at the top row.
// - MIP level k + 1 is the 2 x 2 box filter of level k's 8-bit codes, rounded to the nearest code
//   with ties up, (c00 + c10 + c01 + c11 + 2) / 4, which is what a linear blit to exactly half size
//   stores in UNORM8 (float mean, round to nearest); sizes max(1, floor(size / 2)), odd sizes drop
//   the last row or column (a blit would resample; render::cpuMipChain does the same box). Verify
//   uploads exactly this chain, so the check and the renders see the same texels.
// - Seam edges are found by 3D position (vertices welded by exact equality) on a conforming mesh:
//   on an edge of three or more triangles, each pair of them on the same (unwelded) vertices whose
//   UVs differ is a seam edge, and with no such pair the first two triangles that are not
//   degenerate in 3D are (what a renderer shows; else the first two); T-junctions
//   along a cut (an edge of one side split on the other) are not seam edges and are not checked.
//
// Kind of a seam edge: among the cuts of the atlas between the two triangles' patches (either
// order), the one with the most votes of the texels bracketing the points at 1/4, 1/2 and 3/4 of
// the edge on its two sides (along the edge, 12 texels; a vote when one is in the cut's copies or
// midpoints), at least 8 of them; no such cut: visible. An edge that only touches a cut at its end
// gets about half the votes, and of two cuts sharing a node's texels the one the edge runs along
// gets more; where both reach 8 (two cuts of the same two patches meeting at a node, whose
// padding strips at l >= 1 overlap there), a cut whose relations run along the edge's direction
// on both patches (their bounding box longer along it) wins over one across it. This holds for the only cut between two patches too: they may also meet along a
// crack of the input (coincident, unwelded vertices, welded here by position) that the atlas has
// no relation for; only an invisible cut with no relation at all takes such edges unvoted. An
// invisible cut that no seam edge reaches is itself a failure (a cut placed beside the seam it
// should cover).
// Before any vote, a welded edge of three or more triangles whose two sides are on different
// vertices (same positions), joined through the mesh (triangles linked by their own edges with the
// same UVs), and each continue, on their own vertices with the same UVs, into
// another of its triangles is a crack across degenerate faces (input triangles with two coincident
// corners that join unwelded copies of a vertex, as on fg_a4f_tanker: zero area in 3D, positive in
// UV): the sides are joined through the mesh, not across a cut, even where they lie on a cut's
// texels (a patch folded onto itself there). Visible, counted in crackEdges. The sides of a cut
// share their vertices (atlases of this project) or end their chart there (other UVs), so the
// rule takes no cut's edge unless a third sheet continues both sides. Likewise two sides on the
// same vertices that each continue, with their own UVs, into another triangle of the edge are two
// coincident sheets (duplicate faces of the input in two patches, fg_a4f_tanker), each seamless
// there: a crack too, not a cut.
// Cuts of zero 3D length: an invisible cut that no seam edge reaches but whose relations lie, on
// each of its two patches, on triangle sides of zero 3D length (both corners at one welded
// position, UVs apart; voted like a seam edge's side: 4 of the 6 texels bracketing its points at
// 1/4, 1/2, 3/4 in the cut's relations) is a patch side with no 3D extent: every point of it is
// one 3D point, the triangles along it have zero area, and no renderer can show it (fg_a4f_tanker:
// 9 x1 cuts, 537 .. 560, sides of patches on input faces that are a line in 3D, between patches
// 328 .. 336 and their neighbours). It is counted in zeroLengthCuts, not checked and not a
// failure; a cut on no seam edge whose texels are not on such sides on both patches stays
// unmatched and fails (a cut placed beside its seam).
//
// Criteria (differences in 8-bit codes, the max over the channels given):
//   invisible x1: max difference <= kExactTolerance (0 up to double rounding) at every level;
//   invisible x2: max difference <= 0.5 code at every level (a code is the midpoint of two codes
//   within half a code, image_io.h);
//   visible: reported only.
// At MIP levels above 0 the 2 x 2 boxes of a patch with m + 1 texels per side straddle its
// boundary (m + 1 is odd for m a multiple of 2^l), so boxes on the two sides of a cut mix in
// different neighbours; levelTolerance > 0 (codes) relaxes the criterion on those levels, and the
// report keeps every level's figures so a caller can see what it allowed.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "rectatlas/bake/texel_grid.h"

namespace rectatlas::bake {

inline constexpr double kExactTolerance = 1e-9;  // codes

// 8-bit codes of one map: channels per texel, rows top first (row 0 = image top).
struct StoredTexels {
  uint32_t width = 0, height = 0, channels = 0;
  std::vector<uint8_t> codes;
  uint8_t at(uint32_t i, uint32_t j, uint32_t c) const { return codes[(size_t(j) * width + i) * channels + c]; }
};

// Levels 0 .. levels - 1 of the box-filtered chain described above (levels >= 1; clamped to the
// full chain).
std::vector<StoredTexels> mipChain8(const StoredTexels& level0, uint32_t levels);

// Bilinear lookup of channel c at texel-centre coordinates of LEVEL 0 (uv, as the atlas stores
// them) on `level`, one image of the chain of a level-0 size w0 x h0.
double sampleBilinearCode(const StoredTexels& level, uint32_t w0, uint32_t h0, glm::dvec2 uv, uint32_t channel,
                          uint32_t subTexelBits);

struct SeamEdge {
  uint32_t v0 = 0, v1 = 0;                 // welded vertex ids (the first vertex of each position)
  uint32_t triangleA = 0, triangleB = 0;   // the two triangles
  glm::vec2 uvA0{0.0f}, uvA1{0.0f};        // texel-centre UVs of v0, v1 in triangle A
  glm::vec2 uvB0{0.0f}, uvB1{0.0f};        // and in triangle B
  CutKind kind = CutKind::kVisible;
  int32_t cut = -1;                        // index into atlas.cuts, -1: no cut (visible)
  float length3d = 0.0f;
  float texelsA = 0.0f, texelsB = 0.0f;    // UV length of each side in level-0 texels
  // A crack across degenerate faces (see "Kind of a seam edge"): always visible, cut -1.
  bool crack = false;
};

// Every seam edge, in ascending (v0, v1) order with v0 < v1 (a welded edge with several mesh edges
// whose UVs differ gives one seam edge each); kinds as above.
std::vector<SeamEdge> findSeamEdges(const BakeAtlas& atlas);

// UV charts: per triangle, the smallest triangle index of its component when triangles that
// share a welded 3D edge with the same UVs on both sides are joined (seam edges separate charts).
std::vector<uint32_t> uvCharts(const BakeAtlas& atlas);

struct SeamCheckOptions {
  uint32_t mipLevel = 0;         // l: levels 0..l are checked
  uint32_t samplesPerTexel = 8;  // along the edge, per level-0 texel of its longer side
  uint32_t subTexelBits = 8;
  double levelTolerance = 0.0;   // extra codes allowed on levels >= 1 (see above)
  // Samples within 2^(j + 1) level-0 texels of their cut's end at level j (along the cut: the
  // texture-space distance to the end's UV on the same patch; seam edges of no cut: along the
  // edge) are reported in KindCheck::corners, not gated. For atlases at MIP level l >= 1, whose padding
  // square outside a patch corner has no partner texel (bake/atlas_bake.h: no claim at corners).
  bool excludeCorners = false;
  // With excludeCorners: the ends at a node with a NodeRelation (atlas_bake.h "Padding at nodes",
  // which keeps every level exact there) are not excluded; counted in relatedCutEnds.
  bool gateRelatedNodes = true;
};

struct DifferenceFigures {
  size_t samples = 0;
  double max = 0, p99 = 0;  // codes; p99 nearest rank
};

struct KindCheck {
  size_t edges = 0;
  DifferenceFigures all;                 // every level
  DifferenceFigures corners;             // excludeCorners: the samples left out, every level
  std::vector<DifferenceFigures> levels; // per level 0..l
  bool passed = true;                    // visible: always true
};

struct SeamCheckReport {
  std::vector<SeamEdge> edges;
  std::array<KindCheck, 3> kinds;        // indexed by CutKind
  std::vector<uint32_t> unmatchedCuts;   // invisible cuts no seam edge was classified to
  std::vector<uint32_t> zeroLengthCuts;  // invisible cuts on no seam edge, of zero 3D length (above)
  uint32_t crackEdges = 0;               // seam edges that are cracks (visible, in kinds[visible])
  DifferenceFigures cracks;              // their samples, every level (reported, not gated)
  uint32_t relatedCutEnds = 0;           // cut ends (per side) at a NodeRelation's node, gated
  uint32_t levels = 0;                   // levels checked (may be fewer than l + 1: 1x1 reached)
  bool passed = true;
  std::string firstFailure;              // "" when passed
  const KindCheck& kind(CutKind k) const { return kinds[size_t(k)]; }
};

// \throw core::InvalidInput when texels does not have the atlas's size or no channel.
SeamCheckReport checkSeams(const BakeAtlas& atlas, const StoredTexels& texels, const SeamCheckOptions& options = {});

}  // namespace rectatlas::bake
