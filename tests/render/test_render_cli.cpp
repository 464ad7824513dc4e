// `rectatlas render`: a PNG of the requested size from an OBJ with UVs (checker, a given texture,
// patch colours), one-line exit 1 on bad options and when no Vulkan device exists; the layout pass
// with the T-layout computed in-process shades the fenced regions of `rectatlas layout` (Fig. 7).
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "rectatlas/render/image_diff.h"
#include "render_test_util.h"

namespace rectatlas::render::test {
namespace {

struct CliResult {
  int exitCode = -1;
  std::string stderrText;
};

// Runs `[env] rectatlas render ARGS`, keeping stderr only.
CliResult runRender(const std::string& args, const std::string& env = "") {
  const std::string command = env + " '" + std::string(RA_CLI) + "' render " + args + " 2>&1 >/dev/null";
  CliResult result;
  std::FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return result;
  char chunk[4096];
  while (size_t n = std::fread(chunk, 1, sizeof chunk, pipe)) result.stderrText.append(chunk, n);
  const int status = pclose(pipe);
  if (WIFEXITED(status)) result.exitCode = WEXITSTATUS(status);
  return result;
}

// Two unit quads side by side at z = 0, each with its own UV rectangle (a cut between them).
std::string writeMesh(const std::string& dir) {
  const std::string path = dir + "/two_quads.obj";
  std::ofstream(path) << "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 2 1 0\n"
                         "vt 0 0\nvt 0.5 0\nvt 0.5 1\nvt 0 1\nvt 0.5 0\nvt 1 0\nvt 1 1\nvt 0.5 1\n"
                         "f 1/1 2/2 3/3 4/4\nf 2/5 5/6 6/7 3/8\n";
  return path;
}

class RenderCli : public VulkanTest {
 protected:
  void SetUp() override {
    VulkanTest::SetUp();
    // One folder per test: ctest -j runs the tests of this fixture at once, and a shared folder let
    // one test read two_quads.obj while another rewrote it ("empty file", CI of b5a1130).
    dir = (std::filesystem::temp_directory_path() /
           ("rectatlas_render_cli_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name())))
              .string();
    std::filesystem::create_directories(dir);
    mesh = writeMesh(dir);
  }
  std::string dir, mesh;
};

TEST_F(RenderCli, WritesAPngOfTheRequestedSize) {
  const CliResult r = runRender("'" + mesh + "' --size 80x48 --validation -o '" + dir + "/checker.png'");
  ASSERT_EQ(r.exitCode, 0) << r.stderrText;
  EXPECT_EQ(r.stderrText, "");  // no validation message either
  const HostImage image = readImageFile(dir + "/checker.png");
  EXPECT_EQ(image.width, 80u);
  EXPECT_EQ(image.height, 48u);
  EXPECT_NE(image.at(40, 24), image.at(0, 0)) << "the mesh covers the centre, not the corner";
}

TEST_F(RenderCli, TextureIsLookedUpWithTheUvs) {
  writePng(dir + "/red.png", HostImage(4, 4, glm::vec4(1.0f, 0.0f, 0.0f, 1.0f)));
  const std::string out = dir + "/red_render.png";
  // Straight down the z axis at the middle of the two quads.
  const CliResult r = runRender("'" + mesh + "' --texture '" + dir + "/red.png' --camera 1,0.5,3,1,0.5,0,0,1,0,40 --size 64x64 -o '" + out + "'");
  ASSERT_EQ(r.exitCode, 0) << r.stderrText;
  EXPECT_EQ(readImageFile(out).at(32, 32), glm::vec4(1.0f, 0.0f, 0.0f, 1.0f));
}

TEST_F(RenderCli, PatchPassColoursEachFace) {
  const std::string out = dir + "/patch.png";
  const CliResult r = runRender("'" + mesh + "' --pass patch --camera 1,0.5,3,1,0.5,0,0,1,0,40 --size 64x64 -o '" + out + "'");
  ASSERT_EQ(r.exitCode, 0) << r.stderrText;
  const HostImage image = readImageFile(out);
  EXPECT_NE(image.at(24, 32), image.at(40, 32));  // two faces, two colours
  EXPECT_EQ(image.at(20, 32), image.at(24, 32));
}

TEST_F(RenderCli, BadOptionsExitOneWithOneLine) {
  for (const std::string& bad : {std::string("--size 0x10"), std::string("--size big"),
                                 std::string("--camera 1,2,3"), std::string("--pass depth")}) {
    const CliResult r = runRender("'" + mesh + "' " + bad + " -o '" + dir + "/bad.png'");
    EXPECT_EQ(r.exitCode, 1) << bad;
    EXPECT_EQ(r.stderrText.find('\n'), r.stderrText.size() - 1) << bad << ": " << r.stderrText;
  }
}

TEST_F(RenderCli, NoVulkanDeviceExitsOneWithOneLine) {
  const CliResult r = runRender("'" + mesh + "' -o '" + dir + "/none.png'",
                                "VK_DRIVER_FILES=/nonexistent/icd.json VK_ICD_FILENAMES=/nonexistent/icd.json");
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.stderrText.find("rectatlas: render: no Vulkan"), std::string::npos) << r.stderrText;
  EXPECT_EQ(r.stderrText.find('\n'), r.stderrText.size() - 1) << r.stderrText;
  EXPECT_FALSE(std::filesystem::exists(dir + "/none.png"));
}

// "name N" after `key` in the -v line of the layout pass.
uint64_t figure(const std::string& text, const std::string& key, const std::string& name) {
  const size_t at = text.find(key);
  if (at == std::string::npos) return ~uint64_t(0);
  std::string pattern(1, ' ');
  pattern.append(name).push_back(' ');
  const size_t p = text.find(pattern, at);
  if (p == std::string::npos) return ~uint64_t(0);
  return std::stoull(text.substr(p + name.size() + 2));
}

// Pixels of the PNG in Fig. 7's regular-region green: the overlay is 80% (0.20, 0.78, 0.30) over a
// pastel patch colour (channels 0.68 .. 0.92), so G - R > 0.3 and G - B > 0.25 there and nowhere else.
uint64_t greenPixels(const HostImage& image) {
  uint64_t n = 0;
  for (uint32_t y = 0; y < image.height; ++y)
    for (uint32_t x = 0; x < image.width; ++x) {
      const glm::vec4 c = image.at(x, y);
      n += c.g - c.r > 0.3f && c.g - c.b > 0.25f;
    }
  return n;
}

// The spot control mesh (16 pentagons, 4 triangles): its GMCG layout has regular and degenerate
// fenced regions. The layout pass reports exactly `rectatlas layout`'s region counts, and the
// regular ones are visibly green in the PNG; the MCG layout has no fenced region and no green.
TEST_F(RenderCli, LayoutPassShadesTheFencedRegionsOfTheLayout) {
  const std::string input = std::string(RA_SOURCE_DIR) + "/scenes/spot_control_mesh.obj";
  const std::string report = dir + "/spot_layout.json";
  std::ostringstream command;
  command << "'" << RA_CLI << "' layout '" << input << "' --report '" << report << "'";
  ASSERT_EQ(std::system(command.str().c_str()), 0) << command.str();
  std::ifstream in(report);
  const nlohmann::json layout = nlohmann::json::parse(in);
  const nlohmann::json& regions = layout["fenced_regions"];
  std::printf("rectatlas layout: %s\n", regions.dump().c_str());

  const std::string out = dir + "/spot_regions.png";
  const CliResult r = runRender("'" + input + "' --pass layout --layout gmcg --size 384x384 -v -o '" + out + "'");
  ASSERT_EQ(r.exitCode, 0) << r.stderrText;
  std::printf("%s", r.stderrText.c_str());
  const std::string key = "fenced regions:";
  EXPECT_EQ(figure(r.stderrText, key, "regular"), regions["regular"].get<uint64_t>());
  EXPECT_EQ(figure(r.stderrText, key, "irregular_valence_lt4") + figure(r.stderrText, key, "irregular_valence_gt4"),
            regions["irregular"].get<uint64_t>());
  EXPECT_EQ(figure(r.stderrText, key, "degenerate"), regions["degenerate"].get<uint64_t>());
  ASSERT_GT(regions["regular"].get<int>(), 0);
  const uint64_t regularPixels = figure(r.stderrText, "pixels:", "regular");
  EXPECT_GT(regularPixels, 1000u);
  EXPECT_GT(figure(r.stderrText, "pixels:", "degenerate"), 0u);
  EXPECT_GT(figure(r.stderrText, "pixels:", "cut"), 0u);
  const uint64_t green = greenPixels(readImageFile(out));
  std::printf("green pixels %llu of %llu regular-region pixels (fences are drawn darker)\n", (unsigned long long)green,
              (unsigned long long)regularPixels);
  EXPECT_GE(green, regularPixels * 7 / 10);
  EXPECT_LE(green, regularPixels);

  // MCG: no fenced region, nothing shaded.
  const std::string mcg = dir + "/spot_mcg.png";
  const CliResult m = runRender("'" + input + "' --pass layout --layout mcg --size 384x384 -v -o '" + mcg + "'");
  ASSERT_EQ(m.exitCode, 0) << m.stderrText;
  EXPECT_EQ(figure(m.stderrText, key, "regular"), 0u);
  EXPECT_EQ(figure(m.stderrText, "pixels:", "regular"), 0u);
  EXPECT_EQ(greenPixels(readImageFile(mcg)), 0u);
}

}  // namespace
}  // namespace rectatlas::render::test
