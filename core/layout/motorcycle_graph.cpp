// Paper §3.1: the original Motorcycle Graph with Eppstein's reduced spawning (see the header).
#include "rectatlas/core/layout/motorcycle_graph.h"

#include <string>

#include "rectatlas/core/check.h"
#include "rectatlas/core/errors.h"

namespace rectatlas::core::layout {

namespace {

enum : uint8_t { kUndecided = 0, kSpawned = 1, kOmitted = 2 };

struct Tracer {
  const HalfedgeMesh& m;
  std::vector<uint32_t> valence;
  std::vector<uint8_t> boundary;

  explicit Tracer(const HalfedgeMesh& mesh) : m(mesh) {
    valence.resize(m.vertexCount());
    boundary.resize(m.vertexCount());
    for (uint32_t v = 0; v < m.vertexCount(); ++v) {
      valence[v] = m.valence(VertexId(v));
      boundary[v] = m.isBoundary(VertexId(v));
    }
  }
  bool regular(uint32_t v) const { return valence[v] == (boundary[v] ? 3u : 4u); }
  // The outgoing halfedge of head(h) opposite to h's edge; head(h) is a regular interior vertex.
  HalfedgeId straight(HalfedgeId h) const {
    HalfedgeId g = HalfedgeMesh::twin(h);
    g = HalfedgeMesh::twin(m.prev(g));
    return HalfedgeMesh::twin(m.prev(g));
  }
  // Where the straight line leaving along h first meets an irregular interior vertex: the
  // outgoing halfedge there that runs back along the line; invalid at the boundary.
  uint32_t linePartner(HalfedgeId h) const {
    for (uint32_t steps = 0; steps <= m.edgeCount(); ++steps) {
      const uint32_t w = m.head(h).idx;
      if (boundary[w]) return kInvalidIndex;
      if (!regular(w)) return HalfedgeMesh::twin(h).idx;
      h = straight(h);
    }
    return kInvalidIndex;
  }
};

}  // namespace

uint32_t bestSpawnRotation(const std::vector<uint8_t>& score) {
  const uint32_t n = static_cast<uint32_t>(score.size()), spawns = (n + 1) / 2;
  const uint32_t rotations = n % 2 ? n : 2;
  uint32_t bestRot = 0;
  int bestScore = -1;
  for (uint32_t rot = 0; rot < rotations; ++rot) {
    int s = 0;
    for (uint32_t i = 0; i < n; ++i) s += score[i];
    for (uint32_t i = 0; i < spawns; ++i) s -= score[(rot + 2 * i) % n];
    if (s > bestScore) bestScore = s, bestRot = rot;
  }
  return bestRot;
}

MotorcycleGraph traceMotorcycleGraph(const HalfedgeMesh& m, const MotorcycleGraphOptions& options,
                                     const std::vector<uint8_t>* fullSpawn) {
  for (uint32_t f = 0; f < m.faceCount(); ++f)
    if (m.degree(FaceId(f)) != 4)
      throw InvalidInput("motorcycle graph: face " + std::to_string(f) + " has " +
                         std::to_string(m.degree(FaceId(f))) + " sides (needs a pure-quad mesh)");
  const uint32_t nV = m.vertexCount(), nH = m.halfedgeCount();
  MotorcycleGraph g;
  MotorcycleGraphReport& r = g.report;
  g.edgeMotorcycle.assign(m.edgeCount(), kInvalidIndex);
  g.vertexOmitted.assign(nV, 0);
  const Tracer t(m);

  std::vector<uint32_t> visitor(nV, kInvalidIndex);  // first motorcycle at each vertex
  std::vector<uint8_t> state(nH, kUndecided);        // spawn decision per outgoing halfedge
  auto spawn = [&](uint32_t v, HalfedgeId h) {
    const uint32_t id = static_cast<uint32_t>(g.spawnHalfedge.size());
    g.spawnHalfedge.push_back(h.idx);
    state[h.idx] = kSpawned;
    if (visitor[v] == kInvalidIndex) visitor[v] = id;
  };

  // Connected components over faces (vertex -> component through any incident face), to find
  // those without an irregular vertex.
  std::vector<uint32_t> faceComponent(m.faceCount(), kInvalidIndex), stack;
  uint32_t components = 0;
  for (uint32_t f0 = 0; f0 < m.faceCount(); ++f0) {
    if (faceComponent[f0] != kInvalidIndex) continue;
    faceComponent[f0] = components;
    stack.push_back(f0);
    while (!stack.empty()) {
      const uint32_t f = stack.back();
      stack.pop_back();
      m.forEachHalfedge(FaceId(f), [&](HalfedgeId h) {
        const FaceId n = m.face(HalfedgeMesh::twin(h));
        if (n.valid() && faceComponent[n.idx] == kInvalidIndex) {
          faceComponent[n.idx] = components;
          stack.push_back(n.idx);
        }
      });
    }
    ++components;
  }
  auto componentOf = [&](uint32_t v) {
    HalfedgeId h = m.halfedge(VertexId(v));
    if (m.isBoundary(h)) h = HalfedgeMesh::twin(m.prev(h));
    return faceComponent[m.face(h).idx];
  };
  std::vector<uint8_t> componentIrregular(components, 0);

  std::vector<HalfedgeId> out;  // outgoing halfedges of one vertex, reused
  std::vector<uint8_t> score;
  for (uint32_t v = 0; v < nV; ++v) {
    if (m.isIsolated(VertexId(v)) || t.regular(v)) continue;
    componentIrregular[componentOf(v)] = 1;
    ++r.singularities;
    out.clear();
    m.forEachOutgoing(VertexId(v), [&](HalfedgeId h) { out.push_back(h); });
    const uint32_t n = static_cast<uint32_t>(out.size());
    const bool full = !options.reducedSpawning || (fullSpawn && (*fullSpawn)[v]);
    if (t.boundary[v]) {
      ++r.irregularBoundary;
      // Chain of edges around v sharing faces: out[1] (boundary), out[2], ..., out[n-1], out[0]
      // (boundary). Both boundary edges are in the graph; no two consecutive chain edges may be
      // left untraced, so spawn every second interior one (chain position p = out index p + 1).
      uint32_t last = 0;
      for (uint32_t p = 1; p + 1 < n; ++p) {
        if (full || p - last == 2) {
          spawn(v, out[p + 1]);
          last = p;
        } else {
          state[out[p + 1].idx] = kOmitted;
          g.vertexOmitted[v] = 1;
          ++r.omittedMotorcycles;
        }
      }
      continue;
    }
    ++r.irregularInterior;
    if (full) {
      for (HalfedgeId h : out) spawn(v, h);
      continue;
    }
    // Reduced spawning: ceil(n/2) motorcycles at out[(rot + 2i) % n]; rotations 0..n-1 (odd n)
    // or 0..1 (even n). Score of an omitted edge: 2 when the irregular vertex at the far end of
    // its straight line already spawns back along it, 0 when that one omitted it too, else 1.
    const uint32_t spawns = (n + 1) / 2;
    score.resize(n);
    for (uint32_t i = 0; i < n; ++i) {
      const uint32_t p = t.linePartner(out[i]);
      score[i] = p == kInvalidIndex ? 1 : state[p] == kSpawned ? 2 : state[p] == kOmitted ? 0 : 1;
    }
    const uint32_t bestRot = bestSpawnRotation(score);
    for (HalfedgeId h : out) state[h.idx] = kOmitted;
    for (uint32_t i = 0; i < spawns; ++i) spawn(v, out[(bestRot + 2 * i) % n]);
    r.omittedMotorcycles += n - spawns;
    if (n > spawns) g.vertexOmitted[v] = 1;
  }

  if (options.artificialSingularities) {
    std::vector<uint32_t> chosen(components, kInvalidIndex);
    for (uint32_t v = 0; v < nV; ++v) {
      if (m.isIsolated(VertexId(v))) continue;
      const uint32_t c = componentOf(v);
      if (componentIrregular[c]) continue;
      // Prefer the first interior vertex; a component of boundary vertices only takes its first.
      if (chosen[c] == kInvalidIndex || (t.boundary[chosen[c]] && !t.boundary[v])) chosen[c] = v;
    }
    for (uint32_t c = 0; c < components; ++c) {
      if (chosen[c] == kInvalidIndex) continue;
      ++r.artificialSingularities;
      const uint32_t v = chosen[c];
      m.forEachOutgoing(VertexId(v), [&](HalfedgeId h) {
        if (!m.isBoundary(HalfedgeMesh::edge(h))) spawn(v, h);
      });
    }
  }
  r.motorcycles = static_cast<uint32_t>(g.spawnHalfedge.size());

  // Interleaved tracing. rider[h]: the motorcycle about to drive along h.
  std::vector<uint32_t> next(g.spawnHalfedge), rider(nH, kInvalidIndex), active;
  active.reserve(next.size());
  for (uint32_t id = 0; id < next.size(); ++id) {
    rider[next[id]] = id;
    active.push_back(id);
  }
  while (!active.empty()) {
    ++r.steps;
    size_t kept = 0;
    for (size_t i = 0; i < active.size(); ++i) {
      const uint32_t id = active[i];
      const HalfedgeId h(next[id]);
      rider[h.idx] = kInvalidIndex;
      const uint32_t e = HalfedgeMesh::edge(h).idx;
      if (g.edgeMotorcycle[e] != kInvalidIndex) continue;  // the other half of a head-on event
      g.edgeMotorcycle[e] = id;
      ++r.tracedEdges;
      const uint32_t w = m.head(h).idx;
      if (visitor[w] != kInvalidIndex) {
        if (rider[HalfedgeMesh::twin(h).idx] != kInvalidIndex)
          ++r.headOnCollisions;
        else
          ++r.lateralCollisions;
        continue;
      }
      visitor[w] = id;
      if (t.boundary[w]) {
        ++r.boundaryStops;
        continue;
      }
      if (!t.regular(w)) {
        ++r.irregularStops;
        continue;
      }
      const HalfedgeId s = t.straight(h);
      next[id] = s.idx;
      rider[s.idx] = id;
      active[kept++] = id;
    }
    active.resize(kept);
  }
  return g;
}

}  // namespace rectatlas::core::layout
