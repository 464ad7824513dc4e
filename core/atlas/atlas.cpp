// Paper §4-5: sizing -> parametrization -> packing, texture coordinates and statistics
// (see atlas.h).
#include "rectatlas/core/atlas.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <tuple>
#include <utility>
#include <nlohmann/json.hpp>

#include "rectatlas/core/check.h"
#include "rectatlas/core/errors.h"
#include "rectatlas/core/mesh_measure.h"

namespace rectatlas::core {

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// numpy's default (linear) percentile of sorted values.
double percentile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return 0;
  const double pos = q / 100.0 * double(sorted.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (pos - double(lo)) * (sorted[hi] - sorted[lo]);
}

AtlasStatistics statistics(const LayoutResult& layout, const AtlasResult& A) {
  const HalfedgeMesh& mesh = layout.layoutMesh.mesh();
  AtlasStatistics S;
  S.flipped = A.maps.flipped;
  const size_t n = A.maps.triangles.size();
  S.triangles = static_cast<uint32_t>(n);
  const double W = A.width(), H = A.height();  // level 0 (scale-invariant but R_median)
  std::vector<double> a3(n), auv(n), mips(n, std::nan(""));
  double total3 = 0, totalUv = 0;
  for (size_t t = 0; t < n; ++t) {
    const auto& tri = A.maps.triangles[t];
    const Vec3d p0 = mesh.position(VertexId(A.maps.vertexOf[tri[0]]));
    const Vec3d e1 = mesh.position(VertexId(A.maps.vertexOf[tri[1]])) - p0;
    const Vec3d e2 = mesh.position(VertexId(A.maps.vertexOf[tri[2]])) - p0;
    const Vec2d q0{A.uv[tri[0]].x * W, A.uv[tri[0]].y * H};
    const Vec2d u1{A.uv[tri[1]].x * W - q0.x, A.uv[tri[1]].y * H - q0.y};
    const Vec2d u2{A.uv[tri[2]].x * W - q0.x, A.uv[tri[2]].y * H - q0.y};
    a3[t] = 0.5 * norm(cross(e1, e2));
    auv[t] = 0.5 * std::abs(u1.x * u2.y - u1.y * u2.x);
    total3 += a3[t];
    totalUv += auv[t];
    const MapJacobian J = mapJacobian(e1, e2, u1, u2);  // to texel space
    if (J.valid && auv[t] > 0) mips[t] = J.frobenius2() / std::abs(J.det());
  }
  std::vector<double> rho, ratio, mipsOk;
  for (size_t t = 0; t < n; ++t) {
    if (!(a3[t] > 1e-14 * std::max(total3, 1e-300))) continue;
    if (auv[t] > 0) rho.push_back(std::log(auv[t] / a3[t]));
    if (totalUv > 0) ratio.push_back((auv[t] / totalUv) / (a3[t] / total3));
    if (std::isfinite(mips[t]) && auv[t] > 1e-14 * std::max(totalUv, 1e-300))
      mipsOk.push_back(mips[t]);
  }
  std::sort(rho.begin(), rho.end());
  std::sort(ratio.begin(), ratio.end());
  const double median = percentile(rho, 50);
  S.rMedian = rho.empty() ? 0 : std::exp(median);
  S.r10 = rho.empty() ? 0 : std::exp(percentile(rho, 10) - median);
  S.r90 = rho.empty() ? 0 : std::exp(percentile(rho, 90) - median);
  S.rp10 = percentile(ratio, 10);
  S.rp90 = percentile(ratio, 90);
  if (!mipsOk.empty()) {
    double sum = 0;
    for (double m : mipsOk) sum += m;
    S.mipsMean = sum / double(mipsOk.size());
    std::sort(mipsOk.begin(), mipsOk.end());
    S.mipsP90 = percentile(mipsOk, 90);
  }

  // Cuts: interior arcs; invisible where the arc constraint across them was kept.
  const layout::PatchLayout& L = layout.patches;
  const std::vector<double> arcLength = sizing::arcLengths(layout);
  std::vector<uint8_t> kept(L.arcs.size(), 0);
  for (size_t i = 0; i < A.problem.arcConstraints.size(); ++i) {
    const sizing::ArcConstraint& c = A.problem.arcConstraints[i];
    if (c.arc < kept.size() && A.sizes.drop[i] == sizing::ArcDrop::Kept) {
      kept[c.arc] = 1;
      if (c.multiplier == 2) ++S.x2Cuts, S.x2CutLength += arcLength[c.arc];
    }
    S.seamArcs += A.sizes.drop[i] == sizing::ArcDrop::Seam;
  }
  for (size_t a = 0; a < L.arcs.size(); ++a) {
    const layout::Arc& arc = L.arcs[a];
    if (arc.count == 0) continue;
    const HalfedgeId h(L.arcHalfedges[arc.first]);
    if (mesh.isBoundary(HalfedgeMesh::edge(h))) continue;
    S.cutLength += arcLength[a];
    if (!kept[a]) S.visibleCutLength += arcLength[a];
  }
  S.visibleCutRatio = S.cutLength > 0 ? S.visibleCutLength / S.cutLength : 0;
  return S;
}

// Texels claimed by two placed rectangles (summed over pairs; 0 for a valid packing). O(n^2).
// Level-0 texels: the boxes are the level-0 rectangles.
uint64_t overlapTexels(const AtlasResult& A) {
  struct Box { int64_t x0, y0, x1, y1; };
  std::vector<Box> boxes;
  for (uint32_t i = 0; i < A.patchCount(); ++i) {
    const AtlasRect r = A.patchRect0(i);
    boxes.push_back({r.x, r.y, int64_t(r.x) + r.w, int64_t(r.y) + r.h});
  }
  std::sort(boxes.begin(), boxes.end(), [](const Box& a, const Box& b) { return a.x0 < b.x0; });
  uint64_t overlap = 0;
  for (size_t i = 0; i < boxes.size(); ++i)
    for (size_t k = i + 1; k < boxes.size() && boxes[k].x0 < boxes[i].x1; ++k) {
      const int64_t w = std::min(boxes[i].x1, boxes[k].x1) - boxes[k].x0;
      const int64_t h = std::min(boxes[i].y1, boxes[k].y1) - std::max(boxes[i].y0, boxes[k].y0);
      if (w > 0 && h > 0) overlap += uint64_t(w * h);
    }
  return overlap;
}

}  // namespace

