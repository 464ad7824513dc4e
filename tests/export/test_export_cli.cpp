// `rectatlas bake` then `rectatlas export`: the asset of a real bake passes the Khronos validator
// with no error and no warning and loads in three.js with its occlusion and normal maps, with as
// many triangles as the bake's mesh.obj.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "rectatlas/core/io.h"

#include "../command_run.h"
#include "../scratch_dir.h"

namespace {

namespace fs = std::filesystem;

using rectatlas::test::CommandRun;
using rectatlas::test::run;

std::string node(const char* script, const fs::path& file) {
  return "node '" + std::string(RA_SOURCE_DIR) + "/tests/js/" + script + "' '" + file.string() + "'";
}

TEST(ExportCli, BakedSceneIsAValidAssetThatThreeJsLoads) {
  const fs::path dir = rectatlas::test::scratchPath("ra_export_cli");
  fs::remove_all(dir);
  const std::string scene = std::string(RA_SOURCE_DIR) + "/scenes/spot_control_mesh.obj";
  const CommandRun bake = run(std::string(RA_CLI) + " bake '" + scene + "' --face-atlas 4 --maps ao,normal --samples 4 -o '" +
                       dir.string() + "'");
  ASSERT_EQ(bake.exitCode, 0) << bake.out;
  const CommandRun exported = run(std::string(RA_CLI) + " export '" + dir.string() + "'");
  ASSERT_EQ(exported.exitCode, 0) << exported.out;
  const nlohmann::json summary = nlohmann::json::parse(exported.out);
  EXPECT_TRUE(summary.at("occlusion").get<bool>());
  EXPECT_TRUE(summary.at("normal").get<bool>());

  const fs::path glb = dir / "model.glb";
  const CommandRun validation = run(node("validate_gltf.mjs", glb));
  EXPECT_EQ(validation.exitCode, 0) << validation.out;

  const CommandRun client = run(node("load_gltf_three.mjs", glb));
  ASSERT_EQ(client.exitCode, 0) << client.out;
  const nlohmann::json seen = nlohmann::json::parse(client.out);
  const uint32_t triangles = rectatlas::core::readMesh((dir / "mesh.obj").string()).faceCount();
  EXPECT_EQ(summary.at("triangles").get<uint32_t>(), triangles);
  EXPECT_EQ(seen.at("indices").get<uint32_t>(), 3 * triangles);
  EXPECT_EQ(seen.at("vertices"), summary.at("vertices"));
  EXPECT_EQ(seen.at("maps").at("aoMap"), true);
  EXPECT_EQ(seen.at("maps").at("normalMap"), true);
  EXPECT_EQ(seen.at("attributes"), nlohmann::json({"normal", "position", "tangent", "uv"}));
  EXPECT_GE(seen.at("uvMin")[0].get<double>(), 0.0);
  EXPECT_LE(seen.at("uvMax")[1].get<double>(), 1.0);
  fs::remove_all(dir);
}

TEST(ExportCli, MissingBakeFolderIsBadInput) {
  const CommandRun r = run(std::string(RA_CLI) + " export /nonexistent/bake");
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.out.find("/nonexistent/bake/report.json: missing"), std::string::npos) << r.out;
}

}  // namespace
