// Neighbour lists of the simulation loop (simulation.hpp): the Verlet lists, the movement
// lists cut from them, the sort at a robot's sensing instant and neighbours_within().
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

#include "distance_sort.hpp"
#include "simulation_internal.hpp"

namespace swarmform {

void Simulation::rebuild_neighbour_lists() {
  Impl& m = *impl_;
  const std::size_t n = state_.size();
  m.index->build(state_.x, state_.y, m.verlet_radius);
  const std::uint8_t* const active = m.robot_faults ? m.active.data() : nullptr;
  // Every chunk queries the (read-only) index for its robots: with one chunk straight into
  // verlet_ids, with more into the chunk's own array, concatenated in chunk order afterwards
  // (gather_segments), so the lists are the same for any number of chunks.
  const bool staged = m.chunks > 1;
  if (!staged) m.verlet_ids.clear();
  m.for_chunks([this, &m, n, active, staged](std::size_t c) {
    StepChunk& k = m.chunk[c];
    std::vector<int>& out = staged ? k.verlet : m.verlet_ids;
    if (staged) out.clear();
    std::size_t longest = 0;
    for (std::size_t r = m.chunk_begin(c, n), end = m.chunk_begin(c + 1, n); r < end; ++r) {
      const std::size_t first = out.size();
      m.verlet_start[r] = static_cast<std::uint32_t>(first);
      m.anchor_x[r] = state_.x[r];
      m.anchor_y[r] = state_.y[r];
      if (active && !active[r]) continue;  // absent robots neither see nor are seen
      // Unordered: the movement step sorts each segment by (distance, id) before any use.
      m.index->query_radius_unordered(state_.position(r), m.verlet_radius, k.query);
      if (active) {
        for (int id : k.query)
          if (id != static_cast<int>(r) && active[id]) out.push_back(id);
      } else {
        for (int id : k.query)
          if (id != static_cast<int>(r)) out.push_back(id);
      }
      longest = std::max(longest, out.size() - first);
    }
    k.longest = longest;
  });
  if (staged)
    m.gather_segments(m.verlet_ids, m.verlet_start, &StepChunk::verlet, n);
  else
    m.verlet_start[n] = static_cast<std::uint32_t>(m.verlet_ids.size());
  std::fill(m.sensing_sorted_at.begin(), m.sensing_sorted_at.end(), -1L);
  std::fill(m.sensing_due_at.begin(), m.sensing_due_at.end(), -1L);
  std::size_t longest = 0;
  for (const StepChunk& k : m.chunk) longest = std::max(longest, k.longest);
  if (longest > m.near.size()) m.near.resize(longest);  // only beyond the packing bound
  for (StepChunk& k : m.chunk) {
    if (longest > k.near.size()) k.near.resize(longest);
    if (longest > k.select_d2.size()) k.select_d2.resize(longest);
  }
  build_movement_lists();
  if (m.verlet_ids.size() + 1 > m.pairs.size()) m.pairs.resize(m.verlet_ids.size() + 1);
}

double Simulation::contact_margin_m() const {
  // No robot moves more than v_max dt in a step, so a pair within kContactMargin after the move
  // was within this before it.
  return kContactMargin + 2.0 * params_.orca.max_speed_mps * dt_ * (1.0 + 1e-9) + 1e-12;
}

void Simulation::build_movement_lists() {
  // Why a movement list may leave out most of a Verlet segment. Until the next rebuild no robot
  // is more than h = skin / 2 from its anchor (step() rebuilds as soon as one is). Let D_k be
  // r's distance at the anchors to its k-th nearest Verlet entry (k = orca_max_neighbours).
  // Those k robots stay within D_k + 2 h of r, so r's k nearest at any step are within
  // D_k + 2 h, hence were within D_k + 4 h = D_k + 2 skin at the anchors. A contact candidate
  // (r_r + r_j + margin apart before a move) was within 2 r_max + margin + skin. Every robot
  // the ORCA neighbourhood (the k nearest within the ORCA distance, ties by id) or the contact
  // pairs can take is therefore in the list of entries within
  //   rho = max(D_k + 2 skin, 2 r_max + margin + skin),
  // and both are computed from the list exactly as from the whole segment: the same robots in
  // the same (distance, id) order, and the pairs in the order the whole segment, kept in the
  // same order, would give them (the list is its subsequence). In a crowd this drops a third of the
  // entries the movement step scans (formation-200: 20.6 -> 14.2 on average); in a sparse
  // swarm or with fewer than k entries rho reaches the Verlet radius and nothing is dropped.
  // D_k need not be exact: any k distinct robots of the segment bound it from above by their
  // largest distance. The previous movement list's first k entries, r's k nearest at the last
  // step, give a bound that is almost always exact at O(k) cost; the first build (no previous
  // list) and runs with faults (a robot of that list may have left) select D_k instead.
  Impl& m = *impl_;
  const std::size_t n = state_.size();
  const auto k = static_cast<std::size_t>(params_.orca_max_neighbours);
  const double skin = params_.verlet_skin_m;
  const double contact_rho = 2.0 * m.max_radius + contact_margin_m() + skin;
  std::swap(m.move_ids, m.previous_move_ids);
  std::swap(m.move_start, m.previous_move_start);
  const bool previous = m.have_move_lists && !m.robot_faults;
  // Per chunk, as the Verlet lists in rebuild_neighbour_lists(): each robot reads its own
  // Verlet segment and its own previous list and appends its movement list. (The scalars are
  // captured by value: by reference every use was a load through the closure.)
  const bool staged = m.chunks > 1;
  if (!staged) m.move_ids.clear();
  m.for_chunks([this, &m, n, k, skin, contact_rho, previous, staged](std::size_t chunk) {
    const double* const xs = state_.x.data();
    const double* const ys = state_.y.data();
    const auto dist_sq = [xs, ys](std::size_t r, int id) {
      const double dx = xs[static_cast<std::size_t>(id)] - xs[r];
      const double dy = ys[static_cast<std::size_t>(id)] - ys[r];
      return dx * dx + dy * dy;
    };
    StepChunk& scratch = m.chunk[chunk];
    std::vector<int>& out = staged ? scratch.moves : m.move_ids;
    if (staged) out.clear();
    for (std::size_t r = m.chunk_begin(chunk, n), end = m.chunk_begin(chunk + 1, n); r < end; ++r) {
      m.move_start[r] = static_cast<std::uint32_t>(out.size());
      const std::uint32_t seg = m.verlet_start[r];
      const std::size_t len = m.verlet_start[r + 1] - seg;
      const int* const ids = m.verlet_ids.data() + seg;
      if (len <= k) {  // every entry may be an ORCA neighbour
        out.insert(out.end(), ids, ids + len);
        continue;
      }
      double dk_sq = std::numeric_limits<double>::infinity();
      if (previous && m.previous_move_start[r + 1] - m.previous_move_start[r] >= k) {
        const int* const old = m.previous_move_ids.data() + m.previous_move_start[r];
        dk_sq = 0.0;
        for (std::size_t c = 0; c < k; ++c) dk_sq = std::max(dk_sq, dist_sq(r, old[c]));
      } else {
        double* const d2 = scratch.select_d2.data();
        for (std::size_t c = 0; c < len; ++c) d2[c] = dist_sq(r, ids[c]);
        std::nth_element(d2, d2 + (k - 1), d2 + len);
        dk_sq = d2[k - 1];
      }
      const double rho = std::max(std::sqrt(dk_sq) + 2.0 * skin, contact_rho);
      if (rho >= m.verlet_radius) {
        out.insert(out.end(), ids, ids + len);
        continue;
      }
      // A relative 1e-9 more than rho: far above the rounding of these distances.
      const double rho_sq = rho * rho * (1.0 + 1e-9);
      for (std::size_t c = 0; c < len; ++c)
        if (dist_sq(r, ids[c]) <= rho_sq) out.push_back(ids[c]);
    }
  });
  m.have_move_lists = true;
  if (staged)
    m.gather_segments(m.move_ids, m.move_start, &StepChunk::moves, n);
  else
    m.move_start[n] = static_cast<std::uint32_t>(m.move_ids.size());
}

std::size_t Simulation::sort_sensing_list(std::size_t r, Near* scratch) const {
  // Logically const: it reorders r's Verlet segment, which changes no answer (see
  // Impl::sensing_due_at); called from neighbours_within at r's sensing instant, or for every
  // sensing robot of a step before its concurrent instants (policy_instants.cpp).
  Impl& m = *impl_;
  m.sensing_sorted_at[r] = step_count_;
  const std::uint32_t seg = m.verlet_start[r];
  const std::size_t len = m.verlet_start[r + 1] - seg;
  int* const ids = m.verlet_ids.data() + seg;
  // Neighbour reads from the packed copy when it is current (the same values; Impl::kin).
  const std::size_t stride = m.kin_current ? 4 : 1;
  const double* const xs = m.kin_current ? &m.kin.data()->x : state_.x.data();
  const double* const ys = m.kin_current ? &m.kin.data()->y : state_.y.data();
  const double px = state_.x[r], py = state_.y[r];
  if (len > kRankSortMax) {  // beyond the packing bound's usual lists: sort all of it
    if (m.kin_current)
      sort_by_distance<4>(ids, len, xs, ys, px, py, scratch);
    else
      sort_by_distance<1>(ids, len, xs, ys, px, py, scratch);
    std::size_t inside = 0;
    while (inside < len) {
      const auto k = stride * static_cast<std::size_t>(ids[inside]);
      const double dx = xs[k] - px, dy = ys[k] - py;
      if (dx * dx + dy * dy > m.sensing_sq) break;
      ++inside;
    }
    return inside;
  }
  // The policy reads only the robots within its sensing radius, nearest first
  // (neighbours_within): those go to the front in (distance, id) order, the rest follow in
  // their old order. In a crowd a third or more of the list lies beyond that radius (the
  // list's radius is the ORCA distance plus the skin), so the rank pass sorts fewer entries.
  // One branch-free pass splits the list and tells whether the front is already sorted and
  // a prefix (most lists at most instants: 12 steps since r's last instant).
  alignas(16) double d2[kRankSortMax + 1];
  alignas(16) double idd[kRankSortMax + 1];
  // On the stack, not in `scratch`: concurrent instants sort different robots' segments at once.
  int beyond[kRankSortMax + 1];
  std::size_t in = 0, out = 0;
  bool changed = false;
  double last_d2 = -1.0;
  int last_id = -1;
  for (std::size_t c = 0; c < len; ++c) {
    const int id = ids[c];
    const double dx = xs[stride * static_cast<std::size_t>(id)] - px;
    const double dy = ys[stride * static_cast<std::size_t>(id)] - py;
    const double e = dx * dx + dy * dy;
    const bool inside = e <= m.sensing_sq;
    d2[in] = e;
    idd[in] = static_cast<double>(id);
    beyond[out] = id;
    // Inside after an outside entry, or before the last inside one in (distance, id) order.
    changed |= inside & ((out > 0) | (e < last_d2) | ((e == last_d2) & (id < last_id)));
    last_d2 = inside ? e : last_d2;
    last_id = inside ? id : last_id;
    in += inside ? 1 : 0;
    out += inside ? 0 : 1;
  }
  if (!changed) return in;
  rank_by_distance(ids, in, d2, idd);
  for (std::size_t q = 0; q < out; ++q) ids[in + q] = beyond[q];
  return in;
}

void Simulation::neighbours_within(int r, double radius_m, std::vector<int>& out) const {
  const Impl& m = *impl_;
  if (radius_m > m.reach * (1.0 + 1e-12))
    throw std::invalid_argument("neighbours_within: radius " + std::to_string(radius_m) +
                                " m exceeds the policy's sensing radius " +
                                std::to_string(m.reach) + " m");
  out.clear();
  const auto rr = static_cast<std::size_t>(r);
  const double r2 = radius_m * radius_m;
  const double px = state_.x[rr], py = state_.y[rr];
  // Sorted at this step (r's sensing instant, sort_sensing_list()): the robots within the
  // sensing radius, and so within any radius up to it, are a prefix of the segment, already
  // in (distance, id) order.
  if (m.sensing_due_at[rr] == step_count_ && m.sensing_sorted_at[rr] != step_count_)
    sort_sensing_list(rr, impl_->near.data());  // r's sensing instant: its first query sorts it
  const bool sorted = m.sensing_sorted_at[rr] == step_count_ && r2 <= m.sensing_sq;
  const std::uint32_t seg = m.verlet_start[rr];
  const std::size_t len = m.verlet_start[rr + 1] - seg;
  bool in_order = sorted;
  if (!sorted && len <= kRankSortMax) {
    // Any other caller (not at r's sensing instant): the entries within the radius, checked
    // for order in the same branch-free pass (often still in order since r's last instant),
    // and sorted (order_by_distance) only if not.
    alignas(16) double d2[kRankSortMax + 1];
    alignas(16) double idd[kRankSortMax + 1];
    std::size_t in = 0;
    bool unordered = false;
    double last_d2 = -1.0;
    int last_id = -1;
    for (std::size_t c = 0; c < len; ++c) {
      const int id = m.verlet_ids[seg + c];
      const double dx = state_.x[static_cast<std::size_t>(id)] - px;
      const double dy = state_.y[static_cast<std::size_t>(id)] - py;
      const double e = dx * dx + dy * dy;
      const bool inside = e <= r2;
      d2[in] = e;
      idd[in] = static_cast<double>(id);
      unordered |= inside & ((e < last_d2) | ((e == last_d2) & (id < last_id)));
      last_d2 = inside ? e : last_d2;
      last_id = inside ? id : last_id;
      in += inside ? 1 : 0;
    }
    out.resize(in);
    if (unordered) {
      order_by_distance(out.data(), in, d2, idd);
    } else {
      for (std::size_t c = 0; c < in; ++c) out[c] = static_cast<int>(idd[c]);
    }
    in_order = true;
  } else {
    for (std::size_t c = 0; c < len; ++c) {
      const int id = m.verlet_ids[seg + c];
      const double dx = state_.x[static_cast<std::size_t>(id)] - px;
      const double dy = state_.y[static_cast<std::size_t>(id)] - py;
      if (dx * dx + dy * dy <= r2)
        out.push_back(id);
      else if (sorted)
        break;
    }
  }
  if (m.robot_faults || m.dropout) {  // what the faults let r see (faults.hpp)
    const std::uint64_t tick = m.dropout ? m.sense_tick[rr] : 0;
    const double p = params_.faults.dropout_probability;
    std::size_t kept = 0;
    for (const int id : out) {
      if (m.robot_faults && !m.part[static_cast<std::size_t>(id)]) continue;
      if (m.dropout && observation_lost(m.dropout_seed, r, id, tick, p)) continue;
      out[kept++] = id;
    }
    out.resize(kept);  // shrinks: no allocation
  }
  auto d2 = [&](int id) {
    const double dx = state_.x[static_cast<std::size_t>(id)] - px;
    const double dy = state_.y[static_cast<std::size_t>(id)] - py;
    return dx * dx + dy * dy;
  };
  const auto nearer = [&](int a, int b) {
    const double da = d2(a), db = d2(b);
    return da < db || (da == db && a < b);
  };
  // A list longer than the rank pass takes, off r's sensing instant: sorted here.
  if (!in_order && !std::is_sorted(out.begin(), out.end(), nearer))
    std::sort(out.begin(), out.end(), nearer);
}

}  // namespace swarmform
