// A compact halfedge mesh for polygon faces of any degree (core/mesh).
//
// Layout (flat arrays, 32-bit indices, meshoptimizer style): the two halfedges of edge e are
// 2e and 2e+1, so twin(h) = h ^ 1 and edge(h) = h / 2. A halfedge on the mesh boundary has no face
// (kInvalidIndex) and is linked into its boundary loop by next/prev like a face halfedge. Every
// vertex is one fan of faces: closed around an interior vertex, open (exactly one boundary gap)
// around a boundary vertex, whose outgoing halfedge is then the boundary one.
//
// build() never drops a face that has three distinct corners. Non-manifold configurations are
// split locally instead: an edge with more than two faces keeps one consistently oriented pair
// and opens the others as boundary; two faces that traverse an edge in the same direction are
// opened likewise; a vertex whose faces form several fans becomes one vertex per fan. The report
// counts every such split, so no change to the input is silent.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "rectatlas/core/polygon_soup.h"
#include "rectatlas/core/vec.h"

namespace rectatlas::core {

// Typed element handles: an index with its kind, so a face cannot be passed where a vertex is
// meant. Default-constructed handles are invalid.
template <typename Tag>
struct Handle {
  uint32_t idx = kInvalidIndex;
  constexpr Handle() = default;
  constexpr explicit Handle(uint32_t i) : idx(i) {}
  constexpr bool valid() const { return idx != kInvalidIndex; }
  constexpr auto operator<=>(const Handle&) const = default;
};
using VertexId = Handle<struct VertexTag>;
using HalfedgeId = Handle<struct HalfedgeTag>;
using EdgeId = Handle<struct EdgeTag>;
using FaceId = Handle<struct FaceTag>;

// What build() changed or found while turning a PolygonSoup into a halfedge mesh.
struct MeshBuildReport {
  uint32_t inputVertices = 0;
  uint32_t inputFaces = 0;
  uint32_t droppedFaces = 0;          // fewer than 3 distinct corners: nothing to keep
  uint32_t collapsedCorners = 0;      // consecutive repeated corners merged (a a b c -> a b c)
  uint32_t nonmanifoldEdges = 0;      // input edges with more than two faces
  uint32_t inconsistentEdges = 0;     // input edges whose two faces traverse it the same way
  uint32_t openedEdgeSides = 0;       // face sides left unpaired by the two cases above
  uint32_t splitVertices = 0;         // extra vertex copies made, one per extra fan
  uint32_t unreferencedVertices = 0;  // input vertices that no face uses (kept, isolated)
};

class HalfedgeMesh {
 public:
  // Builds the connectivity. Precondition: soup.validate() passes (readers guarantee it).
  static HalfedgeMesh build(const PolygonSoup& soup, MeshBuildReport* report = nullptr);

  uint32_t vertexCount() const { return static_cast<uint32_t>(vertexHalfedge_.size()); }
  uint32_t faceCount() const { return static_cast<uint32_t>(faceHalfedge_.size()); }
  uint32_t halfedgeCount() const { return static_cast<uint32_t>(heVertex_.size()); }
  uint32_t edgeCount() const { return halfedgeCount() / 2; }

  // Connectivity.
  HalfedgeId next(HalfedgeId h) const { return HalfedgeId(heNext_[h.idx]); }
  HalfedgeId prev(HalfedgeId h) const { return HalfedgeId(hePrev_[h.idx]); }
  static HalfedgeId twin(HalfedgeId h) { return HalfedgeId(h.idx ^ 1u); }
  static EdgeId edge(HalfedgeId h) { return EdgeId(h.idx >> 1); }
  static HalfedgeId halfedge(EdgeId e, int side = 0) { return HalfedgeId(2 * e.idx + side); }
  VertexId tail(HalfedgeId h) const { return VertexId(heVertex_[h.idx]); }
  VertexId head(HalfedgeId h) const { return VertexId(heVertex_[h.idx ^ 1u]); }
  FaceId face(HalfedgeId h) const { return FaceId(heFace_[h.idx]); }
  bool isBoundary(HalfedgeId h) const { return heFace_[h.idx] == kInvalidIndex; }
  bool isBoundary(EdgeId e) const { return isBoundary(halfedge(e, 0)) || isBoundary(halfedge(e, 1)); }

  HalfedgeId halfedge(FaceId f) const { return HalfedgeId(faceHalfedge_[f.idx]); }  // corner 0 -> 1
  HalfedgeId halfedge(VertexId v) const { return HalfedgeId(vertexHalfedge_[v.idx]); }  // outgoing
  bool isIsolated(VertexId v) const { return vertexHalfedge_[v.idx] == kInvalidIndex; }
  bool isBoundary(VertexId v) const { return !isIsolated(v) && isBoundary(halfedge(v)); }
  uint32_t degree(FaceId f) const { return faceDegree_[f.idx]; }
  uint32_t valence(VertexId v) const;  // number of incident edges

  // Outgoing halfedges of v in counter-clockwise order, starting at halfedge(v) (for a boundary
  // vertex: the boundary halfedge, then into the fan). fn(HalfedgeId).
  template <typename Fn>
  void forEachOutgoing(VertexId v, Fn&& fn) const {
    if (isIsolated(v)) return;
    const HalfedgeId start = halfedge(v);
    HalfedgeId h = start;
    do {
      fn(h);
      h = twin(prev(h));
    } while (h != start);
  }
  // The halfedges of face f in order, from halfedge(f). fn(HalfedgeId).
  template <typename Fn>
  void forEachHalfedge(FaceId f, Fn&& fn) const {
    const HalfedgeId start = halfedge(f);
    HalfedgeId h = start;
    do {
      fn(h);
      h = next(h);
    } while (h != start);
  }

  // Geometry and provenance.
  const Vec3d& position(VertexId v) const { return positions_[v.idx]; }
  const std::vector<Vec3d>& positions() const { return positions_; }
  // The input vertex a (possibly split) vertex came from.
  uint32_t originalVertex(VertexId v) const { return originalVertex_[v.idx]; }
  // The input face (PolygonSoup face index) a face came from.
  uint32_t originalFace(FaceId f) const { return originalFace_[f.idx]; }
  // For a face halfedge: the PolygonSoup corner at its tail (attributes live there).
  uint32_t corner(HalfedgeId h) const { return heCorner_[h.idx]; }

  // Names the first broken connectivity invariant, or returns "" when all hold: twins pair up,
  // next/prev are inverse, face loops have the recorded degree, every vertex is a single fan
  // with its boundary halfedge (if any) as halfedge(v). Tests call it on every mesh they build.
  std::string validateConnectivity() const;

 private:
  std::vector<Vec3d> positions_;
  std::vector<uint32_t> originalVertex_;
  std::vector<uint32_t> vertexHalfedge_;
  std::vector<uint32_t> heVertex_, heNext_, hePrev_, heFace_, heCorner_;
  std::vector<uint32_t> faceHalfedge_, faceDegree_, originalFace_;
};

}  // namespace rectatlas::core
