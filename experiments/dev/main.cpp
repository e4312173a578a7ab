/// `swarmform-dev`: the developers' binary. The oracle verbs (orca, assign: one ORCA step and
/// one assignment against the reference tables), the core's step benchmark (step-bench) and
/// the CI gates (bench-compare, bench-history, science-check). The researchers' verbs are in
/// `swarmform` (experiments/cli/); both share the verb registry in experiments/cli/command.cpp.
#include "command.hpp"

int main(int argc, char** argv) {
  const swarmform::cli::Program program{
      "swarmform-dev",
      "swarmform-dev: oracle, benchmark and CI tools of swarmform (the simulator is `swarmform`)",
      {{"fault-table", "swarmform fault-table"},
       {"fill-table", "swarmform fill-table"},
       {"list", "swarmform list"},
       {"merge", "swarmform merge"},
       {"motion-table", "swarmform motion-table"},
       {"movement", "swarmform-dev step-bench"},
       {"reorganise-table", "swarmform reorganise-table"},
       {"report", "swarmform report"},
       {"reproduce", "swarmform reproduce"},
       {"run", "swarmform run"},
       {"show", "swarmform show"},
       {"sweep", "swarmform sweep"}}};
  return swarmform::cli::run_program(program, argc, argv);
}
