// The layout stage (paper §3): a quad-dominant mesh -> a T-layout of topologically rectangular
// patches. result = computeLayout(mesh, LayoutOptions{}) chains
//   refinement (§3.5, layout/refinement.h)
//   -> Gmcg: fenced regions (§3.3, §3.6, layout/fenced_regions.h), spawning (§3.7,
//      layout/spawning.h), tracing across regions (§3.8, layout/generalized_tracing.h)
//   -> Mcg: the original motorcycle graph (§3.1, layout/motorcycle_graph.h)
//   -> patches and subdivision reversal (§3.9-3.10, layout/patches.h).
//
// Modes. LayoutMode::Gmcg (the default) is the generalized motorcycle graph; LayoutMode::Mcg the
// original one on the refined mesh. A Gmcg run also runs the Mcg mode first and records its patch
// count (mcgPatches), so every report shows both, measured in the same run; the Mcg layout is
// also Gmcg's last-resort fallback.
//
// Fallbacks, each counted in LayoutFallbacks (STYLE.md: never silent).
//  Mcg: reduced spawning (§3.1) may leave a line of edges untraced at both of its ends; when such
//  lines close up (the four vertical edges of a cube, omitted at all eight corners) a patch is an
//  annulus instead of a rectangle. Then every vertex with an omitted motorcycle on the offending
//  patch's loops spawns all of its motorcycles and the graph is traced again ("respawn"), at most
//  maxRespawnRounds times, then with full spawning everywhere.
//  Gmcg, in cascade, each followed by tracing the whole graph again:
//   - dissolve_spawn: an irregular region without a consistent start (§3.7) is dissolved into the
//     degenerate regions of its singularities;
//   - stopping_pairs: a motorcycle with no admissible route through a region stops at its entry
//     and two stopping motorcycles run along the fence (Fig. 10), in the same trace;
//   - dissolve_trace: where that cannot be done (a stopping motorcycle or a concave entry fails),
//     the region is dissolved (§3.8's last strategy) and the graph restarts;
//   - respawn: as in Mcg, omitted motorcycles restored on the loops of non-rectangular patches;
//   - dissolve_invalid: regions with faces in a closed patch that is still not a rectangle are
//     dissolved (the combinatorial check of patches.h is the final judge);
//   - dissolve_chord: regions at a side chord of a rectangle (patches.h findSideChords: a route
//     whose virtual turns are straight while it detours round one or two faces, which a map
//     with straight sides squashes flat) are dissolved, those holding the chord's faces or ends
//     (else every region under the patch); track removal that would make a chord is reverted;
//   - after each dissolve, in the first half of the rounds, the dissolved regions' singular
//     vertices are re-identified (fenced_regions.h reidentifyRegions: T_max x resplitScale^g
//     for generation g <= resplitGenerations), and once the cascade settles every degenerate
//     vertex seeds once more, keeping only regular regions (regularizePasses), then the graph
//     is traced again; counted in report gmcg.reidentified (new regions);
//   - dissolve_stopping (stoppingTrial): a stopping pair (Fig. 10) keeps the graph consistent but
//     adds patches; where a region's singularities as degenerate regions make fewer, the paper's
//     last strategy (dissolve) is the better one. Once the cascade has settled, every region
//     where a stopping pair was set is dissolved and the whole cascade runs again; in each
//     connected component whose patch count drops, those regions stay dissolved (a third run
//     when only some components gain), else the first layout is kept. osd_catmark_car: its four
//     wheels and two discs are slabs one face thick, whose valence-3 corner pairs make abutting
//     valence-2 regions; a star path leaving one along the short side enters the next, where the
//     only zero-turn exit crosses that region's star exit (§3.8: refused), so 63 stopping pairs
//     left 10 patches per wheel where the Mcg graph has 2;
//   - mcg_layout: after maxGmcgRounds rounds, or if validate() still fails, the Mcg layout is used
//     and every region is dissolved (never seen on the corpus; counted so it cannot hide).
//  The paper's first tracing fallback (cancel a motorcycle and re-choose its vertex's spawn subset)
//  is not implemented: the respawn rounds restore omitted motorcycles instead.
//
// Spawning alternative (both modes, spawnAlternative, with reduced spawning and track removal
// on). Eppstein's reduced spawning fixes which half of a singularity's motorcycles run before
// any is traced; the authors' code instead traces all of them and then removes the redundant
// tracks (METHOD-NOTES). Each run does both: Mcg traces again with every motorcycle spawned; Gmcg,
// once its cascade has settled the fenced regions, traces them once more with every motorcycle
// of every degenerate region and star spawned (kept only if that trace needs no fallback of its
// own and validates). After track removal the layout with fewer patches wins (ties: reduced);
// report key `spawning` / `mcg_spawning` says which. Track removal never leaves two consecutive
// untraced edges around a singular vertex (a merged wedge sweeps exactly two faces), so the
// full-spawning result still has Eppstein's property: one motorcycle on every two consecutive
// edges.
//
// Track removal (both modes, removeTracks). The final graph loses every chain of edges that
// nothing depends on (layout/track_removal.h: a chain that is a whole side of the two rectangles
// beside it), as the authors' code does after tracing all motorcycles (METHOD-NOTES), and the
// patches are extracted again. With tryTrackOrders the three candidate orders of
// track_removal.h are all run and the one removing most chains is kept (the authors keep the
// best of several random attempts); where the spawning alternative compares two candidates,
// they are compared after trackOrder alone and the two other orders run only on the one chosen
// (its graph before removal is kept for that). Counted: removed_tracks; tracedPatches keeps the
// count before.
// The re-extracted layout must have exactly `removed` fewer patches and the same non-rectangular
// ones, else the removal is undone (removalReverted, a fallback).
#pragma once

