// Benchmark: the layout (paper §3) of every corpus mesh in both modes. Gmcg (the default) runs
// the Mcg mode too, so one run gives both patch counts. Prints input faces, patches (gmcg / mcg),
// singularities of the refined mesh, fenced regions (regular / irregular / degenerate), the
// singularity reduction 1 - (irregular + degenerate) / singularities, the fallbacks taken, the
// Gmcg layout time (best of 3, mcg run included, without reading the file or building the
// halfedge mesh), faces per second, the same in CPU seconds (faces/cs: the machine is shared),
// and whether validate() passes. gmcg_tr / mcg_tr: the patch
// counts of the traced graphs before track removal (layout/track_removal.h).
// Then the speed of the Gmcg rounds (fastRounds), of the extraction and removal on reused
// arrays (fastRemoval) and of the concurrent Mcg run (concurrentMcg) against their previous paths on
// the largest meshes.
// Usage: bench_layout [CORPUS_DIR] [--tmax X] [--order 0|1|2] [--no-removal] [--speed-only]
//        [--full-spawning] [--only SUBSTRING] [--runs N] [--resplit GENERATIONS SCALE]
//        [--regularize PASSES] [--convexify FACES] [--convexify-tmax X] [--stop-depth N]
//        [--turn-penalty X] [--rounds N] [--path SUBSTRING] [--shrunk-merge-cap]
//        (default ../shared/corpus, T_max 20, track order 0 = arc index, best of 3 runs; the
//        others default to LayoutOptions' values: fenced_regions.h, generalized_tracing.h)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <string>
#include <vector>

#include "rectatlas/core/halfedge_mesh.h"
#include "rectatlas/core/io.h"
#include "rectatlas/core/layout.h"

