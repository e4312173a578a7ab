// Tests of D-CAPT's policy table (solvers/dcapt/dcapt_policy.hpp) called exactly as the
// engine calls a table of the published interface (core/policy.hpp), through a small fake
// engine written here from the header alone: options, the first deal, the trade written to
// both robots, range, stopped robots, the partner's current goal, the update rate, the cost
// metric, and the writer's rule that an update writes only itself and what it sensed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "swarmform/core/formation.hpp"
#include "swarmform/core/policy.hpp"
#include "swarmform/core/rng.hpp"
#include "swarmform/dcapt/dcapt_policy.hpp"
#include "swarmform/dcapt/goal_set.hpp"

namespace {

using namespace swarmform;
using namespace swarmform::dcapt;

// The engine side of the interface, minimal: robots with positions and goals, a column
// formation, a seeded stream, and a writer that records what it was asked.
struct FakeEngine {
  FormationSpace space{FormationDef{{0, 0}, {0, 1}, 1.4, 4}};
  std::vector<Vec2> pos;
  std::vector<swarmform_place> goal;
  std::vector<int> status;
  std::vector<bool> part;
  std::vector<int> writable;  // -1: every robot (per-swarm hook)
  double time = 0.0;
  double metric = std::nan("");
  int refused = 0;
  long robot_reads = 0;
  Rng rng{7};
  swarmform_formation form{};
  swarmform_policy_view view{};
  swarmform_policy_writer writer{};

  explicit FakeEngine(std::vector<Vec2> p, std::uint64_t seed = 7)
      : pos(std::move(p)),
        goal(pos.size(), {0, 0}),
        status(pos.size(), -1),
        part(pos.size(), true),
        rng(seed) {
    form.size = sizeof form;
    form.columns = 4;
    form.spacing_m = 1.4;
    view.size = sizeof view;
    view.robots = static_cast<int32_t>(pos.size());
    view.formation = &form;
    view.engine = this;
    view.takes_part = [](const void* e, int32_t r) -> int32_t {
      return static_cast<const FakeEngine*>(e)->part[static_cast<std::size_t>(r)] ? 1 : 0;
    };
    view.robot = [](const void* e, int32_t r) {
      auto* f = const_cast<FakeEngine*>(static_cast<const FakeEngine*>(e));
      ++f->robot_reads;
      return f->robot_at(r, r);
    };
    view.to_world = [](const void* e, double i, double j) {
      const Vec2 w = static_cast<const FakeEngine*>(e)->space.to_world(i, j);
      return swarmform_vec2{w.x, w.y};
    };
    view.random_u64 = [](const void* e) {
      return const_cast<FakeEngine*>(static_cast<const FakeEngine*>(e))->rng.next_u64();
    };
    view.random_uniform = [](const void* e) {
      return const_cast<FakeEngine*>(static_cast<const FakeEngine*>(e))->rng.uniform01();
    };
    writer.size = sizeof writer;
    writer.engine = this;
    writer.set_goal = [](void* e, int32_t r, swarmform_place p) -> int32_t {
      auto* f = static_cast<FakeEngine*>(e);
      if (!f->may_write(r)) return SWARMFORM_ERROR;
      f->goal[static_cast<std::size_t>(r)] = p;
      return SWARMFORM_OK;
    };
    writer.set_status = [](void* e, int32_t r, int32_t code, const char*) -> int32_t {
      auto* f = static_cast<FakeEngine*>(e);
      if (!f->may_write(r)) return SWARMFORM_ERROR;
      f->status[static_cast<std::size_t>(r)] = code;
      return SWARMFORM_OK;
    };
    writer.set_metric = [](void* e, int32_t m, double v) -> int32_t {
      if (m != SWARMFORM_METRIC_ASSIGNMENT_COST_M2) return SWARMFORM_ERROR;
      static_cast<FakeEngine*>(e)->metric = v;
      return SWARMFORM_OK;
    };
  }
  bool may_write(int r) {
    const bool ok =
        writable.empty() || std::find(writable.begin(), writable.end(), r) != writable.end();
    if (!ok) ++refused;
    return ok;
  }
  swarmform_robot robot_at(int r, int from) const {
    swarmform_robot o{};
    o.id = r;
    o.goal = goal[static_cast<std::size_t>(r)];
    o.x = pos[static_cast<std::size_t>(r)].x;
    o.y = pos[static_cast<std::size_t>(r)].y;
    o.radius = 0.3;
    o.distance = abs(pos[static_cast<std::size_t>(r)] - pos[static_cast<std::size_t>(from)]);
    return o;
  }
  Vec2 world(swarmform_place p) const { return space.to_world(Place{p.i, p.j}); }
};

// A created instance of the table, destroyed with the test.
struct Instance {
  const swarmform_policy_api& api = dcapt_policy_api();
  void* inst = nullptr;
  std::string error;
  std::vector<std::pair<std::string, std::string>> opts;
  std::vector<swarmform_option> c_opts;
  swarmform_policy_setup setup{};
  swarmform_formation form{};

