#include "dronegame/core/solver.h"

#include <gtest/gtest.h>

#include <limits>

#include <Eigen/Dense>

#include "dronegame/core/scenario.h"
#include "lone_drone_optimum.h"

namespace dronegame {
namespace {

/// The one-on-one start at a given distance, as the states and desired velocities a solve takes.
struct OneOnOne {
  Scenario scenario;
  std::vector<DroneState> x;
  std::vector<DesiredVelocity> d;
  OneOnOne(const GameParams& g, double distance_m, bool fixed_directions = false) {
    ScenarioSpec spec;
    spec.kind = ScenarioKind::kOneOnOne;
    spec.drones = 2;
    spec.start_distance_m = distance_m;
    scenario = MakeScenario(spec, g);
    if (fixed_directions) {
      scenario.drones[0].desired = DesiredVelocity::Direction(Vec3(1, 0, 0));
      scenario.drones[1].desired = DesiredVelocity::Direction(Vec3(-1, 0, 0));
    }
    for (const DroneSetup& s : scenario.drones) {
      x.push_back(s.initial);
      d.push_back(s.desired);
    }
  }
};

Obstacles NoObstacles() {
  Obstacles o;
  o.ground_plane = false;
  return o;
}

// A lone drone is a linear-quadratic problem: the solver's plan must match its closed-form
// optimum (lone_drone_optimum.h).
TEST(AgentSolver, LoneDroneMatchesTheClosedFormLinearQuadraticOptimum) {
  GameParams g;
  g.horizon_s = 3.0;
  g.alpha = 2.0;
  const int K = g.steps();
  const Vec3 e0(1, 0, 0);
  const DroneState x0{Vec3::Zero(), Vec3(0.2, 0.3, -0.1)};
  const Vec3 v0 = g.v0_mps * e0;
  for (int axis = 0; axis < 3; ++axis) {
    const Eigen::VectorXd u_star = LoneDroneOptimum(g, x0, v0, axis);

    AgentSolver solver(g, NoObstacles(), std::make_shared<DoubleIntegrator>(PredictionModel::kEuler));
    solver.Begin(x0, DesiredVelocity::Direction(e0), false, 0);
    SolverOptions o;
    o.method = SolverMethod::kPaper;  // the paper scheme
    o.relaxation = 0.5;
    o.tolerance = 1e-12;
    o.max_iterations = 10000;
    const SolveSummary s = solver.BestResponse({}, o);
    ASSERT_EQ(s.termination, Termination::kConverged);
    for (int k = 0; k < K; ++k) {
      EXPECT_NEAR(solver.trajectory().a_world[k][axis], u_star(k), 1e-9) << "k=" << k;
    }
  }
}

TEST(AgentSolver, AccelerationBoundHoldsOnEveryCommand) {
  GameParams g;
  g.accel_max_mps2 = 0.3;
  AgentSolver solver(g, NoObstacles(), std::make_shared<DoubleIntegrator>(PredictionModel::kEuler));
  solver.Begin({Vec3::Zero(), Vec3::Zero()}, DesiredVelocity::Direction(Vec3(1, 0, 0)), false, 0);
  SolverOptions o;
  o.method = SolverMethod::kPaper;  // the paper scheme
  o.relaxation = 0.2;
  o.tolerance = 1e-10;
  o.max_iterations = 5000;
  EXPECT_EQ(solver.BestResponse({}, o).termination, Termination::kConverged);
  for (const Vec3& u : solver.trajectory().a_world) EXPECT_LE(u.norm(), 0.3 + 1e-12);
  EXPECT_NEAR(solver.trajectory().a_world[0].norm(), 0.3, 1e-9);  // the bound is active at first
}

// At a converged joint solution no drone lowers its own cost by a small unilateral change.
// Fixed desired directions: with towards-target velocities the method treats v0(r) as given when
// differentiating, so the fixed point is not the optimum of the cost with v0 evaluated along the
// path (docs/method.md section 2).
TEST(JointSolver, ConvergedSolutionIsANashEquilibrium) {
  GameParams g;
  const OneOnOne c(g, 4.0, true);  // they meet inside the horizon
  const Scenario& sc = c.scenario;
  const auto& x = c.x;
  const auto& d = c.d;
  SolverOptions o;
  o.method = SolverMethod::kPaper;  // the paper scheme
  o.tolerance = 1e-11;
  o.max_iterations = 20000;
  JointSolver js(g, o, sc.obstacles, 2);
  ASSERT_EQ(js.Solve(x, d, 1).termination, Termination::kConverged);

  const DoubleIntegrator model(g.prediction);
  Rng rng(3);
  for (int i = 0; i < 2; ++i) {
    const int j = 1 - i;
    const OpponentView other{j, &js.agent(j).trajectory().p_world};
    const std::vector<Vec3> u = js.agent(i).trajectory().a_world;
    const double J0 = EvaluateCost(g, sc.obstacles, model, d[i], x[i], u, std::span(&other, 1));
    // The converged plan interacts: proximity matters, so this is not the lone-drone plan.
    EXPECT_GT(js.agent(i).trajectory().a_world[0].norm(), 1e-3);
    for (int trial = 0; trial < 50; ++trial) {
      std::vector<Vec3> du = u;
      const double scale = trial < 25 ? 1e-3 : 1e-2;
      for (Vec3& v : du) v += scale * Vec3(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1));
      const double J1 = EvaluateCost(g, sc.obstacles, model, d[i], x[i], du, std::span(&other, 1));
      EXPECT_GE(J1, J0 - 1e-10) << "drone " << i << " trial " << trial;
    }
  }
}

// The practical mode (rounds of whole best responses against the predictions of the round before)
// is a Jacobi iteration on best responses: where it converges, it reaches the joint solve's Nash
// equilibrium (linearly: 120 rounds here). One round is not enough.
TEST(JointSolver, ManyRoundsOfBestResponsesReachTheJointSolution) {
  GameParams g;
  const OneOnOne c(g, 4.0, true);
  SolverOptions o;
  o.method = SolverMethod::kPaper;  // the paper scheme
  o.tolerance = 1e-10;
  o.max_iterations = 20000;
  JointSolver exact(g, o, c.scenario.obstacles, 2);
  ASSERT_EQ(exact.Solve(c.x, c.d, 1).termination, Termination::kConverged);
  auto distance = [&](const JointSolver& js) {
    double worst = 0.0;
    for (int i = 0; i < 2; ++i) {
      for (std::size_t k = 0; k < js.agent(i).trajectory().p_world.size(); ++k) {
        worst = std::max(worst, (js.agent(i).trajectory().p_world[k] -
                                 exact.agent(i).trajectory().p_world[k]).norm());
      }
    }
    return worst;
  };
  JointSolver one(g, o, c.scenario.obstacles, 2);
  const SolveSummary s1 = one.SolveRounds(c.x, c.d, 1, 1);
  EXPECT_EQ(s1.attempts, 1);
  EXPECT_GT(distance(one), 1e-3);  // one round: each answered the other's warm start only
  JointSolver many(g, o, c.scenario.obstacles, 2);
  const SolveSummary sm = many.SolveRounds(c.x, c.d, 1, 120);
  EXPECT_NE(sm.termination, Termination::kDiverged);
  EXPECT_LT(distance(many), 1e-6);
  EXPECT_GT(sm.iterations, s1.iterations);
}

TEST(JointSolver, LargeRelaxationIsDetectedAsDivergenceAndNeverEmitsNonFinitePlans) {
  GameParams g;
  const OneOnOne c(g, 3.0);
  SolverOptions o;
  o.method = SolverMethod::kPaper;  // the paper scheme
  o.relaxation = 1.0;
  o.retries = 0;
  o.max_iterations = 500;
  o.tolerance = 1e-12;
  JointSolver js(g, o, c.scenario.obstacles, 2);
  const SolveSummary s = js.Solve(c.x, c.d, 1);
  EXPECT_EQ(s.termination, Termination::kDiverged);
  EXPECT_TRUE(s.fallback);
  for (int i = 0; i < 2; ++i) EXPECT_TRUE(js.agent(i).TrajectoryFinite());
}

TEST(JointSolver, RetryWithHalvedRelaxationRecoversFromDivergence) {
  GameParams g;
  const OneOnOne c(g, 3.0);
  SolverOptions o;
  o.method = SolverMethod::kPaper;  // the paper scheme
  o.relaxation = 1.0;
  o.retries = 6;  // 1 -> 1/64
  o.max_iterations = 3000;
  o.tolerance = 1e-8;
  JointSolver js(g, o, c.scenario.obstacles, 2);
  const SolveSummary s = js.Solve(c.x, c.d, 1);
  EXPECT_NE(s.termination, Termination::kDiverged);
  EXPECT_GT(s.attempts, 1);
  EXPECT_LT(s.relaxation, 1.0);
}

TEST(JointSolver, FixedPointDoesNotDependOnTheRelaxation) {
  GameParams g;
  const OneOnOne c(g, 4.0);
  std::vector<Vec3> first;
  for (double a : {0.02, 0.03}) {
    for (bool adaptive : {false, true}) {
      SolverOptions o;
      o.method = SolverMethod::kPaper;  // the paper scheme
      o.relaxation = a;
      o.adaptive_relaxation = adaptive;
      o.tolerance = 1e-11;
      o.max_iterations = 50000;
      JointSolver js(g, o, c.scenario.obstacles, 2);
      const SolveSummary s = js.Solve(c.x, c.d, 1);
      ASSERT_EQ(s.termination, Termination::kConverged)
          << "a=" << a << " adaptive=" << adaptive << " residual=" << s.residual
          << " iterations=" << s.iterations;
      const auto& u = js.agent(0).trajectory().a_world;
      if (first.empty()) {
        first = u;
      } else {
        for (std::size_t k = 0; k < u.size(); ++k) EXPECT_NEAR((u[k] - first[k]).norm(), 0.0, 1e-8);
      }
    }
  }
}

// The attempt logic the world process shares with the joint solve, on scripted residuals.
TEST(IterationControl, ConvergesStopsAtTheIterationBudgetAndRestartsAfterDivergence) {
  using Action = IterationControl::Action;
  SolverOptions o;
  o.method = SolverMethod::kPaper;  // the paper scheme
  o.tolerance = 1e-3;
  o.max_iterations = 3;
  o.retries = 1;
  o.divergence_ratio = 10.0;
  {
    IterationControl c(o);
    EXPECT_EQ(c.Record(1.0), Action::kContinue);
    EXPECT_EQ(c.Record(1e-4), Action::kStop);
    EXPECT_EQ(c.summary().termination, Termination::kConverged);
    EXPECT_EQ(c.summary().iterations, 2);
  }
  {
    IterationControl c(o);
    EXPECT_EQ(c.Record(1.0), Action::kContinue);
    EXPECT_EQ(c.Record(0.9), Action::kContinue);
    EXPECT_EQ(c.Record(0.8), Action::kStop);
    EXPECT_EQ(c.summary().termination, Termination::kMaxIterations);
  }
  {
    IterationControl c(o);
    EXPECT_DOUBLE_EQ(c.relaxation(), o.relaxation);
    EXPECT_EQ(c.Record(1.0), Action::kContinue);
    EXPECT_EQ(c.Record(100.0), Action::kRestart);  // > 10 x the best
    EXPECT_DOUBLE_EQ(c.relaxation(), o.relaxation / 2);
    EXPECT_EQ(c.summary().attempts, 2);
    EXPECT_EQ(c.Record(std::numeric_limits<double>::quiet_NaN()), Action::kStop);
    EXPECT_EQ(c.summary().termination, Termination::kDiverged);
    EXPECT_EQ(c.summary().iterations, 3);
  }
}

TEST(SolverOptions, IsValidRejectsOutOfRange) {
  SolverOptions o;
  o.method = SolverMethod::kPaper;  // the paper scheme
  std::string why;
  EXPECT_TRUE(o.IsValid(&why));
  o.relaxation = 0.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("relaxation"), std::string::npos);
}

}  // namespace
}  // namespace dronegame
