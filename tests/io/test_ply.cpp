// PLY reader: ascii and both binary byte orders, list types, skipped elements and properties.
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "io_test_util.h"
#include "rectatlas/core/errors.h"
#include "rectatlas/core/io.h"

namespace rectatlas::core {
namespace {

std::vector<uint32_t> faceOf(const PolygonSoup& m, uint32_t f) {
  return {m.faceCorners(f), m.faceCorners(f) + m.degree(f)};
}

// Appends binary values in the chosen byte order.
struct Bytes {
  bool bigEndian = false;
  std::string data;

  template <typename T>
  Bytes& put(T value) {
    char raw[sizeof(T)];
    std::memcpy(raw, &value, sizeof(T));
    if (bigEndian == (std::endian::native == std::endian::little))
      for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(raw[i], raw[sizeof(T) - 1 - i]);
    data.append(raw, sizeof(T));
    return *this;
  }
};

constexpr const char* kAsciiSquare =
    "ply\n"
    "format ascii 1.0\n"
    "comment a unit square and a triangle\n"
    "element vertex 4\n"
    "property float x\n"
    "property float y\n"
    "property float z\n"
    "element face 2\n"
    "property list uchar int vertex_indices\n"
    "end_header\n"
    "0 0 0\n"
    "1 0 0\n"
    "1 1 0\n"
    "0 1 0.5\n"
    "4 0 1 2 3\n"
    "3 0 2 3\n";

TEST(PlyReader, Ascii) {
  PolygonSoup m = parsePly(kAsciiSquare, "a.ply");
  ASSERT_EQ(m.vertexCount(), 4u);
  EXPECT_EQ(m.positions[3], (Vec3d{0, 1, 0.5}));
  ASSERT_EQ(m.faceCount(), 2u);
  EXPECT_EQ(faceOf(m, 0), (std::vector<uint32_t>{0, 1, 2, 3}));
  EXPECT_EQ(faceOf(m, 1), (std::vector<uint32_t>{0, 2, 3}));
  EXPECT_TRUE(m.cornerNormals.empty());
  EXPECT_TRUE(m.cornerTexcoords.empty());
}

TEST(PlyReader, AsciiCrlfAndAttributesAndSkippedThings) {
  std::string text =
      "ply\r\n"
      "format ascii 1.0\r\n"
      "obj_info made by hand\r\n"
      "element camera 1\r\n"
      "property float fov\r\n"
      "property list uchar float params\r\n"
      "element vertex 3\r\n"
      "property double x\r\n"
      "property double y\r\n"
      "property double z\r\n"
      "property uchar red\r\n"
      "property float nx\r\n"
      "property float ny\r\n"
      "property float nz\r\n"
      "property float u\r\n"
      "property float v\r\n"
      "element face 1\r\n"
      "property uchar flags\r\n"
      "property list ushort uint vertex_index\r\n"
      "property list uchar float texcoord\r\n"
      "end_header\r\n"
      "60 3 0.5 0.25 1.5\r\n"
      "0 0 0 255 0 0 1 0 0\r\n"
      "1 0 0 128 0 0 1 1 0\r\n"
      "0 1 0 0 0 0 -1 0 1\r\n"
      "7 3 2 1 0 6 0 0 1 0 0 1\r\n";
  PolygonSoup m = parsePly(text, "b.ply");
  ASSERT_EQ(m.vertexCount(), 3u);
  EXPECT_EQ(m.positions[1], (Vec3d{1, 0, 0}));
  EXPECT_EQ(faceOf(m, 0), (std::vector<uint32_t>{2, 1, 0}));
  ASSERT_EQ(m.normals.size(), 3u);
  EXPECT_EQ(m.normals[2], (Vec3d{0, 0, -1}));
  EXPECT_EQ(m.cornerNormals, (std::vector<uint32_t>{2, 1, 0}));
  ASSERT_EQ(m.texcoords.size(), 3u);
  EXPECT_EQ(m.texcoords[1].x, 1.0);
  EXPECT_EQ(m.texcoords[2].y, 1.0);
  EXPECT_EQ(m.cornerTexcoords, (std::vector<uint32_t>{2, 1, 0}));
}

// A binary file with float or double coordinates and the given list types.
template <typename Coord, typename Count, typename Index>
std::string binarySquare(bool bigEndian, const char* coordType, const char* countType,
                         const char* indexType) {
  std::string header = std::string("ply\nformat ") +
                       (bigEndian ? "binary_big_endian" : "binary_little_endian") +
                       " 1.0\n"
                       "element vertex 4\n" +
                       "property " + coordType + " x\nproperty " + coordType + " y\nproperty " +
                       coordType + " z\n" +
                       "element material 2\nproperty int id\nproperty list uchar short data\n"
                       "element face 2\nproperty list " +
                       countType + " " + indexType +
                       " vertex_indices\n"
                       "property float quality\n"
                       "end_header\n";
  Bytes b{bigEndian, header};
  const double coords[4][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-0.5, 1, 2.25}};
  for (const auto& v : coords)
    for (double c : v) b.put(static_cast<Coord>(c));
  b.put(int32_t{7}).put(uint8_t{2}).put(int16_t{-1}).put(int16_t{300});
  b.put(int32_t{8}).put(uint8_t{0});
  b.put(static_cast<Count>(4));
  for (Index i : {0, 1, 2, 3}) b.put(i);
  b.put(1.0f);
  b.put(static_cast<Count>(3));
  for (Index i : {3, 2, 0}) b.put(i);
  b.put(0.5f);
  return b.data;
}

template <typename Coord, typename Count, typename Index>
void checkBinary(bool bigEndian, const char* coordType, const char* countType,
                 const char* indexType) {
  SCOPED_TRACE(std::string(bigEndian ? "BE " : "LE ") + coordType + " " + countType + " " +
               indexType);
  PolygonSoup m = parsePly(
      binarySquare<Coord, Count, Index>(bigEndian, coordType, countType, indexType), "bin.ply");
  ASSERT_EQ(m.vertexCount(), 4u);
  EXPECT_EQ(m.positions[3], (Vec3d{-0.5, 1, 2.25}));
  ASSERT_EQ(m.faceCount(), 2u);
  EXPECT_EQ(faceOf(m, 0), (std::vector<uint32_t>{0, 1, 2, 3}));
  EXPECT_EQ(faceOf(m, 1), (std::vector<uint32_t>{3, 2, 0}));
}

TEST(PlyReader, BinaryLittleAndBigEndianEveryListType) {
  for (bool be : {false, true}) {
    checkBinary<float, uint8_t, int32_t>(be, "float", "uchar", "int");
    checkBinary<double, uint8_t, uint32_t>(be, "double", "uint8", "uint");
    checkBinary<float, uint16_t, uint16_t>(be, "float32", "ushort", "ushort");
    checkBinary<double, uint32_t, uint32_t>(be, "float64", "uint", "uint32");
    checkBinary<float, int32_t, uint8_t>(be, "float", "int", "uchar");
    checkBinary<float, int8_t, int16_t>(be, "float", "char", "short");
  }
}

TEST(PlyReader, IntegerCoordinates) {
  Bytes b{false,
          "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty short x\n"
          "property ushort y\nproperty int z\nelement face 1\n"
          "property list uchar uint vertex_indices\nend_header\n"};
  b.put(int16_t{-3}).put(uint16_t{65535}).put(int32_t{100000});
  b.put(int16_t{0}).put(uint16_t{0}).put(int32_t{0});
  b.put(int16_t{1}).put(uint16_t{1}).put(int32_t{1});
  b.put(uint8_t{3}).put(uint32_t{0}).put(uint32_t{1}).put(uint32_t{2});
  PolygonSoup m = parsePly(b.data, "i.ply");
  EXPECT_EQ(m.positions[0], (Vec3d{-3, 65535, 100000}));
}

TEST(PlyReader, FaceElementBeforeVertexElement) {
  std::string text =
      "ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int vertex_indices\n"
      "element vertex 3\nproperty float x\nproperty float y\nproperty float z\nend_header\n"
      "3 0 1 2\n0 0 0\n1 0 0\n0 1 0\n";
  PolygonSoup m = parsePly(text, "fv.ply");
  EXPECT_EQ(faceOf(m, 0), (std::vector<uint32_t>{0, 1, 2}));
  EXPECT_EQ(m.positions[2], (Vec3d{0, 1, 0}));
}

TEST(PlyReader, ListIndexTypeMustBeInteger) {
  testing::expectError<IoError>(
      [] {
        parsePly("ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\n"
                 "property float z\nelement face 0\nproperty list uchar float vertex_indices\n"
                 "end_header\n",
                 "lt.ply");
      },
      {"lt.ply:8:", "must be an integer type"});
  testing::expectError<IoError>(
      [] {
        parsePly("ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\n"
                 "property float z\nelement face 0\nproperty list float int vertex_indices\n"
                 "end_header\n",
                 "lt.ply");
      },
      {"lt.ply:8:", "count type"});
}

TEST(PlyReader, StrictHeader) {
  testing::expectError<IoError>([] { parsePly("plx\nformat ascii 1.0\nend_header\n", "h.ply"); },
                                {"h.ply:1:", "not a PLY file"});
  testing::expectError<IoError>(
      [] { parsePly("ply\nformat ascii 2.0\nend_header\n", "h.ply"); }, {"h.ply:2:", "version"});
  testing::expectError<IoError>(
      [] { parsePly("ply\nformat ascii 1.0\nelement vertex 1\nproperty flot x\nend_header\n", "h.ply"); },
      {"h.ply:4:", "unknown type 'flot'"});
  testing::expectError<IoError>(
      [] { parsePly("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n", "h.ply"); },
      {"h.ply", "no end_header"});
  testing::expectError<IoError>(
      [] { parsePly("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n0\n", "h.ply"); },
      {"h.ply:3:", "x, y and z"});
}

TEST(PlyReader, ReadPlyFromFileAndDispatch) {
  std::string dir = testing::tempDir("ply_file");
  testing::writeBytes(dir + "/m.PLY", kAsciiSquare);
  EXPECT_EQ(readPly(dir + "/m.PLY").faceCount(), 2u);
  EXPECT_EQ(readMesh(dir + "/m.PLY").faceCount(), 2u);
}

}  // namespace
}  // namespace rectatlas::core
