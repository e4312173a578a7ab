// Unit tests of the local method's rule engine on hand-built neighbourhoods: one test group per
// rule of the thesis (Eq. 2.4-2.9, Algorithms 1-4). Positions are in formation coordinates
// {i, j}; distances follow as d |delta|.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "swarmform/local/local_params.hpp"
#include "swarmform/local/rules.hpp"

namespace {

using namespace swarmform;
using namespace swarmform::local;

const Geometry kG10{10, 1.4};  // middle column 4
const Geometry kG4{4, 1.4};    // middle column 1
const LocalParams kP{};

Place clamp_place(Vec2 f, const Geometry& g) {
  int i = static_cast<int>(std::lround(f.x));
  int j = static_cast<int>(std::lround(f.y));
  if (i < 0) i = 0;
  if (j < 0) j = 0;
  if (j > g.columns - 1) j = g.columns - 1;
  return {i, j};
}

SelfView self_at(Vec2 f, const Geometry& g = kG10) { return {f, clamp_place(f, g)}; }

Published pub_at(Place p, Status s = Status::Full) {
  Published x;
  x.has_desired = true;
  x.desired = p;
  x.status = s;
  return x;
}

Neighbour nb(int id, const SelfView& me, Vec2 f, Published pub, const Geometry& g = kG10) {
  Neighbour n;
  n.id = id;
  n.f = f;
  n.clos = clamp_place(f, g);
  n.distance_m = g.spacing_m * std::hypot(f.x - me.f.x, f.y - me.f.y);
  n.pub = pub;
  return n;
}

RobotVars robot(int id, Place desired) {
  RobotVars v;
  v.id = id;
  v.has_desired = true;
  v.desired = desired;
  return v;
}

// ---------------------------------------------------------------------------- Eq. 2.4, Table 2.1
TEST(LocalParams, DefaultsAreTable21AndValid) {
  const LocalParams p;
  EXPECT_DOUBLE_EQ(p.vision_short_d, 1.4);
  EXPECT_DOUBLE_EQ(p.vision_large_d, 1.9);
  EXPECT_DOUBLE_EQ(p.improve_distance_d, 0.9);
  EXPECT_DOUBLE_EQ(p.delay_full_s, 2.8);
  EXPECT_DOUBLE_EQ(p.delay_unsure_s, 1.2);
  EXPECT_DOUBLE_EQ(p.delay_strategy_s, 0.1);
  EXPECT_DOUBLE_EQ(p.delay_indicator_s, 0.2);
  EXPECT_NO_THROW(p.validate(1.4));
  EXPECT_DOUBLE_EQ(p.vision_short_m(1.4), 1.4 * 1.4);
}

void expect_rejected(LocalParams p, const std::string& field) {
  try {
    p.validate(1.4);
    ADD_FAILURE() << field << " accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("allowed"), std::string::npos) << e.what();
  }
}

TEST(LocalParams, ValidateRejectsOutsideEq24AndNegativeDelays) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  LocalParams p;
  p.vision_short_d = 1.0;
  expect_rejected(p, "vision_short_d");  // d < V_s
  p.vision_short_d = 1.5;
  expect_rejected(p, "vision_short_d");  // V_s < 1.5 d
  p.vision_short_d = nan;
  expect_rejected(p, "vision_short_d");
  p = {};
  p.vision_large_d = 1.39;
  expect_rejected(p, "vision_large_d");  // V_s <= V_l
  p = {};
  p.vision_large_d = 2.0;
  expect_rejected(p, "vision_large_d");  // V_l < 2 d
  p = {};
  p.vision_large_d = 1.4;
  EXPECT_NO_THROW(p.validate(1.4));  // V_l = V_s allowed
  p = {};
  p.delay_full_s = -0.1;
  expect_rejected(p, "delay_full_s");
  p = {};
  p.delay_unsure_s = nan;
  expect_rejected(p, "delay_unsure_s");
  p = {};
  p.delay_strategy_s = -1;
  expect_rejected(p, "delay_strategy_s");
  p = {};
  p.delay_indicator_s = -1;
  expect_rejected(p, "delay_indicator_s");
  p = {};
  p.improve_distance_d = 0;
  expect_rejected(p, "improve_distance_d");
  p = {};
  p.reached_m = 0.8;
  expect_rejected(p, "reached_m");
}

// ------------------------------------------------------------------------------ quartiles (Fig 2.1)
TEST(LocalQuartile, SectorsAndExactBoundaries) {
  const Vec2 o{3, 3};
  EXPECT_EQ(quartile(o, {2, 3}), Quartile::Top);
  EXPECT_EQ(quartile(o, {4, 3}), Quartile::Down);
  EXPECT_EQ(quartile(o, {3, 2}), Quartile::Left);
  EXPECT_EQ(quartile(o, {3, 4}), Quartile::Right);
  // Diagonals: +-45 deg belong to Down, +135 to Right, -135 to Left (the engine's atan2 bounds).
  EXPECT_EQ(quartile(o, {4, 4}), Quartile::Down);
  EXPECT_EQ(quartile(o, {4, 2}), Quartile::Down);
  EXPECT_EQ(quartile(o, {2, 4}), Quartile::Right);
  EXPECT_EQ(quartile(o, {2, 2}), Quartile::Left);
  EXPECT_EQ(quartile(o, o), Quartile::Down);
  EXPECT_EQ(quartile(o, {2.0, 3.99}), Quartile::Top);
  EXPECT_EQ(opposite(Quartile::Top), Quartile::Down);
  EXPECT_EQ(opposite(Quartile::Left), Quartile::Right);
}

// ------------------------------------------------------------------------------------ Eq. 2.5
TEST(LocalDominance, LeftHalf) {
  EXPECT_TRUE(dominates(Quartile::Top, 2, kG10));
  EXPECT_TRUE(dominates(Quartile::Left, 2, kG10));
  EXPECT_FALSE(dominates(Quartile::Right, 2, kG10));
  EXPECT_FALSE(dominates(Quartile::Down, 2, kG10));
}

TEST(LocalDominance, RightHalf) {
  EXPECT_TRUE(dominates(Quartile::Top, 7, kG10));
  EXPECT_FALSE(dominates(Quartile::Left, 7, kG10));
  EXPECT_TRUE(dominates(Quartile::Right, 7, kG10));
  EXPECT_FALSE(dominates(Quartile::Down, 7, kG10));
}

TEST(LocalDominance, MiddleColumn) {
  EXPECT_EQ(kG10.middle(), 4);
  EXPECT_EQ(kG4.middle(), 1);
  EXPECT_TRUE(dominates(Quartile::Top, 4, kG10));
  EXPECT_TRUE(dominates(Quartile::Left, 4, kG10));
  EXPECT_TRUE(dominates(Quartile::Right, 4, kG10));
  EXPECT_FALSE(dominates(Quartile::Down, 4, kG10));
}

TEST(LocalDominance, AntisymmetricAcrossTheMiddle) {
  // Middle robot at (2,4) and right-half robot at (2,5): exactly one dominates the other.
  const SelfView a = self_at({2, 4}), b = self_at({2, 5});
  const Classified ab = classify(robot(0, {2, 4}), a, nb(1, a, b.f, pub_at({2, 5})), kG10, kP);
  const Classified ba = classify(robot(1, {2, 5}), b, nb(0, b, a.f, pub_at({2, 4})), kG10, kP);
  EXPECT_TRUE(ab.dominant);  // the right robot dominates the middle one
  EXPECT_FALSE(ba.dominant);
}

// ------------------------------------------------------------------------------------ Eq. 2.6
TEST(LocalEq26, LeftRightNeedDominantDesiredRowEqualOtherClosestRow) {
  const SelfView me = self_at({3, 2});  // left half: Left dominates
  const RobotVars self = robot(0, {3, 2});
  // Dominant Left neighbour desiring row 3 = my closest row: holds.
  EXPECT_TRUE(classify(self, me, nb(1, me, {3, 1}, pub_at({3, 1})), kG10, kP).eq26);
  // Dominant Left neighbour desiring row 2: fails.
  EXPECT_FALSE(classify(self, me, nb(1, me, {3, 1}, pub_at({2, 1})), kG10, kP).eq26);
  // Non-dominant Right neighbour: my desired row (3) against its closest row.
  EXPECT_TRUE(classify(self, me, nb(2, me, {3.2, 3}, pub_at({9, 9})), kG10, kP).eq26);
  RobotVars moved = robot(0, {2, 2});
  EXPECT_FALSE(classify(moved, me, nb(2, me, {3.2, 3}, pub_at({9, 9})), kG10, kP).eq26);
}

TEST(LocalEq26, TopNeedsColumnDownOnlyVs) {
  const SelfView me = self_at({3, 2});
  const RobotVars self = robot(0, {3, 2});
  const Classified top = classify(self, me, nb(1, me, {2, 2}, pub_at({2, 2})), kG10, kP);
  EXPECT_EQ(top.link, Quartile::Top);
  EXPECT_TRUE(top.dominant);
  EXPECT_TRUE(top.eq26);
  EXPECT_FALSE(classify(self, me, nb(1, me, {2, 2}, pub_at({2, 3})), kG10, kP).eq26);
  const Classified down = classify(self, me, nb(2, me, {4, 2}, Published{}), kG10, kP);
  EXPECT_EQ(down.link, Quartile::Down);
  EXPECT_FALSE(down.dominant);
  EXPECT_TRUE(down.eq26);
  // Outside V_s (1.4 d) but inside V_l: no link.
  EXPECT_FALSE(classify(self, me, nb(2, me, {4.5, 2}, Published{}), kG10, kP).eq26);
}

TEST(LocalEq26, BorderColumnOutsideNeighbourIsTopOrDown) {
  // A robot beside a border robot without a p_des (not yet in the formation) cannot be a
  // Left-link: it becomes Top (above) or Down (below).
  const SelfView me = self_at({3, 0});
  const RobotVars self = robot(0, {3, 0});
  Published outside;  // has_desired = false
  const Classified above = classify(self, me, nb(1, me, {2.6, -1.0}, outside), kG10, kP);
  EXPECT_EQ(above.link, Quartile::Top);
  EXPECT_TRUE(above.dominant);
  const Classified below = classify(self, me, nb(1, me, {3.3, -1.0}, outside), kG10, kP);
  EXPECT_EQ(below.link, Quartile::Down);
  EXPECT_FALSE(below.dominant);
  // Single column: every side neighbour is vertical.
  const Geometry g1{1, 1.4};
  const SelfView m1 = self_at({3, 0}, g1);
  const Classified side = classify(self, m1, nb(1, m1, {3.2, 0.9}, pub_at({3, 0}), g1), g1, kP);
  EXPECT_EQ(side.link, Quartile::Down);
}

