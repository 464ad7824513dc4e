// Paper §3.8: interleaved tracing with routing across fenced regions (see the header).
#include "rectatlas/core/layout/generalized_tracing.h"

#include <algorithm>
#include <optional>

#include "rectatlas/core/check.h"
#include "rectatlas/core/layout/region_routes.h"

namespace rectatlas::core::layout {

namespace {

HalfedgeId straight(const HalfedgeMesh& m, HalfedgeId h) {
  HalfedgeId g = HalfedgeMesh::twin(h);
  g = HalfedgeMesh::twin(m.prev(g));
  return HalfedgeMesh::twin(m.prev(g));
}

// A motorcycle's trail inside a region: its orientations there (entry and exit; equal for a
// star path or a route that ended inside).
struct Trail {
  uint32_t region;
  int32_t in, out;
  // Fence points (loop position of the fence halfedge into a straight fence vertex) of its two
  // ends, kInvalidIndex when an end is not one (a star's start, a concave vertex, a collision).
  uint32_t endA = kInvalidIndex, endB = kInvalidIndex;
  bool star = false;  // a star's path: endA is its start, inside the region
};

int32_t mod(int32_t x, int32_t v) { return ((x % v) + v) % v; }

// Stopping depth of a motorcycle that may take no fallback of its own.
constexpr uint8_t kNoMoreFallbacks = 255;

// Whether loop position q lies in the cyclic range [from, to) of region R's loop.
bool inCyclicRange(const FencedRegion& R, uint32_t q, uint32_t from, uint32_t to) {
  const uint32_t n = R.loopCount, b = R.firstLoop;
  const uint32_t len = (to + n - from) % n;
  return (q + n - from) % n < len && q >= b && q < b + n;
}

struct Tracer {
  const LayoutMesh& lm;
  const HalfedgeMesh& m;
  const FencedRegions& F;
  const SpawnPlan& plan;
  const GeneralizedTraceOptions& options;
  GeneralizedGraph out;
  std::optional<RegionRouter> ownRouter;
  RegionRouter* shared;
  std::vector<uint32_t> visitor, rider, next, vertexTrail, throughIn, throughOut;
  std::vector<uint8_t> stopping, colliderSides;
  std::vector<Trail> trails;
  std::vector<uint32_t> route;
  std::vector<uint32_t> newcomers;
  Tracer(const LayoutMesh& l, const FencedRegions& f, const SpawnPlan& p, const GeneralizedTraceOptions& o,
         RegionRouter* r)
      : lm(l), m(l.mesh()), F(f), plan(p), options(o), shared(r) {
    visitor.assign(m.vertexCount(), kInvalidIndex);
    rider.assign(m.halfedgeCount(), kInvalidIndex);
    vertexTrail.assign(m.vertexCount(), kInvalidIndex);
    throughIn.assign(m.vertexCount(), kInvalidIndex);
    throughOut.assign(m.vertexCount(), kInvalidIndex);
    colliderSides.assign(m.vertexCount(), 0);
    out.virtualTurns.vertexValence.assign(m.vertexCount(), 0);
    out.virtualTurns.halfedgeSlot.assign(m.halfedgeCount(), -1);
    out.graph.edgeMotorcycle.assign(m.edgeCount(), kInvalidIndex);
  }

  // The region whose inside edge h is, or kInvalidIndex.
  uint32_t insideRegion(HalfedgeId h) const {
    const FaceId a = m.face(h), b = m.face(HalfedgeMesh::twin(h));
    if (!a.valid() || !b.valid()) return kInvalidIndex;
    const uint32_t r = F.faceRegion[a.idx];
    return r != kInvalidIndex && F.faceRegion[b.idx] == r ? r : kInvalidIndex;
  }

  void traceEdge(uint32_t id, HalfedgeId h) {
    uint32_t& e = out.graph.edgeMotorcycle[HalfedgeMesh::edge(h).idx];
    RA_CHECK_EQ(e, kInvalidIndex);
    e = id;
    ++out.graph.report.tracedEdges;
  }

  enum class End { Fail, Exit, Collision };

  // Which side of the trail through x (slot 1: counter-clockwise from the trail's back edge
  // before its forward edge, else 3) the outgoing halfedge c lies on.
  int8_t sideOf(VertexId x, HalfedgeId c) const {
    const HalfedgeId back = HalfedgeMesh::twin(HalfedgeId(throughIn[x.idx]));
    const HalfedgeId fwd(throughOut[x.idx]);
    for (HalfedgeId o = HalfedgeMesh::twin(m.prev(back)); o != back; o = HalfedgeMesh::twin(m.prev(o))) {
      if (o == c) return 1;
      if (o == fwd) return 3;
    }
    return -1;
  }

