// The rule engine of the local method: Eq. 2.5-2.9 and Algorithms 1-4 of the thesis
// (section 2.3.1). Design note and the list of interpretations: solvers/local/README.md.
//
// Why the functions look the way they do:
//  - Everything a robot knows of a neighbour is in `Neighbour` (sensed position and the
//    neighbour's published state); nothing reads live state of another robot.
//  - Delays are timers holding the instant a condition started; a timer is reset whenever
//    its condition is interrupted, so "delay uninterruptedly run out" (Algorithm 2) holds.
//  - Comparisons of elapsed time with a delay add `delay_tolerance_s`, so a delay of exactly
//    one update period (d_M = 0.1 s at f_update = 10 Hz) takes one period despite rounding.
//
// This file: the thesis's rules and Algorithm 3 (update_goal). local-crowd's rules are in
// crowd_rules.cpp, the stopped-robot rules in stopped_rules.cpp, the way out of a pocket of
// stopped robots in pocket_geometry.cpp; their shared helpers in rules_detail.hpp.
#include "swarmform/local/rules.hpp"

#include <algorithm>
#include <cmath>

#include "rules_detail.hpp"

namespace swarmform::local {
using namespace rules_detail;  // NOLINT(google-build-using-namespace): private helpers
namespace {

// Goal hold: a robot that moved less than this since it adopted its p_des has stood still
// (turning in place) [m]; the convergence detector's still distance (1 cm).
constexpr double kStandingM = 0.01;

}  // namespace

std::string_view to_string(Status s) {
  switch (s) {
    case Status::Moving:
      return "MOVING";
    case Status::Full:
      return "FULL";
    case Status::CLeft:
      return "C_LEFT";
    case Status::CRight:
      return "C_RIGHT";
    case Status::CBoth:
      return "C_BOTH";
    case Status::ULeft:
      return "U_LEFT";
    case Status::URight:
      return "U_RIGHT";
    case Status::UBoth:
      return "U_BOTH";
  }
  return "?";
}

Published RobotVars::publish() const {
  Published out;
  out.has_desired = has_desired;
  out.desired = desired;
  out.status = status;
  out.links = links;
  out.b_left = b_left;
  out.b_right = b_right;
  out.b_top = b_top;
  out.crowd = crowd;
  out.walled_left = walled_left;
  out.walled_right = walled_right;
  return out;
}

const Neighbour* find_neighbour(std::span<const Neighbour> sensed, int id) {
  if (id == kNoRobot) return nullptr;
  for (const Neighbour& n : sensed)
    if (n.id == id) return &n;
  return nullptr;
}

// Figure 2.1 sectors; the bounds are those of the thesis engine (atan2 in formation space).
Quartile quartile(Vec2 from, Vec2 to) {
  const double di = to.x - from.x;  // + is down (next row)
  const double dj = to.y - from.y;  // + is right (next column)
  const double adj = std::fabs(dj);
  if (di >= adj) return Quartile::Down;  // |a| <= 45 deg, and the coincident point
  if (-di > adj) return Quartile::Top;   // |a| > 135 deg
  return dj < 0.0 ? Quartile::Left : Quartile::Right;
}

// Eq. 2.5.
bool dominates(Quartile q, int own_clos_column, const Geometry& g) {
  switch (q) {
    case Quartile::Top:
      return true;
    case Quartile::Left:
      return own_clos_column <= g.middle();  // left half or middle
    case Quartile::Right:
      return own_clos_column >= g.middle();  // right half or middle
    case Quartile::Down:
      return false;
  }
  return false;
}

namespace {
// classify(), writing into `c` in place: update_links() classifies straight into its
// workspace. Returned by value, the 3-byte result was put together from byte stores and read
// back as a word, which stalled store-to-load forwarding on every neighbour (perf: two thirds
// of classify()'s samples at N = 200, as many of update_links()'s at the copy).
inline void classify_into(Classified& c, const RobotVars& self, const SelfView& me,
                          const Neighbour& k, const Geometry& g, const LocalParams& p) {
  c = Classified{};
  c.link = quartile(me.f, k.f);
  c.dominant = dominates(c.link, me.clos.j, g);
  if (p.middle_column_tiebreak && (c.link == Quartile::Left || c.link == Quartile::Right) &&
      me.clos.j == g.middle() && k.clos.j == g.middle()) {
    // Interpretation 14 (README): Eq. 2.5 lets two middle-column robots that see each other
    // sideways dominate each other; only the one nearer the front (then the smaller id) does.
    c.dominant = k.f.x < me.f.x || (k.f.x == me.f.x && k.id < self.id);
  }
  if (c.link == Quartile::Left || c.link == Quartile::Right) {
    // Border-column rule (Interpretation, README "Border columns"): the Left/Right link
    // implies the non-dominant robot's place next to the dominant robot's p_des; if that
    // place is outside the formation (or the dominant robot has no p_des) the pair is
    // vertical instead: Top if k is above R, else Down.
    const bool has = c.dominant ? k.pub.has_desired : self.has_desired;
    const Place base = c.dominant ? k.pub.desired : self.desired;
    const bool k_left = c.link == Quartile::Left;
    // Dominant k on the left: R sits at k's column + 1; R dominant, k on the left: k at R - 1.
    const int implied_j = c.dominant ? base.j + (k_left ? 1 : -1) : base.j + (k_left ? -1 : 1);
    if (!has || !column_valid(implied_j, g)) {
      c.link = (k.f.x < me.f.x) ? Quartile::Top : Quartile::Down;
      c.dominant = c.link == Quartile::Top;
    }
  }
  const bool inside_vs = k.distance_m <= p.vision_short_m(g.spacing_m);
  // Eq. 2.6 (dominant robot's p_des against the non-dominant robot's p_clos).
  switch (c.link) {
    case Quartile::Left:
    case Quartile::Right:
      if (c.dominant)
        c.eq26 = inside_vs && k.pub.has_desired && k.pub.desired.i == me.clos.i;
      else
        c.eq26 = inside_vs && self.has_desired && self.desired.i == k.clos.i;
      break;
    case Quartile::Top:  // k is dominant
      c.eq26 = inside_vs && k.pub.has_desired && k.pub.desired.j == me.clos.j;
      break;
    case Quartile::Down:
      c.eq26 = inside_vs;
      break;
  }
}
}  // namespace

Classified classify(const RobotVars& self, const SelfView& me, const Neighbour& k,
                    const Geometry& g, const LocalParams& p) {
  Classified c;
  classify_into(c, self, me, k, g, p);
  return c;
}

// Algorithm 1.
bool try_link(RobotVars& self, Quartile l, const Neighbour& k, std::span<const Neighbour> sensed) {
  const int r_l = self.links[idx(l)];             // current l-link of R_1
  const int r_o = k.pub.links[idx(opposite(l))];  // current o-link of R_2 (as published)
  auto closer_than_rl = [&] {
    const Neighbour* cur = find_neighbour(sensed, r_l);
    return cur == nullptr || k.distance_m < cur->distance_m;
  };
  if (r_l == kNoRobot && r_o == kNoRobot) return true;
  if (r_l == kNoRobot) return r_o == self.id;
  if (r_o == kNoRobot) return r_l == k.id || closer_than_rl();
  // Both exist.
  if (r_l == k.id) {
    if (r_o == self.id) return true;
    self.links[idx(l)] = kNoRobot;  // "l-link is cleared if R_l = R_2 and R_o != R_1"
    return false;
  }
  return closer_than_rl();
}

// Algorithm 3, lines 1-9.
void update_links(RobotVars& self, const SelfView& me, std::span<const Neighbour> sensed,
                  const Geometry& g, const LocalParams& p, Workspace& ws) {
  const double vs = p.vision_short_m(g.spacing_m);
  const double vl = p.vision_large_m(g.spacing_m);
  // Line 1: clear all linked robots located outside V_s (or no longer sensed at all).
  for (int& link : self.links) {
    const Neighbour* n = find_neighbour(sensed, link);
    if (n == nullptr || n->distance_m > vs) link = kNoRobot;
  }
  if (p.link_reset == RuleChoice::Engine) {
    // The engine's start of an update (LocalParams::link_reset): a Top/Down link is kept only
    // if its robot's p_des lies in R's p_des row, a Left/Right link only if in R's p_des column.
    for (int q = 0; q < 4; ++q) {
      const Neighbour* n = find_neighbour(sensed, self.links[q]);
      if (n == nullptr) continue;
      const bool vertical = q == idx(Quartile::Top) || q == idx(Quartile::Down);
      const bool same =
          self.has_desired && n->pub.has_desired &&
          (vertical ? n->pub.desired.i == self.desired.i : n->pub.desired.j == self.desired.j);
      if (!same) self.links[q] = kNoRobot;
    }
  }
  ws.classified.resize(sensed.size());
  ws.dominant.clear();
  ws.potential = {false, false, false, false};
  for (std::size_t n = 0; n < sensed.size(); ++n) {  // line 3, nearest first
    const Neighbour& k = sensed[n];
    if (k.distance_m > vl) {
      ws.classified[n] = Classified{};
      continue;
    }
    Classified& c = ws.classified[n];
    classify_into(c, self, me, k, g, p);                         // line 4
    if (c.dominant) ws.dominant.push_back(static_cast<int>(n));  // line 5
    // Algorithm 1, Require: R_1 cleared any link with R_2 that is not l.
    for (int q = 0; q < 4; ++q)
      if (q != idx(c.link) && self.links[q] == k.id) self.links[q] = kNoRobot;
    // Algorithm 1, Require: Eq. 2.6. A current link that no longer satisfies it is cleared.
    if (!c.eq26) {
      if (self.links[idx(c.link)] == k.id) self.links[idx(c.link)] = kNoRobot;
      continue;
    }
    ws.potential[idx(c.link)] = true;
    if (try_link(self, c.link, k, sensed)) self.links[idx(c.link)] = k.id;  // lines 6-8
  }
}

bool reached(const RobotVars& self, const SelfView& me, const Geometry& g, const LocalParams& p) {
  return self.has_desired && distance_to_place(me, self.desired, g) < p.reached_m;
}

// Algorithm 2 (the S_new part).
Status target_status(const RobotVars& self, const SelfView& me, std::span<const Neighbour> sensed,
                     const Geometry& g, const LocalParams& p) {
  if (!reached(self, me, g, p)) return Status::Moving;
  const int j = self.desired.j;
  const Neighbour* left = find_neighbour(sensed, self.links[idx(Quartile::Left)]);
  const Neighbour* right = find_neighbour(sensed, self.links[idx(Quartile::Right)]);
  // Interpretation (README "Status"): no Left-link on a non-border side is free space (C).
  const Status sl = left ? left->pub.status : Status::CLeft;
  const Status sr = right ? right->pub.status : Status::CRight;
  const bool cl = j != 0 && (sl == Status::CLeft || sl == Status::CBoth);
  const bool cr = j != g.columns - 1 && (sr == Status::CRight || sr == Status::CBoth);
  const bool ul = j != 0 && (sl == Status::Moving || sl == Status::ULeft || sl == Status::UBoth);
  const bool ur =
      j != g.columns - 1 && (sr == Status::Moving || sr == Status::URight || sr == Status::UBoth);
  if (cl && cr) return Status::CBoth;
  if (cr) return Status::CRight;
  if (cl) return Status::CLeft;
  if (ul && ur) return Status::UBoth;
  if (ul) return Status::ULeft;
  if (ur) return Status::URight;
  return Status::Full;
}

// Algorithm 2 with the delays d_F and d_U.
void update_status(RobotVars& self, const SelfView& me, std::span<const Neighbour> sensed,
                   const Geometry& g, const LocalParams& p, double t) {
  const Status next = target_status(self, me, sensed, g, p);
  const Status old = self.status;
  bool approve = true;
  if (old == Status::Full && next != Status::Full && next != Status::Moving) {
    // d_F: FULL changes to anything but MOVING only after S_new differed for d_F without break.
    if (self.full_change_since == kTimerOff) self.full_change_since = t;
    approve = elapsed(self.full_change_since, t, p.delay_full_s, p);
  } else {
    self.full_change_since = kTimerOff;
    // d_U: a U status is held at least d_U before it can become a C status.
    if (is_u(old) && is_c(next)) approve = elapsed(self.unsure_since, t, p.delay_unsure_s, p);
  }
  if (!approve) return;
  self.full_change_since = kTimerOff;
  if (is_u(next) && !is_u(old)) self.unsure_since = t;
  self.status = next;
}

// Eq. 2.7.
void update_indicators(RobotVars& self, const SelfView& me, std::span<const Neighbour> sensed,
                       const Workspace& ws, const Geometry& g, const LocalParams& p, double t) {
  const double vs = p.vision_short_m(g.spacing_m);
  const double vl = p.vision_large_m(g.spacing_m);
  bool left_new = me.clos.j != 0;
  bool right_new = me.clos.j != g.columns - 1;
  // N: robots with the same row of p_clos inside V_s, plus those inside V_l with MOVING.
  for (const Neighbour& k : sensed) {
    if (k.distance_m > vl || k.clos.i != me.clos.i) continue;
    if (!(k.distance_m <= vs || k.pub.status == Status::Moving)) continue;
    if (k.f.y < me.f.y)
      left_new = left_new && k.pub.b_left;  // j_k < j_1
    else
      right_new = right_new && k.pub.b_right;  // j_k >= j_1
  }
  // d_B: false -> true waits d_B uninterrupted; immediate in a new row (README "Indicators").
  const bool same_row = self.last_row == me.clos.i;
  auto apply = [&](bool& b, bool fresh, double& since) {
    if (!b && fresh && same_row) {
      if (since == kTimerOff) since = t;
      if (elapsed(since, t, p.delay_indicator_s, p)) {
        b = true;
        since = kTimerOff;
      }
    } else {
      b = fresh;
      since = kTimerOff;
    }
  };
  apply(self.b_left, left_new, self.left_since);
  apply(self.b_right, right_new, self.right_since);
  // B_top = i_clos != 0 and (B_top of the Top-link, or no robot inside the Top quartile).
  const Neighbour* top = find_neighbour(sensed, self.links[idx(Quartile::Top)]);
  if (me.clos.i == 0)
    self.b_top = false;
  else if (top != nullptr)
    self.b_top = top->pub.b_top;
  else
    self.b_top = !ws.potential[idx(Quartile::Top)];
}

// Eq. 2.8 and its rules.
Improvement improve(RobotVars& self, const SelfView& me, std::span<const Neighbour> sensed,
                    const Workspace& ws, const Geometry& g, const LocalParams& p, double t) {
  Improvement out;
  // Engine (LocalParams::strategy_update): the d_M timer survives lapses of the wish.
  const bool engine_m = p.strategy_update == RuleChoice::Engine;
  if (!self.has_desired ||
      distance_to_place(me, self.desired, g) >= p.improve_distance_d * g.spacing_m) {
    if (!engine_m) self.strategy_since = kTimerOff;
    return out;
  }
  if (self.b_top) {
    out.has_vertical = true;
    out.vertical = {me.clos.i - 1, me.clos.j};
  }
  // Horizontal moves only in a row that is not known to be full (README "Improve").
  if (self.status == Status::Full) {
    if (!engine_m) self.strategy_since = kTimerOff;
    return out;
  }
  const Neighbour* down = find_neighbour(sensed, self.links[idx(Quartile::Down)]);
  const bool make_space = down != nullptr && is_c(down->pub.status);
  bool go_left = make_space && self.b_left;
  bool go_right = make_space && self.b_right;
  // "R moves to the dominating side if there is a robot in its non-dominating quartile and
  // B_left (B_right) holds"; the middle column dominates on both sides.
  const int mid = g.middle();
  if (me.clos.j <= mid) go_left = go_left || (self.b_left && ws.potential[idx(Quartile::Right)]);
  if (me.clos.j >= mid) go_right = go_right || (self.b_right && ws.potential[idx(Quartile::Left)]);
  auto go = [&](Strategy s) { return s == Strategy::Left ? go_left : go_right; };
  const auto order = side_order(self.strategy, me.clos.j, g);
  if (go(order[0])) {
    self.strategy_since = kTimerOff;
    out.has_horizontal = true;
    out.direction = order[0];
  } else if (go(order[1])) {
    if (self.strategy == Strategy::Default) {
      out.has_horizontal = true;
      out.direction = order[1];
    } else {
      // d_M: choosing against M needs the wish to last d_M. Engine: not when that side is
      // free and the Down-link makes space (GetImprovedLocation's waiver).
      const bool waived =
          engine_m && make_space && (order[1] == Strategy::Left ? self.b_left : self.b_right);
      if (self.strategy_since == kTimerOff) self.strategy_since = t;
      if (waived || elapsed(self.strategy_since, t, p.delay_strategy_s, p)) {
        out.has_horizontal = true;
        out.direction = order[1];
      }
    }
  } else if (!engine_m) {
    self.strategy_since = kTimerOff;
  }
  if (out.has_horizontal) out.horizontal = side_place(me.clos, out.direction);
  // Engine: M follows the proposal, whether or not Algorithm 4 lets R take the place.
  if (engine_m && out.has_horizontal) {
    self.strategy = out.direction;
    self.strategy_since = kTimerOff;
  }
  return out;
}

// Eq. 2.9.
Place backup(RobotVars& self, const SelfView& me, const Geometry& g, const LocalParams& p) {
  if (!self.b_left && !self.b_right) {
    // local-crowd rule 1: enter over the width instead of queueing down the border column.
    if (enters_inwards(self, me, g, p)) return {me.clos.i + 1, me.clos.j + inwards(me.clos.j, g)};
    return {me.clos.i + 1, me.clos.j};
  }
  for (Strategy s : side_order(self.strategy, me.clos.j, g)) {
    if ((s == Strategy::Left && self.b_left) || (s == Strategy::Right && self.b_right)) {
      self.strategy = s;
      self.strategy_since = kTimerOff;
      return side_place(me.clos, s);
    }
  }
  return {me.clos.i + 1, me.clos.j};  // unreachable
}

// Algorithm 4.
bool is_contested(Place q, const RobotVars& self, std::span<const Neighbour> sensed,
                  const Workspace& ws, RuleChoice comparisons) {
  for (int n : ws.dominant) {
    const Published& pub = sensed[static_cast<std::size_t>(n)].pub;
    if (pub.has_desired && pub.desired == q) return true;
  }
  auto link = [&](Quartile l, bool& in_d) -> const Neighbour* {
    const int id = self.links[idx(l)];
    for (std::size_t n = 0; n < sensed.size(); ++n) {
      if (sensed[n].id == id) {
        in_d = n < ws.classified.size() && ws.classified[n].dominant;
        return sensed[n].pub.has_desired ? &sensed[n] : nullptr;
      }
    }
    return nullptr;
  };
  bool in_d = false;
  // Text: i_top >= i, j_left > j, j_right < j; engine: i_top > i, j_left >= j, j_right <= j.
  const bool text = comparisons == RuleChoice::Text;
  // Interpretation: a Top-link without p_des (not yet in the formation) imposes nothing.
  if (const Neighbour* top = link(Quartile::Top, in_d);
      top && (text ? top->pub.desired.i >= q.i : top->pub.desired.i > q.i))
    return true;
  if (const Neighbour* l = link(Quartile::Left, in_d);
      l && in_d && (text ? l->pub.desired.j > q.j : l->pub.desired.j >= q.j))
    return true;
  if (const Neighbour* r = link(Quartile::Right, in_d);
      r && in_d && (text ? r->pub.desired.j < q.j : r->pub.desired.j <= q.j))
    return true;
  return false;
}

// Algorithm 3.
Decision update_goal(RobotVars& self, const SelfView& me, std::span<const Neighbour> sensed,
                     const Geometry& g, const LocalParams& p, double t, Workspace& ws,
                     std::span<const SilentDisc> silent) {
  const bool had_desired = self.has_desired;  // goal hold (end of the function)
  const Place previous = self.desired;
  update_links(self, me, sensed, g, p, ws);          // lines 1-9
  update_status(self, me, sensed, g, p, t);          // line 10, Algorithm 2
  update_indicators(self, me, sensed, ws, g, p, t);  // line 11, Eq. 2.7
  // Stopped robots: a side move passes over blocked places to the first free one; with none
  // before the border, that side has no free space (Eq. 2.7's B_X), so neither Eq. 2.8 nor
  // Eq. 2.9 takes it, and the row learns of it through R.
  // The side places past blocked ones (without discs: the side places).
  Place pass_left = side_place(me.clos, Strategy::Left);
  Place pass_right = side_place(me.clos, Strategy::Right);
  bool walled_left = false, walled_right = false;
  const bool row_left = self.b_left, row_right = self.b_right;  // Eq. 2.7's, before walls
  if (!silent.empty()) {
    pass_left = past_blocked(me, Strategy::Left, silent, g, p, &walled_left);
    pass_right = past_blocked(me, Strategy::Right, silent, g, p, &walled_right);
    if (!column_valid(pass_left.j, g)) self.b_left = false;
    if (!column_valid(pass_right.j, g)) self.b_right = false;
  }
  // A robot of R's row on a walled side (inside V_s, R's neighbour set of Eq. 2.7) walls R on
  // that side too; the flags run along the row away from the disc, never back.
  for (const Neighbour& k : sensed) {
    if (!(k.pub.walled_left || k.pub.walled_right) || k.clos.i != me.clos.i ||
        k.distance_m > p.vision_short_m(g.spacing_m))
      continue;
    if (k.f.y < me.f.y)
      walled_left = walled_left || k.pub.walled_left;
    else
      walled_right = walled_right || k.pub.walled_right;
  }
  self.walled_left = walled_left;
  self.walled_right = walled_right;
  auto pass = [&](Strategy side) { return side == Strategy::Left ? pass_left : pass_right; };
  Improvement impr = improve(self, me, sensed, ws, g, p, t);  // line 12, Eq. 2.8
  if (!silent.empty() && impr.has_horizontal) impr.horizontal = pass(impr.direction);
  // Stopped robots: blocked places are taken like contested ones; without them (always in
  // fault-free runs) this is Algorithm 4 alone.
  auto taken = [&](Place q) {
    return is_contested(q, self, sensed, ws, p.contested) ||
           (!silent.empty() && is_blocked(q, silent, g)) ||
           (p.crowd && crossing_claim(q, me, sensed, ws, g, p));
  };
  if (!silent.empty() && impr.has_vertical && is_blocked(impr.vertical, silent, g)) {
    impr.has_vertical = detour_above(impr.vertical, me, sensed, silent, g);
    if (!impr.has_vertical && !impr.has_horizontal)
      under_the_row(impr, row_left, row_right, me, sensed, silent, g);
  }
  if (!impr.has_vertical && !impr.has_horizontal && reached(self, me, g, p))
    towards_the_hole(impr, self, me, sensed, pass_left, pass_right, g);
  Decision d;
  if (p.crowd && crowd_slide(self, me, sensed, g, p)) {  // local-crowd rule 2, before line 13
    d = Decision::CrowdSlide;
  } else if (impr.has_vertical && !(p.crowd && self.crowd > 0) && !taken(impr.vertical)) {
    // local-crowd: a robot under crowd pressure does not climb into a hole above it; the
    // pressed robots fill it from the side (rule 2).
    self.desired = impr.vertical;
    d = Decision::ImproveVertical;
  } else if (impr.has_horizontal && !taken(impr.horizontal)) {
    // Interpretation (README "Improve"): a contested p_top falls back to the side candidate.
    self.desired = impr.horizontal;
    self.strategy = impr.direction;  // "the strategy is simply set to the last action taken"
    self.strategy_since = kTimerOff;
    d = Decision::ImproveHorizontal;
  } else if (!taken(self.desired) &&
             (silent.empty() ||
              distance_to_place(me, self.desired, g) <= p.vision_short_m(g.spacing_m) ||
              !way_blocked(me, self.desired, silent, g))) {
    d = Decision::Keep;
  } else if (!taken(me.clos)) {
    self.desired = me.clos;
    d = Decision::Closest;
  } else {
    self.desired = backup(self, me, g, p);               // Eq. 2.9
    if (!silent.empty() && self.desired.i == me.clos.i)  // a side place
      self.desired = pass(self.desired.j < me.clos.j ? Strategy::Left : Strategy::Right);
    d = Decision::Backup;
    // local-crowd: a robot beside the formation with no room is where crowd pressure starts.
    if (enters_inwards(self, me, g, p)) self.crowd = 1;
  }
  // Goal hold (issue 41, LocalParams::goal_hold_s): with every robot of a group standing and
  // turning in place, the group's goals can flip back and forth at every update for ever:
  // each goal flips back before the drive has turned far enough to drive, so no input of the
  // rules but the published goals ever changes (docs/notes/2026-12-25-fidelity.md). A robot
  // that has stood still since it adopted its p_des does not return to the p_des before it
  // until it has held the current one for goal_hold_s, so the drive can turn to it and drive.
  // A robot that drives returns at once (Algorithm 3 alone). The Decision stays Algorithm 3's.
  if (p.goal_hold_s > 0.0 && had_desired && !(self.desired == previous)) {
    if (self.has_goal_before && self.desired == self.goal_before &&
        abs(me.w - self.goal_since_w) < kStandingM &&
        !elapsed(self.goal_since, t, p.goal_hold_s, p)) {
      self.desired = previous;  // held
    } else {
      self.goal_before = previous;
      self.has_goal_before = true;
      self.goal_since = t;
      self.goal_since_w = me.w;
    }
  }
  self.last_row = me.clos.i;
  return d;
}

}  // namespace swarmform::local
