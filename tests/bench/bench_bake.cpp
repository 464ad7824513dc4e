// Benchmark of the bake (bake/, issue 5 items 3, 4, 7 and its figures) on the corpus pair
// qf_bunny_5k.obj (low, quads) and bake_high_bunny.obj (high, 60k triangles, the occluders), in a
// face atlas (one N x N patch per face). Prints:
// - AO rays/second of the bake at 1 and 2 threads for every packet size (1 = rtcOccluded1, 4, 8,
//   16 = rtcOccluded4/8/16), the 2-thread / 1-thread ratio, and whether every variant gives the
//   same values;
// - the raw Embree rate on exactly the same rays (precomputed origins and directions, the same
//   grouping per texel, nothing else in the loop), and the bake's share of it (issue 5: >= 80%),
//   against the raw rate of the same packet size and against the fastest raw rate of all;
// - the normal bake: texels, rays, misses, seconds, rays/second.
// - with --blender: the comparison with Blender's Cycles AO bake (Blender 3.4 from Debian,
//   tests/bench/blender_ao_bake.py): the whole bunny in a face atlas of 15 x 15 texels per face
//   (1035 x 1020, the nearest face atlas to 1024 x 1024), 64 samples, the same AO distance, high as
//   occluder, 2 threads each. Ours: BVH + texel samples + bakeAmbientOcclusion (rays and dilation);
//   Blender: bpy.ops.object.bake (scene sync, BVH, rays, margin). Prints both and the ratio.
// Every figure is the best of REPEATS runs (the machine is shared).
// Usage: bench_bake [--blender] [CORPUS_DIR] [TEXELS_PER_FACE_SIDE=8] [SAMPLES=32] [TEXELS=0] [REPEATS=3]
//   TEXELS: the prefix of the bake list that both the bake and the raw loop trace (0: all).
#include <time.h>

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "rectatlas/bake/ambient_occlusion.h"
#include "rectatlas/bake/image_io.h"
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

// The AO bake's rays for the texels of a bake list, generated exactly as the bake does (origin
// offset along the geometric normal, cosine directions from the per-texel/sample hash, directions
// below the triangle dropped), grouped per texel.
struct RaySet {
  std::vector<glm::vec3> origin;   // per texel
  std::vector<float> tnear;        // per texel
  std::vector<uint32_t> first;     // per texel + 1: its rays are dirs[first[i] .. first[i + 1])
  std::vector<glm::vec3> dirs;
};

RaySet aoRays(const bake::BakeAtlas& atlas, const bake::TexelSamples& s, const bake::RayScene& scene,
              uint32_t samples) {
  RaySet rays;
  rays.first.push_back(0);
  for (uint32_t t : s.bakeList) {
    const glm::vec3 n = s.normal[t];
    const auto& tri = atlas.triangles[s.triangle[t]];
    glm::vec3 ng = glm::cross(atlas.positions[tri[1]] - atlas.positions[tri[0]],
                              atlas.positions[tri[2]] - atlas.positions[tri[0]]);
    const float ngLen = glm::length(ng);
    ng = ngLen > 0 ? ng / ngLen : n;
    if (glm::dot(ng, n) < 0) ng = -ng;
    const float offset = bake::selfIntersectionOffset(s.position[t], scene.maxAbsCoordinate());
    glm::vec3 tt, bb;
    bake::frameAround(n, tt, bb);
    for (uint32_t k = 0; k < samples; ++k) {
      float u1, u2;
      bake::sampleUniforms(0, t, k, u1, u2);
      const glm::vec3 d = bake::cosineDirection(u1, u2, tt, bb, n);
      if (glm::dot(d, ng) <= 0) continue;
      rays.dirs.push_back(d);
    }
    rays.origin.push_back(s.position[t] + ng * offset);
    rays.tnear.push_back(offset);
    rays.first.push_back(uint32_t(rays.dirs.size()));
  }
  return rays;
}

// CPU seconds of the whole process (all threads): unlike wall time, not inflated when the other
// engineers' builds take a core away, so the bake / raw ratio per CPU second is the robust figure.
double cpuSeconds() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

