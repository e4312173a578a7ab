/// `swarmform fill-table`: when the rows fill (experiments/README.md "Row filling"; issue 13's
/// analysis of where the local method's time goes). Runs the runs of a scenario (default the
/// built-in `random-nc10-crowd`) under the local method and the optimal baseline with the
/// seeds of `swarmform run --seed S` (simulate_run), so every t_c is that run's record, and
/// measures with RowFillTimes (row_filling.hpp) the time from which rows 0..k-1 stay full, for
/// four milestones of the local run: half the rows (k = floor(n_r / 2)), all but three, all
/// but two and all but the last row; and the instant from which every robot stands on its place
/// (RowFillTimes::in_place_since: the text end test's t_c; under the engine end test t_c minus it
/// is the time the statuses took to settle). Per bin of the scenario's report (Table 3.2's robot-count
/// bins; one row for all runs without bins): runs, converged pairs, the means of the optimal
/// t_c, of each milestone's time and of the local t_c, and in brackets the mean of each one's
/// ratio to its run's optimal t_c (the records' ratio: with `pairing = "reference"` the
/// scenario's one reference run). A bin that --robots cuts is left out. A milestone's ratio is the ratio the run would have had if
/// everything below had been in place at that instant. Only pairs in which both runs converged
/// count; a milestone is left out for runs with too few rows for it (k < 1). Markdown on
/// stdout; `--csv FILE` writes one line per run and policy; a progress line on stderr unless
/// `--quiet`.
#include <tbb/parallel_for.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "command.hpp"
#include "swarmform/experiments/builtin.hpp"
#include "swarmform/experiments/campaign.hpp"
#include "swarmform/experiments/driver.hpp"
#include "swarmform/experiments/progress.hpp"
#include "swarmform/experiments/row_filling.hpp"

using namespace swarmform;
using namespace swarmform::experiments;

