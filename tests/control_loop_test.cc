// The control loop (core/control_loop.h) with fake planner pools, no DDS: planners that never
// answer, answer NaN, answer for a drone that does not play, or crash mid-run; a pool that copies
// every prediction as the DDS pool does; the toy second algorithm through the seam.
#include "dronegame/core/control_loop.h"

#include <functional>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "dronegame/core/error.h"
#include "dronegame/core/planners.h"
#include "dronegame/core/simulation.h"
#include "forwarding_pool.h"

namespace dronegame {
namespace {

struct LoopCase {
  GameParams game;
  SolverOptions solver;
  ControlOptions control;
  SimOptions sim;
  Scenario scenario;
  LoopCase() {
    game.accel_max_mps2 = 5.0;
    sim.duration_s = 2.0;
    ScenarioSpec s;
    s.kind = ScenarioKind::kHeadOn;
    s.drones = 6;
    s.seed = 3;
    s.min_separation_m = 0.3;
    scenario = MakeScenario(s, GameParams{});
    for (DroneSetup& d : scenario.drones) d.initial.p_world.x() *= 0.3;  // close enough to interact
  }
  std::vector<DesiredVelocity> Desired() const {
    std::vector<DesiredVelocity> d;
    for (const DroneSetup& x : scenario.drones) d.push_back(x.desired);
    return d;
  }
};

/// The in-memory planners with faults injected, as a pool of remote planners would show them.
class FaultyPool final : public ForwardingPool {
 public:
  FaultyPool(const LoopCase& s, const ControlOptions& control)
      : FaultyPool(MakePlannerSetup(s.game, s.solver, s.scenario.obstacles, control), s, control) {}
  /// The planner of `drone` stops answering from `step` on (never: step 0).
  void Silence(int drone, int step) { silent_ = drone, silent_from_ = step; }
  /// `drone` commits a NaN acceleration from `step` on.
  void CommitNaN(int drone, int step) { nan_ = drone, nan_from_ = step; }
  /// A plan for `drone` arrives at every stop, whether it plays or not.
  void Forge(int drone) { forged_ = drone; }
  /// The planners of `drones` stop answering in the first round of step `step` (mid-negotiation,
  /// as a planner process that dies between two colour classes).
  void LoseInPlay(std::vector<int> drones, int step) { lose_in_play_ = std::move(drones), lose_at_ = step; }

  void Begin(int step, std::span<const DroneState> states, const std::vector<bool>& plays) override {
    step_ = step;
    ForwardingPool::Begin(step, states, plays);
    if (silent_ >= 0 && step >= silent_from_ && plays[silent_] && !reported_) {
      AddLoss(silent_, "never answered");
      reported_ = true;
    }
  }
  void Play(std::span<const int> members, const std::vector<std::vector<OpponentView>>& neighbours,
            const RoundRequest& request) override {
    ForwardingPool::Play(members, neighbours, request);
    if (step_ == lose_at_) {
      for (int i : lose_in_play_) AddLoss(i, "died mid-negotiation");
      lose_in_play_.clear();
    }
  }
  void Stop(const StopRequest& request) override {
    ForwardingPool::Stop(request);
    for (std::size_t i = 0; i < commitments_.size(); ++i) commitments_[i] = inner().commitment(static_cast<int>(i));
    if (nan_ >= 0 && step_ >= nan_from_) commitments_[nan_].a_world[0].x() = std::nan("");
    if (forged_ >= 0) {
      Commitment& c = commitments_[forged_];
      c.answered = true;
      c.a_world.assign(setup_.shift, Vec3(4.0, 0.0, 0.0));
      c.p_world.assign(setup_.game.steps() + 1, Vec3::Zero());
    }
  }
  const Commitment& commitment(int i) const override { return commitments_[i]; }
  std::string participant(int i) const override { return "fake-" + std::to_string(i); }

