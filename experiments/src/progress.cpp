// ProgressLine (progress.hpp).
#include "swarmform/experiments/progress.hpp"

#include <unistd.h>

#include <cstdio>
#include <utility>

namespace swarmform::experiments {

ProgressLine::ProgressLine(long total, std::string noun, bool quiet)
    : total_(total), noun_(std::move(noun)), quiet_(quiet || total == 0), tty_(isatty(2) != 0) {
  start_ = last_ = Clock::now();
}

void ProgressLine::tick(long done) {
  if (quiet_) return;
  const auto now = Clock::now();
  const double since = std::chrono::duration<double>(now - last_).count();
  if (done < total_ && since < (tty_ ? 0.25 : 5.0)) return;
  last_ = now;
  const double el = std::chrono::duration<double>(now - start_).count();
  const double rate = el > 0 ? done / el : 0.0;
  const double eta = rate > 0 ? (total_ - done) / rate : 0.0;
  std::fprintf(stderr, "%sswarmform: %ld/%ld %s (%.0f%%), %.2f %s/s, elapsed %.0f s, ETA %.0f s%s",
               tty_ ? "\r" : "", done, total_, noun_.c_str(), 100.0 * done / total_, rate,
               noun_.c_str(), el, eta, tty_ ? "   " : "\n");
  if (tty_ && done >= total_) std::fprintf(stderr, "\n");
  std::fflush(stderr);
}

}  // namespace swarmform::experiments
