// Paper §3.7: spawning motorcycles at degenerate and irregular fenced regions (fenced_regions.h).
//
// Degenerate regions spawn as in the original graph (motorcycle_graph.h): Eppstein's reduced
// spawning, ceil(n/2) of n motorcycles around an interior vertex with the rotation whose omitted
// edges are best covered from the far end, every second interior edge around a boundary vertex.
//
// Irregular regions of valence v need one internal start vertex and v exits. The start is an
// inside vertex of valence v; from each of its outgoing edges a path runs straight (the regular
// inside vertices leave no choice) until it reaches the fence at a straight fence vertex, where
// it exits along that vertex's one outward edge. A path may not meet a singular vertex, a hole,
// another path or itself. The exits must satisfy §3.7's two consistency conditions, distinct
// orientations and the same counter-clockwise order as around the start (Fig. 8), which
// spawnOrderConsistent() checks; the start is also required to be a star of the region in the
// strict sense that consecutive exits are one turn apart along the fence (unwrapped orientation
// gap 1), which makes every sector between two paths free of net singularity. That is what lets
// the combinatorial corners of patches.h agree with the paper's: a sector's patch turns by one at
// the start, as around an ordinary valence-v vertex.
//   Why no branching at irregular inside vertices (the paper forks there): a path through a
// singular vertex w turns by 2 - k on a side sweeping k faces at w, so the patch on one side gets
// an extra corner or a concave turn, which the combinatorial rectangle test of patches.h rejects.
// Straight paths through regular vertices keep the layout valid by construction.
//   Paths are ranked by cost: kCcPenalty per CC edge plus the straightness deviation
// sum(1 - cos(turn angle)) between consecutive edges; the cheapest valid start wins (ties: the
// lowest vertex index). The reduced spawning keeps every second path (ceil(v/2), all of them for
// v <= 2) with the cheapest rotation. A region with no valid start is reported for the dissolve
// fallback (layout.h).
#pragma once

#include <cstdint>
#include <vector>

#include "rectatlas/core/layout/fenced_regions.h"
#include "rectatlas/core/layout/region_routes.h"

namespace rectatlas::core::layout {

struct SpawningOptions {
  bool reducedSpawning = true;          // Eppstein's variation (§3.1), at stars too
  bool artificialSingularities = true;  // one per closed component that spawns nothing
  double ccPenalty = 100;               // path cost of one CC edge (METHOD-NOTES: 100)
  double turnPenalty = 4;               // path cost of a turn at a regular vertex (region_routes.h)
};

struct Spawn {
  uint32_t vertex = kInvalidIndex;    // spawn vertex (a degenerate region or a star's start)
  uint32_t halfedge = kInvalidIndex;  // first halfedge
  uint32_t path = kInvalidIndex;      // a star's path (into SpawnPlan::paths), else invalid
};

struct SpawnPath {
  uint32_t region = kInvalidIndex;
  uint32_t first = 0, count = 0;      // into SpawnPlan::pathHalfedges, from the start to the exit
  uint32_t exitLoop = kInvalidIndex;  // loop position of the fence halfedge into the exit vertex
  int32_t orientation = 0;            // its unwrapped orientation
  double cost = 0;
};

struct RegionStart {
  uint32_t region = kInvalidIndex, vertex = kInvalidIndex;
  uint32_t firstPath = 0, pathCount = 0;  // all v paths, counter-clockwise around the start
};

struct SpawnReport {
  uint32_t starts = 0;                   // irregular regions with a start
  uint32_t motorcycles = 0;
  uint32_t omittedMotorcycles = 0;
  uint32_t artificialSingularities = 0;
};

struct SpawnPlan {
  std::vector<Spawn> spawns;
  std::vector<SpawnPath> paths;
  std::vector<uint32_t> pathHalfedges;
  std::vector<RegionStart> starts;
  std::vector<uint32_t> regionStart;     // per region: index into starts, or kInvalidIndex
  std::vector<uint32_t> unspawnable;     // irregular regions without a valid start
  std::vector<uint8_t> vertexOmitted;    // per vertex: reduced spawning left one out
  SpawnReport report;
};

// §3.7's consistency conditions for k exits listed counter-clockwise around the start: the
// orientations are distinct modulo v and, like the exits' positions along the fence loop, in
// cyclically increasing order. Fig. 8 (left) violates the second.
bool spawnOrderConsistent(int32_t valence, const int32_t* orientations, const uint32_t* positions,
                          uint32_t k);

// The stars found so far, per region id (regions only ever get appended or dissolved, so ids
// stay valid across the retraces of layout.h): a fallback round does not search them again.
struct StartCache {
  struct Entry {
    uint32_t vertex = kInvalidIndex;  // invalid: no consistent start
    std::vector<SpawnPath> paths;     // first relative to halfedges
    std::vector<uint32_t> halfedges;
  };
  std::vector<uint8_t> state;  // per region: 1 when searched
  std::vector<Entry> entries;
};

// Plans every motorcycle: degenerate regions, stars of irregular regions, artificial
// singularities. fullSpawn (optional, per vertex) switches reduced spawning off there (the
// respawn fallback); cache (optional) keeps star searches between calls; router (optional, built
// with options' penalties) lends its scratch arrays, which are O(halfedges) to allocate. Cost O(V + E) plus
// one Dijkstra per outgoing edge of every candidate start of every irregular region.
SpawnPlan planSpawning(const LayoutMesh& layoutMesh, const FencedRegions& regions,
                       const SpawningOptions& options = {},
                       const std::vector<uint8_t>* fullSpawn = nullptr, StartCache* cache = nullptr,
                       RegionRouter* router = nullptr);

}  // namespace rectatlas::core::layout
