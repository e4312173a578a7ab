// BM_Campaign/every10th: the end-to-end benchmark, a mini `swarmform reproduce`: every
// simulation of the default campaign's runs whose index is a multiple of 10 (the reference runs,
// the measured runs and their paired optimal baselines; 3-4 s of CPU), built by the same
// scenario and task functions as the CLI (builtin.hpp, campaign.hpp), one thread, no I/O.
// Deterministic: the same tasks and seeds every iteration. (The --quick subset is only
// ~0.15 s, too short to measure steadily in one iteration.) Counters (per CPU second of the loop):
// runs_per_s = simulations per second, robot_steps_per_s = robots x physics steps per second.
#include <benchmark/benchmark.h>

#include <vector>

#include "swarmform/experiments/builtin.hpp"
#include "swarmform/experiments/campaign.hpp"

namespace {

using namespace swarmform;
using namespace swarmform::experiments;

/// One simulation of the mini-campaign.
struct Job {
  std::size_t scenario;
  long run;
  PolicyKind policy;
};

void BM_Campaign(benchmark::State& state) {
  const std::vector<Scenario> scenarios = reproduce_scenarios();
  std::vector<Job> jobs;
  for (const Task& t : plan_tasks(scenarios, /*quick=*/false)) {
    if (!t.reference && t.run % 10 != 0) continue;
    const Scenario& s = scenarios[t.scenario];
    if (t.reference) {
      jobs.push_back({t.scenario, t.run, PolicyKind::Optimal});
      continue;
    }
    jobs.push_back({t.scenario, t.run, s.policy});
    if (s.pairing == Pairing::Paired && s.policy != PolicyKind::Optimal)
      jobs.push_back({t.scenario, t.run, PolicyKind::Optimal});
  }
  long robot_steps = 0;
  for (auto _ : state) {
    for (const Job& j : jobs) {
      const SimulationOutput out =
          simulate_run(scenarios[j.scenario], j.run, j.policy, kDefaultCampaignSeed);
      robot_steps += static_cast<long>(out.n) * out.result.steps;
      benchmark::DoNotOptimize(out.result.end_time_s);
    }
  }
  const double runs = static_cast<double>(state.iterations()) * static_cast<double>(jobs.size());
  state.counters["runs_per_s"] = benchmark::Counter(runs, benchmark::Counter::kIsRate);
  state.counters["robot_steps_per_s"] =
      benchmark::Counter(static_cast<double>(robot_steps), benchmark::Counter::kIsRate);
}

}  // namespace

BENCHMARK(BM_Campaign)->Name("BM_Campaign/every10th")->Unit(benchmark::kMillisecond);
