// Small atlases built by hand for the bake tests (texel_grid.h conventions): a plane as one patch,
// two patches sharing an invisible x1 cut, a 3x2 and a 6x2 patch sharing a x2 cut (paper Fig. 13),
// and lat-long spheres.
#pragma once

#include <cmath>
#include <numbers>
#include <string>

#include "rectatlas/bake/ray_scene.h"
#include "rectatlas/bake/texel_grid.h"
#include "rectatlas/core/polygon_soup.h"

namespace rectatlas::bake::test {

// Appends a grid of (cols x rows) quads, each split along its 0-2 diagonal, mapping 3D point
// origin + a * ex + b * ey (a, b in [0, 1]) to uv (uv0.x + a * du, uv0.y + (1 - b) * dv): rows grow
// downwards while b grows along ey, so the bitangent (t = -v) points along ey.
inline void addGridPatch(BakeAtlas& atlas, uint32_t patch, glm::vec3 origin, glm::vec3 ex, glm::vec3 ey,
                         glm::vec2 uv0, float du, float dv, uint32_t cols, uint32_t rows) {
  const uint32_t base = static_cast<uint32_t>(atlas.positions.size());
  const glm::vec3 n = glm::normalize(glm::cross(ex, ey));
  for (uint32_t b = 0; b <= rows; ++b)
    for (uint32_t a = 0; a <= cols; ++a)
      atlas.positions.push_back(origin + ex * (float(a) / cols) + ey * (float(b) / rows));
  const auto vid = [&](uint32_t a, uint32_t b) { return base + b * (cols + 1) + a; };
  const auto uv = [&](uint32_t a, uint32_t b) {
    return glm::vec2(uv0.x + du * float(a) / cols, uv0.y + dv * (1.0f - float(b) / rows));
  };
  for (uint32_t b = 0; b < rows; ++b)
    for (uint32_t a = 0; a < cols; ++a) {
      const uint32_t q[4][2] = {{a, b}, {a + 1, b}, {a + 1, b + 1}, {a, b + 1}};
      for (const auto& tri : {std::array<int, 3>{0, 1, 2}, std::array<int, 3>{0, 2, 3}}) {
        atlas.triangles.push_back({vid(q[tri[0]][0], q[tri[0]][1]), vid(q[tri[1]][0], q[tri[1]][1]),
                                   vid(q[tri[2]][0], q[tri[2]][1])});
        for (int k : tri) {
          atlas.cornerNormals.push_back(n);
          atlas.cornerUvs.push_back(uv(q[k][0], q[k][1]));
        }
        atlas.trianglePatch.push_back(patch);
      }
    }
}

// The unit square [0,1]^2 at z = 0 as one patch of parametric size m x m ((m+1)^2 texels).
inline BakeAtlas planeAtlas(uint32_t m, glm::vec3 origin = {0, 0, 0}, float size = 1.0f) {
  BakeAtlas atlas;
  atlas.width = atlas.height = m + 1;
  atlas.patches.push_back({0, 0, m + 1, m + 1});
  addGridPatch(atlas, 0, origin, {size, 0, 0}, {0, size, 0}, {0, 0}, float(m), float(m), 2, 2);
  return atlas;
}

// [0,2] x [0,1] at z = 0 in two patches of 4 x 4 (5 x 5 texels each) side by side in a 10 x 5
// image, sharing the edge x = 1: texel (4, j) of patch 0 and (5, j) of patch 1 are copies.
inline BakeAtlas twoPatchX1Atlas(bool withCut = true) {
  BakeAtlas atlas;
  atlas.width = 10;
  atlas.height = 5;
  atlas.patches = {{0, 0, 5, 5}, {5, 0, 5, 5}};
  addGridPatch(atlas, 0, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0}, 4, 4, 3, 2);
  addGridPatch(atlas, 1, {1, 0, 0}, {1, 0, 0}, {0, 1, 0}, {5, 0}, 4, 4, 2, 3);
  if (withCut) atlas.cuts.push_back(makeX1Cut(atlas, 0, {4, 0, 0, 1, 5}, 1, {5, 0, 0, 1, 5}));
  return atlas;
}

