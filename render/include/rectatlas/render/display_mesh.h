// A PolygonSoup made drawable: polygons triangulated by fan, one vertex per corner (UVs are per
// corner, so cuts stay cuts), OBJ's v flipped to texture space (v' = 1 - v, row 0 at the top),
// and a patch id per face.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "rectatlas/core/polygon_soup.h"
#include "rectatlas/render/renderer.h"

namespace rectatlas::render {

struct DisplayMesh {
  std::vector<MeshVertex> vertices;
  std::vector<uint32_t> indices;  // triangle list
  glm::vec3 lo{0.0f}, hi{0.0f};   // bounding box of the referenced positions
  bool hasUvs = false;            // false: every uv is (0, 0)
};

// facePatch: the patch id of each face (size faceCount), or empty to use the face index.
// Faces with fewer than 3 corners are skipped. Fan triangulation from the first corner, the
// choice core/ makes too (DESIGN.md: "triangulation is chosen once").
DisplayMesh displayMeshFromSoup(const core::PolygonSoup& soup, std::span<const uint32_t> facePatch = {});

}  // namespace rectatlas::render
