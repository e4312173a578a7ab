// Run events (run_event.hpp): a caller's own event, constructed here, acts at its time through
// RunEventActions, holds the end of the run until then, reports its outputs into the result,
// and an event "at convergence" fires at the convergence the same run without it reports.
// The built-in events' typed readers (moving_formation_outputs(), fault_outputs(),
// reorganise_outputs()) return what the event wrote under its documented keys.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "swarmform/core/faults.hpp"
#include "swarmform/core/moving_formation.hpp"
#include "swarmform/core/reorganise.hpp"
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

namespace {

// The value a run's events wrote under `key`, found by a scan of the raw (key, value) list
// (not RunEventOutputs::value()); NaN when absent. Keys are the ones the headers document.
double written(const RunEventOutputs& e, std::string_view key) {
  for (const auto& [k, v] : e.values)
    if (k == key) return v;
  return std::nan("");
}
// Number of values under "PREFIX.".
int count_prefix(const RunEventOutputs& e, std::string_view prefix) {
  int n = 0;
  for (const auto& kv : e.values) n += kv.first.rfind(prefix, 0) == 0 ? 1 : 0;
  return n;
}
// Same bits (NaN included).
bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Six robots on their places (FixedGoalPolicy) under `p`, run to the end.
struct SixOnPlaces {
  FormationSpace fs{three_columns()};
  FixedGoalPolicy policy{first_places(fs)};
  Simulation sim;
  SimulationResult res;
  SixOnPlaces(const SimulationParams& p, std::uint64_t seed)
      : sim(fs, p, on_places(fs), policy, seed), res(sim.run()) {}
};

}  // namespace

TEST(RunEventOutputs, MovingFormationReaderReturnsWhatTheEventWrote) {
  SimulationParams p;
  p.time_limit_s = 60.0;
  p.motion.waypoints = {{3.0, 0.0}};
  p.motion.speeds_mps = {0.3};
  p.motion.start_s = 1.0;
  const SixOnPlaces run(p, 3);
  const FormationSpace& fs = run.fs;
  const SimulationResult& res = run.res;
  const MovingFormationOutputs o = moving_formation_outputs(res.events);
  ASSERT_TRUE(o.reported);
  // Every value the event wrote (moving_formation.hpp's list of keys), read back bit for bit.
  EXPECT_EQ(count_prefix(res.events, "motion."), 9);
  const MovingFormationSummary& m = o.summary;
  EXPECT_TRUE(same_bits(o.first_convergence_s, written(res.events, "motion.first_convergence_s")));
  EXPECT_TRUE(same_bits(m.start_s, written(res.events, "motion.start_s")));
  EXPECT_TRUE(same_bits(m.end_s, written(res.events, "motion.end_s")));
  EXPECT_TRUE(same_bits(m.settle_s, written(res.events, "motion.settle_s")));
  EXPECT_TRUE(same_bits(m.worst_settle_s, written(res.events, "motion.worst_settle_s")));
  EXPECT_TRUE(same_bits(m.settled_mean_m, written(res.events, "motion.settled_mean_m")));
  EXPECT_TRUE(same_bits(m.settled_max_m, written(res.events, "motion.settled_max_m")));
  EXPECT_TRUE(same_bits(m.moving_max_m, written(res.events, "motion.moving_max_m")));
  EXPECT_EQ(m.lost, written(res.events, "motion.lost") != 0.0);
  // The values are this run's: timed at 1 s (no convergence started it), 10 s along 3 m at
  // 0.3 m/s, and the summary is the one its own error series gives.
  EXPECT_TRUE(std::isnan(o.first_convergence_s));
  EXPECT_NEAR(m.start_s, 1.0, 1e-9);
  EXPECT_NEAR(m.end_s, 11.0, 1e-9);
  const MovingFormationSummary again = summarise_motion(
      formation_error_series(res.events), m.start_s, m.end_s,
      motion_change_times(fs.def(), p.motion), p.motion.settle_threshold_m, fs.spacing());
  EXPECT_TRUE(same_bits(m.settle_s, again.settle_s));
  EXPECT_TRUE(same_bits(m.worst_settle_s, again.worst_settle_s));
  EXPECT_TRUE(same_bits(m.settled_mean_m, again.settled_mean_m));
  EXPECT_TRUE(same_bits(m.settled_max_m, again.settled_max_m));
  EXPECT_TRUE(same_bits(m.moving_max_m, again.moving_max_m));
  EXPECT_EQ(m.lost, again.lost);
  EXPECT_TRUE(std::isfinite(m.settle_s));
  EXPECT_FALSE(m.lost);
  // moving_formation_summary() is the same summary.
  EXPECT_TRUE(same_bits(moving_formation_summary(res.events).settle_s, m.settle_s));
}

