// Benchmark of the texture transfer (bake/texture_transfer.h, issue 5 item 5) as the paper's
// Fig. 21 (§6.1 "Texture Reduction"): a mesh that comes with its own UV layout (corpus
// spot_quadrangulated.obj, the spot cow's original vt) gets an old base-colour texture in that
// layout (a smooth function of the 3D position, baked with bakeSurfaceFunction, since the corpus
// holds no texture image), which is transferred into the mesh's GMCG atlas (layout -> atlas ->
// bakeAtlasOf). Prints the old layout's texture occupancy and the new atlas's (Fig. 21: 64.3% ->
// 97.9%), the transfer's time, misses, and its error against the function at the new texels.
// Usage: bench_transfer [CORPUS_DIR] [MESH=spot_quadrangulated.obj] [OLD_SIZE=1024] [NEW_TEXELS=1048576]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "rectatlas/bake/atlas_bake.h"
#include "rectatlas/bake/texel_grid.h"
#include "rectatlas/bake/texel_samples.h"
#include "rectatlas/bake/texture_transfer.h"
#include "rectatlas/core/atlas.h"
#include "rectatlas/core/halfedge_mesh.h"
#include "rectatlas/core/io.h"
#include "rectatlas/core/layout.h"

#include "bench_timing.h"

