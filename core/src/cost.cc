#include "dronegame/core/cost.h"

#include <cmath>

namespace dronegame {

RunningCost::RunningCost(const GameParams& game, const Obstacles& obstacles)
    : game_(game),
      obstacles_(obstacles),
      weight_(game.proximity_weight()),
      cutoff_m_(game.proximity_cutoff_d0 * game.d0_m),
      cutoff_sq_(cutoff_m_ * cutoff_m_),
      obstacle_cutoff_m_(game.proximity_cutoff_d0 * game.d1_m),
      proximity_at_cutoff_(std::exp(-cutoff_m_ / game.d0_m)),
      obstacle_at_cutoff_(ObstaclePotential(obstacle_cutoff_m_, game.d1_m)) {}

double RunningCost::Value(const DroneState& x, const Vec3& v_desired,
                          std::span<const OpponentView> opponents, int k) const {
  double l = OwnValue(x, v_desired);
  for (const OpponentView& o : opponents) {
    const double d2 = ((*o.p_world)[k] - x.p_world).squaredNorm();
    if (d2 < cutoff_sq_) l += weight_ * (std::exp(-std::sqrt(d2) / game_.d0_m) - proximity_at_cutoff_);
  }
  return l;
}

double RunningCost::OwnValue(const DroneState& x, const Vec3& v_desired) const {
  double l = 0.5 * game_.alpha * (v_desired - x.v_world).squaredNorm();
  if (obstacles_.ground_plane) {
    const double d = x.p_world.z();
    if (d < obstacle_cutoff_m_) l += game_.beta1 * (ObstaclePotential(d, game_.d1_m) - obstacle_at_cutoff_);
  }
  for (const Cylinder& c : obstacles_.cylinders) {
    const double d = SignedDistance(c, x.p_world, nullptr);
    if (d < obstacle_cutoff_m_) l += game_.beta1 * (ObstaclePotential(d, game_.d1_m) - obstacle_at_cutoff_);
  }
  return l;
}

void RunningCost::Gradient(const DroneState& x, const Vec3& v_desired,
                           std::span<const OpponentView> opponents, int k, Vec3* dl_dr,
                           Vec3* dl_dv) const {
  *dl_dv = -game_.alpha * (v_desired - x.v_world);
  Vec3 g = Vec3::Zero();
  const double prox_scale = weight_ / game_.d0_m;
  for (const OpponentView& o : opponents) {
    const Vec3 rel = (*o.p_world)[k] - x.p_world;  // from i towards j
    const double d2 = rel.squaredNorm();
    if (d2 < cutoff_sq_ && d2 > 0.0) {
      const double d = std::sqrt(d2);
      g += (prox_scale * std::exp(-d / game_.d0_m) / d) * rel;  // (w/d0) e^{-d/d0} n_ij
    }
  }
  if (obstacles_.ground_plane) {
    const double d = x.p_world.z();
    if (d < obstacle_cutoff_m_) g.z() -= game_.beta1 * ObstacleSlope(d, game_.d1_m);
  }
  for (const Cylinder& c : obstacles_.cylinders) {
    Vec3 grad_d;
    const double d = SignedDistance(c, x.p_world, &grad_d);
    if (d < obstacle_cutoff_m_) g -= (game_.beta1 * ObstacleSlope(d, game_.d1_m)) * grad_d;
  }
  *dl_dr = g;
}

double EvaluateCost(const GameParams& game, const Obstacles& obstacles, const Dynamics& model,
                    const DesiredVelocity& desired, const DroneState& x0,
                    const std::vector<Vec3>& u, std::span<const OpponentView> opponents,
                    Trajectory* out) {
  const RunningCost cost(game, obstacles);
  const int steps = static_cast<int>(u.size());
  const double h = game.step_s;
  DroneState x = x0;
  if (out) {
    out->Resize(steps);
    out->p_world[0] = x.p_world;
    out->v_world[0] = x.v_world;
  }
  double j = 0.0;
  for (int k = 0; k < steps; ++k) {
    j += h * DiscountWeight(game, k) * 0.5 * u[k].squaredNorm();
    x = model.Step(x, u[k], h);
    const Vec3 v_des = desired.At(x.p_world, game.v0_mps, game.arrival_radius_m);
    j += h * DiscountWeight(game, k + 1) * cost.Value(x, v_des, opponents, k + 1);
    if (out) {
      out->a_world[k] = u[k];
      out->p_world[k + 1] = x.p_world;
      out->v_world[k + 1] = x.v_world;
    }
  }
  return j;
}

}  // namespace dronegame
