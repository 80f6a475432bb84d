#include "social_force_planner.h"

#include <cmath>

namespace dronegame {

Vec3 SocialForcePlanner::Acceleration(const std::vector<reactive::Neighbour>& neighbours) const {
  const SocialForceOptions& o = setup_.social_force;
  const GameParams& g = setup_.game;
  const Vec3& p = x0_.p_world;
  const Vec3& v = x0_.v_world;
  const Vec3 v_des = desired_.At(p, g.v0_mps, g.arrival_radius_m);
  Vec3 a = (v_des - v) / o.relaxation_time_s;
  // The heading phi is measured from: the velocity, or at rest the desired direction.
  const Vec3 heading = v.norm() > 1e-9 ? Vec3(v.normalized())
                                        : (v_des.norm() > 1e-9 ? Vec3(v_des.normalized()) : Vec3::Zero());
  for (const reactive::Neighbour& nb : neighbours) {
    const Vec3 away = p - nb.p;
    const double d = away.norm();
    if (d <= 0.0) continue;
    const Vec3 n = away / d;  // from the neighbour to the drone
    const double cos_phi = heading.dot(-n);
    const double w = o.anisotropy + (1.0 - o.anisotropy) * 0.5 * (1.0 + cos_phi);
    a += o.strength_mps2 * std::exp((2.0 * o.radius_m - d) / o.range_m) * w * n;
  }
  const Obstacles& obs = setup_.obstacles;
  for (int k = 0; k < obs.count(); ++k) {
    Vec3 n;
    double d;
    if (!reactive::Surface(obs, k, p, &d, &n)) continue;
    a += o.obstacle_strength_mps2 * std::exp((o.radius_m - d) / o.obstacle_range_m) * n;
  }
  // Helbing and Molnar's speed cap on the velocity the period ends with (the acceleration is
  // held for the period): the drone may not be pushed faster than v_max.
  const double period = setup_.period_steps * g.step_s;
  const Vec3 v_next = v + period * a;
  const double speed = v_next.stableNorm();
  if (speed > o.max_speed_mps && std::isfinite(speed)) a = (v_next * (o.max_speed_mps / speed) - v) / period;
  return a;
}

RoundReport SocialForcePlanner::Play(std::span<const OpponentView> opponents, const RoundRequest&) {
  const SocialForceOptions& o = setup_.social_force;
  const std::vector<reactive::Neighbour> nb =
      reactive::Nearest(x0_.p_world, opponents, setup_.game.step_s, o.neighbor_dist_m, 1 << 30);
  return Apply(Acceleration(nb));
}

}  // namespace dronegame
