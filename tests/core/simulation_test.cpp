// The simulation loop: reaches fixed goals, determinism (twice, and inside a TBB task),
// backend independence, exact Verlet queries, no heap allocation per step, overlap bounds.
#include <gtest/gtest.h>
#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <new>

#include "swarmform/core/movement_scenarios.hpp"
#include "swarmform/core/moving_formation.hpp"
#include "swarmform/core/neighbours.hpp"
#include "swarmform/core/reorganise.hpp"
#include "swarmform/core/rng.hpp"
#include "swarmform/core/simulation.hpp"

using namespace swarmform;

// Counts heap allocations made by this thread while armed (the no-allocation test).
#include "../support/counting_allocator.hpp"

namespace {
FormationSpace default_formation() { return FormationSpace(FormationDef{}); }

// Robots spread in a disc below the formation; goals = the first n places (row-major).
struct FixedRun {
  InitialConfiguration initial;
  std::vector<Place> goals;
};
FixedRun fixed_run(int n, std::uint64_t seed) {
  FixedRun f;
  Rng rng(seed);
  const FormationSpace fs = default_formation();
  while (static_cast<int>(f.initial.positions.size()) < n) {
    const Vec2 p = uniform_in_disc(rng, fs.to_world(1.0, 4.5), 8.0);
    bool ok = true;
    for (const Vec2& q : f.initial.positions) ok = ok && abs_sq(p - q) >= 0.65 * 0.65;
    if (ok) f.initial.positions.push_back(p);
  }
  // Give each robot the place nearest in row-major order of its start (a plausible assignment).
  for (int k = 0; k < n; ++k) f.goals.push_back(fs.place_of_index(k));
  return f;
}

std::uint64_t run_hash(int n, std::uint64_t seed, NeighbourBackend backend, long steps,
                       SimulationResult* out = nullptr) {
  const FormationSpace fs = default_formation();
  FixedRun f = fixed_run(n, seed);
  FixedGoalPolicy policy(f.goals);
  SimulationParams p;
  p.neighbour_backend = backend;
  Simulation sim(fs, p, f.initial, policy, seed);
  for (long s = 0; s < steps; ++s) sim.step();
  if (out) *out = sim.result();
  return sim.state_hash();
}
}  // namespace

TEST(Simulation, FixedGoalsConvergeWithoutDeepOverlap) {
  const FormationSpace fs = default_formation();
  FixedRun f = fixed_run(23, 3);
  FixedGoalPolicy policy(f.goals);
  Simulation sim(fs, SimulationParams{}, f.initial, policy, 3);
  const SimulationResult r = sim.run();
  ASSERT_EQ(r.outcome.label, RunLabel::Converged) << to_string(r.outcome.label);
  EXPECT_GT(r.outcome.convergence_time_s, 1.0);
  EXPECT_LT(r.outcome.convergence_time_s, 120.0);
  EXPECT_LE(r.residual_penetration_m, 1e-3);
  for (std::size_t k = 0; k < sim.state().size(); ++k)
    EXPECT_LE(abs(sim.state().position(k) - Vec2{sim.state().goal_x[k], sim.state().goal_y[k]}),
              SimulationParams{}.convergence.epsilon_m);
}

TEST(Simulation, SameSeedSameBits) {
  EXPECT_EQ(run_hash(41, 9, NeighbourBackend::Grid, 1200),
            run_hash(41, 9, NeighbourBackend::Grid, 1200));
  EXPECT_NE(run_hash(41, 9, NeighbourBackend::Grid, 1200),
            run_hash(41, 10, NeighbourBackend::Grid, 1200));
}

TEST(Simulation, BackendsGiveIdenticalRuns) {
  EXPECT_EQ(run_hash(60, 4, NeighbourBackend::Grid, 900),
            run_hash(60, 4, NeighbourBackend::CgalKdTree, 900));
}

TEST(Simulation, TbbTaskEqualsMainThread) {
  const std::uint64_t main_hash = run_hash(30, 21, NeighbourBackend::Grid, 1000);
  std::uint64_t task_hashes[4] = {};
  tbb::task_arena arena(2);
  arena.execute([&] {
    tbb::task_group g;
    for (int k = 0; k < 4; ++k)
      g.run([&, k] { task_hashes[k] = run_hash(30, 21, NeighbourBackend::Grid, 1000); });
    g.wait();
  });
  for (std::uint64_t h : task_hashes) EXPECT_EQ(h, main_hash);
}

