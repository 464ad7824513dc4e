// The layout stage in MCG mode: exact answers on meshes built in code (derived in the comments),
// validate() on the corpus, and must-fail cases for validate().
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "../mesh_builders.h"
#include "rectatlas/core/halfedge_mesh.h"
#include "rectatlas/core/io.h"
#include "rectatlas/core/layout.h"
#include "../scratch_dir.h"

namespace rectatlas::core {
namespace {

using layout::RefinedVertexKind;

struct Built {
  HalfedgeMesh mesh;
  LayoutResult result;
};

// The mesh must outlive the layout (LayoutMesh keeps a pointer to it): keep both on the heap.
std::unique_ptr<Built> layoutOf(const PolygonSoup& soup, const LayoutOptions& options = {}) {
  auto b = std::make_unique<Built>();
  b->mesh = HalfedgeMesh::build(soup);
  EXPECT_EQ(b->mesh.validateConnectivity(), "");
  b->result = computeLayout(b->mesh, options);
  return b;
}

uint32_t rectangles(const LayoutResult& r) {
  uint32_t n = 0;
  for (const layout::Patch& p : r.patches.patches) n += p.rectangular();
  return n;
}

TEST(Refinement, PureQuadIsUsedAsIs) {
  const HalfedgeMesh m = HalfedgeMesh::build(test::grid(3, 2));
  const layout::LayoutMesh lm = layout::refineForLayout(m);
  EXPECT_FALSE(lm.refined());
  EXPECT_EQ(&lm.mesh(), &m);
  EXPECT_EQ(lm.kind(VertexId(5)), RefinedVertexKind::Original);
  EXPECT_FALSE(lm.isCC(EdgeId(0)));
}

TEST(Refinement, TriangleAndQuadAreSplitIntoQuadsWithTags) {
  // A unit quad and a triangle sharing the edge (1,0)-(1,1). V = 5, E = 6, F = 2 (7 corners).
  // Refined: V = 5 + 6 + 2 = 13, F = 7 quads, E = 4 x 2 + 3 x 2 halves... count: every input edge
  // gives 2 halves (12), every corner one CC edge (7): E = 19. Euler 13 - 19 + 7 = 1 (a disk).
  PolygonSoup s;
  s.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {2, 0.5, 0}};
  s.addFace({0, 1, 2, 3});
  s.addFace({1, 4, 2});
  const HalfedgeMesh m = HalfedgeMesh::build(s);
  const layout::LayoutMesh lm = layout::refineForLayout(m);
  ASSERT_TRUE(lm.refined());
  const HalfedgeMesh& r = lm.mesh();
  EXPECT_EQ(r.validateConnectivity(), "");
  EXPECT_EQ(r.vertexCount(), 13u);
  EXPECT_EQ(r.faceCount(), 7u);
  EXPECT_EQ(r.edgeCount(), 19u);
  uint32_t cc = 0, kinds[3] = {0, 0, 0};
  for (uint32_t e = 0; e < r.edgeCount(); ++e) cc += lm.isCC(EdgeId(e));
  for (uint32_t v = 0; v < r.vertexCount(); ++v) ++kinds[int(lm.kind(VertexId(v)))];
  EXPECT_EQ(cc, 7u);
  EXPECT_EQ(kinds[0], 5u);
  EXPECT_EQ(kinds[1], 6u);
  EXPECT_EQ(kinds[2], 2u);
  uint32_t fromQuad = 0;
  for (uint32_t f = 0; f < r.faceCount(); ++f) {
    EXPECT_EQ(r.degree(FaceId(f)), 4u);
    fromQuad += lm.originFace(FaceId(f)) == 0;
  }
  EXPECT_EQ(fromQuad, 4u);
}

TEST(Refinement, TJunctionClosesTheSlit) {
  // Two stacked unit quads left, one 1 x 2 quad right (test_mesh.cpp): vertex 3 = (1,1) lies on
  // the right quad's side. The right quad is refined as a pentagon; its two slit sides share the
  // edge points of the left quads' edges, so the refined mesh has no boundary along x = 1.
  PolygonSoup s;
  s.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {0, 2, 0}, {1, 2, 0}, {2, 0, 0}, {2, 2, 0}};
  s.addFace({0, 1, 3, 2});
  s.addFace({2, 3, 5, 4});
  s.addFace({1, 6, 7, 5});
  const HalfedgeMesh m = HalfedgeMesh::build(s);
  const layout::LayoutMesh lm = layout::refineForLayout(m);
  ASSERT_TRUE(lm.refined());
  EXPECT_EQ(lm.report.tjunctionCorners, 1u);
  EXPECT_EQ(lm.report.slitSidesClosed, 2u);
  EXPECT_EQ(lm.report.slitSidesOpen, 0u);
  const HalfedgeMesh& r = lm.mesh();
  EXPECT_EQ(r.validateConnectivity(), "");
  EXPECT_EQ(r.faceCount(), 4u + 4u + 5u);
  EXPECT_FALSE(r.isBoundary(VertexId(3)));  // the junction vertex is now interior
  // The refined boundary is the outer one only: 7 input edges (bottom 2, right 1, top 2, left 2),
  // each halved: 14 boundary halfedges.
  uint32_t boundary = 0;
  for (uint32_t h = 0; h < r.halfedgeCount(); ++h) boundary += r.isBoundary(HalfedgeId(h));
  EXPECT_EQ(boundary, 14u);
}

