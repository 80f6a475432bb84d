#pragma once
// Figures of merit over a run, computed from the states at the control instants (docs/method.md
// section 5). The same accumulators serve the in-process run and the monitor process.

#include <cmath>
#include <span>
#include <unordered_map>
#include <utility>
#include <vector>

#include "dronegame/core/scenario.h"
#include "dronegame/core/solver.h"
#include "dronegame/core/types.h"

namespace dronegame {

struct Crossing {
  int drone = 0;
  int group = 0;
  int plane_axis = 0;
  double time_s = 0.0;
  Vec3 p_world = Vec3::Zero();
  double speed_desired_mps = 0.0;  ///< velocity along the desired direction at the crossing
};

/// A loss of separation: a pair closer than the threshold, from start to end. Between control
/// instants the relative motion is the cubic Hermite curve through both instants' positions and
/// velocities (the path flown when a period is one grid step: the plant holds each step's
/// acceleration), so start, end and the smallest distance are interpolated, not sampled.
struct SeparationEvent {
  int drone_a = 0, drone_b = 0;
  double start_s = 0.0, end_s = 0.0;
  double min_distance_m = 0.0;  ///< severity: the smallest distance reached
  double min_time_s = 0.0;
  bool open = false;            ///< still below the threshold at the last instant observed
};

/// What the accumulator measures beyond the fixed figures (YAML section monitor, docs/outputs.md).
struct MetricsOptions {
  /// Loss-of-separation threshold [m]; 0: no events.
  double separation_m = 0.0;
  /// Length of the flow windows [s] (density, flow, space-mean speed, throughput), > 0.
  double flow_window_s = 5.0;
  /// Length along the direction of travel of the measurement region centred on each group's
  /// reference plane [m], > 0 (Edie's definitions over region x window).
  double flow_region_m = 2.0;
  /// Number of such regions (cells), one after the other along the direction of travel, the
  /// plane at the middle (between two cells for an even number), >= 1: upstream cells see a queue.
  int flow_cells = 1;
  /// Obstacle events below this signed distance to a surface [m], >= 0 (0: penetrations).
  double obstacle_clearance_m = 0.0;
  /// The lane index over time is taken over the crossings of the last lane_window_s [s], > 0.
  double lane_window_s = 5.0;
  /// Desired speed v0 [m/s]: free flight to the reference plane takes distance / v0.
  double v0_mps = 1.0;
};

/// The figures of one control instant (timeseries.csv). Non-applicable values are NaN.
struct InstantFigures {
  double t_s = 0.0;
  double min_distance_m = 0.0;
  double min_distance_between_groups_m = 0.0;  ///< NaN with one group
  double min_obstacle_distance_m = 0.0;        ///< NaN without obstacles
  double mean_speed_mps = 0.0;
  double min_speed_mps = 0.0;
  double mean_speed_desired_mps = 0.0;  ///< velocity along the desired direction, averaged
  int lane_crossings = 0;               ///< plane crossings in (t - lane_window_s, t]
  double lane_index = 0.0;              ///< LaneIndex of those crossings; NaN if not applicable
  int separation_open = 0;              ///< pairs below the separation threshold now
};

/// Per drone over the run (drones.csv).
struct DroneFigures {
  double path_length_m = 0.0;
  double speed_desired_sum = 0.0;  ///< sum over instants (mean = sum / samples)
  int samples = 0;
  double min_distance_m = 0.0;           ///< to any other drone
  double min_obstacle_distance_m = 0.0;  ///< +inf without obstacles
  /// Straight at v0 to the reference plane from t = 0: distance along the plane's axis /
  /// (v0 |e_axis|); NaN when the drone starts on or past it or does not move towards it.
  double straight_time_s = 0.0;
  /// The reference of the delay: LoneFlightTimes() when given (SetFreeFlightTimes), else
  /// straight_time_s.
  double free_flight_time_s = 0.0;
};

/// Edie's generalised definitions over one group's measurement region (cell) and one time window:
/// density = drone-seconds in the region / (length x window), flow = drone-metres travelled
/// (along the desired direction) in it / (length x window), space-mean speed = flow / density.
struct FlowWindow {
  double start_s = 0.0, end_s = 0.0;
  int group = 0;
  int cell = 0;               ///< 0 the most upstream
  double cell_start_m = 0.0;  ///< where the cell begins, along the travel direction from the plane
  double region_m = 0.0;      ///< the cell's length
  double time_in_region_s = 0.0;      ///< drone-seconds
  double distance_in_region_m = 0.0;  ///< drone-metres along the desired direction
  /// Reference-plane crossings in the window, counted in the cell that begins at or holds the
  /// plane; -1 in the others (not applicable).
  int crossings = 0;
  bool partial = false;               ///< the run ended inside it
  double density_per_m() const { return time_in_region_s / (region_m * (end_s - start_s)); }
  double flow_per_s() const { return distance_in_region_m / (region_m * (end_s - start_s)); }
  double space_mean_speed_mps() const {
    return time_in_region_s > 0.0 ? distance_in_region_m / time_in_region_s : std::nan("");
  }
  double throughput_per_s() const { return crossings >= 0 ? crossings / (end_s - start_s) : std::nan(""); }
};

/// Segregation of labelled points in a plane: the share of points whose nearest neighbour has the
/// same label, rescaled so that random labels give 0 and perfect lanes 1:
///   (f - f0) / (1 - f0),  f0 = sum_g n_g (n_g - 1) / (n (n - 1)).
/// NaN with fewer than two labels, or with one point per label.
double LaneIndex(std::span<const Vec2> points, std::span<const int> labels);

/// A drone closer to an obstacle's surface than the clearance (inside it when the clearance is
/// 0): the collision the soft obstacle cost does not rule out. The signed distance is followed on
/// the flown path between two instants (as the pairs' distance: a dip into an obstacle between
/// instants is seen), start, end and the deepest point where they are on it.
struct ObstacleEvent {
  int drone = 0;
  int obstacle = 0;  ///< Obstacles::Name(obstacle)
  double start_s = 0.0, end_s = 0.0;
  double min_distance_m = 0.0;  ///< the smallest signed distance reached (negative: depth inside)
  double min_time_s = 0.0;
  bool open = false;
};

/// Of loss-of-separation or obstacle events: their summed duration, and the one with the
/// smallest distance (nullptr if none; the first of equals).
template <class Event>
double TotalDuration(const std::vector<Event>& events) {
  double total = 0.0;
  for (const Event& e : events) total += e.end_s - e.start_s;
  return total;
}
template <class Event>
const Event* Worst(const std::vector<Event>& events) {
  const Event* worst = nullptr;
  for (const Event& e : events) {
    if (!worst || e.min_distance_m < worst->min_distance_m) worst = &e;
  }
  return worst;
}

// The accumulators of a run's figures, each holding by value what it needs. RunMetrics feeds
// them in order at every instant (an accumulator may read what an earlier one recorded).

/// Distances between drones, speeds and path lengths (and the per-drone parts of drones.csv).
class MotionAccumulator {
 public:
  explicit MotionAccumulator(std::vector<DroneSetup> drones);
  /// prev: the states of the instant before (null at the first).
  void Observe(double t_s, std::span<const DroneState> states, const std::vector<DroneState>* prev,
               InstantFigures* now);
  double min_distance_m() const { return min_distance_m_; }
  double min_distance_between_groups_m() const { return min_between_groups_m_; }
  double min_distance_time_s() const { return min_distance_time_s_; }
  std::pair<int, int> min_distance_pair() const { return min_pair_; }
  double avg_speed_desired_mps() const;
  /// The largest mean acceleration over a control period, |v(t) - v(t')| / (t - t'), of any drone.
  double peak_accel_mps2() const { return peak_accel_mps2_; }
  /// path_length_m, speed_desired_sum, samples and min_distance_m of each drone.
  const std::vector<DroneFigures>& drones() const { return drones_; }