  // Routes motorcycle `id`, standing at fence vertex a (arrived along hArr), into region q along
  // its inside edge g: Dijkstra to the cheapest admissible end. Fills `route`.
  End routeThrough(uint32_t q, VertexId a, HalfedgeId hArr, HalfedgeId g, int32_t& oIn, int32_t& oOut,
                   int8_t& side, uint32_t& entryPoint, uint32_t& exitPoint, bool strict) {
    const FencedRegion& Q = F.regions[q];
    const int32_t v = Q.valence;
    route.clear();
    const uint32_t po = F.loopOut(m, q, a);
    if (po == kInvalidIndex) return End::Fail;
    const uint32_t aIn = F.loopPrev(q, po);
    uint32_t ref;
    if (F.loopTurn[aIn] == 0) {
      ref = po;
    } else if (F.loopTurn[aIn] == -1) {
      if (hArr.idx == F.loopHalfedges[aIn]) ref = po;
      else if (hArr.idx == (F.loopHalfedges[po] ^ 1u)) ref = aIn;
      else return End::Fail;
    } else {
      return End::Fail;
    }
    const int32_t oA = F.loopOrientation[ref];
    oIn = oOut = oA;
    entryPoint = F.loopTurn[aIn] == 0 ? aIn : kInvalidIndex;
    exitPoint = kInvalidIndex;
    const uint32_t startIdx = plan.regionStart.empty() ? kInvalidIndex : plan.regionStart[q];
    End end = End::Fail;
    HalfedgeId accepted;
    if (!shared && !ownRouter) ownRouter.emplace(lm, F, options.ccPenalty, options.turnPenalty);
    RegionRouter& router = shared ? *shared : *ownRouter;
    const bool found = router.search(q, g, &visitor, [&](HalfedgeId h) {
      const VertexId x = m.head(h);
      if (F.vertexRegion[x.idx] == q) {  // a visited inside vertex: a lateral collision?
        const uint32_t t = vertexTrail[x.idx];
        if (t == kInvalidIndex || trails[t].region != q || throughOut[x.idx] == kInvalidIndex) return false;
        const Trail& tr = trails[t];
        const int32_t d1 = mod(oA - tr.in, v), d2 = mod(oA - tr.out, v);
        if (!(d1 == 1 || d1 == v - 1 || d2 == 1 || d2 == v - 1)) return false;
        const int8_t s = sideOf(x, HalfedgeMesh::twin(h));
        if (s < 0 || (colliderSides[x.idx] & (1u << s))) return false;
        if (!strict) {  // optimistic: the orientation test alone (validated afterwards)
          side = s;
          end = End::Collision;
          accepted = h;
          return true;
        }
        // The two sub-regions the collision cuts off must be four-sided: counting turns strictly
        // between the entry a and the trail's fence end on each side, one turn is needed where a
        // itself turns by +1 for that side (a straight entry; the side a concave entry turns
        // towards), two where a is straight for it (the side A arrived along the fence from).
        {
          const uint32_t n = Q.loopCount;
          const bool concave = F.loopTurn[aIn] != 0;
          const int32_t rightNeed = concave && ref == aIn ? 2 : 1;
          const int32_t leftNeed = concave && ref == po ? 2 : 1;
          auto dist = [&](uint32_t p) { return (p + n - po) % n; };
          auto turnsTo = [&](uint32_t p) {  // strictly between a and p, counter-clockwise
            return F.loopOrientation[p] - F.loopOrientation[po] + (p < po ? v : 0);
          };
          auto turnsFrom = [&](uint32_t p) {  // strictly between p and a, counter-clockwise
            const uint32_t pOut = p + 1 == Q.firstLoop + n ? Q.firstLoop : p + 1;
            return F.loopOrientation[aIn] - F.loopOrientation[pOut] + (aIn < pOut ? v : 0);
          };
          if (tr.endA != kInvalidIndex && tr.endB != kInvalidIndex) {
            const uint32_t p1 = dist(tr.endA) < dist(tr.endB) ? tr.endA : tr.endB;
            const uint32_t p2 = p1 == tr.endA ? tr.endB : tr.endA;
            if (turnsTo(p1) != rightNeed || turnsFrom(p2) != leftNeed) return false;
          } else if (tr.star && tr.endB != kInvalidIndex) {  // the other side is a star sector
            if (turnsTo(tr.endB) != rightNeed && turnsFrom(tr.endB) != leftNeed) return false;
          } else {
            return false;  // no fence point to count turns to: not provably consistent
          }
        }
        side = s;
        end = End::Collision;
        accepted = h;
        return true;
      }
      const uint32_t pox = F.loopOut(m, q, x);
      if (pox == kInvalidIndex || m.isBoundary(x)) return false;
      const uint32_t xIn = F.loopPrev(q, pox);
      const int8_t turn = F.loopTurn[xIn];
      if (turn != 0 && turn != -1) return false;
      const int32_t T = F.loopOrientation[xIn] - oA + (xIn < ref ? v : 0);
      bool ccwFree = true, cwFree = true;
      if (Q.kind == RegionKind::Irregular && startIdx != kInvalidIndex) {
        const RegionStart& st = plan.starts[startIdx];
        for (uint32_t k = st.firstPath; k < st.firstPath + st.pathCount; ++k) {
          const uint32_t e = plan.paths[k].exitLoop;
          if (inCyclicRange(Q, e, po, xIn)) ccwFree = false;
          if (inCyclicRange(Q, e, pox, aIn)) cwFree = false;
        }
      }
      const HalfedgeId o = straight(m, h);
      bool ok;
      if (turn == 0) {  // through the one outward edge
        ok = (ccwFree && T == 2) || (cwFree && T == v - 2);
      } else if (o.idx == F.loopHalfedges[pox]) {  // concave: on along the fence, ahead
        ok = ccwFree && T == 2;
      } else if (o.idx == (F.loopHalfedges[xIn] ^ 1u)) {  // concave: on along the fence, back
        ok = cwFree && T == v - 1;
      } else {
        ok = false;
      }
      if (!ok) return false;
      oOut = oA + 2;
      exitPoint = turn == 0 ? xIn : kInvalidIndex;
      side = -1;
      if (visitor[x.idx] != kInvalidIndex) {  // stops on the fence
        end = End::Collision;
        accepted = h;
        return true;
      }
      const FaceId fa = m.face(o), fb = m.face(HalfedgeMesh::twin(o));
      if (fa.valid() && fb.valid() && F.faceRegion[fa.idx] == q && F.faceRegion[fb.idx] == q)
        return false;
      end = End::Exit;
      accepted = h;
      return true;
    });
    if (!found) return End::Fail;
    router.path(accepted, route);
    return end;
  }
  // Marks x as passed straight by a trail inside a region: virtual slots 0 (back) and 2.
  void passThrough(uint32_t x, HalfedgeId in, HalfedgeId outH, uint32_t t) {
    vertexTrail[x] = t;
    throughIn[x] = in.idx;
    throughOut[x] = outH.idx;
    out.virtualTurns.vertexValence[x] = 4;
    out.virtualTurns.halfedgeSlot[HalfedgeMesh::twin(in).idx] = 0;
    out.virtualTurns.halfedgeSlot[outH.idx] = 2;
  }

