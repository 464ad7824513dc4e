// A scratch path for one test under the system temp folder, unique to this process, so that
// tests run at once (ctest -j, or two worktrees of the repository) never share a folder.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>

namespace rectatlas::test {

// temp/NAME_PID; nothing is created or removed (each test does that as it needs).
inline std::filesystem::path scratchPath(const std::string& name) {
  return std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
}

}  // namespace rectatlas::test
