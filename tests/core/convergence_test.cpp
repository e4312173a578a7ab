// The shared convergence detector: valid end configurations, hold time, failure labels.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "swarmform/core/convergence.hpp"
#include "swarmform/core/swarm_state.hpp"

using namespace swarmform;

TEST(Convergence, ValidEndConfigurations) {
  // n = 13, n_c = 5: rows 0, 1 full, 3 robots anywhere in row 2.
  std::vector<int> gi, gj;
  for (int k = 0; k < 10; ++k) gi.push_back(k / 5), gj.push_back(k % 5);
  gi.insert(gi.end(), {2, 2, 2});
  gj.insert(gj.end(), {0, 4, 2});
  EXPECT_TRUE(is_valid_end_configuration(gi, gj, 5));
  gj[12] = 4;  // duplicate place
  EXPECT_FALSE(is_valid_end_configuration(gi, gj, 5));
  gj[12] = 3;
  gi[3] = 2;  // hole in row 0, four robots in row 2
  gj[3] = 1;
  EXPECT_FALSE(is_valid_end_configuration(gi, gj, 5));
  // A robot below the last row.
  std::vector<int> a{0, 0, 1}, b{0, 1, 0};
  EXPECT_TRUE(is_valid_end_configuration(a, b, 2));
  a[2] = 2;
  EXPECT_FALSE(is_valid_end_configuration(a, b, 2));
  // Full last row; invalid column.
  std::vector<int> c{0, 0}, d{0, 1};
  EXPECT_TRUE(is_valid_end_configuration(c, d, 2));
  d[1] = 2;
  EXPECT_FALSE(is_valid_end_configuration(c, d, 2));
}

namespace {
SwarmState two_robots_on_places() {
  SwarmState s;
  s.resize(2);
  s.goal_i = {0, 0};
  s.goal_j = {0, 1};
  s.goal_x = {0.0, 1.4};
  s.goal_y = {0.0, 0.0};
  s.x = {0.0, 1.4};
  s.y = {0.05, 0.0};
  return s;
}
}  // namespace

TEST(Convergence, ReportsStartOfHold) {
  ConvergenceParams p;
  p.hold_s = 2.0;
  ConvergenceDetector det(p, 2, 2);
  SwarmState s = two_robots_on_places();
  s.x[0] = 5.0;  // not yet there
  det.goals_changed(s);
  EXPECT_FALSE(det.observe(s, 0.5));
  s.x[0] = 0.0;
  bool done = false;
  double t = 1.0;
  for (; t < 10.0 && !done; t += 0.25) done = det.observe(s, t);
  ASSERT_TRUE(done);
  EXPECT_EQ(det.outcome().label, RunLabel::Converged);
  EXPECT_DOUBLE_EQ(det.outcome().convergence_time_s, 1.0);
}

TEST(Convergence, HoldIsBrokenByLeaving) {
  ConvergenceParams p;
  ConvergenceDetector det(p, 2, 2);
  SwarmState s = two_robots_on_places();
  det.goals_changed(s);
  EXPECT_FALSE(det.observe(s, 0.0));
  EXPECT_FALSE(det.observe(s, 1.5));
  s.y[1] = 0.2;  // leaves epsilon
  EXPECT_FALSE(det.observe(s, 1.9));
  s.y[1] = 0.0;
  EXPECT_FALSE(det.observe(s, 2.5));
  EXPECT_FALSE(det.observe(s, 4.0));
  EXPECT_TRUE(det.observe(s, 4.5));
  EXPECT_DOUBLE_EQ(det.outcome().convergence_time_s, 2.5);
}

TEST(Convergence, InvalidGoalsNeverConverge) {
  ConvergenceParams p;
  p.stall_window_s = 5.0;
  ConvergenceDetector det(p, 2, 2);
  SwarmState s = two_robots_on_places();
  s.goal_j[1] = 0;  // both claim (0, 0)
  s.goal_x[1] = 0.0;
  s.x[1] = 0.0;
  det.goals_changed(s);
  bool done = false;
  for (double t = 0; t < 20 && !done; t += 0.1) done = det.observe(s, t);
  ASSERT_TRUE(done);
  EXPECT_EQ(det.outcome().label, RunLabel::Deadlock);  // nothing moves, nothing changes
}

TEST(Convergence, CyclingGoalsAreNeverAnEarlyStop) {
  // A goal set that recurs again and again is not proof of a livelock (issue 8: 7 of 9 such
  // runs converged when left alone): the run goes on, and only a run that reaches the time
  // limit while cycling is labelled oscillation.
  ConvergenceParams p;
  p.oscillation_repeats = 3;
  ConvergenceDetector det(p, 2, 2);
  SwarmState s = two_robots_on_places();
  s.x[0] = 9.0;
  for (int k = 0; k < 50; ++k) {
    s.goal_j[0] = k % 2 ? 1 : 0;  // A, B, A, B, ...
    s.goal_j[1] = k % 2 ? 0 : 1;
    det.goals_changed(s);
    EXPECT_FALSE(det.observe(s, 0.1 * k));
  }
  EXPECT_EQ(det.outcome().label, RunLabel::Running);
  det.finish_at_limit(50.0);  // the last change (4.9 s) lies within the 60 s window
  EXPECT_EQ(det.outcome().label, RunLabel::Oscillation);
  // Cycling long before the end, then quiet: a plain timeout.
  ConvergenceDetector late(p, 2, 2);
  for (int k = 0; k < 10; ++k) {
    s.goal_j[0] = k % 2 ? 1 : 0;
    s.goal_j[1] = k % 2 ? 0 : 1;
    late.goals_changed(s);
    late.observe(s, 0.1 * k);
  }
  late.finish_at_limit(600.0);
  EXPECT_EQ(late.outcome().label, RunLabel::Timeout);
  ConvergenceDetector det2(p, 2, 2);
  det2.finish_at_limit(600.0);
  EXPECT_EQ(det2.outcome().label, RunLabel::Timeout);
  EXPECT_EQ(to_string(RunLabel::Timeout), "timeout");
}

