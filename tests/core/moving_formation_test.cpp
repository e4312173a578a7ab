// The moving formation (moving_formation.hpp): the schedule against its closed form, the change times,
// the error summary on a series with a known answer, and whole runs whose robots follow.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "../support/event_outputs.hpp"
#include "swarmform/core/moving_formation.hpp"
#include "swarmform/core/reorganise.hpp"
#include "swarmform/core/simulation.hpp"

using namespace swarmform;

namespace {

using test_support::formation_reachable;
using test_support::summary_of;

MovingFormationParams path(std::vector<Vec2> wp, std::vector<double> v) {
  MovingFormationParams m;
  m.waypoints = std::move(wp);
  m.speeds_mps = std::move(v);
  return m;
}
}  // namespace

TEST(Motion, OriginFollowsThePolylineAtItsSpeeds) {
  FormationDef f;  // o = (0, 0)
  const MovingFormationParams m = path({{3.0, 0.0}, {3.0, 4.0}}, {0.3, 0.5});
  EXPECT_DOUBLE_EQ(m.path_time_s(f.origin), 10.0 + 8.0);
  const FormationDef a = formation_at(f, m, 5.0);  // half-way along segment 0
  EXPECT_NEAR(a.origin.x, 1.5, 1e-12);
  EXPECT_NEAR(a.origin.y, 0.0, 1e-12);
  const FormationDef b = formation_at(f, m, 14.0);  // 4 s into segment 1 at 0.5 m/s
  EXPECT_NEAR(b.origin.x, 3.0, 1e-12);
  EXPECT_NEAR(b.origin.y, 2.0, 1e-12);
  const FormationDef c = formation_at(f, m, 100.0);  // clamped: stays at the last waypoint
  EXPECT_EQ(c.origin.x, 3.0);
  EXPECT_EQ(c.origin.y, 4.0);
  EXPECT_EQ(c.column_dir.x, f.column_dir.x);  // no rotation asked for
  EXPECT_EQ(c.column_dir.y, f.column_dir.y);
  EXPECT_EQ(c.spacing_m, f.spacing_m);
  EXPECT_EQ(c.columns, f.columns);
}

TEST(Motion, ColumnDirectionRotatesAtTheRateUntilTheEnd) {
  FormationDef f;  // b1 = (0, 1): angle 90 degrees (x towards y)
  MovingFormationParams m;
  m.rotation_dps = 5.0;
  m.duration_s = 12.0;
  for (const double tau : {0.0, 3.0, 7.5, 12.0, 30.0}) {
    const FormationDef a = formation_at(f, m, tau);
    const double angle = (90.0 + 5.0 * std::min(tau, 12.0)) * std::numbers::pi / 180.0;
    EXPECT_NEAR(a.column_dir.x, std::cos(angle), 1e-12) << tau;
    EXPECT_NEAR(a.column_dir.y, std::sin(angle), 1e-12) << tau;
    EXPECT_EQ(a.origin.x, 0.0);
  }
}

TEST(Motion, ChangeTimesAreStartCornersAndEnd) {
  FormationDef f;
  MovingFormationParams m = path({{3.0, 0.0}, {3.0, 4.0}}, {0.3, 0.5});
  const std::vector<double> c = motion_change_times(f, m);
  ASSERT_EQ(c.size(), 3u);
  EXPECT_DOUBLE_EQ(c[0], 0.0);
  EXPECT_DOUBLE_EQ(c[1], 10.0);
  EXPECT_DOUBLE_EQ(c[2], 18.0);
  m.duration_s = 25.0;  // rotation or rest after the path: the end moves, not the corner
  EXPECT_DOUBLE_EQ(motion_change_times(f, m).back(), 25.0);
}

TEST(Motion, SummaryOfAKnownSeries) {
  // Mean error 1.0 until t = 3, then 0.1 (max 0.3) until t = 10, motion from 2 to 8, one
  // corner at +4 (t = 6) where the mean jumps to 0.5 for one sample.
  std::vector<FormationErrorSample> s;
  for (int k = 0; k <= 100; ++k) {
    const double t = 0.1 * k;
    double mean = t < 3.0 - 1e-9 ? 1.0 : 0.1;
    if (std::fabs(t - 6.0) < 1e-9) mean = 0.5;
    s.push_back({t, mean, 3.0 * mean});
  }
  const MovingFormationSummary m = summarise_motion(s, 2.0, 8.0, {0.0, 4.0, 6.0}, 0.2, 1.4);
  EXPECT_NEAR(m.settle_s, 6.1 - 2.0, 1e-9);  // the jump at 6.0 restarts the settling
  EXPECT_NEAR(m.worst_settle_s, 1.0, 1e-9);  // start: 2 -> 3; corner 6 -> 6.1; end 8 -> 8
  EXPECT_NEAR(m.settled_mean_m, 0.1, 1e-12);
  EXPECT_NEAR(m.settled_max_m, 0.3, 1e-12);
  EXPECT_NEAR(m.moving_max_m, 3.0, 1e-12);
  EXPECT_FALSE(m.lost);  // 0.3 <= d/2 = 0.7
  const MovingFormationSummary tight = summarise_motion(s, 2.0, 8.0, {0.0, 4.0, 6.0}, 0.2, 0.5);
  EXPECT_TRUE(tight.lost);  // 0.3 > 0.25
  const MovingFormationSummary never = summarise_motion(s, 2.0, 8.0, {0.0, 6.0}, 0.05, 1.4);
  EXPECT_TRUE(std::isnan(never.settle_s));
  EXPECT_TRUE(never.lost);
}

