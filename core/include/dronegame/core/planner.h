#pragma once
// The planner seam: what a planning algorithm implements for one drone, and how the control loop
// (control_loop.h) drives the drones' planners, in one process or over DDS alike.
//
//   - DronePlanner: one drone's algorithm. A period starts from the drone's state (Begin), plays
//     the negotiation rounds the algorithm's schedule asks for, each against what the drone
//     received (Play), and ends with the plan the drone flies (Commit). The same object runs in
//     the in-process run and inside a planner process.
//   - PlannerHost: the planners of a set of drones (all of them in-process, a block of them in a
//     planner process), with each drone's solve time.
//   - PlannerPool: "the planners" as the control loop sees them. InMemoryPool (here) holds a
//     PlannerHost of every drone; the world's DDS pool (dds/planner_pool.h) sends each call to
//     the planner processes and collects their answers.
//   - Schedule: the algorithm's negotiation of one period on a pool (which drones play when,
//     against which predictions, when to stop), run where the clock is (in-process or the world).
//   - PlannerAlgorithm: a name (YAML key planner.algorithm) with the factories of the two; the
//     registry is planners.h.

#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "dronegame/core/comm.h"
#include "dronegame/core/desired_velocity.h"
#include "dronegame/core/dynamics.h"
#include "dronegame/core/obstacles.h"
#include "dronegame/core/params.h"
#include "dronegame/core/solver.h"
#include "dronegame/core/sweeps.h"
#include "dronegame/core/types.h"

