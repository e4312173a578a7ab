/// `swarmform merge DIR...`: combines shard output folders (--shard K/N) into one folder with
/// the same records, tables and figures as a single-process run.
#include <iostream>

#include "command.hpp"
#include "swarmform/experiments/builtin.hpp"
#include "swarmform/experiments/campaign_command.hpp"
#include "swarmform/experiments/study.hpp"

namespace {
using namespace swarmform::experiments;

const swarmform::cli::CommandRegistration registration{
    "merge", [](CLI::App& app) {
      auto* cmd = app.add_subcommand(
          "merge", "combine shard output folders into one (records, tables, figures)");
      auto opts = std::make_shared<CampaignCommandOptions>();
      auto dirs = std::make_shared<std::vector<std::string>>();
      auto files = std::make_shared<std::vector<std::string>>();
      cmd->add_option("DIR", *dirs, "shard output folders (each with runs.jsonl)")->required();
      cmd->add_option("--scenario", *files,
                      "scenario files of non-built-in scenarios in the records");
      cmd->add_option("--out", opts->campaign.out, "output folder")->capture_default_str();
      cmd->add_option("--seed", opts->campaign.seed,
                      "campaign seed of the shards (default: the one in their manifests)")
          ->capture_default_str()
          ->check(check_seed_text);
      cmd->add_option("--jobs", opts->campaign.jobs, "threads for the snapshot figures")
          ->check(check_jobs_text);
      cmd->add_flag("--overwrite", opts->campaign.overwrite,
                    "replace the records and reports already in --out");
      cmd->add_flag("--allow-partial", opts->allow_partial,
                    "merge a set with missing or unfinished shards (captions say partial)");
      cmd->add_flag("--quiet", opts->campaign.quiet, "no messages on stderr");
      cmd->add_option("--rules", opts->rules,
                      "rules profile the shards ran with (text or engine; default: the files')")
          ->check(CLI::IsMember({"text", "engine"}));
      cmd->add_flag(
          "--no-figures", [opts](std::int64_t) { opts->figures = false; },
          "do not write the SVG figures");
      cmd->callback([cmd, opts, dirs, files] {
        opts->seed_given = cmd->count("--seed") > 0;
        opts->campaign.command_line = swarmform::cli::invocation();
        opts->extra_reports = study_extra_reports;  // a study's shards: its table too
        std::vector<Scenario> scenarios;
        for (const BuiltinScenario& b : builtin_scenarios())
          scenarios.push_back(load_builtin(b.name));
        for (const std::string& f : *files) scenarios.push_back(load_scenario_file(f));
        std::vector<std::filesystem::path> paths(dirs->begin(), dirs->end());
        merge_shards(paths, scenarios, *opts, std::cout);
      });
    }};
}  // namespace
