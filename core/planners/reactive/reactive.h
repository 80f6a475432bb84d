#pragma once
// What the reactive planners (orca, social_force) share: one negotiation round per period, in
// which each drone answers the current states of its neighbours within reach. A drone publishes
// its state as the constant-velocity prediction p_k = p + k h v (so a neighbour reads position
// p_0 and velocity (p_1 - p_0) / h); under communication faults, what it received of a neighbour
// (a late or older prediction shifted to now, or constant velocity from its last state; comm.h)
// is that neighbour's state to it. The chosen acceleration is held over the control period,
// within game.accel_max_mps2; the plan beyond is constant velocity.

#include <span>
#include <vector>

#include "dronegame/core/planner.h"

namespace dronegame::reactive {

/// A neighbour's state as a prediction gives it.
struct Neighbour {
  int id = -1;
  Vec3 p = Vec3::Zero(), v = Vec3::Zero();
  double distance = 0.0;
};
/// The neighbours of a drone at p (from predictions: p_0 and (p_1 - p_0) / h), nearest first,
/// at most `max` of them within `reach` (ties: lower id first).
std::vector<Neighbour> Nearest(const Vec3& p, std::span<const OpponentView> opponents, double h,
                               double reach, int max);

/// Obstacle k's surface as seen from p (the ground first, then the cylinders, as Obstacles
/// counts them): the signed distance to it and its outward unit normal; false when the normal is
/// zero (SignedDistance gives a cylinder's axis the normal +x, so today never).
bool Surface(const Obstacles& obstacles, int k, const Vec3& p, double* distance, Vec3* normal);

/// The constant-velocity roll-out of state x over the horizon (a = 0).
void ConstantVelocity(const DroneState& x, const Dynamics& model, double h, Trajectory* t);
/// The plan: acceleration a for `period` grid steps from x, then constant velocity.
void HoldThenCoast(const DroneState& x, const Vec3& a, int period, const Dynamics& model, double h,
                   Trajectory* t);

/// The base of a reactive planner: Begin publishes the state, Commit keeps the plan (a plan that
/// is not finite becomes a coast at constant velocity and counts as a fallback).
class ReactivePlanner : public DronePlanner {
 public:
  explicit ReactivePlanner(const PlannerSetup& setup);
  void Begin(const DroneState& x0, const DesiredVelocity& desired) override;
  void Restart() override {}
  bool Commit(bool joint_failed) override;
  double NashGap(std::span<const OpponentView> opponents) override;
  const Trajectory& trajectory() const override { return traj_; }
  /// The state only: p_0 and p_1 = p_0 + h v of the constant-velocity roll-out Begin made.
  std::span<const Vec3> prediction() const override { return state_; }
  /// Points of a reactive planner's prediction.
  static constexpr int kPredictionPoints = 2;

 protected:
  /// Holds `a` (clipped to the bound) over the period; the report says how much was asked.
  RoundReport Apply(const Vec3& a_wanted);
  PlannerSetup setup_;
  DroneState x0_;
  DesiredVelocity desired_;
  Trajectory traj_;
  std::vector<Vec3> state_ = std::vector<Vec3>(kPredictionPoints);
};

/// One round: every playing drone answers its neighbours within `reach`. Summary: converged,
/// 1 iteration; residual: the largest acceleration asked for [m/s^2]; clipped_drones: those the
/// bound clipped.
class OneRoundSchedule final : public Schedule {
 public:
  explicit OneRoundSchedule(double reach) : reach_(reach) {}
  SolveSummary Negotiate(Negotiation* n, SweepRecord* record, bool* joint_failed) override;
  bool MeasuresNashGap() const override { return false; }

 private:
  double reach_;
  std::vector<std::vector<OpponentView>> lists_;
  std::vector<int> members_;
};

}  // namespace dronegame::reactive
