#include "dronegame/core/control_loop.h"

#include <chrono>
#include <cmath>

#include "dronegame/core/cost.h"
#include "dronegame/core/error.h"
#include "dronegame/core/planners.h"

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

const PlannerAlgorithm& AlgorithmOf(const ControlOptions& control) {
  const PlannerAlgorithm* a = FindPlannerAlgorithm(control.algorithm);
  if (!a) {
    throw InputError("planner.algorithm: unknown algorithm '" + control.algorithm + "' (one of " +
                     PlannerAlgorithmNames() + ")");
  }
  return *a;
}

std::shared_ptr<const Dynamics> MakePlant() {
  return std::make_shared<DoubleIntegrator>(PredictionModel::kExact);
}

DroneState FlyPeriod(const Dynamics& plant, DroneState x, std::span<const Vec3> accels, double h) {
  for (const Vec3& a : accels) x = plant.Step(x, a, h);
  return x;
}

std::shared_ptr<const Dynamics> MakePredictionModel(const GameParams& game) {
  return std::make_shared<DoubleIntegrator>(game.prediction);
}

PlannerSetup MakePlannerSetup(const GameParams& game, const SolverOptions& solver,
                              const Obstacles& obstacles, const ControlOptions& control) {
  AlgorithmOf(control);
  PlannerSetup s;
  s.game = game;
  s.solver = solver;
  s.obstacles = obstacles;
  s.shift = SubstepsPerPeriod(control, game);
  s.rounds = control.rounds;
  s.model = MakePredictionModel(game);
  s.period_steps = s.shift;
  s.orca = control.orca;
  s.social_force = control.social_force;
  return s;
}

int PredictionPoints(const ControlOptions& control, const GameParams& game) {
  const int p = AlgorithmOf(control).prediction_points;
  return p > 0 ? p : game.steps() + 1;
}

PlannerHost::Factory PlannerFactory(const PlannerAlgorithm& algorithm, const PlannerSetup& setup) {
  return [&algorithm, setup](int drone) { return algorithm.make_planner(setup, drone); };
}

ControlLoop::ControlLoop(const Scenario& scenario, const GameParams& game,
                         const SolverOptions& solver, const ControlOptions& control,
                         const SimOptions& sim, const CommOptions& comm, PlannerPool* pool,
                         std::shared_ptr<const Dynamics> plant)
    : scenario_(scenario),
      game_(game),
      control_(control),
      n_(static_cast<int>(scenario.drones.size())),
      steps_(ControlSteps(control, sim)),
      sub_(SubstepsPerPeriod(control, game)),
      setup_(MakePlannerSetup(game, solver, scenario.obstacles, control)),
      schedule_(AlgorithmOf(control).make_schedule(setup_)),
      pool_(pool),
      plant_(plant ? std::move(plant) : MakePlant()),
      medium_(comm, scenario.seed, scenario, game, control.period_s),
      negotiation_(pool, solver, n_, RunningCost(game, scenario.obstacles).cutoff_m(), sub_,
                   game.steps() + 1) {
  DG_CHECK(sub_ >= 1 && sub_ <= game.steps(), "control period must be 1..K grid steps");
  DG_CHECK(pool_ != nullptr, "no planners");
  states_.resize(n_);
  for (int i = 0; i < n_; ++i) states_[i] = scenario_.drones[i].initial;
  observed_ = states_;
  lost_.assign(n_, false);
  last_accel_.assign(n_, Vec3::Zero());
  accel_.assign(n_, Vec3::Zero());
  fallback_predictions_.resize(n_);
  fallback_predicted_at_.assign(n_, -1);
  plans_.assign(n_, nullptr);
  drone_solve_s_.assign(n_, std::nan(""));
  unseen_ = [this](int i) { return Unseen(i); };
}

ControlLoop::~ControlLoop() = default;

Vec3 ControlLoop::Fallback(int i, const DroneState& x) const {
  return FallbackAccel(control_.lost_fallback, x, last_accel_[i], game_);
}

