#pragma once
// The solvers of the game, split so that the distributed planner and the in-process reference
// share them:
//
//  - AgentSolver: one drone. With `solver.method: newton` (the default) its best response is the
//    second-order method of best_response.h on the drone's controls; with `paper` it is the
//    paper's relaxed co-state iteration of docs/method.md section 4: Forward() rolls the co-state guess
//    out into a predicted trajectory, BackwardRelax() runs the backward sweep against given
//    opponent predictions and relaxes the guess, BestResponse() iterates the two.
//  - JointSolver: the joint solve of one control instant. newton: Gauss-Seidel sweeps of best
//    responses over a colouring of the neighbour graph (sweeps.h), which descend the game's
//    potential; paper: the Jacobi iteration over all drones (exact mode) or rounds of local best
//    responses (practical mode).
//  - Every joint solve ends with the Nash gap of the committed plans (NashGap()): the same
//    convergence measure for every method.
//
// Divergence of the paper scheme (residual growth, inf or NaN) is detected and never reaches a
// plan: the joint solve retries from the warm start with halved relaxation, then falls back to the
// previous plan shifted. The acceleration bound is enforced inside the forward sweep (paper) or
// exactly by the best response's projection (newton).

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "dronegame/core/best_response.h"
#include "dronegame/core/comm.h"
#include "dronegame/core/cost.h"
#include "dronegame/core/desired_velocity.h"
#include "dronegame/core/dynamics.h"
#include "dronegame/core/obstacles.h"
#include "dronegame/core/parallel.h"
#include "dronegame/core/params.h"
#include "dronegame/core/types.h"

namespace dronegame {

/// The best response and joint solve (YAML key solver.method).
enum class SolverMethod {
  /// Second-order best responses (best_response.h) in Gauss-Seidel sweeps over a colouring of
  /// the neighbour graph (sweeps.h). The default.
  kNewton,
  /// The paper's relaxed co-state iteration (docs/method.md section 4).
  kPaper,
};
const char* ToString(SolverMethod m);

/// newton: the order of the best responses within a sweep (YAML key solver.schedule).
enum class SweepSchedule {
  /// Colour class after colour class (Gauss-Seidel): descends the potential. The default.
  kGaussSeidel,
  /// Every drone at once against the sweep's starting predictions (Jacobi), as the paper's
  /// practical mode: one negotiation round per sweep, no descent guarantee.
  kJacobi,
};
const char* ToString(SweepSchedule s);

/// newton, Gauss-Seidel: how the neighbour graph is coloured into the sweep's classes (YAML key
/// solver.colouring). Every colouring descends the potential; fewer colours are fewer classes
/// played one after the other (fewer negotiation rounds in a distributed run).
enum class Colouring {
  /// Greedy in id order (the smallest colour no neighbour of smaller id has). The default.
  kGreedy,
  /// Greedy in the order of saturation (Brelaz's DSATUR): next the drone whose neighbours already
  /// have the most distinct colours, then the one with most neighbours, then the smallest id.
  kSaturation,
};
const char* ToString(Colouring c);

struct SolverOptions {
  SolverMethod method = SolverMethod::kNewton;
  SweepSchedule schedule = SweepSchedule::kGaussSeidel;
  Colouring colouring = Colouring::kGreedy;
  /// newton: Gauss-Seidel sweeps per control instant at most in exact mode (swarm.rounds: exact);
  /// with rounds n, n sweeps at most. >= 1.
  int max_sweeps = 100;
  /// Relaxation a in (0, 1]: Lambda <- (1 - a) Lambda + a lambda. Small is stable and slow;
  /// the paper's scheme diverges for a >= 0.2 on the one-on-one case.
  double relaxation = 0.02;
  /// > 0. The Nash gap tolerance of every method, in units of the cost J_i (cost.h): a control
  /// instant is converged when its Nash gap is at most this. newton: sweeps stop once no drone's
  /// best response lowered its J_i by more than this, and each best response runs to a Newton
  /// decrement of kNewtonToleranceRatio times it (sweeps: kSweepStopRatio). paper: the iteration also stops when
  /// max |Lambda - lambda| (any grid point, any component) is below this.
  double tolerance = 1e-6;
  /// paper: iterations per attempt; newton: Newton iterations per best response. >= 1.
  int max_iterations = 200;
  /// Start each control instant from the previous solution shifted by the control period.
  bool warm_start = true;
  /// Diverged when the residual exceeds this multiple of the smallest residual seen, > 1.
  double divergence_ratio = 1e4;
  /// Attempts after a divergence, each with half the relaxation, >= 0.
  int retries = 2;
  /// Adaptive relaxation: after an iteration that lowered the residual, a grows by 10% (up to
  /// max_relaxation); after one that raised it, a halves (down to relaxation / 16). Reaches the
  /// same fixed point in far fewer iterations when the map is contractive; off reproduces the
  /// paper's fixed-a scheme exactly.
  bool adaptive_relaxation = false;
  /// Threads of the joint solve (drones are split over them; results do not depend on it), >= 1.
  int threads = 1;
  /// Upper bound of the adaptive relaxation, in [relaxation, 1] (checked when adaptive).
  double max_relaxation = 0.5;

