// Movement-step and neighbour-search benchmarks on the reference scenarios of
// shared/bench/reference-scenarios.md (same builders as tests and CLI: movement_scenarios.hpp).
//
// BM_MovementStep/<scenario>/<N>: one iteration runs the scenario's reference number of steps
// from a fresh start (set-up excluded) and reports ns_per_robot_step = CPU time / (N x steps),
// single thread. BM_MovementStep20/...: the same with at most 20 ORCA neighbours;
// BM_MovementStepCgal/...: the same with the CGAL kd-tree building the Verlet lists.
// BM_MovementStepThreads/<scenario>/<N>/<threads>: the same loop with the step split across
// `threads` threads (Simulation::set_threads), timed in wall-clock time (the CPU time of one
// thread says nothing about a parallel step); ns_per_robot_step = wall time / (N x steps). The
// speed-up is the ratio of the /1 and /2 medians of one run (docs/notes/
// 2026-12-25-threaded-step.md).
// BM_MovementStepLayout/formation/<N>/<columns|packed>: BM_MovementStep with the neighbours read
// from the columns or from the packed copy (Simulation::set_packed_min_robots; the same bits).
// BM_NeighbourBuildQuery/<grid|cgal>/<scenario>/<N>: build the index over the start positions
// and answer one radius query (3.3 m: ORCA distance + skin) per robot.
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <chrono>
#include <cstdint>
#include <ctime>
#include <string>

#include "swarmform/core/movement_scenarios.hpp"
#include "swarmform/core/neighbours.hpp"

using namespace swarmform;

