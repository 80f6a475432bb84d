#include "reactive.h"

#include <algorithm>
#include <cmath>

namespace dronegame::reactive {

std::vector<Neighbour> Nearest(const Vec3& p, std::span<const OpponentView> opponents, double h,
                               double reach, int max) {
  std::vector<Neighbour> out;
  for (const OpponentView& o : opponents) {
    if (!o.p_world || o.p_world->size() < 2) continue;
    const std::vector<Vec3>& q = *o.p_world;
    const double d = (q[0] - p).norm();
    if (!(d <= reach) || !q[1].allFinite()) continue;  // (a NaN distance is no neighbour)
    out.push_back({o.id, q[0], (q[1] - q[0]) / h, d});
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const Neighbour& a, const Neighbour& b) { return a.distance < b.distance; });
  if (static_cast<int>(out.size()) > max) out.resize(max);
  return out;
}

bool Surface(const Obstacles& obstacles, int k, const Vec3& p, double* distance, Vec3* normal) {
  if (obstacles.ground_plane && k == 0) {
    *normal = Vec3::UnitZ();
    *distance = p.z();
    return true;
  }
  *distance = SignedDistance(obstacles.cylinders[k - (obstacles.ground_plane ? 1 : 0)], p, normal);
  return normal->squaredNorm() > 0.0;
}

void HoldThenCoast(const DroneState& x0, const Vec3& a, int period, const Dynamics& model, double h,
                   Trajectory* t) {
  DroneState x = x0;
  t->p_world[0] = x.p_world;
  t->v_world[0] = x.v_world;
  for (int k = 0; k < t->steps(); ++k) {
    const Vec3 u = k < period ? a : Vec3::Zero();
    x = model.Step(x, u, h);
    t->a_world[k] = u;
    t->p_world[k + 1] = x.p_world;
    t->v_world[k + 1] = x.v_world;
  }
}

void ConstantVelocity(const DroneState& x, const Dynamics& model, double h, Trajectory* t) {
  HoldThenCoast(x, Vec3::Zero(), 0, model, h, t);
}

ReactivePlanner::ReactivePlanner(const PlannerSetup& setup) : setup_(setup) {
  traj_.Resize(setup.game.steps());
}

void ReactivePlanner::Begin(const DroneState& x0, const DesiredVelocity& desired) {
  x0_ = x0;
  desired_ = desired;
  ConstantVelocity(x0_, *setup_.model, setup_.game.step_s, &traj_);
  state_ = {traj_.p_world[0], traj_.p_world[1]};
}

RoundReport ReactivePlanner::Apply(const Vec3& a_wanted) {
  RoundReport r;
  r.has_residual = true;
  r.iterations = 1;
  r.residual = a_wanted.norm();
  const Vec3 a = ClampNorm(a_wanted, setup_.game.accel_max_mps2);
  r.clipped = a_wanted.allFinite() && a != a_wanted;
  HoldThenCoast(x0_, a, setup_.period_steps, *setup_.model, setup_.game.step_s, &traj_);
  return r;
}

bool ReactivePlanner::Commit(bool) {
  for (int k = 0; k <= traj_.steps(); ++k) {
    if (!traj_.p_world[k].allFinite() || !traj_.v_world[k].allFinite()) {
      ConstantVelocity(x0_, *setup_.model, setup_.game.step_s, &traj_);
      return true;
    }
  }
  return false;
}

double ReactivePlanner::NashGap(std::span<const OpponentView>) { return std::nan(""); }

SolveSummary OneRoundSchedule::Negotiate(Negotiation* n, SweepRecord*, bool* joint_failed) {
  *joint_failed = false;
  SolveSummary s;
  s.termination = Termination::kConverged;
  s.attempts = 1;
  s.iterations = 1;
  n->NeighboursWithin(reach_, &lists_);
  members_.clear();
  for (int i = 0; i < n->size(); ++i) {
    if (n->plays()[i]) members_.push_back(i);
  }
  n->Play(members_, lists_, {});
  s.residual = 0.0;
  for (int i : members_) {
    const RoundReport& r = n->pool().report(i);
    if (!r.answered) continue;
    s.residual = CombineResidual(s.residual, r.residual);
    s.clipped_drones += r.clipped ? 1 : 0;
  }
  return s;
}

}  // namespace dronegame::reactive
