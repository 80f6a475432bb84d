#include "orca_lp.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

namespace dronegame::orca {

namespace {
constexpr double kEps = 1e-12;

/// Optimises on the line point + t dir (dir unit) within the sphere, subject to half-spaces
/// [0, count).
bool OnLine(const std::vector<HalfSpace>& h, int count, const Vec3& point, const Vec3& dir,
            double radius, const Vec3& preferred, bool direction, Vec3* out) {
  const double b = point.dot(dir);
  const double disc = b * b + radius * radius - point.squaredNorm();
  if (disc < 0.0) return false;  // the line misses the sphere
  const double root = std::sqrt(disc);
  double lo = -b - root, hi = -b + root;
  for (int i = 0; i < count; ++i) {
    // (point + t dir - p_i) . n_i >= 0  <=>  t (dir . n_i) >= (p_i - point) . n_i
    const double num = (h[i].point - point).dot(h[i].normal);
    const double den = dir.dot(h[i].normal);
    if (std::abs(den) <= kEps) {
      if (num > kEps) return false;  // parallel, and the whole line violates it
      continue;
    }
    const double t = num / den;
    if (den > 0.0) {
      lo = std::max(lo, t);
    } else {
      hi = std::min(hi, t);
    }
    if (lo > hi) return false;
  }
  double t;
  if (direction) {
    t = preferred.dot(dir) > 0.0 ? hi : lo;
  } else {
    t = std::clamp(dir.dot(preferred - point), lo, hi);
  }
  *out = point + t * dir;
  return true;
}

/// Optimises on the boundary plane of half-space k within the sphere, subject to [0, k).
bool OnPlane(const std::vector<HalfSpace>& h, int k, double radius, const Vec3& preferred,
             bool direction, Vec3* out) {
  const HalfSpace& plane = h[k];
  const double offset = plane.point.dot(plane.normal);
  const double radius_sq = radius * radius;
  if (offset * offset > radius_sq) return false;  // the plane misses the sphere
  const double disk_sq = radius_sq - offset * offset;
  const Vec3 centre = offset * plane.normal;
  if (direction) {
    const Vec3 along = preferred - preferred.dot(plane.normal) * plane.normal;
    const double len_sq = along.squaredNorm();
    *out = len_sq <= kEps ? centre : Vec3(centre + std::sqrt(disk_sq / len_sq) * along);
  } else {
    *out = preferred + (plane.point - preferred).dot(plane.normal) * plane.normal;
    if (out->squaredNorm() > radius_sq) {
      const Vec3 from_centre = *out - centre;
      *out = centre + std::sqrt(disk_sq / from_centre.squaredNorm()) * from_centre;
    }
  }
  for (int i = 0; i < k; ++i) {
    if ((h[i].point - *out).dot(h[i].normal) <= 0.0) continue;  // satisfied
    const Vec3 cross = h[i].normal.cross(plane.normal);
    if (cross.squaredNorm() <= kEps) return false;  // parallel: i excludes the whole plane
    const Vec3 dir = cross.normalized();
    const Vec3 in_plane = dir.cross(plane.normal);  // in plane k, across the line
    const Vec3 point = plane.point + ((h[i].point - plane.point).dot(h[i].normal) /
                                      in_plane.dot(h[i].normal)) * in_plane;
    if (!OnLine(h, i, point, dir, radius, preferred, direction, out)) return false;
  }
  return true;
}
}  // namespace

int Solve(const std::vector<HalfSpace>& h, double max_speed, const Vec3& preferred, bool direction,
          Vec3* out) {
  if (direction) {
    *out = preferred * max_speed;
  } else if (preferred.squaredNorm() > max_speed * max_speed) {
    *out = preferred.normalized() * max_speed;
  } else {
    *out = preferred;
  }
  for (int i = 0; i < static_cast<int>(h.size()); ++i) {
    if ((h[i].point - *out).dot(h[i].normal) <= 0.0) continue;
    const Vec3 keep = *out;
    if (!OnPlane(h, i, max_speed, preferred, direction, out)) {
      *out = keep;
      return i;
    }
  }
  return static_cast<int>(h.size());
}

void SolveInfeasible(const std::vector<HalfSpace>& h, int hard, int first_failed, double max_speed,
                     Vec3* out) {
  double worst = 0.0;
  for (int i = std::max(first_failed, hard); i < static_cast<int>(h.size()); ++i) {
    if ((h[i].point - *out).dot(h[i].normal) <= worst) continue;
    // The hard half-spaces as they are; the others j < i projected onto the set where they are
    // violated no more than i is: the velocities for which i's violation is the largest.
    std::vector<HalfSpace> projected(h.begin(), h.begin() + hard);  // never relaxed
    for (int j = hard; j < i; ++j) {
      HalfSpace p;
      const Vec3 cross = h[j].normal.cross(h[i].normal);
      if (cross.squaredNorm() <= kEps) {
        if (h[i].normal.dot(h[j].normal) > 0.0) continue;  // same direction: j adds nothing
        p.point = 0.5 * (h[i].point + h[j].point);        // opposite: halfway
      } else {
        const Vec3 across = cross.cross(h[i].normal);
        p.point = h[i].point + ((h[j].point - h[i].point).dot(h[j].normal) /
                                across.dot(h[j].normal)) * across;
      }
      p.normal = (h[j].normal - h[i].normal).normalized();
      projected.push_back(p);
    }
    const Vec3 keep = *out;
    if (Solve(projected, max_speed, h[i].normal, true, out) < static_cast<int>(projected.size())) {
      *out = keep;  // only by rounding: keep the best so far
    }
    worst = (h[i].point - *out).dot(h[i].normal);
  }
}

Vec3 NewVelocity(const std::vector<HalfSpace>& h, int hard, double max_speed, const Vec3& preferred) {
  Vec3 v;
  const int failed = Solve(h, max_speed, preferred, false, &v);
  if (failed < static_cast<int>(h.size())) SolveInfeasible(h, hard, failed, max_speed, &v);
  return v;
}

}  // namespace dronegame::orca