TEST(LayoutMcg, FlatGridIsOnePatch) {
  // A 5 x 3 grid of quads: the four grid corners have boundary valence 2 (irregular), every other
  // boundary vertex valence 3 and every interior vertex valence 4 (regular). A boundary corner has
  // no interior edge, so nothing spawns: the graph is the boundary alone and the patch is the
  // whole grid. Its loop sweeps one face at each grid corner (4 corners) and two faces at every
  // other boundary vertex (straight). The corners are the only nodes: 4 arcs, one per side.
  auto b = layoutOf(test::grid(5, 3));
  const LayoutResult& r = b->result;
  EXPECT_EQ(r.validate(), "");
  EXPECT_FALSE(r.layoutMesh.refined());
  ASSERT_EQ(r.patchCount(), 1u);
  EXPECT_EQ(r.graph.report.singularities, 4u);
  EXPECT_EQ(r.graph.report.motorcycles, 0u);
  EXPECT_EQ(r.graph.report.artificialSingularities, 0u);
  const layout::Patch& p = r.patches.patches[0];
  EXPECT_TRUE(p.rectangular());
  EXPECT_TRUE(p.open);
  EXPECT_EQ(p.faceCount, 15u);
  std::vector<uint32_t> corners(r.patches.corners.begin(), r.patches.corners.end());
  std::sort(corners.begin(), corners.end());
  EXPECT_EQ(corners, (std::vector<uint32_t>{0, 5, 18, 23}));  // (0,0) (5,0) (0,3) (5,3)
  EXPECT_EQ(r.patches.arcs.size(), 4u);
  EXPECT_EQ(p.sideCount, 4u);
  EXPECT_EQ(p.tNodes, 0u);
}

TEST(LayoutMcg, SubdividedCubeIsSixPatchesForEveryN) {
  // subdividedCube(n): the 8 cube corners have valence 3, every other vertex valence 4, so the
  // straight lines out of a corner run along the 12 cube edges to the next corner (a vertex inside
  // a cube edge has two edges along it, opposite each other). Reduced spawning sends 2 of 3
  // motorcycles per corner: 16, with 8 omitted. Each corner omits the edge whose far corner
  // already spawns towards it when there is one (header of motorcycle_graph.h), so no cube edge is
  // omitted at both ends: 8 cube edges carry one motorcycle, which runs to the far corner (visited
  // at spawn): 8 lateral stops; 4 carry two, which meet head-on: 4 events. All 12 cube edges are
  // traced (12n edges), nothing else is, so the patches are the 6 cube faces, each an n x n
  // rectangle with its 4 cube corners as corners, and the graph has 12 arcs (corners are nodes).
  // Had a cube edge been omitted at both ends, its two faces would merge into one 2n x n
  // rectangle (5 patches); four parallel ones would make an annulus, which the respawn fallback
  // repairs (layout.h). Neither happens: no fallback.
  // These are the figures of the traced graph: track removal (test_track_removal.cpp) is off.
  LayoutOptions traced;
  traced.removeTracks = false;
  for (uint32_t n = 1; n <= 6; ++n) {
    auto b = layoutOf(test::subdividedCube(n), traced);
    const LayoutResult& r = b->result;
    const auto& g = r.graph.report;
    EXPECT_EQ(r.validate(), "") << "n = " << n;
    EXPECT_EQ(r.patchCount(), 6u) << "n = " << n;
    EXPECT_EQ(rectangles(r), 6u);
    EXPECT_EQ(g.singularities, 8u);
    EXPECT_EQ(g.motorcycles, 16u);
    EXPECT_EQ(g.omittedMotorcycles, 8u);
    EXPECT_EQ(g.headOnCollisions, 4u);
    EXPECT_EQ(g.lateralCollisions, 8u);
    EXPECT_EQ(g.tracedEdges, 12 * n);
    EXPECT_EQ(r.patches.arcs.size(), 12u);
    EXPECT_EQ(r.fallbacks.respawnRounds + r.fallbacks.fullSpawning, 0u);
    for (const layout::Patch& p : r.patches.patches) {
      EXPECT_EQ(p.faceCount, n * n);
      EXPECT_EQ(p.tNodes, 0u);
      EXPECT_FALSE(p.open);
    }
  }
  // With every motorcycle spawned (3 per corner, 24) each cube edge carries two, head-on: the
  // same 6 patches.
  LayoutOptions full = traced;
  full.motorcycles.reducedSpawning = false;
  auto b = layoutOf(test::subdividedCube(3), full);
  EXPECT_EQ(b->result.validate(), "");
  EXPECT_EQ(b->result.patchCount(), 6u);
  EXPECT_EQ(b->result.graph.report.motorcycles, 24u);
  EXPECT_EQ(b->result.graph.report.headOnCollisions, 12u);
}