namespace dronegame {

class ParallelFor;

/// planner.algorithm: orca (YAML section orca; core/planners/orca/).
struct OrcaOptions {
  double radius_m = 0.1;                  ///< each drone's radius: pairs keep 2 r apart
  double neighbor_dist_m = 3.0;           ///< neighbours farther than this are not considered
  int max_neighbors = 20;                 ///< the nearest ones at most
  double time_horizon_s = 5.0;            ///< collision-free for this long against neighbours
  double time_horizon_obstacles_s = 1.0;  ///< and this long against the ground and cylinders
  double max_speed_mps = 1.5;             ///< the speed sphere of the linear program
};

/// planner.algorithm: social_force (YAML section social_force; core/planners/social_force/): the
/// social force model of Helbing and Molnar 1995 in the circular exponential form of Helbing,
/// Farkas and Vicsek 2000 with the anisotropy lambda of Helbing's later papers:
/// a = (v_des - v) / tau + sum_j A exp((2r - d_ij) / B) w(phi) n_ij
/// + sum_obstacles A_o exp((r - d_o) / B_o) n_o, w(phi) = lambda + (1 - lambda)(1 + cos phi) / 2;
/// the velocity it leads to after the period is capped at max_speed_mps (Helbing and Molnar's
/// v_max, 1.3 times the desired speed there).
struct SocialForceOptions {
  double relaxation_time_s = 0.5;        ///< tau
  double strength_mps2 = 25.0;           ///< A (Helbing, Farkas and Vicsek 2000: 2000 N / 80 kg)
  double range_m = 0.08;                 ///< B (ibid.)
  double radius_m = 0.1;                 ///< r
  double anisotropy = 0.5;               ///< lambda in [0, 1]: 1 isotropic
  double obstacle_strength_mps2 = 5.0;   ///< A_o
  double obstacle_range_m = 0.1;         ///< B_o
  double neighbor_dist_m = 3.0;          ///< farther drones exert nothing
  double max_speed_mps = 1.3;            ///< v_max: the speed the period's acceleration may reach
};

/// Everything a planner of a run is built from (the same in every process of the run).
struct PlannerSetup {
  GameParams game;
  SolverOptions solver;
  Obstacles obstacles;
  /// Grid steps per control period: the warm start's shift from one period to the next.
  int shift = 1;
  /// Negotiation rounds per period (swarm.rounds): 0 exact, n >= 1 rounds.
  int rounds = 0;
  /// The prediction model the planners plan with.
  std::shared_ptr<const Dynamics> model;
  /// Grid steps of one control period (the reactive planners hold an acceleration that long).
  int period_steps = 1;
  OrcaOptions orca;
  SocialForceOptions social_force;
};

/// What the schedule asks of one round: a parameter of the algorithm's own (the paper's exact
/// joint iteration: its relaxation; 0 otherwise).
struct RoundRequest {
  double relaxation = 0.0;
  /// A gap check: each member's planner measures its Nash gap against its list (NashGap, the
  /// report's residual) and keeps its plan as it is.
  bool check = false;
};

/// What a drone's planner reports after a round.
struct RoundReport {
  bool answered = false;     ///< set by the pool: an answer arrived
  bool has_residual = false; ///< false for a roll-out without an iteration (Begin, Restart)
  double residual = 0.0;     ///< the algorithm's convergence measure of the round
  int iterations = 0;
  Termination termination = Termination::kConverged;
  bool clipped = false;      ///< reactive planners: the acceleration bound clipped the command
};

/// The plan a drone's planner commits to at the end of a period.
struct Commitment {
  bool answered = false;      ///< set by the pool: a commitment arrived
  std::vector<Vec3> a_world;  ///< the accelerations of the control period (one per grid step)
  std::vector<Vec3> p_world;  ///< the whole plan's positions (K+1): what others may hear
  bool fallback = false;      ///< the plan is the previous one shifted, not a new solution
  double solve_s = 0.0;       ///< time the planner spent on the drone this period [s]
  double nash_gap = 0.0;      ///< J_i(plan) - J_i(best response) when asked, else NaN
};

/// Why the plant cannot fly a commitment ("" when it can): none, not period_steps accelerations
/// and `points` (K+1) positions, or not finite. Such a plan is never flown: its drone is lost.
std::string Unusable(const Commitment& c, int period_steps, int points);

/// One drone's planning algorithm.
class DronePlanner {
 public:
  virtual ~DronePlanner() = default;
  /// Starts a control period from the drone's state; trajectory() is then its first prediction.
  virtual void Begin(const DroneState& x0, const DesiredVelocity& desired) = 0;
  /// One negotiation round against the opponents' predictions it received (ids ascending).
  virtual RoundReport Play(std::span<const OpponentView> opponents, const RoundRequest& request) = 0;
  /// Back to the Begin() prediction (a retry of a joint iteration).
  virtual void Restart() = 0;
  /// Ends the period: trajectory() becomes the plan flown and the next period's warm start. With
  /// joint_failed (the schedule's joint iteration failed), or when the plan is not usable, it is
  /// the previous plan shifted. Returns whether it fell back.
  virtual bool Commit(bool joint_failed) = 0;
  /// The plan's Nash gap against the opponents (J_i units), NaN without a cost; the plan stays
  /// as it is (a gap check round, or Stop's after the commitment).
  virtual double NashGap(std::span<const OpponentView> opponents) = 0;
  /// The current prediction and plan (K grid steps from the period's start).
  virtual const Trajectory& trajectory() const = 0;
  /// What the others are told of the drone in a round: its predicted positions, the horizon's
  /// K+1 by default (a reactive planner sends its state only: 2 points, PlannerAlgorithm
  /// prediction_points). The committed plan is always the whole trajectory().
  virtual std::span<const Vec3> prediction() const { return trajectory().p_world; }
  /// A copy in the same state, for a commitment made ahead of the stop (PlannerHost::
  /// CommitAhead). Its scratch space (none that a result depends on) may be empty.
  virtual std::unique_ptr<DronePlanner> Clone() const = 0;
  /// Takes the state of `other`, a planner of the same algorithm and setup (a copy made again),
  /// keeping its own scratch space.
  virtual void CopyStateFrom(const DronePlanner& other) = 0;
  /// This copy replaces `original`: the two swap their scratch spaces, so that the drone's
  /// planner goes on with the one it had.
  virtual void TakeScratch(DronePlanner& original) { (void)original; }
};

/// The planners of a set of drones, each timed.
class PlannerHost {
 public:
  using Factory = std::function<std::unique_ptr<DronePlanner>(int drone)>;
  /// Planners for drones [first, end), flying the desired velocities desired[i - first].
  PlannerHost(int first, int end, const Factory& make, std::span<const DesiredVelocity> desired);
  bool hosts(int drone) const { return drone >= first_ && drone < end(); }
  int first() const { return first_; }
  int end() const { return first_ + static_cast<int>(drones_.size()); }
  /// Whether the drone began this period (a drone of a crashed planner does not).
  bool active(int drone) const { return at(drone).active; }
  void SetDesired(int drone, const DesiredVelocity& desired) { at(drone).desired = desired; }
  void Begin(int drone, const DroneState& x0);
  /// The drone does not fly this period after all (a Begin() it had is void).
  void Deactivate(int drone) { at(drone).active = false; }
  /// The drone's round; with request.check its Nash gap instead (the residual; not timed, as
  /// Stop's is not), its plan unchanged.
  RoundReport Play(int drone, std::span<const OpponentView> opponents, const RoundRequest& request);
  /// Every active drone back to its Begin() prediction.
  void Restart();
  /// Commits the drone's plan (the first period_steps accelerations, all positions); with
  /// gap_opponents, its Nash gap against them (else NaN). The drone is inactive until its next
  /// Begin().
  Commitment Commit(int drone, bool joint_failed, int period_steps,
                    const std::span<const OpponentView>* gap_opponents);
  /// A commitment made ahead of the stop, for a stop that asks for nothing but the plan (no
  /// failed joint iteration, no Nash gap): the planner process answers each round with it, so
  /// that the world needs no stop message (docs/distributed.md "Stops folded into answers").
  /// Kept from one period to the next: its planner and buffers are reused.
  struct Ahead {
    bool made = false;                      ///< a commitment was made (CommitAhead) and holds
    std::unique_ptr<DronePlanner> planner;  ///< a copy that committed (and began, with begun)
    Commitment commitment;                  ///< what Commit(drone, false, ..., null) gives now
    bool begun = false;
    DroneState x0;         ///< with begun: the state the next period begins from
    double begin_s = 0.0;  ///< with begun: the begin's time (the next period's solve time so far)
  };
  /// Commit(drone, false, period_steps, nullptr) made on a copy of the drone's planner (into
  /// ahead's, reused: CopyStateFrom): the drone's own is not changed (it may play again, or the
  /// stop may come after all).
  void CommitAhead(int drone, int period_steps, Ahead* ahead) const;
  /// The copy begins the next period from x0 (as Begin would).
  void BeginAhead(int drone, const DroneState& x0, Ahead* ahead) const;
  /// The stop came as CommitAhead foresaw it: the drone's planner is now the copy, active when it
  /// began, exactly as after Commit(drone, false, ...) and, with begun, Begin(drone, x0); ahead
  /// keeps the planner it replaced (for the next copy) and is made no more.
  void Adopt(int drone, Ahead* ahead);
  const DronePlanner& planner(int drone) const { return *at(drone).planner; }
  DronePlanner& planner(int drone) { return *at(drone).planner; }

