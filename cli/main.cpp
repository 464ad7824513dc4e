// rectatlas: texture atlases of axis-aligned rectangles for quad-dominant meshes.
// Usage: rectatlas COMMAND [OPTIONS]; `rectatlas help COMMAND` explains one command.
#include <cstdio>
#include <exception>
#include <vector>
#include <string>

#include "cli/commands.h"
#include "rectatlas/core/errors.h"

int main(int argc, char** argv) {
  using namespace rectatlas;
  CLI::App app{
      "rectatlas: gives a quad-dominant mesh a texture atlas of a few large axis-aligned\n"
      "rectangles (Generalized Motorcycle Graphs, Schertler et al., ACM TOG 2018).\n"
      "Exit codes: 0 success, 1 bad input or options, 2 a verification failed.",
      "rectatlas"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "rectatlas 0.1.0");

  const std::vector<cli::Command> commands = {
      cli::addStatsCommand(app),
      cli::addLayoutCommand(app),
      cli::addAtlasCommand(app),
      cli::addBakeCommand(app),
      cli::addExportCommand(app),
      cli::addRenderCommand(app),
      cli::addVerifyCommand(app),
      cli::addBakeAllCommand(app),
  };

  std::string helpTopic;
  CLI::App* help = app.add_subcommand("help", "Explain a command and its options: help COMMAND");
  help->add_option("command", helpTopic, "the command to explain");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::printf("%s", app.help().c_str());
    return cli::kExitOk;
  } catch (const CLI::CallForAllHelp&) {
    std::printf("%s", app.help("", CLI::AppFormatMode::All).c_str());
    return cli::kExitOk;
  } catch (const CLI::Success&) {
    std::printf("rectatlas 0.1.0\n");
    return cli::kExitOk;
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "rectatlas: %s\nRun 'rectatlas --help' for the commands.\n", e.what());
    return cli::kExitBadInput;
  }

  if (help->parsed()) {
    if (helpTopic.empty()) {
      std::printf("%s", app.help().c_str());
      return cli::kExitOk;
    }
    for (CLI::App* sub : app.get_subcommands({}))
      if (sub->get_name() == helpTopic) {
        std::printf("%s", sub->help("rectatlas").c_str());
        return cli::kExitOk;
      }
    std::fprintf(stderr, "rectatlas: no command '%s'. Run 'rectatlas --help'.\n",
                 helpTopic.c_str());
    return cli::kExitBadInput;
  }

  for (const cli::Command& command : commands) {
    if (!command.app->parsed()) continue;
    try {
      return command.run();
    } catch (const core::InvalidInput& e) {
      std::fprintf(stderr, "rectatlas: %s\n", e.what());
    } catch (const core::IoError& e) {
      std::fprintf(stderr, "rectatlas: %s\n", e.what());
    } catch (const core::SolverError& e) {
      std::fprintf(stderr, "rectatlas: solver failed: %s\n", e.what());
    } catch (const std::bad_alloc&) {
      std::fprintf(stderr, "rectatlas: out of memory\n");
    }
    return cli::kExitBadInput;
  }
  return cli::kExitBadInput;
}
