// Paper §3.9 (patch extraction) and §3.10 (subdivision reversal), plus the layout graph of §4.1.
//
// The graph is the set of traced edges plus every mesh boundary edge. Patches are the classes of
// faces connected across edges not in the graph (a flood fill, seeded face by face in index order,
// so patch numbers are deterministic). Each patch's boundary is traced as closed halfedge loops
// (one per boundary component: patches with several loops are kept and reported, never lost).
// Walking a loop around a vertex w from one graph halfedge to the next sweeps k faces of the patch:
// the patch turns there by 2 - k quarter turns, so k = 1 is a corner, k = 2 straight, k >= 3
// concave. On the mesh boundary this is the same count with the missing (virtually padded, §3.5)
// faces outside: a corner of a flat grid sweeps one face.
//
// Layout nodes are the graph vertices of graph degree != 2 and every vertex where some patch has a
// corner or a concave turn; arcs are the maximal chains of graph edges between nodes (a closed
// chain without any node is one arc, closed, whose first vertex is made a node). A patch side is
// the run of loop halfedges between two consecutive corners, and a chain of arcs; nodes inside a
// side are its T-nodes.
//
// Virtual turns (Gmcg, §3.8). Inside a fenced region a route may pass a singular vertex, where
// faces swept do not tell the layout's turn: the paper treats the route as straight there. A
// VirtualTurns gives such vertices a virtual valence n and their graph halfedges slots in
// 0..n-1 (counter-clockwise); a loop step from h to g at such a vertex then sweeps
// (slot(twin h) - slot(g)) mod n virtual faces (n for a dead end) instead of the faces between
// them. Routes get n = 4 with their two halfedges at slots 0 and 2 and a collider at 1 or 3; a
// star's start gets the region's valence with each path at its exit orientation (spawning.h).
//
// §3.10: CC edges no motorcycle used are dissolved, i.e. simply not in the graph; the kept ones
// are counted. An original face whose refined quads all lie in one patch belongs to that patch; an
// original face crossed by a kept CC edge is split between patches, and is then reported by its
// refined quads (originalFacePatch = kSplitFace; the refined faces keep their patch).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "rectatlas/core/layout/refinement.h"

namespace rectatlas::core::layout {

inline constexpr uint32_t kSplitFace = kInvalidIndex - 1;

struct PatchLoop {
  uint32_t first = 0, count = 0;  // into PatchLayout::loopHalfedges / loopSweep
};

struct PatchSide {
  uint32_t loop = 0;              // index into PatchLayout::loops
  uint32_t first = 0, count = 0;  // loop halfedges (contiguous: loops start after a corner)
  uint32_t firstArc = 0, arcCount = 0;  // into PatchLayout::sideArcs
};

struct Arc {
  uint32_t first = 0, count = 0;  // into PatchLayout::arcHalfedges, a directed chain
  uint32_t ccEdges = 0;           // kept CC edges on it
  bool closed = false;            // a cycle with no node of its own
};

struct Patch {
  uint32_t firstFace = 0, faceCount = 0;      // layout faces, into PatchLayout::faces
  uint32_t firstLoop = 0, loopCount = 0;      // into PatchLayout::loops
  uint32_t firstCorner = 0, cornerCount = 0;  // corner vertices in loop order, into corners
  uint32_t firstSide = 0, sideCount = 0;      // into PatchLayout::sides
  uint32_t concaveTurns = 0;  // quarter turns the other way (0 on a rectangle)
  uint32_t tNodes = 0;        // nodes inside its sides
  bool open = false;          // a loop runs along the mesh boundary
  // One loop, four corners, no concave turn: a topological rectangle.
  bool rectangular() const { return loopCount == 1 && cornerCount == 4 && concaveTurns == 0; }
};

struct PatchLayout {
  // Per layout-mesh element.
  std::vector<uint8_t> edgeInGraph;   // traced or mesh boundary
  std::vector<uint32_t> edgeArc;      // arc of a graph edge, else kInvalidIndex
  std::vector<uint8_t> vertexIsNode;
  std::vector<uint32_t> facePatch;

