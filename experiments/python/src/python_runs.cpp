// swarmform._core: campaigns, records and traces run off the GIL (module_internal.hpp;
// the threads and Ctrl-C design note is module.cpp's).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <stdlib.h>

#include <cerrno>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "swarmform/experiments/builtin.hpp"
#include "swarmform/experiments/campaign.hpp"
#include "swarmform/experiments/campaign_command.hpp"
#include "swarmform/core/policy.hpp"
#include "swarmform/experiments/output_folder.hpp"
#include "swarmform/experiments/policy_library.hpp"
#include "swarmform/experiments/records_io.hpp"
#include "swarmform/experiments/scenario.hpp"
#include "swarmform/experiments/trace.hpp"
#include "toml.hpp"  // experiments/src: the library's one configuration of toml++

#include "build_info.inc"  // kToolVersion, kGitCommit, kBuildType (experiments/CMakeLists.txt)
#include "module_internal.hpp"

namespace swarmform_python {

// ---------------------------------------------------------------------------------------
// Running the engine off the GIL, interruptibly
// ---------------------------------------------------------------------------------------

/// What the worker reports to the waiting Python thread.
struct Channel {
  std::mutex mutex;
  std::condition_variable wake;
  std::deque<std::pair<long, long>> records;  ///< (done, total) per committed record
  bool finished = false;
};

/// Runs `body(cancel, on_record)` on a worker thread with the GIL released; the calling thread
/// checks for signals and calls `callback(done, total)` (unless None) between waits. Re-raises
/// a KeyboardInterrupt or the callback's exception after the worker stopped, else the worker's
/// own exception.
void run_interruptibly(
    const std::function<void(const std::atomic<bool>*, std::function<void(long, long)>)>& body,
    py::object callback) {
  Channel ch;
  std::atomic<bool> cancel{false};
  std::exception_ptr failure;
  auto on_record = [&ch](long done, long total) {
    {
      std::lock_guard lock(ch.mutex);
      ch.records.emplace_back(done, total);
    }
    ch.wake.notify_all();
  };
  std::optional<py::error_already_set> python_error;
  {
    std::thread worker;
    {
      py::gil_scoped_release release;
      worker = std::thread([&] {
        try {
          body(&cancel, on_record);
        } catch (...) {
          failure = std::current_exception();
        }
        {
          std::lock_guard lock(ch.mutex);
          ch.finished = true;
        }
        ch.wake.notify_all();
      });
    }
    for (;;) {
      std::deque<std::pair<long, long>> events;
      bool finished = false;
      {
        py::gil_scoped_release release;
        std::unique_lock lock(ch.mutex);
        ch.wake.wait_for(lock, std::chrono::milliseconds(50),
                         [&] { return ch.finished || !ch.records.empty(); });
        events.swap(ch.records);
        finished = ch.finished;
      }
      if (!python_error) {
        if (PyErr_CheckSignals() != 0) {
          python_error.emplace();  // fetches the pending KeyboardInterrupt
          cancel = true;
        } else if (!callback.is_none()) {
          for (const auto& [done, total] : events) {
            try {
              callback(done, total);
            } catch (py::error_already_set& e) {
              python_error.emplace(std::move(e));
              cancel = true;
              break;
            }
          }
        }
      }
      if (finished) break;
    }
    py::gil_scoped_release release;
    worker.join();
  }
  if (python_error) throw std::move(*python_error);
  if (failure) {
    try {
      std::rethrow_exception(failure);
    } catch (const CampaignCancelled&) {
      throw py::value_error("campaign cancelled");  // not reached: cancel comes from Python
    }
  }
}

// ---------------------------------------------------------------------------------------
// Records
// ---------------------------------------------------------------------------------------

py::list records_list(const std::vector<RunRecord>& records) {
  const py::object loads = py::module_::import("json").attr("loads");
  py::list out;
  for (const RunRecord& r : records) out.append(loads(to_json_line(r)));
  return out;
}

/// Checks the run indices against the scenarios as the CLI checks --run: an index no scenario
/// has is an error naming the ranges.
void check_runs(const std::vector<Scenario>& scenarios, const std::vector<long>& runs) {
  for (const long r : runs) {
    if (r < 0) throw py::value_error("runs: run index " + std::to_string(r) + " is negative");
    bool any = false;
    std::string ranges;
    for (const Scenario& sc : scenarios) {
      any = any || r < sc.runs;
      ranges += (ranges.empty() ? "" : "; ") + sc.name + ": runs 0 to " + std::to_string(sc.runs - 1);
    }
    if (!any)
      throw py::value_error("runs: run index " + std::to_string(r) +
                            " is out of range: no scenario has that run (" + ranges + ")");
  }
}

/// The records a call returns: with a run list, the listed runs of each scenario's own policy
/// (not the optimal reference run a "reference"-paired scenario computes first); without one,
/// every record of the campaign's scenarios (runs.jsonl).
std::vector<RunRecord> selected(const std::vector<RunRecord>& all,
                                const std::vector<Scenario>& scenarios,
                                const CampaignOptions& o) {
  std::vector<RunRecord> out;
  for (const RunRecord& r : all) {
    const auto sc = std::find_if(scenarios.begin(), scenarios.end(),
                                 [&](const Scenario& s) { return s.name == r.scenario; });
    if (sc == scenarios.end()) continue;
    const bool reference = sc->pairing == Pairing::Reference && sc->policy != PolicyKind::Optimal &&
                           r.policy == to_string(PolicyKind::Optimal);
    if (!o.runs.empty() && (!o.selects(r.run) || reference)) continue;
    out.push_back(r);
  }
  return out;
}

py::list run(py::object spec, std::uint64_t seed, int jobs, std::string rules,
             std::vector<long> runs, std::string out, bool resume, bool overwrite, bool quick,
             bool quiet, py::object callback, bool yes, std::vector<std::string> command_line) {
  if (jobs < 0 || jobs > kMaxJobs)
    throw py::value_error("jobs " + std::to_string(jobs) + " is out of range, allowed 0 (all cores) to " +
                          std::to_string(kMaxJobs));
  if (resume && overwrite) throw py::value_error("resume and overwrite exclude each other");
  if (!rules.empty() && rules != "text" && rules != "engine")
    throw py::value_error("rules must be 'text', 'engine' or None, got '" + rules + "'");
  std::vector<Scenario> scenarios = resolve_spec(spec);
  std::sort(runs.begin(), runs.end());
  runs.erase(std::unique(runs.begin(), runs.end()), runs.end());
  check_runs(scenarios, runs);
  CampaignCommandOptions o;
  o.campaign.seed = seed;
  o.campaign.jobs = jobs;
  o.campaign.quick = quick;
  o.campaign.resume = resume;
  o.campaign.overwrite = overwrite;
  o.campaign.quiet = quiet;
  o.campaign.runs = runs;
  o.campaign.command_line = std::move(command_line);
  o.rules = rules;
  o.yes = yes;
  std::vector<RunRecord> records;
  if (!out.empty()) {
    o.campaign.out = out;
    run_interruptibly(
        [&](const std::atomic<bool>* cancel, std::function<void(long, long)> on_record) {
          CampaignCommandOptions d = o;
          d.campaign.cancel = cancel;
          d.campaign.on_record = std::move(on_record);
          std::ostringstream tables;  // the CLI prints them; here they are in the folder
          run_campaign_command(scenarios, d, tables);
        },
        callback);
    records = selected(read_records(fs::path(out) / "runs.jsonl").records, scenarios, o.campaign);
  } else {
    // The same runner without the reports: records only, in a folder that goes away.
    const std::vector<Scenario> ruled = apply_rules_option(scenarios, rules);
    if (!resume && !overwrite) {
      const WorkEstimate work = estimate_work(ruled, o);
      if (work.runs > kMaxCampaignRuns)
        throw py::value_error(describe_work(work) + ": more than the limit of " +
                              std::to_string(kMaxCampaignRuns) + " runs per command");
    }
    run_interruptibly(
        [&](const std::atomic<bool>* cancel, std::function<void(long, long)> on_record) {
          confirm_work(estimate_work(ruled, o), o.yes, "this campaign");
          TempFolder tmp;
          CampaignOptions c = o.campaign;
          c.out = tmp.path;
          c.rules_option = rules;
          c.cancel = cancel;
          c.on_record = std::move(on_record);
          const FolderLock lock(tmp.path);
          records = run_campaign(ruled, c).records;
        },
        callback);
    records = selected(records, ruled, o.campaign);
  }
  return records_list(records);
}

py::list load(const std::string& dir) {
  fs::path path = dir;
  std::error_code ec;
  if (fs::is_directory(path, ec)) path /= "runs.jsonl";
  if (!fs::exists(path, ec)) {
    // No lock is taken: a folder a campaign is still writing can be read (its last line, if
    // half-written, is dropped with a warning).
    const py::object err = py::module_::import("builtins").attr("FileNotFoundError")(
        ENOENT, "no runs.jsonl there (not a campaign folder?)", path.string());
    PyErr_SetObject(PyExc_FileNotFoundError, err.ptr());
    throw py::error_already_set();
  }
  RecordsFile f;
  try {
    f = read_records(path);
  } catch (const std::runtime_error& e) {
    throw py::value_error(e.what());
  }
  if (f.dropped_truncated_tail)
    PyErr_WarnEx(PyExc_RuntimeWarning,
                 (path.string() + ": dropped an incomplete last line (an interrupted campaign: "
                                  "resume it to redo that run)")
                     .c_str(),
                 1);
  return records_list(f.records);
}

// ---------------------------------------------------------------------------------------
// Traces
// ---------------------------------------------------------------------------------------

/// Splits one CSV line of a trace (no quoting: trace fields hold no commas).
std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> f;
  std::size_t pos = 0;
  for (;;) {
    const std::size_t c = line.find(',', pos);
    f.push_back(line.substr(pos, c == std::string_view::npos ? std::string_view::npos : c - pos));
    if (c == std::string_view::npos) return f;
    pos = c + 1;
  }
}

