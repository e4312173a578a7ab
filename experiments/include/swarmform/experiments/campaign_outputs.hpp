#pragma once
/// \file campaign_outputs.hpp
/// From records to the output folder: Table 3.1 and Table 3.2 (table-3-1.{md,csv,tex},
/// table-3-2.{md,csv,tex}) for the scenarios that feed them, a per-scenario summary
/// (summary.md) for any campaign, each table's value as NAME.json for the report page, and the SVG figures:
///  - fig-3-1-LEVEL.svg: initial / at the optimal convergence time / end of the local method's
///    run 0 of each test level (re-simulated deterministically, so identical to its record);
///  - fig-3-2-ratio-SERIES.svg: box plot of the ratio per bin;
///  - fig-time-vs-robots-SERIES.svg: convergence time against robot count, both policies
///    (not for sweep variants: one x value each);
///  - for swept records (a `swarmform sweep`): sweep.{md,csv,tex} (reports/sweep_table.hpp) and
///    fig-sweep-time.svg, fig-sweep-ratio.svg, fig-sweep-wall.svg (log-log when the first
///    swept key is n) against the first swept key.
/// Tables depend only on the set of records (not their order), so a merged sharded campaign
/// gives byte-identical tables. Every table cell we measure carries its uncertainty (Student t
/// intervals and a Welch test in Table 3.1, seeded bootstrap intervals in Table 3.2; see
/// reports/tables.hpp), and the bootstrap is seeded from names, so this still holds.
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "swarmform/core/moving_formation.hpp"
#include "swarmform/experiments/scenario.hpp"
#include "swarmform/reports/run_record.hpp"
#include "swarmform/reports/statistics.hpp"
#include "swarmform/reports/table.hpp"

namespace swarmform::experiments {

/// Where `scenario` leaves the thesis's geometry or protocol, one item each ("d = 2 m, not
/// 1.4 m", "n_c = 5, not 10", "d_F = 3 s, not 2.8 s", ...): spacing 1.4 m; n_c = 10 for Table
/// 3.1, 10 or 4 for Table 3.2 (with the random disc of radius 5-20 m and paired runs); and the
/// Table 2.1 robot, movement and local-method parameters (the defaults of SimulationParams and
/// LocalParams). Empty: the thesis's values may stand beside ours; otherwise the tables print
/// "-" in the thesis columns, the box plots draw no thesis marks, and the caption names what
/// differs. The rules profile is not compared (both profiles are readings of the thesis).
std::vector<std::string> thesis_differences(const Scenario& scenario);

/// Options of write_reports().
struct ReportOptions {
  std::filesystem::path out = "results";  ///< output folder (must exist)
  std::uint64_t campaign_seed = 0;        ///< for re-simulating the snapshot runs
  bool figures = true;                    ///< write the SVG figures
  int jobs = 0;                           ///< threads for the snapshot simulations (0 = all)
  /// Free text appended to every table caption (Markdown caption line, LaTeX \caption), e.g.
  /// "rules: engine" or "rules: text"; empty leaves the captions unchanged.
  std::string caption_note;
  /// When not empty, the first line of every table CSV, as "# NOTE" (a CSV has no caption):
  /// merge --allow-partial's "partial: K of N shards".
  std::string csv_note;
  reports::BootstrapOptions bootstrap;  ///< Table 3.2 bootstrap (resamples, level, seed salt)
  double confidence = 0.95;             ///< level of the Table 3.1 Student t intervals, (0, 1)
};

/// What write_reports() produced.
struct ReportOutputs {
  std::string table31_markdown;  ///< empty when no scenario feeds Table 3.1
  std::string table32_markdown;  ///< empty when no scenario feeds Table 3.2
  std::string summary_markdown;  ///< per-scenario summary (every campaign)
  std::string sweep_markdown;    ///< sweep report; empty unless records are swept
  /// Moving formation / reorganisation table (formation-change.md, also .csv and .tex); empty
  /// unless a scenario
  /// has [motion] or [reorganise].
  std::string change_markdown;
  std::vector<std::filesystem::path> files;  ///< files written, in order
};

/// The x-axis label of a sweep figure: "robots n" for n, else the key with its unit from the
/// key's suffix ("simulation.time_limit_s [s]", "formation.spacing_m [m]"), or the bare key.
std::string sweep_axis_label(const std::string& key);

/// Per-scenario summary, as a table (reports/table.hpp; summary.{md,csv,tex} and the page; the
/// CSV has its numbers as data columns, experiments/REFERENCE.md): runs; converged share with its Wilson 95 %
/// interval; median and p10/p25/p75/p90 of the convergence time over the converged runs, each
/// with a seeded bootstrap 95 % interval (statistics.hpp), "n < 5" instead of an interval below
/// 5 values; mean (SD); the count the times are over ("over 1 converged of 20"); median optimal
/// time; median ratio with its interval over the pairs where both converged (and that count).
reports::Table summary_table(std::span<const Scenario> scenarios,
                             std::span<const reports::RunRecord> records);
/// render_markdown(summary_table(...)): summary.md.
std::string summary_markdown(std::span<const Scenario> scenarios,
                             std::span<const reports::RunRecord> records);

/// Moving formation / reorganisation: per scenario with [motion] or [reorganise]
/// and policy, from the records' FormationChange: runs, changed, settled, lost, median settling
/// time, mean and largest error after settling, largest error moving, median re-convergence of
/// the run and of its paired optimal run (formation-change.{md,csv,tex}; every column in every
/// format).
reports::Table formation_change_table(std::span<const Scenario> scenarios,
                                      std::span<const reports::RunRecord> records);
/// render_markdown(formation_change_table(...)) (formation-change.md); "" when no scenario has
/// [motion] or [reorganise].
std::string formation_change_markdown(std::span<const Scenario> scenarios,
                                      std::span<const reports::RunRecord> records);

/// One run's formation error series for formation_error_svg().
struct FormationErrorRun {
  PolicyKind policy = PolicyKind::Local;                      ///< which policy ran
  double start_s = 0.0;                                       ///< the motion's start [s] (x origin)
  const std::vector<FormationErrorSample>* series = nullptr;  ///< formation_error_series()
};

/// Figure of a moving formation's error against time: mean and largest distance of
/// the robots to their places, per run, from the motion's start (every 5th sample, 0.5 s at the
/// default sensing rate). Used by `swarmform run` (fig-motion-error-NAME.svg) and
/// `swarmform motion-table --svg`.
std::string formation_error_svg(const std::string& title, std::span<const FormationErrorRun> runs);

/// Writes tables, summary and figures for `scenarios` from `records` into options.out.
/// Throws std::runtime_error naming the file when one cannot be written.
ReportOutputs write_reports(std::span<const Scenario> scenarios,
                            std::span<const reports::RunRecord> records,
                            const ReportOptions& options);

}  // namespace swarmform::experiments
