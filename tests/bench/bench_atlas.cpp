// bench_atlas: packing speed (1,000 rectangles, paper §5: "within tenths of milliseconds") against
// the previous packer as baseline in the same process, with the utilization of both, and the
// integer sizing of every corpus mesh (§4) against its old path, also in the same process.
// Arguments: a corpus directory and / or mesh names (file stems) to run only those.
#include <algorithm>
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

// The packer before the speed-up (f78d5d3, core/pack/max_rects.cpp), kept verbatim as the
// baseline: every free rectangle scored for every placement, ties to the first in list order.
namespace baseline {
using namespace rectatlas::core;
using pack::Placement;
using pack::RectSize;
struct Free {
  uint32_t x, y, w, h;
  bool contains(const Free& o) const {
    return o.x >= x && o.y >= y && o.x + o.w <= x + w && o.y + o.h <= y + h;
  }
};


pack::PackResult packIntoBaseline(const std::vector<RectSize>& rects, uint32_t width, uint32_t height,
                    const pack::PackOptions& options) {
  pack::PackResult R;
  R.width = width, R.height = height;
  R.placements.resize(rects.size());
  for (const RectSize& r : rects) R.rectTexels += uint64_t(r.w) * r.h;
  std::vector<Free> free = {{0, 0, width, height}}, pieces;
  free.reserve(4 * rects.size() + 4);
  for (uint32_t i : pack::placementOrder(rects)) {
    if (rects[i].w < 1 || rects[i].h < 1) return R;
    // Best short side fit: the free rectangle whose smaller leftover is smallest, then larger.
    uint64_t bestShort = UINT64_MAX, bestLong = UINT64_MAX;
    uint32_t bestFree = UINT32_MAX;
    bool bestRot = false;
    for (uint32_t f = 0; f < free.size(); ++f) {
      const Free& F = free[f];
      for (int rot = 0; rot < (options.allowRotation ? 2 : 1); ++rot) {
        const uint32_t w = rot ? rects[i].h : rects[i].w, h = rot ? rects[i].w : rects[i].h;
        if (w > F.w || h > F.h) continue;
        const uint32_t dw = F.w - w, dh = F.h - h;
        const uint64_t s = std::min(dw, dh), l = std::max(dw, dh);
        if (s < bestShort || (s == bestShort && l < bestLong)) {
          bestShort = s, bestLong = l, bestFree = f, bestRot = rot;
        }
      }
    }
    if (bestFree == UINT32_MAX) return R;  // packed stays false
    const uint32_t w = bestRot ? rects[i].h : rects[i].w, h = bestRot ? rects[i].w : rects[i].h;
    const Free used{free[bestFree].x, free[bestFree].y, w, h};
    R.placements[i] = {used.x, used.y, bestRot};
    R.usedWidth = std::max(R.usedWidth, used.x + w);
    R.usedHeight = std::max(R.usedHeight, used.y + h);

    // Split every free rectangle the placement intersects into its (up to 4) maximal pieces.
    pieces.clear();
    for (uint32_t f = 0; f < free.size();) {
      const Free F = free[f];
      if (used.x >= F.x + F.w || used.x + used.w <= F.x || used.y >= F.y + F.h ||
          used.y + used.h <= F.y) {
        ++f;
        continue;
      }
      if (used.x > F.x) pieces.push_back({F.x, F.y, used.x - F.x, F.h});
      if (used.x + used.w < F.x + F.w)
        pieces.push_back({used.x + used.w, F.y, F.x + F.w - used.x - used.w, F.h});
      if (used.y > F.y) pieces.push_back({F.x, F.y, F.w, used.y - F.y});
      if (used.y + used.h < F.y + F.h)
        pieces.push_back({F.x, used.y + used.h, F.w, F.y + F.h - used.y - used.h});
      free[f] = free.back();
      free.pop_back();
    }
    // Keep only maximal pieces: drop a piece inside a surviving free rectangle or another piece.
    for (uint32_t a = 0; a < pieces.size(); ++a) {
      bool inside = false;
      for (const Free& F : free)
        if (F.contains(pieces[a])) {
          inside = true;
          break;
        }
      for (uint32_t b = 0; b < pieces.size() && !inside; ++b)
        if (b != a && pieces[b].contains(pieces[a]) && (!pieces[a].contains(pieces[b]) || b < a))
          inside = true;
      if (!inside) free.push_back(pieces[a]);
    }
  }
  R.packed = true;
  return R;
}

}  // namespace baseline