  bool IsValid(std::string* why) const;
};

/// A newton best response runs to a Newton decrement of this times solver.tolerance: its own
/// gap is then about that (the decrement is the gap's second-order estimate), well below the
/// tolerance the Nash gap check holds every drone to. 1e-2 until 2026-12-17: 16-24% more CPU
/// for iterations that only confirmed a plan (docs/performance.md).
inline constexpr double kNewtonToleranceRatio = 1e-1;
/// newton: the sweeps stop once no best response of a sweep lowered its J_i by more than this
/// times solver.tolerance (the drones played later in the sweep moved after the earlier ones
/// answered, so the committed plans' gap can exceed the last sweep's largest decrease).
inline constexpr double kSweepStopRatio = 0.25;

enum class Termination { kConverged, kMaxIterations, kDiverged };
const char* ToString(Termination t);
/// The worse of two: diverged, then max_iterations, then converged.
Termination Worse(Termination a, Termination b);

struct SolveSummary {
  Termination termination = Termination::kMaxIterations;
  int iterations = 0;          ///< all iterations, over all attempts
  int attempts = 0;            ///< 1 + retries used
  double residual = 0.0;       ///< final residual of the last attempt (finite, or +inf if diverged)
  double relaxation = 0.0;     ///< relaxation of the last attempt
  bool fallback = false;       ///< the plan is the previous plan shifted, not a new solution
  double seconds = 0.0;        ///< wall time, reported only
  /// Drones whose last best response of the period hit max_iterations / diverged (practical
  /// mode); in exact mode all active drones share the joint outcome.
  int unconverged_drones = 0;
  int diverged_drones = 0;
  /// Per-drone solve time of the period [s] (wall time, reported only): the largest and the mean
  /// over the drones' best responses (practical mode; NaN in exact mode, one joint solve).
  double max_drone_solve_s = std::nan("");
  double mean_drone_solve_s = std::nan("");
  /// The Nash gap of the committed plans: the largest over playing drones of J_i(plan) -
  /// J_i(best response to the others' last negotiated predictions), >= 0, in units of J_i; NaN
  /// when no drone plays. Drones above solver.tolerance: gap_unconverged_drones.
  double nash_gap = std::nan("");
  int gap_unconverged_drones = 0;
  /// newton: Gauss-Seidel sweeps run and colours of the last sweep's neighbour graph (0: paper).
  int sweeps = 0;
  int colours = 0;
  /// newton: how often a gap check found a drone above tolerance and the sweeps went on.
  int resumes = 0;
  /// orca, social_force: drones whose command the acceleration bound clipped (0: game).
  int clipped_drones = 0;
};

/// The attempt logic of an iterative solve, apart from the iteration itself, so that the joint
/// solve in one process and the world process coordinating distributed planners (issue 3) make
/// the very same decisions from the same residuals. Usage:
///   IterationControl c(options);
///   for (;;) { r = iterate(c.relaxation()); a = c.Record(r); if stop: break; if restart: ... }
class IterationControl {
 public:
  enum class Action { kContinue, kRestart, kStop };
  explicit IterationControl(const SolverOptions& options);
  /// The relaxation the next iteration uses.
  double relaxation() const { return a_it_; }
  /// Records one iteration's residual (the max over drones; inf when anything was not finite).
  /// kRestart: restore the starting guess and begin the next attempt (relaxation halved).
  /// kStop: summary() is final (converged, max_iterations, or diverged with no retry left).
  Action Record(double residual);
  const SolveSummary& summary() const { return s_; }