  std::vector<Patch> patches;
  std::vector<uint32_t> faces;          // layout faces grouped by patch
  std::vector<PatchLoop> loops;
  std::vector<uint32_t> loopHalfedges;  // each loop: patch face on the left, head(i) = tail(i + 1)
  std::vector<uint32_t> loopSweep;      // faces swept at the head of each loop halfedge (virtual
                                        // faces at a VirtualTurns vertex)
  std::vector<uint32_t> corners;        // vertices
  std::vector<PatchSide> sides;
  std::vector<uint32_t> sideArcs;       // 2 * arc + (1 when the side runs against the arc)
  std::vector<Arc> arcs;
  std::vector<uint32_t> arcHalfedges;

  // §3.10, in terms of the input mesh.
  uint32_t ccEdgesKept = 0;
  std::vector<uint32_t> originalFacePatch;  // per input face: its patch, or kSplitFace
  uint32_t splitOriginalFaces = 0;

  uint32_t nonRectangularPatches() const;
};

struct VirtualTurns {
  std::vector<uint8_t> vertexValence;  // per vertex: virtual valence, 0 = count faces
  std::vector<int8_t> halfedgeSlot;    // per outgoing halfedge of such a vertex, -1 = none
};

// Extracts patches, loops, corners, arcs and sides. edgeTraced: one byte per layout edge;
// virtualTurns optional (Gmcg). Cost O(V + E + F).
PatchLayout extractPatches(const LayoutMesh& layoutMesh, const std::vector<uint8_t>& edgeTraced,
                           const VirtualTurns* virtualTurns = nullptr);

// Working arrays of extractPatches and findSideChords (per halfedge, edge, vertex), kept between
// calls so that repeated extractions on one layout mesh (layout.h's rounds and track removal
// runs) allocate nothing proportional to the mesh. Holds no result: any scratch, any state.
struct PatchScratch {
  std::vector<uint8_t> onLoop;
  std::vector<uint32_t> degree, arcHalfedgeOfEdge, posOf, sideOf;
};

// The same extraction into `out`, whose storage is reused (its previous contents are replaced
// entirely: the result equals extractPatches').
void extractPatches(const LayoutMesh& layoutMesh, const std::vector<uint8_t>& edgeTraced,
                    const VirtualTurns* virtualTurns, PatchLayout& out, PatchScratch& scratch);

// Side chords ("ears"): an edge inside a rectangular patch (not in the graph) whose two ends
// lie on one side of the patch (a side's corners count as on it). The side detours round the
// faces between the chord and the side (one quad with three edges on the side and its fourth the
// chord, or nested ones), and a map that keeps the side straight squashes them all onto its line
// (rectangle_map.h: zero or flipped UV area). Virtual turns (Gmcg) make them: a route passing a
// singular vertex is straight by its slots while its real faces turn round the ear. Ends are
// taken per local vertex (a vertex the loop passes twice has one class of face corners each).
struct SideChord {
  uint32_t patch = 0, edge = 0, side = 0;  // side: into PatchLayout::sides
};
// Cost O(E + loop halfedges).
std::vector<SideChord> findSideChords(const PatchLayout& layout, const LayoutMesh& layoutMesh);
// The same with reused working arrays; firstOnly stops at the first chord found (the same first
// chord; enough to know whether there is one).
std::vector<SideChord> findSideChords(const PatchLayout& layout, const LayoutMesh& layoutMesh,
                                      PatchScratch& scratch, bool firstOnly = false);

// Names the first broken invariant, or returns "": every face in exactly one patch, patches
// connected and maximal across untraced edges, loops closed and covering every boundary halfedge
// of their patch, every closed patch (no mesh boundary on its loops) a rectangle, every side a
// chain of arcs between corners, every kept CC edge on an arc, no side chord in a rectangle
// (findSideChords), the original faces split only by kept CC edges. Open patches may be
// non-rectangular (the mesh boundary is fixed, §5 packs them by their bounding rectangle): they
// are counted by nonRectangularPatches(), not rejected.
std::string validate(const PatchLayout& layout, const LayoutMesh& layoutMesh);

}  // namespace rectatlas::core::layout