namespace {

// Thread CPU time [s] (the reference protocol measures CPU time of the loop).
double thread_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

void movement_step(benchmark::State& state, const std::string& scenario, int robots,
                   int max_neighbours, NeighbourBackend backend = NeighbourBackend::Grid,
                   std::size_t packed_min_robots = kPackedMinRobots) {
  const MovementScenario sc = movement_scenario(scenario, robots, 1);
  const FormationSpace fs{FormationDef{}};
  SimulationParams p;
  p.orca_max_neighbours = max_neighbours;
  p.neighbour_backend = backend;
  p.time_limit_s = 1e6;
  long robot_steps = 0;
  double loop_cpu_s = 0.0;
  for (auto _ : state) {
    state.PauseTiming();
    WorldGoalPolicy policy(sc.goals);
    auto sim = std::make_unique<Simulation>(fs, p, sc.initial, policy, 1);
    sim->set_packed_min_robots(packed_min_robots);
    state.ResumeTiming();
    const double t0 = thread_cpu_s();
    for (long s = 0; s < sc.steps; ++s) sim->step();
    loop_cpu_s += thread_cpu_s() - t0;
    benchmark::DoNotOptimize(sim->state().x.data());
    state.PauseTiming();
    sim.reset();
    state.ResumeTiming();
    robot_steps += sc.steps * robots;
  }
  // Plain number in ns (not a rate), so the JSON and console values read the same.
  state.counters["ns_per_robot_step"] = loop_cpu_s * 1e9 / static_cast<double>(robot_steps);
  state.counters["steps"] = static_cast<double>(sc.steps);
}

void movement_step_threads(benchmark::State& state, const std::string& scenario, int robots,
                           int threads) {
  const MovementScenario sc = movement_scenario(scenario, robots, 1);
  const FormationSpace fs{FormationDef{}};
  SimulationParams p;
  p.time_limit_s = 1e6;
  const tbb::global_control allow(tbb::global_control::max_allowed_parallelism,
                                  static_cast<std::size_t>(threads));
  long robot_steps = 0;
  double loop_wall_s = 0.0;
  for (auto _ : state) {
    WorldGoalPolicy policy(sc.goals);
    auto sim = std::make_unique<Simulation>(fs, p, sc.initial, policy, 1);
    sim->set_threads(threads);
    const auto t0 = std::chrono::steady_clock::now();
    for (long s = 0; s < sc.steps; ++s) sim->step();
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    loop_wall_s += wall;
    state.SetIterationTime(wall);
    benchmark::DoNotOptimize(sim->state().x.data());
    robot_steps += sc.steps * robots;
  }
  state.counters["ns_per_robot_step"] = loop_wall_s * 1e9 / static_cast<double>(robot_steps);
  state.counters["threads"] = threads;
}

void neighbour_build_query(benchmark::State& state, NeighbourBackend backend,
                           const std::string& scenario, int robots) {
  const MovementScenario sc = movement_scenario(scenario, robots, 1);
  std::vector<double> xs, ys;
  for (const Vec2& p : sc.initial.positions) xs.push_back(p.x), ys.push_back(p.y);
  auto index = make_neighbour_index(backend);
  std::vector<int> out;
  out.reserve(256);
  long found = 0;
  double cpu_s = 0.0;
  for (auto _ : state) {
    const double t0 = thread_cpu_s();
    index->build(xs, ys, 3.3);
    for (int r = 0; r < robots; ++r) {
      index->query_radius({xs[r], ys[r]}, 3.3, out);
      found += static_cast<long>(out.size());
    }
    cpu_s += thread_cpu_s() - t0;
  }
  benchmark::DoNotOptimize(found);
  state.counters["ns_per_robot"] = cpu_s * 1e9 / (static_cast<double>(state.iterations()) * robots);
}

const int kSizes[] = {50, 200, 1000, 5000, 10000};

int register_all() {
  for (const char* sc : {"formation", "circle"}) {
    for (int n : kSizes) {
      const std::string s = sc;
      benchmark::RegisterBenchmark(("BM_MovementStep/" + s + "/" + std::to_string(n)).c_str(),
                                   [=](benchmark::State& st) { movement_step(st, s, n, 10); })
          ->Unit(benchmark::kMillisecond);
      benchmark::RegisterBenchmark(
          ("BM_MovementStepCgal/" + s + "/" + std::to_string(n)).c_str(),
          [=](benchmark::State& st) { movement_step(st, s, n, 10, NeighbourBackend::CgalKdTree); })
          ->Unit(benchmark::kMillisecond);
      benchmark::RegisterBenchmark(("BM_MovementStep20/" + s + "/" + std::to_string(n)).c_str(),
                                   [=](benchmark::State& st) { movement_step(st, s, n, 20); })
          ->Unit(benchmark::kMillisecond);
      for (NeighbourBackend b : {NeighbourBackend::Grid, NeighbourBackend::CgalKdTree})
        benchmark::RegisterBenchmark(
            ("BM_NeighbourBuildQuery/" + std::string(to_string(b)) + "/" + s + "/" +
             std::to_string(n))
                .c_str(),
            [=](benchmark::State& st) { neighbour_build_query(st, b, s, n); })
            ->Unit(benchmark::kMicrosecond);
    }
  }
  // The movement step's two layouts for neighbour reads (Simulation::set_packed_min_robots):
  // from the columns and from the packed copy, single thread, the same bits.
  for (int n : {10000, 50000})
    for (const char* layout : {"columns", "packed"}) {
      const std::size_t min = std::string(layout) == "packed" ? 0 : SIZE_MAX;
      benchmark::RegisterBenchmark(
          ("BM_MovementStepLayout/formation/" + std::to_string(n) + "/" + layout).c_str(),
          [=](benchmark::State& st) {
            movement_step(st, "formation", n, 10, NeighbourBackend::Grid, min);
          })
          ->Unit(benchmark::kMillisecond);
    }
  for (int n : {10000})
    for (int threads : {1, 2})
      benchmark::RegisterBenchmark(
          ("BM_MovementStepThreads/formation/" + std::to_string(n) + "/" + std::to_string(threads))
              .c_str(),
          [=](benchmark::State& st) { movement_step_threads(st, "formation", n, threads); })
          ->UseManualTime()
          ->Unit(benchmark::kMillisecond);
  return 0;
}
const int registered = register_all();

}  // namespace
