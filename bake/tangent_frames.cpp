// Per-corner tangent frames from the UV layout (tangent_frames.h states the exact definition).
#include "rectatlas/bake/tangent_frames.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <tuple>

namespace rectatlas::bake {

namespace {

uint32_t bits(float f) {
  uint32_t u;
  std::memcpy(&u, &f, sizeof u);
  return u;
}

double cornerAngle(const glm::dvec3& at, const glm::dvec3& a, const glm::dvec3& b) {
  const glm::dvec3 e1 = a - at, e2 = b - at;
  const double l1 = glm::length(e1), l2 = glm::length(e2);
  if (l1 == 0 || l2 == 0) return 0;
  return std::acos(std::clamp(glm::dot(e1, e2) / (l1 * l2), -1.0, 1.0));
}

glm::dvec3 perpendicular(const glm::dvec3& n) {
  const glm::dvec3 a = std::abs(n.z) < 0.9 ? glm::dvec3(0, 0, 1) : glm::dvec3(1, 0, 0);
  return glm::normalize(glm::cross(a, n));
}

}  // namespace

std::vector<glm::vec4> computeCornerTangents(const BakeAtlas& atlas) {
  const uint32_t nt = atlas.triangleCount();
  // Vertex of each corner: distinct (position, normal, uv) triples, numbered in corner order.
  using Key = std::tuple<uint32_t, uint32_t, uint32_t, uint32_t, uint32_t, uint32_t>;
  std::map<Key, uint32_t> vertexOf;
  std::vector<uint32_t> cornerVertex(3 * size_t(nt));
  for (uint32_t c = 0; c < 3 * nt; ++c) {
    const glm::vec3 n = atlas.cornerNormals[c];
    const glm::vec2 uv = atlas.cornerUvs[c];
    const Key key{atlas.triangles[c / 3][c % 3], bits(n.x), bits(n.y), bits(n.z), bits(uv.x), bits(uv.y)};
    cornerVertex[c] = vertexOf.emplace(key, uint32_t(vertexOf.size())).first->second;
  }
  std::vector<glm::dvec3> sumT(vertexOf.size(), glm::dvec3(0)), sumB(vertexOf.size(), glm::dvec3(0));
  for (uint32_t t = 0; t < nt; ++t) {
    glm::dvec3 p[3];
    glm::dvec2 st[3];
    for (int k = 0; k < 3; ++k) {
      p[k] = glm::dvec3(atlas.positions[atlas.triangles[t][k]]);
      const glm::vec2 uv = atlas.cornerUvs[3 * t + k];
      st[k] = glm::dvec2(uv.x, -double(uv.y));
    }
    const glm::dvec3 e1 = p[1] - p[0], e2 = p[2] - p[0];
    const glm::dvec2 d1 = st[1] - st[0], d2 = st[2] - st[0];
    const double det = d1.x * d2.y - d2.x * d1.y;
    if (std::abs(det) < 1e-12) continue;
    const glm::dvec3 T = (e1 * d2.y - e2 * d1.y) / det;
    const glm::dvec3 B = (e2 * d1.x - e1 * d2.x) / det;
    const double lt = glm::length(T), lb = glm::length(B);
    if (lt == 0 || lb == 0) continue;
    for (int k = 0; k < 3; ++k) {
      const double w = cornerAngle(p[k], p[(k + 1) % 3], p[(k + 2) % 3]);
      sumT[cornerVertex[3 * t + k]] += T / lt * w;
      sumB[cornerVertex[3 * t + k]] += B / lb * w;
    }
  }
  std::vector<glm::vec4> tangents(3 * size_t(nt));
  for (uint32_t c = 0; c < 3 * nt; ++c) {
    const uint32_t v = cornerVertex[c];
    const glm::dvec3 n(atlas.cornerNormals[c]);
    glm::dvec3 t = sumT[v] - n * glm::dot(n, sumT[v]);
    const double len = glm::length(t);
    t = len > 1e-12 ? t / len : perpendicular(n);
    const double w = glm::dot(glm::cross(n, t), sumB[v]) >= 0 ? 1.0 : -1.0;
    tangents[c] = glm::vec4(glm::vec3(t), float(w));
  }
  return tangents;
}

}  // namespace rectatlas::bake
