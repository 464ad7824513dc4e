// computeMeshStats: meshstats.py's definitions, computed with sorted edge keys and per-vertex
// fans in O(corners log corners).
#include "rectatlas/core/mesh_stats.h"

#include <algorithm>
#include <numeric>
#include <nlohmann/json.hpp>

#include "rectatlas/core/tjunctions.h"
#include "rectatlas/core/union_find.h"

namespace rectatlas::core {

namespace {

uint64_t edgeKey(uint32_t a, uint32_t b) {
  return a < b ? (uint64_t(a) << 32) | b : (uint64_t(b) << 32) | a;
}

}  // namespace

MeshStats computeMeshStats(const PolygonSoup& soup) {
  MeshStats s;
  const uint32_t nV = soup.vertexCount();
  s.verticesInFile = nV;

  // Clean faces as meshstats.py does; degenerate ones with < 3 distinct vertices are dropped.
  std::vector<uint32_t> start{0}, fv;
  fv.reserve(soup.corners.size());
  std::vector<uint32_t> stamp(nV, kInvalidIndex);
  for (uint32_t f = 0; f < soup.faceCount(); ++f) {
    const size_t b = fv.size();
    for (uint32_t c = soup.faceStart[f]; c < soup.faceStart[f + 1]; ++c)
      if (fv.size() == b || fv.back() != soup.corners[c]) fv.push_back(soup.corners[c]);
    if (fv.size() - b > 1 && fv[b] == fv.back()) fv.pop_back();
    uint32_t distinct = 0;
    for (size_t k = b; k < fv.size(); ++k)
      if (stamp[fv[k]] != f) stamp[fv[k]] = f, ++distinct;
    const size_t n = fv.size() - b;
    if (distinct != n || n < 3) {
      ++s.degenerateFaces;
      if (distinct < 3) {
        fv.resize(b);
        continue;
      }
    }
    start.push_back(static_cast<uint32_t>(fv.size()));
  }
  const uint32_t nF = static_cast<uint32_t>(start.size() - 1);
  s.faces = nF;
  for (uint32_t f = 0; f < nF; ++f) {
    const uint32_t n = start[f + 1] - start[f];
    (n == 4 ? s.quads : n == 3 ? s.triangles : s.ngons)++;
    s.maxFaceDegree = std::max(s.maxFaceDegree, n);
  }

  // Edges: (key, face, forward) sorted; a run of equal keys is one edge.
  struct Side {
    uint64_t key;
    uint32_t face;
    bool forward;  // traversed from the smaller to the larger vertex
  };
  std::vector<Side> sides;
  sides.reserve(fv.size());
  for (uint32_t f = 0; f < nF; ++f) {
    const uint32_t b = start[f], n = start[f + 1] - b;
    for (uint32_t k = 0; k < n; ++k) {
      const uint32_t a = fv[b + k], c = fv[b + (k + 1) % n];
      sides.push_back({edgeKey(a, c), f, a < c});
    }
  }
  std::sort(sides.begin(), sides.end(), [](const Side& x, const Side& y) {
    return x.key != y.key ? x.key < y.key : x.face < y.face;
  });
  std::vector<uint64_t> edgeKeys;
  std::vector<uint32_t> edgeSideStart;
  for (size_t i = 0; i < sides.size(); ++i)
    if (i == 0 || sides[i].key != sides[i - 1].key) {
      edgeKeys.push_back(sides[i].key);
      edgeSideStart.push_back(static_cast<uint32_t>(i));
    }
  edgeSideStart.push_back(static_cast<uint32_t>(sides.size()));
  const uint32_t nE = static_cast<uint32_t>(edgeKeys.size());
  s.edges = nE;

  std::vector<uint32_t> valence(nV, 0);
  std::vector<char> onBoundary(nV, 0), used(nV, 0);
  std::vector<std::pair<uint32_t, uint32_t>> boundaryEdges;
  UnionFind loops(nV);
  for (uint32_t e = 0; e < nE; ++e) {
    const uint32_t a = uint32_t(edgeKeys[e] >> 32), b = uint32_t(edgeKeys[e]);
    const uint32_t count = edgeSideStart[e + 1] - edgeSideStart[e];
    ++valence[a], ++valence[b];
    if (count == 1) {
      onBoundary[a] = onBoundary[b] = 1;
      boundaryEdges.emplace_back(a, b);  // (smaller, larger), as meshstats.py tests them
      loops.unite(a, b);
    } else if (count > 2) {
      ++s.nonmanifoldEdges;
    } else {
      const Side& x = sides[edgeSideStart[e]];
      const Side& y = sides[edgeSideStart[e] + 1];
      if (x.forward == y.forward) ++s.inconsistentEdges;
    }
  }
  s.boundaryEdges = static_cast<uint32_t>(boundaryEdges.size());
  for (uint32_t v : fv) used[v] = 1;
  for (uint32_t v = 0; v < nV; ++v) {
    if (!used[v]) continue;
    ++s.vertices;
    if (onBoundary[v]) {
      ++s.boundaryVertices;
      if (valence[v] != 3) ++s.irregularBoundary;
    } else {
      ++s.interiorVertices;
      ++s.interiorValences[valence[v]];
      if (valence[v] != 4) ++s.irregularInterior;
    }
  }
  s.unreferencedVertices = nV - s.vertices;
  s.euler = int64_t(s.vertices) - int64_t(nE) + int64_t(nF);

  // Boundary loops: components of the boundary-edge graph.
  {
    std::vector<char> rootSeen(nV, 0);
    for (uint32_t v = 0; v < nV; ++v)
      if (onBoundary[v] && !rootSeen[loops.find(v)]) rootSeen[loops.find(v)] = 1, ++s.boundaryLoops;
  }

  // Connected components through shared vertices.
  {
    UnionFind comp(nV);
    for (uint32_t f = 0; f < nF; ++f)
      for (uint32_t k = start[f] + 1; k < start[f + 1]; ++k) comp.unite(fv[k], fv[start[f]]);
    std::vector<char> rootSeen(nV, 0);
    for (uint32_t v = 0; v < nV; ++v)
      if (used[v] && !rootSeen[comp.find(v)]) rootSeen[comp.find(v)] = 1, ++s.components;
  }

  // Non-manifold vertices: the faces at v, joined across the edges at v that have exactly two
  // face sides (using each face's first corner at v), form more than one fan.
  {
    std::vector<uint32_t> vfStart(nV + 1, 0), vf(fv.size());
    for (uint32_t v : fv) ++vfStart[v + 1];
    std::partial_sum(vfStart.begin(), vfStart.end(), vfStart.begin());
    std::vector<uint32_t> fill(vfStart.begin(), vfStart.end() - 1);
    for (uint32_t f = 0; f < nF; ++f)
      for (uint32_t k = start[f]; k < start[f + 1]; ++k) vf[fill[fv[k]]++] = f;
    auto sidesOf = [&](uint64_t key) -> std::pair<uint32_t, uint32_t> {
      const auto it = std::lower_bound(edgeKeys.begin(), edgeKeys.end(), key);
      const size_t e = size_t(it - edgeKeys.begin());
      return {edgeSideStart[e], edgeSideStart[e + 1]};
    };
    std::vector<uint32_t> local, parent;
    for (uint32_t v = 0; v < nV; ++v) {
      if (vfStart[v + 1] - vfStart[v] <= 1) continue;
      local.assign(vf.begin() + vfStart[v], vf.begin() + vfStart[v + 1]);
      std::sort(local.begin(), local.end());
      local.erase(std::unique(local.begin(), local.end()), local.end());
      parent.resize(local.size());
      std::iota(parent.begin(), parent.end(), 0u);
      auto find = [&](uint32_t x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
      };
      auto indexOf = [&](uint32_t f) {
        return uint32_t(std::lower_bound(local.begin(), local.end(), f) - local.begin());
      };
      for (uint32_t f : local) {
        const uint32_t b = start[f], n = start[f + 1] - b;
        uint32_t k = 0;
        while (fv[b + k] != v) ++k;
        for (uint32_t w : {fv[b + (k + 1) % n], fv[b + (k + n - 1) % n]}) {
          const auto [s0, s1] = sidesOf(edgeKey(v, w));
          if (s1 - s0 != 2) continue;
          const uint32_t x = find(indexOf(sides[s0].face)), y = find(indexOf(sides[s0 + 1].face));
          if (x != y) parent[x] = y;
        }
      }
      uint32_t roots = 0;
      for (uint32_t i = 0; i < local.size(); ++i) roots += find(i) == i;
      if (roots > 1) ++s.nonmanifoldVertices;
    }
  }

  // Duplicate faces: same sorted vertex list as an earlier face.
  {
    std::vector<std::vector<uint32_t>> keys(nF);
    for (uint32_t f = 0; f < nF; ++f) {
      keys[f].assign(fv.begin() + start[f], fv.begin() + start[f + 1]);
      std::sort(keys[f].begin(), keys[f].end());
    }
    std::sort(keys.begin(), keys.end());
    for (uint32_t f = 1; f < nF; ++f) s.duplicateFaces += keys[f] == keys[f - 1];
  }

  // Zero-area faces (geometric degeneracy, not counted by meshstats.py).
  {
    Vec3d lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    for (uint32_t v : fv) {
      const Vec3d& p = soup.positions[v];
      lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
      hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
    }
    const double diag2 = nF ? dot(hi - lo, hi - lo) : 0;
    for (uint32_t f = 0; f < nF; ++f) {
      Vec3d area;
      const uint32_t b = start[f], n = start[f + 1] - b;
      for (uint32_t k = 0; k < n; ++k)
        area += cross(soup.positions[fv[b + k]], soup.positions[fv[b + (k + 1) % n]]);
      if (norm(area) * 0.5 <= 1e-12 * diag2) ++s.zeroAreaFaces;
    }
  }

  const std::vector<TJunction> junctions = findTJunctions(soup.positions, boundaryEdges);
  s.tjunctions = countTJunctionVertices(junctions);
  s.tjunctionsOnLongEdges = countTJunctionVertices(junctions, /*longEdgesOnly=*/true);
  return s;
}

nlohmann::json toJson(const MeshStats& s) {
  nlohmann::json valences = nlohmann::json::object();
  for (const auto& [k, n] : s.interiorValences) valences[std::to_string(k)] = n;
  return {
      {"vertices", s.vertices},
      {"faces", s.faces},
      {"quads", s.quads},
      {"triangles", s.triangles},
      {"ngons", s.ngons},
      {"irregular_interior", s.irregularInterior},
      {"irregular_boundary", s.irregularBoundary},
      {"boundary_loops", s.boundaryLoops},
      {"nonmanifold_edges", s.nonmanifoldEdges},
      {"nonmanifold_vertices", s.nonmanifoldVertices},
      {"tjunctions", s.tjunctions},
      {"tjunctions_on_long_edges", s.tjunctionsOnLongEdges},
      {"components", s.components},
      {"euler", s.euler},
      {"degenerate_faces", s.degenerateFaces},
      {"duplicate_faces", s.duplicateFaces},
      {"vertices_in_file", s.verticesInFile},
      {"unreferenced_vertices", s.unreferencedVertices},
      {"edges", s.edges},
      {"boundary_edges", s.boundaryEdges},
      {"interior_vertices", s.interiorVertices},
      {"boundary_vertices", s.boundaryVertices},
      {"max_face_degree", s.maxFaceDegree},
      {"inconsistent_edges", s.inconsistentEdges},
      {"zero_area_faces", s.zeroAreaFaces},
      {"interior_valences", valences},
  };
}

nlohmann::json toJson(const MeshBuildReport& r) {
  return {
      {"dropped_faces", r.droppedFaces},
      {"collapsed_corners", r.collapsedCorners},
      {"nonmanifold_edges", r.nonmanifoldEdges},
      {"inconsistent_edges", r.inconsistentEdges},
      {"opened_edge_sides", r.openedEdgeSides},
      {"split_vertices", r.splitVertices},
      {"unreferenced_vertices", r.unreferencedVertices},
  };
}

}  // namespace rectatlas::core
