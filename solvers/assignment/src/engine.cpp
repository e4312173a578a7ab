#include "swarmform/assignment/engine.hpp"

#include <stdexcept>
#include <string>

#include "swarmform/assignment/glpk_lp.hpp"
#include "swarmform/assignment/jonker_volgenant.hpp"

namespace swarmform::assignment {

Engine parse_engine(std::string_view name) {
  if (name == "glpk") return Engine::Glpk;
  if (name == "exact") return Engine::Exact;
  if (name == "glpk-dense") return Engine::GlpkDense;
  throw std::invalid_argument("unknown assignment engine '" + std::string(name) +
                              "': expected glpk, exact or glpk-dense");
}

std::string_view to_string(Engine engine) {
  switch (engine) {
    case Engine::Glpk:
      return "glpk";
    case Engine::Exact:
      return "exact";
    case Engine::GlpkDense:
      return "glpk-dense";
  }
  return "?";
}

Assignment solve(const CostMatrix& costs, Engine engine) {
  switch (engine) {
    case Engine::Exact:
      return solve_jonker_volgenant(costs);
    case Engine::Glpk:
      return solve_glpk(costs);
    case Engine::GlpkDense: {
      GlpkOptions options;
      options.formulation = LpFormulation::Dense;
      return solve_glpk(costs, options);
    }
  }
  throw std::invalid_argument("invalid assignment engine");
}

}  // namespace swarmform::assignment
