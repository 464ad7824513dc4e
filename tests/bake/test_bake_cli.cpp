// `rectatlas bake`: the files and report keys of issue 5, and bad options rejected before any work.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

namespace {

namespace fs = std::filesystem;

int run(const std::string& args) {
  const int status = std::system((std::string(RA_CLI) + " " + args + " 2>/dev/null").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(BakeCli, WritesMapsMeshAndReport) {
  const fs::path dir = fs::temp_directory_path() / "rectatlas_test_bake_cli";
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
  EXPECT_EQ(run("bake " + (dir / "quad.obj").string() + " -o " + (dir / "bad").string()), 1);
  EXPECT_FALSE(fs::exists(dir / "bad"));
}

}  // namespace