template <class T>
T number(std::string_view s, const std::string& where) {
  T value{};
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (ec != std::errc() || ptr != s.data() + s.size())
    throw std::runtime_error(where + ": '" + std::string(s) + "' is not a number");
  return value;
}

/// The trace CSV (trace.hpp) as columns of numpy arrays.
py::dict read_trace_csv(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read the trace " + path.string());
  std::string line;
  std::getline(in, line);
  if (line != trace_header())
    throw std::runtime_error(path.string() + ": not a trace (header '" + line + "')");
  std::vector<double> t, x, y, heading, speed;
  std::vector<std::int64_t> robot, gi, gj, links;
  std::vector<std::string> status;
  long row = 1;
  while (std::getline(in, line)) {
    ++row;
    const std::string where = path.string() + ":" + std::to_string(row);
    const auto f = split(line);
    if (f.size() != 13) throw std::runtime_error(where + ": expected 13 fields");
    t.push_back(number<double>(f[0], where));
    robot.push_back(number<std::int64_t>(f[1], where));
    x.push_back(number<double>(f[2], where));
    y.push_back(number<double>(f[3], where));
    heading.push_back(number<double>(f[4], where));
    speed.push_back(number<double>(f[5], where));
    gi.push_back(number<std::int64_t>(f[6], where));
    gj.push_back(number<std::int64_t>(f[7], where));
    status.emplace_back(f[8]);
    for (int k = 9; k < 13; ++k) links.push_back(f[k].empty() ? -1 : number<std::int64_t>(f[k], where));
  }
  auto doubles = [](const std::vector<double>& v) {
    py::array_t<double> a(static_cast<py::ssize_t>(v.size()));
    std::copy(v.begin(), v.end(), a.mutable_data());
    return a;
  };
  auto ints = [](const std::vector<std::int64_t>& v) {
    py::array_t<std::int64_t> a(static_cast<py::ssize_t>(v.size()));
    std::copy(v.begin(), v.end(), a.mutable_data());
    return a;
  };
  py::dict d;
  d["t"] = doubles(t);
  d["robot"] = ints(robot);
  d["x"] = doubles(x);
  d["y"] = doubles(y);
  d["heading"] = doubles(heading);
  d["speed"] = doubles(speed);
  d["goal_i"] = ints(gi);
  d["goal_j"] = ints(gj);
  py::list names;
  for (const std::string& s : status) names.append(py::str(s));
  d["status"] = py::module_::import("numpy").attr("array")(names, "str");
  py::array_t<std::int64_t> l({static_cast<py::ssize_t>(t.size()), static_cast<py::ssize_t>(4)});
  std::copy(links.begin(), links.end(), l.mutable_data());
  d["links"] = l;
  return d;
}

