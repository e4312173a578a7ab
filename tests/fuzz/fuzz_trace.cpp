// libFuzzer target: the trace reader behind `swarmform report` (read_trace, experiments/src/page.cpp),
// plain and gzip (issue 36). Each input is written as a trace file and read back; the first
// byte picks plain or gzip, so both readers see every shape. A trace may only be refused with
// std::runtime_error, and never take more memory than kMaxTraceBytes allows (-rss_limit_mb).
#include <unistd.h>
#include <zlib.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "swarmform/experiments/page.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  namespace fs = std::filesystem;
  static const fs::path dir =
      fs::temp_directory_path() / ("swarmform-fuzz-trace-" + std::to_string(getpid()));
  fs::create_directories(dir);
  const bool gzip = data[0] & 1;
  const fs::path path = dir / (gzip ? "fuzz-run0-local.csv.gz" : "fuzz-run0-local.csv");
  const char* body = reinterpret_cast<const char*>(data + 1);
  if (gzip) {
    // The bytes as they are (a corrupt gzip stream) or compressed (a valid stream of them).
    if (data[0] & 2) {
      gzFile f = gzopen(path.c_str(), "wb1");
      if (!f) return 0;
      gzwrite(f, body, static_cast<unsigned>(size - 1));
      gzclose(f);
    } else {
      std::FILE* f = std::fopen(path.c_str(), "wb");
      if (!f) return 0;
      std::fwrite(body, 1, size - 1, f);
      std::fclose(f);
    }
  } else {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) return 0;
    std::fwrite(body, 1, size - 1, f);
    std::fclose(f);
  }
  try {
    const swarmform::experiments::TraceData t = swarmform::experiments::read_trace(path);
    const std::size_t cells = t.times.size() * static_cast<std::size_t>(t.robots);
    if (t.x.size() != cells || t.goal_i.size() != cells || t.status.size() != cells)
      std::abort();  // every sample holds every robot, or the trace is refused
  } catch (const std::runtime_error&) {
    // the expected way to refuse an input
  }
  fs::remove(path);
  return 0;
}
