// local-crowd (solvers/local/README.md "local-crowd"): the crowd rules beside the thesis's
// rules of rules.cpp: a robot beside the formation enters over its width (rule 1, in
// backup), crowd pressure and the slide down (rule 2), and the crossing claim.
#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "rules_detail.hpp"
#include "swarmform/local/rules.hpp"

namespace swarmform::local {
using namespace rules_detail;  // NOLINT(google-build-using-namespace): private helpers
namespace {

// local-crowd: how far beyond a border column R must stand to count as beside the formation
// [d]. Well past the 0.07 d of LocalParams::reached_m, so a robot on a border place never
// counts; below the 0.5 d from which its p_clos would be clamped from outside the formation.
constexpr double kBesideFormation = 0.45;

}  // namespace

bool beside_formation(const SelfView& me, const Geometry& g) {
  return me.f.y < -kBesideFormation || me.f.y > g.columns - 1 + kBesideFormation;
}

// local-crowd: a dominant robot inside V_s beside R (Left/Right quartile) whose p_des is the
// border place of q's row on R's far side: the pair the border-column rule made vertical.
bool crossing_claim(Place q, const SelfView& me, std::span<const Neighbour> sensed,
                    const Workspace& ws, const Geometry& g, const LocalParams& p) {
  const double vs = p.vision_short_m(g.spacing_m);
  for (int n : ws.dominant) {
    const Neighbour& k = sensed[static_cast<std::size_t>(n)];
    if (k.distance_m > vs || !k.pub.has_desired || k.pub.desired.i != q.i) continue;
    const Quartile side = quartile(me.f, k.f);
    if ((side == Quartile::Right && k.pub.desired.j == 0 && q.j > 0) ||
        (side == Quartile::Left && k.pub.desired.j == g.columns - 1 && q.j < g.columns - 1))
      return true;
  }
  return false;
}

// local-crowd rule 2.
bool crowd_slide(RobotVars& self, const SelfView& me, std::span<const Neighbour> sensed,
                 const Geometry& g, const LocalParams& p) {
  const double vs = p.vision_short_m(g.spacing_m);
  int pressure = kCrowdMaxHops + 1;  // 1 + the smallest dominant P seen
  bool blocked = false;              // a robot straight below that stays
  bool following = false;            // a robot straight below that is heading down
  bool near_below = false;           // a robot inside V_s in R's Down quartile
  bool far_below = false;            // one beyond V_s (inside V_l, the sensing range)
  for (const Neighbour& k : sensed) {
    const Quartile q = quartile(me.f, k.f);
    if (k.distance_m > vs) {
      far_below = far_below || q == Quartile::Down;
      continue;
    }
    near_below = near_below || q == Quartile::Down;
    if (k.pub.crowd > 0 && dominates(q, me.clos.j, g))
      pressure = std::min(pressure, k.pub.crowd + 1);
    if (q != Quartile::Down || std::abs(k.f.y - me.f.y) >= 0.5) continue;
    if (k.pub.has_desired && k.pub.desired.i > k.clos.i)
      following = true;
    else
      blocked = true;
  }
  const bool pressed = pressure <= kCrowdMaxHops;
  self.crowd = pressed ? static_cast<std::uint8_t>(pressure) : 0;
  const bool no_room = self.status == Status::Full || (!self.b_left && !self.b_right);
  // A hole below: nobody inside V_s in R's Down quartile (a robot on the place below would be
  // 1 d away), while the formation goes on below it (a robot in that quartile beyond V_s: on a
  // place diagonally below, sqrt(2) d, or further). A pressed robot fills it even with room
  // beside it; the crowd behind it follows.
  const bool hole_below = !near_below && far_below;
  if (!pressed || blocked || !(following || no_room || hole_below)) return false;
  self.desired = {me.clos.i + 1, me.clos.j};
  // A robot of a train down a border column (it follows a robot heading down) pushes the
  // column inwards of it down instead, when the place diagonally below towards the centre is
  // held by a robot standing on it (its p_des) and no other sensed robot holds or desires it:
  // R takes that place and the robot there gives way by the thesis's rules (R dominates it
  // from its outer side), so the train spreads into the next column.
  const int in = inwards(me.clos.j, g);
  if (following && in != 0 && (me.clos.j == 0 || me.clos.j == g.columns - 1)) {
    const Place diag{me.clos.i + 1, me.clos.j + in};
    bool settled = false, moving = false;
    for (const Neighbour& k : sensed) {
      if (k.distance_m > vs) continue;
      if (k.clos == diag && k.pub.has_desired && k.pub.desired == diag)
        settled = true;
      else if (k.clos == diag || (k.pub.has_desired && k.pub.desired == diag))
        moving = true;
    }
    if (settled && !moving) self.desired = diag;
  }
  return true;
}

}  // namespace swarmform::local
