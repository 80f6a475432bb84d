#pragma once
// Figures of merit over a run, computed from the states at the control instants (method.md
// section 5). The same accumulator serves the in-process run and the monitor process.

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
/// instants the relative motion is taken as linear (exact for constant velocities), so start,
/// end and the smallest distance are interpolated, not sampled.
struct SeparationEvent {
  int drone_a = 0, drone_b = 0;
  double start_s = 0.0, end_s = 0.0;
  double min_distance_m = 0.0;  ///< severity: the smallest distance reached
  double min_time_s = 0.0;
  bool open = false;            ///< still below the threshold at the last instant observed
};

class RunMetrics {
 public:
  /// separation_m > 0 records loss-of-separation events below that distance.
  explicit RunMetrics(const Scenario& scenario, double separation_m = 0.0);

  /// The states of all drones at control instant t (called in time order).
  void Observe(double t_s, std::span<const DroneState> states);
  /// The joint solve of one control instant.
  void ObserveSolve(const SolveSummary& s);

  double min_distance_m() const { return min_distance_m_; }
  /// Smallest distance between two drones of different groups: the encounter's separation, which
  /// the dense start (drawn at scenario.min_separation_m within a group) does not mask.
  double min_distance_between_groups_m() const { return min_between_groups_m_; }
  double min_distance_time_s() const { return min_distance_time_s_; }
  std::pair<int, int> min_distance_pair() const { return min_pair_; }
  double min_obstacle_distance_m() const { return min_obstacle_m_; }
  double avg_speed_desired_mps() const;
  double mean_passage_speed_mps() const;
  const std::vector<Crossing>& crossings() const { return crossings_; }
  /// Crossings recorded by the last Observe() call.
  std::span<const Crossing> new_crossings() const;

  double separation_m() const { return separation_m_; }
  const std::vector<SeparationEvent>& separation_events() const { return events_; }

  int solves() const { return solves_; }
  double mean_iterations() const { return solves_ ? double(iterations_) / solves_ : 0.0; }
  double max_residual() const { return max_residual_; }
  int unconverged_steps() const { return unconverged_; }
  int diverged_steps() const { return diverged_; }
  int samples() const { return samples_; }

 private:
  const Scenario& scenario_;
  std::vector<DroneState> prev_;
  double prev_t_ = 0.0;
  bool has_prev_ = false;
  std::vector<char> crossed_;
  std::vector<Crossing> crossings_;
  std::size_t new_from_ = 0;
  double min_distance_m_;
  double min_between_groups_m_;
  double min_distance_time_s_ = 0.0;
  std::pair<int, int> min_pair_{-1, -1};
  double min_obstacle_m_;
  double separation_m_;
  std::vector<SeparationEvent> events_;
  std::unordered_map<long long, int> open_events_;  // pair key -> index in events_
  void ObserveSeparation(double t_s, std::span<const DroneState> states);
  double speed_sum_ = 0.0;
  long speed_count_ = 0;
  int samples_ = 0;
  int solves_ = 0;
  long iterations_ = 0;
  double max_residual_ = 0.0;
  int unconverged_ = 0;
  int diverged_ = 0;
};

}  // namespace dronegame
