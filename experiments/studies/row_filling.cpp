// Study `row-filling`: when the rows fill, against the optimal t_c (experiments/README.md "Row
// filling"; where the local method's time goes).
//
// The runs of the built-in `random-nc10-crowd` (--runs R spread over its strata, default
// every run) under the local method and the optimal baseline. The probe `row-filling`
// (RowFillTimes, row_filling.hpp, watching every step of the local runs) records the time from
// which rows 0..k-1 stay full for four milestones (half the rows k = floor(n_r / 2), all but
// three, all but two, all but the last row) and the instant from which every robot stands on
// its place (RowFillTimes::in_place_since). Per bin of the base's report (Table 3.2's
// robot-count bins): runs, converged pairs, the means of the optimal t_c, of each milestone's
// time and of the local t_c, and in brackets the mean of each one's ratio to its run's optimal
// t_c (the ratio the run would have had had everything below been in place at that instant).
// Only pairs in which both runs converged count; a milestone is left out for runs with too few
// rows for it (k < 1).
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "swarmform/experiments/row_filling.hpp"
#include "swarmform/experiments/study.hpp"
#include "swarmform/reports/tables.hpp"

namespace swarmform::experiments {
namespace {

using reports::RunRecord;

constexpr int kMilestones = 4;
const char* const kMilestoneNames[kMilestones] = {"half the rows", "all but 3 rows",
                                                  "all but 2 rows", "all but the last row"};
const char* const kMilestoneKeys[kMilestones] = {"half_s", "all_but_3_s", "all_but_2_s",
                                                 "all_but_last_s"};

// Rows 0..k-1 of each milestone for n_r rows (k < 1: the run has too few rows for it).
std::array<int, kMilestones> milestone_rows(int rows) {
  return {rows / 2, rows - 3, rows - 2, rows - 1};
}

class RowFillProbe final : public RunProbe {
 public:
  explicit RowFillProbe(const ProbeRun& run)
      : fill_(run.scenario.formation_for(run.n).columns,
              run.scenario.simulation.convergence.epsilon_m) {}
  bool wants_steps() const override { return true; }
  void step(const Simulation& s) override {
    const SwarmState& st = s.state();
    part_.resize(st.size());  // sized once (the robot count does not change)
    for (std::size_t r = 0; r < st.size(); ++r) part_[r] = s.takes_part(static_cast<int>(r));
    fill_.observe(s.time(), st, &part_);
  }
  void finish(const Simulation&, const SimulationResult&, ProbeValues& out) override {
    out.emplace_back("rows", fill_.rows());
    const auto ks = milestone_rows(fill_.rows());
    for (int q = 0; q < kMilestones; ++q)
      out.emplace_back(kMilestoneKeys[q], fill_.full_since(ks[q]));
    out.emplace_back("in_place_s", fill_.in_place_since());
  }

 private:
  RowFillTimes fill_;
  std::vector<std::uint8_t> part_;  // robots taking part (faults)
};

std::string cell(double mean_s, double mean_ratio) {
  if (!std::isfinite(mean_s)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.2f s (%.3f)", mean_s, mean_ratio);
  return buf;
}

using reports::Align;

StudyTable table(const StudyPlan& plan, std::span<const RunRecord> records) {
  const Scenario& sc = plan.bases.front();
  const Scenario* measured = plan.scenario(0, StudyPolicy::Local);
  const auto local = plan.records(records, 0, StudyPolicy::Local);
  const auto optimal = plan.records(records, 0, StudyPolicy::Optimal);
  std::vector<reports::BinSpec> bins = sc.report.bins;
  if (bins.empty()) {
    reports::BinSpec all;
    all.label = "all runs";
    all.min_robots = 1;
    all.max_robots = std::numeric_limits<int>::max();
    bins.push_back(all);
  }
  StudyTable t;
  t.caption = "Row filling `" + sc.name + "` (campaign seed " + std::to_string(plan.options.seed) +
              ", rules " + (measured ? measured->rules.describe() : sc.rules.describe()) +
              "): the time from which rows 0..k-1 stay full, mean over the pairs in which both "
              "policies converged; in brackets the mean ratio to the run's optimal t_c (the "
              "ratio the run would have had had it converged then)";
  t.columns = {{"robots", Align::Left}, {"runs", Align::Left}, "converged", "optimal t_c"};
  for (const char* m : kMilestoneNames) t.columns.push_back(m);
  t.columns.push_back("all in place");
  t.columns.push_back("local t_c");
  // One table cell: the mean of a time over the bin's pairs and of its ratio to the optimal t_c.
  struct Mean {
    double time = 0.0, ratio = 0.0;
    long count = 0;
    void add(double x, double opt) {
      if (!std::isfinite(x)) return;
      ++count;
      time += x;
      ratio += x / opt;
    }
    std::string text() const {
      const double c = static_cast<double>(count);
      return count ? cell(time / c, ratio / c) : std::string("-");
    }
  };
  for (const reports::BinSpec& bin : bins) {
    long runs = 0;
    Mean opt_mean, local_mean, in_place;
    std::array<Mean, kMilestones> milestone;
    for (const RunRecord* l : local) {
      if (l->n < bin.min_robots || l->n > bin.max_robots) continue;
      ++runs;
      const RunRecord* o = nullptr;
      for (const RunRecord* x : optimal)
        if (x->run == l->run) o = x;
      if (!o || !l->converged || !o->converged || !(o->convergence_time_s > 0.0)) continue;
      const double ot = o->convergence_time_s;
      opt_mean.add(ot, ot);
      local_mean.add(l->convergence_time_s, ot);
      in_place.add(StudyPlan::probe(*l, "in_place_s"), ot);
      const auto ks = milestone_rows(static_cast<int>(StudyPlan::probe(*l, "rows")));
      for (int q = 0; q < kMilestones; ++q)
        if (ks[q] >= 1) milestone[q].add(StudyPlan::probe(*l, kMilestoneKeys[q]), ot);
    }
    if (runs == 0) continue;
    std::vector<reports::Cell> row = {bin.label, std::to_string(runs), std::to_string(opt_mean.count),
                                    opt_mean.text()};
    for (const Mean& m : milestone) row.push_back(m.text());
    row.push_back(in_place.text());
    row.push_back(local_mean.text());
    t.rows.push_back(std::move(row));
  }
  t.notes.push_back(std::to_string(local.size() + optimal.size()) + " simulations");
  return t;
}

}  // namespace

const Study& study_row_filling() {
  static const Study s = [] {
    Study st;
    st.name = "row-filling";
    st.what = "when the rows fill from the top, against the optimal t_c (random-nc10-crowd)";
    st.base = "random-nc10-crowd";
    st.policies = {StudyPolicy::Local, StudyPolicy::Optimal};
    st.run_choice = RunChoice::Spread;
    st.probes.push_back(
        {"row-filling",
         {"rows", "half_s", "all_but_3_s", "all_but_2_s", "all_but_last_s", "in_place_s"},
         [](const ProbeRun& run) -> std::unique_ptr<RunProbe> {
           if (run.policy != PolicyKind::Local) return nullptr;
           return std::make_unique<RowFillProbe>(run);
         }});
    st.table = table;
    return st;
  }();
  return s;
}

}  // namespace swarmform::experiments
