// The campaign commands' shared flow (see campaign_command.hpp).
#include "swarmform/experiments/campaign_command.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <memory>
#include <optional>
#include <ostream>
#include <set>
#include <sstream>

#include "swarmform/experiments/campaign.hpp"
#include "swarmform/experiments/page.hpp"
#include "swarmform/experiments/output_folder.hpp"
#include "swarmform/experiments/records_io.hpp"
#include "swarmform/reports/tables.hpp"

namespace swarmform::experiments {

namespace {

void print_reports(const ReportOutputs& rep, std::ostream& out) {
  if (!rep.table31_markdown.empty()) out << rep.table31_markdown << '\n';
  // Table 3.2 is ~280 columns wide: stacked blocks of at most 120 on the terminal (the .md
  // file keeps the one table).
  if (!rep.table32_markdown.empty())
    out << reports::terminal_markdown(rep.table32_markdown, 120) << '\n';
  if (!rep.sweep_markdown.empty())
    out << rep.sweep_markdown << '\n';
  else if (rep.table31_markdown.empty() && rep.table32_markdown.empty())
    out << rep.summary_markdown << '\n';
  if (!rep.change_markdown.empty()) out << rep.change_markdown << '\n';
}

}  // namespace

std::vector<Scenario> apply_rules_option(std::span<const Scenario> scenarios,
                                         const std::string& rules) {
  std::vector<Scenario> out(scenarios.begin(), scenarios.end());
  if (rules.empty()) return out;
  const auto profile = parse_rule_choice(rules);
  if (!profile) throw std::invalid_argument("--rules must be text or engine, got '" + rules + "'");
  for (Scenario& sc : out) {
    const std::string src = sc.source;
    auto sweep = std::move(sc.sweep);  // not in the text (a sweep variant's values)
    auto subset = std::move(sc.run_subset);  // nor a study's runs
    sc = parse_scenario(with_rules_profile(sc.text, sc.source, *profile), sc.source);
    sc.source = src;
    sc.sweep = std::move(sweep);
    sc.run_subset = std::move(subset);
  }
  return out;
}

std::string rules_caption(std::span<const Scenario> scenarios) {
  std::vector<std::string> seen;
  for (const Scenario& sc : scenarios) {
    if (sc.report.table == ReportTable::None) continue;
    const std::string d = sc.rules.describe();
    if (std::find(seen.begin(), seen.end(), d) == seen.end()) seen.push_back(d);
  }
  if (seen.empty()) return {};
  std::string list;
  for (const std::string& d : seen) list += (list.empty() ? "" : "; ") + d;
  const bool engine_only = seen.size() == 1 && seen[0] == "engine";
  const bool text_only = seen.size() == 1 && seen[0] == "text";
  return "Rules: " + list +
         (engine_only ? " (the thesis's engine; `--rules text` for the printed thesis)."
          : text_only ? " (the printed thesis; `--rules engine` for the thesis's engine)."
                      : ".");
}

std::string replay_command(const Scenario& sc, const reports::RunRecord& r,
                           const CampaignCommandOptions& o) {
  if (o.campaign.replay) return o.campaign.replay(sc, r.run);
  return replay_command(sc, r.run, o.campaign.seed, o.rules);
}

namespace {
// Every record of this campaign that did not converge, with the command that replays it.
void print_replays(std::span<const Scenario> scenarios, std::span<const reports::RunRecord> recs,
                   const CampaignCommandOptions& o, std::ostream& out) {
  bool header = false;
  for (const reports::RunRecord& r : recs) {
    if (r.converged) continue;
    const auto sc = std::find_if(scenarios.begin(), scenarios.end(),
                                 [&](const Scenario& s) { return s.name == r.scenario; });
    if (sc == scenarios.end()) continue;
    if (!header)
      out << "Runs that did not converge (each line replays one exactly and traces it; "
             "`swarmform report` on its folder shows it):\n";
    header = true;
    // With --trace: replaying a failure is for watching it. The record's own replay field
    // (RunRecord::replay) stays the bare command.
    out << "  " << r.scenario << " run " << r.run << " (" << r.policy << ", " << r.label
        << "): " << replay_command(*sc, r, o);
    if (!o.campaign.replay)  // a study's replay (`study NAME --run I`) takes no --trace
      out << " --trace replay-" << sc->name << "-" << r.run << "/traces";
    out << "\n";
  }
}
}  // namespace

std::string check_seed_text(const std::string& text) {
  std::uint64_t value = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc() || ptr != end || text.front() == '-' || text.front() == '+')
    return "--seed '" + text + "' is not an integer in [0, 18446744073709551615]";
  return "";
}

