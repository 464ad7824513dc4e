// OBJ reader: exact results on tiny files written in the test.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "io_test_util.h"
#include "rectatlas/core/errors.h"
#include "rectatlas/core/io.h"

namespace rectatlas::core {
namespace {

using testing::expectError;

std::vector<uint32_t> faceOf(const PolygonSoup& m, uint32_t f) {
  return {m.faceCorners(f), m.faceCorners(f) + m.degree(f)};
}

constexpr const char* kSquare =
    "v 0 0 0\n"
    "v 1 0 0\n"
    "v 1 1 0\n"
    "v 0 1 0\n";

TEST(ObjReader, PositionsOnlyQuadAndTriangle) {
  PolygonSoup m = parseObj(std::string(kSquare) + "f 1 2 3 4\nf 1 2 3\n", "t.obj");
  EXPECT_EQ(m.source, "t.obj");
  ASSERT_EQ(m.vertexCount(), 4u);
  EXPECT_EQ(m.positions[2], (Vec3d{1, 1, 0}));
  ASSERT_EQ(m.faceCount(), 2u);
  EXPECT_EQ(faceOf(m, 0), (std::vector<uint32_t>{0, 1, 2, 3}));
  EXPECT_EQ(faceOf(m, 1), (std::vector<uint32_t>{0, 1, 2}));
  EXPECT_TRUE(m.texcoords.empty());
  EXPECT_TRUE(m.cornerTexcoords.empty());
  EXPECT_TRUE(m.normals.empty());
  EXPECT_TRUE(m.faceMaterials.empty());
}

TEST(ObjReader, VertexTexcoordForm) {
  PolygonSoup m = parseObj(std::string(kSquare) +
                               "vt 0 0\nvt 1 0\nvt 1 1\nvt 0.25 0.75 0\n"
                               "f 1/4 2/3 3/2 4/1\n",
                           "t.obj");
  ASSERT_EQ(m.texcoords.size(), 4u);
  EXPECT_EQ(m.texcoords[3].x, 0.25);
  EXPECT_EQ(m.texcoords[3].y, 0.75);
  EXPECT_EQ(m.cornerTexcoords, (std::vector<uint32_t>{3, 2, 1, 0}));
  EXPECT_TRUE(m.cornerNormals.empty());
}

TEST(ObjReader, VertexNormalForm) {
  PolygonSoup m = parseObj(std::string(kSquare) + "vn 0 0 1\nvn 0 0 -1\nf 1//2 2//1 3//2\n", "t.obj");
  ASSERT_EQ(m.normals.size(), 2u);
  EXPECT_EQ(m.normals[1], (Vec3d{0, 0, -1}));
  EXPECT_EQ(m.cornerNormals, (std::vector<uint32_t>{1, 0, 1}));
  EXPECT_TRUE(m.cornerTexcoords.empty());
  EXPECT_TRUE(m.texcoords.empty());
}

TEST(ObjReader, VertexTexcoordNormalForm) {
  PolygonSoup m = parseObj(std::string(kSquare) +
                               "vt 0 0\nvt 1 0\nvt 1 1\nvn 0 0 1\n"
                               "f 1/1/1 2/2/1 3/3/1\n",
                           "t.obj");
  EXPECT_EQ(faceOf(m, 0), (std::vector<uint32_t>{0, 1, 2}));
  EXPECT_EQ(m.cornerTexcoords, (std::vector<uint32_t>{0, 1, 2}));
  EXPECT_EQ(m.cornerNormals, (std::vector<uint32_t>{0, 0, 0}));
}

TEST(ObjReader, NegativeIndicesAreRelativeToWhatCameBefore) {
  PolygonSoup m = parseObj(
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nf -3/-3 -2/-2 -1/-1\n"
      "v 5 5 5\nf -4/-3 -1/-1 -2/-2\n",
      "t.obj");
  ASSERT_EQ(m.faceCount(), 2u);
  EXPECT_EQ(faceOf(m, 0), (std::vector<uint32_t>{0, 1, 2}));
  EXPECT_EQ(faceOf(m, 1), (std::vector<uint32_t>{0, 3, 2}));
  EXPECT_EQ(m.cornerTexcoords, (std::vector<uint32_t>{0, 1, 2, 0, 2, 1}));
}

TEST(ObjReader, NegativeIndicesWithoutTexcoords) {
  PolygonSoup m = parseObj("v 0 0 0\nv 1 0 0\nv 1 1 0\nf -3 -2 -1\nv 5 5 5\nf -4 -1 -2\n", "t.obj");
  ASSERT_EQ(m.faceCount(), 2u);
  EXPECT_EQ(faceOf(m, 0), (std::vector<uint32_t>{0, 1, 2}));
  EXPECT_EQ(faceOf(m, 1), (std::vector<uint32_t>{0, 3, 2}));
}

TEST(ObjReader, CrlfTrailingBlanksCommentsAndContinuation) {
  PolygonSoup m = parseObj(
      "# a comment\r\n"
      "mtllib  my lib.mtl  \r\n"
      "o thing\r\n"
      "g group1 group2\r\n"
      "s off\r\n"
      "v 0 0 0   \r\n"
      "v 1 0 0\t\r\n"
      "v 1 \\\r\n"
      "  1 0\r\n"
      "v 0 1 0 # trailing comment\r\n"
      "\r\n"
      "f 1 2 \\\n"
      "3 4   \r\n"
      "l 1 2\r\n"
      "p 1\r\n"
      "vp 0.5\r\n",
      "t.obj");
  ASSERT_EQ(m.vertexCount(), 4u);
  EXPECT_EQ(m.positions[2], (Vec3d{1, 1, 0}));
  ASSERT_EQ(m.faceCount(), 1u);
  EXPECT_EQ(faceOf(m, 0), (std::vector<uint32_t>{0, 1, 2, 3}));
  EXPECT_EQ(m.materialLibrary, "my lib.mtl");
}

TEST(ObjReader, NoFinalNewline) {
  PolygonSoup m = parseObj("v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3", "t.obj");
  EXPECT_EQ(m.faceCount(), 1u);
}

TEST(ObjReader, VertexWeightAndColourIgnored) {
  PolygonSoup m =
      parseObj("v 0 0 0 1\nv 1 0 0 0.5 0.5 0.5\nv 1 1 0 1 0 0\nf 1 2 3\n", "t.obj");
  EXPECT_EQ(m.positions[1], (Vec3d{1, 0, 0}));
}

TEST(ObjReader, NumberForms) {
  PolygonSoup m = parseObj("v +1.5 -2e3 .25\nv 1. 1E-2 -0\nv 1e-400 0 0\nf 1 2 3\n", "t.obj");
  EXPECT_EQ(m.positions[0], (Vec3d{1.5, -2000, 0.25}));
  EXPECT_EQ(m.positions[1].x, 1.0);
  EXPECT_EQ(m.positions[1].y, 0.01);
  EXPECT_EQ(m.positions[2].x, 0.0);  // underflow reads as zero, not as an error
}

TEST(ObjReader, UsemtlFillsMaterials) {
  PolygonSoup m = parseObj(std::string(kSquare) +
                               "f 1 2 3\n"
                               "usemtl red\nf 1 2 3\nf 2 3 4\n"
                               "usemtl blue\nf 1 3 4\n"
                               "usemtl red\nf 1 2 4\n",
                           "t.obj");
  // The face before the first usemtl gets the empty name: "no material given".
  EXPECT_EQ(m.materialNames, (std::vector<std::string>{"", "red", "blue"}));
  EXPECT_EQ(m.faceMaterials, (std::vector<uint32_t>{0, 1, 1, 2, 1}));
}

TEST(ObjReader, UsemtlBeforeAnyFace) {
  PolygonSoup m = parseObj(std::string(kSquare) + "usemtl a\nf 1 2 3\nusemtl b\nf 2 3 4\n", "t.obj");
  EXPECT_EQ(m.materialNames, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(m.faceMaterials, (std::vector<uint32_t>{0, 1}));
}

TEST(ObjReader, ForwardReferenceIsAllowed) {
  PolygonSoup m = parseObj("f 1 2 3\nv 0 0 0\nv 1 0 0\nv 1 1 0\n", "t.obj");
  EXPECT_EQ(faceOf(m, 0), (std::vector<uint32_t>{0, 1, 2}));
}

TEST(ObjReader, FacesNeedThreeCorners) {
  // A polygon needs three corners; fewer is bad input (test_bad_input.cpp has the messages).
  EXPECT_THROW(parseObj(std::string(kSquare) + "f 1\n", "t.obj"), InvalidInput);
  EXPECT_THROW(parseObj(std::string(kSquare) + "f 1 2\n", "t.obj"), InvalidInput);
  EXPECT_EQ(parseObj(std::string(kSquare) + "f 1 2 3\n", "t.obj").degree(0), 3u);
}

TEST(ObjReader, MixedTexcoordPresenceIsAnErrorNamingBothLines) {
  expectError<IoError>(
      [] { parseObj(std::string(kSquare) + "vt 0 0\nf 1/1 2/1 3/1\nf 1 2 3\n", "mix.obj"); },
      {"mix.obj:7:", "texture coordinate", "line 6"});
  expectError<IoError>(
      [] { parseObj(std::string(kSquare) + "vn 0 0 1\nf 1 2 3\nf 1//1 2//1 3//1\n", "mix.obj"); },
      {"mix.obj:7:", "normal", "line 6"});
  expectError<IoError>([] { parseObj(std::string(kSquare) + "vt 0 0\nf 1/1 2 3\n", "mix.obj"); },
                       {"mix.obj:6:", "index form"});
}

TEST(ObjReader, UnknownStatementIsAnError) {
  expectError<IoError>([] { parseObj(std::string(kSquare) + "frobnicate 1 2\nf 1 2 3\n", "u.obj"); },
                       {"u.obj:5:", "unknown statement 'frobnicate'"});
}

TEST(ObjReader, MalformedCorners) {
  for (const char* corner : {"1/", "1//", "/1", "1/2/3/4", "1a", "x"})
    expectError<IoError>(
        [&] { parseObj(std::string(kSquare) + "vt 0 0\nvn 0 0 1\nf 1 2 " + corner + "\n", "c.obj"); },
        {"c.obj:7:", "malformed face corner"});
}

TEST(ObjReader, ReadObjFromFile) {
  std::string dir = testing::tempDir("obj_file");
  testing::writeBytes(dir + "/m.obj", std::string(kSquare) + "f 1 2 3 4\n");
  PolygonSoup m = readObj(dir + "/m.obj");
  EXPECT_EQ(m.source, dir + "/m.obj");
  EXPECT_EQ(m.faceCount(), 1u);
  PolygonSoup viaDispatch = readMesh(dir + "/m.obj");
  EXPECT_EQ(viaDispatch.corners, m.corners);
  testing::writeBytes(dir + "/UPPER.OBJ", std::string(kSquare) + "f 1 2 3 4\n");
  EXPECT_EQ(readMesh(dir + "/UPPER.OBJ").faceCount(), 1u);
}

}  // namespace
}  // namespace rectatlas::core
