#pragma once
/// \file tables.hpp
/// Tables 3.1 and 3.2 of the thesis, ours beside the thesis's values, in Markdown, CSV and
/// LaTeX. Aggregation is deterministic: records are filtered and their values sorted before
/// any sum, so the tables do not depend on record order (shards, --jobs, resume).
///
/// Table 3.1 (test levels): Optimal [s] = the optimal baseline's convergence time of the
/// level's reference run; Avg (SD) [s] = mean and sample SD (n - 1) of the local method's
/// convergence times over its CONVERGED runs; Ratio = Avg / Optimal (as in the thesis,
/// 12.71 / 8.08 = 1.57); Converged = converged runs / runs.
/// Table 3.2 (random series): per robot-count bin, the ratio local / optimal of the paired
/// runs in which both converged: # tests, p10, p25, median, p75, p90 (Hyndman-Fan type 7,
/// statistics.hpp) and the mean. Bins are cumulative as in the thesis ("up to 40", ...).
#include <span>
#include <string>
#include <vector>

#include "swarmform/reports/run_record.hpp"
#include "swarmform/reports/statistics.hpp"

namespace swarmform::reports {

/// The thesis's Table 3.1 row of one test level (NaN where unknown).
struct ThesisLevel {
  double optimal_s = kUndefined;  ///< Optimal [s]
  double avg_s = kUndefined;      ///< Avg [s]
  double sd_s = kUndefined;       ///< SD [s]
  double ratio = kUndefined;      ///< Ratio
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
};

/// Aggregates one level from its records (policy "local" runs and the policy "optimal"
/// reference record; other scenarios' records are ignored).
LevelRow summarise_level(const std::string& scenario, const std::string& description,
                         const ThesisLevel& thesis, std::span<const RunRecord> records);

/// The thesis's Table 3.2 row of one bin (tests < 0 and NaN where unknown).
struct ThesisBin {
  int tests = -1;  ///< # tests
  double p10 = kUndefined, p25 = kUndefined, median = kUndefined, p75 = kUndefined,
         p90 = kUndefined, avg = kUndefined;  ///< ratio statistics
};

/// A robot-count bin: runs with min_robots <= n <= max_robots.
struct BinSpec {
  std::string label;   ///< e.g. "up to 40", "100 to 200"
  int min_robots = 1;  ///< inclusive lower bound
  int max_robots = 0;  ///< inclusive upper bound
  ThesisBin thesis;    ///< the thesis's values
};

/// One row of Table 3.2.
struct BinRow {
  BinSpec spec;    ///< the bin
  Summary ours;    ///< statistics of the ratios in the bin
  int failed = 0;  ///< paired runs in the bin without a ratio (a policy did not converge)
};

/// One half of Table 3.2 (one random series).
struct SeriesBlock {
  std::string scenario;      ///< scenario name
  int columns = 0;           ///< n_c
  std::vector<BinRow> rows;  ///< one per bin, in the given order
};

/// Aggregates one random series (its policy "local" paired records) into the given bins.
SeriesBlock summarise_series(const std::string& scenario, int columns,
                             const std::vector<BinSpec>& bins, std::span<const RunRecord> records);

/// Table 3.1 as a GitHub Markdown table (with a caption line).
std::string table31_markdown(std::span<const LevelRow> rows);
/// Table 3.1 as CSV (header + one line per level; empty field for undefined).
std::string table31_csv(std::span<const LevelRow> rows);
/// Table 3.1 as a LaTeX table (booktabs).
std::string table31_latex(std::span<const LevelRow> rows);
/// Table 3.2 as a GitHub Markdown table.
std::string table32_markdown(std::span<const SeriesBlock> blocks);
/// Table 3.2 as CSV.
std::string table32_csv(std::span<const SeriesBlock> blocks);
/// Table 3.2 as a LaTeX table (booktabs).
std::string table32_latex(std::span<const SeriesBlock> blocks);

/// Fixed-point text of x with `decimals` digits, or `missing` when x is NaN/inf.
std::string fixed(double x, int decimals, const std::string& missing = "-");

}  // namespace swarmform::reports
