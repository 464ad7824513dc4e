// The GMCG atlas (core/atlas.h: sizing §4, parametrization and packing §5) as the input of the
// bake (texel_grid.h): triangles, positions, smooth normals, texel-centre UVs at MIP level 0, one
// texel rectangle per patch and one Cut per interior layout arc, with the texel copies that make
// the cuts whose arc constraint was kept invisible (§4.2-4.3, Fig. 13), and at MIP level l >= 1
// the padding values that keep them accurate as well as continuous (§5; "Padding at the
// continued point" below).
//
// Triangles are the atlas's (each layout face split once by RectangleMaps::faceDiagonal), in
// RectangleMaps::triangles order, over the layout mesh's vertices. Corner normals: one
// area-weighted normal per layout vertex (vertexNormals), shared by every copy of the vertex, so
// both sides of a cut interpolate the same normal along it. UV of local vertex i:
// (u W - 0.5, (1 - v) H - 0.5) with W x H the level-0 image (row 0 at the top), except the
// vertices inside kept arcs: the parametrization puts them at the same 3D arc length on both
// sides, but computed from opposite ends and rounded to float at different magnitudes, so a
// lookup at one 3D point would read sub-texel positions a few 1e-6 texels apart (enough to change
// an 8-bit bilinear fraction). Their position along the arc is snapped to the nearest ODD
// multiple of g = the float spacing at the image's size (2^(e - 23) level-0 texels for sides up to
// 2^e, so 2^-13 at 1024; monotone, so no two vertices swap) and the other side gets the exact
// mirror image: both float UVs are exact and mirror each other to the bit. Odd multiples because
// of sub-texel ties: a lookup whose 8-bit fraction is exactly k + 1/2 rounds to k + 1 on one side
// and to 256 - k on the other in a round-half-away filter (1/256 of a texel step). On an edge from
// a node (integer) to such a vertex, the point at t = (2i + 1) / (2n) has 512 x = even +
// odd / (n 2^(q - 8)) with g = 2^-q, q >= 9 (sides up to 16384): never the odd integer of a tie. Between two inside
// vertices ties remain possible (rare).
//
// MIP level l (§5 last paragraph; DESIGN.md "sizes are solved at level l and scaled by 2^l").
// Let S = 2^l. The level-0 image is S times the level-l packing in each dimension, patch p's
// level-0 rectangle is S times its placement ((m+1) S x (n+1) S texels) and a patch point
// (s', t') (level-l units, after the packer's rotation) sits at level-0 texel-centre coordinates
// (S (x + 0.5 + s') - 0.5, S (y + 0.5 + t') - 0.5). For l = 0 the patch boundary runs through the
// centres of the rectangle's outermost texels. For l >= 1 it runs along level-0 texel EDGES, with
// P = S / 2 layers of padding texels outside it (no triangle covers them) on every side.
//
// Copies of a kept arc (kind x1). The two half-arcs have the same integer length L (level l) and
// run in opposite directions (sides run counter-clockwise, patch on their left); texels are paired
// by their position along the ARC, so A's k-th texel from its side's start pairs with B's k-th
// from the other end.
//  - l = 0: the L + 1 texels on each half-arc (nodes included): A's boundary texel at arc position
//    k and B's are copies of one 3D point.
//  - l >= 1: along the arc, L S level-0 texel columns per side; across it, layer d = 0 .. P - 1
//    counted from the boundary. The d-th padding layer outside A copies B's d-th layer inside, and
//    B's d-th padding layer copies A's d-th layer inside: pad_A(k, d) = in_B(k, d),
//    pad_B(k, d) = in_A(k, d). Inside texels are covered, so each group of copies is baked once at
//    its covered texel and the padding takes its value (computeTexelSamples, finishTexels).
// Why every MIP level 0..l is then continuous across the cut (box filter, level j texel = mean of
// its 2 x 2 level-(j-1) texels; the image, every rectangle and every half-arc start are aligned to
// S = 2^l level-0 texels, the boundary sits P = 2^(l-1) texels inside the rectangle):
//  - level j <= l - 1: 2^j divides P and L S, so level-j blocks never straddle the boundary nor a
//    half-arc's end, and the pairing (k -> k or L S - 1 - k, d -> d) maps blocks onto blocks. A's
//    level-j padding layer d' (< P / 2^j) is the mean of the same values as B's inside layer d':
//    the same relation with P / 2^j layers. A bilinear lookup at a point on the cut (on a texel
//    edge) weighs A's nearest inside and padding layers 1/2 each, and from B the same two values.
//  - level j = l: the boundary passes through level-l texel centres; A's boundary texel at arc
//    position k' (1 <= k' <= L - 1) averages P padding layers (= in_B) and P inside layers
//    (= pad_B) over S columns: the same values as B's boundary texel at k'. An x1 copy at level l,
//    like level 0 at l = 0.
//  - l = 1 (S = 2, P = 1): level 0 pad_A = in_B (one layer); level 1: A's boundary texel is
//    {in_B(2k'-1), in_B(2k'), in_A(2k'-1), in_A(2k')}, B's {in_A(...), in_B(...)}: equal sets.
//  - l = 2 (S = 4, P = 2): level 0 two layers; level 1: A's padding (one level-1 layer) averages
//    pad_A layers {0, 1} = in_B layers {0, 1} = B's level-1 inside layer 0; level 2: 4 x 4 blocks
//    of 2 padding + 2 inside layers on each side, equal sets.
//  Equal sets give bit-identical means when the filter's sum does not depend on the order (tests
//  sort the four values); a fixed-order GPU filter agrees to float rounding. Above level l no
//  claim: blocks straddle patches.
// Padding at the continued point (l >= 1; TexelPad in texel_grid.h). Copies make every level
// continuous, but not accurate: a lookup on A's side within half a level-0 texel of the cut
// interpolates in_A(k, 0) and pad_A(k, 0) along A's map, and in_B(k, 0) is B's texel at B's
// distance, in B's direction: where the two maps differ in scale or shear across the cut (both
// common: qf_bunny_5k's longest x1 cut has cos 0.19 against 0.61 between the cut and the across
// direction), that value is not the one A's interpolation needs, and the lookup is biased on a
// band of one texel (a smooth bias, no jump: continuous, wrong). The value A needs is f at the
// continued point a* = P(in_A) + J_A (uv(pad_A) - uv(in_A)) (A's triangle's affine map extended
// across the cut, in A's plane: A's triangles carry A's plane right up to the cut, so that is
// where its interpolation points; the surface point across a crease is not). So for every pad
// (arc position k, layer d): pad_A = in_B + delta, pad_B = in_A + delta, delta = ((f(a*) - in_B)
// + (f(b*) - in_A)) / 2. Why this is both exact and accurate:
//  - level 0, on the cut: A's lookup weighs in_A and pad_A 1/2 each, B's in_B and pad_B: the sums
//    are in_A + in_B + delta on both sides, whatever delta: continuous.
//  - accuracy: with C the cut point and a, b the two inward steps of layer d, f(a*) - in_B =
//    f(C - a) - f(C + b) and f(b*) - in_A = f(C - b) - f(C + a) are both -g.(a + b) to first order
//    and their second-order terms are opposite, so delta = -g.(a + b) + O(h^3) and pad_A = f(a*)
//    + (b H b - a H a) / 2: A's side interpolates towards its own continuation up to the
//    difference of the two curvature terms, the same order as the bilinear error inside.
//  - levels 1 .. l: the box filter is linear and maps level-(j-1) blocks of the strip onto
//    level-j blocks with the pairing kept (above), so pad_A^(j) = in_B^(j) + delta^(j) and pad_B^(j)
//    = in_A^(j) + delta^(j) with delta^(j) the block mean: the level-0 argument again at every
//    level j < l, and at level l A's boundary texel averages P inside layers and P padding layers
//    = in_A + in_B + delta over the same blocks as B's: equal.
//  - stored codes: quantization rounds the four texels independently, so the relation is put back
//    on the codes (image_io.h, enforcePadCodes): code(pad_A) = code(in_B) + D, code(pad_B) =
//    code(in_A) + D with integer D whose level-(j-1) block sums are multiples of 4 for every
//    j < l; then (sum + 2) / 4 moves both sides by the same whole number at every level, tie
//    rounding included, and level l sees equal sums.
//  - where: every level-(l-1) padding texel of the strip (P x P level-0 texels) except the first
//    or the last when its node is flat or has three corners: the node relations below reach its
//    texels. At flat nodes whose arcs are all x1 the end units are part of the node's joint
//    relation ("Padding at nodes"); at valence-3 nodes (corner squares whose equality needs the
//    same delta on the three cuts) and flat nodes beside a visible cut they stay plain copies
//    (delta = 0: the copy bias remains within P level-0 texels, half a level-l texel, of such
//    nodes; verify reports it apart, cmd_verify.h). At the other nodes (five or more corners, mesh
//    boundary) no relation reaches the end unit and it gets pads too.
//  - only a bake that can evaluate its function at a* (bakeSurfaceFunction: the analytic signal)
//    uses it; AO, normal and transfer bakes keep the copies (finishTexels without pad values).
// Padding at nodes (l >= 1; NodeRelation in texel_grid.h). Around a flat node v whose arcs are all
// x1 cuts the patches' texel grids form one lattice (no holonomy); take the 2P x 2P block of cells
// around v, four P x P quadrants, each owned by the patch covering it (a corner one, a straight
// side two). Every patch X has a texel at every cell: its own (covered) or a padding texel (an end
// unit of a cut's strip, or its corner square), which the copies above make the owner's texel
// (base). Write X's padding texel as base + D_X(cell). The lookups that must agree across the cut
// between X and Y on the ray rho from v, at each level j <= l:
//  - along the cut's end unit (cells beside rho): column sums, kept by the pad pairing D_X(c) =
//    D_Y(mirror c) texel by texel (one pad field per cut, as TexelPad's delta);
//  - on the cut within 2^(j-1) level-0 texels of v: the first level-j column past v, the cells of
//    the two quadrants beside the opposite ray within 2^j of v: sum over them of D_X = of D_Y;
//  - at level l the node's own texel (all 4 P^2 cells, v is a level-l texel centre): sum of D_X
//    equal for every X.
// Taken cell-orbit by cell-orbit (the cells (+-x, +-y) of one position in the quadrants) these are
// integer linear equations between the slots (X, quadrant); their solutions, by elimination with
// the corner squares first, are the fields: the pads are free fields, a corner square a fixed
// combination of them (for a T-node corner_B = pad_AC - pad_BC; an X-node has one corner free).
// The corner squares need the combination only for the sums over the nested blocks of the first 4^j
// leaves (j = 0 .. l-1, Morton order, v's corner first) -- the only sums a lookup on a cut reads --
// so they keep their own continued-point values elsewhere, adjusted ring by ring. Values: each pad
// field is the mean of its two continued-point offsets (as TexelPad); a free corner field by least
// squares on the ring sums; stored codes: fields whole with block sums multiples of 4^j (within the
// pads' 0..255 bounds), corner squares likewise with forced prefix blocks (enforceNodeCodes), so
// the box filter maps the relation onto itself at every level and level l sees equal sums; where a
// code would still leave 0..255 the node's offsets are scaled by 7/8 towards copies, up to 15
// times, then copies (counted). Limit: the first-order targets satisfy these equations only when
// the maps agree in the cut direction on both sides of v; a straight side whose map changes scale
// across v (spot's T-nodes, about 5x) forces the corner squares away from their continued points.
// Corners and T-nodes (l >= 1). Near a node the lookups also read the P x P padding square
// outside a patch corner, which no arc's strip covers. Where it is well defined it gets copies too:
//  - flat nodes (interior, only rectangles around, four quarter turns: an X-node of four corners
//    or a T-node of two corners and one straight side): the texel grid continues across the node
//    without holonomy, so each x1 relation is continued P positions past the arc's end (same
//    pairing, k < 0 or k >= L S); the texels it reaches on one side are corner squares or the
//    neighbouring strip, which are themselves copies of the third patch's inside, and union-find
//    closes the groups consistently (each group keeps exactly one covered texel; tested);
//  - valence-3 nodes (three corners, all three arcs x1): continuing would close a loop of three
//    quarter turns and merge different points, but a lookup on the cut between patches A and B
//    reads {A's, B's and C's inside corner texels, A's corner square} on A's side and the same with
//    B's corner square on B's side: so every corner square copies one and the same square (the
//    first patch's inside corner square, texel by texel), and at level l each patch's node texel
//    averages {its own, both neighbours' inside squares, that square}: equal on all three.
// Elsewhere (nodes of five or more corners, where equality would need differences of texels, not
// copies; nodes on the mesh boundary or beside a visible cut) the corner squares get no copy and
// dilation fills them (bake_image.h): lookups within half a level-j texel of such a node differ
// between the sides. Nodes of five quarter turns (one corner, two straight sides, three x1 cuts)
// get a least-squares fit of their end units' pads and the corner square instead
// (five_turn_nodes.h, applied after finishTexels by the analytic and AO bakes). At l = 0 the node
// texels themselves are copies (every patch's texel at a
// node is that node's 3D point) and nothing else is needed.
//
// Visible cuts (interior arcs whose constraint sizing dropped, §4.4, or that have none: arcs of
// non-rectangular patches) list no relation; patchA / patchB are the patches of its two half-arcs.
// x2 cuts (patch splitting, §4.5: AtlasResult::x2Cuts) get no texel relations yet: they are listed
// as visible cuts. Patches, sides and arcs are those of atlas.layoutOf(layout) (the split layout).
// Arcs on the mesh boundary are no cut.
#pragma once

