// Study `faults`: success and re-convergence time per injected fault and intensity
// (experiments/README.md "Fault injection"; core/faults.hpp).
//
// Every variant runs the same runs of random-nc4 (--runs R, default 120, spread over its
// strata: 4 to 80 robots) with one [faults] setting and a 300 s time limit, under the local
// method and, for the faults that change the robots, the optimal baseline (which re-solves at
// the fault). A run counts as reachable unless stopped robots block the formation
// (the fault event's output faults.reachable); the re-convergence time is t_c - fault_time_s
// (from t = 0 for dropout and stale publications, which act from the start). The probe
// `faults` records reachable, fault_time_s and, for a stop fault that did not converge, how
// many robots hold a goal blocked by a stopped robot. Reachable runs that did not converge
// are listed under the table.
#include <algorithm>
#include <cmath>

#include "swarmform/core/faults.hpp"
#include "swarmform/experiments/study.hpp"
#include "swarmform/experiments/sweep.hpp"

namespace swarmform::experiments {
namespace {

using reports::RunRecord;
using study_util::fixed;
using study_util::percentile;

class FaultProbe final : public RunProbe {
 public:
  explicit FaultProbe(const Scenario& sc) : sc_(sc) {}
  void finish(const Simulation& sim, const SimulationResult& res, ProbeValues& out) override {
    // The fault event's outputs (core/faults.hpp), under this study's older names; without a
    // fault that changes the robots there is no event: reachable, no fault time.
    const FaultOutputs ev = fault_outputs(res.events);
    out.emplace_back("reachable", ev.reachable ? 1.0 : 0.0);
    out.emplace_back("fault_time_s", ev.time_s);
    double blocked = reports::kUndefined;
    if (!res.outcome.converged() && sc_.simulation.faults.stop_fraction > 0.0) {
      // Is the goal of a robot taking part blocked by a stopped robot (closer than 2 r)?
      const SwarmState& st = sim.state();
      const double block = 2.0 * sc_.simulation.robot_radius_m;
      int count = 0;
      for (std::size_t r = 0; r < st.size(); ++r) {
        if (!sim.takes_part(static_cast<int>(r))) continue;
        for (std::size_t s = 0; s < st.size(); ++s)
          if (!sim.takes_part(static_cast<int>(s)) &&
              abs(st.position(s) - Vec2{st.goal_x[r], st.goal_y[r]}) < block) {
            ++count;
            break;
          }
      }
      blocked = count;
    }
    out.emplace_back("blocked", blocked);
  }

