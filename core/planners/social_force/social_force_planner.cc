#include "social_force_planner.h"

#include <algorithm>
#include <cmath>

namespace dronegame {

namespace {
/// A repulsion's magnitude, strength e^x, capped at 1e150 m/s^2, far above any the speed cap
/// lets through: a stiff setting (obstacle_range_m 1e-4, a drone 0.1 mm inside the clearance)
/// overflowed e^x to inf, inf x 0 made the acceleration NaN, and the drone fell back to constant
/// velocity where the repulsion is strongest, into the cylinder. Capped, it is a finite push that
/// the speed cap turns into max_speed_mps away. Below the cap the value is strength * e^x to the
/// bit; beyond e^700 it is taken in logarithms (a tiny strength times a huge e^x stays exact).
double Repulsion(double strength, double exponent) {
  constexpr double kMaxTerm = 1e150;
  if (exponent <= 700.0) return std::min(strength * std::exp(exponent), kMaxTerm);
  return strength > 0.0 ? std::exp(std::min(std::log(strength) + exponent, std::log(kMaxTerm))) : 0.0;
}
}  // namespace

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
    a += Repulsion(o.strength_mps2, (2.0 * o.radius_m - d) / o.range_m) * w * n;
  }
  const Obstacles& obs = setup_.obstacles;
  for (int k = 0; k < obs.count(); ++k) {
    Vec3 n;
    double d;
    if (!reactive::Surface(obs, k, p, &d, &n)) continue;
    a += Repulsion(o.obstacle_strength_mps2, (o.radius_m - d) / o.obstacle_range_m) * n;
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
