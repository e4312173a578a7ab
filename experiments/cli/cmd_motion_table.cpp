/// `swarmform motion-table`: the moving formation's table (issue 13, experiments/README.md
/// "Moving formation"). Runs the runs of a scenario with a [motion] table (default the built-in
/// `moving-formation`) under the local method and the optimal baseline, with the campaign's
/// seeds (simulate_run, default campaign seed 201706), so each run is the record of
/// `swarmform run` for it. Per policy: how many runs started moving (converged first), settled
/// (mean error below the threshold from some time to the motion's end) and lost the formation
/// (never settled, or a robot farther than d/2 from its place after settling); the settling
/// time after the start and the worst one over the changes (start, corners, stop); the mean and
/// largest formation error after settling; the largest error while moving; and the
/// re-convergence time at rest after the motion's end. Markdown on stdout; `--csv FILE` writes
/// one line per run and policy, `--series FILE` run 0's error series (time, mean, max, policy),
/// `--svg FILE` a figure of it (mean and max error against time, both policies).
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "command.hpp"
#include "swarmform/experiments/builtin.hpp"
#include "swarmform/experiments/campaign.hpp"
#include "swarmform/experiments/driver.hpp"
#include "swarmform/experiments/reporting.hpp"
#include "swarmform/reports/statistics.hpp"
#include "swarmform/reports/svg.hpp"

using namespace swarmform;
using namespace swarmform::experiments;

