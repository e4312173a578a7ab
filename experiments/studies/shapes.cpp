// Study `shapes`: the ratio table of the formation-shape series (experiments/README.md
// "Formation shapes"), formerly experiments/shapes/ratio_table.py over a runs.csv.
//
// The seven built-in shape scenarios (groups shape-arc, shape-wedge, shape-path), each run as
// itself (its name, policy and pairing: local runs paired with the optimal baseline on the
// same start and seed), so its records are those of `swarmform run shape-arc shape-wedge
// shape-path`. Per scenario and robot-count stratum (n_c = 4: 4-16, 17-80, 81-200, 4-200;
// otherwise 10-40, 41-100, 101-200, 10-200): runs, converged runs and the percentiles (type 7,
// linear interpolation) of the local runs' ratio, their mean and their largest value.
#include <algorithm>
#include <cmath>

#include "swarmform/experiments/study.hpp"

namespace swarmform::experiments {
namespace {

using reports::RunRecord;
using study_util::fixed;
using study_util::percentile;

constexpr const char* kShapes[] = {"shape-arc-nc10",  "shape-arc-nc4",  "shape-path-bend-nc4",
                                   "shape-path-nc10", "shape-path-nc4", "shape-wedge-nc10",
                                   "shape-wedge-nc4"};

using reports::Align;

StudyTable table(const StudyPlan& plan, std::span<const RunRecord> records) {
  StudyTable t;
  t.caption = "Formation shapes (campaign seed " + std::to_string(plan.options.seed) +
              "): ratio = local convergence time / optimal convergence time of the same run, "
              "percentiles by linear interpolation over the converged local runs of each "
              "robot-count stratum.";
  t.columns = {{"Scenario", Align::Left}, {"robots", Align::Left}, "runs", "converged", "ratio p10", "p25",
               "median",   "p75",    "p90",  "avg",       "max"};
  std::vector<std::size_t> order(plan.variants.size());
  for (std::size_t v = 0; v < order.size(); ++v) order[v] = v;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return plan.bases[a].name < plan.bases[b].name;
  });
  for (const std::size_t v : order) {
    const auto rs = plan.records(records, v, StudyPolicy::AsScenario);
    if (rs.empty()) continue;
    using Bin = std::pair<int, int>;
    const std::vector<Bin> bins =
        rs.front()->columns == 4 ? std::vector<Bin>{{4, 16}, {17, 80}, {81, 200}, {4, 200}}
                                 : std::vector<Bin>{{10, 40}, {41, 100}, {101, 200}, {10, 200}};
    for (const auto& [lo, hi] : bins) {
      long runs = 0, conv = 0;
      std::vector<double> ratios;
      long double sum = 0;
      for (const RunRecord* r : rs) {
        if (r->n < lo || r->n > hi) continue;
        ++runs;
        conv += r->converged;
        if (r->converged && std::isfinite(r->ratio)) {
          ratios.push_back(r->ratio);
          sum += r->ratio;
        }
      }
      if (ratios.empty()) continue;
      t.rows.push_back(
          {plan.bases[v].name, std::to_string(lo) + "-" + std::to_string(hi), std::to_string(runs),
           std::to_string(conv), fixed(percentile(ratios, 0.10), 2),
           fixed(percentile(ratios, 0.25), 2), fixed(percentile(ratios, 0.50), 2),
           fixed(percentile(ratios, 0.75), 2), fixed(percentile(ratios, 0.90), 2),
           fixed(static_cast<double>(sum / static_cast<long double>(ratios.size())), 2),
           fixed(percentile(ratios, 1.0), 2)});
    }
  }
  return t;
}

}  // namespace

const Study& study_shapes() {
  static const Study s = [] {
    Study st;
    st.name = "shapes";
    st.what = "local/optimal ratio per robot-count stratum on the arc, wedge and path shapes";
    st.base = kShapes[0];
    for (const char* name : kShapes) st.variants.push_back({name, {}, name, {}});
    st.policies = {StudyPolicy::AsScenario};
    st.run_choice = RunChoice::Spread;
    st.table = table;
    return st;
  }();
  return s;
}

}  // namespace swarmform::experiments
