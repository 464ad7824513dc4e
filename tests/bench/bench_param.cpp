// bench_param: the §5 parametrization (core/param) on corpus meshes: where the distortion comes
// from and what the maps cost. Per mesh: the atlas (default options) gives the sizes; then, on
// those sizes, in this process,
//   full   : mapPatches as the atlas runs it (pass 1 sliding, sync of kept arcs, pass 2),
//            at 1 thread (the baseline) and at 2 threads (ratio and an exact-equality check),
//   probe  : the probe the atlas runs in each fill / seam round (RectangleMapOptions::probe),
//   slide  : every rectangle lowered with its own sides sliding, no sync (probe, energy 0): the
//            cost of the sync is full - slide,
//   free   : every patch's final map lowered further with its whole boundary free (one vertex
//            kept, at the patch's texel density): no rectangle at all, the distortion the 3D
//            shape alone forces on a flat map of the patch; slide - free is what the rectangle
//            of integer size (its aspect and its straight sides) costs.
// MIPS as the atlas' statistics (per triangle, mean over triangles of non-zero 3D and UV area).
// Excess MIPS - 2 of the full map is split by patch size and by triangles with three side
// vertices. Usage: bench_param [MESH ...] (default: the six issue-4 meshes).
// bench_param --speed [MESH ...]: only the cost of the maps as computeAtlas runs them (CPU
// seconds of this thread, 1 thread), without param::MapCache (the baseline) and with it: a probe
// cold, the same probe again (every patch from the cache), the full map alone and after the
// probe (its pass 1 from the probe), each with an exact-equality check against the uncached map,
// and the same at every length doubled (another fill round: the harmonic factorizations serve).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <ctime>
#include <string>
#include <vector>

#include "rectatlas/core/atlas.h"
#include "rectatlas/core/mesh_measure.h"
#include "rectatlas/core/halfedge_mesh.h"
#include "rectatlas/core/io.h"
#include "rectatlas/core/layout.h"
#include "rectatlas/core/param/rectangle_map.h"
#include "rectatlas/core/param/symmetric_dirichlet.h"

using namespace rectatlas::core;
using Clock = std::chrono::steady_clock;

static double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// MIPS per triangle (NaN where the atlas' statistics leave it out).
static std::vector<double> triangleMips(const HalfedgeMesh& mesh, const param::RectangleMaps& M) {
  const size_t n = M.triangles.size();
  std::vector<double> a3(n), auv(n), mips(n, std::nan(""));
  double total3 = 0, totalUv = 0;
  for (size_t t = 0; t < n; ++t) {
    const auto& tri = M.triangles[t];
    const Vec3d p0 = mesh.position(VertexId(M.vertexOf[tri[0]]));
    const Vec3d e1 = mesh.position(VertexId(M.vertexOf[tri[1]])) - p0;
    const Vec3d e2 = mesh.position(VertexId(M.vertexOf[tri[2]])) - p0;
    const Vec2d u1{M.uv[tri[1]].x - M.uv[tri[0]].x, M.uv[tri[1]].y - M.uv[tri[0]].y};
    const Vec2d u2{M.uv[tri[2]].x - M.uv[tri[0]].x, M.uv[tri[2]].y - M.uv[tri[0]].y};
    a3[t] = 0.5 * norm(cross(e1, e2));
    auv[t] = 0.5 * std::abs(u1.x * u2.y - u1.y * u2.x);
    total3 += a3[t], totalUv += auv[t];
    const MapJacobian J = mapJacobian(e1, e2, u1, u2);
    if (J.valid && auv[t] > 0) mips[t] = J.frobenius2() / std::abs(J.det());
  }
  for (size_t t = 0; t < n; ++t)
    if (!(a3[t] > 1e-14 * total3) || !(auv[t] > 1e-14 * totalUv)) mips[t] = std::nan("");
  return mips;
}

static double cpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

static bool sameMaps(const param::RectangleMaps& a, const param::RectangleMaps& b) {
  if (a.uv.size() != b.uv.size() || a.triangles != b.triangles ||
      a.faceDiagonal != b.faceDiagonal || a.flipped != b.flipped ||
      a.distortionIterations != b.distortionIterations || a.patches.size() != b.patches.size())
    return false;
  for (size_t i = 0; i < a.uv.size(); ++i)
    if (a.uv[i].x != b.uv[i].x || a.uv[i].y != b.uv[i].y) return false;
  for (size_t p = 0; p < a.patches.size(); ++p)
    if (a.patches[p].m != b.patches[p].m || a.patches[p].n != b.patches[p].n ||
        a.patches[p].energyAfter != b.patches[p].energyAfter)
      return false;
  return true;
}

