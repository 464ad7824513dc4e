// Paper §3.7: spawning motorcycles at degenerate and irregular fenced regions (fenced_regions.h).
//
// Degenerate regions spawn as in the original graph (motorcycle_graph.h): Eppstein's reduced
// spawning, ceil(n/2) of n motorcycles around an interior vertex with the rotation whose omitted
// edges are best covered from the far end, every second interior edge around a boundary vertex.
//
// Irregular regions of valence v need one internal start vertex and v exits. Every inside vertex
// of valence n >= v (not on a hole) is a candidate start; from each of its outgoing edges the
// router (region_routes.h: straight at regular vertices, forking at singular ones, turning at
// regular ones only at turnPenalty) finds the cheapest path to an exit of every orientation
// class, an exit being a straight fence vertex left along its one outward edge. Then v of the n
// edges, in counter-clockwise order, get the classes k0, k0 + 1, ... (mod v), every choice
// tried: the exits must satisfy §3.7's two consistency conditions, distinct orientations and the
// same counter-clockwise order as around the start (Fig. 8), which spawnOrderConsistent() checks;
// consecutive exits must moreover be one turn apart along the fence (unwrapped orientation gap
// 1), so that every sector between two paths is four-sided; and the paths must be
// vertex-disjoint. The cheapest valid choice over all candidates wins (ties: the first found, in
// face order). This is the paper's exhaustive search in the form METHOD-NOTES describes (paths
// traced per orientation, then an ordered choice), with the cheapest path per (edge, class) only.
//   The start gets virtual turns (patches.h): its spawned paths sit at the slots of their exit
// classes, so a patch between two consecutive paths of class gap g turns by 2 - g there, as
// around an ordinary valence-v vertex, whatever the start's real valence.
//   Path cost: kCcPenalty per CC edge, the straightness deviation 1 - cos(angle) per step and
// the turn penalty (region_routes.h). The reduced spawning keeps every second path (ceil(v/2),
// all of them for v <= 2) with the cheapest rotation. A region with no valid start is reported
// for the dissolve fallback (layout.h).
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
  // Same plan, less work: mesh tables kept in the StartCache across calls, and a region whose
  // fence lacks a straight vertex of some orientation class is unspawnable at once (every choice
  // needs one exit per class). false: the search of every candidate, as before.
  bool shortcuts = true;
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
// It also keeps what depends on the mesh alone (layout.h's incremental rounds): the straight
// line partner of every halfedge leaving a singular vertex, computed on first use, and the
// connected components of the faces.
struct StartCache {
  struct Entry {
    uint32_t vertex = kInvalidIndex;  // invalid: no consistent start
    std::vector<SpawnPath> paths;     // first relative to halfedges
    std::vector<uint32_t> halfedges;
  };
  std::vector<uint8_t> state;  // per region: 1 when searched
  std::vector<Entry> entries;
  std::vector<uint32_t> linePartner;    // per halfedge; kUnknownPartner until computed
  std::vector<uint32_t> faceComponent;  // per face, empty until computed
  uint32_t components = 0;
  static constexpr uint32_t kUnknownPartner = kInvalidIndex - 1;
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