 private:
  std::vector<DroneSetup> setups_;
  std::vector<DroneFigures> drones_;
  std::vector<double> d2_drone_;
  double min_distance_m_, min_between_groups_m_, min_distance_time_s_ = 0.0;
  std::pair<int, int> min_pair_{-1, -1};
  double speed_sum_ = 0.0;
  long speed_count_ = 0;
  double prev_t_s_ = 0.0;
  double peak_accel_mps2_ = 0.0;
};

/// Distances to the obstacles' surfaces and the obstacle events.
class ObstacleAccumulator {
 public:
  ObstacleAccumulator(Obstacles obstacles, double clearance_m, int drones);
  void Observe(double t_s, std::span<const DroneState> states, const std::vector<DroneState>* prev,
               double prev_t_s, InstantFigures* now);
  double min_obstacle_distance_m() const { return min_obstacle_m_; }
  /// Each drone's smallest signed distance (+inf without obstacles).
  const std::vector<double>& drone_min_m() const { return drone_min_; }
  const std::vector<ObstacleEvent>& events() const { return events_; }
  std::span<const int> closed_now() const { return closed_now_; }
  const Obstacles& obstacles() const { return obstacles_; }

 private:
  Obstacles obstacles_;
  double clearance_m_;
  double min_obstacle_m_;
  std::vector<double> drone_min_;
  std::vector<ObstacleEvent> events_;
  std::vector<int> open_;   // [drone x obstacle] index of the open event, or -1
  std::vector<int> closed_now_;
};

/// Losses of separation between pairs of drones.
class SeparationAccumulator {
 public:
  explicit SeparationAccumulator(double separation_m) : s_(separation_m) {}
  void Observe(double t_s, std::span<const DroneState> states, const std::vector<DroneState>* prev,
               double prev_t_s);
  const std::vector<SeparationEvent>& events() const { return events_; }
  std::span<const int> closed_now() const { return closed_now_; }
  int open() const { return static_cast<int>(open_.size()); }

