// OBJ writer: exact text on a tiny mesh, round trips with and without vt / vn, the MTL file.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "io_test_util.h"
#include "rectatlas/core/errors.h"
#include "rectatlas/core/io.h"

namespace rectatlas::core {
namespace {

PolygonSoup squareAndTriangle() {
  PolygonSoup m;
  m.source = "square";
  m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0.1}, {2, 0.5, -3.25}};
  m.addFace({0, 1, 2, 3});
  m.addFace({1, 4, 2});
  return m;
}

void expectSameMesh(const PolygonSoup& a, const PolygonSoup& b) {
  ASSERT_EQ(a.positions.size(), b.positions.size());
  for (size_t i = 0; i < a.positions.size(); ++i) EXPECT_EQ(a.positions[i], b.positions[i]) << i;
  EXPECT_EQ(a.faceStart, b.faceStart);
  EXPECT_EQ(a.corners, b.corners);
  ASSERT_EQ(a.texcoords.size(), b.texcoords.size());
  for (size_t i = 0; i < a.texcoords.size(); ++i) {
    EXPECT_EQ(a.texcoords[i].x, b.texcoords[i].x);
    EXPECT_EQ(a.texcoords[i].y, b.texcoords[i].y);
  }
  EXPECT_EQ(a.cornerTexcoords, b.cornerTexcoords);
  ASSERT_EQ(a.normals.size(), b.normals.size());
  for (size_t i = 0; i < a.normals.size(); ++i) EXPECT_EQ(a.normals[i], b.normals[i]);
  EXPECT_EQ(a.cornerNormals, b.cornerNormals);
  EXPECT_EQ(a.materialNames, b.materialNames);
  EXPECT_EQ(a.faceMaterials, b.faceMaterials);
}

TEST(ObjWriter, ExactTextPositionsOnly) {
  std::string dir = testing::tempDir("writer_text");
  writeObj(squareAndTriangle(), dir + "/m.obj");
  EXPECT_EQ(testing::readBytes(dir + "/m.obj"),
            "# written by rectatlas\n"
            "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0.1\nv 2 0.5 -3.25\n"
            "f 1 2 3 4\nf 2 5 3\n");
}

TEST(ObjWriter, RoundTripPositionsOnly) {
  std::string dir = testing::tempDir("writer_rt");
  PolygonSoup m = squareAndTriangle();
  m.positions[3] = {0.1, 1.0 / 3.0, -2e-7};
  ObjWriteOptions exact;
  exact.precision = 0;  // shortest round-trip text
  writeObj(m, dir + "/m.obj", exact);
  expectSameMesh(m, readObj(dir + "/m.obj"));
}

TEST(ObjWriter, RoundTripWithTexcoordsAndNormals) {
  std::string dir = testing::tempDir("writer_vtvn");
  PolygonSoup m = squareAndTriangle();
  m.texcoords = {{0, 0}, {1, 0}, {1, 1}, {0.5, 0.25}};
  m.cornerTexcoords = {0, 1, 2, 3, 1, 3, 2};
  m.normals = {{0, 0, 1}, {0, 1, 0}};
  m.cornerNormals = {0, 0, 0, 0, 1, 1, 1};
  writeObj(m, dir + "/m.obj");
  std::string text = testing::readBytes(dir + "/m.obj");
  EXPECT_NE(text.find("\nvt 0.5 0.25\n"), std::string::npos);
  EXPECT_NE(text.find("\nvn 0 1 0\n"), std::string::npos);
  EXPECT_NE(text.find("\nf 1/1/1 2/2/1 3/3/1 4/4/1\nf 2/2/2 5/4/2 3/3/2\n"), std::string::npos);
  expectSameMesh(m, readObj(dir + "/m.obj"));
}

