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

/// The two coordinates of p in a plane of constant coordinate `axis`.
Vec2 InPlane(const Vec3& p, int axis) { return axis == 0 ? Vec2(p.y(), p.z()) : Vec2(p.x(), p.z()); }

/// Points of the plane axis that holds the most points of at least two labels; LaneIndex of them.
double LaneIndexByAxis(const std::vector<Vec2> (&points)[2], const std::vector<int> (&labels)[2]) {
  double best = std::nan("");
  std::size_t most = 0;
  for (int a = 0; a < 2; ++a) {
    const double v = LaneIndex(points[a], labels[a]);
    if (!std::isnan(v) && points[a].size() > most) {
      most = points[a].size();
      best = v;
    }
  }
  return best;
}
}  // namespace

double LaneIndex(std::span<const Vec2> points, std::span<const int> labels) {
  DG_CHECK(points.size() == labels.size(), "LaneIndex: one label per point");
  const std::size_t n = points.size();
  std::unordered_map<int, long long> count;
  for (int l : labels) ++count[l];
  if (count.size() < 2) return std::nan("");
  long long same_pairs = 0;
  for (const auto& [label, c] : count) same_pairs += c * (c - 1);
  if (same_pairs == 0) return std::nan("");  // one point per label: nothing to segregate
  const double f0 = static_cast<double>(same_pairs) / (static_cast<double>(n) * static_cast<double>(n - 1));
  std::size_t same = 0;
  for (std::size_t i = 0; i < n; ++i) {
    double best = kInf;
    std::size_t nearest = i;
    for (std::size_t j = 0; j < n; ++j) {
      if (j == i) continue;
      const double d2 = (points[j] - points[i]).squaredNorm();
      if (d2 < best) {  // ties: the lowest index, so the value does not depend on anything else
        best = d2;
        nearest = j;
      }
    }
    if (labels[nearest] == labels[i]) ++same;
  }
  const double f = static_cast<double>(same) / static_cast<double>(n);
  return f0 < 1.0 ? (f - f0) / (1.0 - f0) : std::nan("");
}

// ---------------------------------------------------------------------------------------------
// MotionAccumulator

MotionAccumulator::MotionAccumulator(std::vector<DroneSetup> drones)
    : setups_(std::move(drones)), min_distance_m_(kInf), min_between_groups_m_(kInf) {
  drones_.resize(setups_.size());
  for (DroneFigures& f : drones_) {
    f.min_distance_m = kInf;
    f.min_obstacle_distance_m = kInf;
  }
}

void MotionAccumulator::Observe(double t_s, std::span<const DroneState> states,
                                const std::vector<DroneState>* prev, InstantFigures* now) {
  const int n = static_cast<int>(states.size());
  double d2_min = kInf, d2_between = kInf;
  double speed_sum = 0.0, speed_min = kInf, speed_desired_sum = 0.0;
  d2_drone_.assign(n, kInf);
  for (int i = 0; i < n; ++i) {
    const Vec3& pi = states[i].p_world;
    for (int j = i + 1; j < n; ++j) {
      const double d2 = (states[j].p_world - pi).squaredNorm();
      d2_drone_[i] = std::min(d2_drone_[i], d2);
      d2_drone_[j] = std::min(d2_drone_[j], d2);
      if (d2 < d2_min) {
        d2_min = d2;
        if (d2 < min_distance_m_ * min_distance_m_) {
          min_distance_m_ = std::sqrt(d2);
          min_distance_time_s_ = t_s;
          min_pair_ = {i, j};
        }
      }
      if (setups_[i].group != setups_[j].group) d2_between = std::min(d2_between, d2);
    }
    DroneFigures& f = drones_[i];
    const double along = states[i].v_world.dot(setups_[i].desired.UnitAt(pi));
    speed_sum_ += along;
    ++speed_count_;
    speed_desired_sum += along;
    const double speed = states[i].v_world.norm();
    speed_sum += speed;
    speed_min = std::min(speed_min, speed);
    f.speed_desired_sum += along;
    ++f.samples;
    if (prev) {
      f.path_length_m += (pi - (*prev)[i].p_world).norm();
      if (t_s > prev_t_s_) {
        peak_accel_mps2_ = std::max(peak_accel_mps2_, (states[i].v_world - (*prev)[i].v_world).norm() / (t_s - prev_t_s_));
      }
    }
  }
  prev_t_s_ = t_s;
  for (int i = 0; i < n; ++i) drones_[i].min_distance_m = std::min(drones_[i].min_distance_m, std::sqrt(d2_drone_[i]));
  min_between_groups_m_ = std::min(min_between_groups_m_, std::sqrt(d2_between));
  const double nan = std::nan("");
  now->min_distance_m = n >= 2 ? std::sqrt(d2_min) : nan;
  now->min_distance_between_groups_m = std::isfinite(d2_between) ? std::sqrt(d2_between) : nan;
  now->mean_speed_mps = n ? speed_sum / n : nan;
  now->min_speed_mps = n ? speed_min : nan;
  now->mean_speed_desired_mps = n ? speed_desired_sum / n : nan;
}

