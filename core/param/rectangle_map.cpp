// Paper §5, "Parametrization": rectangular patches onto [0,m] x [0,n] (see rectangle_map.h).
#include "rectatlas/core/param/rectangle_map.h"

#include <Eigen/Sparse>
#include <Eigen/SparseLU>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <memory>
#include <thread>
#include <utility>

#include "rectatlas/core/check.h"
#include "rectatlas/core/mesh_measure.h"
#include "rectatlas/core/param/symmetric_dirichlet.h"
#include "rectatlas/core/union_find.h"

namespace rectatlas::core::param {

const char* toString(PatchMapKind kind) {
  switch (kind) {
    case PatchMapKind::Rectangle: return "rectangle";
    case PatchMapKind::BoundingSquare: return "bounding_square";
    case PatchMapKind::NonEmbeddable: return "non_embeddable";
  }
  return "?";
}

namespace {

double signedArea(const Vec2d& a, const Vec2d& b, const Vec2d& c) {
  return 0.5 * ((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x));
}

// Interior angle at a of the 3D triangle (a, b, c); NaN when degenerate.
double angleAt(const Vec3d& a, const Vec3d& b, const Vec3d& c) {
  const Vec3d u = b - a, v = c - a;
  const double nu = norm(u), nv = norm(v);
  if (!(nu > 0) || !(nv > 0)) return std::nan("");
  return std::atan2(norm(cross(u, v)), dot(u, v));
}

// The factorized harmonic system of one patch (its matrix depends on its triangles, its fixed
// vertices and the weights, not on where the boundary lies): kept by the MapCache, so that a
// later solve on the same triangles and fixed vertices (other sides: another fill round, pass 2)
// only builds its right-hand side and solves, with the same numbers as a new factorization.
struct HarmonicFactor {
  bool valid = false, ok = false;  // ok: the factorization succeeded
  std::vector<std::array<uint32_t, 3>> tris;
  std::vector<uint8_t> fixed;
  std::vector<int32_t> unknown;
  // The right-hand side's terms w uv[j] of row `row`, in the order the system adds them.
  struct Term {
    int32_t row;
    uint32_t j;
    double w;
  };
  std::vector<Term> terms;
  std::unique_ptr<Eigen::SparseLU<Eigen::SparseMatrix<double>>> lu;
};

// x of the factorized system for the boundary in uv; false if the solve failed.
bool solveFactored(const HarmonicFactor& F, uint32_t firstVertex, uint32_t vertexCount,
                   std::vector<Vec2d>& uv) {
  const int32_t unknowns = static_cast<int32_t>(F.lu->rows());
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(unknowns, 2);
  for (const HarmonicFactor::Term& t : F.terms) {
    rhs(t.row, 0) += t.w * uv[firstVertex + t.j].x;
    rhs(t.row, 1) += t.w * uv[firstVertex + t.j].y;
  }
  const Eigen::MatrixXd x = F.lu->solve(rhs);
  if (F.lu->info() != Eigen::Success || !x.allFinite()) return false;
  for (uint32_t i = 0; i < vertexCount; ++i)
    if (F.unknown[i] >= 0) uv[firstVertex + i] = {x(F.unknown[i], 0), x(F.unknown[i], 1)};
  return true;
}

// Solves the harmonic map of one patch: `fixed` marks boundary local vertices (their uv set),
// the others get the weighted average of their neighbours. Returns false if the solve failed.
// With `factor`: reuses it when it was made for the same triangles and fixed vertices, else
// makes it.
bool solveInterior(const std::vector<std::array<uint32_t, 3>>& tris, uint32_t firstTri,
                   uint32_t triCount, uint32_t firstVertex, uint32_t vertexCount,
                   const std::vector<Vec3d>& pos, const std::vector<uint8_t>& fixed,
                   bool meanValue, std::vector<Vec2d>& uv, HarmonicFactor* factor = nullptr) {
  if (factor && factor->valid && factor->fixed == fixed &&
      std::equal(factor->tris.begin(), factor->tris.end(), tris.begin() + firstTri,
                 tris.begin() + firstTri + triCount) &&
      factor->tris.size() == triCount)
    return factor->ok && solveFactored(*factor, firstVertex, vertexCount, uv);
  std::vector<int32_t> unknown(vertexCount, -1);
  int32_t unknowns = 0;
  for (uint32_t i = 0; i < vertexCount; ++i)
    if (!fixed[i]) unknown[i] = unknowns++;
  if (unknowns == 0) return true;
  // Floater: the angle at i in a triangle contributes tan(angle / 2) / |x_i - x_j| to both edges
  // of i in it. A row (an unknown vertex) with one degenerate triangle or zero-length edge in its
  // star (unwelded input: a vertex coincident with a neighbour, e.g. fg_a4f_tanker) takes uniform
  // weights over its whole row: a tiny or infinite weight on one edge next to O(1 / length) on
  // the others leaves the system numerically singular and its solution flipped, while any
  // positive weights per row keep the Tutte-Floater embedding.
  // "Zero" is relative: an edge shorter than kDegenerateEdge times the longest one of its star
  // (coincident up to rounding) would get a weight of ~1e16 that glues its ends to one UV.
  constexpr double kDegenerateEdge = 1e-8;
  std::vector<std::array<double, 2>> weight(size_t(triCount) * 3, {1.0, 1.0});
  std::vector<uint8_t> uniformRow(unknowns, meanValue ? 0 : 1);
  std::vector<double> longest(meanValue ? unknowns : 0, 0.0);
  if (meanValue)
    for (uint32_t t = firstTri; t < firstTri + triCount; ++t)
      for (int c = 0; c < 3; ++c) {
        const uint32_t i = tris[t][c] - firstVertex;
        if (fixed[i]) continue;
        for (int d = 1; d <= 2; ++d)
          longest[unknown[i]] = std::max(longest[unknown[i]],
                                         norm(pos[tris[t][(c + d) % 3] - firstVertex] - pos[i]));
      }
  if (meanValue)
    for (uint32_t t = firstTri; t < firstTri + triCount; ++t)
      for (int c = 0; c < 3; ++c) {
        const uint32_t i = tris[t][c] - firstVertex;
        if (fixed[i]) continue;
        const Vec3d& pi = pos[i];
        const uint32_t j1 = tris[t][(c + 1) % 3] - firstVertex, j2 = tris[t][(c + 2) % 3] - firstVertex;
        const double angle = angleAt(pi, pos[j1], pos[j2]);
        const double half = std::tan(0.5 * angle);
        const double l1 = norm(pos[j1] - pi), l2 = norm(pos[j2] - pi);
        auto& w = weight[size_t(t - firstTri) * 3 + c];
        w = {half / l1, half / l2};
        // A sliver (three nearly collinear or coincident corners, e.g. fg_a4f_tanker) gives an
        // angle near 0 or pi: a weight near 0 or ~1e16, as bad as a zero-length edge.
        const double l3 = norm(pos[j2] - pos[j1]);
        const double doubleArea = norm(cross(pos[j1] - pi, pos[j2] - pi));
        const double l = std::max({l1, l2, l3});
        if (!(std::min(l1, l2) > kDegenerateEdge * longest[unknown[i]]) ||
            !(doubleArea > kDegenerateEdge * l * l))
          uniformRow[unknown[i]] = 1;
        for (double x : w)
          if (!(x > 0) || !std::isfinite(x)) uniformRow[unknown[i]] = 1;
      }
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(size_t(triCount) * 9);
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(unknowns, 2);
  std::vector<HarmonicFactor::Term> terms;
  for (uint32_t t = firstTri; t < firstTri + triCount; ++t) {
    for (int c = 0; c < 3; ++c) {
      const uint32_t i = tris[t][c] - firstVertex;
      if (fixed[i]) continue;
      const int32_t row = unknown[i];
      for (int d = 1; d <= 2; ++d) {
        const uint32_t j = tris[t][(c + d) % 3] - firstVertex;
        const double w = uniformRow[row] ? 1.0 : weight[size_t(t - firstTri) * 3 + c][d - 1];
        entries.emplace_back(row, row, w);
        if (fixed[j]) {
          rhs(row, 0) += w * uv[firstVertex + j].x;
          rhs(row, 1) += w * uv[firstVertex + j].y;
          if (factor) terms.push_back({row, j, w});
        } else {
          entries.emplace_back(row, unknown[j], -w);
        }
      }
    }
  }
  Eigen::SparseMatrix<double> A(unknowns, unknowns);
  A.setFromTriplets(entries.begin(), entries.end());
  A.makeCompressed();
  auto owned = std::make_unique<Eigen::SparseLU<Eigen::SparseMatrix<double>>>();
  Eigen::SparseLU<Eigen::SparseMatrix<double>>& lu = *owned;
  lu.analyzePattern(A);
  lu.factorize(A);
  const bool ok = lu.info() == Eigen::Success;
  if (factor) {
    factor->valid = true;
    factor->ok = ok;
    factor->tris.assign(tris.begin() + firstTri, tris.begin() + firstTri + triCount);
    factor->fixed = fixed;
    factor->unknown = unknown;
    factor->terms = std::move(terms);
    factor->lu = ok ? std::move(owned) : nullptr;
    if (!ok) return false;
    return solveFactored(*factor, firstVertex, vertexCount, uv);
  }
  if (!ok) return false;
  const Eigen::MatrixXd x = lu.solve(rhs);
  if (lu.info() != Eigen::Success || !x.allFinite()) return false;
  for (uint32_t i = 0; i < vertexCount; ++i)
    if (!fixed[i]) uv[firstVertex + i] = {x(unknown[i], 0), x(unknown[i], 1)};
  return true;
}

// The point at fraction f of the way round the circle inscribed in a k x k square,
// counter-clockwise from its bottom: a strictly convex boundary, so no triangle of three boundary
// vertices is degenerate (a square's side would make those of a quad with four boundary corners
// collinear).
Vec2d onInscribedCircle(double f, double k) {
  const double a = 2 * 3.14159265358979323846 * f - 0.5 * 3.14159265358979323846;
  return {0.5 * k * (1 + std::cos(a)), 0.5 * k * (1 + std::sin(a))};
}

// Where each of the edges of lengths `len` starts along their chain, as a fraction of the chain:
// by 3D length, but every edge gets at least kMinEdgeShare of the mean edge length (uniform when
// the chain has zero length). Unwelded input (coincident vertices, e.g. fg_testpilot) has
// zero-length boundary edges: spread by pure length, two boundary vertices would get one UV and
// the triangles between them zero area (Tutte-Floater needs the boundary mapped one-to-one onto
// the convex polygon).
constexpr double kMinEdgeShare = 1e-2;
std::vector<double> startFractions(const std::vector<double>& len) {
  const size_t count = len.size();
  double total = 0;
  for (double l : len) total += l;
  const double floor = kMinEdgeShare * total / double(count ? count : 1);
  std::vector<double> w(count);
  double sum = 0;
  for (size_t j = 0; j < count; ++j) sum += w[j] = std::max(len[j], floor);
  std::vector<double> start(count);
  double along = 0;
  for (size_t j = 0; j < count; ++j) {
    start[j] = sum > 0 ? along / sum : double(j) / double(count);
    along += w[j];
  }
  return start;
}

// Per layout arc: the first of its count + 1 vertex slots (arc vertex j, in arc direction).
std::vector<uint32_t> arcSlots(const layout::PatchLayout& L) {
  std::vector<uint32_t> base(L.arcs.size() + 1, 0);
  for (size_t a = 0; a < L.arcs.size(); ++a) base[a + 1] = base[a] + L.arcs[a].count + 1;
  return base;
}

// Whether the closed polygon crosses or touches itself (two non-adjacent edges meet). O(n^2).
bool selfOverlapping(const std::vector<Vec2d>& ring) {
  const size_t n = ring.size();
  auto orient = [](const Vec2d& a, const Vec2d& b, const Vec2d& c) {
    const double v = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
    return (v > 0) - (v < 0);
  };
  for (size_t i = 0; i < n; ++i) {
    const Vec2d &a = ring[i], &b = ring[(i + 1) % n];
    for (size_t j = i + 2; j < n; ++j) {
      if (i == 0 && j == n - 1) continue;  // adjacent through the wrap
      const Vec2d &c = ring[j], &d = ring[(j + 1) % n];
      const int o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
      if (o1 != o2 && o3 != o4) return true;
      if (o1 == 0 && o2 == 0 && o3 == 0 && o4 == 0 &&  // collinear: overlapping extents
          std::max(std::min(a.x, b.x), std::min(c.x, d.x)) <= std::min(std::max(a.x, b.x), std::max(c.x, d.x)) &&
          std::max(std::min(a.y, b.y), std::min(c.y, d.y)) <= std::min(std::max(a.y, b.y), std::max(c.y, d.y)))
        return true;
    }
  }
  return false;
}

// Counters of one patch; the maps' totals are their sums in patch order.
struct Counts {
  uint32_t boundingSquare = 0, nonEmbeddable = 0, collapsedTriangles = 0, flipped = 0;
  uint32_t diagonalsSwapped = 0, foldDiagonalsSwapped = 0, liftedSideVertices = 0;
  uint32_t diagonalsByMips = 0, freeBoundaryPatches = 0, freeBoundaryReverted = 0;
  uint32_t distortionSkipped = 0, distortionUnconverged = 0;
  uint64_t distortionIterations = 0;
  uint32_t slideRevertedPatches = 0;
  uint32_t reusedFirstPass = 0;  // pass 2: rectangles copied from pass 1 (all arcs sliding)
  uint32_t pinnedSideVertices = 0;
};

void addCounts(RectangleMaps& R, const Counts& c) {
  R.boundingSquare += c.boundingSquare;
  R.nonEmbeddable += c.nonEmbeddable;
  R.collapsedTriangles += c.collapsedTriangles;
  R.flipped += c.flipped;
  R.diagonalsSwapped += c.diagonalsSwapped;
  R.foldDiagonalsSwapped += c.foldDiagonalsSwapped;
  R.liftedSideVertices += c.liftedSideVertices;
  R.diagonalsByMips += c.diagonalsByMips;
  R.freeBoundaryPatches += c.freeBoundaryPatches;
  R.freeBoundaryReverted += c.freeBoundaryReverted;
  R.distortionSkipped += c.distortionSkipped;
  R.distortionUnconverged += c.distortionUnconverged;
  R.distortionIterations += c.distortionIterations;
  R.slideRevertedPatches += c.slideRevertedPatches;
  R.reusedFirstPass += c.reusedFirstPass;
  R.pinnedSideVertices += c.pinnedSideVertices;
}

// The local vertices and the starting triangulation (shorter 3D diagonal) of every patch: the
// same in every pass, built once, sequentially (the vertex numbering is in patch order).
struct Topology {
  RectangleMaps base;             // ranges, vertexOf, triangles, faceDiagonal, faceCornerVertex
  std::vector<uint32_t> localOf;  // per face halfedge: the local vertex of its tail
  std::vector<uint8_t> disk;      // per patch: a disk once cut along its graph edges
};

Topology buildTopology(const LayoutResult& layout) {
  const HalfedgeMesh& mesh = layout.layoutMesh.mesh();
  const layout::PatchLayout& L = layout.patches;
  Topology T;
  RectangleMaps& R = T.base;
  R.faceDiagonal.assign(mesh.faceCount(), 0);
  R.faceCornerVertex.assign(mesh.faceCount(), {kInvalidIndex, kInvalidIndex, kInvalidIndex,
                                               kInvalidIndex});
  // Face corners (halfedges of faces, by their tail) joined around their vertex across edges
  // that are not in the layout graph: the classes are the local vertices.
  UnionFind corners(mesh.halfedgeCount());
  for (uint32_t h = 0; h < mesh.halfedgeCount(); ++h) {
    const HalfedgeId he(h);
    if (mesh.isBoundary(he)) continue;
    const HalfedgeId p = mesh.prev(he);
    if (L.edgeInGraph[HalfedgeMesh::edge(p).idx]) continue;
    corners.unite(h, HalfedgeMesh::twin(p).idx);
  }
  std::vector<uint32_t> rootLocal(mesh.halfedgeCount(), kInvalidIndex);
  T.localOf.assign(mesh.halfedgeCount(), kInvalidIndex);
  T.disk.assign(L.patches.size(), 0);
  R.patches.resize(L.patches.size());
  for (uint32_t pi = 0; pi < L.patches.size(); ++pi) {
    const layout::Patch& patch = L.patches[pi];
    PatchMap& P = R.patches[pi];
    P.firstVertex = static_cast<uint32_t>(R.vertexOf.size());
    P.firstTriangle = static_cast<uint32_t>(R.triangles.size());
    uint32_t halfedges = 0, innerHalfedges = 0;
    for (uint32_t k = patch.firstFace; k < patch.firstFace + patch.faceCount; ++k) {
      const FaceId f(L.faces[k]);
      RA_CHECK_EQ(mesh.degree(f), 4u);  // the layout mesh is pure-quad (refinement.h)
      std::array<uint32_t, 4> local{};
      std::array<Vec3d, 4> p{};
      int c = 0;
      mesh.forEachHalfedge(f, [&](HalfedgeId h) {
        const uint32_t root = corners.find(h.idx);
        if (rootLocal[root] == kInvalidIndex) {
          rootLocal[root] = static_cast<uint32_t>(R.vertexOf.size());
          R.vertexOf.push_back(mesh.tail(h).idx);
        }
        local[c] = T.localOf[h.idx] = rootLocal[root];
        p[c] = mesh.position(mesh.tail(h));
        ++c;
        ++halfedges;
        if (!L.edgeInGraph[HalfedgeMesh::edge(h).idx]) ++innerHalfedges;
      });
      R.faceCornerVertex[f.idx] = local;
      const uint8_t diagonal = norm(p[1] - p[3]) < norm(p[0] - p[2]) ? 1 : 0;
      R.faceDiagonal[f.idx] = diagonal;
      const int a = diagonal;
      R.triangles.push_back({local[a], local[a + 1], local[(a + 2) % 4]});
      R.triangles.push_back({local[a], local[(a + 2) % 4], local[(a + 3) % 4]});
      R.triangleFace.push_back(f.idx);
      R.triangleFace.push_back(f.idx);
    }
    P.vertexCount = static_cast<uint32_t>(R.vertexOf.size()) - P.firstVertex;
    P.triangleCount = static_cast<uint32_t>(R.triangles.size()) - P.firstTriangle;
    // Euler characteristic of the patch cut along its graph edges: 1 for a disk.
    const int64_t edges = innerHalfedges / 2 + (halfedges - innerHalfedges);
    const int64_t chi = int64_t(P.vertexCount) - edges + int64_t(patch.faceCount);
    T.disk[pi] = chi == 1 && patch.loopCount == 1;
  }
  R.uv.assign(R.vertexOf.size(), Vec2d{0, 0});
  return T;
}

}  // namespace

namespace {
// One patch's map as a call left it (MapCache), with its key: the patch's side lengths.
struct CacheEntry {
  std::vector<int32_t> lengths;  // a rectangle: sizes.length of its half-arcs, in side order
  double scale = 0;              // any other patch: RectangleMapOptions::texelsPerUnit
  bool held = false;             // a probe held it at its harmonic start (uv is that start)
  double startEnergy = std::nan("");  // patchEnergy of its harmonic start (probes' rectangles)
  PatchMap map;
  Counts counts;
  std::vector<Vec2d> uv;
  std::vector<std::array<uint32_t, 3>> triangles;
  std::vector<uint8_t> diagonal, fixed;  // per patch face; per patch vertex (PatchOutcome)
};
}  // namespace

struct MapCache::Impl {
  const LayoutResult* layout = nullptr;
  size_t patchCount = 0, faceCount = 0;
  // The options the entries were mapped with (those a patch's map depends on).
  bool meanValueWeights = true, minimizeDistortion = true, slideSides = true, freeBoundary = true;
  uint32_t maxIterations = 0;
  double relativeTolerance = 0, distortionTexelsPerUnit = 0;
  std::unique_ptr<Topology> topology;
  // Per patch: its harmonic systems with mean-value weights ([1]) and uniform ones ([0]).
  std::vector<std::array<HarmonicFactor, 2>> factors;
  std::vector<std::vector<CacheEntry>> entries;  // per patch, at most kEntries
  std::vector<uint8_t> next;                     // per patch: the entry to replace next
  static constexpr size_t kEntries = 4;
};

MapCache::MapCache() : impl(std::make_unique<Impl>()) {}
MapCache::~MapCache() = default;

namespace {

// The cache made ready for a call on `layout` with `options`: emptied if either differs.
MapCache::Impl& prepareCache(MapCache& cache, const LayoutResult& layout,
                             const RectangleMapOptions& options) {
  MapCache::Impl& C = *cache.impl;
  const DistortionOptions& d = options.distortion;
  const bool same = C.layout == &layout && C.patchCount == layout.patches.patches.size() &&
                    C.faceCount == layout.layoutMesh.mesh().faceCount() &&
                    C.meanValueWeights == options.meanValueWeights &&
                    C.minimizeDistortion == options.minimizeDistortion &&
                    C.slideSides == options.slideSides && C.freeBoundary == options.freeBoundary &&
                    C.maxIterations == d.maxIterations &&
                    C.relativeTolerance == d.relativeTolerance &&
                    C.distortionTexelsPerUnit == d.texelsPerUnit;
  if (same) return C;
  if (C.layout != &layout || C.patchCount != layout.patches.patches.size() ||
      C.faceCount != layout.layoutMesh.mesh().faceCount()) {
    C.topology.reset();
    C.factors.clear();
    C.factors.resize(layout.patches.patches.size());
  }
  C.layout = &layout;
  C.patchCount = layout.patches.patches.size();
  C.faceCount = layout.layoutMesh.mesh().faceCount();
  C.meanValueWeights = options.meanValueWeights;
  C.minimizeDistortion = options.minimizeDistortion;
  C.slideSides = options.slideSides;
  C.freeBoundary = options.freeBoundary;
  C.maxIterations = d.maxIterations;
  C.relativeTolerance = d.relativeTolerance;
  C.distortionTexelsPerUnit = d.texelsPerUnit;
  C.entries.assign(C.patchCount, {});
  C.next.assign(C.patchCount, 0);
  return C;
}

// Patch p's key (CacheEntry::lengths, scale).
void patchKey(const LayoutResult& layout, const sizing::SizingResult& sizes,
              const RectangleMapOptions& options, const Topology& T, uint32_t p,
              std::vector<int32_t>& lengths, double& scale) {
  const layout::PatchLayout& L = layout.patches;
  const layout::Patch& patch = L.patches[p];
  lengths.clear();
  scale = 0;
  if (!(T.disk[p] && patch.rectangular())) {
    scale = options.texelsPerUnit;
    return;
  }
  for (uint32_t s = patch.firstSide; s < patch.firstSide + patch.sideCount; ++s)
    for (uint32_t i = L.sides[s].firstArc; i < L.sides[s].firstArc + L.sides[s].arcCount; ++i)
      lengths.push_back(sizes.length[i]);
}

CacheEntry* findEntry(MapCache::Impl& C, uint32_t p, const std::vector<int32_t>& lengths,
                      double scale) {
  for (CacheEntry& e : C.entries[p])
    if (e.scale == scale && e.lengths == lengths) return &e;
  return nullptr;
}

// Patch p of R (its map, uv and triangle ranges, its faces' diagonals) into `e`, or back.
void storeEntry(const LayoutResult& layout, const RectangleMaps& R, uint32_t p, CacheEntry& e) {
  const PatchMap& P = R.patches[p];
  const layout::Patch& patch = layout.patches.patches[p];
  e.map = P;
  e.uv.assign(R.uv.begin() + P.firstVertex, R.uv.begin() + P.firstVertex + P.vertexCount);
  e.triangles.assign(R.triangles.begin() + P.firstTriangle,
                     R.triangles.begin() + P.firstTriangle + P.triangleCount);
  e.diagonal.resize(patch.faceCount);
  for (uint32_t k = 0; k < patch.faceCount; ++k)
    e.diagonal[k] = R.faceDiagonal[layout.patches.faces[patch.firstFace + k]];
}

void copyEntry(const LayoutResult& layout, const CacheEntry& e, uint32_t p, RectangleMaps& R) {
  PatchMap& P = R.patches[p];
  P = e.map;
  std::copy(e.uv.begin(), e.uv.end(), R.uv.begin() + P.firstVertex);
  std::copy(e.triangles.begin(), e.triangles.end(), R.triangles.begin() + P.firstTriangle);
  const layout::Patch& patch = layout.patches.patches[p];
  for (uint32_t k = 0; k < patch.faceCount; ++k)
    R.faceDiagonal[layout.patches.faces[patch.firstFace + k]] = e.diagonal[k];
}

// What one pass does with every patch.
struct Pass {
  const std::vector<double>* synced = nullptr;  // per arc slot: fraction (NaN: by 3D length)
  const std::vector<uint8_t>* slideArc = nullptr;  // per arc: its side vertices slide
  bool collect = false;         // record the slid fractions (pass 1)
  bool chooseDiagonals = false;  // each quad's diagonal of lower MIPS at the end (last pass)
  double probeEnergy = -1;      // >= 0: rectangles lowered only above this harmonic energy
  // Non-rectangular disks are mapped the same in every pass (no side to slide or sync): copied
  // from this one when given.
  const RectangleMaps* reuse = nullptr;
  const std::vector<Counts>* reuseCounts = nullptr;
  // Probes read and write it; a pass that collects (the full map's pass 1) reads it.
  MapCache::Impl* cache = nullptr;
  MapCache::Impl* factors = nullptr;  // every pass: the harmonic factorizations
};

// MIPS (s1/s2 + s2/s1) of triangle (a, b, c) from its 3D frame to its UV; +inf when either has
// no area.
double triangleMips(const Vec3d& p0, const Vec3d& p1, const Vec3d& p2, const Vec2d& q0,
                    const Vec2d& q1, const Vec2d& q2) {
  const Vec2d u1{q1.x - q0.x, q1.y - q0.y}, u2{q2.x - q0.x, q2.y - q0.y};
  if (!(u1.x * u2.y - u1.y * u2.x > 0)) return HUGE_VAL;
  const MapJacobian J = mapJacobian(p1 - p0, p2 - p0, u1, u2);
  return J.valid ? J.frobenius2() / J.det() : HUGE_VAL;
}

// With every vertex placed, each quad of an embeddable patch takes the diagonal whose two
// triangles have the lower MIPS sum, provided both stay strictly positive (the vertices do not
// move, so no triangle flips). Small patches have most triangles on three side vertices, fixed:
// there the diagonal is the only freedom left (vox_bunny_9k: two thirds of its triangles), and
// the other diagonal avoids a 3D sliver.
void chooseDiagonalsByMips(const LayoutResult& layout, uint32_t pi, RectangleMaps& R,
                           Counts& counts) {
  const HalfedgeMesh& mesh = layout.layoutMesh.mesh();
  const layout::PatchLayout& L = layout.patches;
  const PatchMap& P = R.patches[pi];
  const layout::Patch& patch = L.patches[pi];
  for (uint32_t k = 0; k < patch.faceCount; ++k) {
    const uint32_t f = L.faces[patch.firstFace + k];
    const auto& local = R.faceCornerVertex[f];
    Vec3d p[4];
    Vec2d q[4];
    for (int c = 0; c < 4; ++c) {
      p[c] = mesh.position(VertexId(R.vertexOf[local[c]]));
      q[c] = R.uv[local[c]];
    }
    auto cost = [&](int a) {
      const int b = a + 1, c = (a + 2) % 4, d = (a + 3) % 4;
      return triangleMips(p[a], p[b], p[c], q[a], q[b], q[c]) +
             triangleMips(p[a], p[c], p[d], q[a], q[c], q[d]);
    };
    const int now = R.faceDiagonal[f], other = 1 - now;
    const double area = std::max(1e-12, 1e-9 * double(P.m) * P.n);
    const int b = other + 1, c = (other + 2) % 4, d = (other + 3) % 4;
    if (!(signedArea(q[other], q[b], q[c]) > area && signedArea(q[other], q[c], q[d]) > area))
      continue;
    if (!(cost(other) < cost(now))) continue;
    R.faceDiagonal[f] = static_cast<uint8_t>(other);
    R.triangles[P.firstTriangle + 2 * k] = {local[other], local[b], local[c]};
    R.triangles[P.firstTriangle + 2 * k + 1] = {local[other], local[c], local[d]};
    ++counts.diagonalsByMips;
  }
}

// Sliding side vertices of a triangle degenerate in 3D that holds another side vertex: they keep
// their place (keep = 3; returns how many). Such a triangle has no energy (symmetric_dirichlet.h:
// too degenerate to count), only the line search's positivity, which lets its UV area shrink by
// 0.9 of the way to zero at every step: a side vertex pulled by its other triangles slides onto
// its neighbour, and the two get one UV though their 3D edge has length (fg_a4f_tanker: a
// visible cut's edge collapsed onto the corner of the x1 cut next to it, which the seam check
// then read as that cut's). Degenerate: zero area for the energy (at most 1e-12 of the patch's
// largest triangle) or a sliver (twice the area at most 1e-8 of its longest edge squared).
uint32_t pinSideVerticesOfDegenerateTriangles(const RectangleMaps& R, const PatchMap& P,
                                              const std::vector<Vec3d>& pos,
                                              std::vector<uint8_t>& keep) {
  std::vector<double> area(P.triangleCount), longest(P.triangleCount);
  double maxArea = 0;
  for (uint32_t t = 0; t < P.triangleCount; ++t) {
    const auto& tri = R.triangles[P.firstTriangle + t];
    const Vec3d &a = pos[tri[0] - P.firstVertex], &b = pos[tri[1] - P.firstVertex],
                &c = pos[tri[2] - P.firstVertex];
    area[t] = 0.5 * norm(cross(b - a, c - a));
    longest[t] = std::max({norm(b - a), norm(c - b), norm(a - c)});
    maxArea = std::max(maxArea, area[t]);
  }
  uint32_t pinned = 0;
  for (uint32_t t = 0; t < P.triangleCount; ++t) {
    if (area[t] > 1e-12 * maxArea && 2 * area[t] > 1e-8 * longest[t] * longest[t]) continue;
    const auto& tri = R.triangles[P.firstTriangle + t];
    uint32_t onSide = 0;
    for (uint32_t v : tri) onSide += keep[v - P.firstVertex] != 0;
    if (onSide < 2) continue;
    for (uint32_t v : tri) {
      uint8_t& k = keep[v - P.firstVertex];
      if (k == 1 || k == 2) k = 3, ++pinned;
    }
  }
  return pinned;
}

// A side vertex's place at the end of pass 1: its arc slot and its fraction of the arc.
struct SlidFraction {
  uint32_t slot = 0;
  double fraction = 0;
};

// Pass 1: where each side vertex of rectangle pi (not a lifted chord end: fixed[v] = 0) ended,
// as its arc slot and its fraction of the half-arc.
void collectFractions(const LayoutResult& layout, const sizing::SizingResult& sizes,
                      const Topology& T, const std::vector<uint32_t>& slotBase, uint32_t pi,
                      const RectangleMaps& R, const std::vector<uint8_t>& fixed,
                      std::vector<SlidFraction>& fractions) {
  const layout::PatchLayout& L = layout.patches;
  const layout::Patch& patch = L.patches[pi];
  const PatchMap& P = R.patches[pi];
  if (P.kind != PatchMapKind::Rectangle) return;
  auto localOfTail = [&](uint32_t h) { return T.localOf[h] - P.firstVertex; };
  const Vec2d cornerUv[4] = {{0, 0}, {double(P.m), 0}, {double(P.m), double(P.n)},
                             {0, double(P.n)}};
  const Vec2d dir[4] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
  for (int sd = 0; sd < 4; ++sd) {
    const layout::PatchSide& side = L.sides[patch.firstSide + sd];
    uint32_t k = side.first;
    double offset = 0;
    for (uint32_t i = side.firstArc; i < side.firstArc + side.arcCount; ++i) {
      const uint32_t arc = L.sideArcs[i] / 2, count = L.arcs[arc].count;
      const bool against = L.sideArcs[i] & 1;
      for (uint32_t j = 0; j < count; ++j, ++k) {
        if (j == 0) continue;
        const uint32_t v = localOfTail(L.loopHalfedges[k]);
        if (!fixed[v]) continue;  // a lifted chord end
        const Vec2d q = R.uv[P.firstVertex + v];
        const double along = (q.x - cornerUv[sd].x) * dir[sd].x + (q.y - cornerUv[sd].y) * dir[sd].y;
        const double f = (along - offset) / sizes.length[i];
        const uint32_t slot = slotBase[arc] + (against ? count - j : j);
        fractions.push_back({slot, against ? 1 - f : f});
      }
      offset += sizes.length[i];
    }
  }
}

// What mapOnePatch leaves for the cache (MapCache): whether a probe held the rectangle at its
// harmonic start (its patchEnergy there, NaN when not computed, at most probeEnergy), and the
// boundary marks of its vertices (a lifted chord end is 0).
struct PatchOutcome {
  bool held = false;
  double startEnergy = std::nan("");
  std::vector<uint8_t> fixed;
};

// Patch p of one pass. Writes only p's entries of R (its PatchMap, its uv and triangle ranges,
// its faces' diagonals), its counts and the fractions it slid to (slot, fraction): patches can
// run in parallel, and the result does not depend on their order.
void mapOnePatch(const LayoutResult& layout, const sizing::SizingResult& sizes,
                 const RectangleMapOptions& options, const Topology& T,
                 const std::vector<uint32_t>& slotBase, const Pass& pass, uint32_t pi,
                 RectangleMaps& R, Counts& counts,
                 std::vector<SlidFraction>& fractions, const Vec2d* harmonicStart,
                 PatchOutcome& outcome) {
  const HalfedgeMesh& mesh = layout.layoutMesh.mesh();
  const layout::PatchLayout& L = layout.patches;
  const layout::Patch& patch = L.patches[pi];
  PatchMap& P = R.patches[pi];
  const bool disk = T.disk[pi];
  // A rectangle all of whose arcs slide in this pass (none synced) has the same sides as in the
  // pass it would be reused from (pass 1: all sliding, none synced), so the same map: copied,
  // with its counts (the maps' counters are those of the maps), then its diagonals chosen.
  bool allSlide = pass.reuse && pass.slideArc && disk && patch.rectangular() &&
                  pass.reuse->patches[pi].flipped == 0;
  for (uint32_t s = patch.firstSide; allSlide && s < patch.firstSide + patch.sideCount; ++s) {
    const layout::PatchSide& side = L.sides[s];
    for (uint32_t i = side.firstArc; allSlide && i < side.firstArc + side.arcCount; ++i)
      allSlide = (*pass.slideArc)[L.sideArcs[i] / 2] != 0;
  }
  if (pass.reuse && (!(disk && patch.rectangular()) || allSlide)) {
    const PatchMap& Q = pass.reuse->patches[pi];
    P = Q;
    std::copy(pass.reuse->uv.begin() + Q.firstVertex,
              pass.reuse->uv.begin() + Q.firstVertex + Q.vertexCount, R.uv.begin() + P.firstVertex);
    std::copy(pass.reuse->triangles.begin() + Q.firstTriangle,
              pass.reuse->triangles.begin() + Q.firstTriangle + Q.triangleCount,
              R.triangles.begin() + P.firstTriangle);
    for (uint32_t k = patch.firstFace; k < patch.firstFace + patch.faceCount; ++k)
      R.faceDiagonal[L.faces[k]] = pass.reuse->faceDiagonal[L.faces[k]];
    counts = (*pass.reuseCounts)[pi];
    if (!allSlide) {
      counts.distortionIterations = 0;  // counted with the pass they come from
      return;
    }
    ++counts.reusedFirstPass;
    if (pass.chooseDiagonals) chooseDiagonalsByMips(layout, pi, R, counts);
    return;
  }
  const double scale = options.texelsPerUnit > 0 ? options.texelsPerUnit : 1;
  std::vector<Vec3d> pos(P.vertexCount);
  for (uint32_t i = 0; i < P.vertexCount; ++i)
    pos[i] = mesh.position(VertexId(R.vertexOf[P.firstVertex + i]));
  std::vector<uint8_t> fixed(P.vertexCount, 0), keep(P.vertexCount, 0);
  auto localOfTail = [&](uint32_t h) { return T.localOf[h] - P.firstVertex; };

  if (disk && patch.rectangular()) {
    P.kind = PatchMapKind::Rectangle;
    int32_t sideLength[4] = {0, 0, 0, 0};
    for (int s = 0; s < 4; ++s) {
      const layout::PatchSide& side = L.sides[patch.firstSide + s];
      for (uint32_t i = side.firstArc; i < side.firstArc + side.arcCount; ++i)
        sideLength[s] += sizes.length[i];
    }
    RA_CHECK_EQ(sideLength[0], sideLength[2]);  // rectangle constraints (§4.2) hold exactly
    RA_CHECK_EQ(sideLength[1], sideLength[3]);
    P.m = sideLength[0];
    P.n = sideLength[1];
    const Vec2d cornerUv[4] = {{0, 0}, {double(P.m), 0}, {double(P.m), double(P.n)},
                               {0, double(P.n)}};
    const Vec2d dir[4] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
    for (int s = 0; s < 4; ++s) {
      const layout::PatchSide& side = L.sides[patch.firstSide + s];
      uint32_t k = side.first;
      double offset = 0;
      for (uint32_t i = side.firstArc; i < side.firstArc + side.arcCount; ++i) {
        const uint32_t arc = L.sideArcs[i] / 2;
        const uint32_t count = L.arcs[arc].count;
        const bool slides = pass.slideArc && (*pass.slideArc)[arc];
        std::vector<double> len(count);
        for (uint32_t j = 0; j < count; ++j) {
          const HalfedgeId h(L.loopHalfedges[k + j]);
          len[j] = norm(mesh.position(mesh.head(h)) - mesh.position(mesh.tail(h)));
        }
        const std::vector<double> start = startFractions(len);
        const bool against = L.sideArcs[i] & 1;
        for (uint32_t j = 0; j < count; ++j, ++k) {
          const HalfedgeId h(L.loopHalfedges[k]);
          double f = start[j];
          if (pass.synced && j > 0) {
            const double g = (*pass.synced)[slotBase[arc] + (against ? count - j : j)];
            if (!std::isnan(g)) f = against ? 1 - g : g;
          }
          const double q = offset + sizes.length[i] * f;
          const uint32_t v = localOfTail(h.idx);
          R.uv[P.firstVertex + v] = {cornerUv[s].x + dir[s].x * q, cornerUv[s].y + dir[s].y * q};
          fixed[v] = 1;
          keep[v] = j == 0 || !slides ? 3 : (s % 2 == 0 ? 2 : 1);
        }
        offset += sizes.length[i];
      }
      RA_CHECK_EQ(k, side.first + side.count);
    }
  } else {
    // Bounding square of the perimeter (3D length times the texel scale).
    double perimeter = 0;
    for (uint32_t l = patch.firstLoop; l < patch.firstLoop + patch.loopCount; ++l)
      for (uint32_t k = L.loops[l].first; k < L.loops[l].first + L.loops[l].count; ++k) {
        const HalfedgeId h(L.loopHalfedges[k]);
        perimeter += norm(mesh.position(mesh.head(h)) - mesh.position(mesh.tail(h)));
      }
    const int32_t side = std::max<int32_t>(1, int32_t(std::lround(perimeter * scale / 4)));
    P.m = P.n = side;
    if (disk) {
      P.kind = PatchMapKind::BoundingSquare;
      ++counts.boundingSquare;
      const layout::PatchLoop& loop = L.loops[patch.firstLoop];
      std::vector<double> len(loop.count);
      for (uint32_t j = 0; j < loop.count; ++j) {
        const HalfedgeId h(L.loopHalfedges[loop.first + j]);
        len[j] = norm(mesh.position(mesh.head(h)) - mesh.position(mesh.tail(h)));
      }
      const std::vector<double> start = startFractions(len);
      for (uint32_t j = 0; j < loop.count; ++j) {
        const HalfedgeId h(L.loopHalfedges[loop.first + j]);
        const uint32_t v = localOfTail(h.idx);
        R.uv[P.firstVertex + v] = onInscribedCircle(start[j], side);
        fixed[v] = 1;
      }
    } else {
      P.kind = PatchMapKind::NonEmbeddable;
      ++counts.nonEmbeddable;
      for (uint32_t i = 0; i < P.vertexCount; ++i) {
        R.uv[P.firstVertex + i] = {0.5 * side, 0.5 * side};
        fixed[i] = 1;
      }
    }
  }

  if (P.kind != PatchMapKind::NonEmbeddable) {
    // A quad with two edges on one side: its shorter diagonal may make a triangle of three
    // collinear side vertices (zero area whatever the interior does); take the other one.
    auto collinearFixed = [&](const std::array<uint32_t, 3>& tri) {
      for (uint32_t v : tri)
        if (!fixed[v - P.firstVertex]) return false;
      return std::abs(signedArea(R.uv[tri[0]], R.uv[tri[1]], R.uv[tri[2]])) <= 1e-12;
    };
    auto setDiagonal = [&](uint32_t k, int a) {
      const uint32_t f = L.faces[patch.firstFace + k];
      const auto& local = R.faceCornerVertex[f];
      R.faceDiagonal[f] = static_cast<uint8_t>(a);
      R.triangles[P.firstTriangle + 2 * k] = {local[a], local[a + 1], local[(a + 2) % 4]};
      R.triangles[P.firstTriangle + 2 * k + 1] = {local[a], local[(a + 2) % 4], local[(a + 3) % 4]};
    };
    auto otherDiagonalCollinear = [&](uint32_t k) {
      const auto& local = R.faceCornerVertex[L.faces[patch.firstFace + k]];
      const int a = 1 - R.faceDiagonal[L.faces[patch.firstFace + k]];
      return collinearFixed({local[a], local[a + 1], local[(a + 2) % 4]}) ||
             collinearFixed({local[a], local[(a + 2) % 4], local[(a + 3) % 4]});
    };
    std::vector<uint32_t> allOnOneLine;  // faces (k) whose two diagonals are both collinear
    for (uint32_t k = 0; k < patch.faceCount; ++k) {
      const uint32_t f = L.faces[patch.firstFace + k];
      if (!collinearFixed(R.triangles[P.firstTriangle + 2 * k]) &&
          !collinearFixed(R.triangles[P.firstTriangle + 2 * k + 1]))
        continue;
      if (otherDiagonalCollinear(k)) {
        allOnOneLine.push_back(k);
        continue;
      }
      setDiagonal(k, 1 - R.faceDiagonal[f]);
      ++counts.diagonalsSwapped;
    }

    // Folds: two faces whose triangles share all three vertices (two quads glued along two
    // edges round a vertex of valence 2, e.g. opposite duplicate triangles refined into quads,
    // fg_a4f_tanker). The two coincident triangles cannot both be positive; the diagonals
    // through the valence-2 vertex give it four triangle neighbours, and the pair is then
    // embeddable (one quad a dart). Counted in foldDiagonalsSwapped.
    {
      std::vector<std::pair<std::array<uint32_t, 3>, uint32_t>> keyed;
      keyed.reserve(P.triangleCount);
      for (uint32_t t = 0; t < P.triangleCount; ++t) {
        std::array<uint32_t, 3> key = R.triangles[P.firstTriangle + t];
        std::sort(key.begin(), key.end());
        keyed.push_back({key, t});
      }
      std::sort(keyed.begin(), keyed.end());
      std::vector<uint32_t> swap;
      for (size_t i = 1; i < keyed.size(); ++i)
        if (keyed[i].first == keyed[i - 1].first && keyed[i].second / 2 != keyed[i - 1].second / 2) {
          swap.push_back(keyed[i].second / 2);
          swap.push_back(keyed[i - 1].second / 2);
        }
      std::sort(swap.begin(), swap.end());
      swap.erase(std::unique(swap.begin(), swap.end()), swap.end());
      for (uint32_t k : swap) {
        if (otherDiagonalCollinear(k)) continue;
        setDiagonal(k, 1 - R.faceDiagonal[L.faces[patch.firstFace + k]]);
        ++counts.foldDiagonalsSwapped;
      }
    }

    // A quad with all four corners on one side (three of its edges on the side, the fourth a
    // chord between two side vertices: the side detours round it) has zero area in any map
    // that keeps its corners on the side: with both chord ends on the side's line the quad lies
    // between the chord and the side. Lifting a middle vertex inwards flips it (the quad would
    // have to bulge out of the rectangle); lifting a chord end that is neither a corner nor a
    // T-node into the patch (a free vertex, placed by the map) gives it positive area, with
    // the diagonal through that end. Counted in liftedSideVertices: the cut is no longer
    // exactly in sync with its other copy at that vertex.
    for (uint32_t k : allOnOneLine) {
      const FaceId f(L.faces[patch.firstFace + k]);
      std::array<uint32_t, 4> edgeOf{};
      int c = 0;
      mesh.forEachHalfedge(f, [&](HalfedgeId h) { edgeOf[c++] = HalfedgeMesh::edge(h).idx; });
      const auto& local = R.faceCornerVertex[f.idx];
      int lifted = -1;
      for (int e = 0; e < 4 && lifted < 0; ++e) {
        if (L.edgeInGraph[edgeOf[e]]) continue;
        for (int end : {e, (e + 1) % 4}) {
          const uint32_t v = local[end];
          if (L.vertexIsNode[R.vertexOf[v]] || !fixed[v - P.firstVertex]) continue;
          lifted = end;
          break;
        }
      }
      if (lifted < 0) continue;
      fixed[local[lifted] - P.firstVertex] = 0;
      setDiagonal(k, lifted % 2);
      ++counts.liftedSideVertices;
    }

    bool solved = true;
    if (harmonicStart) {  // this patch's harmonic start, solved before on the same sides (MapCache)
      for (uint32_t i = 0; i < P.vertexCount; ++i)
        if (!fixed[i]) R.uv[P.firstVertex + i] = harmonicStart[i];
    } else {
      std::array<HarmonicFactor, 2>* factor = pass.factors ? &pass.factors->factors[pi] : nullptr;
      solved = solveInterior(R.triangles, P.firstTriangle, P.triangleCount, P.firstVertex,
                             P.vertexCount, pos, fixed, options.meanValueWeights, R.uv,
                             factor ? &(*factor)[options.meanValueWeights] : nullptr);
      if (!solved && options.meanValueWeights)
        solved = solveInterior(R.triangles, P.firstTriangle, P.triangleCount, P.firstVertex,
                               P.vertexCount, pos, fixed, false, R.uv,
                               factor ? &(*factor)[0] : nullptr);
    }
    bool lower = options.minimizeDistortion;
    if (solved && lower && P.kind == PatchMapKind::Rectangle && pass.probeEnergy >= 0) {
      outcome.startEnergy = patchEnergy(mesh, R, pi);
      outcome.held = outcome.startEnergy <= pass.probeEnergy;
      lower = !outcome.held;
    }
    if (!solved) {  // cannot happen for a disk (the system is an M-matrix); counted if it does
      P.kind = PatchMapKind::NonEmbeddable;
      ++counts.nonEmbeddable;
      for (uint32_t i = 0; i < P.vertexCount; ++i)
        if (!fixed[i]) R.uv[P.firstVertex + i] = {0.5 * P.m, 0.5 * P.n};
    } else if (lower) {
      // A non-rectangular disk has no side to keep: its boundary is free (one vertex kept
      // against translation), then checked for self-overlap and its square shrunk to the map's
      // bounding rectangle (§5: open patches packed by their bounding rectangle).
      const bool freeBoundary = P.kind == PatchMapKind::BoundingSquare && options.freeBoundary;
      std::vector<Vec2d> circle;
      if (freeBoundary)
        circle.assign(R.uv.begin() + P.firstVertex, R.uv.begin() + P.firstVertex + P.vertexCount);
      for (uint32_t i = 0; i < P.vertexCount; ++i)
        keep[i] = !fixed[i] ? 0 : (keep[i] ? keep[i] : 3);
      if (P.kind == PatchMapKind::Rectangle)
        counts.pinnedSideVertices += pinSideVerticesOfDegenerateTriangles(R, P, pos, keep);
      if (freeBoundary) {
        std::fill(keep.begin(), keep.end(), uint8_t(0));
        keep[localOfTail(L.loopHalfedges[L.loops[patch.firstLoop].first])] = 3;
      }
      DistortionOptions distortion = options.distortion;
      if (freeBoundary) {  // few patches, and their size comes from the map: converge further
        distortion.texelsPerUnit = scale;
        distortion.relativeTolerance = std::min(distortion.relativeTolerance, 1e-7);
        distortion.maxIterations = std::max(distortion.maxIterations, 200u);
      }
      const DistortionResult d =
          minimizeSymmetricDirichlet(R.triangles, P.firstTriangle, P.triangleCount,
                                     P.firstVertex, P.vertexCount, pos, keep, R.uv, distortion);
      P.energyBefore = d.initialEnergy;
      P.energyAfter = d.finalEnergy;
      counts.distortionIterations += d.iterations;
      if (d.skipped)
        ++counts.distortionSkipped;
      else if (!d.converged)
        ++counts.distortionUnconverged;
      if (freeBoundary && !d.skipped) {
        const layout::PatchLoop& loop = L.loops[patch.firstLoop];
        std::vector<Vec2d> ring(loop.count);
        for (uint32_t j = 0; j < loop.count; ++j)
          ring[j] = R.uv[P.firstVertex + localOfTail(L.loopHalfedges[loop.first + j])];
        if (selfOverlapping(ring)) {
          std::copy(circle.begin(), circle.end(), R.uv.begin() + P.firstVertex);
          ++counts.freeBoundaryReverted;
        } else {
          // Turn it so that its bounding rectangle is the smallest (a side of the smallest
          // one lies on an edge of the convex hull, so on a boundary edge's direction).
          double bestArea = HUGE_VAL, bestC = 1, bestS = 0;
          for (uint32_t j = 0; j < loop.count; ++j) {
            const Vec2d &a = ring[j], &b = ring[(j + 1) % loop.count];
            const double len = std::hypot(b.x - a.x, b.y - a.y);
            if (!(len > 0)) continue;
            const double c = (b.x - a.x) / len, sn = (b.y - a.y) / len;
            double lx = HUGE_VAL, ly = HUGE_VAL, hx = -HUGE_VAL, hy = -HUGE_VAL;
            for (const Vec2d& q : ring) {
              const double x = c * q.x + sn * q.y, y = -sn * q.x + c * q.y;
              lx = std::min(lx, x), ly = std::min(ly, y), hx = std::max(hx, x), hy = std::max(hy, y);
            }
            const double area = (hx - lx) * (hy - ly);
            if (area < bestArea * (1 - 1e-12)) bestArea = area, bestC = c, bestS = sn;
          }
          for (uint32_t i = 0; i < P.vertexCount; ++i) {
            Vec2d& q = R.uv[P.firstVertex + i];
            q = {bestC * q.x + bestS * q.y, -bestS * q.x + bestC * q.y};
          }
          double x0 = HUGE_VAL, y0 = HUGE_VAL, x1 = -HUGE_VAL, y1 = -HUGE_VAL;
          for (uint32_t i = 0; i < P.vertexCount; ++i) {
            const Vec2d& q = R.uv[P.firstVertex + i];
            x0 = std::min(x0, q.x), y0 = std::min(y0, q.y);
            x1 = std::max(x1, q.x), y1 = std::max(y1, q.y);
          }
          // Up to 1/50 texel over an integer is the minimization's tolerance (the energy is
          // flat in scale near an isometry): clamped into the rectangle.
          P.m = std::max<int32_t>(1, int32_t(std::ceil(x1 - x0 - 0.02)));
          P.n = std::max<int32_t>(1, int32_t(std::ceil(y1 - y0 - 0.02)));
          for (uint32_t i = 0; i < P.vertexCount; ++i) {
            Vec2d& q = R.uv[P.firstVertex + i];
            q = {std::clamp(q.x - x0, 0.0, double(P.m)), std::clamp(q.y - y0, 0.0, double(P.n))};
          }
          ++counts.freeBoundaryPatches;
        }
      }
    }
  }
  if (pass.collect) collectFractions(layout, sizes, T, slotBase, pi, R, fixed, fractions);
  outcome.fixed = std::move(fixed);
  for (uint32_t t = P.firstTriangle; t < P.firstTriangle + P.triangleCount; ++t) {
    const auto& tri = R.triangles[t];
    if (signedArea(R.uv[tri[0]], R.uv[tri[1]], R.uv[tri[2]]) <= 0) ++P.flipped;
  }
  if (P.kind == PatchMapKind::NonEmbeddable)
    counts.collapsedTriangles += P.flipped;
  else
    counts.flipped += P.flipped;

  if (pass.chooseDiagonals && P.kind != PatchMapKind::NonEmbeddable)
    chooseDiagonalsByMips(layout, pi, R, counts);
}

// Runs f(p) for every patch, the largest first, on `threads` threads (each patch writes only its
// own outputs, so the result is the same at any thread count); rethrows the first exception.
template <class F>
void forEachPatch(const RectangleMaps& R, uint32_t threads, F&& f) {
  const uint32_t count = static_cast<uint32_t>(R.patches.size());
  std::vector<uint32_t> order(count);
  for (uint32_t p = 0; p < count; ++p) order[p] = p;
  std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
    return R.patches[a].triangleCount > R.patches[b].triangleCount;
  });
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  threads = std::min(threads, count);
  if (threads <= 1) {
    for (uint32_t p : order) f(p);
    return;
  }
  std::atomic<uint32_t> next{0};
  std::vector<std::exception_ptr> errors(threads);
  std::vector<std::thread> pool;
  pool.reserve(threads);
  for (uint32_t t = 0; t < threads; ++t)
    pool.emplace_back([&, t] {
      try {
        for (uint32_t k = next++; k < count; k = next++) f(order[k]);
      } catch (...) {
        errors[t] = std::current_exception();
        next = count;
      }
    });
  for (std::thread& th : pool) th.join();
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
}

