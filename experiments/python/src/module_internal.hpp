#pragma once
// What the files of swarmform._core share (module.cpp: the bindings; python_scenarios.cpp:
// TOML <-> Python and scenario specs; python_runs.cpp: campaigns, records and traces off the
// GIL; python_policy.cpp: policies written in Python). Private to the module.
#include <pybind11/pybind11.h>

#include <stdlib.h>

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "swarmform/core/policy.hpp"
#include "swarmform/experiments/campaign.hpp"
#include "swarmform/experiments/scenario.hpp"

namespace swarmform_python {

namespace py = pybind11;
namespace fs = std::filesystem;
using namespace swarmform::experiments;
using swarmform::reports::RunRecord;

// ---- TOML <-> Python, scenario specs (python_scenarios.cpp) ----
/// A scenario dict as TOML text (validated later by the scenario parser).
std::string toml_text(py::handle dict);
/// A scenario as a dict (its TOML tables, in text order).
py::dict scenario_dict(const Scenario& sc);
/// A name, path, dict or list of them as scenarios.
std::vector<Scenario> resolve_spec(py::handle spec);
/// resolve_spec() of exactly one scenario (`what` names the argument in errors).
Scenario resolve_one(py::handle spec, const char* what);

// ---- campaigns, records and traces (python_runs.cpp) ----
/// Runs `body` on a worker thread with the GIL released (see module.cpp's design note).
void run_interruptibly(
    const std::function<void(const std::atomic<bool>*, std::function<void(long, long)>)>& body,
    py::object callback);
/// Records as the dicts of their runs.jsonl lines.
py::list records_list(const std::vector<RunRecord>& records);
/// A temporary folder for a campaign without out=, removed on every way out.
struct TempFolder {
  fs::path path;
  TempFolder() {
    std::string pattern = (fs::temp_directory_path() / "swarmform-py-XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr)
      throw std::runtime_error("cannot make a temporary folder in " +
                               fs::temp_directory_path().string());
    path = pattern;
  }
  ~TempFolder() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  TempFolder(const TempFolder&) = delete;
  TempFolder& operator=(const TempFolder&) = delete;
};

/// Checks the run indices against the scenarios as the CLI checks --run.
void check_runs(const std::vector<Scenario>& scenarios, const std::vector<long>& runs);
/// The records a call returns (the listed runs, or every record of the scenarios).
std::vector<RunRecord> selected(const std::vector<RunRecord>& all,
                                const std::vector<Scenario>& scenarios, const CampaignOptions& o);
/// swarmform.run().
py::list run(py::object spec, std::uint64_t seed, int jobs, std::string rules,
             std::vector<long> runs, std::string out, bool resume, bool overwrite, bool quick,
             bool quiet, py::object callback, bool yes, std::vector<std::string> command_line);
/// swarmform.load().
py::list load(const std::string& dir);
/// swarmform.trace().
py::dict trace(py::object spec, long run, std::uint64_t seed, double rate_hz, std::string rules,
               std::string policy, bool quiet, py::object callback);

// ---- policies written in Python (python_policy.cpp) ----
/// Read-only handles passed to Python, valid during one hook (then `valid` is false).
struct PyView {
  const swarmform::plugin::View* view = nullptr;
  const char* hook = "";
  const swarmform::plugin::View& get() const {
    if (!view)
      throw std::runtime_error("a swarmform view is valid only during the hook it was given to");
    return *view;
  }
};

inline void check_robot(const PyView& v, int r) {
  if (r < 0 || r >= v.get().robots())
    throw py::index_error("robot " + std::to_string(r) + " is out of range [0, " +
                          std::to_string(v.get().robots()) + ")");
}

/// What the updating robot knows (swarmform_sensed), copied for Python.
struct PySensed {
  swarmform_robot self{};
  py::list neighbours;
  double sensed_at = 0.0;
};

/// The run's constants for Policy.start().
struct PySetup {
  int robots = 0;
  double robot_radius_m = 0, vision_short_m = 0, vision_large_m = 0, update_period_s = 0,
         sensing_period_s = 0, max_speed_mps = 0, time_limit_s = 0;
  swarmform_formation formation{};
  std::string scenario;
  py::dict options;
};

/// swarmform.Policy's campaign: runs `policy` through the published interface.
py::list run_policy(py::object policy, py::dict scenario_dict, std::string key, std::string name,
                    std::string version, std::string hash, std::uint64_t seed, std::string rules,
                    std::vector<long> runs, std::string out, bool resume, bool overwrite,
                    bool quick, bool quiet, py::object callback, bool yes,
                    std::vector<std::string> command_line);

}  // namespace swarmform_python
