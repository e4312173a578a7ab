/// swarmform command-line entry point: collects the registered sub-commands (command.hpp)
/// and turns every error into one clear message and a non-zero exit status.
#include <cstdio>
#include <exception>
#include <map>

#include "command.hpp"

namespace swarmform::cli {
namespace {
std::map<std::string, CommandSetup>& registry() {
  static std::map<std::string, CommandSetup> commands;  // ordered: stable --help listing
  return commands;
}
}  // namespace

CommandRegistration::CommandRegistration(std::string name, CommandSetup setup) {
  registry().emplace(std::move(name), std::move(setup));
}
}  // namespace swarmform::cli

int main(int argc, char** argv) {
  CLI::App app{"swarmform: swarm column-formation simulator (local method vs optimal baseline)"};
  app.require_subcommand(1);
  for (auto& [name, setup] : swarmform::cli::registry()) setup(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "swarmform: error: %s\n", e.what());
    return 2;
  }
  return 0;
}