TEST(LayoutMcg, TorusGetsAnArtificialSingularity) {
  // A torus grid has no irregular vertex: its first vertex becomes an artificial singularity with
  // four motorcycles. Two run around the u loop through it in opposite directions and meet
  // head-on on the far side, two do the same on the v loop: 2 head-on events, nu + nv traced
  // edges. The two loops cut the torus into one rectangle (its fundamental domain) whose loop
  // passes the artificial vertex four times, sweeping one face each time: 4 corners. That vertex
  // (graph degree 4) is the only node, so the arcs are the two loops, each used by two sides.
  for (auto [nu, nv] : {std::pair{8u, 6u}, std::pair{7u, 5u}, std::pair{3u, 3u}}) {
    auto b = layoutOf(test::torus(nu, nv));
    const LayoutResult& r = b->result;
    const auto& g = r.graph.report;
    EXPECT_EQ(r.validate(), "");
    ASSERT_EQ(r.patchCount(), 1u);
    EXPECT_TRUE(r.patches.patches[0].rectangular());
    EXPECT_EQ(r.patches.patches[0].faceCount, nu * nv);
    EXPECT_EQ(g.singularities, 0u);
    EXPECT_EQ(g.artificialSingularities, 1u);
    EXPECT_EQ(g.motorcycles, 4u);
    EXPECT_EQ(g.headOnCollisions, 2u);
    EXPECT_EQ(g.lateralCollisions, 0u);
    EXPECT_EQ(g.tracedEdges, nu + nv);
    EXPECT_EQ(r.patches.arcs.size(), 2u);
    for (uint32_t c = 0; c < 4; ++c) EXPECT_EQ(r.patches.corners[c], 0u);
  }
}

// A 2 x 2 grid whose top-right quad is cut to a triangle (its outer corner (2,2) dropped).
PolygonSoup gridWithTriangle() {
  PolygonSoup s = test::grid(2, 2);
  s.corners.resize(s.faceStart[3]);
  s.faceStart.resize(4);
  s.addFace({4, 5, 7});  // (1,1) (2,1) (1,2); vertex 8 = (2,2) is left unreferenced
  return s;
}

