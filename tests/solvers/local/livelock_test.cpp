// The antiphase goal swap of issue 8 (solvers/local/README.md, interpretation 14), rebuilt as
// a deterministic configuration of the rule engine alone: no movement, no seed. 22 robots,
// n_c = 4 (middle column 1): rows 0-3 full, row 4 holds (4,0), (4,2), (4,3); (4,1) is free.
// Robot A sits between rows 4 and 5 at (4.681, 1.486), robot B at (5.085, 1.067): both have
// p_clos (5,1) in the middle column and see each other sideways, so under the literal Eq. 2.5
// each dominates the other. The configuration is the one a crowded run was stuck in; A and B
// stand still there because their goals flip faster than a robot can turn.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "swarmform/local/rules.hpp"

namespace {

using namespace swarmform;
using namespace swarmform::local;

/// Robots at fixed formation coordinates running Algorithm 3 at 10 Hz, each sensing just
/// before its own update and seeing the others' latest publications (Visibility::AfterUpdate).
struct StaticWorld {
  Geometry g{4, 1.4};
  LocalParams p;
  std::vector<Vec2> f;
  std::vector<RobotVars> vars;
  std::vector<Published> pub;
  Workspace ws;

  Place clos(Vec2 x) const {
    const int i = std::max(0, static_cast<int>(std::lround(x.x)));
    const int j = std::clamp(static_cast<int>(std::lround(x.y)), 0, g.columns - 1);
    return {i, j};
  }
  void start() {
    vars.assign(f.size(), RobotVars{});
    pub.assign(f.size(), Published{});
    for (std::size_t r = 0; r < f.size(); ++r) {
      vars[r].id = static_cast<int>(r);
      vars[r].has_desired = true;  // every robot is within V_s of its p_clos
      vars[r].desired = clos(f[r]);
      pub[r] = vars[r].publish();
    }
  }
  void update(int r, double t) {
    std::vector<Neighbour> sensed;
    const auto rr = static_cast<std::size_t>(r);
    for (std::size_t k = 0; k < f.size(); ++k) {
      if (k == rr) continue;
      const double dist = g.spacing_m * std::hypot(f[k].x - f[rr].x, f[k].y - f[rr].y);
      if (dist > p.vision_large_m(g.spacing_m)) continue;
      Neighbour n;
      n.id = static_cast<int>(k);
      n.distance_m = dist;
      n.f = f[k];
      n.clos = clos(f[k]);
      n.pub = pub[k];
      sensed.push_back(n);
    }
    std::sort(sensed.begin(), sensed.end(), [](const Neighbour& a, const Neighbour& b) {
      return a.distance_m < b.distance_m || (a.distance_m == b.distance_m && a.id < b.id);
    });
    update_goal(vars[rr], SelfView{f[rr], clos(f[rr])}, sensed, g, p, t, ws);
    pub[rr] = vars[rr].publish();
  }
};

constexpr int kA = 20, kB = 19;

StaticWorld stuck_configuration(bool tiebreak) {
  StaticWorld w;
  w.p.middle_column_tiebreak = tiebreak;
  w.f.resize(22);
  int r = 0;
  auto put = [&](double i, double j) {
    while (r == kA || r == kB) ++r;
    w.f[static_cast<std::size_t>(r++)] = {i, j};
  };
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) put(i, j);
  put(4, 0);
  put(4, 2);
  put(4, 3);
  put(5, 0);
  w.f[kA] = {4.681, 1.486};
  w.f[kB] = {5.085, 1.067};
  w.start();
  // The phase of the cycle as recorded: A wants the free place, B the place right of its
  // p_clos, both with movement strategy Right (their last side moves).
  w.vars[kA].desired = {4, 1};
  w.vars[kB].desired = {5, 2};
  w.vars[kA].strategy = w.vars[kB].strategy = Strategy::Right;
  w.pub[kA] = w.vars[kA].publish();
  w.pub[kB] = w.vars[kB].publish();
  return w;
}

