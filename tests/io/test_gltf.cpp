// glTF reader: tiny .gltf (embedded base64 buffer) and .glb files written by the test itself.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "io_test_util.h"
#include "rectatlas/core/errors.h"
#include "rectatlas/core/io.h"

namespace rectatlas::core {
namespace {

std::string base64(const std::string& bytes) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    uint32_t v = (uint8_t(bytes[i]) << 16) | (uint8_t(bytes[i + 1]) << 8) | uint8_t(bytes[i + 2]);
    for (int k = 3; k >= 0; --k) out += kAlphabet[(v >> (6 * k)) & 63];
  }
  if (i + 1 == bytes.size()) {
    uint32_t v = uint8_t(bytes[i]) << 16;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == bytes.size()) {
    uint32_t v = (uint8_t(bytes[i]) << 16) | (uint8_t(bytes[i + 1]) << 8);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

template <typename T>
void append(std::string& out, T value) {
  char raw[sizeof(T)];
  std::memcpy(raw, &value, sizeof(T));  // glTF is little-endian, as is the test machine
  out.append(raw, sizeof(T));
}

// Buffer: 4 positions (48 bytes), 4 normals (48), 4 texcoords (32), 6 ushort indices (12).
std::string quadBuffer() {
  std::string b;
  const float positions[4][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  for (const auto& p : positions)
    for (float c : p) append(b, c);
  for (int i = 0; i < 4; ++i) {
    append(b, 0.0f);
    append(b, 0.0f);
    append(b, 1.0f);
  }
  const float uv[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  for (const auto& t : uv)
    for (float c : t) append(b, c);
  for (uint16_t i : {0, 1, 2, 0, 2, 3}) append(b, i);
  return b;
}

// The glTF JSON for quadBuffer(); `uri` empty means the GLB's BIN chunk.
std::string quadJson(const std::string& uri, const std::string& nodes, const std::string& scenes) {
  std::string buffer = "{\"byteLength\": 140" + (uri.empty() ? "" : ", \"uri\": \"" + uri + "\"") + "}";
  return R"({"asset": {"version": "2.0"},)" + scenes + R"("nodes": )" + nodes + R"(,
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2},
                              "indices": 3, "mode": 4}]}],
  "accessors": [
    {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
     "min": [0, 0, 0], "max": [1, 1, 0]},
    {"bufferView": 0, "byteOffset": 48, "componentType": 5126, "count": 4, "type": "VEC3"},
    {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC2"},
    {"bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR"}],
  "bufferViews": [
    {"buffer": 0, "byteOffset": 0, "byteLength": 96},
    {"buffer": 0, "byteOffset": 96, "byteLength": 32},
    {"buffer": 0, "byteOffset": 128, "byteLength": 12}],
  "buffers": [)" + buffer + "]}";
}

const char* kTranslatedScene = R"("scene": 0, "scenes": [{"nodes": [0]}],)";
// A parent translating by (10, 0, 0) and scaling by 2, a child holding the mesh.
const char* kTranslatedNodes =
    R"([{"translation": [10, 0, 0], "scale": [2, 2, 2], "children": [1]}, {"mesh": 0}])";

std::string glb(const std::string& json, const std::string& bin) {
  std::string j = json;
  while (j.size() % 4) j += ' ';
  std::string b = bin;
  while (b.size() % 4) b += '\0';
  std::string out = "glTF";
  append(out, uint32_t{2});
  append(out, uint32_t(12 + 8 + j.size() + 8 + b.size()));
  append(out, uint32_t(j.size()));
  append(out, uint32_t{0x4E4F534A});  // JSON
  out += j;
  append(out, uint32_t(b.size()));
  append(out, uint32_t{0x004E4942});  // BIN
  out += b;
  return out;
}

void checkTranslatedQuad(const PolygonSoup& m) {
  ASSERT_EQ(m.vertexCount(), 4u);
  EXPECT_EQ(m.positions[0], (Vec3d{10, 0, 0}));
  EXPECT_EQ(m.positions[2], (Vec3d{12, 2, 0}));
  ASSERT_EQ(m.faceCount(), 2u);
  EXPECT_EQ(m.corners, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3}));
  EXPECT_EQ(m.degree(1), 3u);
  ASSERT_EQ(m.normals.size(), 4u);
  EXPECT_EQ(m.normals[0], (Vec3d{0, 0, 1}));
  EXPECT_EQ(m.cornerNormals, m.corners);
  ASSERT_EQ(m.texcoords.size(), 4u);
  EXPECT_EQ(m.texcoords[2].x, 1.0);
  EXPECT_EQ(m.texcoords[2].y, 1.0);
  EXPECT_EQ(m.cornerTexcoords, m.corners);
}

