#pragma once
/// \file tables.hpp
/// Tables 3.1 and 3.2 of the thesis, ours beside the thesis's values, as Table values (table.hpp)
/// rendered to Markdown, CSV, LaTeX and HTML. Aggregation is deterministic: records are filtered and their values sorted before
/// any sum, so the tables do not depend on record order (shards, --jobs, resume).
///
/// Table 3.1 (test levels): Optimal [s] = the optimal baseline's convergence time of the
/// level's reference run; Avg (SD) [s] = mean and sample SD (n - 1) of the local method's
/// convergence times over its CONVERGED runs; Ratio = Avg / Optimal (as in the thesis,
/// 12.71 / 8.08 = 1.57); Converged = converged runs / runs.
/// Table 3.2 (random series): per robot-count bin, the ratio local / optimal of the paired
/// runs in which both converged: # tests, p10, p25, median, p75, p90 (Hyndman-Fan type 7,
/// statistics.hpp) and the mean. Bins are cumulative as in the thesis ("up to 40", ...).
///
/// Uncertainty, on every cell we measure:
///  - Table 3.1: a Student t interval (default 95 %) of Avg over the converged runs; the
///    interval of Ratio is that interval divided by Optimal, because Optimal is ONE
///    deterministic reference run (it has no sampling error of its own); a two-sided Welch
///    t-test of our mean against the thesis's mean and SD (thesis n = ThesisLevel::runs = 30,
///    ours n = converged runs) gives the p-value.
///  - Table 3.2: seeded percentile-bootstrap intervals (statistics.hpp, bootstrap_summary) of
///    p10, p25, median, p75, p90 and the mean of each bin; the seed is derived from
///    BootstrapOptions::seed, the series name and the bin label, so the table is deterministic.
///  - A cell from fewer than kMinRuns (5) runs gets no interval and no mark ("n < 5"): a
///    replay of one run prints neither.
///  - Marks: a thesis value is marked ("†" after it in Markdown, "$^\dagger$" in
///    LaTeX, a true/false `*_marked` CSV column) only when a two-sample test at kMarkAlpha
///    (5 %) rejects "ours and the thesis's estimate the same quantity", because the thesis's
///    value is a sample too (asking only whether it lies inside our interval marks about one
///    cell in six of a perfect reproduction). Table 3.1: Welch's test on Avg with the thesis's
///    n = 30 and printed SD; on Ratio the same with each sample divided by its Optimal
///    (ours: sd / optimal_s; the thesis's: sd_s / optimal_s). Table 3.2: a z test of the
///    difference (bin_cell_test) with the thesis's standard error estimated from its count
///    per bin and printed percentiles (thesis_bin_se) and ours from our bootstrap interval.
///    Every caption states how many cells are marked, of how many tested.
///  - The older "thesis value outside our interval" booleans stay in the CSV
///    (`thesis_*_outside_ci`); the thesis prints two decimals, so its value stands for
///    [v - 0.005, v + 0.005]: it is "outside" only when that whole range misses our interval.
/// Captions end with an optional free-text note (e.g. "rules: engine"), empty by default.
///
/// CSV columns. Table 3.1 (table31_csv), the original twelve first, unchanged:
///   level, description, optimal_s, thesis_optimal_s, avg_s, sd_s, thesis_avg_s, thesis_sd_s,
///   ratio, thesis_ratio, converged, runs,
/// then: avg_ci_low_s, avg_ci_high_s (Student t interval of avg_s [s]), ratio_ci_low,
///   ratio_ci_high (that interval / optimal_s), thesis_avg_outside_ci, thesis_ratio_outside_ci
///   (true / false / empty), welch_t, welch_dof, welch_p (ours vs the thesis's), ci_level
///   (e.g. 0.95), then ratio_welch_p (the Ratio test), avg_marked, ratio_marked (the marks,
///   true / false / empty when untested).
/// Table 3.2 (table32_csv), the original twenty first, unchanged:
///   series, columns, bin, min_robots, max_robots, tests, thesis_tests, p10, thesis_p10, p25,
///   thesis_p25, median, thesis_median, p75, thesis_p75, p90, thesis_p90, avg, thesis_avg,
///   failed,
/// then: S_ci_low, S_ci_high for S in p10, p25, median, p75, p90, avg (bootstrap interval),
///   thesis_S_outside_ci for the same S (true / false / empty), bootstrap_resamples,
///   bootstrap_seed (the derived seed of this bin, decimal), ci_level, then S_test_p (the
///   two-sided p of bin_cell_test) and S_marked (true / false / empty) for the same S.
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "swarmform/reports/run_record.hpp"
#include "swarmform/reports/statistics.hpp"
#include "swarmform/reports/table.hpp"

