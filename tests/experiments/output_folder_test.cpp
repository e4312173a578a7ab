// Issue 9: one writer per output folder, a manifest that stops --resume and merge from mixing
// campaigns, --overwrite that leaves no stale output, no half files, and a record reader that
// takes integers only where integers belong.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "../support/scratch_dir.hpp"
#include "swarmform/experiments/campaign.hpp"
#include "swarmform/experiments/campaign_command.hpp"
#include "swarmform/experiments/campaign_outputs.hpp"
#include "swarmform/experiments/output_folder.hpp"
#include "swarmform/experiments/records_io.hpp"
#include "swarmform/experiments/scenario.hpp"

using namespace swarmform::experiments;
namespace fs = std::filesystem;

namespace {

// Two small scenarios (one per thesis table) so a campaign takes well under a second.
const char* kLevel = R"(name = "of-level"
description = "8 robots from the sides"
[formation]
columns = 4
[robots]
generator = "regions"
layout_seed = 7
[[robots.region]]
count = 4
centre = [-5.0, 1.0]
size = [3.0, 3.0]
[[robots.region]]
count = 4
centre = [5.0, 1.0]
size = [3.0, 3.0]
[policy]
pairing = "reference"
[runs]
count = 3
[report]
table = "3.1"
)";

const char* kSeries = R"(name = "of-series"
description = "4 to 6 robots"
[formation]
columns = 4
[robots]
generator = "disc"
radius_min_m = 3.0
radius_max_m = 5.0
[[robots.strata]]
min = 4
max = 6
runs = 3
[report]
table = "3.2"
[[report.bins]]
label = "up to 6"
min = 4
max = 6
)";

std::vector<Scenario> both() {
  return {parse_scenario(kLevel, "of-level.toml"), parse_scenario(kSeries, "of-series.toml")};
}

fs::path fresh_dir(const std::string& name) {
  return swarmform::testing::scratch_dir("of-" + name);
}

std::string read(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

CampaignCommandOptions driver_options(const fs::path& out,
                                      std::uint64_t seed = kDefaultCampaignSeed) {
  CampaignCommandOptions d;
  d.campaign.out = out;
  d.campaign.jobs = 1;
  d.campaign.quiet = true;
  d.campaign.seed = seed;
  d.figures = false;
  return d;
}

int drive_into(const fs::path& out, const std::vector<Scenario>& sc, CampaignCommandOptions d) {
  d.campaign.out = out;
  std::ostringstream sink;
  return run_campaign_command(sc, d, sink);
}

/// The message of the std::runtime_error `f` throws ("" when it does not throw).
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(FolderLock, SecondWriterInAnotherProcessFailsNamingPidAndHost) {
  const fs::path d = fresh_dir("lock");
  fs::create_directories(d);
  const std::string parent_pid = "pid " + std::to_string(getpid()) + " on host ";
  {
    const FolderLock held(d);
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {  // the second writer: must be refused at once, naming the holder
      int status = 3;
      try {
        const FolderLock second(d);
        status = 1;
      } catch (const std::runtime_error& e) {
        status = std::string(e.what()).find(parent_pid) != std::string::npos ? 0 : 2;
      }
      _exit(status);
    }
    int status = -1;
    ASSERT_EQ(waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 0) << "1: not refused, 2: message without pid and host";
  }
  // Released with its owner: the next writer gets it.
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    try {
      const FolderLock again(d);
      _exit(0);
    } catch (...) {
      _exit(1);
    }
  }
  int status = -1;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
}

