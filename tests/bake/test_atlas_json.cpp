// The atlas description file (atlas_json.h, issue 5): written and read back with the OBJ it names
// gives the same atlas (size, MIP level, patches, every triangle's patch, cuts with their copies
// and midpoints), and every malformed file is rejected with a message naming it and the element.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "bake_test_util.h"
#include "rectatlas/bake/atlas_json.h"
#include "rectatlas/core/errors.h"
#include "rectatlas/core/io.h"
#include "../scratch_dir.h"

namespace rectatlas::bake {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path dir = rectatlas::test::scratchPath("rectatlas_test_atlas_json_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Writes atlas.json + mesh.obj into dir and loads them back.
BakeAtlas roundTrip(const BakeAtlas& atlas, const fs::path& dir) {
  core::ObjWriteOptions obj;
  obj.precision = 0;
  core::writeObj(atlasSoup(atlas), (dir / "mesh.obj").string(), obj);
  writeAtlasJson(describeAtlas(atlas), "mesh.obj", (dir / "atlas.json").string());
  return loadAtlas((dir / "atlas.json").string());
}

void expectSameCuts(const std::vector<Cut>& a, const std::vector<Cut>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t c = 0; c < a.size(); ++c) {
    EXPECT_EQ(a[c].kind, b[c].kind) << "cut " << c;
    EXPECT_EQ(a[c].patchA, b[c].patchA) << "cut " << c;
    EXPECT_EQ(a[c].patchB, b[c].patchB) << "cut " << c;
    ASSERT_EQ(a[c].copies.size(), b[c].copies.size()) << "cut " << c;
    for (size_t k = 0; k < a[c].copies.size(); ++k) {
      EXPECT_EQ(a[c].copies[k].a, b[c].copies[k].a);
      EXPECT_EQ(a[c].copies[k].b, b[c].copies[k].b);
    }
    ASSERT_EQ(a[c].midpoints.size(), b[c].midpoints.size()) << "cut " << c;
    for (size_t k = 0; k < a[c].midpoints.size(); ++k) {
      EXPECT_EQ(a[c].midpoints[k].texel, b[c].midpoints[k].texel);
      EXPECT_EQ(a[c].midpoints[k].a, b[c].midpoints[k].a);
      EXPECT_EQ(a[c].midpoints[k].b, b[c].midpoints[k].b);
    }
  }
}

void expectSameAtlas(const BakeAtlas& a, const BakeAtlas& b) {
  EXPECT_EQ(b.validate(), "");
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  EXPECT_EQ(a.mipLevel, b.mipLevel);
  ASSERT_EQ(a.patches.size(), b.patches.size());
  for (size_t p = 0; p < a.patches.size(); ++p) {
    EXPECT_EQ(a.patches[p].x, b.patches[p].x);
    EXPECT_EQ(a.patches[p].y, b.patches[p].y);
    EXPECT_EQ(a.patches[p].w, b.patches[p].w);
    EXPECT_EQ(a.patches[p].h, b.patches[p].h);
  }
  ASSERT_EQ(a.triangleCount(), b.triangleCount());
  EXPECT_EQ(a.trianglePatch, b.trianglePatch);
  for (uint32_t t = 0; t < a.triangleCount(); ++t) {
    EXPECT_EQ(a.triangles[t], b.triangles[t]) << "triangle " << t;
    for (int k = 0; k < 3; ++k) {
      // Float UVs through (u + 0.5) / W in double and back: exact up to double rounding.
      EXPECT_NEAR(glm::length(a.cornerUvs[3 * t + k] - b.cornerUvs[3 * t + k]), 0.0f, 1e-5f) << "triangle " << t;
      EXPECT_NEAR(glm::length(a.cornerNormals[3 * t + k] - b.cornerNormals[3 * t + k]), 0.0f, 1e-6f);
    }
  }
  EXPECT_EQ(a.positions, b.positions);
  expectSameCuts(a.cuts, b.cuts);
}

TEST(AtlasJson, RoundTripOfAnX1AndAnX2Atlas) {
  BakeAtlas x1 = test::twoPatchX1Atlas();
  x1.cuts.push_back({CutKind::kVisible, 1, 0, {}, {}, {}});
  expectSameAtlas(x1, roundTrip(x1, scratch("x1")));
  const BakeAtlas x2 = test::fig13X2Atlas();
  ASSERT_EQ(x2.cuts[0].midpoints.size(), 3u);
  expectSameAtlas(x2, roundTrip(x2, scratch("x2")));
}

TEST(AtlasJson, TextIsTheContractFormat) {
  const BakeAtlas x2 = test::fig13X2Atlas();
  AtlasDescription d = describeAtlas(x2);
  const nlohmann::json j = nlohmann::json::parse(atlasJsonText(d, "m.obj"));
  EXPECT_EQ(j["format"], "rectatlas-atlas");
  EXPECT_EQ(j["version"], 1);
  EXPECT_EQ(j["mesh"], "m.obj");
  EXPECT_EQ(j["width"], 7);
  EXPECT_EQ(j["height"], 6);
  EXPECT_EQ(j["mip_level"], 0);
  EXPECT_EQ(j["patches"][1], nlohmann::json({{"x", 0}, {"y", 3}, {"w", 7}, {"h", 3}}));
  EXPECT_EQ(j["cuts"][0]["kind"], "x2");
  EXPECT_EQ(j["cuts"][0]["patch_a"], 0);
  EXPECT_EQ(j["cuts"][0]["patch_b"], 1);
  // Coarse texel (k, 0) copies fine (2k, 5); fine (1, 5) is the midpoint of (0, 5) and (2, 5).
  EXPECT_EQ(j["cuts"][0]["copies"][1], nlohmann::json({1, 5 * 7 + 2}));
  EXPECT_EQ(j["cuts"][0]["midpoints"][0], nlohmann::json({5 * 7 + 1, 5 * 7, 5 * 7 + 2}));
  // The reader resolves the mesh against the file's folder.
  const AtlasFile f = parseAtlasJson(j, "/some/dir/atlas.json");
  EXPECT_EQ(f.meshPath, "/some/dir/m.obj");
  EXPECT_EQ(f.description.cuts.size(), 1u);
}

// Every malformed description is an InvalidInput whose message names the file and the element.
TEST(AtlasJson, MalformedFilesAreRejectedWithTheirElement) {
  const nlohmann::json good =
      nlohmann::json::parse(atlasJsonText(describeAtlas(test::twoPatchX1Atlas()), "mesh.obj"));
  EXPECT_NO_THROW(parseAtlasJson(good, "a.json"));
  const auto expectBad = [&](nlohmann::json j, const std::string& needle) {
    try {
      parseAtlasJson(j, "a.json");
      ADD_FAILURE() << "accepted: " << needle;
    } catch (const core::InvalidInput& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("a.json"), std::string::npos) << what;
      EXPECT_NE(what.find(needle), std::string::npos) << what;
    }
  };
  nlohmann::json j = good;
  j["patches"][1]["x"] = 6;  // 6 + 5 > 10
  expectBad(j, "patch 1");
  j = good;
  j["format"] = "something";
  expectBad(j, "format");
  j = good;
  j["version"] = 2;
  expectBad(j, "version 2");
  j = good;
  j["width"] = 0;
  expectBad(j, "width");
  j = good;
  j["mip_level"] = 1;  // 10 x 5 is not a multiple of 2
  expectBad(j, "multiple");
  j = good;
  j["cuts"][0]["copies"][2][1] = 50;  // outside the 10 x 5 image
  expectBad(j, "cut 0 copy 2");
  j = good;
  j["cuts"][0]["copies"][2] = {5, 4};  // a in patch 1, b in patch 0: swapped
  expectBad(j, "not inside patches");
  j = good;
  j["cuts"][0]["kind"] = "visible";
  expectBad(j, "visible but lists");
  j = good;
  j["cuts"][0]["kind"] = "x3";
  expectBad(j, "x3");
  j = good;
  j["cuts"][0]["patch_b"] = 2;
  expectBad(j, "patch_b");
  j = good;
  j["cuts"][0]["patch_a"] = -1;
  expectBad(j, "patch_a");
  j = good;
  j.erase("mesh");
  expectBad(j, "mesh");

  const fs::path dir = scratch("bad");
  EXPECT_THROW(readAtlasJson((dir / "missing.json").string()), core::IoError);
  std::ofstream(dir / "broken.json") << "{\"format\": ";
  EXPECT_THROW(readAtlasJson((dir / "broken.json").string()), core::InvalidInput);
  // A valid description whose mesh is missing: the loader names the mesh.
  std::ofstream(dir / "atlas.json") << good.dump();
  EXPECT_THROW(loadAtlas((dir / "atlas.json").string()), core::IoError);
}

}  // namespace
}  // namespace rectatlas::bake