namespace swarmform::reports {

/// The thesis's Table 3.1 row of one test level (NaN where unknown).
struct ThesisLevel {
  double optimal_s = kUndefined;  ///< Optimal [s]
  double avg_s = kUndefined;      ///< Avg [s]
  double sd_s = kUndefined;       ///< SD [s]
  double ratio = kUndefined;      ///< Ratio
  int runs = 30;                  ///< runs behind avg_s and sd_s (the caption of Table 3.1: 30)
};

/// One row of Table 3.1.
struct LevelRow {
  std::string scenario;           ///< scenario name
  std::string description;        ///< e.g. "41 robots joining mainly sideways"
  ThesisLevel thesis;             ///< the thesis's values
  double optimal_s = kUndefined;  ///< our optimal reference time [s] (NaN if it failed)
  int runs = 0;                   ///< local runs recorded
  int converged = 0;              ///< ... of which converged
  double avg_s = kUndefined;      ///< mean local convergence time over converged runs [s]
  double sd_s = kUndefined;       ///< sample SD of the same [s]
  double ratio = kUndefined;      ///< avg_s / optimal_s
  double confidence = 0.95;       ///< level of the intervals below, (0, 1)
  Interval avg_ci;                ///< Student t interval of avg_s [s]; undefined if < 2 converged
  Interval ratio_ci;              ///< avg_ci / optimal_s (optimal_s is one deterministic run)
  WelchResult welch;              ///< Welch t-test, ours (converged runs) vs thesis (thesis.runs)
  WelchResult ratio_welch;        ///< the same on Ratio: each sample divided by its own Optimal
};

/// Fewest runs behind a cell for an interval and a mark; below, the cell prints "n < 5".
inline constexpr int kMinRuns = 5;
/// Level of the tests behind the marks (two-sided).
inline constexpr double kMarkAlpha = 0.05;

/// Table 3.1 marks: whether Welch's test rejects at kMarkAlpha, for Avg and for Ratio; nullopt
/// when untested (fewer than kMinRuns converged runs, or a thesis value unknown).
std::optional<bool> avg_marked(const LevelRow& row);
/// Same for Ratio (LevelRow::ratio_welch).
std::optional<bool> ratio_marked(const LevelRow& row);

/// Aggregates one level from its records (policy "local" runs and the policy "optimal"
/// reference record; other scenarios' records are ignored). `confidence` in (0, 1) is the
/// level of the Student t interval. Throws std::invalid_argument for a bad confidence.
LevelRow summarise_level(const std::string& scenario, const std::string& description,
                         const ThesisLevel& thesis, std::span<const RunRecord> records,
                         double confidence = 0.95);

/// Half a unit of the thesis's last printed digit (Tables 3.1 and 3.2 print two decimals).
inline constexpr double kThesisRounding = 0.005;

/// Whether a thesis value lies outside our interval, allowing for the thesis's rounding: true
/// when [thesis - rounding, thesis + rounding] does not meet [low, high]; nullopt when either
/// is undefined. rounding >= 0 (0 = compare the printed value exactly).
std::optional<bool> thesis_outside(const Interval& ours, double thesis,
                                   double rounding = kThesisRounding);

/// The thesis's Table 3.2 row of one bin (tests < 0 and NaN where unknown).
struct ThesisBin {
  int tests = -1;  ///< # tests
  double p10 = kUndefined, p25 = kUndefined, median = kUndefined, p75 = kUndefined,
         p90 = kUndefined, avg = kUndefined;  ///< ratio statistics
};

/// The statistics of a Table 3.2 row, in column order.
enum class BinStat : unsigned char { P10, P25, Median, P75, P90, Avg };

/// Standard error of the thesis's value of `stat` in one bin, estimated from its count n and
/// printed percentiles: a sample p-quantile has variance p (1 - p) / (n f^2) (asymptotic,
/// e.g. Serfling 1980, 2.3.3), the density f at it taken as the slope between the printed
/// neighbours, f = (p_hi - p_lo) / (Q(p_hi) - Q(p_lo)) (p10: p10-p25; p25: p10-median;
/// median: p25-p75; p75: median-p90; p90: p75-p90); the mean's SE is SD / sqrt(n) with
/// SD = (p90 - p10) / (2 z_0.9), exact for a normal sample. Plus the thesis's rounding, a
/// uniform error of +-0.005 (variance 0.01^2 / 12). NaN when n < kMinRuns or a value used is
/// unknown.
double thesis_bin_se(const ThesisBin& thesis, BinStat stat);

/// Result of bin_cell_test.
struct CellTest {
  double z = kUndefined;       ///< (ours - thesis) / sqrt(se_ours^2 + se_thesis^2)
  double p = kUndefined;       ///< two-sided normal p-value, [0, 1]
  std::optional<bool> marked;  ///< p < kMarkAlpha; nullopt when untested
};

/// Two-sample z test of one Table 3.2 cell: ours (from n_ours ratios) with its standard error
/// taken from our bootstrap interval at `confidence` (width / (2 z_{(1 + confidence) / 2})),
/// against the thesis's value with standard error thesis_se. Untested (NaN, nullopt) when
/// n_ours < kMinRuns, the interval is undefined or thesis_se is NaN.
CellTest bin_cell_test(double ours, const Interval& ours_ci, double confidence, int n_ours,
                       double thesis, double thesis_se);

/// A robot-count bin: runs with min_robots <= n <= max_robots.
struct BinSpec {
  std::string label;   ///< e.g. "up to 40", "100 to 200"
  int min_robots = 1;  ///< inclusive lower bound
  int max_robots = 0;  ///< inclusive upper bound
  ThesisBin thesis;    ///< the thesis's values
};

/// One row of Table 3.2.
struct BinRow {
  BinSpec spec;         ///< the bin
  Summary ours;         ///< statistics of the ratios in the bin
  int failed = 0;       ///< paired runs in the bin without a ratio (a policy did not converge)
  SummaryIntervals ci;  ///< bootstrap intervals of ours' percentiles and mean
  std::uint64_t bootstrap_seed = 0;  ///< seed of this bin's bootstrap (from series and label)
};

/// One half of Table 3.2 (one random series).
struct SeriesBlock {
  std::string scenario;        ///< scenario name
  int columns = 0;             ///< n_c
  std::vector<BinRow> rows;    ///< one per bin, in the given order
  BootstrapOptions bootstrap;  ///< resamples, level and seed salt of the rows' intervals
};

/// Seed of the bootstrap of one bin: derive_seed(salt, name_hash(scenario), name_hash(label)).
std::uint64_t bin_seed(std::uint64_t salt, const std::string& scenario, const std::string& label);

/// Aggregates one random series (its policy "local" paired records) into the given bins, with
/// bootstrap intervals per bin (deterministic: sorted values, seed from bin_seed()).
/// Throws std::invalid_argument when `bootstrap` does not validate.
SeriesBlock summarise_series(const std::string& scenario, int columns,
                             const std::vector<BinSpec>& bins, std::span<const RunRecord> records,
                             const BootstrapOptions& bootstrap = {});

/// The geometry sentence of the captions, computed from the scenarios by the caller
/// (experiments/src/campaign_outputs.cpp); the defaults are the thesis's.
inline constexpr const char* kThesisGeometry31 = "n_c = 10, d = 1.4 m.";
inline constexpr const char* kThesisGeometry31Latex = "$n_c = 10$, $d = 140$ cm.";
inline constexpr const char* kThesisGeometry32 = "d = 1.4 m.";
inline constexpr const char* kThesisGeometry32Latex = "$d = 140$ cm.";

/// Table 3.1 as a Table (table.hpp): a caption (with `geometry`, or `geometry_latex` in LaTeX,
/// and ending with `caption_note` when not empty); the columns Level, Optimal [s] and the
/// thesis's, Avg (SD) [s] with its interval and the thesis's (marked), Ratio likewise, Welch p,
/// Converged, Description; the CSV columns above (CSV only); a legend note for the intervals
/// and the † mark. LaTeX: booktabs, label tab:test-levels, a group header over each value.
Table table31(std::span<const LevelRow> rows, const std::string& caption_note = {},
              const std::string& geometry = kThesisGeometry31,
              const std::string& geometry_latex = kThesisGeometry31Latex);
/// Table 3.2 as a Table: per bin n_c, No. robots, # tests (the thesis's beside), p10, p25,
/// Median, p75, p90, Avg each with its interval and the thesis's value (marked), Failed
/// (Markdown and HTML only); the CSV columns above; a rule between the series; LaTeX stacked
/// ("ours (thesis)", the intervals on a second line), label tab:random.
Table table32(std::span<const SeriesBlock> blocks, const std::string& caption_note = {},
              const std::string& geometry = kThesisGeometry32,
              const std::string& geometry_latex = kThesisGeometry32Latex);

/// render_markdown(table31(rows, caption_note, geometry)).
std::string table31_markdown(std::span<const LevelRow> rows, const std::string& caption_note = {},
                             const std::string& geometry = kThesisGeometry31);
/// render_csv(table31(rows)): header + one line per level; empty field for undefined.
std::string table31_csv(std::span<const LevelRow> rows);
/// render_latex(table31(rows, caption_note, ..., geometry)); `geometry` is LaTeX.
std::string table31_latex(std::span<const LevelRow> rows, const std::string& caption_note = {},
                          const std::string& geometry = kThesisGeometry31Latex);
/// render_markdown(table32(blocks, caption_note, geometry)).
std::string table32_markdown(std::span<const SeriesBlock> blocks,
                             const std::string& caption_note = {},
                             const std::string& geometry = kThesisGeometry32);
/// Markdown fitted to a terminal of `width` columns (UTF-8 code points, >= 40), for printing:
/// prose lines wrap at spaces; a wider table is cut into stacked blocks of columns, each
/// repeating the first `key_columns` columns, its cells padded to align. A column headed
/// "thesis" or "... CI" stays in the block of the column before it (a value with its interval
/// and the thesis's value). Lines already within `width` come out unchanged; the .md files keep
/// the one wide table.
std::string terminal_markdown(std::string_view markdown, std::size_t width = 120,
                              std::size_t key_columns = 2);
/// render_csv(table32(blocks)).
std::string table32_csv(std::span<const SeriesBlock> blocks);
/// render_latex(table32(blocks, caption_note, ..., geometry)); `geometry` is LaTeX.
std::string table32_latex(std::span<const SeriesBlock> blocks, const std::string& caption_note = {},
                          const std::string& geometry = kThesisGeometry32Latex);

}  // namespace swarmform::reports
