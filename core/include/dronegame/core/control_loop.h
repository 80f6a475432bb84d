#pragma once
// The control-period loop of every run, written once: in one process (simulation.h RunInProcess,
// with an InMemoryPool) and in the world process of a distributed run (with the DDS pool of
// dds/planner_pool.h). Each period:
//   1. planners the fault model crashes now are lost; the fault model's views of the period;
//   2. the negotiation (planner.h Negotiation): Begin with each planner's observed own state, the
//      algorithm's rounds, the Nash gap, Stop; drones whose planners stopped answering are lost;
//   3. the commands: each live drone's committed plan, each lost drone its fallback;
//   4. the fault model hears the committed plans; the observer sees the period;
//   5. the plant integrates every drone over the period, grid step by grid step.

#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "dronegame/core/comm.h"
#include "dronegame/core/dynamics.h"
#include "dronegame/core/planner.h"
#include "dronegame/core/scenario.h"
#include "dronegame/core/solver.h"

namespace dronegame {

/// The lost-drone reason of the fault model's crashes (comm.crash): summary.json's lost_drones
/// entry, which the launcher tells apart from a planner lost beyond the fault model (exit 4).
inline constexpr const char kCrashReason[] = "crash (comm.crash)";

/// What a drone does once its planner is gone (lost in a distributed run, or crashed by the
/// communication fault model): brake to hover, or hold its last acceleration.
enum class LostFallback { kHover, kHold };

struct ControlOptions {
  /// Control period dt_c [s], a whole multiple of game.step_s and shorter than the horizon.
  double period_s = 0.1;
  /// Negotiation rounds per control period (YAML key swarm.rounds): 0 (`exact`) runs the joint
  /// iteration to its tolerance; n >= 1 runs n rounds of local best responses, each against the
  /// others' predictions of the round before. Distributed runs do the same with one planner
  /// process per drone and give the same trajectories.
  int rounds = 0;
  /// YAML key swarm.lost_fallback.
  LostFallback lost_fallback = LostFallback::kHover;
  /// The planning algorithm (YAML key planner.algorithm; planners.h) and the reactive ones'
  /// parameters (sections orca, social_force).
  std::string algorithm = "game";
  OrcaOptions orca;
  SocialForceOptions social_force;
};

/// The acceleration a drone without a planner applies over one grid step of length h.
Vec3 FallbackAccel(LostFallback mode, const DroneState& x, const Vec3& last_accel,
                   const GameParams& game);

struct SimOptions {
  /// Simulated duration [s], > 0.
  double duration_s = 40.0;
};

/// A drone whose planner stopped (crash of the fault model, or lost in a distributed run).
struct LostDrone {
  int drone = 0;
  int step = 0;
  double t_s = 0.0;
  std::string reason;
  std::string participant;  ///< the planner process's DDS participant (distributed); empty in-process
  bool by_fault_model = false;  ///< a crash of comm.crash, not a planner that failed
};

/// What an observer sees at each control instant, before the commands are applied.
struct StepView {
  int step = 0;
  double t_s = 0.0;
  std::span<const DroneState> states;
  std::span<const Vec3> accel;  ///< first command of each drone's plan for this period
  const SolveSummary* solve = nullptr;
  /// Each drone's planned positions on the horizon grid from t_s (nullptr: none, e.g. lost).
  std::span<const std::vector<Vec3>* const> plans;
  /// The fault model's counters so far (cumulative; nullptr when it is off).
  const CommStats* comm = nullptr;
  /// Each drone's solve time of this period [s], NaN for drones not planned (empty: not known).
  std::span<const double> drone_solve_s;
  /// The drones lost at this control instant.
  std::span<const LostDrone> lost_now;
};

class StepObserver {
 public:
  virtual ~StepObserver() = default;
  virtual void OnStep(const StepView& view) = 0;
  /// Whether OnStep reads view.plans at control step `step`: an observer that says no may be
  /// shown no plans then (an empty span; PipelinedObserver copies them only when asked).
  virtual bool WantsPlans(int step) const {
    (void)step;
    return true;
  }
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

/// Number of control steps of a run and grid steps per control period.
int ControlSteps(const ControlOptions& control, const SimOptions& sim);
int SubstepsPerPeriod(const ControlOptions& control, const GameParams& game);

/// The drone models of a run, behind the Dynamics interface (dynamics.h): the plant the loop
/// integrates (the double integrator, exact for piecewise-constant accelerations) and the model
/// the planners predict with (game.prediction). The one place that names a concrete model.
std::shared_ptr<const Dynamics> MakePlant();
/// The state a plant reaches from x over a control period flown with these accelerations, one per
/// grid step of h (what the control loop does with a commitment; a planner that begins the next
/// period itself does the same, dds/planner_pool.h).
DroneState FlyPeriod(const Dynamics& plant, DroneState x, std::span<const Vec3> accels, double h);
std::shared_ptr<const Dynamics> MakePredictionModel(const GameParams& game);

/// The setup of a run's planners (prediction model: MakePredictionModel). Throws InputError when the
/// algorithm is not registered.
PlannerSetup MakePlannerSetup(const GameParams& game, const SolverOptions& solver,
                              const Obstacles& obstacles, const ControlOptions& control);
/// The registered algorithm of control.algorithm; throws InputError when there is none.
const PlannerAlgorithm& AlgorithmOf(const ControlOptions& control);
/// Points of the predictions the drones of this config exchange: the algorithm's, or the
/// horizon's K+1.
int PredictionPoints(const ControlOptions& control, const GameParams& game);
/// The factory of drone planners of an algorithm for a setup.
PlannerHost::Factory PlannerFactory(const PlannerAlgorithm& algorithm, const PlannerSetup& setup);

class ControlLoop {
 public:
  /// The loop of a run whose planners are `pool`'s; `plant` integrates the drones (default:
  /// MakePlant()).
  ControlLoop(const Scenario& scenario, const GameParams& game, const SolverOptions& solver,
              const ControlOptions& control, const SimOptions& sim, const CommOptions& comm,
              PlannerPool* pool, std::shared_ptr<const Dynamics> plant = nullptr);
  ~ControlLoop();

