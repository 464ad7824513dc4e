// Paper §3.3 (fenced regions) and §3.6 (their identification), with §3.5's virtual boundary
// padding, on the pure-quad layout mesh (refinement.h).
//
// Singularities. A vertex is singular (irregular) when it is interior with valence != 4 or on the
// mesh boundary with other than 2 faces: §3.5 pads the boundary with one implicit layer of faces,
// so a boundary vertex with k faces is an interior vertex with k + 2 faces of the padded mesh.
//
// A fenced region is a set of layout faces. Its boundary is walked as loops with the region on
// the left (as patches.h walks patches); a loop step at vertex w sweeps the region faces between
// two consecutive boundary halfedges. With the padding implicit:
//  - a loop vertex between two mesh-boundary halfedges has all of its faces in the region: it is
//    inside the padded region (its padded faces are in too) and turns by 0;
//  - every other loop vertex is on the fence and must be regular (valid region), and turns by
//    2 - (faces swept): +1 convex, 0 straight, -1 concave. On the mesh boundary this counts the
//    padded face outside, as §3.3's v = n_e - n_v does.
// The valence v is the sum of turns along the fence loop, the loop that has at least one edge off
// the mesh boundary. Loops made only of mesh-boundary edges are holes inside the region, filled
// virtually: their vertices are inside. A region is valid when it is edge-connected, has exactly
// one fence loop, no vertex twice on it (a disk), and only regular vertices on its fence. Fence
// halfedges get orientations by accumulated turns (§3.7), kept unwrapped (integers along the loop
// from 0 at the first loop halfedge; the value after the whole loop is v).
//
// Identification (§3.6):
//  1. Initialization: every singular vertex not yet inside a region seeds a region with its
//     one-ring; while invalid, the one-rings of singular (or pinched) fence vertices are added,
//     regions touched are absorbed, and inner fence loops are filled when small. Past T_max (or
//     with no fence left, or valence < 2) the region is given up: every singular vertex it
//     gathered becomes a degenerate region, whose one-ring no region may take afterwards.
//  2. Merging by expansion: irregular regions grow one face at a time, globally the face whose
//     centroid is closest to its region's start point first, while the area stays <= T_max.
//     Reaching a face of another irregular region, the two merge when the union is valid, within
//     T_max, of valence >= 2, and their valence defects (4 - v) have opposite signs (the merge
//     reduces |defect|, as the authors' candidate links do, METHOD-NOTES). A regular result stops.
//     The T_max test (mergeShrunkCap, ours): when the two grown areas sum to more than T_max, the
//     union is shrunk back first (step 3's rule, from the growing region's start) and merged if
//     what is left fits; the merged region is that shrunk union and may grow again. §3.6 caps the
//     summed area, but both regions have grown towards each other by the time they touch and
//     step 3 undoes the growth that made no contact, so the summed cap refused pairs whose final
//     region is well under T_max: two singularities d faces apart touch when each has grown about
//     d / 2 faces around it. On the corpus (layout_corpus_table.sh, rectatlas layout
//     --merge-cap shrunk against summed): t2q_bunny_hr_33k 1,178 -> 768 patches,
//     qf_stanford_bunny_holes_4k 89 -> 75, fandisk_quads 11 -> 6, suzanne 44 -> 34,
//     qf_armadillo_10k 142 -> 124, fg_testpilot 340 -> 342, valid on all 24 meshes. Off by
//     default for now. The packer's variants (pack/max_rects.h, PackOptions::variantLimit 256:
//     spot_quadrangulated's 14 patches fill 0.768 -> 0.913 of 512 x 512) and track removal's
//     size cap (track_removal.h, LayoutOptions::maxPatchSide kAtlasMaxPatchSide: fandisk_quads'
//     longest patch stopped the fill at 0.584; 7 patches, 0.903) pass AtlasCorpus with it on,
//     but turned on together in the atlas commands they failed two tests of the whole suite
//     (BakeAll.DefaultSceneGivesTheWholeFolder: bake-all's patch count is no longer `rectatlas
//     layout`'s; VerifyCli.BunnyAtMipLevelTwoVerifiesAndFailsWithoutPads: a band at l = 2).
//  3. Shrinking back: faces are removed from the boundary, farthest from the start point first,
//     while the region stays valid with the same valence and the same singular vertices inside.
//  4. Convexifying (ours): a concave fence vertex takes the one outside face it has, when the
//     region stays valid with the same valence, singularities and area <= convexifyTmax x
//     T_max, one face at a time up to convexifyPasses faces per region: fewer motorcycles
//     running along a fence into a concave corner (generalized_tracing.h), where a route that
//     fails dissolves the region. On t2q_bunny_hr_33k, 4 faces per region within T_max left
//     986 of its 1,248 degenerate singularities to dissolved regions (396 of 486 route failures
//     at concave entries); all corners within 1.5 T_max: 2,127 -> 1,032 patches.
//  5. Re-identification (ours, reidentifyRegions, called by layout.h after a dissolve): the
//     singular vertices of a dissolved region seed steps 1-4 again at a smaller T_max instead
//     of all staying degenerate; once the fallback cascade settles, every degenerate vertex
//     seeds once more at the full T_max and only the regular regions found are kept (groups of
//     total defect 0, METHOD-NOTES' group merge restricted to what the expansion reaches).
//  An irregular region left with a single singular vertex inside is exactly that vertex's
//  degenerate region (its valence is the vertex's padded valence, its straight lines the same):
//  it is stored as degenerate, which is not a fallback.
#pragma once

