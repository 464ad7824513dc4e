// `rectatlas bake ... --transfer-from OLD.obj` (issue 5 item 5, paper Fig. 21): OLD is a cube in a
// face atlas whose texture (16-bit PNG, named by its MTL's map_Kd) holds a smooth function of the
// 3D position; the bake computes the cube's GMCG atlas and writes DIR/basecolor.png, whose texels
// must equal the function at their surface points (read back through DIR/atlas.json) within the
// bilinear bound plus half an 8-bit code; report key "transfer" with the occupancies. Bad input
// (OLD without vt, a missing texture) exits 1 naming the file and writes nothing.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>

#include "../mesh_builders.h"
#include "rectatlas/bake/atlas_json.h"
#include "rectatlas/bake/bake_image.h"
#include "rectatlas/bake/image_io.h"
#include "rectatlas/bake/texel_grid.h"
#include "rectatlas/bake/texel_samples.h"
#include "rectatlas/core/io.h"

namespace rectatlas::bake {
namespace {

namespace fs = std::filesystem;

const glm::vec3 kWave[3] = {{0.9f, 0.5f, 0.3f}, {-0.4f, 0.8f, 0.6f}, {0.5f, -0.3f, 0.9f}};

void wave(const glm::vec3& p, const glm::vec3&, float* out) {
  for (int c = 0; c < 3; ++c) out[c] = 0.5f + 0.4f * std::sin(glm::dot(kWave[c], p) + 0.3f * float(c));
}

int runCapture(const std::string& args, const fs::path& err) {
  const int status = std::system((std::string(RA_CLI) + " " + args + " 2>'" + err.string() + "'").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

TEST(TransferCli, CubeTextureIntoItsComputedAtlas) {
  // Per process: other worktrees run the same tests at the same time.
  const fs::path dir = fs::temp_directory_path() / ("rectatlas_test_transfer_cli_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  // LOW: the cube [0, 4]^3 in 4 x 4 quads per side. OLD: the same cube in a face atlas of 9 x 9
  // texels per quad (old texel h = 1/8), written as OBJ (vt) + MTL (map_Kd old.png) + 16-bit PNG.
  core::PolygonSoup cube = rectatlas::test::subdividedCube(4);
  core::writeObj(cube, (dir / "low.obj").string());
  const BakeAtlas oldAtlas = facePatchAtlas(cube, 9);
  const Image oldTexture = bakeSurfaceFunction(oldAtlas, computeTexelSamples(oldAtlas), 3, wave);
  core::PolygonSoup old;
  for (const glm::vec3& p : oldAtlas.positions) old.positions.push_back({p.x, p.y, p.z});
  for (uint32_t t = 0; t < oldAtlas.triangleCount(); ++t) {
    old.addFace({oldAtlas.triangles[t][0], oldAtlas.triangles[t][1], oldAtlas.triangles[t][2]});
    for (int k = 0; k < 3; ++k) {
      const glm::vec2 uv = oldAtlas.cornerUvs[3 * t + k];
      old.cornerTexcoords.push_back(uint32_t(old.texcoords.size()));
      old.texcoords.push_back({(uv.x + 0.5) / oldAtlas.width, 1.0 - (uv.y + 0.5) / oldAtlas.height});
    }
  }
  core::ObjWriteOptions options;
  options.mtlName = "old.mtl";
  options.diffuseMap = "old.png";
  core::writeObj(old, (dir / "old.obj").string(), options);
  writeImage(oldTexture, (dir / "old.png").string(), PixelFormat::kUint16);

  const fs::path out = dir / "out", err = dir / "err.txt";
  ASSERT_EQ(runCapture("bake " + (dir / "low.obj").string() + " --texels 16384 --maps ao --samples 2 --transfer-from " +
                           (dir / "old.obj").string() + " -o " + out.string(),
                       err),
            0)
      << slurp(err);
  const nlohmann::json report = nlohmann::json::parse(std::ifstream(out / "report.json"));
  ASSERT_TRUE(report.contains("transfer"));
  const nlohmann::json& tr = report["transfer"];
  for (const char* key : {"old_occupancy", "new_occupancy", "misses", "seconds"}) EXPECT_TRUE(tr.contains(key)) << key;
  EXPECT_DOUBLE_EQ(tr["old_occupancy"].get<double>(), 96.0 * 81 / (90.0 * 90));  // 96 of 10 x 10 slots
  EXPECT_GT(tr["new_occupancy"].get<double>(), 0.5);
  EXPECT_LE(tr["new_occupancy"].get<double>(), 1.0);
  EXPECT_EQ(tr["misses"], 0);
  EXPECT_EQ(tr["old_texture"], (dir / "old.png").string());
  EXPECT_NE(slurp(out / "mesh.mtl").find("map_Kd basecolor.png"), std::string::npos);

  // The texels against the function at their surface points, through the bake's own atlas.json.
  const BakeAtlas atlas = loadAtlas((out / "atlas.json").string());
  const TexelSamples s = computeTexelSamples(atlas);
  const Image baked = readImage((out / "basecolor.png").string());
  ASSERT_EQ(baked.width, atlas.width);
  ASSERT_EQ(baked.height, atlas.height);
  ASSERT_EQ(baked.channels, 3u);
  EXPECT_DOUBLE_EQ(tr["new_occupancy"].get<double>(), double(s.covered) / atlas.texelCount());
  double worst = 0;
  for (uint32_t t : s.bakeList) {
    float expected[3];
    wave(s.position[t], s.normal[t], expected);
    for (int c = 0; c < 3; ++c) worst = std::max(worst, double(std::abs(baked.texel(t)[c] - expected[c])));
  }
  // Bilinear bound h^2 / 8 A |k|^2 (test_texture_transfer.cpp) with |k|^2 <= 1.16, A = 0.4, plus
  // half a 16-bit code in old.png, half an 8-bit code in basecolor.png, and 1e-5 of arithmetic
  // (mesh.obj / atlas.json round-trip the positions exactly).
  const double bound = 1.0 / 64 / 8 * 0.4 * 1.16 + 0.5 / 65535 + 0.5 / 255 + 1e-5;
  std::printf("cli transfer: worst error %.2e, bound %.2e\n", worst, bound);
  EXPECT_LE(worst, bound);
  EXPECT_GT(worst, 0.0);

  // Bad input: exit 1, the file named, nothing written.
  core::PolygonSoup noVt = cube;
  core::writeObj(noVt, (dir / "novt.obj").string());
  EXPECT_EQ(runCapture("bake " + (dir / "low.obj").string() + " --transfer-from " + (dir / "novt.obj").string() +
                           " -o " + (dir / "bad").string(),
                       err),
            1);
  EXPECT_NE(slurp(err).find("novt.obj"), std::string::npos) << slurp(err);
  EXPECT_EQ(runCapture("bake " + (dir / "low.obj").string() + " --transfer-from " + (dir / "old.obj").string() +
                           " --transfer-texture " + (dir / "none.png").string() + " -o " + (dir / "bad").string(),
                       err),
            1);
  EXPECT_NE(slurp(err).find("none.png"), std::string::npos) << slurp(err);
  EXPECT_EQ(runCapture("bake " + (dir / "low.obj").string() + " --maps basecolor -o " + (dir / "bad").string(), err), 1);
  EXPECT_FALSE(fs::exists(dir / "bad"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace rectatlas::bake
