#pragma once
/// \file study.hpp
/// Studies: a campaign defined by what is special about it, run by the one campaign runner.
///
/// A study (one file in experiments/studies/) declares its base scenario, its variants (typed
/// overrides of the scenario's keys, the `--set KEY=VALUE` form of `sweep`), the policies it
/// runs, its probes (per-run observers that write into the records, campaign.hpp RunProbe),
/// its follow-up runs (probes that run further simulations from a finished run) and its table,
/// built from the records alone. expand_study() turns it into scenarios, one per (variant,
/// policy); run_study() runs them with run_campaign_command() (campaign_command.hpp), so a study's folder is a campaign
/// folder like any other: manifest.json (with a "study" entry), runs.csv, runs.jsonl, summary
/// and figures, the page, plus the study's table study.{md,csv,tex} (and study.json, the
/// table value the page renders). Sharding, --resume and
/// merge are the campaign's: the table is a function of the records, so a merged folder gets
/// the table of one process.
///
/// Seeds: every scenario of a variant draws its run seeds as its base scenario does
/// (`runs.seed_name`), so run I of every variant and policy starts from the base's run I, and
/// a study's numbers are those of `swarmform run BASE --seed S --run I` with the overrides.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "swarmform/experiments/campaign.hpp"
#include "swarmform/experiments/campaign_command.hpp"
#include "swarmform/experiments/scenario.hpp"
#include "swarmform/reports/run_record.hpp"
#include "swarmform/reports/table.hpp"

