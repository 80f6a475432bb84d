#pragma once
// The running cost L of docs/method.md section 2 and its gradient, and the discrete cost J that the
// solver's sweeps are the exact adjoint of:
//
//   J = sum_{k=1..K} h w_k L(x_k) + sum_{k=0..K-1} h w_k 1/2 |u_k|^2,   w_k = exp(-eta k h),
//
// where L here is the state part (stray + proximity + obstacles). With eta = 0 the backward sweep
// lambda_{k-1} = lambda_k + h [dL/dx(x_k) + (0, lambda_r,k)] is exactly the paper's scheme.

#include <cmath>
#include <span>
#include <vector>

#include "dronegame/core/desired_velocity.h"
#include "dronegame/core/dynamics.h"
#include "dronegame/core/obstacles.h"
#include "dronegame/core/params.h"
#include "dronegame/core/types.h"

namespace dronegame {

/// The obstacle potential phi(d) = exp(-d/d1) outside (d >= 0) and its C1 linear continuation
/// 1 - d/d1 inside (d < 0): docs/method.md defines d only outside; inside, an exponential would
/// overflow within a few metres and make the fixed point blow up, while the linear part keeps
/// pushing outwards with the contact gradient.
inline double ObstaclePotential(double d, double d1) {
  return d >= 0.0 ? std::exp(-d / d1) : 1.0 - d / d1;
}
/// -phi'(d), the potential's slope towards the obstacle: e^{-d/d1}/d1 outside, 1/d1 inside.
inline double ObstacleSlope(double d, double d1) {
  return (d >= 0.0 ? std::exp(-d / d1) : 1.0) / d1;
}
/// phi''(d): e^{-d/d1}/d1^2 outside, 0 inside.
inline double ObstacleCurvature(double d, double d1) {
  return d >= 0.0 ? std::exp(-d / d1) / (d1 * d1) : 0.0;
}

/// A view of another drone's predicted positions on the same horizon grid (K+1 points).
struct OpponentView {
  int id = -1;
  const std::vector<Vec3>* p_world = nullptr;
};

class RunningCost {
 public:
  RunningCost(const GameParams& game, const Obstacles& obstacles);

  /// State part of L at grid index k (opponents' positions at index k).
  double Value(const DroneState& x, const Vec3& v_desired, std::span<const OpponentView> opponents,
               int k) const;
  /// The drone's own part of L (stray and obstacles; Value() without the proximity terms).
  double OwnValue(const DroneState& x, const Vec3& v_desired) const;
  /// dL/dr and dL/dv at grid index k (v_desired treated as given).
  void Gradient(const DroneState& x, const Vec3& v_desired, std::span<const OpponentView> opponents,
                int k, Vec3* dl_dr, Vec3* dl_dv) const;

  const GameParams& game() const { return game_; }
  const Obstacles& obstacles() const { return obstacles_; }
  double cutoff_m() const { return cutoff_m_; }
  double obstacle_cutoff_m() const { return obstacle_cutoff_m_; }
  /// e^{-cutoff/d0}: a proximity term within the cutoff is weight (e^{-d/d0} - this), so that
  /// it falls to 0 at the cutoff instead of jumping there (docs/method-notes.md item 8); its
  /// gradient and Hessian are those of e^{-d/d0}.
  double proximity_at_cutoff() const { return proximity_at_cutoff_; }

 private:
  GameParams game_;
  Obstacles obstacles_;
  double weight_;             // proximity weight in the cost
  double cutoff_m_;           // proximity terms beyond this distance are skipped
  double cutoff_sq_;
  double obstacle_cutoff_m_;  // obstacle terms beyond this distance are skipped
  double proximity_at_cutoff_;
  double obstacle_at_cutoff_;  // phi(obstacle cutoff): an obstacle term is beta1 (phi(d) - this)
};

/// Rolls the controls u (K of them) out from x0 with the model and returns the discrete cost J
/// above; the rolled-out trajectory goes to *out when given. For tests and diagnostics.
double EvaluateCost(const GameParams& game, const Obstacles& obstacles, const Dynamics& model,
                    const DesiredVelocity& desired, const DroneState& x0,
                    const std::vector<Vec3>& u, std::span<const OpponentView> opponents,
                    Trajectory* out = nullptr);

/// Discount weight w_k = exp(-eta k h).
inline double DiscountWeight(const GameParams& game, int k) {
  return game.discount == 0.0 ? 1.0 : std::exp(-game.discount * game.step_s * k);
}

}  // namespace dronegame