TEST(LayoutMcg, GridWithTriangleIsRefinedIntoTwoPatches) {
  // Refined coordinates x2: original vertices at even (x, y), the triangle's face point F near
  // (2.7, 2.7), its edge points (3,2), (3,3) (on the cut diagonal, boundary) and (2,3). 3 x 4 + 3
  // = 15 refined quads. Irregular: the boundary corners (0,0), (4,0), (0,4) (valence 2) and F
  // (interior valence 3); (4,2), (3,3), (2,4) are regular boundary vertices (valence 3, 2 faces).
  // F spawns 2 of its 3 motorcycles; its three lines all end on the boundary (score 1 each), so
  // the first rotation wins: here towards (3,2) and (2,3), omitting (3,3). They run straight to
  // (3,0) and (0,3) (3 CC edges each: edge point - face point - edge point). The bent cut gives a
  // 3 x 3 patch at the origin (corners (0,0), (3,0), F, (0,3)) and a 1 x 6 strip bent around F
  // (corners (3,0), (4,0), (0,4), (0,3); straight at (4,2), (3,3), F and (2,4), 2 faces each).
  // Kept CC edges: 6. Split original faces: the quads at (1,0) and (0,1) and the triangle: 3.
  // (Had the rotation omitted (3,2) or (2,3) instead, still 2 patches: 4 kept CC edges, 2 splits.)
  auto b = layoutOf(gridWithTriangle());
  const LayoutResult& r = b->result;
  const auto& g = r.graph.report;
  EXPECT_EQ(r.validate(), "");
  EXPECT_TRUE(r.layoutMesh.refined());
  EXPECT_EQ(r.layoutMesh.mesh().faceCount(), 15u);
  EXPECT_EQ(g.singularities, 4u);
  EXPECT_EQ(g.motorcycles, 2u);
  EXPECT_EQ(g.boundaryStops, 2u);
  ASSERT_EQ(r.patchCount(), 2u);
  EXPECT_EQ(rectangles(r), 2u);
  std::vector<uint32_t> sizes = {r.patches.patches[0].faceCount, r.patches.patches[1].faceCount};
  std::sort(sizes.begin(), sizes.end());
  EXPECT_EQ(sizes, (std::vector<uint32_t>{6, 9}));
  EXPECT_EQ(r.patches.ccEdgesKept, 6u);
  EXPECT_EQ(r.patches.splitOriginalFaces, 3u);
  EXPECT_EQ(r.patches.originalFacePatch[0], r.patches.facePatch[0]);  // the quad at the origin
}

TEST(LayoutMcg, TJunctionSlitLayout) {
  // The slit mesh of Refinement.TJunctionClosesTheSlit is refined (13 quads) and closed: the
  // pentagon's face point is an interior valence-5 vertex and the junction vertex (1,1) has
  // valence 4 (interior): whatever the count, the layout must be valid and rectangular.
  PolygonSoup s;
  s.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {0, 2, 0}, {1, 2, 0}, {2, 0, 0}, {2, 2, 0}};
  s.addFace({0, 1, 3, 2});
  s.addFace({2, 3, 5, 4});
  s.addFace({1, 6, 7, 5});
  auto b = layoutOf(s);
  EXPECT_EQ(b->result.validate(), "");
  EXPECT_EQ(rectangles(b->result), b->result.patchCount());
}

TEST(LayoutValidate, NamesTheBrokenInvariant) {
  LayoutOptions traced;  // the six cube faces (track removal would leave two patches)
  traced.removeTracks = false;
  auto b = layoutOf(test::subdividedCube(3), traced);
  ASSERT_EQ(b->result.validate(), "");
  {  // Drop the last face of patch 0 from its list: that face is in no patch.
    layout::PatchLayout p = b->result.patches;
    p.patches[0].faceCount -= 1;
    const uint32_t dropped = p.faces[p.patches[0].firstFace + p.patches[0].faceCount];
    EXPECT_EQ(layout::validate(p, b->result.layoutMesh),
              "face " + std::to_string(dropped) + " is in no patch");
  }
  {  // Merge patch 1 into patch 0 (their faces are contiguous in the face list).
    layout::PatchLayout p = b->result.patches;
    p.patches[0].faceCount += p.patches[1].faceCount;
    p.patches.erase(p.patches.begin() + 1);
    for (uint32_t& f : p.facePatch) f = f <= 1 ? 0 : f - 1;
    const std::string problem = layout::validate(p, b->result.layoutMesh);
    EXPECT_NE(problem.find("patch 0 is not connected"), std::string::npos) << problem;
  }
  {  // A face listed in two patches.
    layout::PatchLayout p = b->result.patches;
    p.faces[p.patches[1].firstFace] = p.faces[p.patches[0].firstFace];
    EXPECT_NE(layout::validate(p, b->result.layoutMesh).find("is in two patches"), std::string::npos);
  }
  {  // Untrace one cube edge: the two patches across it are no longer maximal.
    layout::PatchLayout p = b->result.patches;
    const uint32_t e = p.arcHalfedges[0] / 2;
    p.edgeInGraph[e] = 0;
    EXPECT_NE(layout::validate(p, b->result.layoutMesh).find("untraced edge"), std::string::npos);
  }
  {  // A corner lost: the loop says 4, the patch claims 3.
    layout::PatchLayout p = b->result.patches;
    p.patches[2].cornerCount = 3;
    EXPECT_NE(layout::validate(p, b->result.layoutMesh).find("corner count"), std::string::npos);
  }
}

