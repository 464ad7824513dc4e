// Removing redundant tracks (METHOD-NOTES "Tracing", the authors' replacement for §3.8's first
// fallback), before the patches are extracted again (§3.9). See the header for the rule.
#include "rectatlas/core/layout/track_removal.h"

#include <algorithm>
#include <deque>

#include "rectatlas/core/check.h"
#include "rectatlas/core/mesh_measure.h"
#include "rectatlas/core/union_find.h"

namespace rectatlas::core::layout {

namespace {

struct Remover {
  const HalfedgeMesh& m;
  const PatchLayout& L;
  const VirtualTurns* vt;
  std::vector<uint8_t>& traced;
  std::vector<uint8_t>& inGraph;
  // The patch wedge at head(h) left of graph halfedge h (h has a face on its left): the next
  // graph halfedge out of head(h) along the patch loop, its predecessor, the faces it sweeps.
  std::vector<uint32_t>&wNext, &wPrev, &wFaces;
  std::vector<uint32_t>& degree;
  UnionFind patches;
  std::vector<uint8_t> rect;
  std::vector<uint32_t> chain, other, back;
  std::vector<uint32_t>& edgePass;  // per edge: the last pass that tested its chain
  uint32_t pass = 0;
  static constexpr uint32_t kAny = kInvalidIndex;
  std::deque<uint32_t> queue;
  TrackRemovalReport report;
  double maxSide = 0;             // the size cap (3D length), 0: off
  std::vector<double> patchArea;  // per patch (at its union-find root): 3D area

  // The working arrays live in s (reused between calls; every one is reset here).
  Remover(const LayoutMesh& lm, const PatchLayout& layout, std::vector<uint8_t>& t, const VirtualTurns* v,
          TrackRemovalScratch& s)
      : m(lm.mesh()), L(layout), vt(v), traced(t), inGraph(s.inGraph), wNext(s.wNext),
        wPrev(s.wPrev), wFaces(s.wFaces), degree(s.degree), patches(layout.patches.size()),
        edgePass(s.edgePass) {
    const uint32_t nH = m.halfedgeCount(), nV = m.vertexCount();
    inGraph.assign(layout.edgeInGraph.begin(), layout.edgeInGraph.end());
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
    for (uint32_t p = 0; p < L.patches.size(); ++p) rect[p] = L.patches[p].rectangular();
  }

  // The size cap (header): its side maxPatchSide sqrt(total area); the patches' 3D areas.
  void setSizeCap(double maxPatchSide) {
    if (!(maxPatchSide > 0)) return;
    patchArea.assign(L.patches.size(), 0.0);
    double total = 0;
    for (uint32_t f = 0; f < m.faceCount(); ++f) {
      const double a = faceArea(m, FaceId(f));
      total += a;
      if (L.facePatch[f] < patchArea.size()) patchArea[L.facePatch[f]] += a;
    }
    maxSide = maxPatchSide * std::sqrt(total);
  }

