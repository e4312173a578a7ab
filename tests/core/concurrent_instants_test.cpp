// Concurrent policy instants (GoalPolicy::begin_concurrent_instants, core/src/policy_instants.cpp):
// a policy that keeps the concurrency contract sees, instant for instant, what it sees one by
// one. The truth is the sequential path (one chunk: every instant in (instant, kind, robot)
// order). The policy below makes every instant's result depend on what it read: a robot's
// value is a hash of its old value and of the values it sensed, in order, and its goal follows
// the value, so one read taken before or after the wrong write changes the value, then the
// goal, then the state hash at that step. Its sequential runs are checked to contain such
// same-step reads (a sensed value written earlier in the same physics step), so the levels are
// exercised, not only instants that never meet.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "swarmform/core/movement_scenarios.hpp"
#include "swarmform/core/simulation.hpp"

using namespace swarmform;

namespace {

std::uint64_t mix(std::uint64_t h, std::uint64_t v) {
  h ^= v + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2);
  h *= 0xff51afd7ed558ccdULL;
  return h ^ (h >> 33);
}

/// Keeps the contract: sense(r) reads the values of the robots neighbours_within() returns and
/// writes r's capture; update(r) reads r's value and capture and writes r's value and goal.
class RelayPolicy final : public GoalPolicy {
 public:
  explicit RelayPolicy(bool offer) : offer_(offer) {}
  double sensing_radius() const override { return 2.5; }
  void initialise(const PolicyContext& ctx, PolicyWriter& out) override {
    const std::size_t n = ctx.state().size();
    value_.resize(n);
    capture_.assign(n, 0);
    written_at_.assign(n, -1);
    for (std::size_t r = 0; r < n; ++r) {
      value_[r] = mix(0, r);
      out.set_goal(static_cast<int>(r), goal_of(value_[r]));
    }
  }
  void sense(int r, const PolicyContext& ctx) override { capture(r, ctx, ids_, same_step_); }
  void update(int r, const PolicyContext& ctx, PolicyWriter& out) override { decide(r, ctx, out); }
  bool begin_concurrent_instants(int lanes, const PolicyContext&) override {
    if (!offer_) return false;
    lane_ids_.resize(static_cast<std::size_t>(lanes));
    lane_same_.resize(static_cast<std::size_t>(lanes), 0);
    if (calls_.size() < static_cast<std::size_t>(lanes))
      calls_.resize(static_cast<std::size_t>(lanes), 0);
    return true;
  }
  void concurrent_instant(int r, bool sense, bool update, const PolicyContext& ctx,
                          PolicyWriter& out, int lane) override {
    const auto l = static_cast<std::size_t>(lane);
    ++calls_[l];
    if (sense) capture(r, ctx, lane_ids_[l], lane_same_[l]);
    if (update) decide(r, ctx, out);
  }
  void end_concurrent_instants(const PolicyContext&) override {
    for (long& s : lane_same_) {
      same_step_ += s;
      s = 0;
    }
  }

  std::vector<std::uint64_t> value_;
  long same_step_ = 0;  // sensed values written earlier in the same physics step
  long concurrent_calls() const {
    long c = 0;
    for (long k : calls_) c += k;
    return c;
  }

 private:
  static Place goal_of(std::uint64_t v) {
    return {static_cast<int>(v % 4), static_cast<int>((v >> 8) % 6)};
  }
  void capture(int r, const PolicyContext& ctx, std::vector<int>& ids, long& same_step) {
    ctx.neighbours_within(r, sensing_radius(), ids);
    const long step = std::lround(ctx.time() * ctx.params().physics_rate_hz);
    std::uint64_t h = 0;
    for (int id : ids) {
      const auto k = static_cast<std::size_t>(id);
      h = mix(h, value_[k] ^ static_cast<std::uint64_t>(id));
      if (written_at_[k] == step) ++same_step;
    }
    capture_[static_cast<std::size_t>(r)] = h;
  }
  void decide(int r, const PolicyContext& ctx, PolicyWriter& out) {
    const auto k = static_cast<std::size_t>(r);
    value_[k] = mix(value_[k], capture_[k]);
    written_at_[k] = std::lround(ctx.time() * ctx.params().physics_rate_hz);
    out.set_goal(r, goal_of(value_[k]));
  }

  bool offer_;
  std::vector<std::uint64_t> capture_;
  std::vector<long> written_at_;
  std::vector<int> ids_;
  std::vector<std::vector<int>> lane_ids_;
  std::vector<long> lane_same_;
  std::vector<long> calls_;  // (lanes) concurrent_instant() calls per lane
};

struct Outcome {
  std::vector<std::uint64_t> hashes;  // state_hash() after every step
  std::vector<std::uint64_t> values;
  long goal_changes = 0;
  long same_step = 0;
  long concurrent_calls = 0;
};

Outcome run(const MovementScenario& sc, const SimulationParams& p, long steps, int threads,
            bool offer = true) {
  RelayPolicy policy(offer);
  Simulation sim(FormationSpace(FormationDef{}), p, sc.initial, policy, 17);
  sim.set_threads(threads, 0, 1);
  Outcome o;
  for (long s = 0; s < steps; ++s) {
    sim.step();
    o.hashes.push_back(sim.state_hash());
  }
  o.values = policy.value_;
  o.goal_changes = sim.result().goal_changes;
  o.same_step = policy.same_step_;
  o.concurrent_calls = policy.concurrent_calls();
  return o;
}