namespace {

struct Args {
  std::string scenario = "random-nc10-crowd";
  std::uint64_t seed = kDefaultCampaignSeed;
  std::string robots;  // "MIN:MAX" ("" = every run)
  std::string rules;   // --rules text|engine ("" = the scenario's)
  int jobs = 2;
  std::string csv;
  bool quiet = false;  // no progress line on stderr
};

constexpr int kMilestones = 4;
const char* const kMilestoneNames[kMilestones] = {"half the rows", "all but 3 rows",
                                                  "all but 2 rows", "all but the last row"};
const char* const kMilestoneCsv[kMilestones] = {"half_s", "all_but_3_s", "all_but_2_s",
                                                "all_but_last_s"};

// Rows 0..k-1 of each milestone for n_r rows (k < 1: the run has too few rows for it).
std::array<int, kMilestones> milestone_rows(int rows) {
  return {rows / 2, rows - 3, rows - 2, rows - 1};
}

struct Measured {
  int n = 0;
  int rows = 0;
  bool converged = false;
  double t_c = NAN;
  std::array<double, kMilestones> since{NAN, NAN, NAN, NAN};
  double in_place = NAN;
};

Measured measure(const Scenario& sc, long run, PolicyKind kind, std::uint64_t seed) {
  RowFillTimes fill(sc.formation_for(sc.robot_count(run, run_seed(sc, run, seed))).columns,
                    sc.simulation.convergence.epsilon_m);
  std::vector<std::uint8_t> part;  // robots taking part (faults); sized once
  const SimulationOutput out =
      simulate_run(sc, run, kind, seed, {}, nullptr, [&](const Simulation& s, const GoalPolicy&) {
        const SwarmState& st = s.state();
        part.resize(st.size());
        for (std::size_t r = 0; r < st.size(); ++r) part[r] = s.takes_part(static_cast<int>(r));
        fill.observe(s.time(), st, &part);
      });
  Measured m;
  m.n = out.n;
  m.rows = fill.rows();
  m.converged = out.result.outcome.converged();
  if (m.converged) m.t_c = out.result.outcome.convergence_time_s;
  const auto ks = milestone_rows(m.rows);
  for (int q = 0; q < kMilestones; ++q) m.since[q] = fill.full_since(ks[q]);
  m.in_place = fill.in_place_since();
  return m;
}

// "MIN:MAX" robots, 1 <= MIN <= MAX <= 100000.
std::pair<int, int> parse_robots(const std::string& text) {
  const std::string what =
      "fill-table: --robots '" + text + "': allowed MIN:MAX with 1 <= MIN <= MAX <= 100000";
  const auto colon = text.find(':');
  if (colon == std::string::npos) throw cli::UsageError(what);
  auto number = [&](const std::string& s) {
    if (s.empty() || s.size() > 6 || s.find_first_not_of("0123456789") != std::string::npos)
      throw cli::UsageError(what);
    return std::stoi(s);
  };
  const int lo = number(text.substr(0, colon)), hi = number(text.substr(colon + 1));
  if (lo < 1 || lo > hi || hi > 100000) throw cli::UsageError(what);
  return {lo, hi};
}

std::string cell(double mean_s, double mean_ratio) {
  if (!std::isfinite(mean_s)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.2f s (%.3f)", mean_s, mean_ratio);
  return buf;
}

int run_table(const Args& a) {
  Scenario sc = resolve_scenario(a.scenario);
  if (!a.rules.empty()) sc = apply_rules_option(std::span<const Scenario>(&sc, 1), a.rules).front();
  int lo = 1, hi = std::numeric_limits<int>::max();
  if (!a.robots.empty()) std::tie(lo, hi) = parse_robots(a.robots);
  struct Job {
    long run;
    PolicyKind kind;
  };
  // The local runs, then their optimal baselines: each run's own (pairing paired, and none:
  // the same configuration), or the scenario's one reference run (pairing reference, Table
  // 3.1: run 0's configuration and seed), as in the records' ratios.
  std::vector<Job> work;
  for (long r = 0; r < sc.runs; ++r) {
    const int n = sc.robot_count(r, run_seed(sc, r, a.seed));
    if (n >= lo && n <= hi) work.push_back({r, PolicyKind::Local});
  }
  if (work.empty())
    throw cli::UsageError("fill-table: no run of '" + sc.name + "' has a robot count in " +
                          a.robots);
  const std::size_t locals = work.size();
  const bool reference = sc.pairing == Pairing::Reference;
  if (reference)
    work.push_back({0, PolicyKind::Optimal});
  else
    for (std::size_t k = 0; k < locals; ++k) work.push_back({work[k].run, PolicyKind::Optimal});
  auto optimal_of = [&](std::size_t k) -> std::size_t { return reference ? locals : locals + k; };
  std::vector<Measured> res(work.size());
  const auto t0 = std::chrono::steady_clock::now();
  ProgressLine progress(static_cast<long>(work.size()), "simulations", a.quiet);
  std::mutex progress_mutex;
  long done = 0;
  run_on_workers(a.jobs, [&] {
    tbb::parallel_for(std::size_t{0}, work.size(), [&](std::size_t k) {
      res[k] = measure(sc, work[k].run, work[k].kind, a.seed);
      std::lock_guard lock(progress_mutex);
      progress.tick(++done);
    });
  });
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  // The report's bins that --robots does not cut (a cut bin's mean would mislead); none left:
  // one row for the runs measured.
  std::vector<reports::BinSpec> bins;
  for (const reports::BinSpec& bin : sc.report.bins)
    if (bin.min_robots >= lo && bin.max_robots <= hi) bins.push_back(bin);
  if (bins.empty()) {
    reports::BinSpec all;
    all.label = "all runs";
    all.min_robots = 1;
    all.max_robots = std::numeric_limits<int>::max();
    bins.push_back(all);
  }
  std::string text;
  char buf[512];
  // Built by concatenation: a scenario's name and rules description have no length limit.
  text += "Row filling `" + sc.name + "` (campaign seed " + std::to_string(a.seed) + ", rules " +
          sc.rules.describe() +
          "): the time from which rows 0..k-1 stay full, mean over the pairs in which both "
          "policies converged; in brackets the mean ratio to the run's optimal t_c (the ratio "
          "the run would have had had it converged then)\n\n| robots | runs | converged | "
          "optimal t_c | ";
  for (const char* m : kMilestoneNames) text += std::string(m) + " | ";
  text += "all in place | local t_c |\n|---|---|---|---|---|---|---|---|---|---|\n";
  for (const reports::BinSpec& bin : bins) {
    long runs = 0;
    // One table cell: the mean of a time over the bin's pairs and of its ratio to the optimal
    // t_c ("-" when no pair has it).
    struct Mean {
      double time = 0.0, ratio = 0.0;
      long count = 0;
      void add(double t, double optimal) {
        if (!std::isfinite(t)) return;
        ++count;
        time += t;
        ratio += t / optimal;
      }
      std::string text() const {
        const double c = static_cast<double>(count);
        return count ? cell(time / c, ratio / c) : std::string("-");
      }
    };
    Mean optimal, local, in_place;
    std::array<Mean, kMilestones> milestone;
    for (std::size_t k = 0; k < locals; ++k) {
      const Measured& l = res[k];
      const Measured& o = res[optimal_of(k)];
      if (l.n < bin.min_robots || l.n > bin.max_robots) continue;
      ++runs;
      if (!l.converged || !o.converged || !(o.t_c > 0.0)) continue;
      optimal.add(o.t_c, o.t_c);
      local.add(l.t_c, o.t_c);
      in_place.add(l.in_place, o.t_c);  // at t_c every robot is on its place (unless faulted)
      const auto ks = milestone_rows(l.rows);
      for (int q = 0; q < kMilestones; ++q)
        if (ks[q] >= 1) milestone[q].add(l.since[q], o.t_c);
    }
    if (runs == 0) continue;
    std::string label = bin.label;
    if (bins.size() == 1 && bin.max_robots == std::numeric_limits<int>::max())
      label = a.robots.empty() ? "all runs" : a.robots;
    text += "| " + label + " | " + std::to_string(runs) + " | " + std::to_string(optimal.count) +
            " | " + optimal.text() + " | ";
    for (const Mean& m : milestone) text += m.text() + " | ";
    text += in_place.text() + " | " + local.text() + " |\n";
  }
  std::snprintf(buf, sizeof buf, "\n%zu simulations, %.0f s wall on %d jobs\n", work.size(), wall,
                a.jobs);
  text += buf;
  if (!a.csv.empty()) {
    std::ofstream f(a.csv);
    f << "run,policy,n,rows,converged,convergence_time_s";
    for (const char* m : kMilestoneCsv) f << ',' << m;
    f << ",in_place_s\n";
    for (std::size_t k = 0; k < work.size(); ++k) {
      const Measured& m = res[k];
      std::snprintf(buf, sizeof buf, "%ld,%s,%d,%d,%s,%.17g", work[k].run, to_string(work[k].kind),
                    m.n, m.rows, m.converged ? "true" : "false", m.t_c);
      f << buf;
      for (double s : m.since) {
        std::snprintf(buf, sizeof buf, ",%.17g", s);
        f << buf;
      }
      std::snprintf(buf, sizeof buf, ",%.17g\n", m.in_place);
      f << buf;
    }
    if (!f) throw std::runtime_error("cannot write " + a.csv);
  }
  cli::write_stdout(text);
  return 0;
}

const cli::CommandRegistration registration{
    "fill-table", [](CLI::App& app) {
      auto* cmd = app.add_subcommand(
          "fill-table",
          "measure when the rows fill from the top (half, all but 3, 2, 1) against the optimal "
          "t_c, per robot-count bin (the experiments/README.md row-filling table)");
      auto a = std::make_shared<Args>();
      cmd->add_option("SCENARIO", a->scenario, "scenario file or built-in name")
          ->capture_default_str();
      cmd->add_option("--seed", a->seed, "campaign seed, as `swarmform run --seed`")
          ->capture_default_str()
          ->check(check_seed_text);
      cmd->add_option("--robots", a->robots,
                      "only the runs with MIN to MAX robots (MIN:MAX, e.g. 101:200)");
      cmd->add_option("--rules", a->rules,
                      "rules profile: text (the printed thesis) or engine (the thesis's engine)");
      cmd->add_option("--jobs", a->jobs, "worker threads, 1 to 1024")
          ->capture_default_str()
          ->check(check_jobs_text);
      cmd->add_option("--csv", a->csv, "write one line per run and policy to this file");
      cmd->add_flag("--quiet", a->quiet, "no progress on stderr");
      cmd->callback([a] { run_table(*a); });
    }};

}  // namespace
