// The input of every bake (bake/): an atlas of axis-aligned patch rectangles whose texels sit on the
// patch grid (DESIGN.md "Texels sit on the patch grid"; paper §5 and Fig. 13), the triangulated low
// mesh mapped into it, and the texel relations that make invisible cuts invisible (§4.3).
//
// The atlas stage (core/atlas.h) fills a BakeAtlas; until it lands, tests and the `bake` command
// build one with atlasFromSoup() from a mesh that already has UVs plus an AtlasDescription.
//
// Conventions (the atlas stage must fill exactly these):
// - Texel (i, j) is column i, row j of the image; row 0 is the image's first row in memory (the top
//   row of the PNG). Its index is j * width + i.
// - UVs are in TEXEL-CENTRE units: texel (i, j) has its centre at uv = (i, j). A GPU samples it at
//   the normalized coordinate ((u + 0.5) / width, (v + 0.5) / height) in the glTF convention (v
//   down), i.e. OBJ vt = ((u + 0.5) / width, 1 - (v + 0.5) / height).
// - A patch of parametric size m x n has the rectangle {x, y, w = m + 1, h = n + 1}: it owns the
//   texels x .. x + m, y .. y + n, and its triangles' UVs cover exactly [x, x + m] x [y, y + n], so
//   the patch boundary runs through the centres of its outermost texels (boundary included).
// - Triangles are the low mesh's faces triangulated ONCE (the same triangles are exported, DESIGN.md
//   "Triangulation is chosen once"); atlasFromSoup() fans each polygon from its first corner.
// - An invisible x1 cut lists every pair of texels that are copies of one 3D point (one on each
//   side). A x2 cut (Fig. 13) lists the coarse texels paired with the fine side's even texels as
//   copies, and each in-between fine texel as the midpoint of its two fine neighbours. A visible
//   cut lists no relation (its sides are baked from their own side and dilated).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "rectatlas/core/polygon_soup.h"

namespace rectatlas::bake {

inline constexpr uint32_t kNoPatch = 0xffffffffu;

// A patch's texel rectangle: texels x .. x + w - 1, y .. y + h - 1 (w, h >= 1).
struct PatchRect {
  uint32_t x = 0, y = 0, w = 0, h = 0;
  bool contains(uint32_t i, uint32_t j) const { return i >= x && i < x + w && j >= y && j < y + h; }
};

// Two texels (indices row * width + column) that are copies of one 3D point.
struct TexelCopy {
  uint32_t a = 0, b = 0;
};

// Padding texels of an invisible x1 cut at MIP level l >= 1 (atlas_bake.h "Padding at the
// continued point"): padA (outside patch A, across the cut) and inA (inside A) at one arc position
// and layer, inB and padB the same on B's side. They are also listed as copies (padA of inB, padB
// of inA), which is what they are without a better value; with the bake's value at each padding
// texel's continued point (a* for padA, b* for padB, texel_samples.h) they become
//   padA = inB + delta, padB = inA + delta, delta = ((a* - inB) + (b* - inA)) / 2,
// which keeps inA + padA = inB + padB (a lookup on the cut is the same on both sides) and the box
// sums of every MIP level 1..l (atlas_bake.h). Listed in units of 4^(l-1) pads (one level-(l-1)
// padding texel: 2^(l-1) arc positions x 2^(l-1) layers) in Morton order, x (arc) bit first: pad
// 4u + i of a unit with i = x + 2 y is the level-1 block (x, y) of the unit's level-2 block, etc.
struct TexelPad {
  uint32_t padA = 0, inB = 0, padB = 0, inA = 0;
};

// The padding texels near one flat node at MIP level l >= 1 (atlas_bake.h "Padding at nodes"): the
// P x P end units of the node's x1 cuts and the patches' corner squares (P = 2^(l-1)), each the
// copy of one covered texel (base) plus an integer combination of `fields` offset fields:
//   value(texel) = value(base) + sum_f coefficients[slot * fields + f] * field_f(leaf),
// with a field a function of the leaf (the texel's position in its P x P block, 4^(l-1) leaves
// in Morton order, x bit first, as TexelPad units); for a corner-square slot (summed) only the
// sums over the leaves 0 .. 4^j - 1 (j = 0 .. l-1) follow that combination. Texels are listed slot-major: texel
// slot * 4^(l-1) + leaf. Any field values keep every level 0..l continuous across the node's cuts
// (the coefficients span the solutions of the continuity relations, atlas_bake.h); the bake picks
// them nearest to the function at the texels' continued points (from: a covered texel of the
// texel's own patch whose triangle's map is continued), and enforceNodeCodes keeps them exact on
// the stored codes. The texels are also listed as copies of base, what they are without values.
struct NodeTexel {
  uint32_t texel = 0, base = 0, from = 0;
};
struct NodeRelation {
  uint32_t slots = 0, fields = 0;
  std::vector<int8_t> coefficients;  // slots x fields
  std::vector<uint8_t> summed;       // per slot: 1 = a corner square, whose relation holds for
                                     // the sums of the nested leaf blocks 4^j (j < l) only
  std::vector<NodeTexel> texels;     // slots x 4^(l-1)
};

// A fine-side texel of a x2 cut whose value is the average of texels a and b (its two neighbours
// along the cut, each a copy of a coarse texel).
struct TexelMidpoint {
  uint32_t texel = 0, a = 0, b = 0;
};

enum class CutKind : uint8_t { kInvisibleX1, kInvisibleX2, kVisible };
const char* toString(CutKind kind);

struct Cut {
  CutKind kind = CutKind::kVisible;
  uint32_t patchA = kNoPatch, patchB = kNoPatch;  // for x2: A is the coarse side
  std::vector<TexelCopy> copies;                  // x1 and x2
  std::vector<TexelMidpoint> midpoints;           // x2 only
  std::vector<TexelPad> pads;                     // x1 at MIP level l >= 1 only (above)
};

// A node of five quarter turns (five_turn_nodes.h): one rectangle corner and two straight sides
// around an interior vertex whose three arcs are x1 cuts, at l >= 1, as the layout gives it.
struct FiveTurnSite {
  uint32_t corner = 0;                // the patch with the corner
  std::array<uint32_t, 3> cuts = {};  // its three x1 cuts (indices into cuts), ascending
};

struct BakeAtlas {
  uint32_t width = 0, height = 0;  // texels (MIP level 0)
  // The MIP level l the atlas was sized at (paper §5; atlas_bake.h): width and height are
  // multiples of 2^l and every patch rectangle is aligned to 2^l texels. 0 for atlases built
  // from other UVs.
  uint32_t mipLevel = 0;

