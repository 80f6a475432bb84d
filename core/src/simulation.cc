#include "dronegame/core/simulation.h"

#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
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

Vec3 FallbackAccel(LostFallback mode, const DroneState& x, const Vec3& last_accel,
                   const GameParams& game) {
  if (mode == LostFallback::kHold) return last_accel;
  // Brake to hover: cancel the velocity within one grid step, within the acceleration bound.
  return ClampNorm(-x.v_world / game.step_s, game.accel_max_mps2);
}

std::vector<double> LoneFlightTimes(const Scenario& scenario, const GameParams& game,
                                    const SolverOptions& solver_options, const ControlOptions& control,
                                    double max_time_s) {
  const int n = static_cast<int>(scenario.drones.size());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> out(n, nan);
  // Who shares a lone flight: same initial velocity, same desired velocity relative to the start
  // (direction, or target minus start), same plane axis and direction of travel.
  using Key = std::array<double, 9>;
  std::map<Key, std::vector<int>> flights;
  std::vector<double> distance(n, nan), sign(n, 1.0);
  for (int i = 0; i < n; ++i) {
    const DroneSetup& d = scenario.drones[i];
    const Vec3& p0 = d.initial.p_world;
    const Vec3& v0 = d.initial.v_world;
    const int a = d.plane_axis;
    sign[i] = d.desired.UnitAt(p0)[a] >= 0.0 ? 1.0 : -1.0;
    distance[i] = -sign[i] * p0[a];  // to the plane, along the travel direction
    if (!(distance[i] > 0.0)) continue;
    const bool target = d.desired.mode == DesiredVelocity::Mode::kTarget;
    const Vec3 w = target ? Vec3(d.desired.target_world - p0) : d.desired.direction;
    flights[{v0.x(), v0.y(), v0.z(), target ? 1.0 : 0.0, w.x(), w.y(), w.z(), double(a), sign[i]}].push_back(i);
  }
  const Obstacles none{{}, false};
  const int sub = SubstepsPerPeriod(control, game);
  const int steps = static_cast<int>(std::ceil(max_time_s / control.period_s));
  for (const auto& [key, members] : flights) {
    const DroneSetup& d = scenario.drones[members.front()];
    const Vec3 p0 = d.initial.p_world;
    JointSolver solver(game, solver_options, none, 1);
    std::vector<DroneState> x = {{Vec3::Zero(), d.initial.v_world}};
    std::vector<DesiredVelocity> desired = {d.desired};
    if (d.desired.mode == DesiredVelocity::Mode::kTarget) desired[0].target_world = d.desired.target_world - p0;
    const int a = d.plane_axis;
    const double dir = key[8];
    double farthest = 0.0;
    for (int i : members) farthest = std::max(farthest, distance[i]);
    // Progress along the travel direction at the grid steps; each member's time by interpolation.
    double progress = 0.0, t = 0.0;
    for (int s = 0; s < steps && progress < farthest; ++s) {
      solver.Solve(x, desired, sub);
      const Trajectory& plan = solver.agent(0).trajectory();
      for (int k = 0; k < sub && progress < farthest; ++k) {
        const DroneState next = DoubleIntegrator::ExactStep(x[0], plan.a_world[k], game.step_s);
        const double before = progress;
        progress = dir * next.p_world[a];
        for (int i : members) {
          if (before < distance[i] && progress >= distance[i]) {
            out[i] = t + game.step_s * (distance[i] - before) / (progress - before);
          }
        }
        x[0] = next;
        t += game.step_s;
      }
    }
  }
  return out;
}

RunResult RunInProcess(const Scenario& scenario, const GameParams& game,
                       const SolverOptions& solver_options, const ControlOptions& control,
                       const SimOptions& sim, RunMetrics* metrics, StepObserver* observer,
                       const std::atomic<bool>* stop, const CommOptions& comm) {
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
  // Under communication faults: what each drone knows of the others, crashed planners, and the
  // states planners observe of themselves (comm.h). Off, none of it runs.
  CommMedium medium(comm, scenario.seed, scenario, game, control.period_s);
  result.comm_active = medium.active();
  std::vector<bool> dead(n, false);
  std::vector<Vec3> last_accel(n, Vec3::Zero());
  std::vector<DroneState> observed(n);
  std::vector<const std::vector<Vec3>*> plans(n);
  int s = 0;
  for (; s < steps; ++s) {
    if (stop && stop->load()) break;
    const double t = s * control.period_s;
    SolveContext context;
    std::vector<bool> active(n, true);
    if (medium.active()) {
      for (int i = 0; i < n; ++i) {
        if (!dead[i] && medium.Crashed(i, t)) {
          dead[i] = true;
          result.lost.push_back({i, s, t, "crash (comm.crash)", ""});
        }
        active[i] = !dead[i];
        observed[i] = medium.ObserveOwn(i, s, states[i]);
      }
      context.views = &medium.BeginStep(s, states, dead);
      context.active = &active;
    }
    const std::span<const DroneState> planned = medium.active() ? std::span<const DroneState>(observed)
                                                                : std::span<const DroneState>(states);
    const SolveSummary summary =
        control.rounds == 0 ? solver.Solve(planned, desired, sub, context)
                            : solver.SolveRounds(planned, desired, sub, control.rounds, context);
    for (int i = 0; i < n; ++i) {
      accel[i] = dead[i] ? FallbackAccel(control.lost_fallback, states[i], last_accel[i], game)
                         : solver.agent(i).trajectory().a_world[0];
    }
    for (int i = 0; i < n; ++i) plans[i] = dead[i] ? nullptr : &solver.agent(i).trajectory().p_world;
    if (medium.active()) medium.EndStep(s, plans);
    metrics->Observe(t, states);
    metrics->ObserveSolve(summary);
    if (observer) {
      observer->OnStep({s, t, states, accel, &solver, &summary, plans,
                        medium.active() ? &medium.stats() : nullptr,
                        control.rounds == 0 ? std::span<const double>() : solver.drone_seconds()});
    }
    // World: apply each drone's plan over the control period, exactly, sub-step by sub-step.
    for (int i = 0; i < n; ++i) {
      const Trajectory& plan = solver.agent(i).trajectory();
      for (int k = 0; k < sub; ++k) {
        const Vec3 a = dead[i] ? FallbackAccel(control.lost_fallback, states[i], last_accel[i], game)
                               : plan.a_world[k];
        states[i] = DoubleIntegrator::ExactStep(states[i], a, game.step_s);
        last_accel[i] = a;
      }
    }
  }
  result.comm = medium.stats();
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