// -------------------------------------------------------------------------------- Algorithm 1
struct LocalAlg1 : ::testing::Test {
  SelfView me = self_at({3, 2});
  RobotVars self = robot(0, {3, 2});
  std::vector<Neighbour> sensed;
  Neighbour near_r = nb(1, me, {3, 1.1}, pub_at({3, 1}));  // 0.9 d on the left
  Neighbour far_r = nb(2, me, {3, 1.0}, pub_at({3, 1}));   // 1.0 d on the left
  void SetUp() override { sensed = {near_r, far_r}; }
};

TEST_F(LocalAlg1, NeitherLinkExistsApproves) {
  EXPECT_TRUE(try_link(self, Quartile::Left, near_r, sensed));
}

TEST_F(LocalAlg1, OnlyOtherLinkExistsApprovedIfItIsMe) {
  near_r.pub.links[static_cast<int>(Quartile::Right)] = 0;
  EXPECT_TRUE(try_link(self, Quartile::Left, near_r, sensed));
  near_r.pub.links[static_cast<int>(Quartile::Right)] = 7;
  EXPECT_FALSE(try_link(self, Quartile::Left, near_r, sensed));
}

TEST_F(LocalAlg1, OnlyOwnLinkExistsApprovedIfSameOrCloser) {
  self.links[static_cast<int>(Quartile::Left)] = 2;
  EXPECT_TRUE(try_link(self, Quartile::Left, far_r, sensed));   // R_l = R_2
  EXPECT_TRUE(try_link(self, Quartile::Left, near_r, sensed));  // closer than R_l
  self.links[static_cast<int>(Quartile::Left)] = 1;
  EXPECT_FALSE(try_link(self, Quartile::Left, far_r, sensed));  // farther than R_l
}

TEST_F(LocalAlg1, BothExistBranches) {
  // R_l = R_2 and R_o = R_1: approved.
  self.links[static_cast<int>(Quartile::Left)] = 1;
  near_r.pub.links[static_cast<int>(Quartile::Right)] = 0;
  EXPECT_TRUE(try_link(self, Quartile::Left, near_r, sensed));
  // R_l != R_2 and R_2 closer than R_l: approved (even though R_2's o-link is another robot).
  self.links[static_cast<int>(Quartile::Left)] = 2;
  near_r.pub.links[static_cast<int>(Quartile::Right)] = 9;
  EXPECT_TRUE(try_link(self, Quartile::Left, near_r, sensed));
  // R_l != R_2 and R_2 farther: rejected, link kept.
  self.links[static_cast<int>(Quartile::Left)] = 1;
  far_r.pub.links[static_cast<int>(Quartile::Right)] = 9;
  EXPECT_FALSE(try_link(self, Quartile::Left, far_r, sensed));
  EXPECT_EQ(self.links[static_cast<int>(Quartile::Left)], 1);
  // R_l = R_2 and R_o != R_1: cleared.
  near_r.pub.links[static_cast<int>(Quartile::Right)] = 9;
  EXPECT_FALSE(try_link(self, Quartile::Left, near_r, sensed));
  EXPECT_EQ(self.links[static_cast<int>(Quartile::Left)], kNoRobot);
}

TEST(LocalLinks, UpdateLinksClearsOutsideVsAndWrongQuartileAndFillsD) {
  const SelfView me = self_at({3, 2});
  RobotVars self = robot(0, {3, 2});
  self.links = {5, 6, 7, 8};  // 5 gone, 6 moved out of V_s, 7 now in another quartile
  std::vector<Neighbour> sensed = {
      nb(7, me, {3, 1.05}, pub_at({3, 1})),    // now on the left (was Down)
      nb(1, me, {2.0, 2.0}, pub_at({2, 2})),   // Top, dominant
      nb(8, me, {3.0, 3.05}, pub_at({3, 3})),  // Right (non-dominant in the left half)
      nb(6, me, {3.0, 0.4}, pub_at({3, 0})),   // 1.6 d: outside V_s, inside V_l
  };
  Workspace ws;
  update_links(self, me, sensed, kG10, kP, ws);
  EXPECT_EQ(self.links[static_cast<int>(Quartile::Left)], 7);
  EXPECT_EQ(self.links[static_cast<int>(Quartile::Top)], 1);
  EXPECT_EQ(self.links[static_cast<int>(Quartile::Down)], kNoRobot);
  EXPECT_EQ(self.links[static_cast<int>(Quartile::Right)], 8);
  // D: the Top robot and both Left-quartile robots (left half).
  ASSERT_EQ(ws.dominant.size(), 3u);
  EXPECT_TRUE(ws.potential[static_cast<int>(Quartile::Top)]);
  EXPECT_TRUE(ws.potential[static_cast<int>(Quartile::Right)]);
  EXPECT_FALSE(ws.potential[static_cast<int>(Quartile::Down)]);
}

// The engine's link reset (LocalParams::link_reset): R at (3, 2) holds a Left-link to the far
// robot 2 (1.0 d, which links back to R); robot 1 (0.9 d, nearer) is linked to robot 9.
// Printed Algorithm 1: R's own link exists and robot 1 is closer, so R links to 1 (nearest
// first), though 1 does not link back. Engine: the link to 2 is dropped first (its p_des column
// 1 is not R's column 2), so R has no link when it tries 1 (not approved: 1's Right-link is 9)
// and then 2 (approved: 2's Right-link is R).
TEST(LocalLinks, EngineLinkResetNeedsTheOtherRobotsConsent) {
  const SelfView me = self_at({3, 2});
  Published p1 = pub_at({3, 1});
  p1.links[static_cast<int>(Quartile::Right)] = 9;
  Published p2 = pub_at({3, 1});
  p2.links[static_cast<int>(Quartile::Right)] = 0;
  const std::vector<Neighbour> sensed = {nb(1, me, {3, 1.1}, p1), nb(2, me, {3, 1.0}, p2)};
  for (RuleChoice c : {RuleChoice::Text, RuleChoice::Engine}) {
    RobotVars self = robot(0, {3, 2});
    self.links[static_cast<int>(Quartile::Left)] = 2;
    LocalParams p;
    p.link_reset = c;
    Workspace ws;
    update_links(self, me, sensed, kG10, p, ws);
    EXPECT_EQ(self.links[static_cast<int>(Quartile::Left)], c == RuleChoice::Text ? 1 : 2);
  }
  // A Top/Down link whose robot desires a place in R's p_des row survives the engine's reset
  // (the engine's test as written): robot 3 above R desires R's own place (3, 2). Robot 4,
  // nearer in the Top quartile, links down to robot 9. With the link to 3 kept, R has a link
  // when it tries 4, and 4 is closer: R links to 4. Had the reset dropped it, R would have no
  // link when trying 4 (rejected, no consent) and would link to 3 again (no Down-link).
  Published p4 = pub_at({2, 2});
  p4.links[static_cast<int>(Quartile::Down)] = 9;
  const std::vector<Neighbour> above = {nb(4, me, {2.4, 2.0}, p4),
                                        nb(3, me, {2.2, 2.3}, pub_at({3, 2}))};
  RobotVars self = robot(0, {3, 2});
  self.links[static_cast<int>(Quartile::Top)] = 3;
  LocalParams p;
  p.link_reset = RuleChoice::Engine;
  Workspace ws;
  update_links(self, me, above, kG10, p, ws);
  EXPECT_EQ(self.links[static_cast<int>(Quartile::Top)], 4);
}

// -------------------------------------------------------------------------------- Algorithm 2
TEST(LocalStatus, MovingUntilReached) {
  RobotVars self = robot(0, {3, 2});
  EXPECT_EQ(target_status(self, self_at({3.0, 2.1}), {}, kG10, kP), Status::Moving);  // 0.14 m
  EXPECT_EQ(target_status(self, self_at({3.0, 2.05}), {}, kG10, kP), Status::CBoth);  // 0.07 m
}

TEST(LocalStatus, LinkStatusesGiveCUAndFull) {
  const SelfView me = self_at({3, 2});
  RobotVars self = robot(0, {3, 2});
  self.links[static_cast<int>(Quartile::Left)] = 1;
  self.links[static_cast<int>(Quartile::Right)] = 2;
  auto with = [&](Status l, Status r) {
    std::vector<Neighbour> s = {nb(1, me, {3, 1}, pub_at({3, 1}, l)),
                                nb(2, me, {3, 3}, pub_at({3, 3}, r))};
    return target_status(self, me, s, kG10, kP);
  };
  EXPECT_EQ(with(Status::Full, Status::Full), Status::Full);
  EXPECT_EQ(with(Status::CLeft, Status::Full), Status::CLeft);
  EXPECT_EQ(with(Status::CBoth, Status::CRight), Status::CBoth);
  EXPECT_EQ(with(Status::Full, Status::CBoth), Status::CRight);
  EXPECT_EQ(with(Status::CRight, Status::Full), Status::Full);  // C_RIGHT on the left says nothing
  EXPECT_EQ(with(Status::Moving, Status::Full), Status::ULeft);
  EXPECT_EQ(with(Status::UBoth, Status::URight), Status::UBoth);
  EXPECT_EQ(with(Status::Full, Status::Moving), Status::URight);
  EXPECT_EQ(with(Status::CLeft, Status::Moving), Status::CLeft);  // C before U
}

TEST(LocalStatus, BorderColumnsIgnoreTheOutside) {
  const SelfView me = self_at({3, 0});
  RobotVars self = robot(0, {3, 0});
  EXPECT_EQ(target_status(self, me, {}, kG10, kP), Status::CRight);  // no Right-link: free
  self.links[static_cast<int>(Quartile::Right)] = 2;
  std::vector<Neighbour> s = {nb(2, me, {3, 1}, pub_at({3, 1}, Status::Full))};
  EXPECT_EQ(target_status(self, me, s, kG10, kP), Status::Full);
  const SelfView m9 = self_at({3, 9});
  RobotVars r9 = robot(0, {3, 9});
  r9.links[static_cast<int>(Quartile::Left)] = 2;
  std::vector<Neighbour> s9 = {nb(2, m9, {3, 8}, pub_at({3, 8}, Status::Moving))};
  EXPECT_EQ(target_status(r9, m9, s9, kG10, kP), Status::ULeft);
}