double MotionAccumulator::avg_speed_desired_mps() const {
  return speed_count_ ? speed_sum_ / static_cast<double>(speed_count_) : 0.0;
}

// ---------------------------------------------------------------------------------------------
// Events on the flown path (pairs and obstacles alike)

namespace {
/// Samples of a distance along one control interval, u in [0, 1] of the cubic Hermite curve
/// through both instants' positions and velocities. The plant holds each grid step's
/// acceleration, so with a period of one grid step that curve is the path flown (a parabola); a
/// straight chord was up to 1.1 cm off it for the social force model, which missed losses of
/// separation, and the instants alone missed dips into an obstacle (7% of a narrow bottleneck's).
constexpr int kPathSamples = 16;
struct PathScan {
  static constexpr int kMost = 2 * kPathSamples + 1;
  /// The path's points in order: the samples, and after each sample the smallest value of the
  /// interval it begins where that interval may come below the level (a local minimum found where
  /// the slope changes sign; two dips in one period each have theirs).
  double pu[kMost], pf[kMost];
  int points = 0;
  double u_min = 0.0, f_min = 0.0;
};

/// value(u): a quantity that grows with the distance (the pairs' squared distance, an
/// obstacle's signed distance), its ends f0 and f1 as the states give them, not as the curve
/// rounds them (an open event closes where the next interval's start finds it); slope(u): its
/// derivative, or a positive multiple; dist(f): the distance a value stands for; slack: the
/// most the distance moves within 1/32 of the interval (its speed bound / 32): an interval whose
/// ends' distances both stay that much above `level` never comes below it. False when a value is
/// not finite (a run gone wild: no event this model can time).
template <class Value, class Slope, class Dist>
bool ScanPath(const Value& value, const Slope& slope, const Dist& dist, double f0, double f1, double level,
              double slack, PathScan* p) {
  double f[kPathSamples + 1];
  for (int k = 0; k <= kPathSamples; ++k) {
    f[k] = k == 0 ? f0 : k == kPathSamples ? f1 : value(static_cast<double>(k) / kPathSamples);
    if (!std::isfinite(f[k])) return false;
  }
  p->points = 0;
  p->u_min = 0.0;
  p->f_min = f[0];
  for (int k = 0; k <= kPathSamples; ++k) {
    const double a = static_cast<double>(k) / kPathSamples;
    p->pu[p->points] = a;
    p->pf[p->points++] = f[k];
    if (f[k] < p->f_min) {
      p->u_min = a;
      p->f_min = f[k];
    }
    if (k == kPathSamples || dist(std::min(f[k], f[k + 1])) - slack >= level) continue;
    double lo = a, hi = static_cast<double>(k + 1) / kPathSamples;
    if (!(slope(lo) < 0.0 && slope(hi) > 0.0)) continue;  // (its smallest at an end)
    for (int q = 0; q < 60 && hi - lo > 1e-16; ++q) {
      const double mid = 0.5 * (lo + hi);
      (slope(mid) < 0.0 ? lo : hi) = mid;
    }
    const double u = 0.5 * (lo + hi), fu = value(u);
    p->pu[p->points] = u;
    p->pf[p->points++] = fu;
    if (fu < p->f_min) {
      p->u_min = u;
      p->f_min = fu;
    }
  }
  return true;
}

/// What one interval's path [t0, t0 + dt] does to an event below `level_f` (in value's terms):
/// *open is the event open at its start (-1: none); a new one is make(start) pushed to *events;
/// one that ends within (or, open, is at or above the level all along: it closed at the instant,
/// within rounding) is closed, listed in *closed_now, and *open becomes -1. d_min: the distance
/// of the scan's smallest value. Out and in again within one period is one event.
template <class Event, class Value, class Make>
void PathEvent(const PathScan& p, const Value& value, double level_f, double f1, double d_min, double t0, double dt,
               double t_s, const Make& make, int* open, std::vector<Event>* events, std::vector<int>* closed_now) {
  if (*open < 0 && p.f_min >= level_f) return;
  // Where value = level, between a point at or above it and one below (or the other way round).
  auto root = [&](double above, double below) {
    for (int q = 0; q < 60 && std::fabs(above - below) > 1e-16; ++q) {
      const double mid = 0.5 * (above + below);
      (value(mid) >= level_f ? above : below) = mid;
    }
    return 0.5 * (above + below);
  };
  auto close = [&](Event& ev) {
    ev.open = false;
    closed_now->push_back(*open);
    *open = -1;
  };
  if (p.f_min >= level_f) {
    Event& ev = (*events)[*open];
    ev.end_s = t0;
    close(ev);
    return;
  }
  // (from here on the minimum is below the level)
  if (*open < 0) {
    // The entry: the first point below, after the last one at or above it (the start, at or
    // above, as no event was open).
    int first = 0;
    while (p.pf[first] >= level_f) ++first;
    const double u_in = first == 0 ? 0.0 : root(p.pu[first - 1], p.pu[first]);
    *open = static_cast<int>(events->size());
    events->push_back(make(t0 + dt * u_in));
  }
  Event& ev = (*events)[*open];
  if (d_min < ev.min_distance_m) {
    ev.min_distance_m = d_min;
    ev.min_time_s = t0 + dt * p.u_min;
  }
  if (f1 >= level_f) {
    // Out again within this interval: between the last point below and the next one, at or above.
    int last = p.points - 1;
    while (p.pf[last] >= level_f) --last;
    ev.end_s = t0 + dt * root(p.pu[last + 1], p.pu[last]);
    close(ev);
  } else {
    ev.end_s = t_s;
  }
}

/// The cubic Hermite curve's coefficients, x(u) = x0 + c1 u + c2 u^2 + c3 u^3 on [0, 1], through
/// x0 and x1 with velocities w0 and w1 over dt.
struct Hermite {
  Vec3 c1, c2, c3;
  Hermite(const Vec3& dx, const Vec3& w0, const Vec3& w1, double dt)
      : c1(dt * w0), c2(3.0 * dx - dt * (2.0 * w0 + w1)), c3(dt * (w0 + w1) - 2.0 * dx) {}
  Vec3 At(const Vec3& x0, double u) const { return x0 + u * (c1 + u * (c2 + u * c3)); }
  Vec3 Rate(double u) const { return c1 + u * (2.0 * c2 + 3.0 * u * c3); }
  bool Finite() const { return c1.allFinite() && c2.allFinite() && c3.allFinite(); }
  /// |x'(u)| <= |c1| + 2 |c2| + 3 |c3| on [0, 1].
  double SpeedBound() const { return c1.norm() + 2.0 * c2.norm() + 3.0 * c3.norm(); }
};
}  // namespace

