// report_png_check: the pixel check of the browser test (tests/cli/report.cmake).
//
//   report_png_check TRACE.csv SCENARIO.toml SHOT1.png T1 SHOT2.png T2
//
// Chromium took SHOTk of index.html#t=Tk (the player alone, its canvas at the page's top-left
// corner). For every robot of the trace's sample at Tk this computes where the page must draw
// it, from the world -> pixel mapping documented in experiments/page.hpp (computed here
// on its own: world box of every sample and drawn place, padded, scaled to fit, centred), and
// checks that the screenshot's pixel there has the documented colour of the robot's status.
// It also checks that the two frames differ: enough robots moved between T1 and T2, and the
// screenshots differ where they did. Exit 0 pass, 1 fail (printing why). The PNG reader is a
// minimal one (8-bit RGB/RGBA, non-interlaced, the five filters), on zlib's inflate.
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "swarmform/core/formation.hpp"
#include "swarmform/experiments/page.hpp"
#include "swarmform/experiments/scenario.hpp"

namespace {

struct Image {
  int w = 0, h = 0;
  std::vector<std::uint8_t> rgb;  // (h x w x 3)
  const std::uint8_t* at(int x, int y) const {
    return &rgb[(static_cast<std::size_t>(y) * w + x) * 3];
  }
};

std::uint32_t be32(const std::uint8_t* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
         p[3];
}

Image read_png(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  const std::vector<std::uint8_t> b((std::istreambuf_iterator<char>(in)), {});
  const std::uint8_t sig[8] = {137, 80, 78, 71, 13, 10, 26, 10};
  if (b.size() < 8 || !std::equal(sig, sig + 8, b.begin()))
    throw std::runtime_error(path + ": not a PNG");
  Image img;
  int depth = 0, type = 0, interlace = 0;
  std::vector<std::uint8_t> idat;
  for (std::size_t p = 8; p + 12 <= b.size();) {
    const std::uint32_t len = be32(&b[p]);
    const std::string kind(reinterpret_cast<const char*>(&b[p + 4]), 4);
    const std::uint8_t* data = &b[p + 8];
    if (p + 12 + len > b.size()) throw std::runtime_error(path + ": truncated chunk");
    if (kind == "IHDR") {
      img.w = static_cast<int>(be32(data));
      img.h = static_cast<int>(be32(data + 4));
      depth = data[8];
      type = data[9];
      interlace = data[12];
    } else if (kind == "IDAT") {
      idat.insert(idat.end(), data, data + len);
    } else if (kind == "IEND") {
      break;
    }
    p += 12 + len;
  }
  if (depth != 8 || (type != 2 && type != 6) || interlace != 0)
    throw std::runtime_error(path + ": only 8-bit RGB/RGBA non-interlaced PNGs are read (depth " +
                             std::to_string(depth) + ", type " + std::to_string(type) + ")");
  const int bpp = type == 6 ? 4 : 3;
  const std::size_t stride = static_cast<std::size_t>(img.w) * bpp;
  std::vector<std::uint8_t> raw((stride + 1) * img.h);
  uLongf raw_len = raw.size();
  if (uncompress(raw.data(), &raw_len, idat.data(), idat.size()) != Z_OK || raw_len != raw.size())
    throw std::runtime_error(path + ": bad image data");
  std::vector<std::uint8_t> cur(stride), prev(stride, 0);
  img.rgb.resize(static_cast<std::size_t>(img.w) * img.h * 3);
  for (int y = 0; y < img.h; ++y) {
    const std::uint8_t* row = &raw[y * (stride + 1)];
    const int filter = row[0];
    for (std::size_t x = 0; x < stride; ++x) {
      const int a = x >= static_cast<std::size_t>(bpp) ? cur[x - bpp] : 0, up = prev[x];
      const int c = x >= static_cast<std::size_t>(bpp) ? prev[x - bpp] : 0;
      int pred = 0;
      switch (filter) {
        case 0:
          pred = 0;
          break;
        case 1:
          pred = a;
          break;
        case 2:
          pred = up;
          break;
        case 3:
          pred = (a + up) / 2;
          break;
        case 4: {
          const int pa = std::abs(up - c), pb = std::abs(a - c), pc = std::abs(a + up - 2 * c);
          pred = pa <= pb && pa <= pc ? a : pb <= pc ? up : c;
          break;
        }
        default:
          throw std::runtime_error(path + ": bad filter");
      }
      cur[x] = static_cast<std::uint8_t>(row[1 + x] + pred);
    }
    for (int x = 0; x < img.w; ++x)
      for (int k = 0; k < 3; ++k)
        img.rgb[(static_cast<std::size_t>(y) * img.w + x) * 3 + k] = cur[x * bpp + k];
    std::swap(cur, prev);
  }
  return img;
}

struct Rgb {
  int r, g, b;
};
Rgb parse_colour(const char* hex) {  // "#rrggbb"
  const long v = std::strtol(hex + 1, nullptr, 16);
  return {static_cast<int>((v >> 16) & 255), static_cast<int>((v >> 8) & 255),
          static_cast<int>(v & 255)};
}

}  // namespace