// --speed (see the header comment).
static void speed(const std::string& file) {
  const PolygonSoup soup = readMesh(file);
  const HalfedgeMesh input = HalfedgeMesh::build(soup);
  const LayoutResult layout0 = computeLayout(input);
  const AtlasResult A = computeAtlas(layout0, AtlasOptions{});
  const LayoutResult& layout = A.layoutOf(layout0);
  param::RectangleMapOptions po;
  po.texelsPerUnit = A.targetReport.texelsPerUnit / std::ldexp(1.0, int(A.mipLevel));
  po.threads = 1;
  param::RectangleMapOptions probe = po;
  probe.probe = true;
  probe.probeEnergy = AtlasOptions{}.seams.threshold;
  auto timed = [&](const param::RectangleMapOptions& o, param::MapCache* cache, double& s) {
    const double t0 = cpuSeconds();
    param::RectangleMaps M = param::mapPatches(layout, A.sizes, o, &A.problem, cache);
    s = cpuSeconds() - t0;
    return M;
  };
  double tp = 0, tf = 0, tpc = 0, tpw = 0, tfc = 0, tfa = 0;
  const param::RectangleMaps p0 = timed(probe, nullptr, tp);
  const param::RectangleMaps f0 = timed(po, nullptr, tf);
  param::MapCache cache;
  const param::RectangleMaps p1 = timed(probe, &cache, tpc);
  const param::RectangleMaps p2 = timed(probe, &cache, tpw);
  const param::RectangleMaps f1 = timed(po, &cache, tfc);
  param::MapCache fresh;
  const param::RectangleMaps f2 = timed(po, &fresh, tfa);
  // Another fill round: every half-arc twice as long (still rectangles): no map to copy, but the
  // harmonic factorizations of the first sizes serve (the boundary moves, the matrix does not).
  sizing::SizingResult twice = A.sizes;
  for (int32_t& len : twice.length) len *= 2;
  auto timedSizes = [&](const param::RectangleMapOptions& o, param::MapCache* c, double& sec) {
    const double t0 = cpuSeconds();
    param::RectangleMaps M = param::mapPatches(layout, twice, o, &A.problem, c);
    sec = cpuSeconds() - t0;
    return M;
  };
  double td = 0, tdc = 0, tfd = 0, tfdc = 0;
  const param::RectangleMaps d0 = timedSizes(probe, nullptr, td);
  const param::RectangleMaps d1 = timedSizes(probe, &cache, tdc);
  const param::RectangleMaps e0 = timedSizes(po, nullptr, tfd);
  const param::RectangleMaps e1 = timedSizes(po, &cache, tfdc);
  uint32_t above = 0;
  for (const param::PatchMap& P : p0.patches) above += P.energyAfter > 0;
  std::printf("%s: %zu patches, %zu triangles; probe lowers %u patches (%llu SLIM iterations), "
              "full %llu iterations\n",
              file.c_str(), p0.patches.size(), p0.triangles.size(), above,
              (unsigned long long)p0.distortionIterations,
              (unsigned long long)f0.distortionIterations);
  std::printf("  CPU s, 1 thread: probe %.3f (cache cold %.3f, ratio %.2f, identical %s; warm %.3f, "
              "ratio %.2f, %u cached, identical %s)\n",
              tp, tpc, tp / tpc, sameMaps(p0, p1) ? "yes" : "NO", tpw, tp / tpw, p2.cachedPatches,
              sameMaps(p0, p2) ? "yes" : "NO");
  std::printf("  CPU s, 1 thread: full %.3f (after the probe %.3f, ratio %.2f, %u cached, %u "
              "starts, identical %s; cache cold %.3f, identical %s)\n",
              tf, tfc, tf / tfc, f1.cachedPatches, f1.cachedStarts, sameMaps(f0, f1) ? "yes" : "NO",
              tfa, sameMaps(f0, f2) ? "yes" : "NO");
  std::printf("  CPU s, 1 thread, every length doubled: probe %.3f (with the first sizes' cache "
              "%.3f, ratio %.2f, %u cached, identical %s), full %.3f (after that probe %.3f, "
              "ratio %.2f, identical %s)\n",
              td, tdc, td / tdc, d1.cachedPatches, sameMaps(d0, d1) ? "yes" : "NO", tfd, tfdc,
              tfd / tfdc, sameMaps(e0, e1) ? "yes" : "NO");
}