#include <cstdint>
#include <vector>

#include "rectatlas/core/layout/refinement.h"

namespace rectatlas::core::layout {

enum class RegionKind : uint8_t {
  Regular = 0,     // v = 4: motorcycles cross it, nothing spawns
  Irregular = 1,   // v != 4: spawns from one internal start vertex (spawning.h)
  Degenerate = 2,  // one singular vertex, no faces
  Dissolved = 3,   // dissolved by a fallback; its singular vertices got degenerate regions
};

struct FencedRegionOptions {
  double tmax = 20;       // T_max, in multiples of the average input face area (§3.6)
  bool merge = true;      // merging by expansion (§3.6); false: initialization and shrinking only
  bool shrink = true;     // shrinking back (§3.6)
  bool mergeShrunkCap = false;  // merging: T_max on the union shrunk back (step 2); false: §3.6's
                                // summed area of the two grown regions
  uint32_t maxInitSteps = 256;  // growth steps of one initialization before it is given up
  // Re-identification after the dissolve fallback (layout.h): the singular vertices of a
  // dissolved region of generation g < resplitGenerations seed new regions (generation g + 1)
  // with T_max scaled by resplitScale^(g + 1). 0: dissolved regions stay degenerate.
  //
  //
  // On by default, with regularizePasses 1 and convexifying every corner within 1.5 T_max:
  // t2q_bunny_hr_33k 2,424 -> 1,178 patches (mcg 15,345: 13x; bench_layout). They were off for a
  // while because downstream failed: t2q_stanford_bunny_37k's patch 588 flipped 4 triangles (two
  // nested ears: side chords, which validate() now rejects and layout.h dissolves; 952 -> 1,178
  // patches on t2q_bunny_hr_33k), and spot_control_mesh's default scene (5 patches) failed verify
  // at a T-node, whose band took a silhouette of one chart over itself for a seam (verify_band.h).
  uint8_t resplitGenerations = 2;
  double resplitScale = 0.5;
  uint8_t regularizePasses = 1;
  uint32_t convexifyPasses = 1024;  // concave fence corners filled per region, at most
  double convexifyTmax = 1.5;       // area cap of convexifying, in multiples of T_max
};

struct FencedRegion {
  RegionKind kind = RegionKind::Degenerate;
  int32_t valence = 0;
  uint32_t vertex = kInvalidIndex;          // degenerate: its singular vertex
  uint32_t firstFace = 0, faceCount = 0;    // into FencedRegions::faces
  uint32_t firstLoop = 0, loopCount = 0;    // fence loop, into loopHalfedges / loopOrientation
  uint32_t singularities = 0;               // singular vertices inside (1 for degenerate)
  double area = 0;
  uint8_t generation = 0;  // 0: identification; g + 1: re-identified from a dissolved one of g
};

struct FencedRegionsReport {
  uint32_t singularities = 0;        // singular layout vertices (interior + padded boundary)
  uint32_t regular = 0, irregular = 0, degenerate = 0;  // alive regions by kind
  uint32_t initGivenUp = 0;          // initializations dissolved into degenerate regions
  uint32_t merges = 0;               // pairs merged by expansion
  uint32_t shrunkMerges = 0;         // of them, over T_max summed, within it shrunk (mergeShrunkCap)
  uint32_t expansions = 0;           // faces taken by expansion (before shrinking)
  uint32_t shrunkFaces = 0;          // faces removed by shrinking
  uint32_t convexified = 0;          // faces added at concave fence corners
  uint32_t loneIrregular = 0;        // irregular regions stored as degenerate (one singularity)
  uint32_t dissolved = 0;            // regions dissolved by fallbacks (layout.h)
  uint32_t reidentified = 0;         // regions re-identified from dissolved ones' singularities
};

struct FencedRegions {
  std::vector<FencedRegion> regions;
  std::vector<uint32_t> faces;            // region faces grouped by region (dissolved: stale)
  std::vector<uint32_t> loopHalfedges;    // fence loops, region on the left, head(i) = tail(i+1)
  std::vector<int32_t> loopOrientation;   // unwrapped orientation of each loop halfedge (§3.7)
  std::vector<int8_t> loopTurn;           // turn at the head of each loop halfedge
  std::vector<uint32_t> faceRegion;       // per layout face: its region, or kInvalidIndex
  std::vector<uint32_t> vertexRegion;     // per vertex: the region it is inside (or degenerate)
  std::vector<uint32_t> halfedgeLoop;     // per halfedge: its index in loopHalfedges, or invalid
  std::vector<uint8_t> vertexSingular;    // per vertex
  std::vector<double> faceAreas;          // per layout face
  double tmaxArea = 0;                    // T_max in area units
  FencedRegionsReport report;