TEST(RunEventOutputs, FaultReaderReturnsWhatTheEventWrote) {
  SimulationParams p;
  p.time_limit_s = 10.0;
  p.faults.remove_fraction = 0.34;  // k = floor(0.34 x 6 + 1/2) = 2 robots, removed at 1 s
  p.faults.remove_at_s = 1.0;
  const SixOnPlaces run(p, 5);
  const SimulationResult& res = run.res;
  const FaultOutputs o = fault_outputs(res.events);
  ASSERT_TRUE(o.reported);
  EXPECT_EQ(count_prefix(res.events, "faults."), 4);
  EXPECT_TRUE(same_bits(o.time_s, written(res.events, "faults.time_s")));
  EXPECT_TRUE(same_bits(o.first_convergence_s, written(res.events, "faults.first_convergence_s")));
  EXPECT_EQ(o.robots_taking_part, written(res.events, "faults.robots_taking_part"));
  EXPECT_EQ(o.reachable, written(res.events, "faults.reachable") != 0.0);
  // This run's values: removed at 1 s, not at a convergence, 6 - 2 robots left.
  EXPECT_NEAR(o.time_s, 1.0, 1e-9);
  EXPECT_TRUE(std::isnan(o.first_convergence_s));
  int taking_part = 0;
  for (int r = 0; r < 6; ++r) taking_part += run.sim.takes_part(r) ? 1 : 0;
  EXPECT_EQ(taking_part, 4);
  EXPECT_EQ(o.robots_taking_part, taking_part);
  EXPECT_TRUE(o.reachable);  // nothing stopped, nothing blocks a place
}

TEST(RunEventOutputs, ReorganiseReaderReturnsWhatTheEventWrote) {
  SimulationParams p;
  p.time_limit_s = 60.0;
  p.reorganise.at_s = 1.0;
  p.reorganise.columns = 2;
  const SixOnPlaces run(p, 5);
  const SimulationResult& res = run.res;
  const ReorganiseOutputs o = reorganise_outputs(res.events);
  ASSERT_TRUE(o.reported);
  EXPECT_EQ(count_prefix(res.events, "reorganise."), 2);
  EXPECT_TRUE(same_bits(o.time_s, written(res.events, "reorganise.time_s")));
  EXPECT_TRUE(
      same_bits(o.first_convergence_s, written(res.events, "reorganise.first_convergence_s")));
  EXPECT_NEAR(o.time_s, 1.0, 1e-9);
  EXPECT_TRUE(std::isnan(o.first_convergence_s));
  EXPECT_EQ(run.sim.formation().columns(), 2);
}

TEST(RunEventOutputs, ReadersGiveTheDefaultsOfARunWithoutTheEvent) {
  // A run with no event: nothing reported, the readers give an event-free run's values.
  const SixOnPlaces run(SimulationParams{}, 1);
  const SimulationResult& res = run.res;
  ASSERT_TRUE(res.events.values.empty());
  const MovingFormationOutputs m = moving_formation_outputs(res.events);
  EXPECT_FALSE(m.reported);
  EXPECT_TRUE(std::isnan(m.first_convergence_s));
  EXPECT_TRUE(std::isnan(m.summary.start_s));
  EXPECT_TRUE(std::isnan(m.summary.end_s));
  EXPECT_TRUE(m.summary.lost);
  const FaultOutputs f = fault_outputs(res.events);
  EXPECT_FALSE(f.reported);
  EXPECT_TRUE(f.reachable);
  EXPECT_TRUE(std::isnan(f.time_s));
  EXPECT_EQ(f.robots_taking_part, -1);
  const ReorganiseOutputs g = reorganise_outputs(res.events);
  EXPECT_FALSE(g.reported);
  EXPECT_TRUE(std::isnan(g.time_s));
  // A fault event's "not reachable" (0) reads as false; a moving formation that settled
  // ("lost" 0) as not lost.
  RunEventOutputs hand;
  hand.add("faults.time_s", 2.5);
  hand.add("faults.first_convergence_s", std::nan(""));
  hand.add("faults.robots_taking_part", 7);
  hand.add("faults.reachable", 0.0);
  hand.add("motion.lost", 0.0);
  const FaultOutputs h = fault_outputs(hand);
  EXPECT_TRUE(h.reported);
  EXPECT_FALSE(h.reachable);
  EXPECT_EQ(h.time_s, 2.5);
  EXPECT_EQ(h.robots_taking_part, 7);
  EXPECT_FALSE(moving_formation_summary(hand).lost);
}
