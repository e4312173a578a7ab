#pragma once
/// \file campaign.hpp
/// The batch runner: a campaign is a list of scenarios expanded into independent tasks, run in
/// parallel with TBB and recorded as each finishes (records_io.hpp).
///
/// Determinism contract (tested in tests/experiments/campaign_test.cpp): every record is a
/// pure function of (scenario, run index, campaign seed); wall_time_s is the only exception.
/// The run seed is derive_seed(derive_seed(campaign_seed, fnv1a(name), scenario.seed), run);
/// the policies, the schedule phases and the Disc generator all draw from streams derived from
/// it, so records are bit-identical for any --jobs, any completion order, any sharding and
/// after --resume. The final files are rewritten in the canonical order (scenario, policy, run).
///
/// Scheduling: phase 1 runs the optimal reference runs of "reference"-paired scenarios (their
/// times are needed by the local runs' records), phase 2 everything else; within a phase a
/// shared cursor hands out tasks longest-first (estimated cost ~ robots x distance), which
/// keeps both cores busy to the end (LPT scheduling).
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "swarmform/core/hash.hpp"
#include "swarmform/core/simulation.hpp"
#include "swarmform/experiments/output_folder.hpp"
#include "swarmform/experiments/scenario.hpp"
#include "swarmform/experiments/trace.hpp"
#include "swarmform/reports/run_record.hpp"