int main(int argc, char** argv) {
  using namespace swarmform;
  using namespace swarmform::experiments;
  if (argc != 7) {
    std::fprintf(stderr, "usage: report_png_check TRACE SCENARIO SHOT1 T1 SHOT2 T2\n");
    return 2;
  }
  try {
    const TraceData t = read_trace(argv[1]);
    std::ifstream sin(argv[2]);
    const std::string text((std::istreambuf_iterator<char>(sin)), {});
    const Scenario sc = parse_scenario(text, argv[2]);
    const FormationSpace space(sc.formation);
    const int nc = sc.formation.columns, n = t.robots;
    // The documented world box: every sample's robots and every place of rows 0 ..
    // max(ceil(n / n_c) - 1, the largest desired row), grown by the padding.
    double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
    auto grow = [&](Vec2 p) {
      x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), y0 = std::min(y0, p.y),
      y1 = std::max(y1, p.y);
    };
    for (std::size_t k = 0; k < t.x.size(); ++k) grow({t.x[k], t.y[k]});
    int rows = (n + nc - 1) / nc;
    for (const int i : t.goal_i) rows = std::max(rows, i + 1);
    for (int i = 0; i < rows; ++i)
      for (int j = 0; j < nc; ++j) grow(space.to_world(Place{i, j}));
    x0 -= kPlayerPadding_m, y0 -= kPlayerPadding_m, x1 += kPlayerPadding_m, y1 += kPlayerPadding_m;
    const double W = kPlayerWidth, H = kPlayerHeight;
    const double s = std::min(W / (x1 - x0), H / (y1 - y0));
    const double cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1);
    auto pixel = [&](double x, double y) {
      return std::pair<int, int>{static_cast<int>(std::floor(W / 2 + (x - cx) * s)),
                                 static_cast<int>(std::floor(H / 2 + (y - cy) * s))};
    };
    std::printf("world box [%.2f, %.2f] x [%.2f, %.2f] m, scale %.3f px/m, robot radius %.1f px\n",
                x0, x1, y0, y1, s, sc.simulation.robot_radius_m * s);
    int failures = 0;
    std::vector<std::size_t> sample_of(2);
    Image shots[2];
    for (int k = 0; k < 2; ++k) {
      const double when = std::atof(argv[4 + 2 * k]);
      std::size_t f = 0;
      while (f < t.times.size() && std::abs(t.times[f] - when) > 1e-6) ++f;
      if (f == t.times.size())
        throw std::runtime_error("t = " + std::string(argv[4 + 2 * k]) + " is not a sample time");
      sample_of[k] = f;
      shots[k] = read_png(argv[3 + 2 * k]);
      if (shots[k].w < kPlayerWidth || shots[k].h < kPlayerHeight)
        throw std::runtime_error(std::string(argv[3 + 2 * k]) +
                                 ": screenshot smaller than the canvas");
      int ok = 0;
      for (int r = 0; r < n; ++r) {
        const std::size_t i = f * n + r;
        const auto [px, py] = pixel(t.x[i], t.y[i]);
        const Rgb want = parse_colour(kStatusColours[static_cast<std::size_t>(t.status[i])]);
        const std::uint8_t* got = shots[k].at(px, py);
        const bool match = std::abs(got[0] - want.r) <= 8 && std::abs(got[1] - want.g) <= 8 &&
                           std::abs(got[2] - want.b) <= 8;
        if (match) {
          ++ok;
        } else {
          ++failures;
          std::printf(
              "FAIL t = %s robot %d at (%.3f, %.3f) m -> pixel (%d, %d): rgb(%d, %d, %d), "
              "want status %s rgb(%d, %d, %d)\n",
              argv[4 + 2 * k], r, t.x[i], t.y[i], px, py, got[0], got[1], got[2],
              kStatusNames[static_cast<std::size_t>(t.status[i])], want.r, want.g, want.b);
        }
      }
      std::printf(
          "t = %s: %d of %d robots drawn where the trace puts them, in their status colour\n",
          argv[4 + 2 * k], ok, n);
    }
    // The frame changes: robots moved (by more than a robot radius on screen) and the two
    // screenshots differ at their old positions.
    int moved = 0, changed = 0;
    for (int r = 0; r < n; ++r) {
      const std::size_t a = sample_of[0] * n + r, b = sample_of[1] * n + r;
      const double d = std::hypot(t.x[a] - t.x[b], t.y[a] - t.y[b]) * s;
      if (d <= sc.simulation.robot_radius_m * s) continue;
      ++moved;
      const auto [px, py] = pixel(t.x[a], t.y[a]);
      const std::uint8_t *p = shots[0].at(px, py), *q = shots[1].at(px, py);
      if (p[0] != q[0] || p[1] != q[1] || p[2] != q[2]) ++changed;
    }
    std::printf(
        "%d robots moved more than a radius between the two times; the pixel at %d of their "
        "first positions changed\n",
        moved, changed);
    if (moved < (n + 1) / 2) {
      std::printf("FAIL: fewer than half the robots moved: choose times further apart\n");
      ++failures;
    }
    if (changed < moved) {
      std::printf("FAIL: the second frame still shows robots where they were at the first time\n");
      ++failures;
    }
    if (failures) return 1;
    std::printf("PASS\n");
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "report_png_check: %s\n", e.what());
    return 2;
  }
}
