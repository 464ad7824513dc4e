// Paper §4.5: patch splitting along internal paths into sub-patches joined by x2 cuts, the
// multipliers by incremental rounding of a closed-form energy (see patch_splitting.h).
#include "rectatlas/core/sizing/patch_splitting.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <utility>

#include "rectatlas/core/check.h"
#include "rectatlas/core/mesh_measure.h"

namespace rectatlas::core::sizing {

namespace {

// One quad strip from a side halfedge to the opposite side (§3.8 straight tracing).
struct Strip {
  std::vector<HalfedgeId> bottoms;  // h_i: the strip's i-th quad is face(h_i), entered across h_i
  double left = 0, right = 0, area = 0;
};

// The halfedges of side s of a rectangular patch, in loop order.
std::vector<HalfedgeId> sideHalfedges(const layout::PatchLayout& L, const layout::PatchSide& side) {
  const layout::PatchLoop& loop = L.loops[side.loop];
  std::vector<HalfedgeId> out;
  for (uint32_t i = 0; i < side.count; ++i)
    out.emplace_back(L.loopHalfedges[loop.first + (side.first - loop.first + i) % loop.count]);
  return out;
}

// Strips of direction d of patch p, or empty when one cannot be traced to the opposite side.
std::vector<Strip> traceStrips(const HalfedgeMesh& m, const layout::PatchLayout& L,
                               const std::vector<uint32_t>& halfedgeSide, uint32_t p, uint32_t d) {
  const layout::Patch& P = L.patches[p];
  const uint32_t s = d == 0 ? 3 : 0;
  std::vector<Strip> strips;
  for (HalfedgeId start : sideHalfedges(L, L.sides[P.firstSide + s])) {
    Strip strip;
    HalfedgeId h = start;
    for (uint32_t steps = 0;; ++steps) {
      if (steps > P.faceCount || m.isBoundary(h) || m.degree(m.face(h)) != 4 ||
          L.facePatch[m.face(h).idx] != p)
        return {};
      strip.bottoms.push_back(h);
      strip.left += edgeLength(m, m.prev(h));
      strip.right += edgeLength(m, m.next(h));
      strip.area += faceArea(m, m.face(h));
      const HalfedgeId across = m.next(m.next(h));
      if (L.edgeInGraph[HalfedgeMesh::edge(across).idx]) {
        if (L.facePatch[m.face(across).idx] != p || halfedgeSide[across.idx] != (s + 2) % 4) return {};
        break;
      }
      h = HalfedgeMesh::twin(across);
    }
    strips.push_back(std::move(strip));
  }
  return strips;
}

// Rail j (between strips j - 1 and j) is a straight grid line shared edge for edge by both.
bool railIsCandidate(const HalfedgeMesh& m, const layout::PatchLayout& L,
                     const std::vector<uint8_t>& virtualVertex, const Strip& a, const Strip& b) {
  if (a.bottoms.size() != b.bottoms.size()) return false;
  for (size_t i = 0; i < a.bottoms.size(); ++i) {
    const HalfedgeId r = m.next(a.bottoms[i]);
    if (HalfedgeMesh::twin(r) != m.prev(b.bottoms[i])) return false;
    if (L.edgeInGraph[HalfedgeMesh::edge(r).idx]) return false;
    if (i > 0) {  // an inside vertex of the rail: off the mesh boundary and off the graph
      if (m.isBoundary(m.tail(r))) return false;
      bool touches = false;
      m.forEachOutgoing(m.tail(r), [&](HalfedgeId o) {
        touches |= L.edgeInGraph[HalfedgeMesh::edge(o).idx] != 0;
      });
      if (touches) return false;
    }
  }
  const VertexId v0 = m.tail(m.next(a.bottoms.front())), v1 = m.head(m.next(a.bottoms.back()));
  return !virtualVertex[v0.idx] && !virtualVertex[v1.idx];
}

// Virtual turns (layout/patches.h) rebuilt from the layout's recorded sweeps: a vertex where some
// loop turn differs from the faces swept gets a virtual valence and slots reproducing every
// recorded sweep there. Returns false when a valence would exceed 255.
bool rebuildVirtualTurns(const HalfedgeMesh& m, const layout::PatchLayout& L,
                         layout::VirtualTurns& vt, std::vector<uint8_t>& virtualVertex) {
  vt.vertexValence.assign(m.vertexCount(), 0);
  vt.halfedgeSlot.assign(m.halfedgeCount(), -1);
  virtualVertex.assign(m.vertexCount(), 0);
  auto inGraph = [&](HalfedgeId h) { return L.edgeInGraph[HalfedgeMesh::edge(h).idx] != 0; };
  // Per vertex: transitions (outgoing a -> outgoing b, recorded sweep).
  std::map<uint32_t, std::vector<std::pair<std::pair<uint32_t, uint32_t>, uint32_t>>> transitions;
  for (uint32_t k = 0; k < L.loopHalfedges.size(); ++k) {
    const HalfedgeId h(L.loopHalfedges[k]);
    HalfedgeId g = m.next(h);
    uint32_t swept = 1;
    while (!inGraph(g)) g = m.next(HalfedgeMesh::twin(g)), ++swept;
    const uint32_t w = m.head(h).idx;
    if (swept != L.loopSweep[k]) virtualVertex[w] = 1;
    transitions[w].push_back({{HalfedgeMesh::twin(h).idx, g.idx}, L.loopSweep[k]});
  }
  for (auto& [w, list] : transitions) {
    if (!virtualVertex[w]) continue;
    std::map<uint32_t, std::pair<uint32_t, uint32_t>> next;  // a -> (b, sweep)
    std::map<uint32_t, int> indegree;
    for (const auto& t : list) next[t.first.first] = {t.first.second, t.second}, ++indegree[t.first.second];
    uint32_t start = next.begin()->first;
    bool open = false;
    for (const auto& [a, bs] : next)
      if (!indegree.count(a)) start = a, open = true;
    std::map<uint32_t, int64_t> slot;
    int64_t cum = 0;
    uint32_t a = start;
    slot[a] = 0;
    for (size_t steps = 0; steps <= next.size(); ++steps) {
      const auto it = next.find(a);
      if (it == next.end()) break;
      cum += it->second.second;
      if (it->second.first == start) break;
      a = it->second.first;
      if (slot.count(a)) return false;  // not a single chain around the vertex
      slot[a] = -cum;
    }
    const int64_t n = cum + (open ? 1 : 0);
    if (n < 1 || n > 255) return false;
    vt.vertexValence[w] = uint8_t(n);
    for (const auto& [h, sl] : slot) vt.halfedgeSlot[h] = int8_t(((sl % n) + n) % n);
  }
  return true;
}

}  // namespace

double splitEnergy(const std::vector<double>& extent, const std::vector<double>& weight,
                   const std::vector<int32_t>& exponent) {
  double total = 0, s1 = 0, s2 = 0;
  for (size_t k = 0; k < extent.size(); ++k) {
    const double r = std::ldexp(1.0, exponent[k]) / extent[k];
    total += weight[k], s1 += weight[k] * r, s2 += weight[k] * r * r;
  }
  if (!(total > 0) || !(s2 > 0)) return 0;
  return std::max(0.0, 1.0 - s1 * s1 / (s2 * total));
}

namespace {

// Energy over the rounded strips only (the others sit at their own continuous optimum: no error).
double partialEnergy(const std::vector<double>& extent, const std::vector<double>& weight,
                     const std::vector<int32_t>& mu, const std::vector<uint8_t>& fixed) {
  double total = 0, s1 = 0, s2 = 0;
  for (size_t k = 0; k < extent.size(); ++k) {
    if (!fixed[k]) continue;
    const double r = std::ldexp(1.0, mu[k]) / extent[k];
    total += weight[k], s1 += weight[k] * r, s2 += weight[k] * r * r;
  }
  return total > 0 && s2 > 0 ? std::max(0.0, total - s1 * s1 / s2) : 0;
}

// H of the rounded strips: argmin sum a (H r - 1)^2 = sum a r / sum a r^2.
double optimalH(const std::vector<double>& extent, const std::vector<double>& weight,
                const std::vector<int32_t>& mu, const std::vector<uint8_t>& fixed) {
  double s1 = 0, s2 = 0;
  for (size_t k = 0; k < extent.size(); ++k) {
    if (!fixed[k]) continue;
    const double r = std::ldexp(1.0, mu[k]) / extent[k];
    s1 += weight[k] * r, s2 += weight[k] * r * r;
  }
  return s1 / s2;
}

// Can strip k take value v given the rounded strips (x2 steps across gaps, range)?
bool admissible(const std::vector<int32_t>& mu, const std::vector<uint8_t>& fixed, size_t k,
                int32_t v, int32_t maxExponent) {
  if (v < -maxExponent || v > maxExponent) return false;
  for (size_t j = 0; j < mu.size(); ++j) {
    if (!fixed[j] || j == k) continue;
    const int64_t gap = j > k ? int64_t(j - k) : int64_t(k - j);
    if (std::abs(int64_t(mu[j]) - v) > gap) return false;
  }
  return true;
}

}  // namespace

std::vector<int32_t> roundMultipliers(const std::vector<double>& extent,
                                      const std::vector<double>& weight, const SplitOptions& o) {
  const size_t K = extent.size();
  std::vector<int32_t> mu(K, 0);
  std::vector<uint8_t> fixed(K, 0);
  if (K == 0) return mu;
  size_t ref = 0;
  for (size_t k = 1; k < K; ++k)
    if (weight[k] > weight[ref]) ref = k;
  fixed[ref] = 1;
  for (size_t round = 1; round < K; ++round) {
    const double H = optimalH(extent, weight, mu, fixed);
    double best = std::numeric_limits<double>::max();
    size_t bestK = K;
    int32_t bestV = 0;
    for (size_t k = 0; k < K; ++k) {
      if (fixed[k]) continue;
      const double c = std::log2(extent[k] / H);
      for (int32_t v : {int32_t(std::floor(c)), int32_t(std::floor(c)) + 1}) {
        if (!admissible(mu, fixed, k, v, o.maxExponent)) continue;
        mu[k] = v, fixed[k] = 1;
        const double e = partialEnergy(extent, weight, mu, fixed);
        fixed[k] = 0, mu[k] = 0;
        if (e < best - 1e-15) best = e, bestK = k, bestV = v;
      }
    }
    if (bestK == K) {  // no admissible rounding (cannot happen: a neighbour's value always is)
      for (size_t k = 0; k < K; ++k)
        if (!fixed[k]) mu[k] = 0, fixed[k] = 1;
      break;
    }
    mu[bestK] = bestV, fixed[bestK] = 1;
  }
  // Runs narrower than minStrips join the neighbour run of lower energy (repeat until none).
  for (bool changed = true; changed && o.minStrips > 1;) {
    changed = false;
    for (size_t i = 0; i < K;) {
      size_t j = i;
      while (j < K && mu[j] == mu[i]) ++j;
      if (j - i < o.minStrips && !(i == 0 && j == K)) {
        double best = std::numeric_limits<double>::max();
        std::vector<int32_t> bestMu;
        for (size_t side = 0; side < 2; ++side) {
          if ((side == 0 && i == 0) || (side == 1 && j == K)) continue;
          std::vector<int32_t> t = mu;
          const int32_t v = side == 0 ? mu[i - 1] : mu[j];
          for (size_t k = i; k < j; ++k) t[k] = v;
          bool ok = true;
          for (size_t k = 0; k + 1 < K; ++k) ok &= std::abs(t[k] - t[k + 1]) <= 1;
          if (!ok) continue;
          const double e = splitEnergy(extent, weight, t);
          if (e < best) best = e, bestMu = std::move(t);
        }
        if (bestMu.empty()) {  // both neighbours differ by 2 (cannot happen after the steps)
          for (size_t k = i; k < j; ++k) mu[k] = i > 0 ? mu[i - 1] : mu[j];
        } else {
          mu = std::move(bestMu);
        }
        changed = true;
        break;
      }
      i = j;
    }
  }
  // Normalise: the smallest multiplier 1 is not needed; keep the reference at 0.
  return mu;
}

SplitResult splitPatches(const LayoutResult& layout, const SplitOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  SplitResult result;
  SplitReport& rep = result.report;
  if (!o.enabled) return result;
  const HalfedgeMesh& m = layout.layoutMesh.mesh();
  const layout::PatchLayout& L = layout.patches;

  std::vector<uint32_t> halfedgeSide(m.halfedgeCount(), kInvalidIndex);
  for (uint32_t p = 0; p < L.patches.size(); ++p) {
    if (!L.patches[p].rectangular()) continue;
    for (uint32_t s = 0; s < 4; ++s)
      for (HalfedgeId h : sideHalfedges(L, L.sides[L.patches[p].firstSide + s]))
        halfedgeSide[h.idx] = s;
  }
  layout::VirtualTurns vt;
  std::vector<uint8_t> virtualVertex;
  const bool turnsOk = rebuildVirtualTurns(m, L, vt, virtualVertex);

  struct Accepted {
    SplitPlan plan;
    std::vector<std::vector<HalfedgeId>> rails;  // per cut: its halfedges
    std::vector<std::pair<FaceId, FaceId>> sides;  // per cut: a face of the strip before / after
    std::vector<int32_t> coarseFirst;  // per cut: 1 when the strip before is the coarse one
  };
  std::vector<Accepted> accepted;
  for (uint32_t p = 0; p < L.patches.size() && turnsOk; ++p) {
    if (!L.patches[p].rectangular()) continue;
    Accepted best;
    bool have = false, candidate = false;
    for (uint32_t d = 0; d < 2; ++d) {
      const std::vector<Strip> strips = traceStrips(m, L, halfedgeSide, p, d);
      if (strips.size() < 2) {
        if (strips.empty()) {
          // Count only directions that would be candidates by their sides.
          const double a = [&] {
            double len = 0;
            for (HalfedgeId h : sideHalfedges(L, L.sides[L.patches[p].firstSide + (d == 0 ? 0 : 1)]))
              len += edgeLength(m, h);
            return len;
          }();
          const double b = [&] {
            double len = 0;
            for (HalfedgeId h : sideHalfedges(L, L.sides[L.patches[p].firstSide + (d == 0 ? 2 : 3)]))
              len += edgeLength(m, h);
            return len;
          }();
          if (std::max(a, b) >= o.splitRatio * std::max(1e-300, std::min(a, b))) ++rep.untraced;
        }
        continue;
      }
      double railMin = strips[0].left, railMax = strips[0].left;
      for (const Strip& s : strips) railMin = std::min(railMin, s.right), railMax = std::max(railMax, s.right);
      if (!(railMax >= o.splitRatio * railMin) || !(railMin > 0)) continue;
      candidate = true;
      SplitPlan plan;
      plan.patch = p, plan.direction = d;
      double area = 0;
      for (const Strip& s : strips) area += s.area;
      for (const Strip& s : strips) {
        plan.extent.push_back(std::max(1e-12, 0.5 * (s.left + s.right)));
        plan.weight.push_back(area > 0 ? s.area / area : 1.0 / strips.size());
      }
      // Strips whose left rail is not a candidate must keep their left neighbour's multiplier:
      // round, then fold such rails away (their two runs merge into the lower-energy value).
      std::vector<uint8_t> railOk(strips.size(), 0);
      for (size_t j = 1; j < strips.size(); ++j)
        railOk[j] = railIsCandidate(m, L, virtualVertex, strips[j - 1], strips[j]);
      std::vector<int32_t> mu = roundMultipliers(plan.extent, plan.weight, o);
      for (size_t j = 1; j < strips.size(); ++j) {
        if (mu[j] == mu[j - 1] || railOk[j]) continue;
        // Not cuttable here: the run starting at j takes mu[j - 1] (or the run ending at j - 1
        // takes mu[j]), whichever gives the lower energy and keeps the x2 steps.
        std::vector<int32_t> a = mu, b = mu;
        for (size_t k = j; k < a.size() && mu[k] == mu[j]; ++k) a[k] = mu[j - 1];
        for (size_t k = j; k-- > 0 && mu[k] == mu[j - 1];) b[k] = mu[j];
        auto steps = [](const std::vector<int32_t>& t) {
          for (size_t k = 0; k + 1 < t.size(); ++k)
            if (std::abs(t[k] - t[k + 1]) > 1) return false;
          return true;
        };
        const double ea = steps(a) ? splitEnergy(plan.extent, plan.weight, a) : HUGE_VAL;
        const double eb = steps(b) ? splitEnergy(plan.extent, plan.weight, b) : HUGE_VAL;
        mu = ea <= eb ? a : b;
        if (ea == HUGE_VAL && eb == HUGE_VAL) std::fill(mu.begin(), mu.end(), 0);
        j = 0;  // re-scan from the start
      }
      plan.exponent = mu;
      plan.energyBefore = splitEnergy(plan.extent, plan.weight, std::vector<int32_t>(mu.size(), 0));
      plan.energyAfter = splitEnergy(plan.extent, plan.weight, mu);
      for (size_t j = 1; j < mu.size(); ++j)
        if (mu[j] != mu[j - 1]) plan.cutRails.push_back(uint32_t(j));
      if (plan.cutRails.empty() || !(plan.energyAfter <= (1 - o.minGain) * plan.energyBefore)) continue;
      if (have && plan.energyBefore - plan.energyAfter <=
                      best.plan.energyBefore - best.plan.energyAfter)
        continue;
      Accepted acc;
      for (uint32_t j : plan.cutRails) {
        std::vector<HalfedgeId> rail;
        for (HalfedgeId h : strips[j - 1].bottoms) rail.push_back(m.next(h));
        acc.rails.push_back(std::move(rail));
        acc.sides.push_back({m.face(strips[j - 1].bottoms[0]), m.face(strips[j].bottoms[0])});
        acc.coarseFirst.push_back(mu[j - 1] < mu[j] ? 1 : 0);
      }
      acc.plan = std::move(plan);
      best = std::move(acc);
      have = true;
    }
    rep.candidates += candidate;
    if (have) accepted.push_back(std::move(best));
  }
  if (!turnsOk) rep.rejected = 1;
  if (accepted.empty()) {
    rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return result;
  }

  // Apply: the cut rails join the graph, patches extracted again (header comment).
  std::vector<uint8_t> traced = L.edgeInGraph;
  uint32_t cuts = 0;
  for (const Accepted& a : accepted)
    for (const auto& rail : a.rails) {
      for (HalfedgeId h : rail) traced[HalfedgeMesh::edge(h).idx] = 1;
      ++cuts;
    }
  layout::PatchLayout split = layout::extractPatches(layout.layoutMesh, traced, &vt);
  bool ok = split.patches.size() == L.patches.size() + cuts &&
            split.nonRectangularPatches() == L.nonRectangularPatches() &&
            layout::validate(split, layout.layoutMesh).empty();
  std::vector<X2Cut> x2;
  for (const Accepted& a : accepted) {
    if (!ok) break;
    for (size_t c = 0; c < a.rails.size() && ok; ++c) {
      const uint32_t arc = split.edgeArc[HalfedgeMesh::edge(a.rails[c][0]).idx];
      ok = arc != kInvalidIndex && split.arcs[arc].count == a.rails[c].size();
      for (HalfedgeId h : a.rails[c]) ok = ok && split.edgeArc[HalfedgeMesh::edge(h).idx] == arc;
      const uint32_t before = split.facePatch[a.sides[c].first.idx];
      const uint32_t after = split.facePatch[a.sides[c].second.idx];
      ok = ok && before != after && split.patches[before].rectangular() &&
           split.patches[after].rectangular();
      if (!ok) break;
      X2Cut cut;
      cut.arc = arc;
      cut.coarse = a.coarseFirst[c] ? before : after;
      cut.fine = a.coarseFirst[c] ? after : before;
      for (HalfedgeId h : a.rails[c]) cut.length += edgeLength(m, h);
      x2.push_back(cut);
    }
  }
  if (!ok) {
    rep.rejected = 1;
  } else {
    auto copy = std::make_shared<LayoutResult>(layout);
    copy->patches = std::move(split);
    result.layout = std::move(copy);
    result.x2Cuts = std::move(x2);
    rep.splits = uint32_t(accepted.size());
    rep.cuts = cuts;
    for (Accepted& a : accepted) {
      double area = 0;
      for (uint32_t f = L.patches[a.plan.patch].firstFace;
           f < L.patches[a.plan.patch].firstFace + L.patches[a.plan.patch].faceCount; ++f)
        area += faceArea(m, FaceId(L.faces[f]));
      rep.energyBefore += area * a.plan.energyBefore;
      rep.energyAfter += area * a.plan.energyAfter;
      result.plans.push_back(std::move(a.plan));
    }
  }
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace rectatlas::core::sizing