  explicit Instance(int robots, std::vector<std::pair<std::string, std::string>> o = {})
      : opts(std::move(o)) {
    for (const auto& [k, v] : opts) c_opts.push_back({k.c_str(), v.c_str()});
    form.size = sizeof form;
    form.columns = 4;
    form.spacing_m = 1.4;
    setup.size = sizeof setup;
    setup.api_version = SWARMFORM_POLICY_API_VERSION;
    setup.robots = robots;
    setup.option_count = static_cast<int32_t>(c_opts.size());
    setup.options = c_opts.data();
    setup.robot_radius_m = 0.3;
    setup.vision_short_m = 1.96;
    setup.vision_large_m = 2.66;
    setup.update_period_s = 0.1;
    setup.sensing_period_s = 0.1;
    setup.physics_rate_hz = 120;
    setup.time_limit_s = 600;
    setup.max_speed_mps = 1.1;
    setup.formation = &form;
    setup.scenario = "test";
    char err[512] = {0};
    if (api.create(&setup, &inst, err, sizeof err) != SWARMFORM_OK) error = err;
  }
  ~Instance() {
    if (inst) api.destroy(inst);
  }
  int initialise(FakeEngine& e) {
    e.writable.clear();
    return api.initialise(inst, &e.view, &e.writer);
  }
  // Robot r's update with `sensed` (ids; copies taken from the engine now unless `stale`).
  int update(FakeEngine& e, int r, const std::vector<int>& sensed,
             const std::vector<swarmform_robot>* stale = nullptr) {
    std::vector<swarmform_robot> nb;
    for (const int k : sensed) nb.push_back(e.robot_at(k, r));
    if (stale) nb = *stale;
    std::stable_sort(nb.begin(), nb.end(), [](const auto& a, const auto& b) {
      return a.distance < b.distance || (a.distance == b.distance && a.id < b.id);
    });
    swarmform_sensed s{sizeof(swarmform_sensed), static_cast<int32_t>(nb.size()), e.time,
                       e.robot_at(r, r), nb.data()};
    e.writable = sensed;
    e.writable.push_back(r);
    const int rc = api.update(inst, &s, &e.view, &e.writer);
    e.writable.clear();
    if (rc == SWARMFORM_OK && api.end_of_updates) api.end_of_updates(inst, &e.view, &e.writer);
    return rc;
  }
};

TEST(DcaptPolicy, TableIsVersionOneNamedDCapt) {
  const swarmform_policy_api& t = dcapt_policy_api();
  EXPECT_EQ(t.api_version, SWARMFORM_POLICY_API_VERSION);
  EXPECT_STREQ(t.name, "d-capt");
  EXPECT_NE(t.create, nullptr);
  EXPECT_NE(t.update, nullptr);
  EXPECT_NE(t.last_error, nullptr);
}

TEST(DcaptPolicy, OptionsDefaultsAndRefusals) {
  {
    Instance p(3);
    ASSERT_TRUE(p.error.empty()) << p.error;
    EXPECT_EQ(p.api.sensing_radius(p.inst), 2.66);  // V_l
  }
  {
    Instance p(3, {{"range_m", "7.5"}, {"update_rate_hz", "2.5"}, {"initial", "id"}});
    ASSERT_TRUE(p.error.empty()) << p.error;
    EXPECT_EQ(p.api.sensing_radius(p.inst), 7.5);
  }
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"range_m", "-1"},        {"range_m", "1000.5"},   {"range_m", "nan"},
      {"range_m", "abc"},       {"update_rate_hz", "0"}, {"update_rate_hz", "10.5"},
      {"update_rate_hz", "-2"}, {"initial", "sorted"},   {"last_row", "left"},
      {"rang_m", "3"}};
  for (const auto& kv : bad) {
    Instance p(3, {kv});
    EXPECT_EQ(p.inst, nullptr) << kv.first << "=" << kv.second;
    EXPECT_NE(p.error.find(kv.first), std::string::npos) << p.error;
  }
}

