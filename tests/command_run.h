// Running the `rectatlas` executable (or node, chromium) from a test: the exit code and the
// combined stdout + stderr of a shell command.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <string>

namespace rectatlas::test {

struct CommandRun {
  int exitCode = -1;  // -1 when the command did not exit normally
  std::string out;    // stdout and stderr
};

inline CommandRun run(const std::string& command) {
  CommandRun r;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  char buf[4096];
  size_t n;
  while (pipe && (n = fread(buf, 1, sizeof buf, pipe)) > 0) r.out.append(buf, n);
  const int rc = pipe ? pclose(pipe) : -1;
  r.exitCode = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  return r;
}

// A path in single quotes for the shell (paths here never contain a quote).
inline std::string shellQuoted(const std::filesystem::path& p) {
  std::string q(1, '\'');  // built in steps: g++ 12 warns (-Wrestrict) on "'" + std::string
  q += p.string();
  q += '\'';
  return q;
}

}  // namespace rectatlas::test
