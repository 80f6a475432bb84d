#pragma once
// The game's planner (planner.algorithm: game): each drone's best response of the differential
// game (solver.h AgentSolver), negotiated as solver.method says:
//   - newton: Gauss-Seidel sweeps over a colouring of the neighbour graph (sweeps.h);
//   - paper, swarm.rounds: exact: the paper's joint relaxed iteration, one round per iteration,
//     with restarts at halved relaxation after a divergence (IterationControl);
//   - paper, swarm.rounds: n: n rounds of whole local best responses (RoundsSummary).

#include <memory>
#include <span>

#include "dronegame/core/planner.h"
#include "dronegame/core/solver.h"

namespace dronegame {

class GamePlanner final : public DronePlanner {
 public:
  explicit GamePlanner(const PlannerSetup& setup);
  void Begin(const DroneState& x0, const DesiredVelocity& desired) override;
  RoundReport Play(std::span<const OpponentView> opponents, const RoundRequest& request) override;
  void Restart() override;
  bool Commit(bool joint_failed) override;
  double NashGap(std::span<const OpponentView> opponents) override;
  const Trajectory& trajectory() const override { return agent_.trajectory(); }
  const AgentSolver& agent() const { return agent_; }
  std::unique_ptr<DronePlanner> Clone() const override { return std::make_unique<GamePlanner>(*this); }
  void CopyStateFrom(const DronePlanner& other) override;
  void TakeScratch(DronePlanner& original) override;

 private:
  AgentSolver agent_;
  SolverOptions options_;
  int shift_;
  bool paper_exact_;        // one round = one iteration of the paper's joint iteration
  bool fell_back_ = false;  // the last best response of the period fell back
};

class GameSchedule final : public Schedule {
 public:
  explicit GameSchedule(const PlannerSetup& setup);
  SolveSummary Negotiate(Negotiation* n, SweepRecord* record, bool* joint_failed) override;
  bool MeasuresNashGap() const override { return true; }
  bool KeepsRecord() const override { return options_.method == SolverMethod::kNewton; }
  /// newton, Gauss-Seidel: the gaps are measured in check rounds unless the budget is spent
  /// (always, with a budget of one sweep: swarm.rounds 1, solver.max_sweeps 1).
  bool StopUsuallyBare() const override {
    return options_.method == SolverMethod::kNewton && options_.schedule == SweepSchedule::kGaussSeidel &&
           SweepBudget() > 1;
  }
  /// newton, Gauss-Seidel: the sweeps go on while a drone's gap is above tolerance, within their
  /// budget (with the budget spent or a divergence, and with the Jacobi schedule, which has no
  /// descent to go on with, Stop measures the gaps).
  bool ChecksBeforeStop(const SolveSummary& s) const override;
  bool Resume(Negotiation* n, SweepRecord* record, std::span<const double> gaps, bool lost,
              SolveSummary* s) override;
  void Finish(int playing, SolveSummary* s) const override;

 private:
  int SweepBudget() const;
  SolverOptions options_;
  int rounds_;
  std::vector<std::vector<OpponentView>> lists_;
  std::vector<int> members_;
};

}  // namespace dronegame
