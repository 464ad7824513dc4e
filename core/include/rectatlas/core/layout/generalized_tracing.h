// Paper §3.8: tracing the motorcycles of the generalized graph across fenced regions.
//
// Motorcycles spawned at stars (spawning.h) first run their paths to their exits, in spawn
// order. Every inside vertex a route or a star path passes gets virtual turns (patches.h): slots
// 0 and 2 for the path, 1 or 3 for a motorcycle colliding there (one per side). Then all motorcycles advance interleaved, one edge per step, as in the original graph
// (motorcycle_graph.h): a motorcycle reaching a visited vertex stops (head-on or lateral), one
// reaching the mesh boundary stops.
//
// Entering a region. When a motorcycle's straight continuation at a fence vertex a is an inside
// edge of a regular or irregular region Q, it is routed through Q at once (the whole route is
// committed in one step) by Dijkstra over the admissible paths (region_routes.h: straight at
// regular vertices, forks at singular ones, CC edges and turns at regular vertices penalised,
// straightness favoured) to the cheapest admissible end:
//  - an exit at a straight fence vertex b satisfying the traversal condition: zero accumulated
//    turns along the fence from a to b, the motorcycle's own turns included, i.e. unwrapped
//    orientation difference 2 along the counter-clockwise route (v - 2 along the clockwise one).
//    For irregular regions the route is the one that passes no exit of the star's paths. An exit
//    at a concave fence vertex, onto the fence, counts its own turn the same way;
//  - a collision with the trail of a motorcycle whose orientation in Q is i +- 1 (mod v), i the
//    entering one's (Fig. 9b): lateral, the entering motorcycle stops.
// The entry orientation i is that of the fence halfedge whose inward normal is the motorcycle's
// direction (at a straight vertex the fence halfedge leaving a; at a concave vertex, reached along
// the fence, the fence halfedge it would have crossed).
//
// Fallbacks, counted: when no admissible route exists, a motorcycle entering at a straight fence
// vertex stops there and two stopping motorcycles leave along the fence in both directions
// (Fig. 10); they are traced like all others (and may need stopping pairs of their own, up to
// maxStoppingDepth). A motorcycle that came along the fence to a concave fence vertex stops there
// too; the bar of its T is the other fence edge and the inside edge opposite it, a stopping
// motorcycle routed into Q as if it had come along that fence edge (no fallback of its own).
// Collisions inside a region must cut it into four-sided parts: the orientation test of Fig. 9b
// plus an exact count of fence turns between the entry and the trail's fence ends. Where that
// count is not available (trails with a concave end) the collision is refused, except for the
// concave stoppers, which as a last try accept the orientation test alone (counted as
// optimisticRoutes; a wrong guess shows as a non-rectangular patch, repaired by layout.h's
// dissolve_invalid). Where none of this is possible Q is reported for the dissolve fallback, which the caller
// (layout.h) applies before tracing again from scratch.
#pragma once

#include <cstdint>
#include <vector>

#include "rectatlas/core/layout/motorcycle_graph.h"
#include "rectatlas/core/layout/patches.h"
#include "rectatlas/core/layout/spawning.h"

namespace rectatlas::core::layout {

struct GeneralizedTraceOptions {
  bool stoppingMotorcycles = true;  // the Fig. 10 fallback; false: dissolve at once
  uint8_t maxStoppingDepth = 4;     // stopping motorcycles of stopping motorcycles, at most
  double ccPenalty = 100;           // route cost of a CC edge (region_routes.h)
  double turnPenalty = 4;           // route cost of a turn at a regular vertex (region_routes.h)
};

struct GeneralizedTraceReport {
  uint32_t regionTraversals = 0;  // routes through a region to an exit
  uint32_t regionCollisions = 0;  // routes ending in a lateral collision inside a region
  uint32_t stoppingPairs = 0;     // Fig. 10 fallbacks taken
  uint32_t failedRoutes = 0;      // routes with no admissible end
  uint32_t failedConcave = 0;     // of those, entered at a concave fence vertex: dissolve
  uint32_t failedStopping = 0;    // of those, stopping motorcycles past the depth: dissolve
  uint32_t optimisticRoutes = 0;  // concave stoppers' collisions on the orientation test alone
  // Regions where a stopping pair was set (sorted, unique): layout.h's dissolve_stopping trial.
  std::vector<uint32_t> stoppingRegions;
};

struct GeneralizedGraph {
  MotorcycleGraph graph;           // traced edges, spawn halfedges, omitted vertices, counts
  GeneralizedTraceReport trace;
  VirtualTurns virtualTurns;       // for extractPatches (patches.h)
  std::vector<uint32_t> dissolve;  // regions to dissolve (sorted, unique)
};

// Traces the generalized graph. Cost O(V + E) plus the routes, each O(region size).
// router (optional, built with options' penalties) lends its scratch arrays.
GeneralizedGraph traceGeneralizedGraph(const LayoutMesh& layoutMesh, const FencedRegions& regions,
                                       const SpawnPlan& plan, const GeneralizedTraceOptions& options = {},
                                       RegionRouter* router = nullptr);

}  // namespace rectatlas::core::layout