 private:
  double s_;
  std::vector<SeparationEvent> events_;
  std::unordered_map<long long, int> open_;  // pair key -> index in events_
  std::vector<int> closed_now_;
  std::vector<std::pair<long long, int>> cells_;  // NearPairs' grid
  std::vector<std::pair<int, int>> pairs_;        // the pairs of an interval to test
};

/// The most a point moving on the cubic Hermite curve from (p, v0) to (p + dp, v1) over dt
/// can be from its start (the separation events' path between control instants), and more.
double HermiteReach(const Vec3& dp, const Vec3& v0, const Vec3& v1, double dt);

/// The pairs (i < j, in that order) of drones that may come within `reach` of each other on the
/// paths from `prev` to `now` states over dt (cubic Hermite curves: HermiteReach): every pair
/// whose start distance is below reach plus twice the largest such reach, and some more, by a
/// uniform grid of the start positions
/// (`cells` is its storage). False when a position is not finite or too far out for the grid, or
/// when the pairs would be more than 64 per drone (cells made large by a long move): the caller
/// must test every pair then.
bool NearPairs(std::span<const DroneState> now, std::span<const DroneState> prev, double dt, double reach,
               std::vector<std::pair<long long, int>>* cells, std::vector<std::pair<int, int>>* out);

/// Each drone's first crossing of its reference plane.
class CrossingAccumulator {
 public:
  explicit CrossingAccumulator(std::vector<DroneSetup> drones);
  void Observe(double t_s, std::span<const DroneState> states, const std::vector<DroneState>* prev,
               double prev_t_s);
  const std::vector<Crossing>& crossings() const { return crossings_; }
  std::span<const Crossing> new_crossings() const;
  /// The drone's crossing time, NaN before it crossed.
  double time_s(int drone) const;

 private:
  std::vector<DroneSetup> setups_;
  std::vector<Crossing> crossings_;
  std::vector<int> crossing_of_;  // index into crossings_, -1 before the drone's first crossing
  std::size_t new_from_ = 0;
};

/// Edie's flow windows of each group's measurement cells.
class FlowAccumulator {
 public:
  FlowAccumulator(std::vector<DroneSetup> drones, const MetricsOptions& options, int groups);
  /// The interval [prev_t_s, t_s), in which the drones are taken at `prev`, and the crossings in it.
  void Observe(double prev_t_s, double t_s, const std::vector<DroneState>& prev,
               std::span<const Crossing> new_crossings);
  std::span<const FlowWindow> new_windows() const;
  const std::vector<FlowWindow>& windows() const { return windows_; }
  std::vector<FlowWindow> open_windows(double last_t_s) const;