namespace swarmform::experiments {

/// The default campaign seed (the thesis's submission year and month, 2017-06).
inline constexpr std::uint64_t kDefaultCampaignSeed = 201706;

/// Shard K of N (1 <= K <= N): the tasks whose canonical index i has i % N == K - 1.
struct Shard {
  int index = 1;  ///< K, 1-based
  int count = 1;  ///< N, >= 1
};
/// Parses "K/N"; throws std::invalid_argument with the allowed form otherwise.
Shard parse_shard(const std::string& text);

/// The (KEY, value) outputs of a study's probes for one run (RunRecord::probes).
using ProbeValues = std::vector<std::pair<std::string, double>>;

/// What a probe is told about the one simulation it observes.
struct ProbeRun {
  const Scenario& scenario;     ///< the scenario of the task
  long run = 0;                 ///< run index
  PolicyKind policy;            ///< the policy simulated
  std::uint64_t campaign_seed;  ///< --seed
  std::uint64_t seed;           ///< run_seed(scenario, run, campaign_seed)
  int n = 0;                    ///< robot count
};

/// A per-run observer of a study (experiments/study.hpp): it sees one simulation read-only and
/// writes what it measured into the record (RunRecord::probes). A probe never changes the
/// run: the record's other fields are the same with and without it.
class RunProbe {
 public:
  virtual ~RunProbe() = default;
  /// True: step() is called at t = 0 and after every physics step (costs a call per step).
  virtual bool wants_steps() const { return false; }
  /// One step of the simulation (only when wants_steps()).
  virtual void step(const Simulation& /*sim*/) {}
  /// The simulation ended with `result`; append this probe's (KEY, value) pairs to `out`
  /// (every key of the factory, NaN where undefined). May run follow-up simulations.
  virtual void finish(const Simulation& sim, const SimulationResult& result, ProbeValues& out) = 0;
};

/// Makes a study's probe for each simulation of a campaign.
struct ProbeFactory {
  std::string name;               ///< for messages ("faults", "row-filling", ...)
  std::vector<std::string> keys;  ///< every key its probes write (the CSV's probe columns)
  /// The probe of one simulation; nullptr when it does not observe that run.
  std::function<std::unique_ptr<RunProbe>(const ProbeRun&)> make;
};

/// Makes a run event (core/run_event.hpp) for each simulation of a campaign, beside the events
/// its scenario configures ([faults], [motion], [reorganise]). Unlike a probe an event changes
/// the run: it acts on every simulation of a task (the record's own, its paired optimal one,
/// a reference run). Its outputs reach the record's probes (RunRecord::probes: the columns
/// `probe.KEY` of runs.csv, the object "probes" of runs.jsonl) like those of the scenario's
/// events.
struct EventFactory {
  std::string name;               ///< for messages
  std::vector<std::string> keys;  ///< every key its events report (the CSV's probe columns)
  /// The event of one simulation; nullptr when it does not act on that run.
  std::function<std::unique_ptr<RunEvent>(const ProbeRun&)> make;
};

/// Options of one campaign.
struct CampaignOptions {
  std::filesystem::path out = "results";      ///< output folder (created if missing)
  std::uint64_t seed = kDefaultCampaignSeed;  ///< campaign seed
  int jobs = 0;                               ///< worker threads, 0 = all cores
  bool quick = false;                         ///< run only Scenario::quick_run_indices()
  bool resume = false;     ///< keep the records already in `out` and skip their runs
  bool overwrite = false;  ///< discard records already in `out` (else it is an error)
  bool quiet = false;      ///< no progress on stderr
  Shard shard;             ///< this process's share of the tasks
  /// Only run index `only_run` of every scenario (>= 0), e.g. to replay one run exactly; the
  /// record equals the campaign's (a reference-paired scenario still computes its reference).
  /// -1: every run.
  long only_run = -1;
  /// Only these run indices of every scenario (each >= 0; empty: every run). Together with
  /// only_run both must select a run. The records equal the campaign's, as with only_run.
  std::vector<long> runs;
  /// Test hook: behave as if killed after committing this many new records (< 0: off). The
  /// files are left exactly as a kill would leave them (no final rewrite).
  long stop_after_records = -1;
  /// argv of the command, recorded in manifest.json (empty when called from a test).
  std::vector<std::string> command_line;
  /// The --rules value of the command ("" = none), repeated in the replay command stored in
  /// every non-converged record (RunRecord::replay).
  std::string rules_option;
  /// Trajectory traces (trace.hpp); off when trace.dir is empty.
  TraceOptions trace;
  /// A study's probes: every simulation whose record is written is observed by each (the
  /// paired optimal simulation of a record is not: a study that needs the optimal runs' own
  /// measurements runs them as a scenario of their own). Empty for run, reproduce, sweep.
  std::vector<ProbeFactory> probes;
  /// Run events added to every simulation of the campaign (EventFactory); empty for run,
  /// reproduce, sweep and the studies, whose events come from their scenarios.
  std::vector<EventFactory> events;
  /// Written into manifest.json when name is not empty (a study's folder).
  StudyIdentity study;
  /// The command that replays run `run` of `scenario` (RunRecord::replay of a non-converged
  /// record); empty: replay_command() below. A study's variants exist only inside the study,
  /// so it names `swarmform study NAME ... --run I`.
  std::function<std::string(const Scenario& scenario, long run)> replay;
  /// Called after every committed record with (records committed by this call, records it
  /// will compute), under the commit lock, from a worker thread (the Python module's progress).
  std::function<void(long done, long total)> on_record;
  /// Cooperative stop (the Python module's Ctrl-C): once *cancel is true, every simulation of
  /// the campaign stops within one simulated second and run_campaign throws CampaignCancelled,
  /// leaving the folder as a kill would (the committed records stay; --resume continues).
  /// Null: no stop. Reading it never changes a record.
  const std::atomic<bool>* cancel = nullptr;
  /// True when run index `run` is selected by only_run and runs.
  bool selects(long run) const;
};

/// Thrown by run_campaign (and simulate_run / execute_task) when CampaignOptions::cancel was set.
struct CampaignCancelled : std::runtime_error {
  CampaignCancelled() : std::runtime_error("campaign cancelled") {}
};

/// The command that replays run `run` of `scenario` exactly: `swarmform run SRC --seed S
/// --run I [--rules P] --jobs 1 --out replay-NAME-I` (SRC: the file, or the built-in's name);
/// for a sweep variant `swarmform sweep BASE --set KEY=VALUE ... --runs R --seed S --run I ...`.
std::string replay_command(const Scenario& scenario, long run, std::uint64_t campaign_seed,
                           const std::string& rules_option);

/// Most runs one command may start (sweep, run, reproduce; no flag raises it): 10^7 runs are
/// weeks of work and ~5 GB of records.
inline constexpr long kMaxCampaignRuns = 10000000;

/// One unit of work.
struct Task {
  std::size_t scenario = 0;  ///< index into the campaign's scenarios
  long run = 0;              ///< run index
  bool reference = false;    ///< the optimal reference run of a "reference"-paired scenario
  double cost = 0.0;         ///< estimated cost (for longest-first scheduling only)
  std::size_t index = 0;     ///< canonical index (for sharding)
};

/// Expands the scenarios into tasks in canonical order (scenario order; its reference task
/// first, then runs in index order). Throws std::invalid_argument on duplicate names.
std::vector<Task> plan_tasks(std::span<const Scenario> scenarios, bool quick);

/// The seed of run `run` of `scenario` (see the determinism contract above).
std::uint64_t run_seed(const Scenario& scenario, long run, std::uint64_t campaign_seed);

/// Checks that every record of a scenario in `scenarios` is what that scenario's text gives: its
/// campaign seed (when recorded), run seed, robot count and column count. For folders whose
/// manifest cannot vouch for the text (none, or written before the manifest existed). Throws
/// std::runtime_error naming `where`, the scenario, the run and the two values.
void check_records_match(std::span<const reports::RunRecord> records,
                         std::span<const Scenario> scenarios, std::uint64_t campaign_seed,
                         const std::string& where, const std::string& ours);

/// What one simulation of a task produced.
struct SimulationOutput {
  SimulationResult result;                          ///< the core's result
  int n = 0;                                        ///< robot count
  std::vector<Vec2> final_positions;                ///< (robots) positions when the run stopped [m]
  double assignment_cost_m2 = reports::kUndefined;  ///< optimal policy only: Eq. 2.2 cost [m^2]
  double solve_time_s = reports::kUndefined;        ///< optimal policy only: solve time [s]
  ProbeValues probes;  ///< what the probes given to simulate_run() measured
};

/// Wall time after which a single simulation starts reporting its progress on stderr, and the
/// interval between its lines [s] (long single runs; campaign --quiet turns it off).
inline constexpr double kRunProgressWallS = 10.0;

/// Called after every physics step (and at t = 0) with the simulation and its goal policy.
using RunWatch = std::function<void(const Simulation&, const GoalPolicy&)>;

/// The workers of one campaign phase, shared among the steps of its runs while they run. A
/// run polls threads() once per simulated second and re-splits its step
/// (Simulation::set_threads) when the answer grew, so the last runs of a phase take the
/// workers the finished ones freed: a sweep's largest run, started beside the second largest
/// on one step thread, gets both threads of `--jobs 2` once that one has finished.
/// threads() = step_threads_for(jobs, runs not yet finished); it never falls within a phase,
/// and the runs in flight never ask for more than `jobs` threads together. Records do not
/// depend on it (the core's determinism contract). Thread-safe; O(1).
class StepThreadShare {
 public:
  /// `jobs` workers (>= 1) shared by a phase of `runs` runs.
  StepThreadShare(int jobs, std::size_t runs) : jobs_(jobs), unfinished_(runs) {}
  /// Threads a run of the phase may use inside its step now (>= 1).
  int threads() const;
  /// One run of the phase has finished (called once per run, after its last simulation).
  void run_finished();

