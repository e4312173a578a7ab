#include "swarmform/core/swarm_state.hpp"

namespace swarmform {

void SwarmState::resize(std::size_t n) {
  for (auto* c : {&x, &y, &heading, &heading_cos, &heading_sin, &speed, &turn_rate, &vx, &vy,
                  &radius, &goal_x, &goal_y, &next_update_s, &path_length})
    c->assign(n, 0.0);
  goal_i.assign(n, 0);
  goal_j.assign(n, 0);
}

}  // namespace swarmform
