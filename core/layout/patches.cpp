// Paper §3.9 patch extraction and §3.10 subdivision reversal (see the header for the rules).
#include "rectatlas/core/layout/patches.h"

#include <algorithm>
#include <array>

#include "rectatlas/core/check.h"

namespace rectatlas::core::layout {

namespace {

std::string str(uint32_t x) { return std::to_string(x); }

}  // namespace

uint32_t PatchLayout::nonRectangularPatches() const {
  uint32_t n = 0;
  for (const Patch& p : patches) n += !p.rectangular();
  return n;
}

namespace {

// rotateArcs: an arc's next edge found by rotating from the arriving halfedge (the scratch
// overload) instead of scanning every outgoing halfedge of its vertex (the previous way, kept by
// the overload without scratch as LayoutOptions::fastRemoval's baseline); the same edge.
void extractInto(const LayoutMesh& lm, const std::vector<uint8_t>& edgeTraced,
                 const VirtualTurns* vt, PatchLayout& L, PatchScratch& scratch, bool rotateArcs);

}  // namespace

PatchLayout extractPatches(const LayoutMesh& lm, const std::vector<uint8_t>& edgeTraced,
                           const VirtualTurns* vt) {
  PatchLayout L;
  PatchScratch scratch;
  extractInto(lm, edgeTraced, vt, L, scratch, false);
  return L;
}

void extractPatches(const LayoutMesh& lm, const std::vector<uint8_t>& edgeTraced,
                    const VirtualTurns* vt, PatchLayout& L, PatchScratch& scratch) {
  extractInto(lm, edgeTraced, vt, L, scratch, true);
}

namespace {

void extractInto(const LayoutMesh& lm, const std::vector<uint8_t>& edgeTraced,
                 const VirtualTurns* vt, PatchLayout& L, PatchScratch& scratch, bool rotateArcs) {
  const HalfedgeMesh& m = lm.mesh();
  const uint32_t nV = m.vertexCount(), nE = m.edgeCount(), nF = m.faceCount();
  const uint32_t nH = m.halfedgeCount();
  RA_CHECK_EQ(edgeTraced.size(), size_t(nE));
  // Every member of L is replaced (storage kept): the result does not depend on what L held.
  L.patches.clear();
  L.faces.clear();
  L.loops.clear();
  L.loopHalfedges.clear();
  L.loopSweep.clear();
  L.corners.clear();
  L.sides.clear();
  L.sideArcs.clear();
  L.arcs.clear();
  L.arcHalfedges.clear();
  L.ccEdgesKept = 0;
  L.splitOriginalFaces = 0;
  L.edgeInGraph.resize(nE);
  for (uint32_t e = 0; e < nE; ++e) L.edgeInGraph[e] = edgeTraced[e] || m.isBoundary(EdgeId(e));
  auto inGraph = [&](HalfedgeId h) { return L.edgeInGraph[HalfedgeMesh::edge(h).idx] != 0; };

  // Flood fill across edges not in the graph; each patch's faces end up contiguous in L.faces.
  L.facePatch.assign(nF, kInvalidIndex);
  L.faces.reserve(nF);
  for (uint32_t seed = 0; seed < nF; ++seed) {
    if (L.facePatch[seed] != kInvalidIndex) continue;
    Patch p;
    const uint32_t id = static_cast<uint32_t>(L.patches.size());
    p.firstFace = static_cast<uint32_t>(L.faces.size());
    L.facePatch[seed] = id;
    L.faces.push_back(seed);
    for (size_t i = p.firstFace; i < L.faces.size(); ++i) {  // L.faces doubles as the BFS queue
      m.forEachHalfedge(FaceId(L.faces[i]), [&](HalfedgeId h) {
        if (inGraph(h)) return;
        const uint32_t n = m.face(HalfedgeMesh::twin(h)).idx;
        if (L.facePatch[n] == kInvalidIndex) {
          L.facePatch[n] = id;
          L.faces.push_back(n);
        }
      });
    }
    p.faceCount = static_cast<uint32_t>(L.faces.size()) - p.firstFace;
    std::sort(L.faces.begin() + p.firstFace, L.faces.end());
    L.patches.push_back(p);
  }

  // Boundary loops with the faces swept at each turn; corners and concave turns are nodes.
  L.vertexIsNode.assign(nV, 0);
  std::vector<uint8_t>& onLoop = scratch.onLoop;
  onLoop.assign(nH, 0);
  for (Patch& p : L.patches) {
    p.firstLoop = static_cast<uint32_t>(L.loops.size());
    p.firstCorner = static_cast<uint32_t>(L.corners.size());
    for (uint32_t i = p.firstFace; i < p.firstFace + p.faceCount; ++i) {
      m.forEachHalfedge(FaceId(L.faces[i]), [&](HalfedgeId h0) {
        if (!inGraph(h0) || onLoop[h0.idx]) return;
        PatchLoop loop;
        loop.first = static_cast<uint32_t>(L.loopHalfedges.size());
        HalfedgeId h = h0;
        do {
          RA_CHECK(!onLoop[h.idx]);
          onLoop[h.idx] = 1;
          L.loopHalfedges.push_back(h.idx);
          p.open |= m.isBoundary(HalfedgeMesh::twin(h));
          HalfedgeId g = m.next(h);
          uint32_t swept = 1;
          while (!inGraph(g)) {
            g = m.next(HalfedgeMesh::twin(g));
            ++swept;
            RA_CHECK_LE(swept, nF);
          }
          const uint32_t w = m.head(h).idx;
          if (vt && vt->vertexValence[w]) {  // virtual faces between the two slots
            const int n = vt->vertexValence[w];
            const int a = vt->halfedgeSlot[HalfedgeMesh::twin(h).idx], b = vt->halfedgeSlot[g.idx];
            if (a >= 0 && b >= 0) {
              const int d = ((a - b) % n + n) % n;
              swept = d == 0 ? n : d;
            }
          }
          L.loopSweep.push_back(swept);
          h = g;
        } while (h != h0);
        loop.count = static_cast<uint32_t>(L.loopHalfedges.size()) - loop.first;
        // Start the loop just after its first corner, so that sides are contiguous runs.
        const auto sweepBegin = L.loopSweep.begin() + loop.first;
        const auto firstCorner = std::find(sweepBegin, L.loopSweep.end(), 1u);
        if (firstCorner != L.loopSweep.end()) {
          const auto shift = (firstCorner - sweepBegin + 1) % loop.count;
          std::rotate(sweepBegin, sweepBegin + shift, L.loopSweep.end());
          std::rotate(L.loopHalfedges.begin() + loop.first,
                      L.loopHalfedges.begin() + loop.first + shift, L.loopHalfedges.end());
        }
        for (uint32_t k = loop.first; k < loop.first + loop.count; ++k) {
          const uint32_t w = m.head(HalfedgeId(L.loopHalfedges[k])).idx;
          if (L.loopSweep[k] == 1) L.corners.push_back(w);
          if (L.loopSweep[k] > 2) p.concaveTurns += L.loopSweep[k] - 2;
          if (L.loopSweep[k] != 2) L.vertexIsNode[w] = 1;
        }
        L.loops.push_back(loop);
      });
    }
    p.loopCount = static_cast<uint32_t>(L.loops.size()) - p.firstLoop;
    p.cornerCount = static_cast<uint32_t>(L.corners.size()) - p.firstCorner;
  }

  // Nodes by graph degree, then arcs between nodes; closed node-free cycles last.
  std::vector<uint32_t>& degree = scratch.degree;
  degree.assign(nV, 0);
  for (uint32_t e = 0; e < nE; ++e) {
    if (!L.edgeInGraph[e]) continue;
    const HalfedgeId h = HalfedgeMesh::halfedge(EdgeId(e));
    ++degree[m.tail(h).idx], ++degree[m.head(h).idx];
  }
  for (uint32_t v = 0; v < nV; ++v)
    if (degree[v] != 0 && degree[v] != 2) L.vertexIsNode[v] = 1;
  L.edgeArc.assign(nE, kInvalidIndex);
  std::vector<uint32_t>& arcHalfedgeOfEdge = scratch.arcHalfedgeOfEdge;
  arcHalfedgeOfEdge.assign(nE, kInvalidIndex);
  auto walkArc = [&](HalfedgeId h, bool closed) {
    Arc arc;
    arc.closed = closed;
    arc.first = static_cast<uint32_t>(L.arcHalfedges.size());
    const uint32_t id = static_cast<uint32_t>(L.arcs.size());
    while (true) {
      const uint32_t e = HalfedgeMesh::edge(h).idx;
      RA_CHECK_EQ(L.edgeArc[e], kInvalidIndex);
      L.edgeArc[e] = id;
      arcHalfedgeOfEdge[e] = h.idx;
      L.arcHalfedges.push_back(h.idx);
      arc.ccEdges += lm.isCC(EdgeId(e));
      const VertexId w = m.head(h);
      if (L.vertexIsNode[w.idx]) break;
      // w is not a node, so its graph degree is 2: the other graph edge at w is the first one
      // met rotating from h as the loop walk does (next within a face, across untraced edges;
      // a boundary halfedge's next is the next boundary halfedge, in the graph).
      HalfedgeId g;
      if (rotateArcs) {
        g = m.next(h);
        for (uint32_t turns = 0; !inGraph(g); ++turns) {
          RA_CHECK_LE(turns, nF);
          g = m.next(HalfedgeMesh::twin(g));
        }
        RA_CHECK(HalfedgeMesh::edge(g).idx != e);
      } else {
        m.forEachOutgoing(w, [&](HalfedgeId o) {
          if (inGraph(o) && HalfedgeMesh::edge(o).idx != e) g = o;
        });
        RA_CHECK(g.valid());
      }
      h = g;
    }
    arc.count = static_cast<uint32_t>(L.arcHalfedges.size()) - arc.first;
    L.arcs.push_back(arc);
  };
  for (uint32_t v = 0; v < nV; ++v) {
    if (!L.vertexIsNode[v] || degree[v] == 0) continue;
    m.forEachOutgoing(VertexId(v), [&](HalfedgeId h) {
      if (inGraph(h) && L.edgeArc[HalfedgeMesh::edge(h).idx] == kInvalidIndex) walkArc(h, false);
    });
  }
  for (uint32_t e = 0; e < nE; ++e) {
    if (!L.edgeInGraph[e] || L.edgeArc[e] != kInvalidIndex) continue;
    const HalfedgeId h = HalfedgeMesh::halfedge(EdgeId(e));
    L.vertexIsNode[m.tail(h).idx] = 1;
    walkArc(h, true);
  }

  // Sides: runs of loop halfedges between corners, split into arcs at nodes.
  for (Patch& p : L.patches) {
    p.firstSide = static_cast<uint32_t>(L.sides.size());
    for (uint32_t l = p.firstLoop; l < p.firstLoop + p.loopCount; ++l) {
      const PatchLoop& loop = L.loops[l];
      PatchSide side;
      side.loop = l;
      side.first = loop.first;
      side.firstArc = static_cast<uint32_t>(L.sideArcs.size());
      bool anyCorner = false;
      for (uint32_t k = loop.first; k < loop.first + loop.count; ++k) {
        const HalfedgeId h(L.loopHalfedges[k]);
        if (k == side.first || L.vertexIsNode[m.tail(h).idx]) {
          if (k != side.first) ++p.tNodes;
          const uint32_t e = HalfedgeMesh::edge(h).idx;
          L.sideArcs.push_back(2 * L.edgeArc[e] + (arcHalfedgeOfEdge[e] != h.idx));
        }
        if (L.loopSweep[k] == 1) {
          anyCorner = true;
          side.count = k + 1 - side.first;
          side.arcCount = static_cast<uint32_t>(L.sideArcs.size()) - side.firstArc;
          L.sides.push_back(side);
          side.first = k + 1;
          side.firstArc = static_cast<uint32_t>(L.sideArcs.size());
        }
      }
      if (!anyCorner) L.sideArcs.resize(side.firstArc);  // a loop without corners has no sides
    }
    p.sideCount = static_cast<uint32_t>(L.sides.size()) - p.firstSide;
  }

  // §3.10: CC edges outside the graph are dissolved; faces in terms of the input mesh.
  for (uint32_t e = 0; e < nE; ++e) L.ccEdgesKept += L.edgeInGraph[e] && lm.isCC(EdgeId(e));
  L.originalFacePatch.assign(lm.input->faceCount(), kInvalidIndex);
  for (uint32_t f = 0; f < nF; ++f) {
    uint32_t& o = L.originalFacePatch[lm.originFace(FaceId(f))];
    if (o == kInvalidIndex) {
      o = L.facePatch[f];
    } else if (o != L.facePatch[f] && o != kSplitFace) {
      o = kSplitFace;
      ++L.splitOriginalFaces;
    }
  }
}

}  // namespace

std::vector<SideChord> findSideChords(const PatchLayout& L, const LayoutMesh& lm) {
  PatchScratch scratch;
  return findSideChords(L, lm, scratch);
}

std::vector<SideChord> findSideChords(const PatchLayout& L, const LayoutMesh& lm,
                                      PatchScratch& scratch, bool firstOnly) {
  const HalfedgeMesh& m = lm.mesh();
  std::vector<SideChord> chords;
  std::vector<uint32_t>& posOf = scratch.posOf;
  posOf.assign(m.halfedgeCount(), kInvalidIndex);
  for (uint32_t k = 0; k < L.loopHalfedges.size(); ++k) posOf[L.loopHalfedges[k]] = k;
  std::vector<uint32_t>& sideOf = scratch.sideOf;  // rectangles only
  sideOf.assign(L.loopHalfedges.size(), kInvalidIndex);
  for (const Patch& p : L.patches) {
    if (!p.rectangular() || p.sideCount != 4) continue;
    for (uint32_t s = p.firstSide; s < p.firstSide + p.sideCount; ++s)
      for (uint32_t k = L.sides[s].first; k < L.sides[s].first + L.sides[s].count; ++k) sideOf[k] = s;
  }
  // The loop position leaving the local vertex at h's tail (h inside a patch): rotating as the
  // loop walk does (patches.h) from h reaches the loop halfedge out of its class of corners.
  auto outPos = [&](HalfedgeId h) {
    HalfedgeId g = h;
    do {
      g = m.next(HalfedgeMesh::twin(g));
      if (L.edgeInGraph[HalfedgeMesh::edge(g).idx]) return posOf[g.idx];
    } while (g != h);
    return kInvalidIndex;  // an inner vertex
  };
  // The sides through the vertex at the tail of loop position k: its own, and at a corner (the
  // first halfedge of a side) the side before too.
  auto sidesAt = [&](uint32_t k, uint32_t patch) -> std::array<uint32_t, 2> {
    const uint32_t s = sideOf[k];
    if (s == kInvalidIndex || L.sides[s].first != k) return {s, s};
    const Patch& P = L.patches[patch];
    return {s, s == P.firstSide ? P.firstSide + P.sideCount - 1 : s - 1};
  };
  for (uint32_t e = 0; e < m.edgeCount(); ++e) {
    if (L.edgeInGraph[e]) continue;
    const HalfedgeId h = HalfedgeMesh::halfedge(EdgeId(e));
    const uint32_t p = L.facePatch[m.face(h).idx];
    if (!L.patches[p].rectangular()) continue;
    const uint32_t ka = outPos(h), kb = outPos(HalfedgeMesh::twin(h));
    if (ka == kInvalidIndex || kb == kInvalidIndex || sideOf[ka] == kInvalidIndex) continue;
    const std::array<uint32_t, 2> a = sidesAt(ka, p), b = sidesAt(kb, p);
    for (uint32_t s : a)
      if (s == b[0] || s == b[1]) {
        chords.push_back({p, e, s});
        break;
      }
    if (firstOnly && !chords.empty()) break;
  }
  return chords;
}

std::string validate(const PatchLayout& L, const LayoutMesh& lm) {
  const HalfedgeMesh& m = lm.mesh();
  const uint32_t nE = m.edgeCount(), nF = m.faceCount();
  const uint32_t nP = static_cast<uint32_t>(L.patches.size());
  if (L.facePatch.size() != nF || L.edgeInGraph.size() != nE || L.edgeArc.size() != nE)
    return "per-element arrays do not match the layout mesh";
  auto inGraph = [&](HalfedgeId h) { return L.edgeInGraph[HalfedgeMesh::edge(h).idx] != 0; };

  // Every face in exactly one patch, and the face lists agree with facePatch.
  std::vector<uint32_t> listedIn(nF, kInvalidIndex);
  for (uint32_t p = 0; p < nP; ++p) {
    const Patch& P = L.patches[p];
    if (P.faceCount == 0) return "patch " + str(p) + " has no face";
    if (size_t(P.firstFace) + P.faceCount > L.faces.size())
      return "patch " + str(p) + " face range out of bounds";
    for (uint32_t i = P.firstFace; i < P.firstFace + P.faceCount; ++i) {
      const uint32_t f = L.faces[i];
      if (f >= nF) return "patch " + str(p) + " lists face " + str(f) + " out of range";
      if (listedIn[f] != kInvalidIndex)
        return "face " + str(f) + " is in two patches (" + str(listedIn[f]) + " and " + str(p) + ")";
      listedIn[f] = p;
      if (L.facePatch[f] != p)
        return "face " + str(f) + " is listed in patch " + str(p) + " but assigned to patch " +
               str(L.facePatch[f]);
    }
  }
  for (uint32_t f = 0; f < nF; ++f)
    if (listedIn[f] == kInvalidIndex) return "face " + str(f) + " is in no patch";

  // Maximal (no untraced edge between two patches) and connected (a flood fill reaches all).
  for (uint32_t e = 0; e < nE; ++e) {
    if (L.edgeInGraph[e]) continue;
    const HalfedgeId h = HalfedgeMesh::halfedge(EdgeId(e));
    if (m.isBoundary(EdgeId(e))) return "boundary edge " + str(e) + " is not in the graph";
    const uint32_t a = m.face(h).idx, b = m.face(HalfedgeMesh::twin(h)).idx;
    if (L.facePatch[a] != L.facePatch[b])
      return "untraced edge " + str(e) + " separates patches " + str(L.facePatch[a]) + " and " +
             str(L.facePatch[b]);
  }
  std::vector<uint8_t> reached(nF, 0);
  std::vector<uint32_t> stack;
  for (uint32_t p = 0; p < nP; ++p) {
    const Patch& P = L.patches[p];
    uint32_t count = 0;
    stack.assign(1, L.faces[P.firstFace]);
    reached[stack[0]] = 1;
    while (!stack.empty()) {
      const uint32_t f = stack.back();
      stack.pop_back();
      ++count;
      m.forEachHalfedge(FaceId(f), [&](HalfedgeId h) {
        if (inGraph(h)) return;
        const uint32_t n = m.face(HalfedgeMesh::twin(h)).idx;
        if (!reached[n] && L.facePatch[n] == p) reached[n] = 1, stack.push_back(n);
      });
    }
    if (count != P.faceCount)
      return "patch " + str(p) + " is not connected across untraced edges (" + str(count) + " of " +
             str(P.faceCount) + " faces reached)";
  }

  // Loops: closed, on the graph, patch on the left, covering each graph halfedge of the patch once.
  std::vector<uint8_t> covered(m.halfedgeCount(), 0);
  for (uint32_t p = 0; p < nP; ++p) {
    const Patch& P = L.patches[p];
    if (P.loopCount == 0) return "patch " + str(p) + " has no boundary loop";
    uint32_t corners = 0, concave = 0;
    for (uint32_t l = P.firstLoop; l < P.firstLoop + P.loopCount; ++l) {
      const PatchLoop& loop = L.loops[l];
      for (uint32_t k = loop.first; k < loop.first + loop.count; ++k) {
        const HalfedgeId h(L.loopHalfedges[k]);
        const HalfedgeId n(L.loopHalfedges[k + 1 < loop.first + loop.count ? k + 1 : loop.first]);
        if (!m.face(h).valid() || L.facePatch[m.face(h).idx] != p)
          return "loop " + str(l) + " of patch " + str(p) + " runs along another patch's face";
        if (!inGraph(h)) return "loop " + str(l) + " of patch " + str(p) + " leaves the graph";
        if (m.head(h) != m.tail(n)) return "loop " + str(l) + " of patch " + str(p) + " is not closed";
        if (covered[h.idx]++) return "halfedge " + str(h.idx) + " is on two loops";
        corners += L.loopSweep[k] == 1;
        concave += L.loopSweep[k] > 2 ? L.loopSweep[k] - 2 : 0;
      }
    }
    if (corners != P.cornerCount || concave != P.concaveTurns)
      return "patch " + str(p) + " corner count disagrees with its loops";
    if (!P.open && !P.rectangular())
      return "closed patch " + str(p) + " is not a rectangle (" + str(P.loopCount) + " loops, " +
             str(P.cornerCount) + " corners, " + str(P.concaveTurns) + " concave turns)";
    if (P.rectangular() && P.sideCount != 4)
      return "rectangular patch " + str(p) + " has " + str(P.sideCount) + " sides";
  }
  for (uint32_t h = 0; h < m.halfedgeCount(); ++h)
    if (!covered[h] && inGraph(HalfedgeId(h)) && !m.isBoundary(HalfedgeId(h)))
      return "graph halfedge " + str(h) + " of patch " + str(L.facePatch[m.face(HalfedgeId(h)).idx]) +
             " is on no loop";

  // Arcs: every graph edge on exactly one arc, chains running node to node.
  for (uint32_t e = 0; e < nE; ++e) {
    if (L.edgeInGraph[e] && L.edgeArc[e] >= L.arcs.size())
      return (lm.isCC(EdgeId(e)) ? "kept CC edge " : "graph edge ") + str(e) + " is on no arc";
    if (!L.edgeInGraph[e] && L.edgeArc[e] != kInvalidIndex)
      return "edge " + str(e) + " is on an arc but not in the graph";
  }
  for (uint32_t a = 0; a < L.arcs.size(); ++a) {
    const Arc& arc = L.arcs[a];
    for (uint32_t k = arc.first; k < arc.first + arc.count; ++k) {
      const HalfedgeId h(L.arcHalfedges[k]);
      if (L.edgeArc[HalfedgeMesh::edge(h).idx] != a) return "arc " + str(a) + " edge mismatch";
      const bool last = k + 1 == arc.first + arc.count;
      if (!last && m.head(h) != m.tail(HalfedgeId(L.arcHalfedges[k + 1])))
        return "arc " + str(a) + " is not a chain";
      if (!last && L.vertexIsNode[m.head(h).idx]) return "arc " + str(a) + " passes a node";
      if (last && !L.vertexIsNode[m.head(h).idx]) return "arc " + str(a) + " ends off a node";
    }
  }
  // Sides: each one the concatenation of its arcs, from corner to corner.
  for (uint32_t s = 0; s < L.sides.size(); ++s) {
    const PatchSide& side = L.sides[s];
    uint32_t k = side.first;
    for (uint32_t i = side.firstArc; i < side.firstArc + side.arcCount; ++i) {
      const Arc& arc = L.arcs[L.sideArcs[i] / 2];
      const bool reversed = L.sideArcs[i] & 1;
      for (uint32_t j = 0; j < arc.count; ++j, ++k) {
        const uint32_t ah = L.arcHalfedges[reversed ? arc.first + arc.count - 1 - j : arc.first + j];
        if (k >= side.first + side.count || L.loopHalfedges[k] != (reversed ? ah ^ 1u : ah))
          return "side " + str(s) + " is not a chain of arcs";
      }
    }
    if (k != side.first + side.count) return "side " + str(s) + " is not covered by its arcs";
  }

  // Rectangles' sides stay straight: no side chord squashes faces onto one.
  const std::vector<SideChord> chords = findSideChords(L, lm);
  if (!chords.empty()) {
    const HalfedgeId h = HalfedgeMesh::halfedge(EdgeId(chords[0].edge));
    return "patch " + str(chords[0].patch) + " has a side chord: edge " + str(chords[0].edge) + " (" +
           str(m.tail(h).idx) + "-" + str(m.head(h).idx) + ") joins two vertices of side " +
           str(chords[0].side) + " (" + str(chords.size()) + " side chords)";
  }

  // §3.10: kept CC edges are the only ones in the graph; split original faces have one inside.
  uint32_t kept = 0;
  std::vector<uint8_t> hasKeptCC(lm.input->faceCount(), 0);
  for (uint32_t e = 0; e < nE; ++e) {
    if (!L.edgeInGraph[e] || !lm.isCC(EdgeId(e))) continue;
    ++kept;
    hasKeptCC[lm.originFace(m.face(HalfedgeMesh::halfedge(EdgeId(e))))] = 1;
  }
  if (kept != L.ccEdgesKept) return "cc_edges_kept disagrees with the graph";
  for (uint32_t f = 0; f < nF; ++f) {
    const uint32_t o = lm.originFace(FaceId(f));
    const uint32_t op = L.originalFacePatch[o];
    if (op == kSplitFace) {
      if (!hasKeptCC[o]) return "original face " + str(o) + " is split without a kept CC edge";
    } else if (op != L.facePatch[f]) {
      return "original face " + str(o) + " is reported in patch " + str(op) + " but refined face " +
             str(f) + " lies in patch " + str(L.facePatch[f]);
    }
  }
  return "";
}

}  // namespace rectatlas::core::layout
