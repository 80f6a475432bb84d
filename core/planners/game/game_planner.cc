#include "game_planner.h"

#include <cmath>

#include "dronegame/core/error.h"

namespace dronegame {

GamePlanner::GamePlanner(const PlannerSetup& setup)
    : agent_(setup.game, setup.obstacles, setup.model, setup.solver.method),
      options_(setup.solver),
      shift_(setup.shift),
      paper_exact_(setup.solver.method == SolverMethod::kPaper && setup.rounds == 0) {}

void GamePlanner::Begin(const DroneState& x0, const DesiredVelocity& desired) {
  fell_back_ = false;
  agent_.Begin(x0, desired, options_.warm_start, shift_);
  agent_.Forward();
}

RoundReport GamePlanner::Play(std::span<const OpponentView> opponents, const RoundRequest& request) {
  RoundReport r;
  r.has_residual = true;
  if (paper_exact_) {
    // One iteration of the joint solve: backward sweep, relaxation, roll-out.
    r.residual = agent_.BackwardRelax(opponents, request.relaxation);
    agent_.Forward();
    r.iterations = 1;
    return r;
  }
  const SolveSummary s = agent_.BestResponse(opponents, options_);
  fell_back_ = s.fallback;
  r.residual = s.residual;
  r.iterations = s.iterations;
  r.termination = s.termination;
  return r;
}

void GamePlanner::Restart() {
  agent_.Restart();
  agent_.Forward();
}

bool GamePlanner::Commit(bool joint_failed) {
  bool fallback = true;
  if (joint_failed) {
    agent_.Fallback();  // the paper's joint iteration diverged: every drone's previous plan
  } else {
    fallback = !agent_.FinishOrFallback() || fell_back_;
  }
  agent_.Accept();
  return fallback;
}

void GamePlanner::CopyStateFrom(const DronePlanner& other) {
  const auto* o = dynamic_cast<const GamePlanner*>(&other);
  DG_CHECK(o != nullptr, "a game planner copies another algorithm's");
  agent_.CopyStateFrom(o->agent_);
  options_ = o->options_;
  shift_ = o->shift_;
  paper_exact_ = o->paper_exact_;
  fell_back_ = o->fell_back_;
}

void GamePlanner::TakeScratch(DronePlanner& original) {
  auto* o = dynamic_cast<GamePlanner*>(&original);
  DG_CHECK(o != nullptr, "a game planner replaces another algorithm's");
  agent_.TakeWorkspace(o->agent_);
}

double GamePlanner::NashGap(std::span<const OpponentView> opponents) {
  return agent_.NashGap(opponents, options_);
}

GameSchedule::GameSchedule(const PlannerSetup& setup)
    : options_(setup.solver), rounds_(setup.rounds) {}

int GameSchedule::SweepBudget() const { return rounds_ == 0 ? options_.max_sweeps : rounds_; }

bool GameSchedule::ChecksBeforeStop(const SolveSummary& s) const {
  return options_.method == SolverMethod::kNewton &&
         options_.schedule == SweepSchedule::kGaussSeidel &&
         s.termination != Termination::kDiverged && s.sweeps < SweepBudget();
}

bool GameSchedule::Resume(Negotiation* n, SweepRecord* record, std::span<const double> gaps,
                          bool lost, SolveSummary* s) {
  if (!ChecksBeforeStop(*s)) return false;
  bool above = lost;
  for (int i = 0; i < n->size(); ++i) {
    if (!n->plays()[i] || gaps[i] <= options_.tolerance) continue;
    above = true;
    record->converged[i] = 0;  // it plays again, whatever its last best response reported
  }
  if (!above) return false;
  NegotiationPlayers players(n);
  const int order = record->order;
  *s = RunSweeps(options_, SweepBudget(), n->Inputs(), &players, record, /*resume=*/true);
  // Whether a prediction changed (or a drone was seen anew): else the gaps stand as measured.
  for (int i = 0; i < n->size(); ++i) {
    if (record->changed_at[i] > order) return true;
  }
  return false;
}

SolveSummary GameSchedule::Negotiate(Negotiation* n, SweepRecord* record, bool* joint_failed) {
  const bool exact = rounds_ == 0;
  *joint_failed = false;
  if (options_.method == SolverMethod::kNewton) {
    NegotiationPlayers players(n);
    return RunSweeps(options_, SweepBudget(), n->Inputs(), &players, record);
  }
  IterationControl control(options_);
  RoundsSummary practical(n->size(), options_.relaxation);
  Termination termination = Termination::kConverged;
  for (int round = 0;;) {
    // What the last round's answers say.
    const std::vector<bool>& plays = n->plays();
    IterationControl::Action action = IterationControl::Action::kContinue;
    if (exact) {
      bool any = false;
      double r = 0.0;
      for (int i = 0; i < n->size(); ++i) {
        const RoundReport& rep = n->pool().report(i);
        if (!plays[i] || !rep.answered || !rep.has_residual) continue;
        any = true;
        r = CombineResidual(r, rep.residual);
      }
      if (any) action = control.Record(r);
      termination = control.summary().termination;
    } else {
      practical.BeginRound();
      for (int i = 0; i < n->size(); ++i) {
        const RoundReport& rep = n->pool().report(i);
        if (!plays[i] || !rep.answered || !rep.has_residual) continue;
        practical.Add(i, rep.iterations, rep.residual, rep.termination);
      }
      if (round >= rounds_) action = IterationControl::Action::kStop;
      termination = practical.summary().termination;
    }
    if (action == IterationControl::Action::kStop || n->playing() == 0) break;
    ++round;
    if (action == IterationControl::Action::kRestart) {
      n->Restart();
      continue;
    }
    // Every playing drone answers the others' predictions of the round before.
    n->BoxNeighbours(&lists_);
    members_.clear();
    for (int i = 0; i < n->size(); ++i) {
      if (plays[i]) members_.push_back(i);
    }
    n->Play(members_, lists_, {exact ? control.relaxation() : 0.0});
  }
  *joint_failed = exact && termination == Termination::kDiverged;
  return exact ? control.summary() : practical.summary();
}

void GameSchedule::Finish(int playing, SolveSummary* s) const {
  // The paper's exact mode: one joint iteration, every playing drone shares its outcome.
  if (options_.method == SolverMethod::kPaper && rounds_ == 0) ShareJointOutcome(playing, s);
}

}  // namespace dronegame