const char* toString(AtlasFillMode mode) {
  switch (mode) {
    case AtlasFillMode::Scale: return "scale";
    case AtlasFillMode::Budget: return "budget";
    case AtlasFillMode::Fixed: return "fixed";
  }
  return "?";
}

namespace {

// One solve at a texel scale: sizes (§4), maps (§5), the patch rectangles at level l.
struct Round {
  double texelsPerUnit = 0;  // level 0; 0: from targets.texels
  sizing::SizingProblem problem;
  sizing::TargetReport targetReport;
  sizing::SizingResult sizes;
  param::RectangleMaps maps;
  std::vector<pack::RectSize> rects;
  uint64_t rectTexels = 0;
  uint32_t seamPatches = 0;
  double maxPatchEnergy = 0;
  double probeSeconds = 0;  // its seam rounds' probes
  uint32_t seamRounds = 0;  // sizing solves
  double sizingSeconds = 0;  // their seconds
  uint32_t probeCachedPatches = 0;  // patches its probes copied from the map cache
};

// The §5 energy of every patch (SeamOptions): area-weighted mean symmetric Dirichlet energy at
// the patch's own mean density; +infinity with a flipped or degenerate triangle; 0 for patches
// that are not rectangles.
std::vector<double> patchEnergies(const LayoutResult& layout, const param::RectangleMaps& maps) {
  std::vector<double> energy(maps.patches.size(), 0.0);
  for (uint32_t p = 0; p < maps.patches.size(); ++p)
    energy[p] = param::patchEnergy(layout.layoutMesh.mesh(), maps, p);
  return energy;
}

// The longest side (3D length) of rectangular patch p.
uint32_t longestSide(const LayoutResult& layout, uint32_t p, const std::vector<double>& arcLength) {
  const layout::PatchLayout& L = layout.patches;
  const layout::Patch& patch = L.patches[p];
  uint32_t best = 0;
  double bestLength = -1;
  for (uint32_t s = 0; s < patch.sideCount; ++s) {
    const layout::PatchSide& side = L.sides[patch.firstSide + s];
    double len = 0;
    for (uint32_t i = 0; i < side.arcCount; ++i) len += arcLength[L.sideArcs[side.firstArc + i] / 2];
    if (len > bestLength) best = s, bestLength = len;
  }
  return best;
}

Round solveRound(const LayoutResult& layout, const std::vector<sizing::X2Cut>& x2Cuts,
                 const AtlasOptions& options, double texelsPerUnit, double texels,
                 sizing::SizingCache& cache, param::MapCache& mapCache) {
  Round R;
  sizing::TargetOptions targets = options.targets;
  targets.texelsPerUnit = texelsPerUnit;
  if (texelsPerUnit == 0) targets.texels = texels;
  const layout::PatchLayout& L = layout.patches;
  std::vector<uint8_t> forced(L.arcs.size(), 0);  // arcs made visible by the §5 threshold
  std::vector<double> arcLength;
  for (uint32_t seamRound = 0;; ++seamRound) {
    R.problem = sizing::buildSizingProblem(layout, targets, &R.targetReport, &x2Cuts);
    for (sizing::ArcConstraint& c : R.problem.arcConstraints)
      c.forcedVisible = c.arc < forced.size() && forced[c.arc];
    R.texelsPerUnit = R.targetReport.texelsPerUnit;
    // The ratio selection and reweighting only up to SizeOptions::selectionMaxMipLevel.
    R.sizes = sizing::solveIntegerSizes(R.problem, options.sizes.atMipLevel(targets.mipLevel), &cache);
    ++R.seamRounds;
    R.sizingSeconds += R.sizes.seconds;
    param::RectangleMapOptions po = options.param;
    po.texelsPerUnit = R.texelsPerUnit / std::ldexp(1.0, int(options.targets.mipLevel));
    // A probe (sizes and §5 energies); the chosen round gets the full map (computeAtlas).
    po.probe = true;
    po.probeEnergy = options.seams.threshold > 0 ? options.seams.threshold : HUGE_VAL;
    R.maps = param::mapPatches(layout, R.sizes, po, &R.problem, &mapCache);
    R.probeSeconds += R.maps.seconds;
    R.probeCachedPatches += R.maps.cachedPatches;
    if (!(options.seams.threshold > 0)) break;
    const std::vector<double> energy = patchEnergies(layout, R.maps);
    R.seamPatches = 0;
    R.maxPatchEnergy = 0;
    for (double e : energy)
      if (std::isfinite(e)) R.maxPatchEnergy = std::max(R.maxPatchEnergy, e);
    if (arcLength.empty()) arcLength = sizing::arcLengths(layout);
    // Arcs with a kept constraint, so that only sides that are still invisible are cut.
    std::vector<uint8_t> kept(L.arcs.size(), 0);
    for (size_t c = 0; c < R.problem.arcConstraints.size(); ++c)
      if (R.sizes.drop[c] == sizing::ArcDrop::Kept && R.problem.arcConstraints[c].arc < kept.size())
        kept[R.problem.arcConstraints[c].arc] = 1;
    bool more = false;
    for (uint32_t p = 0; p < energy.size(); ++p) {
      if (!(energy[p] > options.seams.threshold)) continue;
      ++R.seamPatches;
      const layout::Patch& patch = L.patches[p];
      if (!patch.rectangular()) continue;
      const layout::PatchSide& side = L.sides[patch.firstSide + longestSide(layout, p, arcLength)];
      for (uint32_t i = 0; i < side.arcCount; ++i) {
        const uint32_t arc = L.sideArcs[side.firstArc + i] / 2;
        if (kept[arc] && !forced[arc]) forced[arc] = 1, more = true;
      }
    }
    if (!more || seamRound >= options.seams.rounds) break;
  }
  R.rects.reserve(R.maps.patches.size());
  for (const param::PatchMap& P : R.maps.patches) {
    R.rects.push_back({uint32_t(P.m) + 1, uint32_t(P.n) + 1});
    R.rectTexels += uint64_t(P.m + 1) * uint64_t(P.n + 1);
  }
  return R;
}

// The largest level-0 atlas of the packing options' shape with at most `texels` texels whose
// sides are multiples of 2^l (budget mode).
std::pair<uint32_t, uint32_t> budgetAtlas(double texels, const pack::PackOptions& o, uint32_t l) {
  const uint32_t unit = 1u << l, maxSide = std::max(o.maxSize, unit);
  if (!o.powerOfTwo) {
    uint32_t side = uint32_t(std::floor(std::sqrt(std::max(texels, 1.0))));
    side = std::clamp(side / unit * unit, unit, maxSide / unit * unit);
    return {side, side};
  }
  std::pair<uint32_t, uint32_t> best{unit, unit};
  uint64_t bestArea = 0;
  for (uint32_t w = unit; w <= maxSide && w != 0; w *= 2)
    for (uint32_t h = unit; h <= maxSide && h != 0; h *= 2) {
      if (std::max(w, h) > uint64_t(o.maxAspect) * std::min(w, h)) continue;
      const uint64_t area = uint64_t(w) * h;
      if (double(area) > texels) continue;
      if (area > bestArea || (area == bestArea && w > best.first)) best = {w, h}, bestArea = area;
    }
  return best;
}

// Lower bounds of the patch rectangles (level l): every half-arc at least 1 texel, so a
// rectangular patch is at least (max(arcs of sides 0, 2) + 1) x (max(arcs of sides 1, 3) + 1);
// any other patch 2 x 2 (a bounding square of side >= 1).
std::vector<pack::RectSize> minimumRects(const LayoutResult& layout) {
  const layout::PatchLayout& L = layout.patches;
  std::vector<pack::RectSize> rects;
  for (const layout::Patch& P : L.patches) {
    if (!P.rectangular() || P.sideCount != 4) {
      rects.push_back({2, 2});
      continue;
    }
    uint32_t c[4];
    for (int k = 0; k < 4; ++k) c[k] = L.sides[P.firstSide + k].arcCount;
    rects.push_back({std::max(c[0], c[2]) + 1, std::max(c[1], c[3]) + 1});
  }
  return rects;
}

// The factor r on the scale that brings the rectangles (m r + 1) x (n r + 1) to `goal` texels in
// total and their longest / shortest sides within the atlas' longest / shortest sides.
double fillFactor(const std::vector<pack::RectSize>& rects, double goal, uint32_t W, uint32_t H) {
  double a = 0, b = 0, c = 0, longest = 0, shortest = 0;
  for (const pack::RectSize& r : rects) {
    const double m = double(r.w) - 1, n = double(r.h) - 1;
    a += m * n, b += m + n, c += 1;
    longest = std::max(longest, std::max(m, n));
    shortest = std::max(shortest, std::min(m, n));
  }
  double factor = 0.5;
  if (goal > c) {
    if (a > 0)
      factor = (-b + std::sqrt(b * b + 4 * a * (goal - c))) / (2 * a);
    else if (b > 0)
      factor = (goal - c) / b;
    else
      factor = 2;
  }
  const double binLong = std::max(W, H), binShort = std::min(W, H);
  if (longest > 0) factor = std::min(factor, (binLong - 1) / longest);
  if (shortest > 0) factor = std::min(factor, (binShort - 1) / shortest);
  return std::clamp(factor, 0.05, 20.0);
}

}  // namespace

