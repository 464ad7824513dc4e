// The command line on bad mesh files: exit code 1 and exactly one line on stderr that names the
// file and the problem (the CLI prints the reader's message as it is).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <string>

#include "io_test_util.h"

namespace rectatlas::core {
namespace {

struct CliResult {
  int exitCode = -1;
  std::string stderrText;
};

// Runs `rectatlas stats PATH`, keeping stderr only.
CliResult runStats(const std::string& path) {
  std::string command = std::string("'") + RA_CLI + "' stats '" + path + "' 2>&1 >/dev/null";
  CliResult result;
  std::FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return result;
  char chunk[4096];
  while (size_t n = std::fread(chunk, 1, sizeof chunk, pipe)) result.stderrText.append(chunk, n);
  int status = pclose(pipe);
  if (WIFEXITED(status)) result.exitCode = WEXITSTATUS(status);
  return result;
}

void expectOneLineFailure(const std::string& path, const std::string& phrase) {
  SCOPED_TRACE(path);
  CliResult r = runStats(path);
  EXPECT_EQ(r.exitCode, 1);
  ASSERT_FALSE(r.stderrText.empty());
  EXPECT_EQ(r.stderrText.back(), '\n');
  EXPECT_EQ(r.stderrText.find('\n'), r.stderrText.size() - 1) << "more than one line: " << r.stderrText;
  EXPECT_NE(r.stderrText.find(path), std::string::npos) << r.stderrText;
  EXPECT_NE(r.stderrText.find(phrase), std::string::npos) << r.stderrText;
}

TEST(IoCli, BadFilesExitWithOneLine) {
  std::string dir = testing::tempDir("cli");
  testing::writeBytes(dir + "/range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n");
  expectOneLineFailure(dir + "/range.obj", ":4: vertex index 4 out of range");
  testing::writeBytes(dir + "/nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n");
  expectOneLineFailure(dir + "/nan.obj", ":2: non-finite");
  std::string garbage = "v 0 0 0\n";
  garbage += '\0';
  testing::writeBytes(dir + "/nul.obj", garbage);
  expectOneLineFailure(dir + "/nul.obj", ":2: unexpected byte 0x00");
  testing::writeBytes(dir + "/empty.ply", "");
  expectOneLineFailure(dir + "/empty.ply", "empty file");
  testing::writeBytes(dir + "/lie.ply",
                      "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000\n"
                      "property float x\nproperty float y\nproperty float z\nelement face 1\n"
                      "property list uchar int vertex_indices\nend_header\n0123456789");
  expectOneLineFailure(dir + "/lie.ply", ":3: element 'vertex' announces 1000000000000");
  testing::writeBytes(dir + "/mesh.stl", "solid\n");
  expectOneLineFailure(dir + "/mesh.stl", "unknown mesh format '.stl'");
  expectOneLineFailure(dir + "/missing.obj", "cannot open: No such file or directory");
  testing::writeBytes(dir + "/one.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 2\n");
  expectOneLineFailure(dir + "/one.obj", ":4: face has 1 vertex; a face needs at least 3");
  testing::writeBytes(dir + "/inf.obj", "v 0 0 0\nv inf 0 0\nv 0 1 0\nf 1 2 3\n");
  expectOneLineFailure(dir + "/inf.obj", ":2: non-finite x coordinate 'inf'");
  testing::writeBytes(dir + "/cut.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nv 0.5 0.");
  expectOneLineFailure(dir + "/cut.obj", ":5: missing z coordinate");
  std::string ply =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
      "property float y\nproperty float z\nelement face 2\n"
      "property list uchar int vertex_indices\nend_header\n";
  ply.append(9 * 4, '\0');                         // three vertices
  ply += std::string("\x03", 1) + std::string(12, '\0');  // face 0: 0 0 0
  ply += std::string("\x03", 1) + std::string(8, '\0');   // face 1 cut after two indices
  testing::writeBytes(dir + "/cut.ply", ply);
  expectOneLineFailure(dir + "/cut.ply", "truncated: face 1 of 2 ends past the end of the file");
  std::string big = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf";
  for (int k = 0; k < 1000000; ++k) big += k % 3 == 0 ? " 1" : k % 3 == 1 ? " 2" : " 3";
  testing::writeBytes(dir + "/big.obj", big + "\n");
  expectOneLineFailure(dir + "/big.obj", ":4: face has more than 65536 corners");
}

TEST(IoCli, GoodFileExitsZero) {
  std::string dir = testing::tempDir("cli_good");
  testing::writeBytes(dir + "/quad.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n");
  EXPECT_EQ(runStats(dir + "/quad.obj").exitCode, 0);
}

}  // namespace
}  // namespace rectatlas::core
