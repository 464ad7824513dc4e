// Removing redundant tracks (METHOD-NOTES "Tracing", the authors' replacement for §3.8's first
// fallback), before the patches are extracted again (§3.9). See the header for the rule.
#include "rectatlas/core/layout/track_removal.h"

#include <algorithm>
#include <deque>

#include "rectatlas/core/check.h"
#include "rectatlas/core/union_find.h"

namespace rectatlas::core::layout {

namespace {

struct Remover {
  const HalfedgeMesh& m;
  const PatchLayout& L;
  const VirtualTurns* vt;
  std::vector<uint8_t>& traced;
  std::vector<uint8_t> inGraph;
  // The patch wedge at head(h) left of graph halfedge h (h has a face on its left): the next
  // graph halfedge out of head(h) along the patch loop, its predecessor, the faces it sweeps.
  std::vector<uint32_t> wNext, wPrev, wFaces;
  std::vector<uint32_t> degree;
  UnionFind patches;
  std::vector<uint8_t> rect;
  std::vector<std::vector<uint32_t>> perim;  // per patch root: graph halfedges, patch on the left
  std::vector<uint32_t> chainMark, perimMark;
  uint32_t stamp = 0;
  std::vector<uint32_t> chain, back;
  std::deque<uint32_t> queue;
  TrackRemovalReport report;

  Remover(const LayoutMesh& lm, const PatchLayout& layout, std::vector<uint8_t>& t, const VirtualTurns* v)
      : m(lm.mesh()), L(layout), vt(v), traced(t), inGraph(layout.edgeInGraph),
        patches(layout.patches.size()) {
    const uint32_t nH = m.halfedgeCount(), nV = m.vertexCount();
    wNext.assign(nH, kInvalidIndex);
    wPrev.assign(nH, kInvalidIndex);
    wFaces.assign(nH, 0);
    degree.assign(nV, 0);
    for (uint32_t h = 0; h < nH; ++h) {
      const HalfedgeId hh(h);
      if (!inGraph[HalfedgeMesh::edge(hh).idx]) continue;
      ++degree[m.head(hh).idx];
      if (!m.face(hh).valid()) continue;
      HalfedgeId g = m.next(hh);
      uint32_t faces = 1;
      while (!inGraph[HalfedgeMesh::edge(g).idx]) {  // as extractPatches walks its loops
        g = m.next(HalfedgeMesh::twin(g));
        ++faces;
      }
      wNext[h] = g.idx;
      wPrev[g.idx] = h;
      wFaces[h] = faces;
    }
    rect.resize(L.patches.size());
    perim.resize(L.patches.size());
    for (uint32_t p = 0; p < L.patches.size(); ++p) {
      const Patch& P = L.patches[p];
      rect[p] = P.rectangular();
      for (uint32_t l = P.firstLoop; l < P.firstLoop + P.loopCount; ++l)
        for (uint32_t k = L.loops[l].first; k < L.loops[l].first + L.loops[l].count; ++k)
          perim[p].push_back(L.loopHalfedges[k]);
    }
    chainMark.assign(nV, 0);
    perimMark.assign(nV, 0);
  }

  // extractPatches' turn count for the wedge from h to g sweeping `faces` faces.
  uint32_t sweepOf(uint32_t h, uint32_t g, uint32_t faces) const {
    const uint32_t w = m.head(HalfedgeId(h)).idx;
    if (vt && vt->vertexValence[w]) {
      const int n = vt->vertexValence[w];
      const int a = vt->halfedgeSlot[h ^ 1u], b = vt->halfedgeSlot[g];
      if (a >= 0 && b >= 0) {
        const int d = ((a - b) % n + n) % n;
        return static_cast<uint32_t>(d == 0 ? n : d);
      }
    }
    return faces;
  }
  uint32_t sweep(uint32_t h) const { return sweepOf(h, wNext[h], wFaces[h]); }
  bool inGraphH(uint32_t h) const { return inGraph[h >> 1] != 0; }

  // Whether the chain arriving along h continues straight through head(h) (not a node).
  bool passes(uint32_t h) const {
    const VertexId x = m.head(HalfedgeId(h));
    if (degree[x.idx] != 2 || m.isBoundary(x)) return false;
    const uint32_t o = wNext[h];
    return sweep(h) == 2 && sweep(o ^ 1u) == 2;
  }

  // The chain through h0, from a to b, into `chain`. False for a closed chain or a boundary one.
  bool walk(uint32_t h0) {
    chain.clear();
    back.clear();
    if (!inGraphH(h0) || m.isBoundary(EdgeId(h0 >> 1))) return false;
    const uint32_t limit = m.edgeCount();
    uint32_t h = h0;
    chain.push_back(h);
    while (passes(h)) {
      h = wNext[h];
      if (h == h0 || chain.size() > limit) return false;
      chain.push_back(h);
    }
    h = h0 ^ 1u;
    while (passes(h)) {
      h = wNext[h];
      if (h == (h0 ^ 1u) || back.size() > limit) return false;
      back.push_back(h ^ 1u);
    }
    std::reverse(back.begin(), back.end());
    chain.insert(chain.begin(), back.begin(), back.end());
    return true;
  }

