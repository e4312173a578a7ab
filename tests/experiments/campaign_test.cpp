// The batch runner's contract: determinism across --jobs and across shards + merge, resume
// after a kill (stop hook and truncated files) without losing or duplicating a run, records
// round-trip exactly, and clear errors for unusable output folders.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "../support/scratch_dir.hpp"
#include "swarmform/experiments/campaign.hpp"
#include "swarmform/experiments/campaign_command.hpp"
#include "swarmform/experiments/records_io.hpp"
#include "swarmform/experiments/scenario.hpp"

using namespace swarmform::experiments;

namespace reports = swarmform::reports;
namespace fs = std::filesystem;

namespace {

const char* kLevel = R"(name = "mini-level"
description = "12 robots from the sides"
[formation]
columns = 4
[robots]
generator = "regions"
layout_seed = 7
[[robots.region]]
count = 6
centre = [-6.0, 1.0]
size = [3.0, 3.0]
[[robots.region]]
count = 6
centre = [6.0, 1.0]
size = [3.0, 3.0]
[policy]
pairing = "reference"
[simulation]
time_limit_s = 120.0
[runs]
count = 5
quick = 2
[report]
table = "3.1"
thesis_optimal_s = 5.0
)";

const char* kSeries = R"(name = "mini-series"
description = "4 to 12 robots in a disc"
[formation]
columns = 4
[robots]
generator = "disc"
radius_min_m = 3.0
radius_max_m = 6.0
[[robots.strata]]
min = 4
max = 8
runs = 5
[[robots.strata]]
min = 9
max = 12
runs = 3
[policy]
pairing = "paired"
[simulation]
time_limit_s = 120.0
[report]
table = "3.2"
[[report.bins]]
label = "up to 8"
min = 4
max = 8
[[report.bins]]
label = "up to 12"
min = 4
max = 12
)";

std::vector<Scenario> scenarios() {
  return {parse_scenario(kLevel, "mini-level.toml"), parse_scenario(kSeries, "mini-series.toml")};
}

fs::path fresh_dir(const std::string& name) {
  return swarmform::testing::scratch_dir("campaign-" + name);
}

CampaignOptions options(const fs::path& out, int jobs) {
  CampaignOptions o;
  o.out = out;
  o.jobs = jobs;
  o.quiet = true;
  return o;
}

std::string read(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

/// runs.jsonl without wall_time_s, solve_time_s, paired_wall_time_s and peak_memory_mb (the
/// non-deterministic fields).
std::string deterministic_jsonl(const fs::path& dir) {
  std::string out;
  for (const auto& r : read_records(dir / "runs.jsonl").records) {
    auto c = r;
    c.wall_time_s = 0;
    c.solve_time_s = 0;
    if (reports::defined(c.paired_wall_time_s)) c.paired_wall_time_s = 0;
    c.peak_memory_mb = reports::kUndefined;
    out += to_json_line(c) + "\n";
  }
  return out;
}

void expect_same(const std::vector<reports::RunRecord>& a,
                 const std::vector<reports::RunRecord>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k)
    EXPECT_TRUE(reports::same_result(a[k], b[k])) << to_json_line(a[k]) << "\n"
                                                  << to_json_line(b[k]);
}

long line_count(const fs::path& p) {
  const std::string s = read(p);
  return static_cast<long>(std::count(s.begin(), s.end(), '\n'));
}

int drive_into(const fs::path& out, int jobs, const std::string& shard = "") {
  CampaignCommandOptions d;
  d.campaign = options(out, jobs);
  d.shard_text = shard;
  d.figures = false;
  std::ostringstream sink;
  return run_campaign_command(scenarios(), d, sink);
}

}  // namespace

TEST(Campaign, PlanIsCanonicalAndQuickIsASubset) {
  const auto sc = scenarios();
  const auto all = plan_tasks(sc, false), quick = plan_tasks(sc, true);
  ASSERT_EQ(all.size(), 1u + 5u + 8u);  // reference + 5 level runs + 8 series runs
  EXPECT_TRUE(all[0].reference);
  for (std::size_t k = 0; k < all.size(); ++k) EXPECT_EQ(all[k].index, k);
  EXPECT_EQ(quick.size(), 1u + 2u + 2u);  // quick: 2 level runs, 1 per stratum
  EXPECT_NE(run_seed(sc[0], 0, 1), run_seed(sc[0], 1, 1));
  EXPECT_NE(run_seed(sc[0], 0, 1), run_seed(sc[1], 0, 1));
  EXPECT_NE(run_seed(sc[0], 0, 1), run_seed(sc[0], 0, 2));
}