  // Commits `route` for motorcycle id inside region q; side: the collider's slot at a collision
  // inside q, else -1.
  void commitRoute(uint32_t id, uint32_t q, int32_t oIn, int32_t oOut, int8_t side, uint32_t entryPoint,
                   uint32_t exitPoint) {
    const uint32_t t = static_cast<uint32_t>(trails.size());
    trails.push_back({q, oIn, oOut, entryPoint, exitPoint, false});
    for (size_t i = 0; i < route.size(); ++i) {
      const HalfedgeId h(route[i]);
      traceEdge(id, h);
      const uint32_t x = m.head(h).idx;
      if (i + 1 < route.size()) {
        RA_CHECK_EQ(visitor[x], kInvalidIndex);
        visitor[x] = id;
        passThrough(x, h, HalfedgeId(route[i + 1]), t);
      } else if (side >= 0) {
        colliderSides[x] |= uint8_t(1u << side);
        out.virtualTurns.halfedgeSlot[HalfedgeMesh::twin(h).idx] = side;
      } else if (visitor[x] == kInvalidIndex) {
        visitor[x] = id;
      }
    }
  }

  uint32_t addMotorcycle(uint32_t vertex, HalfedgeId h, uint8_t stoppingDepth) {
    const uint32_t id = static_cast<uint32_t>(next.size());
    out.graph.spawnHalfedge.push_back(h.idx);
    next.push_back(h.idx);
    stopping.push_back(stoppingDepth);
    if (visitor[vertex] == kInvalidIndex) visitor[vertex] = id;
    return id;
  }