/// `reads_of_writes`: the schedule has sensing instants after updates within one step (all but
/// the tied one, where every read of a step comes before its first write and the levels keep
/// the updates after the reads instead).
void check(const SimulationParams& p, const char* what, bool reads_of_writes = true) {
  const tbb::global_control allow(tbb::global_control::max_allowed_parallelism, 7);
  // 3,000 robots: 250 robots' instants per step with the thesis's 10 Hz at 120 Hz physics, so
  // the tied schedule and the random one both reach kConcurrentMinInstants.
  const MovementScenario sc = formation_scenario(3000, 9);
  const long steps = 150;
  const Outcome one = run(sc, p, steps, 1);
  EXPECT_EQ(one.concurrent_calls, 0) << what;
  if (reads_of_writes)
    EXPECT_GT(one.same_step, 0) << what << ": no instant read a value written in its own step";
  else
    EXPECT_EQ(one.same_step, 0) << what;
  EXPECT_GT(one.goal_changes, 0) << what;
  for (int threads : {2, 3, 7}) {
    const Outcome many = run(sc, p, steps, threads);
    EXPECT_GT(many.concurrent_calls, 0) << what << ", " << threads << " threads: not concurrent";
    ASSERT_EQ(one.hashes.size(), many.hashes.size());
    for (std::size_t s = 0; s < one.hashes.size(); ++s)
      ASSERT_EQ(one.hashes[s], many.hashes[s])
          << what << ", " << threads << " threads: the state differs after step " << s + 1;
    EXPECT_EQ(one.values, many.values) << what << ", " << threads << " threads";
    EXPECT_EQ(one.goal_changes, many.goal_changes) << what << ", " << threads << " threads";
    EXPECT_EQ(one.same_step, many.same_step) << what << ", " << threads << " threads";
  }
}

}  // namespace

TEST(ConcurrentInstants, RandomPhasesSeeWhatTheySeeOneByOne) {
  // The text schedule: a uniform phase per robot, so a step holds robots' sensing-and-update
  // pairs in random order (one job each), many of them neighbours.
  check(SimulationParams{}, "random phases");
}

TEST(ConcurrentInstants, TiedPhasesSeeWhatTheySeeOneByOne) {
  // The engine's schedule: every robot senses, then every robot updates, at the same instants;
  // all the sensing reads come before any write.
  SimulationParams p;
  p.update_phase = RuleChoice::Engine;
  check(p, "tied phases", /*reads_of_writes=*/false);
}

TEST(ConcurrentInstants, SeparateSensingScheduleSeesWhatItSeesOneByOne) {
  // Sensing at 20 Hz, updates at 10 Hz: sensing-only and update-only jobs, captures read an
  // update later.
  SimulationParams p;
  p.sensing_period_s = 0.05;
  check(p, "20 Hz sensing, 10 Hz updates");
  // Sensing at 5 Hz: update-only jobs of robots that others sensed earlier in the step,
  // before any write of that step (the levels' floor keeps such an update after the reads).
  p.sensing_period_s = 0.2;
  check(p, "5 Hz sensing, 10 Hz updates");
}

TEST(ConcurrentInstants, DropoutSeesWhatItSeesOneByOne) {
  // Lost observations filter neighbours_within() by each robot's sensing tick, counted at the
  // instant (the concurrent job counts it before the policy's call).
  SimulationParams p;
  p.faults.dropout_probability = 0.3;
  check(p, "dropout 0.3");
}

TEST(ConcurrentInstants, DecliningPolicyRunsOneByOne) {
  const MovementScenario sc = formation_scenario(3000, 9);
  const Outcome one = run(sc, SimulationParams{}, 30, 1);
  const Outcome declined = run(sc, SimulationParams{}, 30, 2, /*offer=*/false);
  EXPECT_EQ(declined.concurrent_calls, 0);
  EXPECT_EQ(one.hashes, declined.hashes);
}

namespace {
/// Breaks the contract: its update also moves robot 0's goal.
class MeddlingPolicy final : public GoalPolicy {
 public:
  double sensing_radius() const override { return 1.0; }
  void initialise(const PolicyContext& ctx, PolicyWriter& out) override {
    for (int r = 0; r < static_cast<int>(ctx.state().size()); ++r) out.set_goal(r, {0, 0});
  }
  void update(int, const PolicyContext&, PolicyWriter&) override {}
  bool begin_concurrent_instants(int, const PolicyContext&) override { return true; }
  void concurrent_instant(int r, bool, bool update, const PolicyContext&, PolicyWriter& out,
                          int) override {
    if (update && r == 1) out.set_goal(0, {1, 1});
  }
};
}  // namespace

TEST(ConcurrentInstants, WritingAnotherRobotsGoalIsRejected) {
  SimulationParams p;
  p.update_phase = RuleChoice::Engine;  // every robot (robot 1 too) updates at one step
  const MovementScenario sc = formation_scenario(3000, 9);
  MeddlingPolicy policy;
  Simulation sim(FormationSpace(FormationDef{}), p, sc.initial, policy, 17);
  sim.set_threads(2, 0, 1);
  EXPECT_THROW(
      {
        for (int s = 0; s < 30; ++s) sim.step();
      },
      std::logic_error);
}
