#pragma once
// The closed-form optimum of a lone drone (tests of both solvers): minimise
// h alpha/2 sum_{k=1..K} |v0 - v_k|^2 + h/2 sum_{k<K} |u_k|^2 with v_{k+1} = v_k + h u_k. Per axis
// this is linear least squares in u; its normal equations give the optimum.
#include <cmath>

#include <Eigen/Dense>

#include "dronegame/core/params.h"
#include "dronegame/core/types.h"

namespace dronegame {

/// The optimal controls u_0..u_{K-1} along `axis` for the desired velocity v0.
inline Eigen::VectorXd LoneDroneOptimum(const GameParams& g, const DroneState& x0, const Vec3& v0,
                                        int axis) {
  const int K = g.steps();
  const double h = g.step_s;
  // v_k = v_0 + h * sum_{m<k} u_m  ->  residual rows sqrt(h alpha) (v_k - v0), sqrt(h) u.
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * K, K);
  for (int k = 1; k <= K; ++k)
    for (int m = 0; m < k; ++m) A(k - 1, m) = std::sqrt(h * g.alpha) * h;
  for (int m = 0; m < K; ++m) A(K + m, m) = std::sqrt(h);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(2 * K);
  for (int k = 1; k <= K; ++k) b(k - 1) = std::sqrt(h * g.alpha) * (v0[axis] - x0.v_world[axis]);
  return (A.transpose() * A).ldlt().solve(A.transpose() * b);
}

}  // namespace dronegame
