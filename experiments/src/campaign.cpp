// The batch runner (see campaign.hpp for the determinism contract and the scheduling).
#include "swarmform/experiments/campaign.hpp"

#include <tbb/global_control.h>
#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>
#include <thread>

#include "swarmform/core/moving_formation.hpp"
#include "swarmform/core/reorganise.hpp"
#include "swarmform/core/rng.hpp"
#include "swarmform/core/seed_streams.hpp"
#include "swarmform/experiments/initial_configuration.hpp"
#include "swarmform/experiments/policies.hpp"
#include "swarmform/experiments/policy_library.hpp"
#include "swarmform/experiments/progress.hpp"
#include "swarmform/experiments/records_io.hpp"
#include "swarmform/experiments/sweep.hpp"

namespace swarmform::experiments {

using reports::RunRecord;
using Clock = std::chrono::steady_clock;

Shard parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  auto bad = [&] {
    return std::invalid_argument("--shard '" + text +
                                 "': expected K/N with integers 1 <= K <= N (e.g. 2/8)");
  };
  if (slash == std::string::npos) throw bad();
  Shard s;
  try {
    std::size_t a = 0, b = 0;
    s.index = std::stoi(text.substr(0, slash), &a);
    s.count = std::stoi(text.substr(slash + 1), &b);
    if (a != slash || b != text.size() - slash - 1) throw bad();
  } catch (const std::logic_error&) {
    throw bad();
  }
  if (s.count < 1 || s.index < 1 || s.index > s.count) throw bad();
  return s;
}

std::uint64_t run_seed(const Scenario& sc, long run, std::uint64_t campaign_seed) {
  const std::uint64_t stream =
      derive_seed(campaign_seed, fnv1a(sc.seed_name.empty() ? sc.name : sc.seed_name), sc.seed);
  return derive_seed(stream, static_cast<std::uint64_t>(run));
}

std::string replay_command(const Scenario& sc, long run, std::uint64_t campaign_seed,
                           const std::string& rules_option) {
  const auto as_given = [](const std::string& source) {  // the file, or the built-in's name
    const std::string builtin = "builtin:";
    return source.rfind(builtin, 0) == 0 ? source.substr(builtin.size()) : source;
  };
  std::string cmd = "swarmform run " + as_given(sc.source);
  if (!sc.sweep.empty() && !sc.sweep_base.empty()) {
    // A sweep variant exists only inside its sweep: replay it as the one-point sweep of its
    // values, with the same runs per point (the strata, hence run I's robot count, depend on
    // it).
    cmd = "swarmform sweep " + as_given(sc.sweep_base);
    for (const auto& [key, value] : sc.sweep)
      cmd += " --set " + key + "=" + sweep_value_text(value);
    cmd += " --runs " + std::to_string(sc.runs);
  }
  cmd += " --seed " + std::to_string(campaign_seed) + " --run " + std::to_string(run);
  if (!rules_option.empty()) cmd += " --rules " + rules_option;
  return cmd + " --jobs 1 --out replay-" + sc.name + "-" + std::to_string(run);
}

void run_on_workers(int jobs, const std::function<void()>& body) {
  // More threads than cores is the user's choice: TBB's default limit is the core count, and
  // it would run fewer threads than asked and print a warning.
  const tbb::global_control allow(tbb::global_control::max_allowed_parallelism,
                                  static_cast<std::size_t>(std::max(jobs, 1)));
  tbb::task_arena arena(std::max(jobs, 1));
  arena.execute(body);
}

int step_threads_for(int jobs, std::size_t runs) {
  if (jobs <= 1 || runs == 0) return 1;
  return std::max(
      1, jobs / static_cast<int>(std::min<std::size_t>(runs, static_cast<std::size_t>(jobs))));
}

int StepThreadShare::threads() const {
  return step_threads_for(jobs_, unfinished_.load(std::memory_order_relaxed));
}

void StepThreadShare::run_finished() {
  // Never below zero: a phase's runs finish once each.
  std::size_t left = unfinished_.load(std::memory_order_relaxed);
  while (left > 0 && !unfinished_.compare_exchange_weak(left, left - 1)) {
  }
}

int effective_jobs(int jobs) {
  if (jobs > 0) return jobs;
  const unsigned hc = std::thread::hardware_concurrency();
  return hc == 0 ? 1 : static_cast<int>(hc);
}