// One pass over all patches (see Pass); per-patch counts in `counts`, the slid fractions summed
// per arc slot in patch order when pass.collect.
RectangleMaps mapPass(const LayoutResult& layout, const sizing::SizingResult& sizes,
                      const RectangleMapOptions& options, const Topology& T,
                      const std::vector<uint32_t>& slotBase, const Pass& pass,
                      std::vector<Counts>& counts, std::vector<double>* fractionSum,
                      std::vector<uint32_t>* fractionCount) {
  RA_CHECK_EQ(sizes.length.size(), layout.patches.sideArcs.size());
  RectangleMaps R = T.base;
  const size_t n = R.patches.size();
  counts.assign(n, Counts{});
  std::vector<std::vector<SlidFraction>> fractions(n);
  std::vector<uint8_t> cached(pass.cache ? n : 0, 0);  // 1: copied, 2: harmonic start reused
  forEachPatch(R, options.threads, [&](uint32_t p) {
    std::vector<int32_t> lengths;
    double scale = 0;
    CacheEntry* hit = nullptr;
    const bool probing = pass.probeEnergy >= 0;
    if (pass.cache) {
      patchKey(layout, sizes, options, T, p, lengths, scale);
      hit = findEntry(*pass.cache, p, lengths, scale);
    }
    const Vec2d* start = nullptr;
    if (hit) {
      // A probe's map is the one an earlier probe made if that lowered the patch and this one
      // would too, or held it at its start and this one would too; pass 1 is a probe's map where
      // that lowered the patch (not a rectangle: always). Else a held start is reused.
      const bool rectangle = hit->map.kind == PatchMapKind::Rectangle;
      bool copy;
      if (!rectangle)
        copy = true;
      else if (hit->held)
        copy = probing && hit->startEnergy <= pass.probeEnergy;
      else  // lowered by a probe (startEnergy above its probeEnergy)
        copy = !probing || !(hit->startEnergy <= pass.probeEnergy);
      if (copy) {
        copyEntry(layout, *hit, p, R);
        counts[p] = hit->counts;
        if (pass.collect) collectFractions(layout, sizes, T, slotBase, p, R, hit->fixed, fractions[p]);
        cached[p] = 1;
        return;
      }
      if (hit->held) start = hit->uv.data(), cached[p] = 2;
    }
    PatchOutcome outcome;
    mapOnePatch(layout, sizes, options, T, slotBase, pass, p, R, counts[p], fractions[p], start,
                outcome);
    // A probe keeps the patch (replacing the entry of the same key, else the oldest).
    auto keep = [&] {
      if (!pass.cache || !probing) return;
      MapCache::Impl& C = *pass.cache;
      CacheEntry* e = hit;
      if (!e) {
        if (C.entries[p].size() < MapCache::Impl::kEntries) {
          C.entries[p].emplace_back();
          e = &C.entries[p].back();
        } else {
          e = &C.entries[p][C.next[p]];
          C.next[p] = uint8_t((C.next[p] + 1) % MapCache::Impl::kEntries);
        }
      }
      e->lengths = lengths;
      e->scale = scale;
      e->held = outcome.held;
      e->startEnergy = outcome.startEnergy;
      e->counts = counts[p];
      e->fixed = std::move(outcome.fixed);
      storeEntry(layout, R, p, *e);
    };
    if (!pass.slideArc || R.patches[p].kind != PatchMapKind::Rectangle) return keep();
    // A side vertex slid out of its rectangle (its side's neighbours do not always share a
    // triangle with it, e.g. round a lifted chord end) or a flip: the patch again, sides fixed.
    const PatchMap& P = R.patches[p];
    const double eps = 1e-9 * std::max(P.m, P.n);
    bool inside = P.flipped == 0;
    for (uint32_t i = P.firstVertex; inside && i < P.firstVertex + P.vertexCount; ++i)
      inside = R.uv[i].x >= -eps && R.uv[i].x <= P.m + eps && R.uv[i].y >= -eps &&
               R.uv[i].y <= P.n + eps;
    if (inside) return keep();
    Pass fixedSides = pass;
    fixedSides.slideArc = nullptr;
    const uint64_t iterations = counts[p].distortionIterations;
    counts[p] = Counts{};
    fractions[p].clear();
    R.patches[p] = T.base.patches[p];
    std::copy(T.base.triangles.begin() + P.firstTriangle,
              T.base.triangles.begin() + P.firstTriangle + P.triangleCount,
              R.triangles.begin() + P.firstTriangle);
    const layout::Patch& patch = layout.patches.patches[p];
    for (uint32_t k = patch.firstFace; k < patch.firstFace + patch.faceCount; ++k)
      R.faceDiagonal[layout.patches.faces[k]] = T.base.faceDiagonal[layout.patches.faces[k]];
    outcome = PatchOutcome{};
    mapOnePatch(layout, sizes, options, T, slotBase, fixedSides, p, R, counts[p], fractions[p],
                start, outcome);
    counts[p].distortionIterations += iterations;
    ++counts[p].slideRevertedPatches;
    keep();
  });
  for (const Counts& c : counts) addCounts(R, c);
  for (uint8_t c : cached) R.cachedPatches += c == 1, R.cachedStarts += c == 2;
  if (pass.collect && fractionSum && fractionCount)
    for (const auto& list : fractions)
      for (const SlidFraction& s : list) {
        (*fractionSum)[s.slot] += s.fraction;
        ++(*fractionCount)[s.slot];
      }
  return R;
}

}  // namespace

