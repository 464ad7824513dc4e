// bench_sizing_quality: why the §4.4 relaxations drop arc constraints, and what the sizes cost in
// distortion (issue 4, sizing quality). Per mesh, at the atlas' texel scale: the targets'
// histogram, the inconsistency of the targets across each arc constraint (t_b / (m t_a)), the
// first solve without the ratio rule (x / t of the half-arcs that would trigger it, with their
// target and whether the side has T-nodes, and the side's total x / t), then the solve with the
// default options and with each given variant, reporting visible cut length (the share of arc
// constraint length dropped: the mesh boundary is no arc constraint), drops by kind, objective,
// and the sizes' own distortion: per rectangular patch, k = (m / T_w) / (n / T_h) of its integer
// size m x n against the targets' sums T_w x T_h, as the MIPS of an affine map (k + 1 / k) and
// as |ln k|, weighted by target area.
//
// Usage: bench_sizing_quality [--mip-level L] MESH TEXELS_PER_UNIT [MESH TEXELS_PER_UNIT ...]
// (texels per unit: report.json's atlas.texels_per_unit of `rectatlas atlas`, at MIP level 0;
// --mip-level L: the sizes solved at level l as the atlas does, targets divided by 2^l;
// RA_DEBUG_PATCH=p in the environment: per variant, patch p's lengths / targets side by side and
// its aspect k; each selection variant runs without and with the patch-level bound
// (SizeOptions::patchBound; RA_PATCH_BOUND=r sets its r, default 2).)
// The variants call solveIntegerSizes directly: the selection is on at every level here, as an
// explicit `--ratio-selection R` (SizeOptions::atMipLevel is the atlas' default).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "rectatlas/core/halfedge_mesh.h"
#include "rectatlas/core/io.h"
#include "rectatlas/core/layout.h"
#include "rectatlas/core/sizing/integer_sizes.h"
#include "rectatlas/core/sizing/sizing_problem.h"

using namespace rectatlas::core;
using namespace rectatlas::core::sizing;

