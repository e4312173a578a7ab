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
  fs.locate(p_w, me.f, me.clos);
  me.w = p_w;
  return me;
}

// Joining rule (README "Joining the formation"): within V_s of p_clos, a world distance: in
// closed form for the column, through the mapping for the other shapes.
bool joined(const SelfView& me, const FormationSpace& fs, double spacing_m, double vs_m) {
  if (!fs.is_column()) return abs(me.w - fs.to_world(me.clos)) <= vs_m;
  const double di = me.f.x - me.clos.i;
  const double dj = me.f.y - me.clos.j;
  return spacing_m * std::sqrt(di * di + dj * dj) <= vs_m;
}

bool arrived(Status s) { return s == Status::Full || is_c(s); }

}  // namespace

void LocalPolicy::make_visible(std::size_t r, const Published& pub, double t, long* lane_settled) {
  if (part_[r]) {
    const int change = (arrived(pub.status) ? 1 : 0) - (arrived(front_[r].status) ? 1 : 0);
    if (lane_settled)
      *lane_settled += change;
    else
      settled_count_ = static_cast<std::size_t>(static_cast<long>(settled_count_) + change);
  }
  front_[r] = pub;
  if (ring_ > 0) {
    const std::size_t slot = r * ring_ + hist_n_[r] % ring_;
    hist_pub_[slot] = pub;
    hist_t_[slot] = t;
    ++hist_n_[r];
  }
}

const Published& LocalPolicy::seen(std::size_t k, double t) const {
  if (ring_ == 0) return front_[k];
  // The newest publication made at or before t - D; the oldest kept one if none is that old
  // (at the start of the run: the publication of t = 0).
  const double cutoff = t - stale_s_ + 1e-9;
  const std::size_t count = std::min(hist_n_[k], ring_);
  for (std::size_t back = 1; back <= count; ++back) {
    const std::size_t slot = k * ring_ + (hist_n_[k] - back) % ring_;
    if (hist_t_[slot] <= cutoff || back == count) return hist_pub_[slot];
  }
  return front_[k];
}

void LocalPolicy::start_robot(std::size_t r, const PolicyContext& ctx, PolicyWriter& out) {
  const FormationSpace& fs = ctx.formation();
  RobotVars& v = vars_[r];
  v = RobotVars{};
  v.id = static_cast<int>(r);
  const SelfView me = self_view(fs, ctx.state().position(r));
  // "Each robot starts with p_des = p_clos" (Algorithm 3); robots not yet within V_s of
  // it drive there without publishing a p_des.
  out.set_goal(static_cast<int>(r), me.clos);
  if (joined(me, fs, spacing_m_, params_.vision_short_m(spacing_m_))) {
    v.has_desired = true;
    v.desired = me.clos;
  }
}

LocalPolicy::LocalPolicy(const LocalParams& params, double spacing_m, Visibility visibility)
    : params_(params), spacing_m_(spacing_m), visibility_(visibility) {
  params_.validate(spacing_m);
  geometry_.spacing_m = spacing_m;
}

double LocalPolicy::sensing_radius() const { return params_.vision_large_m(spacing_m_); }

bool LocalPolicy::annotate(int r, RobotAnnotation& out) const {
  const Published& p = published(r);
  out.status = static_cast<int>(p.status);
  out.status_name = to_string(p.status);
  out.links = p.links;  // kNoRobot is -1, RobotAnnotation's "no link"
  return true;
}