double patchEnergy(const HalfedgeMesh& mesh, const RectangleMaps& maps, uint32_t p) {
  const PatchMap& P = maps.patches[p];
  if (P.kind != PatchMapKind::Rectangle) return 0;
  struct Tri { double a3, f2, det; };
  std::vector<Tri> tris;
  tris.reserve(P.triangleCount);
  double a3Total = 0, auvTotal = 0;
  for (uint32_t t = P.firstTriangle; t < P.firstTriangle + P.triangleCount; ++t) {
    const auto& tri = maps.triangles[t];
    const Vec3d p0 = mesh.position(VertexId(maps.vertexOf[tri[0]]));
    const Vec3d e1 = mesh.position(VertexId(maps.vertexOf[tri[1]])) - p0;
    const Vec3d e2 = mesh.position(VertexId(maps.vertexOf[tri[2]])) - p0;
    const Vec2d u1{maps.uv[tri[1]].x - maps.uv[tri[0]].x, maps.uv[tri[1]].y - maps.uv[tri[0]].y};
    const Vec2d u2{maps.uv[tri[2]].x - maps.uv[tri[0]].x, maps.uv[tri[2]].y - maps.uv[tri[0]].y};
    const MapJacobian J = mapJacobian(e1, e2, u1, u2);
    if (!J.valid) continue;  // zero 3D area: no distortion to measure
    const double det = J.det(), a3 = 0.5 * norm(cross(e1, e2));
    if (!(det > 0)) return HUGE_VAL;
    tris.push_back({a3, J.frobenius2(), det});
    a3Total += a3;
    auvTotal += 0.5 * std::abs(u1.x * u2.y - u1.y * u2.x);
  }
  if (!(a3Total > 0 && auvTotal > 0)) return 0;
  const double s2 = auvTotal / a3Total;  // mean density squared
  double sum = 0;
  for (const Tri& t : tris) sum += t.a3 * (t.f2 / s2 + t.f2 * s2 / (t.det * t.det));
  return sum / a3Total;
}