struct LocalAlg2Delays : ::testing::Test {
  SelfView me = self_at({3, 2});
  RobotVars self = robot(0, {3, 2});
  std::vector<Neighbour> s;
  void links(Status l, Status r) {
    self.links[static_cast<int>(Quartile::Left)] = 1;
    self.links[static_cast<int>(Quartile::Right)] = 2;
    s = {nb(1, me, {3, 1}, pub_at({3, 1}, l)), nb(2, me, {3, 3}, pub_at({3, 3}, r))};
  }
};

TEST_F(LocalAlg2Delays, FullChangesOnlyAfterDfUninterrupted) {
  self.status = Status::Full;
  links(Status::CLeft, Status::Full);
  double t = 10.0;
  update_status(self, me, s, kG10, kP, t);
  EXPECT_EQ(self.status, Status::Full);
  for (; t < 12.75; t += 0.1) update_status(self, me, s, kG10, kP, t);
  EXPECT_EQ(self.status, Status::Full);  // 2.7 s
  update_status(self, me, s, kG10, kP, 12.8);
  EXPECT_EQ(self.status, Status::CLeft);  // 2.8 s
  // Interruption restarts the delay.
  self.status = Status::Full;
  self.full_change_since = kTimerOff;
  update_status(self, me, s, kG10, kP, 20.0);
  links(Status::Full, Status::Full);
  update_status(self, me, s, kG10, kP, 21.0);  // S_new = FULL: timer reset
  links(Status::CLeft, Status::Full);
  update_status(self, me, s, kG10, kP, 22.0);
  update_status(self, me, s, kG10, kP, 24.0);
  EXPECT_EQ(self.status, Status::Full);  // only 2.0 s since the restart
  update_status(self, me, s, kG10, kP, 24.8);
  EXPECT_EQ(self.status, Status::CLeft);
}

TEST_F(LocalAlg2Delays, FullToMovingIsImmediate) {
  self.status = Status::Full;
  update_status(self, self_at({3.5, 2}), s, kG10, kP, 1.0);
  EXPECT_EQ(self.status, Status::Moving);
}

TEST_F(LocalAlg2Delays, UnsureHeldDuBeforeC) {
  links(Status::Moving, Status::Full);
  update_status(self, me, s, kG10, kP, 5.0);
  EXPECT_EQ(self.status, Status::ULeft);
  links(Status::CLeft, Status::Full);
  update_status(self, me, s, kG10, kP, 5.5);
  EXPECT_EQ(self.status, Status::ULeft);
  update_status(self, me, s, kG10, kP, 6.1);
  EXPECT_EQ(self.status, Status::ULeft);  // 1.1 s on U
  update_status(self, me, s, kG10, kP, 6.2);
  EXPECT_EQ(self.status, Status::CLeft);  // 1.2 s on U
}

TEST_F(LocalAlg2Delays, UnsureToFullIsImmediate) {
  links(Status::Moving, Status::Full);
  update_status(self, me, s, kG10, kP, 5.0);
  links(Status::Full, Status::Full);
  update_status(self, me, s, kG10, kP, 5.1);
  EXPECT_EQ(self.status, Status::Full);
}

// ------------------------------------------------------------------------------------ Eq. 2.7
TEST(LocalIndicators, BorderAndChain) {
  Workspace ws;
  // Leftmost column: B_left false; no one around: B_right true.
  RobotVars a = robot(0, {3, 0});
  update_indicators(a, self_at({3, 0}), {}, ws, kG10, kP, 1.0);  // first update: no d_B
  EXPECT_FALSE(a.b_left);
  EXPECT_TRUE(a.b_right);
  RobotVars b = robot(0, {3, 9});
  update_indicators(b, self_at({3, 9}), {}, ws, kG10, kP, 1.0);
  EXPECT_TRUE(b.b_left);
  EXPECT_FALSE(b.b_right);
}

TEST(LocalIndicators, LeftChainThroughVs) {
  Workspace ws;
  const SelfView me = self_at({3, 1});
  RobotVars self = robot(0, {3, 1});
  self.last_row = -1;  // first update: no delay
  Published left = pub_at({3, 0});
  left.b_left = false;
  std::vector<Neighbour> s = {nb(1, me, {3, 0}, left)};
  update_indicators(self, me, s, ws, kG10, kP, 1.0);
  EXPECT_FALSE(self.b_left);
  EXPECT_TRUE(self.b_right);
  self.last_row = 3;  // as update_goal records it
  // The left neighbour claims free space: B_left false -> true waits d_B in the same row.
  s[0].pub.b_left = true;
  update_indicators(self, me, s, ws, kG10, kP, 1.1);
  EXPECT_FALSE(self.b_left);
  update_indicators(self, me, s, ws, kG10, kP, 1.2);
  EXPECT_FALSE(self.b_left);
  update_indicators(self, me, s, ws, kG10, kP, 1.3);
  EXPECT_TRUE(self.b_left);  // 0.2 s
}

TEST(LocalIndicators, NeighbourhoodIsSameRowVsPlusMovingInVl) {
  Workspace ws;
  const SelfView me = self_at({3, 5});
  RobotVars self = robot(0, {3, 5});
  Published blocked = pub_at({3, 3}, Status::Full);  // b_left = b_right = false
  // Same row, 2 d away (outside V_s, inside V_l), not moving: ignored.
  std::vector<Neighbour> s = {nb(1, me, {3, 3.3}, blocked)};  // 1.7 d
  update_indicators(self, me, s, ws, kG10, kP, 1.0);
  EXPECT_TRUE(self.b_left);
  // The same robot moving: counts.
  s[0].pub.status = Status::Moving;
  self.last_row = -1;
  update_indicators(self, me, s, ws, kG10, kP, 1.1);
  EXPECT_FALSE(self.b_left);
  // Another row: ignored. A robot at j >= mine counts for B_right.
  self.last_row = -1;
  s = {nb(1, me, {2, 5}, blocked), nb(2, me, {3.0, 5.0}, blocked)};
  update_indicators(self, me, s, ws, kG10, kP, 1.2);
  EXPECT_TRUE(self.b_left);
  EXPECT_FALSE(self.b_right);
}

TEST(LocalIndicators, RowChangeSkipsDb) {
  Workspace ws;
  RobotVars self = robot(0, {3, 5});
  self.last_row = 4;  // came from row 4
  update_indicators(self, self_at({3, 5}), {}, ws, kG10, kP, 1.0);
  EXPECT_TRUE(self.b_left);
  EXPECT_TRUE(self.b_right);
}

TEST(LocalIndicators, BTop) {
  Workspace ws;
  RobotVars self = robot(0, {0, 5});
  update_indicators(self, self_at({0, 5}), {}, ws, kG10, kP, 1.0);
  EXPECT_FALSE(self.b_top);  // first row
  RobotVars low = robot(0, {3, 5});
  update_indicators(low, self_at({3, 5}), {}, ws, kG10, kP, 1.0);
  EXPECT_TRUE(low.b_top);  // nobody in the Top quartile
  ws.potential[static_cast<int>(Quartile::Top)] = true;
  update_indicators(low, self_at({3, 5}), {}, ws, kG10, kP, 1.1);
  EXPECT_FALSE(low.b_top);  // a robot in the Top quartile but no Top-link
  const SelfView me = self_at({3, 5});
  Published top = pub_at({2, 5});
  top.b_top = true;
  low.links[static_cast<int>(Quartile::Top)] = 1;
  update_indicators(low, me, std::vector<Neighbour>{nb(1, me, {2, 5}, top)}, ws, kG10, kP, 1.2);
  EXPECT_TRUE(low.b_top);  // inherited from the Top-link
}

// ------------------------------------------------------------------------------------ Eq. 2.8
TEST(LocalImprove, OnlyCloseToDesiredPlace) {
  Workspace ws;
  RobotVars self = robot(0, {3, 5});
  self.b_top = true;
  EXPECT_FALSE(improve(self, self_at({3.95, 5}), {}, ws, kG10, kP, 1.0).has_vertical);  // 0.95 d
  // 0.6 d below p_des: p_clos is (4,5), so p_top is (3,5) (Eq. 2.8 is relative to p_clos).
  const Improvement up = improve(self, self_at({3.6, 5}), {}, ws, kG10, kP, 1.0);
  ASSERT_TRUE(up.has_vertical);
  EXPECT_EQ(up.vertical, (Place{3, 5}));
}

TEST(LocalImprove, VerticalFromClosestPlace) {
  Workspace ws;
  RobotVars self = robot(0, {3, 5});
  self.b_top = true;
  const Improvement up = improve(self, self_at({3.2, 5}), {}, ws, kG10, kP, 1.0);
  ASSERT_TRUE(up.has_vertical);
  EXPECT_EQ(up.vertical, (Place{2, 5}));
  EXPECT_FALSE(up.has_horizontal);
}

TEST(LocalImprove, HorizontalNeedsDownLinkWithC) {
  const SelfView me = self_at({3, 6});  // right half
  RobotVars self = robot(0, {3, 6});
  self.status = Status::CBoth;
  self.b_left = true;
  self.b_right = true;
  Workspace ws;
  EXPECT_FALSE(improve(self, me, {}, ws, kG10, kP, 1.0).has_horizontal);
  self.links[static_cast<int>(Quartile::Down)] = 1;
  std::vector<Neighbour> s = {nb(1, me, {4, 6}, pub_at({4, 6}, Status::Full))};
  EXPECT_FALSE(improve(self, me, s, ws, kG10, kP, 1.0).has_horizontal);  // Down-link FULL
  s[0].pub.status = Status::CLeft;
  const Improvement h = improve(self, me, s, ws, kG10, kP, 1.0);
  ASSERT_TRUE(h.has_horizontal);
  EXPECT_EQ(h.direction, Strategy::Right);  // Default: towards the outside (right half)
  EXPECT_EQ(h.horizontal, (Place{3, 7}));
  // A FULL row never moves sideways.
  self.status = Status::Full;
  EXPECT_FALSE(improve(self, me, s, ws, kG10, kP, 1.0).has_horizontal);
}

