// `swarmform report`: the self-contained HTML page (see page.hpp).
#include "swarmform/experiments/page.hpp"

#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "swarmform/core/formation.hpp"
#include "swarmform/experiments/builtin.hpp"
#include "swarmform/experiments/csv.hpp"
#include "swarmform/experiments/output_folder.hpp"
#include "swarmform/experiments/records_io.hpp"
#include "swarmform/experiments/scenario.hpp"
#include "swarmform/reports/table.hpp"

namespace swarmform::experiments {

namespace {

// The page's script and style (experiments/page/page.{js,css}, embedded at configure
// time): kReportJs, kReportCss.
#include "report_assets.inc"

namespace fs = std::filesystem;

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error(p.string() + ": cannot be read");
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

/// The whole (decompressed) content of a plain or gzip file: zlib's gzread passes a file
/// that is not gzip through unchanged. Refused past kMaxTraceBytes of text, so a small gzip
/// bomb (or /dev/zero) cannot take the machine's memory.
std::string read_maybe_gzip(const fs::path& p) {
  gzFile f = gzopen(p.c_str(), "rb");
  if (!f) throw std::runtime_error(p.string() + ": cannot be read");
  std::string out;
  char buf[1 << 16];
  int got = 0;
  while ((got = gzread(f, buf, sizeof buf)) > 0) {
    if (out.size() + static_cast<std::size_t>(got) > kMaxTraceBytes) {
      gzclose(f);
      throw std::runtime_error(
          p.string() + ": more than " + std::to_string(kMaxTraceBytes >> 20) +
          " MiB of trace text (decompressed), refused: the limit of `report` (trace fewer runs "
          "or at a lower --trace-rate)");
    }
    out.append(buf, static_cast<std::size_t>(got));
  }
  const bool bad = got < 0;
  gzclose(f);
  if (bad) throw std::runtime_error(p.string() + ": corrupt gzip data");
  return out;
}

using reports::html_escape;

std::string base64(const std::vector<std::uint8_t>& bytes);

/// JSON text safe inside <script>: every '<' and '>' (which JSON has only inside strings) as
/// \u003c / \u003e, so neither "</script>" nor "<!--" (the HTML parser's "script data escaped"
/// state, which swallows the real end tag) can appear, whatever a file's text holds.
std::string script_safe(const std::string& json) {
  std::string o;
  o.reserve(json.size());
  for (const char c : json) {
    if (c == '<')
      o += "\\u003c";
    else if (c == '>')
      o += "\\u003e";
    else
      o += c;
  }
  return o;
}

/// SHA-256 (FIPS 180-4) of `text`, base64: the Content-Security-Policy hash of the page's own
/// inline script and style.
std::string sha256_base64(const std::string& text) {
  static constexpr std::uint32_t k[64] = {
      0x428a2f98, 0x71374491, 0xb5c0fbcf, 0xe9b5dba5, 0x3956c25b, 0x59f111f1, 0x923f82a4,
      0xab1c5ed5, 0xd807aa98, 0x12835b01, 0x243185be, 0x550c7dc3, 0x72be5d74, 0x80deb1fe,
      0x9bdc06a7, 0xc19bf174, 0xe49b69c1, 0xefbe4786, 0x0fc19dc6, 0x240ca1cc, 0x2de92c6f,
      0x4a7484aa, 0x5cb0a9dc, 0x76f988da, 0x983e5152, 0xa831c66d, 0xb00327c8, 0xbf597fc7,
      0xc6e00bf3, 0xd5a79147, 0x06ca6351, 0x14292967, 0x27b70a85, 0x2e1b2138, 0x4d2c6dfc,
      0x53380d13, 0x650a7354, 0x766a0abb, 0x81c2c92e, 0x92722c85, 0xa2bfe8a1, 0xa81a664b,
      0xc24b8b70, 0xc76c51a3, 0xd192e819, 0xd6990624, 0xf40e3585, 0x106aa070, 0x19a4c116,
      0x1e376c08, 0x2748774c, 0x34b0bcb5, 0x391c0cb3, 0x4ed8aa4a, 0x5b9cca4f, 0x682e6ff3,
      0x748f82ee, 0x78a5636f, 0x84c87814, 0x8cc70208, 0x90befffa, 0xa4506ceb, 0xbef9a3f7,
      0xc67178f2};
  std::uint32_t h[8] = {0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a,
                        0x510e527f, 0x9b05688c, 0x1f83d9ab, 0x5be0cd19};
  std::vector<std::uint8_t> m(text.begin(), text.end());
  const std::uint64_t bits = static_cast<std::uint64_t>(text.size()) * 8;
  m.push_back(0x80);
  while (m.size() % 64 != 56) m.push_back(0);
  for (int b = 7; b >= 0; --b) m.push_back(static_cast<std::uint8_t>(bits >> (8 * b)));
  auto rot = [](std::uint32_t x, int n) { return (x >> n) | (x << (32 - n)); };
  for (std::size_t off = 0; off < m.size(); off += 64) {
    std::uint32_t w[64];
    for (int t = 0; t < 16; ++t)
      w[t] = (std::uint32_t{m[off + 4 * t]} << 24) | (std::uint32_t{m[off + 4 * t + 1]} << 16) |
             (std::uint32_t{m[off + 4 * t + 2]} << 8) | std::uint32_t{m[off + 4 * t + 3]};
    for (int t = 16; t < 64; ++t) {
      const std::uint32_t s0 = rot(w[t - 15], 7) ^ rot(w[t - 15], 18) ^ (w[t - 15] >> 3);
      const std::uint32_t s1 = rot(w[t - 2], 17) ^ rot(w[t - 2], 19) ^ (w[t - 2] >> 10);
      w[t] = w[t - 16] + s0 + w[t - 7] + s1;
    }
    std::uint32_t a = h[0], b = h[1], c = h[2], d = h[3], e = h[4], f = h[5], g = h[6], hh = h[7];
    for (int t = 0; t < 64; ++t) {
      const std::uint32_t t1 =
          hh + (rot(e, 6) ^ rot(e, 11) ^ rot(e, 25)) + ((e & f) ^ (~e & g)) + k[t] + w[t];
      const std::uint32_t t2 =
          (rot(a, 2) ^ rot(a, 13) ^ rot(a, 22)) + ((a & b) ^ (a & c) ^ (b & c));
      hh = g;
      g = f;
      f = e;
      e = d + t1;
      d = c;
      c = b;
      b = a;
      a = t1 + t2;
    }
    h[0] += a;
    h[1] += b;
    h[2] += c;
    h[3] += d;
    h[4] += e;
    h[5] += f;
    h[6] += g;
    h[7] += hh;
  }
  std::vector<std::uint8_t> digest;
  for (const std::uint32_t v : h)
    for (int b = 3; b >= 0; --b) digest.push_back(static_cast<std::uint8_t>(v >> (8 * b)));
  return base64(digest);
}

std::string json_string(const std::string& s) {
  std::string o = "\"";
  for (const unsigned char c : s) {
    if (c == '"' || c == '\\') {
      o += '\\';
      o += static_cast<char>(c);
    } else if (c < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", c);
      o += b;
    } else {
      o += static_cast<char>(c);
    }
  }
  return o + "\"";
}

std::string base64(const std::vector<std::uint8_t>& bytes) {
  static const char* abc = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string o;
  o.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::uint32_t b0 = bytes[i];
    const std::uint32_t b1 = i + 1 < bytes.size() ? bytes[i + 1] : 0;
    const std::uint32_t b2 = i + 2 < bytes.size() ? bytes[i + 2] : 0;
    const std::uint32_t v = (b0 << 16) | (b1 << 8) | b2;
    o += abc[(v >> 18) & 63];
    o += abc[(v >> 12) & 63];
    o += i + 1 < bytes.size() ? abc[(v >> 6) & 63] : '=';
    o += i + 2 < bytes.size() ? abc[v & 63] : '=';
  }
  return o;
}

/// `html` inside a box that scrolls sideways, so a wide table never widens the page (360 px).
std::string wide(const std::string& html) { return "<div class=\"wide\">\n" + html + "</div>\n"; }

/// The table NAME.json of `dir` (its value, reports/table.hpp) as HTML; a folder written before
/// the table values (NAME.md only) shows its Markdown as preformatted text; "" when neither.
std::string table_html(const fs::path& dir, const std::string& name) {
  const fs::path json = dir / (name + ".json"), md = dir / (name + ".md");
  if (fs::exists(json))
    return wide(reports::render_html(reports::table_from_json(read_all(json), json.string())));
  if (fs::exists(md)) return wide("<pre>" + html_escape(read_all(md)) + "</pre>\n");
  return {};
}

double field(const std::string& text, const fs::path& p, std::size_t line, const char* name) {
  const auto v = parse_double(text);
  if (!v)
    throw std::runtime_error(p.string() + ":" + std::to_string(line) + ": field '" + name + "': '" +
                             text + "' is not a number");
  return *v;
}

/// The scenario a trace belongs to: the manifest's text, else the built-in.
std::optional<Scenario> trace_scenario(const std::optional<Manifest>& m, const std::string& name) {
  if (m)
    for (const ManifestScenario& s : m->scenarios)
      if (s.name == name) {
        Scenario sc = parse_scenario(s.text, s.source);
        sc.name = s.name;
        return sc;
      }
  for (const BuiltinScenario& b : builtin_scenarios())
    if (b.name == name) return load_builtin(name);
  return std::nullopt;
}

void put_i16(std::vector<std::uint8_t>& b, long v) {
  v = std::clamp(v, -32768L, 32767L);
  const auto u = static_cast<std::uint16_t>(static_cast<std::int16_t>(v));
  b.push_back(static_cast<std::uint8_t>(u & 0xff));
  b.push_back(static_cast<std::uint8_t>(u >> 8));
}
void put_i32(std::vector<std::uint8_t>& b, long v) {
  const auto u = static_cast<std::uint32_t>(static_cast<std::int32_t>(v));
  for (int k = 0; k < 4; ++k) b.push_back(static_cast<std::uint8_t>((u >> (8 * k)) & 0xff));
}

/// The player's data of one trace as a JS object literal (see page.hpp, "Data size").
std::string trace_json(const TraceData& t, const Scenario& sc) {
  const FormationSpace space(sc.formation);
  const int nc = sc.formation.columns;
  const std::size_t samples = t.times.size(), n = static_cast<std::size_t>(t.robots);
  // Places: every place of rows 0 .. max(ceil(n / n_c) - 1, the largest desired row); indices
  // k = i n_c + j.
  long rows = (t.robots + nc - 1) / nc;
  for (const int i : t.goal_i) rows = std::max(rows, static_cast<long>(i) + 1);
  if (rows * nc > kMaxTracePlaces)
    throw std::runtime_error(
        "trace " + t.name + ": its goals reach row " + std::to_string(rows - 1) + ", " +
        std::to_string(rows * nc) + " places of n_c = " + std::to_string(nc) + " (about " +
        std::to_string(rows * nc * 7 / 1000000 + 1) + " MB in the page), more than the limit of " +
        std::to_string(kMaxTracePlaces) + " places");
  const long max_k = rows * nc - 1;
  const std::vector<char> drawn(static_cast<std::size_t>(max_k + 1), 1);
  double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
  auto grow = [&](double x, double y) {
    x0 = std::min(x0, x);
    x1 = std::max(x1, x);
    y0 = std::min(y0, y);
    y1 = std::max(y1, y);
  };
  for (std::size_t k = 0; k < t.x.size(); ++k) grow(t.x[k], t.y[k]);
  std::vector<std::uint8_t> places;
  for (long k = 0; k <= max_k; ++k) {
    const Vec2 w = space.to_world(Place{static_cast<int>(k / nc), static_cast<int>(k % nc)});
    put_i16(places, std::lround(w.x * 100.0));
    put_i16(places, std::lround(w.y * 100.0));
    places.push_back(drawn[static_cast<std::size_t>(k)]);
    if (drawn[static_cast<std::size_t>(k)]) grow(w.x, w.y);
  }
  std::vector<std::uint8_t> xy, hs, goals;
  xy.reserve(samples * n * 4);
  hs.reserve(samples * n * 2);
  goals.reserve(samples * n * 4);
  for (std::size_t k = 0; k < t.x.size(); ++k) {
    put_i16(xy, std::lround(t.x[k] * 100.0));
    put_i16(xy, std::lround(t.y[k] * 100.0));
    const double turn = t.heading[k] / (2.0 * 3.14159265358979323846);
    hs.push_back(static_cast<std::uint8_t>(
        static_cast<long>(std::lround((turn - std::floor(turn)) * 256.0)) & 0xff));
    hs.push_back(static_cast<std::uint8_t>(t.status[k]));
    put_i32(goals, static_cast<long>(t.goal_i[k]) * nc + t.goal_j[k]);
  }
  std::ostringstream o;
  o.precision(17);
  o << "{\"name\":" << json_string(t.name) << ",\"scenario\":" << json_string(t.scenario)
    << ",\"description\":" << json_string(sc.description) << ",\"run\":" << t.run
    << ",\"policy\":" << json_string(t.policy) << ",\"robots\":" << t.robots
    << ",\"columns\":" << nc << ",\"spacing\":" << sc.formation.spacing_m
    << ",\"radius\":" << sc.simulation.robot_radius_m << ",\"box\":[" << x0 - kPlayerPadding_m
    << "," << y0 - kPlayerPadding_m << "," << x1 + kPlayerPadding_m << "," << y1 + kPlayerPadding_m
    << "],\"times\":[";
  for (std::size_t s = 0; s < samples; ++s) o << (s ? "," : "") << t.times[s];
  o << "],\"places\":\"" << base64(places) << "\",\"xy\":\"" << base64(xy) << "\",\"hs\":\""
    << base64(hs) << "\",\"goals\":\"" << base64(goals) << "\"}";
  return o.str();
}

}  // namespace