AtlasResult computeAtlas(const LayoutResult& input, const AtlasOptions& options) {
  const auto t0 = Clock::now();
  AtlasResult A;
  {
    sizing::SplitResult split = sizing::splitPatches(input, options.split);  // §4.5
    A.splitLayout = std::move(split.layout);
    A.x2Cuts = std::move(split.x2Cuts);
    A.split = split.report;
  }
  const LayoutResult& layout = A.layoutOf(input);
  A.mipLevel = options.targets.mipLevel;
  if (A.mipLevel > 16)
    throw InvalidInput("MIP level must be at most 16, got " + std::to_string(A.mipLevel));
  const uint32_t l = A.mipLevel, unit = 1u << l;
  const AtlasFillOptions& F = options.fill;
  pack::PackOptions packOptions = options.packing;  // maxSize is a level-0 side
  packOptions.maxSize = std::max<uint32_t>(1, options.packing.maxSize >> l);
  if (options.packing.maxSize > 32768)
    throw InvalidInput("maximum atlas side " + std::to_string(options.packing.maxSize) +
                       " is above 32768 texels (--max-size)");
  if (options.packing.maxSize < unit)
    throw InvalidInput("maximum atlas side " + std::to_string(options.packing.maxSize) +
                       " is below 2^l = " + std::to_string(unit) + " for MIP level " +
                       std::to_string(l));

  AtlasFillReport& report = A.fill;
  if (F.width > 0 || F.height > 0) {
    const std::string size = std::to_string(F.width) + " x " + std::to_string(F.height);
    if (F.width == 0 || F.height == 0) throw InvalidInput("atlas size " + size + ": a side is 0");
    if (std::max(F.width, F.height) > options.packing.maxSize)
      throw InvalidInput("atlas size " + size + ": a side exceeds the maximum atlas side " +
                         std::to_string(options.packing.maxSize) + " (--max-size)");
    if (F.width % unit || F.height % unit)
      throw InvalidInput("atlas size " + size + ": sides must be multiples of 2^l = " +
                         std::to_string(unit) + " for MIP level " + std::to_string(l));
    if (options.targets.texelsPerUnit > 0)
      throw InvalidInput("a fixed atlas size and a texel scale (texels per unit) exclude each other");
    report.mode = AtlasFillMode::Fixed;
    report.targetWidth = F.width, report.targetHeight = F.height;
  } else if (options.targets.texelsPerUnit > 0) {
    report.mode = AtlasFillMode::Scale;
  } else {
    report.mode = AtlasFillMode::Budget;
    if (!(options.targets.texels >= 1 && std::isfinite(options.targets.texels)))
      throw InvalidInput("texel count must be finite and >= 1, got " +
                         std::to_string(options.targets.texels));
    std::tie(report.targetWidth, report.targetHeight) =
        budgetAtlas(options.targets.texels, options.packing, l);
  }

  // The seam rounds change only the components their new visible arcs touch; the feasibility
  // relaxations do not depend on the scale, so the fill rounds share them.
  sizing::SizingCache cache;
  // Patches whose sides did not change are not mapped again (param::MapCache).
  param::MapCache mapCache;
  uint32_t probeCached = 0;
  Round chosen;
  double packSeconds = 0, probeSeconds = 0;
  auto timedPack = [&](auto&& pack) {
    const auto tp = Clock::now();
    pack::PackResult result = pack();
    packSeconds += secondsSince(tp);
    return result;
  };
  if (report.mode == AtlasFillMode::Scale) {
    chosen = solveRound(layout, A.x2Cuts, options, options.targets.texelsPerUnit, 0, cache,
                        mapCache);
    probeSeconds = chosen.probeSeconds;
    probeCached = chosen.probeCachedPatches;
    report.rounds = 1;
    report.sizingSeconds = chosen.sizingSeconds;
    A.packing = timedPack([&] { return pack::packAuto(chosen.rects, packOptions); });
  } else {
    const uint32_t W = report.targetWidth >> l, H = report.targetHeight >> l;  // level l
    const double binTexels = double(W) * H;
    const bool minimumFits = pack::packInto(minimumRects(layout), W, H, packOptions).packed;
    // No larger atlas to fall back to: a fixed one, or a budget atlas already at maxSize.
    const bool strict = report.mode == AtlasFillMode::Fixed ||
                        budgetAtlas(HUGE_VAL, options.packing, l) ==
                            std::make_pair(report.targetWidth, report.targetHeight);
    if (strict && !minimumFits)
      throw SolverError("atlas " + std::to_string(report.targetWidth) + " x " +
                        std::to_string(report.targetHeight) + " at MIP level 0 (the largest " +
                        (report.mode == AtlasFillMode::Fixed ? "given" : "within --max-size") +
                        "): the " + std::to_string(layout.patches.patches.size()) +
                        " patches do not fit even at their minimum sizes (every half-arc 1 texel)");
    // Scales and coverages (patch texels / atlas texels) of the best fitting round and of the
    // smallest failing one bracket the next round's goal.
    double lo = 0, hi = HUGE_VAL, coverLo = 0, coverHi = HUGE_VAL;
    uint32_t failures = 0;
    bool haveBest = false;
    pack::PackResult bestPacking;
    Round last;
    double scale = 0;  // first round: sqrt(fillTarget W H / area)
    // Too small a budget for the patch count: one round, then the fallback.
    const uint32_t rounds = !minimumFits ? 1 : std::max<uint32_t>(1, F.maxRounds) * (strict ? 2 : 1);
    const double binTexels0 = double(report.targetWidth) * report.targetHeight;
    for (uint32_t round = 0; round < rounds; ++round) {
      Round R = solveRound(layout, A.x2Cuts, options, scale, F.fillTarget * binTexels0, cache,
                           mapCache);
      probeSeconds += R.probeSeconds;
      probeCached += R.probeCachedPatches;
      ++report.rounds;
      scale = R.texelsPerUnit;
      pack::PackResult packing = timedPack([&] { return pack::packInto(R.rects, W, H, packOptions); });
      report.history.push_back({scale, R.rectTexels, packing.packed, R.seamRounds, R.sizingSeconds});
      report.sizingSeconds += R.sizingSeconds;
      const double cover = double(R.rectTexels) / binTexels;
      if (packing.packed) {
        if (scale > lo) lo = scale, coverLo = cover;
      } else {
        ++failures;
        if (scale < hi) hi = scale, coverHi = cover;
      }
      // The goal: fillTarget until a round fails; below the failing coverage until one fits;
      // then halfway between the two.
      double goal = F.fillTarget;
      if (coverHi < HUGE_VAL)
        goal = lo > 0 ? 0.5 * (coverLo + coverHi) : std::min(F.fillTarget, 0.96 * coverHi);
      if (!haveBest && strict && round + 1 >= F.maxRounds) goal = 0.5 * cover;  // shrink harder
      double next = scale * fillFactor(R.rects, goal * binTexels, W, H);
      bool stop = false;
      if (packing.packed) {
        stop = cover >= F.goodEnough || coverHi - coverLo < 0.02;
        // The model cannot grow it (a side of the atlas, not its area, is the limit): bisect
        // towards the smallest failing scale, where integer rounding may still leave room.
        if (next <= scale * 1.001) {
          if (hi == HUGE_VAL) stop = true;
          next = std::sqrt(lo * hi);
        }
        if (!haveBest || R.rectTexels > chosen.rectTexels)
          chosen = std::move(R), bestPacking = std::move(packing), haveBest = true;
      } else {
        last = std::move(R);
      }
      if (!(next > lo && next < hi)) next = lo > 0 ? std::sqrt(lo * hi) : 0.9 * hi;
      // Nothing fits yet: shrink by 3% at least, doubling with every further failure (integer
      // sizes move in steps: a small change of scale may give the same rectangles).
      if (lo == 0) next = std::min(next, hi * std::max(0.5, 1 - 0.03 * std::ldexp(1.0, int(failures) - 1)));
      if (stop || (lo > 0 && hi / lo < 1.002) || (haveBest && round + 1 >= F.maxRounds)) break;
      scale = next;
    }
    if (haveBest) {
      A.packing = std::move(bestPacking);
    } else if (strict) {
      throw SolverError("atlas " + std::to_string(report.targetWidth) + " x " +
                        std::to_string(report.targetHeight) + " at MIP level 0: the " +
                        std::to_string(last.rects.size()) + " patch rectangles did not fit after " +
                        std::to_string(report.rounds) + " rounds of smaller texel scales (last " +
                        std::to_string(last.texelsPerUnit) + " texels per unit)");
    } else {
      chosen = std::move(last);
      report.fallback = true;
      A.packing = timedPack([&] { return pack::packAuto(chosen.rects, packOptions); });
    }
  }
  A.packSeconds = packSeconds;
  if (!A.packing.packed)
    throw SolverError("packing: " + std::to_string(chosen.rects.size()) +
                      " patch rectangles do not fit in " + std::to_string(options.packing.maxSize) +
                      " x " + std::to_string(options.packing.maxSize) + " texels at MIP level 0");
  {
    // The rounds probed the maps (RectangleMapOptions::probe); the chosen sizes are mapped once,
    // in full, into the same rectangles.
    param::RectangleMapOptions po = options.param;
    po.texelsPerUnit = chosen.texelsPerUnit / std::ldexp(1.0, int(l));
    chosen.maps = param::mapPatches(layout, chosen.sizes, po, &chosen.problem, &mapCache);
    for (size_t p = 0; p < chosen.rects.size(); ++p)
      RA_CHECK(chosen.rects[p].w == uint32_t(chosen.maps.patches[p].m) + 1 &&
               chosen.rects[p].h == uint32_t(chosen.maps.patches[p].n) + 1);
    chosen.maps.probeSeconds = probeSeconds;
    chosen.maps.probeCachedPatches = probeCached;
    if (options.seams.threshold > 0) {
      chosen.seamPatches = 0, chosen.maxPatchEnergy = 0;
      for (double e : patchEnergies(layout, chosen.maps)) {
        chosen.seamPatches += e > options.seams.threshold;
        if (std::isfinite(e)) chosen.maxPatchEnergy = std::max(chosen.maxPatchEnergy, e);
      }
    }
  }
  A.problem = std::move(chosen.problem);
  A.targetReport = chosen.targetReport;
  A.sizes = std::move(chosen.sizes);
  A.maps = std::move(chosen.maps);
  A.rects = std::move(chosen.rects);
  report.seconds = secondsSince(t0);

  const double W = A.packing.width, H = A.packing.height;
  A.uv.resize(A.maps.uv.size());
  for (size_t p = 0; p < A.maps.patches.size(); ++p) {
    const param::PatchMap& P = A.maps.patches[p];
    const pack::Placement& at = A.packing.placements[p];
    for (uint32_t i = P.firstVertex; i < P.firstVertex + P.vertexCount; ++i) {
      const Vec2d st = A.maps.uv[i];
      const Vec2d q = at.rotated ? Vec2d{P.n - st.y, st.x} : st;
      A.uv[i] = {(at.x + 0.5 + q.x) / W, (at.y + 0.5 + q.y) / H};
    }
  }
  A.stats = statistics(layout, A);
  A.stats.seamPatches = chosen.seamPatches;
  A.stats.maxPatchEnergy = chosen.maxPatchEnergy;
  A.seconds = secondsSince(t0);
  return A;
}