std::string check_jobs_text(const std::string& text) {
  int value = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc() || ptr != end || value < 1 || value > kMaxJobs)
    return "--jobs '" + text + "' is not an integer in [1, " + std::to_string(kMaxJobs) + "]";
  return "";
}

void resolve_trace_options(CampaignCommandOptions& o) {
  TraceOptions& t = o.campaign.trace;
  if (o.trace_dir.empty()) {
    if (!o.trace_runs_text.empty()) throw std::invalid_argument("--trace-runs needs --trace DIR");
    if (o.trace_gzip) throw std::invalid_argument("--trace-gzip needs --trace DIR");
    if (o.trace_rate_hz != 10.0) throw std::invalid_argument("--trace-rate needs --trace DIR");
    t = TraceOptions{};
    return;
  }
  if (!(o.trace_rate_hz > 0.0 && o.trace_rate_hz <= 1000.0)) {
    char rate[32];  // %g: 1e308 is "1e+308", not 309 digits
    std::snprintf(rate, sizeof rate, "%g", o.trace_rate_hz);
    throw std::invalid_argument(std::string("--trace-rate ") + rate +
                                ": allowed (0, 1000] samples per second");
  }
  if (o.campaign.only_run >= 0 && !o.trace_runs_text.empty())
    throw std::invalid_argument(
        "--trace with --run I traces run I: --trace-runs is for whole campaigns (drop one)");
  if (o.campaign.only_run < 0 && o.trace_runs_text.empty())
    throw std::invalid_argument(
        "--trace DIR needs --run I (trace that run) or --trace-runs LIST (trace these runs of "
        "the campaign): tracing every run would write one file per run");
  t.dir = o.trace_dir;
  t.runs = o.campaign.only_run >= 0 ? std::vector<long>{o.campaign.only_run}
                                    : parse_run_list(o.trace_runs_text);
  t.rate_hz = o.trace_rate_hz;
  t.gzip = o.trace_gzip;
}

