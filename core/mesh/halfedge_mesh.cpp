// HalfedgeMesh::build: polygon soup -> halfedge connectivity with local non-manifold splits.
//
// Cost: O(corners) time and memory. Adjacency is built as count / prefix-sum / fill over the
// smaller vertex of each edge, so no hash map and no per-element allocation is involved.
#include "rectatlas/core/halfedge_mesh.h"

#include <algorithm>
#include <numeric>
#include <string>

#include "rectatlas/core/check.h"
#include "rectatlas/core/union_find.h"

namespace rectatlas::core {

HalfedgeMesh HalfedgeMesh::build(const PolygonSoup& soup, MeshBuildReport* reportOut) {
  MeshBuildReport report;
  report.inputVertices = soup.vertexCount();
  report.inputFaces = soup.faceCount();
  const uint32_t nInputV = soup.vertexCount();

  // 1. Clean faces: merge consecutive repeated corners (cyclically); drop faces that keep fewer
  //    than three distinct vertices. keptCorners holds soup corner indices, in face order.
  std::vector<uint32_t> keptStart{0}, keptCorners, keptFace;
  keptCorners.reserve(soup.corners.size());
  keptFace.reserve(soup.faceCount());
  std::vector<uint32_t> seenStamp(nInputV, kInvalidIndex);
  for (uint32_t f = 0; f < soup.faceCount(); ++f) {
    const size_t begin = keptCorners.size();
    for (uint32_t c = soup.faceStart[f]; c < soup.faceStart[f + 1]; ++c) {
      if (keptCorners.size() > begin && soup.corners[keptCorners.back()] == soup.corners[c]) {
        ++report.collapsedCorners;
        continue;
      }
      keptCorners.push_back(c);
    }
    while (keptCorners.size() - begin > 1 &&
           soup.corners[keptCorners[begin]] == soup.corners[keptCorners.back()]) {
      keptCorners.pop_back();
      ++report.collapsedCorners;
    }
    uint32_t distinct = 0;
    for (size_t k = begin; k < keptCorners.size(); ++k) {
      const uint32_t v = soup.corners[keptCorners[k]];
      if (seenStamp[v] != f) seenStamp[v] = f, ++distinct;
    }
    if (distinct < 3) {
      keptCorners.resize(begin);
      ++report.droppedFaces;
      continue;
    }
    keptStart.push_back(static_cast<uint32_t>(keptCorners.size()));
    keptFace.push_back(f);
  }
  const uint32_t nF = static_cast<uint32_t>(keptFace.size());
  const uint32_t nFH = static_cast<uint32_t>(keptCorners.size());  // face halfedges

  // Face halfedge k runs from corner k to the next corner of its face.
  std::vector<uint32_t> fhFace(nFH), fhTail(nFH);
  for (uint32_t f = 0; f < nF; ++f)
    for (uint32_t k = keptStart[f]; k < keptStart[f + 1]; ++k) {
      fhFace[k] = f;
      fhTail[k] = soup.corners[keptCorners[k]];
    }
  auto nextOf = [&](uint32_t k) {
    return k + 1 == keptStart[fhFace[k] + 1] ? keptStart[fhFace[k]] : k + 1;
  };
  auto prevOf = [&](uint32_t k) {
    return k == keptStart[fhFace[k]] ? keptStart[fhFace[k] + 1] - 1 : k - 1;
  };
  auto headOf = [&](uint32_t k) { return fhTail[nextOf(k)]; };

  // 2. Pair face halfedges into edges. Bucket by the smaller endpoint (count / prefix / fill),
  //    then sort each (small) bucket by the larger endpoint: a run of equal ones is one edge.
  std::vector<uint32_t> bucketStart(nInputV + 1, 0), bucket(nFH);
  for (uint32_t k = 0; k < nFH; ++k) ++bucketStart[std::min(fhTail[k], headOf(k)) + 1];
  std::partial_sum(bucketStart.begin(), bucketStart.end(), bucketStart.begin());
  {
    std::vector<uint32_t> fill(bucketStart.begin(), bucketStart.end() - 1);
    for (uint32_t k = 0; k < nFH; ++k) bucket[fill[std::min(fhTail[k], headOf(k))]++] = k;
  }
  std::vector<uint32_t> partner(nFH, kInvalidIndex);
  auto otherEnd = [&](uint32_t k) { return std::max(fhTail[k], headOf(k)); };
  for (uint32_t v = 0; v < nInputV; ++v) {
    const auto begin = bucket.begin() + bucketStart[v], end = bucket.begin() + bucketStart[v + 1];
    // Increasing halfedge index within an edge: deterministic pairing.
    std::sort(begin, end, [&](uint32_t a, uint32_t b) {
      const uint32_t oa = otherEnd(a), ob = otherEnd(b);
      return oa != ob ? oa < ob : a < b;
    });
    for (auto run = begin; run != end;) {
      auto runEnd = run + 1;
      while (runEnd != end && otherEnd(*runEnd) == otherEnd(*run)) ++runEnd;
      const uint32_t size = static_cast<uint32_t>(runEnd - run);
      if (size > 1) {
        if (size > 2) ++report.nonmanifoldEdges;
        // Pair each halfedge with the first unpaired opposite one of another face.
        uint32_t paired = 0;
        for (auto a = run; a != runEnd; ++a) {
          if (partner[*a] != kInvalidIndex) continue;
          for (auto b = a + 1; b != runEnd; ++b)
            if (partner[*b] == kInvalidIndex && fhTail[*a] != fhTail[*b] &&
                fhFace[*a] != fhFace[*b]) {
              partner[*a] = *b, partner[*b] = *a;
              paired += 2;
              break;
            }
        }
        if (size == 2 && paired == 0 && fhTail[run[0]] == fhTail[run[1]])
          ++report.inconsistentEdges;
        report.openedEdgeSides += size - paired;
      }
      run = runEnd;
    }
  }

  // 3. Number the edges in face order: face halfedge k goes to 2e, its partner (or a new boundary
  //    halfedge) to 2e + 1.
  std::vector<uint32_t> fhToHe(nFH, kInvalidIndex);
  uint32_t nE = 0;
  for (uint32_t k = 0; k < nFH; ++k) {
    if (fhToHe[k] != kInvalidIndex) continue;
    fhToHe[k] = 2 * nE;
    if (partner[k] != kInvalidIndex) fhToHe[partner[k]] = 2 * nE + 1;
    ++nE;
  }
  const uint32_t nH = 2 * nE;

  HalfedgeMesh m;
  m.heVertex_.assign(nH, kInvalidIndex);
  m.heNext_.assign(nH, kInvalidIndex);
  m.hePrev_.assign(nH, kInvalidIndex);
  m.heFace_.assign(nH, kInvalidIndex);
  m.heCorner_.assign(nH, kInvalidIndex);
  m.faceHalfedge_.resize(nF);
  m.faceDegree_.resize(nF);
  m.originalFace_ = keptFace;
  for (uint32_t k = 0; k < nFH; ++k) {
    const uint32_t h = fhToHe[k];
    m.heFace_[h] = fhFace[k];
    m.heNext_[h] = fhToHe[nextOf(k)];
    m.hePrev_[h] = fhToHe[prevOf(k)];
    m.heCorner_[h] = keptCorners[k];
  }
  for (uint32_t f = 0; f < nF; ++f) {
    m.faceHalfedge_[f] = fhToHe[keptStart[f]];
    m.faceDegree_[f] = keptStart[f + 1] - keptStart[f];
  }

  // 4. Split every vertex into its fans. Two corners of one vertex are in the same fan when they
  //    are linked by an edge: h and twin(prev(h)), both face halfedges leaving the vertex.
  UnionFind fans(nFH);
  for (uint32_t k = 0; k < nFH; ++k) {
    const uint32_t p = prevOf(k);
    if (partner[p] != kInvalidIndex) fans.unite(k, partner[p]);
  }
  std::vector<uint32_t> fanVertex(nFH, kInvalidIndex);  // by union-find root
  std::vector<char> vertexUsed(nInputV, 0);
  m.positions_ = soup.positions;
  m.originalVertex_.resize(nInputV);
  std::iota(m.originalVertex_.begin(), m.originalVertex_.end(), 0u);
  for (uint32_t k = 0; k < nFH; ++k) {
    const uint32_t root = fans.find(k);
    if (fanVertex[root] == kInvalidIndex) {
      const uint32_t v = fhTail[k];
      if (!vertexUsed[v]) {
        vertexUsed[v] = 1;
        fanVertex[root] = v;
      } else {
        fanVertex[root] = static_cast<uint32_t>(m.positions_.size());
        m.positions_.push_back(soup.positions[v]);
        m.originalVertex_.push_back(v);
        ++report.splitVertices;
      }
    }
    m.heVertex_[fhToHe[k]] = fanVertex[root];
  }
  const uint32_t nV = static_cast<uint32_t>(m.positions_.size());
  report.unreferencedVertices =
      static_cast<uint32_t>(std::count(vertexUsed.begin(), vertexUsed.end(), 0));

  // 5. Boundary halfedges: tail = head of the face twin; each vertex has at most one boundary
  //    halfedge leaving it (one fan, at most one gap), which links the boundary loops.
  m.vertexHalfedge_.assign(nV, kInvalidIndex);
  for (uint32_t h = 0; h < nH; ++h) {
    if (m.heFace_[h] != kInvalidIndex) {
      if (m.vertexHalfedge_[m.heVertex_[h]] == kInvalidIndex) m.vertexHalfedge_[m.heVertex_[h]] = h;
      continue;
    }
    const uint32_t t = h ^ 1u;  // its face twin
    m.heVertex_[h] = m.heVertex_[m.heNext_[t]];
  }
  for (uint32_t h = 0; h < nH; ++h)
    if (m.heFace_[h] == kInvalidIndex) m.vertexHalfedge_[m.heVertex_[h]] = h;
  for (uint32_t h = 0; h < nH; ++h) {
    if (m.heFace_[h] != kInvalidIndex) continue;
    const uint32_t headVertex = m.heVertex_[h ^ 1u];
    const uint32_t n = m.vertexHalfedge_[headVertex];
    RA_CHECK(m.heFace_[n] == kInvalidIndex);
    m.heNext_[h] = n;
    m.hePrev_[n] = h;
  }

  if (reportOut) *reportOut = report;
  return m;
}

uint32_t HalfedgeMesh::valence(VertexId v) const {
  uint32_t n = 0;
  forEachOutgoing(v, [&](HalfedgeId) { ++n; });
  return n;
}

std::string HalfedgeMesh::validateConnectivity() const {
  const uint32_t nH = halfedgeCount(), nV = vertexCount(), nF = faceCount();
  auto str = [](uint32_t x) { return std::to_string(x); };
  if (nH % 2) return "odd number of halfedges";
  if (heNext_.size() != nH || hePrev_.size() != nH || heFace_.size() != nH ||
      heCorner_.size() != nH)
    return "halfedge arrays differ in length";
  if (positions_.size() != nV || originalVertex_.size() != nV) return "vertex arrays differ";
  if (faceDegree_.size() != nF || originalFace_.size() != nF) return "face arrays differ";
  std::vector<uint32_t> outgoing(nV, 0);
  for (uint32_t h = 0; h < nH; ++h) {
    if (heNext_[h] >= nH || hePrev_[h] >= nH || heVertex_[h] >= nV)
      return "halfedge " + str(h) + " has an index out of range";
    if (hePrev_[heNext_[h]] != h) return "prev(next(h)) != h at halfedge " + str(h);
    if (heFace_[heNext_[h]] != heFace_[h]) return "next(h) leaves the face of halfedge " + str(h);
    if (heVertex_[heNext_[h]] != heVertex_[h ^ 1u])
      return "tail(next(h)) != head(h) at halfedge " + str(h);
    if (heFace_[h] == kInvalidIndex && heFace_[h ^ 1u] == kInvalidIndex)
      return "edge " + str(h / 2) + " has no face on either side";
    if (heFace_[h] != kInvalidIndex && heFace_[h] >= nF)
      return "halfedge " + str(h) + " has a face out of range";
    if (heVertex_[h] == heVertex_[h ^ 1u]) return "edge " + str(h / 2) + " is a loop";
    ++outgoing[heVertex_[h]];
  }
  for (uint32_t f = 0; f < nF; ++f) {
    uint32_t h = faceHalfedge_[f], n = 0;
    if (h >= nH || heFace_[h] != f) return "face " + str(f) + " has a halfedge of another face";
    do {
      h = heNext_[h];
      if (++n > faceDegree_[f]) break;
    } while (h != faceHalfedge_[f]);
    if (n != faceDegree_[f]) return "face " + str(f) + " loop length differs from its degree";
    if (n < 3) return "face " + str(f) + " has fewer than 3 sides";
  }
  for (uint32_t v = 0; v < nV; ++v) {
    const uint32_t start = vertexHalfedge_[v];
    if (start == kInvalidIndex) {
      if (outgoing[v] != 0) return "vertex " + str(v) + " has halfedges but none recorded";
      continue;
    }
    if (heVertex_[start] != v) return "halfedge(v) does not leave vertex " + str(v);
    uint32_t h = start, n = 0, boundary = 0;
    do {
      if (heVertex_[h] != v) return "fan of vertex " + str(v) + " reaches another vertex";
      if (heFace_[h] == kInvalidIndex) ++boundary;
      h = hePrev_[h] ^ 1u;
      if (++n > outgoing[v]) break;
    } while (h != start);
    if (n != outgoing[v])
      return "vertex " + str(v) + " is not one fan (" + str(n) + " of " + str(outgoing[v]) +
             " halfedges reached)";
    if (boundary > 1) return "vertex " + str(v) + " has more than one boundary gap";
    if (boundary == 1 && heFace_[start] != kInvalidIndex)
      return "boundary vertex " + str(v) + " does not start at its boundary halfedge";
  }
  return "";
}

}  // namespace rectatlas::core
