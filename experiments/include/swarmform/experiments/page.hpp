#pragma once
/// \file page.hpp
/// `swarmform report DIR`: one self-contained HTML page (DIR/index.html) of a campaign's
/// output folder. No network and no CDN: every table, figure, record and trace is inline,
/// with its script (experiments/page/page.js) and style (page.css).
///
/// Sections: where it came from (manifest.json: tool version, commit, build, command line,
/// campaign seed, shard, times, CPU, host, and every scenario file verbatim), Tables 3.1 and
/// 3.2 (table-3-1.md, table-3-2.md, else summary.md), a sweep's table (sweep.md), every
/// DIR/fig-*.svg figure (as a data: image, never inline markup), the records
/// (runs.jsonl) as a table sorted by a click on a column, and a player for every trace file in
/// the traces folder (trace.hpp; default DIR/traces).
///
/// Player: titled with scenario, run, policy and seed (the run's record; a paired optimal run
/// shares its local record's seed); formation places as grey rings, every robot as a disc
/// coloured by its status (the palette is kStatusColours), a line from each robot to its
/// desired place, a scale bar labelled with its length, a time slider with the convergence
/// instant marked, play/pause, a speed choice and a legend of one sentence per status. The
/// traces of one run (local and paired optimal) sit side by side. Positions between samples
/// are interpolated linearly; status and desired place are the last sample's.
///
/// Layout (360 px to 2560 px): a viewport meta tag; wide tables scroll inside their own box;
/// figures at most 100 % wide; each canvas 100 % of its box (at most kPlayerWidth CSS px,
/// aspect kPlayerWidth : kPlayerHeight), drawn at its CSS size x devicePixelRatio.
///
/// World -> pixel mapping (documented so a test can compute where a robot must be drawn), for
/// a canvas kPlayerWidth x kPlayerHeight CSS pixels (any other size scales it): the world box B is the bounding box of every sampled robot position and every
/// drawn place, grown by kPlayerPadding_m on each side; scale s = min(W / width(B),
/// H / height(B)) px/m; a world point (x, y) is drawn at (W/2 + (x - cx) s, H/2 + (y - cy) s),
/// (cx, cy) the centre of B (y points down in both frames). The drawn places are every place
/// of rows 0 .. max(ceil(n / n_c) - 1, the largest row a robot was sent to).
///
/// Safety: every text from a file is escaped (HTML; inside the script every '<' and '>' as
/// \u003c / \u003e), and a Content-Security-Policy allows only the page's own inline script and
/// style (SHA-256 hashes), data: images and nothing fetched.
///
/// URL parameters: `index.html#t=1.5` shows only the first trace's player, at the top-left
/// corner of the page, paused at t = 1.5 s (for screenshots); `#trace=NAME&t=1.5` another
/// trace (NAME = its file name without .csv / .csv.gz).
///
/// Data size: each sample of each robot is stored as x, y in cm (int16), heading in 1/256 of a
/// turn (uint8), status (uint8) and desired place index i n_c + j (int32), base64-encoded:
/// 10 bytes, 13.3 characters; the 150-robot level 5 run 0 at 10 Hz (303 samples) is 0.6 MB, its
/// page with the optimal reference's trace 1.0 MB, and one frame draws in 3.7 ms in headless
/// Chromium without GPU on the 2-core development VM (60 frames/s need 16.7 ms).
#include <array>
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "swarmform/reports/svg.hpp"

namespace swarmform::experiments {

class FolderLock;  // output_folder.hpp

/// Largest decompressed trace text `report` reads [bytes]: 64 MiB (a 200-robot, 100 s run at
/// 10 Hz is about 16 MB); a larger file, or a gzip bomb, is refused once this much is read.
inline constexpr std::size_t kMaxTraceBytes = std::size_t{64} << 20;
/// Largest goal_i / goal_j in a trace (a row or column index), so that an index fits the page.
inline constexpr int kMaxTraceGoalIndex = 1000000;
/// Largest place table of one trace's player (rows reached by the goals x n_c).
inline constexpr long kMaxTracePlaces = 1000000;

/// Largest canvas size of the player, and its aspect ratio [CSS px].
inline constexpr int kPlayerWidth = 800;
inline constexpr int kPlayerHeight = 600;
/// Margin added around the world box of a trace on each side [m].
inline constexpr double kPlayerPadding_m = 1.0;
/// Fill colour of a robot disc by status code (0-7 the local method's Status, 8 none), the
/// same palette as the snapshot figures (reports/svg.hpp).
using reports::kStatusColours;
/// Status names of the trace files, in code order (kStatusColours); "" = code 8.
using reports::kStatusNames;

/// One trace file read back.
struct TraceData {
  std::string name;                 ///< file name without .csv / .csv.gz (NAME-runI-POLICY)
  std::string scenario;             ///< NAME
  long run = 0;                     ///< I
  std::string policy;               ///< POLICY
  int robots = 0;                   ///< n
  std::vector<double> times;        ///< (samples) [s]
  std::vector<double> x, y;         ///< (samples x robots) [m], sample-major
  std::vector<double> heading;      ///< (samples x robots) [rad]
  std::vector<int> goal_i, goal_j;  ///< (samples x robots)
  std::vector<int> status;          ///< (samples x robots) code 0-8 (kStatusNames)
};

/// Reads a trace file (plain or gzip). Throws std::runtime_error naming the file, line and
/// field: a bad header, a malformed number, robots out of order, samples of unequal size, a goal
/// index outside [-1, kMaxTraceGoalIndex], more than kMaxTraceBytes of (decompressed) text.
TraceData read_trace(const std::filesystem::path& path);

/// Writes DIR/index.html (atomically) from the output folder `dir` and the trace files in
/// `traces` (every *.csv / *.csv.gz; a missing DIR/traces means no players, any other missing
/// folder is an error and leaves the page as it was). The scenario of
/// each trace is read from DIR/manifest.json (its text as run), else the built-in of that
/// name; a trace of an unknown scenario is an error naming the file. Holds DIR's writer lock
/// (FolderLock) while it runs: refused while a campaign writes DIR. Returns the page's path.
std::filesystem::path write_html_report(const std::filesystem::path& dir,
                                        const std::filesystem::path& traces);
/// As above, for the campaign that holds DIR's writer lock `held` (taken once more it would
/// refuse its own holder): run, reproduce and sweep end with their page this way.
std::filesystem::path write_html_report(const std::filesystem::path& dir,
                                        const std::filesystem::path& traces,
                                        const FolderLock& held);

}  // namespace swarmform::experiments