TEST(LocalImprove, DominatingSideRule) {
  // Left half: a robot in the (non-dominating) Right quartile and B_left: move left.
  const SelfView me = self_at({3, 2});
  RobotVars self = robot(0, {3, 2});
  self.status = Status::CLeft;
  self.b_left = true;
  Workspace ws;
  EXPECT_FALSE(improve(self, me, {}, ws, kG10, kP, 1.0).has_horizontal);
  ws.potential[static_cast<int>(Quartile::Right)] = true;
  const Improvement h = improve(self, me, {}, ws, kG10, kP, 1.0);
  ASSERT_TRUE(h.has_horizontal);
  EXPECT_EQ(h.horizontal, (Place{3, 1}));
  // Not towards the non-dominating side: B_right alone with a Left-quartile robot does nothing.
  RobotVars r = robot(0, {3, 2});
  r.status = Status::CRight;
  r.b_right = true;
  Workspace w2;
  w2.potential[static_cast<int>(Quartile::Left)] = true;
  EXPECT_FALSE(improve(r, me, {}, w2, kG10, kP, 1.0).has_horizontal);
  // Right half mirrored.
  const SelfView m7 = self_at({3, 7});
  RobotVars r7 = robot(0, {3, 7});
  r7.status = Status::CRight;
  r7.b_right = true;
  const Improvement h7 = improve(r7, m7, {}, w2, kG10, kP, 1.0);
  ASSERT_TRUE(h7.has_horizontal);
  EXPECT_EQ(h7.horizontal, (Place{3, 8}));
}

TEST(LocalImprove, AgainstStrategyWaitsDm) {
  const SelfView me = self_at({3, 2});
  RobotVars self = robot(0, {3, 2});
  self.status = Status::CLeft;
  self.b_left = true;
  self.strategy = Strategy::Right;
  Workspace ws;
  ws.potential[static_cast<int>(Quartile::Right)] = true;
  EXPECT_FALSE(improve(self, me, {}, ws, kG10, kP, 1.0).has_horizontal);  // wish starts
  const Improvement h = improve(self, me, {}, ws, kG10, kP, 1.1);         // d_M = 0.1 s later
  ASSERT_TRUE(h.has_horizontal);
  EXPECT_EQ(h.direction, Strategy::Left);
}

// The engine's movement strategy (LocalParams::strategy_update): M follows the proposal, and
// the d_M timer is not reset when the wish lapses.
TEST(LocalImprove, EngineStrategyFollowsTheProposalAndDmSurvivesALapse) {
  const SelfView me = self_at({3, 2});
  for (RuleChoice c : {RuleChoice::Text, RuleChoice::Engine}) {
    LocalParams p;
    p.strategy_update = c;
    RobotVars self = robot(0, {3, 2});
    self.status = Status::CLeft;
    self.b_left = true;
    Workspace ws;
    ws.potential[static_cast<int>(Quartile::Right)] = true;
    const Improvement h = improve(self, me, {}, ws, kG10, p, 1.0);
    ASSERT_TRUE(h.has_horizontal);
    EXPECT_EQ(h.direction, Strategy::Left);
    // Text: M is set only when update_goal adopts the place; engine: already by the proposal.
    EXPECT_EQ(self.strategy, c == RuleChoice::Text ? Strategy::Default : Strategy::Left);
  }
  for (RuleChoice c : {RuleChoice::Text, RuleChoice::Engine}) {
    LocalParams p;
    p.strategy_update = c;
    RobotVars self = robot(0, {3, 2});
    self.status = Status::CLeft;
    self.b_left = true;
    self.strategy = Strategy::Right;
    Workspace wish;
    wish.potential[static_cast<int>(Quartile::Right)] = true;
    const Workspace lapse;
    EXPECT_FALSE(improve(self, me, {}, wish, kG10, p, 1.0).has_horizontal);   // wish starts
    EXPECT_FALSE(improve(self, me, {}, lapse, kG10, p, 1.1).has_horizontal);  // lapses
    // Wished again 0.2 s after it started: text starts d_M afresh, the engine's timer ran on.
    const Improvement h = improve(self, me, {}, wish, kG10, p, 1.2);
    EXPECT_EQ(h.has_horizontal, c == RuleChoice::Engine);
  }
  // The engine's waiver: against M = Right, the left side free and the Down-link C (make
  // space): the engine goes left at once, the printed rule waits d_M.
  for (RuleChoice c : {RuleChoice::Text, RuleChoice::Engine}) {
    LocalParams p;
    p.strategy_update = c;
    RobotVars self = robot(0, {3, 2});
    self.status = Status::CLeft;
    self.b_left = true;
    self.strategy = Strategy::Right;
    self.links[static_cast<int>(Quartile::Down)] = 1;
    const std::vector<Neighbour> s = {nb(1, me, {4, 2}, pub_at({4, 2}, Status::CLeft))};
    const Workspace ws;
    const Improvement h = improve(self, me, s, ws, kG10, p, 1.0);
    EXPECT_EQ(h.has_horizontal, c == RuleChoice::Engine);
  }
}

// ------------------------------------------------------------------------------------ Eq. 2.9
TEST(LocalBackup, SidesByStrategyElseDown) {
  const SelfView me = self_at({3, 2});
  RobotVars self = robot(0, {3, 2});
  EXPECT_EQ(backup(self, me, kG10, kP), (Place{4, 2}));  // both false: down
  self.b_right = true;
  EXPECT_EQ(backup(self, me, kG10, kP), (Place{3, 3}));
  EXPECT_EQ(self.strategy, Strategy::Right);
  self.b_left = true;
  EXPECT_EQ(backup(self, me, kG10, kP), (Place{3, 3}));  // M = Right now
  self.strategy = Strategy::Default;
  EXPECT_EQ(backup(self, me, kG10, kP), (Place{3, 1}));  // Default, left half: outside first
  EXPECT_EQ(self.strategy, Strategy::Left);
}

// local-crowd (LocalParams::crowd): only a robot beside the formation with no free side
// changes its backup, to one row down and one column towards the centre.
TEST(LocalBackup, CrowdInwardOnlyBesideTheFormation) {
  LocalParams crowd;
  crowd.crowd = true;
  struct Case {
    Vec2 f;
    const Geometry* g;
    Place want;
  };
  const Case cases[] = {
      {{3.0, -0.8}, &kG10, {4, 1}},  // beside column 0: down and right
      {{3.2, 9.9}, &kG10, {4, 8}},   // beside column 9: down and left
      {{3.0, -0.4}, &kG10, {4, 0}},  // within 0.45 d of column 0: straight down (Eq. 2.9)
      {{3.0, 0.0}, &kG10, {4, 0}},   // on its place in the border column: Eq. 2.9
      {{3.0, 2.0}, &kG10, {4, 2}},   // inside: Eq. 2.9
      {{3.0, -1.0}, &kG4, {4, 1}},   // n_c = 4: centre 1.5
      {{3.0, 4.0}, &kG4, {4, 2}},
  };
  for (const Case& c : cases) {
    const SelfView me = self_at(c.f, *c.g);
    RobotVars self = robot(0, me.clos);
    EXPECT_EQ(backup(self, me, *c.g, crowd), c.want) << c.f.x << "," << c.f.y;
    RobotVars plain = robot(0, me.clos);
    EXPECT_EQ(backup(plain, me, *c.g, kP), (Place{me.clos.i + 1, me.clos.j}));  // the thesis
  }
  // A free side still wins over the crowd rule (Eq. 2.9's first branch is untouched).
  const SelfView me = self_at({3.0, -0.8});
  RobotVars self = robot(0, me.clos);
  self.b_right = true;
  EXPECT_EQ(backup(self, me, kG10, crowd), (Place{3, 1}));
  // One and two columns: there is no centre to go to; straight down.
  for (int columns : {1, 2}) {
    const Geometry g{columns, 1.4};
    const SelfView side = self_at({2.0, -1.0}, g);
    RobotVars r = robot(0, side.clos);
    EXPECT_EQ(backup(r, side, g, crowd), (Place{3, 0})) << columns;
  }
}

// local-crowd rule 2 (crowd_slide): pressure comes only from dominant robots inside V_s; a
// pressed robot slides down when nothing stays below it and it has no room or follows.
TEST(LocalCrowdSlide, PressureFromDominantNeighboursOnly) {
  LocalParams crowd;
  crowd.crowd = true;
  const SelfView me = self_at({3, 2});  // left half (middle column 4)
  Published pressing = pub_at({2, 2});
  pressing.crowd = 1;
  struct Case {
    Vec2 at;
    bool pressure;
  };
  const Case cases[] = {
      {{2.0, 2.0}, true},   // above (Top): dominates
      {{3.0, 1.0}, true},   // outer side (Left, j <= middle): dominates
      {{3.0, 3.0}, false},  // inner side (Right, j < middle): does not
      {{4.0, 2.5}, false},  // below (Down): never
      {{1.5, 2.0}, false},  // above but beyond V_s (1.5 d > 1.4 d)
  };
  for (const Case& c : cases) {
    RobotVars self = robot(0, {3, 2});
    self.status = Status::Full;
    const std::vector<Neighbour> s = {nb(1, me, c.at, pressing)};
    EXPECT_EQ(crowd_slide(self, me, s, kG10, crowd), c.pressure) << c.at.x << "," << c.at.y;
    EXPECT_EQ(self.crowd, c.pressure ? 2 : 0) << c.at.x << "," << c.at.y;
    EXPECT_EQ(self.desired, (c.pressure ? Place{4, 2} : Place{3, 2}));
  }
  // The same neighbour without P presses nothing.
  RobotVars self = robot(0, {3, 2});
  self.status = Status::Full;
  EXPECT_FALSE(crowd_slide(self, me, std::vector<Neighbour>{nb(1, me, {2, 2}, pub_at({2, 2}))},
                           kG10, crowd));
  EXPECT_FALSE(self.crowd);
}

TEST(LocalCrowdSlide, PressureIsAHopCountThatEndsAtTheCap) {
  // P = 1 + the smallest dominant P; past kCrowdMaxHops there is none, so a loop of robots
  // that press each other without a source dies out.
  LocalParams crowd;
  crowd.crowd = true;
  const SelfView me = self_at({3, 2});
  auto pressed = [&](int top, int left) {
    Published a = pub_at({2, 2});
    a.crowd = static_cast<std::uint8_t>(top);
    Published b = pub_at({3, 1});
    b.crowd = static_cast<std::uint8_t>(left);
    RobotVars self = robot(0, {3, 2});
    self.status = Status::Full;
    crowd_slide(self, me, std::vector<Neighbour>{nb(1, me, {2, 2}, a), nb(2, me, {3, 1}, b)}, kG10,
                crowd);
    return static_cast<int>(self.crowd);
  };
  EXPECT_EQ(pressed(5, 3), 4);
  EXPECT_EQ(pressed(0, 7), 8);
  EXPECT_EQ(pressed(0, 0), 0);
  EXPECT_EQ(pressed(kCrowdMaxHops - 1, 0), kCrowdMaxHops);
  EXPECT_EQ(pressed(kCrowdMaxHops, 0), 0);
  EXPECT_EQ(pressed(kCrowdMaxHops, kCrowdMaxHops), 0);
  // A loop of two robots pressing each other (both in the middle column, side by side: Eq. 2.5
  // makes each dominate the other) with no source: P grows every update until it is gone.
  const SelfView ma = self_at({3.0, 4.0});
  const SelfView mbm = self_at({3.0, 4.4});  // 0.56 m to the right, p_clos also (3, 4)
  RobotVars ra = robot(0, {3, 4});
  RobotVars rb = robot(1, {3, 4});
  ra.crowd = 1;
  rb.crowd = 1;
  int updates = 0;
  while ((ra.crowd > 0 || rb.crowd > 0) && updates < 1000) {
    const Published pa = ra.publish();
    const Published pb = rb.publish();
    crowd_slide(ra, ma, std::vector<Neighbour>{nb(1, ma, mbm.f, pb)}, kG10, crowd);
    crowd_slide(rb, mbm, std::vector<Neighbour>{nb(0, mbm, ma.f, pa)}, kG10, crowd);
    ++updates;
  }
  EXPECT_LE(updates, kCrowdMaxHops);
  EXPECT_GE(updates, kCrowdMaxHops / 2);  // it did circulate before the cap ended it
}

