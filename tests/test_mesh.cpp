// HalfedgeMesh::build: exact connectivity on small meshes, and every local split counted.
#include <gtest/gtest.h>

#include "mesh_builders.h"
#include "rectatlas/core/halfedge_mesh.h"
#include "rectatlas/core/tjunctions.h"

namespace rectatlas::core {
namespace {

HalfedgeMesh buildValid(const PolygonSoup& soup, MeshBuildReport* report = nullptr) {
  HalfedgeMesh m = HalfedgeMesh::build(soup, report);
  EXPECT_EQ(m.validateConnectivity(), "");
  return m;
}

uint32_t boundaryHalfedges(const HalfedgeMesh& m) {
  uint32_t n = 0;
  for (uint32_t h = 0; h < m.halfedgeCount(); ++h) n += m.isBoundary(HalfedgeId(h));
  return n;
}

TEST(HalfedgeMesh, SingleQuad) {
  const HalfedgeMesh m = buildValid(test::grid(1, 1));
  EXPECT_EQ(m.vertexCount(), 4u);
  EXPECT_EQ(m.faceCount(), 1u);
  EXPECT_EQ(m.edgeCount(), 4u);
  EXPECT_EQ(boundaryHalfedges(m), 4u);
  for (uint32_t v = 0; v < 4; ++v) {
    EXPECT_TRUE(m.isBoundary(VertexId(v)));
    EXPECT_EQ(m.valence(VertexId(v)), 2u);
  }
  // The face keeps its corner order: corner 0 -> corner 1 is its first halfedge.
  const HalfedgeId h = m.halfedge(FaceId(0));
  EXPECT_EQ(m.tail(h).idx, 0u);
  EXPECT_EQ(m.head(h).idx, 1u);
  EXPECT_EQ(m.corner(h), 0u);
  EXPECT_EQ(m.degree(FaceId(0)), 4u);
}

TEST(HalfedgeMesh, GridCountsAndValences) {
  const HalfedgeMesh m = buildValid(test::grid(3, 3));
  EXPECT_EQ(m.vertexCount(), 16u);
  EXPECT_EQ(m.faceCount(), 9u);
  EXPECT_EQ(m.edgeCount(), 24u);
  EXPECT_EQ(boundaryHalfedges(m), 12u);
  // Interior vertex (1,1) = 5: valence 4, four faces around it, counter-clockwise.
  EXPECT_FALSE(m.isBoundary(VertexId(5)));
  EXPECT_EQ(m.valence(VertexId(5)), 4u);
  std::vector<uint32_t> heads;
  m.forEachOutgoing(VertexId(5), [&](HalfedgeId h) { heads.push_back(m.head(h).idx); });
  ASSERT_EQ(heads.size(), 4u);
  // Neighbours of 5 are 6 (+x), 9 (+y), 4 (-x), 1 (-y): counter-clockwise is +x, +y, -x, -y.
  const std::vector<uint32_t> ccw = {6, 9, 4, 1};
  auto start = std::find(ccw.begin(), ccw.end(), heads[0]) - ccw.begin();
  for (size_t k = 0; k < 4; ++k) EXPECT_EQ(heads[k], ccw[(start + k) % 4]);
  // Boundary vertex (0,1) = 4: the walk starts at its boundary halfedge.
  EXPECT_TRUE(m.isBoundary(m.halfedge(VertexId(4))));
  EXPECT_EQ(m.valence(VertexId(4)), 3u);
}

TEST(HalfedgeMesh, ClosedCubeAndTorus) {
  const HalfedgeMesh cube = buildValid(test::subdividedCube(2));
  EXPECT_EQ(cube.vertexCount(), 26u);  // 6n^2 + 2
  EXPECT_EQ(cube.edgeCount(), 48u);    // 12n^2
  EXPECT_EQ(cube.faceCount(), 24u);
  EXPECT_EQ(boundaryHalfedges(cube), 0u);
  uint32_t valence3 = 0;
  for (uint32_t v = 0; v < cube.vertexCount(); ++v) valence3 += cube.valence(VertexId(v)) == 3;
  EXPECT_EQ(valence3, 8u);

  const HalfedgeMesh t = buildValid(test::torus(8, 6));
  EXPECT_EQ(int(t.vertexCount()) - int(t.edgeCount()) + int(t.faceCount()), 0);
  for (uint32_t v = 0; v < t.vertexCount(); ++v) EXPECT_EQ(t.valence(VertexId(v)), 4u);
}

TEST(HalfedgeMesh, NonManifoldEdgeKeepsEveryFace) {
  // Three quads on one edge (0,1): A and B pair up, C is opened; C's corners at 0 and 1 become
  // vertices of their own.
  PolygonSoup s;
  s.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, -1, 0},
                 {1, -1, 0}, {1, 0, 1}, {0, 0, 1}};
  s.addFace({0, 1, 2, 3});  // A
  s.addFace({1, 0, 4, 5});  // B, opposite to A
  s.addFace({0, 1, 6, 7});  // C, same direction as A
  MeshBuildReport r;
  const HalfedgeMesh m = buildValid(s, &r);
  EXPECT_EQ(m.faceCount(), 3u);
  EXPECT_EQ(r.nonmanifoldEdges, 1u);
  EXPECT_EQ(r.openedEdgeSides, 1u);
  EXPECT_EQ(r.splitVertices, 2u);
  EXPECT_EQ(m.vertexCount(), 10u);
  EXPECT_EQ(m.originalVertex(VertexId(8)), 0u);
  EXPECT_EQ(m.originalVertex(VertexId(9)), 1u);
  EXPECT_EQ(m.position(VertexId(8)), s.positions[0]);
}

