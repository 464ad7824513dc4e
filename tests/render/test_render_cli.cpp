// `rectatlas render`: a PNG of the requested size from an OBJ with UVs (checker, a given texture,
// patch colours), one-line exit 1 on bad options and when no Vulkan device exists.
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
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
    dir = (std::filesystem::temp_directory_path() / "rectatlas_render_cli").string();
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

}  // namespace
}  // namespace rectatlas::render::test
