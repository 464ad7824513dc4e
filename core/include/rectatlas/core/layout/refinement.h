// Paper §3.5, "Virtual refinement": the pure-quad layout mesh that motorcycles run on.
//
// A conforming pure-quad mesh (every face degree 4, no T-junction) is its own layout mesh and
// nothing is copied. Any other mesh gets one global step of topological Catmull-Clark: a k-gon
// becomes k quads (face point, edge points, original corner). A geometric T-junction
// (tjunctions.h) becomes an extra corner of the face across the slit, so a quad with a T-junction
// vertex on its side is refined as a pentagon and the slit closes (paper §3.5).
//
// Why an explicit refined HalfedgeMesh rather than a view over the input: every later stage
// (motorcycles, patches, and the fenced regions still to come) then walks one ordinary halfedge
// mesh with one set of navigation rules, and HalfedgeMesh::build already splits whatever
// non-manifold spot the slit closing could create. The price is memory, about 4x the input's faces
// (each quad becomes 4), paid only for meshes that are not conforming pure-quad. Closing a slit
// leaves the edge point of its long edge and the second copy of each slit end vertex unreferenced:
// they stay as isolated vertices of the layout mesh, which every stage skips. The refinement
// is undone at the end (§3.10, patches.h) by dissolving every CC edge no motorcycle used and by
// reporting patches in terms of original faces (faceOrigin below).
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "rectatlas/core/halfedge_mesh.h"

namespace rectatlas::core::layout {

enum class RefinedVertexKind : uint8_t {
  Original = 0,   // a vertex of the input mesh
  EdgePoint = 1,  // the midpoint of an input edge (or of one side of a closed T-junction slit)
  FacePoint = 2,  // the centre of an input face
};

struct RefinementOptions {
  // Treat T-junctions as extra corners of the face across the slit (§3.5), closing the slit.
  // false: keep slits open as boundary, as the authors' code does (it treats them like holes).
  bool closeTJunctions = true;
};

// What the refinement did, every case counted.
struct RefinementReport {
  bool refined = false;            // false: the input is conforming pure-quad, used as it is
  uint32_t nonQuadFaces = 0;       // input faces of degree != 4
  uint32_t tjunctions = 0;         // (vertex, slit edge) pairs found by findTJunctions
  uint32_t tjunctionCorners = 0;   // of those, inserted as an extra polygon corner
  uint32_t tjunctionsSkipped = 0;  // vertex already a corner of that face: nothing to insert
  uint32_t slitSidesClosed = 0;    // sub-edges of a slit matched by an edge on the other side
  uint32_t slitSidesOpen = 0;      // sub-edges with no matching edge: they stay boundary
  MeshBuildReport build;           // HalfedgeMesh::build on the refined polygons
};

// The layout mesh and its provenance tags, all flat arrays indexed by layout-mesh element. When
// the input is not refined the arrays are empty and the accessors answer the identity.
// Lifetime: keeps a pointer to the input mesh, which must outlive it.
struct LayoutMesh {
  const HalfedgeMesh* input = nullptr;
  std::optional<HalfedgeMesh> refinedMesh;  // engaged when report.refined
  std::vector<RefinedVertexKind> vertexKind;
  // Original: the input vertex; EdgePoint: the input edge (for an open slit side: the slit edge);
  // FacePoint: the input face.
  std::vector<uint32_t> vertexSource;
  std::vector<uint32_t> faceOrigin;  // the input face each layout face came from
  std::vector<uint32_t> faceCorner;  // the input vertex at the original corner of a refined quad
  // 1 when a layout edge is CC: neither endpoint is an original vertex (METHOD-NOTES: the two
  // halves of a split original edge stay original; only face-point-to-edge-point edges are CC).
  std::vector<uint8_t> edgeIsCC;
  RefinementReport report;

  const HalfedgeMesh& mesh() const { return refinedMesh ? *refinedMesh : *input; }
  bool refined() const { return refinedMesh.has_value(); }
  RefinedVertexKind kind(VertexId v) const {
    return refined() ? vertexKind[v.idx] : RefinedVertexKind::Original;
  }
  uint32_t source(VertexId v) const { return refined() ? vertexSource[v.idx] : v.idx; }
  uint32_t originFace(FaceId f) const { return refined() ? faceOrigin[f.idx] : f.idx; }
  bool isCC(EdgeId e) const { return refined() && edgeIsCC[e.idx]; }
};

// Builds the layout mesh of `input` (§3.5). Cost O(corners + boundary edges) time and memory.
// \pre input.validateConnectivity() is empty.
LayoutMesh refineForLayout(const HalfedgeMesh& input, const RefinementOptions& options = {});

}  // namespace rectatlas::core::layout