 private:
  void BeginAttempt();
  SolverOptions options_;
  SolveSummary s_;
  int attempt_ = 0;
  int it_ = 0;  // iterations of the current attempt
  double a_ = 0.0, a_it_ = 0.0, best_ = 0.0, prev_ = 0.0;
};

/// The joint residual of drones' residuals: the largest, or +inf once any is not finite.
inline double CombineResidual(double acc, double r) {
  return std::isfinite(r) ? std::max(acc, r) : std::numeric_limits<double>::infinity();
}

/// Exact mode: the joint outcome is every active drone's (SolveSummary::unconverged_drones).
inline void ShareJointOutcome(int active, SolveSummary* s) {
  s->unconverged_drones = s->termination == Termination::kMaxIterations ? active : 0;
  s->diverged_drones = s->termination == Termination::kDiverged ? active : 0;
}

/// The summary of a control period in the practical mode (rounds of local best responses),
/// shared by JointSolver::SolveRounds and the world process: iterations = the largest sum of a
/// drone's local iterations, residual = the joint residual of the last round that reported,
/// termination = the worst over all rounds, attempts = 1. Fallback and time are the caller's.
class RoundsSummary {
 public:
  RoundsSummary(int drones, double relaxation);
  void BeginRound() { first_in_round_ = true; }
  void Add(int drone, int iterations, double residual, Termination termination);
  const SolveSummary& summary() const { return s_; }

 private:
  std::vector<int> iterations_;
  std::vector<int> last_;  // termination of each drone's last best response, -1 before any
  SolveSummary s_;
  bool first_in_round_ = true;
};

/// The backward sweep alone: the co-states of `traj` (states and controls) against the opponents,
/// i.e. the exact gradient of the discrete cost J (cost.h): dJ/du_k = h w_k u_k + B^T lambda_k and
/// dJ/dx_0 = (df/dx)^T lambda_0.
void BackwardSweep(const RunningCost& cost, const Dynamics& model, const DesiredVelocity& desired,
                   const Trajectory& traj, std::span<const OpponentView> opponents, Costates* out);

class AgentSolver {
 public:
  AgentSolver(const GameParams& game, const Obstacles& obstacles,
              std::shared_ptr<const Dynamics> model, SolverMethod method = SolverMethod::kPaper);
  /// A copy in the same state (plan, warm start, co-states), with a workspace of its own that
  /// holds nothing yet: a copy that replaces its original takes the original's (TakeWorkspace).
  AgentSolver(const AgentSolver& other);
  AgentSolver(AgentSolver&&) = default;
  AgentSolver& operator=(const AgentSolver&) = delete;
  /// Takes other's state (as the copy constructor; `other` is of the same method and horizon),
  /// keeping this one's workspace; allocates nothing once this one has held a state.
  void CopyStateFrom(const AgentSolver& other);
  /// Swaps the newton workspace with `other`'s (scratch only: no state a result depends on).
  void TakeWorkspace(AgentSolver& other) { std::swap(newton_, other.newton_); }

  /// Starts a control instant from x0. With warm, the co-states (paper) or controls (newton) of
  /// the last Accept()ed plan are shifted by `shift` grid steps (the control period over h) and
  /// padded with zeros; otherwise they start at zero.
  void Begin(const DroneState& x0, const DesiredVelocity& desired, bool warm, int shift);
  /// Restores the co-state guess Begin() set (for a retry).
  void Restart();
  /// Rolls the current guess out into the predicted trajectory.
  void Forward();
  /// paper only: backward sweep along the current trajectory against the opponents' predictions,
  /// then relaxation. Returns max |Lambda - lambda| before the update (inf if anything is not
  /// finite).
  double BackwardRelax(std::span<const OpponentView> opponents, double relaxation);
  /// The best response against fixed opponents. paper: iterates Forward/BackwardRelax and ends
  /// with Forward() so the trajectory matches the co-states; falls back to the Begin() guess if it
  /// diverges. newton: the second-order solve from the current controls; residual = the decrease
  /// of J_i it achieved (>= 0), termination converged when its Newton decrement fell below
  /// kNewtonToleranceRatio * options.tolerance (or a final full step), or when it stalled (no
  /// step lowered J_i) with its model predicting at most options.tolerance; else max_iterations.
  SolveSummary BestResponse(std::span<const OpponentView> opponents, const SolverOptions& options);
  /// This drone's Nash gap against the opponents: J_i(current plan) - J_i(the best response a
  /// Newton descent from it finds), >= 0 (a local figure; docs/method-notes.md item 12); a
  /// descent that stalls with its model predicting more than options.tolerance adds that
  /// prediction (an estimate, not a bound). The plan is not changed.
  double NashGap(std::span<const OpponentView> opponents, const SolverOptions& options);
  /// J_i of the current plan against the opponents (desired velocity at the plan's positions).
  double Cost(std::span<const OpponentView> opponents);
  /// The current guess becomes the warm start of the next control instant.
  void Accept();
  /// Reverts to the Begin() guess (the previous plan shifted) and rolls it out.
  void Fallback();
  /// Ends a control instant's iteration: rolls the guess out; if the trajectory is not finite,
  /// falls back (returns false).
  bool FinishOrFallback();
  /// The same without the roll-out, for a trajectory that is the current guess's already.
  bool KeepOrFallback();