// ---------------------------------------------------------------------------------------------
// ObstacleAccumulator

ObstacleAccumulator::ObstacleAccumulator(Obstacles obstacles, double clearance_m, int drones)
    : obstacles_(std::move(obstacles)), clearance_m_(clearance_m), min_obstacle_m_(kInf),
      drone_min_(drones, kInf) {}

void ObstacleAccumulator::Observe(double t_s, std::span<const DroneState> states, const std::vector<DroneState>* prev,
                                  double prev_t_s, InstantFigures* now) {
  closed_now_.clear();
  const int n = static_cast<int>(states.size());
  double obstacle_min = kInf;
  if (!obstacles_.empty()) {
    for (int i = 0; i < n; ++i) {
      const double o = obstacles_.MinSignedDistance(states[i].p_world);
      obstacle_min = std::min(obstacle_min, o);
      drone_min_[i] = std::min(drone_min_[i], o);
    }
  }
  min_obstacle_m_ = std::min(min_obstacle_m_, obstacle_min);
  now->min_obstacle_distance_m = std::isfinite(obstacle_min) ? obstacle_min : std::nan("");
  const int m = obstacles_.count();
  if (m == 0) return;
  const double clear = clearance_m_;
  if (open_.empty()) open_.assign(static_cast<std::size_t>(n) * m, -1);
  if (!prev) {  // the first instant: drones already too close open events at t
    for (int i = 0; i < n; ++i) {
      for (int k = 0; k < m; ++k) {
        const double d = obstacles_.SignedDistanceTo(k, states[i].p_world);
        if (d < clear) {
          open_[static_cast<std::size_t>(i) * m + k] = static_cast<int>(events_.size());
          events_.push_back({i, k, t_s, t_s, d, t_s, true});
        }
      }
    }
    return;
  }
  const double t0 = prev_t_s, dt = t_s - prev_t_s;
  for (int i = 0; i < n; ++i) {
    const Vec3& p0 = (*prev)[i].p_world;
    const Vec3& p1 = states[i].p_world;
    const Vec3 dp = p1 - p0;
    const Hermite path(dp, (*prev)[i].v_world, states[i].v_world, dt);
    if (!p0.allFinite() || !path.Finite()) continue;  // (a run gone wild: no event this model can time)
    const double reach = HermiteReach(dp, (*prev)[i].v_world, states[i].v_world, dt);
    const double speed = path.SpeedBound();
    if (!std::isfinite(reach) || !std::isfinite(speed)) continue;
    for (int k = 0; k < m; ++k) {
      int* open = &open_[static_cast<std::size_t>(i) * m + k];
      const double d0 = obstacles_.SignedDistanceTo(k, p0);
      // A signed distance moves no more than the drone does: most drones stop here (one with an
      // open event is below the clearance at the interval's start, so never).
      if (d0 - reach >= clear) continue;
      auto d = [&](double u) { return obstacles_.SignedDistanceTo(k, path.At(p0, u)); };
      // (the signed distance's rate along the path: its gradient, the ground's z or a cylinder's
      // outward horizontal normal, dotted with the path's)
      auto slope = [&](double u) {
        Vec3 grad;
        (void)obstacles_.SignedDistanceTo(k, path.At(p0, u), &grad);
        return grad.dot(path.Rate(u));
      };
      auto dist = [](double f) { return f; };
      const double d1 = obstacles_.SignedDistanceTo(k, p1);
      PathScan scan;
      if (!ScanPath(d, slope, dist, d0, d1, clear, speed / (2.0 * kPathSamples), &scan)) continue;
      PathEvent(scan, d, clear, d1, scan.f_min, t0, dt, t_s,
                [&](double start) { return ObstacleEvent{i, k, start, 0.0, kInf, 0.0, true}; }, open, &events_,
                &closed_now_);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// SeparationAccumulator

double HermiteReach(const Vec3& dp, const Vec3& v0, const Vec3& v1, double dt) {
  // p(u) - p(0) = h01(u) dp + h10(u) dt v0 + h11(u) dt v1 with 0 <= h01 <= 1 and |h10|, |h11| <= 4/27
  // on [0, 1] (the cubic Hermite basis); a little more for the rounding of the callers' tests.
  return (dp.norm() + (4.0 / 27.0) * dt * (v0.norm() + v1.norm())) * (1.0 + 1e-9);
}

bool NearPairs(std::span<const DroneState> now, std::span<const DroneState> prev, double dt, double reach,
               std::vector<std::pair<long long, int>>* cells, std::vector<std::pair<int, int>>* out) {
  out->clear();
  const int n = static_cast<int>(now.size());
  double most_moved = 0.0;
  for (int i = 0; i < n; ++i) {
    if (!prev[i].p_world.allFinite() || !now[i].p_world.allFinite() || !prev[i].v_world.allFinite() ||
        !now[i].v_world.allFinite()) {
      return false;
    }
    most_moved = std::max(most_moved, HermiteReach(now[i].p_world - prev[i].p_world, prev[i].v_world, now[i].v_world, dt));
  }
  // A pair in cells two or more apart is farther than a cell at the start; the distance can fall
  // by at most the two moves together (each drone's path between the instants stays within its
  // HermiteReach of its start), so by less than 2 most_moved. The cell is larger than that by
  // far more than the rounding of the caller's test.
  const double cell = (reach + 2.0 * most_moved) * (1.0 + 1e-6) + 1e-9;
  if (!std::isfinite(cell)) return false;
  constexpr double kMaxIndex = 1 << 19;  // 21 bits per axis with a neighbour either side
  constexpr std::size_t kMaxPairsPerDrone = 64;
  auto index = [&](double x) { return std::floor(x / cell); };
  auto key = [](long long x, long long y, long long z) {
    auto b = [](long long v) { return (v + (1LL << 20)) & ((1LL << 21) - 1); };
    return (b(x) << 42) | (b(y) << 21) | b(z);
  };
  cells->clear();
  for (int i = 0; i < n; ++i) {
    const Vec3& p = prev[i].p_world;
    const double x = index(p.x()), y = index(p.y()), z = index(p.z());
    if (std::abs(x) > kMaxIndex || std::abs(y) > kMaxIndex || std::abs(z) > kMaxIndex) return false;
    cells->push_back({key(static_cast<long long>(x), static_cast<long long>(y), static_cast<long long>(z)), i});
  }
  std::sort(cells->begin(), cells->end());
  for (int i = 0; i < n; ++i) {
    const Vec3& p = prev[i].p_world;
    const long long x = static_cast<long long>(index(p.x())), y = static_cast<long long>(index(p.y())),
                    z = static_cast<long long>(index(p.z()));
    const std::size_t first = out->size();
    for (long long dx = -1; dx <= 1; ++dx)
      for (long long dy = -1; dy <= 1; ++dy)
        for (long long dz = -1; dz <= 1; ++dz) {
          const long long k = key(x + dx, y + dy, z + dz);
          auto it = std::lower_bound(cells->begin(), cells->end(), std::make_pair(k, -1));
          for (; it != cells->end() && it->first == k; ++it) {
            if (it->second > i) out->push_back({i, it->second});
          }
        }
    // Cells that hold most of the swarm (a drone that moved far makes them large): the caller's
    // loop over every pair is cheaper than the list.
    if (out->size() > kMaxPairsPerDrone * static_cast<std::size_t>(n)) {
      out->clear();
      return false;
    }
    std::sort(out->begin() + static_cast<std::ptrdiff_t>(first), out->end());
  }
  return true;
}

void SeparationAccumulator::Observe(double t_s, std::span<const DroneState> states,
                                    const std::vector<DroneState>* prev, double prev_t_s) {
  closed_now_.clear();
  if (!(s_ > 0.0)) return;
  const int n = static_cast<int>(states.size());
  const double s = s_;
  auto key = [n](int i, int j) { return static_cast<long long>(i) * n + j; };
  if (!prev) {  // the first instant: pairs already too close open events at t
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j) {
        const double d = (states[j].p_world - states[i].p_world).norm();
        if (d < s) {
          open_[key(i, j)] = static_cast<int>(events_.size());
          events_.push_back({i, j, t_s, t_s, d, t_s, true});
        }
      }
    }
    return;
  }
  const double t0 = prev_t_s, dt = t_s - prev_t_s;
  auto consider = [&](int i, int j) {
    const Vec3 r0 = (*prev)[j].p_world - (*prev)[i].p_world;
    const Vec3 r1 = states[j].p_world - states[i].p_world;
    const Vec3 w0 = (*prev)[j].v_world - (*prev)[i].v_world;
    const Vec3 w1 = states[j].v_world - states[i].v_world;
    const Vec3 dr = r1 - r0;
    // |r0| less the most the relative position can move bounds the distance over the interval
    // from below (HermiteReach): most pairs stop here, before the lookup (an open pair is closer
    // than s at the interval's start, so never).
    if (r0.norm() - HermiteReach(dr, w0, w1, dt) >= s) return;
    const auto it = open_.find(key(i, j));
    const bool was_open = it != open_.end();
    // The relative position between the instants on the flown path (PathScan).
    const Hermite r(dr, w0, w1, dt);
    // A relative motion or distance whose square overflows (beyond ~1e154 m: a run gone wild,
    // e.g. an unbounded acceleration) is no loss of separation this model can time: its roots
    // would be NaN, and NaN times were written to events.csv.
    if (!r0.allFinite() || !r.Finite()) return;
    auto d2 = [&](double u) { return r.At(r0, u).squaredNorm(); };
    auto slope = [&](double u) { return r.At(r0, u).dot(r.Rate(u)); };  // (d2)'/2
    auto dist = [](double f) { return std::sqrt(std::max(0.0, f)); };
    const double speed = r.SpeedBound();
    if (!std::isfinite(speed)) return;
    PathScan scan;
    if (!ScanPath(d2, slope, dist, r0.squaredNorm(), r1.squaredNorm(), s, speed / (2.0 * kPathSamples), &scan)) return;
    int e = was_open ? it->second : -1;
    PathEvent(scan, d2, s * s, r1.squaredNorm(), dist(scan.f_min), t0, dt, t_s,
              [&](double start) { return SeparationEvent{i, j, start, 0.0, kInf, 0.0, true}; }, &e, &events_,
              &closed_now_);
    if (was_open && e < 0) open_.erase(it);
    if (!was_open && e >= 0) open_[key(i, j)] = e;
  };
  // The pairs in the order of every pair (events are numbered in it); where the grid cannot
  // be used (a position not finite, a drone far out) every pair.
  if (NearPairs(states, *prev, dt, s, &cells_, &pairs_)) {
    for (const auto& [i, j] : pairs_) consider(i, j);
    return;
  }
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) consider(i, j);
  }
}