TEST(GltfReader, EmbeddedBufferWithNodeTransform) {
  std::string dir = testing::tempDir("gltf_embedded");
  std::string path = dir + "/quad.gltf";
  testing::writeBytes(path, quadJson("data:application/octet-stream;base64," + base64(quadBuffer()),
                                     kTranslatedNodes, kTranslatedScene));
  PolygonSoup m = readGltf(path);
  EXPECT_EQ(m.source, path);
  checkTranslatedQuad(m);
  checkTranslatedQuad(readMesh(path));
}

TEST(GltfReader, ExternalBuffer) {
  std::string dir = testing::tempDir("gltf_external");
  testing::writeBytes(dir + "/quad.bin", quadBuffer());
  testing::writeBytes(dir + "/quad.gltf", quadJson("quad.bin", kTranslatedNodes, kTranslatedScene));
  checkTranslatedQuad(readGltf(dir + "/quad.gltf"));
}

TEST(GltfReader, Glb) {
  std::string dir = testing::tempDir("gltf_glb");
  std::string path = dir + "/quad.glb";
  testing::writeBytes(path, glb(quadJson("", kTranslatedNodes, kTranslatedScene), quadBuffer()));
  checkTranslatedQuad(readGltf(path));
  checkTranslatedQuad(readMesh(path));
  std::string bytes = testing::readBytes(path);
  checkTranslatedQuad(parseGltf(bytes, path, true));
}

TEST(GltfReader, NoSceneMeansEveryMeshWithIdentity) {
  std::string json = quadJson("data:application/octet-stream;base64," + base64(quadBuffer()),
                              "[]", "");
  PolygonSoup m = parseGltf(json, "noscene.gltf", false);
  ASSERT_EQ(m.vertexCount(), 4u);
  EXPECT_EQ(m.positions[2], (Vec3d{1, 1, 0}));
}

TEST(GltfReader, MirroringTransformKeepsOrientation) {
  std::string json = quadJson("data:application/octet-stream;base64," + base64(quadBuffer()),
                              R"([{"mesh": 0, "scale": [-1, 1, 1]}])",
                              R"("scenes": [{"nodes": [0]}],)");
  PolygonSoup m = parseGltf(json, "mirror.gltf", false);
  EXPECT_EQ(m.positions[1], (Vec3d{-1, 0, 0}));
  EXPECT_EQ(m.corners, (std::vector<uint32_t>{0, 2, 1, 0, 3, 2}));
  EXPECT_EQ(m.normals[0], (Vec3d{0, 0, 1}));  // inverse transpose of diag(-1,1,1) keeps z
}

TEST(GltfReader, MeshInstancedTwiceIsNotWelded) {
  std::string json = quadJson("data:application/octet-stream;base64," + base64(quadBuffer()),
                              R"([{"mesh": 0}, {"mesh": 0, "matrix": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,5,1]}])",
                              R"("scenes": [{"nodes": [0, 1]}],)");
  PolygonSoup m = parseGltf(json, "twice.gltf", false);
  ASSERT_EQ(m.vertexCount(), 8u);
  EXPECT_EQ(m.positions[6], (Vec3d{1, 1, 5}));
  EXPECT_EQ(m.faceCount(), 4u);
  EXPECT_EQ(m.faceCorners(2)[0], 4u);
}

TEST(GltfReader, NonIndexedPrimitiveWithoutAttributes) {
  std::string buffer;
  const float p[3][3] = {{0, 0, 0}, {2, 0, 0}, {0, 3, 0}};
  for (const auto& v : p)
    for (float c : v) append(buffer, c);
  std::string json = R"({"asset": {"version": "2.0"},
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}],
    "bufferViews": [{"buffer": 0, "byteLength": 36}],
    "buffers": [{"byteLength": 36, "uri": "data:application/octet-stream;base64,)" +
                     base64(buffer) + "\"}]}";
  PolygonSoup m = parseGltf(json, "tri.gltf", false);
  EXPECT_EQ(m.corners, (std::vector<uint32_t>{0, 1, 2}));
  EXPECT_EQ(m.positions[2], (Vec3d{0, 3, 0}));
  EXPECT_TRUE(m.normals.empty());
  EXPECT_TRUE(m.cornerTexcoords.empty());
}

TEST(GltfReader, Errors) {
  testing::expectError<IoError>([] { parseGltf("{not json", "bad.gltf", false); },
                                {"bad.gltf: glTF:"});
  testing::expectError<IoError>([] { parseGltf("glTFxxxxxxxxxxxxxxxxxxxxxx", "bad.glb", true); },
                                {"bad.glb: glTF:"});
  // An accessor whose count runs past its buffer view.
  std::string json = quadJson("data:application/octet-stream;base64," + base64(quadBuffer()), "[]", "");
  std::string lying = json;
  lying.replace(lying.find("\"count\": 6"), 10, "\"count\": 600");
  testing::expectError<IoError>([&] { parseGltf(lying, "lie.gltf", false); },
                                {"lie.gltf:", "indices", "past the end"});
}

}  // namespace
}  // namespace rectatlas::core