  // Motorcycle id stands at w, arrived along h, and is about to go straight. Routes it through
  // every region it enters; returns the halfedge it continues along, or invalid when it stopped.
  HalfedgeId continueFrom(uint32_t id, VertexId w, HalfedgeId h) {
    MotorcycleGraphReport& r = out.graph.report;
    HalfedgeId g = straight(m, h);
    for (uint32_t guard = 0; guard <= F.regions.size(); ++guard) {
      const uint32_t q = insideRegion(g);
      if (q == kInvalidIndex) return g;
      int32_t oIn = 0, oOut = 0;
      int8_t side = -1;
      uint32_t entryPoint = kInvalidIndex, exitPoint = kInvalidIndex;
      End end = routeThrough(q, w, h, g, oIn, oOut, side, entryPoint, exitPoint, true);
      if (end == End::Fail && stopping[id] == kNoMoreFallbacks) {
        end = routeThrough(q, w, h, g, oIn, oOut, side, entryPoint, exitPoint, false);
        out.trace.optimisticRoutes += end != End::Fail;
      }
      if (end == End::Fail) {
        ++out.trace.failedRoutes;
        const uint32_t po = F.loopOut(m, q, w);
        const bool straightEntry = po != kInvalidIndex && F.loopTurn[F.loopPrev(q, po)] == 0;
        const bool concaveEntry = po != kInvalidIndex && F.loopTurn[F.loopPrev(q, po)] == -1;
        if (options.stoppingMotorcycles && stopping[id] < options.maxStoppingDepth && concaveEntry) {
          // Arrived along one fence edge e1 at a concave vertex: the bar of the T is the other
          // fence edge e2 and the inside edge opposite it, which is routed like a motorcycle
          // that came along e2.
          const HalfedgeId inH(F.loopHalfedges[F.loopPrev(q, po)]), outH(F.loopHalfedges[po]);
          HalfedgeId e2, arrival;
          if (h == inH) e2 = outH, arrival = HalfedgeMesh::twin(outH);
          else if (h == HalfedgeMesh::twin(outH)) e2 = HalfedgeMesh::twin(inH), arrival = inH;
          if (e2.valid()) {
            ++out.trace.stoppingPairs;
            out.trace.stoppingRegions.push_back(q);
            ++r.lateralCollisions;
            const uint8_t depth = kNoMoreFallbacks;
            newcomers.push_back(addMotorcycle(w.idx, e2, uint8_t(stopping[id] + 1)));
            const uint32_t inner = addMotorcycle(w.idx, straight(m, arrival), depth);
            const HalfedgeId n = continueFrom(inner, w, arrival);
            if (n.valid()) {
              next[inner] = n.idx;
              newcomers.push_back(inner);
            }
            return HalfedgeId();
          }
        }
        if (options.stoppingMotorcycles && stopping[id] < options.maxStoppingDepth && straightEntry) {
          ++out.trace.stoppingPairs;
          out.trace.stoppingRegions.push_back(q);
          ++r.lateralCollisions;
          const HalfedgeId s1(F.loopHalfedges[po]), s2(F.loopHalfedges[F.loopPrev(q, po)] ^ 1u);
          for (HalfedgeId s : {s1, s2})
            if (out.graph.edgeMotorcycle[HalfedgeMesh::edge(s).idx] == kInvalidIndex)
              newcomers.push_back(addMotorcycle(w.idx, s, uint8_t(stopping[id] + 1)));
        } else {
          ++(straightEntry || stopping[id] == kNoMoreFallbacks ? out.trace.failedStopping
                                                               : out.trace.failedConcave);
          out.dissolve.push_back(q);
        }
        return HalfedgeId();
      }
      commitRoute(id, q, oIn, oOut, side, entryPoint, end == End::Exit ? exitPoint : kInvalidIndex);
      if (end == End::Collision) {
        ++out.trace.regionCollisions;
        ++r.lateralCollisions;
        return HalfedgeId();
      }
      ++out.trace.regionTraversals;
      h = HalfedgeId(route.back());
      w = m.head(h);
      g = straight(m, h);
    }
    return HalfedgeId();
  }

