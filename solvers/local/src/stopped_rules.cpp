// Stopped robots (silent discs, the fault study): the rules by which robots treat places
// that a stopped robot blocks, called from Algorithm 3 (update_goal, rules.cpp).
#include <algorithm>
#include <cmath>

#include "rules_detail.hpp"
#include "swarmform/local/rules.hpp"

namespace swarmform::local {
using namespace rules_detail;  // NOLINT(google-build-using-namespace): private helpers

namespace {

// Stopped robots: a robot on place q would overlap disc s.
bool blocks(const SilentDisc& s, Place q, const Geometry& g) {
  SelfView at;
  at.f = s.f;
  at.w = s.w;
  return distance_to_place(at, q, g) < s.clearance_m;
}

}  // namespace

bool is_blocked(Place q, std::span<const SilentDisc> silent, const Geometry& g) {
  return std::any_of(silent.begin(), silent.end(),
                     [&](const SilentDisc& s) { return blocks(s, q, g); });
}

namespace {

// Stopped robots: a sensed robot holds or desires place q.
bool held(Place q, std::span<const Neighbour> sensed) {
  return std::any_of(sensed.begin(), sensed.end(), [&](const Neighbour& k) {
    return k.clos == q || (k.pub.has_desired && k.pub.desired == q);
  });
}

// Stopped robots: a disc closer to a row's line than this many clearances stands in the way
// along the row; one farther off (between two rows) leaves a robot room to pass beside it.
constexpr double kOnTheRow = 0.5;

// Stopped robots: disc s blocks place q and stands on q's row line: no way along the row.
bool on_the_row_line(const SilentDisc& s, Place q, const Geometry& g) {
  return blocks(s, q, g) && std::fabs(s.f.x - q.i) * g.spacing_m < kOnTheRow * s.clearance_m;
}

// Stopped robots: the two sides of R's row, towards the centre first.
std::array<Strategy, 2> centre_first(const SelfView& me, const Geometry& g) {
  return me.clos.j <= g.middle() ? std::array{Strategy::Right, Strategy::Left}
                                 : std::array{Strategy::Left, Strategy::Right};
}

}  // namespace

namespace rules_detail {

// Stopped robots: the place diagonally above R instead of a blocked p_top, towards the centre
// first; false when both are outside the formation, blocked or held.
bool detour_above(Place& out, const SelfView& me, std::span<const Neighbour> sensed,
                  std::span<const SilentDisc> silent, const Geometry& g) {
  const int towards = me.clos.j <= g.middle() ? 1 : -1;
  for (int s : {towards, -towards}) {
    const Place q{me.clos.i - 1, me.clos.j + s};
    if (!column_valid(q.j, g) || is_blocked(q, silent, g) || held(q, sensed)) continue;
    out = q;
    return true;
  }
  return false;
}

// Stopped robots: the first place beside R's p_clos on `side` that is not blocked. Its
// column is outside the formation when there is none, and when R is walled off on that side
// (then `walled` is set, if given): a blocking disc stands on the row's line, or the place
// past blocked ones lies beyond V_l, where R could not see a robot that holds it (R would go,
// find it held and come back).
Place past_blocked(const SelfView& me, Strategy side, std::span<const SilentDisc> silent,
                   const Geometry& g, const LocalParams& p, bool* walled) {
  Place q = side_place(me.clos, side);
  bool passed = false;
  auto wall = [&] {
    if (walled != nullptr) *walled = true;
    return Place{q.i, -1};
  };
  while (column_valid(q.j, g) && is_blocked(q, silent, g)) {
    // A disc on the row's line leaves no way along the row: nothing to pass over to.
    for (const SilentDisc& s : silent)
      if (on_the_row_line(s, q, g)) return wall();
    q = side_place(q, side);
    passed = true;
  }
  if (passed && column_valid(q.j, g) && distance_to_place(me, q, g) > p.vision_large_m(g.spacing_m))
    return wall();
  return q;
}

// Stopped robots: R stands against a silent disc (closer than kAgainstDisc times its
// clearance) that lies in R's straight way to q (the segment from R to q passes closer than
// the clearance). Column: in formation coordinates times d (Eq. 2.1 is d times a rotation);
// other shapes: in the world.
bool way_blocked(const SelfView& me, Place q, std::span<const SilentDisc> silent,
                 const Geometry& g) {
  const Vec2 a = g.space ? me.w : me.f;
  const Vec2 b =
      g.space ? g.space->to_world(q) : Vec2{static_cast<double>(q.i), static_cast<double>(q.j)};
  const double scale = g.space ? 1.0 : g.spacing_m;
  return std::any_of(silent.begin(), silent.end(), [&](const SilentDisc& s) {
    const Vec2 c = g.space ? s.w : s.f;
    return scale * abs(c - a) < kAgainstDisc * s.clearance_m &&
           scale * distance_to_segment(a, b, c) < s.clearance_m;
  });
}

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
                   const Geometry& g) {
  for (Strategy side : centre_first(me, g)) {
    const bool left = side == Strategy::Left;
    if (!(left ? row_left : row_right)) continue;
    for (Place q = side_place(me.clos, side); column_valid(q.j, g); q = side_place(q, side)) {
      if (held(q, sensed)) break;
      if (std::any_of(silent.begin(), silent.end(),
                      [&](const SilentDisc& s) { return on_the_row_line(s, q, g); }))
        break;
      const Place above{q.i - 1, q.j};
      if (is_blocked(q, silent, g) || is_blocked(above, silent, g)) continue;
      const bool d_moves = std::any_of(sensed.begin(), sensed.end(), [&](const Neighbour& k) {
        return k.clos == above && (left ? k.pub.b_left : k.pub.b_right);
      });
      if (held(above, sensed) && !d_moves) break;
      impr.has_horizontal = true;
      impr.horizontal = q;
      impr.direction = side;
      return;
    }
  }
}

// Stopped robots: R's Top-link T reports free space in its row on a side (a C status) that
// T cannot move to because a stopped robot stands on its row's line on that side (T is
// walled on it, `Published::walled_left`). The hole cannot come to R, so R goes along its
// own row towards it (past blocked places, if R's B_X), and finds the hole above once past
// the disc. T may make space on another side it reports free: then nothing changes. Sides
// towards the centre first. R need not sense the disc itself.
// `pass_left`/`pass_right`: past_blocked's places (the side places without discs).
void towards_the_hole(Improvement& impr, const RobotVars& self, const SelfView& me,
                      std::span<const Neighbour> sensed, Place pass_left, Place pass_right,
                      const Geometry& g) {
  const Neighbour* top = find_neighbour(sensed, self.links[idx(Quartile::Top)]);
  if (top == nullptr || !(top->pub.walled_left || top->pub.walled_right)) return;
  const Status s = top->pub.status;
  const bool c_left = s == Status::CLeft || s == Status::CBoth;
  const bool c_right = s == Status::CRight || s == Status::CBoth;
  if ((c_left && top->pub.b_left) || (c_right && top->pub.b_right)) return;  // T moves
  const bool free_left = c_left && top->pub.walled_left;
  const bool free_right = c_right && top->pub.walled_right;
  for (Strategy side : centre_first(me, g)) {
    const bool left = side == Strategy::Left;
    if (!(left ? free_left && self.b_left : free_right && self.b_right)) continue;
    const Place q = left ? pass_left : pass_right;
    if (!column_valid(q.j, g) || held(q, sensed)) continue;
    impr.has_horizontal = true;
    impr.horizontal = q;
    impr.direction = side;
    return;
  }
}

}  // namespace rules_detail

}  // namespace swarmform::local