// Raw Embree: the same rays, the same per-texel packets, tiles of 64 texels as the bake; returns
// rays per second (and the open count, so nothing is optimized away).
double rawRate(const bake::RayScene& scene, const RaySet& rays, uint32_t packet, float maxDistance,
               uint64_t& openOut, double& cpuRate) {
  std::atomic<uint64_t> open{0};
  const size_t texels = rays.origin.size();
  const double c0 = cpuSeconds();
  const auto t0 = Clock::now();
  tbb::parallel_for(tbb::blocked_range<size_t>(0, (texels + 63) / 64, 1), [&](const tbb::blocked_range<size_t>& r) {
    uint64_t o = 0;
    glm::vec3 origins[bake::RayScene::kMaxPacket];
    int valid[bake::RayScene::kMaxPacket];
    bool hit[bake::RayScene::kMaxPacket];
    for (size_t tile = r.begin(); tile != r.end(); ++tile)
      for (size_t i = tile * 64; i < std::min(texels, tile * 64 + 64); ++i) {
        if (packet == 1) {
          for (uint32_t k = rays.first[i]; k < rays.first[i + 1]; ++k)
            o += !scene.occluded(rays.origin[i], rays.dirs[k], rays.tnear[i], maxDistance);
          continue;
        }
        for (uint32_t q = 0; q < packet; ++q) origins[q] = rays.origin[i];
        for (uint32_t k = rays.first[i]; k < rays.first[i + 1]; k += packet) {
          const uint32_t n = std::min(packet, rays.first[i + 1] - k);
          for (uint32_t q = 0; q < packet; ++q) valid[q] = q < n;
          scene.occludedPacket(packet, origins, rays.dirs.data() + k, valid, rays.tnear[i], maxDistance, hit);
          for (uint32_t q = 0; q < n; ++q) o += !hit[q];
        }
      }
    open += o;
  });
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  cpuRate = double(rays.dirs.size()) / (cpuSeconds() - c0);
  openOut = open;
  return double(rays.dirs.size()) / seconds;
}

// The atlas's triangles with their UVs as OBJ vt (texel_grid.h: vt = ((u + 0.5) / W, 1 - (v + 0.5) / H)).
void writeAtlasObj(const bake::BakeAtlas& atlas, const std::string& path) {
  core::PolygonSoup soup;
  for (const glm::vec3& p : atlas.positions) soup.positions.push_back({p.x, p.y, p.z});
  for (uint32_t t = 0; t < atlas.triangleCount(); ++t) {
    soup.addFace({atlas.triangles[t][0], atlas.triangles[t][1], atlas.triangles[t][2]});
    for (int k = 0; k < 3; ++k) {
      const glm::vec2 uv = atlas.cornerUvs[3 * t + k];
      soup.cornerTexcoords.push_back(uint32_t(soup.texcoords.size()));
      soup.texcoords.push_back({(uv.x + 0.5) / atlas.width, 1.0 - (uv.y + 0.5) / atlas.height});
    }
  }
  core::writeObj(soup, path);
}

