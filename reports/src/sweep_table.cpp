// The sweep table (sweep_table.hpp): one row per grid point from the swept records, and its
// Table value (table.hpp renders it).
#include "swarmform/reports/sweep_table.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "swarmform/reports/table.hpp"
#include "tables_detail.hpp"

namespace swarmform::reports {
using namespace tables_detail;

// ---------------------------------------------------------------------------------------------
// The sweep report (sweep_table.hpp). Here, beside Tables 3.1 / 3.2, to share their helpers.

namespace {
/// A swept value for reading: %g with 6 digits (the values are written with 12 and are
/// usually short: 100, 0.5, 2.8).
std::string value_label(double v) { return general(v, 6); }

double sum_rate(const std::vector<double>& robot_steps, const std::vector<double>& walls) {
  double a = 0, b = 0;
  for (double x : robot_steps) a += x;
  for (double x : walls) b += x;
  return b > 0 && !robot_steps.empty() ? a / b : kUndefined;
}
}  // namespace

SweepTable summarise_sweep(std::span<const RunRecord> records, double confidence) {
  SweepTable t;
  t.confidence = confidence;
  for (const RunRecord& r : records)
    for (const auto& [k, v] : r.sweep)
      if (std::find(t.keys.begin(), t.keys.end(), k) == t.keys.end()) t.keys.push_back(k);
  if (t.keys.empty()) return t;
  // Group by the values in key order (a missing key: NaN, sorted last by the map's order).
  auto values_of = [&](const RunRecord& r) {
    std::vector<double> v(t.keys.size(), kUndefined);
    for (const auto& [k, x] : r.sweep)
      v[static_cast<std::size_t>(std::find(t.keys.begin(), t.keys.end(), k) - t.keys.begin())] = x;
    return v;
  };
  auto less = [](const std::vector<double>& a, const std::vector<double>& b) {
    for (std::size_t k = 0; k < a.size(); ++k) {
      const bool na = std::isnan(a[k]), nb = std::isnan(b[k]);
      if (na != nb) return nb;  // defined values first
      if (!na && a[k] != b[k]) return a[k] < b[k];
    }
    return false;
  };
  std::map<std::vector<double>, std::vector<const RunRecord*>, decltype(less)> groups(less);
  for (const RunRecord& r : records)
    if (!r.sweep.empty()) groups[values_of(r)].push_back(&r);
  for (const auto& [values, recs] : groups) {
    SweepRow row;
    row.values = values;
    // The measured policy: the local method, a plug-in (its name@version), or the optimal
    // baseline alone.
    std::string measured = "optimal";
    for (const RunRecord* r : recs)
      if (r->policy != "optimal") {
        measured = r->policy;
        break;
      }
    std::vector<double> lt, ot, ratio, lwall, owall, lsteps, osteps;
    double peak = kUndefined;
    for (const RunRecord* r : recs) {
      if (defined(r->peak_memory_mb))
        peak = defined(peak) ? std::max(peak, r->peak_memory_mb) : r->peak_memory_mb;
      if (r->policy == "optimal") {  // an optimal run of its own (reference or optimal-only)
        ++row.optimal_runs;
        if (r->converged) {
          ++row.converged_optimal;
          ot.push_back(r->convergence_time_s);
        }
        owall.push_back(r->wall_time_s);
        if (r->steps >= 0) osteps.push_back(static_cast<double>(r->n) * r->steps);
      }
      if (r->policy != measured) continue;
      ++row.runs;
      row.n_min = row.runs == 1 ? r->n : std::min(row.n_min, r->n);
      row.n_max = std::max(row.n_max, r->n);
      if (r->policy == "optimal") continue;
      if (r->converged) {
        ++row.converged_local;
        lt.push_back(r->convergence_time_s);
      }
      lwall.push_back(r->wall_time_s);
      if (r->steps >= 0) lsteps.push_back(static_cast<double>(r->n) * r->steps);
      if (defined(r->ratio)) ratio.push_back(r->ratio);
      if (r->paired_steps >= 0) {  // a paired optimal run on the same start and seed
        ++row.optimal_runs;
        if (defined(r->optimal_time_s)) {
          ++row.converged_optimal;
          ot.push_back(r->optimal_time_s);
        }
        if (defined(r->paired_wall_time_s)) owall.push_back(r->paired_wall_time_s);
        osteps.push_back(static_cast<double>(r->n) * r->paired_steps);
      }
    }
    row.local_mean_s = mean(lt);
    row.local_ci = t_interval(lt, confidence);
    row.optimal_mean_s = mean(ot);
    row.optimal_ci = t_interval(ot, confidence);
    row.ratios = static_cast<int>(ratio.size());
    if (!ratio.empty()) row.ratio_median = percentile(ratio, 0.5);
    row.ratio_mean = mean(ratio);
    row.ratio_ci = t_interval(ratio, confidence);
    row.local_wall_s = mean(lwall);
    row.optimal_wall_s = mean(owall);
    row.local_robot_steps_per_s =
        lsteps.size() == lwall.size() ? sum_rate(lsteps, lwall) : kUndefined;
    row.optimal_robot_steps_per_s =
        osteps.size() == owall.size() ? sum_rate(osteps, owall) : kUndefined;
    row.peak_memory_mb = peak;
    t.rows.push_back(std::move(row));
  }
  return t;
}

namespace {
/// "n = 100, 316, 1000; formation.columns = 4, 10": the swept values, for captions.
std::string sweep_caption(const SweepTable& t) {
  std::string c;
  for (std::size_t k = 0; k < t.keys.size(); ++k) {
    std::vector<double> seen;
    for (const SweepRow& r : t.rows)
      if (std::find(seen.begin(), seen.end(), r.values[k]) == seen.end())
        seen.push_back(r.values[k]);
    std::sort(seen.begin(), seen.end());
    if (k) c += "; ";
    c += t.keys[k];
    c += " = ";
    for (std::size_t i = 0; i < seen.size(); ++i) {
      if (i) c += ", ";
      c += value_label(seen[i]);
    }
  }
  return c;
}
}  // namespace

Table sweep_table(const SweepTable& s, const std::string& caption_note) {
  const std::string pc = percent(s.confidence);
  Table t;
  t.caption =
      Text(with_note("Sweep over " + sweep_caption(s) + ": " + std::to_string(s.rows.size()) +
                         " grid points. Times: mean over the converged runs [" + pc +
                         " % Student t interval]; wall time: mean per simulation.",
                     caption_note),
           with_note(latex_escape("Sweep over " + sweep_caption(s)) +
                         ". Convergence times: mean over the converged runs, " + pc +
                         "\\,\\% Student $t$ interval below; wall time per simulation.",
                     latex_escape(caption_note)));
  t.latex_label = "tab:sweep";
  t.latex_stacked = true;
  t.key_columns = s.keys.size();
  constexpr NumberFormat kShortest{NumberFormat::Shortest, 17};
  constexpr NumberFormat kSci{NumberFormat::General, 3};  // wall times and rates vary widely
  for (const std::string& k : s.keys) {
    Column c(Text(k, "\\texttt{" + latex_escape(k) + "}"));
    c.key = k;
    c.number = {NumberFormat::General, 6};  // the values are short: 100, 0.5, 2.8
    c.csv = kShortest;
    t.columns.push_back(c);
  }
  const auto shown_column = [&](Text name, const std::string& unit, NumberFormat f,
                                IntervalLayout interval = IntervalLayout::None,
                                unsigned formats = kShown) {
    Column c(std::move(name));
    c.unit = unit;
    c.number = f;
    c.interval = interval;
    c.formats = formats;
    t.columns.push_back(c);
  };
  const NumberFormat two{NumberFormat::Fixed, 2};
  shown_column("Runs", {}, two);
  shown_column(Text("Converged local / optimal", "Conv."), {}, two);
  shown_column(Text("Local t_c", "Local $t_c$"), "s", two, IntervalLayout::Inline);
  shown_column(Text("Optimal t_c", "Optimal $t_c$"), "s", two, IntervalLayout::Inline);
  shown_column(Text("Ratio median", "Ratio med."), {}, two);
  shown_column(Text("Ratio mean [" + pc + " %]", "Ratio mean"), {}, two, IntervalLayout::Inline);
  shown_column("Wall local", "s", kSci);
  shown_column(Text("Wall optimal", "Wall opt."), "s", kSci);
  shown_column("Robot-steps/s local", {}, kSci, IntervalLayout::None, kMarkdown | kHtml);
  shown_column("Robot-steps/s optimal", {}, kSci, IntervalLayout::None, kMarkdown | kHtml);
  shown_column(Text("Peak memory", "Peak"), "MiB", {NumberFormat::Fixed, 0});
  for (const char* k : {"runs",
                        "n_min",
                        "n_max",
                        "converged_local",
                        "optimal_runs",
                        "converged_optimal",
                        "local_mean_s",
                        "local_ci_low_s",
                        "local_ci_high_s",
                        "optimal_mean_s",
                        "optimal_ci_low_s",
                        "optimal_ci_high_s",
                        "ratios",
                        "ratio_median",
                        "ratio_mean",
                        "ratio_ci_low",
                        "ratio_ci_high",
                        "local_wall_s",
                        "optimal_wall_s",
                        "local_robot_steps_per_s",
                        "optimal_robot_steps_per_s",
                        "peak_memory_mb",
                        "ci_level"})
    t.columns.push_back(data_column(k, kShortest));
  for (const SweepRow& r : s.rows) {
    std::vector<Cell> row;
    for (const double v : r.values) row.push_back(Cell::number(v));
    const std::string conv =
        std::to_string(r.converged_local) + " / " + std::to_string(r.converged_optimal) +
        (r.optimal_runs != r.runs ? " (of " + std::to_string(r.optimal_runs) + ")" : std::string());
    row.insert(
        row.end(),
        {std::to_string(r.runs),
         Text(conv, std::to_string(r.converged_local) + "/" + std::to_string(r.converged_optimal)),
         Cell::estimate(r.local_mean_s, r.local_ci), Cell::estimate(r.optimal_mean_s, r.optimal_ci),
         Cell::number(r.ratio_median), Cell::estimate(r.ratio_mean, r.ratio_ci),
         Cell::number(r.local_wall_s), Cell::number(r.optimal_wall_s),
         Cell::number(r.local_robot_steps_per_s), Cell::number(r.optimal_robot_steps_per_s),
         Cell::number(r.peak_memory_mb),
         // CSV
         std::to_string(r.runs), std::to_string(r.n_min), std::to_string(r.n_max),
         std::to_string(r.converged_local), std::to_string(r.optimal_runs),
         std::to_string(r.converged_optimal), Cell::number(r.local_mean_s),
         Cell::number(r.local_ci.low), Cell::number(r.local_ci.high),
         Cell::number(r.optimal_mean_s), Cell::number(r.optimal_ci.low),
         Cell::number(r.optimal_ci.high), std::to_string(r.ratios), Cell::number(r.ratio_median),
         Cell::number(r.ratio_mean), Cell::number(r.ratio_ci.low), Cell::number(r.ratio_ci.high),
         Cell::number(r.local_wall_s), Cell::number(r.optimal_wall_s),
         Cell::number(r.local_robot_steps_per_s), Cell::number(r.optimal_robot_steps_per_s),
         Cell::number(r.peak_memory_mb), Cell::number(s.confidence)});
    t.rows.push_back(std::move(row));
  }
  return t;
}

std::string sweep_markdown(const SweepTable& t, const std::string& caption_note) {
  return render_markdown(sweep_table(t, caption_note));
}
std::string sweep_csv(const SweepTable& t) { return render_csv(sweep_table(t)); }
std::string sweep_latex(const SweepTable& t, const std::string& caption_note) {
  return render_latex(sweep_table(t, caption_note));
}

}  // namespace swarmform::reports