 private:
  std::vector<DroneSetup> setups_;
  double window_s_, region_m_;
  int cells_, groups_;
  std::vector<FlowWindow> windows_;
  std::vector<std::vector<FlowWindow>> acc_;  // [window][group x cells + cell], closed ones too
  std::size_t closed_ = 0;
  std::size_t new_from_ = 0;
};

/// The lane index over the crossings of a sliding window.
class LaneAccumulator {
 public:
  explicit LaneAccumulator(double window_s) : window_s_(window_s) {}
  void Observe(double t_s, const std::vector<Crossing>& crossings, InstantFigures* now) const;

 private:
  double window_s_;
};

/// The joint solves' outcomes and Nash gaps.
class SolverAccumulator {
 public:
  void Observe(const SolveSummary& s);
  int solves() const { return solves_; }
  double mean_iterations() const { return solves_ ? double(iterations_) / solves_ : 0.0; }
  /// Over the solves that did not diverge; NaN (null) when every solve diverged or none ran.
  double max_residual() const { return residual_solves_ ? max_residual_ : std::nan(""); }
  double max_nash_gap() const { return gap_steps_ ? max_gap_ : std::nan(""); }
  double mean_nash_gap() const { return gap_steps_ ? gap_sum_ / gap_steps_ : std::nan(""); }
  int gap_unconverged_steps() const { return gap_unconverged_; }
  int resumed_steps() const { return resumed_; }
  /// Steps in which a drone flew a fallback plan instead of a new one (a solve that diverged, a
  /// plan not finite: solver.csv's fallback).
  int fallback_steps() const { return fallback_; }
  int unconverged_steps() const { return unconverged_; }
  int diverged_steps() const { return diverged_; }
  long clipped_drone_steps() const { return clipped_; }
  /// Wall time of the joint solves (negotiations) [s], reported only.
  double seconds() const { return seconds_; }

 private:
  long clipped_ = 0;
  int fallback_ = 0;
  double seconds_ = 0.0;
  int solves_ = 0;
  long iterations_ = 0;
  double max_residual_ = 0.0;
  int residual_solves_ = 0;  // solves that did not diverge
  int unconverged_ = 0, diverged_ = 0;
  int gap_steps_ = 0, gap_unconverged_ = 0, resumed_ = 0;
  double max_gap_ = 0.0, gap_sum_ = 0.0;
};

/// Every figure of a run: the accumulators above, fed in order, and what combines them (delays,
/// per-drone figures). Holds everything by value.
class RunMetrics {
 public:
  explicit RunMetrics(const Scenario& scenario, const MetricsOptions& options = {});

  /// The states of all drones at control instant t (called in time order).
  void Observe(double t_s, std::span<const DroneState> states);
  /// The joint solve of one control instant.
  void ObserveSolve(const SolveSummary& s) { solver_.Observe(s); }

  double min_distance_m() const { return motion_.min_distance_m(); }
  /// Smallest distance between two drones of different groups: the encounter's separation, which
  /// the dense start (drawn at scenario.min_separation_m within a group) does not mask.
  double min_distance_between_groups_m() const { return motion_.min_distance_between_groups_m(); }
  double min_distance_time_s() const { return motion_.min_distance_time_s(); }
  std::pair<int, int> min_distance_pair() const { return motion_.min_distance_pair(); }
  double min_obstacle_distance_m() const { return obstacles_.min_obstacle_distance_m(); }
  double avg_speed_desired_mps() const { return motion_.avg_speed_desired_mps(); }
  double mean_passage_speed_mps() const;  ///< over the crossings (NaN if none)
  const std::vector<Crossing>& crossings() const { return crossings_.crossings(); }
  /// Crossings recorded by the last Observe() call.
  std::span<const Crossing> new_crossings() const { return crossings_.new_crossings(); }

