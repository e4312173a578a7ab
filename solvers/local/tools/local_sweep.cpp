// local_sweep: the convergence sweep of issue 4 (random-disc starts of the thesis's section 3,
// n_c = 4 and 10, d = 1.4 m). Prints one CSV line per run (with everything needed to replay it)
// and a summary: convergence rate and convergence-time quantiles per (n_c, robot-count bin).
//
//   local_sweep [--runs N] [--seed S] [--first I] [--max-rows R] [--max-robots M]
//               [--limit T] [--columns C] [--robots n] [--end-of-step]
//               [--replay-seed X --robots n --columns C --radius R]
//
// Run i uses seed derive_seed(S, i); n_c alternates 10, 4 (or --columns); n is uniform in
// [4, min(M, R n_c)] (thesis: at most 20 rows); the radius uniform in [floor(n), 20] m with
// floor(n) = disc_radius_floor (>= 5 m). A failed run is printed as a replay command.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "swarmform/core/rng.hpp"
#include "swarmform/local/local_run.hpp"

using namespace swarmform;
using namespace swarmform::local;

namespace {

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(pos);
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

struct Row {
  LocalRunSpec spec;
  LocalRunReport rep;
};

}  // namespace

int main(int argc, char** argv) {
  long runs = 20, first = 0;
  std::uint64_t seed = 2024;
  int max_rows = 20, max_robots = 200, columns = 0, robots = 0;
  double limit = 300.0, radius = 0.0;
  bool replay = false, end_of_step = false;
  std::uint64_t replay_seed = 0;
  for (int a = 1; a < argc; ++a) {
    auto next = [&] {
      return a + 1 < argc ? argv[++a]
                          : (std::fprintf(stderr, "missing value\n"), std::exit(2), argv[0]);
    };
    if (!std::strcmp(argv[a], "--runs"))
      runs = std::atol(next());
    else if (!std::strcmp(argv[a], "--first"))
      first = std::atol(next());
    else if (!std::strcmp(argv[a], "--seed"))
      seed = std::strtoull(next(), nullptr, 10);
    else if (!std::strcmp(argv[a], "--max-rows"))
      max_rows = std::atoi(next());
    else if (!std::strcmp(argv[a], "--max-robots"))
      max_robots = std::atoi(next());
    else if (!std::strcmp(argv[a], "--limit"))
      limit = std::atof(next());
    else if (!std::strcmp(argv[a], "--columns"))
      columns = std::atoi(next());
    else if (!std::strcmp(argv[a], "--robots"))
      robots = std::atoi(next());
    else if (!std::strcmp(argv[a], "--radius"))
      radius = std::atof(next());
    else if (!std::strcmp(argv[a], "--end-of-step"))
      end_of_step = true;
    else if (!std::strcmp(argv[a], "--replay-seed")) {
      replay = true;
      replay_seed = std::strtoull(next(), nullptr, 10);
    } else {
      std::fprintf(stderr, "unknown argument %s\n", argv[a]);
      return 2;
    }
  }
  std::vector<Row> rows;
  std::printf(
      "run,robots,columns,radius_m,seed,label,convergence_s,end_s,wall_s,vertical,horizontal,keep,"
      "closest,backup\n");
  const long count = replay ? 1 : runs;
  for (long i = first; i < first + count; ++i) {
    LocalRunSpec spec;
    spec.time_limit_s = limit;
    if (end_of_step) spec.visibility = Visibility::EndOfStep;
    if (replay) {
      spec.seed = replay_seed;
      spec.robots = robots;
      spec.columns = columns;
      spec.radius_m = radius;
    } else {
      spec.seed = derive_seed(seed, static_cast<std::uint64_t>(i));
      Rng rng(derive_seed(spec.seed, 0xC0DE));
      spec.columns = columns > 0 ? columns : (i % 2 == 0 ? 10 : 4);
      const int hi = robots > 0 ? robots : std::min(max_robots, max_rows * spec.columns);
      const int lo = robots > 0 ? robots : 4;
      spec.robots = lo + static_cast<int>(rng.below(static_cast<std::uint64_t>(hi - lo + 1)));
      const double rmin = disc_radius_floor(spec.robots, spec.min_separation_m);
      spec.radius_m = radius > 0 ? radius : rng.uniform(rmin, std::max(rmin, 20.0));
    }
    Row row{spec, run_local(spec)};
    const auto& d = row.rep.decisions;
    std::printf("%ld,%d,%d,%.17g,%llu,%s,%.4f,%.4f,%.3f,%ld,%ld,%ld,%ld,%ld\n", i, spec.robots,
                spec.columns, spec.radius_m, static_cast<unsigned long long>(spec.seed),
                std::string(to_string(row.rep.result.outcome.label)).c_str(),
                row.rep.result.outcome.convergence_time_s, row.rep.result.end_time_s,
                row.rep.wall_s, d.improve_vertical, d.improve_horizontal, d.keep, d.closest,
                d.backup);
    std::fflush(stdout);
    if (!row.rep.result.outcome.converged())
      std::fprintf(stderr,
                   "NOT CONVERGED (%s): replay with --replay-seed %llu --robots %d --columns %d "
                   "--radius %.17g --limit %g%s\n",
                   std::string(to_string(row.rep.result.outcome.label)).c_str(),
                   static_cast<unsigned long long>(spec.seed), spec.robots, spec.columns,
                   spec.radius_m, limit, end_of_step ? " --end-of-step" : "");
    rows.push_back(std::move(row));
  }
  // Summary per n_c and robot-count bin.
  struct Bin {
    int lo, hi;
  };
  const Bin bins[] = {{4, 16}, {17, 40}, {41, 80}, {81, 120}, {121, 200}};
  std::fprintf(stderr, "\nn_c  robots    runs  converged  p10[s]  median[s]  p90[s]  max[s]\n");
  long total = 0, ok = 0;
  for (int nc : {4, 10}) {
    for (const Bin& b : bins) {
      std::vector<double> t;
      long n = 0;
      for (const Row& r : rows) {
        if (r.spec.columns != nc || r.spec.robots < b.lo || r.spec.robots > b.hi) continue;
        ++n;
        if (r.rep.result.outcome.converged()) t.push_back(r.rep.result.outcome.convergence_time_s);
      }
      if (n == 0) continue;
      total += n;
      ok += static_cast<long>(t.size());
      std::fprintf(stderr, "%3d  %3d-%-3d  %6ld  %9zu  %6.2f  %9.2f  %6.2f  %6.2f\n", nc, b.lo,
                   b.hi, n, t.size(), quantile(t, 0.1), quantile(t, 0.5), quantile(t, 0.9),
                   t.empty() ? 0.0 : *std::max_element(t.begin(), t.end()));
    }
  }
  std::fprintf(stderr, "total %ld runs, %ld converged (%.1f %%)\n", total, ok,
               total ? 100.0 * ok / total : 0.0);
  return ok == total ? 0 : 1;
}
