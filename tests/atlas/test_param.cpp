// Paper §5, parametrization (core/param): the symmetric Dirichlet minimization (exact isometry
// recovered on flat grids, small and large, a flipped start left alone), the two configurations
// that flipped on the corpus (a quad with all four corners on one side, t2q_stanford_bunny_37k; a
// fold of two quads round a valence-2 vertex, fg_a4f_tanker), sliding sides kept in sync across
// cuts, the maps reused between calls (MapCache) and between passes, the same maps at any thread
// count, and side vertices joined by degenerate triangles kept apart (fg_a4f_tanker).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <utility>
#include <vector>

#include "../mesh_builders.h"
#include "rectatlas/core/atlas.h"
#include "rectatlas/core/halfedge_mesh.h"
#include "rectatlas/core/io.h"
#include "rectatlas/core/layout.h"
#include "rectatlas/core/layout/patches.h"
#include "rectatlas/core/layout/refinement.h"
#include "rectatlas/core/param/rectangle_map.h"
#include "rectatlas/core/param/symmetric_dirichlet.h"

namespace rectatlas::core {
namespace {

double signedArea(const Vec2d& a, const Vec2d& b, const Vec2d& c) {
  return 0.5 * ((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x));
}

// A 3 x 3 grid of unit quads (16 vertices, 18 triangles), boundary at its own (x, y), the four
// interior vertices moved off their grid points but still flip-free.
struct GridStart {
  std::vector<std::array<uint32_t, 3>> tris;
  std::vector<Vec3d> pos;
  std::vector<Vec2d> uv;
  std::vector<uint8_t> fixed;
};

GridStart gridStart() {
  GridStart g;
  for (uint32_t j = 0; j <= 3; ++j)
    for (uint32_t i = 0; i <= 3; ++i) {
      g.pos.push_back({double(i), double(j), 0});
      g.uv.push_back({double(i), double(j)});
      g.fixed.push_back(i == 0 || j == 0 || i == 3 || j == 3 ? 3 : 0);
    }
  for (uint32_t j = 0; j < 3; ++j)
    for (uint32_t i = 0; i < 3; ++i) {
      const uint32_t a = j * 4 + i;
      g.tris.push_back({a, a + 1, a + 5});
      g.tris.push_back({a, a + 5, a + 4});
    }
  g.uv[5] = {1.3, 0.8};
  g.uv[6] = {2.2, 1.25};
  g.uv[9] = {0.9, 2.3};
  g.uv[10] = {1.7, 1.9};
  return g;
}

TEST(SymmetricDirichlet, RecoversTheIsometryOfAFlatGrid) {
  GridStart g = gridStart();
  const param::DistortionResult d = param::minimizeSymmetricDirichlet(
      g.tris, 0, uint32_t(g.tris.size()), 0, uint32_t(g.pos.size()), g.pos, g.fixed, g.uv,
      {200, 1e-14});
  EXPECT_FALSE(d.skipped);
  EXPECT_GT(d.initialEnergy, 4.2);
  EXPECT_NEAR(d.finalEnergy, 4.0, 1e-9);  // 4 = isometric
  for (uint32_t v : {5u, 6u, 9u, 10u}) {
    EXPECT_NEAR(g.uv[v].x, g.pos[v].x, 1e-5) << v;
    EXPECT_NEAR(g.uv[v].y, g.pos[v].y, 1e-5) << v;
  }
  for (const auto& t : g.tris) EXPECT_GT(signedArea(g.uv[t[0]], g.uv[t[1]], g.uv[t[2]]), 0);
}

// A k x k grid of unit quads whose interior vertices start off their grid points (a fixed
// pseudo-random shift, flip-free), the boundary at its own (x, y); bottom side vertices slide
// (v kept) from a shifted start. k = 5: 16 interior vertices (36 unknowns); k = 12: 121 (253
// unknowns): global steps on both sides of 64 unknowns (where a dense factorization pays).
GridStart bigGridStart(uint32_t k) {
  GridStart g;
  for (uint32_t j = 0; j <= k; ++j)
    for (uint32_t i = 0; i <= k; ++i) {
      g.pos.push_back({double(i), double(j), 0});
      const bool boundary = i == 0 || j == 0 || i == k || j == k;
      const bool slides = j == 0 && i > 0 && i < k;
      const double dx = boundary && !slides ? 0 : 0.3 * std::sin(1.7 * i + 2.9 * j);
      const double dy = boundary ? 0 : 0.3 * std::cos(2.3 * i + 1.1 * j);
      g.uv.push_back({double(i) + dx, double(j) + dy});
      g.fixed.push_back(slides ? 2 : boundary ? 3 : 0);
    }
  for (uint32_t j = 0; j < k; ++j)
    for (uint32_t i = 0; i < k; ++i) {
      const uint32_t a = j * (k + 1) + i;
      g.tris.push_back({a, a + 1, a + k + 2});
      g.tris.push_back({a, a + k + 2, a + k + 1});
    }
  return g;
}

// Small and large global steps find the known answer: the identity map, energy 4, sliding side
// vertices on their line, every triangle positive.
TEST(SymmetricDirichlet, DenseAndSparseGlobalStepsBothRecoverTheIsometry) {
  for (uint32_t k : {5u, 12u}) {
    GridStart g = bigGridStart(k);
    const param::DistortionResult d = param::minimizeSymmetricDirichlet(
        g.tris, 0, uint32_t(g.tris.size()), 0, uint32_t(g.pos.size()), g.pos, g.fixed, g.uv,
        {300, 1e-15});
    EXPECT_FALSE(d.skipped) << k;
    EXPECT_GT(d.initialEnergy, 4.1) << k;
    EXPECT_NEAR(d.finalEnergy, 4.0, 1e-9) << k;
    EXPECT_TRUE(d.converged) << k;
    for (size_t v = 0; v < g.pos.size(); ++v) {
      EXPECT_NEAR(g.uv[v].x, g.pos[v].x, 1e-5) << k << " " << v;
      EXPECT_NEAR(g.uv[v].y, g.pos[v].y, 1e-5) << k << " " << v;
      if (g.fixed[v] & 2) {
        EXPECT_EQ(g.uv[v].y, g.pos[v].y) << k << " " << v;
      }
    }
    for (const auto& t : g.tris) EXPECT_GT(signedArea(g.uv[t[0]], g.uv[t[1]], g.uv[t[2]]), 0);
  }
}

TEST(SymmetricDirichlet, SlidingVertexStaysOnItsLine) {
  GridStart g = gridStart();
  g.uv[1] = {1.4, 0};  // bottom side vertex, v kept (bit 1): slides along y = 0
  g.fixed[1] = 2;
  const param::DistortionResult d = param::minimizeSymmetricDirichlet(
      g.tris, 0, uint32_t(g.tris.size()), 0, uint32_t(g.pos.size()), g.pos, g.fixed, g.uv,
      {200, 1e-14});
  EXPECT_FALSE(d.skipped);
  EXPECT_EQ(g.uv[1].y, 0.0);
  EXPECT_NEAR(g.uv[1].x, 1.0, 1e-5);
  EXPECT_NEAR(d.finalEnergy, 4.0, 1e-9);
}

TEST(SymmetricDirichlet, MustSkipAFlippedStart) {
  GridStart g = gridStart();
  g.uv[5] = {2.5, 2.5};  // beyond its neighbours: triangles round it flip
  const std::vector<Vec2d> before = g.uv;
  const param::DistortionResult d = param::minimizeSymmetricDirichlet(
      g.tris, 0, uint32_t(g.tris.size()), 0, uint32_t(g.pos.size()), g.pos, g.fixed, g.uv);
  EXPECT_TRUE(d.skipped);
  for (size_t i = 0; i < before.size(); ++i) {
    EXPECT_EQ(g.uv[i].x, before[i].x);
    EXPECT_EQ(g.uv[i].y, before[i].y);
  }
}

// A bump of height 10 on the 3 x 3 grid (z = 10 exp(-r^2 / 0.36) round (1.485, 1.326), to 6
// decimals) mapped onto the square [0,3]^2, corners fixed, side vertices sliding, from a
// flip-free start (a fixed pseudo-random shift). The first SLIM step runs into the flip barrier
// (capped at 0.9 of 0.67 of the step) and lowers the energy by 6e-5 of it, under the tolerance
// 1e-4: the stop before the fix read that as convergence (1 iteration, energy 10.5487 -> 10.5480)
// while the minimum is 6.3934. The stop is only judged after a step the barrier did not cap:
// 17 iterations, 6.3965, within 0.1% of a run of 400 iterations at tolerance 1e-12 from there.
TEST(SymmetricDirichlet, CappedStepIsNoConvergence) {
  const std::vector<Vec3d> pos = {
      {0, 0, 0.000165}, {1, 0, 0.039302}, {2, 0, 0.036175}, {3, 0, 0.000129},
      {0, 1, 0.016257}, {1, 1, 3.870676}, {2, 1, 3.562705}, {3, 1, 0.012677},
      {0, 2, 0.006190}, {1, 2, 1.473726}, {2, 2, 1.356468}, {3, 2, 0.004827},
      {0, 3, 0.000009}, {1, 3, 0.002169}, {2, 3, 0.001997}, {3, 3, 0.000007}};
  std::vector<Vec2d> uv = {
      {0, 0},        {0.744260, 0},        {1.804426, 0},        {3, 0},
      {0, 0.878647}, {1.135532, 1.105273}, {2.234177, 0.828997}, {3, 0.629428},
      {0, 2.247358}, {1.153485, 1.603052}, {2.416574, 1.579244}, {3, 1.896322},
      {0, 3},        {1.034260, 3},        {2.117934, 3},        {3, 3}};
  const std::vector<uint8_t> fixed = {3, 2, 2, 3, 1, 0, 0, 1, 1, 0, 0, 1, 3, 2, 2, 3};
  std::vector<std::array<uint32_t, 3>> tris;
  for (uint32_t j = 0; j < 3; ++j)
    for (uint32_t i = 0; i < 3; ++i) {
      const uint32_t a = j * 4 + i;
      tris.push_back({a, a + 1, a + 5});
      tris.push_back({a, a + 5, a + 4});
    }
  for (const auto& t : tris) ASSERT_GT(signedArea(uv[t[0]], uv[t[1]], uv[t[2]]), 0);
  const param::DistortionResult d = param::minimizeSymmetricDirichlet(
      tris, 0, uint32_t(tris.size()), 0, uint32_t(pos.size()), pos, fixed, uv);  // defaults
  EXPECT_FALSE(d.skipped);
  EXPECT_TRUE(d.converged);
  EXPECT_NEAR(d.initialEnergy, 10.5487, 1e-4);
  EXPECT_GT(d.iterations, 1u);
  EXPECT_LT(d.finalEnergy, 6.5);
  for (const auto& t : tris) EXPECT_GT(signedArea(uv[t[0]], uv[t[1]], uv[t[2]]), 0);
  for (uint32_t v : {1u, 2u, 13u, 14u}) EXPECT_EQ(uv[v].y, v < 4 ? 0.0 : 3.0) << v;
  for (uint32_t v : {4u, 7u, 8u, 11u}) EXPECT_EQ(uv[v].x, v % 4 == 0 ? 0.0 : 3.0) << v;
  // Converged means near the minimum: a long run from the result gains less than 0.1%.
  const param::DistortionResult again = param::minimizeSymmetricDirichlet(
      tris, 0, uint32_t(tris.size()), 0, uint32_t(pos.size()), pos, fixed, uv, {400, 1e-12});
  EXPECT_NEAR(again.finalEnergy, 6.3934, 1e-4);
  EXPECT_GT(again.finalEnergy, (1 - 1e-3) * d.finalEnergy);
}

// A layout built by hand: the input (pure quads: used as it is) cut only along its boundary,
// with virtual turns where given, and the atlas at one texel per unit.
struct HandLayout {
  HalfedgeMesh mesh;
  LayoutResult layout;
};

HalfedgeId halfedgeFromTo(const HalfedgeMesh& mesh, uint32_t from, uint32_t to) {
  HalfedgeId found;
  mesh.forEachOutgoing(VertexId(from), [&](HalfedgeId h) {
    if (mesh.head(h).idx == to) found = h;
  });
  EXPECT_TRUE(found.valid()) << from << " -> " << to;
  return found;
}

// validate() must give `expected` ("": a valid layout).
std::unique_ptr<HandLayout> handLayout(
    const PolygonSoup& soup,
    const std::vector<std::pair<uint32_t, std::array<std::pair<uint32_t, int>, 2>>>& straight,
    const std::string& expected = "") {
  auto b = std::make_unique<HandLayout>();
  b->mesh = HalfedgeMesh::build(soup);
  b->layout.layoutMesh = layout::refineForLayout(b->mesh);
  const HalfedgeMesh& m = b->layout.layoutMesh.mesh();
  layout::VirtualTurns turns;
  turns.vertexValence.assign(m.vertexCount(), 0);
  turns.halfedgeSlot.assign(m.halfedgeCount(), -1);
  for (const auto& [v, slots] : straight) {
    turns.vertexValence[v] = 4;
    for (const auto& [to, slot] : slots) turns.halfedgeSlot[halfedgeFromTo(m, v, to).idx] = int8_t(slot);
  }
  const std::vector<uint8_t> traced(m.edgeCount(), 0);
  b->layout.patches = layout::extractPatches(b->layout.layoutMesh, traced, &turns);
  EXPECT_EQ(b->layout.validate(), expected);
  return b;
}

AtlasOptions perUnit() {
  AtlasOptions o;
  o.targets.texelsPerUnit = 1;
  return o;
}

// The 3 x 2 grid [0,3] x [0,2] with a quad Q = [1,2] x [-1,0] below its bottom row: the bottom
// side detours round Q (a = (1,0), b = (1,-1), c = (2,-1), d = (2,0)), and virtual turns (as at
// the singular vertices where t2q_stanford_bunny_37k's traced paths pass) make the detour
// straight, so the patch is one rectangle whose bottom side holds all four corners of Q and
// Q's top edge a-d is a chord inside the patch. The layout's validate() rejects such a side chord
// (core/layout dissolves the regions of the routes that make one); the parametrization still lifts
// the side's middle vertices when it is given one.
TEST(RectangleMap, QuadWithAllFourCornersOnOneSideIsLiftedNotFlipped) {
  PolygonSoup soup = test::grid(3, 2);  // vertex (i, j) = 4 j + i
  const uint32_t a = 1, d = 2;
  const uint32_t bv = uint32_t(soup.positions.size()), cv = bv + 1;
  soup.positions.push_back({1, -1, 0});
  soup.positions.push_back({2, -1, 0});
  soup.addFace({bv, cv, d, a});
  // Loop along the bottom: 0 -> a -> b -> c -> d -> 3; each step sweeps 2 virtual faces.
  const auto b = handLayout(soup, {{a, {{{0, 2}, {bv, 0}}}},
                                   {bv, {{{a, 2}, {cv, 0}}}},
                                   {cv, {{{bv, 2}, {d, 0}}}},
                                   {d, {{{cv, 2}, {3, 0}}}}},
                            "patch 0 has a side chord: edge 4 (1-2) joins two vertices of side 3 (1 side chords)");
  const layout::PatchLayout& L = b->layout.patches;
  ASSERT_EQ(L.patches.size(), 1u);
  ASSERT_TRUE(L.patches[0].rectangular());
  const AtlasResult A = computeAtlas(b->layout, perUnit());
  const param::PatchMap& P = A.maps.patches[0];
  EXPECT_EQ(P.kind, param::PatchMapKind::Rectangle);
  EXPECT_EQ(A.maps.liftedSideVertices, 1u);
  EXPECT_EQ(A.maps.flipped, 0u);
  EXPECT_EQ(A.stats.flipped, 0u);
  EXPECT_EQ(param::validate(b->layout, A.sizes, A.maps), "");
  EXPECT_EQ(A.validate(), "");
  for (const auto& t : A.maps.triangles)
    EXPECT_GT(signedArea(A.maps.uv[t[0]], A.maps.uv[t[1]], A.maps.uv[t[2]]), 1e-6);

}

// Two quads glued along the two edges round a valence-2 vertex v, folded onto each other in 3D
// (fg_a4f_tanker's duplicate opposite triangles, refined): A = (v, p, x, q), B = (v, q, y, p)
// with y above x. Both quads' shorter 3D diagonal is p-q, which makes the two triangles (p, q, v)
// and (q, p, v): they cannot both be positive. The diagonals through v make the pair
// embeddable (B a dart).
TEST(RectangleMap, FoldRoundAValenceTwoVertexTakesTheDiagonalsThroughIt) {
  PolygonSoup soup;
  soup.positions = {{0, 0, 0}, {1, 0, 0}, {1.5, 1.5, 0}, {0, 1, 0}, {1.5, 1.5, 0.1}};
  const uint32_t v = 0, p = 1, x = 2, q = 3, y = 4;
  soup.addFace({v, p, x, q});
  soup.addFace({v, q, y, p});
  const auto b = handLayout(soup, {});
  ASSERT_EQ(b->layout.patches.patches.size(), 1u);
  const AtlasResult A = computeAtlas(b->layout, perUnit());
  EXPECT_EQ(A.maps.foldDiagonalsSwapped, 2u);
  EXPECT_EQ(A.maps.nonEmbeddable, 0u);
  EXPECT_EQ(A.maps.flipped, 0u);
  EXPECT_EQ(A.stats.flipped, 0u);
  for (const auto& t : A.maps.triangles)
    EXPECT_GT(signedArea(A.maps.uv[t[0]], A.maps.uv[t[1]], A.maps.uv[t[2]]), 1e-6);
  EXPECT_EQ(param::validate(b->layout, A.sizes, A.maps), "");
}

// A flat L of three unit quads, cut only along its boundary: one open patch with a concave
// turn, so not a rectangle (BoundingSquare). With its boundary free the map is an isometry at
// the atlas' texel scale (every triangle's MIPS 2, the patch 2 x 2 texels); the circle of the bounding square alone
// (the old map) distorts it.
TEST(RectangleMap, OpenNonRectangularPatchGetsAFreeBoundary) {
  PolygonSoup soup = test::grid(2, 2);  // vertex (i, j) = 3 j + i
  soup.faceStart.pop_back();            // drop the top-right quad
  soup.corners.resize(soup.faceStart.back());
  const auto b = handLayout(soup, {});
  ASSERT_EQ(b->layout.patches.patches.size(), 1u);
  ASSERT_FALSE(b->layout.patches.patches[0].rectangular());
  const AtlasResult A = computeAtlas(b->layout, perUnit());
  const param::PatchMap& P = A.maps.patches[0];
  EXPECT_EQ(P.kind, param::PatchMapKind::BoundingSquare);
  EXPECT_EQ(A.maps.freeBoundaryPatches, 1u);
  EXPECT_EQ(A.maps.freeBoundaryReverted, 0u);
  EXPECT_EQ(P.m, 2);
  EXPECT_EQ(P.n, 2);
  EXPECT_NEAR(A.stats.mipsMean, 2.0, 1e-4);
  EXPECT_EQ(A.stats.flipped, 0u);
  EXPECT_EQ(A.validate(), "");

  AtlasOptions circle = perUnit();
  circle.param.freeBoundary = false;
  const AtlasResult C = computeAtlas(b->layout, circle);
  EXPECT_EQ(C.maps.freeBoundaryPatches, 0u);
  EXPECT_GT(C.stats.mipsMean, 2.05);
}

// Sliding sides (§5): every copy of an arc has its vertices at the same fraction of its
// half-arc's interval, on a mesh with invisible cuts: a 6 x 6 subdivided cube blown halfway to
// its circumscribed sphere (curved faces, so the sides do slide; six patches, every arc shared
// by two sides).
TEST(RectangleMap, SlidingSidesKeepEveryArcsCopiesInSync) {
  PolygonSoup soup = test::subdividedCube(6);
  for (Vec3d& p : soup.positions) {
    const Vec3d d = p - Vec3d{3, 3, 3};
    p = Vec3d{3, 3, 3} + d * (0.5 + 0.5 * 3 * std::sqrt(3.0) / norm(d));
  }
  const HalfedgeMesh mesh = HalfedgeMesh::build(soup);
  const LayoutResult layout = computeLayout(mesh);
  ASSERT_EQ(layout.validate(), "");
  const AtlasResult A = computeAtlas(layout, perUnit());
  ASSERT_EQ(A.validate(), "");
  EXPECT_EQ(A.maps.flipped, 0u);
  const layout::PatchLayout& L = layout.patches;
  const HalfedgeMesh& m = layout.layoutMesh.mesh();
  // (arc, vertex index along the arc) -> fractions seen by its copies.
  std::map<std::pair<uint32_t, uint32_t>, std::vector<double>> seen;
  uint32_t moved = 0;
  for (uint32_t pi = 0; pi < L.patches.size(); ++pi) {
    const layout::Patch& patch = L.patches[pi];
    const param::PatchMap& P = A.maps.patches[pi];
    if (P.kind != param::PatchMapKind::Rectangle) continue;
    const Vec2d corner[4] = {{0, 0}, {double(P.m), 0}, {double(P.m), double(P.n)}, {0, double(P.n)}};
    const Vec2d dir[4] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
    for (int s = 0; s < 4; ++s) {
      const layout::PatchSide& side = L.sides[patch.firstSide + s];
      uint32_t k = side.first;
      double offset = 0;
      for (uint32_t i = side.firstArc; i < side.firstArc + side.arcCount; ++i) {
        const uint32_t arc = L.sideArcs[i] / 2, count = L.arcs[arc].count;
        const bool against = L.sideArcs[i] & 1;
        std::vector<double> len(count);
        double total = 0;
        for (uint32_t j = 0; j < count; ++j) {
          const HalfedgeId h(L.loopHalfedges[k + j]);
          total += len[j] = norm(m.position(m.head(h)) - m.position(m.tail(h)));
        }
        double along3d = 0;
        for (uint32_t j = 0; j < count; ++j, ++k) {
          const HalfedgeId h(L.loopHalfedges[k]);
          if (j > 0) {
            // The local vertex of this side vertex: the corner of the patch face left of h.
            const auto& local = A.maps.faceCornerVertex[m.face(h).idx];
            uint32_t c = 0;
            HalfedgeId g = m.halfedge(m.face(h));
            while (g != h) g = m.next(g), ++c;
            const Vec2d uv = A.maps.uv[local[c]];
            const double q = (uv.x - corner[s].x) * dir[s].x + (uv.y - corner[s].y) * dir[s].y;
            const double f = (q - offset) / A.sizes.length[i];
            seen[{arc, against ? count - j : j}].push_back(against ? 1 - f : f);
            if (std::abs(f - along3d / total) > 1e-3) ++moved;
          }
          along3d += len[j];
        }
        offset += A.sizes.length[i];
      }
    }
  }
  uint32_t pairs = 0;
  for (const auto& [key, fractions] : seen) {
    if (fractions.size() < 2) continue;
    ++pairs;
    EXPECT_NEAR(fractions[0], fractions[1], 1e-9) << "arc " << key.first << " vertex " << key.second;
  }
  EXPECT_GT(pairs, 0u);
  EXPECT_GT(moved, 0u);  // the sides did slide (not just the 3D-length spacing)
}


// A 6 x 6 subdivided cube blown halfway to its sphere, then stretched and sheared so that no
// symmetry puts an arc's two copies at the same fractions by itself: six patches, twelve arcs of
// two copies each.
struct MeshAndLayout {
  HalfedgeMesh mesh;
  LayoutResult layout;
};
std::unique_ptr<MeshAndLayout> skewedBlownCube() {
  PolygonSoup soup = test::subdividedCube(6);
  for (Vec3d& p : soup.positions) {
    const Vec3d d = p - Vec3d{3, 3, 3};
    p = Vec3d{3, 3, 3} + d * (0.5 + 0.5 * 3 * std::sqrt(3.0) / norm(d));
    p = Vec3d{1.6 * p.x + 0.3 * p.y, p.y, 0.8 * p.z + 0.2 * p.x};
  }
  auto b = std::make_unique<MeshAndLayout>();
  b->mesh = HalfedgeMesh::build(soup);
  b->layout = computeLayout(b->mesh);
  EXPECT_EQ(b->layout.validate(), "");
  return b;
}

// (arc, vertex index along the arc) -> the fractions of its half-arcs' intervals where its copies'
// vertices sit (arc direction), over the rectangular patches.
std::map<std::pair<uint32_t, uint32_t>, std::vector<double>> copyFractions(
    const LayoutResult& layout, const sizing::SizingResult& sizes, const param::RectangleMaps& M) {
  const layout::PatchLayout& L = layout.patches;
  const HalfedgeMesh& m = layout.layoutMesh.mesh();
  std::map<std::pair<uint32_t, uint32_t>, std::vector<double>> seen;
  for (uint32_t pi = 0; pi < L.patches.size(); ++pi) {
    const layout::Patch& patch = L.patches[pi];
    const param::PatchMap& P = M.patches[pi];
    if (P.kind != param::PatchMapKind::Rectangle) continue;
    const Vec2d corner[4] = {{0, 0}, {double(P.m), 0}, {double(P.m), double(P.n)}, {0, double(P.n)}};
    const Vec2d dir[4] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
    for (int s = 0; s < 4; ++s) {
      const layout::PatchSide& side = L.sides[patch.firstSide + s];
      uint32_t k = side.first;
      double offset = 0;
      for (uint32_t i = side.firstArc; i < side.firstArc + side.arcCount; ++i) {
        const uint32_t arc = L.sideArcs[i] / 2, count = L.arcs[arc].count;
        const bool against = L.sideArcs[i] & 1;
        for (uint32_t j = 0; j < count; ++j, ++k) {
          if (j == 0) continue;
          const HalfedgeId h(L.loopHalfedges[k]);
          const auto& local = M.faceCornerVertex[m.face(h).idx];
          uint32_t c = 0;
          HalfedgeId g = m.halfedge(m.face(h));
          while (g != h) g = m.next(g), ++c;
          const Vec2d uv = M.uv[local[c]];
          const double q = (uv.x - corner[s].x) * dir[s].x + (uv.y - corner[s].y) * dir[s].y;
          const double f = (q - offset) / sizes.length[i];
          seen[{arc, against ? count - j : j}].push_back(against ? 1 - f : f);
        }
        offset += sizes.length[i];
      }
    }
  }
  return seen;
}

// Patches run in parallel (RectangleMapOptions::threads) and the maps are bit-identical at any
// thread count; the atlas maps only its chosen round in full, and that map is mapPatches' on the
// chosen sizes with the chosen problem.
TEST(RectangleMap, SameMapsAtAnyThreadCountAndTheAtlasMapsItsChosenSizes) {
  const auto b = skewedBlownCube();
  const AtlasResult A = computeAtlas(b->layout, perUnit());
  ASSERT_EQ(A.validate(), "");
  param::RectangleMapOptions o;
  o.texelsPerUnit = 1;
  o.threads = 1;
  const param::RectangleMaps one = param::mapPatches(b->layout, A.sizes, o, &A.problem);
  o.threads = 3;
  const param::RectangleMaps three = param::mapPatches(b->layout, A.sizes, o, &A.problem);
  ASSERT_EQ(one.uv.size(), A.maps.uv.size());
  ASSERT_EQ(three.uv.size(), one.uv.size());
  for (size_t i = 0; i < one.uv.size(); ++i) {
    EXPECT_EQ(one.uv[i].x, three.uv[i].x);
    EXPECT_EQ(one.uv[i].y, three.uv[i].y);
    EXPECT_EQ(one.uv[i].x, A.maps.uv[i].x);
    EXPECT_EQ(one.uv[i].y, A.maps.uv[i].y);
  }
  EXPECT_EQ(one.triangles, three.triangles);
  EXPECT_EQ(one.triangles, A.maps.triangles);
  EXPECT_EQ(one.distortionIterations, three.distortionIterations);
  EXPECT_EQ(one.diagonalsByMips, three.diagonalsByMips);
  EXPECT_GT(one.distortionIterations, 0u);
  EXPECT_GE(A.maps.probeSeconds, 0.0);
}

// The same on a corpus mesh whose rectangles have global steps on both sides of 64 unknowns:
// 1 and 2 threads give bit-identical maps, and so does the atlas (default thread count).
TEST(RectangleMap, SameMapsAtOneAndTwoThreadsWithDenseAndSparseSolves) {
  const std::filesystem::path path =
      std::filesystem::path(RA_SHARED_DIR) / "corpus" / "qf_bunny_5k.obj";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no corpus mesh " << path;
  const HalfedgeMesh input = HalfedgeMesh::build(readMesh(path.string()));
  const LayoutResult layout0 = computeLayout(input);
  const AtlasResult A = computeAtlas(layout0, AtlasOptions{});
  ASSERT_EQ(A.validate(), "");
  const LayoutResult& layout = A.layoutOf(layout0);
  param::RectangleMapOptions o;
  o.texelsPerUnit = A.targetReport.texelsPerUnit / std::ldexp(1.0, int(A.mipLevel));
  o.threads = 1;
  const param::RectangleMaps one = param::mapPatches(layout, A.sizes, o, &A.problem);
  o.threads = 2;
  const param::RectangleMaps two = param::mapPatches(layout, A.sizes, o, &A.problem);
  // Free coordinates per rectangle (interior vertices twice, side vertices once at most): both
  // sides of the dense bound appear.
  uint32_t small = 0, large = 0;
  for (const param::PatchMap& P : one.patches) {
    if (P.kind != param::PatchMapKind::Rectangle) continue;
    uint32_t interior = 0;
    for (uint32_t i = P.firstVertex; i < P.firstVertex + P.vertexCount; ++i) {
      const Vec2d q = one.uv[i];
      interior += q.x > 0 && q.x < P.m && q.y > 0 && q.y < P.n;
    }
    small += 2 * interior + (P.vertexCount - interior) <= 64;
    large += 2 * interior > 64;
  }
  EXPECT_GT(small, 0u);
  EXPECT_GT(large, 0u);
  ASSERT_EQ(one.uv.size(), two.uv.size());
  size_t differ = 0;
  for (size_t i = 0; i < one.uv.size(); ++i)
    differ += one.uv[i].x != two.uv[i].x || one.uv[i].y != two.uv[i].y;
  EXPECT_EQ(differ, 0u);
  EXPECT_EQ(one.triangles, two.triangles);
  EXPECT_EQ(one.faceDiagonal, two.faceDiagonal);
  EXPECT_EQ(one.distortionIterations, two.distortionIterations);
  EXPECT_GT(one.distortionIterations, 0u);
  for (size_t p = 0; p < one.patches.size(); ++p)
    EXPECT_EQ(one.patches[p].energyAfter, two.patches[p].energyAfter) << p;
  // And the atlas' own map (made at the default thread count) is the same.
  differ = 0;
  for (size_t i = 0; i < one.uv.size(); ++i)
    differ += one.uv[i].x != A.maps.uv[i].x || one.uv[i].y != A.maps.uv[i].y;
  EXPECT_EQ(differ, 0u);
}

// Sliding sides are synced only where a kept arc constraint makes the cut invisible: with the
// problem, an arc whose constraint was dropped (a visible cut) lets both copies slide on their
// own (they disagree, and their patches' energy is lower), every kept arc stays in sync; without
// the problem (the old behaviour, the must-fail side) the visible arc is synced too.
TEST(RectangleMap, OnlyKeptArcsAreSyncedAVisibleCutSlidesFreely) {
  const auto b = skewedBlownCube();
  const AtlasResult A = computeAtlas(b->layout, perUnit());
  ASSERT_EQ(A.validate(), "");
  ASSERT_FALSE(A.problem.arcConstraints.empty());
  for (sizing::ArcDrop d : A.sizes.drop) ASSERT_EQ(d, sizing::ArcDrop::Kept);
  sizing::SizingResult sizes = A.sizes;
  sizes.drop[0] = sizing::ArcDrop::Infeasible;  // lengths still equal: only the sync changes
  const uint32_t visible = A.problem.arcConstraints[0].arc;
  param::RectangleMapOptions o;
  o.texelsPerUnit = 1;
  const param::RectangleMaps freeCut = param::mapPatches(b->layout, sizes, o, &A.problem);
  const param::RectangleMaps synced = param::mapPatches(b->layout, sizes, o);
  EXPECT_EQ(freeCut.flipped, 0u);
  EXPECT_EQ(synced.flipped, 0u);
  double apart = 0, apartSynced = 0;
  uint32_t keptPairs = 0;
  for (const auto& [key, f] : copyFractions(b->layout, sizes, freeCut)) {
    ASSERT_EQ(f.size(), 2u);
    if (key.first == visible) {
      apart = std::max(apart, std::abs(f[0] - f[1]));
    } else {
      ++keptPairs;
      EXPECT_NEAR(f[0], f[1], 1e-9) << "arc " << key.first << " vertex " << key.second;
    }
  }
  for (const auto& [key, f] : copyFractions(b->layout, sizes, synced))
    if (key.first == visible) apartSynced = std::max(apartSynced, std::abs(f[0] - f[1]));
  EXPECT_GT(keptPairs, 0u);
  EXPECT_GT(apart, 1e-3);
  EXPECT_LT(apartSynced, 1e-9);
  // The two patches along the visible cut: lower energy when its copies slide freely.
  const HalfedgeMesh& m = b->layout.layoutMesh.mesh();
  double freeEnergy = 0, syncedEnergy = 0;
  const layout::PatchLayout& L = b->layout.patches;
  for (uint32_t p = 0; p < L.patches.size(); ++p) {
    bool onCut = false;
    for (uint32_t s = L.patches[p].firstSide; s < L.patches[p].firstSide + L.patches[p].sideCount; ++s)
      for (uint32_t i = L.sides[s].firstArc; i < L.sides[s].firstArc + L.sides[s].arcCount; ++i)
        onCut |= L.sideArcs[i] / 2 == visible;
    if (!onCut) continue;
    freeEnergy += param::patchEnergy(m, freeCut, p);
    syncedEnergy += param::patchEnergy(m, synced, p);
  }
  EXPECT_LT(freeEnergy, syncedEnergy);
}

// The probe (the atlas' fill and seam rounds): the full map's patch sizes; a rectangle keeps its
// harmonic start unless its patch energy exceeds probeEnergy, and is then lowered (pass 1).
TEST(RectangleMap, ProbeHasTheFullSizesAndLowersOnlyPatchesAboveItsEnergy) {
  const auto b = skewedBlownCube();
  const AtlasResult A = computeAtlas(b->layout, perUnit());
  ASSERT_EQ(A.validate(), "");
  const HalfedgeMesh& m = b->layout.layoutMesh.mesh();
  param::RectangleMapOptions o;
  o.texelsPerUnit = 1;
  o.probe = true;
  o.probeEnergy = HUGE_VAL;
  const param::RectangleMaps harmonic = param::mapPatches(b->layout, A.sizes, o, &A.problem);
  EXPECT_EQ(harmonic.distortionIterations, 0u);
  std::vector<double> start;
  for (uint32_t p = 0; p < harmonic.patches.size(); ++p) {
    EXPECT_EQ(harmonic.patches[p].m, A.maps.patches[p].m);
    EXPECT_EQ(harmonic.patches[p].n, A.maps.patches[p].n);
    start.push_back(param::patchEnergy(m, harmonic, p));
    EXPECT_GT(start.back(), 4.0);
  }
  std::vector<double> sorted = start;
  std::sort(sorted.begin(), sorted.end());
  ASSERT_LT(sorted.front(), sorted.back());
  o.probeEnergy = 0.5 * (sorted.front() + sorted.back());
  const param::RectangleMaps probe = param::mapPatches(b->layout, A.sizes, o, &A.problem);
  uint32_t lowered = 0;
  for (uint32_t p = 0; p < probe.patches.size(); ++p) {
    const double e = param::patchEnergy(m, probe, p);
    if (start[p] > o.probeEnergy) {
      ++lowered;
      EXPECT_LT(e, start[p]);
      EXPECT_GT(probe.patches[p].energyBefore, 0.0);
    } else {
      EXPECT_EQ(e, start[p]);
      EXPECT_EQ(probe.patches[p].energyBefore, 0.0);
    }
  }
  EXPECT_GT(lowered, 0u);
  EXPECT_LT(lowered, probe.patches.size());
}

bool sameUv(const param::RectangleMaps& a, const param::RectangleMaps& b) {
  if (a.uv.size() != b.uv.size() || a.triangles != b.triangles || a.faceDiagonal != b.faceDiagonal)
    return false;
  for (size_t i = 0; i < a.uv.size(); ++i)
    if (a.uv[i].x != b.uv[i].x || a.uv[i].y != b.uv[i].y) return false;
  return a.distortionIterations == b.distortionIterations && a.flipped == b.flipped;
}

// param::MapCache (the atlas' probes and full map): the maps are bit-identical to those without
// it; a probe copies every patch whose sides did not change and that it would lower, or hold at
// its start, as the earlier probe did; other sizes, another probe energy side or other options
// map again; the full map's pass 1 copies the patches the probe lowered and starts SLIM from the
// harmonic start of those it held.
TEST(RectangleMap, MapCacheGivesTheSameMapsAndRemapsOnlyChangedPatches) {
  const auto b = skewedBlownCube();
  const AtlasResult A = computeAtlas(b->layout, perUnit());
  ASSERT_EQ(A.validate(), "");
  const HalfedgeMesh& m = b->layout.layoutMesh.mesh();
  const uint32_t patches = static_cast<uint32_t>(A.maps.patches.size());
  param::RectangleMapOptions o;
  o.texelsPerUnit = 1;
  o.probe = true;
  o.probeEnergy = HUGE_VAL;
  std::vector<double> start;
  {
    const param::RectangleMaps harmonic = param::mapPatches(b->layout, A.sizes, o, &A.problem);
    for (uint32_t p = 0; p < patches; ++p) start.push_back(param::patchEnergy(m, harmonic, p));
  }
  std::vector<double> sorted = start;
  std::sort(sorted.begin(), sorted.end());
  ASSERT_LT(sorted.front(), sorted.back());
  o.probeEnergy = 0.5 * (sorted.front() + sorted.back());
  uint32_t lowered = 0;
  for (double e : start) lowered += e > o.probeEnergy;
  ASSERT_GT(lowered, 0u);
  ASSERT_LT(lowered, patches);

  const param::RectangleMaps plain = param::mapPatches(b->layout, A.sizes, o, &A.problem);
  param::MapCache cache;
  const param::RectangleMaps cold = param::mapPatches(b->layout, A.sizes, o, &A.problem, &cache);
  EXPECT_EQ(cold.cachedPatches, 0u);
  EXPECT_TRUE(sameUv(cold, plain));
  const param::RectangleMaps warm = param::mapPatches(b->layout, A.sizes, o, &A.problem, &cache);
  EXPECT_EQ(warm.cachedPatches, patches);
  EXPECT_TRUE(sameUv(warm, plain));
  for (uint32_t p = 0; p < patches; ++p)
    EXPECT_EQ(warm.patches[p].energyAfter, plain.patches[p].energyAfter);

  // The full map: pass 1 from the probe.
  param::RectangleMapOptions full = o;
  full.probe = false;
  const param::RectangleMaps fullPlain = param::mapPatches(b->layout, A.sizes, full, &A.problem);
  const param::RectangleMaps fullCached =
      param::mapPatches(b->layout, A.sizes, full, &A.problem, &cache);
  EXPECT_TRUE(sameUv(fullCached, fullPlain));
  EXPECT_EQ(fullCached.diagonalsByMips, fullPlain.diagonalsByMips);
  EXPECT_EQ(fullCached.cachedPatches, lowered);
  EXPECT_EQ(fullCached.cachedStarts, patches - lowered);
  EXPECT_EQ(fullPlain.cachedPatches + fullPlain.cachedStarts, 0u);

  // A higher probe energy holds the patches the first probe lowered: those are mapped again.
  param::RectangleMapOptions higher = o;
  higher.probeEnergy = 2 * sorted.back();
  const param::RectangleMaps held =
      param::mapPatches(b->layout, A.sizes, higher, &A.problem, &cache);
  EXPECT_EQ(held.cachedPatches, patches - lowered);
  EXPECT_TRUE(sameUv(held, param::mapPatches(b->layout, A.sizes, higher, &A.problem)));
  EXPECT_EQ(held.distortionIterations, 0u);

  // Other sizes (every length doubled: still rectangles) miss; other options empty the cache.
  sizing::SizingResult twice = A.sizes;
  for (int32_t& len : twice.length) len *= 2;
  const param::RectangleMaps big = param::mapPatches(b->layout, twice, o, &A.problem, &cache);
  EXPECT_EQ(big.cachedPatches, 0u);
  EXPECT_TRUE(sameUv(big, param::mapPatches(b->layout, twice, o, &A.problem)));
  EXPECT_EQ(big.patches[0].m, 2 * plain.patches[0].m);
  param::RectangleMapOptions fewer = o;
  fewer.distortion.maxIterations = 2;
  const param::RectangleMaps short2 =
      param::mapPatches(b->layout, A.sizes, fewer, &A.problem, &cache);
  EXPECT_EQ(short2.cachedPatches, 0u);
  EXPECT_TRUE(sameUv(short2, param::mapPatches(b->layout, A.sizes, fewer, &A.problem)));
  EXPECT_FALSE(sameUv(short2, plain));  // the must-fail side: fewer iterations, another map
}

// Pass 2 of the full map copies pass 1 for a rectangle none of whose arcs is synced: with every
// arc constraint dropped (all cuts visible) each rectangle's pass-2 map is its pass-1 map (the
// probe at energy 0: every rectangle lowered on its own), up to its diagonals; with every arc kept
// none is copied.
TEST(RectangleMap, PassTwoReusesPassOneWhereNoArcIsSynced) {
  const auto b = skewedBlownCube();
  const AtlasResult A = computeAtlas(b->layout, perUnit());
  ASSERT_EQ(A.validate(), "");
  sizing::SizingResult sizes = A.sizes;
  for (sizing::ArcDrop& d : sizes.drop) d = sizing::ArcDrop::Infeasible;
  param::RectangleMapOptions o;
  o.texelsPerUnit = 1;
  const param::RectangleMaps full = param::mapPatches(b->layout, sizes, o, &A.problem);
  EXPECT_EQ(full.reusedFirstPass, full.patches.size());
  param::RectangleMapOptions slide = o;
  slide.probe = true;
  slide.probeEnergy = 0;
  const param::RectangleMaps first = param::mapPatches(b->layout, sizes, slide, &A.problem);
  ASSERT_EQ(first.uv.size(), full.uv.size());
  for (size_t i = 0; i < full.uv.size(); ++i) {
    EXPECT_EQ(full.uv[i].x, first.uv[i].x);
    EXPECT_EQ(full.uv[i].y, first.uv[i].y);
  }
  EXPECT_EQ(full.flipped, 0u);
  EXPECT_EQ(full.distortionIterations, 2 * first.distortionIterations);
  const param::RectangleMaps kept = param::mapPatches(b->layout, A.sizes, o, &A.problem);
  EXPECT_EQ(kept.reusedFirstPass, 0u);
}

// patchEnergy (§5 threshold): exactly 4 for a map that is an isometry up to scale, +infinity once
// a triangle flips (the must-fail side), 0 for a patch that is not a rectangle.
TEST(RectangleMap, PatchEnergyIsFourForAnIsometryAndInfiniteWhenFlipped) {
  const auto b = handLayout(test::grid(3, 2), {});
  ASSERT_EQ(b->layout.patches.patches.size(), 1u);
  AtlasOptions o = perUnit();
  o.targets.texelsPerUnit = 2;  // the map is (2x, 2y): an isometry up to scale
  const AtlasResult A = computeAtlas(b->layout, o);
  ASSERT_EQ(A.validate(), "");
  const HalfedgeMesh& m = b->layout.layoutMesh.mesh();
  EXPECT_EQ(std::min(A.maps.patches[0].m, A.maps.patches[0].n), 4);  // 3 x 2 units, 2 per unit
  EXPECT_EQ(std::max(A.maps.patches[0].m, A.maps.patches[0].n), 6);
  EXPECT_NEAR(param::patchEnergy(m, A.maps, 0), 4.0, 1e-12);
  param::RectangleMaps flipped = A.maps;
  const auto& tri = flipped.triangles[0];
  std::swap(flipped.uv[tri[0]], flipped.uv[tri[1]]);
  EXPECT_EQ(param::patchEnergy(m, flipped, 0), HUGE_VAL);
  param::RectangleMaps square = A.maps;
  square.patches[0].kind = param::PatchMapKind::BoundingSquare;
  EXPECT_EQ(param::patchEnergy(m, square, 0), 0.0);
}

// Two side vertices joined only through triangles degenerate in 3D (fg_a4f_tanker: unwelded
// vertices stitched by input faces with coincident corners, refined into quads on one line): the
// bottom side runs s0 -> s1 -> s2 -> s4, quad D = (s1, s2, e, f) has all four corners on the line
// y = z = 0 (e, f inside the patch), and so has the triangle (s0, s1, f). Those triangles have no
// energy, s1 is held by nothing else, and the other triangles of s2 pull it towards s1: sliding,
// s2 stopped at 0.9 of the way to s1 at every step and ended 3e-5 texels from it, one UV for a
// 3D edge of length 0.5 (on the tanker, a visible cut's edge collapsed onto the corner of the x1
// cut beside it, and the seam check read it as that cut's). The two keep their place, at the
// 3D-length spacing of the side.
TEST(RectangleMap, SideVerticesJoinedByDegenerateTrianglesDoNotSlideOntoOneUv) {
  PolygonSoup soup;
  const uint32_t s0 = 0, s1 = 1, f = 2, e = 3, s2 = 4, s4 = 5, t0 = 6, t1 = 7, t2 = 8, t3 = 9;
  soup.positions = {{0, 0, 0},           {1, 0, 0},          {1.1, 0, 0},         {1.3, 0, 0},
                    {1.5, 0, 0},         {3.98, 0, 0},       {0.03, 0.57, 0.25},  {0.9, 0.63, -0.02},
                    {0.84, 0.75, -0.21}, {2.37, 1.2, 0.07}};
  soup.addFace({s0, s1, f, t0});
  soup.addFace({s1, s2, e, f});  // on one line
  soup.addFace({f, e, t1, t0});
  soup.addFace({e, s2, s4, t3});
  soup.addFace({e, t3, t2, t1});
  const auto b = handLayout(soup, {{t0, {{{t1, 1}, {s0, 0}}}}});  // t0: a corner
  ASSERT_EQ(b->layout.patches.patches.size(), 1u);
  ASSERT_TRUE(b->layout.patches.patches[0].rectangular());
  AtlasOptions o = perUnit();
  o.targets.texelsPerUnit = 4;
  const AtlasResult A = computeAtlas(b->layout, o);
  ASSERT_EQ(A.validate(), "");
  EXPECT_EQ(A.maps.flipped, 0u);
  EXPECT_EQ(A.maps.pinnedSideVertices, 4u);  // s1 and s2, in both passes
  std::map<uint32_t, Vec2d> uv;
  for (uint32_t i = 0; i < A.maps.vertexOf.size(); ++i) uv[A.maps.vertexOf[i]] = A.maps.uv[i];
  const auto dist = [&](uint32_t a, uint32_t c) { return std::hypot(uv[a].x - uv[c].x, uv[a].y - uv[c].y); };
  const double side = dist(s0, s4);
  EXPECT_GT(side, 8.0);
  EXPECT_NEAR(dist(s0, s1), side * 1.0 / 3.98, 1e-9);
  EXPECT_NEAR(dist(s1, s2), side * 0.5 / 3.98, 1e-9);  // was 3e-5
}

}  // namespace
}  // namespace rectatlas::core