namespace swarmform::experiments {

/// A bad study name or option: what() names it and what is allowed.
struct StudyError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

/// One typed override of a scenario key: a dotted key (`faults.stop_fraction`,
/// `simulation.time_limit_s`, `policy.pairing`, ...) and its value.
struct Override {
  std::string key;                                ///< dotted scenario key (sweep.hpp's keys)
  std::variant<double, bool, std::string> value;  ///< a number, true/false, or a string
};

/// Parses "KEY=VALUE": a number (as `sweep --set KEY=V`), `true`/`false`, or any other text as
/// a string. Throws StudyError for a missing '=' or an empty key or value.
Override parse_override(const std::string& text);

/// `text` with every override applied in one pass (numbers of integral keys written as
/// integers, as with_override() does; "n" is robots.count and drops the strata), validated
/// once by the strict parser at the end (so keys that only make sense together may be set
/// together). Throws ScenarioError naming the key for an unknown key or an invalid result.
std::string with_overrides(const std::string& text, const std::string& source,
                           std::span<const Override> overrides);

/// Which runs of a variant a study measures.
enum class StudyPolicy {
  Local,       ///< the base's local method (local or local-crowd), unpaired
  Optimal,     ///< the optimal baseline as its own scenario (policy.kind = optimal), unpaired
  AsScenario,  ///< the base scenario's own policy and pairing (e.g. paired, for its ratios)
};
/// "local", "optimal", "as-scenario".
const char* to_string(StudyPolicy p);

/// One variant: a row (or block) of the study's table.
struct StudyVariant {
  std::string label;                  ///< as the table shows it (e.g. "stop at 10 s, 0.1")
  std::vector<Override> set;          ///< overrides of the base scenario
  std::string base;                   ///< built-in base scenario; empty: the study's
  std::vector<StudyPolicy> policies;  ///< empty: the study's
};

/// How --runs R picks a variant's runs.
enum class RunChoice {
  Spread,  ///< R runs spread evenly over the base's runs (index k x runs / R), all strata
  First,   ///< runs 0..R-1 (runs.count raised to R when R is larger; unstratified bases only)
};

/// A study's table: a reports::Table (table.hpp) of text cells, written to study.{md,csv,tex}
/// by its renderers in the plain LaTeX frame (LatexFrame::Plain: no package needed), and to
/// study.json for the report page. Its first columns name the row (Align::Left), the others
/// hold numbers (Align::Right, the default).
using StudyTable = reports::Table;

/// Options of one study invocation (the CLI's --runs, --quick, --seed).
struct StudyOptions {
  long runs = 0;                              ///< --runs R, [1, 100000]; 0: the study's default
  bool quick = false;                         ///< the bases' --quick runs instead
  std::uint64_t seed = kDefaultCampaignSeed;  ///< campaign seed (captions)
};

struct StudyPlan;

/// A study's definition (one file in experiments/studies/).
struct Study {
  std::string name;                    ///< [a-z0-9-]+, the CLI's NAME
  std::string what;                    ///< one line: what it measures (study --list)
  std::string base;                    ///< built-in base scenario of its variants
  std::vector<StudyVariant> variants;  ///< empty: the base alone (label = the base's name)
  std::vector<StudyPolicy> policies;   ///< default policies of a variant
  RunChoice run_choice = RunChoice::First;
  long default_runs = 0;  ///< runs without --runs; 0: every run of the base
  long quick_runs = 0;    ///< --quick: at most this many of the base's quick runs (0: all)
  std::vector<ProbeFactory> probes;      ///< per-run observers
  std::vector<ProbeFactory> follow_ups;  ///< per-run observers that run further simulations
  /// The table from the plan and the folder's records (canonical order; may hold records of
  /// other runs, which it must ignore: StudyPlan::records() does).
  std::function<StudyTable(const StudyPlan& plan, std::span<const reports::RunRecord> records)>
      table;
};

/// The scenario of one (variant, policy) of a plan.
struct StudyCell {
  std::size_t variant = 0;                  ///< index into Study::variants (or 0)
  StudyPolicy policy = StudyPolicy::Local;  ///< which runs
  std::size_t scenario = 0;                 ///< index into StudyPlan::scenarios
};

/// A study expanded: its scenarios, ready for the campaign runner.
struct StudyPlan {
  const Study* study = nullptr;        ///< the definition
  StudyOptions options;                ///< as given
  std::vector<StudyVariant> variants;  ///< the study's variants (its base alone when none)
  std::vector<Scenario> bases;         ///< the base scenario of each variant
  std::vector<Scenario> scenarios;     ///< one per cell, in cell order
  std::vector<StudyCell> cells;        ///< (variant, policy) -> scenario
  /// The scenario of (variant, policy); nullptr when the variant does not run that policy.
  const Scenario* scenario(std::size_t variant, StudyPolicy policy) const;
  /// The records of (variant, policy) among `records`: those of its scenario and of the
  /// planned runs, in run order (a record missing from a partial merge is simply absent).
  std::vector<const reports::RunRecord*> records(std::span<const reports::RunRecord> records,
                                                 std::size_t variant, StudyPolicy policy) const;
  /// The probe value `key` of `r`; NaN when it has none.
  static double probe(const reports::RunRecord& r, const std::string& key);
};

/// Every study, sorted by name (one per file of experiments/studies/).
std::span<const Study> studies();
/// The study called `name`; throws StudyError naming the studies otherwise.
const Study& find_study(const std::string& name);

/// Expands `study` into its scenarios (validated; throws StudyError naming the variant and the
/// key for a bad override, or --runs for a count the base cannot take).
StudyPlan expand_study(const Study& study, const StudyOptions& options);

/// Builds the table from `records` and writes DIR/study.{md,csv,tex,json} atomically; prints
/// the Markdown to `out`.
void write_study_table(const StudyPlan& plan, std::span<const reports::RunRecord> records,
                       const std::filesystem::path& dir, std::ostream& out);

/// Runs a study: expand_study(), then run_campaign_command() over its scenarios with its probes (the
/// CampaignCommandOptions' --out, --jobs, --resume, --overwrite, --shard, --rules, ...), then its table
/// (unless sharded: merge writes it), then the page. Returns run_campaign_command()'s exit status.
int run_study(const Study& study, const StudyOptions& options, CampaignCommandOptions command,
              std::ostream& out);

/// The CampaignCommandOptions::extra_reports of `merge`: writes the study table of a folder whose
/// manifest names a study (its scenarios' texts from the manifest); nothing otherwise.
void study_extra_reports(const Manifest& manifest, std::span<const reports::RunRecord> records,
                         const std::filesystem::path& dir, std::ostream& out);

/// Helpers for the study files.
namespace study_util {
/// "%.Nf" of v, or "-" when not finite.
std::string fixed(double v, int decimals);
/// Type-7 percentile of `v` (any order) at p; NaN when empty.
double percentile(std::vector<double> v, double p);
}  // namespace study_util

}  // namespace swarmform::experiments