// ---------------------------------------------------------------------------------------------
// CrossingAccumulator

CrossingAccumulator::CrossingAccumulator(std::vector<DroneSetup> drones)
    : setups_(std::move(drones)), crossing_of_(setups_.size(), -1) {}

void CrossingAccumulator::Observe(double t_s, std::span<const DroneState> states,
                                  const std::vector<DroneState>* prev, double prev_t_s) {
  new_from_ = crossings_.size();
  if (!prev) return;
  for (std::size_t i = 0; i < states.size(); ++i) {
    if (crossing_of_[i] >= 0) continue;  // the first crossing counts
    const DroneSetup& d = setups_[i];
    const double c0 = PlaneCoordinate(d, (*prev)[i].p_world);
    const double c1 = PlaneCoordinate(d, states[i].p_world);
    if (c0 < 0.0 && c1 >= 0.0) {
      const double f = -c0 / (c1 - c0);
      Crossing c;
      c.drone = static_cast<int>(i);
      c.group = d.group;
      c.plane_axis = d.plane_axis;
      c.time_s = prev_t_s + f * (t_s - prev_t_s);
      c.p_world = (*prev)[i].p_world + f * (states[i].p_world - (*prev)[i].p_world);
      c.p_world[d.plane_axis] = 0.0;
      const Vec3 v = (*prev)[i].v_world + f * (states[i].v_world - (*prev)[i].v_world);
      c.speed_desired_mps = v.dot(d.desired.UnitAt(c.p_world));
      crossing_of_[i] = static_cast<int>(crossings_.size());
      crossings_.push_back(c);
    }
  }
}