void LocalPolicy::initialise(const PolicyContext& ctx, PolicyWriter& out) {
  const FormationSpace& fs = ctx.formation();
  const SwarmState& state = ctx.state();
  if (std::fabs(fs.spacing() - spacing_m_) > 1e-12 * spacing_m_)
    throw std::invalid_argument("LocalPolicy: built for spacing " + std::to_string(spacing_m_) +
                                " m but the formation has " + std::to_string(fs.spacing()) + " m");
  geometry_.columns = fs.columns();
  // The simulation's formation outlives the run; the rules measure world distances through it
  // for non-column shapes.
  geometry_.space = fs.is_column() ? nullptr : &fs;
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
  paired_ = !retain_captures_ && ctx.params().sensing_period_s == ctx.params().update_period_s;
  capture_.clear();
  capture_.reserve(bound);
  capture_bound_ = bound;
  lanes_.clear();  // sized again for this bound at the first concurrent step
  capture_robot_ = -1;
  capture_used_ = true;
  // Keeping neighbours in range needs lost observations to act on: only under dropout.
  in_range_mps_ = params_.keep_neighbours_in_range && ctx.params().faults.dropout_probability > 0.0
                      ? ctx.params().orca.max_speed_mps
                      : 0.0;
  remembering_ = params_.observation_memory_s > 0.0 || in_range_mps_ > 0.0;
  if (remembering_) {
    memory_.assign(n, {});
    for (auto& m : memory_) m.reserve(bound);
    fresh_.reserve(bound);
    sighted_.assign(n, 0.0);
    missed_.assign(n, 0.0);
  }
  ids_.reserve(bound);
  ws_.classified.reserve(bound);
  ws_.dominant.reserve(bound);
  counts_ = DecisionCounts{};
  part_.assign(n, 1);
  for (std::size_t r = 0; r < n; ++r) part_[r] = ctx.takes_part(static_cast<int>(r)) ? 1 : 0;
  // Stale publications: at most one publication per update period, so D / period + 3 entries
  // always hold the newest one made at or before t - D.
  stale_s_ = ctx.params().faults.stale_delay_s;
  ring_ = stale_s_ > 0.0
              ? static_cast<std::size_t>(std::ceil(stale_s_ / ctx.params().update_period_s)) + 3
              : 0;
  hist_pub_.assign(n * ring_, Published{});
  hist_t_.assign(n * ring_, 0.0);
  hist_n_.assign(n, 0);
  for (std::size_t r = 0; r < n; ++r) {
    start_robot(r, ctx, out);
    front_[r] = back_[r] = vars_[r].publish();
    if (ring_ > 0) make_visible(r, front_[r], ctx.time());
  }
  find_stopped(ctx);
  settled_count_ = 0;
  taking_part_ = 0;
  for (std::size_t r = 0; r < n; ++r) {
    taking_part_ += part_[r];
    if (part_[r]) settled_count_ += arrived(front_[r].status) ? 1 : 0;
  }
}

void LocalPolicy::robots_changed(const PolicyContext& ctx, PolicyWriter& out) {
  settled_count_ = 0;
  taking_part_ = 0;
  for (std::size_t r = 0; r < part_.size(); ++r) {
    const bool now = ctx.takes_part(static_cast<int>(r));
    if (now && !part_[r]) {  // joined late: as at t = 0, from where it entered
      start_robot(r, ctx, out);
      part_[r] = 1;
      make_visible(r, vars_[r].publish(), ctx.time());
      back_[r] = front_[r];
    }
    part_[r] = now ? 1 : 0;
    taking_part_ += part_[r];
    if (part_[r]) settled_count_ += arrived(front_[r].status) ? 1 : 0;
  }
  find_stopped(ctx);
}

void LocalPolicy::find_stopped(const PolicyContext& ctx) {
  stopped_.clear();
  if (!params_.avoid_stopped_robots) return;
  const std::size_t n = part_.size();
  for (std::size_t r = 0; r < n; ++r)
    if (ctx.is_obstacle(static_cast<int>(r))) stopped_.push_back(static_cast<int>(r));
  silent_.reserve(stopped_.size());
  if (!stopped_.empty()) {
    exiting_.resize(n, 0);
    exit_.resize(n);
    exit_for_.resize(n);
    pocket_grid_.reserve();
  }
}

std::span<const SilentDisc> LocalPolicy::sense_stopped(std::size_t r, const PolicyContext& ctx) {
  // A linear pass: stopped robots are few (a fault's share of the swarm), and they never move,
  // but the formation can ([motion]), so their formation coordinates are taken now.
  silent_.clear();
  const SwarmState& st = ctx.state();
  const Vec2 p = st.position(r);
  const double vl = sensing_radius();
  for (int id : stopped_) {
    const auto k = static_cast<std::size_t>(id);
    const Vec2 q = st.position(k);
    if (abs(q - p) > vl) continue;
    silent_.push_back({ctx.formation().to_formation(q), q, st.radius[r] + st.radius[k]});
  }
  return silent_;
}

