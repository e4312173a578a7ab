// The local method allocates nothing per update once a run has started: a counting
// operator new, armed only on this thread while the simulation steps.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "swarmform/local/local_run.hpp"

namespace {
thread_local bool g_armed = false;
std::atomic<long> g_allocations{0};
}  // namespace

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t size) {
  if (g_armed) {
    g_allocations.fetch_add(1, std::memory_order_relaxed);
    if (std::getenv("SWARMFORM_TRAP_ALLOC")) __builtin_trap();
  }
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

using namespace swarmform;

TEST(LocalAllocation, NoHeapAllocationPerUpdateAfterStart) {
  for (int columns : {4, 10}) {
    local::LocalRunSpec spec;
    spec.robots = 60;
    spec.columns = columns;
    spec.radius_m = 9.0;
    spec.seed = 77;
    const FormationSpace fs(local::formation_of(spec));
    const InitialConfiguration init = local::disc_start(fs, spec);
    local::LocalPolicy policy(spec.local, spec.spacing_m);
    Simulation sim(fs, SimulationParams{}, init, policy, spec.seed);
    for (int s = 0; s < 12; ++s) sim.step();  // first sensing round of every robot
    g_allocations = 0;
    g_armed = true;
    for (int s = 0; s < 120 * 20; ++s) sim.step();  // 20 s: joining, links, status changes
    g_armed = false;
    EXPECT_EQ(g_allocations.load(), 0) << "n_c = " << columns;
    EXPECT_GT(sim.result().goal_changes, 0);
  }
}