TEST(FolderLock, CampaignAndMergeTakeTheLock) {
  const fs::path d = fresh_dir("lock-drive"), shard = fresh_dir("lock-shard");
  ASSERT_EQ(drive_into(shard, both(), driver_options(shard)), 0);
  fs::create_directories(d);
  const FolderLock held(d);  // another open file description: conflicts even in one process
  EXPECT_NE(error_of([&] { drive_into(d, both(), driver_options(d)); }).find("is in use by"),
            std::string::npos);
  std::ostringstream sink;
  const std::vector<fs::path> shards{shard};
  EXPECT_NE(
      error_of([&] { merge_shards(shards, both(), driver_options(d), sink); }).find("is in use by"),
      std::string::npos);
  EXPECT_FALSE(fs::exists(d / "runs.jsonl"));  // refused before writing anything
  // A shard still being written is not merged half-done.
  const fs::path other = fresh_dir("lock-other");
  const FolderLock writing(shard);
  const std::string e =
      error_of([&] { merge_shards(shards, both(), driver_options(other), sink); });
  EXPECT_NE(e.find("input folder '" + shard.string() + "' is in use by"), std::string::npos) << e;
}

TEST(Manifest, RecordsTheCampaignIdentity) {
  const fs::path d = fresh_dir("manifest");
  CampaignCommandOptions o = driver_options(d, 42);
  o.campaign.command_line = {"swarmform", "run", "x"};
  ASSERT_EQ(drive_into(d, both(), o), 0);
  const auto m = read_manifest(d);
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ(m->campaign_seed, 42u);
  EXPECT_EQ(m->shard, "1/1");
  EXPECT_EQ(m->command_line, o.campaign.command_line);
  ASSERT_EQ(m->scenarios.size(), 2u);
  EXPECT_EQ(m->scenarios[0].name, "of-level");
  EXPECT_EQ(m->scenarios[0].text, kLevel);
  EXPECT_EQ(m->scenarios[0].hash, scenario_hash(kLevel));
  EXPECT_FALSE(m->version.empty());
  EXPECT_FALSE(m->git_commit.empty());
  EXPECT_FALSE(m->build_type.empty());
  EXPECT_FALSE(m->cpu_model.empty());
  EXPECT_FALSE(m->start_time.empty());
  EXPECT_FALSE(m->end_time.empty());
  // Records carry the campaign seed.
  for (const auto& r : read_records(d / "runs.jsonl").records) EXPECT_EQ(r.campaign_seed, 42u);
  EXPECT_NE(read(d / "runs.csv").find(",solve_time_s,campaign_seed,steps,"), std::string::npos);
  EXPECT_NE(read(d / "runs.csv").find(",peak_memory_mb,replay\n"), std::string::npos);
}

TEST(Manifest, ResumeWithAnotherSeedIsAnError) {
  const fs::path d = fresh_dir("resume-seed");
  ASSERT_EQ(drive_into(d, both(), driver_options(d, 1)), 0);
  CampaignCommandOptions o = driver_options(d, 2);
  o.campaign.resume = true;
  const std::string e = error_of([&] { drive_into(d, both(), o); });
  EXPECT_NE(e.find("campaign seed 1"), std::string::npos) << e;
  EXPECT_NE(e.find("seed 2"), std::string::npos) << e;
}

TEST(Manifest, ResumeAfterEditingAScenarioIsAnError) {
  const fs::path d = fresh_dir("resume-edit");
  CampaignOptions killed = driver_options(d).campaign;
  killed.stop_after_records = 2;
  run_campaign(both(), killed);  // "killed" after 2 records
  std::string edited = kLevel;
  edited.replace(edited.find("columns = 4"), 11, "columns = 2");
  const std::vector<Scenario> sc{parse_scenario(edited, "of-level.toml"), both()[1]};
  CampaignCommandOptions o = driver_options(d);
  o.campaign.resume = true;
  const std::string e = error_of([&] { drive_into(d, sc, o); });
  EXPECT_NE(e.find("scenario 'of-level' was run from a different text"), std::string::npos) << e;
  EXPECT_NE(e.find("columns = 2"), std::string::npos) << e;
}

