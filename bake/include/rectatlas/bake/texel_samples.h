// Texel sample points (bake/): the surface point of every texel that lies on its patch's UV
// triangles, found by point location in the patch's UV triangulation (DESIGN.md "Texels sit on the
// patch grid"; paper §5, Fig. 13), and the role each texel plays in the bake: computed once, copied
// from the one computed copy of its 3D point (invisible cuts), the average of two neighbours (x2
// cuts), or filled by dilation (empty).
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "rectatlas/bake/texel_grid.h"

namespace rectatlas::bake {

inline constexpr uint32_t kNoTriangle = 0xffffffffu;

enum class TexelRole : uint8_t {
  kEmpty,     // on no triangle of its patch: dilation fills it
  kBaked,     // the bake computes its value
  kCopy,      // a copy of one 3D point across an invisible cut: takes source's value
  kMidpoint,  // fine side of a x2 cut between two copies: the average of its two neighbours
};

// A node of five quarter turns (five_turn_nodes.h): the free texels of its relation and the
// least-squares operators that give them from the image (texel values at `inputs`).
struct FiveTurnRelation {
  uint32_t vertex = 0;                // V (the seam check's welded vertex id)
  int32_t cut = -1;                   // the cut S1/S2 (index into atlas.cuts)
  std::vector<TexelPad> pads1, pads2; // end units at V of the cuts S1/C and S2/C, 4^(l-1) leaves each
  std::vector<uint32_t> corner;       // C's corner square X, leaf by leaf
  std::vector<uint32_t> inputs;       // the texels the operators read
  std::vector<double> solve;          // 3 x 4^(l-1) rows (delta_1, delta_2, X) x inputs
  std::vector<double> cornerOf;       // 4^(l-1) rows (X given every other texel) x inputs
};

struct TexelSamples {
  uint32_t width = 0, height = 0;
  std::vector<TexelRole> role;        // per texel
  std::vector<uint32_t> source;       // per texel: kCopy's source texel (a kBaked one), else itself
  std::vector<uint32_t> triangle;     // per texel: the triangle holding the centre, or kNoTriangle
  std::vector<glm::vec3> barycentric; // per texel, of that triangle's corners
  std::vector<glm::vec3> position;    // per texel, object space (zero when no triangle)
  std::vector<glm::vec3> normal;      // per texel, unit interpolated corner normal
  std::vector<uint32_t> bakeList;     // the kBaked texels, ascending: what a bake computes
  std::vector<TexelMidpoint> midpoints;  // every x2 midpoint, in cut order
  uint32_t covered = 0;               // texels on a triangle (kBaked + kCopy + kMidpoint)

  // Pads of x1 cuts at MIP level l >= 1 (texel_grid.h TexelPad), in cut order, and per pad p the
  // point where its two padding texels continue their own patch's map across the cut: entry 2 p
  // for padA (A's map continued), 2 p + 1 for padB (B's). kNoTriangle: none (the pad stays a pair
  // of copies). A bake that evaluates its function there passes the values to finishTexels
  // (bakeSurfaceFunction does).
  std::vector<TexelPad> pads;
  uint32_t padUnit = 0;                    // pads per unit, 4^(l-1) (0 at l = 0)
  std::vector<uint32_t> padTriangle;       // 2 per pad: the triangle whose map is continued
  std::vector<glm::vec3> padPosition, padNormal;  // 2 per pad: the point (object space), the
                                                  // inside texel's normal
  uint32_t padFeetMissed = 0;  // pad sides whose foot on the cut no triangle near holds (continued
                               // from the inside texel's own triangle instead)
  // Node relations (texel_grid.h NodeRelation, copied from the atlas) and, per node texel (all
  // nodes' texels in order), the continued point of its own patch's map from its `from` texel,
  // as for pads (kNoTriangle: none; the node stays copies).
  std::vector<NodeRelation> nodes;
  std::vector<uint32_t> nodeTriangle;
  std::vector<glm::vec3> nodePosition, nodeNormal;
  // Nodes of five quarter turns (five_turn_nodes.h, found by markTexelRelations at l >= 1) and the
  // ones that have the shape but an end unit or the corner square was not found (left alone).
  std::vector<FiveTurnRelation> fiveTurn;
  uint32_t fiveTurnSkipped = 0;
  uint32_t fiveTurnUnlisted = 0;  // found from the texels alone: the atlas lists none
};

// Locates every texel centre of every patch in the patch's triangles (in triangle order; a centre
// on several triangles takes the one where it lies deepest, the earlier one on ties; centres within
// 1e-4 texel outside a triangle count as on it, so patch boundaries are included). Then marks cut
// relations: in each group of copies the smallest covered texel index is baked and the others copy
// it; midpoint texels are not baked. A copy on no triangle (the padding outside a patch boundary
// at MIP level l >= 1, atlas_bake.h) thus takes its group's covered texel's value and counts as
// covered; a group with no covered texel at all stays empty and is dilated.
// Pads: padA's continued point is P(F) + J (uv(padA) - uv(F)), F the foot of the pair on the cut
// (the midpoint of padA and inA), J the UV-to-3D Jacobian of the triangle of A holding F (beside
// the cut; near a node not always the one holding inA): the affine continuation of A's own map across the cut, in A's plane, so a
// 3D point off the surface where the cut is a crease. That is the point whose value a bilinear
// lookup on A's side interpolates towards (A's triangles carry A's plane up to the cut), which the
// neighbour's surface point is not (atlas_bake.h). padB likewise from inB. Not a texel role:
// padding texels stay kCopy.
// \pre atlas.validate() is empty.
TexelSamples computeTexelSamples(const BakeAtlas& atlas);

// The second half of computeTexelSamples, for sample points located elsewhere (the device's texel
// G-buffer, render/device_texel_samples.h): from triangle (kNoTriangle = not on the surface) of
// every texel, with barycentric, position and normal filled where it is set, derives role, source,
// covered, midpoints and bakeList exactly as computeTexelSamples does, and the pads with their
// continued points (from the triangle, position and normal of each pad's inside texels).
// \pre width, height and every per-texel array match the atlas.
void markTexelRelations(const BakeAtlas& atlas, TexelSamples& samples);

}  // namespace rectatlas::bake
