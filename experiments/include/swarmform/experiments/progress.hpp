#pragma once
/// \file progress.hpp
/// The progress line of long commands on stderr: "swarmform: 120/608 runs (20%), 24.1 runs/s,
/// elapsed 5 s, ETA 20 s". On a terminal one line rewritten at most every 0.25 s; otherwise
/// (a log file, CI) a new line at most every 5 s, and always the last one. Not thread-safe:
/// parallel callers tick it under their own lock.
#include <chrono>
#include <string>

namespace swarmform::experiments {

class ProgressLine {
 public:
  /// `total` items called `noun` ("runs", "simulations"); `quiet` (or total 0): prints nothing.
  ProgressLine(long total, std::string noun, bool quiet);
  /// `done` of the total items are finished (non-decreasing); prints when due.
  void tick(long done);

 private:
  using Clock = std::chrono::steady_clock;
  long total_;
  std::string noun_;
  bool quiet_, tty_;
  Clock::time_point start_, last_;
};

}  // namespace swarmform::experiments
