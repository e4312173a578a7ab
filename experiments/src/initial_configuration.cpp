// Initial-configuration generators of the scenarios (see initial_configuration.hpp): the
// scenario's options turned into core/start_geometry.hpp's, whose draws give the positions.
#include "swarmform/experiments/initial_configuration.hpp"

#include <cstdio>
#include <utility>
#include <vector>
#include "toml.hpp"

#include "swarmform/core/rng.hpp"
#include "swarmform/core/seed_streams.hpp"
#include "swarmform/core/start_geometry.hpp"

namespace swarmform::experiments {
namespace {
// ":L" of robots.region[g].count in the scenario text, "" when it cannot be found (the text is
// parsed again: only on this error path, so Region need not carry source lines).
std::string region_count_line(const std::string& text, std::size_t g) {
  try {
    const toml::table root = toml::parse(text);
    const toml::array* regions = root["robots"]["region"].as_array();
    if (!regions || g >= regions->size()) return "";
    const toml::table* t = (*regions)[g].as_table();
    const toml::node* count = t ? t->get("count") : nullptr;
    if (!count) return "";
    char at[24];  // snprintf, not ":" + std::string (GCC 12's -Wrestrict false positive)
    std::snprintf(at, sizeof at, ":%u", static_cast<unsigned>(count->source().begin.line));
    return at;
  } catch (const std::exception&) {
    return "";
  }
}

/// Draws for one robot before a region (or a disc of that radius) counts as full.
constexpr long kAttempts = 2000;

}  // namespace

GeneratedConfiguration make_initial_configuration(const Scenario& sc, int n,
                                                  std::uint64_t run_seed) {
  const RobotsSpec& spec = sc.robots;
  GeneratedConfiguration out;
  switch (spec.generator) {
    case GeneratorKind::Explicit: {
      // Fixed: the same headings in every run and campaign seed; per run: from the run's seed.
      Rng rng(derive_seed(spec.headings_per_run ? run_seed : 0, seed_stream::kFixedHeadings));
      out.initial.positions = spec.positions;
      out.initial.headings = draw_headings(rng, spec.positions.size(), spec.heading_rad);
      return out;
    }
    case GeneratorKind::Regions: {
      Rng rng(derive_seed(spec.layout_seed, seed_stream::kLayout));
      std::vector<StartRegion> regions;
      for (const Region& reg : spec.regions)
        regions.push_back({reg.centre, reg.disc, reg.radius_m, reg.size, reg.count});
      RegionFill fill = fill_regions(rng, regions, spec.min_separation_m, kAttempts);
      if (fill.failed_region) {
        const std::size_t g = *fill.failed_region;
        char sep[32];  // %g: 0.8, not 0.800000
        std::snprintf(sep, sizeof sep, "%g", spec.min_separation_m);
        throw ScenarioError(
            sc.source + region_count_line(sc.text, g) + ": robots.region[" + std::to_string(g + 1) +
            "].count: the region cannot hold " + std::to_string(spec.regions[g].count) +
            " robots at min_separation_m = " + sep + " m (placed " +
            std::to_string(fill.placed_in_failed) + "; enlarge the region or lower the count)");
      }
      out.initial.positions = std::move(fill.positions);
      if (spec.headings_per_run) {  // the layout stays the scenario's; the headings the run's
        Rng run_rng(derive_seed(run_seed, seed_stream::kFixedHeadings));
        out.initial.headings = draw_headings(run_rng, out.initial.positions.size(), spec.heading_rad);
      } else {
        out.initial.headings = draw_headings(rng, out.initial.positions.size(), spec.heading_rad);
      }
      return out;
    }
    case GeneratorKind::Disc: {
      Rng rng(derive_seed(run_seed, seed_stream::kDiscStart));
      const FormationDef formation = sc.formation_for(n);
      const FormationSpace space(formation);
      DiscStartOptions o;
      o.centre =
          spec.disc_centre ? *spec.disc_centre : space.to_world(1.0, (formation.columns - 1) / 2.0);
      o.radius_m = rng.uniform(spec.radius_min_m, spec.radius_max_m);
      const double r_fit = disc_radius(DiscRadiusRule::Packing035, n, spec.min_separation_m);
      if (spec.fit_radius && o.radius_m < r_fit) o.radius_m = r_fit;
      o.min_separation_m = spec.min_separation_m;
      o.sampling =
          spec.uniform_area ? DiscSampling::SquareRejection : DiscSampling::SquareRejectionRadial;
      o.growth = DiscGrowth::RestartGrow;  // grow by 10 % where the robots would not fit
      o.attempts = kAttempts;
      o.growth_factor = 1.1;
      DiscStart d = disc_start(rng, n, o);
      out.disc_radius_m = d.radius_m;
      out.initial.positions = std::move(d.positions);
      out.initial.headings = draw_headings(rng, out.initial.positions.size(), spec.heading_rad);
      return out;
    }
  }
  return out;
}

}  // namespace swarmform::experiments