  // The triangulated low mesh. Corner c = 3 * t + k of triangle t.
  std::vector<glm::vec3> positions;                 // per vertex, object space
  std::vector<std::array<uint32_t, 3>> triangles;   // position indices
  std::vector<glm::vec3> cornerNormals;             // 3 per triangle, unit length
  std::vector<glm::vec2> cornerUvs;                 // 3 per triangle, texel-centre units (above)
  std::vector<uint32_t> trianglePatch;              // per triangle; kNoPatch: occludes, owns no texel

  std::vector<PatchRect> patches;
  std::vector<Cut> cuts;
  std::vector<NodeRelation> nodes = {};  // l >= 1 only (above)
  // Nodes of five quarter turns (bakeAtlasOf; atlas.json "five_turn_nodes"). fiveTurnListed false:
  // the atlas does not say (an older atlas.json, UVs from elsewhere) and findFiveTurnNodes finds
  // them from the texels alone.
  std::vector<FiveTurnSite> fiveTurnSites = {};
  bool fiveTurnListed = false;

  uint32_t triangleCount() const { return static_cast<uint32_t>(triangles.size()); }
  uint32_t texelCount() const { return width * height; }
  uint32_t texelIndex(uint32_t i, uint32_t j) const { return j * width + i; }

  // The first broken invariant, or "" when none: array sizes, finite values, unit normals, patch
  // rectangles inside the image, each triangle's UVs inside its patch rectangle (1e-3 texel slack),
  // cut texels inside their cut's patches, midpoints adjacent to both of their texels, pads only on
// x1 cuts at l >= 1, in whole units of 4^(l-1), each pad's four texels in their patches, node
  // relations only at l >= 1 with slots x fields coefficients in -4..4 and slots x 4^(l-1) texels,
  // five-turn sites only at l >= 1 (listed) with their corner a patch and three ascending x1 cuts.
  std::string validate() const;
};

// A run of texels along a patch side: (x0, y0), (x0 + dx, y0 + dy), ... count texels.
struct TexelRun {
  uint32_t x0 = 0, y0 = 0;
  int dx = 0, dy = 0;
  uint32_t count = 0;
};

// An invisible x1 cut: texel k of run a and texel k of run b are copies (equal counts).
Cut makeX1Cut(const BakeAtlas& atlas, uint32_t patchA, TexelRun a, uint32_t patchB, TexelRun b);
// A x2 cut (Fig. 13): the coarse run has n texels, the fine run 2n - 1; coarse k copies fine 2k,
// fine 2k + 1 is the midpoint of fine 2k and 2k + 2.
Cut makeX2Cut(const BakeAtlas& atlas, uint32_t coarsePatch, TexelRun coarse, uint32_t finePatch,
              TexelRun fine);

// What the atlas stage will produce, for meshes whose UVs come from elsewhere.
struct AtlasDescription {
  uint32_t width = 0, height = 0;   // texels
  std::vector<PatchRect> patches;   // empty: one patch covering the whole image
  std::vector<Cut> cuts;            // built with makeX1Cut / makeX2Cut against the result
  uint32_t mipLevel = 0;            // copied to BakeAtlas::mipLevel
  std::vector<NodeRelation> nodes = {};  // copied to BakeAtlas::nodes
  std::vector<FiveTurnSite> fiveTurnSites = {};  // copied to BakeAtlas::fiveTurnSites
  bool fiveTurnListed = false;                   // and ::fiveTurnListed
};

// Builds a BakeAtlas from a mesh with OBJ texture coordinates (vt in [0, 1], v = 0 at the image's
// bottom row): uv_texel = (u * width - 0.5, (1 - v) * height - 0.5). Polygons are fanned from their
// first corner. Normals: the soup's when present, else area-weighted vertex normals. A triangle
// belongs to the first patch whose rectangle holds its UV centroid (kNoPatch when none).
// \throw core::InvalidInput when the soup has no texture coordinates or the size is zero.
BakeAtlas atlasFromSoup(const core::PolygonSoup& soup, const AtlasDescription& description);

// A trivial atlas for meshes without UVs (benchmarks, the `bake --face-atlas` option): every face
// is its own patch of texelsPerSide x texelsPerSide texels, packed in rows; quads map to the full
// square, triangles to its lower-left half, other polygons to an inscribed regular polygon. Every
// cut is visible. Width is the smallest multiple of texelsPerSide whose square holds all faces.
BakeAtlas facePatchAtlas(const core::PolygonSoup& soup, uint32_t texelsPerSide);

// Area-weighted vertex normals of a triangle mesh (unit; (0, 0, 1) where the area is zero).
std::vector<glm::vec3> vertexNormals(const std::vector<glm::vec3>& positions,
                                     const std::vector<std::array<uint32_t, 3>>& triangles);

}  // namespace rectatlas::bake