namespace {

// A run index (--run, --trace-runs) that no given scenario has would run or trace nothing and
// still exit 0: an error instead, naming the scenarios' ranges. An index that only some of
// several scenarios have is valid (those run it).
void check_run_index(std::span<const Scenario> scenarios, long run, bool quick,
                     const char* option) {
  std::string ranges;
  for (const Scenario& sc : scenarios) {
    if (quick) {
      const std::vector<long> q = sc.quick_run_indices();
      if (std::find(q.begin(), q.end(), run) != q.end()) return;
    } else if (run < sc.runs) {
      return;
    }
    if (!ranges.empty()) ranges += "; ";
    ranges += sc.name + ": runs ";
    if (quick) {
      const std::vector<long> q = sc.quick_run_indices();
      for (std::size_t k = 0; k < q.size() && k < 8; ++k)
        ranges += (k ? ", " : "") + std::to_string(q[k]);
      if (q.size() > 8) ranges += ", ...";
      if (q.empty()) ranges += "none";
      ranges += " with --quick";
    } else {
      ranges += "0 to " + std::to_string(sc.runs - 1);
    }
  }
  throw std::invalid_argument(std::string(option) + " " + std::to_string(run) +
                              " is out of range: no scenario has that run (" + ranges + ")");
}

// Every file this campaign may write, checked before the first record: a name longer than the
// file system allows (NAME_MAX, 255 bytes on Linux file systems) would otherwise fail after the
// records were committed, as an unrelated "is the output folder writable?".
void check_output_names(std::span<const Scenario> scenarios, const CampaignCommandOptions& o) {
  constexpr std::size_t kNameMax = 255;
  for (const Scenario& sc : scenarios) {
    const std::string runs = std::to_string(std::max(sc.runs, 1) - 1);
    std::vector<std::string> files;  // the longest names of the figures and traces it may write
    if (o.figures) files.push_back("fig-time-vs-robots-" + sc.name + ".svg.tmp");
    if (!o.trace_dir.empty()) files.push_back(sc.name + "-run" + runs + "-optimal.csv.gz.tmp");
    for (const std::string& f : files)
      if (f.size() > kNameMax)
        throw std::invalid_argument(
            sc.source + ": field 'name': scenario name of " + std::to_string(sc.name.size()) +
            " characters is too long: its file '" + f.substr(0, 40) + "...' would have " +
            std::to_string(f.size()) + " characters, more than the " + std::to_string(kNameMax) +
            " a file name may have (allowed: names up to " +
            std::to_string(kNameMax - (f.size() - sc.name.size())) + " characters)");
  }
  // --trace DIR: made and checked now, not at the first trace write.
  if (!o.campaign.trace.dir.empty()) {
    const std::filesystem::path& d = o.campaign.trace.dir;
    std::error_code ec;
    std::filesystem::create_directories(d, ec);
    if (ec || !std::filesystem::is_directory(d))
      throw std::invalid_argument("--trace '" + d.string() + "': cannot be made a folder (" +
                                  (ec ? ec.message() : std::string("not a directory")) + ")");
    if (access(d.c_str(), W_OK | X_OK) != 0)
      throw std::invalid_argument("--trace '" + d.string() + "': the folder is not writable (" +
                                  std::strerror(errno) + ")");
  }
}

}  // namespace

WorkEstimate estimate_work(std::span<const Scenario> scenarios, const CampaignCommandOptions& o) {
  WorkEstimate w;
  w.jobs = effective_jobs(o.campaign.jobs);
  Shard shard;
  if (!o.shard_text.empty()) shard = parse_shard(o.shard_text);
  double cost = 0.0;
  for (const Task& t : plan_tasks(scenarios, o.campaign.quick)) {
    if (static_cast<int>(t.index % shard.count) != shard.index - 1) continue;
    if (!o.campaign.selects(t.run)) continue;
    ++w.runs;
    cost += t.cost;
  }
  w.seconds = cost * kSecondsPerCostUnit / std::max(1, w.jobs);
  return w;
}

std::string describe_work(const WorkEstimate& w) {
  char buf[128];
  const double s = w.seconds;
  if (s < 120)
    std::snprintf(buf, sizeof buf, "%ld runs, estimated %.0f s on %d worker%s", w.runs, s, w.jobs,
                  w.jobs == 1 ? "" : "s");
  else if (s < 7200)
    std::snprintf(buf, sizeof buf, "%ld runs, estimated %.0f min on %d worker%s", w.runs, s / 60,
                  w.jobs, w.jobs == 1 ? "" : "s");
  else
    std::snprintf(buf, sizeof buf, "%ld runs, estimated %.1f h on %d worker%s", w.runs, s / 3600,
                  w.jobs, w.jobs == 1 ? "" : "s");
  return buf;
}

