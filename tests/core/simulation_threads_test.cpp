// The threaded step (Simulation::set_threads, core/README.md "Determinism"): the same bits for
// any number of threads and any split of the robots into chunks, checked against the
// sequential step (the truth: one chunk is the code path every record so far was made with)
// by the full state hash after every step, on scenarios that exercise every gathered result:
// crowds with contacts (the contact candidates concatenated across chunks), Verlet rebuilds
// (the lists gathered in chunk order), chord moves, and faults (absent, stopped and joining
// robots). A race on a shared column or a reduction in completion order shows up as a hash
// that differs at some step.
#include <gtest/gtest.h>

#include <tbb/global_control.h>
#include <bit>
#include <cstdint>

#include <cstdint>
#include <stdexcept>
#include <vector>

#include "swarmform/core/movement_scenarios.hpp"
#include "swarmform/core/moving_formation.hpp"
#include "swarmform/core/reorganise.hpp"
#include "swarmform/core/simulation.hpp"

using namespace swarmform;

namespace {

FormationSpace default_formation() { return FormationSpace(FormationDef{}); }

struct Trace {
  std::vector<std::uint64_t> hashes;  // state_hash() after every step
  SimulationResult result;
  std::size_t chunks = 0;
};

/// `threads_at(step)`: the thread count from that step on (set_threads between steps).
template <class ThreadsAt>
Trace run(const MovementScenario& sc, const SimulationParams& p, long steps, ThreadsAt threads_at,
          int chunks_per_thread = 1) {
  WorldGoalPolicy policy(sc.goals);
  Simulation sim(default_formation(), p, sc.initial, policy, 11);
  Trace t;
  for (long s = 0; s < steps; ++s) {
    // min_robots 0: split even these small swarms; one chunk per thread, so the chunk counts
    // below are exactly the thread counts (the default of four per thread: DefaultChunking).
    sim.set_threads(threads_at(s), 0, chunks_per_thread);
    t.chunks = std::max(t.chunks, sim.step_chunks());
    sim.step();
    t.hashes.push_back(sim.state_hash());
  }
  t.result = sim.result();
  return t;
}

Trace run(const MovementScenario& sc, const SimulationParams& p, long steps, int threads,
          int chunks_per_thread = 1) {
  return run(
      sc, p, steps, [threads](long) { return threads; }, chunks_per_thread);
}

void expect_same(const Trace& a, const Trace& b, const char* what) {
  ASSERT_EQ(a.hashes.size(), b.hashes.size());
  for (std::size_t s = 0; s < a.hashes.size(); ++s) {
    ASSERT_EQ(a.hashes[s], b.hashes[s]) << what << ": the state differs after step " << s + 1;
  }
  EXPECT_EQ(a.result.contacts, b.result.contacts) << what;
  EXPECT_EQ(a.result.deepest_penetration_m, b.result.deepest_penetration_m) << what;
  EXPECT_EQ(a.result.residual_penetration_m, b.result.residual_penetration_m) << what;
  EXPECT_EQ(a.result.longest_path_m, b.result.longest_path_m) << what;
  // The events' outputs (faults.robots_taking_part, ...), bit for bit (NaN equals NaN).
  ASSERT_EQ(a.result.events.values.size(), b.result.events.values.size()) << what;
  for (std::size_t k = 0; k < a.result.events.values.size(); ++k) {
    EXPECT_EQ(a.result.events.values[k].first, b.result.events.values[k].first) << what;
    EXPECT_EQ(std::bit_cast<std::uint64_t>(a.result.events.values[k].second),
              std::bit_cast<std::uint64_t>(b.result.events.values[k].second))
        << what << ": " << a.result.events.values[k].first;
  }
}

/// 1 thread (the sequential path) against 2, 3 and 7 chunks.
void check_thread_counts(const MovementScenario& sc, const SimulationParams& p, long steps) {
  // 7 threads on a machine with fewer cores: allowed (TBB would otherwise cap and warn); the
  // chunks are what matters, whichever threads run them.
  const tbb::global_control allow(tbb::global_control::max_allowed_parallelism, 7);
  const Trace one = run(sc, p, steps, 1);
  ASSERT_EQ(one.chunks, 1u);
  for (int threads : {2, 3, 7}) {
    const Trace many = run(sc, p, steps, threads);
    ASSERT_EQ(many.chunks, static_cast<std::size_t>(threads));  // really split
    expect_same(one, many, threads == 2 ? "2 threads" : threads == 3 ? "3 threads" : "7 threads");
  }
}

}  // namespace