TEST(Manifest, ResumeOfAFolderWithoutManifestChecksTheRecords) {
  const fs::path d = fresh_dir("resume-legacy");
  ASSERT_EQ(drive_into(d, both(), driver_options(d, 1)), 0);
  fs::remove(d / kManifestFileName);
  CampaignCommandOptions o = driver_options(d, 2);
  o.campaign.resume = true;
  EXPECT_NE(error_of([&] { drive_into(d, both(), o); }).find("made with campaign seed 1"),
            std::string::npos);
  // Records older than the campaign_seed field: the run seeds still tell.
  std::string jsonl = read(d / "runs.jsonl"), stripped;
  std::istringstream lines(jsonl);
  for (std::string line; std::getline(lines, line);)
    stripped += line.substr(0, line.find(",\"campaign_seed\"")) + "}\n";
  std::ofstream(d / "runs.jsonl", std::ios::binary) << stripped;
  EXPECT_NE(error_of([&] { drive_into(d, both(), o); }).find("has run seed"), std::string::npos);
  o.campaign.seed = 1;  // the right seed resumes (nothing left to run)
  EXPECT_EQ(drive_into(d, both(), o), 0);
}

TEST(Merge, ShardsOfDifferentSeedsAreRefused) {
  const fs::path a = fresh_dir("merge-a"), b = fresh_dir("merge-b"), out = fresh_dir("merge-out");
  CampaignCommandOptions o = driver_options(a, 1);
  o.shard_text = "1/2";
  ASSERT_EQ(drive_into(a, both(), o), 0);
  o.campaign.seed = 2;
  o.shard_text = "2/2";
  ASSERT_EQ(drive_into(b, both(), o), 0);
  std::ostringstream sink;
  const std::vector<fs::path> dirs{a, b};
  const std::string e = error_of([&] { merge_shards(dirs, both(), driver_options(out), sink); });
  EXPECT_NE(e.find("different campaign seeds"), std::string::npos) << e;
  EXPECT_FALSE(fs::exists(out / "runs.jsonl"));
  // The same seeds merge, and the merged folder takes the shards' seed without --seed.
  o.campaign.seed = 1;
  fs::remove_all(b);
  ASSERT_EQ(drive_into(b, both(), o), 0);
  ASSERT_EQ(merge_shards(dirs, both(), driver_options(out, 999), sink), 0);
  EXPECT_EQ(read_manifest(out)->campaign_seed, 1u);
  EXPECT_EQ(read_manifest(out)->shard, "merged");
  // An explicit --seed that disagrees is an error.
  CampaignCommandOptions wrong = driver_options(fresh_dir("merge-out2"), 5);
  wrong.seed_given = true;
  EXPECT_NE(error_of([&] { merge_shards(dirs, both(), wrong, sink); }).find("merge --seed 5"),
            std::string::npos);
}

TEST(Merge, NeverReplacesRecordsWithoutOverwriteAndOverwriteLeavesNoStaleOutput) {
  const fs::path old = fresh_dir("merge-old"), shard = fresh_dir("merge-level");
  ASSERT_EQ(drive_into(old, both(), driver_options(old)), 0);  // tables 3.1 and 3.2
  ASSERT_TRUE(fs::exists(old / "table-3-2.md"));
  const std::string before = read(old / "runs.jsonl");
  const std::vector<Scenario> level_only{both()[0]};
  ASSERT_EQ(drive_into(shard, level_only, driver_options(shard)), 0);
  std::ostringstream sink;
  const std::vector<fs::path> dirs{shard};
  CampaignCommandOptions o = driver_options(old);
  EXPECT_NE(error_of([&] { merge_shards(dirs, level_only, o, sink); }).find("already holds"),
            std::string::npos);
  EXPECT_EQ(read(old / "runs.jsonl"), before);  // untouched
  o.campaign.overwrite = true;
  ASSERT_EQ(merge_shards(dirs, level_only, o, sink), 0);
  EXPECT_TRUE(fs::exists(old / "table-3-1.md"));
  EXPECT_FALSE(fs::exists(old / "table-3-2.md"));  // the replaced campaign's table is gone
  EXPECT_FALSE(fs::exists(old / "table-3-2.csv"));
  // The output folder may not be an input.
  EXPECT_NE(error_of([&] {
              merge_shards(std::vector<fs::path>{old}, level_only, o, sink);
            }).find("is also an input folder"),
            std::string::npos);
}

