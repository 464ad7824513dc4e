// Geometric T-junction detection over boundary edges with a uniform hash grid.
#include "rectatlas/core/tjunctions.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace rectatlas::core {

namespace {

constexpr double kEndTolerance = 1e-3;   // of the edge length, at each end
constexpr double kLineTolerance = 1e-4;  // of the edge length, distance to the line

uint64_t cellKey(int64_t x, int64_t y, int64_t z) {
  // 21 bits per axis after offsetting; collisions only cost extra candidate tests.
  const uint64_t m = (1u << 21) - 1;
  return (static_cast<uint64_t>(x) & m) | ((static_cast<uint64_t>(y) & m) << 21) |
         ((static_cast<uint64_t>(z) & m) << 42);
}

}  // namespace

std::vector<TJunction> findTJunctions(const std::vector<Vec3d>& positions,
                                      const std::vector<std::pair<uint32_t, uint32_t>>& edges) {
  std::vector<TJunction> out;
  if (edges.empty()) return out;
  std::vector<double> lengths(edges.size());
  for (size_t e = 0; e < edges.size(); ++e)
    lengths[e] = norm(positions[edges[e].second] - positions[edges[e].first]);
  std::vector<double> sorted = lengths;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double h = std::max(1e-12, sorted[sorted.size() / 2]);

  std::vector<uint32_t> candidates;
  candidates.reserve(2 * edges.size());
  for (const auto& [a, b] : edges) candidates.push_back(a), candidates.push_back(b);
  std::sort(candidates.begin(), candidates.end());
  candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());

  auto cellOf = [h](double x) { return static_cast<int64_t>(std::floor(x / h)); };
  std::unordered_map<uint64_t, std::vector<uint32_t>> grid;
  grid.reserve(candidates.size());
  for (uint32_t v : candidates) {
    const Vec3d& p = positions[v];
    grid[cellKey(cellOf(p.x), cellOf(p.y), cellOf(p.z))].push_back(v);
  }

  std::vector<uint32_t> hits;
  for (size_t e = 0; e < edges.size(); ++e) {
    const double len = lengths[e];
    if (len == 0) continue;
    const uint32_t a = edges[e].first, b = edges[e].second;  // (clang 14: no captured bindings)
    const Vec3d pa = positions[a], pb = positions[b];
    const Vec3d d = (pb - pa) * (1.0 / len);
    bool longEdge = false;
    auto test = [&](uint32_t v) {
      if (v == a || v == b) return;
      const Vec3d w = positions[v] - pa;
      const double t = dot(w, d);
      if (t <= kEndTolerance * len || t >= len - kEndTolerance * len) return;
      if (norm(w - d * t) < kLineTolerance * len)
        out.push_back({v, static_cast<uint32_t>(e), t / len, longEdge});
    };
    int64_t lo[3], hi[3], cells = 1;
    for (int i = 0; i < 3; ++i) {
      lo[i] = cellOf(std::min(pa[i], pb[i]));
      hi[i] = cellOf(std::max(pa[i], pb[i]));
      cells *= std::min<int64_t>(hi[i] - lo[i] + 1, kGridCellsPerEdge + 1);
      if (cells > kGridCellsPerEdge) cells = kGridCellsPerEdge + 1;
    }
    if (cells > kGridCellsPerEdge) {
      longEdge = true;
      for (uint32_t v : candidates) test(v);
      continue;
    }
    hits.clear();
    for (int64_t x = lo[0]; x <= hi[0]; ++x)
      for (int64_t y = lo[1]; y <= hi[1]; ++y)
        for (int64_t z = lo[2]; z <= hi[2]; ++z) {
          auto it = grid.find(cellKey(x, y, z));
          if (it != grid.end()) hits.insert(hits.end(), it->second.begin(), it->second.end());
        }
    std::sort(hits.begin(), hits.end());  // key collisions may repeat a vertex
    hits.erase(std::unique(hits.begin(), hits.end()), hits.end());
    for (uint32_t v : hits) test(v);
  }
  std::sort(out.begin(), out.end(), [](const TJunction& x, const TJunction& y) {
    return x.edge != y.edge ? x.edge < y.edge : x.t < y.t;
  });
  return out;
}

std::vector<TJunction> findTJunctions(const HalfedgeMesh& mesh) {
  std::vector<std::pair<uint32_t, uint32_t>> edges;
  std::vector<uint32_t> halfedges;
  for (uint32_t h = 0; h < mesh.halfedgeCount(); ++h) {
    const HalfedgeId he(h);
    if (!mesh.isBoundary(he)) continue;
    edges.emplace_back(mesh.tail(he).idx, mesh.head(he).idx);
    halfedges.push_back(h);
  }
  std::vector<TJunction> out = findTJunctions(mesh.positions(), edges);
  for (TJunction& j : out) j.edge = halfedges[j.edge];
  return out;
}

uint32_t countTJunctionVertices(const std::vector<TJunction>& junctions, bool longEdgesOnly) {
  auto distinct = [&](bool shortOnly) {
    std::vector<uint32_t> vs;
    for (const TJunction& j : junctions)
      if (!shortOnly || !j.longEdge) vs.push_back(j.vertex);
    std::sort(vs.begin(), vs.end());
    return static_cast<uint32_t>(std::unique(vs.begin(), vs.end()) - vs.begin());
  };
  return longEdgesOnly ? distinct(false) - distinct(true) : distinct(false);
}

}  // namespace rectatlas::core
