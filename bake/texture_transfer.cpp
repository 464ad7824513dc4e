// Texture transfer by normal rays with a closest-point fallback, bilinear lookup of the old texture
// and texture occupancy (texture_transfer.h; paper §6.1 "Texture Reduction", Fig. 21).
#include "rectatlas/bake/texture_transfer.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <set>

#include "parallel_texels.h"
#include "rectatlas/bake/image_io.h"
#include "rectatlas/core/errors.h"
#include "rectatlas/core/io.h"

namespace rectatlas::bake {

namespace {

std::string portablePath(std::string path) {
  std::replace(path.begin(), path.end(), '\\', '/');  // MTL files written on Windows
  return path;
}

int64_t wrapIndex(int64_t i, int64_t n) {
  const int64_t r = i % n;
  return r < 0 ? r + n : r;
}

}  // namespace

TexturedMesh readTexturedObj(const std::string& objPath, const std::string& texturePath) {
  namespace fs = std::filesystem;
  const core::PolygonSoup soup = core::readObj(objPath);
  if (soup.cornerTexcoords.empty())
    throw core::InvalidInput(objPath + ": no texture coordinates (vt): cannot transfer its texture");
  TexturedMesh old;
  for (const core::Vec3d& p : soup.positions) old.mesh.positions.emplace_back(float(p.x), float(p.y), float(p.z));
  for (uint32_t f = 0; f < soup.faceCount(); ++f) {
    const uint32_t first = soup.faceStart[f];
    for (uint32_t k = 1; k + 1 < soup.degree(f); ++k) {
      old.mesh.triangles.push_back({soup.corners[first], soup.corners[first + k], soup.corners[first + k + 1]});
      for (uint32_t c : {first, first + k, first + k + 1}) {
        const core::Vec2d t = soup.texcoords[soup.cornerTexcoords[c]];
        old.cornerTexcoords.emplace_back(float(t.x), float(t.y));
      }
    }
  }
  if (old.mesh.triangles.empty()) throw core::InvalidInput(objPath + ": no face to transfer from");

  if (!texturePath.empty()) {
    old.texturePath = texturePath;
  } else {
    if (soup.materialLibrary.empty())
      throw core::InvalidInput(objPath + ": no mtllib, so no map_Kd texture to transfer (give the texture explicitly)");
    const fs::path mtlPath = fs::path(objPath).parent_path() / portablePath(soup.materialLibrary);
    const std::vector<core::MtlMaterial> materials = core::readMtl(mtlPath.string());
    // The materials the faces use (all of the library's when the OBJ has no usemtl).
    std::set<std::string> used;
    for (uint32_t m : soup.faceMaterials) used.insert(soup.materialNames[m]);
    std::set<std::pair<std::string, bool>> maps;
    for (const core::MtlMaterial& m : materials)
      if (!m.diffuseMap.empty() && (soup.faceMaterials.empty() || used.count(m.name)))
        maps.insert({m.diffuseMap, m.diffuseClamp});
    if (maps.empty())
      throw core::InvalidInput(mtlPath.string() + ": no material used by " + objPath + " has a map_Kd texture");
    if (maps.size() > 1)
      throw core::InvalidInput(mtlPath.string() + ": the faces of " + objPath + " use " + std::to_string(maps.size()) +
                               " different map_Kd textures ('" + maps.begin()->first + "', '" +
                               std::next(maps.begin())->first + "', ...); the transfer takes one");
    old.texturePath = (mtlPath.parent_path() / portablePath(maps.begin()->first)).string();
    old.clamp = maps.begin()->second;
  }
  std::error_code ec;
  if (!fs::is_regular_file(old.texturePath, ec))
    throw core::IoError(old.texturePath + ": cannot open the texture of " + objPath + " (no such file)");
  old.texture = readImage(old.texturePath);
  return old;
}

void sampleBilinear(const Image& image, glm::dvec2 uv, bool clamp, float* out) {
  const int64_t w = image.width, h = image.height;
  if (!std::isfinite(uv.x) || !std::isfinite(uv.y)) uv = glm::dvec2(0.0);
  if (clamp) uv = glm::clamp(uv, glm::dvec2(0.0), glm::dvec2(1.0));
  const double x = uv.x * double(w) - 0.5, y = (1.0 - uv.y) * double(h) - 0.5;
  const double fx = std::floor(x), fy = std::floor(y);
  const float ax = float(x - fx), ay = float(y - fy);
  // fx, fy are whole numbers; fmod keeps a hostile file's huge coordinates in index range.
  int64_t i0, i1, j0, j1;
  if (clamp) {
    i0 = std::clamp<int64_t>(int64_t(fx), 0, w - 1), i1 = std::clamp<int64_t>(int64_t(fx) + 1, 0, w - 1);
    j0 = std::clamp<int64_t>(int64_t(fy), 0, h - 1), j1 = std::clamp<int64_t>(int64_t(fy) + 1, 0, h - 1);
  } else {
    i0 = wrapIndex(int64_t(std::fmod(fx, double(w))), w), i1 = (i0 + 1) % w;
    j0 = wrapIndex(int64_t(std::fmod(fy, double(h))), h), j1 = (j0 + 1) % h;
  }
  const uint32_t c = image.channels;
  const float* p00 = image.pixels.data() + (size_t(j0) * size_t(w) + size_t(i0)) * c;
  const float* p10 = image.pixels.data() + (size_t(j0) * size_t(w) + size_t(i1)) * c;
  const float* p01 = image.pixels.data() + (size_t(j1) * size_t(w) + size_t(i0)) * c;
  const float* p11 = image.pixels.data() + (size_t(j1) * size_t(w) + size_t(i1)) * c;
  for (uint32_t k = 0; k < c; ++k) {
    const float top = p00[k] + ax * (p10[k] - p00[k]);
    const float bottom = p01[k] + ax * (p11[k] - p01[k]);
    out[k] = top + ay * (bottom - top);
  }
}

double textureOccupancy(const std::vector<glm::vec2>& uvs, uint32_t width, uint32_t height, bool clamp) {
  if (width == 0 || height == 0) return 0;
  std::vector<uint8_t> covered(size_t(width) * height, 0);
  constexpr double kSlack = 1e-4;  // texels, as computeTexelSamples: boundary centres count
  const double w = width, h = height;
  for (size_t t = 0; t + 2 < uvs.size(); t += 3) {
    glm::dvec2 q[3];
    for (int k = 0; k < 3; ++k) q[k] = {double(uvs[t + k].x) * w - 0.5, (1.0 - double(uvs[t + k].y)) * h - 0.5};
    const double area = (q[1].x - q[0].x) * (q[2].y - q[0].y) - (q[1].y - q[0].y) * (q[2].x - q[0].x);
    if (!std::isfinite(area) || area == 0) continue;  // zero UV area covers no texel centre
    const double sign = area > 0 ? 1.0 : -1.0;
    double edgeLength[3];
    for (int k = 0; k < 3; ++k) edgeLength[k] = glm::length(q[(k + 1) % 3] - q[k]);
    double lo[2], hi[2];
    for (int a = 0; a < 2; ++a) {
      lo[a] = std::min({q[0][a], q[1][a], q[2][a]});
      hi[a] = std::max({q[0][a], q[1][a], q[2][a]});
      const double n = a == 0 ? w : h;
      // At most 64 tiles each way (texture_transfer.h): a hostile UV range costs bounded time.
      lo[a] = std::max(lo[a], -32 * n);
      hi[a] = std::min(hi[a], 32 * n);
      if (clamp) lo[a] = std::max(lo[a], 0.0), hi[a] = std::min(hi[a], n - 1);
    }
    for (int64_t j = int64_t(std::ceil(lo[1] - kSlack)); double(j) <= hi[1] + kSlack; ++j)
      for (int64_t i = int64_t(std::ceil(lo[0] - kSlack)); double(i) <= hi[0] + kSlack; ++i) {
        bool inside = true;
        for (int k = 0; k < 3 && inside; ++k) {
          const glm::dvec2 a = q[k], b = q[(k + 1) % 3];
          const double cross = (b.x - a.x) * (double(j) - a.y) - (b.y - a.y) * (double(i) - a.x);
          inside = sign * cross >= -kSlack * edgeLength[k];  // distance to the edge >= -slack
        }
        if (!inside) continue;
        if (clamp && (i < 0 || j < 0 || i >= int64_t(width) || j >= int64_t(height))) continue;
        covered[size_t(wrapIndex(j, height)) * width + size_t(wrapIndex(i, width))] = 1;
      }
  }
  size_t count = 0;
  for (uint8_t c : covered) count += c;
  return double(count) / double(covered.size());
}

TransferResult transferTexture(const BakeAtlas& atlas, const TexelSamples& s, const TexturedMesh& old,
                               const TransferOptions& options, const ProgressFn& progress) {
  if (old.mesh.triangles.empty()) throw core::InvalidInput(old.texturePath + ": the old mesh has no triangle");
  if (old.cornerTexcoords.size() != 3 * old.mesh.triangles.size())
    throw core::InvalidInput(old.texturePath + ": the old mesh needs 3 texture coordinates per triangle");
  if (old.texture.width == 0 || old.texture.height == 0 || old.texture.channels == 0 ||
      old.texture.pixels.size() != size_t(old.texture.width) * old.texture.height * old.texture.channels)
    throw core::InvalidInput(old.texturePath + ": the old texture is empty");
  const RayScene scene(old.mesh);
  const float cage = options.cageDistance > 0 ? options.cageDistance
                                              : TransferOptions::kDefaultCageFraction * scene.boundsDiagonal();
  TransferResult result;
  result.image = Image(s.width, s.height, old.texture.channels);
  detail::forEachTexel(s.bakeList, options.tileTexels, progress, result.stats,
                       [&](uint32_t texel, detail::TileCounters& counters) {
    const glm::vec3 p = s.position[texel];
    const glm::vec3 n = s.normal[texel];
    RayHit hit = scene.intersectEitherWay(p, n, cage);
    counters.rays += 2;
    if (!hit.hit) {
      hit = scene.closestPoint(p, std::numeric_limits<float>::infinity());
      ++counters.misses;
    }
    const glm::vec3 w = hit.barycentric;
    const size_t c = 3 * size_t(hit.triangle);
    const glm::dvec2 uv = double(w.x) * glm::dvec2(old.cornerTexcoords[c]) +
                          double(w.y) * glm::dvec2(old.cornerTexcoords[c + 1]) +
                          double(w.z) * glm::dvec2(old.cornerTexcoords[c + 2]);
    sampleBilinear(old.texture, uv, old.clamp, result.image.texel(texel));
  });
  finishTexels(atlas, s, result.image);
  result.oldOccupancy = textureOccupancy(old.cornerTexcoords, old.texture.width, old.texture.height, old.clamp);
  result.newOccupancy = atlas.texelCount() ? double(s.covered) / double(atlas.texelCount()) : 0.0;
  return result;
}

}  // namespace rectatlas::bake