TEST(SimulationThreads, FormationCrowdSameStateAtEveryStep) {
  // formation-600: a dense start block driving to the column; contacts and rebuilds.
  const MovementScenario sc = formation_scenario(600, 3);
  const Trace one = run(sc, SimulationParams{}, 600, 1);
  EXPECT_GT(one.result.contacts, 0);  // the contact pairs are exercised
  check_thread_counts(sc, SimulationParams{}, 600);
}

TEST(SimulationThreads, CircleCrossingSameStateAtEveryStep) {
  // circle-400: antipodal goals, everybody meets in the middle (ORCA's hard cases, deep
  // contacts).
  const MovementScenario sc = movement_scenario("circle", 400, 5);
  const Trace one = run(sc, SimulationParams{}, sc.steps, 1);
  EXPECT_GT(one.result.contacts, 0);
  check_thread_counts(sc, SimulationParams{}, sc.steps);
}

TEST(SimulationThreads, EngineContactResponseSameStateAtEveryStep) {
  // The engine's swept moves (contact_response = Engine) are one serial pass in id order over
  // the candidates, which every chunking gathers in the same order. Invariant: a sweep stops at
  // the contact, so no pair ever overlaps by more than rounding (the push never acts).
  const MovementScenario sc = movement_scenario("circle", 400, 5);
  SimulationParams p;
  p.contact_response = RuleChoice::Engine;
  const Trace one = run(sc, p, sc.steps, 1);
  EXPECT_GT(one.result.contacts, 0);
  EXPECT_LT(one.result.deepest_penetration_m, 1e-9);
  check_thread_counts(sc, p, sc.steps);
}

TEST(SimulationThreads, FaultsSameStateAtEveryStep) {
  // Removed robots (absent from the lists), stopped ones (static discs: one-sided pushes),
  // late joiners and dropout, all inside the run.
  const MovementScenario sc = formation_scenario(500, 4);
  SimulationParams p;
  p.faults.remove_fraction = 0.1;
  p.faults.remove_at_s = 1.0;
  p.faults.stop_fraction = 0.1;
  p.faults.stop_at_s = 2.0;
  p.faults.join_fraction = 0.1;
  p.faults.join_at_s = 3.0;
  p.faults.dropout_probability = 0.2;
  const Trace one = run(sc, p, 720, 1);
  EXPECT_EQ(fault_outputs(one.result.events).robots_taking_part, 500 - 50 - 50);
  check_thread_counts(sc, p, 720);
}

TEST(SimulationThreads, DefaultChunkingSameStateAtEveryStep) {
  // The default split: kChunksPerThread chunks per thread, each its own task, taken by
  // whichever thread is idle (simple partitioner): who runs a chunk must not matter.
  const MovementScenario sc = formation_scenario(500, 4);
  SimulationParams p;
  p.faults.stop_fraction = 0.1;
  p.faults.stop_at_s = 2.0;
  p.faults.dropout_probability = 0.2;
  const Trace one = run(sc, p, 600, 1);
  const Trace two = run(sc, p, 600, 2, kChunksPerThread);
  ASSERT_EQ(two.chunks, 2u * kChunksPerThread);
  expect_same(one, two, "2 threads x kChunksPerThread chunks");
}

TEST(SimulationThreads, ChangingTheThreadCountMidRunChangesNothing) {
  // Any split at any step: 1, 3, 2, 5, 1 ... chunks switching every 37 steps.
  const MovementScenario sc = formation_scenario(400, 6);
  const tbb::global_control allow(tbb::global_control::max_allowed_parallelism, 5);
  const Trace one = run(sc, SimulationParams{}, 500, 1);
  const int pattern[] = {1, 3, 2, 5, 4};
  const Trace mixed =
      run(sc, SimulationParams{}, 500, [&](long s) { return pattern[(s / 37) % 5]; });
  EXPECT_EQ(mixed.chunks, 5u);
  expect_same(one, mixed, "mixed thread counts");
}

