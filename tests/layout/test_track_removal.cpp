// Track removal (layout/track_removal.h, the authors' post-pass of METHOD-NOTES after §3.8):
// exact answers on hand-traced graphs and on meshes built in code, removable chains and chains
// that must stay (a T's bar before its stem, a concave corner's track), and a tube whose two
// patches meet along two chains.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>

#include "../mesh_builders.h"
#include "rectatlas/core/atlas.h"
#include "rectatlas/core/halfedge_mesh.h"
#include "rectatlas/core/io.h"
#include "rectatlas/core/layout.h"
#include "rectatlas/core/layout/track_removal.h"

namespace rectatlas::core {
namespace {

// An open tube of nu x nv quads around the z axis: vertex (i, j) = j * nu + (i mod nu), the two
// end circles j = 0 and j = nv are boundary loops.
PolygonSoup tube(uint32_t nu, uint32_t nv) {
  PolygonSoup m;
  const double kPi = 3.14159265358979323846;
  for (uint32_t j = 0; j <= nv; ++j)
    for (uint32_t i = 0; i < nu; ++i)
      m.positions.push_back({std::cos(2 * kPi * i / nu), std::sin(2 * kPi * i / nu), double(j)});
  auto id = [nu](uint32_t i, uint32_t j) { return j * nu + i % nu; };
  for (uint32_t j = 0; j < nv; ++j)
    for (uint32_t i = 0; i < nu; ++i) m.addFace({id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
  return m;
}

// A hand-traced graph on a pure-quad mesh (its own layout mesh): the polyline through the given
// vertices (consecutive ones adjacent) is traced.
struct Traced {
  HalfedgeMesh mesh;
  layout::LayoutMesh lm;
  std::vector<uint8_t> edges;
  explicit Traced(const PolygonSoup& soup) : mesh(HalfedgeMesh::build(soup)) {
    lm = layout::refineForLayout(mesh);
    edges.assign(mesh.edgeCount(), 0);
  }
  void trace(const std::vector<uint32_t>& path) {
    for (size_t k = 0; k + 1 < path.size(); ++k) {
      bool found = false;
      mesh.forEachOutgoing(VertexId(path[k]), [&](HalfedgeId h) {
        if (mesh.head(h).idx == path[k + 1]) edges[HalfedgeMesh::edge(h).idx] = 1, found = true;
      });
      ASSERT_TRUE(found) << path[k] << " - " << path[k + 1];
    }
  }
  layout::PatchLayout extract() const { return layout::extractPatches(lm, edges); }
};

uint32_t g4(uint32_t i, uint32_t j) { return j * 5 + i; }  // vertex (i, j) of test::grid(4, 4)

TEST(TrackRemoval, CrossInAGridGoesToOnePatch) {
  // Lines x = 2 and y = 2 across a 4 x 4 grid: four 2 x 2 rectangles (open). The four half-lines
  // from the centre are arcs; each is a whole side of the two patches beside it (corners at the
  // centre crossing and at the boundary), so the first one tried goes: two quadrants merge into a
  // 4 x 2 half. At the centre that half is now straight, so the two half-lines along it must stay
  // (one side would turn concave), but the opposite half-line still separates two corners: it
  // goes. The centre then has degree 2 and is straight on both sides, so the remaining line is
  // one chain from boundary to boundary, a whole side of both halves: it goes too. 3 tracks, 2 +
  // 2 + 4 edges, one patch, whatever the order.
  Traced t(test::grid(4, 4));
  t.trace({g4(2, 0), g4(2, 1), g4(2, 2), g4(2, 3), g4(2, 4)});
  t.trace({g4(0, 2), g4(1, 2), g4(2, 2), g4(3, 2), g4(4, 2)});
  const layout::PatchLayout before = t.extract();
  ASSERT_EQ(before.patches.size(), 4u);
  ASSERT_EQ(before.nonRectangularPatches(), 0u);
  for (auto order : {layout::TrackOrder::ArcIndex, layout::TrackOrder::LongestFirst,
                     layout::TrackOrder::ShortestFirst}) {
    std::vector<uint8_t> edges = t.edges;
    const layout::TrackRemovalReport r = layout::removeRedundantTracks(t.lm, before, edges, nullptr, order);
    EXPECT_EQ(r.removedTracks, 3u);
    EXPECT_EQ(r.removedEdges, 8u);
    const layout::PatchLayout after = layout::extractPatches(t.lm, edges);
    EXPECT_EQ(after.patches.size(), 1u);
    EXPECT_EQ(layout::validate(after, t.lm), "");
    EXPECT_EQ(std::count(edges.begin(), edges.end(), 1), 0);
  }
}

TEST(TrackRemoval, TBarStaysUntilItsStemIsGone) {
  // Line x = 2 across the grid and a stem from (2, 2) to (4, 2) ending on it: 3 patches (the
  // left half, two right quadrants). The bar's two arcs meet at the T-node (2, 2), where the left
  // half is straight: removing either would leave a concave turn, so they stay. The stem is a
  // whole side of both quadrants (corners at the T-node and on the boundary): it goes. Then the
  // bar is one chain with corners on both sides at both boundary ends: it goes. 2 tracks, 2 + 4
  // edges, one patch.
  Traced t(test::grid(4, 4));
  t.trace({g4(2, 0), g4(2, 1), g4(2, 2), g4(2, 3), g4(2, 4)});
  t.trace({g4(2, 2), g4(3, 2), g4(4, 2)});
  const layout::PatchLayout before = t.extract();
  ASSERT_EQ(before.patches.size(), 3u);
  std::vector<uint8_t> edges = t.edges;
  const layout::TrackRemovalReport r = layout::removeRedundantTracks(t.lm, before, edges);
  EXPECT_EQ(r.removedTracks, 2u);
  EXPECT_EQ(r.removedEdges, 6u);
  EXPECT_EQ(layout::extractPatches(t.lm, edges).patches.size(), 1u);
}

uint32_t g6(uint32_t i, uint32_t j) { return j * 7 + i; }  // vertex (i, j) of test::grid(6, 6)

TEST(TrackRemoval, PinwheelStays) {
  // The sides of the centre square [2, 4]^2 of a 6 x 6 grid, each extended one way to the
  // boundary: x = 2 up, y = 4 right, x = 4 down, y = 2 left. Each line starts at a T-node on the
  // previous one: 5 rectangles (the centre and four around it). Every line is split into two
  // arcs by the T-node on it, and at that T-node the patch on the far side of the arc is straight
  // (the line runs on): no arc is a whole side of both its patches, nothing may go.
  Traced t(test::grid(6, 6));
  t.trace({g6(2, 2), g6(2, 3), g6(2, 4), g6(2, 5), g6(2, 6)});
  t.trace({g6(2, 4), g6(3, 4), g6(4, 4), g6(5, 4), g6(6, 4)});
  t.trace({g6(4, 4), g6(4, 3), g6(4, 2), g6(4, 1), g6(4, 0)});
  t.trace({g6(4, 2), g6(3, 2), g6(2, 2), g6(1, 2), g6(0, 2)});
  const layout::PatchLayout before = t.extract();
  ASSERT_EQ(before.patches.size(), 5u);
  ASSERT_EQ(before.nonRectangularPatches(), 0u);
  ASSERT_EQ(before.arcs.size(), 8u + 8u);  // 8 inner arcs; the boundary split at 4 grid corners
                                           // and 4 line ends
  std::vector<uint8_t> edges = t.edges;
  const layout::TrackRemovalReport r = layout::removeRedundantTracks(t.lm, before, edges);
  EXPECT_EQ(r.removedTracks, 0u);
  EXPECT_EQ(r.tested, 4u * 8u);  // each of the 4 conflict levels (track_removal.h) tests the 8
                                 // inner arcs once; the boundary arcs are not candidates
  EXPECT_EQ(edges, t.edges);
}

TEST(TrackRemoval, TubeCutTwiceBecomesOneRectangle) {
  // An open tube cut by two lines from end to end (i = 0 and i = 4 of 8): two open rectangles,
  // each line a whole side of both (corners where it meets the end circles). Removing one line
  // merges the two along it while they still meet along the other: the merged patch's contour
  // (§3.9, traced on halfedges) is one loop that runs up the remaining line on one side and down
  // on the other, with four corners at its two ends: a topological rectangle (the tube cut open
  // along one line), as Gmcg's artificial singularity makes of an open tube. (This test used to
  // keep both lines, calling the merge an annulus: as faces it is, but cut along the remaining
  // line it is a disk.) The last line separates one patch from itself: it stays.
  Traced t(tube(8, 3));
  t.trace({0, 8, 16, 24});
  t.trace({4, 12, 20, 28});
  const layout::PatchLayout before = t.extract();
  ASSERT_EQ(before.patches.size(), 2u);
  ASSERT_EQ(before.nonRectangularPatches(), 0u);
  std::vector<uint8_t> edges = t.edges;
  const layout::TrackRemovalReport r = layout::removeRedundantTracks(t.lm, before, edges);
  EXPECT_EQ(r.removedTracks, 1u);
  EXPECT_EQ(r.removedEdges, 3u);
  const layout::PatchLayout one = layout::extractPatches(t.lm, edges);
  ASSERT_EQ(one.patches.size(), 1u);
  EXPECT_TRUE(one.patches[0].rectangular());
  EXPECT_EQ(layout::validate(one, t.lm), "");
  // A third line (i = 2): three patches; two of the lines go, one patch again.
  t.trace({2, 10, 18, 26});
  const layout::PatchLayout three = t.extract();
  ASSERT_EQ(three.patches.size(), 3u);
  edges = t.edges;
  const layout::TrackRemovalReport r3 = layout::removeRedundantTracks(t.lm, three, edges);
  EXPECT_EQ(r3.removedTracks, 2u);
  const layout::PatchLayout again = layout::extractPatches(t.lm, edges);
  EXPECT_EQ(again.patches.size(), 1u);
  EXPECT_EQ(layout::validate(again, t.lm), "");
}

TEST(TrackRemoval, ConcaveCornerTrackStays) {
  // An L: the 4 x 4 grid without its top-right 2 x 2 quads. The concave corner (2, 2) is a
  // boundary vertex with 3 faces (irregular, §3.1) and spawns one motorcycle, which continues one
  // of the two boundary lines through the corner to the far boundary: two rectangles. At the
  // corner the patch on the boundary line's side is straight, so the track must stay. (Gmcg
  // takes the concave corner into a fenced region with grid corners and may spawn nothing: then
  // there is no track to remove either.)
  PolygonSoup l;
  const PolygonSoup g = test::grid(4, 4);
  l.positions = g.positions;
  for (uint32_t j = 0; j < 4; ++j)
    for (uint32_t i = 0; i < 4; ++i)
      if (i < 2 || j < 2) l.addFace({g4(i, j), g4(i + 1, j), g4(i + 1, j + 1), g4(i, j + 1)});
  for (LayoutMode mode : {LayoutMode::Mcg, LayoutMode::Gmcg}) {
    const HalfedgeMesh m = HalfedgeMesh::build(l);
    LayoutOptions options;
    options.mode = mode;
    const LayoutResult r = computeLayout(m, options);
    EXPECT_EQ(r.validate(), "");
    EXPECT_EQ(r.trackRemoval.removedTracks, 0u);
    EXPECT_EQ(r.patchCount(), r.tracedPatches);
    if (mode == LayoutMode::Mcg) {
      EXPECT_EQ(r.patchCount(), 2u);
      EXPECT_EQ(r.graph.report.motorcycles, 1u);
      EXPECT_EQ(r.patches.nonRectangularPatches(), 0u);
    }
  }
}

TEST(TrackRemoval, SubdividedCubeIsTwoPatchesInBothModes) {
  // The traced graph is the 12 cube edges, 6 patches (test_layout.cpp). Each cube edge joins two
  // corners where both faces beside it sweep one face: removable. After a removal the two other
  // edges at each of its corners have the merged patch straight on one side, so no corner serves
  // two removals: at most 8 / 2 = 4 removals, at least 2 patches (a sphere is never one
  // rectangle). The order reaches 4 (a perfect matching of the cube's edges): two strips of
  // three faces (3n x n), like the two pieces of a tennis ball, each closed with four of the
  // eight cube corners as its corners. The remaining 8 cube edges form the seam: every corner has
  // graph degree 2 with a corner on one side, so all 8 are nodes and the seam is 8 arcs; each
  // strip's two long sides pass the other strip's 4 corners straight (4 nodes inside its sides).
  for (uint32_t n = 1; n <= 5; ++n)
    for (LayoutMode mode : {LayoutMode::Mcg, LayoutMode::Gmcg}) {
      const HalfedgeMesh m = HalfedgeMesh::build(test::subdividedCube(n));
      LayoutOptions options;
      options.mode = mode;
      const LayoutResult r = computeLayout(m, options);
      EXPECT_EQ(r.validate(), "") << n;
      EXPECT_EQ(r.tracedPatches, 6u) << n;
      ASSERT_EQ(r.patchCount(), 2u) << n;
      EXPECT_EQ(r.mcgPatches, 2u) << n;
      EXPECT_EQ(r.trackRemoval.removedTracks, 4u) << n;
      EXPECT_EQ(r.trackRemoval.removedEdges, 4 * n) << n;
      EXPECT_EQ(r.fallbacks.removalReverted, 0u);
      EXPECT_EQ(r.patches.arcs.size(), 8u) << n;
      std::set<uint32_t> corners;
      for (const layout::Patch& p : r.patches.patches) {
        EXPECT_TRUE(p.rectangular()) << n;
        EXPECT_FALSE(p.open);
        EXPECT_EQ(p.faceCount, 3 * n * n) << n;
        EXPECT_EQ(p.tNodes, 4u);
        for (uint32_t c = p.firstCorner; c < p.firstCorner + p.cornerCount; ++c)
          corners.insert(r.patches.corners[c]);
      }
      EXPECT_EQ(corners.size(), 8u) << n;
      for (uint32_t c : corners) EXPECT_EQ(m.valence(VertexId(c)), 3u);
      const nlohmann::json j = layoutReportJson(r);
      EXPECT_EQ(j["removed_tracks"], 4);
      EXPECT_EQ(j["traced_patches"], 6);
      EXPECT_EQ(j["patches"], 2);
    }
}

TEST(TrackRemoval, CubeStripsMapWithoutFlip) {
  // The two 3n x n strips of the cube fold over two cube edges each; unfolded they are flat
  // rectangles, so the atlas stage maps them without a flipped triangle.
  const HalfedgeMesh m = HalfedgeMesh::build(test::subdividedCube(4));
  const LayoutResult r = computeLayout(m);
  ASSERT_EQ(r.patchCount(), 2u);
  AtlasOptions o;
  o.targets.texelsPerUnit = 2;
  const AtlasResult A = computeAtlas(r, o);
  EXPECT_EQ(A.validate(), "");
  EXPECT_EQ(A.stats.flipped, 0u);
}

// The size cap (LayoutOptions::maxPatchSide, track_removal.h) on the cube (in units of its side, area 6):
// with cap 1 (sqrt 6 = 2.45) two faces may merge across a unit edge (extent 2), a 2 x 1 pair
// and a third face may not (extent 3 > 2.45: the blocked removals are counted), so the cube does
// not become the two 3 x 1 strips; every patch stays within 2.45 in both directions. Cap 1.25
// (3.06) lets the strips through again.
TEST(TrackRemoval, SizeCapKeepsTheCubeStripsShort) {
  for (uint32_t n = 1; n <= 3; ++n) {
    const HalfedgeMesh m = HalfedgeMesh::build(test::subdividedCube(n));
    LayoutOptions options;
    options.maxPatchSide = 1;
    const LayoutResult r = computeLayout(m, options);
    EXPECT_EQ(r.validate(), "") << n;
    EXPECT_GT(r.patchCount(), 2u) << n;
    EXPECT_GT(r.trackRemoval.sizeCapped, 0u) << n;
    EXPECT_GT(r.trackRemoval.removedTracks, 0u) << n;
    EXPECT_EQ(layoutReportJson(r)["size_capped_tracks"], r.trackRemoval.sizeCapped);
    for (const layout::Patch& p : r.patches.patches) EXPECT_LE(p.faceCount, 2 * n * n) << n;
    options.maxPatchSide = 1.25;
    const LayoutResult loose = computeLayout(m, options);
    EXPECT_EQ(loose.patchCount(), 2u) << n;
    EXPECT_EQ(loose.trackRemoval.sizeCapped, 0u) << n;
  }
}

TEST(TrackRemoval, OffKeepsTheTracedGraph) {
  const HalfedgeMesh m = HalfedgeMesh::build(test::subdividedCube(3));
  LayoutOptions options;
  options.removeTracks = false;
  const LayoutResult r = computeLayout(m, options);
  EXPECT_EQ(r.patchCount(), 6u);
  EXPECT_EQ(r.trackRemoval.removedTracks, 0u);
}

// removeRedundantTracks with a scratch reused across calls removes the same chains as without,
// in every order, on a traced corpus graph; and LayoutOptions::fastRemoval (reused arrays,
// moved base layouts) gives the same layout and report in both modes, virtual turns included
// (Gmcg), as the previous path.
TEST(TrackRemoval, ReusedScratchRemovesTheSameChains) {
  for (const char* name : {"qf_bunny_5k.obj", "qf_armadillo_10k.obj"}) {
    const std::filesystem::path path = std::filesystem::path(RA_SHARED_DIR) / "corpus" / name;
    if (!std::filesystem::exists(path)) GTEST_SKIP() << "no corpus mesh " << path;
    const HalfedgeMesh mesh = HalfedgeMesh::build(readMesh(path.string()));
    LayoutOptions traceOnly;
    traceOnly.mode = LayoutMode::Mcg;
    traceOnly.removeTracks = false;
    const LayoutResult t = computeLayout(mesh, traceOnly);
    std::vector<uint8_t> traced(t.graph.edgeMotorcycle.size());
    for (size_t e = 0; e < traced.size(); ++e) traced[e] = t.graph.edgeMotorcycle[e] != kInvalidIndex;
    layout::TrackRemovalScratch scratch;  // reused by the three orders
    for (auto order : {layout::TrackOrder::ArcIndex, layout::TrackOrder::LongestFirst,
                       layout::TrackOrder::ShortestFirst}) {
      std::vector<uint8_t> a = traced, b = traced;
      const layout::TrackRemovalReport ra =
          layout::removeRedundantTracks(t.layoutMesh, t.patches, a, nullptr, order);
      const layout::TrackRemovalReport rb =
          layout::removeRedundantTracks(t.layoutMesh, t.patches, b, nullptr, order, scratch);
      EXPECT_GT(ra.removedTracks, 5u) << name;
      EXPECT_EQ(ra.removedTracks, rb.removedTracks) << name;
      EXPECT_EQ(ra.removedEdges, rb.removedEdges) << name;
      EXPECT_EQ(ra.tested, rb.tested) << name;
      EXPECT_EQ(a, b) << name;
    }
    for (LayoutMode mode : {LayoutMode::Mcg, LayoutMode::Gmcg}) {
      LayoutOptions previous;
      previous.mode = mode;
      previous.fastRemoval = false;
      LayoutOptions fast;
      fast.mode = mode;
      const LayoutResult p = computeLayout(mesh, previous), f = computeLayout(mesh, fast);
      EXPECT_EQ(f.validate(), "") << name;
      EXPECT_GT(f.trackRemoval.removedTracks, 0u) << name;
      EXPECT_EQ(p.patches.edgeInGraph, f.patches.edgeInGraph) << name;
      EXPECT_EQ(layoutJson(p), layoutJson(f)) << name;
      nlohmann::json jp = layoutReportJson(p), jf = layoutReportJson(f);
      jp.erase("seconds"), jf.erase("seconds");
      EXPECT_EQ(jp, jf) << name;
    }
  }
}

}  // namespace
}  // namespace rectatlas::core