 private:
  FaultyPool(PlannerSetup setup, const LoopCase& s, const ControlOptions& control)
      : ForwardingPool(PlannerFactory(AlgorithmOf(control), setup), s.Desired(),
                       SubstepsPerPeriod(control, s.game), 1),
        setup_(std::move(setup)),
        commitments_(s.scenario.drones.size()) {}
  PlannerSetup setup_;
  int silent_ = -1, silent_from_ = 0, nan_ = -1, nan_from_ = 0, forged_ = -1, step_ = 0;
  std::vector<int> lose_in_play_;
  int lose_at_ = -1;
  bool reported_ = false;
  std::vector<Commitment> commitments_;
};

class Trail final : public StepObserver {
 public:
  void OnStep(const StepView& v) override {
    states.emplace_back(v.states.begin(), v.states.end());
    for (const LostDrone& d : v.lost_now) lost.push_back(d);
    nash_gap.push_back(v.solve->nash_gap);
  }
  std::vector<std::vector<DroneState>> states;
  std::vector<LostDrone> lost;
  std::vector<double> nash_gap;
};

bool AllFinite(const Trail& t) {
  for (const auto& step : t.states) {
    for (const DroneState& x : step) {
      if (!x.p_world.allFinite() || !x.v_world.allFinite()) return false;
    }
  }
  return true;
}

Trail Fly(const LoopCase& s, FaultyPool* pool, RunResult* result, const CommOptions& comm = {}) {
  ControlLoop loop(s.scenario, s.game, s.solver, s.control, s.sim, comm, pool);
  Trail trail;
  while (!loop.done()) loop.Step(&trail);
  *result = loop.Result();
  return trail;
}

void ExpectSame(const Trail& a, const Trail& b) {
  ASSERT_EQ(a.states.size(), b.states.size());
  for (std::size_t k = 0; k < a.states.size(); ++k) {
    for (std::size_t i = 0; i < a.states[k].size(); ++i) {
      EXPECT_EQ(a.states[k][i].p_world, b.states[k][i].p_world);
      EXPECT_EQ(a.states[k][i].v_world, b.states[k][i].v_world);
    }
  }
}

TEST(ControlLoop, FaultFreePoolIsTheInProcessRun) {
  const LoopCase s;
  FaultyPool pool(s, s.control);
  RunResult r;
  const Trail a = Fly(s, &pool, &r);
  EXPECT_TRUE(r.complete);
  EXPECT_TRUE(r.lost.empty());
  RunMetrics m(s.scenario, MetricsOptions{});
  Trail b;
  RunInProcess(s.scenario, s.game, s.solver, s.control, s.sim, &m, &b, nullptr);
  ExpectSame(a, b);
}

TEST(ControlLoop, PlannerThatNeverAnswersIsLostAndItsDroneBrakesToHover) {
  const LoopCase s;
  FaultyPool pool(s, s.control);
  pool.Silence(2, 0);
  RunResult r;
  const Trail t = Fly(s, &pool, &r);
  EXPECT_TRUE(r.complete);
  ASSERT_EQ(r.lost.size(), 1u);
  EXPECT_EQ(r.lost[0].drone, 2);
  EXPECT_EQ(r.lost[0].step, 0);
  EXPECT_EQ(r.lost[0].reason, "never answered");
  EXPECT_EQ(r.lost[0].participant, "fake-2");
  ASSERT_EQ(t.lost.size(), 1u);  // the observer hears it once, at its step
  EXPECT_TRUE(AllFinite(t));
  EXPECT_LT(t.states.back()[2].v_world.norm(), 1e-9);  // braked to hover, and stays
}

TEST(ControlLoop, PlanThatIsNotFiniteIsNeverFlown) {
  const LoopCase s;
  FaultyPool pool(s, s.control);
  pool.CommitNaN(4, 3);
  RunResult r;
  const Trail t = Fly(s, &pool, &r);
  EXPECT_TRUE(r.complete);
  ASSERT_EQ(r.lost.size(), 1u);
  EXPECT_EQ(r.lost[0].drone, 4);
  EXPECT_EQ(r.lost[0].step, 3);
  EXPECT_EQ(r.lost[0].reason, "committed accelerations that are not finite");
  EXPECT_TRUE(AllFinite(t));
}

TEST(ControlLoop, CrashMidRunLosesTheDroneFromThatStepOn) {
  const LoopCase s;
  FaultyPool pool(s, s.control);
  pool.Silence(1, 7);
  RunResult r;
  const Trail t = Fly(s, &pool, &r);
  EXPECT_TRUE(r.complete);
  ASSERT_EQ(r.lost.size(), 1u);
  EXPECT_EQ(r.lost[0].drone, 1);
  EXPECT_EQ(r.lost[0].step, 7);
  EXPECT_TRUE(AllFinite(t));
  // Up to the crash the run is the fault-free one.
  FaultyPool clean_pool(s, s.control);
  RunResult clean;
  const Trail c = Fly(s, &clean_pool, &clean);
  for (int k = 0; k <= 7; ++k) EXPECT_EQ(t.states[k][1].p_world, c.states[k][1].p_world);
  EXPECT_NE(t.states.back()[1].p_world, c.states.back()[1].p_world);
}

TEST(ControlLoop, PlannersLostMidNegotiationUnderCommunicationFaults) {
  // Lost between two colour classes of a sweep, with the fault model's views on: the sweep goes
  // on without them, they fly the fallback from the next period on.
  for (const bool faults : {false, true}) {
    const LoopCase s;
    CommOptions comm;
    if (faults) {
      comm.faults.loss = 0.2;
      comm.faults.delay_s = 0.1;
    }
    FaultyPool pool(s, s.control);
    pool.LoseInPlay({1, 4}, 3);
    RunResult r;
    const Trail t = Fly(s, &pool, &r, comm);
    EXPECT_TRUE(r.complete);
    ASSERT_EQ(r.lost.size(), 2u) << faults;
    EXPECT_EQ(r.lost[0].drone, 1);
    EXPECT_EQ(r.lost[1].drone, 4);
    EXPECT_EQ(r.lost[0].step, 3);
    EXPECT_EQ(r.lost[0].reason, "died mid-negotiation");
    EXPECT_TRUE(AllFinite(t));
    EXPECT_LT(t.states.back()[4].v_world.norm(), 1e-9);
  }
}

TEST(ControlLoop, AnswerForADroneThatDoesNotPlayChangesNothing) {
  const LoopCase s;
  FaultyPool lost_only(s, s.control);
  lost_only.Silence(5, 0);
  FaultyPool forged(s, s.control);
  forged.Silence(5, 0);
  forged.Forge(5);
  RunResult ra, rb;
  const Trail a = Fly(s, &lost_only, &ra);
  const Trail b = Fly(s, &forged, &rb);
  ExpectSame(a, b);
  EXPECT_LT(b.states.back()[5].v_world.norm(), 1e-9);
}

TEST(ControlLoop, ToyAlgorithmThroughTheSeam) {
  LoopCase s;
  s.control.algorithm = "constant_velocity";
  s.sim.duration_s = 6.0;
  RunMetrics m(s.scenario, MetricsOptions{});
  Trail t;
  const RunResult r = RunInProcess(s.scenario, s.game, s.solver, s.control, s.sim, &m, &t, nullptr);
  EXPECT_TRUE(r.complete);
  // It reaches the desired speed along its direction and has no Nash gap.
  for (std::size_t i = 0; i < s.scenario.drones.size(); ++i) {
    const DroneSetup& d = s.scenario.drones[i];
    const Vec3 v_des = d.desired.At(t.states.back()[i].p_world, s.game.v0_mps, s.game.arrival_radius_m);
    EXPECT_LT((t.states.back()[i].v_world - v_des).norm(), 1e-2) << i;
  }
  EXPECT_TRUE(std::isnan(t.nash_gap.back()));
}

// Every algorithm (and the game's two methods) on drone 0 of a LoopCase: its setup and the
// points of its predictions; returns how many were visited.
int ForEachPlannerSetup(const LoopCase& s,
                        const std::function<void(const PlannerAlgorithm&, const PlannerSetup&, int points)>& f) {
  int cases = 0;
  for (const PlannerAlgorithm& algorithm : PlannerAlgorithms()) for (SolverMethod method : {SolverMethod::kNewton, SolverMethod::kPaper}) {
    if (method == SolverMethod::kPaper && algorithm.name != "game") continue;  // the others have none
    ++cases;
    ControlOptions control = s.control;
    control.algorithm = algorithm.name;
    SolverOptions solver = s.solver;
    solver.method = method;
    f(algorithm, MakePlannerSetup(s.game, solver, s.scenario.obstacles, control), PredictionPoints(control, s.game));
  }
  return cases;
}

// A planner process that began the next period at the stop and is then sent a begin by the
// world (dds/planner_pool.h ChainBegins) begins again: every algorithm's Begin() must start from
// its warm start alone, whatever Begin() came before, so that it plans as if begun once.
TEST(DronePlanner, EveryAlgorithmBegunAgainPlansAsIfBegunOnce) {
  LoopCase s;
  const int cases = ForEachPlannerSetup(s, [&](const PlannerAlgorithm& algorithm, const PlannerSetup& setup, int points) {
    const DroneSetup& d = s.scenario.drones[0];
    // One opponent coming the other way, 0.3 m aside.
    std::vector<Vec3> other(points);
    for (int k = 0; k < points; ++k) {
      other[k] = d.initial.p_world + Vec3(1.0 - 0.1 * k, 0.3, 0.0);
    }
    const std::vector<OpponentView> opponents = {{1, &other}};
    RoundRequest request;
    request.relaxation = 0.05;
    std::unique_ptr<DronePlanner> once = algorithm.make_planner(setup, 0);
    std::unique_ptr<DronePlanner> twice = algorithm.make_planner(setup, 0);
    for (DronePlanner* p : {once.get(), twice.get()}) {  // a period before: a warm start
      p->Begin(d.initial, d.desired);
      p->Play(opponents, request);
      p->Commit(false);
    }
    DroneState x = d.initial;
    x.p_world.x() += 0.05;
    DroneState elsewhere = x;
    elsewhere.p_world.y() += 0.2;
    elsewhere.v_world.x() -= 0.3;
    once->Begin(x, d.desired);
    twice->Begin(elsewhere, d.desired);
    twice->Begin(x, d.desired);
    EXPECT_EQ(twice->trajectory().p_world, once->trajectory().p_world) << algorithm.name;
    const std::vector<Vec3> a(once->prediction().begin(), once->prediction().end());
    const std::vector<Vec3> b(twice->prediction().begin(), twice->prediction().end());
    EXPECT_EQ(b, a) << algorithm.name;
    once->Play(opponents, request);
    twice->Play(opponents, request);
    once->Commit(false);
    twice->Commit(false);
    EXPECT_EQ(twice->trajectory().p_world, once->trajectory().p_world) << algorithm.name;
  });
  EXPECT_EQ(cases, 5);  // game (newton, paper), constant_velocity, orca, social_force
}

// A planner process answers each round with the commitment the stop would bring, made on a copy
// of the drone's planner (PlannerHost::CommitAhead), and adopts that copy when the next period's
// first message comes instead of a stop (docs/distributed.md "Stops folded into answers"): for
// every algorithm, the copy committed and begun plans exactly as the planner committed at the
// stop and begun then, and making the copy leaves the planner as it was.
TEST(PlannerHost, EveryAlgorithmCommittedAheadPlansAsIfCommittedAtTheStop) {
  LoopCase s;
  const int cases = ForEachPlannerSetup(s, [&](const PlannerAlgorithm& algorithm, const PlannerSetup& setup, int points) {
    const DroneSetup& d = s.scenario.drones[0];
    std::vector<Vec3> other(points), closer(points);
    for (int k = 0; k < points; ++k) {
      other[k] = d.initial.p_world + Vec3(1.0 - 0.1 * k, 0.3, 0.0);
      closer[k] = d.initial.p_world + Vec3(0.8 - 0.1 * k, 0.2, 0.0);
    }
    const std::vector<OpponentView> first = {{1, &other}}, second = {{1, &closer}};
    RoundRequest request;
    request.relaxation = 0.05;
    const std::vector<DesiredVelocity> desired = {d.desired};
    const PlannerHost::Factory make = PlannerFactory(algorithm, setup);
    PlannerHost ahead(0, 1, make, desired), stop(0, 1, make, desired);
    const int period = setup.period_steps;
    for (PlannerHost* h : {&ahead, &stop}) {  // a period before: a warm start
      h->Begin(0, d.initial);
      h->Play(0, first, request);
      h->Commit(0, false, period, nullptr);
      h->Begin(0, d.initial);
      h->Play(0, first, request);
    }
    // A commitment made ahead after the first round (a copy made), then a second round: the
    // copy changed nothing of the planner's.
    PlannerHost::Ahead a;
    ahead.CommitAhead(0, period, &a);
    EXPECT_EQ(a.commitment.a_world.size(), static_cast<std::size_t>(period)) << algorithm.name;
    for (PlannerHost* h : {&ahead, &stop}) h->Play(0, second, request);
    EXPECT_EQ(ahead.planner(0).trajectory().p_world, stop.planner(0).trajectory().p_world) << algorithm.name;
    // Two periods' stops: made ahead (the copy made again in place, then in the planner it
    // replaced) and adopted, or at the stop.
    DroneState x = d.initial;
    RoundRequest check;
    check.check = true;
    for (int period_index = 0; period_index < 2; ++period_index) {
      ahead.CommitAhead(0, period, &a);
      // The second time with a gap check between the round and the stop (the commitment made
      // ahead holds: a check leaves the plan as it is).
      if (period_index == 1) {
        const RoundReport ra = ahead.Play(0, second, check), rb = stop.Play(0, second, check);
        EXPECT_EQ(std::isnan(ra.residual), std::isnan(rb.residual)) << algorithm.name;
        if (!std::isnan(ra.residual)) {
          EXPECT_EQ(ra.residual, rb.residual) << algorithm.name;
        }
      }
      const Commitment c = stop.Commit(0, false, period, nullptr);
      EXPECT_EQ(a.commitment.a_world, c.a_world) << algorithm.name;
      EXPECT_EQ(a.commitment.p_world, c.p_world) << algorithm.name;
      EXPECT_EQ(a.commitment.fallback, c.fallback) << algorithm.name;
      EXPECT_TRUE(std::isnan(a.commitment.nash_gap)) << algorithm.name;
      x = FlyPeriod(*MakePlant(), x, c.a_world, s.game.step_s);
      ahead.BeginAhead(0, x, &a);
      ahead.Adopt(0, &a);
      stop.Begin(0, x);
      EXPECT_TRUE(ahead.active(0)) << algorithm.name;
      EXPECT_FALSE(a.made) << algorithm.name;
      const std::vector<Vec3> pa(ahead.planner(0).prediction().begin(), ahead.planner(0).prediction().end());
      const std::vector<Vec3> pb(stop.planner(0).prediction().begin(), stop.planner(0).prediction().end());
      EXPECT_EQ(pa, pb) << algorithm.name;
      // And the next period plays the same (the adopted copy took the planner's scratch space).
      for (PlannerHost* h : {&ahead, &stop}) h->Play(0, period_index ? first : second, request);
      EXPECT_EQ(ahead.planner(0).trajectory().p_world, stop.planner(0).trajectory().p_world) << algorithm.name;
    }
    EXPECT_EQ(ahead.Commit(0, false, period, nullptr).p_world, stop.Commit(0, false, period, nullptr).p_world)
        << algorithm.name;
    // A commitment made ahead that did not begin leaves its drone inactive, as Commit does.
    ahead.Begin(0, x);
    ahead.CommitAhead(0, period, &a);
    ahead.Adopt(0, &a);
    EXPECT_FALSE(ahead.active(0)) << algorithm.name;
  });
  EXPECT_EQ(cases, 5);  // game (newton, paper), constant_velocity, orca, social_force
}

TEST(ControlLoop, UnknownAlgorithmIsBadInput) {
  ControlOptions c;
  c.algorithm = "orca2";
  EXPECT_THROW(AlgorithmOf(c), InputError);
  EXPECT_NE(PlannerAlgorithmNames().find("constant_velocity"), std::string::npos);
}

}  // namespace
}  // namespace dronegame
