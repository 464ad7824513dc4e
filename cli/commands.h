// The command table of the `rectatlas` executable: each command registers its CLI11 subcommand
// (with its own help text) and returns the function that runs it after parsing.
#pragma once

#include <functional>

#include <CLI/CLI.hpp>

namespace rectatlas::cli {

// Exit codes shared by every command.
inline constexpr int kExitOk = 0;
inline constexpr int kExitBadInput = 1;      // unreadable or invalid input, bad options
inline constexpr int kExitCheckFailed = 2;   // a verification found a defect

// A registered command: its subcommand (parsed() tells whether it was chosen) and what runs it.
struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

Command addStatsCommand(CLI::App& app);
Command addLayoutCommand(CLI::App& app);
Command addBakeCommand(CLI::App& app);
Command addExportCommand(CLI::App& app);
Command addRenderCommand(CLI::App& app);
Command addAtlasCommand(CLI::App& app);
Command addVerifyCommand(CLI::App& app);
Command addBakeAllCommand(CLI::App& app);

}  // namespace rectatlas::cli
