#pragma once
// Basic value types of the numeric core. Frames: world frame, z up, ground at z = 0; SI units.

#include <Eigen/Core>
#include <vector>

namespace dronegame {

using Vec3 = Eigen::Vector3d;
using Vec2 = Eigen::Vector2d;

/// Axis-aligned box around a predicted trajectory, for neighbour culling.
struct Box {
  Vec3 lo, hi;
  bool Overlaps(const Box& o, double margin) const {
    return (lo.array() - margin <= o.hi.array()).all() && (o.lo.array() <= hi.array() + margin).all();
  }
};
/// The box of `points` (not empty).
inline Box BoundingBox(const std::vector<Vec3>& points) {
  Box b{points.front(), points.front()};
  for (const Vec3& p : points) {
    b.lo = b.lo.cwiseMin(p);
    b.hi = b.hi.cwiseMax(p);
  }
  return b;
}

/// Kinematic state of one drone in the world frame.
struct DroneState {
  Vec3 p_world = Vec3::Zero();  ///< position [m]
  Vec3 v_world = Vec3::Zero();  ///< velocity [m/s]
};

/// A predicted trajectory on the horizon grid t_k = k h, k = 0..K (states) and k = 0..K-1
/// (accelerations, piecewise constant on [t_k, t_k+1)).
struct Trajectory {
  std::vector<Vec3> p_world;  ///< K+1 positions [m]
  std::vector<Vec3> v_world;  ///< K+1 velocities [m/s]
  std::vector<Vec3> a_world;  ///< K accelerations [m/s^2]

  void Resize(int steps) {
    p_world.assign(steps + 1, Vec3::Zero());
    v_world.assign(steps + 1, Vec3::Zero());
    a_world.assign(steps, Vec3::Zero());
  }
  int steps() const { return static_cast<int>(a_world.size()); }
};

/// Co-states on the horizon grid: lambda_k, k = 0..K-1, where lambda_k is the gradient of the
/// discrete cost-to-go with respect to the state x_{k+1} (lambda_K = 0 is implicit). The control
/// on [t_k, t_k+1) minimises the Hamiltonian with lambda_k; for the Euler double integrator that is
/// u_k = -lambda_v,k (the paper's u = -lambda_v).
struct Costates {
  std::vector<Vec3> lambda_r;
  std::vector<Vec3> lambda_v;

  void Resize(int steps) {
    lambda_r.assign(steps, Vec3::Zero());
    lambda_v.assign(steps, Vec3::Zero());
  }
  int steps() const { return static_cast<int>(lambda_r.size()); }
};

}  // namespace dronegame