  // Whether merging along chain c (3D length l, a whole side of both patches) lengthens the
  // patch past maxSide: its extent across the chain, (A_L + A_R) / l, above both maxSide and l
  // (when l itself is above maxSide both patches are already that long and the merge does not
  // lengthen them).
  bool tooLarge(const std::vector<uint32_t>& c, uint32_t pl, uint32_t pr) const {
    if (!(maxSide > 0)) return false;
    double l = 0;
    for (uint32_t h : c) l += edgeLength(m, HalfedgeId(h));
    const double across = (patchArea[pl] + patchArea[pr]) / std::max(l, 1e-300);
    return across > maxSide && across > l;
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

  // The chain through h0, from a to b, into `out`. False for a closed chain or a boundary one.
  bool walk(uint32_t h0, std::vector<uint32_t>& out) {
    out.clear();
    back.clear();
    if (!inGraphH(h0) || m.isBoundary(EdgeId(h0 >> 1))) return false;
    const uint32_t limit = m.edgeCount();
    uint32_t h = h0;
    out.push_back(h);
    while (passes(h)) {
      h = wNext[h];
      if (h == h0 || out.size() > limit) return false;
      out.push_back(h);
    }
    h = h0 ^ 1u;
    while (passes(h)) {
      h = wNext[h];
      if (h == (h0 ^ 1u) || back.size() > limit) return false;
      back.push_back(h ^ 1u);
    }
    std::reverse(back.begin(), back.end());
    out.insert(out.begin(), back.begin(), back.end());
    return true;
  }

  // What a removal of the chain h1 .. hk (from a to b) touches.
  struct Test {
    uint32_t h1, hk, a, b, pl, pr;
    uint32_t g1, p, g2, q;  // the wedges beside the chain at b (g1 after hk, p before twin hk)
                            // and at a (g2 after twin h1, q before h1)
  };

  // The header's rule for chain c, without changing anything.
  bool test(const std::vector<uint32_t>& c, Test& t) {
    t.h1 = c.front(), t.hk = c.back();
    t.a = m.tail(HalfedgeId(t.h1)).idx, t.b = m.head(HalfedgeId(t.hk)).idx;
    if (t.a == t.b) return false;
    t.pl = patches.find(L.facePatch[m.face(HalfedgeId(t.h1)).idx]);
    t.pr = patches.find(L.facePatch[m.face(HalfedgeId(t.h1 ^ 1u)).idx]);
    if (t.pl == t.pr || !rect[t.pl] || !rect[t.pr]) return false;
    // At b: PL's wedge after hk, PR's wedge before twin(hk); at a: PR's after twin(h1), PL's
    // before h1. Each a corner (one face), the merged wedge straight, no dangling edge left.
    t.g1 = wNext[t.hk], t.p = wPrev[t.hk ^ 1u];
    t.g2 = wNext[t.h1 ^ 1u], t.q = wPrev[t.h1];
    if (sweep(t.hk) != 1 || sweep(t.p) != 1 || sweep(t.h1 ^ 1u) != 1 || sweep(t.q) != 1) return false;
    if (t.g1 == (t.p ^ 1u) || t.g2 == (t.q ^ 1u)) return false;
    if (sweepOf(t.p, t.g1, wFaces[t.p] + wFaces[t.hk]) != 2) return false;
    if (sweepOf(t.q, t.g2, wFaces[t.q] + wFaces[t.h1 ^ 1u]) != 2) return false;
    return true;
  }

  // Removable chains that share a corner wedge with the chain of t at its ends: removing t's
  // chain makes those wedges straight, so each of them could no longer go.
  uint32_t conflicts(const Test& t) {
    uint32_t n = 0;
    Test u;
    for (uint32_t x : {t.g1, t.p ^ 1u, t.g2, t.q ^ 1u})
      if (walk(x, other) && test(other, u)) ++n;
    return n;
  }

  void remove(const std::vector<uint32_t>& c, const Test& t) {
    for (uint32_t h : c) {
      inGraph[h >> 1] = 0;
      traced[h >> 1] = 0;
      --degree[m.head(HalfedgeId(h)).idx];
      --degree[m.tail(HalfedgeId(h)).idx];
    }
    wNext[t.p] = t.g1, wPrev[t.g1] = t.p, wFaces[t.p] += wFaces[t.hk];
    wNext[t.q] = t.g2, wPrev[t.g2] = t.q, wFaces[t.q] += wFaces[t.h1 ^ 1u];
    for (uint32_t h : c) wNext[h] = wPrev[h] = wNext[h ^ 1u] = wPrev[h ^ 1u] = kInvalidIndex;
    patches.unite(t.pl, t.pr);
    if (!patchArea.empty()) {
      const double area = patchArea[t.pl] + patchArea[t.pr];
      patchArea[patches.find(t.pl)] = area;
    }
    ++report.removedTracks;
    report.removedEdges += static_cast<uint32_t>(c.size());
    // Only chains ending at a or b can have changed.
    for (uint32_t v : {t.a, t.b})
      m.forEachOutgoing(VertexId(v), [&](HalfedgeId o) {
        if (inGraphH(o.idx) && !m.isBoundary(HalfedgeMesh::edge(o))) queue.push_back(o.idx);
      });
  }

  // Tests the chain through h and removes it when the rule allows and it has at most maxConflicts
  // conflicts. Chains tested in this pass are marked so a pass tests each once (unless a removal
  // next to it queues it again).
  bool tryRemove(uint32_t h, uint32_t maxConflicts) {
    if (!walk(h, chain)) return false;
    for (uint32_t x : chain) edgePass[x >> 1] = pass;
    ++report.tested;
    Test t;
    if (!test(chain, t)) return false;
    if (maxConflicts != kAny && conflicts(t) > maxConflicts) return false;
    if (tooLarge(chain, t.pl, t.pr)) {
      ++report.sizeCapped;
      return false;
    }
    remove(chain, t);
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
    std::vector<uint32_t> starts;
    for (uint32_t i : arcs)
      if (!L.arcs[i].closed) starts.push_back(L.arcHalfedges[L.arcs[i].first]);
    edgePass.assign(m.edgeCount(), 0);
    // Least-conflict first: chains whose removal blocks no other removable chain go first, then
    // those blocking one, and so on, one pass per level; the last
    // level takes every removable chain, in order. A removal queues the chains at its two ends
    // (the only ones whose test can change) for the same level. Every current chain contains an arc of L, so
    // the arcs' first halfedges reach them all.
    for (uint32_t level : {0u, 1u, 2u, kAny}) {
      ++pass;
      for (uint32_t h : starts) {
        if (!inGraphH(h) || edgePass[h >> 1] == pass) continue;
        tryRemove(h, level);
        while (!queue.empty()) {
          const uint32_t g = queue.front();
          queue.pop_front();
          tryRemove(g, level);
        }
      }
    }
  }
};

}  // namespace

TrackRemovalReport removeRedundantTracks(const LayoutMesh& lm, const PatchLayout& L,
                                         std::vector<uint8_t>& edgeTraced,
                                         const VirtualTurns* virtualTurns, TrackOrder order,
                                         double maxPatchSide) {
  TrackRemovalScratch scratch;
  return removeRedundantTracks(lm, L, edgeTraced, virtualTurns, order, scratch, maxPatchSide);
}

TrackRemovalReport removeRedundantTracks(const LayoutMesh& lm, const PatchLayout& L,
                                         std::vector<uint8_t>& edgeTraced,
                                         const VirtualTurns* virtualTurns, TrackOrder order,
                                         TrackRemovalScratch& scratch, double maxPatchSide) {
  RA_CHECK_EQ(edgeTraced.size(), size_t(lm.mesh().edgeCount()));
  RA_CHECK_EQ(L.edgeInGraph.size(), edgeTraced.size());
  Remover r(lm, L, edgeTraced, virtualTurns, scratch);
  r.setSizeCap(maxPatchSide);
  r.run(order);
  return r.report;
}

}  // namespace rectatlas::core::layout