  /// One control period; the observer (may be null) sees it before the plant moves.
  void Step(StepObserver* observer);
  int step() const { return s_; }
  int steps() const { return steps_; }
  bool done() const { return s_ >= steps_; }
  double time_s() const { return s_ * control_.period_s; }
  std::span<const DroneState> states() const { return states_; }
  const std::vector<bool>& lost_flags() const { return lost_; }
  const std::vector<LostDrone>& lost() const { return lost_events_; }
  const CommMedium& medium() const { return medium_; }
  const PlannerSetup& setup() const { return setup_; }
  const Schedule& schedule() const { return *schedule_; }
  /// The result so far (complete once every step ran); wall time is the caller's.
  RunResult Result() const;

 private:
  void DeclareLost(int i, const std::string& reason, const std::string& participant,
                   bool by_fault_model = false);
  const std::vector<Vec3>* Unseen(int i);
  Vec3 Fallback(int i, const DroneState& x) const;

  Scenario scenario_;
  GameParams game_;
  ControlOptions control_;
  int n_, steps_, sub_;
  PlannerSetup setup_;
  std::unique_ptr<Schedule> schedule_;
  PlannerPool* pool_;
  std::shared_ptr<const Dynamics> plant_;
  CommMedium medium_;
  Negotiation negotiation_;
  std::function<const std::vector<Vec3>*(int)> unseen_;
  int s_ = 0;
  std::vector<DroneState> states_, observed_;
  std::vector<bool> lost_, plays_;
  std::vector<LostDrone> lost_events_, lost_now_;
  std::vector<Vec3> last_accel_, accel_;
  std::vector<std::vector<Vec3>> fallback_predictions_;
  std::vector<int> fallback_predicted_at_;  // the step each was predicted at (-1: never)
  std::vector<const std::vector<Vec3>*> plans_;
  std::vector<double> drone_solve_s_;
};

}  // namespace dronegame