std::span<const Crossing> CrossingAccumulator::new_crossings() const {
  return std::span<const Crossing>(crossings_).subspan(new_from_);
}

double CrossingAccumulator::time_s(int drone) const {
  const int c = crossing_of_.at(drone);
  return c >= 0 ? crossings_[c].time_s : std::nan("");
}

// ---------------------------------------------------------------------------------------------
// FlowAccumulator

FlowAccumulator::FlowAccumulator(std::vector<DroneSetup> drones, const MetricsOptions& options,
                                 int groups)
    : setups_(std::move(drones)),
      window_s_(options.flow_window_s),
      region_m_(options.flow_region_m),
      cells_(options.flow_cells),
      groups_(groups) {}

void FlowAccumulator::Observe(double prev_t_s, double t_s, const std::vector<DroneState>& prev,
                              std::span<const Crossing> new_crossings) {
  // The state at prev_t_s stands for the interval [prev_t_s, t_s), split at window boundaries.
  const double w = window_s_;
  const double len = region_m_;
  const int cells = cells_;
  const int plane_cell = cells / 2;  // begins at the plane (even) or holds it (odd)
  const double first_start = -0.5 * cells * len;
  auto window_of = [w](double t) { return static_cast<std::size_t>(std::floor(t / w + 1e-9)); };
  auto slot = [&](std::size_t k) -> std::vector<FlowWindow>& {
    while (acc_.size() <= k) {
      const double start = static_cast<double>(acc_.size()) * w;
      std::vector<FlowWindow> g;
      for (int q = 0; q < groups_; ++q) {
        for (int c = 0; c < cells; ++c) {
          g.push_back({start, start + w, q, c, first_start + c * len, len, 0.0, 0.0, c == plane_cell ? 0 : -1, false});
        }
      }
      acc_.push_back(std::move(g));
    }
    return acc_[k];
  };
  for (double a = prev_t_s; a < t_s;) {
    const std::size_t k = window_of(a);
    // An instant within rounding of the window's end is that end (150 x 0.1 s is
    // 15.000000000000002 and 57 x 0.3 s 17.099999999999998: a boundary 2e-15 s before the
    // instant put that much of the state before it into the next window, an empty one).
    double b = (static_cast<double>(k) + 1.0) * w;
    if (b >= t_s - 1e-9 * w) b = t_s;
    const double dt = b - a;
    std::vector<FlowWindow>& g = slot(k);
    for (std::size_t i = 0; i < prev.size(); ++i) {
      const DroneSetup& d = setups_[i];
      const Vec3& p = prev[i].p_world;
      const double c = std::floor((PlaneCoordinate(d, p) - first_start) / len);
      if (!(c >= 0.0 && c < cells)) continue;
      FlowWindow& f = g[d.group * cells + static_cast<int>(c)];
      f.time_in_region_s += dt;
      f.distance_in_region_m += prev[i].v_world.dot(d.desired.UnitAt(p)) * dt;
    }
    if (b <= a) break;
    a = b;
  }
  for (const Crossing& c : new_crossings) ++slot(window_of(c.time_s))[c.group * cells + plane_cell].crossings;
  new_from_ = windows_.size();
  while (closed_ < acc_.size() && acc_[closed_][0].end_s <= t_s + 1e-9) {
    for (const FlowWindow& f : acc_[closed_]) windows_.push_back(f);
    ++closed_;
  }
}