TEST(Campaign, OverwriteRemovesTheOldTables) {
  const fs::path d = fresh_dir("overwrite");
  ASSERT_EQ(drive_into(d, both(), driver_options(d)), 0);
  ASSERT_TRUE(fs::exists(d / "table-3-2.md"));
  CampaignCommandOptions o = driver_options(d);
  o.campaign.overwrite = true;
  ASSERT_EQ(drive_into(d, {both()[0]}, o), 0);
  EXPECT_TRUE(fs::exists(d / "table-3-1.md"));
  EXPECT_FALSE(fs::exists(d / "table-3-2.md"));
}

TEST(AtomicWrite, AFailureLeavesNeitherAHalfFileNorATemporary) {
  const fs::path d = fresh_dir("atomic");
  fs::create_directories(d / "runs.csv" / "sub");  // a non-empty folder: rename must fail
  EXPECT_THROW(write_file_atomic(d / "runs.csv", "x"), std::runtime_error);
  EXPECT_FALSE(fs::exists(d / "runs.csv.tmp"));
  EXPECT_TRUE(fs::is_directory(d / "runs.csv"));
}

// Issue 36: the lock is on the folder itself, so deleting its file lets no second writer in.
TEST(FolderLock, DeletingTheLockFileLetsNoSecondWriterIn) {
  const fs::path d = fresh_dir("lock-deleted");
  fs::create_directories(d);
  const FolderLock held(d);
  fs::remove(d / kLockFileName);
  EXPECT_NE(error_of([&] { const FolderLock second(d); }).find("is in use by"), std::string::npos);
  EXPECT_NE(error_of([&] { const FolderLock reader(d, FolderLock::Mode::Read); }).find("in use"),
            std::string::npos);
}

// Issue 36: a symbolic link planted as the lock or as NAME.tmp never has its target written.
TEST(AtomicWrite, NoFileIsWrittenThroughASymbolicLink) {
  const fs::path d = fresh_dir("symlink"), victim = fresh_dir("symlink-victim") / "victim";
  fs::create_directories(d);
  fs::create_directories(victim.parent_path());
  std::ofstream(victim) << "keep";
  fs::create_symlink(victim, d / "table.md.tmp");
  write_file_atomic(d / "table.md", "new");
  EXPECT_EQ(read(victim), "keep");
  EXPECT_EQ(read(d / "table.md"), "new");
  EXPECT_FALSE(fs::exists(fs::symlink_status(d / "table.md.tmp")));
  fs::create_symlink(victim, d / kLockFileName);
  EXPECT_NE(error_of([&] { const FolderLock lock(d); }).find("is a symbolic link: refused"),
            std::string::npos);
  EXPECT_EQ(read(victim), "keep");
}

// Issue 36: runs.csv alone (no runs.jsonl) is a folder with records, not an empty one.
TEST(Campaign, AFolderWithOnlyRunsCsvIsNotTakenAsEmpty) {
  const fs::path d = fresh_dir("csv-only");
  ASSERT_EQ(drive_into(d, both(), driver_options(d)), 0);
  fs::remove(d / "runs.jsonl");
  EXPECT_TRUE(holds_records(d));
  EXPECT_NE(error_of([&] { drive_into(d, both(), driver_options(d)); }).find("already holds"),
            std::string::npos);
  CampaignCommandOptions o = driver_options(d);
  o.campaign.resume = true;
  EXPECT_NE(error_of([&] { drive_into(d, both(), o); }).find("holds runs.csv but no runs.jsonl"),
            std::string::npos);
}

