// One drone's best response against 20 neighbours, K = 50 (T = 5, h = 0.1), both methods side by
// side in one run: the cost of one paper sweep iteration (forward + backward + relaxation), of a
// whole cold solve with each method (tolerance 1e-3 as in the group configs: the paper's
// co-state residual, newton's Nash-gap tolerance), and of a warm newton solve (the plan of the
// cold solve perturbed, as the next control instant sees it).
//   build/bin/best_response_bench
#include <benchmark/benchmark.h>

#include "dronegame/core/scenario.h"
#include "dronegame/core/solver.h"

namespace dronegame {
namespace {

struct Case {
  GameParams game;
  Obstacles obstacles;
  std::vector<std::vector<Vec3>> paths;
  std::vector<OpponentView> views;
  DroneState x0{Vec3(-2.5, 0, 1), Vec3(0.5, 0, 0)};
  Case(int neighbours) {
    game.proximity_gradient = ProximityGradient::kPaperTables;
    game.accel_max_mps2 = 5;
    Rng rng(11);
    const int K = game.steps();
    // Neighbours all within the interaction range over the horizon: a dense, head-on group.
    for (int j = 0; j < neighbours; ++j) {
      const Vec3 start(rng.Uniform(-1.5, 1.5), rng.Uniform(-1, 1), rng.Uniform(0.5, 1.5));
      const Vec3 v = (j % 2 ? -1.0 : 1.0) * Vec3(0.5, 0, 0);
      std::vector<Vec3> p;
      for (int k = 0; k <= K; ++k) p.push_back(start + v * (k * game.step_s));
      paths.push_back(p);
    }
    for (int j = 0; j < neighbours; ++j) views.push_back({j + 1, &paths[j]});
  }
};

void BM_SweepIteration(benchmark::State& state) {
  Case c(static_cast<int>(state.range(0)));
  AgentSolver s(c.game, c.obstacles, std::make_shared<DoubleIntegrator>(c.game.prediction));
  s.Begin(c.x0, DesiredVelocity::Direction(Vec3(1, 0, 0)), false, 0);
  for (auto _ : state) {
    s.Forward();
    benchmark::DoNotOptimize(s.BackwardRelax(c.views, 0.02));
  }
  state.counters["neighbours"] = static_cast<double>(state.range(0));
}
BENCHMARK(BM_SweepIteration)->Arg(0)->Arg(20)->Arg(50);

/// The group configs' solver options (tolerance 1e-3, at most 150 iterations) for a method.
SolverOptions GroupOptions(SolverMethod method) {
  SolverOptions o;
  o.method = method;
  o.tolerance = 1e-3;
  o.max_iterations = 150;
  o.adaptive_relaxation = true;  // paper only
  return o;
}

/// A cold best response against 20 fixed neighbours with `method`.
void ColdBestResponse(benchmark::State& state, SolverMethod method) {
  Case c(20);
  const SolverOptions o = GroupOptions(method);
  AgentSolver s(c.game, c.obstacles, std::make_shared<DoubleIntegrator>(c.game.prediction),
                o.method);
  long iterations = 0, solves = 0;
  for (auto _ : state) {
    s.Begin(c.x0, DesiredVelocity::Direction(Vec3(1, 0, 0)), false, 0);
    iterations += s.BestResponse(c.views, o).iterations;
    ++solves;
  }
  state.counters["iterations"] = static_cast<double>(iterations) / static_cast<double>(solves);
}

void BM_BestResponseCold(benchmark::State& state) { ColdBestResponse(state, SolverMethod::kPaper); }
BENCHMARK(BM_BestResponseCold)->Unit(benchmark::kMicrosecond);

void BM_NewtonBestResponseCold(benchmark::State& state) {
  ColdBestResponse(state, SolverMethod::kNewton);
}
BENCHMARK(BM_NewtonBestResponseCold)->Unit(benchmark::kMicrosecond);

void BM_NewtonBestResponseWarm(benchmark::State& state) {
  Case c(20);
  const SolverOptions o = GroupOptions(SolverMethod::kNewton);
  AgentSolver s(c.game, c.obstacles, std::make_shared<DoubleIntegrator>(c.game.prediction),
                o.method);
  const DesiredVelocity d = DesiredVelocity::Direction(Vec3(1, 0, 0));
  s.Begin(c.x0, d, false, 0);
  s.BestResponse(c.views, o);
  s.Accept();
  // The next control instant: one grid step on, the state as the plan predicted it.
  const DroneState x1{s.trajectory().p_world[1], s.trajectory().v_world[1]};
  long iterations = 0, solves = 0;
  for (auto _ : state) {
    s.Begin(x1, d, true, 1);
    iterations += s.BestResponse(c.views, o).iterations;
    ++solves;
  }
  state.counters["iterations"] = static_cast<double>(iterations) / static_cast<double>(solves);
}
BENCHMARK(BM_NewtonBestResponseWarm)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace dronegame

BENCHMARK_MAIN();
