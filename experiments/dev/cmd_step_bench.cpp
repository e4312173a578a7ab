/// `swarmform-dev step-bench` (the `swarmform movement` of earlier releases): runs one
/// reference movement scenario (shared/bench/reference-scenarios.md: formation-N or circle-N)
/// with the core's movement (ORCA + drive + physics) and prints its metrics. A quick check of
/// the simulation core on its own; with --hash also Simulation::state_hash() after the last
/// step, the bit-exact fingerprint the determinism test (tests/cli/determinism.cmake)
/// compares across CPU code paths.
#include <chrono>
#include <cstdio>
#include <string>

#include <tbb/global_control.h>
#include <nlohmann/json.hpp>

#include "command.hpp"
#include "swarmform/core/movement_scenarios.hpp"
#include "swarmform/experiments/campaign_command.hpp"

namespace swarmform::cli {
namespace {

struct MovementOptions {
  std::string scenario = "formation";
  int robots = 200;
  long steps = 0;
  std::uint64_t seed = 1;
  std::string backend = "grid";
  int threads = 1;    ///< threads inside the step (Simulation::set_threads)
  bool hash = false;  ///< also print Simulation::state_hash() after the last step
  bool json = false;  ///< print one JSON object instead of the aligned text
};

void run_movement(const MovementOptions& o) {
  if (o.robots < 1 || o.robots > 1000000)
    throw UsageError("--robots = " + std::to_string(o.robots) +
                     " is out of range: allowed [1, 1000000]");
  // At most 10^9 steps (about 96 days simulated at 120 Hz, inside the 10^7 s time limit below,
  // after which a step would do nothing: 10^14 steps used to spin for days).
  if (o.steps < 0 || o.steps > 1000000000)
    throw UsageError("--steps = " + std::to_string(o.steps) +
                     " is out of range: allowed [0, 1000000000] (0 = the scenario's reference "
                     "length)");
  if (o.threads < 1 || o.threads > 1024)
    throw UsageError("--threads = " + std::to_string(o.threads) +
                     " is out of range: allowed [1, 1024]");
  const MovementScenario sc = movement_scenario(o.scenario, o.robots, o.seed);
  const long steps = o.steps > 0 ? o.steps : sc.steps;
  SimulationParams params;
  params.neighbour_backend = parse_neighbour_backend(o.backend);
  params.time_limit_s = 1e7;
  WorldGoalPolicy policy(sc.goals);
  const FormationSpace formation{FormationDef{}};
  // More threads than cores is the user's choice (TBB would otherwise cap them and warn).
  const tbb::global_control allow(tbb::global_control::max_allowed_parallelism,
                                  static_cast<std::size_t>(o.threads));
  Simulation sim(formation, params, sc.initial, policy, o.seed);
  sim.set_threads(o.threads);  // below kParallelMinRobots robots the step stays sequential
  const auto t0 = std::chrono::steady_clock::now();
  for (long s = 0; s < steps; ++s) sim.step();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const SimulationResult r = sim.result();
  double mean_goal_distance = 0.0;
  for (std::size_t k = 0; k < sim.state().size(); ++k)
    mean_goal_distance += abs(sim.state().position(k) - sc.goals[k]);
  mean_goal_distance /= static_cast<double>(sim.state().size());
  const double ns_per_robot_step = wall * 1e9 / (static_cast<double>(steps) * o.robots);
  if (o.json) {
    // Shortest round-trip doubles (%.17g): a script reads the same bits the text rounds.
    nlohmann::ordered_json j;
    j["scenario"] = o.scenario;
    j["robots"] = o.robots;
    j["seed"] = o.seed;
    j["backend"] = o.backend;
    j["threads"] = o.threads;
    j["step_chunks"] = sim.step_chunks();
    j["steps"] = r.steps;
    j["simulated_s"] = r.end_time_s;
    j["mean_goal_distance_m"] = mean_goal_distance;
    j["longest_path_m"] = r.longest_path_m;
    j["contacts"] = r.contacts;
    j["deepest_penetration_m"] = r.deepest_penetration_m;
    j["residual_penetration_m"] = r.residual_penetration_m;
    if (o.hash) {
      char hex[17];
      std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(sim.state_hash()));
      j["state_hash"] = hex;
    }
    j["wall_time_s"] = wall;
    j["ns_per_robot_step"] = ns_per_robot_step;
    write_stdout(j.dump(2) + "\n");
    return;
  }
  std::printf("scenario             %s-%d (seed %llu, backend %s)\n", o.scenario.c_str(), o.robots,
              static_cast<unsigned long long>(o.seed), o.backend.c_str());
  std::printf("threads              %d (step split into %zu chunk%s)\n", o.threads,
              sim.step_chunks(), sim.step_chunks() == 1 ? "" : "s");
  std::printf("simulated            %ld steps = %.3f s\n", r.steps, r.end_time_s);
  std::printf("mean goal distance   %.4f m\n", mean_goal_distance);
  std::printf("longest path         %.4f m\n", r.longest_path_m);
  std::printf("contacts             %ld\n", r.contacts);
  std::printf("deepest penetration  %.6f m (after resolution %.6f m)\n", r.deepest_penetration_m,
              r.residual_penetration_m);
  if (o.hash)
    std::printf("state hash           %016llx\n",
                static_cast<unsigned long long>(sim.state_hash()));
  std::printf("wall time            %.3f s = %.1f ns per robot-step\n", wall, ns_per_robot_step);
}

const CommandRegistration registration{
    "step-bench", [](CLI::App& app) {
      auto opts = std::make_shared<MovementOptions>();
      CLI::App* sub = app.add_subcommand(
          "step-bench",
          "run a reference movement scenario (formation-N / circle-N) and print its metrics");
      sub->add_option("--scenario", opts->scenario, "formation or circle")->capture_default_str();
      sub->add_option("--robots", opts->robots, "number of robots N")->capture_default_str();
      sub->add_option("--steps", opts->steps, "physics steps (0 = reference length)")
          ->capture_default_str();
      sub->add_option("--seed", opts->seed, "seed of the start positions and schedules")
          ->capture_default_str()
          ->check(experiments::check_seed_text);
      sub->add_option("--neighbours", opts->backend, "spatial index: grid or cgal")
          ->capture_default_str();
      sub->add_option("--threads", opts->threads,
                      "threads inside the step, 1 to 1024 (the state hash is the same for any; "
                      "fewer robots than 2000 always run on one)")
          ->capture_default_str();
      sub->add_flag("--hash", opts->hash,
                    "also print the state hash after the last step (bit-exact state check)");
      sub->add_flag("--json", opts->json,
                    "print the metrics as one JSON object (keys: scenario, robots, seed, backend, "
                    "threads, step_chunks, "
                    "steps, simulated_s, mean_goal_distance_m, longest_path_m, contacts, "
                    "deepest_penetration_m, residual_penetration_m, [state_hash,] wall_time_s, "
                    "ns_per_robot_step)");
      sub->callback([opts] { run_movement(*opts); });
    }};

}  // namespace
}  // namespace swarmform::cli