namespace {

struct Args {
  std::string scenario = "moving-formation";
  long runs = 0;  // 0 = the scenario's run count
  int jobs = 2;
  std::string csv, series, svg;
};

struct Measured {
  int n = 0;
  bool moved = false;
  MotionSummary m;
  double reconvergence_s = NAN;  // t_c - motion end, NaN unless converged after the motion
  std::string label;
  std::vector<FormationErrorSample> series;
};

Measured measure(const Scenario& sc, long run, PolicyKind kind, bool keep_series) {
  const SimulationOutput out = simulate_run(sc, run, kind, kDefaultCampaignSeed);
  Measured r;
  r.n = out.n;
  r.m = out.result.motion;
  r.moved = std::isfinite(r.m.start_s);
  r.label = std::string(to_string(out.result.outcome.label));
  if (r.moved && out.result.outcome.converged())
    r.reconvergence_s = out.result.outcome.convergence_time_s - r.m.end_s;
  if (keep_series) r.series = out.result.formation_error;
  return r;
}

std::string fmt(double v, const char* f = "%.2f") {
  if (!std::isfinite(v)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return reports::percentile_sorted(v, 0.5);
}
double largest(const std::vector<double>& v) {
  return v.empty() ? NAN : *std::max_element(v.begin(), v.end());
}

int run_table(const Args& a) {
  const Scenario sc = resolve_scenario(a.scenario);
  if (!sc.simulation.motion.any())
    throw swarmform::cli::UsageError("motion-table: scenario '" + sc.name +
                                     "' has no [motion] table");
  const long runs = a.runs > 0 ? a.runs : sc.runs;
  struct Job {
    long run;
    PolicyKind kind;
  };
  std::vector<Job> work;
  for (long r = 0; r < runs; ++r)
    for (const PolicyKind k : {PolicyKind::Local, PolicyKind::Optimal}) work.push_back({r, k});
  std::vector<Measured> res(work.size());
  const auto t0 = std::chrono::steady_clock::now();
  run_on_workers(a.jobs, [&] {
    tbb::parallel_for(std::size_t{0}, work.size(), [&](std::size_t k) {
      res[k] = measure(sc, work[k].run, work[k].kind, work[k].run == 0);
    });
  });
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const MotionParams& mp = sc.simulation.motion;
  std::printf("Moving formation `%s`: %ld runs, threshold %.2f m, rotation %.1f deg/s",
              sc.name.c_str(), runs, mp.settle_threshold_m, mp.rotation_dps);
  if (!mp.speeds_mps.empty()) std::printf(", first speed %.2f m/s", mp.speeds_mps.front());
  std::printf(
      "\n\n| policy | runs | moved | settled | lost | settle median | max [s] | worst "
      "settle over changes, max [s] | mean error after settling, mean | max [m] | "
      "largest error after settling [m] | largest error moving [m] | re-convergence "
      "at rest, median [s] |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const PolicyKind kind : {PolicyKind::Local, PolicyKind::Optimal}) {
    long n = 0, moved = 0, settled = 0, lost = 0;
    std::vector<double> settle, worst, mean_err, max_err, moving_max, reconv;
    for (std::size_t k = 0; k < work.size(); ++k) {
      if (work[k].kind != kind) continue;
      const Measured& r = res[k];
      ++n;
      if (!r.moved) continue;
      ++moved;
      lost += r.m.lost ? 1 : 0;
      moving_max.push_back(r.m.moving_max_m);
      if (std::isfinite(r.m.settle_s)) {
        ++settled;
        settle.push_back(r.m.settle_s);
        mean_err.push_back(r.m.settled_mean_m);
        max_err.push_back(r.m.settled_max_m);
      }
      if (std::isfinite(r.m.worst_settle_s)) worst.push_back(r.m.worst_settle_s);
      if (std::isfinite(r.reconvergence_s)) reconv.push_back(r.reconvergence_s);
    }
    double mean_of_means = NAN;
    if (!mean_err.empty()) {
      mean_of_means = 0.0;
      for (double v : mean_err) mean_of_means += v / static_cast<double>(mean_err.size());
    }
    std::printf("| %s | %ld | %ld | %ld | %ld | %s | %s | %s | %s | %s | %s | %s | %s |\n",
                to_string(kind), n, moved, settled, lost, fmt(median(settle)).c_str(),
                fmt(largest(settle)).c_str(), fmt(largest(worst)).c_str(),
                fmt(mean_of_means, "%.3f").c_str(), fmt(largest(mean_err), "%.3f").c_str(),
                fmt(largest(max_err), "%.3f").c_str(), fmt(largest(moving_max), "%.3f").c_str(),
                fmt(median(reconv)).c_str());
  }
  std::printf("\n%zu simulations, %.0f s wall on %d jobs\n", work.size(), wall, a.jobs);
  for (std::size_t k = 0; k < work.size(); ++k)
    if (!res[k].moved || res[k].m.lost)
      std::printf("  run %ld (%s, n = %d): %s, %s\n", work[k].run, to_string(work[k].kind),
                  res[k].n, res[k].moved ? "lost its formation" : "never started moving",
                  res[k].label.c_str());
  if (!a.csv.empty()) {
    std::ofstream f(a.csv);
    f << "run,policy,n,moved,settle_s,worst_settle_s,settled_mean_m,settled_max_m,moving_max_m,"
         "lost,reconvergence_s,label\n";
    char buf[512];
    for (std::size_t k = 0; k < work.size(); ++k) {
      const Measured& r = res[k];
      std::snprintf(buf, sizeof buf, "%ld,%s,%d,%d,%.17g,%.17g,%.17g,%.17g,%.17g,%d,%.17g,%s\n",
                    work[k].run, to_string(work[k].kind), r.n, r.moved ? 1 : 0, r.m.settle_s,
                    r.m.worst_settle_s, r.m.settled_mean_m, r.m.settled_max_m, r.m.moving_max_m,
                    r.m.lost ? 1 : 0, r.reconvergence_s, r.label.c_str());
      f << buf;
    }
    if (!f) throw std::runtime_error("cannot write " + a.csv);
  }
  if (!a.svg.empty()) {
    std::vector<FormationErrorRun> runs;
    for (std::size_t k = 0; k < work.size(); ++k)
      if (!res[k].series.empty())
        runs.push_back({work[k].kind, std::isfinite(res[k].m.start_s) ? res[k].m.start_s : 0.0,
                        &res[k].series});
    std::ofstream f(a.svg);
    f << formation_error_svg(sc.name + ", run 0: formation error (motion from convergence)", runs);
    if (!f) throw std::runtime_error("cannot write " + a.svg);
  }
  if (!a.series.empty()) {
    std::ofstream f(a.series);
    f << "policy,time_s,mean_m,max_m\n";
    char buf[256];
    for (std::size_t k = 0; k < work.size(); ++k)
      for (const FormationErrorSample& e : res[k].series) {
        std::snprintf(buf, sizeof buf, "%s,%.6f,%.6f,%.6f\n", to_string(work[k].kind), e.time_s,
                      e.mean_m, e.max_m);
        f << buf;
      }
    if (!f) throw std::runtime_error("cannot write " + a.series);
  }
  return 0;
}

const swarmform::cli::CommandRegistration registration{
    "motion-table", [](CLI::App& app) {
      auto* cmd = app.add_subcommand(
          "motion-table",
          "measure a moving formation's error and settling time (the experiments/README.md "
          "moving-formation table)");
      auto a = std::make_shared<Args>();
      cmd->add_option("SCENARIO", a->scenario, "scenario file or built-in with a [motion] table")
          ->capture_default_str();
      cmd->add_option("--runs", a->runs, "runs (0 = the scenario's count)")->capture_default_str();
      cmd->add_option("--jobs", a->jobs, "worker threads, 1 to 1024")
          ->capture_default_str()
          ->check(swarmform::experiments::check_jobs_text);
      cmd->add_option("--csv", a->csv, "write one line per run and policy to this file");
      cmd->add_option("--series", a->series, "write run 0's formation-error series to this file");
      cmd->add_option("--svg", a->svg, "write a figure of run 0's formation error to this file");
      cmd->callback([a] {
        if (a->runs < 0 || a->runs > 100000)
          throw swarmform::cli::UsageError("motion-table: --runs: allowed [0, 100000]");
        run_table(*a);
        if (std::fflush(stdout) != 0 || std::ferror(stdout))
          throw std::runtime_error("cannot write to stdout");
      });
    }};

}  // namespace
