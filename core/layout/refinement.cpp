// Paper §3.5, virtual refinement: one topological Catmull-Clark step with T-junctions as corners.
//
// Vertex numbering of the refined polygons (before HalfedgeMesh::build, which only appends copies
// of split vertices): input vertices [0, nV), one edge point per input edge [nV, nV + nE), one face
// point per input face [nV + nE, nV + nE + nF), then one extra edge point per open slit side.
// Refined quad i of an input polygon c_0 .. c_{k-1} (corners, T-junction vertices included) is
// (c_i, edge point of c_i c_{i+1}, face point, edge point of c_{i-1} c_i): counter-clockwise like
// its polygon, so refined quads of neighbouring faces pair up on the shared edge point.
#include "rectatlas/core/layout/refinement.h"

#include <algorithm>

#include "rectatlas/core/check.h"
#include "rectatlas/core/tjunctions.h"

namespace rectatlas::core::layout {

namespace {

// The boundary halfedge p -> q on the other side of a slit that the slit side p -> q of the face
// across should share (its twin belongs to a face there). The slit's ends are usually split
// vertices (two fans meet only there), so endpoints compare by input-file vertex, and the search
// runs around the junction vertex, which is one of p, q and is not split.
uint32_t findSlitEdge(const HalfedgeMesh& m, uint32_t p, uint32_t q, bool qIsJunction) {
  uint32_t found = kInvalidIndex;
  if (qIsJunction) {
    const uint32_t want = m.originalVertex(VertexId(p));
    m.forEachOutgoing(VertexId(q), [&](HalfedgeId o) {
      const HalfedgeId in = HalfedgeMesh::twin(o);
      if (found == kInvalidIndex && m.isBoundary(in) && m.originalVertex(m.tail(in)) == want)
        found = in.idx;
    });
  } else {
    const uint32_t want = m.originalVertex(VertexId(q));
    m.forEachOutgoing(VertexId(p), [&](HalfedgeId o) {
      if (found == kInvalidIndex && m.isBoundary(o) && m.originalVertex(m.head(o)) == want)
        found = o.idx;
    });
  }
  return found;
}

uint32_t findRoot(std::vector<uint32_t>& parent, uint32_t x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

}  // namespace

LayoutMesh refineForLayout(const HalfedgeMesh& input, const RefinementOptions& options) {
  LayoutMesh out;
  out.input = &input;
  RefinementReport& report = out.report;
  const uint32_t nV = input.vertexCount(), nE = input.edgeCount(), nF = input.faceCount();
  for (uint32_t f = 0; f < nF; ++f) report.nonQuadFaces += input.degree(FaceId(f)) != 4;
  std::vector<TJunction> junctions;
  if (options.closeTJunctions) junctions = findTJunctions(input);
  report.tjunctions = static_cast<uint32_t>(junctions.size());
  if (report.nonQuadFaces == 0 && junctions.empty()) return out;  // conforming pure-quad
  report.refined = true;

  // Junctions grouped by the face halfedge across the slit: twin of the boundary halfedge, which
  // runs head -> tail of it, so its junctions are met in decreasing t.
  std::vector<uint32_t> slitBegin(input.halfedgeCount(), kInvalidIndex), slitEnd;
  slitEnd.assign(input.halfedgeCount(), 0);
  for (uint32_t j = 0; j < junctions.size(); ++j) {
    const uint32_t fh = HalfedgeMesh::twin(HalfedgeId(junctions[j].edge)).idx;
    if (slitBegin[fh] == kInvalidIndex) slitBegin[fh] = j;
    slitEnd[fh] = j + 1;
  }

  PolygonSoup soup;
  soup.positions.reserve(nV + nE + nF);
  soup.positions = input.positions();
  for (uint32_t e = 0; e < nE; ++e) {
    const HalfedgeId h = HalfedgeMesh::halfedge(EdgeId(e));
    soup.positions.push_back((input.position(input.tail(h)) + input.position(input.head(h))) * 0.5);
  }
  soup.positions.resize(nV + nE + nF);  // face points, filled below
  std::vector<uint32_t> extraSource;    // slit edge of each extra edge point
  std::vector<uint32_t> soupFaceOrigin, soupFaceCorner;
  soupFaceOrigin.reserve(4 * nF);
  soupFaceCorner.reserve(4 * nF);
  soup.corners.reserve(16 * size_t(nF));
  soup.faceStart.reserve(4 * size_t(nF) + 1);

  // Closing a slit joins the copies HalfedgeMesh::build made of its end vertices (one per fan):
  // union-find over input vertices, applied to the refined corners at the end.
  std::vector<uint32_t> parent(nV);
  for (uint32_t v = 0; v < nV; ++v) parent[v] = v;
  auto merge = [&](uint32_t a, uint32_t b) {
    a = findRoot(parent, a), b = findRoot(parent, b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  };
  std::vector<uint32_t> poly, polyEdgePoint;  // reused per face: no allocation per face
  for (uint32_t f = 0; f < nF; ++f) {
    poly.clear();
    polyEdgePoint.clear();
    input.forEachHalfedge(FaceId(f), [&](HalfedgeId h) {
      const uint32_t a = input.tail(h).idx, b = input.head(h).idx;
      poly.push_back(a);
      if (slitBegin[h.idx] == kInvalidIndex) {
        polyEdgePoint.push_back(nV + HalfedgeMesh::edge(h).idx);
        return;
      }
      // h runs a -> b along a slit; junction vertices lie on it at t measured from b.
      uint32_t p = a;
      for (uint32_t j = slitEnd[h.idx]; j-- > slitBegin[h.idx];) {
        const uint32_t v = junctions[j].vertex;
        bool corner = v == a || v == b;
        input.forEachHalfedge(FaceId(f), [&](HalfedgeId g) { corner |= input.tail(g).idx == v; });
        if (corner) {
          ++report.tjunctionsSkipped;
          continue;
        }
        ++report.tjunctionCorners;
        const uint32_t g = findSlitEdge(input, p, v, true);  // the other side runs v -> p
        if (g != kInvalidIndex) {
          polyEdgePoint.push_back(nV + HalfedgeMesh::edge(HalfedgeId(g)).idx);
          merge(p, input.tail(HalfedgeId(g)).idx);
          ++report.slitSidesClosed;
        } else {
          polyEdgePoint.push_back(static_cast<uint32_t>(nV + nE + nF + extraSource.size()));
          extraSource.push_back(HalfedgeMesh::edge(h).idx);
          soup.positions.push_back((input.position(VertexId(p)) + input.position(VertexId(v))) * 0.5);
          ++report.slitSidesOpen;
        }
        poly.push_back(v);
        p = v;
      }
      if (p == a) {
        polyEdgePoint.push_back(nV + HalfedgeMesh::edge(h).idx);  // every junction was skipped
        return;
      }
      const uint32_t g = findSlitEdge(input, p, b, false);
      if (g != kInvalidIndex) {
        polyEdgePoint.push_back(nV + HalfedgeMesh::edge(HalfedgeId(g)).idx);
        merge(b, input.head(HalfedgeId(g)).idx);
        ++report.slitSidesClosed;
      } else {
        polyEdgePoint.push_back(static_cast<uint32_t>(nV + nE + nF + extraSource.size()));
        extraSource.push_back(HalfedgeMesh::edge(h).idx);
        soup.positions.push_back((input.position(VertexId(p)) + input.position(VertexId(b))) * 0.5);
        ++report.slitSidesOpen;
      }
    });
    // polyEdgePoint[i] is the edge point of poly[i] -> poly[i + 1].
    const uint32_t k = static_cast<uint32_t>(poly.size());
    RA_CHECK_EQ(polyEdgePoint.size(), poly.size());
    const uint32_t facePoint = nV + nE + f;
    Vec3d centre;
    for (uint32_t v : poly) centre += input.position(VertexId(v));
    soup.positions[facePoint] = centre * (1.0 / k);
    for (uint32_t i = 0; i < k; ++i)
      soup.addFace({poly[i], polyEdgePoint[i], facePoint, polyEdgePoint[(i + k - 1) % k]});
    for (uint32_t i = 0; i < k; ++i) soupFaceOrigin.push_back(f), soupFaceCorner.push_back(poly[i]);
  }

  if (report.slitSidesClosed)
    for (uint32_t& c : soup.corners)
      if (c < nV) c = findRoot(parent, c);
  HalfedgeMesh& m = out.refinedMesh.emplace(HalfedgeMesh::build(soup, &report.build));
  const uint32_t soupV = soup.vertexCount();
  out.vertexKind.resize(m.vertexCount());
  out.vertexSource.resize(m.vertexCount());
  for (uint32_t v = 0; v < m.vertexCount(); ++v) {
    const uint32_t s = v < soupV ? v : m.originalVertex(VertexId(v));
    if (s < nV) {
      out.vertexKind[v] = RefinedVertexKind::Original, out.vertexSource[v] = s;
    } else if (s < nV + nE) {
      out.vertexKind[v] = RefinedVertexKind::EdgePoint, out.vertexSource[v] = s - nV;
    } else if (s < nV + nE + nF) {
      out.vertexKind[v] = RefinedVertexKind::FacePoint, out.vertexSource[v] = s - nV - nE;
    } else {
      out.vertexKind[v] = RefinedVertexKind::EdgePoint;
      out.vertexSource[v] = extraSource[s - nV - nE - nF];
    }
  }
  out.faceOrigin.resize(m.faceCount());
  out.faceCorner.resize(m.faceCount());
  for (uint32_t f = 0; f < m.faceCount(); ++f) {
    out.faceOrigin[f] = soupFaceOrigin[m.originalFace(FaceId(f))];
    out.faceCorner[f] = soupFaceCorner[m.originalFace(FaceId(f))];
  }
  out.edgeIsCC.resize(m.edgeCount());
  for (uint32_t e = 0; e < m.edgeCount(); ++e) {
    const HalfedgeId h = HalfedgeMesh::halfedge(EdgeId(e));
    out.edgeIsCC[e] = out.vertexKind[m.tail(h).idx] != RefinedVertexKind::Original &&
                      out.vertexKind[m.head(h).idx] != RefinedVertexKind::Original;
  }
  return out;
}

}  // namespace rectatlas::core::layout