std::span<const FlowWindow> FlowAccumulator::new_windows() const {
  return std::span<const FlowWindow>(windows_).subspan(new_from_);
}

std::vector<FlowWindow> FlowAccumulator::open_windows(double last_t_s) const {
  std::vector<FlowWindow> open;
  for (std::size_t k = closed_; k < acc_.size(); ++k) {
    for (FlowWindow f : acc_[k]) {
      if (f.start_s >= last_t_s - 1e-9) continue;
      f.end_s = last_t_s;
      f.partial = true;
      open.push_back(f);
    }
  }
  return open;
}

// ---------------------------------------------------------------------------------------------
// LaneAccumulator, SolverAccumulator

void LaneAccumulator::Observe(double t_s, const std::vector<Crossing>& crossings,
                              InstantFigures* now) const {
  // Lanes are a pattern in time: the same group keeps passing through the same part of the plane.
  // At one instant, drones beside each other in a lane pattern are mostly of the other group.
  std::vector<Vec2> points[2];
  std::vector<int> labels[2];
  int count = 0;
  for (const Crossing& c : crossings) {
    if (c.time_s <= t_s - window_s_) continue;
    ++count;
    points[c.plane_axis].push_back(InPlane(c.p_world, c.plane_axis));
    labels[c.plane_axis].push_back(c.group);
  }
  now->lane_crossings = count;
  now->lane_index = LaneIndexByAxis(points, labels);
}