RectangleMaps mapPatches(const LayoutResult& layout, const sizing::SizingResult& sizes,
                         const RectangleMapOptions& options, const sizing::SizingProblem* problem,
                         MapCache* cache) {
  const auto t0 = std::chrono::steady_clock::now();
  const layout::PatchLayout& L = layout.patches;
  const bool slide = options.minimizeDistortion && options.slideSides;
  // Without a cache, a local one keeps the harmonic factorizations between the passes.
  MapCache local;
  MapCache::Impl& F = prepareCache(cache ? *cache : local, layout, options);
  MapCache::Impl* C = cache && slide ? &F : nullptr;
  if (!F.topology) F.topology = std::make_unique<Topology>(buildTopology(layout));
  const Topology& T = *F.topology;
  const std::vector<uint32_t> slotBase = arcSlots(L);
  std::vector<Counts> counts;
  RectangleMaps R;
  // Per arc: its side vertices slide in the last pass, because nothing keeps its copies in sync:
  // an arc with at most one copy on a rectangle (the mesh boundary, or a free-boundary
  // neighbour), or, with the problem, one without a kept arc constraint (a visible cut).
  std::vector<uint8_t> copies(L.arcs.size(), 0);
  for (uint32_t p = 0; p < L.patches.size(); ++p) {
    const layout::Patch& patch = L.patches[p];
    if (!T.disk[p] || !patch.rectangular()) continue;
    for (uint32_t s = patch.firstSide; s < patch.firstSide + patch.sideCount; ++s)
      for (uint32_t i = L.sides[s].firstArc; i < L.sides[s].firstArc + L.sides[s].arcCount; ++i)
        copies[L.sideArcs[i] / 2] = uint8_t(std::min(2, copies[L.sideArcs[i] / 2] + 1));
  }
  std::vector<uint8_t> unsynced(L.arcs.size(), 0);
  for (size_t a = 0; a < L.arcs.size(); ++a) unsynced[a] = copies[a] < 2;
  if (problem) {
    RA_CHECK_EQ(problem->arcConstraints.size(), sizes.drop.size());
    std::vector<uint8_t> kept(L.arcs.size(), 0);
    for (size_t c = 0; c < problem->arcConstraints.size(); ++c)
      if (sizes.drop[c] == sizing::ArcDrop::Kept && problem->arcConstraints[c].arc < kept.size())
        kept[problem->arcConstraints[c].arc] = 1;
    for (size_t a = 0; a < L.arcs.size(); ++a) unsynced[a] = unsynced[a] || !kept[a];
  }
  Pass last;
  last.factors = &F;
  if (!slide) {
    R = mapPass(layout, sizes, options, T, slotBase, last, counts, nullptr, nullptr);
  } else if (options.probe) {
    Pass probe;
    std::vector<uint8_t> all(L.arcs.size(), 1);
    probe.slideArc = &all;
    probe.probeEnergy = std::max(0.0, options.probeEnergy);
    probe.cache = C;
    probe.factors = &F;
    R = mapPass(layout, sizes, options, T, slotBase, probe, counts, nullptr, nullptr);
  } else {
    // Pass 1: side vertices slide on their sides, each patch on its own. The copies of an arc
    // then take the mean of their fractions (the paper's "same barycentric position", §5), and
    // pass 2 maps every rectangle again with those sides fixed there (the arcs in `unsynced`
    // slide again); non-rectangular disks keep their pass-1 map.
    std::vector<double> sum(slotBase.back(), 0.0);
    std::vector<uint32_t> count(slotBase.back(), 0);
    std::vector<uint8_t> all(L.arcs.size(), 1);
    Pass first;
    first.slideArc = &all;
    first.collect = true;
    first.cache = C;
    first.factors = &F;
    std::vector<Counts> firstCounts;
    const RectangleMaps firstMaps =
        mapPass(layout, sizes, options, T, slotBase, first, firstCounts, &sum, &count);
    std::vector<double> synced(slotBase.back(), std::nan(""));
    uint32_t fallbackArcs = 0;
    for (size_t a = 0; a < L.arcs.size(); ++a) {
      if (unsynced[a]) continue;
      const uint32_t n = L.arcs[a].count;
      bool anyCopy = false;
      for (uint32_t j = 1; j < n; ++j) anyCopy = anyCopy || count[slotBase[a] + j] > 0;
      if (!anyCopy) continue;  // no side of a rectangle slid on it
      bool usable = true;
      double lastF = 0;
      for (uint32_t j = 1; j < n && usable; ++j) {
        const uint32_t slot = slotBase[a] + j;
        const double f = count[slot] ? sum[slot] / count[slot] : -1;
        usable = count[slot] > 0 && f > lastF && f < 1;
        lastF = f;
      }
      if (!usable) {
        ++fallbackArcs;  // keep the 3D-length spacing on this arc
        continue;
      }
      for (uint32_t j = 1; j < n; ++j)
        synced[slotBase[a] + j] = sum[slotBase[a] + j] / count[slotBase[a] + j];
    }
    last.chooseDiagonals = options.diagonalsByMips;
    last.synced = &synced;
    last.slideArc = &unsynced;
    last.reuse = &firstMaps;
    last.reuseCounts = &firstCounts;
    R = mapPass(layout, sizes, options, T, slotBase, last, counts, nullptr, nullptr);
    R.slideFallbackArcs = fallbackArcs;
    R.firstPassFlipped = firstMaps.flipped;
    R.slideRevertedPatches += firstMaps.slideRevertedPatches;
    R.pinnedSideVertices += firstMaps.pinnedSideVertices;
    R.distortionIterations += firstMaps.distortionIterations;
    R.cachedPatches += firstMaps.cachedPatches;
    R.cachedStarts += firstMaps.cachedStarts;
  }
  R.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return R;
}