TEST(ObjWriter, RoundTripTexcoordsOnlyAndNormalsOnly) {
  std::string dir = testing::tempDir("writer_forms");
  PolygonSoup t = squareAndTriangle();
  t.texcoords = {{0, 0}, {1, 0}};
  t.cornerTexcoords = {0, 1, 0, 1, 0, 1, 0};
  writeObj(t, dir + "/t.obj");
  EXPECT_NE(testing::readBytes(dir + "/t.obj").find("\nf 1/1 2/2 3/1 4/2\n"), std::string::npos);
  expectSameMesh(t, readObj(dir + "/t.obj"));

  PolygonSoup n = squareAndTriangle();
  n.normals = {{0, 0, -1}};
  n.cornerNormals = {0, 0, 0, 0, 0, 0, 0};
  writeObj(n, dir + "/n.obj");
  EXPECT_NE(testing::readBytes(dir + "/n.obj").find("\nf 2//1 5//1 3//1\n"), std::string::npos);
  expectSameMesh(n, readObj(dir + "/n.obj"));
}

TEST(ObjWriter, PrecisionOption) {
  std::string dir = testing::tempDir("writer_precision");
  PolygonSoup m = squareAndTriangle();
  m.positions[0] = {1.0 / 3.0, 123456.789, -0.000123456789};
  ObjWriteOptions options;
  options.precision = 4;
  writeObj(m, dir + "/m.obj", options);
  EXPECT_NE(testing::readBytes(dir + "/m.obj").find("\nv 0.3333 1.235e+05 -0.0001235\n"),
            std::string::npos);
}

TEST(ObjWriter, MtlFile) {
  std::string dir = testing::tempDir("writer_mtl");
  ObjWriteOptions options;
  options.mtlName = "mesh.mtl";
  options.diffuseMap = "basecolor.png";
  options.occlusionMap = "ao.png";
  writeObj(squareAndTriangle(), dir + "/mesh.obj", options);
  EXPECT_EQ(testing::readBytes(dir + "/mesh.mtl"),
            "# written by rectatlas\nnewmtl rectatlas\nKa 1 1 1\nKd 1 1 1\nKs 0 0 0\nillum 1\n"
            "map_Kd basecolor.png\nmap_Ka ao.png\n");
  PolygonSoup back = readObj(dir + "/mesh.obj");
  EXPECT_EQ(back.materialLibrary, "mesh.mtl");
  EXPECT_EQ(back.materialNames, (std::vector<std::string>{"rectatlas"}));
  EXPECT_EQ(back.faceMaterials, (std::vector<uint32_t>{0, 0}));
}

TEST(ObjWriter, MtlWithoutMaps) {
  std::string dir = testing::tempDir("writer_mtl_plain");
  ObjWriteOptions options;
  options.mtlName = "plain.mtl";
  writeObj(squareAndTriangle(), dir + "/m.obj", options);
  EXPECT_EQ(testing::readBytes(dir + "/plain.mtl"),
            "# written by rectatlas\nnewmtl rectatlas\nKa 1 1 1\nKd 1 1 1\nKs 0 0 0\nillum 1\n");
}

TEST(ObjWriter, KeepsTheMeshsOwnMaterials) {
  std::string dir = testing::tempDir("writer_own_mtl");
  PolygonSoup m = parseObj(
      "mtllib lib.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\nusemtl a\nf 1 2 3\nusemtl b\nf 3 2 1\n"
      "usemtl a\nf 2 3 1\n",
      "in.obj");
  writeObj(m, dir + "/m.obj");
  PolygonSoup back = readObj(dir + "/m.obj");
  expectSameMesh(m, back);
  EXPECT_EQ(back.materialLibrary, "lib.mtl");
}

TEST(ObjWriter, UnwritablePathIsAnIoError) {
  testing::expectError<IoError>(
      [] { writeObj(squareAndTriangle(), "/nonexistent-dir/sub/m.obj"); },
      {"/nonexistent-dir/sub/m.obj", "cannot write"});
}

}  // namespace
}  // namespace rectatlas::core
