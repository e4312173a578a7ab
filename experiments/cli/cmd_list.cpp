/// `swarmform list`: the built-in scenarios.
#include <cstdio>

#include "command.hpp"
#include "swarmform/experiments/builtin.hpp"

namespace {
using namespace swarmform::experiments;

const swarmform::cli::CommandRegistration registration{
    "list", [](CLI::App& app) {
      auto* cmd = app.add_subcommand("list", "list the built-in scenarios");
      cmd->callback([] {
        std::printf("%-18s %-6s %5s %-10s %s\n", "NAME", "TABLE", "RUNS", "REPRODUCE",
                    "DESCRIPTION");
        for (const BuiltinScenario& b : builtin_scenarios()) {
          const Scenario sc = load_builtin(b.name);
          const char* table = sc.report.table == ReportTable::Table31   ? "3.1"
                              : sc.report.table == ReportTable::Table32 ? "3.2"
                                                                        : "-";
          std::printf("%-18s %-6s %5d %-10s %s\n", sc.name.c_str(), table, sc.runs,
                      sc.in_reproduce ? "yes" : "no", sc.description.c_str());
        }
        for (const BuiltinGroup& g : builtin_groups())
          std::printf("%-18.*s %-6s %5s %-10s %.*s\n", static_cast<int>(g.name.size()),
                      g.name.data(), "-", "", "no", static_cast<int>(g.description.size()),
                      g.description.data());
        std::printf(
            "\n`swarmform show NAME > my.toml` prints one as a file to copy and edit; "
            "`swarmform run my.toml` runs it.\n");
      });
    }};
}  // namespace