AtlasRect AtlasResult::patchRect(uint32_t p) const {
  RA_CHECK(p < rects.size() && p < packing.placements.size());
  const pack::Placement& at = packing.placements[p];
  return {at.x, at.y, at.rotated ? rects[p].h : rects[p].w, at.rotated ? rects[p].w : rects[p].h,
          at.rotated};
}

AtlasRect AtlasResult::patchRect0(uint32_t p) const {
  AtlasRect r = patchRect(p);
  r.x <<= mipLevel, r.y <<= mipLevel, r.w <<= mipLevel, r.h <<= mipLevel;
  return r;
}

std::string AtlasResult::validate() const {
  if (std::string e = sizing::validate(problem, sizes); !e.empty()) return "sizing: " + e;
  for (const sizing::X2Cut& cut : x2Cuts) {
    bool carried = false;
    for (const sizing::ArcConstraint& c : problem.arcConstraints)
      carried |= c.arc == cut.arc && c.multiplier == 2;
    if (!carried) return "x2 cut on arc " + std::to_string(cut.arc) + " has no multiplier-2 constraint";
  }
  for (size_t p = 0; p < maps.patches.size(); ++p) {
    const param::PatchMap& P = maps.patches[p];
    if (P.kind != param::PatchMapKind::NonEmbeddable && P.flipped)
      return "patch " + std::to_string(p) + ": " + std::to_string(P.flipped) + " flipped triangles";
  }
  if (std::string e = pack::validate(rects, packing); !e.empty()) return "packing: " + e;
  const double W = packing.width, H = packing.height;
  for (size_t p = 0; p < maps.patches.size(); ++p) {
    const param::PatchMap& P = maps.patches[p];
    const pack::Placement& at = packing.placements[p];
    const double w = at.rotated ? rects[p].h : rects[p].w, h = at.rotated ? rects[p].w : rects[p].h;
    for (uint32_t i = P.firstVertex; i < P.firstVertex + P.vertexCount; ++i) {
      const double x = uv[i].x * W - at.x - 0.5, y = uv[i].y * H - at.y - 0.5;
      const double eps = 1e-6;
      if (!(x >= -eps && x <= w - 1 + eps && y >= -eps && y <= h - 1 + eps))
        return "patch " + std::to_string(p) + ": a texture coordinate leaves its rectangle";
    }
  }
  return "";
}

