// swarmform._core: the C++ half of the Python module (experiments/python/README.md).
//
// Design: Python gets the engine's own entry points, never a second implementation. A
// scenario name, path or dict becomes an experiments::Scenario through the parser every file
// goes through (a dict is written out as TOML text first, so it is validated exactly as a
// file and its errors carry the same `SOURCE:LINE: key '...'` form); a campaign is
// experiments::run_campaign_command() (with out=) or run_campaign() into a temporary folder; a trace is
// simulate_run() with the TraceWriter of the CLI's --trace, read back from its CSV. Records
// cross as the JSON lines of runs.jsonl (to_json_line), parsed by Python's json module, so
// a record is the runs.jsonl line to the last bit.
//
// Threads and Ctrl-C: the engine runs on a worker std::thread with the GIL released; the
// calling thread waits on a condition variable in slices of 50 ms, and between slices takes
// the GIL back to run PyErr_CheckSignals() (only the main thread may run Python's signal
// handlers) and the progress callback. A KeyboardInterrupt (or an exception of the callback)
// sets the campaign's cancel flag (CampaignOptions::cancel): every simulation stops within one
// simulated second, the folder is left as a kill leaves it (resumable), and the exception is
// re-raised once the worker has joined.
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

namespace py = pybind11;
namespace fs = std::filesystem;
using namespace swarmform::experiments;

namespace swarmform_python {

// ---------------------------------------------------------------------------------------
// TOML <-> Python
// ---------------------------------------------------------------------------------------

// A table's entries in the order of the text (toml++ keeps them sorted by key): a dict from
// scenario() reads like its file.
std::vector<std::pair<std::string, const toml::node*>> in_text_order(const toml::table& t) {
  std::vector<std::pair<std::string, const toml::node*>> out;
  for (auto&& [k, v] : t) out.emplace_back(std::string(k.str()), &v);
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    const auto& sa = a.second->source().begin;
    const auto& sb = b.second->source().begin;
    return sa.line != sb.line ? sa.line < sb.line : sa.column < sb.column;
  });
  return out;
}

py::object to_python(const toml::node& n) {
  if (const toml::table* t = n.as_table()) {
    py::dict d;
    for (const auto& [k, v] : in_text_order(*t)) d[py::str(k)] = to_python(*v);
    return d;
  }
  if (const toml::array* a = n.as_array()) {
    py::list l;
    for (const toml::node& v : *a) l.append(to_python(v));
    return l;
  }
  if (const auto* s = n.as_string()) return py::str(s->get());
  if (const auto* i = n.as_integer()) return py::int_(i->get());
  if (const auto* f = n.as_floating_point()) return py::float_(f->get());
  if (const auto* b = n.as_boolean()) return py::bool_(b->get());
  // Dates and times: the scenario format has none (its parser refuses them); their text.
  std::ostringstream text;
  if (const auto* d = n.as_date()) text << *d;
  if (const auto* t = n.as_time()) text << *t;
  if (const auto* dt = n.as_date_time()) text << *dt;
  return py::str(text.str());
}

[[noreturn]] void bad_value(const std::string& key, const std::string& what) {
  throw py::value_error("scenario dict: key '" + key + "': " + what);
}

std::string type_name(py::handle v) { return py::str(py::type::handle_of(v).attr("__name__")); }

// One Python value as a TOML value handed to `sink` (key: its dotted path, for messages).
toml::table to_toml_table(py::handle v, const std::string& key);

/// Appends to an array (one sink type, so convert() instantiates once per sink kind).
struct ArraySink {
  toml::array& a;
  template <class X>
  void operator()(X&& x) {
    a.push_back(std::forward<X>(x));
  }
};
/// Sets one key of a table.
struct TableSink {
  toml::table& t;
  const std::string& key;
  template <class X>
  void operator()(X&& x) {
    t.insert_or_assign(key, std::forward<X>(x));
  }
};

