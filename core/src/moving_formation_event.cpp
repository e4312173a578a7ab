// A moving formation as a run event (moving_formation.hpp design note; run_event.hpp): from
// its start (a time or the first convergence) the formation follows the schedule, moved at the
// start of every step, and the formation error is sampled every sensing period from t = 0.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "swarmform/core/moving_formation.hpp"
#include "swarmform/core/run_event.hpp"
#include "swarmform/core/simulation.hpp"

namespace swarmform {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The event's value keys ("motion.*"), in the order report() writes them; the one place that
// spells them (moving_formation_outputs() reads them back).
constexpr std::string_view kFirstConvergence = "motion.first_convergence_s";
constexpr std::string_view kLost = "motion.lost";
// The series keys (formation_error_series() reads them back).
constexpr std::string_view kErrorTime = "motion.error_time_s";
constexpr std::string_view kErrorMean = "motion.error_mean_m";
constexpr std::string_view kErrorMax = "motion.error_max_m";
struct SummaryField {
  std::string_view key;
  double MovingFormationSummary::*member;
};
constexpr SummaryField kSummaryFields[] = {
    {"motion.start_s", &MovingFormationSummary::start_s},
    {"motion.end_s", &MovingFormationSummary::end_s},
    {"motion.settle_s", &MovingFormationSummary::settle_s},
    {"motion.worst_settle_s", &MovingFormationSummary::worst_settle_s},
    {"motion.settled_mean_m", &MovingFormationSummary::settled_mean_m},
    {"motion.settled_max_m", &MovingFormationSummary::settled_max_m},
    {"motion.moving_max_m", &MovingFormationSummary::moving_max_m},
};

class MovingFormationEvent final : public RunEvent {
 public:
  explicit MovingFormationEvent(const MovingFormationParams& m) : m_(m) {}
  std::string_view name() const override { return "motion"; }

  void start(RunEventActions& sim) override {
    error_every_ = std::max(1L, std::lround(sim.params().sensing_period_s / sim.dt()));
    const auto max_steps =
        static_cast<long>(std::ceil(sim.params().time_limit_s / sim.dt() - 1e-9));
    errors_.reserve(static_cast<std::size_t>(max_steps / error_every_ + 2));
    sample(sim);
  }

  void before_step(RunEventActions& sim) override {
    if (done_) return;
    if (!started_) {
      if (m_.start_at_convergence || m_.start_s > sim.time() + 1e-9 * sim.dt()) return;
      begin(sim);
    }
    const double tau = sim.time() - start_;
    const FormationPose pose = formation_pose_at(base_, m_, tau);
    moving_.origin = pose.origin;
    moving_.column_dir = pose.column_dir;
    sim.move_formation(moving_);  // as FormationSpace(formation_at(...)), without allocating
    if (tau >= length_ - 1e-9 * sim.dt()) {
      // At rest from here on: the detector judges the robots again, from this step.
      done_ = true;
      sim.restart_convergence();
    }
  }

  void after_step(RunEventActions& sim) override {
    if (sim.steps() % error_every_ == 0) sample(sim);
  }

  // The run cannot end before the motion has run (a pending or running motion, as a pending
  // timed fault); waiting for the first convergence, the detector runs to find it.
  bool holds_end() const override { return started_ ? !done_ : !m_.start_at_convergence; }
  bool waits_for_convergence() const override { return !started_ && m_.start_at_convergence; }
  void at_convergence(RunEventActions& sim, double t_c) override {
    first_convergence_ = t_c;
    begin(sim);  // the run goes on; the detector starts again after the motion
  }

  void report(const Simulation& sim, RunEventOutputs& out) const override {
    MovingFormationSummary s;
    if (started_)
      s = summarise_motion(errors_, start_, start_ + length_, motion_change_times(base_, m_),
                           m_.settle_threshold_m, sim.formation().spacing());
    out.add(std::string(kFirstConvergence), first_convergence_);
    for (const SummaryField& f : kSummaryFields) out.add(std::string(f.key), s.*f.member);
    out.add(std::string(kLost), s.lost ? 1.0 : 0.0);
    std::vector<double> t, mean, max;
    for (const FormationErrorSample& e : errors_) {
      t.push_back(e.time_s);
      mean.push_back(e.mean_m);
      max.push_back(e.max_m);
    }
    out.add_series(std::string(kErrorTime), std::move(t));
    out.add_series(std::string(kErrorMean), std::move(mean));
    out.add_series(std::string(kErrorMax), std::move(max));
  }

 private:
  void begin(RunEventActions& sim) {
    started_ = true;
    start_ = sim.time();
    base_ = sim.formation().def();
    moving_ = base_;
    length_ = m_.duration(base_.origin);
  }

  void sample(const RunEventActions& sim) {
    if (errors_.size() == errors_.capacity()) return;  // bounded: the time limit's samples
    const SwarmState& st = sim.state();
    const std::size_t n = st.size();
    double sum = 0.0, mx = 0.0;
    for (std::size_t r = 0; r < n; ++r) {
      const double dx = st.x[r] - st.goal_x[r], dy = st.y[r] - st.goal_y[r];
      const double e = std::sqrt(dx * dx + dy * dy);
      sum += e;
      mx = std::max(mx, e);
    }
    errors_.push_back({sim.time(), n > 0 ? sum / static_cast<double>(n) : 0.0, mx});
  }

  MovingFormationParams m_;
  bool started_ = false;                      // the schedule runs (or has run)
  bool done_ = false;                         // the schedule has reached its end
  double start_ = kNaN;                       // [s]
  double length_ = 0.0;                       // duration of the motion [s]
  FormationDef base_;                         // the formation when the motion started
  FormationDef moving_;                       // base_ at the current pose (reused)
  long error_every_ = 1;                      // steps between formation-error samples
  std::vector<FormationErrorSample> errors_;  // reserved once: never grows in the loop
  double first_convergence_ = kNaN;           // the convergence that started it [s]
};

}  // namespace

std::unique_ptr<RunEvent> make_moving_formation_event(const MovingFormationParams& m) {
  return std::make_unique<MovingFormationEvent>(m);
}

std::vector<FormationErrorSample> formation_error_series(const RunEventOutputs& events) {
  const auto t = events.series_of(kErrorTime);
  const auto mean = events.series_of(kErrorMean);
  const auto max = events.series_of(kErrorMax);
  std::vector<FormationErrorSample> out;
  for (std::size_t q = 0; q < t.size() && q < mean.size() && q < max.size(); ++q)
    out.push_back({t[q], mean[q], max[q]});
  return out;
}

MovingFormationOutputs moving_formation_outputs(const RunEventOutputs& events) {
  MovingFormationOutputs o;
  o.reported = events.has(kLost);  // every report() writes every key
  o.first_convergence_s = events.value(kFirstConvergence);
  for (const SummaryField& f : kSummaryFields) o.summary.*f.member = events.value(f.key);
  o.summary.lost = events.value(kLost) != 0.0;  // NaN (no event) reads as lost, the default
  return o;
}

MovingFormationSummary moving_formation_summary(const RunEventOutputs& events) {
  return moving_formation_outputs(events).summary;
}

}  // namespace swarmform
