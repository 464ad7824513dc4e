// Paper §5, "Parametrization": each rectangular patch of integer size m x n (core/sizing) is
// mapped onto [0, m] x [0, n] with its four corners on the rectangle's corners and every side
// vertex on its side, so matching half-arcs of a kept arc constraint get the same parametrization
// and the cut between them is invisible.
//
// Triangulation. Each layout face (a quad: the layout mesh is pure-quad) is split by its shorter
// 3D diagonal, chosen once (faceDiagonal) so the atlas, the OBJ writer and every metric use the
// same triangles; except where that diagonal makes a triangle of three side vertices on one
// line (a quad with two edges on one side: zero area whatever the interior does), which takes
// the other diagonal (counted in diagonalsSwapped).
//
// Boundary. Corner k of the patch goes to (0,0), (m,0), (m,n), (0,n) for k = 0..3 (sides run
// counter-clockwise, patch on their left). Along a side, each half-arc owns an interval of its
// integer length (SizingResult::length, in side order) and its vertices are spread inside it by
// 3D arc length, every edge getting at least 1% of the arc's mean edge length (uniformly when the
// arc has zero length): unwelded input has zero-length edges, and two side vertices on one UV
// would make zero-area triangles.
//
// Interior. A harmonic map with Floater's mean-value weights (positive, so by Tutte-Floater the
// map of a disk onto a convex polygon is an embedding: no flip, up to zero-area triangles where
// an edge joins two vertices of one side). One sparse LU solve per patch (Eigen SparseLU: the
// weights are not symmetric). A vertex with a degenerate 3D triangle in its star (an edge under
// 1e-8 of the star's longest, or a sliver: twice the area under 1e-8 of its longest edge squared;
// unwelded input) takes uniform weights over all its edges (still positive: an embedding; mean-value
// weights near 0 or ~1e16 there glue vertices to one UV or leave the solve garbage).
//
// Local vertices. A layout vertex is split along the graph edges inside a patch (a patch may meet
// itself across an arc), so local vertices are the classes of face corners connected around their
// vertex across non-graph edges.
//
// Patches that are not rectangles (open patches with more or fewer than four corners, concave
// turns) but are disks with one loop are mapped by the same method into a bounding square of side
// k = max(1, round(perimeter texels / 4)), boundary vertices spread by 3D length (with the same
// 1% floor per edge) along the circle
// inscribed in it (strictly convex: still an embedding, and no triangle of three boundary vertices
// is degenerate, as on a square's side). Patches with several loops or handles are not embeddable
// in a disk: their vertices all go to the square's centre and they are counted (`nonEmbeddable`,
// their triangles in `collapsedTriangles`, not in `flipped`), never a crash.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "rectatlas/core/layout.h"
#include "rectatlas/core/param/symmetric_dirichlet.h"
#include "rectatlas/core/sizing/integer_sizes.h"
#include "rectatlas/core/vec.h"