template <class Sink>
void convert(py::handle v, const std::string& key, Sink sink) {
  if (py::isinstance<py::dict>(v)) {
    sink(to_toml_table(v, key));
  } else if (py::isinstance<py::bool_>(v)) {
    sink(v.cast<bool>());
  } else if (py::isinstance<py::str>(v)) {
    sink(v.cast<std::string>());
  } else if (py::isinstance<py::float_>(v)) {
    sink(v.cast<double>());
  } else if (py::isinstance<py::int_>(v) || py::hasattr(v, "__index__")) {
    const py::object i = py::reinterpret_steal<py::object>(PyNumber_Index(v.ptr()));
    if (!i) {
      PyErr_Clear();
      bad_value(key, "cannot be read as an integer (" + type_name(v) + ")");
    }
    int overflow = 0;
    const long long x = PyLong_AsLongLongAndOverflow(i.ptr(), &overflow);
    if (overflow != 0)
      bad_value(key, "integer " + std::string(py::str(i)) +
                         " is out of TOML's range [-9223372036854775808, 9223372036854775807]");
    sink(static_cast<std::int64_t>(x));
  } else if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v)) {
    toml::array a;
    long k = 0;
    for (py::handle e : v) convert(e, key + "[" + std::to_string(k++) + "]", ArraySink{a});
    sink(std::move(a));
  } else if (!v.is_none() && py::hasattr(v, "__float__")) {  // numpy.float32 and the like
    sink(py::float_(py::reinterpret_borrow<py::object>(v)).cast<double>());
  } else {
    bad_value(key, v.is_none() ? std::string("None has no TOML form (delete the key instead)")
                               : "a " + type_name(v) +
                                     " has no TOML form (allowed: dict, list, str, int, float, "
                                     "bool)");
  }
}

toml::table to_toml_table(py::handle v, const std::string& key) {
  toml::table t;
  for (auto item : py::reinterpret_borrow<py::dict>(v)) {
    if (!py::isinstance<py::str>(item.first))
      bad_value(key.empty() ? "<top level>" : key,
                "keys must be str, got " + type_name(item.first) + " " +
                    std::string(py::repr(item.first)));
    const std::string k = py::cast<std::string>(item.first);
    convert(item.second, key.empty() ? k : key + "." + k, TableSink{t, k});
  }
  return t;
}

// The dict as TOML text (toml++'s writer, as `--rules` rewrites a file's text).
std::string toml_text(py::handle dict) {
  if (!py::isinstance<py::dict>(dict))
    throw py::type_error("a scenario dict must be a dict, got " + type_name(dict));
  const toml::table root = to_toml_table(dict, "");
  std::ostringstream out;
  out << root << '\n';
  return out.str();
}

py::dict scenario_dict(const Scenario& sc) {
  const toml::table root = toml::parse(sc.text, sc.source);
  return py::reinterpret_steal<py::dict>(to_python(root).release());
}

// ---------------------------------------------------------------------------------------
// Scenarios from what Python passes
// ---------------------------------------------------------------------------------------

bool is_path_like(py::handle v) {
  return py::isinstance<py::str>(v) || py::hasattr(v, "__fspath__");
}
std::string path_text(py::handle v) {
  return py::str(py::module_::import("os").attr("fspath")(v));
}

// A dict as a scenario: the text toml_text() writes, parsed as a file named "<dict NAME>"
// (lines are those of swarmform.toml(d)). A dict equal to a built-in's (as scenario() gives
// it) is that built-in, source and text included, so its records and replay commands are
// the CLI's to the letter.
Scenario scenario_from_dict(py::handle dict) {
  const std::string text = toml_text(dict);
  std::string name;
  const py::dict d = py::reinterpret_borrow<py::dict>(dict);
  if (d.contains("name") && py::isinstance<py::str>(d["name"])) name = py::cast<std::string>(d["name"]);
  if (!name.empty()) {
    if (find_builtin(name) != nullptr) {
      const Scenario builtin = load_builtin(name);
      if (toml_text(scenario_dict(builtin)) == text) return builtin;
    }
  }
  return parse_scenario(text, name.empty() ? "<dict>" : "<dict " + name + ">");
}