void LocalPolicy::drive_out_of_pockets(std::size_t r, Place want, Vec2 here,
                                       std::span<const SilentDisc> silent, const FormationSpace& fs,
                                       const SwarmState& state, PolicyWriter& out) {
  const Vec2 goal = fs.to_world(want);
  // The way out is left when reached (within R's radius) or when p_des changes. A way round
  // (several legs) goes on, from where R reached or to the new p_des, until R's straight way
  // is clear: a new p_des seen from inside a U would lead R straight back in.
  if (exiting_[r] && (exit_for_[r] != want || abs(exit_[r] - here) < state.radius[r])) {
    const bool round = exiting_[r] == 2;
    exiting_[r] = 0;
    if (round) {
      if (const std::optional<Vec2> next = way_round(here, goal, silent, pocket_grid_)) {
        exiting_[r] = 2;
        exit_[r] = *next;
        exit_for_[r] = want;
      }
    }
  }
  if (!exiting_[r]) {
    bool went_round = false;
    if (const std::optional<Vec2> out =
            pocket_exit(here, goal, silent, &pocket_grid_, &went_round)) {
      exiting_[r] = went_round ? 2 : 1;
      exit_[r] = *out;
      exit_for_[r] = want;
      ++counts_.pocket_exits;
    }
  }
  out.set_goal(static_cast<int>(r),
               want);  // p_des, and its world position unless R is on its way out
  if (exiting_[r]) out.set_world_goal(static_cast<int>(r), exit_[r]);
}

void LocalPolicy::formation_changed(const PolicyContext& ctx, PolicyWriter& out) {
  const double d = ctx.formation().spacing();
  params_.validate(d);
  spacing_m_ = d;
  geometry_.spacing_m = d;
  const DecisionCounts kept = counts_;
  initialise(ctx, out);  // sizes are unchanged; the reserves follow the new V_l
  counts_ = kept;
}

void LocalPolicy::sense(int r, const PolicyContext& ctx) {
  std::vector<Neighbour>* target = &sensed_[static_cast<std::size_t>(r)];
  if (paired_) {
    if (!capture_used_ && capture_robot_ != r)  // tied instants: keep the unused capture
      sensed_[static_cast<std::size_t>(capture_robot_)].assign(capture_.begin(), capture_.end());
    capture_robot_ = r;
    capture_used_ = false;
    target = &capture_;
  }
  capture_into(static_cast<std::size_t>(r), ctx, *target, ids_, fresh_);
}

void LocalPolicy::capture_into(std::size_t rr, const PolicyContext& ctx,
                               std::vector<Neighbour>& out, std::vector<int>& ids,
                               std::vector<Remembered>& fresh) {
  const FormationSpace& fs = ctx.formation();
  const SwarmState& st = ctx.state();
  const int r = static_cast<int>(rr);
  out.clear();
  const Vec2 p = st.position(rr);
  // A robot outside the formation only heads for p_clos (update()): its capture would be
  // read by nobody. Paired, its update comes at this same instant, before any movement, so
  // whether it has joined is decided here as update() will decide it; remembering needs
  // every instant's observations, so it always captures.
  if (paired_ && !remembering_ &&
      !joined(self_view(fs, p), fs, spacing_m_, params_.vision_short_m(spacing_m_)))
    return;
  ctx.neighbours_within(r, sensing_radius(), ids);
  for (int id : ids) {  // sorted by (distance, id)
    const auto k = static_cast<std::size_t>(id);
    const Vec2 q = st.position(k);
    // Filled in place (capacity reserved: no allocation). A Neighbour built on the stack and
    // then copied read its publication back in 16-byte pieces across the narrower stores that
    // had just written it: store-to-load forwarding failed on every neighbour (perf: 38 % of
    // sense()'s samples on that load at N = 10,000).
    Neighbour& nb = out.emplace_back();
    nb.id = id;
    nb.distance_m = abs(q - p);
    fs.locate(q, nb.f, nb.clos);
    nb.pub = seen(k, ctx.time());
  }
  if (remembering_) remember(out, rr, ctx.time(), ctx, fresh);
}

const std::vector<Neighbour>& LocalPolicy::sensed(int r) const {
  return paired_ && capture_robot_ == r ? capture_ : sensed_[static_cast<std::size_t>(r)];
}

