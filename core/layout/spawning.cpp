// Paper §3.7: motorcycle spawning at degenerate and irregular fenced regions (see the header).
#include "rectatlas/core/layout/spawning.h"

#include <algorithm>
#include <optional>

#include "rectatlas/core/check.h"
#include "rectatlas/core/layout/motorcycle_graph.h"
#include "rectatlas/core/layout/region_routes.h"

namespace rectatlas::core::layout {

namespace {

enum : uint8_t { kUndecided = 0, kSpawned = 1, kOmitted = 2 };

// The outgoing halfedge of head(h) opposite to h's edge; head(h) is an interior valence-4 vertex.
HalfedgeId straight(const HalfedgeMesh& m, HalfedgeId h) {
  HalfedgeId g = HalfedgeMesh::twin(h);
  g = HalfedgeMesh::twin(m.prev(g));
  return HalfedgeMesh::twin(m.prev(g));
}

bool regularVertex(const HalfedgeMesh& m, uint32_t v) {
  return m.valence(VertexId(v)) == (m.isBoundary(VertexId(v)) ? 3u : 4u);
}

// Where the straight line leaving along h first meets a singular interior vertex: the outgoing
// halfedge there that runs back along the line; invalid at the boundary.
uint32_t linePartner(const HalfedgeMesh& m, const std::vector<uint8_t>& singular, HalfedgeId h) {
  for (uint32_t steps = 0; steps <= m.edgeCount(); ++steps) {
    const uint32_t w = m.head(h).idx;
    if (m.isBoundary(VertexId(w))) return kInvalidIndex;
    if (singular[w]) return HalfedgeMesh::twin(h).idx;
    h = straight(m, h);
  }
  return kInvalidIndex;
}

}  // namespace

bool spawnOrderConsistent(int32_t v, const int32_t* o, const uint32_t* p, uint32_t k) {
  if (v <= 0 || k == 0) return false;
  auto mod = [v](int32_t x) { return ((x % v) + v) % v; };
  for (uint32_t i = 0; i < k; ++i)
    for (uint32_t j = i + 1; j < k; ++j)
      if (mod(o[i]) == mod(o[j]) || p[i] == p[j]) return false;
  if (k <= 2) return true;
  // Cyclically increasing: exactly one descent around the cycle.
  uint32_t descentsO = 0, descentsP = 0;
  for (uint32_t i = 0; i < k; ++i) {
    const uint32_t j = (i + 1) % k;
    descentsO += mod(o[j]) < mod(o[i]);
    descentsP += p[j] < p[i];
  }
  return descentsO == 1 && descentsP == 1;
}

SpawnPlan planSpawning(const LayoutMesh& lm, const FencedRegions& F, const SpawningOptions& options,
                       const std::vector<uint8_t>* fullSpawn, StartCache* cache,
                       RegionRouter* sharedRouter) {
  const HalfedgeMesh& m = lm.mesh();
  const uint32_t nV = m.vertexCount();
  const std::vector<uint8_t>& singular = F.vertexSingular;
  SpawnPlan plan;
  SpawnReport& r = plan.report;
  plan.vertexOmitted.assign(nV, 0);
  plan.regionStart.assign(F.regions.size(), kInvalidIndex);
  std::vector<uint8_t> state(m.halfedgeCount(), kUndecided);
  std::vector<uint8_t> spawnsAt(nV, 0);  // some motorcycle leaves this vertex
  auto spawn = [&](uint32_t v, HalfedgeId h, uint32_t path) {
    plan.spawns.push_back({v, h.idx, path});
    state[h.idx] = kSpawned;
    spawnsAt[v] = 1;
  };

  // Irregular regions: the stars.
  std::optional<RegionRouter> ownRouter;
  auto getRouter = [&]() -> RegionRouter& {
    if (sharedRouter) return *sharedRouter;
    if (!ownRouter) ownRouter.emplace(lm, F, options.ccPenalty, options.turnPenalty);
    return *ownRouter;
  };
  std::vector<uint32_t> vmark(nV, 0), tried(nV, 0), pathBuf;
  uint32_t stamp = 0;
  std::vector<HalfedgeId> out;
  struct Best {
    bool found = false;
    double cost = 0;
    uint32_t exitLoop = kInvalidIndex;
    int32_t orientation = 0;
    std::vector<uint32_t> halfedges;
  };
  std::vector<Best> best;  // per (outgoing i, class k): i * v + k
  std::vector<uint32_t> pick, chosenPick, chosenClass;
  for (uint32_t ri = 0; ri < F.regions.size(); ++ri) {
    const FencedRegion& R = F.regions[ri];
    if (R.kind != RegionKind::Irregular) continue;
    const int32_t v = R.valence;
    auto cls = [v](int32_t o) { return ((o % v) + v) % v; };
    double bestCost = 0;
    uint32_t bestVertex = kInvalidIndex;
    std::vector<SpawnPath> bestPaths;
    std::vector<uint32_t> bestHalfedges;
    const bool cached = cache && ri < cache->state.size() && cache->state[ri] != 0;
    // Every choice needs an exit of each orientation class (k0 .. k0 + v - 1 cover them all):
    // a fence without a straight vertex of some class has no consistent start, and the search
    // below would find none after trying every candidate.
    bool hopeless = false;
    if (options.shortcuts && !cached && v > 0 && v <= 64) {
      uint64_t classes = 0;
      for (uint32_t k = R.firstLoop; k < R.firstLoop + R.loopCount; ++k)
        if (F.loopTurn[k] == 0 && !m.isBoundary(m.head(HalfedgeId(F.loopHalfedges[k]))))
          classes |= uint64_t(1) << cls(F.loopOrientation[k]);
      hopeless = classes != (v == 64 ? ~uint64_t(0) : (uint64_t(1) << v) - 1);
    }
    if (cached) {
      const StartCache::Entry& e = cache->entries[ri];
      bestVertex = e.vertex;
      bestPaths = e.paths;
      bestHalfedges = e.halfedges;
    }
    for (uint32_t fi = R.firstFace; !cached && !hopeless && fi < R.firstFace + R.faceCount; ++fi) {
      m.forEachHalfedge(FaceId(F.faces[fi]), [&](HalfedgeId fh) {
        const uint32_t c = m.tail(fh).idx;
        if (tried[c] == ri + 1) return;
        tried[c] = ri + 1;
        const uint32_t n = m.valence(VertexId(c));
        if (F.vertexRegion[c] != ri || m.isBoundary(VertexId(c)) || n < uint32_t(v) || n > 12) return;
        out.clear();
        m.forEachOutgoing(VertexId(c), [&](HalfedgeId h) { out.push_back(h); });
        best.assign(size_t(n) * v, Best{});
        for (uint32_t i = 0; i < n; ++i) {
          uint32_t found = 0;
          getRouter().search(ri, out[i], nullptr, [&](HalfedgeId h) {
            const VertexId x = m.head(h);
            const uint32_t po = F.loopOut(m, ri, x);
            if (po == kInvalidIndex || m.isBoundary(x)) return false;
            const uint32_t pin = F.loopPrev(ri, po);
            if (F.loopTurn[pin] != 0) return false;  // exits only at straight fence vertices
            const HalfedgeId o = straight(m, h);
            const FaceId fa = m.face(o), fb = m.face(HalfedgeMesh::twin(o));
            if ((fa.valid() && F.faceRegion[fa.idx] == ri) || (fb.valid() && F.faceRegion[fb.idx] == ri))
              return false;
            Best& b = best[size_t(i) * v + cls(F.loopOrientation[pin])];
            if (b.found) return false;
            b.found = true;
            b.cost = getRouter().cost(h);
            b.exitLoop = pin;
            b.orientation = F.loopOrientation[pin];
            getRouter().path(h, b.halfedges);
            return ++found == uint32_t(v);
          });
        }
        // Choose v of the n outgoing edges, counter-clockwise, with classes k0, k0 + 1, ...
        pick.resize(v);
        for (int32_t j = 0; j < v; ++j) pick[j] = j;
        std::vector<int32_t> o(v);
        std::vector<uint32_t> pos(v);
        while (true) {
          for (int32_t k0 = 0; k0 < v; ++k0) {
            double cost = 0;
            bool ok = true;
            for (int32_t j = 0; j < v && ok; ++j) {
              const Best& b = best[size_t(pick[j]) * v + (k0 + j) % v];
              ok = b.found;
              if (ok) o[j] = b.orientation, pos[j] = b.exitLoop, cost += b.cost;
            }
            if (!ok || !spawnOrderConsistent(v, o.data(), pos.data(), uint32_t(v))) continue;
            for (int32_t j = 0; j < v && ok; ++j) {
              const int32_t jn = (j + 1) % v;
              ok = o[jn] - o[j] + (pos[jn] <= pos[j] ? v : 0) == 1;
            }
            if (!ok) continue;
            if (bestVertex != kInvalidIndex && !(cost < bestCost)) continue;
            ++stamp;  // vertex-disjoint paths
            vmark[c] = stamp;
            for (int32_t j = 0; j < v && ok; ++j)
              for (uint32_t h : best[size_t(pick[j]) * v + (k0 + j) % v].halfedges) {
                const uint32_t x = m.head(HalfedgeId(h)).idx;
                if (vmark[x] == stamp) ok = false;
                vmark[x] = stamp;
              }
            if (!ok) continue;
            bestCost = cost, bestVertex = c;
            bestPaths.clear();
            bestHalfedges.clear();
            for (int32_t j = 0; j < v; ++j) {
              const Best& b = best[size_t(pick[j]) * v + (k0 + j) % v];
              SpawnPath sp;
              sp.region = ri;
              sp.first = static_cast<uint32_t>(bestHalfedges.size());
              sp.count = static_cast<uint32_t>(b.halfedges.size());
              sp.exitLoop = b.exitLoop;
              sp.orientation = b.orientation;
              sp.cost = b.cost;
              bestHalfedges.insert(bestHalfedges.end(), b.halfedges.begin(), b.halfedges.end());
              bestPaths.push_back(sp);
            }
          }
          // Next combination of v out of n.
          int32_t j = v - 1;
          while (j >= 0 && pick[j] == n - v + uint32_t(j)) --j;
          if (j < 0) break;
          ++pick[j];
          for (int32_t l = j + 1; l < v; ++l) pick[l] = pick[l - 1] + 1;
        }
      });
    }
    if (cache && !cached) {
      if (cache->state.size() < F.regions.size()) {
        cache->state.resize(F.regions.size(), 0);
        cache->entries.resize(F.regions.size());
      }
      cache->state[ri] = 1;
      cache->entries[ri] = {bestVertex, bestPaths, bestHalfedges};
    }
    if (bestVertex == kInvalidIndex) {
      plan.unspawnable.push_back(ri);
      continue;
    }
    RegionStart st;
    st.region = ri;
    st.vertex = bestVertex;
    st.firstPath = static_cast<uint32_t>(plan.paths.size());
    st.pathCount = static_cast<uint32_t>(bestPaths.size());
    const uint32_t base = static_cast<uint32_t>(plan.pathHalfedges.size());
    for (SpawnPath sp : bestPaths) {
      sp.first += base;
      plan.paths.push_back(sp);
    }
    plan.pathHalfedges.insert(plan.pathHalfedges.end(), bestHalfedges.begin(), bestHalfedges.end());
    plan.regionStart[ri] = static_cast<uint32_t>(plan.starts.size());
    plan.starts.push_back(st);
    ++r.starts;
    // Reduced spawning at the star: every second path, the cheapest rotation.
    const uint32_t n = st.pathCount;
    const bool full = !options.reducedSpawning || n <= 2 || (fullSpawn && (*fullSpawn)[bestVertex]);
    uint32_t bestRot = 0, spawns = full ? n : (n + 1) / 2, rotations = full ? 1 : (n % 2 ? n : 2);
    double bestRotCost = 0;
    for (uint32_t rot = 0; rot < rotations; ++rot) {
      double c = 0;
      for (uint32_t i = 0; i < spawns; ++i) c += plan.paths[st.firstPath + (rot + 2 * i) % n].cost;
      if (rot == 0 || c < bestRotCost) bestRotCost = c, bestRot = rot;
    }
    for (uint32_t i = 0; i < spawns; ++i) {
      const uint32_t k = st.firstPath + (full ? i : (bestRot + 2 * i) % n);
      spawn(bestVertex, HalfedgeId(plan.pathHalfedges[plan.paths[k].first]), k);
    }
    r.omittedMotorcycles += n - spawns;
    if (n > spawns) plan.vertexOmitted[bestVertex] = 1;
  }

  // Degenerate regions: the original graph's spawning, in vertex order.
  std::vector<uint8_t> score;
  for (uint32_t v = 0; v < nV; ++v) {
    const uint32_t ri = F.vertexRegion[v];
    if (ri == kInvalidIndex || F.regions[ri].kind != RegionKind::Degenerate || F.regions[ri].vertex != v)
      continue;
    out.clear();
    m.forEachOutgoing(VertexId(v), [&](HalfedgeId h) { out.push_back(h); });
    const uint32_t n = static_cast<uint32_t>(out.size());
    const bool full = !options.reducedSpawning || (fullSpawn && (*fullSpawn)[v]);
    if (m.isBoundary(VertexId(v))) {
      uint32_t last = 0;
      for (uint32_t p = 1; p + 1 < n; ++p) {
        if (full || p - last == 2) {
          spawn(v, out[p + 1], kInvalidIndex);
          last = p;
        } else {
          state[out[p + 1].idx] = kOmitted;
          plan.vertexOmitted[v] = 1;
          ++r.omittedMotorcycles;
        }
      }
      continue;
    }
    if (full) {
      for (HalfedgeId h : out) spawn(v, h, kInvalidIndex);
      continue;
    }
    const uint32_t spawns = (n + 1) / 2;
    score.resize(n);
    for (uint32_t i = 0; i < n; ++i) {
      uint32_t p;
      if (cache && options.shortcuts) {
        if (cache->linePartner.empty()) cache->linePartner.assign(m.halfedgeCount(), StartCache::kUnknownPartner);
        uint32_t& known = cache->linePartner[out[i].idx];
        if (known == StartCache::kUnknownPartner) known = linePartner(m, singular, out[i]);
        p = known;
      } else {
        p = linePartner(m, singular, out[i]);
      }
      score[i] = p == kInvalidIndex ? 1 : state[p] == kSpawned ? 2 : state[p] == kOmitted ? 0 : 1;
    }
    const uint32_t bestRot = bestSpawnRotation(score);
    for (HalfedgeId h : out) state[h.idx] = kOmitted;
    for (uint32_t i = 0; i < spawns; ++i) spawn(v, out[(bestRot + 2 * i) % n], kInvalidIndex);
    r.omittedMotorcycles += n - spawns;
    if (n > spawns) plan.vertexOmitted[v] = 1;
  }

  // Closed components that spawn nothing (a torus, or every singularity in regular regions):
  // one artificial singularity each, at the first vertex with no face in a region.
  if (options.artificialSingularities) {
    const uint32_t nF = m.faceCount();
    std::vector<uint32_t> ownComp, stack;
    std::vector<uint8_t> compSpawns, compBoundary;
    std::vector<uint32_t> compVertex;
    uint32_t ownComponents = 0;
    const bool tables = cache && options.shortcuts;
    const bool haveComp = tables && cache->faceComponent.size() == nF;
    std::vector<uint32_t>& comp = tables ? cache->faceComponent : ownComp;
    uint32_t& components = tables ? cache->components : ownComponents;
    if (!haveComp) {
      comp.assign(nF, kInvalidIndex);
      components = 0;
      for (uint32_t f0 = 0; f0 < nF; ++f0) {
        if (comp[f0] != kInvalidIndex) continue;
        comp[f0] = components;
        stack.push_back(f0);
        while (!stack.empty()) {
          const uint32_t f = stack.back();
          stack.pop_back();
          m.forEachHalfedge(FaceId(f), [&](HalfedgeId h) {
            const FaceId n = m.face(HalfedgeMesh::twin(h));
            if (n.valid() && comp[n.idx] == kInvalidIndex) comp[n.idx] = components, stack.push_back(n.idx);
          });
        }
        ++components;
      }
    }
    compSpawns.assign(components, 0);
    compBoundary.assign(components, 0);
    compVertex.assign(components, kInvalidIndex);
    for (uint32_t v = 0; v < nV; ++v) {
      if (m.isIsolated(VertexId(v))) continue;
      HalfedgeId h = m.halfedge(VertexId(v));
      if (m.isBoundary(h)) h = HalfedgeMesh::twin(m.prev(h));
      const uint32_t c = comp[m.face(h).idx];
      compSpawns[c] |= spawnsAt[v];
      compBoundary[c] |= m.isBoundary(VertexId(v));
      if (compVertex[c] != kInvalidIndex || m.isBoundary(VertexId(v)) || !regularVertex(m, v)) continue;
      bool free = true;
      m.forEachOutgoing(VertexId(v), [&](HalfedgeId o) { free &= F.faceRegion[m.face(o).idx] == kInvalidIndex; });
      if (free) compVertex[c] = v;
    }
    for (uint32_t c = 0; c < components; ++c) {
      if (compSpawns[c] || compBoundary[c] || compVertex[c] == kInvalidIndex) continue;
      ++r.artificialSingularities;
      const uint32_t v = compVertex[c];
      m.forEachOutgoing(VertexId(v), [&](HalfedgeId h) { spawn(v, h, kInvalidIndex); });
    }
  }
  r.motorcycles = static_cast<uint32_t>(plan.spawns.size());
  return plan;
}

}  // namespace rectatlas::core::layout