std::vector<Scenario> resolve_spec(py::handle spec) {
  std::vector<Scenario> out;
  if (py::isinstance<py::dict>(spec)) {
    out.push_back(scenario_from_dict(spec));
  } else if (is_path_like(spec)) {
    out = resolve_scenarios(path_text(spec));
  } else if (py::isinstance<py::list>(spec) || py::isinstance<py::tuple>(spec)) {
    for (py::handle s : spec)
      for (Scenario& sc : resolve_spec(s)) out.push_back(std::move(sc));
    if (out.empty()) throw py::value_error("no scenario given (an empty list)");
  } else {
    throw py::type_error("a scenario is a built-in name, a path, a dict from swarmform.scenario() "
                         "or a list of them; got " +
                         type_name(spec));
  }
  return out;
}

Scenario resolve_one(py::handle spec, const char* what) {
  std::vector<Scenario> all = resolve_spec(spec);
  if (all.size() != 1) {
    std::string names;
    for (const Scenario& s : all) names += (names.empty() ? "" : ", ") + s.name;
    throw py::value_error(std::string(what) + " takes one scenario; this is a group of " +
                          std::to_string(all.size()) + " (" + names + "): pass one of them");
  }
  return std::move(all.front());
}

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

// ---------------------------------------------------------------------------------------
// swarmform.Policy: a policy written in Python, run through the published interface
// ---------------------------------------------------------------------------------------
//
// A Python policy is a policy.hpp table like a plug-in's: PyPolicy (below) is a
// swarmform::plugin::Policy whose hooks call the Python object, its table is registered under
// the scenario's `library = "python:NAME"` (policy_library.hpp), and the campaign runner
// makes its per-run TablePolicy as for any plug-in. So a Python policy sees exactly the
// view a C++ plug-in sees, and its records are made by the same code.
//
// One campaign with a Python policy at a time: the object of the running campaign is
// `g_active` (set by run_policy, which holds the GIL and runs the campaign with jobs = 1).

/// The Python side of the running campaign.
struct ActivePolicy {
  py::object policy;                          ///< the swarmform.Policy instance
  std::optional<py::error_already_set> error;  ///< the first Python exception of a hook
};
ActivePolicy* g_active = nullptr;

[[noreturn]] void python_failed(py::error_already_set& e) {
  if (g_active && !g_active->error) g_active->error.emplace(std::move(e));
  throw std::runtime_error("the Python policy raised an exception");
}

class PyPolicy final : public swarmform::plugin::Policy {
 public:
  PyPolicy(const swarmform::plugin::Setup& s, const swarmform::plugin::Options& o) {
    py::gil_scoped_acquire gil;
    if (!g_active) throw std::runtime_error("no Python policy is running");
    self_ = g_active->policy;
    PySetup setup;
    setup.robots = s.robots();
    setup.robot_radius_m = s.robot_radius_m();
    setup.vision_short_m = s.vision_short_m();
    setup.vision_large_m = s.vision_large_m();
    setup.update_period_s = s.update_period_s();
    setup.sensing_period_s = s.sensing_period_s();
    setup.max_speed_mps = s.max_speed_mps();
    setup.time_limit_s = s.raw().time_limit_s;
    setup.formation = s.formation();
    setup.scenario = s.scenario();
    for (int k = 0; k < o.size(); ++k)
      setup.options[py::str(std::string(o.key(k)))] = py::str(std::string(o.value(k)));
    try {
      self_.attr("start")(setup);
      radius_ = self_.attr("sensing_radius")(setup).cast<double>();
      has_settled_ = py::hasattr(self_, "settled");
    } catch (py::error_already_set& e) {
      python_failed(e);
    } catch (const py::cast_error&) {
      throw std::runtime_error("sensing_radius() must return a number [m]");
    }
  }
  double sensing_radius() const override { return radius_; }

  void initialise(const swarmform::plugin::View& view, const swarmform::plugin::Writer& out) override {
    py::gil_scoped_acquire gil;
    py::object handle = py::cast(PyView{&view, "initialise"});  // owned by Python
    PyView& v = handle.cast<PyView&>();
    try {
      py::object res = self_.attr("initialise")(handle);
      v.view = nullptr;  // a view kept past its hook refuses to be read
      const int n = view.robots();
      if (res.is_none()) {  // every robot to its closest place
        for (int r = 0; r < n; ++r) {
          const swarmform_robot me = view.robot(r);
          out.set_goal(r, view.closest_place({me.x, me.y}));
        }
        return;
      }
      py::sequence seq = res.cast<py::sequence>();
      if (static_cast<int>(py::len(seq)) != n)
        throw std::runtime_error("initialise() returned " + std::to_string(py::len(seq)) +
                                 " entries for " + std::to_string(n) + " robots");
      for (int r = 0; r < n; ++r) apply(r, view.robot(r).goal, seq[static_cast<std::size_t>(r)], out);
    } catch (py::error_already_set& e) {
      v.view = nullptr;
      python_failed(e);
    }
  }

