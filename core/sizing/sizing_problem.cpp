// Paper §4.1: half-arcs, target lengths from internal paths, and the constraints of §4.2.
#include "rectatlas/core/sizing/sizing_problem.h"

#include <cmath>
#include <string>
#include <utility>

#include "rectatlas/core/check.h"
#include "rectatlas/core/errors.h"
#include "rectatlas/core/mesh_measure.h"

namespace rectatlas::core::sizing {

namespace {

// Side index (0..3) of every loop halfedge of a rectangular patch, kInvalidIndex elsewhere, and
// the patch of every such halfedge.
struct SideMap {
  std::vector<uint32_t> side, patch;
};

SideMap buildSideMap(const layout::PatchLayout& L, uint32_t halfedges) {
  SideMap map{std::vector<uint32_t>(halfedges, kInvalidIndex),
              std::vector<uint32_t>(halfedges, kInvalidIndex)};
  for (uint32_t p = 0; p < L.patches.size(); ++p) {
    const layout::Patch& patch = L.patches[p];
    if (!patch.rectangular()) continue;
    for (uint32_t s = 0; s < 4; ++s) {
      const layout::PatchSide& side = L.sides[patch.firstSide + s];
      const layout::PatchLoop& loop = L.loops[side.loop];
      for (uint32_t i = 0; i < side.count; ++i) {
        const uint32_t h = L.loopHalfedges[loop.first + (side.first - loop.first + i) % loop.count];
        map.side[h] = s;
        map.patch[h] = p;
      }
    }
  }
  return map;
}

// The halfedges of side s of a rectangular patch, in loop order.
template <typename Fn>
void forEachSideHalfedge(const layout::PatchLayout& L, const layout::PatchSide& side, Fn&& fn) {
  const layout::PatchLoop& loop = L.loops[side.loop];
  for (uint32_t i = 0; i < side.count; ++i)
    fn(HalfedgeId(L.loopHalfedges[loop.first + (side.first - loop.first + i) % loop.count]));
}

// Average length of the grid lines that start on side s and run to the opposite side (§4.1, §3.8
// straight tracing across quads), the two sides adjacent to s included. Returns < 0 when some
// line cannot be traced.
double tracedAverage(const HalfedgeMesh& m, const layout::PatchLayout& L, const SideMap& map,
                     uint32_t patch, uint32_t s) {
  const layout::Patch& P = L.patches[patch];
  const layout::PatchSide& side = L.sides[P.firstSide + s];
  double sum = 0;
  uint32_t lines = 0;
  bool ok = true;
  bool first = true;
  forEachSideHalfedge(L, side, [&](HalfedgeId start) {
    if (!ok) return;
    double left = 0, right = 0;
    HalfedgeId h = start;
    for (uint32_t steps = 0;; ++steps) {
      if (steps > P.faceCount || m.isBoundary(h) || m.degree(m.face(h)) != 4 ||
          L.facePatch[m.face(h).idx] != patch) {
        ok = false;
        return;
      }
      left += edgeLength(m, m.prev(h));
      right += edgeLength(m, m.next(h));
      const HalfedgeId across = m.next(m.next(h));
      if (L.edgeInGraph[HalfedgeMesh::edge(across).idx]) {
        if (map.patch[across.idx] != patch || map.side[across.idx] != (s + 2) % 4) ok = false;
        break;
      }
      h = HalfedgeMesh::twin(across);
    }
    if (first) sum += left, ++lines, first = false;
    sum += right, ++lines;
  });
  return ok && lines > 0 ? sum / lines : -1.0;
}

double sideLength(const HalfedgeMesh& m, const layout::PatchLayout& L, const layout::PatchSide& side) {
  double len = 0;
  forEachSideHalfedge(L, side, [&](HalfedgeId h) { len += edgeLength(m, h); });
  return len;
}

}  // namespace

std::string SizingProblem::validate() const {
  const uint32_t n = halfArcCount();
  for (uint32_t i = 0; i < n; ++i)
    if (!(std::isfinite(target[i]) && target[i] > 0))
      return "half-arc " + std::to_string(i) + ": target " + std::to_string(target[i]) +
             " is not finite and positive";
  for (uint32_t p = 0; p < patches.size(); ++p)
    for (uint32_t s = 0; s < 4; ++s) {
      if (patches[p].sideCount[s] == 0)
        return "patch " + std::to_string(p) + " side " + std::to_string(s) + " has no half-arc";
      if (size_t(patches[p].sideFirst[s]) + patches[p].sideCount[s] > sideHalfArcs.size())
        return "patch " + std::to_string(p) + " side " + std::to_string(s) + " out of range";
    }
  for (uint32_t h : sideHalfArcs)
    if (h >= n) return "side half-arc " + std::to_string(h) + " out of range";
  for (uint32_t c = 0; c < arcConstraints.size(); ++c) {
    const ArcConstraint& a = arcConstraints[c];
    if (a.a >= n || a.b >= n || a.a == a.b)
      return "arc constraint " + std::to_string(c) + " names a bad half-arc pair";
    if (a.multiplier != 1 && a.multiplier != 2)
      return "arc constraint " + std::to_string(c) + " has multiplier " + std::to_string(a.multiplier);
  }
  return "";
}

std::vector<double> arcLengths(const LayoutResult& layout) {
  const HalfedgeMesh& m = layout.layoutMesh.mesh();
  const layout::PatchLayout& L = layout.patches;
  std::vector<double> len(L.arcs.size(), 0.0);
  for (uint32_t a = 0; a < L.arcs.size(); ++a)
    for (uint32_t i = 0; i < L.arcs[a].count; ++i)
      len[a] += edgeLength(m, HalfedgeId(L.arcHalfedges[L.arcs[a].first + i]));
  return len;
}

SizingProblem buildSizingProblem(const LayoutResult& layout, const TargetOptions& options,
                                 TargetReport* report, const std::vector<X2Cut>* x2Cuts) {
  if (!(options.texelsPerUnit >= 0) || !std::isfinite(options.texelsPerUnit))
    throw InvalidInput("texels per unit must be finite and >= 0, got " +
                       std::to_string(options.texelsPerUnit));
  if (options.texelsPerUnit == 0 && !(options.texels >= 1 && std::isfinite(options.texels)))
    throw InvalidInput("texel count must be finite and >= 1, got " + std::to_string(options.texels));
  if (options.mipLevel > 16)
    throw InvalidInput("MIP level must be at most 16, got " + std::to_string(options.mipLevel));

  const HalfedgeMesh& m = layout.layoutMesh.mesh();
  const layout::PatchLayout& L = layout.patches;
  TargetReport rep;
  for (uint32_t f = 0; f < m.faceCount(); ++f) rep.area += faceArea(m, FaceId(f));
  if (!(rep.area > 0)) throw InvalidInput("the mesh has zero area: no texel scale exists");
  rep.texelsPerUnit =
      options.texelsPerUnit > 0 ? options.texelsPerUnit : std::sqrt(options.texels / rep.area);
  const double scale = rep.texelsPerUnit / std::ldexp(1.0, int(options.mipLevel));

  SizingProblem P;
  const uint32_t halfArcs = static_cast<uint32_t>(L.sideArcs.size());
  P.target.assign(halfArcs, options.minTarget);
  const SideMap map = buildSideMap(L, m.halfedgeCount());
  const std::vector<double> arcLen = arcLengths(layout);

  for (uint32_t p = 0; p < L.patches.size(); ++p) {
    const layout::Patch& patch = L.patches[p];
    if (!patch.rectangular()) {
      // Not sized as a rectangle: each half-arc gets its own arc's length as target.
      for (uint32_t s = 0; s < patch.sideCount; ++s) {
        const layout::PatchSide& side = L.sides[patch.firstSide + s];
        for (uint32_t i = 0; i < side.arcCount; ++i)
          P.target[side.firstArc + i] =
              std::max(options.minTarget, arcLen[L.sideArcs[side.firstArc + i] / 2] * scale);
      }
      continue;
    }
    // extent[d]: average 3D length of the lines of direction d (0: parallel to sides 0/2).
    double extent[2];
    bool traced = true;
    for (uint32_t d = 0; d < 2; ++d) {
      // Lines parallel to sides 0/2 start on side 3 (or 1); lines parallel to 1/3 start on side 0.
      const double avg = tracedAverage(m, L, map, p, d == 0 ? 3 : 0);
      if (avg >= 0) {
        extent[d] = avg;
      } else {
        traced = false;
        extent[d] = 0.5 * (sideLength(m, L, L.sides[patch.firstSide + d]) +
                           sideLength(m, L, L.sides[patch.firstSide + d + 2]));
      }
    }
    rep.untracedPatches += !traced;

    SizingPatch sp;
    for (uint32_t s = 0; s < 4; ++s) {
      const layout::PatchSide& side = L.sides[patch.firstSide + s];
      uint32_t edges = 0;
      for (uint32_t i = 0; i < side.arcCount; ++i) edges += L.arcs[L.sideArcs[side.firstArc + i] / 2].count;
      RA_CHECK_EQ(edges, side.count);
      sp.sideFirst[s] = static_cast<uint32_t>(P.sideHalfArcs.size());
      sp.sideCount[s] = side.arcCount;
      for (uint32_t i = 0; i < side.arcCount; ++i) {
        const uint32_t h = side.firstArc + i;
        const double share = double(L.arcs[L.sideArcs[h] / 2].count) / edges;
        P.target[h] = std::max(options.minTarget, extent[s % 2] * share * scale);
        P.sideHalfArcs.push_back(h);
      }
    }
    P.patches.push_back(sp);
  }

  // Arc constraints: the two half-arcs of every interior arc between rectangular patches.
  std::vector<uint32_t> firstHalf(L.arcs.size(), kInvalidIndex);
  std::vector<uint8_t> inRect(halfArcs, 0);
  std::vector<uint32_t> halfArcPatch(halfArcs, kInvalidIndex);
  for (uint32_t p = 0; p < L.patches.size(); ++p) {
    const layout::Patch& patch = L.patches[p];
    for (uint32_t s = 0; s < patch.sideCount; ++s) {
      const layout::PatchSide& side = L.sides[patch.firstSide + s];
      for (uint32_t i = 0; i < side.arcCount; ++i) {
        inRect[side.firstArc + i] = patch.rectangular();
        halfArcPatch[side.firstArc + i] = p;
      }
    }
  }
  // Per arc: the coarse patch of its x2 cut (§4.5), else kInvalidIndex.
  std::vector<uint32_t> x2Coarse(L.arcs.size(), kInvalidIndex);
  if (x2Cuts)
    for (const X2Cut& cut : *x2Cuts) {
      if (cut.arc >= L.arcs.size())
        throw InvalidInput("x2 cut on arc " + std::to_string(cut.arc) + ": no such arc");
      x2Coarse[cut.arc] = cut.coarse;
    }
  for (uint32_t h = 0; h < halfArcs; ++h) {
    if (!inRect[h]) continue;
    const uint32_t arc = L.sideArcs[h] / 2;
    if (firstHalf[arc] == kInvalidIndex) {
      firstHalf[arc] = h;
    } else {
      ArcConstraint c;
      c.a = firstHalf[arc];
      c.b = h;
      c.arc = arc;
      c.length = arcLen[arc];
      if (x2Coarse[arc] != kInvalidIndex) {
        c.multiplier = 2;
        if (halfArcPatch[c.b] == x2Coarse[arc]) std::swap(c.a, c.b);
        if (halfArcPatch[c.a] != x2Coarse[arc])
          throw InvalidInput("x2 cut on arc " + std::to_string(arc) + ": patch " +
                             std::to_string(x2Coarse[arc]) + " is on neither side");
      }
      P.arcConstraints.push_back(c);
    }
  }
  if (report) *report = rep;
  return P;
}

}  // namespace rectatlas::core::sizing