 private:
  struct Hosted {
    std::unique_ptr<DronePlanner> planner;
    DesiredVelocity desired;
    bool active = false;
    double solve_s = 0.0;
  };
  Hosted& at(int drone) { return drones_[drone - first_]; }
  const Hosted& at(int drone) const { return drones_[drone - first_]; }
  int first_;
  std::vector<Hosted> drones_;
};

/// How the period's negotiation ends.
struct StopRequest {
  /// The schedule's joint iteration failed: every drone falls back.
  bool joint_failed = false;
  /// Per drone: whether its Nash gap is wanted (the others answered the final predictions
  /// already, or the algorithm has no cost), and the neighbour lists to measure it against.
  const std::vector<char>* gap_check = nullptr;
  const std::vector<std::vector<OpponentView>>* gap_lists = nullptr;
};

/// A drone the pool could not reach (its planner did not answer in time).
struct PoolLoss {
  int drone = 0;
  std::string reason;
};

/// The planners of every drone, as the control loop and the schedules drive them. After each
/// call, report(i) / commitment(i) tell what drone i answered (answered = false: nothing came,
/// for instance from a drone that did not play or a planner that is gone) and prediction(i) is
/// its latest prediction. Drones whose planners stopped answering are returned by TakeLosses().
class PlannerPool {
 public:
  virtual ~PlannerPool() = default;
  /// A period begins: each drone that plays gets its state (the one its planner observes).
  virtual void Begin(int step, std::span<const DroneState> states,
                     const std::vector<bool>& plays) = 0;
  /// One round: each of `members` plays against neighbours[i].
  virtual void Play(std::span<const int> members,
                    const std::vector<std::vector<OpponentView>>& neighbours,
                    const RoundRequest& request) = 0;
  /// Every playing drone back to its Begin() prediction.
  virtual void Restart() = 0;
  /// The period's negotiation is over: every playing drone commits its plan.
  virtual void Stop(const StopRequest& request) = 0;
  virtual const RoundReport& report(int i) const = 0;
  virtual const Commitment& commitment(int i) const = 0;
  virtual const std::vector<Vec3>& prediction(int i) const = 0;
  virtual std::vector<PoolLoss> TakeLosses() = 0;
  /// Threads the negotiation may use for its own work between rounds (neighbour lists); null:
  /// none (the planners run elsewhere, or the caller's thread is all there is).
  virtual ParallelFor* parallel() { return nullptr; }
  /// Who runs drone i's planner (a DDS participant name; empty in this process).
  virtual std::string participant(int i) const {
    (void)i;
    return {};
  }
};

/// The planners in this process: every drone's, each round's members in parallel. As over DDS, a
/// drone's prediction is what it answered last: the members of a round read the predictions of
/// the round before, whatever order they play in.
class InMemoryPool final : public PlannerPool {
 public:
  InMemoryPool(const PlannerHost::Factory& make, std::span<const DesiredVelocity> desired,
               int period_steps, int threads);
  ~InMemoryPool() override;
  void Begin(int step, std::span<const DroneState> states, const std::vector<bool>& plays) override;
  void Play(std::span<const int> members, const std::vector<std::vector<OpponentView>>& neighbours,
            const RoundRequest& request) override;
  void Restart() override;
  void Stop(const StopRequest& request) override;
  const RoundReport& report(int i) const override { return reports_[i]; }
  const Commitment& commitment(int i) const override { return commitments_[i]; }
  const std::vector<Vec3>& prediction(int i) const override { return predictions_[i]; }
  std::vector<PoolLoss> TakeLosses() override { return {}; }
  ParallelFor* parallel() override { return pool_.get(); }
  PlannerHost& host() { return host_; }
  const PlannerHost& host() const { return host_; }