TEST(DcaptPolicy, FirstDealByIdAndShuffled) {
  const std::vector<Vec2> x = {{0, 0}, {3, 0}, {6, 0}, {9, 0}, {12, 0}, {15, 0}, {18, 0}};
  const auto goals = goal_places(x.size(), 4, LastRow::RowMajor);
  {
    FakeEngine e(x);
    Instance p(7, {{"initial", "id"}});
    ASSERT_EQ(p.initialise(e), SWARMFORM_OK);
    for (std::size_t k = 0; k < x.size(); ++k) {
      EXPECT_EQ(e.goal[k].i, goals[k].i);
      EXPECT_EQ(e.goal[k].j, goals[k].j);
      EXPECT_EQ(e.status[k], kStatusHolding);
    }
    // The metric: Eq. 2.2 of the deal from the start positions.
    double cost = 0.0;
    for (std::size_t k = 0; k < x.size(); ++k) cost += abs_sq(x[k] - e.world(e.goal[k]));
    EXPECT_DOUBLE_EQ(e.metric, cost);
  }
  std::vector<std::vector<int>> deals;
  for (const std::uint64_t seed : {1u, 1u, 2u}) {
    FakeEngine e(x, seed);
    Instance p(7);
    ASSERT_EQ(p.initialise(e), SWARMFORM_OK);
    std::vector<int> idx;
    for (const auto& g : e.goal)
      idx.push_back(
          static_cast<int>(std::find(goals.begin(), goals.end(), Place{g.i, g.j}) - goals.begin()));
    std::vector<int> sorted = idx;
    std::sort(sorted.begin(), sorted.end());
    for (std::size_t k = 0; k < sorted.size(); ++k) EXPECT_EQ(sorted[k], static_cast<int>(k));
    deals.push_back(idx);
  }
  EXPECT_EQ(deals[0], deals[1]);  // the run's stream decides, nothing else
  EXPECT_NE(deals[0], deals[2]);
  // Centred last row: 7 robots on 4 columns = one full row and 3 centred on column 1.
  FakeEngine e(x);
  Instance p(7, {{"initial", "id"}, {"last_row", "centred"}});
  ASSERT_EQ(p.initialise(e), SWARMFORM_OK);
  EXPECT_EQ(e.goal[4].i, 1);
  EXPECT_EQ(e.goal[4].j, 0);
  EXPECT_EQ(e.goal[6].j, 2);
}

TEST(DcaptPolicy, TradeWritesBothRobotsOnlyWhenItHelpsAndWithinRange) {
  // Robot 0 at place 1's position holds place 0, robot 1 at place 0's holds place 1: a
  // crossed pair 1.4 m apart.
  FakeEngine e({{0, 0}, {0, 0}, {0, 0}});
  e.pos[0] = e.space.to_world(Place{0, 1});
  e.pos[1] = e.space.to_world(Place{0, 0});
  e.pos[2] = {30, 30};
  Instance p(3, {{"initial", "id"}});
  ASSERT_EQ(p.initialise(e), SWARMFORM_OK);
  ASSERT_EQ(e.goal[0].j, 0);
  ASSERT_EQ(e.goal[1].j, 1);
  const double before = e.metric;
  ASSERT_EQ(p.update(e, 0, {1}), SWARMFORM_OK);
  EXPECT_EQ(e.goal[0].j, 1);
  EXPECT_EQ(e.goal[1].j, 0);
  EXPECT_EQ(e.status[0], kStatusTraded);
  EXPECT_EQ(e.status[1], kStatusTraded);
  EXPECT_EQ(e.refused, 0);
  EXPECT_LT(e.metric, before);
  EXPECT_NEAR(e.metric, abs_sq(e.pos[2] - e.world(e.goal[2])), 1e-9);  // 0 and 1 on their places
  // Now each is on its own goal: no trade back.
  ASSERT_EQ(p.update(e, 1, {0}), SWARMFORM_OK);
  EXPECT_EQ(e.goal[0].j, 1);
  EXPECT_EQ(e.status[1], kStatusHolding);
  // Beyond h (2.66 m) a sensed robot is not traded with, even when it would help.
  e.pos[1] = {e.pos[0].x - 3.0, e.pos[0].y};
  e.goal[0] = {0, 0};
  e.goal[1] = {0, 1};
  ASSERT_EQ(p.update(e, 0, {1}), SWARMFORM_OK);
  EXPECT_EQ(e.goal[0].j, 0);
}