// The Blender comparison; returns false when Blender cannot be run.
bool compareWithBlender(const core::PolygonSoup& lowSoup, const std::filesystem::path& highPath,
                        const bake::RayScene& high, int repeats) {
  namespace fs = std::filesystem;
  constexpr uint32_t kSide = 15, kSamples = 64;
  constexpr int kThreads = 2;
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, kThreads);
  const float distance = bake::AoOptions::kDefaultDistanceFraction * high.boundsDiagonal();
  double ours = 1e30, oursCpu = 1e30, oursRays = 0, oursTrace = 0, oursSamples = 0;
  uint32_t width = 0, height = 0;
  const fs::path tmp = fs::temp_directory_path() / "rectatlas_bench_blender";
  fs::create_directories(tmp);
  for (int rep = 0; rep < repeats; ++rep) {
    const double c0 = cpuSeconds();
    const auto t0 = Clock::now();
    const bake::BakeAtlas atlas = bake::facePatchAtlas(lowSoup, kSide);
    const bake::RayScene scene(high.mesh());
    const auto t1 = Clock::now();
    const bake::TexelSamples s = bake::computeTexelSamples(atlas);
    bake::AoOptions options;
    options.samples = kSamples;
    options.maxDistance = distance;
    bake::BakeStats stats;
    const bake::Image ao = bake::bakeAmbientOcclusion(atlas, s, scene, options, &stats);
    const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    oursCpu = std::min(oursCpu, cpuSeconds() - c0);
    if (seconds < ours) {
      ours = seconds;
      oursRays = stats.raysPerSecond();
      oursTrace = stats.seconds;
      oursSamples = std::chrono::duration<double>(Clock::now() - t1).count() - stats.seconds;
    }
    if (rep == 0) {
      width = atlas.width, height = atlas.height;
      writeAtlasObj(atlas, (tmp / "low.obj").string());
      bake::writeImage(ao, (tmp / "rectatlas_ao.png").string(), bake::PixelFormat::kUint8, &s);
    }
  }
  std::printf("blender comparison: face atlas %u x %u, %u samples, AO distance %.4f, %d threads\n", width,
              height, kSamples, distance, kThreads);
  std::printf("  rectatlas: %.3f s, %.3f CPU s (BVH + texel samples + AO bake; rays %.3f s at %.3f Mrays/s, samples and dilation %.3f s)\n",
              ours, oursCpu, oursTrace, oursRays / 1e6, oursSamples);
  const char* blenderEnv = std::getenv("BLENDER");
  const std::string blender = blenderEnv ? blenderEnv : "blender";
  const std::string command = blender + " -b --factory-startup --python '" RA_SOURCE_DIR
                              "/tests/bench/blender_ao_bake.py' -- '" + (tmp / "low.obj").string() + "' '" +
                              highPath.string() + "' " + std::to_string(width) + " " + std::to_string(height) + " " +
                              std::to_string(kSamples) + " " + std::to_string(distance) + " " +
                              std::to_string(kThreads) + " '" + (tmp / "blender_ao.png").string() + "' 2>&1";
  double best = 1e30, bestCpu = 1e30;
  for (int rep = 0; rep < repeats; ++rep) {
    std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(command.c_str(), "r"), pclose);
    if (!pipe) return false;
    char line[4096];
    double seconds = -1, cpu = -1;
    while (std::fgets(line, sizeof line, pipe.get()))
      if (std::sscanf(line, "blender_ao_bake seconds=%lf cpu_seconds=%lf", &seconds, &cpu) == 2)
        std::printf("  %s", line);
    if (seconds < 0) {
      std::printf("  blender: not run (%s gave no result line; install Debian's blender or set BLENDER)\n",
                  blender.c_str());
      return false;
    }
    best = std::min(best, seconds);
    bestCpu = std::min(bestCpu, cpu);
  }
  std::printf("  blender cycles: %.3f s, %.3f CPU s (bpy.ops.object.bake, best of %d)\n", best, bestCpu, repeats);
  std::printf("  blender / rectatlas: %.2fx wall, %.2fx CPU time (images: %s/{rectatlas,blender}_ao.png)\n",
              best / ours, bestCpu / oursCpu, tmp.string().c_str());
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  bool blender = false;
  std::vector<std::string> args;
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--blender") blender = true;
    else args.emplace_back(argv[i]);
  }
  const auto arg = [&](size_t i) { return i < args.size() ? args[i] : std::string(); };
  const fs::path dir = args.size() > 0 ? fs::path(arg(0)) : fs::path(RA_SHARED_DIR) / "corpus";
  const uint32_t side = args.size() > 1 ? uint32_t(std::stoul(arg(1))) : 8;
  const uint32_t samples = args.size() > 2 ? uint32_t(std::stoul(arg(2))) : 32;
  const size_t prefix = args.size() > 3 ? size_t(std::stoul(arg(3))) : 0;
  const int repeats = args.size() > 4 ? std::max(1, std::stoi(arg(4))) : 3;

  const core::PolygonSoup lowSoup = core::readMesh((dir / "qf_bunny_5k.obj").string());
  const core::PolygonSoup highSoup = core::readMesh((dir / "bake_high_bunny.obj").string());
  const bake::BakeAtlas atlas = bake::facePatchAtlas(lowSoup, side);
  const bake::TexelSamples all = bake::computeTexelSamples(atlas);
  bake::TexelSamples s = all;  // the traced prefix (the rest of the image is filled by dilation)
  if (prefix > 0 && prefix < s.bakeList.size()) s.bakeList.resize(prefix);
  auto t0 = Clock::now();
  const bake::RayScene high(trianglesOf(highSoup));
  const double buildSeconds = std::chrono::duration<double>(Clock::now() - t0).count();
  std::printf("low qf_bunny_5k: %u faces -> %u triangles; high bake_high_bunny: %zu triangles (BVH %.3f s)\n",
              lowSoup.faceCount(), atlas.triangleCount(), high.mesh().triangles.size(), buildSeconds);
  std::printf("face atlas %u x %u (%u texels per side), %zu texels to bake, %zu traced, %u samples, best of %d\n",
              atlas.width, atlas.height, side, all.bakeList.size(), s.bakeList.size(), samples, repeats);

  const float maxDistance = bake::AoOptions::kDefaultDistanceFraction * high.boundsDiagonal();
  const RaySet rays = aoRays(atlas, s, high, samples);
  const uint32_t packets[] = {1, 4, 8, 16};
  double bakeRate[4][3] = {}, raw[4][3] = {}, bakeCpu[4][3] = {}, rawCpu[4][3] = {};
  std::vector<float> reference;
  bool identical = true;
  uint64_t bakeRays = 0;
  for (int pi = 0; pi < 4; ++pi)
    for (int threads : {1, 2}) {
      tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
      for (int rep = 0; rep < repeats; ++rep) {
        bake::AoOptions options;
        options.samples = samples;
        options.packetSize = packets[pi];
        bake::BakeStats stats;
        const double c0 = cpuSeconds();
        const bake::Image image = bake::bakeAmbientOcclusion(atlas, s, high, options, &stats);
        // CPU time of the whole call, dilation included (a little against the bake).
        bakeCpu[pi][threads] = std::max(bakeCpu[pi][threads], double(stats.rays) / (cpuSeconds() - c0));
        bakeRate[pi][threads] = std::max(bakeRate[pi][threads], stats.raysPerSecond());
        bakeRays = stats.rays;
        if (reference.empty()) reference = image.pixels;
        identical = identical && image.pixels == reference;
        uint64_t open = 0;
        double cpu = 0;
        raw[pi][threads] = std::max(raw[pi][threads], rawRate(high, rays, packets[pi], maxDistance, open, cpu));
        rawCpu[pi][threads] = std::max(rawCpu[pi][threads], cpu);
      }
    }
  if (bakeRays != rays.dirs.size())
    std::printf("WARNING: the bake traced %llu rays, the raw loop %zu\n", static_cast<unsigned long long>(bakeRays),
                rays.dirs.size());
  double bestRawCpu = 0;
  for (int pi = 0; pi < 4; ++pi) {
    bestRawCpu = std::max({bestRawCpu, rawCpu[pi][1], rawCpu[pi][2]});
  }
  std::printf("%zu rays (the same for the bake and the raw loop); wall: Mrays/s, cpu: Mrays per CPU second\n",
              rays.dirs.size());
  std::printf("packet threads | wall: bake    raw  bake/raw  2t/1t bake  2t/1t raw | cpu: bake    raw  bake/raw  bake/best raw\n");
  for (int pi = 0; pi < 4; ++pi)
    for (int threads : {1, 2})
      std::printf("%6u %7d |     %7.3f %7.3f  %7.1f%%  %10s  %9s |    %7.3f %7.3f  %7.1f%%  %12.1f%%\n", packets[pi],
                  threads, bakeRate[pi][threads] / 1e6, raw[pi][threads] / 1e6,
                  100.0 * bakeRate[pi][threads] / raw[pi][threads],
                  threads == 2 ? std::to_string(bakeRate[pi][2] / bakeRate[pi][1]).substr(0, 4).c_str() : "",
                  threads == 2 ? std::to_string(raw[pi][2] / raw[pi][1]).substr(0, 4).c_str() : "",
                  bakeCpu[pi][threads] / 1e6, rawCpu[pi][threads] / 1e6,
                  100.0 * bakeCpu[pi][threads] / rawCpu[pi][threads], 100.0 * bakeCpu[pi][threads] / bestRawCpu);
  for (int pi = 1; pi < 4; ++pi)
    std::printf("packets of %2u / single rays, bake: wall 2 threads %.2fx, per CPU second %.2fx\n", packets[pi],
                bakeRate[pi][2] / bakeRate[0][2], bakeCpu[pi][1] / bakeCpu[0][1]);
  std::printf("AO values identical for every packet size and thread count: %s\n", identical ? "yes" : "NO");

  // The normal bake, low against high, over the whole atlas.
  {
    bake::NormalMapOptions options;
    bake::BakeStats stats;
    bake::bakeNormalMap(atlas, all, high, options, &stats);
    std::printf("normal map (cage %.4f = %.2f x diagonal): %llu texels, %llu rays, %llu misses (%.2f%%), %.3f s, %.3f Mrays/s\n",
                bake::NormalMapOptions::kDefaultCageFraction * high.boundsDiagonal(),
                bake::NormalMapOptions::kDefaultCageFraction, static_cast<unsigned long long>(stats.texels),
                static_cast<unsigned long long>(stats.rays), static_cast<unsigned long long>(stats.misses),
                100.0 * double(stats.misses) / double(std::max<uint64_t>(1, stats.texels)), stats.seconds,
                stats.raysPerSecond() / 1e6);
  }
  if (blender) compareWithBlender(lowSoup, dir / "bake_high_bunny.obj", high, repeats);
  return identical ? 0 : 1;
}