nlohmann::json atlasReportJson(const AtlasResult& A) {
  nlohmann::json j;
  const AtlasStatistics& S = A.stats;
  const std::string problem = A.validate();
  j["atlas_valid"] = problem.empty();
  if (!problem.empty()) j["atlas_problem"] = problem;
  j["flipped"] = S.flipped;
  j["overlap_texels"] = overlapTexels(A);
  j["triangles"] = S.triangles;
  nlohmann::json history = nlohmann::json::array();
  for (const AtlasFillRound& r : A.fill.history)
    history.push_back({{"texels_per_unit", r.texelsPerUnit},
                       {"patch_texels", r.patchTexels},
                       {"packed", r.packed},
                       {"seam_rounds", r.seamRounds},
                       {"sizing_seconds", r.sizingSeconds}});
  j["atlas"] = {{"width", A.width()},
                {"height", A.height()},
                {"mip_level", A.mipLevel},
                {"level_width", A.levelWidth()},
                {"level_height", A.levelHeight()},
                {"utilization", A.packing.utilization()},
                {"packing_utilization", A.packing.packingUtilization()},
                {"pack_variant", A.packing.variant},
                {"texels_per_unit", A.targetReport.texelsPerUnit},
                {"fill", {{"mode", toString(A.fill.mode)},
                          {"rounds", A.fill.rounds},
                          {"target_width", A.fill.targetWidth},
                          {"target_height", A.fill.targetHeight},
                          {"fallback", A.fill.fallback},
                          {"seconds", A.fill.seconds},
                          {"history", history}}}};
  j["R10"] = S.r10;
  j["R90"] = S.r90;
  j["R_median"] = S.rMedian;
  j["r_p10"] = S.rp10;
  j["r_p90"] = S.rp90;
  j["mips_mean"] = S.mipsMean;
  j["mips_p90"] = S.mipsP90;
  j["visible_cut_ratio"] = S.visibleCutRatio;
  j["splits"] = A.split.splits;
  j["x2_cuts"] = S.x2Cuts;
  j["x2_cut_length"] = S.x2CutLength;
  j["split"] = {{"candidates", A.split.candidates},
                {"cuts", A.split.cuts},
                {"untraced", A.split.untraced},
                {"rejected", A.split.rejected},
                {"energy_before", A.split.energyBefore},
                {"energy_after", A.split.energyAfter},
                {"atlas_patches", A.patchCount()},
                {"seconds", A.split.seconds}};
  j["seams"] = {{"patches", S.seamPatches},
                {"arcs", S.seamArcs},
                {"max_energy", S.maxPatchEnergy}};
  j["cut_length"] = S.cutLength;
  j["visible_cut_length"] = S.visibleCutLength;
  j["param"] = {{"bounding_square", A.maps.boundingSquare},
                {"non_embeddable", A.maps.nonEmbeddable},
                {"collapsed_triangles", A.maps.collapsedTriangles},
                {"diagonals_swapped", A.maps.diagonalsSwapped},
                {"fold_diagonals_swapped", A.maps.foldDiagonalsSwapped},
                {"lifted_side_vertices", A.maps.liftedSideVertices},
                {"diagonals_by_mips", A.maps.diagonalsByMips},
                {"free_boundary_patches", A.maps.freeBoundaryPatches},
                {"free_boundary_reverted", A.maps.freeBoundaryReverted},
                {"distortion_skipped", A.maps.distortionSkipped},
                {"distortion_unconverged", A.maps.distortionUnconverged},
                {"distortion_iterations", A.maps.distortionIterations},
                {"slide_fallback_arcs", A.maps.slideFallbackArcs},
                {"first_pass_flipped", A.maps.firstPassFlipped},
                {"probe_seconds", A.maps.probeSeconds},
                {"cached_patches", A.maps.cachedPatches},
                {"cached_starts", A.maps.cachedStarts},
                {"probe_cached_patches", A.maps.probeCachedPatches},
                {"reused_first_pass", A.maps.reusedFirstPass},
                {"slide_reverted_patches", A.maps.slideRevertedPatches},
                {"pinned_side_vertices", A.maps.pinnedSideVertices},
                {"untraced_patches", A.targetReport.untracedPatches}};
  j["solver"] = {{"status", sizing::toString(A.sizes.status)},
                 {"relaxed_arcs", A.sizes.relaxedArcs()},
                 {"relaxed_infeasible", A.sizes.relaxedInfeasible},
                 {"relaxed_ratio", A.sizes.relaxedRatio},
                 {"relaxed_fallback", A.sizes.relaxedFallback},
                 {"relaxed_seam", A.sizes.relaxedSeam},
                 {"x2_fallback", A.sizes.x2Fallback},
                 {"windowed_components", A.sizes.windowedComponents},
                 {"fallback_components", A.sizes.fallbackComponents},
                 {"relaxed_parity", A.sizes.relaxedParity},
                 {"relaxed_selected", A.sizes.relaxedSelected},
                 {"selection_failed", A.sizes.selectionFailed},
                 {"ratio_selection", A.sizes.selectionBound},
                 {"reweight_rounds", A.sizes.reweightRounds},
                 {"patch_bound", A.sizes.patchBound},
                 {"bound_rounds", A.sizes.boundRounds},
                 {"bounded_patches", A.sizes.boundedPatches},
                 {"relaxed_bound", A.sizes.relaxedBound},
                 {"patch_bound_relaxed", A.sizes.patchBoundRelaxed},
                 {"patch_bound_skipped", A.sizes.patchBoundSkipped},
                 {"patch_bound_violations", A.sizes.patchBoundViolations},
                 {"selection_patches_left_out", A.sizes.selectionPatchesLeftOut},
                 {"selection_patch_rows_dropped", A.sizes.selectionPatchRowsDropped},
                 {"time_limited_components", A.sizes.timeLimitedComponents},
                 {"repaired_components", A.sizes.repairedComponents},
                 {"repair_gap", A.sizes.repairGap},
                 {"cached_components", A.sizes.cachedComponents},
                 {"reused_components", A.sizes.reusedComponents},
                 {"seconds", A.sizes.seconds}};
  j["atlas_seconds"] = {{"sizing", A.sizes.seconds},
                        {"sizing_all_rounds", A.fill.sizingSeconds},
                        {"param", A.maps.seconds},
                        {"pack", A.packSeconds},
                        {"total", A.seconds}};
  return j;
}

