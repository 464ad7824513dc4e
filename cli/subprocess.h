// Running one `rectatlas` command as a child process of this executable (used by `bake-all`):
// each stage runs in its own process so that a crash, an abort or an out-of-memory in one model
// of a batch never takes the others down, and each stage's output goes to its own log file.
#pragma once

#include <string>
#include <vector>

namespace rectatlas::cli {

struct ChildRun {
  int exitCode = -1;    // the child's exit code; 128 + signal when a signal ended it
  bool spawned = false; // false: the process could not be started (exitCode -1)
  double seconds = 0;
};

// The path of the running executable (/proc/self/exe), to run its own commands.
std::string selfExecutable();

// Runs `program args...` with stdout and stderr appended to logPath (created, truncated first)
// and waits for it. Never throws for a failing child: the result says what happened.
ChildRun runChild(const std::string& program, const std::vector<std::string>& args,
                  const std::string& logPath);

}  // namespace rectatlas::cli