// A policy that checks every neighbours_within() answer against brute force while running.
class CheckingPolicy final : public GoalPolicy {
 public:
  explicit CheckingPolicy(std::vector<Place> goals) : fixed_(std::move(goals)) {}
  double sensing_radius() const override { return 2.66; }
  void initialise(const PolicyContext& ctx, PolicyWriter& s) override { fixed_.initialise(ctx, s); }
  void update(int r, const PolicyContext& ctx, PolicyWriter&) override {
    ctx.neighbours_within(r, 2.66, got_);
    const SwarmState& s = ctx.state();
    brute_force_radius(s.x, s.y, s.position(static_cast<std::size_t>(r)), 2.66, want_);
    std::erase(want_, r);
    std::vector<int> sorted = got_;
    std::sort(sorted.begin(), sorted.end());
    if (sorted != want_) ++mismatches;
    for (std::size_t k = 1; k < got_.size(); ++k)  // sorted by distance
      if (abs_sq(s.position(got_[k]) - s.position(r)) <
          abs_sq(s.position(got_[k - 1]) - s.position(r)))
        ++mismatches;
    ++queries;
  }
  int mismatches = 0;
  long queries = 0;

 private:
  FixedGoalPolicy fixed_;
  std::vector<int> got_, want_;
};

// A policy that queries neighbours_within at the sensing instants of the robots `asks` picks
// and folds the answers of the even robots into a hash.
class QueryingPolicy final : public GoalPolicy {
 public:
  QueryingPolicy(std::vector<Place> goals, bool ask_odd)
      : fixed_(std::move(goals)), ask_odd_(ask_odd) {}
  double sensing_radius() const override { return 2.66; }
  void initialise(const PolicyContext& ctx, PolicyWriter& s) override { fixed_.initialise(ctx, s); }
  void sense(int r, const PolicyContext& ctx) override {
    if (r % 2 == 1 && !ask_odd_) return;
    ctx.neighbours_within(r, 2.66, got_);
    if (r % 2 == 1) return;
    ++queries;
    for (int id : got_) even_answers = even_answers * 1000003u + static_cast<std::uint64_t>(id) + 1;
    even_answers = even_answers * 1000003u + 7;
  }
  void update(int, const PolicyContext&, PolicyWriter&) override {}  // the fixed goals stay
  std::uint64_t even_answers = 0;
  long queries = 0;

 private:
  FixedGoalPolicy fixed_;
  bool ask_odd_;
  std::vector<int> got_;
};

TEST(Simulation, TheSensingSortWaitsForTheFirstQueryAndChangesNoAnswer) {
  // The sort of a robot's Verlet list at its sensing instant happens at the policy's first
  // neighbours_within of that instant, so robots the policy does not ask are not sorted. The
  // even robots' answers (in (distance, id) order) and the run must be the same bits whether
  // the odd robots' lists were sorted or not.
  const FormationSpace fs = default_formation();
  FixedRun f = fixed_run(80, 23);
  QueryingPolicy all(f.goals, true), even(f.goals, false);
  Simulation a(fs, SimulationParams{}, f.initial, all, 23);
  Simulation b(fs, SimulationParams{}, f.initial, even, 23);
  for (int s = 0; s < 1200; ++s) {
    a.step();
    b.step();
  }
  EXPECT_GT(even.queries, 40 * 99);  // 10 Hz for 10 s
  EXPECT_EQ(all.queries, even.queries);
  EXPECT_EQ(all.even_answers, even.even_answers);
  EXPECT_EQ(a.state_hash(), b.state_hash());
}

TEST(Simulation, VerletQueriesAreExact) {
  const FormationSpace fs = default_formation();
  FixedRun f = fixed_run(80, 17);
  CheckingPolicy policy(f.goals);
  Simulation sim(fs, SimulationParams{}, f.initial, policy, 17);
  for (int s = 0; s < 2400; ++s) sim.step();
  EXPECT_EQ(policy.mismatches, 0);
  EXPECT_GT(policy.queries, 80 * 19);
}