 private:
  PlannerHost host_;
  int period_steps_;
  std::vector<RoundReport> reports_;
  std::vector<Commitment> commitments_;
  std::vector<std::vector<Vec3>> predictions_;
  // A round's new predictions, copied on the pool's threads and swapped in after it (its
  // members still read the predictions of the round before meanwhile). So prediction(i)'s
  // buffer alternates between two: hold the vector across rounds, never its data().
  std::vector<std::vector<Vec3>> staged_;
  std::vector<int> active_;
  std::unique_ptr<ParallelFor> pool_;
  /// i's prediction into staged_[i] (on the thread that played i).
  void Stage(int i);
  /// The staged predictions of `drones` swapped in (after the round).
  void Publish(std::span<const int> drones);
};

class Schedule;

/// One period's negotiation on a pool, the same in-process and in the world: Begin, the
/// algorithm's rounds (Schedule), the Nash gap lists, the gap checks and the rounds they resume
/// (Schedule::ChecksBeforeStop, Resume), Stop; the summary. Schedules drive the
/// rounds through it, so that who plays and every drone's current prediction stay up to date as
/// drones answer or are lost.
class Negotiation {
 public:
  /// Commitments have period_steps accelerations and `points` (K+1) positions.
  Negotiation(PlannerPool* pool, const SolverOptions& options, int drones, double margin,
              int period_steps, int points);
  /// Runs one period. `plays`: the drones that play (others are lost or crashed); `views`: the
  /// fault model's (null: none); `unseen(i)`: the prediction the others see of a drone that does
  /// not play when there are no views (null: not seen).
  SolveSummary Run(Schedule* schedule, int step, std::span<const DroneState> states,
                   const std::vector<bool>& plays, const LinkViews* views,
                   const std::function<const std::vector<Vec3>*(int)>& unseen);
  /// Drones lost during the last Run(), in the order they were lost: those the pool lost, and
  /// those that committed a plan the plant cannot fly (none, the wrong size, not finite).
  const std::vector<PoolLoss>& losses() const { return losses_; }
  PlannerPool& pool() { return *pool_; }

  // For schedules.
  int size() const { return n_; }
  const std::vector<bool>& plays() const { return plays_; }
  int playing() const;
  /// Every playing drone's neighbours whose current position (the prediction's first point) is
  /// within `reach` [m] of its own: all others seen, or with the fault model its views, ids
  /// ascending (reactive planners).
  void NeighboursWithin(double reach, std::vector<std::vector<OpponentView>>* out);
  /// The inputs of the sweeps and the neighbour search, up to date.
  SweepInputs Inputs();
  void Play(std::span<const int> members, const std::vector<std::vector<OpponentView>>& neighbours,
            const RoundRequest& request);
  void Restart();
  /// Every playing drone's neighbours by bounding-box culling (FindNeighbourIds, CullViews).
  void BoxNeighbours(std::vector<std::vector<OpponentView>>* out);