TEST(SimulationThreads, SmallSwarmsStaySequentialAndBadCountsAreRejected) {
  const MovementScenario sc = formation_scenario(200, 1);
  WorldGoalPolicy policy(sc.goals);
  Simulation sim(default_formation(), SimulationParams{}, sc.initial, policy, 1);
  sim.set_threads(2);  // 200 < kParallelMinRobots: no split
  EXPECT_EQ(sim.step_chunks(), 1u);
  sim.set_threads(2, 200);
  EXPECT_EQ(sim.step_chunks(), 2u * kChunksPerThread);
  sim.set_threads(2, 200, 1);
  EXPECT_EQ(sim.step_chunks(), 2u);
  sim.set_threads(1000, 0);  // never more chunks than robots
  EXPECT_EQ(sim.step_chunks(), 200u);
  sim.set_threads(1, 0);
  EXPECT_EQ(sim.step_chunks(), 1u);
  EXPECT_THROW(sim.set_threads(0), std::invalid_argument);
  EXPECT_THROW(sim.set_threads(1025), std::invalid_argument);
  EXPECT_THROW(sim.set_threads(2, 0, 0), std::invalid_argument);
  EXPECT_THROW(sim.set_threads(2, 0, 65), std::invalid_argument);
}

namespace {

/// The state hash after every step with the movement step reading neighbours from the packed
/// copy (packed_min_robots 0) or from the columns (SIZE_MAX), on `threads` threads.
Trace run_layout(const MovementScenario& sc, const SimulationParams& p, long steps, bool packed,
                 int threads) {
  WorldGoalPolicy policy(sc.goals);
  Simulation sim(default_formation(), p, sc.initial, policy, 11);
  sim.set_packed_min_robots(packed ? 0 : SIZE_MAX);
  sim.set_threads(threads, 0, 1);
  Trace t;
  for (long s = 0; s < steps; ++s) {
    sim.step();
    t.hashes.push_back(sim.state_hash());
  }
  t.result = sim.result();
  return t;
}

}  // namespace

TEST(SimulationLayout, PackedNeighbourReadsSameStateAtEveryStep) {
  // The packed copy (Simulation::set_packed_min_robots) is a memory layout only: against the
  // columns (the path every record so far was made with) on a crowd with contacts and
  // rebuilds, an antipodal crossing (ORCA's LP on most robots) and faults (stopped robots:
  // one-sided pushes; removed and joining ones), sequential and on three chunks.
  const tbb::global_control allow(tbb::global_control::max_allowed_parallelism, 3);
  SimulationParams faults;
  faults.faults.remove_fraction = 0.1;
  faults.faults.remove_at_s = 1.0;
  faults.faults.stop_fraction = 0.1;
  faults.faults.stop_at_s = 2.0;
  faults.faults.join_fraction = 0.1;
  faults.faults.join_at_s = 3.0;
  faults.faults.dropout_probability = 0.2;
  const MovementScenario crowd = formation_scenario(600, 3);
  const MovementScenario circle = movement_scenario("circle", 400, 5);
  const MovementScenario faulty = formation_scenario(500, 4);
  struct Case {
    const MovementScenario* sc;
    SimulationParams p;
    long steps;
    const char* what;
  };
  for (const Case& c : {Case{&crowd, SimulationParams{}, 600, "formation-600"},
                        Case{&circle, SimulationParams{}, circle.steps, "circle-400"},
                        Case{&faulty, faults, 720, "faults"}}) {
    const Trace columns = run_layout(*c.sc, c.p, c.steps, false, 1);
    EXPECT_GT(columns.result.contacts, 0) << c.what;
    for (int threads : {1, 3}) {
      const Trace packed = run_layout(*c.sc, c.p, c.steps, true, threads);
      expect_same(columns, packed, c.what);
    }
  }
}
