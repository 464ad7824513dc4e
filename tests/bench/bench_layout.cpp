// Benchmark: the MCG layout (paper §3.1, §3.5, §3.9-3.10) of every corpus mesh. Prints input
// faces, layout (refined) faces, patches, singularities, motorcycles, kept CC edges, the layout
// time (best of 3, without reading the file or building the halfedge mesh) and faces per second,
// and whether validate() passes.
// Usage: bench_layout [CORPUS_DIR]   (default ../shared/corpus)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "rectatlas/core/halfedge_mesh.h"
#include "rectatlas/core/io.h"
#include "rectatlas/core/layout.h"

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  using namespace rectatlas::core;
  using Clock = std::chrono::steady_clock;
  const fs::path dir = argc > 1 ? fs::path(argv[1]) : fs::path(RA_SHARED_DIR) / "corpus";
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string ext = entry.path().extension().string();
    if (ext == ".obj" || ext == ".ply" || ext == ".gltf" || ext == ".glb") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  std::printf("%-38s %8s %8s %8s %8s %8s %8s %9s %11s %s\n", "mesh", "faces", "layout_f",
              "patches", "singul", "motos", "cc_kept", "seconds", "faces/s", "valid");
  int failures = 0;
  for (const fs::path& file : files) {
    try {
      const HalfedgeMesh mesh = HalfedgeMesh::build(readMesh(file.string()));
      double best = 1e300;
      LayoutResult result;
      for (int i = 0; i < 3; ++i) {
        const auto t0 = Clock::now();
        result = computeLayout(mesh);
        best = std::min(best, std::chrono::duration<double>(Clock::now() - t0).count());
      }
      const std::string problem = result.validate();
      failures += !problem.empty();
      std::printf("%-38s %8u %8u %8u %8u %8u %8u %9.4f %11.0f %s\n",
                  file.filename().string().c_str(), mesh.faceCount(),
                  result.layoutMesh.mesh().faceCount(), result.patchCount(),
                  result.graph.report.singularities, result.graph.report.motorcycles,
                  result.patches.ccEdgesKept, best, mesh.faceCount() / best,
                  problem.empty() ? "yes" : problem.c_str());
    } catch (const std::exception& e) {
      ++failures;
      std::printf("%-38s error: %s\n", file.filename().string().c_str(), e.what());
    }
    std::fflush(stdout);
  }
  return failures ? 1 : 0;
}