  void update(const swarmform::plugin::Sensed& in, const swarmform::plugin::View& view,
              const swarmform::plugin::Writer& out) override {
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) {  // Ctrl-C: stop the run here
      py::error_already_set e;
      python_failed(e);
    }
    py::object handle = py::cast(PyView{&view, "update"});  // owned by Python
    PyView& v = handle.cast<PyView&>();
    PySensed robot;
    robot.self = in.self();
    robot.sensed_at = in.sensed_at();
    for (const swarmform_robot& k : in) robot.neighbours.append(py::cast(k));
    try {
      py::object res = self_.attr("update")(py::cast(std::move(robot)), handle);
      v.view = nullptr;
      apply(in.id(), in.self().goal, res, out);
    } catch (py::error_already_set& e) {
      v.view = nullptr;
      python_failed(e);
    }
  }

  bool settled() const override {
    if (!has_settled_) return true;
    py::gil_scoped_acquire gil;
    try {
      return self_.attr("settled")().cast<bool>();
    } catch (py::error_already_set& e) {
      python_failed(e);
    }
  }

 private:
  py::object self_;
  double radius_ = 0.0;
  bool has_settled_ = false;

  static bool is_int(py::handle h) {
    return py::isinstance<py::int_>(h) && !py::isinstance<py::bool_>(h);
  }
  static bool is_place(py::handle h) {
    if (!(py::isinstance<py::tuple>(h) || py::isinstance<py::list>(h)) || py::len(h) != 2)
      return false;
    auto t = py::reinterpret_borrow<py::sequence>(h);
    return is_int(t[0]) && is_int(t[1]);
  }
  // A hook's answer for robot r: None (keep), a place (i, j), or (place or None, status)
  // with status None, a code or (code, name).
  static void apply(int r, swarmform_place current, py::handle res,
                    const swarmform::plugin::Writer& out) {
    if (res.is_none()) return;
    py::handle place = res, status;
    if (!is_place(res)) {
      if (!(py::isinstance<py::tuple>(res) || py::isinstance<py::list>(res)) || py::len(res) != 2 ||
          !(is_place(res[py::int_(0)]) || res[py::int_(0)].is_none()))
        throw std::runtime_error("robot " + std::to_string(r) +
                                 ": expected None, a place (i, j) or (place, status), got " +
                                 std::string(py::repr(res)));
      place = res[py::int_(0)];
      status = res[py::int_(1)];
    }
    if (!place.is_none()) {
      auto t = py::reinterpret_borrow<py::sequence>(place);
      const swarmform_place p{t[0].cast<int32_t>(), t[1].cast<int32_t>()};
      if (p.i != current.i || p.j != current.j) out.set_goal(r, p);
    }
    if (status && !status.is_none()) {
      int code = 0;
      std::string name;
      if (is_int(status)) {
        code = status.cast<int>();
        name = std::to_string(code);
      } else if ((py::isinstance<py::tuple>(status) || py::isinstance<py::list>(status)) &&
                 py::len(status) == 2 && is_int(status[py::int_(0)]) &&
                 py::isinstance<py::str>(status[py::int_(1)])) {
        code = status[py::int_(0)].cast<int>();
        name = status[py::int_(1)].cast<std::string>();
      } else {
        throw std::runtime_error("robot " + std::to_string(r) +
                                 ": a status is None, a code or (code, name), got " +
                                 std::string(py::repr(status)));
      }
      out.set_status(r, code, name.c_str());
    }
  }
};

/// One registered table per (name, version); the strings live as long as the table.
struct PyTable {
  std::string name, version, description;
  swarmform_policy_api table{};
};

