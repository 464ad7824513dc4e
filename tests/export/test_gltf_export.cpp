// glTF export: what is written reads back exactly, passes the Khronos glTF validator (npm
// gltf-validator, tests/js) with no error and no warning, loads in three.js' GLTFLoader (npm
// three) with its maps, and bad meshes are refused with a message. Must-fail cases prove that
// both the validator check and the client check can fail.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "rectatlas/core/errors.h"
#include "rectatlas/core/gltf_export.h"
#include "rectatlas/core/io.h"

namespace rectatlas::core {
namespace {

namespace fs = std::filesystem;

const std::string kData = std::string(RA_SOURCE_DIR) + "/tests/data/";

struct Validation {
  int exitCode = -1;
  nlohmann::json summary;
};

// Runs a node script of tests/js on a file (needs `npm ci` in tests/js, which scripts/setup.sh
// does) and parses the JSON line it prints.
Validation runNode(const char* script, const fs::path& file) {
  const std::string cmd = "node '" + std::string(RA_SOURCE_DIR) + "/tests/js/" + script + "' '" +
                          file.string() + "' 2>&1";
  std::string out;
  FILE* pipe = popen(cmd.c_str(), "r");
  char buf[4096];
  size_t n;
  while (pipe && (n = fread(buf, 1, sizeof buf, pipe)) > 0) out.append(buf, n);
  const int rc = pipe ? pclose(pipe) : -1;
  Validation v;
  v.exitCode = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  try {
    v.summary = nlohmann::json::parse(out);
  } catch (const std::exception&) {
    v.summary = out;
  }
  return v;
}

// The Khronos glTF validator: exit 0 means no error and no warning.
Validation validate(const fs::path& file) { return runNode("validate_gltf.mjs", file); }

// three.js GLTFLoader as a client: what it sees of the asset.
Validation loadWithThree(const fs::path& file) { return runNode("load_gltf_three.mjs", file); }

void expectClientSeesQuad(const Validation& v) {
  ASSERT_EQ(v.exitCode, 0) << v.summary.dump();
  const nlohmann::json& s = v.summary;
  EXPECT_EQ(s.at("meshes"), 1);
  EXPECT_EQ(s.at("vertices"), 4);
  EXPECT_EQ(s.at("indices"), 6);
  EXPECT_EQ(s.at("attributes"), nlohmann::json({"normal", "position", "tangent", "uv"}));
  EXPECT_GE(s.at("uvMin")[0].get<double>(), 0.0);
  EXPECT_GE(s.at("uvMin")[1].get<double>(), 0.0);
  EXPECT_LE(s.at("uvMax")[0].get<double>(), 1.0);
  EXPECT_LE(s.at("uvMax")[1].get<double>(), 1.0);
  EXPECT_EQ(s.at("maps"), nlohmann::json({{"map", true}, {"aoMap", true}, {"normalMap", true}}));
  for (const auto& image : s.at("images")) {
    EXPECT_EQ(image.at("width"), 4);
    EXPECT_EQ(image.at("height"), 4);
  }
}

// A unit quad in the z = 0 plane as two triangles, facing +z, with a tangent frame along +x.
ExportMesh quad() {
  ExportMesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  m.normals.assign(4, {0, 0, 1});
  m.tangents.assign(4, {1, 0, 0, 1});
  m.texcoords = {{0, 1}, {1, 1}, {1, 0}, {0, 0}};
  m.indices = {0, 1, 2, 0, 2, 3};
  return m;
}

ExportTextures allTextures() {
  return {kData + "basecolor_4x4.png", kData + "ao_4x4.png", kData + "normal_4x4.png"};
}

class GltfExport : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ra_gltf_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(GltfExport, GlbIsValidAndReadsBack) {
  const fs::path file = dir_ / "quad.glb";
  writeGltf(quad(), allTextures(), file.string());
  const Validation v = validate(file);
  EXPECT_EQ(v.exitCode, 0) << v.summary.dump();
  EXPECT_EQ(v.summary.value("errors", -1), 0);
  EXPECT_EQ(v.summary.value("warnings", -1), 0);

