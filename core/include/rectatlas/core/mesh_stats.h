// Topology statistics of a mesh as its file gives it (before any local split), with the
// definitions of ../shared/tools/meshstats.py so the two agree on every mesh:
// consecutive repeated corners are merged first; a face is degenerate when a vertex repeats or it
// has fewer than 3 corners, and is left out of every other figure when it has fewer than 3
// distinct vertices; valence = number of distinct incident edges; a boundary vertex lies on an
// edge with one face; boundary loops are the connected components of the boundary-edge graph;
// components are connected through shared vertices; only referenced vertices count.
#pragma once

#include <cstdint>
#include <map>

#include <nlohmann/json_fwd.hpp>

#include "rectatlas/core/halfedge_mesh.h"
#include "rectatlas/core/polygon_soup.h"

namespace rectatlas::core {

struct MeshStats {
  uint32_t vertices = 0;              // referenced by a face
  uint32_t verticesInFile = 0;
  uint32_t unreferencedVertices = 0;
  uint32_t faces = 0;                 // with at least 3 distinct vertices
  uint32_t edges = 0;
  uint32_t quads = 0, triangles = 0, ngons = 0;
  uint32_t maxFaceDegree = 0;
  uint32_t interiorVertices = 0, boundaryVertices = 0;
  uint32_t irregularInterior = 0;     // interior, valence != 4
  uint32_t irregularBoundary = 0;     // boundary, valence != 3
  uint32_t boundaryEdges = 0, boundaryLoops = 0;
  uint32_t nonmanifoldEdges = 0;      // more than two face sides
  uint32_t nonmanifoldVertices = 0;   // faces around it form more than one edge-connected fan
  uint32_t inconsistentEdges = 0;     // two faces traverse it in the same direction
  uint32_t tjunctions = 0;            // distinct T-junction vertices (tjunctions.h)
  uint32_t tjunctionsOnLongEdges = 0; // of these, found only on edges a grid-only search skips
  uint32_t components = 0;
  int64_t euler = 0;                  // vertices - edges + faces
  uint32_t degenerateFaces = 0;
  uint32_t duplicateFaces = 0;        // same vertex set as an earlier face
  uint32_t zeroAreaFaces = 0;         // vector area below 1e-12 x squared bounding-box diagonal
  std::map<uint32_t, uint32_t> interiorValences;  // valence -> count
};

MeshStats computeMeshStats(const PolygonSoup& soup);

// One JSON object with the keys of `rectatlas stats --json` (README.md lists them).
nlohmann::json toJson(const MeshStats& stats);
nlohmann::json toJson(const MeshBuildReport& report);

}  // namespace rectatlas::core