py::list run_policy(py::object policy, py::dict scenario_dict, std::string key, std::string name,
                    std::string version, std::string hash, std::uint64_t seed, std::string rules,
                    std::vector<long> runs, std::string out, bool resume, bool overwrite,
                    bool quick, bool quiet, py::object callback, bool yes,
                    std::vector<std::string> command_line) {
  if (g_active) throw std::runtime_error("a campaign with a Python policy is already running");
  // Tables live for the process (a run may hold one); a new one per call is a few hundred bytes.
  static std::vector<std::unique_ptr<PyTable>> tables;
  auto t = std::make_unique<PyTable>();
  t->name = std::move(name);
  t->version = std::move(version);
  t->description = "a swarmform.Policy written in Python";
  t->table = swarmform::plugin::make_table<PyPolicy>(t->name.c_str(), t->version.c_str(),
                                                     t->description.c_str());
  register_policy_table(key, &t->table, hash);
  tables.push_back(std::move(t));

  std::vector<Scenario> scenarios = resolve_spec(scenario_dict);
  std::sort(runs.begin(), runs.end());
  runs.erase(std::unique(runs.begin(), runs.end()), runs.end());
  check_runs(scenarios, runs);
  if (resume && overwrite) throw py::value_error("resume and overwrite exclude each other");
  CampaignCommandOptions o;
  o.campaign.seed = seed;
  o.campaign.jobs = 1;  // one thread: the policy's Python state is one object
  o.campaign.quick = quick;
  o.campaign.resume = resume;
  o.campaign.overwrite = overwrite;
  o.campaign.quiet = quiet;
  o.campaign.runs = runs;
  o.campaign.command_line = std::move(command_line);
  o.rules = rules;
  o.yes = yes;
  std::atomic<bool> cancel{false};
  ActivePolicy active{policy, std::nullopt};
  o.campaign.cancel = &cancel;
  o.campaign.on_record = [&](long done, long total) {
    if (callback.is_none() || active.error) return;
    py::gil_scoped_acquire gil;
    try {
      callback(done, total);
    } catch (py::error_already_set& e) {
      active.error.emplace(std::move(e));
      cancel = true;
    }
  };
  g_active = &active;
  struct Reset {
    ~Reset() { g_active = nullptr; }
  } reset;
  std::vector<RunRecord> records;
  std::exception_ptr failure;
  {
    py::gil_scoped_release release;  // the hooks take it back (the runner's own thread)
    try {
      if (!out.empty()) {
        o.campaign.out = out;
        std::ostringstream tables_text;
        run_campaign_command(scenarios, o, tables_text);
      } else {
        const std::vector<Scenario> ruled = apply_rules_option(scenarios, rules);
        confirm_work(estimate_work(ruled, o), o.yes, "this campaign");
        TempFolder tmp;
        CampaignOptions c = o.campaign;
        c.out = tmp.path;
        c.rules_option = rules;
        const FolderLock lock(tmp.path);
        records = run_campaign(ruled, c).records;
      }
    } catch (...) {
      failure = std::current_exception();
    }
  }
  if (active.error) throw std::move(*active.error);
  if (failure) std::rethrow_exception(failure);
  if (!out.empty()) records = read_records(fs::path(out) / "runs.jsonl").records;
  return records_list(selected(records, scenarios, o.campaign));
}

}  // namespace swarmform_python

using namespace swarmform_python;

