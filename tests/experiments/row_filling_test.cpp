// RowFillTimes (experiments/row_filling.hpp), the measurement of `swarmform fill-table`:
// hand-made states with known answers, a brute-force recount over random histories, and the
// invariants it must keep on real runs (every milestone of a converged run at or before t_c,
// the milestones in row order, the run itself unchanged by the observation).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "swarmform/experiments/builtin.hpp"
#include "swarmform/experiments/campaign.hpp"
#include "swarmform/experiments/campaign_command.hpp"
#include "swarmform/experiments/row_filling.hpp"

using namespace swarmform;
using namespace swarmform::experiments;

namespace {
// n robots; robot r desires place (i, j) at world (j, i) and stands `off` metres from it.
struct Scene {
  SwarmState state;
  explicit Scene(std::size_t n) { state.resize(n); }
  void put(std::size_t r, int i, int j, double off) {
    state.goal_i[r] = i;
    state.goal_j[r] = j;
    state.goal_x[r] = j;
    state.goal_y[r] = i;
    state.x[r] = j + off;
    state.y[r] = i;
  }
};
}  // namespace

TEST(RowFillTimes, RecordsFromWhenTheTopRowsStayFull) {
  // 5 robots in 2 columns: 3 rows, the last partial.
  RowFillTimes fill(2, 0.1);
  Scene s(5);
  for (std::size_t r = 0; r < 5; ++r)
    s.put(r, static_cast<int>(r / 2), static_cast<int>(r % 2), 1.0);
  fill.observe(0.0, s.state);
  EXPECT_EQ(fill.rows(), 3);
  EXPECT_EQ(fill.full_rows(), 0);
  EXPECT_TRUE(std::isnan(fill.full_since(1)));
  s.put(2, 1, 0, 0.0);  // row 1 filled first: nothing counts while row 0 is not
  s.put(3, 1, 1, 0.0);
  fill.observe(0.5, s.state);
  EXPECT_EQ(fill.full_rows(), 0);
  s.put(0, 0, 0, 0.1);  // exactly epsilon away counts, as for the convergence detector
  s.put(1, 0, 1, 0.0);
  fill.observe(1.0, s.state);
  EXPECT_EQ(fill.full_rows(), 2);
  EXPECT_DOUBLE_EQ(fill.full_since(1), 1.0);
  EXPECT_DOUBLE_EQ(fill.full_since(2), 1.0);
  EXPECT_TRUE(std::isnan(fill.full_since(3)));     // the partial last row is never full
  EXPECT_TRUE(std::isnan(fill.in_place_since()));  // robot 4 is not on its place yet
  s.put(4, 2, 0, 0.0);
  fill.observe(2.0, s.state);
  EXPECT_DOUBLE_EQ(fill.full_since(2), 1.0);
  EXPECT_DOUBLE_EQ(fill.in_place_since(), 2.0);
  s.put(1, 0, 1, 0.2);  // row 0 breaks: every count restarts
  fill.observe(3.0, s.state);
  EXPECT_EQ(fill.full_rows(), 0);
  EXPECT_TRUE(std::isnan(fill.full_since(1)));
  EXPECT_TRUE(std::isnan(fill.full_since(2)));
  EXPECT_TRUE(std::isnan(fill.in_place_since()));
  s.put(1, 0, 1, 0.0);
  fill.observe(4.0, s.state);
  EXPECT_DOUBLE_EQ(fill.in_place_since(), 4.0);
  s.put(4, 3, 0, 0.0);  // on a place below the formation: not a valid end configuration
  fill.observe(5.0, s.state);
  EXPECT_TRUE(std::isnan(fill.in_place_since()));
  EXPECT_DOUBLE_EQ(fill.full_since(2), 4.0);
  EXPECT_DOUBLE_EQ(fill.full_since(1), 4.0);
  EXPECT_DOUBLE_EQ(fill.full_since(2), 4.0);
  EXPECT_TRUE(std::isnan(fill.full_since(0)));
  EXPECT_TRUE(std::isnan(fill.full_since(4)));
}

TEST(RowFillTimes, CountsOnlyTheRobotsTakingPartAndPlacesOfTheFormation) {
  RowFillTimes fill(2, 0.1);
  Scene s(5);
  s.put(0, 0, 0, 0.0);
  s.put(1, 0, 1, 0.0);
  s.put(2, 1, 0, 0.0);
  s.put(3, 1, 1, 0.0);
  s.put(4, 2, 0, 0.0);
  fill.observe(1.0, s.state);
  EXPECT_EQ(fill.rows(), 3);
  EXPECT_EQ(fill.full_rows(), 2);
  // Robot 4 leaves (a fault): 4 robots, 2 rows, all full; the new n_r starts afresh.
  std::vector<std::uint8_t> part{1, 1, 1, 1, 0};
  fill.observe(2.0, s.state, &part);
  EXPECT_EQ(fill.rows(), 2);
  EXPECT_EQ(fill.full_rows(), 2);
  EXPECT_DOUBLE_EQ(fill.full_since(2), 2.0);
  // Robot 3 leaves too: 3 robots in 2 rows, and robot 3's place is no longer filled.
  part[3] = 0;
  fill.observe(3.0, s.state, &part);
  EXPECT_EQ(fill.full_rows(), 1);
  EXPECT_DOUBLE_EQ(fill.full_since(1), 2.0);
  // A desired place outside the formation (a column or row that does not exist) fills nothing.
  s.put(2, 1, 5, 0.0);
  s.put(0, -1, 0, 0.0);
  fill.observe(4.0, s.state, &part);
  EXPECT_EQ(fill.full_rows(), 0);
}