const std::vector<Vec3>* ControlLoop::Unseen(int i) {
  // Without the fault model a lost drone is still heard: its fallback rolled out over the
  // horizon from its state of this period (asked only for drones that do not play: lost before
  // the period or during it).
  std::vector<Vec3>& p = fallback_predictions_[i];
  if (fallback_predicted_at_[i] != s_) {
    p.resize(game_.steps() + 1);
    DroneState x = states_[i];
    p[0] = x.p_world;
    for (int k = 0; k < game_.steps(); ++k) {
      x = plant_->Step(x, Fallback(i, x), game_.step_s);
      p[k + 1] = x.p_world;
    }
    fallback_predicted_at_[i] = s_;
  }
  return &p;
}

void ControlLoop::DeclareLost(int i, const std::string& reason, const std::string& participant,
                              bool by_fault_model) {
  if (lost_[i]) return;
  lost_[i] = true;
  LostDrone e{i, s_, time_s(), reason, participant, by_fault_model};
  lost_events_.push_back(e);
  lost_now_.push_back(std::move(e));
}

void ControlLoop::Step(StepObserver* observer) {
  DG_CHECK(!done(), "the run is over");
  const auto t0 = std::chrono::steady_clock::now();
  const double t = time_s();
  lost_now_.clear();
  const LinkViews* views = nullptr;
  if (medium_.active()) {
    for (int i = 0; i < n_; ++i) {
      if (!lost_[i] && medium_.Crashed(i, t)) DeclareLost(i, kCrashReason, pool_->participant(i), true);
    }
    views = &medium_.BeginStep(s_, states_, lost_);
    for (int i = 0; i < n_; ++i) observed_[i] = lost_[i] ? states_[i] : medium_.ObserveOwn(i, s_, states_[i]);
  } else {
    observed_ = states_;
  }
  plays_.resize(n_);
  for (int i = 0; i < n_; ++i) plays_[i] = !lost_[i];
  SolveSummary summary = negotiation_.Run(schedule_.get(), s_, observed_, plays_, views, unseen_);
  for (const PoolLoss& l : negotiation_.losses()) DeclareLost(l.drone, l.reason, pool_->participant(l.drone));

  for (int i = 0; i < n_; ++i) {
    const Commitment* c = lost_[i] ? nullptr : &pool_->commitment(i);
    accel_[i] = c ? c->a_world[0] : Fallback(i, states_[i]);
    plans_[i] = c ? &c->p_world : nullptr;
    drone_solve_s_[i] = c ? c->solve_s : std::nan("");
  }
  if (medium_.active()) medium_.EndStep(s_, plans_);
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (observer) {
    observer->OnStep({s_, t, states_, accel_, &summary, plans_,
                      medium_.active() ? &medium_.stats() : nullptr, drone_solve_s_, lost_now_});
  }
  // The plant: each drone's plan over the control period, exactly, grid step by grid step.
  for (int i = 0; i < n_; ++i) {
    const Commitment* c = lost_[i] ? nullptr : &pool_->commitment(i);
    if (c) {
      states_[i] = FlyPeriod(*plant_, states_[i], std::span<const Vec3>(c->a_world).first(sub_), game_.step_s);
      last_accel_[i] = c->a_world[sub_ - 1];
      continue;
    }
    for (int k = 0; k < sub_; ++k) {
      const Vec3 a = Fallback(i, states_[i]);
      states_[i] = plant_->Step(states_[i], a, game_.step_s);
      last_accel_[i] = a;
    }
  }
  ++s_;
}

RunResult ControlLoop::Result() const {
  RunResult r;
  r.steps = s_;
  r.complete = done();
  r.sim_time_s = time_s();
  r.comm_active = medium_.active();
  r.comm = medium_.stats();
  r.lost = lost_events_;
  return r;
}

}  // namespace dronegame