TEST(Convergence, SlowProgressIsNoDeadlock) {
  // Robots that move more than still_m (1 cm) per window, however slowly otherwise: never a
  // deadlock (the old "progress below 5 cm per window" rule labelled such runs).
  ConvergenceParams p;
  p.stall_window_s = 5.0;
  ConvergenceDetector det(p, 2, 2);
  SwarmState s = two_robots_on_places();
  s.x[0] = 9.0;
  det.goals_changed(s);
  for (int k = 0; k < 400; ++k) {
    s.x[0] -= 3e-4;  // 1.5 cm per 5 s window, far from the goal
    ASSERT_FALSE(det.observe(s, 0.1 * k)) << k;
  }
  // Standing still for a whole window with unchanged goals: deadlock.
  bool done = false;
  for (int k = 400; k < 600 && !done; ++k) done = det.observe(s, 0.1 * k);
  ASSERT_TRUE(done);
  EXPECT_EQ(det.outcome().label, RunLabel::Deadlock);
}

// Issue 41's frozen swarm as a history: nobody moves (less than still_m), while the goals
// flip at every 0.1 s update and the robots turn in place back and forth towards them. The old
// detector called that progress (goals changed, headings moved) and the run ran to its limit
// as `oscillation`; it is a deadlock, named at the end of the first window.
TEST(Convergence, AFrozenSwarmWithFlippingGoalsIsADeadlock) {
  ConvergenceParams p;
  p.stall_window_s = 5.0;
  ConvergenceDetector det(p, 2, 2);
  SwarmState s = two_robots_on_places();
  s.x[0] = 9.0;
  bool done = false;
  int k = 0;
  for (; k < 200 && !done; ++k) {
    s.goal_j[0] = k % 2 ? 1 : 0;  // A, B, A, B, ...
    s.goal_j[1] = k % 2 ? 0 : 1;
    det.goals_changed(s);
    s.heading_cos[1] = std::cos(k % 2 ? 1.68 : 2.30);  // turning in place
    s.heading_sin[1] = std::sin(k % 2 ? 1.68 : 2.30);
    s.x[1] += k % 2 ? 4e-3 : -4e-3;  // 4 mm wobble: below still_m = 1 cm
    done = det.observe(s, 0.1 * k);
  }
  ASSERT_TRUE(done);
  EXPECT_EQ(det.outcome().label, RunLabel::Deadlock);
  EXPECT_NEAR(0.1 * (k - 1), 5.0, 0.1 + 1e-9);  // at the end of the first window
  EXPECT_EQ(to_string(det.outcome().label), "deadlock");
}

// Robots that move back and forth (10 cm) while the goals cycle: no deadlock, and at the time
// limit the label is oscillation.
TEST(Convergence, RobotsMovingBackAndForthAreAnOscillation) {
  ConvergenceParams p;
  p.stall_window_s = 5.0;
  p.oscillation_repeats = 3;
  ConvergenceDetector det(p, 2, 2);
  SwarmState s = two_robots_on_places();
  s.x[0] = 9.0;
  for (int k = 0; k < 300; ++k) {
    s.goal_j[0] = k % 2 ? 1 : 0;
    s.goal_j[1] = k % 2 ? 0 : 1;
    det.goals_changed(s);
    s.x[1] += (k / 5) % 2 ? 0.02 : -0.02;  // 10 cm out, 10 cm back, every second
    ASSERT_FALSE(det.observe(s, 0.1 * k)) << k;
  }
  det.finish_at_limit(30.0);
  EXPECT_EQ(det.outcome().label, RunLabel::Oscillation);
}

TEST(Convergence, StillDistanceIsValidated) {
  ConvergenceParams p;
  EXPECT_NO_THROW(p.validate());
  EXPECT_DOUBLE_EQ(p.still_m, 0.01);
  for (double bad : {0.0, -1e-3, 1.5, std::nan("")}) {
    p.still_m = bad;
    EXPECT_THROW(p.validate(), std::invalid_argument) << bad;
  }
}

TEST(Convergence, EngineEndTestNeedsSettledStatusesAndNoHold) {
  ConvergenceParams p;
  p.end_test = RuleChoice::Engine;
  ConvergenceDetector det(p, 2, 2);
  SwarmState s = two_robots_on_places();
  det.goals_changed(s);
  EXPECT_FALSE(det.observe(s, 1.0, /*settled=*/false));  // on the places, statuses not yet
  EXPECT_TRUE(det.observe(s, 1.3, /*settled=*/true));
  EXPECT_EQ(det.outcome().label, RunLabel::Converged);
  EXPECT_DOUBLE_EQ(det.outcome().convergence_time_s, 1.3);  // no hold
  // Settled statuses in an invalid configuration never count.
  ConvergenceDetector bad(p, 2, 2);
  SwarmState b = two_robots_on_places();
  b.goal_j[1] = 0;
  b.goal_x[1] = 0.0;
  b.x[1] = 0.0;
  bad.goals_changed(b);
  EXPECT_FALSE(bad.observe(b, 1.0, true));
}
