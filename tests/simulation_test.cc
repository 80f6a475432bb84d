#include "dronegame/core/simulation.h"

#include "lone_drone_optimum.h"

#include <gtest/gtest.h>

#include <cmath>

namespace dronegame {
namespace {

class Recorder final : public StepObserver {
 public:
  void OnStep(const StepView& v) override {
    states.emplace_back(v.states.begin(), v.states.end());
  }
  std::vector<std::vector<DroneState>> states;
};

struct Fixture {
  GameParams game;
  SolverOptions solver;
  ControlOptions control;
  SimOptions sim;
  Fixture() {
    game.proximity_gradient = ProximityGradient::kPaperTables;
    game.accel_max_mps2 = 5.0;
    solver.tolerance = 1e-6;
    solver.max_iterations = 400;
    sim.duration_s = 3.0;
  }
};

void ExpectSameStates(const Recorder& a, const Recorder& b) {
  ASSERT_EQ(a.states.size(), b.states.size());
  for (std::size_t s = 0; s < a.states.size(); ++s)
    for (std::size_t i = 0; i < a.states[s].size(); ++i) {
      EXPECT_EQ(a.states[s][i].p_world, b.states[s][i].p_world);
      EXPECT_EQ(a.states[s][i].v_world, b.states[s][i].v_world);
    }
}

Scenario SmallHeadOn(std::uint64_t seed) {
  ScenarioSpec s;
  s.kind = ScenarioKind::kHeadOn;
  s.drones = 6;
  s.seed = seed;
  s.min_separation_m = 0.3;
  Scenario sc = MakeScenario(s, GameParams{});
  for (DroneSetup& d : sc.drones) d.initial.p_world.x() *= 0.3;  // close enough to interact
  return sc;
}

TEST(RunInProcess, MirroredScenarioGivesTheMirroredResult) {
  Fixture f;
  const Scenario a = SmallHeadOn(4);
  Scenario b = a;
  for (DroneSetup& d : b.drones) {
    d.initial.p_world.y() = -d.initial.p_world.y();
    d.initial.v_world.y() = -d.initial.v_world.y();
  }
  Recorder ra, rb;
  RunMetrics ma(a), mb(b);
  RunInProcess(a, f.game, f.solver, f.control, f.sim, &ma, &ra, nullptr);
  RunInProcess(b, f.game, f.solver, f.control, f.sim, &mb, &rb, nullptr);
  ASSERT_EQ(ra.states.size(), rb.states.size());
  double moved = 0.0;
  for (std::size_t s = 0; s < ra.states.size(); ++s) {
    for (std::size_t i = 0; i < a.drones.size(); ++i) {
      Vec3 p = rb.states[s][i].p_world;
      p.y() = -p.y();
      EXPECT_NEAR((ra.states[s][i].p_world - p).norm(), 0.0, 1e-9);
      moved = std::max(moved, std::abs(ra.states[s][i].p_world.y() - a.drones[i].initial.p_world.y()));
    }
  }
  EXPECT_GT(moved, 1e-3);  // the drones did swerve: the test compares something non-trivial
  EXPECT_DOUBLE_EQ(ma.min_distance_m(), mb.min_distance_m());
}

TEST(RunInProcess, SameInputsSameTrajectoriesBitForBit) {
  Fixture f;
  const Scenario a = SmallHeadOn(9);
  Recorder r1, r2;
  RunMetrics m1(a), m2(a);
  RunInProcess(a, f.game, f.solver, f.control, f.sim, &m1, &r1, nullptr);
  RunInProcess(a, f.game, f.solver, f.control, f.sim, &m2, &r2, nullptr);
  ExpectSameStates(r1, r2);
}

// In exact mode (rounds 0) and in the practical mode (2 rounds of best responses).
TEST(RunInProcess, ThreadCountDoesNotChangeTheResult) {
  for (int rounds : {0, 2}) {
    SCOPED_TRACE(rounds);
    Fixture f;
    f.control.rounds = rounds;
    const Scenario a = SmallHeadOn(5);
    Recorder r1, r2;
    RunMetrics m1(a), m2(a);
    RunInProcess(a, f.game, f.solver, f.control, f.sim, &m1, &r1, nullptr);
    f.solver.threads = 3;
    RunInProcess(a, f.game, f.solver, f.control, f.sim, &m2, &r2, nullptr);
    ExpectSameStates(r1, r2);
  }
}

TEST(RunInProcess, StopFlagEndsTheRunIncomplete) {
  Fixture f;
  const Scenario a = SmallHeadOn(1);
  std::atomic<bool> stop{true};
  RunMetrics m(a);
  const RunResult r = RunInProcess(a, f.game, f.solver, f.control, f.sim, &m, nullptr, &stop);
  EXPECT_FALSE(r.complete);
  EXPECT_EQ(r.steps, 0);
}

TEST(RunInProcess, ControlPeriodOfSeveralGridStepsAppliesThePlanStepByStep) {
  Fixture f;
  f.control.period_s = 0.3;
  const Scenario a = SmallHeadOn(2);
  Recorder r;
  RunMetrics m(a);
  const RunResult res = RunInProcess(a, f.game, f.solver, f.control, f.sim, &m, &r, nullptr);
  EXPECT_TRUE(res.complete);
  EXPECT_EQ(res.steps, 10);
  EXPECT_NEAR(res.sim_time_s, 3.0, 1e-12);
}

// The fault model's code path (per-receiver views) with a perfect network is the fault-free run,
// bit for bit, in both modes.
TEST(RunInProcess, PerfectNetworkThroughTheFaultModelIsTheFaultFreeRun) {
  for (int rounds : {0, 2}) {
    SCOPED_TRACE(rounds);
    Fixture f;
    f.control.rounds = rounds;
    const Scenario a = SmallHeadOn(6);
    CommOptions perfect;
    perfect.faults.range_m = 1e6;  // activates the model, drops nothing
    Recorder r1, r2;
    RunMetrics m1(a), m2(a);
    RunInProcess(a, f.game, f.solver, f.control, f.sim, &m1, &r1, nullptr);
    const RunResult res = RunInProcess(a, f.game, f.solver, f.control, f.sim, &m2, &r2, nullptr, perfect);
    EXPECT_TRUE(res.comm_active);
    EXPECT_EQ(res.comm.dropped, 0);
    EXPECT_GT(res.comm.uses_live, 0);
    ExpectSameStates(r1, r2);
  }
}

// A crashed planner's drone brakes to hover; the run records it and goes on.
TEST(RunInProcess, CrashedPlannerBrakesToHover) {
  Fixture f;
  const Scenario a = SmallHeadOn(6);
  CommOptions crash;
  crash.crash.push_back({2, 1.0});
  Recorder r;
  RunMetrics m(a);
  const RunResult res = RunInProcess(a, f.game, f.solver, f.control, f.sim, &m, &r, nullptr, crash);
  EXPECT_TRUE(res.complete);
  ASSERT_EQ(res.lost.size(), 1u);
  EXPECT_EQ(res.lost[0].drone, 2);
  EXPECT_NEAR(res.lost[0].t_s, 1.0, 1e-9);
  EXPECT_GT(r.states[10][2].v_world.norm(), 0.05);        // flying at 1 s
  EXPECT_LT(r.states.back()[2].v_world.norm(), 1e-9);     // hovering at the end
}

// Free flight: a drone already at v0 along its desired direction keeps it, so alone it needs
// distance / v0; from rest it needs longer (the start the cost leads to), by the same amount at
// any distance beyond the acceleration phase; drones past their plane have none.
TEST(LoneFlight, CruiseIsDistanceOverSpeedAndTheStartFromRestCostsAFixedTime) {
  Fixture f;
  Scenario sc;
  auto add = [&](double x, double vx) {
    DroneSetup d;
    d.initial = {Vec3(x, 0, 1), Vec3(vx, 0, 0)};
    d.desired = DesiredVelocity::Direction(Vec3(1, 0, 0));
    sc.drones.push_back(d);
  };
  add(-5.0, 1.0);   // cruising
  add(-10.0, 1.0);
  add(-5.0, 0.0);   // from rest
  add(-10.0, 0.0);
  add(2.0, 1.0);    // past the plane already
  const std::vector<double> t = LoneFlightTimes(sc, f.game, f.solver, f.control, 30.0);
  ASSERT_EQ(t.size(), 5u);
  EXPECT_NEAR(t[0], 5.0, 1e-3);
  EXPECT_NEAR(t[1], 10.0, 1e-3);
  EXPECT_GT(t[2], 5.2);
  EXPECT_NEAR(t[3] - t[2], 5.0, 1e-2);  // nearly at cruise after 5 m (v0 is approached asymptotically)
  EXPECT_TRUE(std::isnan(t[4]));
  // Not reached within the limit: NaN.
  EXPECT_TRUE(std::isnan(LoneFlightTimes(sc, f.game, f.solver, f.control, 4.0)[1]));
}

// The game's lone flight is the lone drone's optimum, whatever the run's solver budget: the
// receding horizon of the closed-form optimum (lone_drone_optimum.h) reaches the plane at the same
// instant to 1e-5 s with the shipped group tolerance 1e-3 and with the paper scheme. With the
// run's 1e-3 the warm-started lone drone had cruised at 0.9976 m/s and arrived 0.01-0.02 s late.
TEST(LoneFlight, IsTheLoneOptimumWhateverTheRunsSolverBudget) {
  Fixture f;
  Scenario sc;
  DroneSetup d;
  d.initial = {Vec3(-12.0, 0, 1), Vec3(0, 0, 0)};
  d.desired = DesiredVelocity::Direction(Vec3(1, 0, 0));
  sc.drones.push_back(d);
  // The receding horizon of the closed-form optimum: each period, its first controls.
  const int sub = SubstepsPerPeriod(f.control, f.game);
  const double h = f.game.step_s;
  DroneState x = d.initial;
  double t = 0.0, exact = std::nan("");
  while (std::isnan(exact) && t < 40.0) {
    const Eigen::VectorXd u = LoneDroneOptimum(f.game, x, Vec3(f.game.v0_mps, 0, 0), 0);
    for (int k = 0; k < sub && std::isnan(exact); ++k) {
      const double before = x.p_world.x();
      x.p_world.x() += x.v_world.x() * h + 0.5 * u(k) * h * h;
      x.v_world.x() += u(k) * h;
      if (before < 0.0 && x.p_world.x() >= 0.0) exact = t + h * (0.0 - before) / (x.p_world.x() - before);
      t += h;
    }
  }
  ASSERT_FALSE(std::isnan(exact));
  SolverOptions loose = f.solver;
  loose.tolerance = 1e-3;  // the shipped group configs'
  SolverOptions paper = loose;
  paper.method = SolverMethod::kPaper;
  SolverOptions cold = loose;  // (what the lone flight keeps of the run's options)
  cold.warm_start = false;
  cold.max_sweeps = 1;
  cold.schedule = SweepSchedule::kJacobi;
  for (const SolverOptions& o : {f.solver, loose, paper, cold}) {
    EXPECT_NEAR(LoneFlightTimes(sc, f.game, o, f.control, 40.0)[0], exact, 1e-5)
        << "method " << ToString(o.method) << ", tolerance " << o.tolerance << ", warm start " << o.warm_start;
  }
}

}  // namespace
}  // namespace dronegame