  void run() {
    MotorcycleGraphReport& r = out.graph.report;
    r.singularities = F.report.singularities;
    r.omittedMotorcycles = plan.report.omittedMotorcycles;
    r.artificialSingularities = plan.report.artificialSingularities;
    out.graph.vertexOmitted = plan.vertexOmitted;
    for (const Spawn& s : plan.spawns) addMotorcycle(s.vertex, HalfedgeId(s.halfedge), 0);
    std::vector<uint32_t> active;
    // Star paths first, to their exits.
    for (uint32_t id = 0; id < plan.spawns.size(); ++id) {
      const Spawn& s = plan.spawns[id];
      if (s.path == kInvalidIndex) {
        active.push_back(id);
        continue;
      }
      const SpawnPath& p = plan.paths[s.path];
      const uint32_t t = static_cast<uint32_t>(trails.size());
      trails.push_back({p.region, p.orientation, p.orientation, kInvalidIndex, p.exitLoop, true});
      const int32_t v = F.regions[p.region].valence;
      out.virtualTurns.vertexValence[s.vertex] = static_cast<uint8_t>(v);
      out.virtualTurns.halfedgeSlot[s.halfedge] = static_cast<int8_t>(mod(p.orientation, v));
      bool stopped = false;
      HalfedgeId h;
      for (uint32_t k = p.first; k < p.first + p.count && !stopped; ++k) {
        h = HalfedgeId(plan.pathHalfedges[k]);
        if (out.graph.edgeMotorcycle[HalfedgeMesh::edge(h).idx] != kInvalidIndex) {
          stopped = true;
          break;
        }
        traceEdge(id, h);
        const uint32_t x = m.head(h).idx;
        if (visitor[x] != kInvalidIndex) {
          ++r.lateralCollisions;
          stopped = true;
          break;
        }
        visitor[x] = id;
        if (k + 1 < p.first + p.count) passThrough(x, h, HalfedgeId(plan.pathHalfedges[k + 1]), t);
      }
      if (stopped) continue;
      const HalfedgeId g = continueFrom(id, m.head(h), h);
      if (!g.valid()) continue;
      next[id] = g.idx;
      active.push_back(id);
    }
    active.insert(active.end(), newcomers.begin(), newcomers.end());
    newcomers.clear();
    for (uint32_t id : active) rider[next[id]] = id;
    while (!active.empty()) {
      ++r.steps;
      size_t kept = 0;
      newcomers.clear();
      for (size_t i = 0; i < active.size(); ++i) {
        const uint32_t id = active[i];
        const HalfedgeId h(next[id]);
        if (rider[h.idx] == id) rider[h.idx] = kInvalidIndex;
        const uint32_t e = HalfedgeMesh::edge(h).idx;
        if (out.graph.edgeMotorcycle[e] != kInvalidIndex) continue;  // the other half of a head-on
        traceEdge(id, h);
        const VertexId w = m.head(h);
        if (visitor[w.idx] != kInvalidIndex) {
          if (rider[HalfedgeMesh::twin(h).idx] != kInvalidIndex)
            ++r.headOnCollisions;
          else
            ++r.lateralCollisions;
          continue;
        }
        visitor[w.idx] = id;
        if (m.isBoundary(w)) {
          ++r.boundaryStops;
          continue;
        }
        if (m.valence(w) != 4) {
          ++r.irregularStops;
          continue;
        }
        const HalfedgeId g = continueFrom(id, w, h);
        if (!g.valid()) continue;
        next[id] = g.idx;
        rider[g.idx] = id;
        active[kept++] = id;
      }
      active.resize(kept);
      for (uint32_t id : newcomers) {
        rider[next[id]] = id;
        active.push_back(id);
      }
    }
    r.motorcycles = static_cast<uint32_t>(next.size());
    std::sort(out.dissolve.begin(), out.dissolve.end());
    out.dissolve.erase(std::unique(out.dissolve.begin(), out.dissolve.end()), out.dissolve.end());
    std::vector<uint32_t>& st = out.trace.stoppingRegions;
    std::sort(st.begin(), st.end());
    st.erase(std::unique(st.begin(), st.end()), st.end());
  }
};

}  // namespace

GeneralizedGraph traceGeneralizedGraph(const LayoutMesh& lm, const FencedRegions& F,
                                       const SpawnPlan& plan, const GeneralizedTraceOptions& options,
                                       RegionRouter* router) {
  Tracer t(lm, F, plan, options, router);
  t.run();
  return std::move(t.out);
}

}  // namespace rectatlas::core::layout