py::dict trace(py::object spec, long run, std::uint64_t seed, double rate_hz, std::string rules,
               std::string policy, bool quiet, py::object callback) {
  if (!rules.empty() && rules != "text" && rules != "engine")
    throw py::value_error("rules must be 'text', 'engine' or None, got '" + rules + "'");
  if (!(rate_hz > 0.0 && rate_hz <= 1000.0))
    throw py::value_error("rate_hz " + std::string(py::repr(py::float_(rate_hz))) +
                          " is out of range, allowed (0, 1000] samples per second");
  Scenario one = resolve_one(spec, "trace");
  const Scenario sc = std::move(apply_rules_option(std::span(&one, 1), rules).front());
  if (run < 0 || run >= sc.runs)
    throw py::value_error("run " + std::to_string(run) + " is out of range: " + sc.name +
                          " has runs 0 to " + std::to_string(sc.runs - 1));
  PolicyKind kind = sc.policy;
  if (!policy.empty()) {
    if (policy == to_string(sc.policy)) {
      kind = sc.policy;
    } else if (policy == to_string(PolicyKind::Optimal) &&
               (sc.pairing == Pairing::Paired || (sc.pairing == Pairing::Reference && run == 0))) {
      kind = PolicyKind::Optimal;  // the paired optimal run, or the reference run (run 0)
    } else {
      throw py::value_error("policy '" + policy + "': " + sc.name + " runs '" +
                            to_string(sc.policy) + "'" +
                            (sc.pairing == Pairing::Paired ? " and its paired 'optimal' run"
                             : sc.pairing == Pairing::Reference
                                 ? " and, for run 0 only, its 'optimal' reference run"
                                 : std::string()));
    }
  }
  py::module_::import("numpy");  // fail before the run, not after it
  TempFolder tmp;
  TraceOptions t;
  t.dir = tmp.path;
  t.runs = {run};
  t.rate_hz = rate_hz;
  run_interruptibly(
      [&](const std::atomic<bool>* cancel, std::function<void(long, long)> on_record) {
        simulate_run(sc, run, kind, seed, {.trace = &t, .progress = !quiet, .cancel = cancel});
        on_record(1, 1);
      },
      callback);
  return read_trace_csv(trace_path(t, sc.name, run, to_string(kind)));
}

}  // namespace swarmform_python