TraceData read_trace(const fs::path& path) {
  TraceData t;
  std::string file = path.filename().string();
  for (const char* ext : {".csv.gz", ".csv"})
    if (file.size() > std::strlen(ext) && file.ends_with(ext)) {
      file.resize(file.size() - std::strlen(ext));
      break;
    }
  t.name = file;
  const auto dash = file.rfind('-');
  const auto run_at = dash == std::string::npos ? std::string::npos : file.rfind("-run", dash - 1);
  if (dash == std::string::npos || run_at == std::string::npos || run_at == 0)
    throw std::runtime_error(path.string() +
                             ": not a trace file name (expected NAME-runI-POLICY.csv[.gz])");
  t.scenario = file.substr(0, run_at);
  t.policy = file.substr(dash + 1);
  try {
    std::size_t used = 0;
    const std::string run = file.substr(run_at + 4, dash - run_at - 4);
    t.run = std::stol(run, &used);
    if (used != run.size() || t.run < 0) throw std::invalid_argument("run");
  } catch (const std::logic_error&) {
    throw std::runtime_error(path.string() +
                             ": not a trace file name (expected NAME-runI-POLICY.csv[.gz])");
  }
  const std::string text = read_maybe_gzip(path);
  std::size_t pos = 0, line = 0;
  int expected = 0;  // next robot id in the current sample
  std::vector<std::string_view> f;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string_view row(text.data() + pos, end - pos);
    pos = end + 1;
    ++line;
    if (!row.empty() && row.back() == '\r') row.remove_suffix(1);
    if (line == 1) {
      if (row !=
          "t_s,robot,x_m,y_m,heading_rad,speed_mps,goal_i,goal_j,status,link_top,"
          "link_left,link_down,link_right")
        throw std::runtime_error(path.string() + ":1: not a swarmform trace header");
      continue;
    }
    if (row.empty()) continue;
    f.clear();
    std::size_t a = 0;
    while (true) {
      const std::size_t c = row.find(',', a);
      f.push_back(row.substr(a, c == std::string_view::npos ? row.size() - a : c - a));
      if (c == std::string_view::npos) break;
      a = c + 1;
    }
    const std::string where = path.string() + ":" + std::to_string(line);
    if (f.size() != 13)
      throw std::runtime_error(where + ": " + std::to_string(f.size()) + " fields, expected 13");
    const double time = field(std::string(f[0]), path, line, "t_s");
    // Range-checked before the cast: a double outside int's range is undefined to convert.
    const double robot_value = field(std::string(f[1]), path, line, "robot");
    if (!(robot_value >= 0.0 && robot_value <= kMaxTraceGoalIndex) ||
        robot_value != std::floor(robot_value))
      throw std::runtime_error(where + ": field 'robot': " + std::string(f[1]) +
                               " is not an integer in [0, " + std::to_string(kMaxTraceGoalIndex) +
                               "]");
    const int robot = static_cast<int>(robot_value);
    if (robot == 0) {
      if (!t.times.empty() && expected != t.robots)
        throw std::runtime_error(where + ": sample at t = " + std::to_string(t.times.back()) +
                                 " has " + std::to_string(expected) + " robots, expected " +
                                 std::to_string(t.robots));
      if (!t.times.empty() && !(time > t.times.back()))
        throw std::runtime_error(where + ": field 't_s': times must increase");
      t.times.push_back(time);
      expected = 0;
    }
    if (t.times.empty() || robot != expected || time != t.times.back())
      throw std::runtime_error(
          where + ": field 'robot': expected robot " + std::to_string(expected) +
          " of the sample at t = " +
          (t.times.empty() ? std::string("?") : std::to_string(t.times.back())));
    ++expected;
    if (t.times.size() == 1) t.robots = expected;
    t.x.push_back(field(std::string(f[2]), path, line, "x_m"));
    t.y.push_back(field(std::string(f[3]), path, line, "y_m"));
    t.heading.push_back(field(std::string(f[4]), path, line, "heading_rad"));
    // Goal indices become a place table of (largest row + 1) x n_c entries: bounded here,
    // before anything is sized from them.
    auto index = [&](std::string_view text, const char* name) {
      const double v = field(std::string(text), path, line, name);
      if (!(v >= -1.0 && v <= kMaxTraceGoalIndex) || v != std::floor(v))
        throw std::runtime_error(where + ": field '" + name + "': " + std::string(text) +
                                 " is not an integer in [-1, " +
                                 std::to_string(kMaxTraceGoalIndex) + "]");
      return static_cast<int>(v);
    };
    t.goal_i.push_back(index(f[6], "goal_i"));
    t.goal_j.push_back(index(f[7], "goal_j"));
    int code = -1;
    for (std::size_t k = 0; k < kStatusNames.size(); ++k)
      if (f[8] == kStatusNames[k]) code = static_cast<int>(k);
    if (code < 0)
      throw std::runtime_error(where + ": field 'status': '" + std::string(f[8]) +
                               "' is not a status (MOVING, FULL, C_LEFT, ..., or empty)");
    t.status.push_back(code);
  }
  if (t.times.empty()) throw std::runtime_error(path.string() + ": no samples");
  if (expected != t.robots)
    throw std::runtime_error(path.string() + ": the last sample has " + std::to_string(expected) +
                             " robots, expected " + std::to_string(t.robots) + " (truncated?)");
  return t;
}

