#pragma once
/// \file campaign_command.hpp
/// What the campaign commands (reproduce, run, sweep, merge) share: the options common to
/// them, their CLI binding, and "run the campaign, write the reports, print the tables".
#include <cstdint>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <span>
#include <string>
#include <vector>

#include "swarmform/experiments/campaign.hpp"
#include "swarmform/experiments/campaign_outputs.hpp"
#include "swarmform/experiments/scenario.hpp"

namespace swarmform::experiments {

/// Options shared by the campaign commands.
struct CampaignCommandOptions {
  CampaignOptions
      campaign;  ///< --out, --seed, --jobs, --quick, --resume, --overwrite, --quiet, --shard
  std::string shard_text;   ///< raw --shard K/N (parsed by run_campaign_command())
  bool figures = true;      ///< --no-figures turns the SVG figures off
  bool page = true;         ///< --no-page: no DIR/index.html at the end (`report DIR` writes it)
  bool seed_given = false;  ///< merge: --seed was passed (else the shards' seed is used)
  std::string rules;  ///< --rules text|engine: the rules profile of every scenario ("" = files')
  /// Appended to every table caption (ReportOptions::caption_note); empty: the rules profile
  /// of the campaign's table scenarios (rules_caption()).
  std::string caption_note;
  std::string trace_dir;        ///< --trace DIR ("" = no traces)
  std::string trace_runs_text;  ///< --trace-runs LIST (parsed by run_campaign_command())
  double trace_rate_hz = 10.0;  ///< --trace-rate HZ
  bool trace_gzip = false;      ///< --trace-gzip
  bool yes = false;             ///< --yes: start a costly campaign without asking
  /// merge --allow-partial: merge a set with missing or unfinished shards, every caption saying
  /// "partial: K of N shards" (else such a set is refused)
  bool allow_partial = false;
  /// Reports beyond the campaign's own (a study's table, study.hpp): called by run_campaign_command() and
  /// merge_shards() after the tables and figures and before the page, with the folder's
  /// manifest, its records (canonical order) and the folder; prints to `out`. Not called for
  /// one shard of a sharded campaign. Empty: none.
  std::function<void(const Manifest& manifest, std::span<const reports::RunRecord> records,
                     const std::filesystem::path& dir, std::ostream& out)>
      extra_reports;
};

/// A campaign above this many runs asks first (--yes, or "y" on a terminal).
inline constexpr long kConfirmRuns = 10000;
/// A campaign estimated above this much wall time [s] asks first (one hour).
inline constexpr double kConfirmSeconds = 3600.0;
/// CPU seconds per unit of Task::cost (simulations x robots x (reach + rows) [m]), measured on
/// the development VM (AMD EPYC, release build; docs/notes/2026-12-24-costly-mistakes.md).
/// The estimate is for warning, not scheduling: within a factor of ~2 on the built-ins.
inline constexpr double kSecondsPerCostUnit = 3.0e-5;

/// How much work a command is about to start.
struct WorkEstimate {
  long runs = 0;         ///< runs (tasks) to compute
  double seconds = 0.0;  ///< estimated wall time on `jobs` workers [s]
  int jobs = 1;          ///< workers assumed
};

/// The runs `scenarios` start under `o` (--quick, --run, --shard) and their estimated wall time
/// (sum of Task::cost x kSecondsPerCostUnit / workers). --resume is not subtracted.
WorkEstimate estimate_work(std::span<const Scenario> scenarios, const CampaignCommandOptions& o);

/// "106704 runs, estimated 17.5 h on 2 workers" (s, min or h).
std::string describe_work(const WorkEstimate& w);

/// Asks before costly work: when w.runs > kConfirmRuns or w.seconds > kConfirmSeconds and not
/// `yes`, prompts on a terminal (stdin and stderr both terminals; "y" or "yes" goes on) and
/// otherwise throws std::invalid_argument with the count, the estimate and "pass --yes".
/// `what` names the command ("sweep").
void confirm_work(const WorkEstimate& w, bool yes, const std::string& what);

/// Fills o.campaign.trace from the --trace options: --trace needs --run I (then run I is
/// traced) or --trace-runs LIST, not both; --trace-runs/--trace-rate/--trace-gzip need --trace;
/// the rate must be in (0, 1000] Hz. Throws std::invalid_argument naming the option.
void resolve_trace_options(CampaignCommandOptions& o);

/// The scenarios with `rules` ("text" / "engine") as their rules profile (with_rules_profile);
/// unchanged when `rules` is empty. Throws std::invalid_argument for another value.
std::vector<Scenario> apply_rules_option(std::span<const Scenario> scenarios,
                                         const std::string& rules);

/// The command that replays record `r` of `sc` exactly (`swarmform run SRC --seed S --run I`).
std::string replay_command(const Scenario& sc, const reports::RunRecord& r,
                           const CampaignCommandOptions& o);

/// "Rules: engine (the thesis's engine; `--rules text` for the printed thesis)." for the table
/// captions: the distinct RulesSpec::describe() of the scenarios that feed a table.
std::string rules_caption(std::span<const Scenario> scenarios);

/// CLI11 check of a --seed value: "" when `text` is a decimal integer in [0, 2^64 - 1], else
/// the message (CLI11 would wrap -1 to 2^64 - 1 and saturate larger values silently).
std::string check_seed_text(const std::string& text);

/// CLI11 check of a --jobs value: "" when `text` is a decimal integer in [1, kMaxJobs], else
/// the message (std::stoi took "2x" as 2 and let 10^5 through).
std::string check_jobs_text(const std::string& text);

/// Binds the shared options to a CLI11 (sub)command `app` (a template so this header does not
/// need CLI11; call it from experiments/cli).
template <class App>
void add_campaign_options(App& app, CampaignCommandOptions& o, bool with_quick = true) {
  app.add_option("--out", o.campaign.out, "output folder (created if missing)")
      ->capture_default_str();
  app.add_option("--jobs", o.campaign.jobs, "worker threads, 1 to 1024 (default: all cores)")
      ->check(check_jobs_text);
  app.add_option("--seed", o.campaign.seed, "campaign seed, integer in [0, 2^64 - 1]")
      ->capture_default_str()
      ->check(check_seed_text);
  app.add_option("--shard", o.shard_text,
                 "run only shard K of N (K/N, 1 <= K <= N); combine with `merge`");
  app.add_flag("--resume", o.campaign.resume,
               "continue an interrupted campaign in --out (skip its recorded runs)");
  app.add_flag("--overwrite", o.campaign.overwrite, "discard records already in --out");
  app.add_flag("--quiet", o.campaign.quiet, "no progress on stderr");
  app.add_flag("--yes", o.yes,
               "start without asking when the campaign is costly (more than 10,000 runs or an "
               "estimated hour)");
  app.add_flag(
      "--no-figures", [&o](std::int64_t) { o.figures = false; }, "do not write the SVG figures");
  app.add_flag(
      "--no-page", [&o](std::int64_t) { o.page = false; },
      "do not write the report page OUT/index.html (`swarmform report OUT` writes it later)");
  if (with_quick)
    app.add_flag("--quick", o.campaign.quick, "run a small subset (smoke test, seconds)");
  app.add_option("--run", o.campaign.only_run,
                 "run only run index I of every scenario (replays that run's record exactly)")
      ->check([](const std::string& s) {
        try {
          return std::stol(s) >= 0 ? std::string() : std::string("--run must be >= 0");
        } catch (...) {
          return std::string("--run must be an integer >= 0");
        }
      });
  app.add_option("--trace", o.trace_dir,
                 "write one trajectory CSV per traced run into DIR (with --run I, or for the "
                 "runs of --trace-runs); format: experiments/README.md")
      ->type_name("DIR");
  app.add_option("--trace-runs", o.trace_runs_text,
                 "run indices to trace in a whole campaign, comma-separated (e.g. 0,5,17)")
      ->type_name("LIST");
  app.add_option("--trace-rate", o.trace_rate_hz, "trace samples per simulated second, (0, 1000]")
      ->capture_default_str()
      ->type_name("HZ");
  app.add_flag("--trace-gzip", o.trace_gzip, "gzip the traces (NAME.csv.gz)");
  app.add_option("--rules", o.rules,
                 "rules profile of every scenario: text (the printed thesis) or engine (the "
                 "thesis's engine; the default); a file's single [rules] keys still apply")
      ->check([](const std::string& s) {
        return s == "text" || s == "engine" ? std::string()
                                            : std::string("--rules must be text or engine");
      });
}

/// Runs the campaign over `scenarios`, writes the reports (unless sharded: then only records),
/// then the page OUT/index.html from them (unless --no-page; traces from --trace DIR, else
/// OUT/traces), and prints the tables / summary to `out`. Returns the process exit status (0 ok, 1 when
/// some run did not converge is NOT an error: status 0; 3 when stopped by the test hook).
int run_campaign_command(std::span<const Scenario> scenarios, CampaignCommandOptions options,
                         std::ostream& out);

/// Merges shard folders into `options.campaign.out`: reads every DIR/runs.jsonl and
/// manifest.json, checks that overlapping records agree and that every folder has the same
/// campaign seed and scenario texts (else std::runtime_error naming what differs), writes the
/// canonical runs.csv/runs.jsonl, a manifest and the reports. Refuses an --out that holds
/// records unless options.campaign.overwrite (which first removes every earlier output) or that
/// is one of the inputs. `scenarios` supplies the report definitions (built-ins plus any
/// --scenario files); a scenario text recorded in the shards' manifests replaces a built-in's.
int merge_shards(std::span<const std::filesystem::path> dirs, std::span<const Scenario> scenarios,
                 const CampaignCommandOptions& options, std::ostream& out);

}  // namespace swarmform::experiments