std::string validate(const LayoutResult& layout, const sizing::SizingResult& sizes,
                     const RectangleMaps& maps) {
  const layout::PatchLayout& L = layout.patches;
  if (maps.patches.size() != L.patches.size()) return "patch count differs from the layout";
  for (uint32_t pi = 0; pi < maps.patches.size(); ++pi) {
    const PatchMap& P = maps.patches[pi];
    const std::string name = "patch " + std::to_string(pi);
    if (P.m < 1 || P.n < 1) return name + " has an empty rectangle";
    if (P.kind == PatchMapKind::Rectangle) {
      const layout::Patch& patch = L.patches[pi];
      int32_t len[4] = {0, 0, 0, 0};
      for (int s = 0; s < 4; ++s) {
        const layout::PatchSide& side = L.sides[patch.firstSide + s];
        for (uint32_t i = side.firstArc; i < side.firstArc + side.arcCount; ++i)
          len[s] += sizes.length[i];
      }
      if (len[0] != P.m || len[2] != P.m || len[1] != P.n || len[3] != P.n)
        return name + " is " + std::to_string(P.m) + " x " + std::to_string(P.n) +
               " but its sides are " + std::to_string(len[0]) + ", " + std::to_string(len[1]) +
               ", " + std::to_string(len[2]) + ", " + std::to_string(len[3]);
    }
    for (uint32_t i = P.firstVertex; i < P.firstVertex + P.vertexCount; ++i) {
      const Vec2d& q = maps.uv[i];
      const double eps = 1e-9 * std::max(P.m, P.n);
      if (!(q.x >= -eps && q.x <= P.m + eps && q.y >= -eps && q.y <= P.n + eps))
        return name + ": vertex " + std::to_string(maps.vertexOf[i]) + " maps to (" +
               std::to_string(q.x) + ", " + std::to_string(q.y) + "), outside its rectangle";
    }
    if (P.kind != PatchMapKind::NonEmbeddable && P.flipped)
      return name + " has " + std::to_string(P.flipped) + " flipped triangles";
  }
  return "";
}

}  // namespace rectatlas::core::param
