#pragma once
// A toy planner (planner.algorithm: constant_velocity), the proof that the planner seam works: each
// drone steers its velocity towards its desired velocity (towards its target, or along its
// direction) with a relaxation time of kRelaxationTime, within game.accel_max_mps2, and ignores
// every other drone and every obstacle. No negotiation rounds; no cost, so no Nash gap.

#include "dronegame/core/planner.h"

namespace dronegame {

class ConstantVelocityPlanner final : public DronePlanner {
 public:
  /// The relaxation time of the velocity towards the desired one [s].
  static constexpr double kRelaxationTime = 0.5;

  explicit ConstantVelocityPlanner(const PlannerSetup& setup);
  void Begin(const DroneState& x0, const DesiredVelocity& desired) override;
  RoundReport Play(std::span<const OpponentView> opponents, const RoundRequest& request) override;
  void Restart() override {}
  bool Commit(bool joint_failed) override;
  double NashGap(std::span<const OpponentView> opponents) override;
  const Trajectory& trajectory() const override { return traj_; }
  std::unique_ptr<DronePlanner> Clone() const override {
    return std::make_unique<ConstantVelocityPlanner>(*this);
  }
  void CopyStateFrom(const DronePlanner& other) override {
    *this = dynamic_cast<const ConstantVelocityPlanner&>(other);
  }

 private:
  GameParams game_;
  std::shared_ptr<const Dynamics> model_;
  Trajectory traj_;
};

class NoRoundsSchedule final : public Schedule {
 public:
  SolveSummary Negotiate(Negotiation* n, SweepRecord* record, bool* joint_failed) override;
  bool MeasuresNashGap() const override { return false; }
};

}  // namespace dronegame
