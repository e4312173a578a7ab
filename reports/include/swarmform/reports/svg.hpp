#pragma once
/// \file svg.hpp
/// SVG figures written by swarmform itself (no plotting dependency): the Figure 3.1 snapshot
/// strips of the test levels, the box plot of the ratio per bin (Table 3.2) and convergence
/// time against robot count for both policies. Output is deterministic text (fixed %.3f
/// coordinates) so figures from a sharded campaign are byte-identical to a single run's.
#include <array>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "swarmform/core/formation.hpp"
#include "swarmform/core/vec2.hpp"

namespace swarmform::reports {

/// `v` as the fixed "%.3f" text every figure uses for coordinates (deterministic output).
std::string svg_number(double v);
/// `s` with <, >, & and " replaced by their XML entities, for SVG text and attributes.
std::string xml_escape(const std::string& s);

/// One panel of a snapshot strip: the robots' positions at one instant.
struct Snapshot {
  std::string title;            ///< e.g. "t = 0 s (initial)"
  std::vector<Vec2> positions;  ///< (robots) world positions [m], y down as in formation.hpp
};

/// Panels side by side, each showing the formation places of the first `rows` rows (dots) and
/// the robots (discs of `robot_radius_m`). All panels share one world window that contains
/// every robot and place, so they compare at a glance (as the rows of Figure 3.1).
std::string snapshots_svg(const std::string& title, const FormationSpace& space, int rows,
                          double robot_radius_m, std::span<const Snapshot> panels);

/// A labelled group of values for the box plot.
struct BoxGroup {
  std::string label;           ///< x-axis label, e.g. "up to 40"
  std::vector<double> values;  ///< the ratios (any order)
};

/// Box plot: box from p25 to p75 with the median line, whiskers from p10 to p90 (the
/// percentiles of Table 3.2, Hyndman-Fan type 7), the mean as a cross, values outside the
/// whiskers as dots. Groups without values are drawn empty.
std::string box_plot_svg(const std::string& title, const std::string& y_label,
                         std::span<const BoxGroup> groups);

/// One series of a scatter plot.
struct ScatterSeries {
  std::string name;                               ///< legend text
  std::string colour;                             ///< SVG colour, e.g. "#1f77b4"
  std::vector<std::pair<double, double>> points;  ///< (x, y)
};

/// Scatter plot with linear axes from 0 to the largest value (rounded up).
std::string scatter_svg(const std::string& title, const std::string& x_label,
                        const std::string& y_label, std::span<const ScatterSeries> series);

/// One series of a band plot: every run's value as a point, and per x its mean and interval.
struct BandSeries {
  std::string name;                               ///< legend text
  std::string colour;                             ///< SVG colour
  std::vector<std::pair<double, double>> points;  ///< (x, y) of every run
  /// (x, mean, low, high) per x, ascending x: the mean line and the shaded interval band
  /// (low/high NaN where undefined: the band skips that x).
  std::vector<std::array<double, 4>> bands;
};

/// Points, mean line and interval band per series against a swept value (the sweep report).
/// Linear axes from 0 (x from the smallest value when it is far from 0), or logarithmic
/// (decades) when `log_x` / `log_y`: values <= 0 are then not drawn.
std::string band_plot_svg(const std::string& title, const std::string& x_label,
                          const std::string& y_label, std::span<const BandSeries> series,
                          bool log_x = false, bool log_y = false);

}  // namespace swarmform::reports