#include <cstdint>

#include "rectatlas/bake/texel_grid.h"
#include "rectatlas/core/atlas.h"
#include "rectatlas/core/layout.h"

namespace rectatlas::bake {

struct AtlasBakeReport {
  uint32_t x1Cuts = 0, visibleCuts = 0;
  uint32_t copies = 0;             // texel pairs over all x1 cuts
  uint32_t pads = 0;               // padding pairs over all x1 cuts at l >= 1 (texel_grid.h TexelPad)
  uint32_t unpairedArcs = 0;       // interior arcs without exactly two half-arcs (a visible cut
                                   // when they have one; not in visibleCuts)
  uint32_t lengthMismatches = 0;   // kept arcs whose half-arcs differ in length (visible, counted)
  uint32_t snappedVertices = 0;    // vertices inside kept arcs given mirrored positions (below)
  uint32_t extendedEnds = 0;       // x1 arc ends at flat nodes whose relation continues (l >= 1)
  uint32_t valence3Nodes = 0;      // nodes of three corners whose corner squares copy one square
  uint32_t fiveTurnNodes = 0;      // nodes of five quarter turns listed (BakeAtlas::fiveTurnSites)
  uint32_t nodeRelations = 0;      // flat nodes given a NodeRelation (l >= 1, "Padding at nodes")
  uint32_t nodeRelationsSkipped = 0;  // flat nodes left as copies: an arc at them is no x1 cut, a
                                      // patch meets them twice, or no integer field basis (counted)
};

// At the atlas's MIP level (AtlasResult::mipLevel): level-0 image atlas.width() x height().
// \pre layout.validate() and atlas.validate() are empty. The result passes validate().
BakeAtlas bakeAtlasOf(const core::LayoutResult& layout, const core::AtlasResult& atlas,
                      AtlasBakeReport* report = nullptr);

}  // namespace rectatlas::bake