void LocalPolicy::remember(std::vector<Neighbour>& out, std::size_t r, double t,
                           const PolicyContext& ctx, std::vector<Remembered>& fresh) {
  // `out` holds this instant's observations; add the remembered ones of neighbours
  // missing now that were observed within the memory or cannot have left V_l since
  // (keep_neighbours_in_range), as observed then (capped at the
  // reserved size: no allocation), in the (distance, id) order of a fresh capture.
  auto& mem = memory_[r];
  fresh.clear();
  const SwarmState& st = ctx.state();
  const Vec2 here = st.position(r);
  for (const Neighbour& nb : out)
    fresh.push_back({nb, t, st.position(static_cast<std::size_t>(nb.id))});
  const double period = ctx.params().sensing_period_s;
  // From the counts before this instant's (the loop below adds to them).
  const long likely_instants = likely_there_instants(r, period);
  for (const Remembered& m : mem) {
    const double age = t - m.observed_s;
    const bool recent = age <= params_.observation_memory_s + 1e-9;
    // R knows where it is itself; the neighbour can have gone at most v_max x age from where
    // it was observed.
    const bool in_range =
        in_range_mps_ > 0.0 && abs(m.at_w - here) + in_range_mps_ * age < sensing_radius();
    const bool observed_now =
        std::any_of(out.begin(), out.end(), [&](const Neighbour& nb) { return nb.id == m.nb.id; });
    if (in_range) (observed_now ? sighted_[r] : missed_[r]) += 1.0;
    if (observed_now || fresh.size() == capture_bound_) continue;
    if (!recent && !in_range) {
      // Instants since it was last observed (ages are whole sensing periods up to rounding).
      if (std::lround(age / period) > likely_instants) continue;
    }
    fresh.push_back(m);
  }
  std::sort(fresh.begin(), fresh.end(), [](const Remembered& a, const Remembered& b) {
    return a.nb.distance_m < b.nb.distance_m ||
           (a.nb.distance_m == b.nb.distance_m && a.nb.id < b.nb.id);
  });
  out.clear();
  for (const Remembered& m : fresh) out.push_back(m.nb);
  mem.assign(fresh.begin(), fresh.end());
}

double LocalPolicy::measured_loss_rate(int r) const {
  if (missed_.empty()) return 0.0;
  const auto rr = static_cast<std::size_t>(r);
  const double all = sighted_[rr] + missed_[rr];
  return all > 0.0 ? missed_[rr] / all : 0.0;
}

long LocalPolicy::likely_there_instants(std::size_t r, double period_s) const {
  // The largest k with loss^k > lost_sight_probability (capped at 10 s of instants), by
  // repeated products rather than logarithms: the same bits on every CPU (libm's log takes
  // other paths on CPUs without FMA; issue 14).
  const double tolerance = params_.lost_sight_probability;
  if (in_range_mps_ <= 0.0 || tolerance <= 0.0 || missed_[r] <= 0.0) return 0;
  const double loss = measured_loss_rate(static_cast<int>(r));
  const long cap = std::lround(10.0 / period_s);
  long k = 0;
  for (double chance = loss; chance > tolerance && k < cap; chance *= loss) ++k;
  return k;
}

void LocalPolicy::update(int r, const PolicyContext& ctx, PolicyWriter& out) {
  const auto rr = static_cast<std::size_t>(r);
  const bool own = paired_ && capture_robot_ == r;  // r's capture is the shared one
  if (own) capture_used_ = true;
  if (!decide(r, ctx, out, own ? capture_ : sensed_[rr], ws_, counts_)) return;
  if (visibility_ == Visibility::AfterUpdate) {
    make_visible(rr, vars_[rr].publish(), ctx.time());
  } else {
    back_[rr] = vars_[rr].publish();
    dirty_.push_back(r);
  }
}

bool LocalPolicy::decide(int r, const PolicyContext& ctx, PolicyWriter& out,
                         const std::vector<Neighbour>& sensed, Workspace& ws,
                         DecisionCounts& counts) {
  const auto rr = static_cast<std::size_t>(r);
  const FormationSpace& fs = ctx.formation();
  const SwarmState& state = ctx.state();
  RobotVars& v = vars_[rr];
  const SelfView me = self_view(fs, state.position(rr));
  if (!joined(me, fs, spacing_m_, params_.vision_short_m(spacing_m_))) {
    // Not in the formation yet: head for p_clos. A robot that had joined and was pushed
    // out keeps its p_des (and publishes nothing new) until it is back.
    ++counts.outside;
    if (!stopped_.empty()) {  // a pocket of stopped robots can hold a robot outside too
      const std::span<const SilentDisc> silent = sense_stopped(rr, ctx);
      const Place want = v.has_desired ? v.desired : me.clos;
      const Vec2 here = state.position(rr);
      if (exiting_[rr] || pocket_exit(here, fs.to_world(want), silent)) {
        drive_out_of_pockets(rr, want, here, silent, fs, state, out);
        return false;
      }
    }
    if (!v.has_desired && state.goal(rr) != me.clos) out.set_goal(r, me.clos);
    return false;
  }
  if (!v.has_desired) {
    v.has_desired = true;
    v.desired = me.clos;
  }
  // The stopped robots' scratch (silent_, pocket_grid_) is the policy's own: with stopped
  // robots there are no concurrent instants (begin_concurrent_instants()).
  const std::span<const SilentDisc> silent =
      stopped_.empty() ? std::span<const SilentDisc>{} : sense_stopped(rr, ctx);
  switch (update_goal(v, me, sensed, geometry_, params_, ctx.time(), ws, silent)) {
    case Decision::ImproveVertical:
      ++counts.improve_vertical;
      break;
    case Decision::ImproveHorizontal:
      ++counts.improve_horizontal;
      break;
    case Decision::Keep:
      ++counts.keep;
      break;
    case Decision::Closest:
      ++counts.closest;
      break;
    case Decision::Backup:
      ++counts.backup;
      break;
    case Decision::CrowdSlide:
      ++counts.crowd_slide;
      break;
  }
  if (stopped_.empty()) {
    if (state.goal(rr) != v.desired) out.set_goal(r, v.desired);
  } else {
    drive_out_of_pockets(rr, v.desired, state.position(rr), silent, fs, state, out);
  }
  return true;
}