#include <cstdint>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "rectatlas/core/halfedge_mesh.h"
#include "rectatlas/core/layout/fenced_regions.h"
#include "rectatlas/core/layout/generalized_tracing.h"
#include "rectatlas/core/layout/motorcycle_graph.h"
#include "rectatlas/core/layout/patches.h"
#include "rectatlas/core/layout/refinement.h"
#include "rectatlas/core/layout/spawning.h"
#include "rectatlas/core/layout/track_removal.h"

namespace rectatlas::core {

enum class LayoutMode : uint8_t {
  Mcg,   // the original motorcycle graph of Eppstein et al. 2008, after refinement (§3.1)
  Gmcg,  // the generalized motorcycle graph with fenced regions (§3.3-3.8)
};

// The size cap for a layout made for a square atlas (LayoutOptions::maxPatchSide,
// track_removal.h): a patch no longer than the side of a square of the mesh's area still fits a
// square atlas filled to 100% (the fill's scale sqrt(fill W H / area)). No command sets it yet.
constexpr double kAtlasMaxPatchSide = 1;

struct LayoutOptions {
  LayoutMode mode = LayoutMode::Gmcg;
  layout::RefinementOptions refinement;        // §3.5
  layout::MotorcycleGraphOptions motorcycles;  // §3.1 (reducedSpawning also applies to Gmcg)
  layout::FencedRegionOptions fencedRegions;   // §3.6, T_max
  layout::GeneralizedTraceOptions tracing;     // §3.8
  double ccPenalty = 100;                      // route cost of a CC edge in regions (§3.7-3.8)
  double turnPenalty = 4;                      // route cost of a turn at a regular vertex there
  uint32_t maxRespawnRounds = 4;               // respawn fallback rounds before full spawning
  uint32_t maxGmcgRounds = 24;                 // Gmcg traces before the Mcg layout is used
  // Remove redundant tracks from the final graph, both modes (layout/track_removal.h).
  bool removeTracks = true;
  // Track removal's size cap (track_removal.h): no removal lengthens a patch past
  // maxPatchSide x sqrt(the mesh's 3D area); 0: off (`rectatlas layout --max-patch-side`).
  double maxPatchSide = 0;
  // Gmcg rounds with less work, same layout (spawning.h shortcuts: mesh tables kept across
  // rounds, hopeless regions found without a search; region_routes.h direction table). false:
  // the previous path, kept as the benchmark's in-process baseline.
  bool fastRounds = true;
  // Patch extraction and track removal on working arrays kept across the rounds and removal
  // runs of one mode (patches.h PatchScratch, track_removal.h TrackRemovalScratch, a spare
  // PatchLayout), the base layout of a removal moved instead of copied; same layout. false: the
  // previous path (fresh whole-mesh arrays per call), kept as the benchmark's in-process
  // baseline.
  bool fastRemoval = true;
  // Gmcg mode: the Mcg run (mcg_patches, and the layout when Gmcg gives up) on a second thread
  // beside the Gmcg run, same layout (they share only the refined mesh, read-only). Off by
  // default: on the shared 2-core machine (load 8-11) bench_layout measured it slower (0.7-0.9x
  // wall, CPU seconds +25-37% from the two threads' memory traffic); for an idle machine.
  bool concurrentMcg = false;
  layout::TrackOrder trackOrder = layout::TrackOrder::ArcIndex;
  // Track removal also tries the two other orders and keeps the one removing most (ties:
  // trackOrder first, then arc index, longest, shortest first); with two spawning candidates,
  // only on the one chosen after trackOrder's removal.
  bool tryTrackOrders = true;
  // Spawning alternative (both modes, with reducedSpawning and removeTracks): also trace with
  // every motorcycle
  // spawned and keep the layout with fewer patches after track removal (ties: reduced). See
  // the header comment.
  bool spawnAlternative = true;
  // Gmcg: the stopping-pair trial (header comment, dissolve_stopping): once the cascade has
  // settled, the regions where stopping pairs were set are dissolved and the graph is computed
  // again; per connected component the layout with fewer patches is kept.
  bool stoppingTrial = true;
};

// Fallbacks taken, each counted (STYLE.md: never silent). See the header comment.
struct LayoutFallbacks {
  uint32_t respawnRounds = 0;  // graph retraced with omitted motorcycles restored locally
  uint32_t fullSpawning = 0;   // Mcg: 1 when the last resort, full spawning everywhere, was used
  uint32_t dissolveSpawn = 0;    // Gmcg: regions dissolved for want of a consistent start
  uint32_t stoppingPairs = 0;    // Gmcg: Fig. 10 stopping pairs in the final graph
  uint32_t dissolveTrace = 0;    // Gmcg: regions dissolved for want of an admissible route
  uint32_t dissolveInvalid = 0;  // Gmcg: regions dissolved under a non-rectangular closed patch
  uint32_t dissolveChord = 0;    // Gmcg: regions dissolved at a side chord (patches.h)
  uint32_t dissolveStopping = 0; // Gmcg: regions dissolved by the stopping-pair trial (kept)
  uint32_t mcgLayout = 0;        // Gmcg: 1 when the Mcg layout was used instead
  uint32_t gmcgRounds = 0;       // Gmcg: traces run (1 when no fallback needed a retrace)
  uint32_t removalReverted = 0;  // track removal undone: the re-extracted layout disagreed with
                                 // its prediction (never seen on the corpus; counted)
};

// Wall-clock seconds per stage (Gmcg: regions and gmcg include their retraces; mcg is the Mcg
// run made for mcg_patches).
struct LayoutTimings {
  double refinement = 0, motorcycles = 0, patches = 0, total = 0;
  double regions = 0, gmcg = 0, mcg = 0;
  double trackRemoval = 0;  // both modes' removal and re-extraction (inside mcg / gmcg)
};

// Lifetime: refers to the input mesh (LayoutMesh::input), which must outlive it.
struct LayoutResult {
  LayoutMode mode = LayoutMode::Mcg;
  layout::LayoutMesh layoutMesh;
  layout::MotorcycleGraph graph;
  layout::PatchLayout patches;
  layout::FencedRegions regions;          // Gmcg only (empty in Mcg mode)
  layout::SpawnReport spawning;           // Gmcg only
  layout::GeneralizedTraceReport trace;   // Gmcg only
  uint32_t mcgPatches = 0;                // patches of the Mcg mode on the same mesh
  layout::TrackRemovalReport trackRemoval;     // this mode's removal (layout/track_removal.h)
  layout::TrackRemovalReport mcgTrackRemoval;  // the Mcg run's (Gmcg: the one behind mcgPatches)
  uint32_t tracedPatches = 0;     // patches of the traced graph, before track removal
  uint32_t mcgTracedPatches = 0;  // the same for the Mcg run
  bool fullSpawningChosen = false;     // this layout was traced with every motorcycle spawned
  bool mcgFullSpawningChosen = false;  // the same for the Mcg run
  LayoutFallbacks fallbacks;
  LayoutTimings seconds;

