#pragma once
// Private to solvers/local/src: the helpers that the rule files share (rules.cpp, the
// thesis's rules; crowd_rules.cpp, local-crowd; stopped_rules.cpp, the stopped-robot rules;
// pocket_geometry.cpp, the way out of a pocket of stopped robots). Not part of the public
// interface (swarmform/local/rules.hpp).
#include <algorithm>
#include <array>
#include <cmath>
#include <span>

#include "swarmform/local/rules.hpp"

namespace swarmform::local::rules_detail {

inline constexpr int idx(Quartile q) { return static_cast<int>(q); }

inline bool elapsed(double since, double t, double delay, const LocalParams& p) {
  return since != kTimerOff && (t - since) + p.delay_tolerance_s >= delay;
}

// World distance [m] between R and a place: for the column d |f - q| (Eq. 2.1 is d times a
// rotation), for the other shapes through the mapping (their formation space is not metric).
inline double distance_to_place(const SelfView& me, Place q, const Geometry& g) {
  if (g.space) return abs(me.w - g.space->to_world(q));
  const double di = me.f.x - q.i;
  const double dj = me.f.y - q.j;
  return g.spacing_m * std::sqrt(di * di + dj * dj);
}

inline bool column_valid(int j, const Geometry& g) { return j >= 0 && j < g.columns; }

// The side order of the movement strategy M; Default prefers the outside (left half and middle
// go left first, right half goes right first). Returns the preferred side first.
inline std::array<Strategy, 2> side_order(Strategy m, int clos_j, const Geometry& g) {
  if (m == Strategy::Left) return {Strategy::Left, Strategy::Right};
  if (m == Strategy::Right) return {Strategy::Right, Strategy::Left};
  return clos_j <= g.middle() ? std::array{Strategy::Left, Strategy::Right}
                              : std::array{Strategy::Right, Strategy::Left};
}

inline Place side_place(Place clos, Strategy side) {
  return {clos.i, clos.j + (side == Strategy::Left ? -1 : 1)};
}

// local-crowd: one column towards the centre, 0 in the middle column(s) (and for n_c <= 2).
inline int inwards(int j, const Geometry& g) {
  const double centre = (g.columns - 1) / 2.0;
  if (j < centre - 0.5) return 1;
  if (j > centre + 0.5) return -1;
  return 0;
}

// local-crowd rule 1 applies: R stands beside the formation and its row has no free side.
// The same test chooses rule 1's place (backup) and makes R a source of crowd pressure.
inline bool enters_inwards(const RobotVars& self, const SelfView& me, const Geometry& g,
                           const LocalParams& p) {
  return p.crowd && !self.b_left && !self.b_right && beside_formation(me, g);
}

// Stopped robots: how close to a disc, in clearances, R counts as standing against it: ORCA
// keeps R at the clearance while R presses on, and a robot passing the disc on its way is
// farther.
inline constexpr double kAgainstDisc = 1.2;

// Distance from c to the segment from a to b (any one space).
inline double distance_to_segment(Vec2 a, Vec2 b, Vec2 c) {
  const Vec2 ab = b - a;
  const double len2 = dot(ab, ab);
  const double u = len2 > 0.0 ? std::clamp(dot(c - a, ab) / len2, 0.0, 1.0) : 0.0;
  return abs(c - (a + u * ab));
}

// The stopped-robot rules that Algorithm 3 (update_goal) calls; stopped_rules.cpp.
// Stopped robots: the place diagonally above R instead of a blocked p_top, towards the centre
// first; false when both are outside the formation, blocked or held.
bool detour_above(Place& out, const SelfView& me, std::span<const Neighbour> sensed,
                  std::span<const SilentDisc> silent, const Geometry& g);

// Stopped robots: the first place beside R's p_clos on `side` that is not blocked. Its
// column is outside the formation when there is none, and when R is walled off on that side
// (then `walled` is set, if given): a blocking disc stands on the row's line, or the place
// past blocked ones lies beyond V_l, where R could not see a robot that holds it (R would go,
// find it held and come back).
Place past_blocked(const SelfView& me, Strategy side, std::span<const SilentDisc> silent,
                   const Geometry& g, const LocalParams& p, bool* walled);

// Stopped robots: R stands against a silent disc (closer than kAgainstDisc times its
// clearance) that lies in R's straight way to q (the segment from R to q passes closer than
// the clearance). Column: in formation coordinates times d (Eq. 2.1 is d times a rotation);
// other shapes: in the world.
bool way_blocked(const SelfView& me, Place q, std::span<const SilentDisc> silent,
                 const Geometry& g);

// Stopped robots: with p_top blocked and the places diagonally above held or blocked, R moves
// along its own row (Eq. 2.7's B_X) to the first column, on that side, whose place above is
// not blocked: under a free place (a hole: R goes up next), or under the robot D that holds
// it if D can make space away from R's column (D's published B_X on that side); D then makes
// space sideways for R (Eq. 2.8: a Down-link with a C status). Places of R's row that are
// blocked off the row's line are passed over (a disc on the line ends the way); a held one
// ends it. Towards the centre first. A D that cannot move away would be pressed only towards
// the blocked place; R then stays. The target may lie beyond V_l: the hole is above it.
// `row_left`/`row_right` are Eq. 2.7's B_X before any wall.
void under_the_row(Improvement& impr, bool row_left, bool row_right, const SelfView& me,
                   std::span<const Neighbour> sensed, std::span<const SilentDisc> silent,
                   const Geometry& g);

// Stopped robots: R's Top-link T reports free space in its row on a side (a C status) that
// T cannot move to because a stopped robot stands on its row's line on that side (T is
// walled on it, `Published::walled_left`). The hole cannot come to R, so R goes along its
// own row towards it (past blocked places, if R's B_X), and finds the hole above once past
// the disc. T may make space on another side it reports free: then nothing changes. Sides
// towards the centre first. R need not sense the disc itself.
// `pass_left`/`pass_right`: past_blocked's places (the side places without discs).
void towards_the_hole(Improvement& impr, const RobotVars& self, const SelfView& me,
                      std::span<const Neighbour> sensed, Place pass_left, Place pass_right,
                      const Geometry& g);

}  // namespace swarmform::local::rules_detail
