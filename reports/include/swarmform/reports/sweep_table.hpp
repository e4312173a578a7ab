#pragma once
/// \file sweep_table.hpp
/// The sweep report: one row per grid point of a `swarmform sweep`, from the records
/// that carry swept values (RunRecord::sweep), as a Table (table.hpp): Markdown, CSV, LaTeX, HTML.
///
/// Per grid point (the records with one vector of swept values):
///  - runs: local-policy records (the measured runs; a sweep of an optimal-only scenario counts
///    its optimal records instead), converged: how many of them converged per policy;
///  - convergence time of the local method (its records) and of the optimal baseline (the
///    paired optimal run's time of each local record, or the optimal records themselves),
///    each the mean over the converged runs with its Student t 95 % interval (t_interval);
///  - ratio local / optimal over the pairs where both converged: median, mean and the t interval
///    of the mean;
///  - wall time per policy: mean over the runs of the local simulation's wall time
///    (wall_time_s) and of the optimal one's (paired_wall_time_s, or wall_time_s of optimal
///    records) [s];
///  - robot-steps per second per policy: sum of n x steps over sum of wall time;
///  - peak memory: the largest peak_memory_mb of the point's records [MiB] (see RunRecord:
///    per task with --jobs 1, the process's with more).
/// Rows are in the order of the swept values (numerically, first key slowest). Every value
/// depends only on the set of records, except the wall-time, rate and memory columns.
#include <span>
#include <string>
#include <vector>

#include "swarmform/reports/run_record.hpp"
#include "swarmform/reports/statistics.hpp"
#include "swarmform/reports/table.hpp"

namespace swarmform::reports {

/// One grid point's statistics (NaN where undefined, e.g. no converged run).
struct SweepRow {
  std::vector<double> values;          ///< the swept values, in the order of SweepTable::keys
  int runs = 0;                        ///< measured runs
  int n_min = 0, n_max = 0;            ///< robot counts of the runs
  int converged_local = 0;             ///< local runs that converged
  int optimal_runs = 0;                ///< optimal runs (paired or optimal records)
  int converged_optimal = 0;           ///< of which converged
  double local_mean_s = kUndefined;    ///< mean convergence time, local [s]
  Interval local_ci;                   ///< its Student t interval [s]
  double optimal_mean_s = kUndefined;  ///< mean convergence time, optimal [s]
  Interval optimal_ci;                 ///< its Student t interval [s]
  int ratios = 0;                      ///< pairs with a ratio
  double ratio_median = kUndefined;    ///< median ratio local / optimal
  double ratio_mean = kUndefined;      ///< mean ratio
  Interval ratio_ci;                   ///< t interval of the mean ratio
  double local_wall_s = kUndefined;    ///< mean wall time of a local simulation [s]
  double optimal_wall_s = kUndefined;  ///< mean wall time of an optimal simulation [s]
  double local_robot_steps_per_s = kUndefined;    ///< local: sum n steps / sum wall
  double optimal_robot_steps_per_s = kUndefined;  ///< optimal: sum n steps / sum wall
  double peak_memory_mb = kUndefined;             ///< largest peak_memory_mb [MiB]
};

/// The sweep report of one campaign.
struct SweepTable {
  std::vector<std::string> keys;  ///< swept keys as given to --set (first columns)
  std::vector<SweepRow> rows;     ///< one per grid point, in swept-value order
  double confidence = 0.95;       ///< level of the intervals
};

/// The sweep table of `records` (those without swept values are ignored; the keys are taken in
/// first-seen order). Empty rows when no record was swept.
SweepTable summarise_sweep(std::span<const RunRecord> records, double confidence = 0.95);

/// The sweep table as a Table (table.hpp): a caption naming the swept keys and their values
/// (ending with `caption_note` when not empty); the keys, Runs, Converged local / optimal, the
/// two mean convergence times and the mean ratio each with its interval inline (LaTeX: on a
/// second line), the median ratio, wall times, robot-steps/s (Markdown and HTML only) and
/// peak memory; the CSV columns below (CSV only). LaTeX: booktabs, label tab:sweep.
Table sweep_table(const SweepTable& table, const std::string& caption_note = {});
/// render_markdown(sweep_table(table, caption_note)).
std::string sweep_markdown(const SweepTable& table, const std::string& caption_note = {});
/// render_csv(sweep_table(table)): the keys (as given), then runs, n_min, n_max, converged_local, optimal_runs,
/// converged_optimal, local_mean_s, local_ci_low_s, local_ci_high_s, optimal_mean_s,
/// optimal_ci_low_s, optimal_ci_high_s, ratios, ratio_median, ratio_mean, ratio_ci_low,
/// ratio_ci_high, local_wall_s, optimal_wall_s, local_robot_steps_per_s,
/// optimal_robot_steps_per_s, peak_memory_mb, ci_level. Numbers in shortest round-trip form.
std::string sweep_csv(const SweepTable& table);
/// render_latex(sweep_table(table, caption_note)).
std::string sweep_latex(const SweepTable& table, const std::string& caption_note = {});

}  // namespace swarmform::reports