namespace {

// Histogram over fixed edges (value < edges[i] falls in bin i; the last bin is open).
struct Histogram {
  std::vector<double> edges;
  std::vector<double> count;
  explicit Histogram(std::vector<double> e) : edges(std::move(e)), count(edges.size() + 1, 0) {}
  void add(double v, double w = 1) {
    size_t i = 0;
    while (i < edges.size() && !(v < edges[i])) ++i;
    count[i] += w;
  }
  void print(const char* title) const {
    std::printf("  %s\n", title);
    double total = 0;
    for (double c : count) total += c;
    for (size_t i = 0; i < count.size(); ++i) {
      if (count[i] == 0) continue;
      char lo[32], hi[32];
      std::snprintf(lo, sizeof lo, "%g", i == 0 ? -HUGE_VAL : edges[i - 1]);
      std::snprintf(hi, sizeof hi, "%g", i == edges.size() ? HUGE_VAL : edges[i]);
      std::printf("    [%8s, %8s) %10.1f  %5.1f%%\n", lo, hi, count[i], 100 * count[i] / total);
    }
  }
};

struct Quality {
  double droppedLength = 0, allLength = 0;
  double mipsSizes = 0, lnK = 0, lnScale = 0;  // area-weighted means over rectangular patches
  // The largest aspect error max(k, 1 / k) over patches with both targets >= 4 texels, and its patch.
  double maxK = 1;
  uint32_t maxKPatch = 0;
};

Quality quality(const SizingProblem& P, const SizingResult& R) {
  Quality q;
  for (size_t c = 0; c < P.arcConstraints.size(); ++c) {
    q.allLength += P.arcConstraints[c].length;
    if (R.drop[c] != ArcDrop::Kept) q.droppedLength += P.arcConstraints[c].length;
  }
  double wsum = 0;
  for (const SizingPatch& p : P.patches) {
    double x[4] = {0, 0, 0, 0}, t[4] = {0, 0, 0, 0};
    for (uint32_t s = 0; s < 4; ++s)
      for (uint32_t i = 0; i < p.sideCount[s]; ++i) {
        const uint32_t h = P.sideHalfArcs[p.sideFirst[s] + i];
        x[s] += R.length[h], t[s] += P.target[h];
      }
    const double Tw = 0.5 * (t[0] + t[2]), Th = 0.5 * (t[1] + t[3]);
    const double k = (x[0] / Tw) / (x[1] / Th);
    const double w = Tw * Th;
    if (Tw >= 4 && Th >= 4 && std::max(k, 1 / k) > q.maxK)
      q.maxK = std::max(k, 1 / k), q.maxKPatch = uint32_t(&p - P.patches.data());
    q.mipsSizes += w * (k + 1 / k);
    q.lnK += w * std::abs(std::log(k));
    q.lnScale += w * std::log(x[0] * x[1] / (Tw * Th));
    wsum += w;
  }
  q.mipsSizes /= wsum, q.lnK /= wsum, q.lnScale /= wsum;
  return q;
}

void printRun(const char* name, const SizingProblem& P, const SizingResult& R, double seconds) {
  const Quality q = quality(P, R);
  std::printf("  %-26s cut_dropped=%.4f relaxed=%u (ratio %u parity %u infeasible %u fallback %u "
              "selected %u bound %u) rounds=%u (rw %u, bound %u) bounded=%u (relaxed %u skipped %u "
              "outside %u) objective=%.2f mips_sizes=%.4f |lnk|=%.4f max_k=%.3f (patch %u) %s %.2fs\n",
              name, q.droppedLength / q.allLength, R.relaxedArcs(), R.relaxedRatio, R.relaxedParity,
              R.relaxedInfeasible, R.relaxedFallback, R.relaxedSelected, R.relaxedBound, R.rounds,
              R.reweightRounds, R.boundRounds, R.boundedPatches, R.patchBoundRelaxed,
              R.patchBoundSkipped, R.patchBoundViolations, R.objective, q.mipsSizes, q.lnK, q.maxK, q.maxKPatch,
              toString(R.status), seconds);
}

template <typename Fn>
double timed(Fn&& fn) {
  const auto t = std::chrono::steady_clock::now();
  fn();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

}  // namespace

int main(int argc, char** argv) {
  int first = 1;
  uint32_t mipLevel = 0;
  if (argc > 2 && std::string(argv[1]) == "--mip-level") {
    mipLevel = uint32_t(std::atoi(argv[2]));
    first = 3;
  }
  if (argc - first < 2 || (argc - first) % 2 != 0) {
    std::fprintf(stderr, "usage: %s [--mip-level L] MESH TEXELS_PER_UNIT [MESH TEXELS_PER_UNIT ...]\n",
                 argv[0]);
    return 1;
  }
  for (int a = first; a + 1 < argc; a += 2) {
    const std::string file = argv[a];
    const double tpu = std::atof(argv[a + 1]);
    const HalfedgeMesh mesh = HalfedgeMesh::build(readMesh(file));
    const LayoutResult layout = computeLayout(mesh);
    TargetOptions topt;
    topt.texelsPerUnit = tpu;
    topt.mipLevel = mipLevel;
    const SizingProblem P = buildSizingProblem(layout, topt);
    std::printf("%s: %u patches, %u half-arcs, %zu arc constraints, texels/unit %g, MIP level %u\n",
                std::filesystem::path(file).filename().c_str(), layout.patchCount(), P.halfArcCount(),
                P.arcConstraints.size(), tpu, mipLevel);

    const std::vector<double> tEdges = {1, 2, 4, 8, 16, 32, 64, 128, 256};
    Histogram targets(tEdges);
    for (const SizingPatch& p : P.patches)
      for (uint32_t s = 0; s < 4; ++s)
        for (uint32_t i = 0; i < p.sideCount[s]; ++i) targets.add(P.target[P.sideHalfArcs[p.sideFirst[s] + i]]);
    targets.print("targets t of half-arcs in rectangular patches (texels)");

    const std::vector<double> rEdges = {1.1, 1.25, 1.5, 2, 3, 4, 8};
    Histogram incons(rEdges), inconsLen(rEdges);
    for (const ArcConstraint& c : P.arcConstraints) {
      const double r = P.target[c.b] / (c.multiplier * P.target[c.a]);
      incons.add(std::max(r, 1 / r));
      inconsLen.add(std::max(r, 1 / r), c.length);
    }
    incons.print("arc constraints by target ratio max(t_b / t_a, t_a / t_b)");
    inconsLen.print("the same weighted by 3D length");

    // First solve, no ratio rule.
    SizeOptions none;
    none.maxRounds = 0;
    none.ratioSelection = false;
    none.ratioReweights = 0;
    none.patchBound = 0;
    SizingResult R0;
    const double s0 = timed([&] { R0 = solveIntegerSizes(P, none); });
    printRun("no ratio rule", P, R0, s0);
    const std::vector<double> xEdges = {0.25, 0.5, 0.67, 0.8, 0.9, 1.1, 1.25, 1.5, 2, 4};
    Histogram xt(xEdges);
    Histogram badT(tEdges), badXt(xEdges), badSideXt(xEdges);
    uint32_t badSides = 0, badTSides = 0, badSidesOk = 0;
    std::vector<double> badRatioConstraints;
    for (const SizingPatch& p : P.patches)
      for (uint32_t s = 0; s < 4; ++s) {
        bool bad = false;
        double sx = 0, st = 0;
        for (uint32_t i = 0; i < p.sideCount[s]; ++i) {
          const uint32_t h = P.sideHalfArcs[p.sideFirst[s] + i];
          const double t = P.target[h], x = R0.length[h];
          sx += x, st += t;
          if (t >= 4) xt.add(x / t);
          if (t >= 4 && (x < t / 2 || x > 2 * t)) {
            bad = true;
            badT.add(t);
            badXt.add(x / t);
          }
        }
        if (!bad) continue;
        ++badSides;
        badTSides += p.sideCount[s] > 1;
        badSideXt.add(sx / st);
        badSidesOk += sx / st >= 0.5 && sx / st <= 2;
      }
    xt.print("first solve: x / t of half-arcs with t >= 4");
    std::printf("  sides the ratio rule would relax: %u (%u with T-nodes; %u whose total x / t is in [1/2, 2])\n",
                badSides, badTSides, badSidesOk);
    badT.print("  their offending half-arcs' targets");
    badXt.print("  their offending half-arcs' x / t");
    badSideXt.print("  the side's total x / t");

    SizeOptions old;
    old.ratioSelection = false;
    old.ratioReweights = 0;
    old.patchBound = 0;
    SizingResult R1;
    const double s1 = timed([&] { R1 = solveIntegerSizes(P, old); });
    printRun("ratio rule (before)", P, R1, s1);
    struct Variant {
      double bound;  // 0: no selection
      uint32_t reweights;
      double patchBound;  // SizeOptions::patchBound, 0: off
    };
    // RA_PATCH_BOUND=r: the patch-bound variants use r (default 2).
    const double pb = std::getenv("RA_PATCH_BOUND") ? std::atof(std::getenv("RA_PATCH_BOUND")) : 2.0;
    for (const Variant& v : std::vector<Variant>{{0, 0, pb}, {0, 3, 0}, {0, 3, pb}, {2, 0, 0}, {2, 3, 0},
                                                 {2, 3, pb}, {1.5, 3, 0}, {1.5, 3, pb}, {1.25, 3, 0},
                                                 {1.25, 3, pb}}) {
      SizeOptions sel;
      sel.ratioSelection = v.bound > 0;
      sel.selectionBound = v.bound;
      sel.ratioReweights = v.reweights;
      sel.patchBound = v.patchBound;
      SizingResult R2;
      const double s2 = timed([&] { R2 = solveIntegerSizes(P, sel); });
      const std::string name = "sel r=" + std::to_string(v.bound).substr(0, 4) + " rw=" +
                               std::to_string(v.reweights) + " pb=" +
                               std::to_string(v.patchBound).substr(0, 4);
      printRun(name.c_str(), P, R2, s2);
      if (std::getenv("RA_DEBUG_PATCH")) {
        const uint32_t pi = uint32_t(std::atoi(std::getenv("RA_DEBUG_PATCH")));
        const SizingPatch& p = P.patches[pi];
        for (uint32_t s = 0; s < 4; ++s) {
          std::printf("    patch %u side %u:", pi, s);
          for (uint32_t i = 0; i < p.sideCount[s]; ++i) {
            const uint32_t h = P.sideHalfArcs[p.sideFirst[s] + i];
            std::printf(" %d/%.2f", R2.length[h], P.target[h]);
          }
          std::printf("\n");
        }
        double x[4] = {0, 0, 0, 0}, t[4] = {0, 0, 0, 0};
        for (uint32_t s = 0; s < 4; ++s)
          for (uint32_t i = 0; i < p.sideCount[s]; ++i) {
            const uint32_t h = P.sideHalfArcs[p.sideFirst[s] + i];
            x[s] += R2.length[h], t[s] += P.target[h];
          }
        const double Tw = 0.5 * (t[0] + t[2]), Th = 0.5 * (t[1] + t[3]);
        std::printf("    patch %u: %g x %g for targets %.2f x %.2f, aspect k = %.3f\n", pi, x[0], x[1], Tw,
                    Th, (x[0] / Tw) / (x[1] / Th));
      }
    }
    std::fflush(stdout);
  }
  return 0;
}