  const Obstacles& obstacles() const { return obstacles_.obstacles(); }
  double separation_m() const { return options_.separation_m; }
  const MetricsOptions& options() const { return options_; }
  const std::vector<SeparationEvent>& separation_events() const { return separation_.events(); }
  /// Each drone's group (scenario order).
  int group_of(int drone) const { return group_of_[static_cast<std::size_t>(drone)]; }
  const std::vector<ObstacleEvent>& obstacle_events() const { return obstacles_.events(); }
  /// Obstacle events that ended at the last Observe() call (indices into obstacle_events()).
  std::span<const int> new_closed_obstacle_events() const { return obstacles_.closed_now(); }
  /// Events that ended at the last Observe() call (indices into separation_events()).
  std::span<const int> new_closed_events() const { return separation_.closed_now(); }

  /// The figures of the last Observe() call.
  const InstantFigures& instant() const { return instant_; }
  /// Each drone's figures (drones.csv).
  std::vector<DroneFigures> drones() const;
  /// Each drone's free-flight time (simulation.h LoneFlightTimes), replacing the straight-line one.
  void SetFreeFlightTimes(std::span<const double> times);
  /// Travel time = the drone's crossing time (NaN if it has not crossed); delay = travel time -
  /// free flight time.
  double travel_time_s(int drone) const { return crossings_.time_s(drone); }
  double delay_s(int drone) const;
  double mean_delay_s() const;  ///< over the drones that crossed (NaN if none)
  double max_delay_s() const;   ///< NaN if none crossed
  /// Flow windows closed by the last Observe() call, and all closed so far.
  std::span<const FlowWindow> new_flow_windows() const { return flow_.new_windows(); }
  const std::vector<FlowWindow>& flow_windows() const { return flow_.windows(); }
  /// The windows still open (the run ended inside them), marked partial, ending at the last
  /// instant observed. Empty when that instant is a window boundary.
  std::vector<FlowWindow> open_flow_windows() const { return flow_.open_windows(prev_t_); }
  /// Crossings per second of each group between its first and its last crossing (NaN with < 2).
  std::vector<double> throughput_per_group() const;
  int groups() const { return groups_; }
  /// LaneIndex over all crossing points at the reference plane (of groups sharing a plane).
  double lane_index_at_crossings() const;

  int solves() const { return solver_.solves(); }
  double mean_iterations() const { return solver_.mean_iterations(); }
  double max_residual() const { return solver_.max_residual(); }
  /// The Nash gap of the control steps (SolveSummary::nash_gap): largest and mean over the steps
  /// that have one (NaN if none), and the steps where some drone's gap was above
  /// solver.tolerance, whatever the method.
  double max_nash_gap() const { return solver_.max_nash_gap(); }
  double mean_nash_gap() const { return solver_.mean_nash_gap(); }
  int gap_unconverged_steps() const { return solver_.gap_unconverged_steps(); }
  int resumed_steps() const { return solver_.resumed_steps(); }
  int fallback_steps() const { return solver_.fallback_steps(); }
  int unconverged_steps() const { return solver_.unconverged_steps(); }
  int diverged_steps() const { return solver_.diverged_steps(); }
  /// orca, social_force: drone-steps whose command the acceleration bound clipped.
  long clipped_drone_steps() const { return solver_.clipped_drone_steps(); }
  double peak_accel_mps2() const { return motion_.peak_accel_mps2(); }
  /// Planning cost: the negotiations' wall time per drone and control step [us] (wall clock).
  double planning_us_per_drone_step() const {
    return solver_.solves() && n_ ? 1e6 * solver_.seconds() / (solver_.solves() * static_cast<double>(n_)) : std::nan("");
  }
  int samples() const { return samples_; }

 private:
  MetricsOptions options_;
  int n_ = 0;
  int groups_ = 0;
  std::vector<int> group_of_;
  std::vector<double> straight_time_s_, free_flight_time_s_;
  MotionAccumulator motion_;
  ObstacleAccumulator obstacles_;
  SeparationAccumulator separation_;
  CrossingAccumulator crossings_;
  FlowAccumulator flow_;
  LaneAccumulator lanes_;
  SolverAccumulator solver_;
  InstantFigures instant_;
  std::vector<DroneState> prev_;
  double prev_t_ = 0.0;
  bool has_prev_ = false;
  int samples_ = 0;
};

}  // namespace dronegame
