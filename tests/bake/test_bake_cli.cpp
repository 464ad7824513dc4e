// `rectatlas bake`: the files and report keys of issue 5 (OBJ's own UVs; spot into its computed
// GMCG atlas, again through its atlas.json, and at MIP level 2), and bad options and input
// rejected with exit 1 before anything is written.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include "../scratch_dir.h"

namespace {

namespace fs = std::filesystem;

int run(const std::string& args) {
  const int status = std::system((std::string(RA_CLI) + " " + args + " 2>/dev/null").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(BakeCli, WritesMapsMeshAndReport) {
  const fs::path dir = rectatlas::test::scratchPath("rectatlas_test_bake_cli");
  fs::remove_all(dir);
  fs::create_directories(dir);
  // A unit quad whose vt put the texel centres of a 16 x 16 image on its corners.
  std::ofstream(dir / "quad.obj") << "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                                     "vt 0.03125 0.03125\nvt 0.96875 0.03125\nvt 0.96875 0.96875\nvt 0.03125 0.96875\n"
                                     "f 1/1 2/2 3/3 4/4\n";
  ASSERT_EQ(run("bake " + (dir / "quad.obj").string() + " --atlas 16x16 --samples 8 -o " + (dir / "out").string()), 0);
  for (const char* f : {"ao.png", "normal.png", "mesh.obj", "report.json"}) EXPECT_TRUE(fs::exists(dir / "out" / f)) << f;
  const nlohmann::json report = nlohmann::json::parse(std::ifstream(dir / "out" / "report.json"));
  for (const char* key : {"texels", "rays", "rays_per_second", "seconds", "misses", "samples"})
    EXPECT_TRUE(report.contains(key)) << key;
  EXPECT_EQ(report["texels"], 256);
  EXPECT_EQ(report["samples"], 8);
  EXPECT_EQ(report["ao"]["rays"], 256 * 8);
  EXPECT_EQ(report["misses"], 0);

  EXPECT_EQ(run("bake " + (dir / "quad.obj").string() + " --atlas 16 -o " + (dir / "bad").string()), 1);
  EXPECT_EQ(run("bake " + (dir / "quad.obj").string() + " --atlas 16x16 --maps ao,curvature -o " + (dir / "bad").string()), 1);
  EXPECT_EQ(run("bake " + (dir / "quad.obj").string() + " --atlas-obj " + (dir / "quad.obj").string() + " -o " +
                (dir / "bad").string()),
            1);
  EXPECT_FALSE(fs::exists(dir / "bad"));
}

// Runs the command with stderr captured into `err`.
int runCapture(const std::string& args, const fs::path& err) {
  const int status = std::system((std::string(RA_CLI) + " " + args + " 2>'" + err.string() + "'").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}
// --uv-image WxH (LOW's own UVs in a W x H image) is the new name of bake's --atlas WxH, which
// stays as a deprecated alias (a warning on stderr): same maps; --uv-image needs a size and
// excludes --atlas (exit 1, nothing written).
TEST(BakeCli, UvImageIsTheNewNameOfAtlasWxH) {
  const fs::path dir = rectatlas::test::scratchPath("rectatlas_test_bake_cli_uv_image");
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "quad.obj") << "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                                     "vt 0.03125 0.03125\nvt 0.96875 0.03125\nvt 0.96875 0.96875\nvt 0.03125 0.96875\n"
                                     "f 1/1 2/2 3/3 4/4\n";
  const std::string quad = (dir / "quad.obj").string();
  ASSERT_EQ(runCapture("bake " + quad + " --uv-image 16x16 --samples 4 -o " + (dir / "new").string(), dir / "new.err"), 0);
  ASSERT_EQ(runCapture("bake " + quad + " --atlas 16x16 --samples 4 -o " + (dir / "old").string(), dir / "old.err"), 0);
  auto slurp = [](const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), {});
  };
  EXPECT_EQ(slurp(dir / "new" / "ao.png"), slurp(dir / "old" / "ao.png"));
  EXPECT_FALSE(slurp(dir / "new" / "ao.png").empty());
  EXPECT_EQ(slurp(dir / "new.err").find("deprecated"), std::string::npos);
  EXPECT_NE(slurp(dir / "old.err").find("--atlas WxH is deprecated"), std::string::npos);
  EXPECT_EQ(run("bake " + quad + " --uv-image 16 -o " + (dir / "bad").string()), 1);
  EXPECT_EQ(run("bake " + quad + " --uv-image 16x16 --atlas 16x16 -o " + (dir / "bad").string()), 1);
  EXPECT_FALSE(fs::exists(dir / "bad"));
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Without an atlas option bake computes the GMCG atlas of LOW; its atlas.json bakes again into
// the same atlas; bad input exits 1 with a message and writes nothing.
TEST(BakeCli, SpotIntoItsComputedAtlasAndBackThroughAtlasJson) {
  const fs::path dir = rectatlas::test::scratchPath("rectatlas_test_bake_cli_spot");
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string spot = std::string(RA_SOURCE_DIR) + "/scenes/spot_control_mesh.obj";
  ASSERT_EQ(run("bake " + spot + " --texels 65536 --samples 4 -o " + (dir / "out").string()), 0);
  for (const char* f : {"ao.png", "normal.png", "mesh.obj", "atlas.json", "atlas.png", "report.json"})
    EXPECT_TRUE(fs::exists(dir / "out" / f)) << f;
  const nlohmann::json report = nlohmann::json::parse(std::ifstream(dir / "out" / "report.json"));
  for (const char* key : {"texels", "rays", "rays_per_second", "seconds", "misses", "samples", "layout", "cuts",
                          "atlas_valid", "flipped", "R10", "R90", "visible_cut_ratio", "solver"})
    EXPECT_TRUE(report.contains(key)) << key;
  EXPECT_TRUE(report["atlas_valid"].get<bool>());
  EXPECT_TRUE(report["layout"]["valid"].get<bool>());
  const nlohmann::json& atlas = report["atlas"];
  EXPECT_EQ(atlas["source"], "computed");
  EXPECT_EQ(atlas["mip_level"], 0);
  EXPECT_EQ(atlas["width"], atlas["level_width"]);
  EXPECT_EQ(atlas["patches"], report["layout"]["patches"]);
  EXPECT_GT(report["cuts"]["x1"].get<int>(), 0);
  EXPECT_GT(report["cuts"]["copies"].get<int>(), 0);
  EXPECT_EQ(report["samples"], 4);
  EXPECT_LE(report["ao"]["rays"].get<uint64_t>(), 4 * report["ao"]["texels"].get<uint64_t>());
  EXPECT_GT(report["ao"]["rays"].get<uint64_t>(), 3 * report["ao"]["texels"].get<uint64_t>());
  const nlohmann::json description = nlohmann::json::parse(std::ifstream(dir / "out" / "atlas.json"));
  EXPECT_EQ(description["format"], "rectatlas-atlas");
  EXPECT_EQ(description["mesh"], "mesh.obj");
  EXPECT_EQ(description["width"], atlas["width"]);
  EXPECT_EQ(description["patches"].size(), atlas["patches"].get<size_t>());

  // The atlas.json bakes into the same atlas: same texels, coverage and cuts.
  ASSERT_EQ(run("bake " + spot + " --atlas " + (dir / "out" / "atlas.json").string() + " --samples 4 -o " +
                (dir / "again").string()),
            0);
  const nlohmann::json again = nlohmann::json::parse(std::ifstream(dir / "again" / "report.json"));
  EXPECT_EQ(again["atlas"]["source"], "json");
  EXPECT_EQ(again["texels"], report["texels"]);
  EXPECT_EQ(again["atlas"]["covered_texels"], atlas["covered_texels"]);
  for (const char* k : {"x1", "visible", "copies"}) EXPECT_EQ(again["cuts"][k], report["cuts"][k]) << k;

  // MIP level 2: a level-0 image 4 times the level-2 packing.
  ASSERT_EQ(run("bake " + spot + " --texels 65536 --mip-level 2 --samples 1 --maps ao -o " + (dir / "mip").string()), 0);
  const nlohmann::json mip = nlohmann::json::parse(std::ifstream(dir / "mip" / "report.json"));
  EXPECT_EQ(mip["atlas"]["mip_level"], 2);
  EXPECT_EQ(mip["atlas"]["width"].get<uint32_t>(), 4 * mip["atlas"]["level_width"].get<uint32_t>());
  // x1 pads exist only at l >= 1. A pad side whose foot on the cut no nearby triangle holds is
  // counted (texel_samples.h padFeetMissed): on spot 4 of its 2 x 1,768 pad sides; at most 1%.
  EXPECT_EQ(report["texel_samples"]["pads"], 0);
  const uint32_t pads = mip["texel_samples"]["pads"].get<uint32_t>();
  EXPECT_GT(pads, 0u);
  EXPECT_LE(mip["texel_samples"]["pad_feet_missed"].get<uint32_t>(), 2 * pads / 100);

  // Bad input: exit 1, a message, nothing written.
  const fs::path err = dir / "err.txt";
  EXPECT_EQ(runCapture("bake " + (dir / "missing.obj").string() + " -o " + (dir / "bad").string(), err), 1);
  EXPECT_NE(slurp(err).find("missing.obj"), std::string::npos) << slurp(err);
  EXPECT_EQ(runCapture("bake " + spot + " --atlas 16 -o " + (dir / "bad").string(), err), 1);
  EXPECT_NE(slurp(err).find("'16'"), std::string::npos) << slurp(err);
  EXPECT_EQ(runCapture("bake " + spot + " --atlas 0x16 -o " + (dir / "bad").string(), err), 1);
  EXPECT_EQ(runCapture("bake " + spot + " --atlas " + (dir / "out" / "atlas.json").string() +
                           " --texels 1000 -o " + (dir / "bad").string(),
                       err),
            1);
  nlohmann::json outside = description;
  outside["patches"][0]["x"] = outside["width"].get<uint32_t>() - 1;
  std::ofstream(dir / "out" / "outside.json") << outside.dump();
  EXPECT_EQ(runCapture("bake " + spot + " --atlas " + (dir / "out" / "outside.json").string() + " -o " +
                           (dir / "bad").string(),
                       err),
            1);
  EXPECT_NE(slurp(err).find("patch 0"), std::string::npos) << slurp(err);
  EXPECT_NE(slurp(err).find("outside.json"), std::string::npos) << slurp(err);
  EXPECT_FALSE(fs::exists(dir / "bad"));
}

}  // namespace