TEST(Campaign, RecordsBitIdenticalAcrossJobs) {
  const fs::path a = fresh_dir("jobs1"), b = fresh_dir("jobs2");
  ASSERT_EQ(drive_into(a, 1), 0);
  ASSERT_EQ(drive_into(b, 2), 0);
  expect_same(read_records(a / "runs.jsonl").records, read_records(b / "runs.jsonl").records);
  EXPECT_EQ(deterministic_jsonl(a), deterministic_jsonl(b));
  for (const char* f : {"table-3-1.md", "table-3-1.csv", "table-3-1.tex", "table-3-2.md",
                        "table-3-2.csv", "table-3-2.tex", "summary.md"})
    EXPECT_EQ(read(a / f), read(b / f)) << f;
  EXPECT_EQ(read_records(a / "runs.jsonl").records.size(), 14u);
}

TEST(Campaign, StepThreadsRule) {
  // floor(jobs / min(runs, jobs)), at least 1 (campaign.hpp).
  EXPECT_EQ(step_threads_for(1, 1), 1);
  EXPECT_EQ(step_threads_for(2, 1), 2);
  EXPECT_EQ(step_threads_for(2, 2), 1);
  EXPECT_EQ(step_threads_for(2, 650), 1);
  EXPECT_EQ(step_threads_for(8, 3), 2);
  EXPECT_EQ(step_threads_for(8, 1), 8);
  EXPECT_EQ(step_threads_for(7, 2), 3);
  EXPECT_EQ(step_threads_for(4, 0), 1);
}

TEST(Campaign, StepThreadShareGrowsAsRunsFinish) {
  StepThreadShare two(2, 2);
  EXPECT_EQ(two.threads(), 1);
  two.run_finished();
  EXPECT_EQ(two.threads(), 2);  // the run left alone gets both workers
  two.run_finished();
  two.run_finished();  // one call too many: never below zero runs
  EXPECT_EQ(two.threads(), 1);  // step_threads_for(2, 0)
  StepThreadShare eight(8, 650);
  for (int k = 0; k < 647; ++k) eight.run_finished();
  EXPECT_EQ(eight.threads(), 2);  // three left: floor(8 / 3)
  eight.run_finished();
  EXPECT_EQ(eight.threads(), 4);
  eight.run_finished();
  EXPECT_EQ(eight.threads(), 8);
}

