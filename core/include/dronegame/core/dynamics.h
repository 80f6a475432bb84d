#pragma once
// Dynamics models. The solver sees a model only through this interface: a discrete step
// x_{k+1} = f(x_k, u_k) over h, its vector-Jacobian products (for the adjoint sweep), and the
// control that minimises the discrete Hamiltonian. A more detailed drone model implements the
// same interface; callers of the solver do not change.

#include <memory>

#include <Eigen/Core>

#include "dronegame/core/params.h"
#include "dronegame/core/types.h"

namespace dronegame {

class Dynamics {
 public:
  virtual ~Dynamics() = default;
  /// One step of length h from x with acceleration command u (piecewise constant).
  virtual DroneState Step(const DroneState& x, const Vec3& u, double h) const = 0;
  /// (df/dx)^T p, where p = (p_r, p_v) is a co-state at the step's end.
  virtual void StateVjp(const DroneState& x, const Vec3& u, double h, const Vec3& p_r,
                        const Vec3& p_v, Vec3* out_r, Vec3* out_v) const = 0;
  /// argmin over |u| <= u_max of  h w/2 |u|^2 + p . f(x, u)  (the discrete Hamiltonian).
  virtual Vec3 MinimizingControl(const DroneState& x, double h, double w, const Vec3& p_r,
                                 const Vec3& p_v, double u_max) const = 0;
  /// The step's Jacobians at (x, u), state ordered (r, v): x_{k+1} ~ A x_k + B u_k. For the
  /// second-order best response (best_response.h).
  virtual void Jacobians(const DroneState& x, const Vec3& u, double h,
                         Eigen::Matrix<double, 6, 6>* a, Eigen::Matrix<double, 6, 3>* b) const = 0;
  /// True when the step is the linear double integrator r' = r + h v + beta u, v' = v + h u
  /// (*beta set), so that a solver may use the structure of its Jacobians; false by default.
  virtual bool IsDoubleIntegrator(double h, double* beta) const {
    (void)h;
    (void)beta;
    return false;
  }
};

/// The double integrator dr/dt = v, dv/dt = u, discretised by explicit Euler (the paper's
/// prediction) or exactly for piecewise-constant u.
class DoubleIntegrator final : public Dynamics {
 public:
  explicit DoubleIntegrator(PredictionModel model) : model_(model) {}

  DroneState Step(const DroneState& x, const Vec3& u, double h) const override;
  void StateVjp(const DroneState& x, const Vec3& u, double h, const Vec3& p_r, const Vec3& p_v,
                Vec3* out_r, Vec3* out_v) const override;
  Vec3 MinimizingControl(const DroneState& x, double h, double w, const Vec3& p_r, const Vec3& p_v,
                         double u_max) const override;
  void Jacobians(const DroneState& x, const Vec3& u, double h, Eigen::Matrix<double, 6, 6>* a,
                 Eigen::Matrix<double, 6, 3>* b) const override;
  bool IsDoubleIntegrator(double h, double* beta) const override {
    *beta = model_ == PredictionModel::kExact ? 0.5 * h * h : 0.0;
    return true;
  }

  /// The world's integrator: exact for acceleration u held constant over dt.
  static DroneState ExactStep(const DroneState& x, const Vec3& u, double dt);

 private:
  PredictionModel model_;
};

/// Clamp |u| to u_max (infinity: unchanged).
Vec3 ClampNorm(const Vec3& u, double u_max);

}  // namespace dronegame