PYBIND11_MODULE(_core, m) {
  m.doc() = "swarmform's engine (see the swarmform package for the documented functions)";
  m.attr("version") = kToolVersion;
  m.attr("commit") = kGitCommit;
  m.attr("build_type") = kBuildType;
  m.attr("default_seed") = kDefaultCampaignSeed;
  m.attr("max_jobs") = kMaxJobs;
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ScenarioError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const std::invalid_argument& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
  m.def(
      "scenario",
      [](py::object spec) { return scenario_dict(resolve_one(spec, "scenario")); },
      py::arg("name_or_path"));
  m.def(
      "scenario_of",
      [](py::object spec) {
        // The dict a scenario argument stands for, after validation (names, paths, dicts).
        return scenario_dict(resolve_one(spec, "scenario"));
      },
      py::arg("scenario"));
  m.def("to_toml", [](py::object d) { return toml_text(d); }, py::arg("scenario"));
  m.def(
      "validate",
      [](py::object spec) {
        py::list names;
        for (const Scenario& s : resolve_spec(spec)) names.append(s.name);
        return names;
      },
      py::arg("scenario"));
  m.def("builtins", [] {
    py::list names;
    for (const BuiltinScenario& b : builtin_scenarios()) names.append(std::string(b.name));
    return names;
  });
  m.def("run", &run, py::arg("scenario"), py::arg("seed"), py::arg("jobs"), py::arg("rules"),
        py::arg("runs"), py::arg("out"), py::arg("resume"), py::arg("overwrite"),
        py::arg("quick"), py::arg("quiet"), py::arg("callback"), py::arg("yes"),
        py::arg("command_line"));
  m.def("load", &load, py::arg("dir"));
  m.def("run_policy", &run_policy, py::arg("policy"), py::arg("scenario"), py::arg("key"),
        py::arg("name"), py::arg("version"), py::arg("hash"), py::arg("seed"), py::arg("rules"),
        py::arg("runs"), py::arg("out"), py::arg("resume"), py::arg("overwrite"),
        py::arg("quick"), py::arg("quiet"), py::arg("callback"), py::arg("yes"),
        py::arg("command_line"));
  m.attr("policy_api_version") = SWARMFORM_POLICY_API_VERSION;
  m.attr("shared_words") = SWARMFORM_SHARED_WORDS;

  py::class_<swarmform_formation>(m, "Formation", "the formation geometry (swarmform_formation)")
      .def_property_readonly("shape", [](const swarmform_formation& f) {
        static const char* names[] = {"column", "arc", "wedge", "path"};
        return std::string(f.shape >= 0 && f.shape < 4 ? names[f.shape] : "column");
      })
      .def_readonly("columns", &swarmform_formation::columns)
      .def_readonly("rows", &swarmform_formation::rows)
      .def_readonly("spacing_m", &swarmform_formation::spacing_m)
      .def_property_readonly("origin", [](const swarmform_formation& f) { return py::make_tuple(f.origin.x, f.origin.y); })
      .def_property_readonly("column_dir", [](const swarmform_formation& f) { return py::make_tuple(f.column_dir.x, f.column_dir.y); })
      .def_property_readonly("f1", [](const swarmform_formation& f) { return py::make_tuple(f.f1.x, f.f1.y); })
      .def_property_readonly("f2", [](const swarmform_formation& f) { return py::make_tuple(f.f2.x, f.f2.y); })
      .def_property_readonly("offset", [](const swarmform_formation& f) { return py::make_tuple(f.offset.x, f.offset.y); });
  py::class_<swarmform_robot>(m, "Robot", "a robot as seen (swarmform_robot): itself, or a sensed neighbour")
      .def_readonly("id", &swarmform_robot::id)
      .def_property_readonly("obstacle", [](const swarmform_robot& r) { return (r.flags & SWARMFORM_ROBOT_OBSTACLE) != 0; })
      .def_property_readonly("goal", [](const swarmform_robot& r) { return py::make_tuple(r.goal.i, r.goal.j); })
      .def_readonly("status", &swarmform_robot::status)
      .def_readonly("x", &swarmform_robot::x)
      .def_readonly("y", &swarmform_robot::y)
      .def_readonly("heading", &swarmform_robot::heading)
      .def_readonly("vx", &swarmform_robot::vx)
      .def_readonly("vy", &swarmform_robot::vy)
      .def_readonly("radius", &swarmform_robot::radius)
      .def_readonly("distance", &swarmform_robot::distance)
      .def_property_readonly("shared", [](const swarmform_robot& r) {
        py::tuple t(SWARMFORM_SHARED_WORDS);
        for (int k = 0; k < SWARMFORM_SHARED_WORDS; ++k) t[static_cast<std::size_t>(k)] = r.shared[k];
        return t;
      })
      .def("__repr__", [](const swarmform_robot& r) {
        return "Robot(id=" + std::to_string(r.id) + ", x=" + std::to_string(r.x) + ", y=" +
               std::to_string(r.y) + ", goal=(" + std::to_string(r.goal.i) + ", " +
               std::to_string(r.goal.j) + "))";
      });
  py::class_<PySensed>(m, "Sensed", "what the updating robot knows (swarmform_sensed)")
      .def_property_readonly("self", [](const PySensed& s) { return s.self; })
      .def_property_readonly("id", [](const PySensed& s) { return s.self.id; })
      .def_property_readonly("x", [](const PySensed& s) { return s.self.x; })
      .def_property_readonly("y", [](const PySensed& s) { return s.self.y; })
      .def_property_readonly("heading", [](const PySensed& s) { return s.self.heading; })
      .def_property_readonly("goal", [](const PySensed& s) { return py::make_tuple(s.self.goal.i, s.self.goal.j); })
      .def_property_readonly("status", [](const PySensed& s) { return s.self.status; })
      .def_readonly("neighbours", &PySensed::neighbours)
      .def_readonly("sensed_at", &PySensed::sensed_at);
  py::class_<PySetup>(m, "Setup", "the run's constants (swarmform_policy_setup)")
      .def_readonly("robots", &PySetup::robots)
      .def_readonly("robot_radius_m", &PySetup::robot_radius_m)
      .def_readonly("vision_short_m", &PySetup::vision_short_m)
      .def_readonly("vision_large_m", &PySetup::vision_large_m)
      .def_readonly("update_period_s", &PySetup::update_period_s)
      .def_readonly("sensing_period_s", &PySetup::sensing_period_s)
      .def_readonly("max_speed_mps", &PySetup::max_speed_mps)
      .def_readonly("time_limit_s", &PySetup::time_limit_s)
      .def_readonly("formation", &PySetup::formation)
      .def_readonly("scenario", &PySetup::scenario)
      .def_readonly("options", &PySetup::options);
  py::class_<PyView>(m, "View", "the read-only view of the run (swarmform_policy_view), valid during its hook")
      .def_property_readonly("time", [](const PyView& v) { return v.get().time(); })
      .def_property_readonly("robots", [](const PyView& v) { return v.get().robots(); })
      .def_property_readonly("formation", [](const PyView& v) { return v.get().formation(); })
      .def("takes_part", [](const PyView& v, int r) { check_robot(v, r); return v.get().takes_part(r); }, py::arg("r"))
      .def("robot", [](const PyView& v, int r) { check_robot(v, r); return v.get().robot(r); }, py::arg("r"))
      .def("neighbours", [](const PyView& v, int r, double radius_m) {
        check_robot(v, r);
        std::vector<swarmform_robot> buf(16);
        int n = v.get().neighbours(r, radius_m, buf.data(), static_cast<int>(buf.size()));
        if (n > static_cast<int>(buf.size())) {
          buf.resize(static_cast<std::size_t>(n));
          n = v.get().neighbours(r, radius_m, buf.data(), n);
        }
        buf.resize(static_cast<std::size_t>(std::max(n, 0)));
        return buf;
      }, py::arg("r"), py::arg("radius_m"))
      .def("to_world", [](const PyView& v, double i, double j) {
        const swarmform_vec2 p = v.get().to_world(i, j);
        return py::make_tuple(p.x, p.y);
      }, py::arg("i"), py::arg("j"))
      .def("to_formation", [](const PyView& v, double x, double y) {
        const swarmform_vec2 p = v.get().to_formation({x, y});
        return py::make_tuple(p.x, p.y);
      }, py::arg("x"), py::arg("y"))
      .def("closest_place", [](const PyView& v, double x, double y) {
        const swarmform_place p = v.get().closest_place({x, y});
        return py::make_tuple(p.i, p.j);
      }, py::arg("x"), py::arg("y"))
      .def("random_u64", [](const PyView& v) { return v.get().random_u64(); })
      .def("random_uniform", [](const PyView& v) { return v.get().random_uniform(); });
  m.def("trace", &trace, py::arg("scenario"), py::arg("run"), py::arg("seed"),
        py::arg("rate_hz"), py::arg("rules"), py::arg("policy"), py::arg("quiet"),
        py::arg("callback"));
}
