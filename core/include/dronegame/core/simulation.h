#pragma once
// The in-process run: every drone's planner and the world in one process, driven by the one
// control loop (control_loop.h) with the planners in memory (planner.h InMemoryPool). Two-phase
// tick: all drones are planned from one snapshot of states, then the plant integrates all of
// them exactly over the control period.

#include <atomic>
#include <span>
#include <string>
#include <vector>

#include "dronegame/core/comm.h"
#include "dronegame/core/control_loop.h"
#include "dronegame/core/metrics.h"
#include "dronegame/core/scenario.h"
#include "dronegame/core/solver.h"

namespace dronegame {

/// Runs the scenario; metrics accumulate into *metrics. Stops early (complete = false) when *stop
/// becomes true.
RunResult RunInProcess(const Scenario& scenario, const GameParams& game,
                       const SolverOptions& solver, const ControlOptions& control,
                       const SimOptions& sim, RunMetrics* metrics, StepObserver* observer,
                       const std::atomic<bool>* stop, const CommOptions& comm = {});

/// The Nash gap tolerance of the game's lone flights (LoneFlightTimes): their optimum, not the
/// run's convergence budget.
inline constexpr double kLoneFlightTolerance = 1e-10;

/// Free flight, each drone's reference for delay: the time it takes to reach its reference plane
/// flying alone (no other drone, no obstacle) from its initial state, with the same planning
/// algorithm (its exact mode), dynamics and control period (the start from rest included); the
/// game's solved by newton to kLoneFlightTolerance, whatever the run's solver.method and tolerance.
/// Drones with the same initial velocity and desired velocity share one lone flight. NaN for a
/// drone that starts on or past its plane, or does not reach it within max_time_s.
std::vector<double> LoneFlightTimes(const Scenario& scenario, const GameParams& game,
                                    const SolverOptions& solver, const ControlOptions& control,
                                    double max_time_s);

}  // namespace dronegame