void confirm_work(const WorkEstimate& w, bool yes, const std::string& what) {
  if (yes || (w.runs <= kConfirmRuns && w.seconds <= kConfirmSeconds)) return;
  const std::string size = what + " would start " + describe_work(w);
  if (isatty(STDIN_FILENO) && isatty(STDERR_FILENO)) {
    std::fprintf(stderr, "swarmform: %s. Start? [y/N] ", size.c_str());
    std::fflush(stderr);
    char line[16] = {};
    if (std::fgets(line, sizeof line, stdin) != nullptr &&
        (std::strcmp(line, "y\n") == 0 || std::strcmp(line, "yes\n") == 0 ||
         std::strcmp(line, "Y\n") == 0))
      return;
    throw std::invalid_argument(size + "; not started (pass --yes to start without asking)");
  }
  throw std::invalid_argument(size + " (more than " + std::to_string(kConfirmRuns) +
                              " runs or an hour); not started: check the arguments, or pass "
                              "--yes to start it");
}

int run_campaign_command(std::span<const Scenario> given, CampaignCommandOptions o, std::ostream& out) {
  const std::vector<Scenario> scenarios = apply_rules_option(given, o.rules);
  if (o.campaign.only_run >= 0)
    check_run_index(scenarios, o.campaign.only_run, o.campaign.quick, "--run");
  resolve_trace_options(o);
  if (o.campaign.only_run < 0)
    for (const long r : o.campaign.trace.runs)
      check_run_index(scenarios, r, o.campaign.quick, "--trace-runs");
  o.campaign.rules_option = o.rules;
  if (!o.shard_text.empty()) o.campaign.shard = parse_shard(o.shard_text);
  if (o.campaign.resume && o.campaign.overwrite)
    throw std::invalid_argument("--resume and --overwrite exclude each other");
  // Before the folder is touched. A resumed campaign was confirmed when it started.
  if (!o.campaign.resume) {
    const WorkEstimate work = estimate_work(scenarios, o);
    if (work.runs > kMaxCampaignRuns)
      throw std::invalid_argument(describe_work(work) + ": more than the limit of " +
                                  std::to_string(kMaxCampaignRuns) + " runs per command");
    confirm_work(work, o.yes, "this campaign");
  }
  for (const Scenario& sc : scenarios)
    for (const std::string& w : sc.warnings)
      std::fprintf(stderr, "swarmform: warning: %s\n", w.c_str());
  check_output_names(scenarios, o);
  ensure_folder(o.campaign.out);
  const FolderLock lock(o.campaign.out);  // held until the reports are written
  CampaignResult res = run_campaign(scenarios, o.campaign);
  if (res.stopped) return 3;
  if (!o.campaign.quiet)
    std::fprintf(stderr, "swarmform: %ld runs computed, %ld reused, %.2f s wall, records in %s\n",
                 res.computed, res.reused, res.wall_s,
                 (o.campaign.out / "runs.jsonl").string().c_str());
  if (o.campaign.shard.count > 1) {
    out << "shard " << o.campaign.shard.index << "/" << o.campaign.shard.count << ": "
        << res.records.size() << " records in " << o.campaign.out.string()
        << " (combine the shards with `swarmform merge`)\n";
    return 0;
  }
  ReportOptions ro;
  ro.out = o.campaign.out;
  ro.campaign_seed = o.campaign.seed;
  ro.figures = o.figures;
  ro.jobs = o.campaign.jobs;
  ro.caption_note = o.caption_note.empty() ? rules_caption(scenarios) : o.caption_note;
  // Report only the scenarios of this campaign (a resumed folder may hold more).
  const ReportOutputs rep = write_reports(scenarios, res.records, ro);
  std::ostringstream extra;
  if (o.extra_reports) o.extra_reports(res.manifest, res.records, o.campaign.out, extra);
  res.manifest.end_time = utc_now();  // the command ends with its reports
  write_manifest(o.campaign.out, res.manifest);
  // The page last: it embeds the tables, figures and manifest just written. Under the
  // campaign's lock, so no other writer changes the folder in between.
  if (o.page) {
    const std::filesystem::path page = write_html_report(
        o.campaign.out,
        o.trace_dir.empty() ? o.campaign.out / "traces" : std::filesystem::path(o.trace_dir), lock);
    if (!o.campaign.quiet) std::fprintf(stderr, "swarmform: page %s\n", page.string().c_str());
  }
  print_reports(rep, out);
  out << extra.str();
  print_replays(scenarios, res.records, o, out);
  return 0;
}