namespace {

using namespace rectatlas;
using bench::Clock;
using bench::secondsSince;

// The old texture's content: three waves of about 8 periods across the mesh, in [0.1, 0.9].
struct Wave {
  float k = 1;
  void operator()(const glm::vec3& p, const glm::vec3&, float* out) const {
    out[0] = 0.5f + 0.4f * std::sin(k * (0.9f * p.x + 0.5f * p.y + 0.3f * p.z) + 0.3f);
    out[1] = 0.5f + 0.4f * std::sin(k * (-0.4f * p.x + 0.8f * p.y + 0.6f * p.z) + 1.1f);
    out[2] = 0.5f + 0.4f * std::sin(k * (0.5f * p.x - 0.3f * p.y + 0.9f * p.z) - 0.7f);
  }
};

}  // namespace

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  const fs::path dir = argc > 1 ? fs::path(argv[1]) : fs::path(RA_SHARED_DIR) / "corpus";
  const std::string name = argc > 2 ? argv[2] : "spot_quadrangulated.obj";
  const uint32_t oldSize = argc > 3 ? uint32_t(std::stoul(argv[3])) : 1024;
  const double newTexels = argc > 4 ? std::stod(argv[4]) : double(1 << 20);

  const core::PolygonSoup soup = core::readMesh((dir / name).string());
  // The file's own UVs, corner by corner (fanned as atlasFromSoup fans), for the occupancy as is.
  std::vector<glm::vec2> fileTexcoords;
  for (uint32_t f = 0; f < soup.faceCount(); ++f)
    for (uint32_t k = 1; k + 1 < soup.degree(f); ++k)
      for (uint32_t c : {0u, k, k + 1}) {
        const core::Vec2d t = soup.texcoords[soup.cornerTexcoords[soup.faceStart[f] + c]];
        fileTexcoords.emplace_back(float(t.x), float(t.y));
      }
  // OLD: those UVs at oldSize x oldSize, one patch over the whole image. spot's vt leave [0, 1] by
  // up to ~1 texel; they are clamped to the texel centres so that the old texture can be baked.
  core::PolygonSoup clamped = soup;
  const double half = 0.5 / oldSize;
  for (core::Vec2d& t : clamped.texcoords) t = {std::clamp(t.x, half, 1 - half), std::clamp(t.y, half, 1 - half)};
  bake::AtlasDescription description;
  description.width = description.height = oldSize;
  const bake::BakeAtlas oldAtlas = bake::atlasFromSoup(clamped, description);
  const bake::TexelSamples oldSamples = bake::computeTexelSamples(oldAtlas);
  float lo = 1e30f, hi = -1e30f;
  for (const glm::vec3& p : oldAtlas.positions) lo = std::min({lo, p.x, p.y, p.z}), hi = std::max({hi, p.x, p.y, p.z});
  const Wave wave{float(2 * 3.14159265 * 8 / double(hi - lo))};
  bake::TexturedMesh old;
  old.mesh = {oldAtlas.positions, oldAtlas.triangles, {}};
  for (uint32_t t = 0; t < oldAtlas.triangleCount(); ++t)
    for (int k = 0; k < 3; ++k) {
      const glm::vec2 uv = oldAtlas.cornerUvs[3 * t + k];
      old.cornerTexcoords.emplace_back((uv.x + 0.5f) / float(oldSize), 1.0f - (uv.y + 0.5f) / float(oldSize));
    }
  old.texture = bake::bakeSurfaceFunction(oldAtlas, oldSamples, 3, wave);
  old.texturePath = name + " (its vt, synthetic texture)";

  // NEW: the GMCG atlas of the same mesh.
  auto t0 = Clock::now();
  const core::HalfedgeMesh mesh = core::HalfedgeMesh::build(soup);
  const core::LayoutResult layout = core::computeLayout(mesh);
  core::AtlasOptions options;
  options.targets.texels = newTexels;
  const core::AtlasResult atlas = core::computeAtlas(layout, options);
  const bake::BakeAtlas newAtlas = bake::bakeAtlasOf(layout, atlas);
  const bake::TexelSamples newSamples = bake::computeTexelSamples(newAtlas);
  const double atlasSeconds = secondsSince(t0);

  t0 = Clock::now();
  const bake::TransferResult r = bake::transferTexture(newAtlas, newSamples, old);
  const double transferSeconds = secondsSince(t0);

  // Error against the function at the new texels' surface points.
  std::vector<float> errors;
  for (uint32_t t : newSamples.bakeList) {
    float expected[3];
    wave(newSamples.position[t], newSamples.normal[t], expected);
    float e = 0;
    for (int c = 0; c < 3; ++c) e = std::max(e, std::abs(r.image.texel(t)[c] - expected[c]));
    errors.push_back(e);
  }
  // Where the large errors come from: for the texels with error > 0.01, the 2 x 2 old texels of the
  // bilinear lookup where OLD is hit (closest point: the same point, t ~ 0, here) either include an
  // empty one (the lookup reads the old texture's padding at a chart border), or one owned by a
  // triangle whose sample lies more than 4 old texels away in 3D (a neighbouring chart in UV that
  // is elsewhere on the surface, or overlapping UVs), or neither.
  uint32_t large = 0, padding = 0, foreign = 0;
  {
    const bake::RayScene oldScene(old.mesh);
    const float far = 4 * (hi - lo) / float(oldSize);
    for (size_t i = 0; i < newSamples.bakeList.size(); ++i) {
      if (errors[i] <= 0.01f) continue;
      ++large;
      const glm::vec3 p = newSamples.position[newSamples.bakeList[i]];
      const bake::RayHit h = oldScene.closestPoint(p, 1e30f);
      const glm::vec2 uv = h.barycentric.x * oldAtlas.cornerUvs[3 * h.triangle] +
                           h.barycentric.y * oldAtlas.cornerUvs[3 * h.triangle + 1] +
                           h.barycentric.z * oldAtlas.cornerUvs[3 * h.triangle + 2];
      bool empty = false, away = false;
      for (int dj = 0; dj < 2; ++dj)
        for (int di = 0; di < 2; ++di) {
          const long ti = std::clamp(long(std::floor(uv.x)) + di, 0l, long(oldSize - 1));
          const long tj = std::clamp(long(std::floor(uv.y)) + dj, 0l, long(oldSize - 1));
          const uint32_t texel = oldAtlas.texelIndex(uint32_t(ti), uint32_t(tj));
          if (oldSamples.triangle[texel] == bake::kNoTriangle) empty = true;
          else if (glm::length(oldSamples.position[texel] - p) > far) away = true;
        }
      padding += empty;
      foreign += !empty && away;
    }
  }
  std::sort(errors.begin(), errors.end());
  const auto pct = [&](double p) { return errors.empty() ? 0.0f : errors[size_t(p * double(errors.size() - 1))]; };

  std::printf("%s: %u faces; old texture %u x %u in the file's UV layout; new GMCG atlas %u x %u (%zu patches, %.3f s)\n",
              name.c_str(), soup.faceCount(), oldSize, oldSize, newAtlas.width, newAtlas.height,
              newAtlas.patches.size(), atlasSeconds);
  std::printf("occupancy: old %.1f%% (the file's vt as they are: %.1f%%) -> new %.1f%% (paper Fig. 21: 64.3%% -> 97.9%%)\n",
              100 * r.oldOccupancy, 100 * bake::textureOccupancy(fileTexcoords, oldSize, oldSize), 100 * r.newOccupancy);
  std::printf("transfer: %llu texels, %llu rays, %llu misses (closest-point fallbacks), %.3f s rays, %.3f s total\n",
              static_cast<unsigned long long>(r.stats.texels), static_cast<unsigned long long>(r.stats.rays),
              static_cast<unsigned long long>(r.stats.misses), r.stats.seconds, transferSeconds);
  std::printf("error against the function (old texel %.2e of the extent): median %.2e, p99 %.2e, max %.2e (8-bit LSB %.2e)\n",
              double(hi - lo) / oldSize, pct(0.5), pct(0.99), pct(1.0), 1.0 / 255);
  std::printf("texels with error > 0.01: %u (%.2f%%); their 2 x 2 old lookup texels include an empty one (chart-border "
              "padding) %u, one sampled > 4 old texels away in 3D (neighbouring chart or UV overlap) %u, neither %u\n",
              large, 100.0 * large / double(std::max<size_t>(1, errors.size())), padding, foreign,
              large - padding - foreign);
  return 0;
}