void SolverAccumulator::Observe(const SolveSummary& s) {
  ++solves_;
  clipped_ += s.clipped_drones;
  seconds_ += s.seconds;
  iterations_ += s.iterations;
  if (s.termination == Termination::kDiverged) {
    ++diverged_;
  } else {
    if (s.termination == Termination::kMaxIterations) ++unconverged_;
    max_residual_ = residual_solves_++ ? std::max(max_residual_, s.residual) : s.residual;
  }
  if (!std::isnan(s.nash_gap)) {
    ++gap_steps_;
    max_gap_ = std::max(max_gap_, s.nash_gap);
    gap_sum_ += s.nash_gap;
  }
  if (s.gap_unconverged_drones > 0) ++gap_unconverged_;
  if (s.resumes > 0) ++resumed_;
  if (s.fallback) ++fallback_;
}

// ---------------------------------------------------------------------------------------------
// RunMetrics

namespace {
int GroupCount(const Scenario& scenario) {
  int groups = 0;
  for (const DroneSetup& d : scenario.drones) groups = std::max(groups, d.group + 1);
  return groups;
}
}  // namespace

RunMetrics::RunMetrics(const Scenario& scenario, const MetricsOptions& options)
    : options_(options),
      n_(static_cast<int>(scenario.drones.size())),
      groups_(GroupCount(scenario)),
      motion_(scenario.drones),
      obstacles_(scenario.obstacles, options.obstacle_clearance_m, n_),
      separation_(options.separation_m),
      crossings_(scenario.drones),
      flow_(scenario.drones, options, groups_),
      lanes_(options.lane_window_s) {
  DG_CHECK(options.flow_window_s > 0.0 && options.flow_region_m > 0.0 && options.lane_window_s > 0.0 &&
               options.flow_cells >= 1,
           "metrics: flow window, flow region and lane window must be > 0, flow cells >= 1");
  for (const DroneSetup& d : scenario.drones) {
    group_of_.push_back(d.group);
    const double c0 = PlaneCoordinate(d, d.initial.p_world);
    const double along = options.v0_mps * std::abs(d.desired.UnitAt(d.initial.p_world)[d.plane_axis]);
    straight_time_s_.push_back(c0 < 0.0 && along > 0.0 ? -c0 / along : std::nan(""));
  }
  free_flight_time_s_ = straight_time_s_;
}