namespace {

double estimated_cost(const Scenario& sc, long run, std::uint64_t seed) {
  const int n = sc.robot_count(run, seed);
  double reach = 10.0;
  if (sc.robots.generator == GeneratorKind::Disc)
    reach = 0.5 * (sc.robots.radius_min_m + sc.robots.radius_max_m);
  const double rows =
      std::ceil(static_cast<double>(n) / sc.formation_for(n).columns) * sc.formation.spacing_m;
  const double sims = sc.pairing == Pairing::Paired ? 2.0 : 1.0;
  return sims * n * (reach + rows);
}

/// Runs tasks[k] for k in `order` on `jobs` workers, longest first, via `body` (returns false
/// to stop handing out work).
template <class Body>
void run_parallel(int jobs, const std::vector<std::size_t>& order, Body&& body) {
  std::atomic<std::size_t> cursor{0};
  std::atomic<bool> stop{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  // No more workers than tasks: the others would only wake up to find nothing to do.
  const int workers = static_cast<int>(std::min<std::size_t>(
      static_cast<std::size_t>(jobs), std::max<std::size_t>(order.size(), 1)));
  const auto work = [&] {
    while (!stop.load()) {
      const std::size_t k = cursor.fetch_add(1);
      if (k >= order.size()) return;
      try {
        if (!body(order[k])) stop = true;
      } catch (...) {
        std::lock_guard lock(error_mutex);
        if (!error) error = std::current_exception();
        stop = true;
      }
    }
  };
  // One TBB worker more than `jobs` may exist, never more than `jobs` at work: the campaign's
  // arena holds `jobs` threads, and the runs in flight ask for `jobs` step threads together at
  // most (StepThreadShare). Why the spare one: a campaign worker that finds no run left
  // returns to TBB's pool and may join a running run's step arena, but when that worker is
  // this thread it waits in group.wait() below and cannot; without a spare, a run left alone
  // would then find no free thread to take its second chunk of work.
  const tbb::global_control spare(tbb::global_control::max_allowed_parallelism,
                                  static_cast<std::size_t>(std::max(jobs, 1)) + 1);
  tbb::task_arena campaign_arena(std::max(jobs, 1));
  campaign_arena.execute([&] {
    // One worker: this thread does the work. As a task it could be taken by the arena's TBB
    // worker while this thread sat in wait(), and the run's own step arena
    // (Simulation::set_threads) would then find no free thread under the jobs limit.
    if (workers == 1) {
      work();
      return;
    }
    tbb::task_group group;
    for (int w = 0; w < workers; ++w) group.run(work);
    group.wait();
  });
  if (error) std::rethrow_exception(error);
}

}  // namespace

std::vector<Task> plan_tasks(std::span<const Scenario> scenarios, bool quick) {
  std::set<std::string> names;
  std::vector<Task> tasks;
  for (std::size_t s = 0; s < scenarios.size(); ++s) {
    const Scenario& sc = scenarios[s];
    if (!names.insert(sc.name).second)
      throw std::invalid_argument("scenario name '" + sc.name + "' appears twice in the campaign");
    std::vector<long> runs;
    if (!sc.run_subset.empty())
      runs = sc.run_subset;
    else if (quick)
      runs = sc.quick_run_indices();
    else
      for (long r = 0; r < sc.runs; ++r) runs.push_back(r);
    if (sc.pairing == Pairing::Reference && !runs.empty()) {
      Task t{s, 0, true, 0.0, tasks.size()};
      t.cost = estimated_cost(sc, 0, run_seed(sc, 0, 0)) * 0.5;
      tasks.push_back(t);
    }
    for (long r : runs) {
      Task t{s, r, false, 0.0, tasks.size()};
      t.cost = estimated_cost(sc, r, run_seed(sc, r, 0));
      tasks.push_back(t);
    }
  }
  return tasks;
}

SimulationOutput simulate_run(const Scenario& sc, long run, PolicyKind policy_kind,
                              std::uint64_t campaign_seed, const SimulateOptions& options) {
  const TraceOptions* const trace = options.trace;
  const RunWatch& watch = options.watch;
  const bool progress = options.progress;
  const std::atomic<bool>* const cancel = options.cancel;
  const std::uint64_t seed = run_seed(sc, run, campaign_seed);
  const int n = sc.robot_count(run, seed);
  const GeneratedConfiguration config = make_initial_configuration(sc, n, seed);
  const FormationSpace space(sc.formation_for(n));
  std::unique_ptr<GoalPolicy> policy = make_policy(policy_kind, sc, seed, n);
  std::vector<std::unique_ptr<RunEvent>> events;  // the caller's (the scenario's: the core's)
  for (const EventFactory& f : options.events) {
    const ProbeRun about{sc, run, policy_kind, campaign_seed, seed, n};
    if (auto e = f.make(about)) events.push_back(std::move(e));
  }
  Simulation sim(space, sc.simulation, config.initial, *policy,
                 derive_seed(seed, seed_stream::kSimulation), std::move(events));
  // Sequential below kParallelMinRobots robots; a paired run's second simulation starts with
  // what the share gives by then.
  int step_threads = std::max(options.step_threads, options.share ? options.share->threads() : 1);
  sim.set_threads(step_threads);
  if (!options.record_times.empty()) sim.record_at(options.record_times);
  std::unique_ptr<TraceWriter> writer;
  if (trace && trace->traces(run)) {
    writer = std::make_unique<TraceWriter>(trace_path(*trace, sc.name, run, to_string(policy_kind)),
                                           trace->gzip);
    writer->attach(sim, *policy, trace->rate_hz);
  }
  std::vector<std::unique_ptr<RunProbe>> probes;
  std::vector<RunProbe*> stepping;
  for (const ProbeFactory& f : options.probes) {
    const ProbeRun about{sc, run, policy_kind, campaign_seed, seed, n};
    if (auto p = f.make(about)) {
      if (p->wants_steps()) stepping.push_back(p.get());
      probes.push_back(std::move(p));
    }
  }
  if (watch || !stepping.empty()) {
    if (writer)
      throw std::invalid_argument(
          "simulate_run: a trace and a watch (or a probe of every step) exclude each other");
    const GoalPolicy& p = *policy;
    sim.observe(1, [&watch, &p, &stepping](const Simulation& s) {
      if (watch) watch(s, p);
      for (RunProbe* probe : stepping) probe->step(s);
    });
  }
  SimulationOutput out;
  out.n = static_cast<int>(config.initial.positions.size());
  const StepThreadShare* const share = options.share;
  if (progress || cancel || share) {
    const auto start = Clock::now();
    double next_line = kRunProgressWallS;
    out.result = sim.run([&](double t) {
      if (cancel && cancel->load(std::memory_order_relaxed)) throw CampaignCancelled();
      if (share && share->threads() > step_threads) {  // other runs of the phase have finished
        step_threads = share->threads();
        sim.set_threads(step_threads);
      }
      if (!progress) return;
      const double wall = std::chrono::duration<double>(Clock::now() - start).count();
      if (wall < next_line) return;
      next_line = wall + kRunProgressWallS;
      std::fprintf(
          stderr, "swarmform: %s run %ld (%s): t = %.0f of %.0f s simulated, %.0f s wall\n",
          sc.name.c_str(), run, to_string(policy_kind), t, sc.simulation.time_limit_s, wall);
      std::fflush(stderr);
    });
  } else {
    out.result = sim.run();
  }
  if (writer) writer->finish();
  for (const auto& probe : probes) probe->finish(sim, out.result, out.probes);
  const SwarmState& st = sim.state();
  for (std::size_t r = 0; r < st.size(); ++r) out.final_positions.push_back(st.position(r));
  const PolicyRunMetrics metrics = policy->run_metrics();
  out.assignment_cost_m2 = metrics.assignment_cost_m2;
  out.solve_time_s = metrics.solve_time_s;
  return out;
}

namespace {
/// The record's FormationChange of a run with [motion] or [reorganise]; empty otherwise.
std::optional<reports::FormationChange> formation_change(const Scenario& sc,
                                                         const SimulationResult& res) {
  const bool motion = sc.simulation.motion.any();
  if (!motion && !sc.simulation.reorganise.any()) return std::nullopt;
  reports::FormationChange c;
  c.kind = motion ? "motion" : "reorganise";
  // From the event's outputs, read by core's typed readers (core/moving_formation.hpp,
  // core/reorganise.hpp).
  if (motion) {
    const MovingFormationSummary m = moving_formation_summary(res.events);
    c = {.kind = c.kind,
         .time_s = m.start_s,
         .end_s = m.end_s,
         .settle_s = m.settle_s,
         .worst_settle_s = m.worst_settle_s,
         .settled_mean_m = m.settled_mean_m,
         .settled_max_m = m.settled_max_m,
         .moving_max_m = m.moving_max_m,
         .lost = m.lost};
  } else {
    c.time_s = c.end_s = reorganise_outputs(res.events).time_s;
  }
  if (res.outcome.converged() && std::isfinite(c.end_s))
    c.reconvergence_s = res.outcome.convergence_time_s - c.end_s;
  return c;
}

/// The process's peak resident set [MiB] (Linux /proc/self/status VmHWM); NaN elsewhere.
double peak_rss_mb() {
  std::FILE* f = std::fopen("/proc/self/status", "r");
  if (!f) return reports::kUndefined;
  char line[256];
  double kb = reports::kUndefined;
  while (std::fgets(line, sizeof line, f))
    if (std::sscanf(line, "VmHWM: %lf kB", &kb) == 1) break;
  std::fclose(f);
  return kb / 1024.0;
}
/// Resets VmHWM to the current resident set (Linux >= 4.0: "5" > /proc/self/clear_refs).
void reset_peak_rss() {
  if (std::FILE* f = std::fopen("/proc/self/clear_refs", "w")) {
    std::fputs("5", f);
    std::fclose(f);
  }
}
}  // namespace

RunRecord execute_task(const Scenario& sc, const Task& task, std::uint64_t campaign_seed,
                       double reference_optimal_s, const TaskOptions& options) {
  if (options.own_peak_memory) reset_peak_rss();
  auto t0 = Clock::now();
  RunRecord r;
  r.sweep = sc.sweep;
  r.scenario = sc.name;
  r.run = task.run;
  r.seed = run_seed(sc, task.run, campaign_seed);
  r.campaign_seed = campaign_seed;
  r.baseline = sc.pairing == Pairing::None && sc.policy != PolicyKind::Optimal ? "" : sc.baseline;
  const PolicyKind measured = task.reference ? PolicyKind::Optimal : sc.policy;
  r.policy = policy_label(sc, measured);
  // The record's own simulation; its paired optimal one below takes the same without the probes.
  SimulateOptions run_options{.trace = options.trace,
                              .progress = options.progress,
                              .probes = options.probes,
                              .step_threads = options.step_threads,
                              .share = options.share,
                              .cancel = options.cancel,
                              .events = options.events};
  const SimulationOutput main = simulate_run(sc, task.run, measured, campaign_seed, run_options);
  r.n = main.n;
  // The run events' outputs (the scenario's and the caller's), then the probes'.
  r.probes = main.result.events.values;
  r.probes.insert(r.probes.end(), main.probes.begin(), main.probes.end());
  r.columns = sc.formation_for(main.n).columns;
  r.steps = main.result.steps;
  r.wall_time_s = std::chrono::duration<double>(Clock::now() - t0).count();
  r.converged = main.result.outcome.converged();
  r.label = std::string(swarmform::to_string(main.result.outcome.label));
  r.convergence_time_s = r.converged ? main.result.outcome.convergence_time_s : reports::kUndefined;
  r.contacts = main.result.contacts;
  r.deepest_penetration_m = main.result.deepest_penetration_m;
  r.longest_path_m = main.result.longest_path_m;
  r.assignment_cost_m2 = main.assignment_cost_m2;
  r.solve_time_s = main.solve_time_s;
  r.change = formation_change(sc, main.result);
  double optimal_reconvergence = r.change && (task.reference || measured == PolicyKind::Optimal)
                                     ? r.change->reconvergence_s
                                     : reports::kUndefined;  // none, or another run's (reference)
  if (task.reference || measured == PolicyKind::Optimal) {
    r.optimal_time_s = r.convergence_time_s;
  } else if (sc.pairing == Pairing::Reference) {
    r.optimal_time_s = reference_optimal_s;
  } else if (sc.pairing == Pairing::Paired) {
    t0 = Clock::now();
    run_options.probes = {};
    const SimulationOutput opt =
        simulate_run(sc, task.run, PolicyKind::Optimal, campaign_seed, run_options);
    r.paired_wall_time_s = std::chrono::duration<double>(Clock::now() - t0).count();
    r.paired_steps = opt.result.steps;
    r.optimal_time_s = opt.result.outcome.converged() ? opt.result.outcome.convergence_time_s
                                                      : reports::kUndefined;
    r.assignment_cost_m2 = opt.assignment_cost_m2;
    r.solve_time_s = opt.solve_time_s;
    if (const auto c = formation_change(sc, opt.result)) optimal_reconvergence = c->reconvergence_s;
  }
  if (r.change) r.change->optimal_reconvergence_s = optimal_reconvergence;
  r.ratio = reports::defined(r.convergence_time_s) && reports::defined(r.optimal_time_s) &&
                    r.optimal_time_s > 0
                ? r.convergence_time_s / r.optimal_time_s
                : reports::kUndefined;
  r.peak_memory_mb = peak_rss_mb();
  return r;
}

void check_records_match(std::span<const RunRecord> records, std::span<const Scenario> scenarios,
                         std::uint64_t campaign_seed, const std::string& where,
                         const std::string& ours) {
  for (const RunRecord& r : records) {
    const std::string which =
        where + ": scenario '" + r.scenario + "' run " + std::to_string(r.run);
    if (r.campaign_seed && *r.campaign_seed != campaign_seed)
      throw std::runtime_error(
          which + " was made with campaign seed " + std::to_string(*r.campaign_seed) + ", " + ours +
          " has " + std::to_string(campaign_seed) + ": records of different seeds cannot be mixed");
    for (const Scenario& sc : scenarios) {
      if (sc.name != r.scenario) continue;
      const std::uint64_t seed = run_seed(sc, r.run, campaign_seed);
      if (r.seed != seed)
        throw std::runtime_error(which + " has run seed " + std::to_string(r.seed) + " but " +
                                 ours + " gives " + std::to_string(seed) +
                                 " (another campaign seed or runs.seed)");
      const int n = sc.robot_count(r.run, seed);
      const int columns = n > 0 ? sc.formation_for(n).columns : r.columns;
      if (r.n != n || r.columns != columns)
        throw std::runtime_error(
            which + " has n = " + std::to_string(r.n) + ", n_c = " + std::to_string(r.columns) +
            " but the scenario text (" + sc.source + ") gives n = " + std::to_string(n) +
            ", n_c = " + std::to_string(columns) +
            ": records of another scenario text cannot be mixed");
    }
  }
}

bool CampaignOptions::selects(long run) const {
  return (only_run < 0 || run == only_run) &&
         (runs.empty() || std::find(runs.begin(), runs.end(), run) != runs.end());
}

CampaignResult run_campaign(std::span<const Scenario> scenarios, const CampaignOptions& opt) {
  const auto t0 = Clock::now();
  CampaignResult result;
  const std::vector<Task> tasks = plan_tasks(scenarios, opt.quick);
  const int jobs = effective_jobs(opt.jobs);

  // Output folder and earlier records.
  ensure_folder(opt.out);
  if (opt.overwrite) remove_outputs(opt.out);  // no old table may sit beside the new records
  const std::filesystem::path jsonl = opt.out / "runs.jsonl";
  const std::string shard_text =
      std::to_string(opt.shard.index) + "/" + std::to_string(opt.shard.count);
  Manifest manifest = new_manifest(opt.seed, scenarios, shard_text, opt.command_line);
  manifest.study = opt.study;
  std::vector<RunRecord> existing;
  if (holds_records(opt.out)) {
    if (!opt.resume)
      throw std::runtime_error(
          "'" + (std::filesystem::exists(jsonl) ? jsonl : opt.out / "runs.csv").string() +
          "' already holds records: pass --resume to continue that campaign "
          "or --overwrite to start again (or choose another --out)");
    const std::string ours = "this command";
    if (const auto old = read_manifest(opt.out)) {
      check_compatible(*old, (opt.out / kManifestFileName).string(), opt.seed, manifest.scenarios,
                       ours);
      Manifest merged = *old;  // keep the scenarios of earlier invocations, add ours
      for (const ManifestScenario& s : manifest.scenarios) add_scenario(merged, s);
      manifest.scenarios = std::move(merged.scenarios);
    } else if (!opt.quiet) {
      std::fprintf(stderr,
                   "swarmform: warning: %s has no %s (written before swarmform recorded one): "
                   "only the records' seeds are checked\n",
                   opt.out.string().c_str(), kManifestFileName);
    }
    std::error_code ec;
    if (!std::filesystem::exists(jsonl, ec))
      throw std::runtime_error("'" + opt.out.string() +
                               "' holds runs.csv but no runs.jsonl: --resume continues from "
                               "runs.jsonl (pass --overwrite to start again, or choose another "
                               "--out)");
    RecordsFile file = read_records(jsonl);
    if (file.dropped_truncated_tail && !opt.quiet)
      std::fprintf(stderr,
                   "swarmform: %s: dropped an incomplete last line (interrupted write); that run "
                   "is redone\n",
                   jsonl.string().c_str());
    existing = canonical(std::move(file.records));
    // The records themselves must agree too (a folder without a manifest, or a hand-edited one):
    // their campaign seed, and the run seed, robot count and columns this campaign would give.
    check_records_match(existing, scenarios, opt.seed, jsonl.string(), ours);
  }
  write_manifest(opt.out, manifest);  // before the first record: no record without identity
  // The CSV's sweep columns: this campaign's swept keys and those of the kept records.
  std::vector<std::string> first_keys;
  for (const Scenario& sc : scenarios)
    for (const auto& [k, v] : sc.sweep)
      if (std::find(first_keys.begin(), first_keys.end(), k) == first_keys.end())
        first_keys.push_back(k);
  const std::vector<std::string> sweep_keys = sweep_keys_of(existing, first_keys);
  std::vector<std::string> declared_probe_keys;
  for (const ProbeFactory& f : opt.probes)
    declared_probe_keys.insert(declared_probe_keys.end(), f.keys.begin(), f.keys.end());
  for (const EventFactory& f : opt.events)
    declared_probe_keys.insert(declared_probe_keys.end(), f.keys.begin(), f.keys.end());
  const std::vector<std::string> probe_keys = probe_keys_of(existing, declared_probe_keys);
  // canonical; repairs a CSV/JSONL mismatch
  write_records(opt.out, existing, sweep_keys, probe_keys);
  std::map<std::tuple<std::string, std::string, long>, const RunRecord*> done;
  for (const RunRecord& r : existing) done[{r.scenario, r.policy, r.run}] = &r;
  result.reused = static_cast<long>(existing.size());

  auto key_of = [&](const Task& t) {
    const Scenario& sc = scenarios[t.scenario];
    return std::tuple<std::string, std::string, long>{
        sc.name, policy_label(sc, t.reference ? PolicyKind::Optimal : sc.policy), t.run};
  };
  auto mine = [&](const Task& t) {
    return static_cast<int>(t.index % opt.shard.count) == opt.shard.index - 1 && opt.selects(t.run);
  };

  // Which tasks to run, which references are needed.
  std::vector<std::size_t> phase1, phase2;
  std::vector<double> reference(scenarios.size(), reports::kUndefined);
  std::vector<char> reference_needed(scenarios.size(), 0), reference_known(scenarios.size(), 0);
  for (const Task& t : tasks) {
    if (t.reference) {
      auto it = done.find(key_of(t));
      if (it != done.end()) {
        reference[t.scenario] = it->second->convergence_time_s;
        reference_known[t.scenario] = 1;
      }
    }
  }
  for (const Task& t : tasks) {
    if (done.count(key_of(t))) continue;
    if (t.reference) {
      if (mine(t)) reference_needed[t.scenario] = 1;
      continue;
    }
    if (!mine(t)) continue;
    phase2.push_back(t.index);
    if (scenarios[t.scenario].pairing == Pairing::Reference && !reference_known[t.scenario])
      reference_needed[t.scenario] = 1;
  }
  for (const Task& t : tasks)
    if (t.reference && reference_needed[t.scenario] && !reference_known[t.scenario])
      phase1.push_back(t.index);
  auto longest_first = [&](std::vector<std::size_t>& v) {
    std::stable_sort(v.begin(), v.end(), [&](std::size_t a, std::size_t b) {
      if (tasks[a].cost != tasks[b].cost) return tasks[a].cost > tasks[b].cost;
      return a < b;
    });
  };
  longest_first(phase1);
  longest_first(phase2);
  // --resume --trace: a run already recorded is not re-run, so it is not traced either; say so
  // (issue 37: a finished campaign wrote no trace and said nothing).
  if (!opt.trace.dir.empty()) {
    std::string kept;
    long count = 0;
    for (const Task& t : tasks)
      if (mine(t) && opt.trace.traces(t.run) && done.count(key_of(t))) {
        if (++count <= 5)
          kept += std::string(count > 1 ? ", " : "") + std::get<0>(key_of(t)) + " run " +
                  std::to_string(t.run) + " " + std::get<1>(key_of(t));
      }
    if (count > 0)
      std::fprintf(stderr,
                   "swarmform: note: %ld run(s) to trace are already recorded in %s (%s%s): "
                   "--resume does not re-run them, so no trace is written for them; trace one "
                   "with `swarmform run SCENARIO --run I --trace DIR --out ANOTHER_FOLDER`\n",
                   count, opt.out.string().c_str(), kept.c_str(), count > 5 ? ", ..." : "");
  }
  long total = static_cast<long>(phase2.size());
  for (std::size_t k : phase1) total += mine(tasks[k]) ? 1 : 0;

  RecordAppender appender(opt.out, sweep_keys, probe_keys);
  std::mutex commit_mutex;
  std::vector<RunRecord> fresh;
  ProgressLine progress(total, "runs", opt.quiet);
  long committed = 0;
  bool stopped = false;
  auto commit = [&](const Task& t, RunRecord r, bool record) -> bool {
    std::lock_guard lock(commit_mutex);
    if (stopped) return false;  // "killed": in-flight results are lost
    if (t.reference) reference[t.scenario] = r.convergence_time_s;
    if (record) {
      if (!r.converged)
        r.replay = opt.replay
                       ? opt.replay(scenarios[t.scenario], t.run)
                       : replay_command(scenarios[t.scenario], t.run, opt.seed, opt.rules_option);
      appender.append(r);
      fresh.push_back(std::move(r));
      ++committed;
      progress.tick(committed);
      if (opt.on_record) opt.on_record(committed, total);
      if (opt.stop_after_records >= 0 && committed >= opt.stop_after_records) {
        stopped = true;
        return false;
      }
    }
    return true;
  };
  // Threads inside each run's step: a phase's runs share the workers, and the last ones in
  // flight take those the others freed (StepThreadShare, campaign.hpp).
  StepThreadShare share1(jobs, phase1.size()), share2(jobs, phase2.size());
  const auto task_options = [&](const TraceOptions* trace, const StepThreadShare& share) {
    return TaskOptions{.trace = trace,
                       .own_peak_memory = jobs == 1,
                       .progress = !opt.quiet,
                       .probes = opt.probes,
                       .step_threads = share.threads(),
                       .share = &share,
                       .cancel = opt.cancel,
                       .events = opt.events};
  };
  run_parallel(jobs, phase1, [&](std::size_t k) {
    const Task& t = tasks[k];
    // A reference computed only because a local run needs it (another shard owns it, or
    // --run I with I > 0) is not traced: it is not a run this command was asked for.
    RunRecord r = execute_task(scenarios[t.scenario], t, opt.seed, reports::kUndefined,
                               task_options(mine(t) ? &opt.trace : nullptr, share1));
    share1.run_finished();
    return commit(t, std::move(r), mine(t));
  });
  if (!stopped)
    run_parallel(jobs, phase2, [&](std::size_t k) {
      const Task& t = tasks[k];
      RunRecord r = execute_task(scenarios[t.scenario], t, opt.seed, reference[t.scenario],
                                 task_options(&opt.trace, share2));
      share2.run_finished();
      return commit(t, std::move(r), true);
    });
  result.computed = committed;
  result.stopped = stopped;
  std::vector<RunRecord> all = existing;
  all.insert(all.end(), fresh.begin(), fresh.end());
  result.records = canonical(std::move(all));
  if (!stopped) {
    write_records(opt.out, result.records, sweep_keys, probe_keys);
    manifest.end_time = utc_now();
    write_manifest(opt.out, manifest);
  }
  result.manifest = std::move(manifest);
  result.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return result;
}

}  // namespace swarmform::experiments