namespace {
// Brute force: the (squared distance, id) of every robot other than r within radius q of r,
// in exact (distance, id) order, the squared distance computed as the simulation computes it.
void in_exact_order(const SwarmState& st, std::size_t r, double q,
                    std::vector<std::pair<double, int>>& want) {
  want.clear();
  for (std::size_t k = 0; k < st.size(); ++k) {
    const double dx = st.x[k] - st.x[r];
    const double dy = st.y[k] - st.y[r];
    const double d2 = dx * dx + dy * dy;
    if (k != r && d2 <= q * q) want.push_back({d2, static_cast<int>(k)});
  }
  std::sort(want.begin(), want.end());
}

// True when `got` lists exactly the ids of `want`, in its order.
bool same_ids(const std::vector<int>& got, const std::vector<std::pair<double, int>>& want) {
  if (got.size() != want.size()) return false;
  for (std::size_t k = 0; k < got.size(); ++k)
    if (want[k].second != got[k]) return false;
  return true;
}
}  // namespace

// Checks every neighbours_within() answer, at the sensing radius and at half of it, against
// brute force in exact (distance, id) order (ties by the smaller id). The goals come from an
// inner policy.
class OrderCheckingPolicy final : public GoalPolicy {
 public:
  OrderCheckingPolicy(GoalPolicy& inner, double radius_m) : inner_(inner), radius_(radius_m) {}
  double sensing_radius() const override { return radius_; }
  void initialise(const PolicyContext& ctx, PolicyWriter& s) override { inner_.initialise(ctx, s); }
  void update(int r, const PolicyContext& ctx, PolicyWriter& s) override {
    for (const double q : {radius_, 0.5 * radius_}) {
      ctx.neighbours_within(r, q, got_);
      in_exact_order(ctx.state(), static_cast<std::size_t>(r), q, want_);
      if (!same_ids(got_, want_)) ++mismatches;
      longest = std::max(longest, got_.size());
      ties +=
          static_cast<long>(std::adjacent_find(want_.begin(), want_.end(), [](auto& a, auto& b) {
                              return a.first == b.first;
                            }) != want_.end());
      ++queries;
    }
    inner_.update(r, ctx, s);
  }
  int mismatches = 0;
  long queries = 0;
  long ties = 0;            // answers with two robots at exactly the same distance
  std::size_t longest = 0;  // the longest answer

 private:
  GoalPolicy& inner_;
  double radius_;
  std::vector<int> got_;
  std::vector<std::pair<double, int>> want_;
};

TEST(Simulation, SensingQueriesAreInExactDistanceIdOrder) {
  // A still lattice (goals = the start positions, 1 m apart): exact ties at every instant,
  // and at a 6 m sensing radius lists longer than the rank sort takes (the insertion path).
  InitialConfiguration lattice;
  for (int a = 0; a < 18; ++a)
    for (int b = 0; b < 18; ++b) lattice.positions.push_back({1.0 * a, 1.0 * b});
  for (const double radius : {2.66, 6.0}) {
    WorldGoalPolicy still(lattice.positions);
    OrderCheckingPolicy policy(still, radius);
    Simulation sim(default_formation(), SimulationParams{}, lattice, policy, 3);
    for (int s = 0; s < 240; ++s) sim.step();
    EXPECT_EQ(policy.mismatches, 0) << "radius " << radius;
    EXPECT_GT(policy.ties, policy.queries / 2) << "radius " << radius;
    if (radius > 5.0) {
      EXPECT_GT(policy.longest, 64u);
    }
  }
  // A crowd crossing into its formation: the lists reorder between two instants.
  const MovementScenario sc = formation_scenario(200, 4);
  WorldGoalPolicy moving(sc.goals);
  OrderCheckingPolicy policy(moving, 2.66);
  Simulation sim(default_formation(), SimulationParams{}, sc.initial, policy, 4);
  for (int s = 0; s < 1800; ++s) sim.step();
  EXPECT_EQ(policy.mismatches, 0);
  EXPECT_GT(policy.queries, 2 * 200 * 140);
  // Off the robots' sensing instants (another caller, e.g. a benchmark): the same answers.
  const SwarmState& st = sim.state();
  std::vector<int> got;
  std::vector<std::pair<double, int>> want;
  int off_instant_mismatches = 0;
  for (const double q : {2.66, 1.33}) {
    for (std::size_t r = 0; r < st.size(); ++r) {
      sim.neighbours_within(static_cast<int>(r), q, got);
      in_exact_order(st, r, q, want);
      off_instant_mismatches += same_ids(got, want) ? 0 : 1;
    }
  }
  EXPECT_EQ(off_instant_mismatches, 0);
}