// The crowd policy's parameters and R on (3, 2) with a pressure source (P = 1) on (2, 2) above.
struct PressedFromAbove {
  LocalParams crowd = [] {
    LocalParams p;
    p.crowd = true;
    return p;
  }();
  SelfView me = self_at({3, 2});
  Neighbour above = [this] {
    Published pressing = pub_at({2, 2});
    pressing.crowd = 1;
    return nb(1, me, {2, 2}, pressing);
  }();
};

TEST(LocalCrowdSlide, SlidesOnlyWithNothingStayingBelowAndNoRoomOrALeader) {
  const auto [crowd, me, above] = PressedFromAbove{};
  auto slides = [&](Status status, bool room, std::vector<Neighbour> s) {
    RobotVars self = robot(0, {3, 2});
    self.status = status;
    self.b_left = room;
    s.push_back(above);
    return crowd_slide(self, me, s, kG10, crowd);
  };
  const Neighbour staying = nb(2, me, {4, 2}, pub_at({4, 2}));    // p_des = its p_clos
  const Neighbour leaving = nb(2, me, {4, 2}, pub_at({5, 2}));    // heading one row down
  const Neighbour aside = nb(2, me, {4, 2.6}, pub_at({4, 3}));    // below, but 0.6 d aside
  EXPECT_TRUE(slides(Status::Full, false, {}));                   // full row, nothing below
  EXPECT_TRUE(slides(Status::ULeft, false, {}));                  // B_left = B_right = false
  EXPECT_FALSE(slides(Status::CLeft, true, {}));                  // room beside: no start
  EXPECT_FALSE(slides(Status::Full, false, {staying}));           // a robot stays below
  EXPECT_TRUE(slides(Status::CLeft, true, {leaving}));            // follows the one below
  EXPECT_TRUE(slides(Status::Full, false, {aside}));              // not straight below
  EXPECT_FALSE(slides(Status::Full, false, {staying, leaving}));  // one stays: blocked
}

// local-crowd rule 2, a hole below: a pressed robot with room beside it still slides when
// nobody is inside V_s in its Down quartile but the formation goes on below it (a robot in
// that quartile beyond V_s, inside the sensing range V_l = 1.9 d).
TEST(LocalCrowdSlide, APressedRobotFillsAHoleBelowItEvenWithRoomBeside) {
  const auto [crowd, me, above] = PressedFromAbove{};
  auto slides = [&](std::vector<Neighbour> s, bool pressed = true) {
    RobotVars self = robot(0, {3, 2});
    self.status = Status::CLeft;  // room on the left: no slide for want of room
    self.b_left = true;
    if (pressed) s.push_back(above);
    const bool slid = crowd_slide(self, me, s, kG10, crowd);
    EXPECT_EQ(self.desired, (slid ? Place{4, 2} : Place{3, 2}));
    return slid;
  };
  const Neighbour diagonal = nb(2, me, {4, 3}, pub_at({4, 3}));    // sqrt(2) d: beyond V_s
  const Neighbour two_down = nb(2, me, {4.8, 2}, pub_at({5, 2}));  // 1.8 d straight below
  const Neighbour on_place = nb(3, me, {4, 2}, pub_at({4, 2}));    // 1 d: the place is held
  const Neighbour beside = nb(3, me, {3.6, 3.4}, pub_at({4, 3}));  // Right quartile, 1.5 d
  ASSERT_GT(diagonal.distance_m, kP.vision_short_m(1.4));
  ASSERT_LT(two_down.distance_m, kP.vision_large_m(1.4));
  EXPECT_TRUE(slides({diagonal}));
  EXPECT_TRUE(slides({two_down}));
  EXPECT_FALSE(slides({}));                    // nothing below: the formation's bottom
  EXPECT_FALSE(slides({beside}));              // nothing in the Down quartile at all
  EXPECT_FALSE(slides({diagonal, on_place}));  // the place below is held: no hole
  EXPECT_FALSE(slides({diagonal}, false));     // no pressure: the thesis's rules
}

// local-crowd rule 2, trains: a robot sliding down a border column behind a robot heading down
// takes the place diagonally below towards the centre when a robot stands on that place and no
// other sensed robot holds or wants it (the column inwards is pushed down instead).
TEST(LocalCrowdSlide, ATrainInABorderColumnSpreadsIntoTheColumnInwards) {
  LocalParams crowd;
  crowd.crowd = true;
  // R between rows 3 and 4 of column 0 (sliding), so the diagonal place (4, 1) is inside V_s.
  const SelfView me = self_at({3.3, 0.0});
  Published pressing = pub_at({2, 0});
  pressing.crowd = 1;
  const Neighbour above = nb(1, me, {2.4, 0.0}, pressing);
  const Neighbour leaving = nb(2, me, {4.2, 0.0}, pub_at({5, 0}));  // heading one row down
  const Neighbour settled = nb(3, me, {4.0, 1.0}, pub_at({4, 1}));  // stands on (4, 1)
  auto slide_to = [&](const SelfView& at, std::vector<Neighbour> s, Status status) {
    RobotVars self = robot(0, at.clos);
    self.status = status;
    EXPECT_TRUE(crowd_slide(self, at, s, kG10, crowd));
    return self.desired;
  };
  EXPECT_EQ(slide_to(me, {above, leaving, settled}, Status::Moving), (Place{4, 1}));
  // Nobody on the diagonal place: straight down, as without the rule.
  EXPECT_EQ(slide_to(me, {above, leaving}, Status::Moving), (Place{4, 0}));
  // The robot on (4, 1) is itself leaving it, or another robot wants it: straight down.
  const Neighbour passing = nb(3, me, {4.0, 1.0}, pub_at({5, 1}));
  EXPECT_EQ(slide_to(me, {above, leaving, passing}, Status::Moving), (Place{4, 0}));
  const Neighbour wanting = nb(4, me, {3.4, 1.3}, pub_at({4, 1}));  // from (3, 1)
  EXPECT_EQ(slide_to(me, {above, leaving, settled, wanting}, Status::Moving), (Place{4, 0}));
  // Only a train (R follows a robot heading down): a slide for want of room stays straight.
  EXPECT_EQ(slide_to(me, {above, settled}, Status::Full), (Place{4, 0}));
  // Only the border columns: in column 2 a train slides straight down.
  const SelfView inner = self_at({3.3, 2.0});
  EXPECT_EQ(slide_to(inner,
                     {nb(1, inner, {2.4, 2.0}, pressing), nb(2, inner, {4.2, 2.0}, pub_at({5, 2})),
                      nb(3, inner, {4.0, 3.0}, pub_at({4, 3}))},
                     Status::Moving),
            (Place{4, 2}));
  // The right border column spreads to the left.
  const SelfView right = self_at({3.3, 9.0});
  EXPECT_EQ(slide_to(right,
                     {nb(1, right, {2.4, 9.0}, pressing), nb(2, right, {4.2, 9.0}, pub_at({5, 9})),
                      nb(3, right, {4.0, 8.0}, pub_at({4, 8}))},
                     Status::Moving),
            (Place{4, 8}));
}

// local-crowd: the head-on lock found with campaign seed 29003 (`swarmform run random-nc4-crowd
// --seed 29003 --run 5`: 13 robots stood still from t = 10 s to the time limit). R (robot 10)
// wants (2, 1); robot 6, on its right and dominant by the middle-column tie-break, wants (2, 0),
// so it must pass R. The border-column rule turns the pair into a vertical one (R's implied
// place (2, -1) is outside), so R has no link to it and Algorithm 4 never contests (2, 1).
TEST(LocalCrowdCrossing, ADominantClaimAcrossRContestsItsPlace) {
  const SelfView me = self_at({2.1, 0.8}, kG4);
  const std::vector<Neighbour> s = {nb(6, me, {1.86, 1.16}, pub_at({2, 0}, Status::Moving), kG4)};
  Workspace ws;
  RobotVars self = robot(10, {2, 1});
  update_links(self, me, s, kG4, kP, ws);
  ASSERT_EQ(ws.dominant, std::vector<int>{0});  // robot 6 is in D
  EXPECT_EQ(self.links, (std::array<int, 4>{kNoRobot, kNoRobot, kNoRobot, kNoRobot}));
  EXPECT_FALSE(is_contested({2, 1}, self, s, ws, RuleChoice::Engine));  // the thesis: no claim
  LocalParams crowd;
  crowd.crowd = true;
  EXPECT_TRUE(crossing_claim({2, 1}, me, s, ws, kG4, crowd));
  EXPECT_TRUE(crossing_claim({2, 2}, me, s, ws, kG4, crowd));
  EXPECT_FALSE(crossing_claim({2, 0}, me, s, ws, kG4, crowd));  // its own p_des: Algorithm 4
  EXPECT_FALSE(crossing_claim({3, 1}, me, s, ws, kG4, crowd));  // another row
  // The same claim from a robot on R's left does not cross R.
  const std::vector<Neighbour> left = {nb(6, me, {2.1, 0.2}, pub_at({2, 0}, Status::Moving), kG4)};
  Workspace wl;
  RobotVars other = robot(10, {2, 1});
  update_links(other, me, left, kG4, kP, wl);
  EXPECT_FALSE(crossing_claim({2, 1}, me, left, wl, kG4, crowd));
  // Beyond V_s it is not seen.
  const std::vector<Neighbour> far = {nb(6, me, {1.2, 1.9}, pub_at({2, 0}, Status::Moving), kG4)};
  Workspace wf;
  RobotVars third = robot(10, {2, 1});
  update_links(third, me, far, kG4, kP, wf);
  EXPECT_FALSE(crossing_claim({2, 1}, me, far, wf, kG4, crowd));
  // update_goal, with the full row above as in the run (robot 8 on (1, 1)): the faithful
  // method keeps (2, 1) for ever; local-crowd gives it up.
  std::vector<Neighbour> scene = s;
  scene.push_back(nb(8, me, {1.0, 1.0}, pub_at({1, 1}), kG4));
  RobotVars faithful = robot(10, {2, 1});
  faithful.last_row = 2;
  Workspace w1;
  EXPECT_EQ(update_goal(faithful, me, scene, kG4, kP, 1.0, w1), Decision::Keep);
  EXPECT_EQ(faithful.desired, (Place{2, 1}));
  RobotVars crowded = robot(10, {2, 1});
  crowded.last_row = 2;
  Workspace w2;
  EXPECT_NE(update_goal(crowded, me, scene, kG4, crowd, 1.0, w2), Decision::Keep);
  EXPECT_NE(crowded.desired, (Place{2, 1}));
}

