// JointSolver (solver.h): the game's planners in one process, negotiated by their schedule.
#include <memory>

#include "dronegame/core/control_loop.h"
#include "dronegame/core/cost.h"
#include "dronegame/core/error.h"
#include "dronegame/core/solver.h"
#include "game_planner.h"

namespace dronegame {

struct JointSolver::Impl {
  Impl(const PlannerSetup& s, std::span<const DesiredVelocity> desired, int threads, double margin)
      : setup(s),
        pool([this](int) { return std::make_unique<GamePlanner>(setup); }, desired, s.shift, threads),
        schedule(setup),
        negotiation(&pool, setup.solver, static_cast<int>(desired.size()), margin, s.shift,
                    s.game.steps() + 1) {}
  PlannerSetup setup;
  InMemoryPool pool;
  GameSchedule schedule;
  Negotiation negotiation;
};

JointSolver::JointSolver(const GameParams& game, const SolverOptions& options,
                         const Obstacles& obstacles, int num_drones)
    : game_(game), options_(options), obstacles_(obstacles), num_drones_(num_drones) {
  std::string why;
  DG_CHECK(options.IsValid(&why), why.c_str());
  DG_CHECK(num_drones >= 1, "no drones");
}

JointSolver::~JointSolver() = default;

SolveSummary JointSolver::Solve(std::span<const DroneState> states,
                                std::span<const DesiredVelocity> desired, int shift,
                                const SolveContext& context) {
  return Run(states, desired, shift, 0, context);
}

SolveSummary JointSolver::SolveRounds(std::span<const DroneState> states,
                                      std::span<const DesiredVelocity> desired, int shift,
                                      int rounds, const SolveContext& context) {
  DG_CHECK(rounds >= 1, "rounds must be >= 1");
  return Run(states, desired, shift, rounds, context);
}

SolveSummary JointSolver::Run(std::span<const DroneState> states,
                              std::span<const DesiredVelocity> desired, int shift, int rounds,
                              const SolveContext& context) {
  DG_CHECK(static_cast<int>(states.size()) == num_drones_ && desired.size() == states.size(),
           "state count does not match the solver");
  const auto t0 = std::chrono::steady_clock::now();
  if (!impl_) {
    PlannerSetup s;
    s.game = game_;
    s.solver = options_;
    s.obstacles = obstacles_;
    s.shift = shift;
    s.rounds = rounds;
    s.model = MakePredictionModel(game_);
    impl_ = std::make_unique<Impl>(s, desired, options_.threads, RunningCost(game_, obstacles_).cutoff_m());
  }
  DG_CHECK(impl_->setup.shift == shift && impl_->setup.rounds == rounds,
           "a JointSolver keeps one warm-start shift and one mode");
  for (int i = 0; i < num_drones_; ++i) impl_->pool.host().SetDesired(i, desired[i]);
  std::vector<bool> plays(num_drones_, true);
  if (context.active) plays = *context.active;
  const std::function<const std::vector<Vec3>*(int)> unseen = [](int) { return nullptr; };
  SolveSummary s = impl_->negotiation.Run(&impl_->schedule, 0, states, plays, context.views, unseen);
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return s;
}

const AgentSolver& JointSolver::agent(int i) const {
  DG_CHECK(impl_ != nullptr, "no solve yet");
  return static_cast<const GamePlanner&>(impl_->pool.host().planner(i)).agent();
}

}  // namespace dronegame