// Fig. 13: a coarse 3 x 2 patch (4 x 3 texels) for 3D [0,3] x [0,2] and a fine 6 x 2 patch
// (7 x 3 texels) for [0,3] x [2,3] below it in a 7 x 6 image; they share y = 2, which is the
// coarse patch's top row and the fine patch's bottom row (image row 5).
inline BakeAtlas fig13X2Atlas(bool withCut = true) {
  BakeAtlas atlas;
  atlas.width = 7;
  atlas.height = 6;
  atlas.patches = {{0, 0, 4, 3}, {0, 3, 7, 3}};
  addGridPatch(atlas, 0, {0, 0, 0}, {3, 0, 0}, {0, 2, 0}, {0, 0}, 3, 2, 3, 2);
  addGridPatch(atlas, 1, {0, 2, 0}, {3, 0, 0}, {0, 1, 0}, {0, 3}, 6, 2, 2, 1);
  // The shared 3D edge y = 2 is coarse row 0 and fine row 5.
  if (withCut) atlas.cuts.push_back(makeX2Cut(atlas, 0, {0, 0, 1, 0, 4}, 1, {0, 5, 1, 0, 7}));
  return atlas;
}

// A lat-long sphere of radius r: `slices` quads around, `stacks` rings (triangles at the poles),
// counter-clockwise seen from outside.
inline core::PolygonSoup sphereSoup(uint32_t slices, uint32_t stacks, double r = 1.0) {
  core::PolygonSoup soup;
  soup.positions.push_back({0, 0, r});
  for (uint32_t i = 1; i < stacks; ++i)
    for (uint32_t j = 0; j < slices; ++j) {
      const double th = std::numbers::pi * i / stacks, ph = 2 * std::numbers::pi * j / slices;
      soup.positions.push_back({r * std::sin(th) * std::cos(ph), r * std::sin(th) * std::sin(ph), r * std::cos(th)});
    }
  soup.positions.push_back({0, 0, -r});
  const uint32_t south = static_cast<uint32_t>(soup.positions.size() - 1);
  const auto ring = [&](uint32_t i, uint32_t j) { return 1 + (i - 1) * slices + (j % slices); };
  for (uint32_t j = 0; j < slices; ++j) soup.addFace({0, ring(1, j), ring(1, j + 1)});
  for (uint32_t i = 1; i + 1 < stacks; ++i)
    for (uint32_t j = 0; j < slices; ++j)
      soup.addFace({ring(i, j), ring(i + 1, j), ring(i + 1, j + 1), ring(i, j + 1)});
  for (uint32_t j = 0; j < slices; ++j) soup.addFace({south, ring(stacks - 1, j + 1), ring(stacks - 1, j)});
  return soup;
}

// The exact sphere normals (positions / r) as the soup's per-corner normals.
inline void setSphereNormals(core::PolygonSoup& soup) {
  for (const core::Vec3d& p : soup.positions) soup.normals.push_back(p * (1.0 / core::norm(p)));
  soup.cornerNormals = soup.corners;
}

inline TriangleMesh triangleMesh(const BakeAtlas& atlas) {
  return {atlas.positions, atlas.triangles, {}};
}

inline TriangleMesh triangleMesh(const core::PolygonSoup& soup, bool exactSphereNormals = false) {
  TriangleMesh mesh;
  for (const core::Vec3d& p : soup.positions) mesh.positions.emplace_back(float(p.x), float(p.y), float(p.z));
  for (uint32_t f = 0; f < soup.faceCount(); ++f)
    for (uint32_t k = 1; k + 1 < soup.degree(f); ++k)
      mesh.triangles.push_back({soup.faceCorners(f)[0], soup.faceCorners(f)[k], soup.faceCorners(f)[k + 1]});
  if (exactSphereNormals)
    for (const glm::vec3& p : mesh.positions) mesh.normals.push_back(glm::normalize(p));
  return mesh;
}

}  // namespace rectatlas::bake::test