TEST(HalfedgeMesh, BowtieVertexIsSplit) {
  PolygonSoup s;
  s.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}};
  s.addFace({0, 1, 2});
  s.addFace({0, 3, 4});
  MeshBuildReport r;
  const HalfedgeMesh m = buildValid(s, &r);
  EXPECT_EQ(r.splitVertices, 1u);
  EXPECT_EQ(m.vertexCount(), 6u);
  EXPECT_EQ(m.valence(VertexId(0)), 2u);
  EXPECT_EQ(m.valence(VertexId(5)), 2u);
}

TEST(HalfedgeMesh, InconsistentOrientationIsOpened) {
  PolygonSoup s;
  s.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {1, -1, 0}, {0, -1, 0}};
  s.addFace({0, 1, 2, 3});
  s.addFace({0, 1, 4, 5});  // traverses 0 -> 1 like the first face
  MeshBuildReport r;
  const HalfedgeMesh m = buildValid(s, &r);
  EXPECT_EQ(r.inconsistentEdges, 1u);
  EXPECT_EQ(r.openedEdgeSides, 2u);
  EXPECT_EQ(r.splitVertices, 2u);
  EXPECT_EQ(m.faceCount(), 2u);
  EXPECT_EQ(m.edgeCount(), 8u);
}

TEST(HalfedgeMesh, DegenerateFacesAreCollapsedOrCounted) {
  PolygonSoup s;
  s.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  s.addFace({0, 0, 1, 2});  // repeated corner: kept as a triangle
  s.addFace({0, 1, 0});     // two distinct vertices: dropped, counted
  s.addFace({2, 3});        // a 2-gon: dropped, counted
  s.addFace({0, 2, 3, 0});  // cyclic repeat: triangle
  MeshBuildReport r;
  const HalfedgeMesh m = buildValid(s, &r);
  EXPECT_EQ(m.faceCount(), 2u);
  EXPECT_EQ(r.droppedFaces, 2u);
  EXPECT_EQ(r.collapsedCorners, 3u);  // 0 0 -> 0; 0 1 0 -> 0 1; 0 2 3 0 -> 0 2 3
  EXPECT_EQ(m.originalFace(FaceId(0)), 0u);
  EXPECT_EQ(m.originalFace(FaceId(1)), 3u);
  EXPECT_EQ(m.degree(FaceId(0)), 3u);
}

TEST(HalfedgeMesh, PinchedFaceAndUnreferencedVertex) {
  // One hexagon touching itself at vertex 0, plus a vertex no face uses.
  PolygonSoup s;
  s.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}, {5, 5, 5}};
  s.addFace({0, 1, 2, 0, 3, 4});
  MeshBuildReport r;
  const HalfedgeMesh m = buildValid(s, &r);
  EXPECT_EQ(m.faceCount(), 1u);
  EXPECT_EQ(r.splitVertices, 1u);
  EXPECT_EQ(r.unreferencedVertices, 1u);
  EXPECT_TRUE(m.isIsolated(VertexId(5)));
}

TEST(TJunctions, SlitBetweenTwoQuadsAndOne) {
  // Left: two stacked unit quads; right: one 1 x 2 quad. Vertex (1,1) = 3 lies on the right
  // quad's edge from (1,0) to (1,2).
  PolygonSoup s;
  s.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {0, 2, 0}, {1, 2, 0}, {2, 0, 0}, {2, 2, 0}};
  s.addFace({0, 1, 3, 2});
  s.addFace({2, 3, 5, 4});
  s.addFace({1, 6, 7, 5});
  const HalfedgeMesh m = buildValid(s);
  const std::vector<TJunction> tj = findTJunctions(m);
  ASSERT_EQ(tj.size(), 1u);
  EXPECT_EQ(tj[0].vertex, 3u);
  EXPECT_NEAR(tj[0].t, 0.5, 1e-12);
  const HalfedgeId h(tj[0].edge);
  EXPECT_TRUE(m.isBoundary(h));
  // The right quad runs 5 -> 1; its boundary twin 1 -> 5. The slit pinches vertices 1 and 5 (their
  // faces share no edge), so the halfedge mesh splits each into two fans: compare input ids.
  EXPECT_EQ(m.originalVertex(m.tail(h)), 1u);
  EXPECT_EQ(m.originalVertex(m.head(h)), 5u);
  EXPECT_EQ(m.vertexCount(), 10u);
  // A vertex near but off the line (1e-3 of the length away) is no T-junction.
  s.positions[3].x = 1.002;
  EXPECT_TRUE(findTJunctions(HalfedgeMesh::build(s)).empty());
}

}  // namespace
}  // namespace rectatlas::core
