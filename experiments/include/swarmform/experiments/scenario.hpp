#pragma once
/// \file scenario.hpp
/// A scenario: the immutable definition of a set of runs (formation, robots and their initial
/// configuration generator, parameter overrides of Table 2.1, policy and baseline, number of
/// runs, seeds, and how the runs are reported). Parsed strictly from TOML (see
/// experiments/README.md for the full format): an unknown key, a wrong type or an
/// out-of-range value is a ScenarioError naming file, line, key and the allowed range.
/// A Scenario is shared read-only by every run of a campaign; each run owns its state.
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "swarmform/core/formation.hpp"
#include "swarmform/core/rule_choice.hpp"
#include "swarmform/core/simulation.hpp"
#include "swarmform/core/vec2.hpp"
#include "swarmform/local/local_params.hpp"
#include "swarmform/reports/tables.hpp"

namespace swarmform::experiments {

/// A bad scenario file: what() is "FILE:LINE: key 'a.b': message (allowed ...)".
struct ScenarioError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// How the initial positions are generated.
enum class GeneratorKind {
  Explicit,  ///< `robots.positions`: the same list for every run
  Disc,      ///< uniform in a disc, radius uniform in [radius_min, radius_max], per run (Table 3.2)
  Regions,   ///< `robots.region`s filled uniformly with a fixed layout seed (the test levels)
};

/// A region of the Regions generator.
struct Region {
  bool disc = false;      ///< shape: false = axis-aligned rectangle, true = disc
  int count = 0;          ///< robots in this region, >= 1
  Vec2 centre;            ///< centre [m] (world frame, y down, formation.hpp)
  Vec2 size{1.0, 1.0};    ///< rectangle width and height [m], > 0
  double radius_m = 1.0;  ///< disc radius [m], > 0
};

/// A stratum of the Disc generator: `runs` runs with a robot count uniform in [min, max].
struct CountStratum {
  int min_robots = 1;  ///< inclusive, >= 1
  int max_robots = 1;  ///< inclusive, >= min_robots
  int runs = 1;        ///< runs in this stratum, >= 1
  int quick_runs = 1;  ///< of which the first quick_runs are run by --quick, [0, runs]
};

/// The robots and their initial configuration.
struct RobotsSpec {
  GeneratorKind generator = GeneratorKind::Disc;  ///< which generator
  int count = 0;                  ///< robot count (Explicit, Regions, Disc without strata)
  double min_separation_m = 0.8;  ///< minimum centre distance between robots [m], >= 2 r
  std::optional<double>
      heading_rad;                  ///< fixed heading [rad]; empty = uniform in [-pi, pi) per robot
  /// Explicit, Regions: the uniform headings (heading_rad empty) are drawn once for the
  /// scenario, the same in every run and campaign seed (false, the default), or from each run's
  /// own seed (true, TOML `heading_draw = "per-run"`), as the disc generator always does.
  bool headings_per_run = false;
  std::uint64_t layout_seed = 1;    ///< Regions: seed of the layout (the same for every run)
  std::vector<Vec2> positions;      ///< Explicit: the positions [m]
  std::vector<Region> regions;      ///< Regions: the regions, counts summing to `count`
  double radius_min_m = 5.0;        ///< Disc: smallest disc radius [m], > 0
  double radius_max_m = 20.0;       ///< Disc: largest disc radius [m], >= radius_min_m
  std::optional<Vec2> disc_centre;  ///< Disc: centre [m]; empty = middle of the second row
  std::vector<CountStratum> strata;  ///< Disc: robot-count strata (empty = always `count`)
  /// Disc: raise the drawn radius to (s/2) sqrt(n / 0.35) so that n robots fit comfortably
  /// (true, the default), or keep the thesis's plain "radius between 5 and 20 m" and only grow
  /// by 10 % when placement fails (false). Measured in experiments/README.md "Table 3.2".
  bool fit_radius = true;
  /// Disc: positions uniform over the disc's area (true, the default) or uniform in distance
  /// from the centre and in angle (false: denser near the centre). The thesis says "randomly
  /// placed within a circle".
  bool uniform_area = true;
};

/// Which goal policy a run measures.
enum class PolicyKind {
  Local,    ///< the thesis's local method (solvers/local)
  Optimal,  ///< the optimal assignment baseline (solvers/assignment)
  Plugin,   ///< a policy library of the published interface (core/policy.hpp; PluginSpec)
};
/// "local" / "optimal" / "plugin".
const char* to_string(PolicyKind kind);

/// PluginSpec::path of a table linked into the engine instead of a library: this prefix and
/// the policy's name ("builtin:d-capt"; experiments/policy_library.hpp).
inline constexpr std::string_view kBuiltinPolicyPrefix = "builtin:";

/// `[policy] kind = "plugin"`: the library and its options (experiments/policy_library.hpp
/// loads it; its name, version and content hash come from there).
struct PluginSpec {
  std::string library;  ///< `library` as the file writes it
  /// The library's path: `library` relative to the scenario file's folder (as given when
  /// absolute). Empty unless kind = "plugin".
  std::string path;
  /// `[policy.options]` as (key, value text) sorted by key (toml++'s table order): strings without quotes,
  /// integers in decimal, floats as the shortest text that reads back exactly (std::to_chars), booleans
  /// "true"/"false".
  std::vector<std::pair<std::string, std::string>> options;
};

/// How the optimal baseline is paired with the measured runs.
enum class Pairing {
  None,       ///< no baseline: optimal_time and ratio stay undefined
  Reference,  ///< one optimal reference run (run 0's configuration and seed) per scenario (Table 3.1)
  Paired,  ///< every run also runs the optimal baseline on the same configuration and seed (Table 3.2)
};
/// "none" / "reference" / "paired".
const char* to_string(Pairing pairing);

/// Which thesis table a scenario feeds.
enum class ReportTable { None, Table31, Table32 };

/// The report section: thesis values for the tables.
struct ReportSpec {
  ReportTable table = ReportTable::None;  ///< "none", "3.1", "3.2"
  reports::ThesisLevel thesis_level;      ///< Table 3.1 row of the thesis
  std::vector<reports::BinSpec> bins;     ///< Table 3.2 bins (cumulative, as the thesis)
  int order = 0;                          ///< position in its table (ascending)
};

/// Calibration record of a test level (documentation; checked by a test when present).
struct Calibration {
  double thesis_optimal_s = reports::kUndefined;    ///< the thesis's optimal time [s]
  double measured_optimal_s = reports::kUndefined;  ///< ours when calibrated [s]
  double tolerance = 0.15;                          ///< allowed relative deviation
  std::string note;                                 ///< how it was calibrated
};

/// The rules profile `[rules] profile` takes when a file does not name one (and the profile of
/// every built-in): the thesis's engine, whose Table 3.1 is the closer to the thesis's
/// (experiments/README.md "Rules profiles" has the measurement).
inline constexpr RuleChoice kDefaultRulesProfile = RuleChoice::Engine;

/// Where the thesis's text and its engine disagree: the `[rules]` table. A profile sets every
/// choice at once; a key names one choice and overrides the profile for that choice only.
struct RulesSpec {
  RuleChoice profile = kDefaultRulesProfile;           ///< "text" (the printed thesis) or "engine"
  RuleChoice contested = kDefaultRulesProfile;         ///< Algorithm 4 comparisons (LocalParams)
  RuleChoice turn_in_place = kDefaultRulesProfile;     ///< turn rate in place (DriveParams)
  RuleChoice infeasible_orca = kDefaultRulesProfile;   ///< no collision-free velocity (OrcaParams)
  RuleChoice end_test = kDefaultRulesProfile;          ///< convergence end test (ConvergenceParams)
  RuleChoice optimal_last_row = kDefaultRulesProfile;  ///< engine: "centred" baseline
  /// ORCA's allowed velocities (OrcaParams::velocity_set): the disc ("text") or the engine's
  /// nonagon turned with the heading ("engine"); set by the profile
  /// (docs/notes/2026-12-25-fidelity-2-velocity-set.md).
  RuleChoice velocity_set = kDefaultRulesProfile;
  /// ORCA's input velocities (OrcaParams::velocities): the driven ones ("text") or the previous
  /// step's ORCA outputs ("engine"). Measured, not adopted: "text" in both profiles unless the
  /// key is given (docs/notes/2026-12-25-fidelity-2-velocity-set.md).
  RuleChoice orca_velocities = RuleChoice::Text;
  /// Schedule phases (SimulationParams::update_phase): seeded per robot ("text") or one for
  /// all ("engine"). Measured, not adopted (as orca_velocities).
  RuleChoice update_phase = RuleChoice::Text;
  /// Contact response (SimulationParams::contact_response): push both apart ("text") or the
  /// engine's swept move that stops and slides, no push ("engine"). Measured, not adopted (as
  /// orca_velocities; docs/notes/2026-12-25-fidelity-2-movement.md).
  RuleChoice contact_response = RuleChoice::Text;
  /// Link reset (LocalParams::link_reset): links persist ("text") or the engine's reset at
  /// every update ("engine"). Measured, not adopted (as orca_velocities;
  /// docs/notes/2026-12-25-fidelity-2-goal-side.md).
  RuleChoice link_reset = RuleChoice::Text;
  /// Movement strategy M (LocalParams::strategy_update): set on adoption ("text") or on the
  /// proposal ("engine"). Measured, not adopted (as link_reset).
  RuleChoice strategy_update = RuleChoice::Text;
  /// "engine" or "text", with the choices that differ from the profile, e.g.
  /// "text (end_test = engine)": for table captions and logs.
  std::string describe() const;
};

/// The immutable definition of a scenario.
struct Scenario {
  std::string name;             ///< identifier, [a-z0-9_-]+, unique in a campaign
  std::string description;      ///< one line
  std::string source;           ///< file name (or "builtin:NAME") for messages
  std::string text;             ///< the TOML text it was parsed from
  FormationDef formation;       ///< (o, b1, d, n_c)
  RobotsSpec robots;            ///< robot count and initial configuration generator
  SimulationParams simulation;  ///< movement / robot / schedule parameters (Table 2.1)
  local::LocalParams local;     ///< parameters of the local method (Table 2.1)
  RulesSpec rules;  ///< text / engine choices (already applied to simulation, local, baseline)
  PolicyKind policy = PolicyKind::Local;  ///< the measured policy
  /// kind = "plugin": the library and its options; kind = "d-capt": the built-in table
  /// "builtin:d-capt" (experiments/policy_library.hpp) and its options from the [policy] keys.
  PluginSpec plugin;
  std::string baseline =
      "row-major";  ///< variant of the optimal baseline (assignment/baseline.hpp)
  /// Why `baseline` is not what the file says (the engine rules profile swapped its
  /// row-major for "centred"), one sentence for summary.md and the page; empty when it is.
  std::string baseline_note;
  std::string engine = "exact";  ///< assignment engine: "exact" (JV) or "glpk" (the thesis's LP)
  Pairing pairing = Pairing::Paired;  ///< how the baseline is run
  int runs = 1;                       ///< number of runs (sum of strata runs for stratified Disc)
  int quick_runs = 1;                 ///< runs executed by --quick (first ones / per stratum)
  std::uint64_t seed = 0;             ///< scenario seed, mixed into every run seed
  /// Run seeds are drawn as for a scenario of this name (empty: the scenario's own name), so
  /// two scenarios that differ only in their policy run the same starts and update phases.
  std::string seed_name;
  ReportSpec report;          ///< table and thesis values
  Calibration calibration;    ///< calibration record (test levels)
  bool in_reproduce = false;  ///< part of `swarmform reproduce`'s default campaign
  /// Findings that do not make the file invalid but that the user should see before a campaign
  /// (each "FILE:LINE: key 'K': ..."; the campaign commands print them as `swarmform: warning:`).
  /// Today: formation.spacing_m below 4 x robot radius, where a robot enclosed by four filled
  /// places cannot pass between two of them (experiments/README.md, "Held-out convergence
  /// series").
  std::vector<std::string> warnings;
  /// `formation.columns = "square"`: a run of n robots uses n_c = ceil(sqrt(n)), a formation
  /// that grows in both directions (scaling studies); `formation.columns` is then unused.
  bool square_columns = false;
  /// A `swarmform sweep` variant's swept values, (KEY as given to --set, value) in --set order;
  /// empty for any other scenario. Copied into every record (RunRecord::sweep). Not part of
  /// the TOML text: the sweep command sets it (and merge recovers it from the records).
  std::vector<std::pair<std::string, double>> sweep;
  /// A sweep variant's base scenario (its file, or "builtin:NAME"), for the command that
  /// replays one of its runs (`swarmform sweep BASE --set KEY=VALUE ... --runs R --run I`);
  /// empty for any other scenario.
  std::string sweep_base;
  /// `[sweep] set = ["KEY=VALUES", ...]`: the grid `swarmform sweep` runs when given no --set
  /// (experiments/sweep.hpp has the forms); empty: --set is required.
  std::vector<std::string> sweep_set;
  /// A study's runs (experiments/study.hpp): the run indices the campaign runs, ascending, each
  /// in [0, runs); empty: every run (or --quick's). Not part of the TOML text: the study sets
  /// it, and --quick does not change it (the study chose its quick runs).
  std::vector<long> run_subset;

