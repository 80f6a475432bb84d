#pragma once
// The joint solve of the newton method (docs/method-notes.md item 12), written once for the
// in-process joint solve and the world process that drives distributed planners:
//
//   repeat (at most max_sweeps):
//     colour the neighbour graph of the current predictions (solver.colouring: greedy in id
//       order, or by saturation);
//     for each colour class in turn: its drones play best responses against the others' current
//       predictions (the classes before it this sweep already moved), in parallel; after the
//       first sweep only those whose last answer no longer holds (AnswersAlready);
//   until no best response of a sweep lowered its drone's J_i by more than kSweepStopRatio times
//   solver.tolerance;
//   then every drone's Nash gap against the final predictions: while sweeps are left (Gauss-
//   Seidel), in a round of its own, and while a drone's gap is above solver.tolerance the sweeps
//   resume (RunSweeps with resume) and the gaps are measured again; else at the stop
//   (planner.h Negotiation, GameSchedule).
//
// Drones of one colour are never neighbours, so their simultaneous best responses are
// Gauss-Seidel steps of the potential game (docs/method.md section 4b): without communication faults
// every best response lowers the potential Phi, and the sweeps descend it monotonically. Under
// faults each drone answers what it received (its views), as the paper scheme's drones do.
//
// Who plays is the caller's: SweepPlayers::Play is a parallel loop over AgentSolvers in one
// process, and a negotiation round over DDS in the world.

#include <span>
#include <vector>

#include "dronegame/core/comm.h"
#include "dronegame/core/cost.h"
#include "dronegame/core/parallel.h"
#include "dronegame/core/solver.h"
#include "dronegame/core/types.h"

namespace dronegame {

/// One best response's outcome, as a player reports it.
struct ResponseReport {
  int iterations = 0;
  double decrease = 0.0;  ///< J_i before minus after (>= 0)
  Termination termination = Termination::kConverged;
};

class SweepPlayers {
 public:
  virtual ~SweepPlayers() = default;
  /// Every drone of `members` plays its best response against neighbours[i]; out[i] gets its
  /// report. The predictions the schedule reads (SweepInputs::live) must show the new plans after.
  virtual void Play(std::span<const int> members,
                    const std::vector<std::vector<OpponentView>>& neighbours,
                    std::vector<ResponseReport>* out) = 0;
};

/// What the schedule reads.
struct SweepInputs {
  /// Each drone's current prediction; nullptr: the drone is not seen.
  std::span<const std::vector<Vec3>* const> live;
  /// Drones that play (the others keep their predictions and are seen as they are).
  const std::vector<bool>* plays = nullptr;
  /// What each drone knows of the others under communication faults; null: everyone live.
  const LinkViews* views = nullptr;
  /// Culling margin (the proximity cutoff) [m].
  double margin = 0.0;
  /// Spreads the neighbour queries over its threads (each drone's list is its own, so the
  /// lists do not depend on it); null: the caller's thread.
  ParallelFor* parallel = nullptr;
};

/// Colours the graph `neighbours` (ids ascending, symmetric) among the drones that play:
/// colour[i] is the smallest colour none of i's coloured neighbours has, the drones taken in
/// id order (kGreedy) or by saturation (kSaturation, solver.h); -1 where plays is false. Returns
/// the number of colours.
int ColourGraph(const std::vector<std::vector<int>>& neighbours, const std::vector<bool>& plays,
                std::vector<int>* colour, Colouring order);

/// Drones are neighbours when their predictions come within kNeighbourReach times the proximity
/// cutoff of each other at the same grid instant: every pair term beyond the cutoff is skipped
/// anyway, and the reach leaves room for the plans to move during a best response. Far tighter
/// than overlapping bounding boxes (a 5 s prediction's box is 5 m long), so the graph has far
/// fewer edges and colours.
inline constexpr double kNeighbourReach = 1.5;

/// The bounding boxes of a prediction's consecutive stretches of kStretchPoints instants (the
/// last one shorter): two predictions whose boxes of the same stretch are apart by more than a
/// reach have no instant of it within that reach, so the same-instant test skips it.
inline constexpr std::size_t kStretchPoints = 8;
void StretchBoxes(const std::vector<Vec3>& p, std::vector<Box>* out);

/// Candidate pairs by a uniform grid over the predictions' bounding boxes (not quadratic in the
/// drone count), then the same-instant distance test.
class NeighbourIndex {
 public:
  /// Indexes the predictions `live` (nullptr: not indexed) for reach `reach` [m]; `parallel`
  /// spreads the predictions' boxes over its threads (the index does not depend on it).
  void Build(std::span<const std::vector<Vec3>* const> live, double reach,
             ParallelFor* parallel = nullptr);
  /// Ids j != i of indexed predictions within reach of `p` at some grid instant, ascending.
  /// Safe to call from several threads at once. The indexed predictions must be as Build saw
  /// them (their stretch boxes are taken then; p itself, when it is i's indexed prediction).
  /// Both callers build an index and query it before anyone plays.
  void Query(int i, const std::vector<Vec3>& p, std::vector<int>* out) const;

