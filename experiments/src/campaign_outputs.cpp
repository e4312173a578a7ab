// Tables, summary and figures of a campaign (see campaign_outputs.hpp).
#include "swarmform/experiments/campaign_outputs.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "swarmform/core/moving_formation.hpp"
#include "swarmform/experiments/campaign.hpp"
#include "swarmform/experiments/initial_configuration.hpp"
#include "swarmform/experiments/output_folder.hpp"
#include "swarmform/experiments/policy_library.hpp"
#include "swarmform/experiments/sweep.hpp"
#include "swarmform/experiments/trace.hpp"
#include "swarmform/reports/statistics.hpp"
#include "swarmform/reports/svg.hpp"
#include "swarmform/reports/sweep_table.hpp"
#include "swarmform/reports/tables.hpp"

namespace swarmform::experiments {

using reports::RunRecord;

namespace {

// The records' name of the policy scenario `sc` measures besides the optimal baseline: the
// local method ("local"), or a plug-in's name@version (core/policy.hpp), as its records say.
std::string measured_policy(const Scenario& sc, std::span<const RunRecord> records) {
  for (const RunRecord& r : records)
    if (r.scenario == sc.name && r.policy != "optimal") return r.policy;
  return "local";
}

void write_file(const std::filesystem::path& path, const std::string& text, ReportOutputs& out) {
  write_file_atomic(path, text);  // a full disk leaves the old file or none, never a half one
  out.files.push_back(path);
}

// A table CSV under ReportOptions::csv_note: the note as a leading "# " line (a CSV has no
// caption; a partial merge must say so in every table).
std::string with_csv_note(const ReportOptions& opt, std::string csv) {
  return opt.csv_note.empty() ? csv : "# " + opt.csv_note + "\n" + csv;
}

std::vector<const Scenario*> feeding(std::span<const Scenario> scenarios, ReportTable table) {
  std::vector<const Scenario*> v;
  for (const Scenario& s : scenarios)
    if (s.report.table == table) v.push_back(&s);
  std::stable_sort(v.begin(), v.end(), [](const Scenario* a, const Scenario* b) {
    return a->report.order != b->report.order ? a->report.order < b->report.order
                                              : a->name < b->name;
  });
  return v;
}

/// Shortest text of a parameter value ("1.4", "0.25").
std::string value_text(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

/// A scenario name as LaTeX text (names are [a-z0-9_.-]: only '_' needs care).
std::string latex_name(const std::string& s) {
  std::string o;
  for (const char c : s) o += c == '_' ? std::string("\\_") : std::string(1, c);
  return o;
}

/// "n_c = 10, d = 1.4 m." when every scenario shares them, else per scenario.
std::string geometry_sentence(const std::vector<const Scenario*>& scs, bool with_columns,
                              bool latex) {
  auto one = [&](const Scenario& sc) {
    const std::string d = latex ? "$d = " + value_text(sc.formation.spacing_m * 100.0) + "$ cm"
                                : "d = " + value_text(sc.formation.spacing_m) + " m";
    const std::string nc = latex ? "$n_c = " + std::to_string(sc.formation.columns) + "$"
                                 : "n_c = " + std::to_string(sc.formation.columns);
    return with_columns ? nc + ", " + d : d;
  };
  std::vector<std::string> distinct;
  for (const Scenario* sc : scs)
    if (std::find(distinct.begin(), distinct.end(), one(*sc)) == distinct.end())
      distinct.push_back(one(*sc));
  if (distinct.size() == 1) return distinct[0] + ".";
  std::string out;
  for (const Scenario* sc : scs)
    out += (out.empty() ? "" : "; ") + (latex ? latex_name(sc->name) : sc->name) + ": " + one(*sc);
  return out + ".";
}

}  // namespace

std::vector<std::string> thesis_differences(const Scenario& sc) {
  std::vector<std::string> d;
  auto differs = [&](const char* what, double ours, double thesis, const char* unit) {
    if (ours != thesis)
      d.push_back(std::string(what) + " = " + value_text(ours) + unit + ", not " +
                  value_text(thesis) + unit);
  };
  differs("d", sc.formation.spacing_m, 1.4, " m");
  if (sc.report.table == ReportTable::Table31 && sc.formation.columns != 10)
    d.push_back("n_c = " + std::to_string(sc.formation.columns) + ", not 10");
  if (sc.report.table == ReportTable::Table32) {
    if (sc.formation.columns != 10 && sc.formation.columns != 4)
      d.push_back("n_c = " + std::to_string(sc.formation.columns) + ", not 10 or 4");
    if (sc.robots.generator != GeneratorKind::Disc) {
      d.push_back("start positions not the random disc");
    } else {
      differs("robots.radius_min_m", sc.robots.radius_min_m, 5.0, " m");
      differs("robots.radius_max_m", sc.robots.radius_max_m, 20.0, " m");
    }
    if (sc.pairing != Pairing::Paired) d.push_back("runs not paired with the optimal baseline");
  }
  // Table 2.1: the defaults of the parameter structs are the thesis's values.
  const SimulationParams s0;
  const SimulationParams& s = sc.simulation;
  differs("simulation.robot_radius_m", s.robot_radius_m, s0.robot_radius_m, " m");
  differs("simulation.physics_rate_hz", s.physics_rate_hz, s0.physics_rate_hz, " Hz");
  differs("simulation.update_period_s", s.update_period_s, s0.update_period_s, " s");
  differs("simulation.sensing_period_s", s.sensing_period_s, s0.sensing_period_s, " s");
  differs("orca time horizon", s.orca.time_horizon_s, s0.orca.time_horizon_s, " s");
  differs("v_max", s.orca.max_speed_mps, s0.orca.max_speed_mps, " m/s");
  differs("V", s.drive.preferred_speed_mps, s0.drive.preferred_speed_mps, " m/s");
  differs("K", s.drive.slowdown_distance_m, s0.drive.slowdown_distance_m, " m");
  differs("T", s.drive.orientation_time_s, s0.drive.orientation_time_s, " s");
  differs("omega_max", s.drive.max_angular_speed_rps, s0.drive.max_angular_speed_rps, " rad/s");
  const local::LocalParams l0;
  const local::LocalParams& l = sc.local;
  differs("V_s/d", l.vision_short_d, l0.vision_short_d, "");
  differs("V_l/d", l.vision_large_d, l0.vision_large_d, "");
  differs("improve distance/d", l.improve_distance_d, l0.improve_distance_d, "");
  differs("d_F", l.delay_full_s, l0.delay_full_s, " s");
  differs("d_U", l.delay_unsure_s, l0.delay_unsure_s, " s");
  differs("d_M", l.delay_strategy_s, l0.delay_strategy_s, " s");
  differs("d_B", l.delay_indicator_s, l0.delay_indicator_s, " s");
  return d;
}

namespace {

/// Fewer values than this get "n < 5" instead of an interval (a bootstrap of 4 values has 256
/// resamples at most and its percentile interval is the sample's range).
constexpr std::size_t kMinIntervalValues = 5;

/// "v [lo, hi]" (2 decimals), "v (n < 5)" or "-" for no values.
reports::Cell with_interval(double v, const reports::Interval& ci, std::size_t n) {
  if (n == 0) return reports::Cell("-");
  return reports::Cell::estimate(v, ci, n < kMinIntervalValues ? "(n < 5)" : "");
}

reports::Column column(const char* name, const char* unit = "",
                       reports::Align align = reports::Align::Right,
                       reports::IntervalLayout interval = reports::IntervalLayout::None) {
  reports::Column c(name, align);
  c.unit = unit;
  c.interval = interval;
  c.formats = reports::kShown;  // Markdown, LaTeX and the page; CSV has data columns of its own
  return c;
}

/// A column shown only in CSV (a number at 4 decimals, or a text), header `key`.
reports::Column data_column(const char* key) {
  reports::Column c(key);
  c.key = key;
  c.formats = reports::kCsv;
  return c;
}

}  // namespace

reports::Table summary_table(std::span<const Scenario> scenarios,
                             std::span<const RunRecord> records) {
  // The statistics of the thesis tables for any scenario: percentiles with seeded bootstrap
  // intervals (as Table 3.2), the converged share with its Wilson interval, and the count the
  // statistics are over (only converged runs have a time, only converged pairs a ratio).
  using reports::Align;
  constexpr auto kInline = reports::IntervalLayout::Inline;
  reports::Table t;
  t.columns = {column("Scenario", "", Align::Left),
               column("Policy", "", Align::Left),
               column("Runs"),
               column("Converged [95 % CI]"),
               column("Time median [95 % CI]", "s", Align::Right, kInline),
               column("Time p10 [95 % CI]", "s", Align::Right, kInline),
               column("Time p25 [95 % CI]", "s", Align::Right, kInline),
               column("Time p75 [95 % CI]", "s", Align::Right, kInline),
               column("Time p90 [95 % CI]", "s", Align::Right, kInline),
               column("Time avg (SD)", "s"),
               column("Times over", "", Align::Left),
               column("Optimal median", "s"),
               column("Ratio median [95 % CI]", "", Align::Right, kInline),
               column("Ratio over", "", Align::Left),
               column("Description", "", Align::Left)};
  // The CSV: the key columns, then the numbers behind the display cells (an undefined
  // number, or an interval not shown (n < 5), is an empty field).
  t.columns[0].key = "scenario";
  t.columns[1].key = "policy";
  t.columns[2].key = "runs";
  for (std::size_t j = 0; j < 3; ++j) t.columns[j].formats = reports::kEvery;
  for (const char* key : {"converged",
                          "converged_ci_low",
                          "converged_ci_high",
                          "time_median_s",
                          "time_median_ci_low_s",
                          "time_median_ci_high_s",
                          "time_p10_s",
                          "time_p10_ci_low_s",
                          "time_p10_ci_high_s",
                          "time_p25_s",
                          "time_p25_ci_low_s",
                          "time_p25_ci_high_s",
                          "time_p75_s",
                          "time_p75_ci_low_s",
                          "time_p75_ci_high_s",
                          "time_p90_s",
                          "time_p90_ci_low_s",
                          "time_p90_ci_high_s",
                          "time_avg_s",
                          "time_sd_s",
                          "times_over",
                          "optimal_median_s",
                          "ratio_median",
                          "ratio_median_ci_low",
                          "ratio_median_ci_high",
                          "ratio_over",
                          "description"})
    t.columns.push_back(data_column(key));
  reports::BootstrapOptions boot;
  boot.resamples = 1000;  // Monte Carlo error of a bound ~3 %: enough for a summary
  for (const Scenario& sc : scenarios) {
    for (const std::string& policy : {std::string("optimal"), measured_policy(sc, records)}) {
      std::vector<double> times, opt, ratio;
      int runs = 0, conv = 0;
      for (const RunRecord& r : records) {
        if (r.scenario != sc.name || r.policy != policy) continue;
        ++runs;
        if (r.converged) {
          ++conv;
          times.push_back(r.convergence_time_s);
        }
        if (reports::defined(r.optimal_time_s)) opt.push_back(r.optimal_time_s);
        if (reports::defined(r.ratio)) ratio.push_back(r.ratio);
      }
      if (runs == 0) continue;
      for (auto* v : {&times, &opt, &ratio}) std::sort(v->begin(), v->end());
      const std::uint64_t salt = reports::name_hash(sc.name) ^ reports::name_hash(policy);
      const reports::Summary ts = reports::summarise(times), q = reports::summarise(ratio);
      const reports::SummaryIntervals tci =
          reports::bootstrap_summary(times, salt ^ reports::name_hash("time"), boot);
      const reports::SummaryIntervals qci =
          reports::bootstrap_summary(ratio, salt ^ reports::name_hash("ratio"), boot);
      const reports::Interval share = reports::wilson_interval(conv, runs, 0.95);
      const std::string share_text = std::to_string(conv) + "/" + std::to_string(runs) + " = " +
                                     reports::fixed(100.0 * conv / runs, 0) + " % [" +
                                     reports::fixed(100.0 * share.low, 0) + ", " +
                                     reports::fixed(100.0 * share.high, 0) + "] %";
      const std::size_t nt = times.size(), nq = ratio.size();
      const auto num = [](double x) { return reports::Cell::number(x); };
      // A value and its interval for the CSV, as with_interval() shows them.
      const auto csv_estimate = [&](std::vector<reports::Cell>& row, double v,
                                    const reports::Interval& ci, std::size_t n) {
        const bool shown = n >= kMinIntervalValues;
        row.push_back(num(n == 0 ? reports::kUndefined : v));
        row.push_back(num(shown ? ci.low : reports::kUndefined));
        row.push_back(num(shown ? ci.high : reports::kUndefined));
      };
      t.rows.push_back(
          {sc.name, policy, std::to_string(runs), share_text,
           with_interval(ts.median, tci.median, nt), with_interval(ts.p10, tci.p10, nt),
           with_interval(ts.p25, tci.p25, nt), with_interval(ts.p75, tci.p75, nt),
           with_interval(ts.p90, tci.p90, nt),
           nt == 0 ? std::string("-")
                   : reports::fixed(reports::mean(times), 2) + " (± " +
                         (nt < 2 ? std::string("n < 2")
                                 : reports::fixed(reports::sample_sd(times), 2)) +
                         ")",
           "over " + std::to_string(nt) + " converged of " + std::to_string(runs),
           opt.empty() ? reports::Cell("-")
                       : reports::Cell::number(reports::percentile_sorted(opt, 0.5)),
           with_interval(q.median, qci.median, nq),
           nq == 0 && sc.pairing == Pairing::None
               ? std::string("-")
               : "over " + std::to_string(nq) + " pairs both converged of " + std::to_string(runs),
           sc.description});
      std::vector<reports::Cell>& row = t.rows.back();
      row.push_back(std::to_string(conv));
      row.push_back(num(share.low));
      row.push_back(num(share.high));
      csv_estimate(row, ts.median, tci.median, nt);
      csv_estimate(row, ts.p10, tci.p10, nt);
      csv_estimate(row, ts.p25, tci.p25, nt);
      csv_estimate(row, ts.p75, tci.p75, nt);
      csv_estimate(row, ts.p90, tci.p90, nt);
      row.push_back(num(nt == 0 ? reports::kUndefined : reports::mean(times)));
      row.push_back(num(nt < 2 ? reports::kUndefined : reports::sample_sd(times)));
      row.push_back(std::to_string(nt));
      row.push_back(num(opt.empty() ? reports::kUndefined : reports::percentile_sorted(opt, 0.5)));
      csv_estimate(row, q.median, qci.median, nq);
      row.push_back(std::to_string(nq));
      row.push_back(sc.description);
    }
  }
  // The records' baseline differs from the file's: say so under the table.
  for (const Scenario& sc : scenarios) {
    if (sc.baseline_note.empty() ||
        (sc.pairing == Pairing::None && sc.policy != PolicyKind::Optimal))
      continue;
    t.notes.emplace_back("Baseline of " + sc.name + ": " + sc.baseline_note + ".");
  }
  return t;
}

std::string summary_markdown(std::span<const Scenario> scenarios,
                             std::span<const RunRecord> records) {
  return reports::render_markdown(summary_table(scenarios, records));
}

reports::Table formation_change_table(std::span<const Scenario> scenarios,
                                      std::span<const RunRecord> records) {
  using reports::Align;
  reports::Table t;
  const auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? reports::kUndefined : reports::percentile_sorted(v, 0.5);
  };
  const auto largest = [](const std::vector<double>& v) {
    return v.empty() ? reports::kUndefined : *std::max_element(v.begin(), v.end());
  };
  const auto digits = [](reports::Column c, int d) {
    c.number.digits = d;
    return c;
  };
  t.columns = {column("Scenario", "", Align::Left),
               column("Change", "", Align::Left),
               column("Policy", "", Align::Left),
               column("Runs"),
               column("Changed"),
               column("Settled"),
               column("Lost"),
               column("Settle median", "s"),
               digits(column("Mean error after settling", "m"), 3),
               digits(column("Largest error after settling", "m"), 3),
               digits(column("Largest error moving", "m"), 3),
               column("Re-convergence median", "s"),
               column("Optimal re-convergence median", "s")};
  // Every column in CSV too, under a key with its unit; a reorganisation's "-" (no settling)
  // stays a text there, an undefined number is an empty field.
  const char* const keys[] = {"scenario",
                              "change",
                              "policy",
                              "runs",
                              "changed",
                              "settled",
                              "lost",
                              "settle_median_s",
                              "settled_mean_error_m",
                              "settled_max_error_m",
                              "moving_max_error_m",
                              "reconvergence_median_s",
                              "optimal_reconvergence_median_s"};
  for (std::size_t j = 0; j < t.columns.size(); ++j) {
    t.columns[j].key = keys[j];
    t.columns[j].formats = reports::kEvery;
  }
  for (const Scenario& sc : scenarios) {
    if (!sc.simulation.motion.any() && !sc.simulation.reorganise.any()) continue;
    for (const std::string& policy : {std::string("optimal"), measured_policy(sc, records)}) {
      int runs = 0, changed = 0, settled = 0, lost = 0;
      std::vector<double> settle, mean_err, max_err, moving, reconv, opt_reconv;
      for (const RunRecord& r : records) {
        if (r.scenario != sc.name || r.policy != policy || !r.change) continue;
        const reports::FormationChange& c = *r.change;
        ++runs;
        if (!reports::defined(c.time_s)) continue;
        ++changed;
        if (reports::defined(c.reconvergence_s)) reconv.push_back(c.reconvergence_s);
        if (reports::defined(c.optimal_reconvergence_s))
          opt_reconv.push_back(c.optimal_reconvergence_s);
        if (c.kind != "motion") continue;
        lost += c.lost ? 1 : 0;
        moving.push_back(c.moving_max_m);
        if (!reports::defined(c.settle_s)) continue;
        ++settled;
        settle.push_back(c.settle_s);
        mean_err.push_back(c.settled_mean_m);
        max_err.push_back(c.settled_max_m);
      }
      if (runs == 0) continue;
      const bool motion = sc.simulation.motion.any();
      // A reorganisation has no settling: "-" (not a missing number).
      const auto cell = [&](double v) {
        return motion ? reports::Cell::number(v) : reports::Cell("-");
      };
      t.rows.push_back({sc.name, motion ? "motion" : "reorganise", policy, std::to_string(runs),
                        std::to_string(changed),
                        motion ? std::to_string(settled) : std::string("-"),
                        motion ? std::to_string(lost) : std::string("-"), cell(median(settle)),
                        cell(reports::mean(mean_err)), cell(largest(max_err)),
                        cell(largest(moving)), reports::Cell::number(median(reconv)),
                        reports::Cell::number(median(opt_reconv))});
    }
  }
  return t;
}

std::string formation_change_markdown(std::span<const Scenario> scenarios,
                                      std::span<const RunRecord> records) {
  const reports::Table t = formation_change_table(scenarios, records);
  // No scenario with [motion] or [reorganise]: no table (not an empty one).
  bool any = false;
  for (const Scenario& sc : scenarios)
    any = any || sc.simulation.motion.any() || sc.simulation.reorganise.any();
  return any ? reports::render_markdown(t) : std::string();
}

namespace {

bool swept(const std::string& name, std::span<const RunRecord> records) {
  return std::any_of(records.begin(), records.end(),
                     [&](const RunRecord& r) { return r.scenario == name && !r.sweep.empty(); });
}

}  // namespace

std::string sweep_axis_label(const std::string& key) {
  if (key == "n") return "robots n";
  // The scenario keys carry their unit as a suffix (scenario.hpp): time_limit_s, spacing_m, ...
  static const std::pair<const char*, const char*> units[] = {
      {"_mps", "m/s"}, {"_rps", "rad/s"}, {"_hz", "Hz"}, {"_s", "s"}, {"_m", "m"}, {"_d", "d"}};
  for (const auto& [suffix, unit] : units) {
    const std::string tail = suffix;
    if (key.size() > tail.size() && key.compare(key.size() - tail.size(), tail.size(), tail) == 0)
      return key + " [" + unit + "]";
  }
  return key;
}

namespace {

/// sweep.{md,csv,tex} and the fig-sweep-*.svg figures of the swept records (issue 10).
void write_sweep_report(std::span<const Scenario> scenarios, std::span<const RunRecord> all,
                        const ReportOptions& opt, ReportOutputs& out) {
  std::vector<RunRecord> records;
  for (const RunRecord& r : all)
    if (!r.sweep.empty() && std::any_of(scenarios.begin(), scenarios.end(),
                                        [&](const Scenario& s) { return s.name == r.scenario; }))
      records.push_back(r);
  if (records.empty()) return;
  const reports::SweepTable table = reports::summarise_sweep(records, opt.confidence);
  // A plug-in's sweep: its "local" columns are the plug-in's; the caption says which.
  std::string note = opt.caption_note;
  for (const RunRecord& r : records)
    if (r.policy != "optimal" && r.policy != "local") {
      note = "The measured policy (the \"local\" columns) is the plug-in " + r.policy + "." +
             (note.empty() ? "" : " " + note);
      break;
    }
  const reports::Table shown = reports::sweep_table(table, note);
  out.sweep_markdown = reports::render_markdown(shown);
  write_file(opt.out / "sweep.md", out.sweep_markdown, out);
  write_file(opt.out / "sweep.csv", with_csv_note(opt, reports::render_csv(shown)), out);
  write_file(opt.out / "sweep.tex", reports::render_latex(shown), out);
  write_file(opt.out / "sweep.json", reports::to_json(shown), out);
  if (!opt.figures) return;

  // x: the first swept key; one series per policy and per combination of the other keys.
  const std::string& xkey = table.keys.front();
  auto value = [](const RunRecord& r, const std::string& k) {
    for (const auto& [key, v] : r.sweep)
      if (key == k) return v;
    return reports::kUndefined;
  };
  auto rest_label = [&](const std::vector<double>& values) {
    std::string l;
    for (std::size_t k = 1; k < table.keys.size(); ++k) {
      l += ", ";
      l += table.keys[k];
      l += " = ";
      l += sweep_value_text(values[k]);  // as the variant holds it: 20, not 20.00
    }
    return l;
  };
  auto same_rest = [&](const std::vector<double>& a, const RunRecord& r) {
    for (std::size_t k = 1; k < table.keys.size(); ++k)
      if (!(value(r, table.keys[k]) == a[k])) return false;
    return true;
  };
  std::vector<std::vector<double>> rests;  // distinct combinations of the other keys
  for (const reports::SweepRow& row : table.rows)
    if (std::none_of(rests.begin(), rests.end(), [&](const std::vector<double>& v) {
          return std::equal(v.begin() + 1, v.end(), row.values.begin() + 1);
        }))
      rests.push_back(row.values);
  const char* palette[][2] = {{"#d62728", "#1f77b4"},
                              {"#ff7f0e", "#2ca02c"},
                              {"#9467bd", "#8c564b"},
                              {"#e377c2", "#17becf"}};
  std::vector<reports::BandSeries> times, ratios, walls;
  for (std::size_t c = 0; c < rests.size(); ++c) {
    const auto& rest = rests[c];
    const auto* col = palette[c % 4];
    reports::BandSeries lt{"local method" + rest_label(rest), col[0], {}, {}},
        ot{"optimal baseline" + rest_label(rest), col[1], {}, {}},
        ra{"ratio local / optimal" + rest_label(rest), col[0], {}, {}},
        lw{"local method" + rest_label(rest), col[0], {}, {}},
        ow{"optimal baseline" + rest_label(rest), col[1], {}, {}};
    for (const RunRecord& r : records) {
      if (!same_rest(rest, r)) continue;
      const double x = value(r, xkey);
      if (r.policy != "optimal") {
        lt.points.emplace_back(x, r.convergence_time_s);
        ra.points.emplace_back(x, r.ratio);
        lw.points.emplace_back(x, r.wall_time_s);
        if (r.paired_steps >= 0) {
          ot.points.emplace_back(x, r.optimal_time_s);
          ow.points.emplace_back(x, r.paired_wall_time_s);
        }
      } else {
        ot.points.emplace_back(x, r.convergence_time_s);
        ow.points.emplace_back(x, r.wall_time_s);
      }
    }
    for (const reports::SweepRow& row : table.rows) {
      if (!std::equal(rest.begin() + 1, rest.end(), row.values.begin() + 1)) continue;
      const double x = row.values.front();
      lt.bands.push_back({x, row.local_mean_s, row.local_ci.low, row.local_ci.high});
      ot.bands.push_back({x, row.optimal_mean_s, row.optimal_ci.low, row.optimal_ci.high});
      ra.bands.push_back({x, row.ratio_mean, row.ratio_ci.low, row.ratio_ci.high});
      // Wall time: the mean line, with the interval of the runs' wall times.
      std::vector<double> lws, ows;
      for (const auto& [px, py] : lw.points)
        if (px == x && reports::defined(py)) lws.push_back(py);
      for (const auto& [px, py] : ow.points)
        if (px == x && reports::defined(py)) ows.push_back(py);
      const reports::Interval li = reports::t_interval(lws, opt.confidence),
                              oi = reports::t_interval(ows, opt.confidence);
      lw.bands.push_back({x, row.local_wall_s, li.low, li.high});
      ow.bands.push_back({x, row.optimal_wall_s, oi.low, oi.high});
    }
    for (auto* v : {&lt, &ot, &ra, &lw, &ow}) std::sort(v->points.begin(), v->points.end());
    times.push_back(std::move(ot));
    times.push_back(std::move(lt));
    ratios.push_back(std::move(ra));
    walls.push_back(std::move(ow));
    walls.push_back(std::move(lw));
  }
  const bool log = xkey == "n";
  const std::string xl = sweep_axis_label(xkey);
  write_file(
      opt.out / "fig-sweep-time.svg",
      reports::band_plot_svg("Convergence time against " + xkey, xl, "convergence time [s]", times),
      out);
  write_file(opt.out / "fig-sweep-ratio.svg",
             reports::band_plot_svg("Ratio local / optimal against " + xkey, xl,
                                    "ratio local / optimal", ratios),
             out);
  write_file(
      opt.out / "fig-sweep-wall.svg",
      reports::band_plot_svg("Wall time per simulation against " + xkey + (log ? " (log-log)" : ""),
                             xl, "wall time [s]", walls, log, log),
      out);
}

}  // namespace

std::string formation_error_svg(const std::string& title, std::span<const FormationErrorRun> runs) {
  const char* const colours[2][2] = {{"#1f77b4", "#aec7e8"}, {"#d62728", "#ff9896"}};
  std::vector<reports::ScatterSeries> plot;
  for (const FormationErrorRun& run : runs) {
    if (run.series == nullptr || run.series->empty()) continue;
    const int p = run.policy != PolicyKind::Optimal ? 0 : 1;
    reports::ScatterSeries mean{
        std::string(to_string(run.policy)) + ": mean error", colours[p][0], {}};
    reports::ScatterSeries max{
        std::string(to_string(run.policy)) + ": max error", colours[p][1], {}};
    // From the motion's start: the convergence before it would set the y axis.
    for (std::size_t q = 0; q < run.series->size(); q += 5) {
      const FormationErrorSample& e = (*run.series)[q];
      if (e.time_s < run.start_s) continue;
      mean.points.emplace_back(e.time_s, e.mean_m);
      max.points.emplace_back(e.time_s, e.max_m);
    }
    plot.push_back(std::move(mean));
    plot.push_back(std::move(max));
  }
  return reports::scatter_svg(title, "t [s] (the run's time, drawn from the start of the motion)",
                              "distance to place [m]", plot);
}

ReportOutputs write_reports(std::span<const Scenario> scenarios, std::span<const RunRecord> records,
                            const ReportOptions& opt) {
  ReportOutputs out;
  reports::Table summary = summary_table(scenarios, records);
  if (!opt.csv_note.empty()) summary.caption = "*" + opt.csv_note + "*";
  out.summary_markdown = reports::render_markdown(summary);
  write_file(opt.out / "summary.md", out.summary_markdown, out);
  write_file(opt.out / "summary.csv", with_csv_note(opt, reports::render_csv(summary)), out);
  write_file(opt.out / "summary.tex", reports::render_latex(summary), out);
  write_file(opt.out / "summary.json", reports::to_json(summary), out);
  write_sweep_report(scenarios, records, opt, out);
  out.change_markdown = formation_change_markdown(scenarios, records);
  if (!out.change_markdown.empty()) {
    const reports::Table change = formation_change_table(scenarios, records);
    write_file(opt.out / "formation-change.md", out.change_markdown, out);
    write_file(opt.out / "formation-change.csv", with_csv_note(opt, reports::render_csv(change)),
               out);
    write_file(opt.out / "formation-change.tex", reports::render_latex(change), out);
  }

  // Thesis columns only for scenarios with the thesis's geometry and protocol; the others get
  // "-" there and a caption note naming what differs.
  auto thesis_note = [](const std::vector<const Scenario*>& scs) {
    std::string note;
    for (const Scenario* sc : scs) {
      if (sc->policy == PolicyKind::Plugin) {  // the caption names the measured plug-in
        std::string which;
        try {
          const PolicyLibrary& lib = load_policy_library(sc->plugin.path);
          which = lib.path.rfind(kBuiltinPolicyPrefix, 0) == 0
                      ? lib.label() + " (the policy interface's table, linked in)"
                      : lib.label() + " (" + lib.path + ", " + lib.hash + ")";
        } catch (const std::exception&) {  // e.g. `merge` elsewhere: the records still name it
          which = "of " + sc->plugin.path;
        }
        if (!note.empty()) note += ' ';
        note += "Measured policy of " + sc->name +
                (sc->plugin.path.rfind(kBuiltinPolicyPrefix, 0) == 0 ? ": the built-in policy "
                                                                     : ": the plug-in ") +
                which + " in place of the local method.";
      }
      const std::vector<std::string> d = thesis_differences(*sc);
      if (d.empty()) continue;
      std::string list;
      for (const std::string& x : d) list += (list.empty() ? "" : "; ") + x;
      if (!note.empty()) note += ' ';
      note.append("Thesis columns '-' for ")
          .append(sc->name)
          .append(": not the thesis's geometry or protocol (")
          .append(list)
          .append(").");
    }
    return note;
  };
  auto with = [](const std::string& a, const std::string& b) {
    return a.empty() ? b : b.empty() ? a : a + " " + b;
  };
  // Table 3.1.
  const auto levels = feeding(scenarios, ReportTable::Table31);
  std::vector<reports::LevelRow> level_rows;
  for (const Scenario* sc : levels)
    level_rows.push_back(reports::summarise_level(
        sc->name, sc->description,
        thesis_differences(*sc).empty() ? sc->report.thesis_level : reports::ThesisLevel{}, records,
        opt.confidence));
  if (!level_rows.empty()) {
    const std::string note31 = with(thesis_note(levels), opt.caption_note);
    const reports::Table t31 =
        reports::table31(level_rows, note31, geometry_sentence(levels, true, false),
                         geometry_sentence(levels, true, true));
    out.table31_markdown = reports::render_markdown(t31);
    write_file(opt.out / "table-3-1.md", out.table31_markdown, out);
    write_file(opt.out / "table-3-1.csv", with_csv_note(opt, reports::render_csv(t31)), out);
    write_file(opt.out / "table-3-1.tex", reports::render_latex(t31), out);
    write_file(opt.out / "table-3-1.json", reports::to_json(t31), out);
  }
  // Table 3.2.
  const auto series = feeding(scenarios, ReportTable::Table32);
  std::vector<reports::SeriesBlock> blocks;
  for (const Scenario* sc : series) {
    std::vector<reports::BinSpec> bins = sc->report.bins;
    if (!thesis_differences(*sc).empty())
      for (reports::BinSpec& b : bins) b.thesis = reports::ThesisBin{};
    blocks.push_back(
        reports::summarise_series(sc->name, sc->formation.columns, bins, records, opt.bootstrap));
  }
  if (!blocks.empty()) {
    const std::string note32 = with(thesis_note(series), opt.caption_note);
    const reports::Table t32 =
        reports::table32(blocks, note32, geometry_sentence(series, false, false),
                         geometry_sentence(series, false, true));
    out.table32_markdown = reports::render_markdown(t32);
    write_file(opt.out / "table-3-2.md", out.table32_markdown, out);
    write_file(opt.out / "table-3-2.csv", with_csv_note(opt, reports::render_csv(t32)), out);
    write_file(opt.out / "table-3-2.tex", reports::render_latex(t32), out);
    write_file(opt.out / "table-3-2.json", reports::to_json(t32), out);
  }
  if (!opt.figures) return out;

  // Box plots and time-vs-robots per series.
  for (const Scenario* sc : series) {
    std::vector<reports::BoxGroup> groups;
    const bool thesis = thesis_differences(*sc).empty();
    for (const reports::BinSpec& bin : sc->report.bins) {
      reports::BoxGroup g{bin.label, {}};
      if (thesis) {
        g.thesis_p10 = bin.thesis.p10;
        g.thesis_p25 = bin.thesis.p25;
        g.thesis_median = bin.thesis.median;
        g.thesis_p75 = bin.thesis.p75;
        g.thesis_p90 = bin.thesis.p90;
        g.thesis_mean = bin.thesis.avg;
      }
      for (const RunRecord& r : records)
        if (r.scenario == sc->name && r.policy != "optimal" && r.n >= bin.min_robots &&
            r.n <= bin.max_robots && reports::defined(r.ratio))
          g.values.push_back(r.ratio);
      std::sort(g.values.begin(), g.values.end());
      groups.push_back(std::move(g));
    }
    write_file(opt.out / ("fig-3-2-ratio-" + sc->name + ".svg"),
               reports::box_plot_svg(
                   "Ratio local / optimal per bin, " + sc->name +
                       " (n_c = " + std::to_string(sc->formation.columns) + ", d = " +
                       value_text(sc->formation.spacing_m) + " m; box p25-p75, whiskers p10-p90)",
                   "robots per test (Table 3.2 bins)", "ratio local / optimal", groups),
               out);
  }
  for (const Scenario& sc : scenarios) {
    reports::ScatterSeries local{"local method", "#d62728", {}},
        optimal{"optimal baseline", "#1f77b4", {}};
    for (const RunRecord& r : records) {
      if (r.scenario != sc.name) continue;
      if (r.policy != "optimal") {
        local.points.emplace_back(r.n, r.convergence_time_s);
        if (sc.pairing == Pairing::Paired) optimal.points.emplace_back(r.n, r.optimal_time_s);
      } else {
        optimal.points.emplace_back(r.n, r.convergence_time_s);
      }
    }
    // A sweep variant has one x value: its figures are the sweep report's (fig-sweep-*.svg).
    if (sc.robots.generator != GeneratorKind::Disc ||
        (local.points.empty() && optimal.points.empty()) || swept(sc.name, records))
      continue;
    std::sort(local.points.begin(), local.points.end());
    std::sort(optimal.points.begin(), optimal.points.end());
    const std::vector<reports::ScatterSeries> both{optimal, local};
    write_file(opt.out / ("fig-time-vs-robots-" + sc.name + ".svg"),
               reports::scatter_svg("Convergence time against robot count, " + sc.name, "robots n",
                                    "convergence time [s]", both),
               out);
  }
  // Figure 3.1 snapshots: local run 0 of every level, at t = 0, t = optimal, end.
  struct Strip {
    const Scenario* sc;
    double optimal_s;
    std::string svg;
  };
  std::vector<Strip> strips;
  for (const Scenario* sc : levels) {
    const reports::LevelRow row =
        reports::summarise_level(sc->name, sc->description, sc->report.thesis_level, records);
    bool have_run0 = false;
    for (const RunRecord& r : records)
      have_run0 |= r.scenario == sc->name && r.policy != "optimal" && r.run == 0;
    if (have_run0) strips.push_back({sc, row.optimal_s, ""});
  }
  // The formation shapes (issue 13) get the same strip for their local run 0, at its paired
  // optimal time: a figure of the mapped places per shape scenario.
  for (const Scenario& sc : scenarios) {
    if (sc.formation.shape == FormationShape::Column) continue;
    for (const RunRecord& r : records)
      if (r.scenario == sc.name && r.policy != "optimal" && r.run == 0) {
        strips.push_back(
            {&sc, sc.pairing == Pairing::Paired ? r.optimal_time_s : reports::kUndefined, ""});
        break;
      }
  }
  run_on_workers(effective_jobs(opt.jobs), [&] {
    tbb::parallel_for(std::size_t{0}, strips.size(), [&](std::size_t k) {
      Strip& st = strips[k];
      const Scenario& sc = *st.sc;
      std::vector<double> at{0.0};
      if (reports::defined(st.optimal_s)) at.push_back(st.optimal_s);
      // Statuses at the snapshot instants (the frames' positions come from the recorder).
      std::vector<std::vector<int>> status_at(at.size());
      std::vector<int> status_end;
      const double half_step = 0.5 / sc.simulation.physics_rate_hz + 1e-9;
      const RunWatch watch = [&](const Simulation& s, const GoalPolicy& p) {
        const int n = static_cast<int>(s.state().size());
        status_end.resize(static_cast<std::size_t>(n));
        for (int r = 0; r < n; ++r) status_end[static_cast<std::size_t>(r)] = status_code(p, r);
        for (std::size_t k = 0; k < at.size(); ++k)
          if (std::abs(s.time() - at[k]) < half_step) status_at[k] = status_end;
      };
      const SimulationOutput sim =
          simulate_run(sc, 0, sc.policy, opt.campaign_seed, {.record_times = at, .watch = watch});
      std::vector<reports::Snapshot> panels;
      const auto& frames = sim.result.trajectory;
      auto positions_at = [&](double t) -> std::vector<Vec2> {
        for (const TrajectoryFrame& f : frames)
          if (std::abs(f.time_s - t) < 0.5 / sc.simulation.physics_rate_hz + 1e-9)
            return f.positions;
        return {};
      };
      const std::uint64_t seed = run_seed(sc, 0, opt.campaign_seed);
      panels.push_back(
          {"initial (t = 0 s)",
           make_initial_configuration(sc, sc.robot_count(0, seed), seed).initial.positions,
           status_at[0]});
      if (reports::defined(st.optimal_s)) {
        auto p = positions_at(st.optimal_s);
        std::vector<int> status = status_at[1];
        if (p.empty()) {  // the run ended before the optimal time
          p = sim.final_positions;
          status = status_end;
        }
        panels.push_back(
            {"local at optimal time t = " + reports::fixed(st.optimal_s, 2) + " s", p, status});
      }
      panels.push_back({"end (t = " + reports::fixed(sim.result.end_time_s, 2) + " s)",
                        sim.final_positions, status_end});
      const FormationDef formation = sc.formation_for(sim.n);
      const int rows = (sim.n + formation.columns - 1) / formation.columns;
      st.svg = reports::snapshots_svg(
          sc.name + ": " + sc.description + " (" + std::to_string(sim.n) + " robots, n_c = " +
              std::to_string(formation.columns) + ", d = " + value_text(formation.spacing_m) +
              " m; " + to_string(sc.policy) + " run 0)",
          FormationSpace(formation), rows, sc.simulation.robot_radius_m, panels);
    });
  });
  for (const Strip& st : strips)
    write_file(opt.out / ("fig-3-1-" + st.sc->name + ".svg"), st.svg, out);
  // Moving formations (issue 13): run 0's formation error against time, for the measured
  // policy and, when paired, the optimal baseline (re-simulated as the snapshots are).
  for (const Scenario& sc : scenarios) {
    if (!sc.simulation.motion.any()) continue;
    bool have_run0 = false;
    for (const RunRecord& r : records) have_run0 |= r.scenario == sc.name && r.run == 0;
    if (!have_run0) continue;
    std::vector<PolicyKind> kinds{sc.policy};
    if (sc.pairing == Pairing::Paired) kinds.push_back(PolicyKind::Optimal);
    std::vector<SimulationOutput> sims(kinds.size());
    run_on_workers(effective_jobs(opt.jobs), [&] {
      tbb::parallel_for(std::size_t{0}, kinds.size(), [&](std::size_t k) {
        sims[k] = simulate_run(sc, 0, kinds[k], opt.campaign_seed);
      });
    });
    std::vector<FormationErrorRun> runs;
    std::vector<std::vector<FormationErrorSample>> series(kinds.size());
    for (std::size_t k = 0; k < kinds.size(); ++k) {
      const double start = moving_formation_summary(sims[k].result.events).start_s;
      series[k] = formation_error_series(sims[k].result.events);
      runs.push_back({kinds[k], std::isfinite(start) ? start : 0.0, &series[k]});
    }
    write_file(
        opt.out / ("fig-motion-error-" + sc.name + ".svg"),
        formation_error_svg(sc.name + ", run 0: formation error (" + sc.description + ")", runs),
        out);
  }
  return out;
}

}  // namespace swarmform::experiments
