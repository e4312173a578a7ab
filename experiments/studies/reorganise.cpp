// Study `reorganise`: re-convergence after a reorganisation, against a fresh start and the
// optimal reassignment (experiments/README.md "Reorganisation"; core/reorganise.hpp).
//
// For every run of the built-in `reorganise` (--runs R: runs 0..R-1, default its 20):
//  (a) the local method going on through the change: t_c - t_change (the local record's
//      change.reconvergence_s);
//  (b) a fresh start of the local method from the positions and headings at the change (a
//      follow-up simulation in the new formation, same run seed): its t_c;
//  (c) the optimal assignment from the same positions (a follow-up simulation): its t_c;
//  (d) the optimal baseline going on through the change (it re-solves at the change, from its
//      own positions then): the optimal record's change.reconvergence_s.
// Per variant: runs changed, converged, median / p90 / max re-convergence time, and the median
// per-run ratio to (c). The follow-ups are the probe `fresh-start` of the local runs.
#include <algorithm>
#include <cmath>
#include <memory>

#include "swarmform/core/reorganise.hpp"
#include "swarmform/core/rng.hpp"
#include "swarmform/core/seed_streams.hpp"
#include "swarmform/experiments/policies.hpp"
#include "swarmform/experiments/study.hpp"

namespace swarmform::experiments {
namespace {

using reports::RunRecord;
using study_util::fixed;
using study_util::percentile;

/// A fresh simulation of `kind` in the new formation from `at` (variants b and c).
double fresh_start(const ProbeRun& run, const InitialConfiguration& at, PolicyKind kind) {
  const Scenario& sc = run.scenario;
  Scenario after = sc;
  // The formation the going-on run changes into (the same function builds it there).
  const FormationDef def =
      reorganised_formation(sc.formation_for(run.n), sc.simulation.reorganise, run.n);
  after.formation = def;  // the local method's parameters scale with the new d
  after.simulation.reorganise = ReorganiseParams{};
  std::unique_ptr<GoalPolicy> policy = make_policy(kind, after, run.seed);
  Simulation sim(FormationSpace(def), after.simulation, at, *policy,
                 derive_seed(run.seed, seed_stream::kSimulation));
  const SimulationResult res = sim.run();
  return res.outcome.converged() ? res.outcome.convergence_time_s : reports::kUndefined;
}

class FreshStart final : public RunProbe {
 public:
  explicit FreshStart(const ProbeRun& run) : run_(run) {}
  void finish(const Simulation&, const SimulationResult& res, ProbeValues& out) override {
    const bool changed = std::isfinite(reorganise_outputs(res.events).time_s);
    const InitialConfiguration at = reorganise_poses(res.events);  // the poses at the change
    out.emplace_back("fresh_local_s",
                     changed ? fresh_start(run_, at, PolicyKind::Local) : reports::kUndefined);
    out.emplace_back("fresh_optimal_s",
                     changed ? fresh_start(run_, at, PolicyKind::Optimal) : reports::kUndefined);
  }

 private:
  ProbeRun run_;
};

constexpr const char* kVariantNames[4] = {
    "(a) local, going on through the change", "(b) local, fresh start at the change",
    "(c) optimal, fresh start at the change", "(d) optimal, going on (re-solves at the change)"};

using reports::Align;

StudyTable table(const StudyPlan& plan, std::span<const RunRecord> records) {
  const Scenario& sc = plan.bases.front();
  const ReorganiseParams& g = sc.simulation.reorganise;
  const auto local = plan.records(records, 0, StudyPolicy::Local);
  const auto optimal = plan.records(records, 0, StudyPolicy::Optimal);
  struct Row {
    double change_s = reports::kUndefined, change_optimal_s = reports::kUndefined;
    double t[4] = {reports::kUndefined, reports::kUndefined, reports::kUndefined,
                   reports::kUndefined};
  };
  std::vector<Row> rows;
  for (const RunRecord* r : local) {
    Row row;
    if (r->change && std::isfinite(r->change->time_s)) {
      row.change_s = r->change->time_s;
      row.t[0] = r->change->reconvergence_s;
      row.t[1] = StudyPlan::probe(*r, "fresh_local_s");
      row.t[2] = StudyPlan::probe(*r, "fresh_optimal_s");
    }
    for (const RunRecord* o : optimal)
      if (o->run == r->run && o->change && std::isfinite(o->change->time_s)) {
        row.change_optimal_s = o->change->time_s;
        row.t[3] = o->change->reconvergence_s;
      }
    rows.push_back(row);
  }
  const int n0 = local.empty() || local.front()->n < 1 ? 1 : local.front()->n;  // run 0's
  const FormationDef to = reorganised_formation(sc.formation_for(n0), g, n0);
  StudyTable t;
  t.caption = "Reorganisation `" + sc.name + "`: " + std::to_string(rows.size()) +
              " runs, change " + (g.at_convergence ? "at the first convergence" : "at a time") +
              " into shape " + to_string(to.shape) + ", n_c = " + std::to_string(to.columns) +
              ", d = " + fixed(to.spacing_m, 2) + " m";
  t.columns = {{"variant", Align::Left}, {"runs changed", Align::Left}, "converged",          "re-convergence median [s]",
               "p90",     "max",          "median ratio to (c)"};
  for (int v = 0; v < 4; ++v) {
    long changed = 0, conv = 0;
    std::vector<double> times, ratio;
    for (const Row& r : rows) {
      if (!std::isfinite(v < 3 ? r.change_s : r.change_optimal_s)) continue;
      ++changed;
      if (std::isfinite(r.t[v])) {
        ++conv;
        times.push_back(r.t[v]);
        if (std::isfinite(r.t[2]) && r.t[2] > 0.0) ratio.push_back(r.t[v] / r.t[2]);
      }
    }
    t.rows.push_back({kVariantNames[v], std::to_string(changed), std::to_string(conv),
                      fixed(percentile(times, 0.5), 2), fixed(percentile(times, 0.9), 2),
                      fixed(percentile(times, 1.0), 2), fixed(percentile(ratio, 0.5), 2)});
  }
  t.notes.push_back(std::to_string(rows.size()) + " runs x 4 simulations");
  return t;
}

}  // namespace

const Study& study_reorganise() {
  static const Study s = [] {
    Study st;
    st.name = "reorganise";
    st.what =
        "re-convergence after a reorganisation vs a fresh start and the optimal reassignment "
        "(reorganise)";
    st.base = "reorganise";
    st.policies = {StudyPolicy::Local, StudyPolicy::Optimal};
    st.run_choice = RunChoice::First;
    st.follow_ups.push_back({"fresh-start",
                             {"fresh_local_s", "fresh_optimal_s"},
                             [](const ProbeRun& run) -> std::unique_ptr<RunProbe> {
                               if (run.policy != PolicyKind::Local) return nullptr;
                               return std::make_unique<FreshStart>(run);
                             }});
    st.table = table;
    return st;
  }();
  return s;
}

}  // namespace swarmform::experiments