// local-crowd: a robot under crowd pressure does not climb into a free place above it (Eq. 2.8's
// vertical improvement); the faithful method and an unpressed robot do.
TEST(LocalUpdateGoal, APressedRobotDoesNotClimb) {
  const SelfView me = self_at({3, 2});  // left half: a robot on its left dominates it
  auto decide = [&](const LocalParams& p, int pressure, Place& desired) {
    Published left = pub_at({3, 1});
    left.crowd = static_cast<std::uint8_t>(pressure);
    const std::vector<Neighbour> s = {nb(1, me, {3.0, 1.0}, left)};
    RobotVars self = robot(0, {3, 2});
    Workspace ws;
    const Decision d = update_goal(self, me, s, kG10, p, 1.0, ws);
    desired = self.desired;
    return d;
  };
  LocalParams crowd;
  crowd.crowd = true;
  Place desired;
  // Nothing above, room on the right: no slide, and the pressed robot keeps its place.
  EXPECT_EQ(decide(crowd, 1, desired), Decision::Keep);
  EXPECT_EQ(desired, (Place{3, 2}));
  // Without pressure, or in the faithful method, it climbs to p_top.
  EXPECT_EQ(decide(crowd, 0, desired), Decision::ImproveVertical);
  EXPECT_EQ(desired, (Place{2, 2}));
  EXPECT_EQ(decide(kP, 1, desired), Decision::ImproveVertical);
  EXPECT_EQ(desired, (Place{2, 2}));
}

TEST(LocalCrowdSlide, FaithfulMethodIgnoresCrowdBitsAndCrowdRobotsStartPressure) {
  // Without LocalParams::crowd, update_goal never slides and never publishes P.
  const SelfView me = self_at({3, 2});
  Published pressing = pub_at({2, 2});
  pressing.crowd = 1;
  const std::vector<Neighbour> s = {nb(1, me, {2, 2}, pressing)};
  Workspace ws;
  RobotVars plain = robot(0, {3, 2});
  plain.status = Status::Full;
  EXPECT_NE(update_goal(plain, me, s, kG10, kP, 1.0, ws), Decision::CrowdSlide);
  EXPECT_FALSE(plain.crowd);
  EXPECT_FALSE(plain.publish().crowd);
  LocalParams crowd;
  crowd.crowd = true;
  RobotVars pressed = robot(0, {3, 2});
  pressed.status = Status::Full;
  EXPECT_EQ(update_goal(pressed, me, s, kG10, crowd, 1.0, ws), Decision::CrowdSlide);
  EXPECT_EQ(pressed.desired, (Place{4, 2}));
  EXPECT_EQ(pressed.publish().crowd, 2);
  // A robot beside the formation whose place and closest place a dominant robot above claims,
  // with no free side: rule 1 (one row down, one column in) and it becomes a source of P.
  const SelfView side = self_at({3.0, -0.8});
  const std::vector<Neighbour> claim = {nb(1, side, {2.3, -0.8}, pub_at({3, 0}))};
  RobotVars source = robot(0, {3, 0});
  source.last_row = 3;
  EXPECT_EQ(update_goal(source, side, claim, kG10, crowd, 1.0, ws), Decision::Backup);
  EXPECT_EQ(source.desired, (Place{4, 1}));
  EXPECT_EQ(source.crowd, 1);  // a source
  RobotVars faithful = robot(0, {3, 0});
  faithful.last_row = 3;
  EXPECT_EQ(update_goal(faithful, side, claim, kG10, kP, 1.0, ws), Decision::Backup);
  EXPECT_EQ(faithful.desired, (Place{4, 0}));
  EXPECT_FALSE(faithful.crowd);
}

// -------------------------------------------------------------------------------- Algorithm 4
TEST(LocalContested, DominantClaimsAndLinkCrossings) {
  const SelfView me = self_at({3, 2});
  RobotVars self = robot(0, {3, 2});
  std::vector<Neighbour> s = {
      nb(1, me, {3, 1}, pub_at({3, 2})),  // Left (dominant) wants my place
      nb(2, me, {3, 3}, pub_at({3, 1})),  // Right (non-dominant) wants (3,1)
  };
  Workspace ws;
  update_links(self, me, s, kG10, kP, ws);
  EXPECT_TRUE(is_contested({3, 2}, self, s, ws));
  // (3,1) is wanted only by the non-dominant robot 2, but it lies left of where the dominant
  // Left-link wants to go (j_left = 2 > 1): crossing it is contested.
  EXPECT_TRUE(is_contested({3, 1}, self, s, ws));
  // Non-dominant claims never contest.
  EXPECT_FALSE(is_contested({4, 2}, self, s, ws));
}

TEST(LocalContested, TopLinkRow) {
  const SelfView me = self_at({3, 2});
  RobotVars self = robot(0, {3, 2});
  std::vector<Neighbour> s = {nb(1, me, {2, 2}, pub_at({2, 2}))};
  Workspace ws;
  update_links(self, me, s, kG10, kP, ws);
  ASSERT_EQ(self.links[static_cast<int>(Quartile::Top)], 1);
  EXPECT_FALSE(is_contested({3, 2}, self, s, ws));
  EXPECT_TRUE(is_contested({2, 1}, self, s, ws));  // at the Top-link's row: i_top >= i
  EXPECT_TRUE(is_contested({1, 2}, self, s, ws));
  // Top-link without p_des imposes nothing.
  s[0].pub.has_desired = false;
  EXPECT_FALSE(is_contested({2, 1}, self, s, ws));
}

TEST(LocalContested, DominantSideLinkCrossing) {
  const SelfView me = self_at({3, 2});  // left half: Left-link in D, Right-link not
  RobotVars self = robot(0, {3, 2});
  std::vector<Neighbour> s = {nb(1, me, {3, 1}, pub_at({3, 1})), nb(2, me, {3, 3}, pub_at({3, 3}))};
  Workspace ws;
  update_links(self, me, s, kG10, kP, ws);
  ASSERT_EQ(self.links[static_cast<int>(Quartile::Left)], 1);
  ASSERT_EQ(self.links[static_cast<int>(Quartile::Right)], 2);
  EXPECT_FALSE(is_contested({3, 2}, self, s, ws));
  EXPECT_TRUE(is_contested({3, 0}, self, s, ws));   // crosses the Left-link (j_left = 1 > 0)
  EXPECT_FALSE(is_contested({3, 4}, self, s, ws));  // Right-link not dominant: no crossing rule
}

// -------------------------------------------------------------------------------- Algorithm 3
TEST(LocalUpdateGoal, BackupWhenDesiredAndClosestContested) {
  const SelfView me = self_at({3, 2});
  RobotVars self = robot(0, {3, 2});
  self.last_row = 3;
  Published top = pub_at({3, 2});  // dominant robot above wants my place
  std::vector<Neighbour> s = {nb(1, me, {2.3, 2}, top)};
  Workspace ws;
  EXPECT_EQ(update_goal(self, me, s, kG10, kP, 1.0, ws), Decision::Backup);
  EXPECT_EQ(self.desired, (Place{4, 2}));  // no side indicator yet (d_B): down
}

TEST(LocalUpdateGoal, ImprovesUpIntoFreeTop) {
  const SelfView me = self_at({3, 2});
  RobotVars self = robot(0, {3, 2});
  Workspace ws;
  EXPECT_EQ(update_goal(self, me, {}, kG10, kP, 1.0, ws), Decision::ImproveVertical);
  EXPECT_EQ(self.desired, (Place{2, 2}));
}

TEST(LocalUpdateGoal, ClosestWhenDesiredContested) {
  // R wants (2,2) (moving up), a dominant Top robot claims it: fall back to p_clos.
  const SelfView me = self_at({3, 2});
  RobotVars self = robot(0, {2, 2});
  std::vector<Neighbour> s = {nb(1, me, {2.1, 2.0}, pub_at({2, 2}))};
  Workspace ws;
  EXPECT_EQ(update_goal(self, me, s, kG10, kP, 1.0, ws), Decision::Closest);
  EXPECT_EQ(self.desired, (Place{3, 2}));
}

// ------------------------------------------------------ stopped robots (LocalParams, issue 9)
// A stopped robot at formation coordinates f, seen as a silent disc by a robot of radius 0.3 m.
SilentDisc disc_at(Vec2 f) { return {f, {}, 0.6}; }

TEST(LocalStoppedRobots, APlaceIsBlockedWhenARobotOnItWouldOverlapTheDisc) {
  // Column, d = 1.4 m: formation distance x d against the clearance 0.6 m.
  const std::vector<SilentDisc> one = {disc_at({2.0, 3.4})};  // 0.56 m from (2, 3)
  EXPECT_TRUE(is_blocked({2, 3}, one, kG4));
  EXPECT_FALSE(is_blocked({2, 2}, one, kG4));
  EXPECT_FALSE(is_blocked({2, 3}, std::vector<SilentDisc>{disc_at({2.0, 3.45})}, kG4));  // 0.63 m
  EXPECT_FALSE(is_blocked({2, 3}, {}, kG4));
  // Two discs: either blocks.
  const std::vector<SilentDisc> two = {disc_at({5.0, 0.0}), disc_at({2.1, 3.0})};
  EXPECT_TRUE(is_blocked({2, 3}, two, kG4));
  EXPECT_TRUE(is_blocked({5, 0}, two, kG4));
}

