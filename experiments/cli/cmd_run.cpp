/// `swarmform run FILE`: runs one scenario (file, or built-in name) as a campaign.
#include <iostream>

#include "command.hpp"
#include "swarmform/experiments/builtin.hpp"
#include "swarmform/experiments/campaign_command.hpp"

namespace {
using namespace swarmform::experiments;

const swarmform::cli::CommandRegistration registration{
    "run", [](CLI::App& app) {
      auto* cmd = app.add_subcommand("run", "run one scenario file (or built-in scenario name)");
      auto opts = std::make_shared<CampaignCommandOptions>();
      auto files = std::make_shared<std::vector<std::string>>();
      cmd->add_option("FILE", *files,
                      "scenario file(s) (.toml) or built-in names (see `swarmform list`)")
          ->required();
      add_campaign_options(*cmd, *opts);
      cmd->callback([opts, files] {
        std::vector<Scenario> scenarios;
        for (const std::string& f : *files)
          for (Scenario& s : resolve_scenarios(f)) scenarios.push_back(std::move(s));
        opts->campaign.command_line = swarmform::cli::invocation();
        const int status = run_campaign_command(scenarios, *opts, std::cout);
        if (status != 0) throw swarmform::cli::UsageError("campaign stopped early");
      });
    }};
}  // namespace
