/// swarmform command-line entry point: collects the registered sub-commands (command.hpp)
/// and turns every error into one clear message and a non-zero exit status.
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "command.hpp"

namespace swarmform::cli {
namespace {
std::vector<std::string>& mutable_invocation() {
  static std::vector<std::string> argv;  // written once by main(), before any command runs
  return argv;
}
std::map<std::string, CommandSetup>& registry() {
  static std::map<std::string, CommandSetup> commands;  // ordered: stable --help listing
  return commands;
}
}  // namespace

const std::vector<std::string>& invocation() { return mutable_invocation(); }

CommandRegistration::CommandRegistration(std::string name, CommandSetup setup) {
  registry().emplace(std::move(name), std::move(setup));
}
}  // namespace swarmform::cli

int main(int argc, char** argv) {
  CLI::App app{"swarmform: swarm column-formation simulator (local method vs optimal baseline)"};
  app.require_subcommand(1);
  swarmform::cli::mutable_invocation().assign(argv, argv + argc);
  for (auto& [name, setup] : swarmform::cli::registry()) setup(app);
  try {
    app.parse(argc, argv);
    // Every command's output ends here: a full disk or a closed pipe must not exit 0 (stdio
    // buffers, so printf/std::cout report it only when flushed).
    std::cout.flush();
    if (!std::cout || std::fflush(stdout) != 0 || std::ferror(stdout))
      throw std::runtime_error("standard output: write error (" +
                               std::string(std::strerror(errno)) + ")");
  } catch (const CLI::ParseError& e) {
    // --help prints and exits 0; every bad option is exit status 2 like any bad input
    // (experiments/README.md), not CLI11's own codes (105 for a failed check).
    return app.exit(e) == 0 ? 0 : 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "swarmform: error: %s\n", e.what());
    return 2;
  }
  return 0;
}