TEST(LayoutValidate, KeptCCEdgeOffItsArc) {
  auto b = layoutOf(gridWithTriangle());
  layout::PatchLayout p = b->result.patches;
  for (uint32_t e = 0; e < p.edgeArc.size(); ++e)
    if (p.edgeInGraph[e] && b->result.layoutMesh.isCC(EdgeId(e))) {
      p.edgeArc[e] = kInvalidIndex;
      break;
    }
  EXPECT_NE(layout::validate(p, b->result.layoutMesh).find("kept CC edge"), std::string::npos);
}

// Side chords (patches.h findSideChords). On test::grid(6, 6), vertex (i, j) = 7j + i, the line
// y = 3 from boundary to boundary dips round the faces of column x = 2 below it: down from (2, 3)
// to (2, depth), across to (3, depth), up to (3, 3). Its four detour vertices get virtual turns
// (n = 4, the path at slots 0 and 2: straight on both sides, as a Gmcg route passing singular
// vertices is, patches.h), so both halves are rectangles with corners on the boundary at
// (0, 0), (6, 0), (6, 3), (0, 3) and (0, 3), (6, 3), (6, 6), (0, 6). The upper one holds the
// detour's faces: its bottom side runs round them, and the untraced edges (2, y)-(3, y) for
// y = depth + 1..3 join two vertices of that side. With depth 2 that is one ear (face (2, 2)
// with three edges on the side, chord (2, 3)-(3, 3)); with depth 1 two nested ones
// (t2q_stanford_bunny_37k's patch 588: the inner face has two edges on the side and two chords).
struct DippedLine {
  HalfedgeMesh mesh;
  layout::LayoutMesh lm;
  std::vector<uint8_t> traced;
  layout::VirtualTurns turns;
  explicit DippedLine(uint32_t depth) : mesh(HalfedgeMesh::build(test::grid(6, 6))) {
    lm = layout::refineForLayout(mesh);
    traced.assign(mesh.edgeCount(), 0);
    turns.vertexValence.assign(mesh.vertexCount(), 0);
    turns.halfedgeSlot.assign(mesh.halfedgeCount(), -1);
    auto v = [](uint32_t i, uint32_t j) { return j * 7 + i; };
    std::vector<uint32_t> path = {v(0, 3), v(1, 3), v(2, 3)};
    for (uint32_t j = 3; j-- > depth;) path.push_back(v(2, j));
    for (uint32_t j = depth; j <= 3; ++j) path.push_back(v(3, j));
    path.insert(path.end(), {v(4, 3), v(5, 3), v(6, 3)});
    auto halfedge = [&](uint32_t a, uint32_t b) {
      HalfedgeId found;
      mesh.forEachOutgoing(VertexId(a), [&](HalfedgeId h) {
        if (mesh.head(h).idx == b) found = h;
      });
      EXPECT_TRUE(found.valid()) << a << " - " << b;
      return found;
    };
    for (size_t k = 0; k + 1 < path.size(); ++k) traced[HalfedgeMesh::edge(halfedge(path[k], path[k + 1])).idx] = 1;
    for (size_t k = 1; k + 1 < path.size(); ++k) {
      const uint32_t w = path[k];
      if (w != v(2, 3) && w != v(3, 3) && w != v(2, depth) && w != v(3, depth)) continue;
      turns.vertexValence[w] = 4;
      turns.halfedgeSlot[halfedge(w, path[k - 1]).idx] = 0;
      turns.halfedgeSlot[halfedge(w, path[k + 1]).idx] = 2;
    }
  }
};