 private:
  long long Key(int x, int y, int z) const;
  std::span<const std::vector<Vec3>* const> live_;
  double reach_ = 0.0, cell_ = 1.0;
  std::vector<Box> boxes_;
  std::vector<std::vector<Box>> stretches_;       // StretchBoxes of each indexed prediction
  std::vector<std::pair<long long, int>> cells_;  // (cell key, drone), sorted
  std::vector<int> oversize_;                       // boxes too large or far for the grid
};

/// The sweeps' candidates: every seen prediction within kCandidateReach times the cutoff of drone
/// i's at some instant (ids ascending), from the predictions when they were found (`start`: at
/// the start of a sweep, this period's or an earlier one's), and how far each prediction has
/// moved since (the largest change of a grid point; inf if a point is not finite). A drone j
/// that is no candidate of i can be within kNeighbourReach of it now only if the two moved by
/// more than the difference of the reaches together; where that is possible MemberNeighbours
/// asks the index instead, so the lists are exactly those of the same-instant test.
inline constexpr double kCandidateReach = 2.0;
struct Candidates {
  std::vector<std::vector<int>> lists;
  std::vector<double> moved;  ///< per drone [m]
  double most_moved = 0.0;    ///< the largest of moved
  double slack = 0.0;         ///< (kCandidateReach - kNeighbourReach) x cutoff [m]
  /// near[i][q]: lists[i][q] was within kNeighbourReach of i when they were found; changed[i]:
  /// i's prediction changed since (a carried period tests them again at its start). A pair
  /// neither of which changed needs no new test.
  std::vector<std::vector<char>> near;
  std::vector<char> changed;
  /// The predictions the lists were found with (empty: not seen then).
  std::vector<std::vector<Vec3>> start;
  /// Whether i may now be within kNeighbourReach of a drone its list does not hold.
  bool Stale(int i) const { return moved[i] + most_moved >= slack; }
  /// Whether the lists still hold every pair within kNeighbourReach: no two drones moved by
  /// more than the slack together.
  bool Hold() const { return 2.0 * most_moved < slack; }
  /// near[i] from the predictions now (empty unless i is seen and plays), for every drone, new
  /// candidates or carried ones. The test is symmetric: a pair of two such drones is tested
  /// once, from the drone of smaller id (the same answer from either side, to the bit).
  void TestNearAll(const SweepInputs& in);
};

/// The neighbour lists of the drones `members` only (the other lists are cleared), ids ascending:
/// without views every seen prediction within reach; with views (communication faults) each
/// view within reach (a live view of a drone that does not play is not seen).
void MemberNeighbours(const SweepInputs& in, std::span<const int> members,
                      std::vector<std::vector<OpponentView>>* out,
                      const Candidates* candidates = nullptr);

/// When each drone last played and last changed its prediction, in the order of the colour
/// classes played (1, 2, ...; 0: never), and whether its last best response converged.
struct SweepRecord {
  std::vector<int> played_at, changed_at;
  std::vector<char> converged;
  /// The neighbours (ids ascending) each drone's last best response played against.
  std::vector<std::vector<int>> played_with;
  /// The last sweep's candidates, kept up to date to its end (a Gauss-Seidel sweep only): the
  /// Nash gap's neighbour lists are taken from them, and the next period starts from them if
  /// the caller keeps the record (CarryCandidates).
  Candidates candidates;
  bool has_candidates = false;
  /// What a resumed RunSweeps continues from: the sweeps run this period, the order of the last
  /// class played, each drone's Newton iterations so far and its last best response's
  /// termination, and the predictions seen at the end (one seen differently since, a drone lost
  /// meanwhile, counts as changed).
  int sweeps = 0;
  int order = 0;
  std::vector<int> iterations;
  std::vector<Termination> last;
  std::vector<const std::vector<Vec3>*> seen;
};

/// At the start of a period's sweeps: whether the candidates `record` holds from an earlier
/// period still hold (has_candidates), by how far every seen prediction has moved from the one
/// they were found with (Candidates::moved; `near` is then of the predictions now). They do
/// while no two drones have moved by more than the slack together, the argument that keeps them
/// across sweeps: the lists are exactly those of new candidates. The record must be the same
/// caller's (its drones and margin); otherwise, or with no candidates, has_candidates is false.
void CarryCandidates(const SweepInputs& in, SweepRecord* record);

/// Whether drone i's last best response (converged) answered exactly these neighbours (ids
/// ascending), none of which changed its prediction after (or with) it: playing again would start
/// from a converged plan against the same predictions. Sweeps after the first play only the
/// drones for which this is false.
bool AnswersAlready(const SweepRecord& record, int i, std::span<const OpponentView> neighbours);

/// Which drones' Nash gaps need computing against the final neighbour lists: those whose last
/// best response did not converge, whose final list names a drone that response did not play
/// against, or that have a neighbour whose prediction changed after that
/// best response (or with it, in one class of a Jacobi sweep). The others answered the final
/// predictions already: their best response stopped at a Newton decrement below
/// kNewtonToleranceRatio * tolerance (or a final full step, or a stall its model put within the
/// tolerance), and their gap counts as 0. Without a record (the paper method), every drone that plays.
/// `parallel`: spreads the drones over its threads (null: the caller's).
void GapChecks(const SweepRecord* record, const std::vector<std::vector<OpponentView>>& lists,
               const std::vector<bool>& plays, std::vector<char>* check,
               ParallelFor* parallel = nullptr);

/// Runs the sweeps of one control period. Summary: sweeps, colours (of the last sweep),
/// iterations (the largest sum of a drone's Newton iterations), residual (the last sweep's
/// largest decrease), termination (converged when that was at most kSweepStopRatio times
/// solver.tolerance, else
/// max_iterations) and unconverged_drones (drones whose last best response did not converge).
/// resume: the same period's sweeps go on from *record (which must be the one an earlier call
/// of this period filled, with the same inputs) until max_sweeps sweeps in all; after the first
/// sweep only the drones whose last answer no longer holds play (AnswersAlready), as in any
/// later sweep. The summary is of all the period's sweeps.
SolveSummary RunSweeps(const SolverOptions& options, int max_sweeps, const SweepInputs& in,
                       SweepPlayers* players, SweepRecord* record = nullptr, bool resume = false);

/// The Nash gap into the summary: nash_gap = the largest of gaps over playing drones,
/// gap_unconverged_drones = those above tolerance; newton: the step is converged exactly when no
/// drone is above tolerance (the termination of the sweeps is replaced unless it diverged).
void RecordNashGap(std::span<const double> gaps, const std::vector<bool>& plays,
                   const SolverOptions& options, SolveSummary* s);

}  // namespace dronegame