int merge_shards(std::span<const std::filesystem::path> dirs, std::span<const Scenario> given,
                 const CampaignCommandOptions& o, std::ostream& out) {
  const std::vector<Scenario> scenarios = apply_rules_option(given, o.rules);
  const std::filesystem::path& dest = o.campaign.out;
  // Read and check everything before touching the output folder.
  std::vector<reports::RunRecord> all;
  std::optional<std::uint64_t> seed;  // the shards' campaign seed, once known
  std::string seed_from;              // where it was first seen
  auto agree_seed = [&](std::uint64_t s, const std::string& where) {
    if (!seed) {
      seed = s;
      seed_from = where;
    } else if (*seed != s) {
      throw std::runtime_error("cannot merge records of different campaign seeds: " + seed_from +
                               " has seed " + std::to_string(*seed) + ", " + where + " has " +
                               std::to_string(s));
    }
  };
  Manifest merged = new_manifest(0, {}, "merged", o.campaign.command_line);
  std::vector<std::unique_ptr<FolderLock>> input_locks;  // held until the merge is written
  // Completeness: which shards K/N are present and finished (their manifests' shard and
  // end_time), and the folders whose records no manifest vouches for.
  struct ShardSeen {
    int index = 0, count = 0;
    bool finished = false;
    std::filesystem::path dir;
  };
  std::vector<ShardSeen> shards;
  std::vector<std::pair<std::filesystem::path, std::vector<reports::RunRecord>>> unvouched;
  for (const auto& d : dirs) {
    std::error_code ec;
    if (std::filesystem::exists(dest, ec) && std::filesystem::equivalent(d, dest, ec))
      throw std::runtime_error("merge --out '" + dest.string() + "' is also an input folder: " +
                               "choose another --out (the inputs are never written)");
    const auto path = d / "runs.jsonl";
    if (!std::filesystem::exists(path))
      throw std::runtime_error(path.string() + ": no such file (not a shard output folder?)");
    input_locks.push_back(std::make_unique<FolderLock>(d, FolderLock::Mode::Read));
    const auto m = read_manifest(d);
    if (m) {
      ShardSeen seen{1, 1, !m->end_time.empty(), d};
      if (m->shard != "merged") {
        try {
          const Shard sh = parse_shard(m->shard);
          seen.index = sh.index;
          seen.count = sh.count;
        } catch (const std::exception& e) {
          throw std::runtime_error((d / kManifestFileName).string() + ": field 'shard': '" +
                                   m->shard + "' is not K/N or merged (" + e.what() + ")");
        }
      }
      shards.push_back(seen);
    }
    if (m) {
      const std::string where = (d / kManifestFileName).string();
      agree_seed(m->campaign_seed, where);
      merged.campaign_seed = *seed;
      // A study's shards: every folder must be of the same study with the same runs.
      if (shards.size() == 1) {
        merged.study = m->study;
      } else if (m->study.name != merged.study.name || m->study.runs != merged.study.runs ||
                 m->study.quick != merged.study.quick) {
        const auto describe = [](const StudyIdentity& s) {
          return s.name.empty() ? std::string("no study")
                                : "study " + s.name + " (runs " + std::to_string(s.runs) +
                                      (s.quick ? ", quick)" : ")");
        };
        throw std::runtime_error("cannot merge folders of different studies: " +
                                 shards.front().dir.string() + " is of " +
                                 describe(merged.study) + ", " + d.string() + " of " +
                                 describe(m->study));
      }
      for (const ManifestScenario& s : m->scenarios) {
        check_compatible(merged, where, merged.campaign_seed, std::span(&s, 1),
                         "an earlier folder");
        add_scenario(merged, s);
      }
    }
    RecordsFile f = read_records(path);
    if (f.dropped_truncated_tail)
      throw std::runtime_error(path.string() +
                               ": the last record is incomplete (shard interrupted?): "
                               "finish it with --resume before merging");
    for (const auto& r : f.records)
      if (r.campaign_seed)
        agree_seed(*r.campaign_seed, path.string() + " (scenario '" + r.scenario + "' run " +
                                         std::to_string(r.run) + ")");
    if (!m) unvouched.emplace_back(d, f.records);
    all.insert(all.end(), f.records.begin(), f.records.end());
  }
  // A preempted shard (end_time null) or a shard left out would give tables that look whole.
  int shard_count = 0;
  for (const ShardSeen& s : shards)
    if (s.count > 1) {
      if (shard_count && shard_count != s.count)
        throw std::runtime_error(
            "cannot merge shards of different splits: " + shards.front().dir.string() + " is of " +
            std::to_string(shard_count) + " shards, " + s.dir.string() + " is shard " +
            std::to_string(s.index) + "/" + std::to_string(s.count));
      shard_count = s.count;
    }
  std::string problems;
  int finished = 0, expected = 0;
  auto problem = [&](const std::string& p) { problems += (problems.empty() ? "" : "; ") + p; };
  if (shard_count > 1) {
    expected = shard_count;
    std::vector<const ShardSeen*> by_index(static_cast<std::size_t>(shard_count) + 1, nullptr);
    for (const ShardSeen& s : shards) {
      if (s.count != shard_count) continue;
      const ShardSeen*& slot = by_index[static_cast<std::size_t>(s.index)];
      if (slot)
        throw std::runtime_error(
            "shard " + std::to_string(s.index) + "/" + std::to_string(shard_count) +
            " is given twice: " + slot->dir.string() + " and " + s.dir.string());
      slot = &s;
    }
    std::string missing;
    for (int k = 1; k <= shard_count; ++k)
      if (!by_index[static_cast<std::size_t>(k)])
        missing +=
            (missing.empty() ? "" : ", ") + std::to_string(k) + "/" + std::to_string(shard_count);
    if (!missing.empty()) problem("missing shard(s) " + missing);
  } else {
    expected = static_cast<int>(shards.size());
  }
  for (const ShardSeen& s : shards) {
    if (s.finished && (shard_count <= 1 || s.count == shard_count)) ++finished;
    if (!s.finished)
      problem("shard " + std::to_string(s.index) + "/" + std::to_string(s.count) + " (" +
              s.dir.string() +
              ") did not finish (its manifest.json has end_time null: finish it "
              "with --resume)");
  }
  std::string partial_note;
  if (!problems.empty()) {
    if (!o.allow_partial)
      throw std::runtime_error("merge: incomplete campaign: " + problems +
                               "; pass --allow-partial for tables marked partial");
    partial_note =
        "partial: " + std::to_string(finished) + " of " + std::to_string(expected) + " shards.";
    if (!o.campaign.quiet)
      std::fprintf(stderr, "swarmform: warning: merge --allow-partial: %s (%s)\n",
                   partial_note.c_str(), problems.c_str());
  }
  if (seed && o.seed_given && *seed != o.campaign.seed)
    throw std::runtime_error("merge --seed " + std::to_string(o.campaign.seed) +
                             " but the shards were run with campaign seed " +
                             std::to_string(*seed) + " (" + seed_from + ")");
  const std::uint64_t campaign_seed = seed.value_or(o.campaign.seed);
  merged.campaign_seed = campaign_seed;
  const std::vector<reports::RunRecord> records = canonical(std::move(all));

  // Report definitions: the text the shards ran (manifest) wins; a --scenario file or built-in
  // of the same name with another text is an error for files, replaced for built-ins (a
  // built-in may have changed since the shards' binary).
  std::vector<Scenario> definitions;
  for (const Scenario& s : scenarios) {
    const ManifestScenario ms = manifest_scenario(s);
    const auto it = std::find_if(merged.scenarios.begin(), merged.scenarios.end(),
                                 [&](const ManifestScenario& m) { return m.name == s.name; });
    if (it == merged.scenarios.end() || it->hash == ms.hash) {
      definitions.push_back(s);
    } else if (s.source.rfind("builtin:", 0) != 0) {
      check_compatible(merged, "the shards' manifests", campaign_seed, std::span(&ms, 1),
                       "--scenario " + s.source);
    }
  }
  for (const ManifestScenario& m : merged.scenarios)
    if (std::none_of(definitions.begin(), definitions.end(),
                     [&](const Scenario& s) { return s.name == m.name; })) {
      Scenario sc = parse_scenario(m.text, m.source);
      sc.name = m.name;  // a sweep variant's name is derived, not in its text
      if (m.source.find("(--set ") != std::string::npos) sc.report = ReportSpec{};  // as sweep
      definitions.push_back(std::move(sc));
    }

  // A folder without a manifest (older swarmform) is merged only when its records are what the
  // scenario texts give (run seed, n, n_c); a scenario of it with no text is refused.
  for (const auto& [d, recs] : unvouched) {
    const std::string where = (d / "runs.jsonl").string() + " (no manifest.json)";
    for (const reports::RunRecord& r : recs)
      if (std::none_of(definitions.begin(), definitions.end(),
                       [&](const Scenario& s) { return s.name == r.scenario; }))
        throw std::runtime_error(where + ": scenario '" + r.scenario +
                                 "' is neither a built-in nor a --scenario FILE: its records "
                                 "cannot be checked against a scenario text");
    check_records_match(recs, definitions, campaign_seed, where, "the merge");
  }

  ensure_folder(dest);
  const FolderLock lock(dest);
  if (holds_records(dest) && !o.campaign.overwrite)
    throw std::runtime_error("merge --out '" + dest.string() +
                             "' already holds records: pass --overwrite to replace them "
                             "(or choose another --out)");
  if (o.campaign.overwrite) remove_outputs(dest);  // old tables and figures go too
  write_manifest(dest, merged);
  write_records(dest, records);
  // Report the scenarios present in the records and those the shards' manifests list: a scenario
  // of the campaign without records (quick = 0 under --quick) has its row, as in one process.
  std::set<std::string> names;
  for (const auto& r : records) names.insert(r.scenario);
  for (const ManifestScenario& m : merged.scenarios) names.insert(m.name);
  std::vector<Scenario> used;
  for (const Scenario& s : definitions)
    if (names.count(s.name)) used.push_back(s);
  for (const std::string& n : names)
    if (std::none_of(used.begin(), used.end(), [&](const Scenario& s) { return s.name == n; }) &&
        !o.campaign.quiet)
      std::fprintf(stderr,
                   "swarmform: warning: scenario '%s' is not a built-in: pass --scenario FILE to "
                   "report it\n",
                   n.c_str());
  ReportOptions ro;
  ro.out = o.campaign.out;
  ro.campaign_seed = campaign_seed;
  ro.figures = o.figures;
  ro.jobs = o.campaign.jobs;
  ro.caption_note = o.caption_note.empty() ? rules_caption(scenarios) : o.caption_note;
  if (!partial_note.empty()) {
    ro.caption_note = partial_note + (ro.caption_note.empty() ? "" : " " + ro.caption_note);
    ro.csv_note = partial_note;
  }
  const ReportOutputs rep = write_reports(used, records, ro);
  std::ostringstream extra;
  if (o.extra_reports) o.extra_reports(merged, records, dest, extra);
  merged.end_time = utc_now();
  write_manifest(dest, merged);
  if (!o.campaign.quiet)
    std::fprintf(stderr, "swarmform: merged %zu records from %zu folders into %s\n", records.size(),
                 dirs.size(), o.campaign.out.string().c_str());
  print_reports(rep, out);
  out << extra.str();
  return 0;
}

}  // namespace swarmform::experiments
