// bench_atlas: packing speed (1,000 rectangles, paper §5: "within tenths of milliseconds") and
// the integer sizing of every corpus mesh (§4).
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "rectatlas/core/halfedge_mesh.h"
#include "rectatlas/core/io.h"
#include "rectatlas/core/layout.h"
#include "rectatlas/core/pack/max_rects.h"
#include "rectatlas/core/sizing/integer_sizes.h"

using namespace rectatlas::core;
using Clock = std::chrono::steady_clock;

static double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

int main(int argc, char** argv) {
  // Packing: 1,000 rectangles of 2..41 texels a side, deterministic sizes; best of 20 runs.
  std::vector<pack::RectSize> rects;
  uint64_t s = 7;
  for (int i = 0; i < 1000; ++i) {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    const uint32_t w = 2 + uint32_t(s >> 33) % 40;
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    rects.push_back({w, 2 + uint32_t(s >> 33) % 40});
  }
  const pack::PackResult fit = pack::packAuto(rects);
  double best = 1e9;
  for (int run = 0; run < 20; ++run) {
    const auto t = Clock::now();
    const pack::PackResult p = pack::packInto(rects, fit.width, fit.height);
    best = std::min(best, since(t));
    if (!p.packed) return 1;
  }
  std::printf("pack 1000 rects into %ux%u: %.3f ms (best of 20), packing utilization %.3f\n",
              fit.width, fit.height, best * 1e3, fit.packingUtilization());

  const std::string dir = argc > 1 ? argv[1] : RA_SHARED_DIR "/corpus";
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("bake_high", 0) == 0) continue;
    if (e.path().extension() == ".obj" || e.path().extension() == ".ply") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  std::printf("%-40s %8s %8s %8s %6s %8s %8s %8s\n", "mesh", "patches", "halfarcs", "relaxed",
              "status", "objective", "size_s", "layout_s");
  for (const std::string& f : files) {
    const PolygonSoup soup = readMesh(f);
    const HalfedgeMesh mesh = HalfedgeMesh::build(soup);
    auto t = Clock::now();
    const LayoutResult layout = computeLayout(mesh);
    const double layoutSeconds = since(t);
    t = Clock::now();
    const sizing::SizingProblem P = sizing::buildSizingProblem(layout, {});
    const sizing::SizingResult R = sizing::solveIntegerSizes(P);
    std::printf("%-40s %8u %8u %8u %6s %8.2f %8.3f %8.3f\n",
                std::filesystem::path(f).filename().c_str(), layout.patchCount(), P.halfArcCount(),
                R.relaxedArcs(), sizing::toString(R.status), R.objective, since(t), layoutSeconds);
  }
  return 0;
}