/// Runs 20 s of updates (B just before A in each period, as in the recorded run, or the
/// reverse) and returns the number of goal changes of A and B in the last 10 s.
int late_goal_changes(StaticWorld& w, bool b_first) {
  int changes = 0;
  for (int tick = 0; tick < 200; ++tick) {
    const double t = 0.1 * tick;
    const Place a0 = w.vars[kA].desired, b0 = w.vars[kB].desired;
    for (std::size_t r = 0; r < w.f.size(); ++r) {
      const int id = static_cast<int>(r);
      if (id == kA || id == kB) continue;
      w.update(id, t);
    }
    w.update(b_first ? kB : kA, t + 0.01);
    w.update(b_first ? kA : kB, t + 0.02);
    if (tick >= 100)
      changes += (w.vars[kA].desired != a0 ? 1 : 0) + (w.vars[kB].desired != b0 ? 1 : 0);
  }
  return changes;
}

TEST(LocalLivelock, LiteralMiddleColumnDominanceSwapsForever) {
  // The literal rule without the goal hold: A and B dominate each other and swap in antiphase
  // at every update.
  StaticWorld w = stuck_configuration(false);
  w.p.goal_hold_s = 0.0;
  EXPECT_GE(late_goal_changes(w, /*b_first=*/true), 150);
}

TEST(LocalLivelock, GoalHoldEndsTheLiteralSwap) {
  // The same standing pair with the goal hold (LocalParams::goal_hold_s, issue 41): neither
  // robot moves (a static world), so each may not return to the goal it left until it has
  // held the new one for 0.5 s; the antiphase breaks and the goals stop changing, in either
  // update order. No seed and no movement: the cycle and its end are the rules' alone.
  for (bool b_first : {true, false}) {
    StaticWorld w = stuck_configuration(false);
    ASSERT_EQ(w.p.goal_hold_s, 0.5);
    EXPECT_EQ(late_goal_changes(w, b_first), 0) << "b_first " << b_first;
    StaticWorld off = stuck_configuration(false);
    off.p.goal_hold_s = 0.0;
    EXPECT_GE(late_goal_changes(off, b_first), 150) << "b_first " << b_first;
  }
}

TEST(LocalLivelock, TieBreakSettlesTheFreePlace) {
  for (bool b_first : {true, false}) {
    StaticWorld w = stuck_configuration(true);
    EXPECT_EQ(late_goal_changes(w, b_first), 0) << "b_first " << b_first;
    // A (nearer the front) takes the free place; B stays in the last row.
    EXPECT_EQ(w.vars[kA].desired, (Place{4, 1})) << "b_first " << b_first;
    EXPECT_EQ(w.vars[kB].desired.i, 5) << "b_first " << b_first;
  }
}

TEST(LocalLivelock, TieBreakMakesDominanceAntisymmetric) {
  // Brute force over sideways middle-column pairs: exactly one of the two dominates.
  const Geometry g{4, 1.4};
  LocalParams p;
  for (double di = -0.45; di <= 0.45; di += 0.05)
    for (double dj = 0.2; dj <= 0.45; dj += 0.05) {
      const Vec2 fa{5.0 - di / 2, 1.0 + dj / 2}, fb{5.0 + di / 2, 1.0 - dj / 2};
      auto make = [&](int id, Vec2 f) {
        RobotVars v;
        v.id = id;
        v.has_desired = true;
        v.desired = {5, 1};
        return std::pair{v, SelfView{f, Place{5, 1}}};
      };
      auto [va, ma] = make(0, fa);
      auto [vb, mb] = make(1, fb);
      Neighbour nb_of_a{1, 1.4 * std::hypot(di, dj), fb, Place{5, 1}, vb.publish()};
      Neighbour na_of_b{0, 1.4 * std::hypot(di, dj), fa, Place{5, 1}, va.publish()};
      const Classified ab = classify(va, ma, nb_of_a, g, p);
      const Classified ba = classify(vb, mb, na_of_b, g, p);
      if ((ab.link == Quartile::Left || ab.link == Quartile::Right) &&
          (ba.link == Quartile::Left || ba.link == Quartile::Right)) {
        EXPECT_NE(ab.dominant, ba.dominant) << "di " << di << " dj " << dj;
      }
    }
}

}  // namespace
