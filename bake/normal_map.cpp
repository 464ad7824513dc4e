// High-to-low normal maps by rays along the low normal (normal_map.h).
#include "rectatlas/bake/normal_map.h"

#include <cmath>

#include "parallel_texels.h"
#include "rectatlas/bake/tangent_frames.h"

namespace rectatlas::bake {

Image bakeNormalMap(const BakeAtlas& atlas, const TexelSamples& s, const RayScene& high,
                    const NormalMapOptions& options, BakeStats* statsOut, const ProgressFn& progress) {
  const float cage = options.cageDistance > 0
                         ? options.cageDistance
                         : NormalMapOptions::kDefaultCageFraction * high.boundsDiagonal();
  const std::vector<glm::vec4> tangents =
      options.space == NormalSpace::kTangent ? computeCornerTangents(atlas) : std::vector<glm::vec4>{};
  Image image(s.width, s.height, 3);
  BakeStats stats;
  detail::forEachTexel(s.bakeList, options.tileTexels, progress, stats,
                       [&](uint32_t texel, detail::TileCounters& counters) {
    const glm::vec3 p = s.position[texel];
    const glm::vec3 n = s.normal[texel];
    const RayHit forward = high.intersect(p, n, 0.0f, cage);
    const RayHit backward = high.intersect(p, -n, 0.0f, cage);
    counters.rays += 2;
    glm::vec3 h = n;
    if (forward.hit && (!backward.hit || forward.t <= backward.t)) {
      h = high.normalAt(forward);
    } else if (backward.hit) {
      h = high.normalAt(backward);
    } else {
      ++counters.misses;
    }
    glm::vec3 out = h;
    if (options.space == NormalSpace::kTangent) {
      const uint32_t t = s.triangle[texel];
      const glm::vec3 w = s.barycentric[texel];
      const glm::vec3 ti = w.x * glm::vec3(tangents[3 * t]) + w.y * glm::vec3(tangents[3 * t + 1]) +
                           w.z * glm::vec3(tangents[3 * t + 2]);
      glm::vec3 tan = ti - n * glm::dot(n, ti);
      const float len = glm::length(tan);
      tan = len > 1e-12f ? tan / len : glm::vec3(tangents[3 * t]);
      const glm::vec3 bit = tangents[3 * t].w * glm::cross(n, tan);
      out = glm::vec3(glm::dot(h, tan), glm::dot(h, bit), glm::dot(h, n));
      const float lo = glm::length(out);
      out = lo > 0 ? out / lo : glm::vec3(0, 0, 1);
    }
    float* px = image.texel(texel);
    for (int c = 0; c < 3; ++c) px[c] = 0.5f * out[c] + 0.5f;
  });
  finishTexels(atlas, s, image);
  if (statsOut) {
    statsOut->texels += stats.texels;
    statsOut->rays += stats.rays;
    statsOut->misses += stats.misses;
    statsOut->seconds += stats.seconds;
  }
  return image;
}

}  // namespace rectatlas::bake