TEST(Simulation, ScheduleIsTenHertzPerRobot) {
  struct Counter final : GoalPolicy {
    double sensing_radius() const override { return 0; }
    void initialise(const PolicyContext&, PolicyWriter&) override {}
    void update(int r, const PolicyContext&, PolicyWriter&) override { ++counts[r]; }
    std::vector<int> counts = std::vector<int>(10, 0);
  } policy;
  InitialConfiguration init;
  for (int k = 0; k < 10; ++k) init.positions.push_back({3.0 * k, 50.0});
  Simulation sim(default_formation(), SimulationParams{}, init, policy, 1);
  for (int s = 0; s < 1200; ++s) sim.step();  // 10 s
  for (int c : policy.counts) EXPECT_EQ(c, 100);
}

// update_phase = Engine: every robot gets robot 0's seeded phase (one per run), so all robots
// share their first update instant; the text reading draws one per robot.
TEST(Simulation, EngineUpdatePhaseIsRobotZerosForEveryRobot) {
  const FormationSpace fs = default_formation();
  FixedRun f = fixed_run(12, 7);
  FixedGoalPolicy policy(f.goals);
  SimulationParams text, engine;
  engine.update_phase = RuleChoice::Engine;
  const Simulation a(fs, text, f.initial, policy, 7);
  const Simulation b(fs, engine, f.initial, policy, 7);
  const double first = a.state().next_update_s[0];
  EXPECT_GT(first, 0.0);
  EXPECT_LT(first, text.update_period_s);
  bool text_differs = false;
  for (std::size_t r = 0; r < 12; ++r) {
    EXPECT_EQ(b.state().next_update_s[r], first) << r;
    text_differs = text_differs || a.state().next_update_s[r] != first;
  }
  EXPECT_TRUE(text_differs);
}

TEST(Simulation, NoHeapAllocationPerStepAfterWarmUp) {
  const MovementScenario sc = formation_scenario(200, 1);
  WorldGoalPolicy policy(sc.goals);
  Simulation sim(default_formation(), SimulationParams{}, sc.initial, policy, 1);
  for (int s = 0; s < 600; ++s) sim.step();  // warm-up: scratch grows to its working size
  counting_allocator::allocations = 0;
  counting_allocator::armed = true;
  for (int s = 0; s < 1200; ++s) sim.step();
  counting_allocator::armed = false;
  EXPECT_EQ(counting_allocator::allocations.load(), 0);
}

// The engine's movement choices on (velocity set, ORCA on the previous outputs, one phase):
// the nonagon's edges fit the reserved ORCA scratch and the velocity columns are swapped.
TEST(Simulation, NoHeapAllocationPerStepWithTheEngineMovementChoices) {
  const MovementScenario sc = formation_scenario(200, 1);
  WorldGoalPolicy policy(sc.goals);
  SimulationParams p;
  p.orca.velocity_set = RuleChoice::Engine;
  p.orca.velocities = RuleChoice::Engine;
  p.orca.infeasible = RuleChoice::Engine;
  p.update_phase = RuleChoice::Engine;
  p.contact_response = RuleChoice::Engine;
  Simulation sim(default_formation(), p, sc.initial, policy, 1);
  for (int s = 0; s < 600; ++s) sim.step();
  counting_allocator::allocations = 0;
  counting_allocator::armed = true;
  for (int s = 0; s < 1200; ++s) sim.step();
  counting_allocator::armed = false;
  EXPECT_EQ(counting_allocator::allocations.load(), 0);
}

TEST(Simulation, NoHeapAllocationPerStepWithThreads) {
  // The threaded step (set_threads): every chunk's scratch is sized at set_threads() and the
  // gathered lists stay within the capacity reserved at construction. The counter sees the
  // calling thread, which works chunks too; the scratch capacity covers the others.
  const MovementScenario sc = formation_scenario(600, 1);
  WorldGoalPolicy policy(sc.goals);
  Simulation sim(default_formation(), SimulationParams{}, sc.initial, policy, 1);
  sim.set_threads(2, 0);
  ASSERT_EQ(sim.step_chunks(), 2u * kChunksPerThread);
  for (int s = 0; s < 600; ++s) sim.step();  // warm-up (TBB's task pools included)
  const std::size_t scratch = sim.scratch_capacity_bytes();
  counting_allocator::allocations = 0;
  counting_allocator::armed = true;
  for (int s = 0; s < 1200; ++s) sim.step();
  counting_allocator::armed = false;
  EXPECT_EQ(counting_allocator::allocations.load(), 0);
  EXPECT_EQ(sim.scratch_capacity_bytes(), scratch);
}