TEST(LayoutValidate, SideChordsOfAnEarAreFound) {
  for (uint32_t depth : {2u, 1u}) {
    SCOPED_TRACE(depth);
    const DippedLine d(depth);
    const layout::PatchLayout p = layout::extractPatches(d.lm, d.traced, &d.turns);
    ASSERT_EQ(p.patches.size(), 2u);
    ASSERT_EQ(p.nonRectangularPatches(), 0u);
    const std::vector<layout::SideChord> chords = layout::findSideChords(p, d.lm);
    ASSERT_EQ(chords.size(), 3u - depth);
    const uint32_t upper = p.facePatch[3 * 6 + 2];  // face (2, 3)
    std::vector<uint32_t> expected;
    for (uint32_t y = depth + 1; y <= 3; ++y)
      d.mesh.forEachOutgoing(VertexId(y * 7 + 2), [&](HalfedgeId h) {
        if (d.mesh.head(h).idx == y * 7 + 3) expected.push_back(HalfedgeMesh::edge(h).idx);
      });
    for (const layout::SideChord& c : chords) {
      EXPECT_EQ(c.patch, upper);
      EXPECT_NE(std::find(expected.begin(), expected.end(), c.edge), expected.end()) << c.edge;
      // The side is the upper patch's bottom side, from (0, 3) to (6, 3).
      const layout::PatchSide& side = p.sides[c.side];
      EXPECT_EQ(d.mesh.tail(HalfedgeId(p.loopHalfedges[side.first])).idx, 3u * 7);
      EXPECT_EQ(d.mesh.head(HalfedgeId(p.loopHalfedges[side.first + side.count - 1])).idx, 3u * 7 + 6);
    }
    EXPECT_NE(layout::validate(p, d.lm).find("side chord"), std::string::npos) << layout::validate(p, d.lm);
    // With real turns each half has two concave turns and two more corners: open
    // non-rectangles, whose chords are none (only rectangles' sides are straight).
    const layout::PatchLayout real = layout::extractPatches(d.lm, d.traced);
    EXPECT_EQ(real.nonRectangularPatches(), 2u);
    EXPECT_TRUE(layout::findSideChords(real, d.lm).empty());
    EXPECT_EQ(layout::validate(real, d.lm), "");
  }
  // The straight line y = 3: no chord.
  DippedLine straight(3);
  EXPECT_TRUE(layout::findSideChords(layout::extractPatches(straight.lm, straight.traced, &straight.turns), straight.lm).empty());
}

// validate() on every corpus mesh except the two largest (left to tests/bench/bench_layout).
TEST(LayoutCorpus, EveryMeshIsValid) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(RA_SHARED_DIR) / "corpus";
  if (!fs::exists(dir)) GTEST_SKIP() << "no corpus at " << dir;
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string ext = entry.path().extension().string();
    const std::string name = entry.path().filename().string();
    if ((ext == ".obj" || ext == ".ply") && name != "vox_armadillo_225k.ply" &&
        name != "fg_cg57_hd_86k.ply")
      files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  ASSERT_FALSE(files.empty());
  for (const fs::path& file : files) {
    SCOPED_TRACE(file.filename().string());
    auto b = layoutOf(readMesh(file.string()));
    const LayoutResult& r = b->result;
    EXPECT_EQ(r.validate(), "");
    // Every layout face in exactly one patch, every closed patch a rectangle.
    std::vector<uint32_t> count(r.layoutMesh.mesh().faceCount(), 0);
    for (uint32_t f : r.patches.faces) ++count[f];
    EXPECT_EQ(std::count(count.begin(), count.end(), 1u), std::ptrdiff_t(count.size()));
    for (const layout::Patch& p : r.patches.patches) {
      if (!p.open) {
        EXPECT_EQ(p.cornerCount, 4u);
      }
    }
    // Every input face is whole in one patch or split by a kept CC edge.
    for (uint32_t o : r.patches.originalFacePatch)
      EXPECT_TRUE(o < r.patchCount() || o == layout::kSplitFace);
  }
}