namespace {

std::string fallbacks(const rectatlas::core::LayoutFallbacks& f) {
  std::string s;
  auto add = [&](const char* key, uint32_t n) {
    if (!n) return;
    if (!s.empty()) s += ',';
    s += key + std::string("=") + std::to_string(n);
  };
  add("respawn", f.respawnRounds);
  add("full", f.fullSpawning);
  add("dis_spawn", f.dissolveSpawn);
  add("stop", f.stoppingPairs);
  add("dis_trace", f.dissolveTrace);
  add("dis_invalid", f.dissolveInvalid);
  add("dis_chord", f.dissolveChord);
  add("mcg", f.mcgLayout);
  add("rm_reverted", f.removalReverted);
  return s.empty() ? "-" : s;
}

}  // namespace

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  using namespace rectatlas::core;
  using Clock = std::chrono::steady_clock;
  fs::path dir = fs::path(RA_SHARED_DIR) / "corpus";
  LayoutOptions options;
  bool speedOnly = false;
  std::string only;  // substring of the file names to run
  std::string pathOnly;  // substring of the fast paths' titles to run
  int runs = 3;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--tmax") && i + 1 < argc)
      options.fencedRegions.tmax = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--order") && i + 1 < argc)
      options.trackOrder = static_cast<layout::TrackOrder>(std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--resplit") && i + 2 < argc) {
      options.fencedRegions.resplitGenerations = static_cast<uint8_t>(std::atoi(argv[++i]));
      options.fencedRegions.resplitScale = std::atof(argv[++i]);
    } else if (!std::strcmp(argv[i], "--no-removal"))
      options.removeTracks = false;
    else if (!std::strcmp(argv[i], "--stop-depth") && i + 1 < argc)
      options.tracing.maxStoppingDepth = static_cast<uint8_t>(std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--turn-penalty") && i + 1 < argc)
      options.turnPenalty = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--regularize") && i + 1 < argc)
      options.fencedRegions.regularizePasses = static_cast<uint8_t>(std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--rounds") && i + 1 < argc)
      options.maxGmcgRounds = static_cast<uint32_t>(std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--convexify") && i + 1 < argc)
      options.fencedRegions.convexifyPasses = static_cast<uint32_t>(std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--convexify-tmax") && i + 1 < argc)
      options.fencedRegions.convexifyTmax = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--shrunk-merge-cap"))
      options.fencedRegions.mergeShrunkCap = true;
    else if (!std::strcmp(argv[i], "--speed-only"))
      speedOnly = true;
    else if (!std::strcmp(argv[i], "--full-spawning"))
      options.motorcycles.reducedSpawning = false;
    else if (!std::strcmp(argv[i], "--only") && i + 1 < argc)
      only = argv[++i];
    else if (!std::strcmp(argv[i], "--path") && i + 1 < argc)
      pathOnly = argv[++i];
    else if (!std::strcmp(argv[i], "--runs") && i + 1 < argc)
      runs = std::max(1, std::atoi(argv[++i]));
    else
      dir = argv[i];
  }
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string ext = entry.path().extension().string();
    if ((ext == ".obj" || ext == ".ply" || ext == ".gltf" || ext == ".glb") &&
        entry.path().filename().string().find(only) != std::string::npos)
      files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  if (speedOnly) files.clear();
  std::printf("%-36s %7s %7s %7s %7s %7s %6s %15s %6s %8s %8s %8s %8s %9s  %s\n", "mesh", "faces",
              "gmcg", "mcg", "gmcg_tr", "mcg_tr", "singul", "regions r/i/d", "reduct", "seconds",
              "faces/s", "cpu s", "faces/cs", "valid", "fallbacks");
  int failures = 0;
  for (const fs::path& file : files) {
    try {
      const HalfedgeMesh mesh = HalfedgeMesh::build(readMesh(file.string()));
      double best = 1e300, bestCpu = 1e300;
      LayoutResult result;
      for (int i = 0; i < runs; ++i) {
        const auto t0 = Clock::now();
        const std::clock_t c0 = std::clock();
        result = computeLayout(mesh, options);
        bestCpu = std::min(bestCpu, double(std::clock() - c0) / CLOCKS_PER_SEC);
        best = std::min(best, std::chrono::duration<double>(Clock::now() - t0).count());
      }
      const std::string problem = result.validate();
      failures += !problem.empty();
      const RegionCounts rc = regionCounts(result);
      char regions[64];
      std::snprintf(regions, sizeof regions, "%u/%u/%u", rc.regular, rc.irregular, rc.degenerate);
      std::printf("%-36s %7u %7u %7u %7u %7u %6u %15s %6.2f %8.4f %8.0f %8.4f %8.0f %9s  %s\n",
                  file.filename().string().c_str(), mesh.faceCount(), result.patchCount(),
                  result.mcgPatches, result.tracedPatches, result.mcgTracedPatches,
                  rc.singularities, regions, rc.singularityReduction, best,
                  mesh.faceCount() / best, bestCpu, mesh.faceCount() / std::max(bestCpu, 1e-9),
                  problem.empty() ? "yes" : problem.c_str(),
                  fallbacks(result.fallbacks).c_str());
    } catch (const std::exception& e) {
      ++failures;
      std::printf("%-36s error: %s\n", file.filename().string().c_str(), e.what());
    }
    std::fflush(stdout);
  }
  // Speed of each fast path (LayoutOptions::fastRounds: the Gmcg rounds; concurrentMcg: the
  // Mcg run beside the Gmcg one) against its previous path, the other options as given, in this
  // process, alternating, best of --runs (wall and CPU seconds, CPU summed over threads: the
  // machine is shared); the two layouts must be the same graph with the same mcg_patches.
  struct FastPath {
    const char* title;
    bool LayoutOptions::*flag;
  };
  for (const FastPath& path : {FastPath{"fast rounds vs previous", &LayoutOptions::fastRounds},
                               FastPath{"fast removal vs previous", &LayoutOptions::fastRemoval},
                               FastPath{"concurrent mcg vs serial", &LayoutOptions::concurrentMcg}}) {
  if (std::string(path.title).find(pathOnly) == std::string::npos) continue;
  std::printf("\n%-28s %9s %9s %9s %9s %7s %7s  %s\n", path.title, "prev wall", "fast wall",
              "prev cpu", "fast cpu", "wall x", "cpu x", "same graph");
  for (const char* name : {"fg_cg57_hd_86k.ply", "vox_armadillo_225k.ply", "t2q_bunny_hr_33k.obj",
                           "bake_high_armadillo.obj", "vox_bunny_9k.obj"}) {
    const fs::path file = dir / name;
    if (!fs::exists(file) || std::string(name).find(only) == std::string::npos) continue;
    const HalfedgeMesh mesh = HalfedgeMesh::build(readMesh(file.string()));
    double wall[2] = {1e300, 1e300}, cpu[2] = {1e300, 1e300};
    LayoutResult result[2];
    for (int i = 0; i < runs; ++i)
      for (int fast = 0; fast < 2; ++fast) {
        LayoutOptions o = options;
        o.*path.flag = fast != 0;
        const auto t0 = Clock::now();
        const std::clock_t c0 = std::clock();
        result[fast] = computeLayout(mesh, o);
        cpu[fast] = std::min(cpu[fast], double(std::clock() - c0) / CLOCKS_PER_SEC);
        wall[fast] = std::min(wall[fast], std::chrono::duration<double>(Clock::now() - t0).count());
      }
    const bool same = result[0].patches.edgeInGraph == result[1].patches.edgeInGraph &&
                      result[0].patchCount() == result[1].patchCount() &&
                      result[0].mcgPatches == result[1].mcgPatches;
    failures += !same;
    std::printf("%-28s %9.3f %9.3f %9.3f %9.3f %7.2f %7.2f  %s (%u patches)\n", name, wall[0],
                wall[1], cpu[0], cpu[1], wall[0] / wall[1], cpu[0] / cpu[1], same ? "yes" : "NO",
                result[1].patchCount());
    std::fflush(stdout);
  }
  }
  return failures ? 1 : 0;
}
