// Geometric T-junctions (core/mesh): a boundary vertex that lies inside another boundary edge,
// i.e. a place where an indexed mesh has a slit that is geometrically closed. The layout stage
// (paper §3.5) treats each as an extra corner of the face on the other side of the slit.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "rectatlas/core/halfedge_mesh.h"
#include "rectatlas/core/vec.h"

namespace rectatlas::core {

struct TJunction {
  uint32_t vertex = kInvalidIndex;  // the boundary vertex lying on the edge
  uint32_t edge = kInvalidIndex;    // index into the boundaryEdges argument (or the halfedge)
  double t = 0;                     // position along the edge, in (0, 1)
  bool longEdge = false;            // the edge spans more than kGridCellsPerEdge grid cells
};

// Edges whose bounding box covers more grid cells than this are tested against every candidate
// vertex instead of their cells. A grid-only search (such as ../shared/tools/meshstats.py's,
// which skips these edges) misses the junctions on them; longEdge marks them.
inline constexpr int64_t kGridCellsPerEdge = 512;

// Tolerances: the vertex projects strictly inside the edge (t in (1e-3, 1 - 1e-3) of its length)
// and lies closer than 1e-4 x the edge length to the line. Candidate vertices are the endpoints of
// boundaryEdges. Exact for every edge (a uniform grid of cell size = median boundary edge length
// finds candidates; edges that span very many cells are tested against every candidate).
// Sorted by (edge, t); cost O(boundary size) for typical meshes.
std::vector<TJunction> findTJunctions(const std::vector<Vec3d>& positions,
                                      const std::vector<std::pair<uint32_t, uint32_t>>& boundaryEdges);

// The same on a halfedge mesh's boundary; TJunction::edge is the boundary halfedge's index.
std::vector<TJunction> findTJunctions(const HalfedgeMesh& mesh);

// Number of distinct vertices among the junctions; with longEdgesOnly, those found only on long
// edges.
uint32_t countTJunctionVertices(const std::vector<TJunction>& junctions, bool longEdgesOnly = false);

}  // namespace rectatlas::core
