// Run events (run_event.hpp): a caller's own event, constructed here, acts at its time through
// RunEventActions, holds the end of the run until then, reports its outputs into the result,
// and an event "at convergence" fires at the convergence the same run without it reports.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string_view>
#include <vector>

#include "swarmform/core/run_event.hpp"
#include "swarmform/core/simulation.hpp"

using namespace swarmform;

namespace {

// At `at_s` (or at the first convergence) the formation moves by `shift` [m].
class ShiftEvent final : public RunEvent {
 public:
  ShiftEvent(double at_s, Vec2 shift, bool at_convergence = false)
      : at_s_(at_s), shift_(shift), at_convergence_(at_convergence) {}
  std::string_view name() const override { return "shift"; }
  void before_step(RunEventActions& sim) override {
    ++before_calls;
    if (!fired_ && !at_convergence_ && at_s_ <= sim.time() + 1e-9 * sim.dt()) fire(sim);
  }
  bool holds_end() const override { return !fired_ && !at_convergence_; }
  bool waits_for_convergence() const override { return !fired_ && at_convergence_; }
  void at_convergence(RunEventActions& sim, double t_c) override {
    convergence_ = t_c;
    fire(sim);
  }
  void report(const Simulation& sim, RunEventOutputs& out) const override {
    out.add("shift.fired_s", fired_s_);
    out.add("shift.fired_step", static_cast<double>(fired_step_));
    out.add("shift.convergence_s", convergence_);
    out.add("shift.origin_x", sim.formation().def().origin.x);
  }
  long before_calls = 0;

 private:
  void fire(RunEventActions& sim) {
    fired_ = true;
    fired_s_ = sim.time();
    fired_step_ = sim.steps();
    FormationDef def = sim.formation().def();
    def.origin = def.origin + shift_;
    sim.move_formation(def);
    sim.restart_convergence();
  }
  double at_s_;
  Vec2 shift_;
  bool at_convergence_;
  bool fired_ = false;
  double fired_s_ = std::nan("");
  long fired_step_ = -1;
  double convergence_ = std::nan("");
};

FormationDef three_columns() {
  FormationDef def;
  def.columns = 3;
  return def;
}

// Six robots standing on the first six places: a run that converges at t = 0 (+ the hold).
InitialConfiguration on_places(const FormationSpace& fs) {
  InitialConfiguration init;
  for (int k = 0; k < 6; ++k) {
    init.positions.push_back(fs.to_world(fs.place_of_index(k)));
    init.headings.push_back(1.5707963267948966);
  }
  return init;
}

std::vector<Place> first_places(const FormationSpace& fs) {
  std::vector<Place> goals;
  for (int k = 0; k < 6; ++k) goals.push_back(fs.place_of_index(k));
  return goals;
}

}  // namespace

TEST(RunEvent, CustomEventFiresAtItsTimeActsAndReports) {
  const FormationSpace fs(three_columns());
  const InitialConfiguration init = on_places(fs);
  SimulationParams p;
  p.time_limit_s = 60.0;
  // Without the event the robots, already on their places, converge at once.
  FixedGoalPolicy plain_policy(first_places(fs));
  Simulation plain(fs, p, init, plain_policy, 7);
  const SimulationResult before = plain.run();
  ASSERT_TRUE(before.outcome.converged());
  EXPECT_LT(before.outcome.convergence_time_s, 0.1);
  EXPECT_TRUE(before.events.values.empty());

  const double at = 3.0;  // after that convergence and its 2 s hold: the event must hold the end
  std::vector<std::unique_ptr<RunEvent>> events;
  auto shift = std::make_unique<ShiftEvent>(at, Vec2{2.0, 0.0});
  ShiftEvent* probe = shift.get();
  events.push_back(std::move(shift));
  FixedGoalPolicy policy(first_places(fs));
  Simulation sim(fs, p, init, policy, 7, std::move(events));
  // The observer runs after every step: the formation must move in the step that starts at
  // the event's time, not one step earlier or later.
  const long due = std::lround(at / sim.dt());  // the first step whose start time is `at`
  long first_moved = -1;
  sim.observe(1, [&](const Simulation& s) {
    if (first_moved < 0 && s.formation().def().origin.x != 0.0)
      first_moved = std::lround(s.time() / s.dt());
  });
  const SimulationResult res = sim.run();
  EXPECT_EQ(first_moved, due + 1);  // observed after step `due`, which the event started
  EXPECT_GT(probe->before_calls, due);
  // Its outputs reach the result, under its own keys, in the order it wrote them.
  ASSERT_EQ(res.events.values.size(), 4u);
  EXPECT_EQ(res.events.values[0].first, "shift.fired_s");
  EXPECT_EQ(res.events.value("shift.fired_step"), static_cast<double>(due));
  EXPECT_NEAR(res.events.value("shift.fired_s"), at, 1e-12);
  EXPECT_EQ(res.events.value("shift.origin_x"), 2.0);
  EXPECT_TRUE(std::isnan(res.events.value("shift.convergence_s")));
  EXPECT_TRUE(std::isnan(res.events.value("no.such_key")));
  // The robots followed their places 2 m to the right and converged again, after the event.
  ASSERT_TRUE(res.outcome.converged());
  EXPECT_GT(res.outcome.convergence_time_s, at);
  for (int r = 0; r < 6; ++r) {
    const Vec2 want = init.positions[static_cast<std::size_t>(r)] + Vec2{2.0, 0.0};
    EXPECT_LT(abs(sim.state().position(static_cast<std::size_t>(r)) - want),
              p.convergence.epsilon_m)
        << r;
  }
}

TEST(RunEvent, AtConvergenceFiresAtTheConvergenceOfTheRunWithoutIt) {
  const FormationSpace fs(three_columns());
  const InitialConfiguration init = on_places(fs);
  SimulationParams p;
  p.time_limit_s = 60.0;
  FixedGoalPolicy plain_policy(first_places(fs));
  Simulation plain(fs, p, init, plain_policy, 11);
  const SimulationResult before = plain.run();
  ASSERT_TRUE(before.outcome.converged());

  std::vector<std::unique_ptr<RunEvent>> events;
  events.push_back(std::make_unique<ShiftEvent>(0.0, Vec2{0.0, 3.0}, true));
  FixedGoalPolicy policy(first_places(fs));
  Simulation sim(fs, p, init, policy, 11, std::move(events));
  const SimulationResult res = sim.run();
  // The same run up to that convergence, so the event sees the same t_c; the run then goes on.
  EXPECT_EQ(res.events.value("shift.convergence_s"), before.outcome.convergence_time_s);
  EXPECT_GE(res.events.value("shift.fired_s"), before.outcome.convergence_time_s);
  ASSERT_TRUE(res.outcome.converged());
  EXPECT_GT(res.outcome.convergence_time_s, res.events.value("shift.fired_s"));
}

TEST(RunEvent, NullEventIsRejected) {
  const FormationSpace fs(three_columns());
  FixedGoalPolicy policy(first_places(fs));
  std::vector<std::unique_ptr<RunEvent>> events;
  events.push_back(nullptr);
  EXPECT_THROW(Simulation(fs, SimulationParams{}, on_places(fs), policy, 1, std::move(events)),
               std::invalid_argument);
}
