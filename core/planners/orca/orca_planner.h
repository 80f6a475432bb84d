#pragma once
// ORCA in 3-D (planner.algorithm: orca), from van den Berg, Guy, Lin and Manocha 2011: each drone
// takes, of the velocities that keep it collision-free with each neighbour for time_horizon_s
// (each taking half the responsibility: the reciprocal half-space of the velocity obstacle), the
// one closest to its preferred velocity within the speed sphere (orca_lp.h). The ground and the
// cylinders enter as half-spaces of their own, for time_horizon_obstacles_s, that are never
// relaxed. On our plant the new velocity becomes an acceleration over the control period,
// clipped to game.accel_max_mps2 (how often the clip binds: solver.csv clipped_drones).

#include <vector>

#include "../reactive/reactive.h"
#include "orca_lp.h"

namespace dronegame {

class OrcaPlanner final : public reactive::ReactivePlanner {
 public:
  explicit OrcaPlanner(const PlannerSetup& setup) : ReactivePlanner(setup) {}
  RoundReport Play(std::span<const OpponentView> opponents, const RoundRequest& request) override;
  std::unique_ptr<DronePlanner> Clone() const override { return std::make_unique<OrcaPlanner>(*this); }
  void CopyStateFrom(const DronePlanner& other) override { *this = dynamic_cast<const OrcaPlanner&>(other); }
  /// The half-spaces of the new velocity: obstacles first (`*hard` of them), then neighbours.
  void HalfSpaces(const std::vector<reactive::Neighbour>& neighbours, std::vector<orca::HalfSpace>* out,
                  int* hard) const;
  /// The velocity ORCA chooses against these neighbours.
  Vec3 Velocity(const std::vector<reactive::Neighbour>& neighbours) const;
};

/// A unit vector perpendicular to the unit `axis`, horizontal unless the axis is within about
/// 6 degrees of vertical, and odd: AxisPerpendicular(-axis) = -AxisPerpendicular(axis).
Vec3 AxisPerpendicular(const Vec3& axis);

/// The reciprocal half-space of the velocity obstacle of a neighbour at relative position `rel_p`
/// (neighbour minus own) and relative velocity `rel_v` (own minus neighbour), combined radius
/// `r`, horizon `tau`, control period `dt` (used when they overlap already), for velocity `v`.
orca::HalfSpace ReciprocalHalfSpace(const Vec3& rel_p, const Vec3& rel_v, const Vec3& v, double r,
                                    double tau, double dt);

}  // namespace dronegame
