// High-to-low normal maps by rays along the low normal (normal_map.h).
#include "rectatlas/bake/normal_map.h"

#include <cmath>

#include "parallel_texels.h"
#include "rectatlas/bake/tangent_frames.h"

namespace rectatlas::bake {

namespace {

// Per texel the tangent frame it is written in: (tangent.xyz, w, normal.xyz). Texels on a
// triangle interpolate the corner frames (tangent_frames.h); every other texel (padding outside
// a patch boundary at MIP level l >= 1, gutters) takes the frame dilated from its own patch,
// never one copied across a cut: the renderer decodes a texel with the frame of the side it draws.
Image texelFrames(const BakeAtlas& atlas, const TexelSamples& s) {
  const std::vector<glm::vec4> tangents = computeCornerTangents(atlas);
  Image frames(s.width, s.height, 7);
  TexelSamples covered;  // what finishTexels reads: every texel on a triangle given, no relation
  covered.width = s.width;
  covered.height = s.height;
  covered.role.assign(s.role.size(), TexelRole::kEmpty);
  covered.source.resize(s.role.size());
  for (uint32_t texel = 0; texel < s.role.size(); ++texel) {
    covered.source[texel] = texel;
    const uint32_t t = s.triangle[texel];
    if (t == kNoTriangle) continue;
    covered.role[texel] = TexelRole::kBaked;
    const glm::vec3 n = s.normal[texel];
    const glm::vec3 w = s.barycentric[texel];
    const glm::vec3 ti = w.x * glm::vec3(tangents[3 * t]) + w.y * glm::vec3(tangents[3 * t + 1]) +
                         w.z * glm::vec3(tangents[3 * t + 2]);
    glm::vec3 tan = ti - n * glm::dot(n, ti);
    const float len = glm::length(tan);
    tan = len > 1e-12f ? tan / len : glm::vec3(tangents[3 * t]);
    float* f = frames.texel(texel);
    f[0] = tan.x, f[1] = tan.y, f[2] = tan.z, f[3] = tangents[3 * t].w;
    f[4] = n.x, f[5] = n.y, f[6] = n.z;
  }
  finishTexels(atlas, covered, frames);
  return frames;
}

// The orthonormal frame (tangent, bitangent, normal) stored in f.
struct Frame {
  glm::vec3 t, b, n;
};

Frame frameOf(const float* f) {
  glm::vec3 n(f[4], f[5], f[6]);
  const float ln = glm::length(n);
  n = ln > 1e-12f ? n / ln : glm::vec3(0, 0, 1);
  glm::vec3 tan = glm::vec3(f[0], f[1], f[2]);
  tan -= n * glm::dot(n, tan);
  const float lt = glm::length(tan);
  tan = lt > 1e-12f ? tan / lt : (std::abs(n.x) < 0.9f ? glm::normalize(glm::cross(n, glm::vec3(1, 0, 0)))
                                                       : glm::normalize(glm::cross(n, glm::vec3(0, 1, 0))));
  return {tan, (f[3] >= 0 ? 1.0f : -1.0f) * glm::cross(n, tan), n};
}

// h in the frame f, unit length.
glm::vec3 inFrame(const glm::vec3& h, const float* f) {
  const Frame F = frameOf(f);
  const glm::vec3 out(glm::dot(h, F.t), glm::dot(h, F.b), glm::dot(h, F.n));
  const float lo = glm::length(out);
  return lo > 0 ? out / lo : glm::vec3(0, 0, 1);
}

// A tangent-space value of frame `from` re-expressed in frame `to`, turning its in-plane part
// with the frames' tangents and keeping its normal component (unit length).
glm::vec3 carried(const glm::vec3& value, const float* from, const float* to) {
  const Frame A = frameOf(from), B = frameOf(to);
  const glm::vec3 inPlane = value.x * A.t + value.y * A.b;
  glm::vec3 out(glm::dot(inPlane, B.t), glm::dot(inPlane, B.b), value.z);
  const float lo = glm::length(out);
  return lo > 0 ? out / lo : glm::vec3(0, 0, 1);
}

}  // namespace

Image bakeNormalMap(const BakeAtlas& atlas, const TexelSamples& s, const RayScene& high,
                    const NormalMapOptions& options, BakeStats* statsOut, const ProgressFn& progress) {
  const float cage = options.cageDistance > 0
                         ? options.cageDistance
                         : NormalMapOptions::kDefaultCageFraction * high.boundsDiagonal();
  // The high normals in object space, made seam-consistent there: copies of one 3D point share
  // the object-space normal, which is what is equal on both sides of a cut.
  Image object(s.width, s.height, 3);
  BakeStats stats;
  detail::forEachTexel(s.bakeList, options.tileTexels, progress, stats,
                       [&](uint32_t texel, detail::TileCounters& counters) {
    const glm::vec3 p = s.position[texel];
    const glm::vec3 n = s.normal[texel];
    const RayHit hit = high.intersectEitherWay(p, n, cage);
    counters.rays += 2;
    glm::vec3 h = n;
    if (hit.hit)
      h = high.normalAt(hit);
    else
      ++counters.misses;
    float* px = object.texel(texel);
    for (int c = 0; c < 3; ++c) px[c] = h[c];
  });
  finishTexels(atlas, s, object);
  Image image(s.width, s.height, 3);
  const auto encode = [&](uint32_t texel, const glm::vec3& n) {
    float* px = image.texel(texel);
    for (int c = 0; c < 3; ++c) px[c] = 0.5f * n[c] + 0.5f;
  };
  const auto unit = [&](uint32_t texel) {
    const float* o = object.texel(texel);
    const glm::vec3 h(o[0], o[1], o[2]);
    const float len = glm::length(h);
    return len > 1e-12f ? h / len : glm::vec3(0, 0, 1);
  };
  if (options.space == NormalSpace::kObject) {
    for (uint32_t texel = 0; texel < s.width * s.height; ++texel) encode(texel, unit(texel));
  } else {
    // 1. Texels on a triangle: their object normal in their own frame (copies of one 3D point
    //    share it, so both sides of a cut decode the same normal).
    // 2. Padding copies (no triangle, MIP level l >= 1): the source's tangent value carried into
    //    this texel's frame by the turn between the two frames about the normal; the normal
    //    component is kept, so a flat map stays exactly flat.
    // 3. The rest: dilated in tangent space from its own patch (finishTexels).
    const Image frames = texelFrames(atlas, s);
    TexelSamples written;
    written.width = s.width;
    written.height = s.height;
    written.role.assign(s.role.size(), TexelRole::kEmpty);
    written.source.resize(s.role.size());
    for (uint32_t texel = 0; texel < s.width * s.height; ++texel) {
      written.source[texel] = texel;
      if (s.triangle[texel] == kNoTriangle) continue;
      encode(texel, inFrame(unit(texel), frames.texel(texel)));
      written.role[texel] = TexelRole::kBaked;
    }
    for (uint32_t texel = 0; texel < s.width * s.height; ++texel) {
      if (s.role[texel] != TexelRole::kCopy || s.triangle[texel] != kNoTriangle) continue;
      const uint32_t from = s.source[texel];
      if (s.triangle[from] == kNoTriangle) continue;
      const float* v = image.texel(from);
      const glm::vec3 value = 2.0f * glm::vec3(v[0], v[1], v[2]) - 1.0f;
      encode(texel, carried(value, frames.texel(from), frames.texel(texel)));
      written.role[texel] = TexelRole::kBaked;
    }
    finishTexels(atlas, written, image);
  }
  if (statsOut) *statsOut += stats;
  return image;
}

}  // namespace rectatlas::bake