fs::path write_html_report(const fs::path& dir, const fs::path& traces) {
  if (!fs::is_directory(dir))
    throw std::runtime_error(
        std::string("'")
            .append(dir.string())
            .append("' is not a folder (an output folder of run, reproduce, sweep or merge)"));
  // The writer's lock: a page made while a campaign writes the folder would be stale at once
  // (and index.html is written there).
  const FolderLock lock(dir);
  return write_html_report(dir, traces, lock);
}

fs::path write_html_report(const fs::path& dir, const fs::path& traces, const FolderLock&) {
  const std::optional<Manifest> manifest = read_manifest(dir);
  std::ostringstream page;
  // A strict Content-Security-Policy: nothing is fetched, and only the page's own inline style
  // and script (by their SHA-256) run; the figures are data: images (an SVG as <img> runs no
  // script). Everything taken from a file is escaped as well: the policy is the second wall.
  const std::string style = std::string("\n") + kReportCss;
  page << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
       << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
       << "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; "
          "img-src data:; style-src 'sha256-"
       << sha256_base64(style) << "'; script-src 'sha256-@SCRIPT_HASH@'; base-uri 'none'; "
       << "form-action 'none'\">\n<title>swarmform report: " << html_escape(dir.filename().string())
       << "</title>\n<style>" << style
       << "</style></head>\n<body>\n<div id=\"sections\">\n<h1>swarmform report</h1>\n";

  // Where it came from.
  page << "<section id=\"provenance\"><h2>Where it came from</h2>\n";
  if (manifest) {
    const Manifest& m = *manifest;
    std::string cmd;
    for (const std::string& a : m.command_line) cmd += (cmd.empty() ? "" : " ") + a;
    page << "<table class=\"kv\">\n";
    auto row = [&](const char* k, const std::string& v) {
      page << "<tr><th>" << k << "</th><td>" << html_escape(v) << "</td></tr>\n";
    };
    row("tool", m.tool + " " + m.version + " (" + m.build_type + " build)");
    row("commit", m.git_commit);
    row("command line", cmd);
    row("campaign seed", std::to_string(m.campaign_seed));
    row("shard", m.shard);
    row("start / end (UTC)", m.start_time + " / " + (m.end_time.empty() ? "-" : m.end_time));
    row("CPU, host", m.cpu_model + ", " + m.host);
    page << "</table>\n<h3>Scenario files</h3>\n";
    for (const ManifestScenario& s : m.scenarios) {
      page << "<details><summary>" << html_escape(s.name) << " <span class=\"dim\">("
           << html_escape(s.source) << ", " << html_escape(s.hash) << ")</span></summary><pre>"
           << html_escape(s.text) << "</pre></details>\n";
      // The records' baseline is not the file's (the engine profile's swap): said beside the
      // file, visible without opening it. A text this build cannot parse gets no note.
      std::string note;
      try {
        const Scenario sc = parse_scenario(s.text, s.source);
        if (sc.pairing != Pairing::None || sc.policy == PolicyKind::Optimal)
          note = sc.baseline_note;
      } catch (const std::exception&) {
      }
      if (!note.empty())
        page << "<p class=\"baseline-note\">" << html_escape(s.name) << ": " << html_escape(note)
             << ".</p>\n";
    }
  } else {
    page << "<p>No manifest.json in this folder (written before swarmform recorded one).</p>\n";
  }
  page << "</section>\n";

  // Tables.
  page << "<section id=\"tables\"><h2>Tables</h2>\n";
  bool any_table = false;
  for (const char* name : {"table-3-1", "table-3-2"}) {
    const std::string html = table_html(dir, name);
    page << html;
    any_table = any_table || !html.empty();
  }
  if (!any_table) {
    const std::string html = table_html(dir, "summary");
    page << (html.empty() ? std::string("<p>No tables in this folder.</p>\n") : html);
  }
  page << "</section>\n";

  // The sweep table (sweep.json of a `sweep` folder: intervals, wall time, robot-steps/s).
  if (const std::string html = table_html(dir, "sweep"); !html.empty())
    page << "<section id=\"sweep\"><h2>Sweep</h2>\n<p class=\"dim\">sweep.md (also sweep.csv, "
            "sweep.tex): one row per grid point.</p>\n"
         << html << "</section>\n";

  // A study's table (study.json of a `swarmform study NAME` folder, experiments/study.hpp).
  if (const std::string html = table_html(dir, "study"); !html.empty())
    page << "<section id=\"study\"><h2>Study"
         << (manifest && !manifest->study.name.empty() ? " " + html_escape(manifest->study.name)
                                                       : std::string())
         << "</h2>\n<p class=\"dim\">study.md (also study.csv, study.tex): the study's table, "
            "built from the records (runs.jsonl).</p>\n"
         << html << "</section>\n";

  // Figures.
  // Only the figures swarmform writes (campaign_outputs.cpp's names, for the manifest's
  // scenarios), each as a data: image: an SVG planted in the folder is not shown, and none can
  // run script.
  auto ours = [&](const std::string& f) {
    for (const char* fixed : {"fig-sweep-time.svg", "fig-sweep-ratio.svg", "fig-sweep-wall.svg"})
      if (f == fixed) return true;
    for (const char* prefix :
         {"fig-3-1-", "fig-3-2-ratio-", "fig-time-vs-robots-", "fig-motion-error-"}) {
      if (f.rfind(prefix, 0) != 0 || !f.ends_with(".svg")) continue;
      if (!manifest) return true;  // an older folder: the name pattern is all there is
      const std::string name = f.substr(std::strlen(prefix), f.size() - std::strlen(prefix) - 4);
      for (const ManifestScenario& s : manifest->scenarios)
        if (s.name == name) return true;
    }
    return false;
  };
  std::vector<fs::path> svgs;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string f = e.path().filename().string();
    if (e.is_regular_file() && !e.is_symlink() && ours(f)) svgs.push_back(e.path());
  }
  std::sort(svgs.begin(), svgs.end());
  page << "<section id=\"figures\"><h2>Figures</h2>\n";
  if (svgs.empty()) page << "<p>No figures in this folder.</p>\n";
  for (const fs::path& p : svgs) {
    const std::string svg = read_all(p);
    page << "<figure><img alt=\"" << html_escape(p.filename().string())
         << "\" src=\"data:image/svg+xml;base64,"
         << base64(std::vector<std::uint8_t>(svg.begin(), svg.end())) << "\"><figcaption>"
         << html_escape(p.filename().string()) << "</figcaption></figure>\n";
  }
  page << "</section>\n";

  // Records.
  std::string records = "[";
  if (fs::exists(dir / "runs.jsonl")) {
    const RecordsFile f = read_records(dir / "runs.jsonl");
    for (std::size_t k = 0; k < f.records.size(); ++k)
      records += (k ? ",\n" : "") + to_json_line(f.records[k], /*u64_as_strings=*/true);
  }
  records += "]";
  page << "<section id=\"records\"><h2>Records</h2>\n<p class=\"dim\">runs.jsonl; click a "
          "column to sort (again: reverse).</p>\n<div class=\"scroll\"><table class=\"data\" "
          "id=\"records-table\"></table></div>\n</section>\n";

  // Players. A TRACES folder the user named must exist: a typo would otherwise replace a page
  // with players by one without (issue 37); only the default DIR/traces may be absent.
  if (!fs::is_directory(traces) && traces.lexically_normal() != (dir / "traces").lexically_normal())
    throw std::runtime_error("--traces '" + traces.string() +
                             "': not a folder (the folder of the trace files written by --trace; "
                             "default DIR/traces); " +
                             (dir / "index.html").string() + " is left as it was");
  std::vector<fs::path> trace_files;
  if (fs::is_directory(traces))
    for (const auto& e : fs::directory_iterator(traces)) {
      const std::string f = e.path().filename().string();
      if (e.is_regular_file() && (f.ends_with(".csv") || f.ends_with(".csv.gz")))
        trace_files.push_back(e.path());
    }
  std::sort(trace_files.begin(), trace_files.end());
  std::string trace_data = "[";
  for (std::size_t k = 0; k < trace_files.size(); ++k) {
    const TraceData t = read_trace(trace_files[k]);
    const std::optional<Scenario> sc = trace_scenario(manifest, t.scenario);
    if (!sc)
      throw std::runtime_error(trace_files[k].string() + ": scenario '" + t.scenario +
                               "' is neither in " + (dir / kManifestFileName).string() +
                               " nor a built-in");
    trace_data += (k ? ",\n" : "") + trace_json(t, *sc);
  }
  trace_data += "]";
  page << "</div>\n<section id=\"players\"><h2 class=\"solo-hide\">Traced runs</h2>\n";
  if (trace_files.empty())
    page << "<p>No traces in " << html_escape(traces.string())
         << " (write them with <code>--trace DIR --run I</code>).</p>\n";
  std::ostringstream script;
  script << "\nconst RECORDS = " << script_safe(records)
         << ";\nconst TRACES = " << script_safe(trace_data) << ";\nconst STATUS_COLOURS = [";
  for (std::size_t k = 0; k < kStatusColours.size(); ++k)
    script << (k ? "," : "") << '"' << kStatusColours[k] << '"';
  script << "];\nconst STATUS_NAMES = [";
  for (std::size_t k = 0; k < kStatusNames.size(); ++k)
    script << (k ? "," : "") << '"'
           << (k + 1 == kStatusNames.size() ? "none (optimal)" : kStatusNames[k]) << '"';
  script << "];\nconst PLAYER_W = " << kPlayerWidth << ", PLAYER_H = " << kPlayerHeight << ";\n"
         << kReportJs;
  page << "</section>\n<script>" << script.str() << "</script>\n</body></html>\n";
  std::string html = page.str();
  const std::size_t hash_at = html.find("@SCRIPT_HASH@");
  html.replace(hash_at, std::strlen("@SCRIPT_HASH@"), sha256_base64(script.str()));
  const fs::path out = dir / "index.html";
  write_file_atomic(out, html);
  return out;
}

}  // namespace swarmform::experiments
