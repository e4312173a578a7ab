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

using namespace swarmform_python;  // module_internal.hpp: the parts the bindings call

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
