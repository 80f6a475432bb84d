#include "dronegame/core/obstacles.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace dronegame {

double SignedDistance(const Cylinder& c, const Vec3& p, Vec3* grad, double* rho_out) {
  const double dx = p.x() - c.x_m;
  const double dy = p.y() - c.y_m;
  const double rho = std::hypot(dx, dy);
  if (rho_out) *rho_out = rho;
  if (grad) {
    // On the axis the gradient is undefined; any horizontal unit vector is a valid subgradient.
    *grad = rho > 0.0 ? Vec3(dx / rho, dy / rho, 0.0) : Vec3::UnitX();
  }
  return rho - c.radius_m;
}

double Obstacles::MinSignedDistance(const Vec3& p) const {
  double d = std::numeric_limits<double>::infinity();
  if (ground_plane) d = p.z();
  for (const Cylinder& c : cylinders) d = std::min(d, SignedDistance(c, p, nullptr));
  return d;
}

double Obstacles::SignedDistanceTo(int k, const Vec3& p, Vec3* grad) const {
  if (ground_plane && k == 0) {
    if (grad) *grad = Vec3::UnitZ();
    return p.z();
  }
  return SignedDistance(cylinders.at(k - (ground_plane ? 1 : 0)), p, grad);
}

std::string Obstacles::Name(int k) const {
  if (ground_plane && k == 0) return "ground";
  return "cylinder " + std::to_string(k - (ground_plane ? 1 : 0));
}

}  // namespace dronegame
