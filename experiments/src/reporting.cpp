// Tables, summary and figures of a campaign (see reporting.hpp).
#include "swarmform/experiments/reporting.hpp"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "swarmform/experiments/campaign.hpp"
#include "swarmform/experiments/initial_configuration.hpp"
#include "swarmform/experiments/output_folder.hpp"
#include "swarmform/reports/statistics.hpp"
#include "swarmform/reports/svg.hpp"
#include "swarmform/reports/sweep_table.hpp"
#include "swarmform/reports/tables.hpp"

namespace swarmform::experiments {

using reports::RunRecord;

namespace {

void write_file(const std::filesystem::path& path, const std::string& text, ReportOutputs& out) {
  write_file_atomic(path, text);  // a full disk leaves the old file or none, never a half one
  out.files.push_back(path);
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

}  // namespace

std::string markdown_cell(const std::string& text) {
  std::string o;
  for (const char c : text) {
    if (c == '|' || c == '\\') o += '\\';  // a bare | would end the cell
    if (c == '\n' || c == '\r')
      o += ' ';  // a newline would end the row
    else
      o += c;
  }
  return o;
}

std::string summary_markdown(std::span<const Scenario> scenarios,
                             std::span<const RunRecord> records) {
  std::ostringstream s;
  s << "| Scenario | Policy | Runs | Converged | Time avg (SD) [s] | Optimal avg [s] | Ratio avg | "
       "Description |\n";
  s << "|---|---|---:|---:|---:|---:|---:|---|\n";
  for (const Scenario& sc : scenarios) {
    for (const char* policy : {"optimal", "local"}) {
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
      s << "| " << sc.name << " | " << policy << " | " << runs << " | " << conv << " | "
        << reports::fixed(reports::mean(times), 2) << " (± "
        << reports::fixed(reports::sample_sd(times), 2) << ") | "
        << reports::fixed(reports::mean(opt), 2) << " | " << reports::fixed(reports::mean(ratio), 2)
        << " | " << markdown_cell(sc.description) << " |\n";
    }
  }
  return s.str();
}

namespace {

bool swept(const std::string& name, std::span<const RunRecord> records) {
  return std::any_of(records.begin(), records.end(),
                     [&](const RunRecord& r) { return r.scenario == name && !r.sweep.empty(); });
}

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
  out.sweep_markdown = reports::sweep_markdown(table, opt.caption_note);
  write_file(opt.out / "sweep.md", out.sweep_markdown, out);
  write_file(opt.out / "sweep.csv", reports::sweep_csv(table), out);
  write_file(opt.out / "sweep.tex", reports::sweep_latex(table, opt.caption_note), out);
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
      l += reports::fixed(values[k], 2);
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
      if (r.policy == "local") {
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
  const std::string xl = xkey == "n" ? "robots n" : xkey;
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

ReportOutputs write_reports(std::span<const Scenario> scenarios, std::span<const RunRecord> records,
                            const ReportOptions& opt) {
  ReportOutputs out;
  out.summary_markdown = summary_markdown(scenarios, records);
  write_file(opt.out / "summary.md", out.summary_markdown, out);
  write_sweep_report(scenarios, records, opt, out);

  // Table 3.1.
  const auto levels = feeding(scenarios, ReportTable::Table31);
  std::vector<reports::LevelRow> level_rows;
  for (const Scenario* sc : levels)
    level_rows.push_back(reports::summarise_level(
        sc->name, sc->description, sc->report.thesis_level, records, opt.confidence));
  if (!level_rows.empty()) {
    std::vector<reports::LevelRow> md_rows = level_rows;  // the CSV and LaTeX escape their own way
    for (reports::LevelRow& row : md_rows) row.description = markdown_cell(row.description);
    out.table31_markdown = reports::table31_markdown(md_rows, opt.caption_note);
    write_file(opt.out / "table-3-1.md", out.table31_markdown, out);
    write_file(opt.out / "table-3-1.csv", reports::table31_csv(level_rows), out);
    write_file(opt.out / "table-3-1.tex", reports::table31_latex(level_rows, opt.caption_note),
               out);
  }
  // Table 3.2.
  const auto series = feeding(scenarios, ReportTable::Table32);
  std::vector<reports::SeriesBlock> blocks;
  for (const Scenario* sc : series)
    blocks.push_back(reports::summarise_series(sc->name, sc->formation.columns, sc->report.bins,
                                               records, opt.bootstrap));
  if (!blocks.empty()) {
    out.table32_markdown = reports::table32_markdown(blocks, opt.caption_note);
    write_file(opt.out / "table-3-2.md", out.table32_markdown, out);
    write_file(opt.out / "table-3-2.csv", reports::table32_csv(blocks), out);
    write_file(opt.out / "table-3-2.tex", reports::table32_latex(blocks, opt.caption_note), out);
  }
  if (!opt.figures) return out;

  // Box plots and time-vs-robots per series.
  for (const Scenario* sc : series) {
    std::vector<reports::BoxGroup> groups;
    for (const reports::BinSpec& bin : sc->report.bins) {
      reports::BoxGroup g{bin.label, {}};
      for (const RunRecord& r : records)
        if (r.scenario == sc->name && r.policy == "local" && r.n >= bin.min_robots &&
            r.n <= bin.max_robots && reports::defined(r.ratio))
          g.values.push_back(r.ratio);
      std::sort(g.values.begin(), g.values.end());
      groups.push_back(std::move(g));
    }
    write_file(opt.out / ("fig-3-2-ratio-" + sc->name + ".svg"),
               reports::box_plot_svg("Ratio local / optimal per bin, " + sc->name +
                                         " (box p25-p75, whiskers p10-p90, x = mean)",
                                     "ratio local / optimal", groups),
               out);
  }
  for (const Scenario& sc : scenarios) {
    reports::ScatterSeries local{"local method", "#d62728", {}},
        optimal{"optimal baseline", "#1f77b4", {}};
    for (const RunRecord& r : records) {
      if (r.scenario != sc.name) continue;
      if (r.policy == "local") {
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
      have_run0 |= r.scenario == sc->name && r.policy == "local" && r.run == 0;
    if (have_run0) strips.push_back({sc, row.optimal_s, ""});
  }
  tbb::task_arena arena(effective_jobs(opt.jobs));
  arena.execute([&] {
    tbb::parallel_for(std::size_t{0}, strips.size(), [&](std::size_t k) {
      Strip& st = strips[k];
      const Scenario& sc = *st.sc;
      std::vector<double> at{0.0};
      if (reports::defined(st.optimal_s)) at.push_back(st.optimal_s);
      const SimulationOutput sim = simulate_run(sc, 0, sc.policy, opt.campaign_seed, at);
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
           make_initial_configuration(sc, sc.robot_count(0, seed), seed).initial.positions});
      if (reports::defined(st.optimal_s)) {
        auto p = positions_at(st.optimal_s);
        if (p.empty()) p = sim.final_positions;  // the run ended before the optimal time
        panels.push_back(
            {"local at optimal time t = " + reports::fixed(st.optimal_s, 2) + " s", p});
      }
      panels.push_back(
          {"end (t = " + reports::fixed(sim.result.end_time_s, 2) + " s)", sim.final_positions});
      const FormationDef formation = sc.formation_for(sim.n);
      const int rows = (sim.n + formation.columns - 1) / formation.columns;
      st.svg = reports::snapshots_svg(sc.name + ": " + sc.description, FormationSpace(formation),
                                      rows, sc.simulation.robot_radius_m, panels);
    });
  });
  for (const Strip& st : strips)
    write_file(opt.out / ("fig-3-1-" + st.sc->name + ".svg"), st.svg, out);
  return out;
}

}  // namespace swarmform::experiments