void RunMetrics::Observe(double t_s, std::span<const DroneState> states) {
  DG_CHECK(static_cast<int>(states.size()) == n_, "state count mismatch");
  ++samples_;
  instant_ = InstantFigures{};
  instant_.t_s = t_s;
  const std::vector<DroneState>* prev = has_prev_ ? &prev_ : nullptr;
  motion_.Observe(t_s, states, prev, &instant_);
  separation_.Observe(t_s, states, prev, prev_t_);
  obstacles_.Observe(t_s, states, prev, prev_t_, &instant_);
  instant_.separation_open = separation_.open();
  crossings_.Observe(t_s, states, prev, prev_t_);
  if (prev) flow_.Observe(prev_t_, t_s, prev_, crossings_.new_crossings());
  lanes_.Observe(t_s, crossings_.crossings(), &instant_);
  prev_.assign(states.begin(), states.end());
  prev_t_ = t_s;
  has_prev_ = true;
}

std::vector<DroneFigures> RunMetrics::drones() const {
  std::vector<DroneFigures> out = motion_.drones();
  for (int i = 0; i < n_; ++i) {
    out[i].min_obstacle_distance_m = obstacles_.drone_min_m()[i];
    out[i].straight_time_s = straight_time_s_[i];
    out[i].free_flight_time_s = free_flight_time_s_[i];
  }
  return out;
}

void RunMetrics::SetFreeFlightTimes(std::span<const double> times) {
  DG_CHECK(static_cast<int>(times.size()) == n_, "one free-flight time per drone");
  free_flight_time_s_.assign(times.begin(), times.end());
}

double RunMetrics::delay_s(int drone) const {
  return travel_time_s(drone) - free_flight_time_s_.at(drone);
}

double RunMetrics::max_delay_s() const {
  double max = std::nan("");
  for (int i = 0; i < n_; ++i) {
    const double d = delay_s(i);
    if (!std::isnan(d) && !(d <= max)) max = d;
  }
  return max;
}

double RunMetrics::mean_delay_s() const {
  double sum = 0.0;
  int count = 0;
  for (int i = 0; i < n_; ++i) {
    const double d = delay_s(i);
    if (std::isnan(d)) continue;
    sum += d;
    ++count;
  }
  return count ? sum / count : std::nan("");
}

std::vector<double> RunMetrics::throughput_per_group() const {
  std::vector<double> first(groups_, kInf), last(groups_, -kInf);
  std::vector<int> count(groups_, 0);
  for (const Crossing& c : crossings()) {
    first[c.group] = std::min(first[c.group], c.time_s);
    last[c.group] = std::max(last[c.group], c.time_s);
    ++count[c.group];
  }
  std::vector<double> out(groups_, std::nan(""));
  for (int g = 0; g < groups_; ++g) {
    if (count[g] >= 2 && last[g] > first[g]) out[g] = (count[g] - 1) / (last[g] - first[g]);
  }
  return out;
}

double RunMetrics::lane_index_at_crossings() const {
  std::vector<Vec2> points[2];
  std::vector<int> labels[2];
  for (const Crossing& c : crossings()) {
    points[c.plane_axis].push_back(InPlane(c.p_world, c.plane_axis));
    labels[c.plane_axis].push_back(c.group);
  }
  return LaneIndexByAxis(points, labels);
}

double RunMetrics::mean_passage_speed_mps() const {
  if (crossings().empty()) return std::nan("");  // nobody crossed: not applicable, not 0 m/s
  double s = 0.0;
  for (const Crossing& c : crossings()) s += c.speed_desired_mps;
  return s / static_cast<double>(crossings().size());
}

}  // namespace dronegame