  /// The formation of a run of `n` robots: `formation`, with n_c = ceil(sqrt(n)) when
  /// square_columns. Every user of the formation goes through this.
  FormationDef formation_for(int n) const;

  /// Robot count of run `run` (strata draw it from the run seed).
  int robot_count(long run, std::uint64_t run_seed) const;
  /// Indices of the runs executed by --quick (sorted).
  std::vector<long> quick_run_indices() const;
};

/// Largest scenario file load_scenario_file() reads [bytes] (16 MiB; the built-ins are < 4 KiB).
inline constexpr std::size_t kMaxScenarioFileBytes = std::size_t{16} << 20;

/// Parses a scenario from TOML text; `source` names the file in messages.
/// Throws ScenarioError (syntax errors included, with line and column). A byte >= 0x80 outside
/// a string or comment is rejected before toml++ sees it (FILE:LINE:COLUMN).
Scenario parse_scenario(const std::string& text, const std::string& source);
/// Returns `text` with `[rules] profile` set to `profile` (the CLI's `--rules`); the choices a
/// file names one by one still override the profile. Throws ScenarioError when the result is
/// invalid.
std::string with_rules_profile(const std::string& text, const std::string& source,
                               RuleChoice profile);
/// Reads and parses a file. Throws ScenarioError naming the file when it is a directory, is
/// unreadable, is larger than kMaxScenarioFileBytes (e.g. /dev/zero) or is invalid.
Scenario load_scenario_file(const std::string& path);
/// Returns `text` with the TOML value at `dotted_key` (e.g. "robots.count",
/// "simulation.time_limit_s") set to `value` (an integer if the key is integral), with the
/// alias "n" meaning robots.count (and dropping robots.strata). The scenario name gets the
/// suffix "-KEY-VALUE". Throws ScenarioError when the key is unknown to the format.
std::string with_override(const std::string& text, const std::string& source,
                          const std::string& dotted_key, double value);
/// True when with_override() writes `dotted_key` as an integer (the key holds an integer in
/// `text`, or is one of the integral keys such as robots.count / formation.columns; "n").
bool override_is_integral(const std::string& text, const std::string& source,
                          const std::string& dotted_key);

}  // namespace swarmform::experiments
