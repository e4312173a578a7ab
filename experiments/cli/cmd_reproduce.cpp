/// `swarmform reproduce`: the thesis's results section (Tables 3.1 and 3.2, figures, records)
/// from the built-in scenarios with `reproduce = true`.
#include <iostream>

#include "command.hpp"
#include "swarmform/experiments/builtin.hpp"
#include "swarmform/experiments/campaign_command.hpp"

namespace {
using namespace swarmform::experiments;

const swarmform::cli::CommandRegistration registration{
    "reproduce", [](CLI::App& app) {
      auto* cmd = app.add_subcommand(
          "reproduce",
          "run the default campaign (5 test levels x 30 runs + the random series + "
          "their optimal baselines) and print Tables 3.1 and 3.2");
      auto opts = std::make_shared<CampaignCommandOptions>();
      add_campaign_options(*cmd, *opts);
      cmd->callback([opts] {
        const std::vector<Scenario> scenarios = reproduce_scenarios();
        opts->campaign.command_line = swarmform::cli::invocation();
        const int status = run_campaign_command(scenarios, *opts, std::cout);
        if (status != 0) throw swarmform::cli::UsageError("campaign stopped early");
      });
    }};
}  // namespace
