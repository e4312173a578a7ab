// BM_LocalUpdate/<N>: cost of one robot's goal update of the local method (Algorithm 3,
// including the V_l sensing capture), in ns per robot-update, on the random-disc scenario of
// solvers/local/local_run.hpp (n_c = 10, d = 1.4 m). The swarm is first simulated for 5 s so
// that links, statuses and indicators are those of a running formation, then every robot is
// sensed and updated once per iteration.
//
// Issue 10: BM_LocalUpdate/10000 added, and the counters
//   neighbours         the mean number of robots in V_l when the iterations start;
//   neighbours_joined  the same over the robots that have joined the formation;
//   outside            the fraction of updates made by robots outside the formation, which
//                      capture nothing (they only head for p_clos, LocalPolicy::sense).
// The cost of a joined robot's update follows its neighbour count, not N
// (solvers/local/README.md, "Performance").
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "swarmform/core/rng.hpp"
#include "swarmform/core/seed_streams.hpp"
#include "swarmform/core/simulation.hpp"
#include "swarmform/local/local_policy.hpp"
#include "swarmform/local/local_run.hpp"

namespace {

using namespace swarmform;
using namespace swarmform::local;

void BM_LocalUpdate(benchmark::State& bench) {
  LocalRunSpec spec;
  spec.robots = static_cast<int>(bench.range(0));
  spec.columns = 10;
  spec.seed = 7;
  spec.radius_m = std::max(disc_radius_floor(spec.robots, spec.min_separation_m), 12.0);
  const FormationSpace fs(formation_of(spec));
  SimulationParams sim;
  LocalPolicy policy(spec.local, spec.spacing_m);
  Simulation s(fs, sim, disc_start(fs, spec), policy,
               derive_seed(spec.seed, seed_stream::kLocalRunSimulation));
  while (s.time() < 5.0) s.step();
  const PolicyContext ctx(s);
  std::vector<int> ids;
  double seen = 0;
  double seen_inside = 0, inside = 0;
  for (int r = 0; r < spec.robots; ++r) {
    ctx.neighbours_within(r, policy.sensing_radius(), ids);
    seen += static_cast<double>(ids.size());
    if (policy.vars(r).has_desired) {
      seen_inside += static_cast<double>(ids.size());
      inside += 1;
    }
  }
  const long outside_before = policy.decisions().outside;
  PolicyWriter out(s.mutable_state(), s.formation());
  for (auto _ : bench) {
    for (int r = 0; r < spec.robots; ++r) {
      policy.sense(r, ctx);
      policy.update(r, ctx, out);
    }
    policy.end_of_updates(ctx, out);
    benchmark::ClobberMemory();
  }
  bench.SetItemsProcessed(bench.iterations() * spec.robots);
  bench.counters["neighbours"] = seen / spec.robots;
  bench.counters["neighbours_joined"] = inside > 0 ? seen_inside / inside : 0.0;
  bench.counters["outside"] = static_cast<double>(policy.decisions().outside - outside_before) /
                              (static_cast<double>(bench.iterations()) * spec.robots);
  // Seconds per robot-update (printed with an SI prefix, e.g. "850n" = 850 ns).
  bench.counters["s_per_robot_update"] =
      benchmark::Counter(static_cast<double>(bench.iterations()) * spec.robots,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

}  // namespace

BENCHMARK(BM_LocalUpdate)->Arg(200)->Arg(1000)->Arg(10000)->Unit(benchmark::kMicrosecond);

namespace {

// BM_LocalStep/<N>/<threads>: one physics step of the local method's whole run (policy
// instants, neighbour lists, movement, contacts, convergence test) with `threads` threads
// inside the step (Simulation::set_threads; the instants concurrent, GoalPolicy::
// begin_concurrent_instants), in s per robot-step. The square formation of the scaling
// sweep (n_c = ceil(sqrt(N)), d = 1.4 m) from its constant-density disc start, the engine's
// tied schedule (every robot senses and updates in one step of twelve) or the text's random
// phases (N/12 robots per step). Each iteration is twelve steps, one update period, so every
// robot updates once per iteration; a fixed 24 iterations from 5 s into the run (5-7.4 s), so
// that every thread count measures the same steps (the cost of a step grows as robots join).
// 10,000 robots only: a 50,000-robot set-up (5 s simulated) would add minutes to every
// ci/nightly repetition; the 50,000-robot figures of docs/notes/2026-12-25-scale-sweep.md
// were taken with ->Args({50000, T}) added by hand.
void local_step(benchmark::State& bench, RuleChoice phase) {
  const int n = static_cast<int>(bench.range(0));
  const int threads = static_cast<int>(bench.range(1));
  LocalRunSpec spec;
  spec.robots = n;
  spec.columns = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
  spec.seed = 7;
  spec.min_separation_m = 0.8;
  spec.radius_m = 0.5 * std::sqrt(static_cast<double>(n) / 0.35);  // scaling-square's disc
  const FormationSpace fs(formation_of(spec));
  SimulationParams sim;
  sim.update_phase = phase;
  LocalPolicy policy(spec.local, spec.spacing_m);
  Simulation s(fs, sim, disc_start(fs, spec), policy,
               derive_seed(spec.seed, seed_stream::kLocalRunSimulation));
  s.set_threads(threads);
  while (s.time() < 5.0) s.step();
  const long concurrent_before = s.concurrent_instant_steps();
  for (auto _ : bench) {
    for (int k = 0; k < 12; ++k) s.step();
  }
  bench.SetItemsProcessed(bench.iterations() * 12 * n);
  bench.counters["concurrent_steps"] =
      static_cast<double>(s.concurrent_instant_steps() - concurrent_before) /
      static_cast<double>(bench.iterations());
  bench.counters["s_per_robot_step"] =
      benchmark::Counter(static_cast<double>(bench.iterations()) * 12 * n,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_LocalStep(benchmark::State& bench) { local_step(bench, RuleChoice::Engine); }
void BM_LocalStepRandomPhases(benchmark::State& bench) { local_step(bench, RuleChoice::Text); }

// Both schedules on the same arguments: 10,000 robots, one and two threads, 24 iterations.
void local_step_args(benchmark::internal::Benchmark* b) {
  b->ArgNames({"robots", "threads"})
      ->Args({10000, 1})
      ->Args({10000, 2})
      ->Iterations(24)
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
}

}  // namespace

BENCHMARK(BM_LocalStep)->Apply(local_step_args);
BENCHMARK(BM_LocalStepRandomPhases)->Apply(local_step_args);
