// Reorganisation (reorganise.hpp): the formation changes once, at a time or at the first
// convergence; the policy is told, the detector judges the new formation, and the poses at the
// change are kept for the comparison runs.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "swarmform/core/moving_formation.hpp"
#include "swarmform/core/reorganise.hpp"
#include "swarmform/core/simulation.hpp"

using namespace swarmform;

namespace {
// Robot r takes place r in row-major order of the current formation, at t = 0 and again after
// a reorganisation (a stand-in for a policy that re-plans).
class RowMajorPolicy final : public GoalPolicy {
 public:
  int changes = 0;
  double sensing_radius() const override { return 0.0; }
  void initialise(const PolicyContext& ctx, PolicyWriter& out) override { assign(ctx, out); }
  void update(int, const PolicyContext&, PolicyWriter&) override {}
  void formation_changed(const PolicyContext& ctx, PolicyWriter& out) override {
    ++changes;
    assign(ctx, out);
  }

 private:
  static void assign(const PolicyContext& ctx, PolicyWriter& out) {
    const FormationSpace& fs = ctx.formation();
    for (int r = 0; r < out.robots(); ++r) out.set_goal(r, fs.place_of_index(static_cast<long>(r)));
  }
};

// n robots on the first n places of a 3-column formation, facing +y.
InitialConfiguration on_places(const FormationDef& def, int n) {
  const FormationSpace fs(def);
  InitialConfiguration init;
  for (int k = 0; k < n; ++k) {
    init.positions.push_back(fs.to_world(fs.place_of_index(k)));
    init.headings.push_back(1.5707963267948966);
  }
  return init;
}

// A 60 s run whose formation changes at t = 1 s (into what the test sets).
SimulationParams change_at_one_second() {
  SimulationParams p;
  p.time_limit_s = 60.0;
  p.reorganise.at_s = 1.0;
  return p;
}
}  // namespace

TEST(Reorganise, AtATimeTheRobotsFillTheNewFormation) {
  FormationDef def;
  def.columns = 3;
  const InitialConfiguration init = on_places(def, 6);
  SimulationParams p = change_at_one_second();
  p.reorganise.columns = 2;
  p.reorganise.spacing_m = 2.0;
  RowMajorPolicy policy;
  Simulation sim(FormationSpace(def), p, init, policy, 5);
  const SimulationResult res = sim.run();
  EXPECT_EQ(policy.changes, 1);
  EXPECT_NEAR(reorganise_outputs(res.events).time_s, 1.0, sim.dt());
  ASSERT_EQ(reorganise_poses(res.events).positions.size(), 6u);
  // Nobody had a reason to move before the change: the poses then are the start's.
  for (std::size_t r = 0; r < 6; ++r)
    EXPECT_LT(abs(reorganise_poses(res.events).positions[r] - init.positions[r]), 1e-9) << r;
  EXPECT_EQ(sim.formation().columns(), 2);
  EXPECT_EQ(sim.formation().spacing(), 2.0);
  ASSERT_TRUE(res.outcome.converged());
  EXPECT_GT(res.outcome.convergence_time_s, reorganise_outputs(res.events).time_s);
  // Converged = every robot within epsilon of its place in the NEW formation (3 rows of 2).
  const SwarmState& st = sim.state();
  for (std::size_t r = 0; r < st.size(); ++r) {
    const Vec2 w = sim.formation().to_world(sim.formation().place_of_index(static_cast<long>(r)));
    EXPECT_LE(abs(st.position(r) - w), p.convergence.epsilon_m + 1e-12) << r;
  }
}

TEST(Reorganise, AtConvergenceWaitsForTheFirstOne) {
  FormationDef def;
  def.columns = 3;
  SimulationParams p;
  p.time_limit_s = 60.0;
  p.reorganise.at_convergence = true;
  p.reorganise.columns = 6;
  RowMajorPolicy policy;
  Simulation sim(FormationSpace(def), p, on_places(def, 6), policy, 5);
  const SimulationResult res = sim.run();
  // On their places from the start: converged at ~0, the hold of 2 s ends it, then the change.
  EXPECT_NEAR(reorganise_outputs(res.events).first_convergence_s, 0.0, 0.02);
  EXPECT_NEAR(reorganise_outputs(res.events).time_s, p.convergence.hold_s, 0.02);
  ASSERT_TRUE(res.outcome.converged());
  EXPECT_GT(res.outcome.convergence_time_s, reorganise_outputs(res.events).time_s);
  EXPECT_EQ(sim.formation().columns(), 6);
}

