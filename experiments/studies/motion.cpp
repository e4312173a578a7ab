// Study `motion`: a moving formation's error and settling time (experiments/README.md "Moving
// formation"; core/moving_formation.hpp).
//
// The runs of the built-in `moving-formation` (--runs R: runs 0..R-1, default its 20) under
// the local method and the optimal baseline. Per policy: how many runs started moving
// (converged first), settled (mean error below the threshold from some time to the motion's
// end) and lost the formation (never settled, or a robot farther than d/2 from its place
// after settling); the settling time after the start and the worst one over the changes; the
// mean and largest formation error after settling; the largest error while moving; and the
// re-convergence time at rest after the motion's end. Everything is in the records already
// (RunRecord::change), so the study needs no probe.
#include <algorithm>
#include <cmath>

#include "swarmform/experiments/study.hpp"

namespace swarmform::experiments {
namespace {

using reports::RunRecord;
using study_util::fixed;
using study_util::percentile;

double largest(const std::vector<double>& v) {
  return v.empty() ? reports::kUndefined : *std::max_element(v.begin(), v.end());
}

using reports::Align;

StudyTable table(const StudyPlan& plan, std::span<const RunRecord> records) {
  const Scenario& sc = plan.bases.front();
  const MovingFormationParams& mp = sc.simulation.motion;
  const Scenario* local = plan.scenario(0, StudyPolicy::Local);
  StudyTable t;
  t.caption = "Moving formation `" + sc.name +
              "`: " + std::to_string(local ? local->run_subset.size() : 0) + " runs, threshold " +
              fixed(mp.settle_threshold_m, 2) + " m, rotation " + fixed(mp.rotation_dps, 1) +
              " deg/s" +
              (mp.speeds_mps.empty() ? std::string()
                                     : ", first speed " + fixed(mp.speeds_mps.front(), 2) + " m/s");
  t.columns = {{"policy", Align::Left},
               {"runs", Align::Left},
               "moved",
               "settled",
               "lost",
               "settle median",
               "max [s]",
               "worst settle over changes, max [s]",
               "mean error after settling, mean",
               "max [m]",
               "largest error after settling [m]",
               "largest error moving [m]",
               "re-convergence at rest, median [s]"};
  long simulations = 0;
  for (const StudyPolicy p : {StudyPolicy::Local, StudyPolicy::Optimal}) {
    long n = 0, moved = 0, settled = 0, lost = 0;
    std::vector<double> settle, worst, mean_err, max_err, moving_max, reconv;
    for (const RunRecord* r : plan.records(records, 0, p)) {
      ++n;
      ++simulations;
      if (!r->change || !std::isfinite(r->change->time_s)) {
        t.notes.push_back("  run " + std::to_string(r->run) + " (" + r->policy +
                          ", n = " + std::to_string(r->n) + "): never started moving, " + r->label);
        continue;
      }
      const reports::FormationChange& c = *r->change;
      ++moved;
      lost += c.lost ? 1 : 0;
      if (c.lost)
        t.notes.push_back("  run " + std::to_string(r->run) + " (" + r->policy +
                          ", n = " + std::to_string(r->n) + "): lost its formation, " + r->label);
      moving_max.push_back(c.moving_max_m);
      if (std::isfinite(c.settle_s)) {
        ++settled;
        settle.push_back(c.settle_s);
        mean_err.push_back(c.settled_mean_m);
        max_err.push_back(c.settled_max_m);
      }
      if (std::isfinite(c.worst_settle_s)) worst.push_back(c.worst_settle_s);
      if (std::isfinite(c.reconvergence_s)) reconv.push_back(c.reconvergence_s);
    }
    double mean_of_means = reports::kUndefined;
    if (!mean_err.empty()) {
      mean_of_means = 0.0;  // summed in run order, as a divided sum (the old verb's rounding)
      for (const double v : mean_err) mean_of_means += v / static_cast<double>(mean_err.size());
    }
    t.rows.push_back({to_string(p), std::to_string(n), std::to_string(moved),
                      std::to_string(settled), std::to_string(lost),
                      fixed(percentile(settle, 0.5), 2), fixed(largest(settle), 2),
                      fixed(largest(worst), 2), fixed(mean_of_means, 3),
                      fixed(largest(mean_err), 3), fixed(largest(max_err), 3),
                      fixed(largest(moving_max), 3), fixed(percentile(reconv, 0.5), 2)});
  }
  t.notes.insert(t.notes.begin(), std::to_string(simulations) + " simulations");
  return t;
}

}  // namespace

const Study& study_motion() {
  static const Study s = [] {
    Study st;
    st.name = "motion";
    st.what = "a moving formation's error and settling time, local vs optimal (moving-formation)";
    st.base = "moving-formation";
    st.policies = {StudyPolicy::Local, StudyPolicy::Optimal};
    st.run_choice = RunChoice::First;
    st.table = table;
    return st;
  }();
  return s;
}

}  // namespace swarmform::experiments