 private:
  int jobs_;
  std::atomic<std::size_t> unfinished_;
};

/// What simulate_run() does beside the run itself. The defaults are a plain run: no frames,
/// no trace, no watch, no progress lines, no probes, one thread in the step, no cancel, no
/// events beyond the scenario's. None of them changes the result (SimulationOutput) except
/// `probes` (they fill SimulationOutput::probes) and `events` (they act on the run).
struct SimulateOptions {
  /// Times [s] recorded as trajectory frames (SimulationResult::trajectory; Figure 3.1's
  /// snapshots); empty: none.
  std::vector<double> record_times{};
  /// Writes the run's trajectory file (trace.hpp) when trace->traces(run); it only reads the
  /// state. Null: no trace.
  const TraceOptions* trace = nullptr;
  /// Sees every step read-only (e.g. the snapshot figures' robot statuses); not together
  /// with a trace (one observer per simulation). Empty: none.
  RunWatch watch{};
  /// A simulation that has taken more than kRunProgressWallS of wall time prints a line every
  /// kRunProgressWallS on stderr ("swarmform: NAME run I (POLICY): t = 120 of 600 s simulated,
  /// 30 s wall"); campaign --quiet turns it off.
  bool progress = false;
  /// A study's probes: they observe the run and fill SimulationOutput::probes; a probe that
  /// wants steps excludes a trace.
  std::span<const ProbeFactory> probes{};
  /// Threads inside the step (Simulation::set_threads; the campaign passes
  /// step_threads_for()), >= 1; no effect on the result.
  int step_threads = 1;
  /// With a share, the run starts on step_threads and takes share->threads() threads
  /// whenever that grew, checked once per simulated second. Null: step_threads throughout.
  const StepThreadShare* share = nullptr;
  /// CampaignOptions::cancel: set, the run stops by throwing CampaignCancelled. Null: no stop.
  const std::atomic<bool>* cancel = nullptr;
  /// Run events added to the simulation (EventFactory), after the scenario's own; their
  /// outputs and the scenario events' are SimulationOutput::result.events.
  std::span<const EventFactory> events{};
};

/// Simulates run `run` of `scenario` under `policy` (with `options`, SimulateOptions). Pure
/// function of its arguments (the trace file and progress lines aside). Throws
/// std::invalid_argument for a trace together with a watch or a probe of every step.
SimulationOutput simulate_run(const Scenario& scenario, long run, PolicyKind policy,
                              std::uint64_t campaign_seed, const SimulateOptions& options = {});

/// What execute_task() does beside the task itself; the defaults as SimulateOptions'.
struct TaskOptions {
  /// With the task's run among trace->runs every simulation of the task is traced. Null: none.
  const TraceOptions* trace = nullptr;
  /// Reset the process's peak-memory mark first, so the record's peak_memory_mb is this
  /// task's (only meaningful when no other task runs at the same time: the campaign sets it
  /// when jobs == 1).
  bool own_peak_memory = false;
  bool progress = false;  ///< progress lines: SimulateOptions::progress
  /// Observe the record's own simulation (not its paired optimal one) and fill
  /// RunRecord::probes, after the outputs of the run's events.
  std::span<const ProbeFactory> probes{};
  int step_threads = 1;                       ///< SimulateOptions::step_threads
  const StepThreadShare* share = nullptr;     ///< SimulateOptions::share
  const std::atomic<bool>* cancel = nullptr;  ///< SimulateOptions::cancel
  /// Run events (EventFactory) acting on every simulation of the task (the record's, its
  /// paired optimal one), after the scenario's own.
  std::span<const EventFactory> events{};
};

/// Executes one task into its record (with `options`, TaskOptions). `reference_optimal_s` is
/// the scenario's reference time (NaN if none / not converged) for "reference"-paired local
/// runs.
reports::RunRecord execute_task(const Scenario& scenario, const Task& task,
                                std::uint64_t campaign_seed, double reference_optimal_s,
                                const TaskOptions& options = {});

/// The outcome of run_campaign().
struct CampaignResult {
  std::vector<reports::RunRecord>
      records;           ///< every record in `out` (old and new), canonical order
  long computed = 0;     ///< records computed by this call
  long reused = 0;       ///< records kept from an earlier (resumed) campaign
  bool stopped = false;  ///< the stop_after_records hook fired
  double wall_s = 0.0;   ///< wall time of the call [s]
  Manifest manifest;     ///< what was written to options.out/manifest.json (end_time set)
};

/// Runs (this shard of) the campaign into options.out. Throws std::runtime_error with a clear
/// message when the folder cannot be created/written, when it already holds records and
/// neither resume nor overwrite is set, or (resume) when its manifest or records were made with
/// another campaign seed or another text of one of the scenarios. overwrite first removes
/// every earlier output (remove_outputs). Writes manifest.json before the first record and
/// again at the end. The caller holds the folder's FolderLock (run_campaign_command() does).
CampaignResult run_campaign(std::span<const Scenario> scenarios, const CampaignOptions& options);

/// Number of worker threads for `jobs` (0 = hardware concurrency, at least 1).
int effective_jobs(int jobs);

/// Threads inside each run's step (Simulation::set_threads) when `runs` runs share `jobs`
/// workers: floor(jobs / min(runs, jobs)), at least 1. A campaign phase (the reference runs,
/// then the others) with at least as many runs as workers runs each on one thread; one run on
/// two workers gets both; three runs on eight workers get two each. Runs below
/// kParallelMinRobots robots stay sequential whatever this says. Records do not depend on it
/// (the core's determinism contract). O(1).
int step_threads_for(int jobs, std::size_t runs);

/// Largest --jobs any command accepts. More threads than cores is allowed (the workers then
/// share them; TBB is told so, and does not warn), but a count beyond this is a typo: 10^5
/// workers crashed the process.
inline constexpr int kMaxJobs = 1024;

/// Runs `body` inside a TBB arena of `jobs` threads (1 <= jobs <= kMaxJobs, more than the
/// cores allowed): every parallel loop of a command goes through here, so --jobs means the
/// same everywhere.
void run_on_workers(int jobs, const std::function<void()>& body);

}  // namespace swarmform::experiments
