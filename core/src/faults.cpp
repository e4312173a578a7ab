// Fault parameters and the counter-based dropout draw (faults.hpp).
#include "swarmform/core/faults.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "swarmform/core/rng.hpp"
#include "validate.hpp"

namespace swarmform {

void FaultParams::validate() const {
  using detail::require_range;
  require_range("faults.remove_fraction", remove_fraction, 0.0, 1.0, false, true);
  require_range("faults.remove_at_s", remove_at_s, 0.0, 1e5, false);
  require_range("faults.stop_fraction", stop_fraction, 0.0, 1.0, false, true);
  require_range("faults.stop_at_s", stop_at_s, 0.0, 1e5, false);
  require_range("faults.join_fraction", join_fraction, 0.0, 1.0, false, true);
  require_range("faults.join_at_s", join_at_s, 0.0, 1e5, false);
  require_range("faults.dropout_probability", dropout_probability, 0.0, 1.0, false, true);
  require_range("faults.stale_delay_s", stale_delay_s, 0.0, 60.0, false);
  const double sum = remove_fraction + stop_fraction + join_fraction;
  if (!(sum < 1.0))
    detail::reject("faults.remove_fraction + stop_fraction + join_fraction", "[0, 1)", sum);
}

FaultCounts fault_counts(const FaultParams& f, int n) {
  const auto count = [n](double fraction) {
    return static_cast<int>(std::floor(fraction * static_cast<double>(n) + 0.5));
  };
  FaultCounts c;
  int left = std::max(0, n - 1);  // one robot is never faulty
  c.removed = std::min(count(f.remove_fraction), left);
  left -= c.removed;
  c.stopped = std::min(count(f.stop_fraction), left);
  left -= c.stopped;
  c.joining = std::min(count(f.join_fraction), left);
  return c;
}

bool observation_lost(std::uint64_t seed, int robot, int neighbour, std::uint64_t tick, double p) {
  if (!(p > 0.0)) return false;
  const std::uint64_t pair = (static_cast<std::uint64_t>(static_cast<std::uint32_t>(robot)) << 32) |
                             static_cast<std::uint32_t>(neighbour);
  const std::uint64_t h = derive_seed(seed, pair, tick);
  return static_cast<double>(h >> 11) * 0x1.0p-53 < p;
}

}  // namespace swarmform