namespace {
// A motion of 5 m along +x at 0.3 m/s, turning at 5 deg/s (16.7 s), from t = 0.
SimulationParams moving_params() {
  SimulationParams p;
  p.motion.waypoints = {{5.0, 0.0}};
  p.motion.speeds_mps = {0.3};
  p.motion.rotation_dps = 5.0;
  return p;
}
}  // namespace

TEST(Simulation, MovingFormationStepsAllocateNothing) {
  // The moving formation (moving_formation.hpp) recomputes the formation and samples the error every
  // sensing period: into a series reserved at construction, so the steps allocate nothing.
  const MovementScenario sc = formation_scenario(60, 2);
  WorldGoalPolicy policy(sc.goals);
  const SimulationParams p = moving_params();
  Simulation sim(default_formation(), p, sc.initial, policy, 1);
  for (int s = 0; s < 600; ++s) sim.step();
  counting_allocator::allocations = 0;
  counting_allocator::armed = true;
  for (int s = 0; s < 1200; ++s) sim.step();  // 10 s more of motion: 100 error samples
  counting_allocator::armed = false;
  EXPECT_EQ(counting_allocator::allocations.load(), 0);
  EXPECT_EQ(formation_error_series(sim.result().events).size(), 1u + 1800u / 12u);
}

TEST(Simulation, MovingPathFormationStepsAllocateNothing) {
  // A path with a rounded corner moves (o and b1 every step): the formation is rebuilt in place
  // (FormationSpace::assign), reusing its tables, so the steps allocate nothing either; and it
  // is the formation formation_at() gives.
  const MovementScenario sc = formation_scenario(60, 2);
  WorldGoalPolicy policy(sc.goals);
  const SimulationParams p = moving_params();
  FormationDef def;
  def.shape = FormationShape::Path;
  def.columns = 4;
  def.rows = 20;
  def.path = {{0.0, 0.0}, {0.0, 10.0}, {25.98076211353316, 25.0}};
  def.origin = def.path[0];
  def.column_dir = def.path[1] - def.path[0];
  def.path_corner_radius_m = 15.0;
  Simulation sim(FormationSpace(def), p, sc.initial, policy, 1);
  for (int s = 0; s < 600; ++s) sim.step();
  counting_allocator::allocations = 0;
  counting_allocator::armed = true;
  for (int s = 0; s < 1200; ++s) sim.step();
  counting_allocator::armed = false;
  EXPECT_EQ(counting_allocator::allocations.load(), 0);
  // The last step moved the formation to tau = its start time (the motion starts at t = 0).
  const FormationSpace want(formation_at(def, p.motion, sim.time() - 1.0 / 120.0));
  for (int i = 0; i < 20; i += 3)
    for (int j = 0; j < 4; ++j) {
      EXPECT_NEAR(sim.formation().to_world(Place{i, j}).x, want.to_world(Place{i, j}).x, 1e-9);
      EXPECT_NEAR(sim.formation().to_world(Place{i, j}).y, want.to_world(Place{i, j}).y, 1e-9);
    }
}

TEST(Simulation, StepsAfterAShapeChangeAllocateNothing) {
  // A reorganisation into a path (reorganise.hpp) copies the path's tables once, at the
  // change (t = 1 s, inside the warm-up); the steps after it allocate nothing.
  const MovementScenario sc = formation_scenario(60, 2);
  WorldGoalPolicy policy(sc.goals);
  SimulationParams p;
  p.reorganise.at_s = 1.0;
  p.reorganise.shape = FormationShape::Path;
  p.reorganise.path = {{0.0, 0.0}, {0.0, 20.0}, {10.0, 40.0}};
  Simulation sim(default_formation(), p, sc.initial, policy, 1);
  for (int s = 0; s < 600; ++s) sim.step();
  ASSERT_EQ(sim.formation().shape(), FormationShape::Path);
  counting_allocator::allocations = 0;
  counting_allocator::armed = true;
  for (int s = 0; s < 1200; ++s) sim.step();
  counting_allocator::armed = false;
  EXPECT_EQ(counting_allocator::allocations.load(), 0);
}

