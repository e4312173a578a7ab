// libFuzzer target: the scenario parser (experiments/src/scenario.cpp, toml++ underneath).
// Every input must either parse or throw ScenarioError: any other exception, a crash, a
// sanitizer report or __builtin_unreachable in toml++ is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "swarmform/experiments/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    (void)swarmform::experiments::parse_scenario(text, "fuzz.toml");
  } catch (const swarmform::experiments::ScenarioError&) {
    // the expected way to refuse an input
  }
  return 0;
}