 private:
  const Scenario& sc_;
};

std::vector<StudyVariant> variants() {
  const std::vector<StudyPolicy> both = {StudyPolicy::Local, StudyPolicy::Optimal};
  const std::vector<StudyPolicy> local = {StudyPolicy::Local};
  auto num = [](const char* key, double v) { return Override{key, v}; };
  auto flag = [](const char* key, bool v) { return Override{key, v}; };
  const Override limit = num("simulation.time_limit_s", 300.0);
  std::vector<StudyVariant> v;
  v.push_back({"none, -", {limit}, "", both});
  for (const double f : {0.1, 0.25, 0.5})
    v.push_back(
        {"remove at convergence, " + sweep_value_text(f),
         {limit, num("faults.remove_fraction", f), flag("faults.remove_at_convergence", true)},
         "",
         both});
  for (const double f : {0.1, 0.25, 0.5})
    v.push_back({"remove at 10 s, " + sweep_value_text(f),
                 {limit, num("faults.remove_fraction", f), num("faults.remove_at_s", 10.0)},
                 "",
                 both});
  for (const double f : {0.05, 0.1, 0.2})
    v.push_back({"stop at 10 s, " + sweep_value_text(f),
                 {limit, num("faults.stop_fraction", f), num("faults.stop_at_s", 10.0)},
                 "",
                 both});
  for (const double f : {0.1, 0.25, 0.5})
    v.push_back({"join at 20 s, " + sweep_value_text(f),
                 {limit, num("faults.join_fraction", f), num("faults.join_at_s", 20.0)},
                 "",
                 both});
  for (const double p : {0.1, 0.3, 0.5, 0.8, 0.9})
    v.push_back({"sensing dropout, " + sweep_value_text(p),
                 {limit, num("faults.dropout_probability", p)},
                 "",
                 local});
  // What each keeping rule adds (solvers/local/README.md "Lost observations"): the sound rule
  // alone, and a fixed memory in place of the adaptive one.
  for (const double p : {0.5, 0.8, 0.9})
    v.push_back(
        {"dropout, sound rule alone, " + sweep_value_text(p),
         {limit, num("faults.dropout_probability", p), num("local.lost_sight_probability", 0)},
         "",
         local});
  v.push_back({"dropout, 3 s memory instead, 0.8",
               {limit, num("faults.dropout_probability", 0.8),
                num("local.lost_sight_probability", 0), num("local.observation_memory_s", 3.0)},
               "",
               local});
  for (const char* d : {"0.3", "1.0", "3.0"})
    v.push_back({std::string("stale publications, ") + d + " s",
                 {limit, num("faults.stale_delay_s", std::stod(d))},
                 "",
                 local});
  return v;
}

/// "fault, intensity" -> the two first columns.
std::pair<std::string, std::string> split_label(const std::string& label) {
  const auto comma = label.rfind(", ");
  return {label.substr(0, comma), label.substr(comma + 2)};
}

using reports::Align;

StudyTable table(const StudyPlan& plan, std::span<const RunRecord> records) {
  StudyTable t;
  t.caption = "Fault injection on `random-nc4` (campaign seed " +
              std::to_string(plan.options.seed) +
              "): success and re-convergence time (t_c - fault time; from t = 0 for dropout and "
              "stale publications) per fault and intensity; a run counts as reachable unless "
              "stopped robots block the formation.";
  t.columns = {{"fault", Align::Left},
               {"intensity", Align::Left},
               "runs",
               "reachable",
               "local converged",
               "local re-convergence median",
               "p90",
               "max [s]",
               "optimal converged",
               "optimal median [s]"};
  std::vector<std::string> failures;
  long simulations = 0, converged_unreachable = 0;
  for (std::size_t v = 0; v < plan.variants.size(); ++v) {
    const auto [fault, intensity] = split_label(plan.variants[v].label);
    auto reconvergence = [](const RunRecord& r) {
      const double from = StudyPlan::probe(r, "fault_time_s");
      return r.convergence_time_s - (std::isnan(from) ? 0.0 : from);
    };
    auto fail_line = [&](const RunRecord& r) {
      std::string line = fault + " " + intensity + ": run " + std::to_string(r.run) + " (" +
                         r.policy + ", n = " + std::to_string(r.n) + "): " + r.label;
      const double blocked = StudyPlan::probe(r, "blocked");
      if (blocked > 0)
        line += " (" + std::to_string(static_cast<long>(blocked)) +
                " robot(s) hold a goal blocked by a stopped robot)";
      return line;
    };
    long runs = 0, reachable = 0, conv = 0, opt_reach = 0, opt_conv = 0;
    std::vector<double> t_local, t_opt;
    for (const RunRecord* r : plan.records(records, v, StudyPolicy::Local)) {
      ++simulations;
      ++runs;
      const bool reach = StudyPlan::probe(*r, "reachable") == 1.0;
      reachable += reach;
      conv += r->converged && reach;
      converged_unreachable += r->converged && !reach;
      if (r->converged) t_local.push_back(reconvergence(*r));
      if (reach && !r->converged) failures.push_back(fail_line(*r));
    }
    const bool optimal = plan.scenario(v, StudyPolicy::Optimal) != nullptr;
    for (const RunRecord* r : plan.records(records, v, StudyPolicy::Optimal)) {
      ++simulations;
      const bool reach = StudyPlan::probe(*r, "reachable") == 1.0;
      opt_reach += reach;
      opt_conv += r->converged && reach;
      converged_unreachable += r->converged && !reach;
      if (r->converged) t_opt.push_back(reconvergence(*r));
      if (reach && !r->converged) failures.push_back(fail_line(*r));
    }
    const bool any = !t_local.empty();
    t.rows.push_back(
        {fault, intensity, std::to_string(runs), std::to_string(reachable),
         std::to_string(conv) + " / " + std::to_string(reachable),
         any ? fixed(percentile(t_local, 0.5), 1) : "-",
         any ? fixed(percentile(t_local, 0.9), 1) : "-",
         any ? fixed(percentile(t_local, 1.0), 1) : "-",
         optimal ? std::to_string(opt_conv) + " / " + std::to_string(opt_reach) : "-",
         optimal ? (t_opt.empty() ? std::string("nan") : fixed(percentile(t_opt, 0.5), 1)) : "-"});
  }
  t.notes.push_back(std::to_string(simulations) + " simulations; " +
                    std::to_string(failures.size()) + " reachable runs did not converge; " +
                    std::to_string(converged_unreachable) +
                    " runs counted unreachable converged all the same (not counted above)");
  for (const std::string& f : failures) t.notes.push_back("  " + f);
  return t;
}

}  // namespace

const Study& study_faults() {
  static const Study s = [] {
    Study st;
    st.name = "faults";
    st.what = "success and re-convergence time per injected fault and intensity (random-nc4)";
    st.base = "random-nc4";
    st.variants = variants();
    st.policies = {StudyPolicy::Local, StudyPolicy::Optimal};
    st.run_choice = RunChoice::Spread;
    st.default_runs = 120;
    st.quick_runs = 2;  // runs 0 and 1 (4-16 robots): 25 variants stay a smoke test
    st.probes.push_back({"faults",
                         {"reachable", "fault_time_s", "blocked"},
                         [](const ProbeRun& run) -> std::unique_ptr<RunProbe> {
                           return std::make_unique<FaultProbe>(run.scenario);
                         }});
    st.table = table;
    return st;
  }();
  return s;
}

}  // namespace swarmform::experiments
