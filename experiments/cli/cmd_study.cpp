/// `swarmform study NAME`: runs one study (experiments/study.hpp, one file per study in
/// experiments/studies/) as a campaign into --out, with its table (study.{md,csv,tex}) and the
/// page; `swarmform study --list` lists the studies.
#include <iostream>
#include <memory>
#include <string>

#include "command.hpp"
#include "swarmform/experiments/campaign_command.hpp"
#include "swarmform/experiments/study.hpp"

namespace {
using namespace swarmform::experiments;

const swarmform::cli::CommandRegistration registration{
    "study", [](CLI::App& app) {
      auto* cmd = app.add_subcommand(
          "study",
          "run a study (its variants, policies, probes and table) as a campaign: "
          "`study --list` names them; the folder gets study.{md,csv,tex} and the page");
      auto o = std::make_shared<CampaignCommandOptions>();
      auto name = std::make_shared<std::string>();
      auto runs = std::make_shared<std::string>();
      auto list = std::make_shared<bool>(false);
      cmd->add_option("NAME", *name, "the study (see --list)");
      cmd->add_flag("--list", *list, "list the studies, one line each: name and what it measures");
      cmd->add_option("--runs", *runs,
                      "runs per variant, 1 to 100000 (spread over the base's strata, or its "
                      "first R runs; default: the study's)");
      cmd->add_flag("--quick", o->campaign.quick, "the base scenarios' --quick runs (seconds)");
      cmd->add_option("--out", o->campaign.out, "output folder (default: results/study-NAME)");
      cmd->add_option("--jobs", o->campaign.jobs, "worker threads, 1 to 1024 (default: all cores)")
          ->check(check_jobs_text);
      cmd->add_option("--seed", o->campaign.seed, "campaign seed, integer in [0, 2^64 - 1]")
          ->capture_default_str()
          ->check(check_seed_text);
      cmd->add_flag("--resume", o->campaign.resume,
                    "continue the study in --out (its recorded runs are not run again)");
      cmd->add_flag("--overwrite", o->campaign.overwrite, "discard records already in --out");
      cmd->add_option("--shard", o->shard_text,
                      "run only shard K of N (K/N); combine the shards with `merge`");
      cmd->add_option("--rules", o->rules, "rules profile of every scenario: text or engine")
          ->check([](const std::string& s) {
            return s == "text" || s == "engine" ? std::string()
                                                : std::string("--rules must be text or engine");
          });
      cmd->add_option("--run", o->campaign.only_run,
                      "run only run index I of every variant (replays those records exactly)")
          ->check(CLI::NonNegativeNumber);
      cmd->add_flag("--quiet", o->campaign.quiet, "no progress on stderr");
      cmd->add_flag("--yes", o->yes, "start without asking when the study is costly");
      cmd->add_flag(
          "--no-figures", [o](std::int64_t) { o->figures = false; },
          "do not write the SVG figures");
      cmd->add_flag(
          "--no-page", [o](std::int64_t) { o->page = false; }, "do not write OUT/index.html");
      cmd->callback([cmd, o, name, runs, list] {
        if (*list) {
          if (!name->empty()) throw swarmform::cli::UsageError("study: --list takes no NAME");
          std::size_t width = 0;
          for (const Study& s : studies()) width = std::max(width, s.name.size());
          std::string text;
          for (const Study& s : studies())
            text += s.name + std::string(width + 2 - s.name.size(), ' ') + s.what + "\n";
          swarmform::cli::write_stdout(text);
          return;
        }
        if (name->empty())
          throw swarmform::cli::UsageError(
              "study: NAME is required (`swarmform study --list` names the studies)");
        StudyOptions so;
        try {
          const Study& study = find_study(*name);
          if (!runs->empty()) {
            std::size_t used = 0;
            long v = 0;
            try {
              v = std::stol(*runs, &used);
            } catch (const std::logic_error&) {
              used = 0;
            }
            if (used != runs->size() || v < 1 || v > 100000)
              throw StudyError("--runs '" + *runs + "': must be an integer in [1, 100000]");
            if (o->campaign.quick) throw StudyError("--runs and --quick exclude each other");
            so.runs = v;
          }
          so.quick = o->campaign.quick;
          so.seed = o->campaign.seed;
          if (cmd->count("--out") == 0) o->campaign.out = "results/study-" + study.name;
          o->campaign.command_line = swarmform::cli::invocation();
          const int status = run_study(study, so, *o, std::cout);
          if (status != 0) throw swarmform::cli::UsageError("study stopped early");
        } catch (const StudyError& e) {
          throw swarmform::cli::UsageError(std::string("study: ") + e.what());
        }
      });
    }};
}  // namespace
