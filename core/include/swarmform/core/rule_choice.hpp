#pragma once
/// \file rule_choice.hpp
/// Where the thesis's printed text and the engine that produced its numbers (the public UE4
/// project `houskan/swarm`) disagree, both behaviours are kept and selected by name. Every such
/// choice is one `RuleChoice`; a rules profile (experiments/scenario.hpp) sets them together.
/// Each choice's two meanings are documented at the parameter that holds it and in the module
/// READMEs (core/README.md, solvers/local/README.md).
#include <optional>
#include <string_view>

namespace swarmform {

/// Which reading of an ambiguous or contradicted rule a run uses.
enum class RuleChoice : unsigned char {
  Text,    ///< as printed in the thesis
  Engine,  ///< as the thesis's own engine did it (houskan/swarm)
};

/// "text" or "engine".
constexpr std::string_view to_string(RuleChoice c) {
  return c == RuleChoice::Text ? "text" : "engine";
}

/// Parses "text" / "engine"; empty optional otherwise.
constexpr std::optional<RuleChoice> parse_rule_choice(std::string_view s) {
  if (s == "text") return RuleChoice::Text;
  if (s == "engine") return RuleChoice::Engine;
  return std::nullopt;
}

}  // namespace swarmform
