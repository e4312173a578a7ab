// The robot faults as a run event (faults.hpp design note; run_event.hpp): robots removed,
// stopped or joining late, at a time or (removal) at the first convergence.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <string_view>
#include <vector>

#include "simulation_internal.hpp"
#include "swarmform/core/det_math.hpp"
#include "swarmform/core/faults.hpp"
#include "swarmform/core/rng.hpp"
#include "swarmform/core/seed_streams.hpp"

namespace swarmform {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The event's value keys ("faults.*"), in the order report() writes them; the one place that
// spells them (fault_outputs() reads them back).
constexpr std::string_view kTime = "faults.time_s";
constexpr std::string_view kFirstConvergence = "faults.first_convergence_s";
constexpr std::string_view kTakingPart = "faults.robots_taking_part";
constexpr std::string_view kReachable = "faults.reachable";

class FaultEvent final : public RunEvent {
 public:
  explicit FaultEvent(const FaultParams& f) : f_(f) {}
  std::string_view name() const override { return "faults"; }

  void attach(RunEventActions& sim) override {
    const std::size_t n = sim.state().size();
    const FaultCounts counts = fault_counts(f_, static_cast<int>(n));
    // A seeded permutation (Fisher-Yates on our own generator): removed, stopped, joining.
    std::vector<int> order(n);
    for (std::size_t r = 0; r < n; ++r) order[r] = static_cast<int>(r);
    Rng rng(derive_seed(sim.seed(), seed_stream::kFaultDraw, seed_stream::kFaultDrawSub));
    for (std::size_t k = n; k > 1; --k) std::swap(order[k - 1], order[rng.below(k)]);
    const int sizes[3] = {counts.removed, counts.stopped, counts.joining};
    std::size_t next = 0;
    for (int kind = 0; kind < 3; ++kind) {
      for (int k = 0; k < sizes[kind]; ++k) ids_[kind].push_back(order[next++]);
      std::sort(ids_[kind].begin(), ids_[kind].end());
      pending_[kind] = sizes[kind] > 0;
    }
    sim.enable_presence();
    for (const int r : ids_[2]) sim.set_presence(r, Presence::Absent);  // until they join
  }

  void before_step(RunEventActions& sim) override {
    const double due = sim.time() + 1e-9 * sim.dt();
    if (pending_[0] && !f_.remove_at_convergence && f_.remove_at_s <= due) apply(sim, 0);
    if (pending_[1] && f_.stop_at_s <= due) apply(sim, 1);
    if (pending_[2] && f_.join_at_s <= due) apply(sim, 2);
  }

  // With a timed fault still to come the run cannot end (its verdict would be about robots
  // that are about to change), so the detector only runs after the last timed fault.
  bool holds_end() const override {
    return (pending_[0] && !f_.remove_at_convergence) || pending_[1] || pending_[2];
  }
  bool waits_for_convergence() const override { return pending_[0] && f_.remove_at_convergence; }
  void at_convergence(RunEventActions& sim, double t_c) override {
    first_convergence_ = t_c;
    apply(sim, 0);  // remove at convergence; the run goes on with the others
  }

  void report(const Simulation& sim, RunEventOutputs& out) const override {
    int taking_part = 0;
    for (std::size_t r = 0; r < sim.state().size(); ++r)
      taking_part += sim.takes_part(static_cast<int>(r)) ? 1 : 0;
    out.add(std::string(kTime), time_);
    out.add(std::string(kFirstConvergence), first_convergence_);
    out.add(std::string(kTakingPart), taking_part);
    out.add(std::string(kReachable), reachable(sim) ? 1.0 : 0.0);
  }

 private:
  void apply(RunEventActions& sim, int kind) {
    pending_[kind] = false;
    const SwarmState& st = sim.state();
    const double rad = sim.params().robot_radius_m;
    for (const int id : ids_[kind]) {
      const auto r = static_cast<std::size_t>(id);
      if (kind == 2) {
        // Enter at the initial position, or the nearest free point of a spiral around it.
        const double clear = 2.0 * rad + kContactMargin;
        const auto free_at = [&](Vec2 q) {
          for (std::size_t a = 0; a < st.size(); ++a) {
            if (sim.presence(static_cast<int>(a)) == Presence::Absent) continue;
            const double dx = st.x[a] - q.x, dy = st.y[a] - q.y;
            if (dx * dx + dy * dy < clear * clear) return false;
          }
          return true;
        };
        const Vec2 start = st.position(r);
        Vec2 at = start;
        for (int ring = 1; !free_at(at); ++ring) {
          bool found = false;
          const int steps = 6 * ring;
          for (int k = 0; k < steps && !found; ++k) {
            const SinCos a = det_sincos(2.0 * std::numbers::pi * k / steps);
            const Vec2 q{start.x + ring * clear * a.cos, start.y + ring * clear * a.sin};
            if (free_at(q)) {
              at = q;
              found = true;
            }
          }
        }
        sim.place(id, at);
        sim.set_presence(id, Presence::Present);
      } else {
        sim.set_presence(id, kind == 0 ? Presence::Absent : Presence::Stopped);
      }
    }
    time_ = sim.time();
    sim.robots_changed();
  }

  /// False when stopped robots block formation places so that no valid end configuration of
  /// the robots taking part exists (faults.hpp, "faults.reachable").
  bool reachable(const Simulation& sim) const {
    if (ids_[1].empty()) return true;
    const SwarmState& st = sim.state();
    long count = 0;  // robots that end in the formation (pending joiners included)
    for (std::size_t r = 0; r < st.size(); ++r) count += sim.takes_part(static_cast<int>(r));
    if (pending_[2]) count += static_cast<long>(ids_[2].size());
    if (pending_[1]) return true;  // nobody has stopped (yet)
    const FormationSpace& formation = sim.formation();
    const long nc = formation.columns();
    const long rows = (count + nc - 1) / nc;
    const double block = 2.0 * sim.params().robot_radius_m;
    long free_last = 0;
    for (long i = 0; i < rows; ++i)
      for (long j = 0; j < nc; ++j) {
        const Vec2 w = formation.to_world(Place{static_cast<int>(i), static_cast<int>(j)});
        bool blocked = false;
        for (const int s : ids_[1]) {
          const double dx = st.x[static_cast<std::size_t>(s)] - w.x;
          const double dy = st.y[static_cast<std::size_t>(s)] - w.y;
          blocked = blocked || dx * dx + dy * dy < block * block;
        }
        if (i + 1 < rows && blocked) return false;
        if (i + 1 == rows && !blocked) ++free_last;
      }
    return free_last >= count - (rows - 1) * nc;
  }

  FaultParams f_;
  std::vector<int> ids_[3];  // robots of each fault: 0 remove, 1 stop, 2 join (sorted)
  bool pending_[3] = {false, false, false};
  double time_ = kNaN;               // the last fault that changed the robots [s]
  double first_convergence_ = kNaN;  // the convergence that triggered the removal [s]
};

}  // namespace

std::unique_ptr<RunEvent> make_fault_event(const FaultParams& f) {
  return std::make_unique<FaultEvent>(f);
}

FaultOutputs fault_outputs(const RunEventOutputs& events) {
  FaultOutputs o;
  if (!events.has(kReachable)) return o;  // every report() writes every key
  o.reported = true;
  o.time_s = events.value(kTime);
  o.first_convergence_s = events.value(kFirstConvergence);
  o.robots_taking_part = static_cast<int>(events.value(kTakingPart));
  o.reachable = events.value(kReachable) != 0.0;
  return o;
}

}  // namespace swarmform
