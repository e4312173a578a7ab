// swarmform._core: TOML <-> Python and scenario specs (module_internal.hpp).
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

}  // namespace swarmform_python
