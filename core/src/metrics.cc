#include "dronegame/core/metrics.h"

#include <cmath>
#include <limits>

#include "dronegame/core/error.h"

namespace dronegame {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

/// Signed coordinate along the plane's normal, increasing in the drone's direction of travel.
double PlaneCoordinate(const DroneSetup& d, const Vec3& p) {
  const Vec3 e = d.desired.UnitAt(d.initial.p_world);
  const int a = d.plane_axis;
  return e[a] >= 0.0 ? p[a] : -p[a];
}
}  // namespace

RunMetrics::RunMetrics(const Scenario& scenario)
    : scenario_(scenario),
      crossed_(scenario.drones.size(), 0),
      min_distance_m_(kInf),
      min_between_groups_m_(kInf),
      min_obstacle_m_(kInf) {}

void RunMetrics::Observe(double t_s, std::span<const DroneState> states) {
  const int n = static_cast<int>(states.size());
  DG_CHECK(n == static_cast<int>(scenario_.drones.size()), "state count mismatch");
  ++samples_;
  for (int i = 0; i < n; ++i) {
    const Vec3& pi = states[i].p_world;
    for (int j = i + 1; j < n; ++j) {
      const double d2 = (states[j].p_world - pi).squaredNorm();
      if (d2 < min_distance_m_ * min_distance_m_) {
        min_distance_m_ = std::sqrt(d2);
        min_distance_time_s_ = t_s;
        min_pair_ = {i, j};
      }
      if (scenario_.drones[i].group != scenario_.drones[j].group &&
          d2 < min_between_groups_m_ * min_between_groups_m_) {
        min_between_groups_m_ = std::sqrt(d2);
      }
    }
    if (!scenario_.obstacles.empty()) {
      min_obstacle_m_ = std::min(min_obstacle_m_, scenario_.obstacles.MinSignedDistance(pi));
    }
    const DroneSetup& d = scenario_.drones[i];
    speed_sum_ += states[i].v_world.dot(d.desired.UnitAt(pi));
    ++speed_count_;
  }
  new_from_ = crossings_.size();
  if (has_prev_) {
    for (int i = 0; i < n; ++i) {
      if (crossed_[i]) continue;
      const DroneSetup& d = scenario_.drones[i];
      const double c0 = PlaneCoordinate(d, prev_[i].p_world);
      const double c1 = PlaneCoordinate(d, states[i].p_world);
      if (c0 < 0.0 && c1 >= 0.0) {
        const double f = -c0 / (c1 - c0);
        Crossing c;
        c.drone = i;
        c.group = d.group;
        c.plane_axis = d.plane_axis;
        c.time_s = prev_t_ + f * (t_s - prev_t_);
        c.p_world = prev_[i].p_world + f * (states[i].p_world - prev_[i].p_world);
        c.p_world[d.plane_axis] = 0.0;
        const Vec3 v = prev_[i].v_world + f * (states[i].v_world - prev_[i].v_world);
        c.speed_desired_mps = v.dot(d.desired.UnitAt(c.p_world));
        crossings_.push_back(c);
        crossed_[i] = 1;
      }
    }
  }
  prev_.assign(states.begin(), states.end());
  prev_t_ = t_s;
  has_prev_ = true;
}

std::span<const Crossing> RunMetrics::new_crossings() const {
  return std::span<const Crossing>(crossings_).subspan(new_from_);
}

void RunMetrics::ObserveSolve(const SolveSummary& s) {
  ++solves_;
  iterations_ += s.iterations;
  if (s.termination == Termination::kDiverged) {
    ++diverged_;
  } else {
    if (s.termination == Termination::kMaxIterations) ++unconverged_;
    max_residual_ = std::max(max_residual_, s.residual);
  }
}

double RunMetrics::avg_speed_desired_mps() const {
  return speed_count_ ? speed_sum_ / static_cast<double>(speed_count_) : 0.0;
}

double RunMetrics::mean_passage_speed_mps() const {
  if (crossings_.empty()) return 0.0;
  double s = 0.0;
  for (const Crossing& c : crossings_) s += c.speed_desired_mps;
  return s / static_cast<double>(crossings_.size());
}

}  // namespace dronegame
