// exportMeshOf: corners of the baked atlas -> indexed vertices with the bake's tangent frames.
#include "rectatlas/bake/export_mesh.h"

#include <array>
#include <cstring>
#include <map>

#include "rectatlas/bake/tangent_frames.h"

namespace rectatlas::bake {

core::ExportMesh exportMeshOf(const BakeAtlas& atlas) {
  const std::vector<glm::vec4> tangents = computeCornerTangents(atlas);
  core::ExportMesh out;
  // Key: the position index and the bits of normal, uv and tangent (12 words).
  using Key = std::array<uint32_t, 12>;
  std::map<Key, uint32_t> vertexOf;
  auto bits = [](float x) {
    uint32_t u;
    std::memcpy(&u, &x, 4);
    return u;
  };
  const uint32_t corners = 3 * atlas.triangleCount();
  out.indices.reserve(corners);
  for (uint32_t c = 0; c < corners; ++c) {
    const uint32_t p = atlas.triangles[c / 3][c % 3];
    const glm::vec3 n = atlas.cornerNormals[c];
    const glm::vec2 uv((atlas.cornerUvs[c].x + 0.5f) / float(atlas.width),
                       (atlas.cornerUvs[c].y + 0.5f) / float(atlas.height));
    const glm::vec4 t = tangents[c];
    const Key key = {p, bits(n.x), bits(n.y), bits(n.z), bits(uv.x), bits(uv.y),
                     bits(t.x), bits(t.y), bits(t.z), bits(t.w), 0, 0};
    const auto [it, inserted] = vertexOf.emplace(key, uint32_t(out.positions.size()));
    if (inserted) {
      const glm::vec3 q = atlas.positions[p];
      out.positions.push_back({q.x, q.y, q.z});
      out.normals.push_back({n.x, n.y, n.z});
      out.texcoords.push_back({uv.x, uv.y});
      out.tangents.push_back({t.x, t.y, t.z, t.w});
    }
    out.indices.push_back(it->second);
  }
  return out;
}

}  // namespace rectatlas::bake
