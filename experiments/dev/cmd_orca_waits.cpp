/// `swarmform-dev orca-waits SCENARIO`: the campaign's records of the chosen runs of one
/// scenario (the same records `swarmform run SCENARIO --seed S` writes: local and paired
/// optimal time, ratio) with how long their robots stood in an empty ORCA set
/// (experiments/orca_waits.hpp: the engine's zero-velocity waits read off the drive, and the
/// empty sets recomputed from the state), one CSV row per run on stdout. A diagnostic for
/// tracing Table 3.2's offset run by run (docs/notes/2026-12-25-fidelity-2-table-3-2-trace.md);
/// it observes the runs only, so the records are those of the campaign.
#include <charconv>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <tbb/parallel_for.h>

#include "command.hpp"
#include "swarmform/experiments/builtin.hpp"
#include "swarmform/experiments/campaign.hpp"
#include "swarmform/experiments/campaign_command.hpp"
#include "swarmform/experiments/orca_waits.hpp"

namespace swarmform::cli {
namespace {

struct OrcaWaitsOptions {
  std::string scenario;
  std::uint64_t seed = experiments::kDefaultCampaignSeed;
  std::string rules;        ///< "" (the file's), "text" or "engine"
  std::string robots = "";  ///< "MIN:MAX": only runs with MIN <= n <= MAX; "": every run
  int jobs = 1;
};

/// The shortest text that reads back as the same double, as runs.csv and runs.jsonl write
/// numbers (records_io.cpp), so a row compares with the record as text; "nan" when undefined.
std::string number(double x) {
  if (!std::isfinite(x)) return "nan";
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, res.ptr);
}

void run_orca_waits(const OrcaWaitsOptions& o) {
  int lo = 1, hi = 1 << 30;
  if (!o.robots.empty()) {
    char tail = 0;
    if (std::sscanf(o.robots.c_str(), "%d:%d%c", &lo, &hi, &tail) != 2 || lo < 1 || hi < lo ||
        hi > 10000000)
      throw UsageError("--robots = '" + o.robots +
                       "' is not MIN:MAX with 1 <= MIN <= MAX <= 10000000");
  }
  if (o.jobs < 1 || o.jobs > experiments::kMaxJobs)
    throw UsageError("--jobs = " + std::to_string(o.jobs) + " is out of range: allowed [1, " +
                     std::to_string(experiments::kMaxJobs) + "]");
  const std::vector<experiments::Scenario> one{experiments::resolve_scenario(o.scenario)};
  const experiments::Scenario sc = experiments::apply_rules_option(one, o.rules).front();
  std::vector<long> runs;
  for (long run = 0; run < sc.runs; ++run) {
    const int n = sc.robot_count(run, experiments::run_seed(sc, run, o.seed));
    if (n >= lo && n <= hi) runs.push_back(run);
  }
  const std::vector<experiments::ProbeFactory> probes{experiments::orca_waits_probe()};
  std::vector<reports::RunRecord> records(runs.size());
  experiments::run_on_workers(o.jobs, [&] {
    tbb::parallel_for(std::size_t{0}, runs.size(), [&](std::size_t i) {
      experiments::Task task;
      task.run = runs[i];
      records[i] = experiments::execute_task(sc, task, o.seed, std::nan(""),
                                             experiments::TaskOptions{.probes = probes});
    });
  });
  std::string out =
      "scenario,rules,campaign_seed,run,n,label,convergence_time_s,optimal_time_s,ratio";
  for (const char* key : experiments::kOrcaWaitKeys) {
    out += ',';
    out += key;
  }
  out += "\n";
  const std::string rules = sc.rules.describe();
  for (const reports::RunRecord& r : records) {
    // Field by field: GCC 12's -Wrestrict misfires on long chains of string + string.
    for (const std::string& field :
         {r.scenario, "\"" + rules + "\"", std::to_string(o.seed), std::to_string(r.run),
          std::to_string(r.n), r.label, number(r.convergence_time_s), number(r.optimal_time_s),
          number(r.ratio)}) {
      out += field;
      out += ',';
    }
    out.pop_back();
    // This scenario's own events come first in the probes; ours are the last keys.
    const std::size_t ours = std::size(experiments::kOrcaWaitKeys);
    for (std::size_t k = r.probes.size() - ours; k < r.probes.size(); ++k) {
      out += ',';
      out += number(r.probes[k].second);
    }
    out += "\n";
  }
  write_stdout(out);
}

const CommandRegistration registration{
    "orca-waits", [](CLI::App& app) {
      auto opts = std::make_shared<OrcaWaitsOptions>();
      CLI::App* sub = app.add_subcommand(
          "orca-waits",
          "the records of a scenario's runs with their robot-seconds of ORCA waits and empty "
          "ORCA sets, one CSV row per run (a diagnostic; the records are the campaign's)");
      sub->add_option("scenario", opts->scenario, "scenario file or built-in name")->required();
      sub->add_option("--seed", opts->seed, "campaign seed, integer in [0, 2^64 - 1]")
          ->capture_default_str()
          ->check(experiments::check_seed_text);
      sub->add_option("--rules", opts->rules,
                      "rules profile: text or engine (default: the file's; its single [rules] "
                      "keys still apply)");
      sub->add_option("--robots", opts->robots,
                      "MIN:MAX: only the runs with MIN to MAX robots (default: every run)");
      sub->add_option("--jobs", opts->jobs, "worker threads, 1 to 1024")
          ->capture_default_str()
          ->check(experiments::check_jobs_text);
      sub->callback([opts] { run_orca_waits(*opts); });
    }};

}  // namespace
}  // namespace swarmform::cli
