// The layout stage's entry point (paper §3): refinement, motorcycles, patches, and the reports.
#include "rectatlas/core/layout.h"

#include <algorithm>
#include <chrono>
#include <exception>
#include <iterator>
#include <thread>
#include <nlohmann/json.hpp>

namespace rectatlas::core {

namespace {

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

const char* modeName(LayoutMode mode) { return mode == LayoutMode::Gmcg ? "gmcg" : "mcg"; }

std::vector<uint8_t> tracedEdges(const layout::MotorcycleGraph& g) {
  std::vector<uint8_t> traced(g.edgeMotorcycle.size());
  for (size_t e = 0; e < traced.size(); ++e) traced[e] = g.edgeMotorcycle[e] != kInvalidIndex;
  return traced;
}

// A candidate layout's graph before track removal, kept so that the other track orders
// (tryTrackOrders) run only on the candidate finally chosen.
struct RemovalBase {
  bool valid = false;
  std::vector<uint32_t> edgeMotorcycle;
  layout::PatchLayout patches;
  layout::VirtualTurns turns;
  bool hasTurns = false;
};

// Working storage of one mode's run (the Mcg and the Gmcg runs each have their own: they may run
// on two threads): extraction and removal arrays kept between the rounds and the removal runs,
// so that these allocate nothing proportional to the layout mesh (results unchanged).
// reuse false (LayoutOptions::fastRemoval off): every call allocates afresh, and the base layout
// of a removal is copied: the previous path.
struct Workspace {
  bool reuse = true;
  layout::PatchScratch patch;
  layout::TrackRemovalScratch removal;
  layout::PatchLayout spare;    // a removal's re-extraction, swapped into the result if kept
  std::vector<uint8_t> traced;  // a removal's edges
};

void extract(Workspace& ws, const layout::LayoutMesh& lm, const std::vector<uint8_t>& traced,
             const layout::VirtualTurns* vt, layout::PatchLayout& out) {
  if (ws.reuse) return layout::extractPatches(lm, traced, vt, out, ws.patch);
  out = layout::extractPatches(lm, traced, vt);
}

std::vector<layout::SideChord> sideChords(Workspace& ws, const layout::PatchLayout& P,
                                          const layout::LayoutMesh& lm, bool firstOnly) {
  if (ws.reuse) return layout::findSideChords(P, lm, ws.patch, firstOnly);
  return layout::findSideChords(P, lm);
}

// Removal of `order` from base (whose graph is g before removal) into g and P, when it removes
// more than `report` says; kept only if the re-extracted layout agrees with its prediction
// (else counted in reverted). P must not be base.
void applyRemoval(const layout::LayoutMesh& lm, const std::vector<uint8_t>& original,
                  const layout::PatchLayout& base, const std::vector<uint32_t>& baseMotorcycle,
                  const layout::VirtualTurns* vt, layout::TrackOrder order, double maxPatchSide,
                  layout::MotorcycleGraph& g, layout::PatchLayout& P,
                  layout::TrackRemovalReport& report, uint32_t& reverted, Workspace& shared) {
  Workspace fresh;
  Workspace& ws = shared.reuse ? shared : fresh;
  std::vector<uint8_t>& traced = ws.traced;
  traced.assign(original.begin(), original.end());
  const layout::TrackRemovalReport rep =
      shared.reuse ? layout::removeRedundantTracks(lm, base, traced, vt, order, ws.removal, maxPatchSide)
                   : layout::removeRedundantTracks(lm, base, traced, vt, order, maxPatchSide);
  if (rep.removedTracks <= report.removedTracks) return;
  layout::PatchLayout& Q = ws.spare;
  extract(ws, lm, traced, vt, Q);
  if (Q.patches.size() + rep.removedTracks != base.patches.size() ||
      Q.nonRectangularPatches() != base.nonRectangularPatches() ||
      !sideChords(ws, Q, lm, true).empty()) {
    ++reverted;
    return;
  }
  std::swap(P, Q);  // P's old storage becomes the next spare
  g.edgeMotorcycle = baseMotorcycle;
  for (size_t e = 0; e < traced.size(); ++e)
    if (!traced[e]) g.edgeMotorcycle[e] = kInvalidIndex;
  report = rep;
}

// Track removal (layout/track_removal.h) on a final graph g and its patches P, in
// options.trackOrder. With base null and tryTrackOrders, the two other orders too (most
// removals win, ties the earlier: the authors keep the best of several attempts,
// METHOD-NOTES); with base, the graph before removal is kept there for finishTrackOrders.
void removeTracks(const layout::LayoutMesh& lm, const LayoutOptions& options,
                  const layout::VirtualTurns* vt, layout::MotorcycleGraph& g,
                  layout::PatchLayout& P, layout::TrackRemovalReport& report, uint32_t& reverted,
                  double& seconds, Workspace& ws, RemovalBase* base = nullptr) {
  report = {};
  if (base) base->valid = false;
  if (!options.removeTracks) return;
  const auto t0 = Clock::now();
  const std::vector<uint8_t> original = tracedEdges(g);
  const std::vector<uint32_t> motorcycle = g.edgeMotorcycle;
  // The base layout moves out of P (no copy); a kept removal fills P (report.removedTracks > 0
  // then), else the base moves back.
  layout::PatchLayout P0;
  if (ws.reuse)
    P0 = std::move(P), P = layout::PatchLayout{};
  else
    P0 = P;  // the previous path: a copy
  applyRemoval(lm, original, P0, motorcycle, vt, options.trackOrder, options.maxPatchSide, g, P,
               report, reverted, ws);
  if (options.tryTrackOrders && !base)
    for (layout::TrackOrder order : {layout::TrackOrder::ArcIndex, layout::TrackOrder::LongestFirst,
                                     layout::TrackOrder::ShortestFirst})
      if (order != options.trackOrder)
        applyRemoval(lm, original, P0, motorcycle, vt, order, options.maxPatchSide, g, P, report,
                     reverted, ws);
  const bool kept = report.removedTracks > 0;
  if (!kept && ws.reuse) P = (base && options.tryTrackOrders) ? P0 : std::move(P0);
  if (base && options.tryTrackOrders) {
    base->valid = true;
    base->edgeMotorcycle = motorcycle;
    base->patches = std::move(P0);
    base->hasTurns = vt != nullptr;
    if (vt) base->turns = *vt;
  }
  seconds += secondsSince(t0);
}

// The other track orders on the chosen candidate's graph before removal (see RemovalBase), on
// the layout mesh lm (R.layoutMesh, or the one the Mcg run shares with the Gmcg one).
void finishTrackOrders(LayoutResult& R, const layout::LayoutMesh& lm, const LayoutOptions& options,
                       const RemovalBase& base, layout::TrackRemovalReport& report, Workspace& ws) {
  if (!base.valid) return;
  const auto t0 = Clock::now();
  std::vector<uint8_t> original(base.edgeMotorcycle.size());
  for (size_t e = 0; e < original.size(); ++e) original[e] = base.edgeMotorcycle[e] != kInvalidIndex;
  const layout::VirtualTurns* vt = base.hasTurns ? &base.turns : nullptr;
  for (layout::TrackOrder order : {layout::TrackOrder::ArcIndex, layout::TrackOrder::LongestFirst,
                                   layout::TrackOrder::ShortestFirst})
    if (order != options.trackOrder)
      applyRemoval(lm, original, base.patches, base.edgeMotorcycle, vt, order, options.maxPatchSide, R.graph,
                   R.patches, report, R.fallbacks.removalReverted, ws);
  R.seconds.trackRemoval += secondsSince(t0);
}

void removeTracks(LayoutResult& R, const layout::LayoutMesh& lm, const LayoutOptions& options,
                  const layout::VirtualTurns* vt, layout::TrackRemovalReport& report,
                  Workspace& ws, RemovalBase* base = nullptr) {
  removeTracks(lm, options, vt, R.graph, R.patches, report, R.fallbacks.removalReverted,
               R.seconds.trackRemoval, ws, base);
}

// Whether candidate layout B (patch count, non-rectangular open patches) beats A: fewer patches,
// then fewer non-rectangular ones; ties keep A.
bool better(const layout::PatchLayout& B, const layout::PatchLayout& A) {
  if (B.patches.size() != A.patches.size()) return B.patches.size() < A.patches.size();
  return B.nonRectangularPatches() < A.nonRectangularPatches();
}

}  // namespace

namespace {

// The Mcg mode (§3.1) with its respawn fallback on the layout mesh lm, into R.graph and
// R.patches, with reduced spawning as options.motorcycles says.
void computeMcgOnce(LayoutResult& R, const layout::LayoutMesh& lm, const LayoutOptions& options,
                    layout::MotorcycleGraphOptions mcg, RemovalBase* base, Workspace& ws) {
  const HalfedgeMesh& m = lm.mesh();
  std::vector<uint8_t> fullSpawn;
  for (uint32_t round = 0;; ++round) {
    auto t0 = Clock::now();
    R.graph = layout::traceMotorcycleGraph(m, mcg, fullSpawn.empty() ? nullptr : &fullSpawn);
    R.seconds.motorcycles += secondsSince(t0);
    t0 = Clock::now();
    extract(ws, lm, tracedEdges(R.graph), nullptr, R.patches);
    R.seconds.patches += secondsSince(t0);
    if (R.patches.nonRectangularPatches() == 0 || !mcg.reducedSpawning) break;
    if (round == options.maxRespawnRounds) {
      mcg.reducedSpawning = false;  // last resort: every motorcycle at every irregular vertex
      R.fallbacks.fullSpawning = 1;
      continue;
    }
    // Restore the omitted motorcycles of every vertex on a non-rectangular patch's loops.
    if (fullSpawn.empty()) fullSpawn.assign(m.vertexCount(), 0);
    bool changed = false;
    const layout::PatchLayout& P = R.patches;
    for (const layout::Patch& p : P.patches) {
      if (p.rectangular()) continue;
      for (uint32_t l = p.firstLoop; l < p.firstLoop + p.loopCount; ++l)
        for (uint32_t k = P.loops[l].first; k < P.loops[l].first + P.loops[l].count; ++k) {
          const uint32_t v = m.tail(HalfedgeId(P.loopHalfedges[k])).idx;
          if (R.graph.vertexOmitted[v] && !fullSpawn[v]) fullSpawn[v] = 1, changed = true;
        }
    }
    if (!changed) break;  // nothing left to restore there: keep this graph
    ++R.fallbacks.respawnRounds;
  }
  R.tracedPatches = R.patchCount();
  removeTracks(R, lm, options, nullptr, R.trackRemoval, ws, base);
}

// The Mcg mode: reduced spawning, then (spawnAlternative) every motorcycle spawned; the layout
// with fewer patches after track removal is kept (ties: reduced).
void computeMcg(LayoutResult& R, const layout::LayoutMesh& lm, const LayoutOptions& options) {
  const bool alternative =
      options.spawnAlternative && options.removeTracks && options.motorcycles.reducedSpawning;
  RemovalBase reducedBase, fullBase;
  Workspace ws;
  ws.reuse = options.fastRemoval;
  computeMcgOnce(R, lm, options, options.motorcycles, alternative ? &reducedBase : nullptr, ws);
  R.fullSpawningChosen = !options.motorcycles.reducedSpawning;
  if (!alternative) return;
  layout::MotorcycleGraph graph = std::move(R.graph);
  layout::PatchLayout patches = std::move(R.patches);
  const LayoutFallbacks fallbacks = R.fallbacks;
  const layout::TrackRemovalReport removal = R.trackRemoval;
  const uint32_t traced = R.tracedPatches;
  R.fallbacks.respawnRounds = R.fallbacks.fullSpawning = 0;
  layout::MotorcycleGraphOptions full = options.motorcycles;
  full.reducedSpawning = false;
  computeMcgOnce(R, lm, options, full, &fullBase, ws);
  if (better(R.patches, patches)) {
    R.fullSpawningChosen = true;
    R.fallbacks.removalReverted += fallbacks.removalReverted;
    finishTrackOrders(R, lm, options, fullBase, R.trackRemoval, ws);
    return;
  }
  R.graph = std::move(graph);
  R.patches = std::move(patches);
  const uint32_t reverted = R.fallbacks.removalReverted;
  R.fallbacks = fallbacks;
  R.fallbacks.removalReverted = reverted;
  R.trackRemoval = removal;
  R.tracedPatches = traced;
  finishTrackOrders(R, lm, options, reducedBase, R.trackRemoval, ws);
}

// Gmcg's alternative (layout.h, spawnAlternative): on the final fenced regions, every motorcycle
// spawned, traced once; kept instead of R's layout when it needs no fallback of its own (no
// region to dissolve, no closed patch that is not a rectangle), passes validate() and has fewer
// patches after track removal.
void tryFullSpawning(LayoutResult& R, const LayoutOptions& options,
                     layout::SpawningOptions spawnOptions, layout::StartCache& starts,
                     layout::RegionRouter& router, RemovalBase& base, Workspace& ws) {
  auto t0 = Clock::now();
  spawnOptions.reducedSpawning = false;
  const layout::SpawnPlan plan =
      layout::planSpawning(R.layoutMesh, R.regions, spawnOptions, nullptr, &starts, &router);
  if (!plan.unspawnable.empty()) return;
  layout::GeneralizedTraceOptions traceOptions = options.tracing;
  traceOptions.ccPenalty = options.ccPenalty;
  traceOptions.turnPenalty = options.turnPenalty;
  layout::GeneralizedGraph g =
      layout::traceGeneralizedGraph(R.layoutMesh, R.regions, plan, traceOptions, &router);
  R.seconds.motorcycles += secondsSince(t0);
  if (!g.dissolve.empty()) return;
  t0 = Clock::now();
  layout::PatchLayout P;
  extract(ws, R.layoutMesh, tracedEdges(g.graph), &g.virtualTurns, P);
  R.seconds.patches += secondsSince(t0);
  for (const layout::Patch& p : P.patches)
    if (!p.open && !p.rectangular()) return;
  const uint32_t traced = static_cast<uint32_t>(P.patches.size());
  layout::TrackRemovalReport removal;
  removeTracks(R.layoutMesh, options, &g.virtualTurns, g.graph, P, removal,
               R.fallbacks.removalReverted, R.seconds.trackRemoval, ws, &base);
  if (!better(P, R.patches) || !layout::validate(P, R.layoutMesh).empty()) return;
  R.graph = std::move(g.graph);
  R.patches = std::move(P);
  R.trace = g.trace;
  R.spawning = plan.report;
  R.fallbacks.stoppingPairs = g.trace.stoppingPairs;
  R.tracedPatches = traced;
  R.trackRemoval = removal;
  R.fullSpawningChosen = true;
}

// The Gmcg mode (§3.3-3.8) with its fallback cascade (layout.h) on the fenced regions in R.
// Returns false when it gave up.
bool runGmcg(LayoutResult& R, const LayoutOptions& options) {
  const HalfedgeMesh& m = R.layoutMesh.mesh();
  auto t0 = Clock::now();
  layout::SpawningOptions spawnOptions;
  spawnOptions.reducedSpawning = options.motorcycles.reducedSpawning;
  spawnOptions.artificialSingularities = options.motorcycles.artificialSingularities;
  spawnOptions.ccPenalty = options.ccPenalty;
  spawnOptions.turnPenalty = options.turnPenalty;
  spawnOptions.shortcuts = options.fastRounds;
  std::vector<uint8_t> fullSpawn(m.vertexCount(), 0);
  layout::StartCache starts;
  layout::RegionRouter router(R.layoutMesh, R.regions, options.ccPenalty, options.turnPenalty,
                              options.fastRounds);
  std::vector<uint8_t> badPatch;
  std::vector<uint32_t> toDissolve;
  Workspace ws;
  ws.reuse = options.fastRemoval;
  // The dissolve fallback on `list`, counted in `counter`; then (fencedRegions.resplit*) the
  // singular vertices of each dissolved region seed smaller regions, in the first half of the
  // rounds only (later rounds must settle the cascade).
  const layout::FencedRegionOptions& fro = options.fencedRegions;
  std::vector<std::vector<uint32_t>> seeds(fro.resplitGenerations);
  auto dissolve = [&](const std::vector<uint32_t>& list, uint32_t& counter, uint32_t round) {
    const bool resplit = 2 * (round + 1) < options.maxGmcgRounds;
    for (std::vector<uint32_t>& s : seeds) s.clear();
    for (uint32_t r : list) {
      const layout::FencedRegion& Q = R.regions.regions[r];
      if (resplit && Q.generation < fro.resplitGenerations)
        for (uint32_t i = Q.firstFace; i < Q.firstFace + Q.faceCount; ++i)
          m.forEachHalfedge(FaceId(R.regions.faces[i]), [&](HalfedgeId h) {
            const uint32_t v = m.tail(h).idx;
            if (R.regions.vertexSingular[v] && R.regions.vertexRegion[v] == r)
              seeds[Q.generation].push_back(v);
          });
      layout::dissolveRegion(R.regions, m, r);
    }
    counter += static_cast<uint32_t>(list.size());
    double scale = 1;
    for (uint32_t g = 0; g < seeds.size(); ++g) {
      scale *= fro.resplitScale;
      if (!seeds[g].empty())
        layout::reidentifyRegions(R.regions, R.layoutMesh, seeds[g], scale, uint8_t(g + 1), false, fro);
    }
  };
  // Regularization (ours): once the cascade settles, every degenerate vertex seeds again, and
  // only the regular regions found are kept (groups of total defect 0 among the degenerate
  // vertices, many left by dissolves); traced again if any.
  uint32_t regularizePasses = 0;
  auto regularize = [&](uint32_t round) {
    if (regularizePasses >= fro.regularizePasses || 2 * (round + 1) >= options.maxGmcgRounds) return false;
    ++regularizePasses;
    std::vector<uint32_t> deg;
    for (const layout::FencedRegion& Q : R.regions.regions)
      if (Q.kind == layout::RegionKind::Degenerate) deg.push_back(Q.vertex);
    return layout::reidentifyRegions(R.regions, R.layoutMesh, deg, 1.0, fro.resplitGenerations, true, fro) > 0;
  };
  for (uint32_t round = 0; round < options.maxGmcgRounds; ++round) {
    ++R.fallbacks.gmcgRounds;
    t0 = Clock::now();
    const layout::SpawnPlan plan = layout::planSpawning(R.layoutMesh, R.regions, spawnOptions, &fullSpawn, &starts, &router);
    if (!plan.unspawnable.empty()) {
      dissolve(plan.unspawnable, R.fallbacks.dissolveSpawn, round);
      R.seconds.motorcycles += secondsSince(t0);
      continue;
    }
    layout::GeneralizedTraceOptions traceOptions = options.tracing;
    traceOptions.ccPenalty = options.ccPenalty;
    traceOptions.turnPenalty = options.turnPenalty;
    layout::GeneralizedGraph g = layout::traceGeneralizedGraph(R.layoutMesh, R.regions, plan, traceOptions, &router);
    R.seconds.motorcycles += secondsSince(t0);
    if (!g.dissolve.empty()) {
      dissolve(g.dissolve, R.fallbacks.dissolveTrace, round);
      continue;
    }
    const layout::VirtualTurns virtualTurns = std::move(g.virtualTurns);
    R.graph = std::move(g.graph);
    R.trace = g.trace;
    R.spawning = plan.report;
    R.fallbacks.stoppingPairs = g.trace.stoppingPairs;
    t0 = Clock::now();
    extract(ws, R.layoutMesh, tracedEdges(R.graph), &virtualTurns, R.patches);
    R.seconds.patches += secondsSince(t0);
    const layout::PatchLayout& P = R.patches;
    const std::vector<layout::SideChord> chords = sideChords(ws, P, R.layoutMesh, false);
    auto accept = [&]() {
      R.tracedPatches = R.patchCount();
      const bool alternative =
          options.spawnAlternative && options.removeTracks && spawnOptions.reducedSpawning;
      RemovalBase reducedBase, fullBase;
      removeTracks(R, R.layoutMesh, options, &virtualTurns, R.trackRemoval, ws,
                   alternative ? &reducedBase : nullptr);
      R.fullSpawningChosen = !spawnOptions.reducedSpawning;
      if (alternative) {
        tryFullSpawning(R, options, spawnOptions, starts, router, fullBase, ws);
        finishTrackOrders(R, R.layoutMesh, options, R.fullSpawningChosen ? fullBase : reducedBase,
                          R.trackRemoval, ws);
      }
      return true;
    };
    if (P.nonRectangularPatches() == 0 && chords.empty()) {
      if (regularize(round)) continue;
      return accept();
    }
    // Respawn first: omitted motorcycles on the loops of non-rectangular patches.
    bool changed = false, closedBad = false;
    for (const layout::Patch& p : P.patches) {
      if (p.rectangular()) continue;
      closedBad |= !p.open;
      for (uint32_t l = p.firstLoop; l < p.firstLoop + p.loopCount; ++l)
        for (uint32_t k = P.loops[l].first; k < P.loops[l].first + P.loops[l].count; ++k) {
          const uint32_t v = m.tail(HalfedgeId(P.loopHalfedges[k])).idx;
          if (R.graph.vertexOmitted[v] && !fullSpawn[v]) fullSpawn[v] = 1, changed = true;
        }
    }
    if (changed) {
      ++R.fallbacks.respawnRounds;
      continue;
    }
    if (!closedBad && chords.empty()) {  // open patches may be non-rectangular (patches.h)
      if (regularize(round)) continue;
      return accept();
    }
    // Dissolve the regions under closed patches that are not rectangles.
    badPatch.assign(P.patches.size(), 0);
    for (uint32_t i = 0; i < P.patches.size(); ++i)
      badPatch[i] = !P.patches[i].open && !P.patches[i].rectangular();
    toDissolve.clear();
    for (uint32_t f = 0; f < m.faceCount(); ++f) {
      const uint32_t r = R.regions.faceRegion[f];
      if (r != kInvalidIndex && badPatch[P.facePatch[f]]) toDissolve.push_back(r);
    }
    std::sort(toDissolve.begin(), toDissolve.end());
    toDissolve.erase(std::unique(toDissolve.begin(), toDissolve.end()), toDissolve.end());
    // Side chords (patches.h): the regions whose routes made the ear, i.e. those holding the
    // chord's faces or ends; else every region under the patch.
    std::vector<uint32_t> chordRegions;
    for (const layout::SideChord& c : chords) {
      const size_t before = chordRegions.size();
      const HalfedgeId h = HalfedgeMesh::halfedge(EdgeId(c.edge));
      for (const uint32_t r : {R.regions.faceRegion[m.face(h).idx],
                               R.regions.faceRegion[m.face(HalfedgeMesh::twin(h)).idx],
                               R.regions.vertexRegion[m.tail(h).idx], R.regions.vertexRegion[m.head(h).idx]})
        if (r != kInvalidIndex && R.regions.regions[r].faceCount &&
            (R.regions.regions[r].kind == layout::RegionKind::Regular ||
             R.regions.regions[r].kind == layout::RegionKind::Irregular))
          chordRegions.push_back(r);
      if (chordRegions.size() != before) continue;
      const layout::Patch& Q = P.patches[c.patch];
      for (uint32_t i = Q.firstFace; i < Q.firstFace + Q.faceCount; ++i)
        if (R.regions.faceRegion[P.faces[i]] != kInvalidIndex)
          chordRegions.push_back(R.regions.faceRegion[P.faces[i]]);
    }
    std::sort(chordRegions.begin(), chordRegions.end());
    chordRegions.erase(std::unique(chordRegions.begin(), chordRegions.end()), chordRegions.end());
    std::vector<uint32_t> onlyChord;
    std::set_difference(chordRegions.begin(), chordRegions.end(), toDissolve.begin(), toDissolve.end(),
                        std::back_inserter(onlyChord));
    if (toDissolve.empty() && onlyChord.empty()) return false;
    if (!toDissolve.empty()) dissolve(toDissolve, R.fallbacks.dissolveInvalid, round);
    if (!onlyChord.empty()) dissolve(onlyChord, R.fallbacks.dissolveChord, round);
  }
  return false;
}

// What runGmcg writes into R, saved and restored by the stopping-pair trial.
struct GmcgState {
  layout::FencedRegions regions;
  layout::MotorcycleGraph graph;
  layout::PatchLayout patches;
  layout::SpawnReport spawning;
  layout::GeneralizedTraceReport trace;
  LayoutFallbacks fallbacks;
  layout::TrackRemovalReport trackRemoval;
  uint32_t tracedPatches = 0;
  bool fullSpawningChosen = false;
};

GmcgState saveGmcg(LayoutResult& R) {
  return {std::move(R.regions), std::move(R.graph), std::move(R.patches), R.spawning, R.trace,
          R.fallbacks, R.trackRemoval, R.tracedPatches, R.fullSpawningChosen};
}

void restoreGmcg(LayoutResult& R, GmcgState&& s) {
  R.regions = std::move(s.regions);
  R.graph = std::move(s.graph);
  R.patches = std::move(s.patches);
  R.spawning = s.spawning;
  R.trace = std::move(s.trace);
  R.fallbacks = s.fallbacks;
  R.trackRemoval = s.trackRemoval;
  R.tracedPatches = s.tracedPatches;
  R.fullSpawningChosen = s.fullSpawningChosen;
}

// Connected components of the layout faces (across interior edges); returns their count.
uint32_t faceComponents(const HalfedgeMesh& m, std::vector<uint32_t>& component) {
  component.assign(m.faceCount(), kInvalidIndex);
  uint32_t count = 0;
  std::vector<uint32_t> stack;
  for (uint32_t f0 = 0; f0 < m.faceCount(); ++f0) {
    if (component[f0] != kInvalidIndex) continue;
    component[f0] = count;
    stack.assign(1, f0);
    while (!stack.empty()) {
      const uint32_t f = stack.back();
      stack.pop_back();
      m.forEachHalfedge(FaceId(f), [&](HalfedgeId h) {
        const FaceId n = m.face(HalfedgeMesh::twin(h));
        if (n.valid() && component[n.idx] == kInvalidIndex) component[n.idx] = count, stack.push_back(n.idx);
      });
    }
    ++count;
  }
  return count;
}

// The stopping-pair trial (layout.h, dissolve_stopping) on R's settled Gmcg layout: the regions
// where stopping pairs were set are dissolved and the cascade runs again; per connected
// component, the layout with fewer patches. Only validated layouts are kept.
void stoppingTrial(LayoutResult& R, const LayoutOptions& options) {
  const HalfedgeMesh& m = R.layoutMesh.mesh();
  std::vector<uint32_t> stopped;
  for (const uint32_t r : R.trace.stoppingRegions) {
    const layout::RegionKind k = R.regions.regions[r].kind;
    if (k == layout::RegionKind::Regular || k == layout::RegionKind::Irregular) stopped.push_back(r);
  }
  if (stopped.empty()) return;
  std::vector<uint32_t> component;
  const uint32_t components = faceComponents(m, component);
  auto perComponent = [&](const layout::PatchLayout& P) {
    std::vector<uint32_t> n(components, 0);
    for (const layout::Patch& p : P.patches) ++n[component[P.faces[p.firstFace]]];
    return n;
  };
  GmcgState base = saveGmcg(R);
  const std::vector<uint32_t> baseCount = perComponent(base.patches);
  // One run with `list` dissolved from the base regions; R holds its layout, true if valid.
  auto attempt = [&](const std::vector<uint32_t>& list) {
    restoreGmcg(R, GmcgState(base));
    for (const uint32_t r : list) layout::dissolveRegion(R.regions, m, r);
    R.fallbacks.dissolveStopping += static_cast<uint32_t>(list.size());
    return runGmcg(R, options) && R.validate().empty();
  };
  if (!attempt(stopped)) {
    restoreGmcg(R, std::move(base));
    return;
  }
  const std::vector<uint32_t> trialCount = perComponent(R.patches);
  std::vector<uint32_t> chosen;
  for (const uint32_t r : stopped) {
    const uint32_t c = component[base.regions.faces[base.regions.regions[r].firstFace]];
    if (trialCount[c] < baseCount[c]) chosen.push_back(r);
  }
  if (chosen.size() == stopped.size()) {
    if (!better(R.patches, base.patches)) restoreGmcg(R, std::move(base));
    return;
  }
  GmcgState trial = saveGmcg(R);
  if (!chosen.empty() && attempt(chosen) && better(R.patches, trial.patches) &&
      better(R.patches, base.patches))
    return;
  restoreGmcg(R, better(trial.patches, base.patches) ? std::move(trial) : std::move(base));
}

// The Gmcg mode: identification (§3.6), the cascade, and the stopping-pair trial.
bool computeGmcg(LayoutResult& R, const LayoutOptions& options) {
  const auto t0 = Clock::now();
  R.regions = layout::identifyFencedRegions(R.layoutMesh, options.fencedRegions);
  R.seconds.regions += secondsSince(t0);
  if (!runGmcg(R, options)) return false;
  if (options.stoppingTrial) stoppingTrial(R, options);
  return true;
}

}  // namespace

LayoutResult computeLayout(const HalfedgeMesh& mesh, const LayoutOptions& options) {
  const auto start = Clock::now();
  LayoutResult R;
  R.mode = options.mode;
  auto t0 = Clock::now();
  R.layoutMesh = layout::refineForLayout(mesh, options.refinement);
  R.seconds.refinement = secondsSince(t0);
  // The Mcg run (the layout in Mcg mode, mcg_patches and the fallback in Gmcg mode) into M, on
  // the same layout mesh; with concurrentMcg beside the Gmcg run (they share nothing else).
  LayoutResult M;
  std::exception_ptr mcgError;
  auto runMcg = [&]() {
    try {
      const auto t1 = Clock::now();
      computeMcg(M, R.layoutMesh, options);
      M.seconds.mcg = secondsSince(t1);
    } catch (...) {
      mcgError = std::current_exception();
    }
  };
  const bool gmcg = options.mode == LayoutMode::Gmcg;
  std::thread mcgThread;
  if (gmcg && options.concurrentMcg)
    mcgThread = std::thread(runMcg);
  else
    runMcg();
  auto joinMcg = [&]() {
    if (mcgThread.joinable()) mcgThread.join();
    if (mcgError) std::rethrow_exception(mcgError);
  };
  bool ok = true;
  if (gmcg) {
    t0 = Clock::now();
    try {
      ok = computeGmcg(R, options) && R.validate().empty();
    } catch (...) {
      if (mcgThread.joinable()) mcgThread.join();
      throw;
    }
    R.seconds.gmcg = secondsSince(t0);
  }
  joinMcg();
  R.seconds.mcg = M.seconds.mcg;
  R.mcgPatches = M.patchCount();
  R.mcgTracedPatches = M.tracedPatches;
  R.mcgFullSpawningChosen = M.fullSpawningChosen;
  R.mcgTrackRemoval = M.trackRemoval;
  R.seconds.trackRemoval += M.seconds.trackRemoval;  // both modes'
  if (!gmcg) {
    R.seconds.motorcycles = M.seconds.motorcycles;
    R.seconds.patches = M.seconds.patches;
  }
  if (!gmcg || !ok) {
    R.graph = std::move(M.graph);
    R.patches = std::move(M.patches);
    const uint32_t rounds = R.fallbacks.gmcgRounds;
    R.fallbacks = M.fallbacks;
    R.fallbacks.gmcgRounds = rounds;
    R.trackRemoval = M.trackRemoval;
    R.tracedPatches = M.tracedPatches;
    R.fullSpawningChosen = M.fullSpawningChosen;
  }
  if (gmcg && !ok) {
    R.fallbacks.mcgLayout = 1;
    const HalfedgeMesh& m = R.layoutMesh.mesh();
    for (uint32_t r = 0; r < R.regions.regions.size(); ++r) {
      const layout::RegionKind k = R.regions.regions[r].kind;
      if (k == layout::RegionKind::Regular || k == layout::RegionKind::Irregular)
        layout::dissolveRegion(R.regions, m, r);
    }
  }
  R.seconds.total = secondsSince(start);
  return R;
}

RegionCounts regionCounts(const LayoutResult& R) {
  RegionCounts c;
  c.singularities = R.graph.report.singularities;
  if (R.mode == LayoutMode::Gmcg) {
    c.regular = R.regions.report.regular;
    c.irregular = R.regions.report.irregular;
    c.degenerate = R.regions.report.degenerate;
    c.singularities = R.regions.report.singularities;
  } else {
    c.degenerate = c.singularities;
  }
  if (c.singularities)
    c.singularityReduction = 1.0 - double(c.irregular + c.degenerate) / c.singularities;
  return c;
}

nlohmann::json layoutReportJson(const LayoutResult& R) {
  const std::string problem = R.validate();
  const layout::PatchLayout& P = R.patches;
  const layout::MotorcycleGraphReport& g = R.graph.report;
  const layout::RefinementReport& ref = R.layoutMesh.report;
  uint32_t open = 0, tNodes = 0;
  for (const layout::Patch& p : P.patches) open += p.open, tNodes += p.tNodes;
  nlohmann::json j;
  j["valid"] = problem.empty();
  if (!problem.empty()) j["problem"] = problem;
  const RegionCounts rc = regionCounts(R);
  j["mode"] = modeName(R.mode);
  j["faces"] = R.layoutMesh.input->faceCount();
  j["layout_faces"] = R.layoutMesh.mesh().faceCount();
  j["patches"] = R.patchCount();
  j["mcg_patches"] = R.mcgPatches;  // measured in the same run
  j["fenced_regions"] = {{"regular", rc.regular}, {"irregular", rc.irregular},
                         {"degenerate", rc.degenerate}};
  j["singularity_reduction"] = rc.singularityReduction;
  j["open_patches"] = open;
  j["nonrectangular_open_patches"] = P.nonRectangularPatches();
  j["singularities"] = g.singularities;
  j["singularities_interior"] = g.irregularInterior;
  j["singularities_boundary"] = g.irregularBoundary;
  j["artificial_singularities"] = g.artificialSingularities;
  j["motorcycles"] = g.motorcycles;
  j["omitted_motorcycles"] = g.omittedMotorcycles;
  j["collisions"] = {{"head_on", g.headOnCollisions},
                     {"lateral", g.lateralCollisions},
                     {"boundary", g.boundaryStops}};
  j["traced_edges"] = g.tracedEdges;
  j["arcs"] = P.arcs.size();
  j["t_nodes"] = tNodes;
  j["cc_edges_kept"] = P.ccEdgesKept;
  j["split_faces"] = P.splitOriginalFaces;
  j["refinement"] = {{"refined", ref.refined},
                     {"non_quad_faces", ref.nonQuadFaces},
                     {"tjunctions", ref.tjunctions},
                     {"tjunction_corners", ref.tjunctionCorners},
                     {"tjunctions_skipped", ref.tjunctionsSkipped},
                     {"slit_sides_closed", ref.slitSidesClosed},
                     {"slit_sides_open", ref.slitSidesOpen},
                     {"split_vertices", ref.build.splitVertices}};
  const LayoutFallbacks& fb = R.fallbacks;
  j["fallbacks"] = nlohmann::json::object();
  auto fallback = [&](const char* key, uint32_t n) {
    if (n) j["fallbacks"][key] = n;
  };
  fallback("respawn", fb.respawnRounds);
  fallback("full_spawning", fb.fullSpawning);
  fallback("dissolve_spawn", fb.dissolveSpawn);
  fallback("stopping_pairs", fb.stoppingPairs);
  fallback("dissolve_trace", fb.dissolveTrace);
  fallback("dissolve_invalid", fb.dissolveInvalid);
  fallback("dissolve_chord", fb.dissolveChord);
  fallback("dissolve_stopping", fb.dissolveStopping);
  fallback("mcg_layout", fb.mcgLayout);
  fallback("removal_reverted", fb.removalReverted);
  j["removed_tracks"] = R.trackRemoval.removedTracks;
  j["removed_track_edges"] = R.trackRemoval.removedEdges;
  j["size_capped_tracks"] = R.trackRemoval.sizeCapped;
  j["traced_patches"] = R.tracedPatches;
  j["mcg_removed_tracks"] = R.mcgTrackRemoval.removedTracks;
  j["mcg_traced_patches"] = R.mcgTracedPatches;
  j["spawning"] = R.fullSpawningChosen ? "full" : "reduced";
  j["mcg_spawning"] = R.mcgFullSpawningChosen ? "full" : "reduced";
  j["seconds"] = {{"refinement", R.seconds.refinement},
                  {"motorcycles", R.seconds.motorcycles},
                  {"patches", R.seconds.patches},
                  {"track_removal", R.seconds.trackRemoval},
                  {"total", R.seconds.total}};
  if (R.mode == LayoutMode::Gmcg) {
    const layout::FencedRegionsReport& fr = R.regions.report;
    j["seconds"]["fenced_regions"] = R.seconds.regions;
    j["seconds"]["gmcg"] = R.seconds.gmcg;
    j["seconds"]["mcg"] = R.seconds.mcg;
    j["gmcg"] = {{"rounds", fb.gmcgRounds},
                 {"tmax_area", R.regions.tmaxArea},
                 {"init_given_up", fr.initGivenUp},
                 {"merges", fr.merges},
                 {"expansions", fr.expansions},
                 {"shrunk_faces", fr.shrunkFaces},
                 {"shrunk_merges", fr.shrunkMerges},
                 {"lone_irregular", fr.loneIrregular},
                 {"dissolved", fr.dissolved},
                 {"reidentified", fr.reidentified},
                 {"starts", R.spawning.starts},
                 {"region_traversals", R.trace.regionTraversals},
                 {"region_collisions", R.trace.regionCollisions},
                 {"failed_routes", R.trace.failedRoutes},
                 {"failed_concave", R.trace.failedConcave},
                 {"failed_stopping", R.trace.failedStopping},
                 {"optimistic_routes", R.trace.optimisticRoutes}};
  }
  return j;
}

nlohmann::json layoutJson(const LayoutResult& R) {
  const layout::LayoutMesh& lm = R.layoutMesh;
  const HalfedgeMesh& in = *lm.input;
  const HalfedgeMesh& m = lm.mesh();
  const layout::PatchLayout& P = R.patches;
  auto vertexJson = [&](VertexId v) -> nlohmann::json {
    const uint32_t s = lm.source(v);
    switch (lm.kind(v)) {
      case layout::RefinedVertexKind::Original: return in.originalVertex(VertexId(s));
      case layout::RefinedVertexKind::EdgePoint: {
        const HalfedgeId h = HalfedgeMesh::halfedge(EdgeId(s));
        return {{"edge", {in.originalVertex(in.tail(h)), in.originalVertex(in.head(h))}}};
      }
      case layout::RefinedVertexKind::FacePoint: return {{"face", in.originalFace(FaceId(s))}};
    }
    return nullptr;
  };
  nlohmann::json arcs = nlohmann::json::array();
  for (const layout::Arc& a : P.arcs) {
    nlohmann::json vs = nlohmann::json::array();
    for (uint32_t k = a.first; k < a.first + a.count; ++k) {
      const HalfedgeId h(P.arcHalfedges[k]);
      if (k == a.first) vs.push_back(vertexJson(m.tail(h)));
      // Without CC edges an edge point is the midpoint of its neighbours: leave it out.
      if (a.ccEdges || lm.kind(m.head(h)) == layout::RefinedVertexKind::Original ||
          k + 1 == a.first + a.count)
        vs.push_back(vertexJson(m.head(h)));
    }
    arcs.push_back({{"vertices", vs}, {"cc_edges", a.ccEdges}, {"closed", a.closed}});
  }
  nlohmann::json patches = nlohmann::json::array();
  for (uint32_t p = 0; p < P.patches.size(); ++p) {
    const layout::Patch& patch = P.patches[p];
    nlohmann::json faces = nlohmann::json::array(), partial = nlohmann::json::array();
    for (uint32_t i = patch.firstFace; i < patch.firstFace + patch.faceCount; ++i) {
      const FaceId f(P.faces[i]);
      const uint32_t o = lm.originFace(f);
      if (P.originalFacePatch[o] == layout::kSplitFace) {
        partial.push_back({in.originalFace(FaceId(o)),
                           in.originalVertex(VertexId(lm.faceCorner[f.idx]))});
      } else {
        faces.push_back(in.originalFace(FaceId(o)));  // once per refined quad; made unique below
      }
    }
    std::sort(faces.begin(), faces.end());
    faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
    nlohmann::json corners = nlohmann::json::array(), sides = nlohmann::json::array();
    for (uint32_t c = patch.firstCorner; c < patch.firstCorner + patch.cornerCount; ++c)
      corners.push_back(vertexJson(VertexId(P.corners[c])));
    for (uint32_t s = patch.firstSide; s < patch.firstSide + patch.sideCount; ++s) {
      nlohmann::json side = nlohmann::json::array();
      const layout::PatchSide& ps = P.sides[s];
      for (uint32_t i = ps.firstArc; i < ps.firstArc + ps.arcCount; ++i)
        side.push_back({{"arc", P.sideArcs[i] / 2}, {"reversed", bool(P.sideArcs[i] & 1)}});
      sides.push_back(side);
    }
    nlohmann::json jp = {{"faces", faces},     {"corners", corners},
                         {"sides", sides},     {"open", patch.open},
                         {"loops", patch.loopCount}, {"t_nodes", patch.tNodes}};
    if (!partial.empty()) jp["partial_faces"] = partial;
    patches.push_back(jp);
  }
  return {{"mode", modeName(R.mode)}, {"refined", lm.refined()}, {"patches", patches},
          {"arcs", arcs},      {"input_faces", in.faceCount()}};
}

}  // namespace rectatlas::core
