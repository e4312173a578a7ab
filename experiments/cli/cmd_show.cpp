/// `swarmform show NAME`: prints a built-in scenario as a file to copy and edit.
#include <iostream>

#include "command.hpp"
#include "swarmform/experiments/builtin.hpp"

namespace {
using namespace swarmform::experiments;

const swarmform::cli::CommandRegistration registration{
    "show", [](CLI::App& app) {
      auto* cmd = app.add_subcommand("show", "print a built-in scenario (TOML) to copy and edit");
      auto name = std::make_shared<std::string>();
      cmd->add_option("NAME", *name, "built-in scenario name (see `swarmform list`)")->required();
      cmd->callback([name] {
        const BuiltinScenario* b = find_builtin(*name);
        if (!b) (void)load_builtin(*name);  // throws the message listing the names
        std::cout << b->text;
      });
    }};
}  // namespace