  const PolygonSoup back = readGltf(file.string());
  ASSERT_EQ(back.faceCount(), 2u);
  ASSERT_EQ(back.vertexCount(), 4u);
  EXPECT_EQ(back.positions[2].x, 1.0);
  EXPECT_EQ(back.positions[2].y, 1.0);
  EXPECT_EQ(back.corners, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3}));
  ASSERT_EQ(back.texcoords.size(), 4u);
  EXPECT_EQ(back.texcoords[back.cornerTexcoords[1]].x, 1.0);
  expectClientSeesQuad(loadWithThree(file));
}

TEST_F(GltfExport, GltfWithFilesIsValid) {
  const fs::path file = dir_ / "quad.gltf";
  writeGltf(quad(), allTextures(), file.string());
  EXPECT_TRUE(fs::exists(dir_ / "quad.bin"));
  EXPECT_TRUE(fs::exists(dir_ / "ao_4x4.png"));
  EXPECT_TRUE(fs::exists(dir_ / "normal_4x4.png"));
  EXPECT_TRUE(fs::exists(dir_ / "basecolor_4x4.png"));
  const Validation v = validate(file);
  EXPECT_EQ(v.exitCode, 0) << v.summary.dump();

  std::ifstream in(file);
  const nlohmann::json j = nlohmann::json::parse(in);
  const nlohmann::json& material = j.at("materials").at(0);
  EXPECT_TRUE(material.contains("occlusionTexture"));
  EXPECT_TRUE(material.contains("normalTexture"));
  EXPECT_TRUE(material.at("pbrMetallicRoughness").contains("baseColorTexture"));
  const nlohmann::json& attributes = j.at("meshes").at(0).at("primitives").at(0).at("attributes");
  for (const char* a : {"POSITION", "NORMAL", "TANGENT", "TEXCOORD_0"}) EXPECT_TRUE(attributes.contains(a)) << a;
  for (const auto& view : j.at("bufferViews")) EXPECT_TRUE(view.contains("target"));
  EXPECT_EQ(readGltf(file.string()).faceCount(), 2u);
  expectClientSeesQuad(loadWithThree(file));
}

TEST_F(GltfExport, ClientRefusesATruncatedAsset) {
  // Must-fail for the client check: a .glb cut in half does not load.
  const fs::path file = dir_ / "cut.glb";
  writeGltf(quad(), allTextures(), file.string());
  fs::resize_file(file, fs::file_size(file) / 2);
  EXPECT_EQ(loadWithThree(file).exitCode, 1);
  EXPECT_EQ(validate(file).exitCode, 2);
}

TEST_F(GltfExport, ValidatorCatchesABrokenAsset) {
  // Must-fail: drop POSITION's required min / max from a written .gltf.
  const fs::path file = dir_ / "broken.gltf";
  writeGltf(quad(), {}, file.string());
  nlohmann::json j;
  {
    std::ifstream in(file);
    j = nlohmann::json::parse(in);
  }
  const int position = j["meshes"][0]["primitives"][0]["attributes"]["POSITION"];
  j["accessors"][position].erase("min");
  j["accessors"][position].erase("max");
  std::ofstream(file) << j.dump();
  const Validation v = validate(file);
  EXPECT_EQ(v.exitCode, 2);
  EXPECT_GE(v.summary.value("errors", 0), 1) << v.summary.dump();
}

TEST_F(GltfExport, BadMeshesAreRefused) {
  const std::string file = (dir_ / "bad.glb").string();
  ExportMesh m = quad();
  m.normals[1] = {0, 0, 2};
  EXPECT_THROW(writeGltf(m, {}, file), InvalidInput);
  m = quad();
  m.indices[4] = 7;
  try {
    writeGltf(m, {}, file);
    FAIL() << "no exception";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("index 4 refers to vertex 7 of 4"), std::string::npos) << e.what();
  }
  m = quad();
  m.tangents[0][3] = 0.5f;
  EXPECT_THROW(writeGltf(m, {}, file), InvalidInput);
  m = quad();
  m.indices.pop_back();
  EXPECT_THROW(writeGltf(m, {}, file), InvalidInput);
  EXPECT_THROW(writeGltf(quad(), {}, (dir_ / "x.fbx").string()), IoError);
  // A texture that is not a PNG.
  ExportTextures t;
  t.occlusion = std::string(RA_SOURCE_DIR) + "/tests/data/README.md";
  EXPECT_THROW(writeGltf(quad(), t, file), IoError);
  EXPECT_FALSE(fs::exists(file));
}

}  // namespace
}  // namespace rectatlas::core