namespace {
/// Records the step's chunk count at the first step and its largest over the run; the long
/// run's probe holds its simulation at step 2 until the short run's probe has finished, so the
/// short run is over before the long one reaches its first one-second check.
using swarmform::kChunksPerThread;
using swarmform::Simulation;
using swarmform::SimulationResult;
struct ChunkProbe final : RunProbe {
  ChunkProbe(bool waits, std::atomic<bool>& short_done) : waits(waits), short_done(short_done) {}
  bool wants_steps() const override { return true; }
  void step(const Simulation& sim) override {
    if (first == 0) first = sim.step_chunks();
    most = std::max(most, sim.step_chunks());
    if (waits && ++calls == 3)  // t = 0, then after steps 1 and 2
      while (!short_done.load()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  void finish(const Simulation&, const SimulationResult&, ProbeValues& out) override {
    out.emplace_back("first_chunks", static_cast<double>(first));
    out.emplace_back("most_chunks", static_cast<double>(most));
    if (!waits) short_done = true;
  }
  bool waits;
  std::atomic<bool>& short_done;
  std::size_t first = 0, most = 0;
  int calls = 0;
};

/// A one-run scenario of 2,400 robots (above kParallelMinRobots) in a crowded disc, square
/// formation, local policy with `pairing`, `time_limit_s` simulated.
Scenario large_disc(const std::string& name, const std::string& pairing, double time_limit_s) {
  return parse_scenario("name = \"" + name + R"("
[formation]
spacing_m = 1.4
columns = "square"
[robots]
generator = "disc"
count = 2400
radius_min_m = 1.0
radius_max_m = 1.0
fit_radius = true
min_separation_m = 0.8
[policy]
kind = "local"
pairing = ")" + pairing + R"("
[simulation]
time_limit_s = )" + std::to_string(time_limit_s) + R"(
[runs]
count = 1
)",
                        name + ".toml");
}
}  // namespace

TEST(Campaign, RunLeftAloneTakesTheFreedWorkers) {
  // Two 2,400-robot runs on --jobs 2 start on one step thread each; once the short one has
  // finished, the long one re-splits its step over both workers at its next one-second check
  // (StepThreadShare). Its record is the --jobs 1 record.
  const std::vector<Scenario> scs{large_disc("long", "none", 3.0), large_disc("short", "none", 0.5)};
  std::atomic<bool> short_done{false};
  CampaignOptions o = options(fresh_dir("left-alone-2"), 2);
  o.probes.push_back({"chunks", {"first_chunks", "most_chunks"}, [&](const ProbeRun& about) {
                        return std::make_unique<ChunkProbe>(about.scenario.name == "long",
                                                            short_done);
                      }});
  const CampaignResult res = run_campaign(scs, o);
  ASSERT_EQ(res.records.size(), 2u);
  for (const auto& r : res.records) {
    const auto value = [&](const std::string& key) {
      for (const auto& [k, v] : r.probes)
        if (k == key) return v;
      return -1.0;
    };
    EXPECT_EQ(value("first_chunks"), 1.0) << r.scenario;  // two runs: one thread each
    if (r.scenario == "long")
      EXPECT_EQ(value("most_chunks"), 2.0 * kChunksPerThread);  // both threads, 4 chunks each
    else
      EXPECT_EQ(value("most_chunks"), 1.0);
  }
  // The same records without the probe on --jobs 1 and 2.
  const fs::path one = fresh_dir("left-alone-j1"), two = fresh_dir("left-alone-j2");
  run_campaign(scs, options(one, 1));
  run_campaign(scs, options(two, 2));
  EXPECT_EQ(deterministic_jsonl(one), deterministic_jsonl(two));
}

TEST(Campaign, OneLargeRunGivesTheSameRecordOnEveryJobCount) {
  // One paired run of 2,400 robots (above kParallelMinRobots): with --jobs 2 and 3 both of its
  // simulations split the step across the workers (step_threads_for), and the record is the
  // --jobs 1 record. 3 s simulated: the crowd's first contacts and Verlet rebuilds included.
  const Scenario sc = large_disc("one-large", "paired", 3.0);
  std::string first;
  for (int jobs : {1, 2, 3}) {
    const fs::path dir = fresh_dir("one-large-" + std::to_string(jobs));
    run_campaign(std::span<const Scenario>(&sc, 1), options(dir, jobs));
    const std::string records = deterministic_jsonl(dir);
    ASSERT_NE(records.find("\"n\":2400"), std::string::npos) << records;
    if (jobs == 1)
      first = records;
    else
      EXPECT_EQ(records, first) << "--jobs " << jobs;
  }
}

TEST(Campaign, RunOptionReplaysOneRecordExactly) {
  // `--run I` (issue 12's replay, used by the replay commands printed for non-converged runs):
  // the same record as in the full campaign, for a reference-paired level (its reference is
  // computed, not recorded) and for a stratified series.
  const fs::path all = fresh_dir("run-all"), one = fresh_dir("run-one");
  ASSERT_EQ(drive_into(all, 2), 0);
  CampaignCommandOptions d;
  d.campaign = options(one, 1);
  d.campaign.only_run = 2;
  d.figures = false;
  std::ostringstream sink;
  ASSERT_EQ(run_campaign_command(scenarios(), d, sink), 0);
  const auto full = read_records(all / "runs.jsonl").records;
  const auto picked = read_records(one / "runs.jsonl").records;
  ASSERT_EQ(picked.size(), 2u);  // run 2 of the level and of the series
  for (const auto& r : picked) {
    EXPECT_EQ(r.run, 2);
    const auto it = std::find_if(full.begin(), full.end(), [&](const reports::RunRecord& f) {
      return f.scenario == r.scenario && f.policy == r.policy && f.run == r.run;
    });
    ASSERT_NE(it, full.end());
    EXPECT_TRUE(reports::same_result(*it, r)) << to_json_line(*it) << "\n" << to_json_line(r);
  }
}

TEST(Campaign, ShardsPlusMergeEqualOneProcess) {
  const fs::path single = fresh_dir("single"), merged = fresh_dir("merged");
  ASSERT_EQ(drive_into(single, 2), 0);
  std::vector<fs::path> shards;
  for (int k = 1; k <= 3; ++k) {
    shards.push_back(fresh_dir("shard" + std::to_string(k)));
    ASSERT_EQ(drive_into(shards.back(), 1, std::to_string(k) + "/3"), 0);
  }
  // Shards are disjoint and cover the campaign.
  std::size_t total = 0;
  for (const auto& s : shards) total += read_records(s / "runs.jsonl").records.size();
  EXPECT_EQ(total, 14u);
  CampaignCommandOptions d;
  d.campaign = options(merged, 2);
  d.figures = false;
  std::ostringstream sink;
  ASSERT_EQ(merge_shards(shards, scenarios(), d, sink), 0);
  EXPECT_EQ(deterministic_jsonl(single), deterministic_jsonl(merged));
  for (const char* f : {"table-3-1.md", "table-3-1.csv", "table-3-1.tex", "table-3-2.md",
                        "table-3-2.csv", "table-3-2.tex"})
    EXPECT_EQ(read(single / f), read(merged / f)) << f;
}

// A scenario of the campaign without records (quick = 0 under --quick, as level-5 in
// `reproduce --quick`) keeps its table row after shards + merge (found by ci/slurm-one-node).
TEST(Campaign, MergeKeepsAScenarioWithoutRecords) {
  std::string text = kLevel;
  text.replace(text.find("mini-level"), 10, "mini-level-none");
  text.replace(text.find("quick = 2"), 9, "quick = 0");
  const std::vector<Scenario> sc = {parse_scenario(kLevel, "mini-level.toml"),
                                    parse_scenario(text, "mini-level-none.toml")};
  auto drive_quick = [&](const fs::path& out, const std::string& shard) {
    CampaignCommandOptions d;
    d.campaign = options(out, 1);
    d.campaign.quick = true;
    d.shard_text = shard;
    d.figures = false;
    std::ostringstream sink;
    return run_campaign_command(sc, d, sink);
  };
  const fs::path single = fresh_dir("none-single"), merged = fresh_dir("none-merged");
  ASSERT_EQ(drive_quick(single, ""), 0);
  std::vector<fs::path> shards = {fresh_dir("none-shard1"), fresh_dir("none-shard2")};
  ASSERT_EQ(drive_quick(shards[0], "1/2"), 0);
  ASSERT_EQ(drive_quick(shards[1], "2/2"), 0);
  CampaignCommandOptions d;
  d.campaign = options(merged, 1);
  d.figures = false;
  std::ostringstream sink;
  ASSERT_EQ(merge_shards(shards, sc, d, sink), 0);
  EXPECT_NE(read(single / "table-3-1.csv").find("mini-level-none"), std::string::npos);
  for (const char* f : {"table-3-1.md", "table-3-1.csv", "table-3-1.tex"})
    EXPECT_EQ(read(single / f), read(merged / f)) << f;
}

TEST(Campaign, TablesCarryIntervalsAndTheCaptionNote) {
  const fs::path d = fresh_dir("caption");
  CampaignCommandOptions o;
  o.campaign = options(d, 2);
  o.figures = false;
  o.caption_note = "rules: text";
  std::ostringstream printed;
  ASSERT_EQ(run_campaign_command(scenarios(), o, printed), 0);
  const std::string md31 = read(d / "table-3-1.md"), md32 = read(d / "table-3-2.md");
  // The caption's geometry is the scenario's (n_c = 4), and since the mini-level is not the
  // thesis's geometry its thesis columns are "-" with a note saying why.
  EXPECT_EQ(md31.substr(0, md31.find('\n')),
            "Table 3.1: Results of the test levels (ours beside the thesis's). n_c = 4, d = 1.4 m. "
            "†: 0 of 0 tested cells (Welch's two-sample t-test, 5 %). Thesis columns '-' for "
            "mini-level: not the thesis's geometry or protocol (n_c = 4, not 10). rules: text");
  EXPECT_NE(md32.substr(0, md32.find('\n'))
                .find("Thesis columns '-' for mini-series: not the thesis's geometry or protocol "
                      "(robots.radius_min_m = 3 m, not 5 m; robots.radius_max_m = 6 m, not 20 m). "
                      "rules: text"),
            std::string::npos)
      << md32;
  EXPECT_NE(read(d / "table-3-1.tex").find("$n_c = 4$, $d = 140$ cm."), std::string::npos);
  EXPECT_NE(read(d / "table-3-1.tex").find("rules: text}"), std::string::npos);
  EXPECT_NE(read(d / "table-3-2.tex").find("rules: text}"), std::string::npos);
  // 5 level runs all converge: a defined Student t interval on the mini-level's row.
  const std::string csv31 = read(d / "table-3-1.csv");
  EXPECT_NE(csv31.find(",welch_p,ci_level,ratio_welch_p,avg_marked,ratio_marked\n"),
            std::string::npos)
      << csv31;
  EXPECT_EQ(csv31.find(",,,,,,,,,,0.95"), std::string::npos) << csv31;
  EXPECT_NE(md31.find("| mini-level | "), std::string::npos);
  EXPECT_NE(md31.find("95 % CI [s]"), std::string::npos);
  EXPECT_NE(md32.find("B = 2000 resamples"), std::string::npos);
  EXPECT_NE(read(d / "table-3-2.csv").find(",bootstrap_resamples,bootstrap_seed,ci_level,"),
            std::string::npos);
  // What run_campaign_command() prints is what it wrote.
  EXPECT_NE(printed.str().find(md31), std::string::npos);
}

TEST(Campaign, ResumeAfterKillLosesAndDuplicatesNothing) {
  const fs::path full = fresh_dir("full"), killed = fresh_dir("killed");
  const auto sc = scenarios();
  const CampaignResult ref = run_campaign(sc, options(full, 2));
  ASSERT_EQ(ref.records.size(), 14u);

  CampaignOptions o = options(killed, 2);
  o.stop_after_records = 4;  // "killed" after 4 records were written
  const CampaignResult part = run_campaign(sc, o);
  EXPECT_TRUE(part.stopped);
  EXPECT_EQ(read_records(killed / "runs.jsonl").records.size(), 4u);
  EXPECT_EQ(line_count(killed / "runs.csv"), 5);  // header + 4

  o.stop_after_records = -1;
  EXPECT_THROW(run_campaign(sc, o), std::runtime_error);  // records exist: --resume required
  o.resume = true;
  const CampaignResult resumed = run_campaign(sc, o);
  EXPECT_EQ(resumed.reused, 4);
  EXPECT_EQ(resumed.computed, 10);
  expect_same(ref.records, resumed.records);
  EXPECT_EQ(line_count(killed / "runs.jsonl"), 14);  // no duplicates
  EXPECT_EQ(line_count(killed / "runs.csv"), 15);
  EXPECT_EQ(deterministic_jsonl(full), deterministic_jsonl(killed));

  // Resuming a complete campaign computes nothing.
  const CampaignResult again = run_campaign(sc, o);
  EXPECT_EQ(again.computed, 0);
  expect_same(ref.records, again.records);
}

TEST(Campaign, ResumeToleratesATruncatedLastLine) {
  const fs::path full = fresh_dir("trunc-full"), cut = fresh_dir("trunc-cut");
  const auto sc = scenarios();
  const CampaignResult ref = run_campaign(sc, options(full, 1));
  fs::create_directories(cut);
  // A kill in the middle of writing record 7: 6 complete lines and half of the 7th, and a
  // CSV that got one line further than the JSONL.
  const std::string jsonl = read(full / "runs.jsonl"), csv = read(full / "runs.csv");
  std::size_t pos = 0;
  for (int k = 0; k < 6; ++k) pos = jsonl.find('\n', pos) + 1;
  const std::size_t next = jsonl.find('\n', pos);
  std::ofstream(cut / "runs.jsonl", std::ios::binary) << jsonl.substr(0, pos + (next - pos) / 2);
  std::ofstream(cut / "runs.csv", std::ios::binary) << csv;
  CampaignOptions o = options(cut, 2);
  o.resume = true;
  const CampaignResult resumed = run_campaign(sc, o);
  EXPECT_EQ(resumed.reused, 6);
  EXPECT_EQ(resumed.computed, 8);
  expect_same(ref.records, resumed.records);
  EXPECT_EQ(line_count(cut / "runs.jsonl"), 14);
  EXPECT_EQ(line_count(cut / "runs.csv"), 15);
}

TEST(Campaign, CorruptRecordInTheMiddleIsAnError) {
  const fs::path d = fresh_dir("corrupt");
  fs::create_directories(d);
  std::ofstream(d / "runs.jsonl") << "{\"scenario\": 1}\n{}\n";
  try {
    read_records(d / "runs.jsonl");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("runs.jsonl:1: bad record"), std::string::npos)
        << e.what();
  }
}

TEST(Campaign, UnwritableOutputFolder) {
  const fs::path file = fresh_dir("not-a-dir");
  std::ofstream(file) << "x";
  try {
    run_campaign(scenarios(), options(file / "out", 1));
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot create the output folder"), std::string::npos)
        << e.what();
  }
}

TEST(Records, JsonRoundTripIsExact) {
  reports::RunRecord r;
  r.scenario = "a,b\"c";
  r.run = 3;
  r.seed = 18446744073709551615ull;
  r.n = 7;
  r.columns = 4;
  r.policy = "local";
  r.baseline = "row-major";
  r.converged = false;
  r.label = "timeout";
  r.optimal_time_s = 0.1 + 0.2;
  r.deepest_penetration_m = 1e-300;
  const reports::RunRecord back = parse_json_line(to_json_line(r));
  EXPECT_TRUE(reports::same_result(r, back));
  EXPECT_NE(to_json_line(r).find("\"ratio\":null"), std::string::npos);
  EXPECT_NE(to_csv_line(r).find("\"a,b\"\"c\""), std::string::npos);
}
