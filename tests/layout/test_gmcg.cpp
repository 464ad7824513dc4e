// The generalized motorcycle graph (paper §3.3-3.8): the configurations of Fig. 4 inside a
// regular grid, the consistency conditions of Fig. 8, closed meshes where both modes must agree.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "../mesh_builders.h"
#include "rectatlas/core/halfedge_mesh.h"
#include "rectatlas/core/io.h"
#include "rectatlas/core/layout.h"

namespace rectatlas::core {
namespace {

struct Built {
  HalfedgeMesh mesh;
  LayoutResult result;
};

std::unique_ptr<Built> layoutOf(const PolygonSoup& soup, LayoutMode mode = LayoutMode::Gmcg,
                                bool removeTracks = true, bool spawnAlternative = true) {
  auto b = std::make_unique<Built>();
  b->mesh = HalfedgeMesh::build(soup);
  EXPECT_EQ(b->mesh.validateConnectivity(), "");
  LayoutOptions options;
  options.mode = mode;
  options.removeTracks = removeTracks;
  options.spawnAlternative = spawnAlternative;
  b->result = computeLayout(b->mesh, options);
  return b;
}

// Vertex (i, j) of test::grid(8, 8).
uint32_t g8(uint32_t i, uint32_t j) { return j * 9 + i; }

// Replaces face f of a soup by the given corners (same count or not: the soup is rebuilt).
PolygonSoup replaceFaces(const PolygonSoup& s, const std::vector<uint32_t>& drop,
                         const std::vector<std::vector<uint32_t>>& add) {
  PolygonSoup out;
  out.positions = s.positions;
  for (uint32_t f = 0; f + 1 < s.faceStart.size(); ++f) {
    if (std::find(drop.begin(), drop.end(), f) != drop.end()) continue;
    std::vector<uint32_t> c(s.corners.begin() + s.faceStart[f], s.corners.begin() + s.faceStart[f + 1]);
    out.addFace(c.begin(), c.end());
  }
  for (const auto& c : add) out.addFace(c.begin(), c.end());
  return out;
}

// Face index of grid(8, 8)'s quad with lower-left corner (i, j).
uint32_t q8(uint32_t i, uint32_t j) { return j * 8 + i; }

// The Fig. 4 configurations, each in the middle of an 8 x 8 grid of unit quads.
PolygonSoup triangles() {  // the quad at (4, 4) split by its diagonal: two triangles
  return replaceFaces(test::grid(8, 8), {q8(4, 4)},
                      {{g8(4, 4), g8(5, 4), g8(5, 5)}, {g8(4, 4), g8(5, 5), g8(4, 5)}});
}
PolygonSoup pentagon() {  // the quads at (3, 4) and (4, 4) as a pentagon and a triangle
  return replaceFaces(test::grid(8, 8), {q8(3, 4), q8(4, 4)},
                      {{g8(3, 4), g8(4, 4), g8(5, 4), g8(4, 5), g8(3, 5)},
                       {g8(5, 4), g8(5, 5), g8(4, 5)}});
}
PolygonSoup hole() {  // the quad at (4, 4) removed
  return replaceFaces(test::grid(8, 8), {q8(4, 4)}, {});
}
// The column of quads at i = 4 split lengthwise from row 4 up to the top: the split's lower end
// (4.5, 4) is a T-junction on the quad at (4, 3). Refined, it is a 3-5 pair: the junction vertex
// has valence 3, the face point of the quad it cuts (a pentagon) valence 5.
PolygonSoup tjunction() {
  PolygonSoup s = test::grid(8, 8);
  std::vector<uint32_t> drop, mid;
  for (uint32_t j = 4; j <= 8; ++j) {
    mid.push_back(static_cast<uint32_t>(s.positions.size()));
    s.positions.push_back({4.5, double(j), 0});
  }
  std::vector<std::vector<uint32_t>> add;
  for (uint32_t j = 4; j < 8; ++j) {
    drop.push_back(q8(4, j));
    add.push_back({g8(4, j), mid[j - 4], mid[j - 3], g8(4, j + 1)});
    add.push_back({mid[j - 4], g8(5, j), g8(5, j + 1), mid[j - 3]});
  }
  return replaceFaces(s, drop, add);
}
// The same with the split running down to the bottom too: two T-junctions would cancel; here a
// second one at (4.5, 5) on the quad at (4, 5) (split rows 0..4 and 5..8 apart): two 3-5 pairs.
// The 3-3-5-5 group: the edge (4,4)-(4,5) rotated, which takes one edge from (4,4) and (4,5)
// (valence 3) and gives one to (5,5) and (3,4) (valence 5).
PolygonSoup group3355() {
  // Quads (3,4): (3,4) (4,4) (4,5) (3,5) and (4,4): (4,4) (5,4) (5,5) (4,5) form a hexagon
  // w=(4,5) x1=(3,5) x2=(3,4) u=(4,4) y1=(5,4) y2=(5,5); the rotated edge joins x1 and y1... see
  // the hexagon order: (4,4) (5,4) (5,5) (4,5) (3,5) (3,4). Rotating the shared edge one step
  // counter-clockwise joins (5,4) and (3,5).
  return replaceFaces(test::grid(8, 8), {q8(3, 4), q8(4, 4)},
                      {{g8(5, 4), g8(5, 5), g8(4, 5), g8(3, 5)},
                       {g8(3, 5), g8(3, 4), g8(4, 4), g8(5, 4)}});
}
// A 3-5 pair with a valence-3 partner is Fig. 4 (right); a plain 3-5 pair in a grid is what the
// refined T-junction gives (above).

struct Config {
  const char* name;
  PolygonSoup (*build)();
};

class Fig4 : public ::testing::TestWithParam<Config> {};

// Each configuration is enclosed in one regular fenced region; the four grid corners are the
// degenerate regions of their valence-2 boundary vertices (which spawn nothing: no interior
// edge). So no motorcycle is spawned, and the grid stays one patch, open, its four grid corners
// as corners (a hole leaves it with a second loop). The original graph spawns at every
// singularity and splits it.
TEST_P(Fig4, OneRegularRegionOnePatch) {
  const Config& c = GetParam();
  auto g = layoutOf(c.build());
  const LayoutResult& r = g->result;
  ASSERT_EQ(r.validate(), "") << c.name;
  const RegionCounts rc = regionCounts(r);
  EXPECT_EQ(rc.regular, 1u) << c.name;
  EXPECT_EQ(rc.irregular, 0u) << c.name;
  EXPECT_EQ(rc.degenerate, 4u) << c.name;  // the grid corners
  EXPECT_EQ(r.graph.report.motorcycles, 0u) << c.name;
  EXPECT_EQ(r.patchCount(), 1u) << c.name;
  EXPECT_EQ(r.fallbacks.mcgLayout + r.fallbacks.dissolveSpawn + r.fallbacks.dissolveTrace +
                r.fallbacks.dissolveInvalid,
            0u)
      << c.name;
  EXPECT_GT(r.mcgPatches, 1u) << c.name;
  EXPECT_EQ(r.patches.patches[0].cornerCount, 4u) << c.name;
  // The singularities inside the region count as removed: 1 - 4 corners / singularities.
  EXPECT_DOUBLE_EQ(rc.singularityReduction, 1.0 - 4.0 / rc.singularities) << c.name;

  auto mcg = layoutOf(c.build(), LayoutMode::Mcg);
  EXPECT_EQ(mcg->result.validate(), "") << c.name;
  EXPECT_EQ(mcg->result.patchCount(), r.mcgPatches) << c.name;
  EXPECT_GT(mcg->result.patchCount(), 1u) << c.name;
}

INSTANTIATE_TEST_SUITE_P(Layout, Fig4,
                         ::testing::Values(Config{"triangles", triangles}, Config{"pentagon", pentagon},
                                           Config{"hole", hole}, Config{"tjunction", tjunction},
                                           Config{"group3355", group3355}),
                         [](const auto& p) { return std::string(p.param.name); });

TEST(LayoutGmcg, HoleKeepsItsLoop) {
  // The hole's four corners (three faces each, padded valence 5) are inside the regular region;
  // the hole's boundary is mesh boundary, hence in the graph: the one patch has two loops.
  auto g = layoutOf(hole());
  ASSERT_EQ(g->result.patchCount(), 1u);
  EXPECT_EQ(g->result.patches.patches[0].loopCount, 2u);
  EXPECT_EQ(g->result.patches.nonRectangularPatches(), 1u);  // open: allowed (patches.h)
}

TEST(LayoutGmcg, Group3355ExactMcgCount) {
  // Pure quad, no refinement. Mcg: (4,4) and (4,5) have valence 3 and spawn 2 motorcycles each,
  // (3,4) and (5,5) valence 5 and spawn 3 each; the grid corners spawn nothing. Whatever the
  // collisions, the 10 motorcycles cut the grid; Gmcg spawns none. With the spawning
  // alternative (layout.h) Mcg also traces all 3 + 3 + 5 + 5 = 16 motorcycles and keeps that
  // layout only when track removal leaves it with fewer patches.
  auto mcg = layoutOf(group3355(), LayoutMode::Mcg, true, false);
  EXPECT_EQ(mcg->result.graph.report.singularities, 8u);  // 4 grid corners + the group
  EXPECT_EQ(mcg->result.graph.report.motorcycles, 10u);
  EXPECT_FALSE(mcg->result.fullSpawningChosen);
  auto best = layoutOf(group3355(), LayoutMode::Mcg);
  EXPECT_EQ(best->result.validate(), "");
  EXPECT_LE(best->result.patchCount(), mcg->result.patchCount());
  EXPECT_EQ(best->result.graph.report.motorcycles, best->result.fullSpawningChosen ? 16u : 10u);
  auto g = layoutOf(group3355());
  EXPECT_EQ(g->result.graph.report.motorcycles, 0u);
  EXPECT_EQ(regionCounts(g->result).singularities, 8u);
  EXPECT_DOUBLE_EQ(regionCounts(g->result).singularityReduction, 0.5);
}

// Re-identification after the dissolve fallback (fenced_regions.h): dissolving the 3-3-5-5
// group's regular region leaves its four singular vertices degenerate; re-identifying them at
// the full T_max (20 unit quads) encloses them in one regular region again, of generation 1,
// their degenerate regions marked Dissolved. At a tenth of T_max (2 quads) nothing fits: the
// union of their one-rings alone has more faces, so they stay degenerate.
TEST(LayoutGmcg, ReidentificationRegroupsDissolvedSingularities) {
  const HalfedgeMesh mesh = HalfedgeMesh::build(group3355());
  const layout::LayoutMesh lm = layout::refineForLayout(mesh, {});
  layout::FencedRegions F = layout::identifyFencedRegions(lm, {});
  ASSERT_EQ(F.report.regular, 1u);
  ASSERT_EQ(F.report.degenerate, 4u);  // the grid corners
  uint32_t r = 0;
  while (F.regions[r].kind != layout::RegionKind::Regular) ++r;
  EXPECT_EQ(F.regions[r].generation, 0u);
  std::vector<uint32_t> seeds;
  for (uint32_t v = 0; v < lm.mesh().vertexCount(); ++v)
    if (F.vertexSingular[v] && F.vertexRegion[v] == r) seeds.push_back(v);
  ASSERT_EQ(seeds.size(), 4u);
  layout::dissolveRegion(F, lm.mesh(), r);
  EXPECT_EQ(F.report.regular, 0u);
  EXPECT_EQ(F.report.degenerate, 8u);
  layout::FencedRegions tiny = F;
  EXPECT_EQ(layout::reidentifyRegions(tiny, lm, seeds, 0.1, 1, false, {}), 0u);
  EXPECT_EQ(tiny.report.degenerate, 8u);
  EXPECT_EQ(tiny.report.regular, 0u);
  EXPECT_EQ(layout::reidentifyRegions(F, lm, seeds, 1.0, 1, true, {}), 1u);
  EXPECT_EQ(F.report.regular, 1u);
  EXPECT_EQ(F.report.degenerate, 4u);
  EXPECT_EQ(F.report.reidentified, 1u);
  const uint32_t q = static_cast<uint32_t>(F.regions.size()) - 1;
  EXPECT_EQ(F.regions[q].kind, layout::RegionKind::Regular);
  EXPECT_EQ(F.regions[q].generation, 1u);
  EXPECT_EQ(F.regions[q].singularities, 4u);
  for (uint32_t v : seeds) EXPECT_EQ(F.vertexRegion[v], q) << v;
}

TEST(LayoutGmcg, SubdividedCubeIsSixPatchesInBothModes) {
  // The eight valence-3 corners are isolated: each corner's one-ring is a valid irregular region
  // of valence 3 (n >= 2) that cannot merge (all defects +1, merges need opposite signs) and
  // shrinks back to the corner: a degenerate region. Gmcg spawns exactly as Mcg does
  // (LayoutMcg.SubdividedCubeIsSixPatchesForEveryN): 6 patches, the cube faces. For n = 1 every
  // corner's one-ring reaches the other corners and covers the cube (no fence): given up, the
  // same degenerate regions. (The traced graph: track removal, test_track_removal.cpp, is off.)
  for (uint32_t n = 1; n <= 6; ++n) {
    auto g = layoutOf(test::subdividedCube(n), LayoutMode::Gmcg, false);
    const LayoutResult& r = g->result;
    EXPECT_EQ(r.validate(), "") << n;
    EXPECT_EQ(r.patchCount(), 6u) << n;
    EXPECT_EQ(r.mcgPatches, 6u) << n;
    const RegionCounts rc = regionCounts(r);
    EXPECT_EQ(rc.degenerate, 8u) << n;
    EXPECT_EQ(rc.regular + rc.irregular, 0u) << n;
    EXPECT_EQ(rc.singularityReduction, 0.0) << n;
    EXPECT_EQ(r.graph.report.motorcycles, 16u) << n;
  }
}

TEST(LayoutGmcg, CleanQuadMeshesAgreeWithMcg) {
  // Isolated singularities (no two within T_max of each other): every fenced region is
  // degenerate and the generalized graph is the original one, edge for edge.
  for (uint32_t n = 3; n <= 6; ++n) {
    auto g = layoutOf(test::subdividedCube(n));
    auto mcg = layoutOf(test::subdividedCube(n), LayoutMode::Mcg);
    EXPECT_EQ(g->result.patchCount(), mcg->result.patchCount());
    EXPECT_EQ(g->result.patches.edgeInGraph, mcg->result.patches.edgeInGraph);
  }
}

TEST(LayoutGmcg, TorusGridIsValid) {
  // No singularity at all: the artificial singularity of motorcycle_graph.h, as in Mcg.
  auto g = layoutOf(test::torus(8, 6));
  EXPECT_EQ(g->result.validate(), "");
  EXPECT_EQ(g->result.patchCount(), 1u);
  EXPECT_EQ(g->result.spawning.artificialSingularities, 1u);
}

TEST(LayoutGmcg, TorusWithGroupIsValid) {
  // A 3-3-5-5 group on a torus: a regular region that the artificial singularity's motorcycles
  // have to cross or stop at (routes, stopping pairs): valid in any case.
  PolygonSoup s = test::torus(16, 16);
  auto id = [](uint32_t i, uint32_t j) { return (j % 16) * 16 + (i % 16); };
  // Rotate the edge (0,8)-(1,8): its quads (0,7) and (0,8) as in group3355 (face = j * 16 + i).
  s = replaceFaces(s, {7 * 16 + 0, 8 * 16 + 0},
                   {{id(1, 7), id(1, 8), id(0, 8), id(0, 9)}, {id(0, 9), id(1, 9), id(1, 8), id(1, 7)}});
  auto g = layoutOf(s);
  EXPECT_EQ(g->result.validate(), "");
  EXPECT_EQ(g->result.fallbacks.mcgLayout, 0u);
}

// Fig. 8: a valence-3 region (a cube corner's one-ring); exits listed counter-clockwise around
// the start must carry orientations in the same cyclic order.
TEST(LayoutGmcg, OrderingViolationIsRejected) {
  const HalfedgeMesh m = HalfedgeMesh::build(test::subdividedCube(4));
  const std::vector<uint8_t> singular = layout::singularVertices(m);
  std::vector<uint32_t> ring;
  m.forEachOutgoing(VertexId(0), [&](HalfedgeId h) { ring.push_back(m.face(h).idx); });
  layout::RegionAnalyzer analyzer(m, singular);
  const layout::RegionShape& s = analyzer.analyze(ring);
  ASSERT_TRUE(s.valid());
  ASSERT_EQ(s.valence, 3);
  ASSERT_EQ(s.loop.size(), 6u);  // two edges per cube face, around the corner
  // One straight fence vertex per orientation class: the middle of each face's two fence edges.
  std::vector<uint32_t> pos;
  std::vector<int32_t> o;
  for (uint32_t k = 0; k < s.loop.size(); ++k)
    if (s.turn[k] == 0) pos.push_back(k), o.push_back(s.orientation[k]);
  ASSERT_EQ(pos.size(), 3u);
  EXPECT_EQ(o[1] - o[0], 1);  // one convex turn between consecutive cube faces
  EXPECT_EQ(o[2] - o[1], 1);
  // Consistent: orientations 0, 1, 2 at exits in counter-clockwise order.
  EXPECT_TRUE(layout::spawnOrderConsistent(3, o.data(), pos.data(), 3));
  // Fig. 8 left: distinct orientations, but the start's order sends the motorcycles to 0, 2, 1.
  const int32_t badO[3] = {o[0], o[2], o[1]};
  const uint32_t badPos[3] = {pos[0], pos[2], pos[1]};
  EXPECT_FALSE(layout::spawnOrderConsistent(3, badO, badPos, 3));
  // Two motorcycles leaving through the same orientation.
  const int32_t sameO[3] = {o[0], o[0] + 3, o[2]};
  EXPECT_FALSE(layout::spawnOrderConsistent(3, sameO, pos.data(), 3));
}

// LayoutOptions::fastRounds changes the work, not the layout: on corpus meshes whose fallbacks
// dissolve unspawnable regions (the hopeless-region shortcut of spawning.h is taken), the graph
// is the same edge for edge as on the previous path.
TEST(LayoutGmcg, FastRoundsGiveTheSameLayout) {
  for (const char* name : {"qf_armadillo_10k.obj", "fg_testpilot.obj"}) {
    const std::filesystem::path path = std::filesystem::path(RA_SHARED_DIR) / "corpus" / name;
    if (!std::filesystem::exists(path)) GTEST_SKIP() << "no corpus mesh " << path;
    const HalfedgeMesh mesh = HalfedgeMesh::build(readMesh(path.string()));
    LayoutOptions slow;
    slow.fastRounds = false;
    const LayoutResult a = computeLayout(mesh, slow), b = computeLayout(mesh);
    EXPECT_GT(b.fallbacks.dissolveSpawn, 0u) << name;
    EXPECT_EQ(a.fallbacks.dissolveSpawn, b.fallbacks.dissolveSpawn) << name;
    EXPECT_EQ(a.fallbacks.gmcgRounds, b.fallbacks.gmcgRounds) << name;
    EXPECT_EQ(a.patchCount(), b.patchCount()) << name;
    EXPECT_EQ(a.patches.edgeInGraph, b.patches.edgeInGraph) << name;
    EXPECT_EQ(b.validate(), "") << name;
  }
}

// Side chords (patches.h findSideChords): with re-identification, regularization and wide
// convexifying, routes through t2q_stanford_bunny_37k's regions detour round one or two faces
// while their virtual turns stay straight (patch 588 had two nested ears: 4 flipped triangles in
// the atlas). The regions at the chords are dissolved (dissolve_chord) until no rectangle has
// one; without that check the same run ends with 5 chords in 4 patches.
TEST(LayoutGmcg, SideChordsAreDissolved) {
  const std::filesystem::path path = std::filesystem::path(RA_SHARED_DIR) / "corpus" / "t2q_stanford_bunny_37k.obj";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no corpus mesh " << path;
  const HalfedgeMesh mesh = HalfedgeMesh::build(readMesh(path.string()));
  LayoutOptions options;
  options.fencedRegions.resplitGenerations = 2;
  options.fencedRegions.resplitScale = 0.5;
  options.fencedRegions.regularizePasses = 1;
  options.fencedRegions.convexifyPasses = 1024;
  options.fencedRegions.convexifyTmax = 1.5;
  const LayoutResult r = computeLayout(mesh, options);
  EXPECT_EQ(r.fallbacks.mcgLayout, 0u);
  EXPECT_GT(r.fallbacks.dissolveChord, 0u);
  EXPECT_TRUE(layout::findSideChords(r.patches, r.layoutMesh).empty());
  EXPECT_EQ(r.validate(), "");
  const nlohmann::json j = layoutReportJson(r);
  EXPECT_EQ(j["fallbacks"]["dissolve_chord"].get<uint32_t>(), r.fallbacks.dissolveChord);
  EXPECT_LT(r.patchCount() * 3, r.mcgPatches);
}


// The stopping-pair trial (layout.h, dissolve_stopping). A slab one face thick, 1 x 2 x 3 quads
// (osd_catmark_car's component 24, positions rounded to 1e-4): its eight valence-3 corners pair
// up across the thickness into four valence-2 regions of 4 faces, two of them abutting along
// the middle of each long side. A star path leaving one region along that side enters the
// other, where the only zero-turn exit crosses that region's own star exit (§3.8 refuses it):
// five stopping pairs, seven patches, where the original graph has two. The trial dissolves the
// four regions and keeps the two-patch layout of the eight degenerate corners.
PolygonSoup carSlab() {
  PolygonSoup s;
  const double p[][3] = {
      {0.8476, -1.2958, 0.6071}, {0.8476, -1.3168, 0.6158}, {0.8476, -1.3529, 0.5879},
      {0.8476, -1.3835, 0.4814}, {0.8971, -1.2960, 0.6020}, {0.8921, -1.3170, 0.6100},
      {0.9196, -1.3531, 0.5831}, {0.9464, -1.3836, 0.4814}, {0.9254, -1.3083, 0.5710},
      {0.8476, -1.3085, 0.5741}, {0.8476, -1.3385, 0.4814}, {0.9474, -1.3403, 0.4814},
      {0.7698, -1.3083, 0.5710}, {0.7981, -1.2960, 0.6020}, {0.8031, -1.3170, 0.6100},
      {0.7756, -1.3531, 0.5831}, {0.7488, -1.3836, 0.4814}, {0.7478, -1.3403, 0.4814},
      {0.8476, -1.3729, 0.4660}, {0.9286, -1.3725, 0.4660}, {0.9286, -1.3502, 0.4660},
      {0.8476, -1.3471, 0.4660}, {0.7665, -1.3725, 0.4660}, {0.7665, -1.3502, 0.4660},
  };
  const uint32_t f[][4] = {
      {8, 4, 5, 6}, {9, 0, 4, 8}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 18, 19, 7},
      {19, 20, 11, 7}, {20, 21, 10, 11}, {10, 9, 8, 11}, {7, 11, 8, 6}, {12, 15, 14, 13}, {9, 12, 13, 0},
      {0, 13, 14, 1}, {1, 14, 15, 2}, {2, 15, 16, 3}, {3, 16, 22, 18}, {23, 22, 16, 17}, {21, 23, 17, 10},
      {10, 17, 12, 9}, {16, 15, 12, 17}, {21, 18, 22, 23}, {19, 18, 21, 20},
  };
  for (const auto& q : p) s.positions.push_back({q[0], q[1], q[2]});
  for (const auto& c : f) s.addFace({c[0], c[1], c[2], c[3]});
  return s;
}

TEST(LayoutGmcg, StoppingTrialDissolvesAbuttingValenceTwoRegions) {
  const HalfedgeMesh mesh = HalfedgeMesh::build(carSlab());
  ASSERT_EQ(mesh.validateConnectivity(), "");
  LayoutOptions options;
  options.stoppingTrial = false;
  const LayoutResult off = computeLayout(mesh, options);
  ASSERT_EQ(off.validate(), "");
  EXPECT_EQ(off.patchCount(), 7u);
  EXPECT_EQ(off.mcgPatches, 2u);
  EXPECT_EQ(off.fallbacks.stoppingPairs, 5u);
  EXPECT_EQ(off.fallbacks.dissolveStopping, 0u);
  EXPECT_EQ(regionCounts(off).irregular, 4u);
  options.stoppingTrial = true;
  const LayoutResult on = computeLayout(mesh, options);
  ASSERT_EQ(on.validate(), "");
  EXPECT_EQ(on.patchCount(), 2u);
  EXPECT_EQ(on.fallbacks.stoppingPairs, 0u);
  EXPECT_EQ(on.fallbacks.dissolveStopping, 4u);
  const RegionCounts c = regionCounts(on);
  EXPECT_EQ(c.irregular, 0u);
  EXPECT_EQ(c.degenerate, 8u);
  EXPECT_EQ(layoutReportJson(on)["fallbacks"]["dissolve_stopping"], 4);
}

// A 12 x 12 grid of unit quads with a notch 2 quads wide and `depth` deep cut from the middle of
// its top side (quads (5..6, 12 - depth..11) removed). With §3.5's padding the notch's top corners
// (5, 12) and (7, 12) (one face, padded valence 3) and its bottom corners (5, 12 - depth) and
// (7, 12 - depth) (three faces, padded valence 5) are its singularities, besides the grid corners.
PolygonSoup notchedGrid(uint32_t depth) {
  PolygonSoup g = test::grid(12, 12), out;
  out.positions = g.positions;
  for (uint32_t j = 0; j < 12; ++j)
    for (uint32_t i = 0; i < 12; ++i) {
      if ((i == 5 || i == 6) && j >= 12 - depth) continue;
      const uint32_t f = j * 12 + i;
      out.addFace(g.corners.begin() + g.faceStart[f], g.corners.begin() + g.faceStart[f + 1]);
    }
  return out;
}

// Merging's T_max test (fenced_regions.h, mergeShrunkCap, off by default). Each side of a notch 6 deep pairs
// its top corner (+1) with its bottom corner (-1), 6 faces apart along the notch wall: their
// initial regions are the top corner's one face and the bottom corner's three. Growing closest
// face first, the bottom region (round a concave corner, off the notch) has taken its full
// T_max = 20 faces and the top one 6 when they first touch, so §3.6's summed areas exceed T_max
// and the merge is refused (the grid corners' regions, which reach the bottom corners with 19
// faces, too): all eight singularities stay degenerate, and the Gmcg layout is the Mcg one
// (reduced spawning sends one motorcycle from each bottom corner, to the mesh boundary: 2
// motorcycles, 3 patches). The union shrunk back is the column of 7 faces beside the wall (rows
// 5..11 of column 4) plus the face (5, 5) under the notch: 8 faces (depth + 2), regular (the
// pair's defects cancel), so with the shrunk cap both pairs merge, no motorcycle is spawned
// (the grid corners have no interior edge) and the grid is one patch. Must fail: a notch 5 deep
// at T_max = 6 faces, whose shrunk union has 7 faces, is refused under both rules.
TEST(LayoutGmcg, MergeCapsTheShrunkUnion) {
  const HalfedgeMesh mesh = HalfedgeMesh::build(notchedGrid(6));
  ASSERT_EQ(mesh.validateConnectivity(), "");
  LayoutOptions options;
  options.fencedRegions.mergeShrunkCap = false;
  const LayoutResult summed = computeLayout(mesh, options);
  ASSERT_EQ(summed.validate(), "");
  RegionCounts c = regionCounts(summed);
  EXPECT_EQ(c.singularities, 8u);
  EXPECT_EQ(c.regular, 0u);
  EXPECT_EQ(c.degenerate, 8u);
  EXPECT_EQ(summed.regions.report.merges, 0u);
  EXPECT_EQ(summed.graph.report.motorcycles, 2u);
  EXPECT_EQ(summed.patchCount(), 3u);
  EXPECT_EQ(summed.mcgPatches, 3u);

  options.fencedRegions.mergeShrunkCap = true;
  const LayoutResult shrunk = computeLayout(mesh, options);
  ASSERT_EQ(shrunk.validate(), "");
  c = regionCounts(shrunk);
  EXPECT_EQ(c.regular, 2u);
  EXPECT_EQ(c.irregular, 0u);
  EXPECT_EQ(c.degenerate, 4u);  // the grid corners
  EXPECT_DOUBLE_EQ(c.singularityReduction, 0.5);
  EXPECT_EQ(shrunk.regions.report.merges, 2u);
  EXPECT_EQ(shrunk.regions.report.shrunkMerges, 2u);
  for (const layout::FencedRegion& R : shrunk.regions.regions)
    if (R.kind == layout::RegionKind::Regular) {
      EXPECT_EQ(R.faceCount, 8u);
      EXPECT_EQ(R.singularities, 2u);
    }
  EXPECT_EQ(shrunk.graph.report.motorcycles, 0u);
  EXPECT_EQ(shrunk.patchCount(), 1u);
  EXPECT_EQ(layoutReportJson(shrunk)["gmcg"]["shrunk_merges"], 2);

  const HalfedgeMesh five = HalfedgeMesh::build(notchedGrid(5));
  const layout::LayoutMesh lm = layout::refineForLayout(five, {});
  layout::FencedRegionOptions fo;
  fo.tmax = 8;
  fo.mergeShrunkCap = true;
  EXPECT_EQ(layout::identifyFencedRegions(lm, fo).report.regular, 2u);  // 7 faces fit in 8
  fo.tmax = 6;
  for (bool rule : {false, true}) {
    fo.mergeShrunkCap = rule;
    const layout::FencedRegions F = layout::identifyFencedRegions(lm, fo);
    EXPECT_EQ(F.report.merges, 0u) << rule;
    EXPECT_EQ(F.report.regular, 0u) << rule;
  }
}

TEST(LayoutGmcg, ReportHasBothPatchCounts) {
  auto g = layoutOf(pentagon());
  const nlohmann::json j = layoutReportJson(g->result);
  EXPECT_EQ(j["mode"], "gmcg");
  EXPECT_TRUE(j["valid"].get<bool>());
  EXPECT_EQ(j["patches"], 1);
  EXPECT_EQ(j["mcg_patches"].get<uint32_t>(), g->result.mcgPatches);
  EXPECT_EQ(j["fenced_regions"]["regular"], 1);
  EXPECT_EQ(j["fenced_regions"]["degenerate"], 4);
  EXPECT_TRUE(j.contains("singularity_reduction"));
  EXPECT_TRUE(j["fallbacks"].is_object());
}

}  // namespace
}  // namespace rectatlas::core