 private:
  void Absorb();
  PlannerPool* pool_;
  SolverOptions options_;
  int n_;
  double margin_;
  int period_steps_, points_;
  std::vector<bool> plays_;
  const LinkViews* views_ = nullptr;
  const std::function<const std::vector<Vec3>*(int)>* unseen_ = nullptr;
  std::vector<const std::vector<Vec3>*> live_;
  std::vector<PoolLoss> losses_;
  std::vector<std::vector<OpponentView>> lists_;
  std::vector<std::vector<int>> ids_;
  std::vector<char> check_;
  std::vector<int> members_;
  std::vector<double> gaps_;
  std::vector<std::string> unusable_;  // why each drone's commitment cannot be flown ("": it can)
  SweepRecord record_;  // the schedule's, kept across periods (its candidates: CarryCandidates)
};

/// The sweeps' players (sweeps.h) of a negotiation: each colour class one round of it.
class NegotiationPlayers final : public SweepPlayers {
 public:
  explicit NegotiationPlayers(Negotiation* n) : n_(n) {}
  void Play(std::span<const int> members, const std::vector<std::vector<OpponentView>>& neighbours,
            std::vector<ResponseReport>* out) override;

 private:
  Negotiation* n_;
};

/// The negotiation of one period, the algorithm's own.
class Schedule {
 public:
  virtual ~Schedule() = default;
  /// Runs the rounds after Begin() and returns the summary so far; sets *joint_failed when every
  /// drone must fall back, and fills *record (when the algorithm keeps one) with who answered
  /// which predictions, so that the gap check can skip those that answered the final ones.
  virtual SolveSummary Negotiate(Negotiation* n, SweepRecord* record, bool* joint_failed) = 0;
  /// Whether the algorithm has a cost whose Nash gap ends each period.
  virtual bool MeasuresNashGap() const = 0;
  /// Whether Negotiate filled the record.
  virtual bool KeepsRecord() const { return false; }
  /// Whether a period's stop usually asks for nothing but the plans (no Nash gap measured by
  /// the stop, no failed joint iteration), so that planners elsewhere may commit ahead of it
  /// (dds/planner_pool.h ChainBegins). Asking wrongly costs work, never a result.
  virtual bool StopUsuallyBare() const { return !MeasuresNashGap(); }
  /// Whether the Nash gaps are measured in a check round of their own before Stop (else by Stop
  /// itself, a round less), so that Resume may run more rounds while a gap is above tolerance:
  /// asked after Negotiate and after each Resume, with the summary so far (its sweeps are the
  /// record's).
  virtual bool ChecksBeforeStop(const SolveSummary& s) const {
    (void)s;
    return false;
  }
  /// After a check round, with `gaps` per drone (0 where no check was needed) and `lost` (a
  /// drone was lost in the round: answers to its last prediction no longer hold): runs more
  /// rounds and updates *s when a playing drone's gap is above tolerance or a drone was lost, and
  /// the algorithm's budget allows; returns whether a prediction changed in them (then the gaps
  /// are checked again; else they stand as measured).
  virtual bool Resume(Negotiation* n, SweepRecord* record, std::span<const double> gaps, bool lost,
                      SolveSummary* s) {
    (void)n;
    (void)record;
    (void)gaps;
    (void)lost;
    (void)s;
    return false;
  }
  /// After Stop: the summary's last word, with the drones still playing.
  virtual void Finish(int playing, SolveSummary* s) const {
    (void)playing;
    (void)s;
  }
};

/// A planning algorithm as the registry (planners.h) knows it.
struct PlannerAlgorithm {
  std::string name;
  std::string summary;
  /// Points of the predictions its drones exchange (0: the horizon's K+1).
  int prediction_points = 0;
  std::function<std::unique_ptr<DronePlanner>(const PlannerSetup&, int drone)> make_planner;
  std::function<std::unique_ptr<Schedule>(const PlannerSetup&)> make_schedule;
  /// Whether a period's planning costs far more than its outputs (the metrics and the run's
  /// files), so that an in-process run observes each period on a thread of its own while the
  /// next is planned (core/step_pipeline.h). A reactive planner's period costs about what its
  /// outputs do: beside it, the observer would only take its share of the cores from the
  /// planning (2 cores: ORCA at 200 drones 8.4-10.9 against 5.2-6.4 us per drone-step of
  /// solver.csv's solve_s, the same run time). The outputs are the same either way.
  bool pipeline_outputs = false;
};

}  // namespace dronegame
