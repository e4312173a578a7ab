// The random-disc run shared by tests, sweep and benchmark (local_run.hpp).
#include "swarmform/local/local_run.hpp"

#include <chrono>
#include <sstream>
#include <utility>

#include "swarmform/core/rng.hpp"
#include "swarmform/core/seed_streams.hpp"
#include "swarmform/core/start_geometry.hpp"

namespace swarmform::local {

std::string LocalRunSpec::describe() const {
  std::ostringstream os;
  os.precision(17);
  os << "n=" << robots << " n_c=" << columns << " d=" << spacing_m << " radius=" << radius_m
     << " sep=" << min_separation_m << " seed=" << seed << " limit=" << time_limit_s
     << (visibility == Visibility::EndOfStep ? " visibility=end-of-step" : "");
  return os.str();
}

FormationDef formation_of(const LocalRunSpec& spec) {
  FormationDef def;
  def.spacing_m = spec.spacing_m;
  def.columns = spec.columns;
  return def;
}

double disc_radius_floor(int robots, double min_separation_m) {
  return disc_radius(DiscRadiusRule::Packing030Floor5, robots, min_separation_m);
}

InitialConfiguration disc_start(const FormationSpace& formation, const LocalRunSpec& spec) {
  Rng rng(derive_seed(spec.seed, seed_stream::kLocalRunDisc));
  DiscStartOptions o;
  o.centre = formation.to_world(1.0, 0.5 * (spec.columns - 1));
  o.radius_m = spec.radius_m;
  o.min_separation_m = spec.min_separation_m;
  o.sampling = DiscSampling::PolarSigned;
  o.growth = DiscGrowth::Fixed;
  o.attempts = 1000000;
  o.interleaved_headings = true;  // each robot's heading right after its position
  DiscStart d = swarmform::disc_start(rng, spec.robots, o);
  InitialConfiguration init;
  init.positions = std::move(d.positions);
  init.headings = std::move(d.headings);
  return init;
}

LocalRunReport run_local(const LocalRunSpec& spec) {
  const auto start = std::chrono::steady_clock::now();
  const FormationSpace formation(formation_of(spec));
  SimulationParams sim;
  sim.time_limit_s = spec.time_limit_s;
  const InitialConfiguration init = disc_start(formation, spec);
  LocalPolicy policy(spec.local, spec.spacing_m, spec.visibility);
  Simulation s(formation, sim, init, policy,
               derive_seed(spec.seed, seed_stream::kLocalRunSimulation));
  LocalRunReport rep;
  rep.result = s.run();
  rep.decisions = policy.decisions();
  rep.state_hash = s.state_hash();
  rep.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return rep;
}

}  // namespace swarmform::local