TEST(RowFillTimes, RejectsBadParameters) {
  EXPECT_THROW(RowFillTimes(0, 0.1), std::invalid_argument);
  EXPECT_THROW(RowFillTimes(4, 0.0), std::invalid_argument);
  EXPECT_THROW(RowFillTimes(4, NAN), std::invalid_argument);
}

TEST(RowFillTimes, AgreesWithABruteForceRecountOfRandomHistories) {
  // Independent truth: keep every instant's filled places and recount, for every k, the
  // earliest instant from which each later one has rows 0..k-1 filled.
  std::mt19937_64 rng(20261224);
  for (int history = 0; history < 200; ++history) {
    const int columns = 1 + static_cast<int>(rng() % 4);
    const std::size_t n = 1 + rng() % 12;
    const int rows = static_cast<int>((n + columns - 1) / columns);
    RowFillTimes fill(columns, 0.1);
    Scene s(n);
    std::vector<std::vector<std::vector<bool>>> seen;  // [instant][i][j]
    std::vector<bool> all_on;                          // [instant]: every robot on a place
    const int instants = 1 + static_cast<int>(rng() % 30);
    for (int t = 0; t < instants; ++t) {
      std::vector<std::vector<bool>> filled(rows, std::vector<bool>(columns, false));
      bool all = true;
      for (std::size_t r = 0; r < n; ++r) {
        const int i = static_cast<int>(rng() % (rows + 1)) - (rng() % 8 == 0 ? 1 : 0);
        const int j = static_cast<int>(rng() % columns);
        const double off = rng() % 3 == 0 ? 0.3 : 0.05;
        s.put(r, i, j, off);
        if (off < 0.1 && i >= 0 && i < rows) filled[i][j] = true;
        all = all && off < 0.1 && i >= 0 && i < rows;
      }
      seen.push_back(filled);
      all_on.push_back(all);
      fill.observe(t, s.state);
    }
    auto rows_full = [&](int at, int k) {
      for (int i = 0; i < k; ++i)
        for (int j = 0; j < columns; ++j)
          if (!seen[at][i][j]) return false;
      return true;
    };
    for (int k = 1; k <= rows; ++k) {
      int from = instants;
      while (from > 0 && rows_full(from - 1, k)) --from;
      if (from == instants)
        EXPECT_TRUE(std::isnan(fill.full_since(k))) << history << " k " << k;
      else
        EXPECT_DOUBLE_EQ(fill.full_since(k), from) << history << " k " << k;
    }
    int from = instants;
    while (from > 0 && all_on[from - 1] && rows_full(from - 1, rows - 1)) --from;
    if (from == instants)
      EXPECT_TRUE(std::isnan(fill.in_place_since())) << history;
    else
      EXPECT_DOUBLE_EQ(fill.in_place_since(), from) << history;
  }
}

TEST(RowFillTimes, OnRealRunsTheMilestonesComeInRowOrderAndNoLaterThanConvergence) {
  // Three runs of the crowded random series (40-100 robots, n_c = 10: 4-10 rows) and level 4.
  struct Case {
    const char* scenario;
    long run;
  };
  // Each with the rules profile engine (t_c from the statuses: every robot on its place at or
  // before it) and text (t_c the start of the hold: exactly when every robot is on its place).
  for (const Case c : {Case{"random-nc10-crowd", 70}, Case{"random-nc10", 100}, Case{"level-4", 0}})
    for (const char* rules : {"engine", "text"}) {
      const Scenario base = load_builtin(c.scenario);
      const Scenario sc = apply_rules_option(std::span<const Scenario>(&base, 1), rules).front();
      for (const PolicyKind kind : {PolicyKind::Local, PolicyKind::Optimal}) {
        const int n = sc.robot_count(c.run, run_seed(sc, c.run, kDefaultCampaignSeed));
        RowFillTimes fill(sc.formation_for(n).columns, sc.simulation.convergence.epsilon_m);
        const SimulationOutput watched =
            simulate_run(sc, c.run, kind, kDefaultCampaignSeed,
                         {.watch = [&](const Simulation& s, const GoalPolicy&) {
                           fill.observe(s.time(), s.state());
                         }});
        const SimulationOutput plain = simulate_run(sc, c.run, kind, kDefaultCampaignSeed);
        ASSERT_TRUE(watched.result.outcome.converged()) << c.scenario;
        EXPECT_EQ(watched.result.outcome.convergence_time_s,
                  plain.result.outcome.convergence_time_s);
        EXPECT_EQ(watched.result.steps, plain.result.steps);
        const double t_c = watched.result.outcome.convergence_time_s;
        EXPECT_EQ(fill.rows(), (n + sc.formation_for(n).columns - 1) / sc.formation_for(n).columns);
        double before = 0.0;
        for (int k = 1; k < fill.rows(); ++k) {
          const double since = fill.full_since(k);
          ASSERT_TRUE(std::isfinite(since)) << c.scenario << " k " << k;
          EXPECT_LE(since, t_c) << c.scenario << " k " << k;
          EXPECT_GE(since, before) << c.scenario << " k " << k;
          before = since;
        }
        if (std::string(rules) == "text")
          EXPECT_EQ(fill.in_place_since(), t_c) << c.scenario;
        else
          EXPECT_LE(fill.in_place_since(), t_c) << c.scenario;
        EXPECT_GE(fill.in_place_since(), before) << c.scenario;
      }
    }
}
