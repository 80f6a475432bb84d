#include "dronegame/core/metrics.h"

#include <algorithm>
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

RunMetrics::RunMetrics(const Scenario& scenario, double separation_m)
    : scenario_(scenario),
      crossed_(scenario.drones.size(), 0),
      min_distance_m_(kInf),
      min_between_groups_m_(kInf),
      min_obstacle_m_(kInf),
      separation_m_(separation_m) {}

void RunMetrics::ObserveSeparation(double t_s, std::span<const DroneState> states) {
  const int n = static_cast<int>(states.size());
  const double s = separation_m_;
  auto key = [n](int i, int j) { return static_cast<long long>(i) * n + j; };
  if (!has_prev_) {  // the first instant: pairs already too close open events at t
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j) {
        const double d = (states[j].p_world - states[i].p_world).norm();
        if (d < s) {
          open_events_[key(i, j)] = static_cast<int>(events_.size());
          events_.push_back({i, j, t_s, t_s, d, t_s, true});
        }
      }
    }
    return;
  }
  const double t0 = prev_t_, dt = t_s - prev_t_;
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      const Vec3 r0 = prev_[j].p_world - prev_[i].p_world;
      const Vec3 r1 = states[j].p_world - states[i].p_world;
      const Vec3 dr = r1 - r0;
      // |r0| - |dr| bounds the distance over the interval from below: most pairs stop here,
      // before the lookup (an open pair is closer than s at the interval's start, so never).
      if (r0.norm() - dr.norm() >= s) continue;
      const auto it = open_events_.find(key(i, j));
      const bool was_open = it != open_events_.end();
      // d^2(u) = a u^2 + 2 b u + c on u in [0, 1]
      const double a = dr.squaredNorm(), b = r0.dot(dr), c = r0.squaredNorm();
      const double u_min = a > 0.0 ? std::clamp(-b / a, 0.0, 1.0) : 0.0;
      const double d_min = std::sqrt(std::max(0.0, a * u_min * u_min + 2.0 * b * u_min + c));
      if (!was_open && d_min >= s) continue;
      // Where d = s: the roots of a u^2 + 2 b u + (c - s^2) = 0.
      const double disc = b * b - a * (c - s * s);
      const double root = disc > 0.0 && a > 0.0 ? std::sqrt(disc) : 0.0;
      const double u_in = a > 0.0 ? (-b - root) / a : 0.0;
      const double u_out = a > 0.0 ? (-b + root) / a : 1.0;
      int e = was_open ? it->second : -1;
      if (e < 0) {
        e = static_cast<int>(events_.size());
        events_.push_back({i, j, t0 + dt * std::clamp(u_in, 0.0, 1.0), 0.0, kInf, 0.0, true});
        open_events_[key(i, j)] = e;
      }
      SeparationEvent& ev = events_[e];
      if (d_min < ev.min_distance_m) {
        ev.min_distance_m = d_min;
        ev.min_time_s = t0 + dt * u_min;
      }
      if (r1.norm() >= s) {  // out again within this interval
        ev.end_s = t0 + dt * std::clamp(u_out, 0.0, 1.0);
        ev.open = false;
        open_events_.erase(key(i, j));
      } else {
        ev.end_s = t_s;
      }
    }
  }
}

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
  if (separation_m_ > 0.0) ObserveSeparation(t_s, states);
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
