// Malformed input: every case throws the right type with a one-line message that names the file,
// the line or element, and the problem.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <random>
#include <string>

#include "io_test_util.h"
#include "rectatlas/core/errors.h"
#include "rectatlas/core/io.h"

namespace rectatlas::core {
namespace {

using testing::expectError;

constexpr const char* kTriangle = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";

template <typename T>
void putLe(std::string& out, T value) {
  static_assert(std::endian::native == std::endian::little);
  char raw[sizeof(T)];
  std::memcpy(raw, &value, sizeof(T));
  out.append(raw, sizeof(T));
}

// Binary little-endian PLY: `vertices` vertices (float xyz) and `faces` triangles, with the
// counts in the header as given (they may lie).
std::string binaryPly(uint64_t headerVertices, uint64_t headerFaces, int vertices, int faces,
                      float firstX = 0) {
  std::string s = "ply\nformat binary_little_endian 1.0\nelement vertex " +
                  std::to_string(headerVertices) +
                  "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
                  std::to_string(headerFaces) + "\nproperty list uchar int vertex_indices\nend_header\n";
  for (int v = 0; v < vertices; ++v) {
    putLe(s, v == 0 ? firstX : float(v));
    putLe(s, float(v % 2));
    putLe(s, 0.0f);
  }
  for (int f = 0; f < faces; ++f) {
    putLe(s, uint8_t{3});
    for (int k = 0; k < 3; ++k) putLe(s, int32_t((f + k) % std::max(vertices, 1)));
  }
  return s;
}

// ---- truncated ----

TEST(BadInput, ObjNumberCutAtTheEndOfTheFile) {
  expectError<IoError>([] { parseObj("v 0 0 0\nv 1 0 0\nv 1 1 1e", "cut.obj"); },
                       {"cut.obj:3:", "malformed number '1e'"});
  expectError<IoError>([] { parseObj("v 0 0 0\nv 1 0 0\nv 1 1", "cut.obj"); },
                       {"cut.obj:3:", "missing z coordinate"});
}

TEST(BadInput, BinaryPlyTruncated) {
  std::string full = binaryPly(3, 2, 3, 2);
  std::string cut = full.substr(0, full.size() - 5);  // the second face loses 5 of its 13 bytes
  expectError<IoError>([&] { parsePly(cut, "cut.ply"); },
                       {"cut.ply: truncated: face 1 of 2 ends past the end of the file"});
}

TEST(BadInput, AsciiPlyTruncated) {
  expectError<IoError>(
      [] {
        parsePly("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                 "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                 "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1\n",
                 "cut.ply");
      },
      {"cut.ply", "truncated: face 0 of 1"});
}

// ---- indices ----

TEST(BadInput, ObjIndexOutOfRange) {
  expectError<InvalidInput>([] { parseObj(std::string(kTriangle) + "f 1 2 9\n", "oor.obj"); },
                            {"oor.obj:4:", "vertex index 9 out of range", "3 vertices"});
  expectError<InvalidInput>(
      [] { parseObj(std::string(kTriangle) + "vt 0 0\nf 1/1 2/2 3/1\n", "oor.obj"); },
      {"oor.obj:5:", "texcoord index 2 out of range"});
  expectError<InvalidInput>([] { parseObj(std::string(kTriangle) + "f 1 2 -4\n", "rel.obj"); },
                            {"rel.obj:4:", "relative vertex index -4", "before the first vertex"});
  expectError<InvalidInput>(
      [] { parseObj(std::string(kTriangle) + "f 1 2 99999999999999999999\n", "huge.obj"); },
      {"huge.obj:4:", "out of range"});
}

TEST(BadInput, ObjIndexZero) {
  expectError<InvalidInput>([] { parseObj(std::string(kTriangle) + "\nf 1 0 2\n", "zero.obj"); },
                            {"zero.obj:5:", "index 0", "start at 1"});
}

TEST(BadInput, PlyIndexOutOfRange) {
  std::string s = binaryPly(3, 1, 3, 0);
  putLe(s, uint8_t{3});
  putLe(s, int32_t{0});
  putLe(s, int32_t{1});
  putLe(s, int32_t{7});
  expectError<InvalidInput>([&] { parsePly(s, "oor.ply"); },
                            {"oor.ply: element 'face' 0:", "vertex index 7 out of range"});
  std::string negative = binaryPly(3, 1, 3, 0);
  putLe(negative, uint8_t{3});
  putLe(negative, int32_t{0});
  putLe(negative, int32_t{-1});
  putLe(negative, int32_t{2});
  expectError<InvalidInput>([&] { parsePly(negative, "neg.ply"); },
                            {"neg.ply: element 'face' 0:", "vertex index -1 out of range"});
}

// ---- non-finite coordinates ----

TEST(BadInput, ObjNanAndInf) {
  expectError<InvalidInput>([] { parseObj("v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n", "nan.obj"); },
                            {"nan.obj:2:", "non-finite x coordinate 'nan'"});
  expectError<InvalidInput>([] { parseObj("v 0 0 0\nv 0 inf 0\nv 0 1 0\nf 1 2 3\n", "inf.obj"); },
                            {"inf.obj:2:", "non-finite y coordinate 'inf'"});
  expectError<InvalidInput>([] { parseObj("v 0 0 -1e999\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "big.obj"); },
                            {"big.obj:1:", "non-finite z coordinate"});
  expectError<InvalidInput>([] { parseObj(std::string(kTriangle) + "vt nan 0\nf 1 2 3\n", "vt.obj"); },
                            {"vt.obj:4:", "non-finite texture coordinate u"});
}

TEST(BadInput, PlyNanAndInf) {
  expectError<InvalidInput>(
      [] { parsePly(binaryPly(3, 1, 3, 1, std::numeric_limits<float>::quiet_NaN()), "nan.ply"); },
      {"nan.ply: element 'vertex' 0:", "non-finite coordinate"});
  expectError<InvalidInput>(
      [] { parsePly(binaryPly(3, 1, 3, 1, -std::numeric_limits<float>::infinity()), "inf.ply"); },
      {"inf.ply: element 'vertex' 0:", "non-finite coordinate"});
}

// ---- empty, no faces, empty face ----

TEST(BadInput, EmptyFiles) {
  expectError<IoError>([] { parseObj("", "empty.obj"); }, {"empty.obj: empty file"});
  expectError<IoError>([] { parseObj("# only a comment\n\n", "empty.obj"); },
                       {"empty.obj: empty file"});
  expectError<IoError>([] { parsePly("", "empty.ply"); }, {"empty.ply: empty file"});
  expectError<IoError>([] { parseGltf("", "empty.gltf", false); }, {"empty.gltf: empty file"});
  expectError<InvalidInput>([] { parseObj(kTriangle, "nofaces.obj"); },
                            {"nofaces.obj: no faces"});
  expectError<InvalidInput>([] { parsePly(binaryPly(3, 0, 3, 0), "nofaces.ply"); },
                            {"nofaces.ply: no faces"});
}

TEST(BadInput, FaceWithNoIndices) {
  expectError<IoError>([] { parseObj(std::string(kTriangle) + "f 1 2 3\nf   # nothing\n", "f0.obj"); },
                       {"f0.obj:5:", "face with no vertex indices"});
  std::string s = binaryPly(3, 1, 3, 0);
  putLe(s, uint8_t{0});
  expectError<InvalidInput>([&] { parsePly(s, "f0.ply"); },
                            {"f0.ply: element 'face' 0:", "face with no vertex indices"});
}

TEST(BadInput, FaceWithOneOrTwoVertices) {
  expectError<InvalidInput>([&] { parseObj(std::string(kTriangle) + "f 2\n", "f1.obj"); },
                            {"f1.obj:4:", "face has 1 vertex; a face needs at least 3"});
  expectError<InvalidInput>([&] { parseObj(std::string(kTriangle) + "f 2 3\n", "f2.obj"); },
                            {"f2.obj:4:", "face has 2 vertices; a face needs at least 3"});
  std::string s = binaryPly(3, 1, 3, 0);
  putLe(s, uint8_t{1});
  putLe(s, int32_t{0});
  expectError<InvalidInput>([&] { parsePly(s, "f1.ply"); },
                            {"f1.ply: element 'face' 0:", "face has 1 vertex; a face needs at least 3"});
  // A face that repeats a vertex has three corners: it is read, and counted as degenerate later.
  EXPECT_EQ(parseObj(std::string(kTriangle) + "f 1 2 1\n", "rep.obj").degree(0), 3u);
}

// ---- binary garbage ----

TEST(BadInput, RandomBytes) {
  std::mt19937 random(20240613);
  std::string bytes(4096, '\0');
  for (char& c : bytes) c = static_cast<char>(random() & 0xff);
  expectError<IoError>([&] { parseObj(bytes, "garbage.obj"); },
                       {"garbage.obj:", "unexpected byte 0x", "binary data in a text file"});
  expectError<IoError>([&] { parsePly(bytes, "garbage.ply"); }, {"garbage.ply:1:", "not a PLY file"});
  expectError<IoError>([&] { parseGltf(bytes, "garbage.gltf", false); }, {"garbage.gltf: glTF:"});
}

TEST(BadInput, NulByteInObj) {
  std::string text = std::string(kTriangle) + "f 1 2";
  text += '\0';
  text += " 3\n";
  expectError<IoError>([&] { parseObj(text, "nul.obj"); },
                       {"nul.obj:4: unexpected byte 0x00 (binary data in a text file?)"});
  std::string inComment = "# fine\n# not fine \x01\n";
  expectError<IoError>([&] { parseObj(inComment, "ctl.obj"); }, {"ctl.obj:2:", "unexpected byte 0x01"});
}

// ---- face degree limit ----

TEST(BadInput, MillionSidedFace) {
  std::string text = std::string(kTriangle) + "f";
  for (int i = 0; i < 1000000; ++i) text += " 1";
  text += "\n";
  expectError<InvalidInput>([&] { parseObj(text, "huge.obj"); },
                            {"huge.obj:4:", "more than 65536 corners", "kMaxFaceDegree"});
  std::string s = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
                  "property float y\nproperty float z\nelement face 1\n"
                  "property list uint int vertex_indices\nend_header\n";
  for (int i = 0; i < 9; ++i) putLe(s, 0.0f);
  putLe(s, uint32_t{1000000});
  for (int i = 0; i < 1000000; ++i) putLe(s, int32_t{0});
  expectError<InvalidInput>([&] { parsePly(s, "huge.ply"); },
                            {"huge.ply: element 'face' 0:", "1000000 corners", "limit of 65536"});
}

// ---- PLY headers that lie ----

TEST(BadInput, PlyHeaderCountsLie) {
  expectError<IoError>([] { parsePly(binaryPly(1000, 1, 3, 1), "lie.ply"); },
                       {"lie.ply:3:", "element 'vertex' announces 1000", "hold at most"});
  expectError<IoError>([] { parsePly(binaryPly(3, 50, 3, 1), "lie.ply"); },
                       {"lie.ply:7:", "element 'face' announces 50"});
  expectError<IoError>([] { parsePly(binaryPly(1000000000000ull, 1, 3, 1), "absurd.ply"); },
                       {"absurd.ply:3:", "announces 1000000000000"});
  expectError<IoError>([] { parsePly(binaryPly(3, 1000000000000ull, 3, 1), "absurd.ply"); },
                       {"absurd.ply:7:", "announces 1000000000000"});
  expectError<IoError>(
      [] {
        parsePly("ply\nformat ascii 1.0\nelement vertex 99999999999999\nproperty float x\n"
                 "property float y\nproperty float z\nelement face 1\n"
                 "property list uchar int vertex_indices\nend_header\n0 0 0\n3 0 0 0\n",
                 "absurd.ply");
      },
      {"absurd.ply:3:", "announces 99999999999999"});
  // An unknown list property claiming a huge length.
  std::string s = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
                  "property float y\nproperty float z\nproperty list uint double junk\n"
                  "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  putLe(s, 0.0f);
  putLe(s, 0.0f);
  putLe(s, 0.0f);
  putLe(s, uint32_t{4000000000u});
  s.append(100, '\0');  // enough bytes for the announced counts, far too few for the list
  expectError<IoError>([&] { parsePly(s, "list.ply"); },
                       {"list.ply: truncated: vertex 0 of 3 ends past the end of the file"});
}

TEST(BadInput, PlySkippedElementAfterLongListsIsTruncated) {
  // The header check counts one count byte per list; the lists here are longer, so the skipped
  // fixed-size element after them no longer fits and must be reported, not read past the end.
  std::string s = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
                  "property float y\nproperty float z\nelement face 1\n"
                  "property list uchar int vertex_indices\nelement extra 10\nproperty int a\n"
                  "end_header\n";
  for (int i = 0; i < 9; ++i) putLe(s, 0.0f);
  putLe(s, uint8_t{3});
  for (int k = 0; k < 3; ++k) putLe(s, int32_t{k});
  s.append(30, '\0');  // 40 bytes are announced for 'extra'; 30 are there
  expectError<IoError>([&] { parsePly(s, "skip.ply"); },
                       {"skip.ply: truncated: extra 7 of 10 ends past the end of the file"});
}

// ---- files ----

TEST(BadInput, UnknownExtension) {
  expectError<IoError>([] { readMesh("/tmp/model.xyz"); },
                       {"/tmp/model.xyz: unknown mesh format '.xyz' (expected .obj, .ply, .gltf or .glb)"});
  expectError<IoError>([] { readMesh("/tmp/noextension"); },
                       {"/tmp/noextension: unknown mesh format ''"});
}

TEST(BadInput, MissingFile) {
  expectError<IoError>([] { readMesh("/nonexistent/mesh.obj"); },
                       {"/nonexistent/mesh.obj: cannot open: No such file or directory"});
  expectError<IoError>([] { readMesh("/nonexistent/mesh.ply"); },
                       {"/nonexistent/mesh.ply: cannot open:"});
  expectError<IoError>([] { readMesh("/nonexistent/mesh.glb"); },
                       {"/nonexistent/mesh.glb: cannot open:"});
}

TEST(BadInput, Directory) {
  std::string dir = testing::tempDir("dir_input") + "/looks_like.obj";
  std::filesystem::create_directories(dir);
  expectError<IoError>([&] { readMesh(dir); }, {dir + ": cannot open: Is a directory"});
}

}  // namespace
}  // namespace rectatlas::core