TEST(LocalStoppedRobots, ABlockedTopIsFilledDiagonallyTowardsTheCentre) {
  // R on (3, 3) of 4 columns, nothing sensed: the thesis's rule takes p_top = (2, 3).
  const SelfView me = self_at({3, 3}, kG4);
  RobotVars free_top = robot(0, {3, 3});
  Workspace ws;
  EXPECT_EQ(update_goal(free_top, me, {}, kG4, kP, 1.0, ws), Decision::ImproveVertical);
  EXPECT_EQ(free_top.desired, (Place{2, 3}));
  // A stopped robot on (2, 3): the place diagonally above, towards the centre.
  const std::vector<SilentDisc> on_top = {disc_at({2.0, 3.0})};
  RobotVars self = robot(0, {3, 3});
  EXPECT_EQ(update_goal(self, me, {}, kG4, kP, 1.0, ws, on_top), Decision::ImproveVertical);
  EXPECT_EQ(self.desired, (Place{2, 2}));
  // A sensed robot holds (2, 2) and (2, 4) is outside the formation. That robot cannot make
  // space on its left (B_left false): R stays, for moving under it would press nobody.
  Published cannot = pub_at({2, 2});
  RobotVars stays = robot(0, {3, 3});
  std::vector<Neighbour> s = {nb(1, me, {2.0, 2.0}, cannot, kG4)};
  EXPECT_EQ(update_goal(stays, me, s, kG4, kP, 1.0, ws, on_top), Decision::Keep);
  EXPECT_EQ(stays.desired, (Place{3, 3}));
  // It can (B_left): R moves under it, to (3, 2), in its own row.
  Published can = cannot;
  can.b_left = true;
  s = {nb(1, me, {2.0, 2.0}, can, kG4)};
  RobotVars held = robot(0, {3, 3});
  EXPECT_EQ(update_goal(held, me, s, kG4, kP, 1.0, ws, on_top), Decision::ImproveHorizontal);
  EXPECT_EQ(held.desired, (Place{3, 2}));
  EXPECT_EQ(held.strategy, Strategy::Left);
  // (2, 2) blocked too, (2, 4) outside: R goes two columns along its row to (3, 1), past
  // (3, 2), whose place above is blocked, to come under (2, 1) (3.1 m away: R sees no robot
  // there, and a robot there could make space).
  const std::vector<SilentDisc> two_above = {disc_at({2.0, 3.0}), disc_at({2.0, 2.0})};
  RobotVars further = robot(0, {3, 3});
  EXPECT_EQ(update_goal(further, me, {}, kG4, kP, 1.0, ws, two_above), Decision::ImproveHorizontal);
  EXPECT_EQ(further.desired, (Place{3, 1}));
  // ... and stays when (3, 2) is held too.
  s.push_back(nb(2, me, {3.0, 2.0}, pub_at({3, 2}), kG4));
  RobotVars boxed = robot(0, {3, 3});
  EXPECT_EQ(update_goal(boxed, me, s, kG4, kP, 1.0, ws, on_top), Decision::Keep);
  EXPECT_EQ(boxed.desired, (Place{3, 3}));
  // From the left border column the centre is on the right.
  const SelfView left = self_at({3, 0}, kG4);
  RobotVars from_left = robot(0, {3, 0});
  EXPECT_EQ(update_goal(from_left, left, {}, kG4, kP, 1.0, ws,
                        std::vector<SilentDisc>{disc_at({2.0, 0.0})}),
            Decision::ImproveVertical);
  EXPECT_EQ(from_left.desired, (Place{2, 1}));
}

TEST(LocalStoppedRobots, ABlockedDesiredPlaceIsLeftForAFreeSidePlace) {
  // R stands 0.28 m off (2, 3) (pushed by the disc) and desires it; the row has room on its
  // left (B_left); a robot on (1, 3) above it (B_top false: no vertical move).
  const SelfView me = self_at({2.0, 2.8}, kG4);
  const std::vector<Neighbour> above = {nb(1, me, {1.0, 3.0}, pub_at({1, 3}), kG4)};
  RobotVars self = robot(0, {2, 3});
  self.b_left = true;
  self.last_row = 2;
  Workspace ws;
  const std::vector<SilentDisc> on_it = {disc_at({2.0, 3.3})};
  EXPECT_EQ(update_goal(self, me, above, kG4, kP, 1.0, ws, on_it), Decision::Backup);
  EXPECT_EQ(self.desired, (Place{2, 2}));
  // Without the disc the thesis's rule keeps (2, 3).
  RobotVars plain = robot(0, {2, 3});
  plain.b_left = true;
  plain.last_row = 2;
  EXPECT_EQ(update_goal(plain, me, above, kG4, kP, 1.0, ws), Decision::Keep);
  EXPECT_EQ(plain.desired, (Place{2, 3}));
}

TEST(LocalStoppedRobots, Eq29SkipsABlockedSidePlace) {
  // R on (2, 2) of 4 columns (right half: M prefers the right), both sides free, (2, 2) and
  // (2, 3) blocked, a robot on (1, 2) above: Eq. 2.9 takes the left side place instead of the
  // blocked right one.
  const SelfView me = self_at({2.0, 2.0}, kG4);
  const std::vector<Neighbour> above = {nb(1, me, {1.0, 2.0}, pub_at({1, 2}), kG4)};
  RobotVars self = robot(0, {2, 2});
  self.b_left = self.b_right = true;
  self.last_row = 2;
  Workspace ws;
  const std::vector<SilentDisc> both = {disc_at({2.0, 2.1}), disc_at({2.0, 3.0})};
  EXPECT_EQ(update_goal(self, me, above, kG4, kP, 1.0, ws, both), Decision::Backup);
  EXPECT_EQ(self.desired, (Place{2, 1}));
  EXPECT_EQ(self.strategy, Strategy::Left);
  // Only the right side free and blocked: p_down.
  RobotVars right_only = robot(0, {2, 2});
  right_only.b_right = true;
  right_only.last_row = 2;
  EXPECT_EQ(update_goal(right_only, me, above, kG4, kP, 1.0, ws, both), Decision::Backup);
  EXPECT_EQ(right_only.desired, (Place{3, 2}));
}

TEST(LocalStoppedRobots, ASideMovePassesOverABlockedPlace) {
  // R 0.42 m right of (3, 0) with a Down-link of C status (make space, Eq. 2.8) and (3, 1)
  // blocked by a disc between rows 2 and 3: the side move goes to (3, 2), the first free place
  // on the right, past the disc (2.38 m away: inside V_l, R would see a robot holding it).
  const SelfView me = self_at({3.0, 0.3}, kG4);
  const std::vector<Neighbour> s = {nb(1, me, {2.0, 0.0}, pub_at({2, 0}), kG4),
                                    nb(2, me, {4.0, 0.0}, pub_at({4, 0}, Status::CRight), kG4)};
  auto make_space = [] {  // R on (3, 0), linked to both, room on its right
    RobotVars v = robot(0, {3, 0});
    v.links = {1, kNoRobot, 2, kNoRobot};
    v.b_right = true;
    v.status = Status::CRight;
    v.last_row = 3;
    return v;
  };
  RobotVars self = make_space();
  Workspace ws;
  const std::vector<SilentDisc> hole = {disc_at({2.6, 1.0})};  // 0.56 m above (3, 1)
  EXPECT_EQ(update_goal(self, me, s, kG4, kP, 1.0, ws, hole), Decision::ImproveHorizontal);
  EXPECT_EQ(self.desired, (Place{3, 2}));
  EXPECT_TRUE(self.b_right);
  // Every place to the border blocked: no free space on the right, R stays.
  RobotVars walled = make_space();
  const std::vector<SilentDisc> wall = {disc_at({3.0, 1.0}), disc_at({3.0, 2.0}),
                                        disc_at({3.0, 3.0})};
  EXPECT_EQ(update_goal(walled, me, s, kG4, kP, 1.0, ws, wall), Decision::Keep);
  EXPECT_FALSE(walled.b_right);
  // One disc on the row's line, (3, 2) free: no way along the row past it, R stays.
  RobotVars on_row = make_space();
  EXPECT_EQ(
      update_goal(on_row, me, s, kG4, kP, 1.0, ws, std::vector<SilentDisc>{disc_at({3.1, 1.0})}),
      Decision::Keep);
  EXPECT_FALSE(on_row.b_right);
}

TEST(LocalStoppedRobots, ARobotWalledOffFromItsRowSaysSoAndItsRowPassesItOn) {
  // R on (0, 8) of 10 columns, a stopped robot on (0, 7), on the row's line: no way along the
  // row to the left (B_left false), and R publishes that a disc walls it off there.
  const SelfView me = self_at({0.0, 8.0});
  Workspace ws;
  RobotVars self = robot(0, {0, 8});
  self.b_left = self.b_right = true;
  self.last_row = 0;
  update_goal(self, me, {}, kG10, kP, 1.0, ws, std::vector<SilentDisc>{disc_at({0.0, 7.0})});
  EXPECT_FALSE(self.b_left);
  EXPECT_TRUE(self.publish().walled_left);
  EXPECT_FALSE(self.publish().walled_right);
  // The robot on (0, 9), which does not sense the disc, learns it from R (inside V_s, same row,
  // on its left); R's Right-side robot would not pass a left wall back.
  const SelfView right = self_at({0.0, 9.0});
  RobotVars next = robot(1, {0, 9});
  next.last_row = 0;
  update_goal(next, right, std::vector<Neighbour>{nb(0, right, {0.0, 8.0}, self.publish())}, kG10,
              kP, 1.0, ws);
  EXPECT_TRUE(next.walled_left);
  EXPECT_FALSE(next.walled_right);
  const SelfView left = self_at({0.0, 6.0});
  RobotVars beyond = robot(2, {0, 6});
  beyond.last_row = 0;
  update_goal(beyond, left, std::vector<Neighbour>{nb(0, left, {0.0, 8.0}, self.publish())}, kG10,
              kP, 1.0, ws);
  EXPECT_FALSE(beyond.walled_left || beyond.walled_right);
  // A disc off the line (0.49 m) blocks (0, 7); the place past it, (0, 6), is 2.8 m away,
  // beyond V_l (2.66 m), where R could not see a robot holding it: a wall as well. From 2.24 m
  // R would see it: a side move may pass over.
  const std::vector<SilentDisc> off = {disc_at({0.35, 7.0})};
  for (const double j : {8.0, 7.6}) {
    const bool visible = j < 8.0;
    RobotVars v = robot(0, {0, 8});
    v.b_left = true;
    v.last_row = 0;
    update_goal(v, self_at({0.0, j}), {}, kG10, kP, 1.0, ws, off);
    EXPECT_EQ(v.b_left, visible) << j;
    EXPECT_EQ(v.walled_left, !visible) << j;
  }
}