static double meanOf(const std::vector<double>& v) {
  double s = 0;
  size_t c = 0;
  for (double x : v)
    if (std::isfinite(x)) s += x, ++c;
  return c ? s / double(c) : 0;
}

static int run(int argc, char** argv) {
  std::vector<std::string> meshes;
  bool speedOnly = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--speed") {
      speedOnly = true;
    } else if (a == "-h" || a == "--help") {
      std::printf("usage: bench_param [--speed] [MESH ...] (default: the six issue-4 corpus meshes;\n"
                  "see the header comment of tests/bench/bench_param.cpp for what each figure is)\n");
      return 0;
    } else if (a.rfind("-", 0) == 0) {
      std::fprintf(stderr, "bench_param: unknown option '%s' (try --help)\n", a.c_str());
      return 1;
    } else {
      meshes.push_back(a);
    }
  }
  if (meshes.empty())
    for (const char* m : {"qf_bunny_5k.obj", "qf_armadillo_10k.obj", "qf_demosthenes_6k.obj",
                          "vox_bunny_9k.obj", "t2q_bunny_hr_33k.obj", "t2q_stanford_bunny_37k.obj"})
      meshes.push_back(std::string(RA_SHARED_DIR) + "/corpus/" + m);
  if (speedOnly) {
    for (const std::string& file : meshes) speed(file);
    return 0;
  }
  for (const std::string& file : meshes) {
    const PolygonSoup soup = readMesh(file);
    const HalfedgeMesh input = HalfedgeMesh::build(soup);
    const LayoutResult layout = computeLayout(input);
    const AtlasResult A = computeAtlas(layout, AtlasOptions{});
    const HalfedgeMesh& mesh = layout.layoutMesh.mesh();
    param::RectangleMapOptions po;
    po.texelsPerUnit = A.targetReport.texelsPerUnit / std::ldexp(1.0, int(A.mipLevel));
    if (const char* e = std::getenv("BENCH_TOL")) po.distortion.relativeTolerance = std::atof(e);
    if (const char* e = std::getenv("BENCH_ITERS")) po.distortion.maxIterations = uint32_t(std::atoi(e));
    std::printf("%s: %zu patches, %zu triangles, atlas MIPS %.4f\n", file.c_str(),
                A.maps.patches.size(), A.maps.triangles.size(), A.stats.mipsMean);

    auto timed = [&](param::RectangleMapOptions o, double& seconds) {
      const auto t0 = Clock::now();
      param::RectangleMaps M = param::mapPatches(layout, A.sizes, o, &A.problem);
      seconds = since(t0);
      return M;
    };
    double t1 = 0, t2 = 0, tp = 0, ts = 0;
    param::RectangleMapOptions o1 = po;
    o1.threads = 1;
    const param::RectangleMaps full = timed(o1, t1);
    param::RectangleMapOptions o2 = po;
    o2.threads = 2;
    const param::RectangleMaps full2 = timed(o2, t2);
    bool same = full.uv.size() == full2.uv.size() && full.triangles == full2.triangles;
    for (size_t i = 0; same && i < full.uv.size(); ++i)
      same = full.uv[i].x == full2.uv[i].x && full.uv[i].y == full2.uv[i].y;
    param::RectangleMapOptions op = o1;
    op.probe = true;
    op.probeEnergy = 50;
    const param::RectangleMaps probe = timed(op, tp);
    param::RectangleMapOptions os = o1;
    os.probe = true;
    os.probeEnergy = 0;
    const param::RectangleMaps slide = timed(os, ts);
    param::RectangleMapOptions on = o1;
    on.diagonalsByMips = false;  // the slide map keeps its diagonals: compare like with like
    double tn = 0;
    const param::RectangleMaps fullSameDiagonals = timed(on, tn);
    std::printf("  time full 1 thread %.3f s, 2 threads %.3f s (ratio %.2f, identical %s), "
                "probe %.3f s (%.2f of full), SLIM iterations full %llu\n",
                t1, t2, t1 / t2, same ? "yes" : "NO", tp, tp / t1,
                (unsigned long long)full.distortionIterations);

    // Free boundary from the full map.
    param::RectangleMaps freeMap = fullSameDiagonals;
    std::vector<Vec3d> pos;
    std::vector<uint8_t> keep;
    for (const param::PatchMap& P : freeMap.patches) {
      if (P.kind == param::PatchMapKind::NonEmbeddable) continue;
      pos.resize(P.vertexCount);
      for (uint32_t i = 0; i < P.vertexCount; ++i)
        pos[i] = mesh.position(VertexId(freeMap.vertexOf[P.firstVertex + i]));
      keep.assign(P.vertexCount, 0);
      keep[0] = 3;
      param::DistortionOptions d;
      d.maxIterations = 200;
      param::minimizeSymmetricDirichlet(freeMap.triangles, P.firstTriangle, P.triangleCount,
                                        P.firstVertex, P.vertexCount, pos, keep, freeMap.uv, d);
    }
    const std::vector<double> mFull = triangleMips(mesh, full), mSlide = triangleMips(mesh, slide);
    const std::vector<double> mFree = triangleMips(mesh, freeMap);
    const std::vector<double> mSame = triangleMips(mesh, fullSameDiagonals);
    std::printf("  MIPS mean: full %.4f (diagonals by MIPS %.4f of it), slide (no sync) %.4f, "
                "free boundary %.4f  ->  sync %.4f, rectangle %.4f, shape %.4f\n",
                meanOf(mFull), meanOf(mFull) - meanOf(mSame), meanOf(mSlide), meanOf(mFree),
                meanOf(mSame) - meanOf(mSlide), meanOf(mSlide) - meanOf(mFree), meanOf(mFree) - 2);

    // The aspect part of the rectangle's cost: each patch's slide map stretched by (a, 1 / a),
    // a chosen for the least mean MIPS of its triangles (golden section on ln a in [-1.5, 1.5]):
    // what a real-valued aspect would gain without re-mapping (a lower bound on its gain).
    std::vector<double> mAspect = mSlide;
    for (const param::PatchMap& P : slide.patches) {
      if (P.kind != param::PatchMapKind::Rectangle) continue;
      auto mipsAt = [&](double la, bool write) {
        const double a = std::exp(la);
        double sum = 0, c = 0;
        for (uint32_t t = P.firstTriangle; t < P.firstTriangle + P.triangleCount; ++t) {
          if (!std::isfinite(mSlide[t])) continue;
          const auto& tri = slide.triangles[t];
          const Vec3d p0 = mesh.position(VertexId(slide.vertexOf[tri[0]]));
          const Vec3d e1 = mesh.position(VertexId(slide.vertexOf[tri[1]])) - p0;
          const Vec3d e2 = mesh.position(VertexId(slide.vertexOf[tri[2]])) - p0;
          const Vec2d u1{a * (slide.uv[tri[1]].x - slide.uv[tri[0]].x),
                         (slide.uv[tri[1]].y - slide.uv[tri[0]].y) / a};
          const Vec2d u2{a * (slide.uv[tri[2]].x - slide.uv[tri[0]].x),
                         (slide.uv[tri[2]].y - slide.uv[tri[0]].y) / a};
          const MapJacobian J = mapJacobian(e1, e2, u1, u2);
          const double m = J.frobenius2() / std::abs(J.det());
          if (write) mAspect[t] = m;
          sum += m, c += 1;
        }
        return c ? sum / c : 0;
      };
      double lo = -1.5, hi = 1.5;
      const double g = 0.5 * (std::sqrt(5.0) - 1);
      for (int it = 0; it < 40; ++it) {
        const double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
        if (mipsAt(x1, false) < mipsAt(x2, false)) hi = x2; else lo = x1;
      }
      mipsAt(0.5 * (lo + hi), true);
    }
    std::printf("  rectangle part from the aspect (slide map with its best real aspect): %.4f "
                "(MIPS %.4f), the rest (corners, straight sides) %.4f\n",
                meanOf(mSlide) - meanOf(mAspect), meanOf(mAspect), meanOf(mAspect) - meanOf(mFree));

    // Area distortion (R10, R90 as the atlas: exp(pct(rho) - median(rho)), rho = ln(A_uv / A_3d)),
    // of the full map, of the patch densities alone (each triangle at its patch's m n / A_3d: the
    // sizes' share, fixed before param runs) and of the maps within their patches alone (rho
    // minus its patch's).
    {
      std::vector<double> rho, patchRho, within;
      double total3 = 0;
      std::vector<double> a3(full.triangles.size()), auv(full.triangles.size());
      for (size_t t = 0; t < full.triangles.size(); ++t) {
        const auto& tri = full.triangles[t];
        const Vec3d p0 = mesh.position(VertexId(full.vertexOf[tri[0]]));
        a3[t] = 0.5 * norm(cross(mesh.position(VertexId(full.vertexOf[tri[1]])) - p0,
                                 mesh.position(VertexId(full.vertexOf[tri[2]])) - p0));
        const Vec2d &q0 = full.uv[tri[0]], &q1 = full.uv[tri[1]], &q2 = full.uv[tri[2]];
        auv[t] = 0.5 * std::abs((q1.x - q0.x) * (q2.y - q0.y) - (q1.y - q0.y) * (q2.x - q0.x));
        total3 += a3[t];
      }
      for (const param::PatchMap& P : full.patches) {
        double p3 = 0;
        for (uint32_t t = P.firstTriangle; t < P.firstTriangle + P.triangleCount; ++t) p3 += a3[t];
        double puv = 0;
        for (uint32_t t = P.firstTriangle; t < P.firstTriangle + P.triangleCount; ++t) puv += auv[t];
        for (uint32_t t = P.firstTriangle; t < P.firstTriangle + P.triangleCount; ++t) {
          if (!(a3[t] > 1e-14 * total3) || !(auv[t] > 0) || !(p3 > 0) || !(puv > 0)) continue;
          rho.push_back(std::log(auv[t] / a3[t]));
          patchRho.push_back(std::log(puv / p3));
          within.push_back(rho.back() - patchRho.back());
        }
      }
      auto R = [](std::vector<double> v, double q) {
        std::sort(v.begin(), v.end());
        auto pct = [&](double x) {
          const double at = x / 100 * double(v.size() - 1);
          const size_t lo = size_t(at), hi = std::min(lo + 1, v.size() - 1);
          return v[lo] + (at - double(lo)) * (v[hi] - v[lo]);
        };
        return std::exp(pct(q) - pct(50));
      };
      std::printf("  R10 / R90: full %.3f / %.3f, patch densities alone (sizing) %.3f / %.3f, "
                  "within patches alone (param) %.3f / %.3f\n",
                  R(rho, 10), R(rho, 90), R(patchRho, 10), R(patchRho, 90), R(within, 10),
                  R(within, 90));
    }

    // Excess of the full map by patch size and by triangles on three side vertices.
    std::vector<uint8_t> onSide(full.uv.size(), 0);
    const layout::PatchLayout& L = layout.patches;
    for (uint32_t p = 0; p < L.patches.size(); ++p) {
      const param::PatchMap& P = full.patches[p];
      for (uint32_t l = L.patches[p].firstLoop; l < L.patches[p].firstLoop + L.patches[p].loopCount; ++l)
        for (uint32_t k = L.loops[l].first; k < L.loops[l].first + L.loops[l].count; ++k) {
          const HalfedgeId h(L.loopHalfedges[k]);
          const uint32_t v = mesh.tail(h).idx;
          for (uint32_t i = P.firstVertex; i < P.firstVertex + P.vertexCount; ++i)
            if (full.vertexOf[i] == v) onSide[i] = 1;
        }
    }
    const uint32_t bounds[] = {32, 128, 512, 2048, 1u << 30};
    double excess[5] = {}, count[5] = {}, total = 0, n = 0, sideExcess = 0, sideCount = 0;
    for (const param::PatchMap& P : full.patches) {
      int b = 0;
      while (P.triangleCount > bounds[b]) ++b;
      for (uint32_t t = P.firstTriangle; t < P.firstTriangle + P.triangleCount; ++t) {
        if (!std::isfinite(mFull[t])) continue;
        const auto& tri = full.triangles[t];
        excess[b] += mFull[t] - 2, count[b] += 1, total += mFull[t] - 2, n += 1;
        if (onSide[tri[0]] && onSide[tri[1]] && onSide[tri[2]])
          sideExcess += mFull[t] - 2, sideCount += 1;
      }
    }
    std::printf("  excess MIPS - 2 by patch triangles (share of triangles, share of excess):");
    const char* names[] = {"<=32", "<=128", "<=512", "<=2048", ">2048"};
    for (int b = 0; b < 5; ++b)
      std::printf(" %s %.2f/%.2f", names[b], count[b] / n, total > 0 ? excess[b] / total : 0);
    std::printf("\n  triangles of three side vertices: %.2f of triangles, %.2f of excess\n",
                sideCount / n, total > 0 ? sideExcess / total : 0);
  }
  return 0;
}

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {  // a mesh that does not read or map: a message, exit 1
    std::fprintf(stderr, "bench_param: %s\n", e.what());
    return 1;
  }
}