TEST(Records, IntegersOnlyWhereIntegersBelongAndNumbersAreFinite) {
  const fs::path d = fresh_dir("records");
  fs::create_directories(d);
  swarmform::reports::RunRecord r;
  r.scenario = "s";
  r.n = 3;
  r.columns = 2;
  r.policy = "local";
  const std::string good = to_json_line(r);
  auto with = [&](const std::string& field, const std::string& value) {
    std::string line = good;
    const std::size_t at = line.find("\"" + field + "\":") + field.size() + 3;
    line.replace(at, line.find(',', at) - at, value);
    return line;
  };
  for (const auto& [field, value] :
       std::vector<std::pair<std::string, std::string>>{{"n", "1.5e12"},
                                                        {"run", "0.75"},
                                                        {"n", "0"},
                                                        {"n_c", "-1"},
                                                        {"seed", "-5"},
                                                        {"contacts", "2.0"},
                                                        {"n", "3000000000"}}) {
    std::ofstream(d / "runs.jsonl", std::ios::binary) << good << "\n"
                                                      << with(field, value) << "\n"
                                                      << good << "\n";
    const std::string e = error_of([&] { read_records(d / "runs.jsonl"); });
    EXPECT_NE(e.find("runs.jsonl:2: bad record: field '" + field + "'"), std::string::npos)
        << field << " = " << value << ": " << e;
  }
}

// Found by ci/fuzz: nlohmann throws out_of_range (not parse_error) for a literal that overflows
// a double, which escaped the reader without the file and line (std::terminate in the fuzzer).
TEST(Records, AnOverflowingNumberLiteralIsABadRecordWithItsLine) {
  const fs::path d = fresh_dir("records-overflow");
  fs::create_directories(d);
  std::ofstream(d / "runs.jsonl", std::ios::binary) << "\n{\"scenario\":\"s\",\"seed\":5e99999}\n";
  const std::string e = error_of([&] { read_records(d / "runs.jsonl"); });
  EXPECT_NE(e.find("runs.jsonl:2: bad record: not a JSON record"), std::string::npos) << e;
}

TEST(Records, ACorruptLastLineWithItsNewlineIsAnErrorNotAnInterruptedWrite) {
  const fs::path d = fresh_dir("records-tail");
  fs::create_directories(d);
  swarmform::reports::RunRecord r;
  r.scenario = "s";
  r.n = 3;
  r.columns = 2;
  const std::string good = to_json_line(r);
  std::ofstream(d / "runs.jsonl", std::ios::binary) << good << "\n" << good.substr(0, 20) << "\n";
  EXPECT_NE(error_of([&] { read_records(d / "runs.jsonl"); }).find("runs.jsonl:2: bad record"),
            std::string::npos);
  std::ofstream(d / "runs.jsonl", std::ios::binary) << good << "\n" << good.substr(0, 20);
  const RecordsFile f = read_records(d / "runs.jsonl");  // no newline: interrupted write
  EXPECT_TRUE(f.dropped_truncated_tail);
  EXPECT_EQ(f.records.size(), 1u);
}

TEST(Reports, DescriptionCannotBreakTheMarkdownTable) {
  std::string text = kLevel;
  text.replace(text.find("8 robots from the sides"), 23, R"(a | b\nc)");
  const Scenario sc = parse_scenario(text, "x.toml");
  ASSERT_EQ(sc.description, "a | b\nc");
  swarmform::reports::RunRecord r;
  r.scenario = sc.name;
  r.policy = "local";
  const std::string md = summary_markdown(std::span(&sc, 1), std::span(&r, 1));
  EXPECT_NE(md.find(R"(| a \| b c |)"), std::string::npos) << md;
  // header, rule, one row (then, for a paired scenario, the engine profile's baseline note)
  const std::size_t note = md.find("\n\nBaseline of ");
  const std::string table = note == std::string::npos ? md : md.substr(0, note + 1);
  EXPECT_EQ(std::count(table.begin(), table.end(), '\n'), 3) << md;
}