  // Tests the chain in `chain` and removes it when the header's rule allows.
  bool tryRemove() {
    ++report.tested;
    const uint32_t h1 = chain.front(), hk = chain.back();
    const uint32_t a = m.tail(HalfedgeId(h1)).idx, b = m.head(HalfedgeId(hk)).idx;
    if (a == b) return false;
    const uint32_t pl = patches.find(L.facePatch[m.face(HalfedgeId(h1)).idx]);
    const uint32_t pr = patches.find(L.facePatch[m.face(HalfedgeId(h1 ^ 1u)).idx]);
    if (pl == pr || !rect[pl] || !rect[pr]) return false;
    // At b: PL's wedge after hk, PR's wedge before twin(hk); at a: PR's after twin(h1), PL's
    // before h1. Each a corner (one face), the merged wedge straight, no dangling edge left.
    const uint32_t g1 = wNext[hk], p = wPrev[hk ^ 1u];
    const uint32_t g2 = wNext[h1 ^ 1u], q = wPrev[h1];
    if (sweep(hk) != 1 || sweep(p) != 1 || sweep(h1 ^ 1u) != 1 || sweep(q) != 1) return false;
    if (g1 == (p ^ 1u) || g2 == (q ^ 1u)) return false;
    if (sweepOf(p, g1, wFaces[p] + wFaces[hk]) != 2) return false;
    if (sweepOf(q, g2, wFaces[q] + wFaces[h1 ^ 1u]) != 2) return false;
    // The two patches meet along the chain only.
    ++stamp;
    chainMark[a] = stamp;
    for (uint32_t h : chain) chainMark[m.head(HalfedgeId(h)).idx] = stamp;
    for (uint32_t h : perim[pl])
      if (inGraphH(h)) perimMark[m.tail(HalfedgeId(h)).idx] = stamp;
    for (uint32_t h : perim[pr]) {
      if (!inGraphH(h)) continue;
      const uint32_t x = m.tail(HalfedgeId(h)).idx;
      if (perimMark[x] == stamp && chainMark[x] != stamp) return false;
    }
    // Remove: the graph, the wedges at both ends, the patches.
    for (uint32_t h : chain) {
      inGraph[h >> 1] = 0;
      traced[h >> 1] = 0;
      --degree[m.head(HalfedgeId(h)).idx];
      --degree[m.tail(HalfedgeId(h)).idx];
    }
    wNext[p] = g1, wPrev[g1] = p, wFaces[p] += wFaces[hk];
    wNext[q] = g2, wPrev[g2] = q, wFaces[q] += wFaces[h1 ^ 1u];
    for (uint32_t h : chain) {
      wNext[h] = wPrev[h] = wNext[h ^ 1u] = wPrev[h ^ 1u] = kInvalidIndex;
    }
    patches.unite(pl, pr);
    const uint32_t root = patches.find(pl), other = root == pl ? pr : pl;
    std::vector<uint32_t> merged;
    merged.reserve(perim[pl].size() + perim[pr].size());
    for (uint32_t s : {pl, pr})
      for (uint32_t h : perim[s])
        if (inGraphH(h)) merged.push_back(h);
    perim[root] = std::move(merged);
    perim[other].clear();
    perim[other].shrink_to_fit();
    ++report.removedTracks;
    report.removedEdges += static_cast<uint32_t>(chain.size());
    // Only chains ending at a or b can have changed.
    for (uint32_t v : {a, b})
      m.forEachOutgoing(VertexId(v), [&](HalfedgeId o) {
        if (inGraphH(o.idx) && !m.isBoundary(HalfedgeMesh::edge(o))) queue.push_back(o.idx);
      });
    return true;
  }

  void run(TrackOrder order) {
    std::vector<uint32_t> arcs(L.arcs.size());
    for (uint32_t i = 0; i < arcs.size(); ++i) arcs[i] = i;
    if (order == TrackOrder::LongestFirst)
      std::stable_sort(arcs.begin(), arcs.end(),
                       [&](uint32_t x, uint32_t y) { return L.arcs[x].count > L.arcs[y].count; });
    else if (order == TrackOrder::ShortestFirst)
      std::stable_sort(arcs.begin(), arcs.end(),
                       [&](uint32_t x, uint32_t y) { return L.arcs[x].count < L.arcs[y].count; });
    for (uint32_t i : arcs) {
      const Arc& arc = L.arcs[i];
      if (arc.closed) continue;
      queue.push_back(L.arcHalfedges[arc.first]);
    }
    while (!queue.empty()) {
      const uint32_t h = queue.front();
      queue.pop_front();
      if (walk(h)) tryRemove();
    }
  }
};

}  // namespace

TrackRemovalReport removeRedundantTracks(const LayoutMesh& lm, const PatchLayout& L,
                                         std::vector<uint8_t>& edgeTraced,
                                         const VirtualTurns* virtualTurns, TrackOrder order) {
  RA_CHECK_EQ(edgeTraced.size(), size_t(lm.mesh().edgeCount()));
  RA_CHECK_EQ(L.edgeInGraph.size(), edgeTraced.size());
  Remover r(lm, L, edgeTraced, virtualTurns);
  r.run(order);
  return r.report;
}

}  // namespace rectatlas::core::layout