// The command writes the report with the keys issue 3 asks for, and the layout file.
TEST(LayoutCli, ReportAndLayoutFiles) {
  const std::filesystem::path mesh = std::filesystem::path(RA_SHARED_DIR) / "corpus" / "suzanne.obj";
  if (!std::filesystem::exists(mesh)) GTEST_SKIP() << "no corpus mesh " << mesh;
  const std::filesystem::path dir = rectatlas::test::scratchPath("rectatlas_test_layout");
  std::filesystem::create_directories(dir);
  const std::string report = (dir / "r.json").string(), out = (dir / "layout.json").string();
  const std::string cmd = std::string(RA_CLI) + " layout " + mesh.string() + " --report " + report +
                          " -o " + out + " --layout mcg";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const nlohmann::json r = nlohmann::json::parse(std::ifstream(report));
  for (const char* key : {"valid", "faces", "patches", "mcg_patches", "singularities", "motorcycles",
                          "cc_edges_kept", "fallbacks", "seconds"})
    EXPECT_TRUE(r.contains(key)) << key;
  EXPECT_TRUE(r["valid"].get<bool>());
  EXPECT_EQ(r["faces"].get<uint32_t>(), 500u);
  EXPECT_EQ(r["patches"], r["mcg_patches"]);
  EXPECT_TRUE(r["fallbacks"].is_object() && r["fallbacks"].empty());
  const nlohmann::json l = nlohmann::json::parse(std::ifstream(out));
  EXPECT_EQ(l["patches"].size(), r["patches"].get<size_t>());
  // Every input face appears once, whole or as the refined quads of a split face.
  std::vector<uint32_t> seen(500, 0);
  for (const auto& p : l["patches"]) {
    EXPECT_EQ(p["corners"].size(), 4u);
    for (const auto& f : p["faces"]) ++seen[f.get<uint32_t>()];
    if (p.contains("partial_faces"))
      for (const auto& pf : p["partial_faces"]) seen[pf[0].get<uint32_t>()] = 1;
  }
  EXPECT_EQ(std::count(seen.begin(), seen.end(), 1u), 500);
  // An unknown mode is refused before any work.
  EXPECT_NE(std::system((std::string(RA_CLI) + " layout " + mesh.string() +
                         " --layout nonsense --report " + report + " 2>/dev/null").c_str()),
            0);
}

// The Mcg run beside the Gmcg one (LayoutOptions::concurrentMcg) gives the layout of the run one
// after the other: the same graph, patch counts, removals and fallbacks, in both modes, and when
// Gmcg gives up (no round allowed: the Mcg layout is used, fallbacks.mcgLayout = 1).
TEST(Layout, ConcurrentMcgRunIsTheSerialOne) {
  const std::filesystem::path dir = std::filesystem::path(RA_SHARED_DIR) / "corpus";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "no corpus at " << dir;
  for (const char* name : {"qf_bunny_5k.obj", "fg_testpilot.obj", "suzanne.obj"})
    for (uint32_t rounds : {24u, 0u})
      for (LayoutMode mode : {LayoutMode::Gmcg, LayoutMode::Mcg}) {
        const HalfedgeMesh mesh = HalfedgeMesh::build(readMesh((dir / name).string()));
        LayoutOptions options;
        options.mode = mode;
        options.maxGmcgRounds = rounds;
        LayoutResult r[2];
        for (int concurrent = 0; concurrent < 2; ++concurrent) {
          options.concurrentMcg = concurrent != 0;
          r[concurrent] = computeLayout(mesh, options);
          EXPECT_EQ(r[concurrent].validate(), "") << name;
        }
        const std::string what = std::string(name) + " rounds " + std::to_string(rounds);
        EXPECT_EQ(r[0].patches.edgeInGraph, r[1].patches.edgeInGraph) << what;
        EXPECT_EQ(r[0].patchCount(), r[1].patchCount()) << what;
        EXPECT_EQ(r[0].mcgPatches, r[1].mcgPatches) << what;
        EXPECT_EQ(r[0].tracedPatches, r[1].tracedPatches) << what;
        EXPECT_EQ(r[0].mcgTracedPatches, r[1].mcgTracedPatches) << what;
        EXPECT_EQ(r[0].trackRemoval.removedTracks, r[1].trackRemoval.removedTracks) << what;
        EXPECT_EQ(r[0].mcgTrackRemoval.removedTracks, r[1].mcgTrackRemoval.removedTracks) << what;
        EXPECT_EQ(layoutReportJson(r[0])["fallbacks"], layoutReportJson(r[1])["fallbacks"]) << what;
        EXPECT_EQ(r[0].fallbacks.gmcgRounds, r[1].fallbacks.gmcgRounds) << what;
        if (mode == LayoutMode::Gmcg && rounds == 0) {
          EXPECT_EQ(r[1].fallbacks.mcgLayout, 1u) << what;
          EXPECT_EQ(r[1].patchCount(), r[1].mcgPatches) << what;
        }
        if (mode == LayoutMode::Mcg || rounds == 0)
          EXPECT_EQ(r[1].patchCount(), r[1].mcgPatches) << what;
        else
          EXPECT_EQ(r[1].fallbacks.mcgLayout, 0u) << what;
      }
}

}  // namespace
}  // namespace rectatlas::core