TEST(DcaptPolicy, StoppedRobotsAreSkippedAndThePartnersGoalIsReadNow) {
  FakeEngine e({{0, 0}, {0, 0}, {0, 0}});
  e.pos[0] = e.space.to_world(Place{0, 1});
  e.pos[1] = e.space.to_world(Place{0, 0});
  e.pos[2] = e.space.to_world(Place{0, 2});
  Instance p(3, {{"initial", "id"}});
  ASSERT_EQ(p.initialise(e), SWARMFORM_OK);  // goals (0,0) (0,1) (0,2)
  // A stopped robot holds no goal: the crossed partner flagged as an obstacle is skipped.
  std::vector<swarmform_robot> sensed = {e.robot_at(1, 0)};
  sensed[0].flags = SWARMFORM_ROBOT_OBSTACLE;
  ASSERT_EQ(p.update(e, 0, {1}, &sensed), SWARMFORM_OK);
  EXPECT_EQ(e.goal[0].j, 0);
  // The sensed copy says robot 1 holds (0, 2) (stale): the trade is judged with its goal now,
  // (0, 1), and that is what robot 0 receives.
  sensed = {e.robot_at(1, 0)};
  sensed[0].goal = {0, 2};
  ASSERT_EQ(p.update(e, 0, {1}, &sensed), SWARMFORM_OK);
  EXPECT_EQ(e.goal[0].j, 1);
  EXPECT_EQ(e.goal[1].j, 0);
  EXPECT_EQ(e.goal[2].j, 2);
}

TEST(DcaptPolicy, UpdateRateCountsInstants) {
  // update_rate_hz = f_update / 3: a robot offers trades at its 1st, 4th, 7th ... instant.
  FakeEngine e({{0, 0}, {0, 0}});
  e.pos[0] = e.space.to_world(Place{0, 1});
  e.pos[1] = e.space.to_world(Place{0, 0});
  Instance p(2, {{"initial", "id"}, {"update_rate_hz", "3.3333333333333335"}});
  ASSERT_TRUE(p.error.empty()) << p.error;
  ASSERT_EQ(p.initialise(e), SWARMFORM_OK);
  std::vector<int> traded_at;
  for (int k = 0; k < 10; ++k) {
    e.goal[0] = {0, 0};  // crossed again before every instant
    e.goal[1] = {0, 1};
    e.time = 0.1 * k;
    ASSERT_EQ(p.update(e, 0, {1}), SWARMFORM_OK);
    if (e.goal[0].j == 1) traded_at.push_back(k);
  }
  EXPECT_EQ(traded_at, (std::vector<int>{0, 3, 6, 9}));
  // At f_update every instant.
  Instance q(2, {{"initial", "id"}});
  ASSERT_EQ(q.initialise(e), SWARMFORM_OK);
  int trades = 0;
  for (int k = 0; k < 10; ++k) {
    e.goal[0] = {0, 0};
    e.goal[1] = {0, 1};
    ASSERT_EQ(q.update(e, 0, {1}), SWARMFORM_OK);
    trades += e.goal[0].j == 1;
  }
  EXPECT_EQ(trades, 10);
}

TEST(DcaptPolicy, RandomNeighbourhoodsKeepAPermutationAndLowerTheCost) {
  // Many random updates of random robots with their true neighbourhoods (robots standing
  // still): the goals stay a permutation of the goal set, the writer never refuses, the cost
  // never rises.
  Rng rng(3801);
  for (int t = 0; t < 20; ++t) {
    const std::size_t n = 5 + rng.below(30);
    std::vector<Vec2> x(n);
    for (auto& v : x) v = {rng.uniform(-6, 6), rng.uniform(-2, 8)};
    FakeEngine e(x, 100 + static_cast<std::uint64_t>(t));
    Instance p(static_cast<int>(n));
    ASSERT_EQ(p.initialise(e), SWARMFORM_OK);
    double cost = e.metric;
    for (int k = 0; k < 400; ++k) {
      const int r = static_cast<int>(rng.below(n));
      std::vector<int> sensed;
      for (std::size_t j = 0; j < n; ++j)
        if (static_cast<int>(j) != r && abs(x[j] - x[static_cast<std::size_t>(r)]) <= 2.66)
          sensed.push_back(static_cast<int>(j));
      ASSERT_EQ(p.update(e, r, sensed), SWARMFORM_OK) << p.api.last_error(p.inst);
      EXPECT_LE(e.metric, cost + 1e-9);
      cost = e.metric;
    }
    EXPECT_EQ(e.refused, 0);
    const auto goals = goal_places(n, 4, LastRow::RowMajor);
    std::vector<Place> held;
    for (const auto& g : e.goal) held.push_back({g.i, g.j});
    auto by = [](Place a, Place b) { return a.i < b.i || (a.i == b.i && a.j < b.j); };
    std::sort(held.begin(), held.end(), by);
    auto sorted = goals;
    std::sort(sorted.begin(), sorted.end(), by);
    EXPECT_EQ(held, sorted);
  }
}

}  // namespace
