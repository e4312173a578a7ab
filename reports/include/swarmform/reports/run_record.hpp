#pragma once
/// \file run_record.hpp
/// The record of one run: the schema shared by the batch runner (experiments/, which writes
/// runs.csv and runs.jsonl) and the reports (which aggregate them into Tables 3.1 and 3.2).
///
/// A record is a pure function of (scenario, parameters, run index, campaign seed) except for
/// `wall_time_s`, the only non-deterministic field; `same_result()` compares everything else
/// bit for bit and is what the determinism tests use.
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

namespace swarmform::reports {

/// Not-a-number: marks an undefined time or ratio (written as an empty CSV field / JSON null).
inline constexpr double kUndefined = std::numeric_limits<double>::quiet_NaN();

/// What a moving formation or a reorganisation measured in one run (core/motion.hpp,
/// core/reorganise.hpp). NaN where undefined (e.g. the change never came: no first convergence).
struct FormationChange {
  std::string kind;                     ///< "motion" or "reorganise"
  double time_s = kUndefined;           ///< motion start / time of the reorganisation [s]
  double end_s = kUndefined;            ///< motion end [s]; reorganise: time_s
  double reconvergence_s = kUndefined;  ///< convergence_time_s - end_s [s]
  /// The paired optimal run's reconvergence_s (its own change and end times) [s].
  double optimal_reconvergence_s = kUndefined;
  double settle_s = kUndefined;        ///< motion: settling time after the start [s]
  double worst_settle_s = kUndefined;  ///< motion: longest settling time over the changes [s]
  double settled_mean_m = kUndefined;  ///< motion: mean formation error after settling [m]
  double settled_max_m = kUndefined;   ///< motion: largest formation error after settling [m]
  double moving_max_m = kUndefined;    ///< motion: largest formation error while moving [m]
  bool lost = false;                   ///< motion: never settled, or an error > d/2 after it
};

/// One row of runs.csv / one line of runs.jsonl.
struct RunRecord {
  std::string scenario;    ///< scenario name (e.g. "level-1", "random-nc10")
  long run = 0;            ///< run index within the scenario, >= 0
  std::uint64_t seed = 0;  ///< seed of this run (derived from the campaign seed)
  int n = 0;               ///< robot count, >= 1
  int columns = 0;         ///< n_c of the formation, >= 1
  std::string policy;      ///< "local" or "optimal": the policy this record measures
  std::string baseline;    ///< variant of the optimal baseline (e.g. "row-major")
  bool converged = false;  ///< outcome.label == converged
  std::string label;       ///< "converged", "timeout", "deadlock", "oscillation"
  double convergence_time_s = kUndefined;  ///< t_c of this run [s]; NaN unless converged
  double optimal_time_s = kUndefined;      ///< t_c of the paired/reference optimal run [s] or NaN
  double ratio = kUndefined;  ///< convergence_time_s / optimal_time_s; NaN unless both defined
  long contacts = 0;          ///< new robot-robot contacts over the run
  double deepest_penetration_m = 0.0;  ///< largest overlap seen before resolution [m]
  /// Wall-clock time of this record's own simulation [s] (NOT deterministic). In older
  /// records it also included the paired optimal run; that part is now paired_wall_time_s.
  double wall_time_s = 0.0;
  double longest_path_m = 0.0;  ///< longest distance one robot travelled in this run [m]
  /// Sum of squared robot-to-place distances of the optimal assignment [m^2] (Eq. 2.2) of this
  /// record's optimal run or its paired one; NaN when the task ran no optimal simulation.
  double assignment_cost_m2 = kUndefined;
  /// Time the assignment solve took [s] (NOT deterministic); NaN like assignment_cost_m2.
  double solve_time_s = kUndefined;
  /// Campaign seed (--seed) the record was made with; empty in records written before the
  /// field existed. Lets --resume and merge refuse to mix campaigns.
  std::optional<std::uint64_t> campaign_seed;
  /// Physics steps of this record's simulation (deterministic); -1 when unknown (records
  /// written before the field existed). Robot-steps per second = n * steps / wall_time_s.
  long steps = -1;
  /// Wall-clock time of the paired optimal simulation [s] (NOT deterministic); NaN when the
  /// task ran none (pairing none / reference, or an optimal record).
  double paired_wall_time_s = kUndefined;
  /// Physics steps of the paired optimal simulation; -1 when it ran none or unknown.
  long paired_steps = -1;
  /// Peak resident memory of the process while the task ran [MiB] (NOT deterministic; Linux
  /// VmHWM). With one worker (--jobs 1) the peak is reset before each task, so it is that task's
  /// peak (plus the process's own ~10-20 MiB); with more workers it is the process's peak so far,
  /// an upper bound shared by the concurrent tasks. NaN when unknown.
  double peak_memory_mb = kUndefined;
  /// The swept values of a `swarmform sweep` variant, as (KEY as given to --set, value), in the
  /// order of the --set options; empty otherwise. Written as the columns `sweep.KEY` of runs.csv
  /// and the object "sweep" of runs.jsonl; the sweep report's grid point.
  std::vector<std::pair<std::string, double>> sweep;
  /// Non-converged records only: the command that replays this run exactly
  /// (`swarmform run SRC --seed S --run I ...`, experiments::replay_command); empty otherwise
  /// and in records written before the field existed. Derived from the record's
  /// identity and the campaign's options, so same_result() does not compare it.
  std::string replay;
  /// Scenarios with [motion] or [reorganise] only: what the change measured (runs.jsonl only,
  /// as the object "change"; runs.csv keeps its columns). Empty otherwise. Made from the
  /// events' outputs (the same values are in `probes`); kept so that older readers of
  /// runs.jsonl and the formation-change table keep their field.
  std::optional<FormationChange> change;
  /// The run's probe outputs, (KEY, value) in the order they were written, NaN where
  /// undefined: first those of the run's events (core/run_event.hpp: "faults.*", "motion.*",
  /// "reorganise.*" for a scenario with [faults] that change the robots, [motion] or
  /// [reorganise], and any event the campaign adds), then those of a study's probes
  /// (experiments/study.hpp). Empty for records of scenarios without events (reproduce's).
  /// Written as the object "probes" of runs.jsonl and the columns `probe.KEY` of runs.csv,
  /// only when a record of the file has one (so other folders keep their columns). A new study
  /// or event adds keys here, not fields.
  std::vector<std::pair<std::string, double>> probes;

  /// The identity of a record in a campaign: (scenario, policy, run).
  std::tuple<const std::string&, const std::string&, long> key() const {
    return {scenario, policy, run};
  }
};

/// True when every result field is identical: all but the non-deterministic ones (wall_time_s,
/// solve_time_s, paired_wall_time_s, peak_memory_mb) and the identity fields (campaign_seed,
/// replay); doubles compared bitwise, so NaN equals NaN. steps / paired_steps are compared only
/// when both records know them (-1: written before the field existed, e.g. the golden science
/// records).
bool same_result(const RunRecord& a, const RunRecord& b);

/// True when x is a defined (finite) number.
inline bool defined(double x) { return std::isfinite(x); }

}  // namespace swarmform::reports
