// Reorganisation as a run event (reorganise.hpp design note; run_event.hpp): the formation is
// replaced once, at a time or at the first convergence.
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "swarmform/core/reorganise.hpp"
#include "swarmform/core/run_event.hpp"
#include "swarmform/core/simulation.hpp"

namespace swarmform {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The event's keys ("reorganise.*"), in the order report() writes them; the one place that
// spells them (reorganise_outputs() and reorganise_poses() read them back).
constexpr std::string_view kTime = "reorganise.time_s";
constexpr std::string_view kFirstConvergence = "reorganise.first_convergence_s";
constexpr std::string_view kAtX = "reorganise.at_x";
constexpr std::string_view kAtY = "reorganise.at_y";
constexpr std::string_view kAtHeading = "reorganise.at_heading";

class ReorganiseEvent final : public RunEvent {
 public:
  explicit ReorganiseEvent(const ReorganiseParams& g) : g_(g) {}
  std::string_view name() const override { return "reorganise"; }

  void attach(RunEventActions& sim) override {
    // The formation after the change must be valid too: a bad change fails before the run,
    // not in the middle of it.
    (void)FormationSpace(
        reorganised_formation(sim.formation().def(), g_, static_cast<long>(sim.state().size())));
  }

  void before_step(RunEventActions& sim) override {
    if (!done_ && !g_.at_convergence && g_.at_s <= sim.time() + 1e-9 * sim.dt()) apply(sim);
  }
  // As a moving formation: no end before the change; at the first convergence when so
  // configured.
  bool holds_end() const override { return !done_ && !g_.at_convergence; }
  bool waits_for_convergence() const override { return !done_ && g_.at_convergence; }
  void at_convergence(RunEventActions& sim, double t_c) override {
    first_convergence_ = t_c;
    apply(sim);
  }

  void report(const Simulation& /*sim*/, RunEventOutputs& out) const override {
    out.add(std::string(kTime), time_);
    out.add(std::string(kFirstConvergence), first_convergence_);
    out.add_series(std::string(kAtX), at_x_);
    out.add_series(std::string(kAtY), at_y_);
    out.add_series(std::string(kAtHeading), at_heading_);
  }

 private:
  void apply(RunEventActions& sim) {
    const SwarmState& st = sim.state();
    done_ = true;
    time_ = sim.time();
    at_x_ = st.x;
    at_y_ = st.y;
    at_heading_ = st.heading;
    sim.replace_formation(
        reorganised_formation(sim.formation().def(), g_, static_cast<long>(st.size())));
  }

  ReorganiseParams g_;
  bool done_ = false;  // the change has happened
  double time_ = kNaN;
  double first_convergence_ = kNaN;
  std::vector<double> at_x_, at_y_, at_heading_;  // the poses at the change
};

}  // namespace

std::unique_ptr<RunEvent> make_reorganise_event(const ReorganiseParams& g) {
  return std::make_unique<ReorganiseEvent>(g);
}

InitialConfiguration reorganise_poses(const RunEventOutputs& events) {
  InitialConfiguration c;
  const auto x = events.series_of(kAtX);
  const auto y = events.series_of(kAtY);
  const auto h = events.series_of(kAtHeading);
  for (std::size_t r = 0; r < x.size() && r < y.size(); ++r) c.positions.push_back({x[r], y[r]});
  c.headings.assign(h.begin(), h.end());
  return c;
}

ReorganiseOutputs reorganise_outputs(const RunEventOutputs& events) {
  ReorganiseOutputs o;
  o.reported = events.has(kTime);  // every report() writes every key
  o.time_s = events.value(kTime);
  o.first_convergence_s = events.value(kFirstConvergence);
  return o;
}

}  // namespace swarmform
