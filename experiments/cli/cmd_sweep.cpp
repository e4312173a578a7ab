/// `swarmform sweep SCENARIO --set KEY=VALUES [--set ...]`: a grid of scenario variants run as
/// one campaign, with its own report (sweep.{md,csv,tex} and figures; experiments/sweep.hpp,
/// experiments/README.md "Sweeps").
#include <cmath>
#include <iostream>
#include <memory>
#include <string>

#include "command.hpp"
#include "swarmform/experiments/builtin.hpp"
#include "swarmform/experiments/campaign_command.hpp"
#include "swarmform/experiments/sweep.hpp"

namespace {
using namespace swarmform::experiments;

const swarmform::cli::CommandRegistration registration{
    "sweep", [](CLI::App& app) {
      auto* cmd = app.add_subcommand(
          "sweep",
          "run a scenario over a grid of parameter values (--set n=100:1000:100 --set ...); "
          "the grid points are paired: run I starts from the same draw at every point");
      auto opts = std::make_shared<CampaignCommandOptions>();
      auto scenario = std::make_shared<std::string>("random-nc10");
      auto sets = std::make_shared<std::vector<std::string>>();
      auto so = std::make_shared<SweepOptions>();
      cmd->add_option("SCENARIO", *scenario, "scenario file or built-in name")
          ->capture_default_str();
      cmd->add_option("--set", *sets,
                      "KEY=LO:HI:STEP, KEY=LO:HI:xF (geometric), KEY=a,b,c or KEY=V; repeat for "
                      "a full grid (default: the scenario's [sweep] set). KEY is n (robot count) "
                      "or a dotted scenario key "
                      "(formation.columns, simulation.time_limit_s, local.delay_full_s, ...)")
          ->expected(1)
          ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
      // Checked in the callback (not by CLI11) so the message is "swarmform: error: ..." like
      // every other bad argument of a sweep.
      auto runs_text = std::make_shared<std::string>(), max_text = std::make_shared<std::string>();
      cmd->add_option("--runs", *runs_text,
                      "runs per grid point, whatever the scenario's robot-count strata (their "
                      "runs are scaled to R; default: the scenario's run count)");
      cmd->add_option("--max-points", *max_text,
                      "refuse a grid of more points than this (default 1000: a typo such as "
                      "n=1:10000 would start 10,000 variants)");
      add_campaign_options(*cmd, *opts);
      cmd->callback([opts, scenario, sets, so, runs_text, max_text] {
        // Everything is parsed and every variant validated before the output folder is touched.
        std::vector<Scenario> variants;
        try {
          auto positive = [](const std::string& text, const char* name) {
            long v = 0;
            std::size_t used = 0;
            try {
              v = std::stol(text, &used);
            } catch (const std::logic_error&) {
              used = 0;
            }
            if (used != text.size() || v < 1 || v > 10000000)
              throw SweepError(std::string(name) + " '" + text +
                               "': must be an integer in [1, 10000000]");
            return v;
          };
          if (!runs_text->empty()) so->runs = static_cast<int>(positive(*runs_text, "--runs"));
          if (!max_text->empty()) so->max_points = positive(*max_text, "--max-points");
          const Scenario base = resolve_scenario(*scenario);
          std::vector<SweepAxis> axes;
          const std::vector<std::string>& given = sets->empty() ? base.sweep_set : *sets;
          if (given.empty())
            throw SweepError("--set is required (scenario '" + base.name +
                             "' has no [sweep] set): e.g. --set n=10:60:10");
          for (const std::string& s : given) axes.push_back(parse_sweep_axis(s));
          // A slip such as n=50:400 (the step left out) is 351 points: estimate the work from
          // the grid's corners (each axis's first, middle and last value) before building it.
          so->progress = !opts->campaign.quiet;
          so->on_grid = [&base, opts](std::span<const SweepAxis> grid, long points, int runs) {
            if (opts->yes || points * static_cast<double>(runs) <= kConfirmRuns) return;
            std::vector<SweepAxis> corners(grid.begin(), grid.end());
            double sampled = 1;
            for (SweepAxis& a : corners) {
              const std::vector<double> v = a.values;
              a.values = {v.front()};
              if (v.size() > 2) a.values.push_back(v[v.size() / 2]);
              if (v.size() > 1) a.values.push_back(v.back());
              sampled *= static_cast<double>(a.values.size());
            }
            SweepOptions small;
            small.runs = runs;
            const std::vector<Scenario> sample = sweep_variants(base, corners, small);
            WorkEstimate w = estimate_work(sample, *opts);
            const double scale = static_cast<double>(points) / sampled;
            w.runs = static_cast<long>(std::llround(static_cast<double>(w.runs) * scale));
            w.seconds *= scale;
            confirm_work(w, false,
                         "sweep (" + std::to_string(points) + " points x " + std::to_string(runs) +
                             " runs)");
            opts->yes = true;  // asked once: run_campaign_command() does not ask again
          };
          variants = sweep_variants(base, axes, *so);
        } catch (const SweepError& e) {
          throw swarmform::cli::UsageError(e.what());
        }
        opts->campaign.command_line = swarmform::cli::invocation();
        const int status = run_campaign_command(variants, *opts, std::cout);
        if (status != 0) throw swarmform::cli::UsageError("campaign stopped early");
      });
    }};
}  // namespace