namespace {

std::vector<pack::RectSize> randomRects(uint32_t n, uint64_t seed, uint32_t lo, uint32_t span) {
  std::vector<pack::RectSize> rects;
  uint64_t s = seed;
  for (uint32_t i = 0; i < n; ++i) {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    const uint32_t w = lo + uint32_t(s >> 33) % span;
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    rects.push_back({w, lo + uint32_t(s >> 33) % span});
  }
  return rects;
}

// The smallest power-of-two atlas (aspect <= 2, as packAuto) a packer fits the rectangles in.
template <class Packer>
pack::PackResult smallestAtlas(const std::vector<pack::RectSize>& rects, Packer packer) {
  uint64_t area = 0;
  for (const pack::RectSize& r : rects) area += uint64_t(r.w) * r.h;
  for (uint32_t e = 0; e <= 30; ++e)
    for (uint32_t we = (e + 1) / 2; we <= std::min(e, (e / 2) + 1); ++we) {
      const uint32_t w = 1u << we, h = 1u << (e - we);  // wider (or square) first
      if (std::max(w, h) > 2 * std::min(w, h) || uint64_t(w) * h < area) continue;
      pack::PackResult p = packer(rects, w, h);
      if (p.packed) return p;
    }
  return {};
}

template <class Packer>
double bestSeconds(const std::vector<pack::RectSize>& rects, uint32_t w, uint32_t h, Packer packer,
                   int runs) {
  double best = 1e9;
  for (int run = 0; run < runs; ++run) {
    const auto t = Clock::now();
    const pack::PackResult p = packer(rects, w, h);
    best = std::min(best, since(t));
    if (!p.packed) return -1;
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  // Packing (§5: "within tenths of milliseconds"): 1,000 rectangles, each packer into the
  // smallest atlas it fits (its atlas utilization) and both timed into the same atlas (best of
  // 20 runs), the baseline in the same process.
  auto fresh = [](const std::vector<pack::RectSize>& r, uint32_t w, uint32_t h) {
    return pack::packInto(r, w, h);
  };
  auto old = [](const std::vector<pack::RectSize>& r, uint32_t w, uint32_t h) {
    return baseline::packIntoBaseline(r, w, h, {});
  };
  struct Set {
    const char* name;
    std::vector<pack::RectSize> rects;
  };
  const Set sets[] = {{"1000 x [2,41]^2 seed 7", randomRects(1000, 7, 2, 40)},
                      {"1000 x [2,41]^2 seed 8", randomRects(1000, 8, 2, 40)},
                      {"1000 x [2,201]^2 seed 9", randomRects(1000, 9, 2, 200)}};
  std::printf("%-24s %11s %9s %9s %7s %9s %9s %9s %9s\n", "rectangles", "atlas", "old_ms",
              "new_ms", "speedup", "old_util", "new_util", "old_pack", "new_pack");
  for (const Set& set : sets) {
    const pack::PackResult a = smallestAtlas(set.rects, old), b = smallestAtlas(set.rects, fresh);
    if (!a.packed || !b.packed || !pack::validate(set.rects, b).empty()) return 1;
    const uint32_t w = std::max(a.width, b.width), h = std::max(a.height, b.height);
    const double tOld = bestSeconds(set.rects, w, h, old, 50);
    const double tNew = bestSeconds(set.rects, w, h, fresh, 50);
    std::printf("%-24s %5ux%-5u %9.3f %9.3f %6.1fx %9.3f %9.3f %9.3f %9.3f\n", set.name, w, h,
                tOld * 1e3, tNew * 1e3, tOld / tNew, a.utilization(), b.utilization(),
                a.packingUtilization(), b.packingUtilization());
  }

  std::string dir = RA_SHARED_DIR "/corpus";
  std::vector<std::string> only;  // mesh names (file stems) to run; empty: all
  for (int i = 1; i < argc; ++i) {
    if (std::filesystem::is_directory(argv[i])) dir = argv[i];
    else only.push_back(argv[i]);
  }
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("bake_high", 0) == 0) continue;
    if (!only.empty() && std::find(only.begin(), only.end(), e.path().stem().string()) == only.end())
      continue;
    if (e.path().extension() == ".obj" || e.path().extension() == ".ply") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  // Integer sizing (§4) of every corpus mesh at 2^20 texels: the current solver against the
  // old path in the same process (SizeOptions::improveNodes = -1: the improving MILP of a
  // repaired component bounded by the time limit alone), then a second solve with every 512th
  // arc forced visible (as the atlas' §5 seam rounds do), with the first solve's SizingCache
  // against none (old).
  std::printf("%-30s %7s %8s %7s %7s %11s %11s %8s %8s %7s %8s %8s %7s %8s\n", "mesh", "patches",
              "halfarcs", "rlx_old", "rlx_new", "obj_old", "obj_new", "old_s", "new_s", "ratio",
              "seam_old", "seam_new", "ratio", "layout_s");
  double sumOld = 0, sumNew = 0, sumSeamOld = 0, sumSeamNew = 0;
  for (const std::string& f : files) {
    const PolygonSoup soup = readMesh(f);
    const HalfedgeMesh mesh = HalfedgeMesh::build(soup);
    auto t = Clock::now();
    const LayoutResult layout = computeLayout(mesh);
    const double layoutSeconds = since(t);
    sizing::SizingProblem P = sizing::buildSizingProblem(layout, {});
    sizing::SizeOptions oldOptions;
    oldOptions.improveNodes = -1;
    t = Clock::now();
    const sizing::SizingResult A = sizing::solveIntegerSizes(P, oldOptions);
    const double tOld = since(t);
    sizing::SizingCache cache;
    t = Clock::now();
    const sizing::SizingResult B = sizing::solveIntegerSizes(P, {}, &cache);
    const double tNew = since(t);
    if (!sizing::validate(P, A).empty() || !sizing::validate(P, B).empty()) return 1;
    for (size_t c = 0; c < P.arcConstraints.size(); c += 512) P.arcConstraints[c].forcedVisible = true;
    t = Clock::now();
    const sizing::SizingResult SA = sizing::solveIntegerSizes(P, oldOptions);
    const double tSeamOld = since(t);
    t = Clock::now();
    const sizing::SizingResult SB = sizing::solveIntegerSizes(P, {}, &cache);
    const double tSeamNew = since(t);
    if (!sizing::validate(P, SA).empty() || !sizing::validate(P, SB).empty()) return 1;
    sumOld += tOld, sumNew += tNew, sumSeamOld += tSeamOld, sumSeamNew += tSeamNew;
    std::printf("%-30s %7u %8u %7u %7u %11.2f %11.2f %8.3f %8.3f %6.1fx %8.3f %8.3f %6.1fx %8.3f\n",
                std::filesystem::path(f).stem().c_str(), layout.patchCount(), P.halfArcCount(),
                A.relaxedArcs(), B.relaxedArcs(), A.objective, B.objective, tOld, tNew,
                tOld / tNew, tSeamOld, tSeamNew, tSeamOld / tSeamNew, layoutSeconds);
  }
  std::printf("%-30s %7s %8s %7s %7s %11s %11s %8.3f %8.3f %6.1fx %8.3f %8.3f %6.1fx\n", "all", "",
              "", "", "", "", "", sumOld, sumNew, sumOld / sumNew, sumSeamOld, sumSeamNew,
              sumSeamOld / sumSeamNew);
  return 0;
}
