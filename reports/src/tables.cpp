// Tables 3.1 and 3.2 and the sweep table: aggregation, and their Table values (tables.hpp,
// sweep_table.hpp; table.hpp renders them).
#include "swarmform/reports/tables.hpp"

#include <charconv>
#include <map>

#include "swarmform/reports/sweep_table.hpp"
#include "swarmform/reports/table.hpp"
#include "tables_detail.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "swarmform/core/rng.hpp"

namespace swarmform::reports {
using namespace tables_detail;

LevelRow summarise_level(const std::string& scenario, const std::string& description,
                         const ThesisLevel& thesis, std::span<const RunRecord> records,
                         double confidence) {
  if (!(confidence > 0.0 && confidence < 1.0))
    throw std::invalid_argument("summarise_level: confidence must be in (0, 1)");
  LevelRow row;
  row.confidence = confidence;
  row.scenario = scenario;
  row.description = description;
  row.thesis = thesis;
  std::vector<double> times;
  for (const RunRecord& r : records) {
    if (r.scenario != scenario) continue;
    if (r.policy == "optimal") {
      if (r.converged) row.optimal_s = r.convergence_time_s;
      continue;
    }
    ++row.runs;
    if (r.converged) {
      ++row.converged;
      times.push_back(r.convergence_time_s);
    }
    if (!std::isfinite(row.optimal_s) && std::isfinite(r.optimal_time_s))
      row.optimal_s = r.optimal_time_s;
  }
  std::sort(times.begin(), times.end());  // order-independent sums
  row.avg_s = mean(times);
  row.sd_s = sample_sd(times);
  row.ratio = row.avg_s / row.optimal_s;
  // Fewer than kMinRuns: a t interval from 2-4 values is too wide to read and from one undefined.
  if (row.converged >= kMinRuns) row.avg_ci = t_interval(times, confidence);
  // The optimal time is one deterministic run: the ratio's uncertainty is the mean's, scaled.
  if (row.avg_ci.defined() && std::isfinite(row.optimal_s) && row.optimal_s > 0.0)
    row.ratio_ci = {row.avg_ci.low / row.optimal_s, row.avg_ci.high / row.optimal_s};
  row.welch =
      welch_test(row.avg_s, row.sd_s, row.converged, thesis.avg_s, thesis.sd_s, thesis.runs);
  // Ratio: each sample divided by its own Optimal (ours deterministic, the thesis's printed).
  if (row.optimal_s > 0.0 && thesis.optimal_s > 0.0)
    row.ratio_welch = welch_test(row.ratio, row.sd_s / row.optimal_s, row.converged, thesis.ratio,
                                 thesis.sd_s / thesis.optimal_s, thesis.runs);
  return row;
}

namespace {
std::optional<bool> welch_marked(const LevelRow& row, const WelchResult& w) {
  if (row.converged < kMinRuns || !std::isfinite(w.p)) return std::nullopt;
  return w.p < kMarkAlpha;
}
}  // namespace

std::optional<bool> avg_marked(const LevelRow& row) { return welch_marked(row, row.welch); }
std::optional<bool> ratio_marked(const LevelRow& row) { return welch_marked(row, row.ratio_welch); }

double thesis_bin_se(const ThesisBin& t, BinStat stat) {
  if (t.tests < kMinRuns) return kUndefined;
  const double n = t.tests;
  const double rounding_var = 0.01 * 0.01 / 12.0;  // printed to two decimals
  // sqrt(p (1 - p) / n) / f, f the slope dp / dQ between the printed neighbours.
  const auto quantile_se = [&](double p, double q_lo, double p_lo, double q_hi, double p_hi) {
    const double slope = (q_hi - q_lo) / (p_hi - p_lo);  // dQ / dp = 1 / f
    const double v = p * (1.0 - p) / n * slope * slope + rounding_var;
    return std::sqrt(v);  // NaN propagates from unknown values
  };
  switch (stat) {
    case BinStat::P10:
      return quantile_se(0.10, t.p10, 0.10, t.p25, 0.25);
    case BinStat::P25:
      return quantile_se(0.25, t.p10, 0.10, t.median, 0.50);
    case BinStat::Median:
      return quantile_se(0.50, t.p25, 0.25, t.p75, 0.75);
    case BinStat::P75:
      return quantile_se(0.75, t.median, 0.50, t.p90, 0.90);
    case BinStat::P90:
      return quantile_se(0.90, t.p75, 0.75, t.p90, 0.90);
    case BinStat::Avg: {
      const double sd = (t.p90 - t.p10) / (2.0 * normal_quantile(0.9));
      return std::sqrt(sd * sd / n + rounding_var);
    }
  }
  return kUndefined;
}

CellTest bin_cell_test(double ours, const Interval& ours_ci, double confidence, int n_ours,
                       double thesis, double thesis_se) {
  CellTest c;
  if (n_ours < kMinRuns || !ours_ci.defined() || !std::isfinite(ours) || !std::isfinite(thesis) ||
      !std::isfinite(thesis_se) || !(confidence > 0.0 && confidence < 1.0))
    return c;
  const double se_ours =
      (ours_ci.high - ours_ci.low) / (2.0 * normal_quantile(0.5 * (1.0 + confidence)));
  const double se = std::sqrt(se_ours * se_ours + thesis_se * thesis_se);
  if (!(se > 0.0)) return c;
  c.z = (ours - thesis) / se;
  c.p = std::erfc(std::fabs(c.z) / std::sqrt(2.0));
  c.marked = c.p < kMarkAlpha;
  return c;
}

std::optional<bool> thesis_outside(const Interval& ours, double thesis, double rounding) {
  if (!ours.defined() || !std::isfinite(thesis)) return std::nullopt;
  return thesis + rounding < ours.low || thesis - rounding > ours.high;
}

std::uint64_t bin_seed(std::uint64_t salt, const std::string& scenario, const std::string& label) {
  return derive_seed(salt, name_hash(scenario), name_hash(label));
}

SeriesBlock summarise_series(const std::string& scenario, int columns,
                             const std::vector<BinSpec>& bins, std::span<const RunRecord> records,
                             const BootstrapOptions& bootstrap) {
  bootstrap.validate();
  SeriesBlock block;
  block.bootstrap = bootstrap;
  block.scenario = scenario;
  block.columns = columns;
  for (const BinSpec& bin : bins) {
    BinRow row;
    row.spec = bin;
    std::vector<double> ratios;
    for (const RunRecord& r : records) {
      if (r.scenario != scenario || r.policy == "optimal") continue;  // the measured policy
      if (r.n < bin.min_robots || r.n > bin.max_robots) continue;
      if (std::isfinite(r.ratio))
        ratios.push_back(r.ratio);
      else
        ++row.failed;
    }
    row.bootstrap_seed = bin_seed(bootstrap.seed, scenario, bin.label);
    if (static_cast<int>(ratios.size()) >= kMinRuns)  // fewer: no interval ("n < 5")
      row.ci = bootstrap_summary(ratios, row.bootstrap_seed, bootstrap);
    row.ours = summarise(std::move(ratios));
    block.rows.push_back(std::move(row));
  }
  return block;
}

// ---------------------------------------------------------------------------------------------
// Tables 3.1 and 3.2 as Table values (table.hpp renders them).

namespace {

/// A true / false / empty CSV field.
std::string csv_bool(std::optional<bool> b) {
  if (!b) return "";
  return *b ? "true" : "false";
}

double level_confidence(std::span<const LevelRow> rows) {
  return rows.empty() ? 0.95 : rows.front().confidence;
}

int level_thesis_runs(std::span<const LevelRow> rows) {
  return rows.empty() ? ThesisLevel{}.runs : rows.front().thesis.runs;
}

BootstrapOptions series_bootstrap(std::span<const SeriesBlock> blocks) {
  return blocks.empty() ? BootstrapOptions{} : blocks.front().bootstrap;
}

/// Marked and tested cells of a table.
struct MarkCount {
  int marked = 0;
  int tested = 0;
  void add(std::optional<bool> m) {
    if (!m) return;
    ++tested;
    if (*m) ++marked;
  }
};

/// One Table 3.2 statistic: our value, our interval, the thesis's value, the test.
struct Stat {
  double ours;
  const Interval& ci;
  double thesis;
  CellTest test;
};

std::array<Stat, 6> stats(const BinRow& r, double confidence) {
  const Summary& o = r.ours;
  const ThesisBin& t = r.spec.thesis;
  const auto stat = [&](double ours, const Interval& ci, double thesis, BinStat which) {
    return Stat{ours, ci, thesis,
                bin_cell_test(ours, ci, confidence, o.count, thesis, thesis_bin_se(t, which))};
  };
  return {{stat(o.p10, r.ci.p10, t.p10, BinStat::P10), stat(o.p25, r.ci.p25, t.p25, BinStat::P25),
           stat(o.median, r.ci.median, t.median, BinStat::Median),
           stat(o.p75, r.ci.p75, t.p75, BinStat::P75), stat(o.p90, r.ci.p90, t.p90, BinStat::P90),
           stat(o.mean, r.ci.mean, t.avg, BinStat::Avg)}};
}

MarkCount level_marks(std::span<const LevelRow> rows) {
  MarkCount m;
  for (const LevelRow& r : rows) {
    m.add(avg_marked(r));
    m.add(ratio_marked(r));
  }
  return m;
}

MarkCount series_marks(std::span<const SeriesBlock> blocks) {
  MarkCount m;
  for (const SeriesBlock& b : blocks)
    for (const BinRow& r : b.rows)
      for (const Stat& c : stats(r, b.bootstrap.confidence)) m.add(c.test.marked);
  return m;
}

/// The caption's sentence on the marks, e.g. "†: 2 of 10 cells (Welch's t-test, 5 %)."
std::string marks_sentence(const MarkCount& m, const std::string& mark, const std::string& test,
                           const std::string& percent_sign = " %") {
  return mark + ": " + std::to_string(m.marked) + " of " + std::to_string(m.tested) +
         " tested cells (" + test + ", " + general(100.0 * kMarkAlpha, 6) + percent_sign + ").";
}

constexpr std::array<const char*, 6> kStatNames{"p10", "p25", "median", "p75", "p90", "avg"};

/// "n < 5": a cell from fewer than kMinRuns runs has no interval.
const Text kFew{"n < 5", "$n < 5$"};

constexpr NumberFormat kThesisCsv{NumberFormat::Fixed, 2};  // the thesis prints two decimals
constexpr NumberFormat kGeneralCsv{NumberFormat::General, 6};

/// A display column (Markdown, LaTeX, HTML).
Column shown(Text name, const std::string& unit = {}, Align align = Align::Right) {
  Column c(std::move(name), align);
  c.unit = unit;
  c.formats = kShown;
  return c;
}

/// A value column with an interval column and the thesis's value beside it.
Column compared(Text name, const std::string& unit, bool interval, bool spread = false) {
  Column c = shown(std::move(name), unit);
  c.interval = interval ? IntervalLayout::Column : IntervalLayout::None;
  c.reference = true;
  c.spread = spread;
  return c;
}

}  // namespace

Table table31(std::span<const LevelRow> rows, const std::string& caption_note,
              const std::string& geometry, const std::string& geometry_latex) {
  const std::string pc = percent(level_confidence(rows));
  const MarkCount marks = level_marks(rows);
  Table t;
  t.caption = Text(
      with_note("Table 3.1: Results of the test levels (ours beside the thesis's). " + geometry +
                    " " + marks_sentence(marks, "†", "Welch's two-sample t-test"),
                caption_note),
      with_note("Results of the test levels, ours beside the thesis's. " + geometry_latex + " " +
                    marks_sentence(marks, "$^\\dagger$", "Welch's two-sample $t$-test", "\\,\\%"),
                latex_escape(caption_note)));
  t.latex_label = "tab:test-levels";
  t.key_columns = 1;
  t.interval_label = Text(pc + " % CI", pc + "\\,\\% CI");
  Column welch = shown(Text("Welch p", "Welch $p$"));
  welch.number.digits = 3;
  t.columns = {shown("Level", {}, Align::Left),
               compared("Optimal", "s", false),
               compared("Avg (SD)", "s", true, true),
               compared("Ratio", {}, true),
               welch,
               shown(Text("Converged", "Conv.")),
               shown("Description", {}, Align::Left)};
  for (const char* k : {"level", "description"}) t.columns.push_back(data_column(k));
  t.columns.push_back(data_column("optimal_s"));
  t.columns.push_back(data_column("thesis_optimal_s", kThesisCsv));
  t.columns.push_back(data_column("avg_s"));
  t.columns.push_back(data_column("sd_s"));
  t.columns.push_back(data_column("thesis_avg_s", kThesisCsv));
  t.columns.push_back(data_column("thesis_sd_s", kThesisCsv));
  t.columns.push_back(data_column("ratio"));
  t.columns.push_back(data_column("thesis_ratio", kThesisCsv));
  for (const char* k : {"converged", "runs", "avg_ci_low_s", "avg_ci_high_s", "ratio_ci_low",
                        "ratio_ci_high", "thesis_avg_outside_ci", "thesis_ratio_outside_ci"})
    t.columns.push_back(data_column(k));
  for (const char* k : {"welch_t", "welch_dof", "welch_p", "ci_level", "ratio_welch_p"})
    t.columns.push_back(data_column(k, kGeneralCsv));
  for (const char* k : {"avg_marked", "ratio_marked"}) t.columns.push_back(data_column(k));
  for (const LevelRow& r : rows) {
    const bool few = r.converged < kMinRuns;
    Cell optimal = Cell::number(r.optimal_s);
    optimal.reference = r.thesis.optimal_s;
    Cell avg = Cell::estimate(r.avg_s, r.avg_ci, few ? kFew : Text());
    avg.sd = r.sd_s;
    avg.reference = r.thesis.avg_s;
    avg.reference_sd = r.thesis.sd_s;
    avg.marked = avg_marked(r).value_or(false);
    Cell ratio = Cell::estimate(r.ratio, r.ratio_ci, few ? kFew : Text());
    ratio.reference = r.thesis.ratio;
    ratio.marked = ratio_marked(r).value_or(false);
    const Cell welch_p = std::isfinite(r.welch.p) && r.welch.p < 0.001
                             ? Cell(Text("< 0.001", "$<$ 0.001"))
                             : Cell::number(r.welch.p);
    t.rows.push_back(
        {r.scenario, optimal, avg, ratio, welch_p,
         std::to_string(r.converged) + "/" + std::to_string(r.runs), r.description,
         // CSV
         r.scenario, r.description, Cell::number(r.optimal_s), Cell::number(r.thesis.optimal_s),
         Cell::number(r.avg_s), Cell::number(r.sd_s), Cell::number(r.thesis.avg_s),
         Cell::number(r.thesis.sd_s), Cell::number(r.ratio), Cell::number(r.thesis.ratio),
         std::to_string(r.converged), std::to_string(r.runs), Cell::number(r.avg_ci.low),
         Cell::number(r.avg_ci.high), Cell::number(r.ratio_ci.low), Cell::number(r.ratio_ci.high),
         csv_bool(thesis_outside(r.avg_ci, r.thesis.avg_s)),
         csv_bool(thesis_outside(r.ratio_ci, r.thesis.ratio)), Cell::number(r.welch.t),
         Cell::number(r.welch.dof), Cell::number(r.welch.p), Cell::number(r.confidence),
         Cell::number(r.ratio_welch.p), csv_bool(avg_marked(r)), csv_bool(ratio_marked(r))});
  }
  const std::string runs = std::to_string(level_thesis_runs(rows));
  t.notes.emplace_back(
      pc +
          " % CI: Student t interval of Avg over the converged runs; of Ratio: that interval / "
          "Optimal (Optimal is one deterministic reference run). Welch p: two-sided Welch t-test "
          "of our Avg (SD) against the thesis's (thesis n = " +
          runs +
          "). †: the test rejects equal means at 5 % (Ratio: the same test with each sample "
          "divided by its own Optimal). n < 5: fewer than 5 converged runs, no interval and no "
          "mark.",
      pc +
          "\\,\\% CI: Student $t$ interval of Avg over the converged runs; of Ratio: that "
          "interval divided by Optimal (one deterministic reference run). Welch $p$: two-sided "
          "Welch $t$-test of our Avg (SD) against the thesis's ($n = " +
          runs +
          "$). $^\\dagger$: the test rejects equal means at 5\\,\\% (Ratio: the same test with "
          "each sample divided by its own Optimal). $n < 5$: fewer than 5 converged runs, no "
          "interval and no mark.");
  return t;
}

Table table32(std::span<const SeriesBlock> blocks, const std::string& caption_note,
              const std::string& geometry, const std::string& geometry_latex) {
  const BootstrapOptions bo = series_bootstrap(blocks);
  const std::string pc = percent(bo.confidence);
  const MarkCount marks = series_marks(blocks);
  Table t;
  t.caption = Text(
      with_note("Table 3.2: Random testing, ratio local / optimal (ours beside the thesis's). " +
                    geometry + " Percentiles: Hyndman-Fan type 7 (linear interpolation). " +
                    marks_sentence(marks, "†", "two-sample z test") +
                    " The offset between the series: experiments/README.md, \"Table 3.2's "
                    "offset\".",
                caption_note),
      with_note("Random testing: ratio local / optimal, ours (thesis in parentheses), bootstrap " +
                    pc + "\\,\\% interval below. " + geometry_latex +
                    " Percentiles: Hyndman--Fan type 7. " +
                    marks_sentence(marks, "$^\\dagger$", "two-sample $z$ test", "\\,\\%") +
                    " Offset: experiments/README.md, ``Table 3.2's offset''.",
                latex_escape(caption_note)));
  t.latex_label = "tab:random";
  t.latex_stacked = true;
  t.key_columns = 2;
  t.interval_label = Text(pc + " % CI", pc + "\\,\\% CI");
  Column tests = compared(Text("# tests"), {}, false);
  tests.number.digits = 0;
  t.columns = {shown(Text("n_c", "$n_c$")), shown("No. robots", {}, Align::Left), tests};
  for (const auto& [md, tex] :
       std::array<std::pair<const char*, const char*>, 6>{{{"p10", "$10p^{th}$"},
                                                           {"p25", "$25p^{th}$"},
                                                           {"Median", "Median"},
                                                           {"p75", "$75p^{th}$"},
                                                           {"p90", "$90p^{th}$"},
                                                           {"Avg", "Avg"}}})
    t.columns.push_back(compared(Text(md, tex), {}, true));
  Column failed = shown("Failed");
  failed.formats = kMarkdown | kHtml;
  t.columns.push_back(failed);
  for (const char* k :
       {"series", "columns", "bin", "min_robots", "max_robots", "tests", "thesis_tests"})
    t.columns.push_back(data_column(k));
  for (const char* k : kStatNames) {
    t.columns.push_back(data_column(k));
    t.columns.push_back(data_column(std::string("thesis_") + k, kThesisCsv));
  }
  t.columns.push_back(data_column("failed"));
  for (const char* k : kStatNames) {
    t.columns.push_back(data_column(std::string(k) + "_ci_low"));
    t.columns.push_back(data_column(std::string(k) + "_ci_high"));
  }
  for (const char* k : kStatNames)
    t.columns.push_back(data_column(std::string("thesis_") + k + "_outside_ci"));
  t.columns.push_back(data_column("bootstrap_resamples"));
  t.columns.push_back(data_column("bootstrap_seed"));
  t.columns.push_back(data_column("ci_level", kGeneralCsv));
  for (const char* k : kStatNames)
    t.columns.push_back(data_column(std::string(k) + "_test_p", kGeneralCsv));
  for (const char* k : kStatNames) t.columns.push_back(data_column(std::string(k) + "_marked"));
  for (const SeriesBlock& b : blocks) {
    if (!t.rows.empty()) t.breaks.push_back(t.rows.size());
    for (const BinRow& r : b.rows) {
      const ThesisBin& th = r.spec.thesis;
      const auto st = stats(r, b.bootstrap.confidence);
      const bool few = r.ours.count < kMinRuns;
      std::vector<Cell> row;
      Cell count = Cell::number(r.ours.count);
      count.reference = th.tests < 0 ? kUndefined : th.tests;
      row = {std::to_string(b.columns), r.spec.label, count};
      for (const Stat& s : st) {
        Cell c = Cell::estimate(s.ours, s.ci, few ? kFew : Text());
        c.reference = s.thesis;
        c.marked = s.test.marked.value_or(false);
        row.push_back(c);
      }
      row.emplace_back(std::to_string(r.failed));
      // CSV
      const Summary& o = r.ours;
      row.insert(row.end(), {b.scenario, std::to_string(b.columns), r.spec.label,
                             std::to_string(r.spec.min_robots), std::to_string(r.spec.max_robots),
                             std::to_string(o.count),
                             th.tests < 0 ? std::string() : std::to_string(th.tests)});
      for (const Stat& s : st) {
        row.push_back(Cell::number(s.ours));
        row.push_back(Cell::number(s.thesis));
      }
      row.emplace_back(std::to_string(r.failed));
      for (const Stat& s : st) {
        row.push_back(Cell::number(s.ci.low));
        row.push_back(Cell::number(s.ci.high));
      }
      for (const Stat& s : st) row.emplace_back(csv_bool(thesis_outside(s.ci, s.thesis)));
      row.emplace_back(std::to_string(b.bootstrap.resamples));
      row.emplace_back(std::to_string(r.bootstrap_seed));
      row.push_back(Cell::number(b.bootstrap.confidence));
      for (const Stat& s : st) row.push_back(Cell::number(s.test.p));
      for (const Stat& s : st) row.emplace_back(csv_bool(s.test.marked));
      t.rows.push_back(std::move(row));
    }
  }
  const std::string resamples = std::to_string(bo.resamples);
  t.notes.emplace_back(
      pc + " % CI: seeded percentile bootstrap of each statistic (B = " + resamples +
          " resamples of the bin's ratios, seed from the series and bin names). †: a two-sided z "
          "test at 5 % rejects equal values, the variance the sum of ours (from our interval) "
          "and the thesis's, estimated from its # tests and printed percentiles (a sample "
          "p-quantile's p (1 - p) / (n f^2), f the slope between the neighbouring printed "
          "percentiles; the mean's SD = (p90 - p10) / 2.563, as for a normal sample) plus its "
          "rounding. n < 5: fewer than 5 ratios, no interval and no mark. The offset between the "
          "series is measured in experiments/README.md, \"Table 3.2's offset\".",
      pc + "\\,\\% interval: seeded percentile bootstrap ($B = " + resamples +
          "$ resamples, seed from the series and bin names). $^\\dagger$: a two-sided $z$ test at "
          "5\\,\\% rejects equal values, the variance the sum of ours (from our interval) and "
          "the thesis's, estimated from its \\# tests and printed percentiles ($p(1-p)/(n f^2)$, "
          "$f$ the slope between the neighbouring printed percentiles; the mean's SD $= (p_{90} "
          "- p_{10}) / 2.563$) plus its rounding. $n < 5$: fewer than 5 ratios, no interval and "
          "no mark.");
  return t;
}

std::string table31_markdown(std::span<const LevelRow> rows, const std::string& caption_note,
                             const std::string& geometry) {
  return render_markdown(table31(rows, caption_note, geometry));
}
std::string table31_csv(std::span<const LevelRow> rows) { return render_csv(table31(rows)); }
std::string table31_latex(std::span<const LevelRow> rows, const std::string& caption_note,
                          const std::string& geometry) {
  return render_latex(table31(rows, caption_note, kThesisGeometry31, geometry));
}
std::string table32_markdown(std::span<const SeriesBlock> blocks, const std::string& caption_note,
                             const std::string& geometry) {
  return render_markdown(table32(blocks, caption_note, geometry));
}
std::string table32_csv(std::span<const SeriesBlock> blocks) { return render_csv(table32(blocks)); }
std::string table32_latex(std::span<const SeriesBlock> blocks, const std::string& caption_note,
                          const std::string& geometry) {
  return render_latex(table32(blocks, caption_note, kThesisGeometry32, geometry));
}

}  // namespace swarmform::reports
