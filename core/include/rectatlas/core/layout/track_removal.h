// Removing redundant tracks from a traced motorcycle graph (the post-pass METHOD-NOTES describes
// for the authors' code in place of §3.8's "re-choose the spawned subset"; the patches are then
// extracted again, §3.9). Applied in both layout modes (layout.h).
//
// A track here is a chain of graph edges between two layout nodes whose inner vertices have graph
// degree 2 and are straight for the patches on both sides (an arc of patches.h, recomputed as the
// graph shrinks). Removing it merges the patch PL on its left and the patch PR on its right. The
// rule, exact for topological rectangles (patches.h counts turns as faces swept, or virtual faces
// at a VirtualTurns vertex): the chain may go when
//  - PL != PR and both are rectangles (open ones too: the merge stays a rectangle);
//  - at both of its ends a and b the chain is a whole side of both patches: PL and PR each sweep
//    exactly one face there (a corner of each), so the merged patch sweeps two (straight) and
//    keeps the 4 + 4 - 4 = 4 other corners with no concave turn. This is the paper's "nothing
//    depends on it": no T-node ends on the chain (it would be a node inside it, where one side is
//    straight), and each end is a T-node on a straight line, a crossing, a corner of the boundary
//    or a point of the boundary (§3.5's padded face counts as in patches.h);
//  - a and b are distinct and each keeps graph degree >= 2 (no dangling edge is left);
//  - with the size cap (maxPatchSide > 0, ours; LayoutOptions::maxPatchSide), the merge does
//    not lengthen the patch past S = maxPatchSide x sqrt(the mesh's 3D area): the merged extent
//    across the chain, (A_L + A_R) / l (3D areas, l the chain's 3D length, a whole side of
//    both), is at most max(S, l). A patch longer than the side of the atlas at its texel scale
//    does not fit, and the fill's scale sqrt(fill W H / area) gives a square atlas W = H a side
//    of sqrt(area / fill) in 3D units: fandisk_quads' shrunk-cap layout (6 patches, one 241 x
//    600 at 55 texels per unit) filled 512 x 512 to 58% at most; with the cap (7 patches) 90%.
//    Blocked removals are counted (sizeCapped).
// PL and PR may meet elsewhere too (along another chain, at a vertex): the chain is once on each
// contour, so the merged contour is one loop, and two disks glued along one boundary segment
// are a disk once cut along the graph edges that remain (a tube cut along one line is a
// rectangle; the atlas splits vertices along graph edges inside a patch, rectangle_map.h).
// Removal never breaks validate(): every patch stays a topological rectangle (or keeps its
// non-rectangular open shape untouched). Singular vertices that end up inside a merged patch have
// zero net index (its boundary turns by four corners), as inside a regular fenced region.
//
// Order. Removing a chain makes the wedges at its ends straight, so a removable chain that
// shares a corner wedge with it can no longer go: that chain is a conflict. Candidates go in
// levels of conflicts, least first: a pass over the arcs of the extracted layout (in `order`)
// removes the chains with no removable chain in conflict, the next pass those with at most one,
// then two, then any. Removing one chain can only change the tests of chains ending at its ends:
// those are queued and tested at once at the same level, so the last pass reaches a maximal
// removal. The result is deterministic; which maximal set is reached depends on the order.
#pragma once

#include <cstdint>
#include <vector>

#include "rectatlas/core/layout/patches.h"

namespace rectatlas::core::layout {

enum class TrackOrder : uint8_t {
  ArcIndex = 0,     // arcs in index order (the extraction's node order)
  LongestFirst = 1, // longer chains first (ties: arc index)
  ShortestFirst = 2,
};

struct TrackRemovalReport {
  uint32_t removedTracks = 0;  // chains removed (each merged two patches into one)
  uint32_t removedEdges = 0;   // graph edges on them
  uint32_t tested = 0;         // candidate chains tested
  uint32_t sizeCapped = 0;     // removable chains kept by the size cap (maxPatchSide)
};

// Removes redundant tracks from edgeTraced (one byte per layout edge, as for extractPatches),
// given the layout L extracted from it with the same virtualTurns. Returns the report; the
// caller extracts the patches again. Cost O(V + E) plus, per tested chain, its length and the
// perimeters of its two patches.
TrackRemovalReport removeRedundantTracks(const LayoutMesh& layoutMesh, const PatchLayout& L,
                                         std::vector<uint8_t>& edgeTraced,
                                         const VirtualTurns* virtualTurns = nullptr,
                                         TrackOrder order = TrackOrder::ArcIndex,
                                         double maxPatchSide = 0);

// Working arrays of the removal (per halfedge, edge, vertex), kept between calls so that the
// runs of layout.h (several orders, candidates, modes) allocate nothing proportional to the
// mesh. Holds no result.
struct TrackRemovalScratch {
  std::vector<uint8_t> inGraph;
  std::vector<uint32_t> wNext, wPrev, wFaces, degree, edgePass;
};
// The same removal with reused working arrays (same result; test_track_removal compares them).
TrackRemovalReport removeRedundantTracks(const LayoutMesh& layoutMesh, const PatchLayout& L,
                                         std::vector<uint8_t>& edgeTraced,
                                         const VirtualTurns* virtualTurns, TrackOrder order,
                                         TrackRemovalScratch& scratch, double maxPatchSide = 0);

}  // namespace rectatlas::core::layout