bool LocalPolicy::begin_concurrent_instants(int lanes, const PolicyContext&) {
  if (!stopped_.empty() || lanes < 1) return false;
  // A paired capture its update has not used yet (never at a step's start: both instants of
  // a robot fall in one step) would move to its robot's buffer at the next robot's sensing.
  if (!capture_used_ && capture_robot_ >= 0)
    sensed_[static_cast<std::size_t>(capture_robot_)].assign(capture_.begin(), capture_.end());
  capture_robot_ = -1;
  capture_used_ = true;
  const auto wanted = static_cast<std::size_t>(lanes);
  if (lanes_.size() < wanted) {
    const std::size_t had = lanes_.size();
    lanes_.resize(wanted);
    for (std::size_t l = had; l < wanted; ++l) {
      Lane& lane = lanes_[l];
      lane.ids.reserve(capture_bound_);
      lane.ws.classified.reserve(capture_bound_);
      lane.ws.dominant.reserve(capture_bound_);
      lane.capture.reserve(capture_bound_);
      if (remembering_) lane.fresh.reserve(capture_bound_);
      if (visibility_ == Visibility::EndOfStep) lane.dirty.reserve(vars_.size());
    }
  }
  return true;
}

void LocalPolicy::concurrent_instant(int r, bool sense, bool update, const PolicyContext& ctx,
                                     PolicyWriter& out, int lane) {
  Lane& l = lanes_[static_cast<std::size_t>(lane)];
  const auto rr = static_cast<std::size_t>(r);
  // Both instants in one call under one schedule: the capture is read by this update only.
  std::vector<Neighbour>& capture = sense && update && paired_ ? l.capture : sensed_[rr];
  if (sense) capture_into(rr, ctx, capture, l.ids, l.fresh);
  if (!update || !decide(r, ctx, out, capture, l.ws, l.counts)) return;
  if (visibility_ == Visibility::AfterUpdate) {
    make_visible(rr, vars_[rr].publish(), ctx.time(), &l.settled);
  } else {
    back_[rr] = vars_[rr].publish();
    l.dirty.push_back(r);
  }
}

void LocalPolicy::end_concurrent_instants(const PolicyContext&) {
  for (Lane& l : lanes_) {
    DecisionCounts& c = counts_;
    c.improve_vertical += l.counts.improve_vertical;
    c.improve_horizontal += l.counts.improve_horizontal;
    c.keep += l.counts.keep;
    c.closest += l.counts.closest;
    c.backup += l.counts.backup;
    c.crowd_slide += l.counts.crowd_slide;
    c.outside += l.counts.outside;
    c.pocket_exits += l.counts.pocket_exits;
    l.counts = DecisionCounts{};
    settled_count_ = static_cast<std::size_t>(static_cast<long>(settled_count_) + l.settled);
    l.settled = 0;
    // EndOfStep: the order of dirty_ reaches nothing (each entry publishes its own robot).
    dirty_.insert(dirty_.end(), l.dirty.begin(), l.dirty.end());
    l.dirty.clear();
  }
}

void LocalPolicy::end_of_updates(const PolicyContext& ctx, PolicyWriter&) {
  for (int r : dirty_)
    make_visible(static_cast<std::size_t>(r), back_[static_cast<std::size_t>(r)], ctx.time());
  dirty_.clear();
}

}  // namespace swarmform::local
