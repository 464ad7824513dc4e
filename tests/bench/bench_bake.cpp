// Benchmark of the bake (bake/, issue 5) on the corpus pair qf_bunny_5k.obj (low, quads) and
// bake_high_bunny.obj (high, 60k triangles), in a face atlas (one N x N patch per face; the atlas
// stage has not landed). Prints:
// - AO (high mesh as occluders) rays/second at 1 and 2 threads and their ratio, one ray at a time
//   (rtcOccluded1) and in packets of 8 (rtcOccluded8);
// - the raw Embree rate on the same rays (precomputed origins and directions, nothing else in the
//   loop) at 2 threads, and the bake's share of it (issue 5 asks for >= 80%);
// - the normal bake: texels, rays, misses, seconds, rays/second.
// Usage: bench_bake [CORPUS_DIR] [TEXELS_PER_FACE_SIDE=8] [SAMPLES=32]
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include "rectatlas/bake/ambient_occlusion.h"
#include "rectatlas/bake/normal_map.h"
#include "rectatlas/bake/texel_grid.h"
#include "rectatlas/bake/texel_samples.h"
#include "rectatlas/core/io.h"

namespace {

using namespace rectatlas;
using Clock = std::chrono::steady_clock;

bake::TriangleMesh trianglesOf(const core::PolygonSoup& soup) {
  bake::TriangleMesh mesh;
  for (const core::Vec3d& p : soup.positions) mesh.positions.emplace_back(float(p.x), float(p.y), float(p.z));
  for (uint32_t f = 0; f < soup.faceCount(); ++f)
    for (uint32_t k = 1; k + 1 < soup.degree(f); ++k)
      mesh.triangles.push_back({soup.faceCorners(f)[0], soup.faceCorners(f)[k], soup.faceCorners(f)[k + 1]});
  return mesh;
}

// The AO bake's rays for the first `texels` of the bake list, generated exactly as the bake does
// (origin offset along the normal, cosine directions from the per-texel/sample hash).
struct RaySet {
  std::vector<glm::vec3> origins, dirs;
  std::vector<float> tnear;
};

RaySet aoRays(const bake::BakeAtlas& atlas, const bake::TexelSamples& s, const bake::RayScene& scene,
              uint32_t samples, size_t texels) {
  RaySet rays;
  for (size_t i = 0; i < std::min(texels, s.bakeList.size()); ++i) {
    const uint32_t t = s.bakeList[i];
    const glm::vec3 n = s.normal[t];
    const auto& tri = atlas.triangles[s.triangle[t]];
    glm::vec3 ng = glm::normalize(glm::cross(atlas.positions[tri[1]] - atlas.positions[tri[0]],
                                             atlas.positions[tri[2]] - atlas.positions[tri[0]]));
    if (glm::dot(ng, n) < 0) ng = -ng;
    const float offset = bake::selfIntersectionOffset(s.position[t], scene.maxAbsCoordinate());
    const glm::vec3 a = std::abs(n.z) < 0.9f ? glm::vec3(0, 0, 1) : glm::vec3(1, 0, 0);
    const glm::vec3 tt = glm::normalize(glm::cross(a, n)), bb = glm::cross(n, tt);
    for (uint32_t k = 0; k < samples; ++k) {
      float u1, u2;
      bake::sampleUniforms(0, t, k, u1, u2);
      const float r = std::sqrt(u1), phi = 2.0f * std::numbers::pi_v<float> * u2;
      const glm::vec3 d = glm::normalize(tt * (r * std::cos(phi)) + bb * (r * std::sin(phi)) +
                                         n * std::sqrt(std::max(0.0f, 1.0f - u1)));
      if (glm::dot(d, ng) <= 0) continue;
      rays.origins.push_back(s.position[t] + ng * offset);
      rays.dirs.push_back(d);
      rays.tnear.push_back(offset);
    }
  }
  return rays;
}

}  // namespace

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  const fs::path dir = argc > 1 ? fs::path(argv[1]) : fs::path(RA_SHARED_DIR) / "corpus";
  const uint32_t side = argc > 2 ? uint32_t(std::stoul(argv[2])) : 8;
  const uint32_t samples = argc > 3 ? uint32_t(std::stoul(argv[3])) : 32;

  const core::PolygonSoup lowSoup = core::readMesh((dir / "qf_bunny_5k.obj").string());
  const core::PolygonSoup highSoup = core::readMesh((dir / "bake_high_bunny.obj").string());
  const bake::BakeAtlas atlas = bake::facePatchAtlas(lowSoup, side);
  const bake::TexelSamples s = bake::computeTexelSamples(atlas);
  auto t0 = Clock::now();
  const bake::RayScene high(trianglesOf(highSoup));
  const double buildSeconds = std::chrono::duration<double>(Clock::now() - t0).count();
  std::printf("low qf_bunny_5k: %u faces -> %u triangles; high bake_high_bunny: %zu triangles (BVH %.3f s)\n",
              lowSoup.faceCount(), atlas.triangleCount(), high.mesh().triangles.size(), buildSeconds);
  std::printf("face atlas %u x %u (%u texels per side), %zu texels baked, %u samples\n", atlas.width,
              atlas.height, side, s.bakeList.size(), samples);

  double single[3] = {0, 0, 0};
  for (bool packets : {false, true}) {
    for (int threads : {1, 2}) {
      tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
      bake::AoOptions options;
      options.samples = samples;
      options.packets = packets;
      bake::BakeStats stats;
      bake::bakeAmbientOcclusion(atlas, s, high, options, &stats);
      std::printf("ao %-8s %d thread%s: %llu rays in %.3f s = %.3f Mrays/s\n",
                  packets ? "packets8" : "single", threads, threads > 1 ? "s" : " ",
                  static_cast<unsigned long long>(stats.rays), stats.seconds, stats.raysPerSecond() / 1e6);
      if (!packets) single[threads] = stats.raysPerSecond();
    }
  }
  std::printf("ao 2 threads / 1 thread (single): %.2f\n", single[2] / single[1]);

  // Raw Embree on the same rays (a prefix of the bake list), 2 threads, nothing but rtcOccluded1.
  {
    const RaySet rays = aoRays(atlas, s, high, samples, 40000);
    const float maxDistance = bake::AoOptions::kDefaultDistanceFraction * high.boundsDiagonal();
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    std::atomic<uint64_t> open{0};
    t0 = Clock::now();
    tbb::parallel_for(tbb::blocked_range<size_t>(0, rays.origins.size(), 4096),
                      [&](const tbb::blocked_range<size_t>& r) {
      uint64_t o = 0;
      for (size_t i = r.begin(); i != r.end(); ++i)
        o += !high.occluded(rays.origins[i], rays.dirs[i], rays.tnear[i], maxDistance);
      open += o;
    });
    const double raw = double(rays.origins.size()) / std::chrono::duration<double>(Clock::now() - t0).count();
    std::printf("raw rtcOccluded1 2 threads on %zu of the same rays: %.3f Mrays/s; bake reaches %.0f%%\n",
                rays.origins.size(), raw / 1e6, 100.0 * single[2] / raw);
  }

  // The normal bake, low against high.
  {
    bake::NormalMapOptions options;
    bake::BakeStats stats;
    bake::bakeNormalMap(atlas, s, high, options, &stats);
    std::printf("normal map (cage %.4f = %.2f x diagonal): %llu texels, %llu rays, %llu misses (%.2f%%), %.3f s, %.3f Mrays/s\n",
                bake::NormalMapOptions::kDefaultCageFraction * high.boundsDiagonal(),
                bake::NormalMapOptions::kDefaultCageFraction, static_cast<unsigned long long>(stats.texels),
                static_cast<unsigned long long>(stats.rays), static_cast<unsigned long long>(stats.misses),
                100.0 * double(stats.misses) / double(std::max<uint64_t>(1, stats.texels)), stats.seconds,
                stats.raysPerSecond() / 1e6);
  }
  return 0;
}
