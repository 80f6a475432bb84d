#include "constant_velocity_planner.h"

#include <cmath>

namespace dronegame {

ConstantVelocityPlanner::ConstantVelocityPlanner(const PlannerSetup& setup)
    : game_(setup.game), model_(setup.model) {
  traj_.Resize(game_.steps());
}

void ConstantVelocityPlanner::Begin(const DroneState& x0, const DesiredVelocity& desired) {
  const double h = game_.step_s;
  DroneState x = x0;
  traj_.p_world[0] = x.p_world;
  traj_.v_world[0] = x.v_world;
  for (int k = 0; k < game_.steps(); ++k) {
    const Vec3 v_des = desired.At(x.p_world, game_.v0_mps, game_.arrival_radius_m);
    const Vec3 u = ClampNorm((v_des - x.v_world) / kRelaxationTime, game_.accel_max_mps2);
    x = model_->Step(x, u, h);
    traj_.a_world[k] = u;
    traj_.p_world[k + 1] = x.p_world;
    traj_.v_world[k + 1] = x.v_world;
  }
}

RoundReport ConstantVelocityPlanner::Play(std::span<const OpponentView>, const RoundRequest&) {
  return {};  // never asked: the schedule has no rounds
}

bool ConstantVelocityPlanner::Commit(bool) {
  for (const Vec3& a : traj_.a_world) {
    if (!a.allFinite()) {
      for (Vec3& b : traj_.a_world) b = Vec3::Zero();
      return true;
    }
  }
  return false;
}

double ConstantVelocityPlanner::NashGap(std::span<const OpponentView>) { return std::nan(""); }

namespace {
SolveSummary NoRoundsSummary() {
  SolveSummary s;
  s.termination = Termination::kConverged;
  s.attempts = 1;
  return s;
}
}  // namespace

SolveSummary NoRoundsSchedule::Negotiate(Negotiation*, SweepRecord*, bool* joint_failed) {
  *joint_failed = false;
  return NoRoundsSummary();
}

}  // namespace dronegame