TEST(Reorganise, DefaultPolicyKeepsThePlacesAndMovesTheirPositions) {
  FormationDef def;
  def.columns = 3;
  SimulationParams p;
  p.time_limit_s = 5.0;
  p.reorganise.at_s = 0.5;
  p.reorganise.spacing_m = 2.0;
  std::vector<Place> goals{{0, 0}, {0, 1}, {0, 2}};
  FixedGoalPolicy policy(goals);
  Simulation sim(FormationSpace(def), p, on_places(def, 3), policy, 5);
  for (int s = 0; s < 120; ++s) sim.step();
  const SwarmState& st = sim.state();
  for (std::size_t r = 0; r < 3; ++r) {
    EXPECT_EQ(st.goal(r), goals[r]);
    const Vec2 w = sim.formation().to_world(goals[r]);
    EXPECT_EQ(st.goal_x[r], w.x);
    EXPECT_EQ(st.goal_y[r], w.y);
  }
  // d = 2.0 about the same o: the outer columns moved out by 0.6 m.
  EXPECT_NEAR(st.goal_x[0], -2.0, 1e-12);
  EXPECT_NEAR(st.goal_x[2], 2.0, 1e-12);
}

TEST(Reorganise, ValidatorRejectsBadValuesAndCombinations) {
  SimulationParams p;
  p.reorganise.columns = -1;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p.reorganise.columns = 4;
  EXPECT_NO_THROW(p.validate());
  p.reorganise.spacing_m = -1.0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p.reorganise.spacing_m = 0.0;
  p.motion.rotation_dps = 1.0;
  p.motion.duration_s = 1.0;
  EXPECT_THROW(p.validate(), std::invalid_argument);  // one formation change at a time
}

TEST(Reorganise, AShapeChangeCountsAndBuildsTheNewShape) {
  ReorganiseParams g;
  EXPECT_FALSE(g.any());
  g.shape = FormationShape::Wedge;
  EXPECT_TRUE(g.any());
  g.shape.reset();
  g.path = {{2.0, 0.0}, {2.0, 10.0}};
  EXPECT_TRUE(g.any());  // a parameter alone counts too
  // A column moved onto a straight path 2 m to the right: o = P_0, b1 along the first segment,
  // so every place is the column's place moved by (2, 0).
  FormationDef before;
  before.columns = 3;
  g.shape = FormationShape::Path;
  const FormationDef after = reorganised_formation(before, g, 6);
  EXPECT_EQ(after.shape, FormationShape::Path);
  EXPECT_EQ(after.rows, 4);  // ceil(6 / 3) + 2
  const FormationSpace old_space(before), new_space(after);
  for (long k = 0; k < 6; ++k) {
    const Vec2 moved = old_space.to_world(old_space.place_of_index(k)) + Vec2{2.0, 0.0};
    EXPECT_LT(abs(new_space.to_world(new_space.place_of_index(k)) - moved), 1e-9) << k;
  }
  // A parameter of another shape is refused, naming it.
  ReorganiseParams bad;
  bad.arc_radius_m = 15.0;  // the shape stays the column
  try {
    (void)reorganised_formation(before, bad, 6);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("reorganise.arc_radius_m"), std::string::npos) << e.what();
  }
}

TEST(Reorganise, AtATimeTheRobotsFillTheNewShape) {
  // A column of 3 becomes a wedge of 120 deg: the outer columns fall back by d cos 60 deg.
  FormationDef def;
  def.columns = 3;
  const InitialConfiguration init = on_places(def, 6);
  SimulationParams p = change_at_one_second();
  p.reorganise.shape = FormationShape::Wedge;
  p.reorganise.wedge_angle_deg = 120.0;
  RowMajorPolicy policy;
  Simulation sim(FormationSpace(def), p, init, policy, 5);
  const SimulationResult res = sim.run();
  EXPECT_EQ(policy.changes, 1);
  EXPECT_EQ(sim.formation().shape(), FormationShape::Wedge);
  ASSERT_TRUE(res.outcome.converged());
  EXPECT_GT(res.outcome.convergence_time_s, reorganise_outputs(res.events).time_s);
  // Independent: the wedge's places, from a definition built here.
  FormationDef wedge = def;
  wedge.shape = FormationShape::Wedge;
  wedge.wedge_angle_deg = 120.0;
  wedge.rows = 4;
  const FormationSpace fs(wedge);
  const SwarmState& st = sim.state();
  for (std::size_t r = 0; r < st.size(); ++r) {
    const Vec2 w = fs.to_world(fs.place_of_index(static_cast<long>(r)));
    EXPECT_LE(abs(st.position(r) - w), p.convergence.epsilon_m + 1e-12) << r;
  }
  // The outer robots have left their column places (the check above can fail).
  EXPECT_GT(abs(st.position(0) - init.positions[0]), 0.5);
}

TEST(Reorganise, ABadShapeChangeFailsBeforeTheRun) {
  FormationDef def;
  def.columns = 3;
  SimulationParams p;
  p.reorganise.at_s = 1.0;
  p.reorganise.shape = FormationShape::Arc;
  p.reorganise.arc_radius_m = 1.0;  // below n_c d / 2 = 2.1 m
  RowMajorPolicy policy;
  EXPECT_THROW(Simulation(FormationSpace(def), p, on_places(def, 6), policy, 5),
               std::invalid_argument);
  p.reorganise.arc_radius_m = -1.0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p.reorganise.arc_radius_m = 0.0;
  p.reorganise.wedge_angle_deg = 200.0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p.reorganise.wedge_angle_deg = 0.0;
  p.reorganise.path = {{0.0, 0.0}};
  EXPECT_THROW(p.validate(), std::invalid_argument);
}