  // The loop position of region r's fence halfedge leaving w, or kInvalidIndex.
  uint32_t loopOut(const HalfedgeMesh& m, uint32_t r, VertexId w) const;
  // The position before p on its region's loop.
  uint32_t loopPrev(uint32_t r, uint32_t p) const {
    const FencedRegion& R = regions[r];
    return p == R.firstLoop ? R.firstLoop + R.loopCount - 1 : p - 1;
  }
  void recount();
};

// Region shape analysis (used by identification, spawning tests and the fallbacks).
enum class RegionProblem : uint8_t { None, Disconnected, Annulus, Pinch, IrregularFence, NoFence };

struct RegionShape {
  RegionProblem problem = RegionProblem::None;
  int32_t valence = 0;
  std::vector<uint32_t> loop;       // the fence loop (region on the left)
  std::vector<int8_t> turn;         // at the head of each loop halfedge
  std::vector<int32_t> orientation; // unwrapped, orientation[0] = 0
  std::vector<uint32_t> blockers;   // singular or pinched fence vertices
  std::vector<uint32_t> innerLoopSeeds;  // a halfedge of every fence loop after the first
  uint32_t singularInside = 0;
  bool valid() const { return problem == RegionProblem::None; }
};

// Analyzes the region made of `faces` (distinct layout faces). Cost O(faces) after an O(V + F)
// allocation per analyzer.
class RegionAnalyzer {
 public:
  RegionAnalyzer(const HalfedgeMesh& mesh, const std::vector<uint8_t>& singular);
  const RegionShape& analyze(const uint32_t* faces, uint32_t count);
  const RegionShape& analyze(const std::vector<uint32_t>& f) {
    return analyze(f.data(), static_cast<uint32_t>(f.size()));
  }
  bool inLast(uint32_t f) const { return faceMark_[f] == stamp_; }  // member of the last region

 private:
  bool regionBoundary(HalfedgeId h) const;
  const HalfedgeMesh& m_;
  const std::vector<uint8_t>& singular_;
  std::vector<uint32_t> faceMark_, faceSeen_, vertexMark_, halfedgeMark_;
  uint32_t stamp_ = 0;
  std::vector<uint32_t> stack_, loop_;
  std::vector<uint32_t> sweep_;
  RegionShape shape_;
};

// Singular layout vertices (see the header comment).
std::vector<uint8_t> singularVertices(const HalfedgeMesh& mesh);

// §3.6: identifies the fenced regions of the layout mesh. Cost about O(F log F + regions x
// region size^2) for the shrinking; regions are capped by T_max.
FencedRegions identifyFencedRegions(const LayoutMesh& layoutMesh, const FencedRegionOptions& options = {});

// The dissolve fallback (§3.7, §3.8): region r becomes Dissolved, its faces free, and every
// singular vertex inside it a new degenerate region (of r's generation).
void dissolveRegion(FencedRegions& regions, const HalfedgeMesh& mesh, uint32_t r);

// Re-identification (ours, after the dissolve fallback): instead of leaving every singular
// vertex of a dissolved region degenerate, the vertices `seeds` (degenerate, as dissolveRegion
// left them) seed new regions by the same initialization, merging, shrinking and convexifying,
// with T_max scaled by tmaxScale, on faces no live region holds and off the one-rings of the
// other degenerate vertices. New regions are appended (ids of the others stay valid) with
// `generation`; a seed that ends inside one has its degenerate region marked Dissolved (not
// counted in report.dissolved). Returns the number of new regions (also added to
// report.reidentified). Cost O(V + F) plus the identification of the seeds' neighbourhoods.
uint32_t reidentifyRegions(FencedRegions& regions, const LayoutMesh& layoutMesh,
                           std::vector<uint32_t> seeds, double tmaxScale, uint8_t generation,
                           bool regularOnly, const FencedRegionOptions& options);

}  // namespace rectatlas::core::layout