TEST(Motion, ValidatorRejectsSpeedsAboveVmaxAndMismatchedLists) {
  MovingFormationParams m = path({{3.0, 0.0}}, {1.2});
  EXPECT_THROW(m.validate(1.1), std::invalid_argument);
  m.speeds_mps = {1.1};
  EXPECT_NO_THROW(m.validate(1.1));
  m.speeds_mps = {0.3, 0.3};
  EXPECT_THROW(m.validate(1.1), std::invalid_argument);
  MovingFormationParams r;
  r.rotation_dps = 5.0;  // a rotation alone needs a duration
  EXPECT_THROW(r.validate(1.1), std::invalid_argument);
  r.rotation_dps = 120.0;
  r.duration_s = 10.0;
  EXPECT_THROW(r.validate(1.1), std::invalid_argument);
}

namespace {
// n robots placed exactly on the first n places of the default formation (3 columns).
struct Placed {
  FormationDef def;
  InitialConfiguration initial;
  std::vector<Place> goals;
};
Placed placed(int n) {
  Placed p;
  p.def.columns = 3;
  const FormationSpace fs(p.def);
  for (int k = 0; k < n; ++k) {
    p.goals.push_back(fs.place_of_index(k));
    p.initial.positions.push_back(fs.to_world(p.goals.back()));
    p.initial.headings.push_back(0.0);  // facing +x, the direction of the first segment
  }
  return p;
}
}  // namespace

TEST(Motion, RobotsFollowAMovingRotatingFormation) {
  // 6 robots on their places; the formation moves 6 m at 0.3 m/s then 3 m down at 0.3 m/s
  // while turning at 5 deg/s (farthest place 2 d from o: 0.3 + 0.087 x 2.9 < V = 1 m/s).
  const Placed p = placed(6);
  FixedGoalPolicy policy(p.goals);
  SimulationParams sp;
  sp.time_limit_s = 120.0;
  sp.motion = path({{6.0, 0.0}, {6.0, 3.0}}, {0.3, 0.3});
  sp.motion.rotation_dps = 5.0;
  sp.motion.start_s = 1.0;
  Simulation sim(FormationSpace(p.def), sp, p.initial, policy, 7);
  const SimulationResult res = sim.run();
  const MovingFormationSummary& m = summary_of(res);
  EXPECT_DOUBLE_EQ(m.start_s, 1.0);
  EXPECT_NEAR(m.end_s, 31.0, 1e-9);
  EXPECT_FALSE(m.lost);
  EXPECT_TRUE(std::isfinite(m.settle_s));
  EXPECT_LT(m.settled_mean_m, 0.2);
  // After the motion the run converges at rest, at the end of the path, rotated by 150 deg.
  ASSERT_TRUE(res.outcome.converged());
  EXPECT_GT(res.outcome.convergence_time_s, m.end_s - 1e-9);
  EXPECT_NEAR(sim.formation().def().origin.x, 6.0, 1e-12);
  EXPECT_NEAR(sim.formation().def().origin.y, 3.0, 1e-12);
  const double angle = (90.0 + 150.0) * std::numbers::pi / 180.0;
  EXPECT_NEAR(sim.formation().def().column_dir.x, std::cos(angle), 1e-9);
  EXPECT_NEAR(sim.formation().def().column_dir.y, std::sin(angle), 1e-9);
  // Every goal position is its place in the final formation, every robot within epsilon.
  const SwarmState& st = sim.state();
  for (std::size_t r = 0; r < st.size(); ++r) {
    const Vec2 w = sim.formation().to_world(st.goal(r));
    EXPECT_EQ(st.goal_x[r], w.x);
    EXPECT_EQ(st.goal_y[r], w.y);
    EXPECT_LE(abs(st.position(r) - w), sp.convergence.epsilon_m + 1e-12);
  }
  // The series: one sample per sensing period from t = 0, the first at rest (error 0).
  ASSERT_GT(formation_error_series(res.events).size(), 300u);
  EXPECT_EQ(formation_error_series(res.events).front().time_s, 0.0);
  EXPECT_LT(formation_error_series(res.events).front().max_m, 1e-12);
  EXPECT_NEAR(formation_error_series(res.events)[10].time_s, 1.0, 1e-9);
}

TEST(Motion, StartsAtConvergenceAndIsDeterministic) {
  const Placed p = placed(4);
  SimulationParams sp;
  sp.time_limit_s = 60.0;
  sp.motion = path({{0.0, 3.0}}, {0.3});
  sp.motion.start_at_convergence = true;
  auto once = [&] {
    FixedGoalPolicy policy(p.goals);
    Simulation sim(FormationSpace(p.def), sp, p.initial, policy, 11);
    const SimulationResult res = sim.run();
    return std::pair{res, sim.state_hash()};
  };
  const auto [res, hash] = once();
  // Already on their places: the first convergence is at t ~ 0 and the hold of 2 s ends it.
  EXPECT_NEAR(moving_formation_outputs(res.events).first_convergence_s, 0.0, 0.02);
  EXPECT_NEAR(summary_of(res).start_s, sp.convergence.hold_s, 0.02);
  EXPECT_NEAR(summary_of(res).end_s - summary_of(res).start_s, 10.0, 1e-9);
  EXPECT_TRUE(res.outcome.converged());
  EXPECT_FALSE(summary_of(res).lost);
  EXPECT_EQ(once().second, hash);
}

TEST(Motion, RejectedWithFaultsThatChangeTheRobots) {
  SimulationParams sp;
  sp.motion = path({{1.0, 0.0}}, {0.3});
  sp.faults.remove_fraction = 0.2;
  EXPECT_THROW(sp.validate(), std::invalid_argument);
}
