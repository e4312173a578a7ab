#pragma once
// Small helpers for the parameter validators: every message names the field, the allowed
// range and the value that was given.
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

namespace swarmform::detail {

[[noreturn]] inline void reject(const std::string& field, const std::string& range, double value) {
  std::ostringstream s;
  s.precision(17);
  s << field << " = " << value << " is out of range: allowed " << range;
  throw std::invalid_argument(s.str());
}

/// Requires lo < v (open) or lo <= v (closed) and v <= hi, and v finite. The field is a view
/// and becomes a string only on failure: validators run in the step loop (a moving formation
/// builds a FormationSpace every step, motion.hpp) and must not allocate when they pass.
inline void require_range(std::string_view field, double v, double lo, double hi, bool lo_open,
                          bool hi_open = false) {
  const bool ok = std::isfinite(v) && (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  if (!ok) {
    std::ostringstream r;
    r.precision(17);
    r << (lo_open ? "(" : "[") << lo << ", ";
    if (std::isinf(hi))
      r << "inf)";
    else
      r << hi << (hi_open ? ")" : "]");
    reject(std::string(field), r.str(), v);
  }
}

inline void require_positive(std::string_view field, double v) {
  require_range(field, v, 0.0, INFINITY, true, true);
}

}  // namespace swarmform::detail