namespace rectatlas::core::param {

struct RectangleMapOptions {
  bool meanValueWeights = true;  // false: uniform (Tutte) weights
  // Texels per unit of 3D length at the solved MIP level: sizes the bounding square of a patch
  // that is not a rectangle.
  double texelsPerUnit = 1;
  // Lower the symmetric Dirichlet energy from the harmonic start (symmetric_dirichlet.h).
  bool minimizeDistortion = true;
  // Side vertices slide on their sides (two passes: slide per patch, then every copy of a synced
  // arc at the mean of the copies' fractions, fixed, while the vertices of arcs that need no sync
  // slide again: see mapPatches). A patch whose sliding vertex leaves its rectangle is mapped
  // again with its sides fixed (slideRevertedPatches). A sliding side vertex of a triangle
  // degenerate in 3D that holds another side vertex keeps its place (pinnedSideVertices): such a
  // triangle has no energy to stop two side vertices sliding onto one UV. Needs
  // minimizeDistortion.
  bool slideSides = true;
  // Non-rectangular disks (BoundingSquare): the minimization frees their boundary (one vertex
  // kept), reverts to the circle map if the boundary then overlaps itself, and sizes the patch
  // to the map's bounding rectangle. Needs minimizeDistortion.
  bool freeBoundary = true;
  // With sliding sides, each quad finally takes the diagonal of lower MIPS (chooseDiagonals).
  bool diagonalsByMips = true;
  // Probe instead of the full map (for the atlas' fill and seam rounds, which need only the
  // patch sizes and the §5 patch energies): each rectangle keeps its harmonic start unless its
  // patchEnergy exceeds probeEnergy, and is then lowered with its sides sliding, on its own (pass
  // 1, no sync: the copies of an arc may disagree); non-rectangular disks are mapped as in the
  // full map, so every patch's m x n is the full map's. SLIM only lowers the energy, so a patch
  // above probeEnergy in the probe is above it after its own pass 1.
  bool probe = false;
  double probeEnergy = HUGE_VAL;
  // Patches are mapped on this many threads (0: std::thread::hardware_concurrency()); the result
  // is the same at any count.
  uint32_t threads = 0;
  DistortionOptions distortion;
};

enum class PatchMapKind : uint8_t {
  Rectangle = 0,       // a rectangular disk, mapped onto [0,m] x [0,n]
  BoundingSquare = 1,  // a non-rectangular disk, mapped onto a k x k square
  NonEmbeddable = 2,   // several loops or handles: collapsed to the square's centre (counted)
};
const char* toString(PatchMapKind kind);

struct PatchMap {
  PatchMapKind kind = PatchMapKind::Rectangle;
  int32_t m = 1, n = 1;  // parametric size (texels): the patch occupies (m+1) x (n+1) texels
  uint32_t firstVertex = 0, vertexCount = 0;      // into RectangleMaps::uv / vertexOf
  uint32_t firstTriangle = 0, triangleCount = 0;  // into RectangleMaps::triangles
  uint32_t flipped = 0;  // triangles with signed UV area <= 0 (non-embeddable patches apart)
  // Symmetric Dirichlet energy / area (4 = isometric) of the harmonic start and of the final map
  // (0 when the minimization was skipped or not run).
  double energyBefore = 0, energyAfter = 0;
};

struct RectangleMaps {
  std::vector<PatchMap> patches;                 // per layout patch
  std::vector<Vec2d> uv;                         // per local vertex: patch coordinates (s, t)
  std::vector<uint32_t> vertexOf;                // per local vertex: its layout-mesh vertex
  std::vector<std::array<uint32_t, 3>> triangles;  // local vertices, counter-clockwise
  std::vector<uint32_t> triangleFace;            // per triangle: its layout face
  // Per layout face: 0 = split by corners 0-2 (triangles 0 1 2, 0 2 3), 1 = by corners 1-3
  // (triangles 1 2 3, 1 3 0); corner 0 is halfedge(f)'s tail.
  std::vector<uint8_t> faceDiagonal;
  // Per layout face and corner (in halfedge order from halfedge(f)): the local vertex.
  std::vector<std::array<uint32_t, 4>> faceCornerVertex;
  uint32_t flipped = 0;  // over the embeddable patches (Rectangle, BoundingSquare)
  uint32_t boundingSquare = 0, nonEmbeddable = 0;
  uint32_t collapsedTriangles = 0;  // triangles of non-embeddable patches (zero UV area)
  uint32_t diagonalsSwapped = 0;  // faces given the longer diagonal (see the header comment)
  uint32_t foldDiagonalsSwapped = 0;  // faces of a fold given the diagonal through its vertex
  uint32_t liftedSideVertices = 0;    // chord ends of all-on-one-side quads freed from their side
  uint32_t diagonalsByMips = 0;       // faces given the other diagonal for a lower MIPS sum
  // Non-rectangular disks mapped with a free boundary, and those reverted to the circle map
  // because their free boundary overlapped itself.
  uint32_t freeBoundaryPatches = 0, freeBoundaryReverted = 0;
  // Symmetric Dirichlet minimization: patches left at their harmonic start because it was not
  // strictly flip-free, patches stopped by maxIterations, iterations over all patches. These and
  // the other counters describe the maps: a patch copied from the MapCache or from pass 1
  // (cachedPatches, reusedFirstPass) counts what its map took when it was made.
  uint32_t distortionSkipped = 0, distortionUnconverged = 0;
  uint64_t distortionIterations = 0;
  // Sliding sides: arcs whose copies' mean fractions were not strictly increasing or not all
  // present (a lifted chord end): kept at the 3D-length spacing; flipped triangles of pass 1
  // (must be 0: the line search keeps every triangle positive).
  uint32_t slideFallbackArcs = 0, firstPassFlipped = 0;
  // Rectangles mapped again with their sides fixed because a sliding side vertex left the
  // rectangle (or a triangle flipped), summed over the passes.
  uint32_t slideRevertedPatches = 0;
  // With a MapCache: patches whose map was copied from an earlier call (a probe: from an earlier
  // probe; the full map: its pass 1 from a probe that lowered the patch), and patches whose
  // harmonic start was (the full map's pass 1 from a probe that held the patch there).
  uint32_t cachedPatches = 0, cachedStarts = 0;
  uint32_t probeCachedPatches = 0;  // computeAtlas: cachedPatches summed over its probes
  // The full map's pass 2: rectangles none of whose arcs is synced (all sliding again), whose
  // pass-2 map is their pass-1 map (copied, then their diagonals chosen).
  uint32_t reusedFirstPass = 0;
  // Sliding side vertices kept in place because a triangle degenerate in 3D joins them to
  // another side vertex (its energy would not stop the two sliding onto one UV), over all passes.
  uint32_t pinnedSideVertices = 0;
  double seconds = 0;
  double probeSeconds = 0;  // computeAtlas: its fill and seam rounds' probes (not in seconds)
};

// Per-patch results of mapPatches kept between its calls on one layout, so that a patch whose
// side lengths (sizes.length of its half-arcs; for a patch that is not a rectangle, the texel
// scale) did not change is not mapped again: computeAtlas' fill and seam rounds probe the maps
// of sizes that differ only on the components the new visible arcs or the new scale touch, and
// its full map of the chosen round starts from that round's probe. The maps are the same as
// without the cache (a patch's map depends only on those lengths, the options and the layout):
// a probe copies a patch from an earlier probe when it lowered it, or held it at its harmonic
// start, at the same probeEnergy side; the full map's pass 1 copies a patch a probe lowered
// (pass 1 is that probe's map) and starts SLIM from the harmonic start of one it held. Up to
// four entries per patch (the oldest replaced). It also keeps each patch's factorized harmonic
// system (its matrix depends on the triangles, the fixed vertices and the 3D weights, not on
// where the sides lie): other sizes (another fill round) and pass 2 only solve it again, with the
// same numbers; without a cache, mapPatches keeps those for its own passes. A cache serves one
// layout object and one set of options (texelsPerUnit, probe, probeEnergy, threads and
// diagonalsByMips apart): given another layout (other patch or face counts) it starts again
// empty, given other options it drops its maps.
class MapCache {
 public:
  MapCache();
  ~MapCache();
  MapCache(const MapCache&) = delete;
  MapCache& operator=(const MapCache&) = delete;
  struct Impl;
  std::unique_ptr<Impl> impl;
};

// \pre layout.validate() is empty, sizes.length has one entry per half-arc and sizing::validate
// holds. With `problem` (the one `sizes` solves), only arcs with a kept arc constraint (invisible
// or x2 cuts) keep their copies in sync; the side vertices of the other arcs (visible cuts) and
// of arcs with one copy on a rectangle (the mesh boundary) slide in the last pass too. Without
// it every arc with two copies is synced. Cost: one sparse LU per patch over its interior
// vertices (once per MapCache), and SLIM iterations (symmetric_dirichlet.h), patches in parallel.
RectangleMaps mapPatches(const LayoutResult& layout, const sizing::SizingResult& sizes,
                         const RectangleMapOptions& options = {},
                         const sizing::SizingProblem* problem = nullptr,
                         MapCache* cache = nullptr);

// The §5 energy of patch p (atlas.h SeamOptions): the 3D-area-weighted mean over its triangles of
// the symmetric Dirichlet energy s1^2 + s2^2 + s1^-2 + s2^-2 of its map scaled to the patch's own
// mean texel density (4: an isometry up to scale; triangles of zero 3D area left out); +infinity
// with a flipped or degenerate UV triangle; 0 for a patch that is not a Rectangle.
double patchEnergy(const HalfedgeMesh& mesh, const RectangleMaps& maps, uint32_t p);

// "" or the first broken invariant: a rectangular patch whose size differs from its side sums,
// a UV outside its patch rectangle, a flipped triangle (non-embeddable patches are counted in
// RectangleMaps::nonEmbeddable, not reported here).
std::string validate(const LayoutResult& layout, const sizing::SizingResult& sizes,
                     const RectangleMaps& maps);

}  // namespace rectatlas::core::param
