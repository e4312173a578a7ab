#pragma once
/// \file scenario_errors.hpp
/// Helpers shared by the scenario-reading tests: the error a text gives, and substring search.
#include <string>

#include "swarmform/experiments/scenario.hpp"

namespace swarmform::test {

/// The ScenarioError message of parsing `text` as file `file`, or "" if it parses.
inline std::string scenario_error(const std::string& text, const std::string& file = "bad.toml") {
  try {
    experiments::parse_scenario(text, file);
  } catch (const experiments::ScenarioError& e) {
    return e.what();
  }
  return "";
}

/// True when `part` occurs in `s`.
inline bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

}  // namespace swarmform::test