  bool TrajectoryFinite() const;
  const Trajectory& trajectory() const { return traj_; }
  const Costates& costates() const { return guess_; }
  SolverMethod method() const { return method_; }
  const DroneState& initial_state() const { return x0_; }
  const DesiredVelocity& desired() const { return desired_; }
  const RunningCost& cost() const { return cost_; }
  int steps() const { return steps_; }

 private:
  std::shared_ptr<const Dynamics> model_;
  SolverMethod method_;
  RunningCost cost_;
  int steps_;
  // newton: the controls, at Begin(), last accepted; scratch for NashGap; the solver.
  std::vector<Vec3> u_, u_start_, u_accepted_, u_scratch_;
  std::unique_ptr<NewtonBestResponse> newton_;
  DroneState x0_;
  DesiredVelocity desired_;
  Costates guess_;     // Lambda
  Costates start_;     // Lambda at Begin()
  Costates accepted_;  // last accepted, for the warm start
  Costates sweep_;     // lambda of the last backward sweep
  bool has_accepted_ = false;
  Trajectory traj_;
};

/// The neighbour culling of the joint solve, shared with the world process that relays
/// predictions: for each drone i with positions, the drones j != i whose trajectory bounding
/// boxes, inflated by `margin` (the proximity cutoff), overlap; ids ascending. A null entry takes
/// no part (and gets an empty list).
void FindNeighbourIds(std::span<const std::vector<Vec3>* const> positions, double margin,
                      std::vector<std::vector<int>>* out);

/// The culling under the communication fault model, shared with the world process: for each
/// drone i that plays, its views (live ones resolved to live[j]) whose bounding boxes, inflated
/// by `margin`, overlap i's own trajectory box; in the views' (ascending id) order. A drone that
/// does not play gets an empty list and is never seen live.
void CullViews(std::span<const std::vector<Vec3>* const> live, const LinkViews& views,
               const std::vector<bool>& plays, double margin,
               std::vector<std::vector<OpponentView>>* out);

/// Optional inputs of a joint solve under communication faults (comm.h).
struct SolveContext {
  /// What each drone knows of the others; null: every drone sees every other live.
  const LinkViews* views = nullptr;
  /// Drones that play; null: all. An inactive drone (a crashed planner) neither plans nor
  /// counts in the residual, and its agent is left as it was.
  const std::vector<bool>* active = nullptr;
};

/// The joint solve of one control instant for drones in one process: the game's planners
/// (planner.algorithm: game) in an InMemoryPool, negotiated by their schedule (planner.h), as the
/// control loop runs them. For tests, benchmarks and tools; a run uses the control loop.
class JointSolver {
 public:
  JointSolver(const GameParams& game, const SolverOptions& options, const Obstacles& obstacles,
              int num_drones);
  ~JointSolver();
  JointSolver(const JointSolver&) = delete;
  JointSolver& operator=(const JointSolver&) = delete;

  /// Solves the game for one control instant (exact mode: swarm.rounds exact). `shift` is the
  /// warm-start shift in grid steps; one solver keeps one shift and one mode.
  SolveSummary Solve(std::span<const DroneState> states, std::span<const DesiredVelocity> desired,
                     int shift, const SolveContext& context = {});
  /// The practical mode: `rounds` (>= 1) rounds of best responses (paper: each against the
  /// others' predictions of the round before; newton: at most `rounds` sweeps).
  SolveSummary SolveRounds(std::span<const DroneState> states,
                           std::span<const DesiredVelocity> desired, int shift, int rounds,
                           const SolveContext& context = {});

  int size() const { return num_drones_; }
  const AgentSolver& agent(int i) const;

 private:
  struct Impl;
  SolveSummary Run(std::span<const DroneState> states, std::span<const DesiredVelocity> desired,
                   int shift, int rounds, const SolveContext& context);
  GameParams game_;
  SolverOptions options_;
  Obstacles obstacles_;
  int num_drones_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dronegame
