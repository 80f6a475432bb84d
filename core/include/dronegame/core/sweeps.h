#pragma once
// The joint solve of the newton method (docs/method-notes.md item 12), written once for the
// in-process joint solve and the world process that drives distributed planners:
//
//   repeat (at most max_sweeps):
//     colour the neighbour graph of the current predictions (greedy, in id order);
//     for each colour class in turn: its drones play best responses against the others' current
//       predictions (the classes before it this sweep already moved), in parallel;
//   until no best response of a sweep lowered its drone's J_i by more than solver.tolerance;
//   then every drone's Nash gap against the final predictions.
//
// Drones of one colour are never neighbours, so their simultaneous best responses are
// Gauss-Seidel steps of the potential game (method.md section 4b): without communication faults
// every best response lowers the potential Phi, and the sweeps descend it monotonically. Under
// faults each drone answers what it received (its views), as the paper scheme's drones do.
//
// Who plays is the caller's: SweepPlayers::Play is a parallel loop over AgentSolvers in one
// process, and a negotiation round over DDS in the world.

#include <span>
#include <vector>

#include "dronegame/core/comm.h"
#include "dronegame/core/cost.h"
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
};

/// Greedy colouring in id order of the graph `neighbours` (ids ascending, symmetric): colour[i]
/// is the smallest not taken by a neighbour of smaller id; -1 where plays is false. Returns the
/// number of colours.
int ColourGraph(const std::vector<std::vector<int>>& neighbours, const std::vector<bool>& plays,
                std::vector<int>* colour);

/// The neighbour lists of the drones `members` only (the other lists are cleared), culled as the
/// joint solve culls (FindNeighbourIds without views, CullViews with them), ids ascending.
void MemberNeighbours(const SweepInputs& in, std::span<const int> members,
                      std::vector<std::vector<OpponentView>>* out);

/// Runs the sweeps of one control period. Summary: sweeps, colours (of the last sweep),
/// iterations (the largest sum of a drone's Newton iterations), residual (the last sweep's
/// largest decrease), termination (converged when that was at most solver.tolerance, else
/// max_iterations) and unconverged_drones (drones whose last best response did not converge).
SolveSummary RunSweeps(const SolverOptions& options, int max_sweeps, const SweepInputs& in,
                       SweepPlayers* players);

/// The Nash gap into the summary: nash_gap = the largest of gaps over playing drones,
/// gap_unconverged_drones = those above tolerance; newton: the step is converged exactly when no
/// drone is above tolerance (the termination of the sweeps is replaced unless it diverged).
void RecordNashGap(std::span<const double> gaps, const std::vector<bool>& plays,
                   const SolverOptions& options, SolveSummary* s);

}  // namespace dronegame
