// Texel sample points from the device's texel G-buffer (device_texel_samples.h; issue 6 item 6,
// paper §5 and Fig. 13): the atlas drawn tile by tile in UV space, each covered texel read back as
// (triangle, barycentric, position, normal), then bake::markTexelRelations as on the CPU path.
#include "rectatlas/render/device_texel_samples.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "rectatlas/core/check.h"

namespace rectatlas::render {

namespace {

// UV area (twice, texel units) below which computeTexelSamples skips a triangle.
constexpr double kDegenerateArea2 = 1e-12;

}  // namespace

std::vector<TexelVertex> bakeTexelVertices(const bake::BakeAtlas& atlas, uint32_t x0, uint32_t y0,
                                           uint32_t tileWidth, uint32_t tileHeight,
                                           std::vector<uint32_t>& triangleOf) {
  std::vector<TexelVertex> out;
  triangleOf.clear();
  const double lo[2] = {double(x0) - 1.0, double(y0) - 1.0};
  const double hi[2] = {double(x0) + tileWidth, double(y0) + tileHeight};
  for (uint32_t t = 0; t < atlas.triangleCount(); ++t) {
    const uint32_t p = atlas.trianglePatch[t];
    if (p == bake::kNoPatch) continue;
    const glm::dvec2 a(atlas.cornerUvs[3 * t]), b(atlas.cornerUvs[3 * t + 1]), c(atlas.cornerUvs[3 * t + 2]);
    const double area2 = (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
    if (std::abs(area2) < kDegenerateArea2) continue;
    if (std::max({a.x, b.x, c.x}) < lo[0] || std::min({a.x, b.x, c.x}) > hi[0] ||
        std::max({a.y, b.y, c.y}) < lo[1] || std::min({a.y, b.y, c.y}) > hi[1])
      continue;
    triangleOf.push_back(t);
    for (int k = 0; k < 3; ++k) {
      const glm::dvec2 uv(atlas.cornerUvs[3 * t + k]);
      TexelVertex v;
      v.position = atlas.positions[atlas.triangles[t][k]];
      v.normal = atlas.cornerNormals[3 * t + k];
      v.tangent = glm::vec4(0.0f);
      v.uv = glm::vec2(float((uv.x - x0 + 0.5) / tileWidth), float((uv.y - y0 + 0.5) / tileHeight));
      v.patchId = p;
      out.push_back(v);
    }
  }
  return out;
}

bake::TexelSamples deviceTexelSamples(Context& context, const TexelRasterizer& rasterizer,
                                      const bake::BakeAtlas& atlas, DeviceSamplesStats* stats) {
  RA_CHECK_EQ(atlas.validate(), std::string());
  const auto t0 = std::chrono::steady_clock::now();
  DeviceSamplesStats st;
  const uint32_t n = atlas.texelCount();
  bake::TexelSamples s;
  s.width = atlas.width;
  s.height = atlas.height;
  s.role.assign(n, bake::TexelRole::kEmpty);
  s.source.resize(n);
  s.triangle.assign(n, bake::kNoTriangle);
  s.barycentric.assign(n, glm::vec3(0));
  s.position.assign(n, glm::vec3(0));
  s.normal.assign(n, glm::vec3(0));

  std::vector<uint32_t> triangleOf;
  for (uint32_t y0 = 0; y0 < atlas.height; y0 += kTexelTile) {
    for (uint32_t x0 = 0; x0 < atlas.width; x0 += kTexelTile) {
      const uint32_t tw = std::min(kTexelTile, atlas.width - x0), th = std::min(kTexelTile, atlas.height - y0);
      const std::vector<TexelVertex> vertices = bakeTexelVertices(atlas, x0, y0, tw, th, triangleOf);
      ++st.tiles;
      st.triangles += uint32_t(triangleOf.size());
      if (vertices.empty()) continue;
      const TexelGBuffer g = rasterizeTexels(context, rasterizer, vertices, tw, th);
      st.rasterSeconds += g.seconds;
      st.boundaryTexels = st.boundaryTexels && g.boundaryTexels;
      for (uint32_t j = 0; j < th; ++j) {
        for (uint32_t i = 0; i < tw; ++i) {
          const glm::vec4 position = g.position.at(i, j);
          if (position.w != 1.0f) continue;
          const glm::vec4 w = g.barycentric.at(i, j);
          const uint32_t local = uint32_t(w.w);
          RA_CHECK(local < triangleOf.size());
          const uint32_t t = triangleOf[local];
          if (!atlas.patches[atlas.trianglePatch[t]].contains(x0 + i, y0 + j)) {
            ++st.outsidePatch;
            continue;
          }
          const uint32_t texel = atlas.texelIndex(x0 + i, y0 + j);
          s.triangle[texel] = t;
          s.barycentric[texel] = glm::vec3(w);
          s.position[texel] = glm::vec3(position);
          const glm::dvec3 nrm(glm::vec3(g.normal.at(i, j)));
          const double len = glm::length(nrm);
          s.normal[texel] = len > 0 ? glm::vec3(nrm / len) : atlas.cornerNormals[3 * t];
        }
      }
    }
  }
  bake::markTexelRelations(atlas, s);
  st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (stats) *stats = st;
  return s;
}

}  // namespace rectatlas::render
