// Paper §4-5: sizing -> parametrization -> packing, texture coordinates and statistics
// (see atlas.h).
#include "rectatlas/core/atlas.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>

#include "rectatlas/core/check.h"
#include "rectatlas/core/errors.h"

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
    const double nn = norm(cross(e1, e2));
    a3[t] = 0.5 * nn;
    const double signedUv = 0.5 * (u1.x * u2.y - u1.y * u2.x);
    auv[t] = std::abs(signedUv);
    total3 += a3[t];
    totalUv += auv[t];
    // Jacobian from the triangle's local frame (e1 along x) to texel space.
    const double l1 = norm(e1);
    if (l1 > 0 && nn > 0 && auv[t] > 0) {
      const double qx = dot(e2, e1) / l1, qy = nn / l1;
      const double j00 = u1.x / l1, j10 = u1.y / l1;
      const double j01 = (-u1.x * qx / l1 + u2.x) / qy, j11 = (-u1.y * qx / l1 + u2.y) / qy;
      const double det = j00 * j11 - j01 * j10;
      mips[t] = (j00 * j00 + j01 * j01 + j10 * j10 + j11 * j11) / std::abs(det);
    }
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
    if (c.arc < kept.size() && A.sizes.drop[i] == sizing::ArcDrop::Kept) kept[c.arc] = 1;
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

AtlasResult computeAtlas(const LayoutResult& layout, const AtlasOptions& options) {
  const auto t0 = Clock::now();
  AtlasResult A;
  A.mipLevel = options.targets.mipLevel;
  A.problem = sizing::buildSizingProblem(layout, options.targets, &A.targetReport);
  A.sizes = sizing::solveIntegerSizes(A.problem, options.sizes);

  param::RectangleMapOptions po = options.param;
  po.texelsPerUnit = A.targetReport.texelsPerUnit / std::ldexp(1.0, int(options.targets.mipLevel));
  A.maps = param::mapPatches(layout, A.sizes, po);

  const auto tp = Clock::now();
  A.rects.reserve(A.maps.patches.size());
  for (const param::PatchMap& P : A.maps.patches)
    A.rects.push_back({uint32_t(P.m) + 1, uint32_t(P.n) + 1});
  pack::PackOptions packOptions = options.packing;  // maxSize is a level-0 side
  packOptions.maxSize = std::max<uint32_t>(1, options.packing.maxSize >> A.mipLevel);
  A.packing = pack::packAuto(A.rects, packOptions);
  A.packSeconds = secondsSince(tp);
  if (!A.packing.packed)
    throw SolverError("packing: " + std::to_string(A.rects.size()) +
                      " patch rectangles do not fit in " + std::to_string(options.packing.maxSize) +
                      " x " + std::to_string(options.packing.maxSize) + " texels at MIP level 0");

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
  j["atlas"] = {{"width", A.width()},
                {"height", A.height()},
                {"mip_level", A.mipLevel},
                {"level_width", A.levelWidth()},
                {"level_height", A.levelHeight()},
                {"utilization", A.packing.utilization()},
                {"packing_utilization", A.packing.packingUtilization()},
                {"texels_per_unit", A.targetReport.texelsPerUnit}};
  j["R10"] = S.r10;
  j["R90"] = S.r90;
  j["R_median"] = S.rMedian;
  j["r_p10"] = S.rp10;
  j["r_p90"] = S.rp90;
  j["mips_mean"] = S.mipsMean;
  j["mips_p90"] = S.mipsP90;
  j["visible_cut_ratio"] = S.visibleCutRatio;
  j["cut_length"] = S.cutLength;
  j["visible_cut_length"] = S.visibleCutLength;
  j["param"] = {{"bounding_square", A.maps.boundingSquare},
                {"non_embeddable", A.maps.nonEmbeddable},
                {"collapsed_triangles", A.maps.collapsedTriangles},
                {"diagonals_swapped", A.maps.diagonalsSwapped},
                {"untraced_patches", A.targetReport.untracedPatches}};
  j["solver"] = {{"status", sizing::toString(A.sizes.status)},
                 {"relaxed_arcs", A.sizes.relaxedArcs()},
                 {"relaxed_infeasible", A.sizes.relaxedInfeasible},
                 {"relaxed_ratio", A.sizes.relaxedRatio},
                 {"relaxed_fallback", A.sizes.relaxedFallback},
                 {"seconds", A.sizes.seconds}};
  j["atlas_seconds"] = {{"sizing", A.sizes.seconds},
                        {"param", A.maps.seconds},
                        {"pack", A.packSeconds},
                        {"total", A.seconds}};
  return j;
}

}  // namespace rectatlas::core
