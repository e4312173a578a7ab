/// `swarmform sweep SCENARIO --set KEY=LO:HI:STEP`: one parameter varied over a range, one
/// scenario variant per value (named NAME-KEY-VALUE), run as one campaign.
#include <cmath>
#include <iostream>

#include "command.hpp"
#include "swarmform/experiments/builtin.hpp"
#include "swarmform/experiments/driver.hpp"

namespace {
using namespace swarmform::experiments;

struct Range {
  std::string key;
  double lo = 0, hi = 0, step = 1;
};

Range parse_set(const std::string& text) {
  const auto eq = text.find('=');
  const std::string form =
      "expected KEY=LO:HI:STEP (e.g. n=10:200:10 or simulation.time_limit_s=60:120:30)";
  if (eq == std::string::npos || eq == 0)
    throw swarmform::cli::UsageError("--set '" + text + "': " + form);
  Range r;
  r.key = text.substr(0, eq);
  const std::string v = text.substr(eq + 1);
  const auto c1 = v.find(':'), c2 = v.find(':', c1 == std::string::npos ? 0 : c1 + 1);
  try {
    if (c1 == std::string::npos) {
      r.lo = r.hi = std::stod(v);
    } else {
      r.lo = std::stod(v.substr(0, c1));
      r.hi = std::stod(v.substr(c1 + 1, c2 == std::string::npos ? std::string::npos : c2 - c1 - 1));
      if (c2 != std::string::npos) r.step = std::stod(v.substr(c2 + 1));
    }
  } catch (const std::logic_error&) {
    throw swarmform::cli::UsageError("--set '" + text + "': " + form);
  }
  if (!(r.step > 0) || r.hi < r.lo || !std::isfinite(r.lo) || !std::isfinite(r.hi))
    throw swarmform::cli::UsageError("--set '" + text + "': need LO <= HI and STEP > 0; " + form);
  if ((r.hi - r.lo) / r.step > 10000)
    throw swarmform::cli::UsageError("--set '" + text + "': more than 10000 values");
  return r;
}

const swarmform::cli::CommandRegistration registration{
    "sweep", [](CLI::App& app) {
      auto* cmd = app.add_subcommand(
          "sweep", "vary one scenario parameter over a range (--set n=10:200:10)");
      auto opts = std::make_shared<DriverOptions>();
      auto scenario = std::make_shared<std::string>("random-nc10");
      auto set = std::make_shared<std::string>();
      auto runs = std::make_shared<int>(0);
      cmd->add_option("SCENARIO", *scenario, "scenario file or built-in name")
          ->capture_default_str();
      cmd->add_option("--set", *set,
                      "KEY=LO:HI:STEP; KEY is n (robot count) or a dotted scenario key "
                      "(formation.columns, simulation.time_limit_s, local.delay_full_s, ...)")
          ->required();
      cmd->add_option("--runs", *runs, "runs per value (default: the scenario's runs.count)");
      add_campaign_options(*cmd, *opts);
      cmd->callback([opts, scenario, set, runs] {
        const Scenario base = resolve_scenario(*scenario);
        const Range r = parse_set(*set);
        std::vector<Scenario> variants;
        const long count = static_cast<long>(std::floor((r.hi - r.lo) / r.step + 1e-9)) + 1;
        for (long k = 0; k < count; ++k) {
          const double v = r.lo + static_cast<double>(k) * r.step;
          std::string text = with_override(base.text, base.source, r.key, v);
          if (*runs > 0) text = with_override(text, base.source, "runs.count", *runs);
          Scenario sc = parse_scenario(text, base.source + " (--set " + r.key + ")");
          if (*runs > 0) {
            // keep the variant's name free of the runs override
            sc.name = sc.name.substr(0, sc.name.rfind("-count-"));
          }
          sc.in_reproduce = false;
          sc.report =
              ReportSpec{};  // variants are compared in summary.md, not in the thesis tables
          variants.push_back(std::move(sc));
        }
        opts->campaign.command_line = swarmform::cli::invocation();
        const int status = drive(variants, *opts, std::cout);
        if (status != 0) throw swarmform::cli::UsageError("campaign stopped early");
      });
    }};
}  // namespace
