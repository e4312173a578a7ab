// The local method allocates nothing per update once a run has started: a counting
// operator new, armed only on this thread while the simulation steps.
#include <gtest/gtest.h>

#include "../../support/counting_allocator.hpp"
#include "swarmform/local/local_run.hpp"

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
    counting_allocator::allocations = 0;
    counting_allocator::armed = true;
    for (int s = 0; s < 120 * 20; ++s) sim.step();  // 20 s: joining, links, status changes
    counting_allocator::armed = false;
    EXPECT_EQ(counting_allocator::allocations.load(), 0) << "n_c = " << columns;
    EXPECT_GT(sim.result().goal_changes, 0);
  }
}
