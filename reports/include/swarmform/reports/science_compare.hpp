#pragma once
/// \file science_compare.hpp
/// The science gate: compares the records of a fixed campaign with golden records stored in
/// the repository, so that a change which quietly moves Table 3.1 or 3.2 fails a check.
///
/// Records are deterministic (run_record.hpp), so first every record is compared exactly
/// (same_result: all fields except wall_time_s and solve_time_s). Identical -> pass. When they
/// differ (an intended change, or a bug), each table cell is tested against its golden
/// distribution: a two-sided Mann-Whitney U test (mann_whitney.hpp) of the cell's values (Table
/// 3.1: local convergence times of a level; Table 3.2: local/optimal ratios of a scenario x
/// robot-count bin), and the same test on the 0/1 converged indicator (the U test on binary
/// data is the tie-corrected normal test of two proportions). A cell "moved" when a test has
/// p < alpha AND the median moved by more than min_shift_pct (or the converged share by more
/// than min_converged_shift points): with tens of runs per cell, p alone flags shifts too small
/// to matter, the floor alone flags the run-to-run scatter of a changed trajectory. A cell with
/// one value on each side (a level's deterministic optimal reference run) moves when the floor
/// is exceeded; a cell that appears or vanishes has moved.
#include <span>
#include <string>
#include <vector>

#include "swarmform/reports/run_record.hpp"

namespace swarmform::reports {

/// Which record field a cell tests.
enum class CellMetric { ConvergenceTime, Ratio };

/// One table cell: the records of `scenario` measuring `policy` with min_robots <= n <=
/// max_robots.
struct ScienceCell {
  std::string label;             ///< printed name, e.g. "3.1 level-2" or "3.2 random-nc4 up to 40"
  std::string scenario;          ///< scenario name
  std::string policy = "local";  ///< record policy
  int min_robots = 1;            ///< inclusive
  int max_robots = 1 << 30;      ///< inclusive
  CellMetric metric = CellMetric::Ratio;  ///< field tested (converged runs only)
};

/// Thresholds of the gate.
struct ScienceOptions {
  double alpha = 0.01;               ///< significance level of the U tests, in (0, 1)
  double min_shift_pct = 5.0;        ///< magnitude floor of a median shift [%], >= 0
  double min_converged_shift = 0.1;  ///< magnitude floor of a converged-share change, [0, 1]
  /// Throws std::invalid_argument naming the field when out of range.
  void validate() const;
};

/// The comparison of one cell.
struct CellShift {
  ScienceCell cell;                   ///< the cell
  int golden_runs = 0;                ///< golden records in the cell
  int new_runs = 0;                   ///< new records in the cell
  int golden_values = 0;              ///< ... of which with a defined value (converged)
  int new_values = 0;                 ///< ... of which with a defined value
  double golden_median = kUndefined;  ///< median of the golden values (NaN if none)
  double new_median = kUndefined;     ///< median of the new values (NaN if none)
  double shift_pct = 0.0;        ///< (new_median / golden_median - 1) * 100 [%] (0 if undefined)
  double p = 1.0;                ///< U test of the values (1 if either side has none)
  double converged_shift = 0.0;  ///< new converged share - golden converged share, [-1, 1]
  double converged_p = 1.0;      ///< U test of the converged indicators
  long differing = 0;            ///< records of the cell that differ from their golden twin
  bool moved = false;            ///< see the file note
};

/// The outcome of compare_science().
struct ScienceComparison {
  long records = 0;    ///< golden records
  long differing = 0;  ///< golden records whose new twin differs (same key, not same_result)
  long missing = 0;    ///< golden records without a new twin
  long extra = 0;      ///< new records without a golden twin
  std::vector<CellShift> cells;  ///< one per cell, in the given order
  /// True when every record has an identical twin and none is extra.
  bool identical() const { return differing == 0 && missing == 0 && extra == 0; }
  /// True when some cell moved.
  bool any_moved() const;
};

/// Compares `fresh` with `golden` record by record (key = scenario, policy, run) and cell by
/// cell. Throws std::invalid_argument when the options do not validate.
ScienceComparison compare_science(std::span<const RunRecord> golden,
                                  std::span<const RunRecord> fresh,
                                  std::span<const ScienceCell> cells,
                                  const ScienceOptions& options);

/// A Markdown report: the record counts and a table of the cells (only the cells with a
/// differing record when `changed_only`), moved cells marked.
std::string science_markdown(const ScienceComparison& result, const ScienceOptions& options,
                             bool changed_only = true);

}  // namespace swarmform::reports
