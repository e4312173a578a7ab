// LocalPolicy: wiring of the rule engine (rules.cpp) to the simulation core, with the
// double-buffered published state described in local_policy.hpp.
#include "swarmform/local/local_policy.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace swarmform::local {
namespace {

SelfView self_view(const FormationSpace& fs, Vec2 p_w) {
  SelfView me;
  me.f = fs.to_formation(p_w);
  me.clos = fs.closest_place(p_w);
  return me;
}

// Joining rule (README "Joining the formation"): within V_s of p_clos.
bool joined(const SelfView& me, double spacing_m, double vs_m) {
  const double di = me.f.x - me.clos.i;
  const double dj = me.f.y - me.clos.j;
  return spacing_m * std::sqrt(di * di + dj * dj) <= vs_m;
}

bool arrived(Status s) { return s == Status::Full || is_c(s); }

}  // namespace

void LocalPolicy::make_visible(std::size_t r, const Published& pub) {
  settled_count_ -= arrived(front_[r].status) ? 1 : 0;
  settled_count_ += arrived(pub.status) ? 1 : 0;
  front_[r] = pub;
}

LocalPolicy::LocalPolicy(const LocalParams& params, double spacing_m, Visibility visibility)
    : params_(params), spacing_m_(spacing_m), visibility_(visibility) {
  params_.validate(spacing_m);
  geometry_.spacing_m = spacing_m;
}

double LocalPolicy::sensing_radius() const { return params_.vision_large_m(spacing_m_); }

void LocalPolicy::initialise(const PolicyContext& ctx, SwarmState& state) {
  const FormationSpace& fs = ctx.formation();
  if (std::fabs(fs.spacing() - spacing_m_) > 1e-12 * spacing_m_)
    throw std::invalid_argument("LocalPolicy: built for spacing " + std::to_string(spacing_m_) +
                                " m but the formation has " + std::to_string(fs.spacing()) + " m");
  geometry_.columns = fs.columns();
  const std::size_t n = state.size();
  vars_.assign(n, RobotVars{});
  front_.assign(n, Published{});
  back_.assign(n, Published{});
  dirty_.clear();
  dirty_.reserve(n);
  sensed_.resize(n);
  // Room for as many neighbours as non-overlapping discs allow inside V_l ((V_l + r)^2 / r^2),
  // reserved now so that sensing and Algorithm 3 never allocate once the run has started.
  double min_radius = INFINITY;
  for (double rad : state.radius) min_radius = std::min(min_radius, rad);
  const double reach = sensing_radius() + min_radius;
  const auto bound = static_cast<std::size_t>(
      std::min(static_cast<double>(n), std::ceil(reach * reach / (min_radius * min_radius)) + 1.0));
  for (auto& s : sensed_) {
    s.clear();
    s.reserve(bound);
  }
  ids_.reserve(bound);
  ws_.classified.reserve(bound);
  ws_.dominant.reserve(bound);
  counts_ = DecisionCounts{};
  const double vs = params_.vision_short_m(spacing_m_);
  for (std::size_t r = 0; r < n; ++r) {
    RobotVars& v = vars_[r];
    v.id = static_cast<int>(r);
    const SelfView me = self_view(fs, state.position(r));
    // "Each robot starts with p_des = p_clos" (Algorithm 3); robots not yet within V_s of
    // it drive there without publishing a p_des.
    state.set_goal(r, me.clos, fs);
    if (joined(me, spacing_m_, vs)) {
      v.has_desired = true;
      v.desired = me.clos;
    }
    front_[r] = back_[r] = v.publish();
  }
  settled_count_ = 0;
  for (const Published& pub : front_) settled_count_ += arrived(pub.status) ? 1 : 0;
}

void LocalPolicy::sense(int r, const PolicyContext& ctx) {
  const FormationSpace& fs = ctx.formation();
  const SwarmState& st = ctx.state();
  ctx.neighbours_within(r, sensing_radius(), ids_);
  auto& out = sensed_[static_cast<std::size_t>(r)];
  out.clear();
  const Vec2 p = st.position(static_cast<std::size_t>(r));
  for (int id : ids_) {  // sorted by (distance, id)
    const auto k = static_cast<std::size_t>(id);
    const Vec2 q = st.position(k);
    Neighbour nb;
    nb.id = id;
    nb.distance_m = abs(q - p);
    nb.f = fs.to_formation(q);
    nb.clos = fs.closest_place(q);
    nb.pub = front_[k];
    out.push_back(nb);
  }
}

void LocalPolicy::update(int r, const PolicyContext& ctx, SwarmState& state) {
  const auto rr = static_cast<std::size_t>(r);
  const FormationSpace& fs = ctx.formation();
  RobotVars& v = vars_[rr];
  const SelfView me = self_view(fs, state.position(rr));
  if (!joined(me, spacing_m_, params_.vision_short_m(spacing_m_))) {
    // Not in the formation yet: head for p_clos. A robot that had joined and was pushed
    // out keeps its p_des (and publishes nothing new) until it is back.
    ++counts_.outside;
    if (!v.has_desired && state.goal(rr) != me.clos) state.set_goal(rr, me.clos, fs);
    return;
  }
  if (!v.has_desired) {
    v.has_desired = true;
    v.desired = me.clos;
  }
  const auto& sensed = sensed_[rr];
  switch (update_goal(v, me, sensed, geometry_, params_, ctx.time(), ws_)) {
    case Decision::ImproveVertical:
      ++counts_.improve_vertical;
      break;
    case Decision::ImproveHorizontal:
      ++counts_.improve_horizontal;
      break;
    case Decision::Keep:
      ++counts_.keep;
      break;
    case Decision::Closest:
      ++counts_.closest;
      break;
    case Decision::Backup:
      ++counts_.backup;
      break;
  }
  if (state.goal(rr) != v.desired) state.set_goal(rr, v.desired, fs);
  if (visibility_ == Visibility::AfterUpdate) {
    make_visible(rr, v.publish());
  } else {
    back_[rr] = v.publish();
    dirty_.push_back(r);
  }
}

void LocalPolicy::end_of_updates(const PolicyContext& ctx) {
  (void)ctx;
  for (int r : dirty_)
    make_visible(static_cast<std::size_t>(r), back_[static_cast<std::size_t>(r)]);
  dirty_.clear();
}

}  // namespace swarmform::local