const char* toString(CutType type) {
  switch (type) {
    case CutType::Visible: return "visible";
    case CutType::Invisible: return "invisible";
    case CutType::X2: return "x2";
  }
  return "?";
}

std::vector<AtlasCut> atlasCuts(const LayoutResult& input, const AtlasResult& A) {
  const LayoutResult& layout = A.layoutOf(input);
  const HalfedgeMesh& mesh = layout.layoutMesh.mesh();
  const layout::PatchLayout& L = layout.patches;
  const std::vector<double> arcLength = sizing::arcLengths(layout);
  std::vector<int32_t> keptMultiplier(L.arcs.size(), 0);
  for (size_t i = 0; i < A.problem.arcConstraints.size(); ++i) {
    const sizing::ArcConstraint& c = A.problem.arcConstraints[i];
    if (c.arc < L.arcs.size() && A.sizes.drop[i] == sizing::ArcDrop::Kept)
      keptMultiplier[c.arc] = int32_t(c.multiplier);
  }
  std::vector<AtlasCut> cuts;
  std::vector<int32_t> cutOf(L.arcs.size(), -1);
  for (uint32_t a = 0; a < L.arcs.size(); ++a) {
    const layout::Arc& arc = L.arcs[a];
    if (arc.count == 0 || mesh.isBoundary(HalfedgeMesh::edge(HalfedgeId(L.arcHalfedges[arc.first]))))
      continue;
    AtlasCut cut;
    cut.arc = a;
    cut.length = arcLength[a];
    cut.type = keptMultiplier[a] == 2   ? CutType::X2
               : keptMultiplier[a] == 1 ? CutType::Invisible
                                        : CutType::Visible;
    cutOf[a] = int32_t(cuts.size());
    cuts.push_back(cut);
  }
  const double S = A.levelScale();
  for (uint32_t p = 0; p < L.patches.size() && p < A.maps.patches.size(); ++p) {
    const layout::Patch& patch = L.patches[p];
    const param::PatchMap& P = A.maps.patches[p];
    if (P.kind != param::PatchMapKind::Rectangle || patch.sideCount != 4) continue;
    const pack::Placement& at = A.packing.placements[p];
    const double cs[4] = {0, double(P.m), double(P.m), 0}, ct[4] = {0, 0, double(P.n), double(P.n)};
    const double ds[4] = {1, 0, -1, 0}, dt[4] = {0, 1, 0, -1};
    auto toTexel = [&](double s0, double t0) {
      const double s1 = at.rotated ? double(P.n) - t0 : s0, t1 = at.rotated ? s0 : t0;
      return Vec2d{S * (at.x + 0.5 + s1) - 0.5, S * (at.y + 0.5 + t1) - 0.5};
    };
    for (uint32_t s = 0; s < 4; ++s) {
      const layout::PatchSide& side = L.sides[patch.firstSide + s];
      double offset = 0;
      for (uint32_t i = side.firstArc; i < side.firstArc + side.arcCount; ++i) {
        const double len = A.sizes.length[i];
        const int32_t c = cutOf[L.sideArcs[i] / 2];
        if (c >= 0)
          cuts[size_t(c)].segments.push_back(
              {p, toTexel(cs[s] + ds[s] * offset, ct[s] + dt[s] * offset),
               toTexel(cs[s] + ds[s] * (offset + len), ct[s] + dt[s] * (offset + len))});
        offset += len;
      }
    }
  }
  return cuts;
}

