#include "dronegame/core/dynamics.h"

#include <cmath>

namespace dronegame {

Vec3 ClampNorm(const Vec3& u, double u_max) {
  if (!std::isfinite(u_max)) return u;
  const double n2 = u.squaredNorm();
  if (n2 <= u_max * u_max) return u;
  if (std::isfinite(n2)) return u * (u_max / std::sqrt(n2));
  // |u| above ~1.3e154: its square overflows, and u * (u_max / inf) was 0, no acceleration at
  // all. Scaled by its largest component first; a non-finite u stays as it is (its plan is
  // refused as not finite).
  const double big = u.cwiseAbs().maxCoeff();
  if (!std::isfinite(big)) return u;
  const Vec3 d = u / big;
  return d * (u_max / d.norm());
}

DroneState DoubleIntegrator::Step(const DroneState& x, const Vec3& u, double h) const {
  DroneState next;
  if (model_ == PredictionModel::kEuler) {
    next.p_world = x.p_world + h * x.v_world;
  } else {
    next.p_world = x.p_world + h * x.v_world + (0.5 * h * h) * u;
  }
  next.v_world = x.v_world + h * u;
  return next;
}

void DoubleIntegrator::StateVjp(const DroneState&, const Vec3&, double h, const Vec3& p_r,
                                const Vec3& p_v, Vec3* out_r, Vec3* out_v) const {
  // df/dx = [[I, hI], [0, I]] for both discretisations.
  *out_r = p_r;
  *out_v = h * p_r + p_v;
}

Vec3 DoubleIntegrator::MinimizingControl(const DroneState&, double h, double w, const Vec3& p_r,
                                         const Vec3& p_v, double u_max) const {
  // argmin h w/2 |u|^2 + p . B u over the ball: the unconstrained minimiser -B^T p / (h w),
  // projected (the objective is isotropic in u, so projection is exact).
  Vec3 bt_p = h * p_v;
  if (model_ == PredictionModel::kExact) bt_p += (0.5 * h * h) * p_r;
  return ClampNorm(-bt_p / (h * w), u_max);
}

void DoubleIntegrator::Jacobians(const DroneState&, const Vec3&, double h,
                                 Eigen::Matrix<double, 6, 6>* a,
                                 Eigen::Matrix<double, 6, 3>* b) const {
  a->setIdentity();
  a->block<3, 3>(0, 3).diagonal().setConstant(h);
  b->setZero();
  b->block<3, 3>(3, 0).diagonal().setConstant(h);
  if (model_ == PredictionModel::kExact) b->block<3, 3>(0, 0).diagonal().setConstant(0.5 * h * h);
}

DroneState DoubleIntegrator::ExactStep(const DroneState& x, const Vec3& u, double dt) {
  return {x.p_world + dt * x.v_world + (0.5 * dt * dt) * u, x.v_world + dt * u};
}

}  // namespace dronegame
