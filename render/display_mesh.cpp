// PolygonSoup -> triangle list with per-corner vertices.
#include "rectatlas/render/display_mesh.h"

#include <algorithm>
#include <limits>

#include "rectatlas/core/check.h"

namespace rectatlas::render {

DisplayMesh displayMeshFromSoup(const core::PolygonSoup& soup, std::span<const uint32_t> facePatch) {
  RA_CHECK(facePatch.empty() || facePatch.size() == soup.faceCount());
  DisplayMesh mesh;
  mesh.hasUvs = !soup.cornerTexcoords.empty();
  mesh.lo = glm::vec3(std::numeric_limits<float>::max());
  mesh.hi = glm::vec3(-std::numeric_limits<float>::max());
  for (uint32_t f = 0; f < soup.faceCount(); ++f) {
    const uint32_t degree = soup.degree(f);
    if (degree < 3) continue;
    const uint32_t base = uint32_t(mesh.vertices.size());
    const uint32_t patch = facePatch.empty() ? f : facePatch[f];
    for (uint32_t c = soup.faceStart[f]; c < soup.faceStart[f + 1]; ++c) {
      const core::Vec3d& p = soup.positions[soup.corners[c]];
      glm::vec2 uv(0.0f);
      if (mesh.hasUvs && soup.cornerTexcoords[c] != core::kInvalidIndex) {
        const core::Vec2d& t = soup.texcoords[soup.cornerTexcoords[c]];
        uv = glm::vec2(float(t.x), float(1.0 - t.y));
      }
      const glm::vec3 position(float(p.x), float(p.y), float(p.z));
      mesh.lo = glm::min(mesh.lo, position);
      mesh.hi = glm::max(mesh.hi, position);
      mesh.vertices.push_back({position, uv, patch});
    }
    for (uint32_t k = 1; k + 1 < degree; ++k) {
      mesh.indices.push_back(base);
      mesh.indices.push_back(base + k);
      mesh.indices.push_back(base + k + 1);
    }
  }
  if (mesh.vertices.empty()) mesh.lo = mesh.hi = glm::vec3(0.0f);
  return mesh;
}

}  // namespace rectatlas::render
