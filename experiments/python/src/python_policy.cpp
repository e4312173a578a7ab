// swarmform._core: policies written in Python, run through the published interface
// (module_internal.hpp).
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
