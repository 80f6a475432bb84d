#pragma once
// Static obstacles, described by signed distance: d < 0 inside. The obstacle cost is
// beta1 exp(-d / d1) outside; its gradient with respect to the drone's position is
// -(beta1 / d1) exp(-d / d1) grad d, i.e. (beta1/d1) exp(-d/d1) n with n pointing towards the
// obstacle's nearest point, as in docs/method.md section 3. Inside (d < 0) the cost continues linearly,
// beta1 (1 - d/d1), so it stays finite however deep a predicted trajectory cuts in (cost.cc).

#include <string>
#include <vector>

#include "dronegame/core/types.h"

namespace dronegame {

/// A vertical cylinder of infinite height.
struct Cylinder {
  double x_m = 0.0;
  double y_m = 0.0;
  double radius_m = 1.0;
};

struct Obstacles {
  std::vector<Cylinder> cylinders;
  bool ground_plane = true;  ///< the plane z = 0

  bool empty() const { return cylinders.empty() && !ground_plane; }
  /// Smallest signed distance from p to any obstacle surface (+inf when there are none).
  double MinSignedDistance(const Vec3& p) const;
  /// The obstacles one by one, k = 0 .. count() - 1: the ground (if any) first, then the cylinders.
  int count() const { return static_cast<int>(cylinders.size()) + (ground_plane ? 1 : 0); }
  /// Signed distance from p to obstacle k, and its gradient (unit) when `grad` is given.
  double SignedDistanceTo(int k, const Vec3& p, Vec3* grad = nullptr) const;
  /// "ground" or "cylinder N" (N: index into cylinders).
  std::string Name(int k) const;
};

/// Signed distance from p to the cylinder's surface, its gradient (unit, horizontal; when grad
/// is given) and p's distance to the axis (when rho_out is given).
double SignedDistance(const Cylinder& c, const Vec3& p, Vec3* grad, double* rho_out = nullptr);

}  // namespace dronegame
