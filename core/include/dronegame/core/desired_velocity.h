#pragma once
// The desired velocity v0_i: speed v0 along a fixed direction, or towards a target evaluated at the
// (predicted) position. It is treated as given when differentiating the cost (docs/method.md section 2).

#include <algorithm>

#include "dronegame/core/types.h"

namespace dronegame {

struct DesiredVelocity {
  enum class Mode { kDirection, kTarget };
  Mode mode = Mode::kDirection;
  Vec3 direction = Vec3::UnitX();  ///< unit vector, kDirection
  Vec3 target_world = Vec3::Zero();  ///< kTarget

  static DesiredVelocity Direction(const Vec3& e) { return {Mode::kDirection, e.normalized(), Vec3::Zero()}; }
  static DesiredVelocity Target(const Vec3& p) { return {Mode::kTarget, Vec3::UnitX(), p}; }

  /// Unit vector of the desired direction at position p (zero at the target itself).
  Vec3 UnitAt(const Vec3& p) const {
    if (mode == Mode::kDirection) return direction;
    const Vec3 d = target_world - p;
    const double n = d.norm();
    return n > 0.0 ? Vec3(d / n) : Vec3::Zero();
  }
  /// v0_i at position p; near a target the speed falls linearly to zero within arrival_radius_m.
  Vec3 At(const Vec3& p, double v0_mps, double arrival_radius_m) const {
    if (mode == Mode::kDirection) return v0_mps * direction;
    const Vec3 d = target_world - p;
    return (v0_mps / std::max(d.norm(), arrival_radius_m)) * d;
  }
};

}  // namespace dronegame
