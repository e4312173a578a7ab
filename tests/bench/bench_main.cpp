// The benchmark binary's main: Google Benchmark's own, plus the facts a stored result needs to
// be comparable later (reports/bench_compare.hpp refuses to compare two CPU models) in the JSON
// "context": build type, compiler and flags (fixed when this file is compiled), and whatever
// `--swarmform_context=KEY=VALUE` arguments the caller adds (ci/bench adds git_commit,
// cpu_model from lscpu and cores). Those arguments are removed before Google Benchmark parses
// the rest, so every --benchmark_* flag works as usual.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace {
constexpr const char kContextFlag[] = "--swarmform_context=";
}  // namespace

int main(int argc, char** argv) {
  benchmark::AddCustomContext("build_type", SWARMFORM_BENCH_BUILD_TYPE);
  benchmark::AddCustomContext("compiler", SWARMFORM_BENCH_COMPILER);
  benchmark::AddCustomContext("cxx_flags", SWARMFORM_BENCH_CXX_FLAGS);
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    if (i > 0 && std::strncmp(argv[i], kContextFlag, sizeof kContextFlag - 1) == 0) {
      const std::string kv = argv[i] + sizeof kContextFlag - 1;
      const auto eq = kv.find('=');
      if (eq == std::string::npos || eq == 0) {
        std::fprintf(stderr, "swarmform-bench: error: %s: expected KEY=VALUE\n", argv[i]);
        return 2;
      }
      benchmark::AddCustomContext(kv.substr(0, eq), kv.substr(eq + 1));
      continue;
    }
    rest.push_back(argv[i]);
  }
  int rest_argc = static_cast<int>(rest.size());
  rest.push_back(nullptr);
  benchmark::Initialize(&rest_argc, rest.data());
  if (benchmark::ReportUnrecognizedArguments(rest_argc, rest.data())) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