// Issue 37: a user's own scenario gets the thesis tables' statistics. With 1 of 20 runs
// converged the summary said "13.36 (± 0.00)" and a ratio over the one survivor, silently;
// now the time cells say "n < 5", the share has its interval and the count is named.
TEST(Reports, SummaryHasPercentilesIntervalsAndSurvivorCounts) {
  const Scenario sc = parse_scenario(kLevel, "x.toml");
  std::vector<swarmform::reports::RunRecord> few, many;
  for (int i = 0; i < 20; ++i) {
    swarmform::reports::RunRecord r;
    r.scenario = sc.name;
    r.policy = "local";
    r.run = i;
    r.converged = i == 0;
    r.convergence_time_s = i == 0 ? 13.36 : swarmform::reports::kUndefined;
    few.push_back(r);
    r.converged = true;
    r.convergence_time_s =
        1.0 + i;  // 1..20: median 10.5, p10 2.9, p25 5.75, p75 15.25, p90 18.1 (type 7)
    many.push_back(r);
  }
  const std::string a = summary_markdown(std::span(&sc, 1), few);
  EXPECT_NE(a.find("| 1/20 = 5 % [1, 24] % | 13.36 (n < 5) |"), std::string::npos) << a;
  EXPECT_NE(a.find("over 1 converged of 20"), std::string::npos) << a;
  EXPECT_EQ(a.find("± 0.00"), std::string::npos) << a;
  const std::string b = summary_markdown(std::span(&sc, 1), many);
  EXPECT_NE(b.find("| 20/20 = 100 % [84, 100] % | 10.50 ["), std::string::npos) << b;
  EXPECT_NE(b.find("over 20 converged of 20"), std::string::npos) << b;
  // Each percentile carries a bootstrap interval that contains the sample's own value.
  for (const char* v : {"2.90 [", "5.75 [", "15.25 [", "18.10 ["})
    EXPECT_NE(b.find(v), std::string::npos) << v << "\n" << b;
  EXPECT_EQ(b.find("n < 5"), std::string::npos) << b;
}

// Issue 37: the page's records carry 64-bit values as strings; runs.jsonl keeps numbers and
// still reads back exactly.
TEST(Records, PageJsonCarriesSeedsAsStrings) {
  swarmform::reports::RunRecord r;
  r.scenario = "s";
  r.policy = "local";
  r.n = 10;
  r.columns = 2;
  r.seed = 15425412610638853782ull;
  r.campaign_seed = 18446744073709551615ull;
  const std::string page = to_json_line(r, true), file = to_json_line(r);
  EXPECT_NE(page.find("\"seed\":\"15425412610638853782\""), std::string::npos) << page;
  EXPECT_NE(page.find("\"campaign_seed\":\"18446744073709551615\""), std::string::npos) << page;
  EXPECT_NE(file.find("\"seed\":15425412610638853782,"), std::string::npos) << file;
  const auto back = parse_json_line(file);
  EXPECT_EQ(back.seed, r.seed);
  EXPECT_EQ(back.campaign_seed, r.campaign_seed);
}

// Issue 37: runs.jsonl omitted the fields runs.csv leaves empty; every CSV column is now a
// JSON field (null when empty), and the line still reads back to the same record.
TEST(Records, JsonLineHasEveryCsvColumn) {
  swarmform::reports::RunRecord r;
  r.scenario = "s";
  r.policy = "local";
  r.n = 10;
  r.columns = 2;
  const std::string line = to_json_line(r);
  std::stringstream header(csv_header());
  for (std::string column; std::getline(header, column, ',');)
    EXPECT_NE(line.find("\"" + column + "\":"), std::string::npos) << column << "\n" << line;
  EXPECT_NE(line.find("\"steps\":null"), std::string::npos) << line;
  EXPECT_NE(line.find("\"replay\":null"), std::string::npos) << line;
  const auto back = parse_json_line(line);
  EXPECT_FALSE(back.campaign_seed.has_value());
  EXPECT_EQ(back.steps, -1);
  EXPECT_EQ(back.paired_steps, -1);
  EXPECT_TRUE(back.replay.empty());
  EXPECT_EQ(to_json_line(back), line);
}