TEST(LocalStoppedRobots, TheRobotBelowAWalledRobotGoesAlongItsRowTowardsTheHole) {
  // R on (1, 9), the last row, below T on (0, 9). T reports free space on its left (C_LEFT)
  // that it cannot reach (walled off on its left, B_left false): R goes left along its row.
  const SelfView me = self_at({1.0, 9.0});
  Published t = pub_at({0, 9}, Status::CLeft);
  t.walled_left = true;
  auto below = [] {
    RobotVars v = robot(0, {1, 9});
    v.b_left = true;
    v.last_row = 1;
    return v;
  };
  Workspace ws;
  RobotVars self = below();
  EXPECT_EQ(
      update_goal(self, me, std::vector<Neighbour>{nb(1, me, {0.0, 9.0}, t)}, kG10, kP, 1.0, ws),
      Decision::ImproveHorizontal);
  EXPECT_EQ(self.links[static_cast<int>(Quartile::Top)], 1);
  EXPECT_EQ(self.desired, (Place{1, 8}));
  // T not walled off (the thesis's case), or T able to make space itself: R keeps its place.
  Published plain = pub_at({0, 9}, Status::CLeft);
  Published moves = t;
  moves.b_left = true;
  for (const Published& other : {plain, moves}) {
    RobotVars keep = below();
    EXPECT_EQ(update_goal(keep, me, std::vector<Neighbour>{nb(1, me, {0.0, 9.0}, other)}, kG10, kP,
                          1.0, ws),
              Decision::Keep);
    EXPECT_EQ(keep.desired, (Place{1, 9}));
  }
  // No room on R's own left (B_left false): R stays too.
  RobotVars boxed = below();
  boxed.b_left = false;
  const std::vector<Neighbour> full = {nb(1, me, {0.0, 9.0}, t),
                                       nb(2, me, {1.0, 8.0}, pub_at({1, 8}))};
  EXPECT_EQ(update_goal(boxed, me, full, kG10, kP, 1.0, ws), Decision::Keep);
}

TEST(LocalStoppedRobots, APocketBetweenTwoStoppedRobotsIsLeftRoundTheNearerEnd) {
  // World coordinates [m]: discs at (0, 0) and (1, 0), clearance 0.6 m each, 1.0 m apart
  // (a robot needs 1.2 m to pass between them). R at (0.5, -0.45) is 0.67 m from both (against
  // both: < 1.2 x 0.6), its goal behind the pair.
  auto disc = [](Vec2 w) { return SilentDisc{{}, w, 0.6}; };
  const std::vector<SilentDisc> pair = {disc({0.0, 0.0}), disc({1.0, 0.0})};
  const Vec2 at{0.5, -0.45};
  const std::optional<Vec2> left = pocket_exit(at, {0.2, 3.0}, pair);
  ASSERT_TRUE(left.has_value());
  // Beside the end nearer the goal's way, 1.25 clearances beyond it and one out on R's side.
  EXPECT_NEAR(left->x, -0.75, 1e-12);
  EXPECT_NEAR(left->y, -0.6, 1e-12);
  for (const SilentDisc& d : pair) EXPECT_GT(abs(*left - d.w), d.clearance_m);
  const std::optional<Vec2> right = pocket_exit(at, {0.8, 3.0}, pair);
  ASSERT_TRUE(right.has_value());
  EXPECT_NEAR(right->x, 1.75, 1e-12);
  EXPECT_NEAR(right->y, -0.6, 1e-12);
  // No pocket: a gap R passes (1.3 m), a goal not behind the pair, R not against both.
  EXPECT_FALSE(pocket_exit({0.65, -0.45}, {0.65, 3.0},
                           std::vector<SilentDisc>{disc({0.0, 0.0}), disc({1.3, 0.0})}));
  EXPECT_FALSE(pocket_exit(at, {0.5, -3.0}, pair));
  EXPECT_FALSE(pocket_exit({0.5, -1.5}, {0.5, 3.0}, pair));
  EXPECT_FALSE(pocket_exit(at, {0.5, 3.0}, std::vector<SilentDisc>{disc({0.0, 0.0})}));
}

// Distance from c to the segment a-b, by sampling 10^4 points of it (independent of rules.cpp).
double segment_distance(Vec2 a, Vec2 b, Vec2 c) {
  double best = INFINITY;
  for (int k = 0; k <= 10000; ++k) best = std::min(best, abs(a + (k / 10000.0) * (b - a) - c));
  return best;
}

TEST(LocalStoppedRobots, AUShapedPocketIsLeftThroughItsOpenSideAndRound) {
  // World [m], clearance 0.6: a U of four discs, every gap narrower than 1.2 m; R inside,
  // against the bottom pair, its goal behind the bottom. The pair's way out beside either end
  // lies inside an arm; with the grid, pocket_exit gives way_round's first waypoint instead.
  auto disc = [](Vec2 w) { return SilentDisc{{}, w, 0.6}; };
  const std::vector<SilentDisc> u = {disc({-0.5, -2.5}), disc({0.5, -2.5}), disc({-1.1, -3.35}),
                                     disc({1.1, -3.35})};
  const Vec2 goal{0.0, 0.0};
  Vec2 at{0.0, -2.9};
  const std::optional<Vec2> pair = pocket_exit(at, goal, u);
  ASSERT_TRUE(pair.has_value());
  bool inside_a_disc = false;
  for (const SilentDisc& d : u) inside_a_disc = inside_a_disc || abs(*pair - d.w) < d.clearance_m;
  EXPECT_TRUE(inside_a_disc);  // why the pair rule alone failed here
  PocketGrid grid;
  std::optional<Vec2> leg = pocket_exit(at, goal, u, &grid);
  ASSERT_TRUE(leg.has_value());
  // Follow the legs as LocalPolicy does (R arrives at each): every leg is a clear straight
  // segment ending clear of every disc, and within a few legs the straight way to the goal is
  // clear (way_round: nullopt), after a way no longer than round an arm.
  double length = 0.0;
  int legs = 0;
  while (leg && legs < 10) {
    for (const SilentDisc& d : u) {
      EXPECT_GE(abs(*leg - d.w), d.clearance_m) << legs;
      EXPECT_GE(segment_distance(at, *leg, d.w), d.clearance_m - 0.05 - 1e-12) << legs;
    }
    length += abs(*leg - at);
    at = *leg;
    ++legs;
    leg = way_round(at, goal, u, grid);
  }
  EXPECT_LE(legs, 4);
  for (const SilentDisc& d : u) EXPECT_GE(segment_distance(at, goal, d.w), d.clearance_m);
  EXPECT_LT(length + abs(goal - at), 7.0);  // out of the U and round an arm: about 5.5 m
  // A clear straight way needs no way round; the two-disc pocket keeps its pair exit.
  EXPECT_FALSE(way_round({3.0, -3.0}, {3.0, 0.0}, u, grid).has_value());
  const std::vector<SilentDisc> two = {disc({0.0, 0.0}), disc({1.0, 0.0})};
  const std::optional<Vec2> a = pocket_exit({0.5, -0.45}, {0.2, 3.0}, two);
  const std::optional<Vec2> b = pocket_exit({0.5, -0.45}, {0.2, 3.0}, two, &grid);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->x, b->x);
  EXPECT_EQ(a->y, b->y);
}

TEST(LocalStoppedRobots, AFarDesiredPlaceBehindADiscIsGivenUp) {
  // R beside the formation, right of (5, 3) and 3.4 d from its p_des (2, 2), against a
  // stopped robot (0.6 m away) on the straight way there: R takes p_clos instead of pressing.
  const SelfView me = self_at({5.0, 3.6}, kG4);
  RobotVars self = robot(0, {2, 2});
  self.last_row = 5;
  Workspace ws;
  const std::vector<SilentDisc> in_way = {disc_at({4.64, 3.39})};
  EXPECT_EQ(update_goal(self, me, {}, kG4, kP, 1.0, ws, in_way), Decision::Closest);
  EXPECT_EQ(self.desired, (Place{5, 3}));
  // A disc off the way, a disc on the way but not against R (ORCA passes it), or within V_s
  // of p_des: p_des is kept.
  for (const Vec2 f : {Vec2{4.0, 1.0}, Vec2{3.5, 2.8}}) {
    RobotVars keep = robot(0, {2, 2});
    keep.last_row = 5;
    EXPECT_EQ(update_goal(keep, me, {}, kG4, kP, 1.0, ws, std::vector<SilentDisc>{disc_at(f)}),
              Decision::Keep);
  }
  const SelfView near = self_at({2.9, 2.0}, kG4);
  RobotVars close = robot(0, {2, 2});
  close.last_row = 3;
  EXPECT_NE(
      update_goal(close, near, {}, kG4, kP, 1.0, ws, std::vector<SilentDisc>{disc_at({2.45, 2.0})}),
      Decision::Closest);
}

}  // namespace

TEST(LocalShapes, ReachedMeasuresTheWorldDistanceThroughTheMapping) {
  // A 60-degree wedge: row neighbours are d / sin 30 = 2 d apart in the world, so a robot a
  // quarter row (0.5 d = 0.7 m) beyond its p_des along b1 is 0.25 away in formation units
  // (0.35 m times d, the column's closed form) but 0.7 m away in the world.
  FormationDef def;
  def.columns = 3;
  def.shape = FormationShape::Wedge;
  def.wedge_angle_deg = 60.0;
  def.rows = 5;
  const FormationSpace fs(def);
  Geometry g{3, 1.4};
  g.space = &fs;
  LocalParams p;
  p.reached_m = 0.5;  // between the two distances
  RobotVars v;
  v.has_desired = true;
  v.desired = {2, 1};
  SelfView me;
  me.w = fs.to_world(2.25, 1.0);
  me.f = fs.to_formation(me.w);
  me.clos = fs.closest_place(me.w);
  EXPECT_NEAR(me.f.x, 2.25, 1e-12);
  EXPECT_NEAR(abs(me.w - fs.to_world(v.desired)), 0.7, 1e-12);
  EXPECT_FALSE(reached(v, me, g, p));  // world: 0.7 m >= 0.5 m
  g.space = nullptr;                   // the column's closed form d |f - p| = 0.35 m
  EXPECT_TRUE(reached(v, me, g, p));
  me.w = fs.to_world(2.1, 1.0);  // 0.28 m in the world
  me.f = fs.to_formation(me.w);
  g.space = &fs;
  EXPECT_TRUE(reached(v, me, g, p));
}