nlohmann::json atlasLayoutJson(const LayoutResult& input, const AtlasResult& A) {
  const LayoutResult& layout = A.layoutOf(input);
  const layout::PatchLayout& L = layout.patches;
  nlohmann::json patches = nlohmann::json::array();
  for (uint32_t p = 0; p < A.patchCount(); ++p) {
    const AtlasRect r = A.patchRect0(p);
    const param::PatchMap& P = A.maps.patches[p];
    std::vector<uint32_t> faces(L.faces.begin() + L.patches[p].firstFace,
                                L.faces.begin() + L.patches[p].firstFace + L.patches[p].faceCount);
    patches.push_back({{"rect", {r.x, r.y, r.w, r.h}},
                       {"size", {P.m, P.n}},
                       {"kind", param::toString(P.kind)},
                       {"rotated", r.rotated},
                       {"faces", faces}});
  }
  nlohmann::json cuts = nlohmann::json::array();
  uint32_t counts[3] = {0, 0, 0};
  for (const AtlasCut& c : atlasCuts(input, A)) {
    ++counts[size_t(c.type)];
    nlohmann::json segments = nlohmann::json::array();
    for (const AtlasCutSegment& s : c.segments)
      segments.push_back({{"patch", s.patch}, {"from", {s.from.x, s.from.y}}, {"to", {s.to.x, s.to.y}}});
    cuts.push_back({{"type", toString(c.type)}, {"length", c.length}, {"arc", c.arc},
                    {"segments", segments}});
  }
  return {{"width", A.width()},
          {"height", A.height()},
          {"mip_level", A.mipLevel},
          {"patches", patches},
          {"cuts", cuts},
          {"cut_counts", {{"visible", counts[0]}, {"invisible", counts[1]}, {"x2", counts[2]}}}};
}

}  // namespace rectatlas::core
