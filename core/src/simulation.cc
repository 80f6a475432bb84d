#include "dronegame/core/simulation.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <vector>

#include "dronegame/core/cost.h"
#include "dronegame/core/dynamics.h"
#include "dronegame/core/planners.h"
#include "dronegame/core/error.h"
#include "dronegame/core/step_pipeline.h"

namespace dronegame {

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
  ControlOptions lone = control;
  lone.rounds = 0;  // alone, the exact mode
  // The game's lone flight solved to its optimum, whatever the run's solver.method and tolerance
  // (the reference must not carry the run's convergence budget): with the shipped tolerance 1e-3
  // a warm-started lone drone accepted a plan within it and cruised at 0.9976 m/s, 0.010-0.022 s
  // slower to the plane than flying at its optimum, while the drones of a group, solved again
  // whenever a neighbour moves, reach v0; every game delay read that much low (a probe's finding,
  // checked against an exact linear-quadratic solve). newton at 1e-10 gives that optimum to about
  // 1e-6 s (tests/simulation_test.cc holds it to 1e-5); the paper scheme's fixed point is the same
  // best response (tests/solver_test.cc). The reactive planners use no solver.
  SolverOptions exact = solver_options;
  exact.method = SolverMethod::kNewton;
  exact.tolerance = std::min(solver_options.tolerance, kLoneFlightTolerance);
  exact.max_iterations = std::max(solver_options.max_iterations, 200);
  const PlannerSetup setup = MakePlannerSetup(game, exact, none, lone);
  const PlannerAlgorithm& algorithm = AlgorithmOf(lone);
  const double margin = RunningCost(game, none).cutoff_m();
  const std::function<const std::vector<Vec3>*(int)> unseen = [](int) { return nullptr; };
  const std::vector<bool> plays = {true};
  const std::shared_ptr<const Dynamics> plant = MakePlant();
  for (const auto& [key, members] : flights) {
    const DroneSetup& d = scenario.drones[members.front()];
    const Vec3 p0 = d.initial.p_world;
    std::vector<DroneState> x = {{Vec3::Zero(), d.initial.v_world}};
    std::vector<DesiredVelocity> desired = {d.desired};
    if (d.desired.mode == DesiredVelocity::Mode::kTarget) desired[0].target_world = d.desired.target_world - p0;
    InMemoryPool pool(PlannerFactory(algorithm, setup), desired, sub, 1);
    const std::unique_ptr<Schedule> schedule = algorithm.make_schedule(setup);
    Negotiation negotiation(&pool, exact, 1, margin, sub, game.steps() + 1);
    const int a = d.plane_axis;
    const double dir = key[8];
    double farthest = 0.0;
    for (int i : members) farthest = std::max(farthest, distance[i]);
    // Progress along the travel direction at the grid steps; each member's time by interpolation.
    double progress = 0.0, t = 0.0;
    for (int s = 0; s < steps && progress < farthest; ++s) {
      negotiation.Run(schedule.get(), s, x, plays, nullptr, unseen);
      const std::vector<Vec3>& plan = pool.commitment(0).a_world;
      for (int k = 0; k < sub && progress < farthest; ++k) {
        const DroneState next = plant->Step(x[0], plan[k], game.step_s);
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
  std::vector<DesiredVelocity> desired(n);
  for (int i = 0; i < n; ++i) desired[i] = scenario.drones[i].desired;
  const PlannerSetup setup = MakePlannerSetup(game, solver_options, scenario.obstacles, control);
  InMemoryPool pool(PlannerFactory(AlgorithmOf(control), setup), desired,
                    SubstepsPerPeriod(control, game), solver_options.threads);
  ControlLoop loop(scenario, game, solver_options, control, sim, comm, &pool);

  // The metrics see every period first, then the caller's observer.
  class Record final : public StepObserver {
   public:
    Record(RunMetrics* m, StepObserver* next) : m_(m), next_(next) {}
    void OnStep(const StepView& v) override {
      m_->Observe(v.t_s, v.states);
      m_->ObserveSolve(*v.solve);
      if (next_) next_->OnStep(v);
    }
    bool WantsPlans(int step) const override { return next_ && next_->WantsPlans(step); }

   private:
    RunMetrics* m_;
    StepObserver* next_;
  } record(metrics, observer);
  // The metrics and the caller's observer run one period behind the loop, on their own thread,
  // where the planning dominates (PlannerAlgorithm::pipeline_outputs); otherwise in the loop's.
  std::optional<PipelinedObserver> pipeline;
  if (AlgorithmOf(control).pipeline_outputs) pipeline.emplace(&record);
  StepObserver* const observe = pipeline ? static_cast<StepObserver*>(&*pipeline) : &record;
  try {
    while (!loop.done()) {
      if (stop && stop->load()) break;
      loop.Step(observe);
    }
  } catch (...) {
    // What the observer threw on the period before (a full disk) came first: it is the error.
    if (pipeline) pipeline->Drain();
    throw;
  }
  if (pipeline) pipeline->Drain();
  // The state the last period led to closes the last interval (crossings, distances).
  metrics->Observe(loop.time_s(), loop.states());
  RunResult result = loop.Result();
  result.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace dronegame
