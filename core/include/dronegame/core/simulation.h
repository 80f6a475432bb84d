#pragma once
// The in-process run: every drone's planner and the world in one loop (the centralised reference,
// the paper's loop). Two-phase tick: all drones are planned from one snapshot of states, then the
// world integrates all of them exactly over the control period.

#include <atomic>
#include <span>
#include <string>
#include <vector>

#include "dronegame/core/comm.h"
#include "dronegame/core/metrics.h"
#include "dronegame/core/scenario.h"
#include "dronegame/core/solver.h"

namespace dronegame {

/// What a drone does once its planner is gone (lost in a distributed run, or crashed by the
/// communication fault model): brake to hover, or hold its last acceleration.
enum class LostFallback { kHover, kHold };

struct ControlOptions {
  /// Control period dt_c [s], a whole multiple of game.step_s and shorter than the horizon.
  double period_s = 0.1;
  /// Negotiation rounds per control period (YAML key swarm.rounds): 0 (`exact`) runs the joint
  /// iteration to its tolerance; n >= 1 runs n rounds of local best responses, each against the
  /// others' predictions of the round before (JointSolver::SolveRounds). Distributed runs do the
  /// same with one planner process per drone and give the same trajectories.
  int rounds = 0;
  /// YAML key swarm.lost_fallback.
  LostFallback lost_fallback = LostFallback::kHover;
};

/// The acceleration a drone without a planner applies over one grid step of length h.
Vec3 FallbackAccel(LostFallback mode, const DroneState& x, const Vec3& last_accel,
                   const GameParams& game);

struct SimOptions {
  /// Simulated duration [s], > 0.
  double duration_s = 40.0;
};

/// What an observer sees at each control instant, before the commands are applied.
struct StepView {
  int step = 0;
  double t_s = 0.0;
  std::span<const DroneState> states;
  std::span<const Vec3> accel;  ///< first command of each drone's plan for this period
  const JointSolver* solver = nullptr;
  const SolveSummary* solve = nullptr;
  /// Each drone's planned positions on the horizon grid from t_s (nullptr: none, e.g. lost).
  std::span<const std::vector<Vec3>* const> plans;
  /// The fault model's counters so far (cumulative; nullptr when it is off).
  const CommStats* comm = nullptr;
  /// Each drone's solve time of this period [s], NaN for drones not planned (empty: not known,
  /// the exact joint solve).
  std::span<const double> drone_solve_s;
};

class StepObserver {
 public:
  virtual ~StepObserver() = default;
  virtual void OnStep(const StepView& view) = 0;
};

/// A drone whose planner stopped (crash of the fault model, or lost in a distributed run).
struct LostDrone {
  int drone = 0;
  int step = 0;
  double t_s = 0.0;
  std::string reason;
  std::string participant;  ///< the planner process's DDS participant (distributed); empty in-process
};

struct RunResult {
  bool complete = false;  ///< false when stopped before sim.duration_s
  int steps = 0;
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  bool comm_active = false;  ///< the fault model was on
  CommStats comm;
  std::vector<LostDrone> lost;
};

/// Runs the scenario; metrics accumulate into *metrics. Stops early (complete = false) when *stop
/// becomes true.
RunResult RunInProcess(const Scenario& scenario, const GameParams& game,
                       const SolverOptions& solver, const ControlOptions& control,
                       const SimOptions& sim, RunMetrics* metrics, StepObserver* observer,
                       const std::atomic<bool>* stop, const CommOptions& comm = {});

/// Free flight, each drone's reference for delay: the time it takes to reach its reference plane
/// flying alone (no other drone, no obstacle) from its initial state, with the same planner,
/// dynamics and control period (the start from rest included). Drones with the same initial
/// velocity and desired velocity share one lone flight. NaN for a drone that starts on or past
/// its plane, or does not reach it within max_time_s.
std::vector<double> LoneFlightTimes(const Scenario& scenario, const GameParams& game,
                                    const SolverOptions& solver, const ControlOptions& control,
                                    double max_time_s);

/// Number of control steps of a run and grid steps per control period.
int ControlSteps(const ControlOptions& control, const SimOptions& sim);
int SubstepsPerPeriod(const ControlOptions& control, const GameParams& game);

}  // namespace dronegame