  uint32_t patchCount() const { return static_cast<uint32_t>(patches.patches.size()); }
  // The first broken layout invariant (layout/patches.h validate()), or "".
  std::string validate() const { return layout::validate(patches, layoutMesh); }
};

// Fenced regions by kind and 1 - (irregular + degenerate) / singularities (0 without
// singularities), on the refined mesh; in Mcg mode every singularity is a degenerate region.
struct RegionCounts {
  uint32_t regular = 0, irregular = 0, degenerate = 0, singularities = 0;
  double singularityReduction = 0;
};
RegionCounts regionCounts(const LayoutResult& result);

// \pre mesh.validateConnectivity() is empty. Cost O(V + E + F) per tracing round.
LayoutResult computeLayout(const HalfedgeMesh& mesh, const LayoutOptions& options = {});

// The report of `rectatlas layout --report`: valid, mode, faces, patches, mcg_patches,
// singularities, fenced_regions {regular, irregular, degenerate}, singularity_reduction,
// motorcycles, cc_edges_kept, fallbacks (only those taken, by kind), seconds per stage, details.
nlohmann::json layoutReportJson(const LayoutResult& result);

// The layout of `rectatlas layout -o`: patches with their original faces (file face indices),
// corners, sides as arcs, and the arcs as vertex chains (file vertex indices; a refined vertex
// that is not an original one is written {"edge": [a, b]} or {"face": f}).
nlohmann::json layoutJson(const LayoutResult& result);

}  // namespace rectatlas::core
