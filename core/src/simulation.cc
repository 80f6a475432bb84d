#include "dronegame/core/simulation.h"

#include <chrono>
#include <cmath>
#include <vector>

#include "dronegame/core/dynamics.h"
#include "dronegame/core/error.h"

namespace dronegame {

int ControlSteps(const ControlOptions& control, const SimOptions& sim) {
  return static_cast<int>(std::lround(sim.duration_s / control.period_s));
}

int SubstepsPerPeriod(const ControlOptions& control, const GameParams& game) {
  return static_cast<int>(std::lround(control.period_s / game.step_s));
}

RunResult RunInProcess(const Scenario& scenario, const GameParams& game,
                       const SolverOptions& solver_options, const ControlOptions& control,
                       const SimOptions& sim, RunMetrics* metrics, StepObserver* observer,
                       const std::atomic<bool>* stop) {
  const auto t0 = std::chrono::steady_clock::now();
  const int n = static_cast<int>(scenario.drones.size());
  const int steps = ControlSteps(control, sim);
  const int sub = SubstepsPerPeriod(control, game);
  DG_CHECK(sub >= 1 && sub <= game.steps(), "control period must be 1..K grid steps");

  JointSolver solver(game, solver_options, scenario.obstacles, n);
  std::vector<DroneState> states(n);
  std::vector<DesiredVelocity> desired(n);
  std::vector<Vec3> accel(n);
  for (int i = 0; i < n; ++i) {
    states[i] = scenario.drones[i].initial;
    desired[i] = scenario.drones[i].desired;
  }

  RunResult result;
  int s = 0;
  for (; s < steps; ++s) {
    if (stop && stop->load()) break;
    const double t = s * control.period_s;
    const SolveSummary summary = control.rounds == 0 ? solver.Solve(states, desired, sub)
                                                     : solver.SolveRounds(states, desired, sub, control.rounds);
    for (int i = 0; i < n; ++i) accel[i] = solver.agent(i).trajectory().a_world[0];
    metrics->Observe(t, states);
    metrics->ObserveSolve(summary);
    if (observer) observer->OnStep({s, t, states, accel, &solver, &summary});
    // World: apply each drone's plan over the control period, exactly, sub-step by sub-step.
    for (int i = 0; i < n; ++i) {
      const Trajectory& plan = solver.agent(i).trajectory();
      for (int k = 0; k < sub; ++k) {
        states[i] = DoubleIntegrator::ExactStep(states[i], plan.a_world[k], game.step_s);
      }
    }
  }
  // The state the last period led to closes the last interval (crossings, distances).
  metrics->Observe(s * control.period_s, states);
  result.steps = s;
  result.complete = s == steps;
  result.sim_time_s = s * control.period_s;
  result.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace dronegame