TEST(Simulation, RejectsBadParameters) {
  SimulationParams p;
  p.orca_max_neighbours = 0;
  InitialConfiguration init{{{0, 0}}, {}};
  FixedGoalPolicy policy({Place{0, 0}});
  EXPECT_THROW(Simulation(default_formation(), p, init, policy, 1), std::invalid_argument);
  p = {};
  p.physics_rate_hz = NAN;
  EXPECT_THROW(Simulation(default_formation(), p, init, policy, 1), std::invalid_argument);
  init.positions[0].x = INFINITY;
  EXPECT_THROW(Simulation(default_formation(), SimulationParams{}, init, policy, 1),
               std::invalid_argument);
}

TEST(Simulation, RecorderCapturesRequestedTimes) {
  const FormationSpace fs = default_formation();
  FixedRun f = fixed_run(10, 2);
  FixedGoalPolicy policy(f.goals);
  Simulation sim(fs, SimulationParams{}, f.initial, policy, 2);
  sim.record_at({1.0, 2.5});
  const SimulationResult r = sim.run();
  ASSERT_EQ(r.trajectory.size(), 4u);  // initial, 1.0, 2.5, end
  EXPECT_DOUBLE_EQ(r.trajectory[0].time_s, 0.0);
  EXPECT_NEAR(r.trajectory[1].time_s, 1.0, 1e-9);
  EXPECT_NEAR(r.trajectory[2].time_s, 2.5, 1e-9);
  EXPECT_EQ(r.trajectory[3].positions.size(), 10u);
}

TEST(Simulation, MovementListsHoldEveryOrcaNeighbourAndContactCandidate) {
  // build_movement_lists() keeps per robot only the Verlet entries within D_k + 2 skin (and the
  // contact reach). Brute force over all robots before every movement step: each robot's k
  // nearest within the ORCA distance (ties by id) and every robot within r_i + r_j + 0.05 m +
  // 2 v_max dt (the contact candidates) must be in its movement list. The formation-200 start
  // is a dense crowd that jams, where the lists drop about a third of the Verlet entries (the
  // second check makes sure the test sees pruned lists at all). Two skins: rebuilt often and
  // rarely.
  const MovementScenario sc = formation_scenario(200, 3);
  for (const double skin : {0.3, 0.1}) {
    WorldGoalPolicy policy(sc.goals);
    SimulationParams p;
    p.verlet_skin_m = skin;
    Simulation sim(default_formation(), p, sc.initial, policy, 3);
    const auto k = static_cast<std::size_t>(p.orca_max_neighbours);
    const double contact = 2.0 * p.robot_radius_m + 0.05 + 2.0 * p.orca.max_speed_mps * sim.dt();
    long missing = 0, checked = 0, pruned = 0;
    std::vector<std::pair<double, int>> all;
    sim.observe(3, [&](const Simulation& s) {  // every third step: the test's own cost
      const SwarmState& st = s.state();
      const int n = static_cast<int>(st.size());
      for (int r = 0; r < n; ++r) {
        const std::span<const int> list = s.movement_candidates(r);
        const auto in_list = [&](int j) {
          return std::find(list.begin(), list.end(), j) != list.end();
        };
        all.clear();
        for (int j = 0; j < n; ++j)
          if (j != r) all.push_back({abs_sq(st.position(j) - st.position(r)), j});
        std::sort(all.begin(), all.end());
        for (std::size_t c = 0; c < all.size(); ++c) {
          const bool orca =
              c < k && all[c].first <= p.orca_neighbour_distance_m * p.orca_neighbour_distance_m;
          const bool touch = all[c].first < contact * contact;
          if ((orca || touch) && !in_list(all[c].second)) ++missing;
        }
        std::size_t verlet = 0;  // Verlet entries: everyone within reach + skin
        for (const auto& [d2, j] : all)
          if (d2 <= (3.0 + skin) * (3.0 + skin)) ++verlet;
        pruned += list.size() + 2 < verlet ? 1 : 0;
        ++checked;
      }
    });
    for (int step = 0; step < 1200; ++step) sim.step();
    EXPECT_EQ(missing, 0) << "skin " << skin;
    EXPECT_EQ(checked, 200L * 401);  // at observe() and after every third step
    EXPECT_GT(pruned, checked / 10) << "skin " << skin << ": the lists were hardly pruned";
  }
}
