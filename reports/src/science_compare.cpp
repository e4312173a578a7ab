// The science gate (science_compare.hpp).
#include "swarmform/reports/science_compare.hpp"
#include "swarmform/reports/table.hpp"

#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "swarmform/reports/mann_whitney.hpp"
#include "swarmform/reports/statistics.hpp"

namespace swarmform::reports {

namespace {

using Key = std::tuple<std::string, std::string, long>;

bool in_cell(const RunRecord& r, const ScienceCell& c) {
  return r.scenario == c.scenario && r.policy == c.policy && r.n >= c.min_robots &&
         r.n <= c.max_robots;
}

double value_of(const RunRecord& r, CellMetric m) {
  return m == CellMetric::Ratio ? r.ratio : r.convergence_time_s;
}

std::string format(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

}  // namespace

void ScienceOptions::validate() const {
  if (!(alpha > 0.0 && alpha < 1.0)) throw std::invalid_argument("alpha: must be in (0, 1)");
  if (!(min_shift_pct >= 0.0) || !std::isfinite(min_shift_pct))
    throw std::invalid_argument("min-shift: must be a finite percentage >= 0");
  if (!(min_converged_shift >= 0.0 && min_converged_shift <= 1.0))
    throw std::invalid_argument("min-converged-shift: must be in [0, 1]");
}

bool ScienceComparison::any_moved() const {
  for (const CellShift& c : cells)
    if (c.moved) return true;
  return false;
}

ScienceComparison compare_science(std::span<const RunRecord> golden,
                                  std::span<const RunRecord> fresh,
                                  std::span<const ScienceCell> cells,
                                  const ScienceOptions& options) {
  options.validate();
  ScienceComparison out;
  // Ordered maps: the result never depends on record order.
  std::map<Key, const RunRecord*> new_by_key;
  for (const RunRecord& r : fresh) new_by_key[Key{r.scenario, r.policy, r.run}] = &r;
  std::map<Key, bool> golden_keys;
  std::vector<const RunRecord*> differing_golden;
  out.records = static_cast<long>(golden.size());
  for (const RunRecord& g : golden) {
    const Key k{g.scenario, g.policy, g.run};
    golden_keys[k] = true;
    const auto it = new_by_key.find(k);
    if (it == new_by_key.end()) {
      ++out.missing;
      differing_golden.push_back(&g);
    } else if (!same_result(g, *it->second)) {
      ++out.differing;
      differing_golden.push_back(&g);
    }
  }
  for (const auto& [k, r] : new_by_key)
    if (!golden_keys.contains(k)) ++out.extra;

  for (const ScienceCell& cell : cells) {
    CellShift s;
    s.cell = cell;
    std::vector<double> gv, nv, gc, nc;
    for (const RunRecord& r : golden)
      if (in_cell(r, cell)) {
        ++s.golden_runs;
        gc.push_back(r.converged ? 1.0 : 0.0);
        if (defined(value_of(r, cell.metric))) gv.push_back(value_of(r, cell.metric));
      }
    for (const RunRecord& r : fresh)
      if (in_cell(r, cell)) {
        ++s.new_runs;
        nc.push_back(r.converged ? 1.0 : 0.0);
        if (defined(value_of(r, cell.metric))) nv.push_back(value_of(r, cell.metric));
      }
    for (const RunRecord* g : differing_golden) s.differing += in_cell(*g, cell);
    s.golden_values = static_cast<int>(gv.size());
    s.new_values = static_cast<int>(nv.size());
    if (!gv.empty()) s.golden_median = percentile(gv, 0.5);
    if (!nv.empty()) s.new_median = percentile(nv, 0.5);
    if (!gv.empty() && !nv.empty()) {
      s.shift_pct = (s.new_median / s.golden_median - 1.0) * 100.0;
      s.p = mann_whitney(gv, nv).p;
    }
    if (!gc.empty() && !nc.empty()) {
      s.converged_shift = mean(nc) - mean(gc);
      s.converged_p = mann_whitney(gc, nc).p;
    }
    // One value per side (the deterministic optimal reference run of a level) has no
    // distribution to test: there the floor alone decides.
    const bool single = gv.size() == 1 && nv.size() == 1;
    s.moved = ((s.p < options.alpha || single) && std::abs(s.shift_pct) > options.min_shift_pct) ||
              (s.converged_p < options.alpha &&
               std::abs(s.converged_shift) > options.min_converged_shift) ||
              (s.golden_runs > 0) != (s.new_runs > 0);  // a cell appeared or vanished
    out.cells.push_back(s);
  }
  return out;
}

std::string science_markdown(const ScienceComparison& result, const ScienceOptions& options,
                             bool changed_only) {
  std::ostringstream out;
  out << "Science gate: " << result.records << " golden records; " << result.differing
      << " differ, " << result.missing << " missing, " << result.extra << " extra.\n";
  if (result.identical()) {
    out << "Records identical to the golden records: pass.\n";
    return out.str();
  }
  out << "\nPer cell: median of the converged runs' values (Table 3.1: convergence time [s]; "
         "Table 3.2: ratio), two-sided Mann-Whitney U test; moved = p < "
      << format("%g", options.alpha) << " and |shift| > " << format("%g", options.min_shift_pct)
      << " % (or converged share changed by > " << format("%g", 100.0 * options.min_converged_shift)
      << " points, p < " << format("%g", options.alpha) << ")\n\n";
  Table t;
  t.columns = {{"cell", Align::Left}, "records differ", "runs golden", "runs new",
               "converged golden", "converged new", "median golden", "median new", "shift %",
               "p", "converged p", {"verdict", Align::Left}};
  int moved = 0;
  for (const CellShift& c : result.cells) {
    moved += c.moved;
    if (changed_only && c.differing == 0 && !c.moved && c.golden_runs == c.new_runs) continue;
    t.rows.push_back({c.cell.label, std::to_string(c.differing), std::to_string(c.golden_runs),
                      std::to_string(c.new_runs), std::to_string(c.golden_values),
                      std::to_string(c.new_values), format("%.4g", c.golden_median),
                      format("%.4g", c.new_median), format("%+.2f", c.shift_pct),
                      format("%.2g", c.p), format("%.2g", c.converged_p),
                      c.moved ? "**moved**" : "within noise"});
  }
  out << render_markdown(t);
  out << "\n"
      << moved << " of " << result.cells.size() << " cells moved significantly"
      << (moved > 0 ? ": fail.\n" : ": pass (records changed, distributions did not).\n");
  return out.str();
}

}  // namespace swarmform::reports
