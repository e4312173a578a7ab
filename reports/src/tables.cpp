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

// ---------------------------------------------------------------------------------------------
// terminal_markdown (tables.hpp): Table 3.2's lines are ~280 columns wide, which a terminal
// folds into an unreadable mess; the files keep the wide table, the terminal gets blocks.

namespace {
/// Columns a UTF-8 text takes (one per code point; "†" and "±" are one column).
std::size_t columns_of(std::string_view s) {
  std::size_t n = 0;
  for (const char c : s)
    if ((static_cast<unsigned char>(c) & 0xC0) != 0x80) ++n;
  return n;
}

/// The cells of a Markdown table row "| a | b |", trimmed; an escaped "\|" stays in its cell.
std::vector<std::string> row_cells(std::string_view line) {
  std::vector<std::string> cells;
  std::string cur;
  for (std::size_t i = 1; i < line.size(); ++i) {
    if (line[i] == '|' && line[i - 1] != '\\') {
      cells.push_back(cur);
      cur.clear();
    } else {
      cur += line[i];
    }
  }
  if (!cur.empty() && cur.find_first_not_of(' ') != std::string::npos) cells.push_back(cur);
  for (std::string& c : cells) {
    const auto b = c.find_first_not_of(' ');
    const auto e = c.find_last_not_of(' ');
    c = b == std::string::npos ? std::string() : c.substr(b, e - b + 1);
  }
  return cells;
}

bool is_rule_row(const std::vector<std::string>& cells) {
  for (const std::string& c : cells)
    if (c.empty() || c.find_first_not_of("-:") != std::string::npos) return false;
  return !cells.empty();
}

void wrap_prose(std::string_view line, std::size_t width, std::string& out) {
  std::size_t used = 0;
  std::size_t i = 0;
  while (i < line.size()) {
    const std::size_t sp = line.find(' ', i);
    const std::string_view word =
        line.substr(i, sp == std::string_view::npos ? std::string_view::npos : sp - i);
    const std::size_t w = columns_of(word);
    if (used > 0 && used + 1 + w > width) {
      out += '\n';
      used = 0;
    } else if (used > 0) {
      out += ' ';
      ++used;
    }
    out += word;
    used += w;
    if (sp == std::string_view::npos) break;
    i = sp + 1;
  }
  out += '\n';
}

void fit_table(const std::vector<std::string_view>& lines, std::size_t width, std::size_t keys,
               std::string& out) {
  std::size_t widest = 0;
  for (const std::string_view l : lines) widest = std::max(widest, columns_of(l));
  std::vector<std::vector<std::string>> rows;
  for (const std::string_view l : lines) rows.push_back(row_cells(l));
  const std::size_t ncol = rows.front().size();
  bool regular = ncol > keys;
  for (const auto& r : rows) regular = regular && r.size() == ncol;
  if (widest <= width || !regular) {
    for (const std::string_view l : lines) (out += l) += '\n';
    return;
  }
  std::vector<std::size_t> colw(ncol, 3);
  for (const auto& r : rows)
    if (!is_rule_row(r))
      for (std::size_t j = 0; j < ncol; ++j) colw[j] = std::max(colw[j], columns_of(r[j]));
  // Groups of columns that stay together: a value, its interval and the thesis's value.
  std::vector<std::pair<std::size_t, std::size_t>> groups;  // [first, last)
  for (std::size_t j = keys; j < ncol; ++j) {
    const std::string& h = rows.front()[j];
    const bool joins = !groups.empty() && (h == "thesis" || (h.size() >= 2 && h.ends_with("CI")));
    if (joins)
      groups.back().second = j + 1;
    else
      groups.emplace_back(j, j + 1);
  }
  auto span_width = [&](std::size_t a, std::size_t b) {
    std::size_t w = 0;
    for (std::size_t j = a; j < b; ++j) w += colw[j] + 3;  // "| " + cell + " "
    return w;
  };
  const std::size_t key_w = span_width(0, keys) + 1;  // + the closing "|"
  std::size_t g = 0;
  bool first_block = true;
  while (g < groups.size()) {
    std::size_t end = g + 1;
    std::size_t w = key_w + span_width(groups[g].first, groups[g].second);
    while (end < groups.size() && w + span_width(groups[end].first, groups[end].second) <= width) {
      w += span_width(groups[end].first, groups[end].second);
      ++end;
    }
    if (!first_block) out += '\n';
    first_block = false;
    std::vector<std::size_t> cols;
    for (std::size_t j = 0; j < keys; ++j) cols.push_back(j);
    for (std::size_t k = g; k < end; ++k)
      for (std::size_t j = groups[k].first; j < groups[k].second; ++j) cols.push_back(j);
    for (const auto& r : rows) {
      const bool rule = is_rule_row(r);
      for (const std::size_t j : cols) {
        const std::size_t cw = columns_of(r[j]);
        if (rule) {
          // Keep the alignment colons, dashes to the column's width.
          const bool right = r[j].back() == ':';
          out += "| ";
          out += std::string(colw[j] - (right ? 1 : 0), '-');
          if (right) out += ':';
          out += ' ';
        } else {
          // Numbers right, labels left, as the rule row says.
          const bool right = rows.size() > 1 && is_rule_row(rows[1]) && rows[1][j].back() == ':';
          out += "| ";
          if (right) out += std::string(colw[j] - cw, ' ');
          out += r[j];
          if (!right) out += std::string(colw[j] - cw, ' ');
          out += ' ';
        }
      }
      out += "|\n";
    }
    g = end;
  }
}
}  // namespace

std::string terminal_markdown(std::string_view markdown, std::size_t width,
                              std::size_t key_columns) {
  width = std::max<std::size_t>(width, 40);
  std::string out;
  std::vector<std::string_view> table;
  std::size_t i = 0;
  auto flush = [&] {
    if (!table.empty()) fit_table(table, width, key_columns, out);
    table.clear();
  };
  while (i < markdown.size()) {
    std::size_t nl = markdown.find('\n', i);
    if (nl == std::string_view::npos) nl = markdown.size();
    const std::string_view line = markdown.substr(i, nl - i);
    if (!line.empty() && line.front() == '|') {
      table.push_back(line);
    } else {
      flush();
      if (columns_of(line) <= width)
        (out += line) += '\n';
      else
        wrap_prose(line, width, out);
    }
    i = nl + 1;
  }
  flush();
  if (!markdown.ends_with('\n') && !out.empty()) out.pop_back();
  return out;
}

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
