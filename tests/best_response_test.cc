// The second-order best response (core/best_response.h) and the newton joint solve
// (core/sweeps.h): optimality, monotone descent, the bound, agreement with the paper scheme's
// fixed point, convergence where the paper scheme does not, the potential's descent.
#include "dronegame/core/best_response.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include <Eigen/Dense>

#include "dronegame/core/control_loop.h"
#include "dronegame/core/cost.h"
#include "dronegame/core/parallel.h"
#include "dronegame/core/planner.h"
#include "dronegame/core/scenario.h"
#include "dronegame/core/simulation.h"
#include "dronegame/core/solver.h"
#include "dronegame/core/sweeps.h"
#include "forwarding_pool.h"
#include "lone_drone_optimum.h"

namespace dronegame {
namespace {

std::shared_ptr<const Dynamics> Euler() {
  return std::make_shared<DoubleIntegrator>(PredictionModel::kEuler);
}

constexpr double kInfinity = std::numeric_limits<double>::infinity();

Obstacles NoObstacles() {
  Obstacles o;
  o.ground_plane = false;
  return o;
}

/// Straight-line predictions of opponents crossing the drone's path near (0, 0, 1).
std::vector<std::vector<Vec3>> CrossingOpponents(const GameParams& g, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<std::vector<Vec3>> out;
  for (int j = 0; j < n; ++j) {
    const Vec3 start(1.5 + u(rng), 0.4 * u(rng), 1.0 + 0.3 * u(rng));
    const Vec3 v(-0.8 + 0.2 * u(rng), 0.1 * u(rng), 0.0);
    std::vector<Vec3> p;
    for (int k = 0; k <= g.steps(); ++k) p.push_back(start + v * (k * g.step_s));
    out.push_back(p);
  }
  return out;
}

std::vector<OpponentView> Views(const std::vector<std::vector<Vec3>>& paths) {
  std::vector<OpponentView> v;
  for (std::size_t j = 0; j < paths.size(); ++j) v.push_back({static_cast<int>(j) + 1, &paths[j]});
  return v;
}

// A lone drone is a linear-quadratic problem: one Newton step is its exact optimum, the closed
// form of the normal equations (lone_drone_optimum.h, as tests/solver_test.cc checks for the
// paper scheme).
TEST(NewtonBestResponse, LoneDroneIsSolvedByOneNewtonStep) {
  GameParams g;
  g.horizon_s = 3.0;
  g.alpha = 2.0;
  const int K = g.steps();
  const DroneState x0{Vec3::Zero(), Vec3(0.2, 0.3, -0.1)};
  const RunningCost cost(g, NoObstacles());
  NewtonBestResponse br(cost, Euler());
  std::vector<Vec3> u(K, Vec3::Zero());
  NewtonOptions o;
  o.tolerance = 1e-14;
  const NewtonResult r = br.Solve(x0, DesiredVelocity::Direction(Vec3(1, 0, 0)), {}, o, &u, nullptr);
  EXPECT_TRUE(r.converged);
  EXPECT_LE(r.iterations, 2);  // the step, then the check that nothing is left
  for (int axis = 0; axis < 3; ++axis) {
    const Eigen::VectorXd u_star = LoneDroneOptimum(g, x0, g.v0_mps * Vec3::UnitX(), axis);
    for (int k = 0; k < K; ++k) EXPECT_NEAR(u[k][axis], u_star(k), 1e-10) << "k=" << k;
  }
}

// The cost the solver minimises is the discrete J_i of cost.h, rolled out the same way.
TEST(NewtonBestResponse, CostIsTheDiscreteCostOfCostH) {
  GameParams g;
  g.discount = 0.3;
  Obstacles obs;
  obs.cylinders.push_back({0.5, 0.6, 0.4});
  const auto paths = CrossingOpponents(g, 5, 3);
  const auto views = Views(paths);
  std::vector<Vec3> u(g.steps());
  for (int k = 0; k < g.steps(); ++k) u[k] = Vec3(0.1 * std::sin(k), -0.05, 0.02 * k / 50.0);
  const DroneState x0{Vec3(-1, 0, 0.3), Vec3(1, 0, 0)};
  const DesiredVelocity d = DesiredVelocity::Target(Vec3(4, 0.5, 1));
  const RunningCost cost(g, obs);
  NewtonBestResponse br(cost, Euler());
  const DoubleIntegrator model(PredictionModel::kEuler);
  EXPECT_NEAR(br.Cost(x0, d, views, u), EvaluateCost(g, obs, model, d, x0, u, views), 1e-12);
}

// J_i has a kink where a pair term is culled (at proximity_cutoff_d0 d0: the term falls to 0
// there, its slope jumps by beta0 / d0 e^-12): a drone at rest just outside the cutoff of a
// stationary opponent ahead, wanting to fly towards it, with a huge beta0, cannot lower J_i by
// any step, however short, though its model (which does not see the term yet) predicts a large
// decrease. That solve stalls: not converged (it was reported converged, its gap never
// measured), and the gap check counts what its model still predicts.
TEST(NewtonBestResponse, AStallAtTheCutoffIsNotConvergence) {
  GameParams g;
  g.horizon_s = 2.0;
  g.beta0 = 1e6;  // the kink at the cutoff, beta0 / d0 e^-12 = 61, dwarfs the stray cost's slope
  const double cutoff = g.proximity_cutoff_d0 * g.d0_m;
  const DroneState x0{Vec3::Zero(), Vec3::Zero()};
  std::vector<Vec3> ahead(g.steps() + 1, Vec3(cutoff * (1.0 + 1e-12), 0, 0));
  const std::vector<OpponentView> views = {{1, &ahead}};
  const RunningCost cost(g, NoObstacles());
  NewtonBestResponse br(cost, Euler());
  std::vector<Vec3> u(g.steps(), Vec3::Zero());
  NewtonOptions o;
  o.tolerance = 1e-8;
  const DesiredVelocity towards = DesiredVelocity::Direction(Vec3::UnitX());
  const double j0 = br.Cost(x0, towards, views, u);
  const NewtonResult r = br.Solve(x0, towards, views, o, &u, nullptr);
  EXPECT_TRUE(r.stalled);
  EXPECT_FALSE(r.converged);
  EXPECT_GT(r.stalled_decrement, 1e-3) << "the stray cost's decrease the model sees";
  EXPECT_EQ(br.Cost(x0, towards, views, u), j0) << "no step was taken";
  // The same drone's gap through the agent's solver: the predicted decrease, not 0.
  SolverOptions options;
  options.method = SolverMethod::kNewton;
  options.tolerance = 1e-7;
  AgentSolver agent(g, NoObstacles(), Euler(), SolverMethod::kNewton);
  agent.Begin(x0, towards, /*warm=*/false, 1);
  EXPECT_GT(agent.NashGap(views, options), 1e-3);
  // Its best response: not converged at a tolerance below the model's decrease, converged (a
  // stall within the tolerance: the precision J_i has there) at one above it.
  for (const double tolerance : {1e-7, 10.0 * r.stalled_decrement}) {
    SolverOptions t = options;
    t.tolerance = tolerance;
    AgentSolver a(g, NoObstacles(), Euler(), SolverMethod::kNewton);
    a.Begin(x0, towards, /*warm=*/false, 1);
    const SolveSummary s = a.BestResponse(views, t);
    EXPECT_EQ(s.termination, tolerance < r.stalled_decrement ? Termination::kMaxIterations : Termination::kConverged)
        << "tolerance " << tolerance;
  }
  // Away from the cutoff the same drone converges.
  std::vector<Vec3> far(g.steps() + 1, Vec3(3 * cutoff, 5, 0));
  const std::vector<OpponentView> far_views = {{1, &far}};
  std::vector<Vec3> u2(g.steps(), Vec3::Zero());
  const NewtonResult free = br.Solve(x0, towards, far_views, o, &u2, nullptr);
  EXPECT_TRUE(free.converged);
  EXPECT_FALSE(free.stalled);
}

// A stall's predicted decrease is capped by what any feasible plan can gain: with a bound of
// 1e-20 no plan changes J_i by more than about 1e-19, where the unconstrained model's step
// predicted J_i's whole velocity cost (a gap of 2 at every step of a 10-drone head-on).
TEST(NewtonBestResponse, AStallPredictsNoMoreThanTheBoundAllows) {
  GameParams g;
  g.horizon_s = 2.0;
  g.accel_max_mps2 = 1e-20;
  const DroneState x0{Vec3::Zero(), Vec3::Zero()};
  const DesiredVelocity towards = DesiredVelocity::Direction(Vec3::UnitX());
  AgentSolver agent(g, NoObstacles(), Euler(), SolverMethod::kNewton);
  agent.Begin(x0, towards, /*warm=*/false, 1);
  SolverOptions options;
  options.method = SolverMethod::kNewton;
  options.tolerance = 1e-6;
  const std::vector<OpponentView> none;
  const double j = agent.Cost(none);
  ASSERT_GT(j, 0.1) << "a drone at rest, asked to fly at 1 m/s";
  const double gap = agent.NashGap(none, options);
  EXPECT_LE(gap, 1e-15) << "J_i = " << j;
  EXPECT_EQ(agent.BestResponse(none, options).termination, Termination::kConverged);
}

// The pair kernel visits only each opponent's window around the plan it was built against; a
// solve that moves the plan by metres (a cold start far from the answer) builds them again. The
// solve's final J_i is the cost of cost.h evaluated over every opponent and instant.
TEST(NewtonBestResponse, WindowsFollowAPlanThatMovesFar) {
  GameParams g;
  const auto paths = CrossingOpponents(g, 12, 5);
  const auto views = Views(paths);
  const RunningCost cost(g, NoObstacles());
  NewtonBestResponse br(cost, Euler());
  const DoubleIntegrator model(PredictionModel::kEuler);
  // Start flying backwards at full speed: the answer is metres away from the starting plan.
  const DroneState x0{Vec3(-1.0, 0.0, 0.0), Vec3(-1.0, 0.3, 0.0)};
  const DesiredVelocity d = DesiredVelocity::Direction(Vec3(1, 0, 0));
  std::vector<Vec3> u(g.steps(), Vec3(-3.0, 0.0, 0.0));
  NewtonOptions options;
  const int builds = br.window_builds();
  const NewtonResult r = br.Solve(x0, d, views, options, &u, nullptr);
  ASSERT_TRUE(r.converged);
  // The plan left its first windows: they were built again during the solve.
  EXPECT_GE(br.window_builds() - builds, 2);
  EXPECT_NEAR(r.cost_end, EvaluateCost(g, NoObstacles(), model, d, x0, u, views),
              1e-12 * std::max(1.0, std::abs(r.cost_end)));
  // The answer meets opponents (so the windows mattered) and is stationary: no feasible
  // perturbation of the final controls lowers the full cost.
  const double alone = EvaluateCost(g, NoObstacles(), model, d, x0, u, {});
  EXPECT_GT(r.cost_end - alone, 1e-6);
  std::mt19937 rng(3);
  std::normal_distribution<double> n01(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<Vec3> v = u;
    for (Vec3& vk : v) vk = ClampNorm(vk + 1e-3 * Vec3(n01(rng), n01(rng), n01(rng)), g.accel_max_mps2);
    EXPECT_GE(EvaluateCost(g, NoObstacles(), model, d, x0, v, views), r.cost_end - 1e-9);
  }
}

// J_i decreases at every accepted iterate, and the answer cannot be improved by random feasible
// perturbations: without obstacles, with a cylinder and the ground, with the bound active.
struct Setting {
  const char* name;
  bool obstacles;
  double accel_max;
};

class NewtonOptimality : public ::testing::TestWithParam<Setting> {};

/// One drone among 8 crossing opponents, with the setting's obstacles and bound.
struct OptimalityCase {
  OptimalityCase(const OptimalityCase&) = delete;  // views point into its own paths
  OptimalityCase& operator=(const OptimalityCase&) = delete;
  explicit OptimalityCase(const Setting& s)
      : g(Params(s)), obs(ObstaclesOf(s)), paths(CrossingOpponents(g, 8, 7)), views(Views(paths)),
        cost(g, obs), br(cost, Euler()) {}
  static GameParams Params(const Setting& s) {
    GameParams p;
    p.accel_max_mps2 = s.accel_max;
    return p;
  }
  static Obstacles ObstaclesOf(const Setting& s) {
    Obstacles o = NoObstacles();
    if (s.obstacles) {
      o.ground_plane = true;
      o.cylinders.push_back({0.8, 0.25, 0.3});
    }
    return o;
  }
  const GameParams g;
  const Obstacles obs;
  const std::vector<std::vector<Vec3>> paths;
  const std::vector<OpponentView> views;  // into paths
  const RunningCost cost;
  NewtonBestResponse br;
  const DroneState x0{Vec3(-1.5, 0.0, 0.25), Vec3(0.3, 0.6, 0.0)};
  const DesiredVelocity d = DesiredVelocity::Direction(Vec3(1, 0, 0));
};

TEST_P(NewtonOptimality, MonotoneDescentAndNoFeasiblePerturbationImproves) {
  const Setting s = GetParam();
  OptimalityCase c(s);
  std::vector<Vec3> u(c.g.steps(), Vec3::Zero());
  std::vector<double> trace;
  NewtonOptions o;
  o.tolerance = 1e-13;
  o.max_iterations = 200;
  const NewtonResult r = c.br.Solve(c.x0, c.d, c.views, o, &u, nullptr, &trace);
  ASSERT_TRUE(r.converged) << s.name;
  ASSERT_GE(trace.size(), 2u);
  for (std::size_t q = 1; q < trace.size(); ++q) EXPECT_LT(trace[q], trace[q - 1]) << s.name << " iterate " << q;
  EXPECT_NEAR(r.cost_end, trace.back(), 1e-12);
  int at_bound = 0;
  for (const Vec3& uk : u) {
    EXPECT_LE(uk.norm(), s.accel_max + 1e-12);
    at_bound += std::isfinite(s.accel_max) && uk.norm() > s.accel_max - 1e-9;
  }
  if (std::isfinite(s.accel_max)) {
    EXPECT_GT(at_bound, 0) << "the bound should be active here";
  }
  const double best = c.br.Cost(c.x0, c.d, c.views, u);
  std::mt19937 rng(5);
  std::normal_distribution<double> n01;
  for (int trial = 0; trial < 300; ++trial) {
    const double scale = trial < 100 ? 1e-2 : trial < 200 ? 1e-3 : 1e-4;
    std::vector<Vec3> w = u;
    for (Vec3& wk : w) wk = ClampNorm(wk + scale * Vec3(n01(rng), n01(rng), n01(rng)), s.accel_max);
    EXPECT_GE(c.br.Cost(c.x0, c.d, c.views, w), best - 1e-11) << s.name << " trial " << trial;
  }
}

// Gauss-Newton steps only (NewtonOptions::exact_hessian false: the model's Hessians are the
// radial parts, summed only when a step asks for them): the same optimum as exact Newton steps,
// J_i lowered at every iterate, and in about as few iterations (a Hessian of another iterate, or
// without its pair, ground or cylinder terms, takes more).
TEST_P(NewtonOptimality, GaussNewtonStepsReachTheSameOptimum) {
  const Setting s = GetParam();
  OptimalityCase c(s);
  NewtonOptions o;
  o.tolerance = 1e-13;
  o.max_iterations = 500;
  std::vector<Vec3> exact(c.g.steps(), Vec3::Zero());
  const NewtonResult re = c.br.Solve(c.x0, c.d, c.views, o, &exact, nullptr);
  ASSERT_TRUE(re.converged) << s.name;
  o.exact_hessian = false;
  std::vector<Vec3> u(c.g.steps(), Vec3::Zero());
  std::vector<double> trace;
  const NewtonResult r = c.br.Solve(c.x0, c.d, c.views, o, &u, nullptr, &trace);
  ASSERT_TRUE(r.converged) << s.name;
  for (std::size_t q = 1; q < trace.size(); ++q) EXPECT_LT(trace[q], trace[q - 1]) << s.name << " iterate " << q;
  for (int k = 0; k < c.g.steps(); ++k) EXPECT_LT((u[k] - exact[k]).norm(), 1e-5) << s.name << " k=" << k;
  // Iterations (free, obstacles, bound, obstacles_and_bound): 6, 13, 53, 22 (exact: 5, 8, 53,
  // 22). Mutants: the first iterate's Hessian kept 15, 180, 53, 227; no pair terms 15, 15, 54,
  // 22; no ground term 6, 29, 53, 62; no cylinder term 6, 23, 53, 22. Each fails a ceiling below
  // (with the bound at 0.15 every variant takes 53-54: that setting only checks the optimum).
  const std::string name = s.name;
  const int ceiling = name == "free" ? 8 : name == "obstacles" ? 14 : name == "bound" ? 60 : 30;
  EXPECT_LE(r.iterations, ceiling) << s.name << ": " << re.iterations << " exact";
}

/// The same double integrator without its structure declared: the solve takes the generic 6x6
/// recursion with the Jacobians at each step.
class Unstructured final : public Dynamics {
 public:
  explicit Unstructured(std::shared_ptr<const Dynamics> m) : m_(std::move(m)) {}
  DroneState Step(const DroneState& x, const Vec3& u, double h) const override {
    return m_->Step(x, u, h);
  }
  void StateVjp(const DroneState& x, const Vec3& u, double h, const Vec3& p_r, const Vec3& p_v,
                Vec3* out_r, Vec3* out_v) const override {
    m_->StateVjp(x, u, h, p_r, p_v, out_r, out_v);
  }
  Vec3 MinimizingControl(const DroneState& x, double h, double w, const Vec3& p_r, const Vec3& p_v,
                         double u_max) const override {
    return m_->MinimizingControl(x, h, w, p_r, p_v, u_max);
  }
  void Jacobians(const DroneState& x, const Vec3& u, double h, Eigen::Matrix<double, 6, 6>* a,
                 Eigen::Matrix<double, 6, 3>* b) const override {
    m_->Jacobians(x, u, h, a, b);
  }

 private:
  std::shared_ptr<const Dynamics> m_;
};

// The double integrator's own recursion (3x3 blocks, P kept symmetric) takes the steps the
// generic 6x6 recursion takes: the same iterates to rounding, exact and Gauss-Newton, with the
// bound active and obstacles, for both discretisations (Euler's B has no h^2/2 u term: the
// exact one's checks the recursion's beta terms).
TEST_P(NewtonOptimality, TheDoubleIntegratorsRecursionIsTheGenericOne) {
  const Setting s = GetParam();
  OptimalityCase c(s);
  for (const PredictionModel m : {PredictionModel::kEuler, PredictionModel::kExact}) {
    const auto model = std::make_shared<DoubleIntegrator>(m);
    double beta = 0.0;
    ASSERT_TRUE(model->IsDoubleIntegrator(c.g.step_s, &beta));
    ASSERT_EQ(beta != 0.0, m == PredictionModel::kExact);
    NewtonBestResponse structured(c.cost, model);
    NewtonBestResponse generic(c.cost, std::make_shared<Unstructured>(model));
    const std::string what = std::string(s.name) + (m == PredictionModel::kExact ? " exact model" : " Euler");
    for (const bool exact : {true, false}) {
      NewtonOptions o;
      o.tolerance = 1e-10;
      o.max_iterations = 500;
      o.exact_hessian = exact;
      std::vector<Vec3> u(c.g.steps(), Vec3::Zero()), w = u;
      std::vector<double> tu, tw;
      const NewtonResult ru = structured.Solve(c.x0, c.d, c.views, o, &u, nullptr, &tu);
      const NewtonResult rw = generic.Solve(c.x0, c.d, c.views, o, &w, nullptr, &tw);
      const std::string how = what + (exact ? ", exact Hessian" : ", Gauss-Newton");
      ASSERT_TRUE(ru.converged && rw.converged) << how;
      EXPECT_EQ(ru.iterations, rw.iterations) << how;
      ASSERT_EQ(tu.size(), tw.size()) << how;
      for (std::size_t q = 0; q < tu.size(); ++q) {
        EXPECT_NEAR(tu[q], tw[q], 1e-9 * std::max(1.0, std::abs(tw[q]))) << how << " iterate " << q;
      }
      int at_bound = 0;
      for (int k = 0; k < c.g.steps(); ++k) {
        EXPECT_LT((u[k] - w[k]).norm(), 1e-8) << how << " k=" << k;
        at_bound += std::isfinite(s.accel_max) && u[k].norm() > s.accel_max - 1e-9;
      }
      // With a bound, controls on it: the recursion held their radial directions.
      if (std::isfinite(s.accel_max)) {
        EXPECT_GT(at_bound, 0) << how;
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Settings, NewtonOptimality,
                         ::testing::Values(Setting{"free", false, kInfinity},
                                           Setting{"obstacles", true, kInfinity},
                                           Setting{"bound", false, 0.15},
                                           Setting{"obstacles_and_bound", true, 0.4}),
                         [](const ::testing::TestParamInfo<Setting>& p) { return std::string(p.param.name); });

}  // namespace

/// Drives NewtonBestResponse's private passes one by one.
class NewtonBestResponseTester {
 public:
  explicit NewtonBestResponseTester(NewtonBestResponse* br) : br_(*br) {}
  /// The iterate of controls u from x0 against the opponents, its cost and exps as a Solve
  /// computes them at its start.
  void Iterate(const DroneState& x0, const DesiredVelocity& d, std::span<const OpponentView> o,
               const std::vector<Vec3>& u) {
    br_.Resize(static_cast<int>(u.size()));
    br_.SetOpponents(o);
    br_.Rollout(x0, u, &br_.p_, &br_.v_);
    br_.CostOf(u, br_.p_, br_.v_, nullptr, d, &br_.exps_, &br_.exps_layout_);
  }
  /// The windows built again against the iterate moved by `shift` at every instant (the
  /// iterate's exps are then of another layout).
  void RebuildWindowsAround(const Vec3& shift) {
    std::vector<Vec3> q = br_.p_;
    for (Vec3& x : q) x += shift;
    br_.BuildWindows(q);
  }
  bool ExpsAreOfTheLayout() const { return br_.exps_layout_ == br_.layout_; }
  bool WindowsCoverTheIterate() const { return br_.Covers(br_.p_); }
  std::vector<Eigen::Matrix3d> GaussNewtonHessians() {
    br_.GaussNewtonHessians();
    return br_.hpp_gn_;
  }

 private:
  NewtonBestResponse& br_;
};

namespace {

// The Gauss-Newton Hessians where the windows were built again since the iterate's exponentials
// (a trial of another direction left them): computed afresh, in other windows that still cover
// the iterate or after building them again, they are the reused exponentials' to the bit, with
// obstacles and without. (Reusing the exponentials in the other windows, or not building windows
// that do not cover the iterate, fails it.)
TEST_P(NewtonOptimality, GaussNewtonHessiansAfterTheWindowsMovedAreTheReusedOnes) {
  const Setting s = GetParam();
  OptimalityCase c(s);
  std::vector<Vec3> u(c.g.steps());
  for (int k = 0; k < c.g.steps(); ++k) u[k] = Vec3(0.2 * std::sin(0.3 * k), 0.1, -0.05 * std::cos(0.2 * k));
  NewtonBestResponseTester t(&c.br);
  // First, an opponent that closes in on the coasting line and leaves again (nearest at instant
  // 10): its window's ends move with the plan the windows are built against, and so do the
  // places of the others' exponentials.
  const double cutoff = c.cost.cutoff_m();
  std::vector<Vec3> passing(c.g.steps() + 1);
  for (int k = 0; k <= c.g.steps(); ++k) {
    const Vec3 coast = c.x0.p_world + (k * c.g.step_s) * c.x0.v_world;
    passing[k] = coast + Vec3(0.0, 0.0, 0.3 + 0.1 * cutoff * std::abs(k - 10));
  }
  std::vector<OpponentView> views{{99, &passing}};
  views.insert(views.end(), c.views.begin(), c.views.end());
  t.Iterate(c.x0, c.d, views, u);
  ASSERT_TRUE(t.ExpsAreOfTheLayout());
  const std::vector<Eigen::Matrix3d> reused = t.GaussNewtonHessians();
  double norm = 0.0;
  for (const Eigen::Matrix3d& m : reused) norm += m.norm();
  ASSERT_GT(norm, 0.0) << s.name;  // the pairs (or obstacles) made some curvature
  for (const double moved : {0.2 * cutoff, 3.0 * cutoff}) {
    SCOPED_TRACE("windows built " + std::to_string(moved / cutoff) + " cutoffs below");
    t.RebuildWindowsAround(Vec3(0.0, 0.0, -moved));
    ASSERT_FALSE(t.ExpsAreOfTheLayout());
    EXPECT_EQ(t.WindowsCoverTheIterate(), moved < 0.25 * cutoff);
    const std::vector<Eigen::Matrix3d> fresh = t.GaussNewtonHessians();
    ASSERT_EQ(fresh.size(), reused.size());
    for (std::size_t k = 1; k < fresh.size(); ++k) {
      for (int e = 0; e < 9; ++e) EXPECT_EQ(fresh[k](e), reused[k](e)) << s.name << " k=" << k << " entry " << e;
    }
  }
}

// Stiff settings (beta1 = 100, beta0 = 100, R = 0.2, T = 10) from a start inside the ground and
// a cylinder: finite plans, lower cost, never NaN.
TEST(NewtonBestResponse, StiffSettingsStayFinite) {
  GameParams g;
  g.horizon_s = 10.0;
  g.beta0 = 100.0;
  g.beta1 = 100.0;
  g.d0_m = 0.2;
  g.accel_max_mps2 = 5.0;
  Obstacles obs;
  obs.cylinders.push_back({0.0, 0.0, 1.0});
  const auto paths = CrossingOpponents(g, 10, 9);
  const auto views = Views(paths);
  const RunningCost cost(g, obs);
  NewtonBestResponse br(cost, Euler());
  const DroneState x0{Vec3(0.5, 0.1, -0.05), Vec3(3, 0, 0)};  // inside both
  std::vector<Vec3> u(g.steps(), Vec3::Zero());
  Trajectory t;
  const NewtonResult r =
      br.Solve(x0, DesiredVelocity::Direction(Vec3(1, 0, 0)), views, NewtonOptions{}, &u, &t);
  EXPECT_TRUE(std::isfinite(r.cost_end));
  EXPECT_LT(r.cost_end, r.cost_start);
  for (const Vec3& p : t.p_world) EXPECT_TRUE(p.allFinite());
  for (const Vec3& a : t.a_world) EXPECT_LE(a.norm(), 5.0 + 1e-12);
}

// ---------------------------------------------------------------------------------------------
// Joint solves

class Trail final : public StepObserver {
 public:
  void OnStep(const StepView& v) override {
    states.emplace_back(v.states.begin(), v.states.end());
    gaps.push_back(v.solve->nash_gap);
    converged.push_back(v.solve->termination == Termination::kConverged);
  }
  std::vector<std::vector<DroneState>> states;
  std::vector<double> gaps;
  std::vector<bool> converged;
};

Trail Simulate(const Scenario& sc, const GameParams& g, const SolverOptions& o, double duration_s,
          int rounds = 0) {
  ControlOptions control;
  control.rounds = rounds;
  SimOptions sim;
  sim.duration_s = duration_s;
  RunMetrics metrics(sc, MetricsOptions{});
  Trail trail;
  RunInProcess(sc, g, o, control, sim, &metrics, &trail, nullptr);
  return trail;
}

double MaxDistance(const Trail& a, const Trail& b) {
  double m = 0.0;
  EXPECT_EQ(a.states.size(), b.states.size());
  for (std::size_t s = 0; s < a.states.size() && s < b.states.size(); ++s)
    for (std::size_t i = 0; i < a.states[s].size(); ++i)
      m = std::max(m, (a.states[s][i].p_world - b.states[s][i].p_world).norm());
  return m;
}

SolverOptions Paper(double tolerance) {
  SolverOptions o;
  o.method = SolverMethod::kPaper;
  o.tolerance = tolerance;
  o.max_iterations = 200000;
  o.adaptive_relaxation = true;  // the same fixed point, reached sooner (docs/method-notes.md)
  o.max_relaxation = 0.5;
  return o;
}

SolverOptions Newton(double tolerance) {
  SolverOptions o;
  o.method = SolverMethod::kNewton;
  o.tolerance = tolerance;
  return o;
}

Scenario OneOnOne(const GameParams& g) {
  ScenarioSpec spec;
  spec.kind = ScenarioKind::kOneOnOne;
  spec.drones = 2;
  spec.start_distance_m = 10.0;
  spec.perturbation_m = 0.05;
  return MakeScenario(spec, g);
}

// Where the paper scheme converges (run to 1e-8), the newton solve lands on its fixed point: the
// one-on-one case at T = 2.5 and 5 (targets, so v0 is given as docs/method.md says) and a 10-drone
// head-on (both run to convergence at every step).
TEST(NewtonJointSolve, LandsOnThePaperSchemesFixedPoint) {
  for (double horizon : {2.5, 5.0}) {
    GameParams g;
    g.horizon_s = horizon;
    const Scenario sc = OneOnOne(g);
    const Trail paper = Simulate(sc, g, Paper(1e-8), 7.0);
    const Trail newton = Simulate(sc, g, Newton(1e-10), 7.0);
    for (bool c : paper.converged) ASSERT_TRUE(c) << "the reference did not converge";
    EXPECT_LT(MaxDistance(paper, newton), 1e-4) << "T = " << horizon;
  }
}

// In a group the closed loop amplifies any difference (two converged solvers' runs part by
// 1e-6 m within 2 s and by 1e-3 m later), so the fixed points are compared where they are
// defined: one control instant from the same states, both cold, at the start, while the groups
// close in and during the encounter of a 10-drone head-on. The first second of the plans is
// compared: at the far end of a 5 s horizon the equilibrium is nearly flat (during the
// encounter the two plans' ends part by 3.5e-4 m), while the part that is flown agrees to far
// better than 1e-4. Both Nash gaps below 1e-12: since the proximity term falls to 0 at the
// cutoff instead of jumping there (by h beta0 d0 e^-12 = 6e-7), no best response stalls on it
// (at step 125 one did, with a model decrease of 2.3e-8, which was taken for converged).
TEST(NewtonJointSolve, LandsOnThePaperSchemesFixedPointInAGroup) {
  GameParams g;
  g.proximity_gradient = ProximityGradient::kPaperTables;
  g.accel_max_mps2 = 5.0;
  ScenarioSpec spec;
  spec.kind = ScenarioKind::kHeadOn;
  spec.drones = 10;
  spec.min_separation_m = 0.2;
  const Scenario sc = MakeScenario(spec, g);
  const Trail run = Simulate(sc, g, Paper(1e-6), 14.0);
  std::vector<DesiredVelocity> desired;
  for (const DroneSetup& d : sc.drones) desired.push_back(d.desired);
  for (int step : {0, 60, 125, 135}) {
    JointSolver paper(g, Paper(1e-9), sc.obstacles, 10);
    SolverOptions n = Newton(1e-12);
    JointSolver newton(g, n, sc.obstacles, 10);
    const SolveSummary sp = paper.Solve(run.states[step], desired, 1);
    const SolveSummary sn = newton.Solve(run.states[step], desired, 1);
    ASSERT_EQ(sp.termination, Termination::kConverged) << "step " << step;
    ASSERT_EQ(sn.termination, Termination::kConverged) << "step " << step << " gap " << sn.nash_gap;
    // The first second of the plans (what is flown before the plan is remade ten times over).
    double d = 0.0;
    for (int i = 0; i < 10; ++i)
      for (int k = 0; k <= 10; ++k)
        d = std::max(d, (paper.agent(i).trajectory().p_world[k] - newton.agent(i).trajectory().p_world[k]).norm());
    EXPECT_LE(sn.nash_gap, 1e-12);
    EXPECT_LT(d, 1e-4) << "step " << step;
  }
}

// One-on-one at T = 10, where the paper scheme stays at its iteration cap at every step, and
// every Table 1 case: converged (Nash gap below tolerance) at every control step.
TEST(NewtonJointSolve, EveryTable1CaseConvergesAtEveryStep) {
  struct Case {
    double horizon, d0, beta0;
  };
  for (const Case& c : {Case{2.5, 0.1, 10}, Case{5, 0.1, 10}, Case{10, 0.1, 10}, Case{5, 0.05, 10},
                        Case{5, 0.2, 10}, Case{5, 0.1, 1}, Case{5, 0.1, 100}}) {
    for (ProximityGradient scaling : {ProximityGradient::kAsWritten, ProximityGradient::kPaperTables}) {
      GameParams g;
      g.horizon_s = c.horizon;
      g.d0_m = c.d0;
      g.beta0 = c.beta0;
      g.proximity_gradient = scaling;
      const Trail t = Simulate(OneOnOne(g), g, Newton(1e-6), 12.0);
      ASSERT_EQ(t.converged.size(), 120u);
      for (std::size_t s = 0; s < t.converged.size(); ++s) {
        ASSERT_TRUE(t.converged[s]) << "T " << c.horizon << " R " << c.d0 << " beta0 " << c.beta0
                                    << " " << ToString(scaling) << " step " << s;
        ASSERT_LE(t.gaps[s], 1e-6);
      }
    }
  }
}

// The potential Phi = sum_i own_i + sum_{i<j} pair_ij (docs/method.md section 4b) of the current
// plans: own_i is J_i against nobody, pair_ij what j adds to J_i.
double Potential(std::vector<AgentSolver>& agents) {
  const int n = static_cast<int>(agents.size());
  double phi = 0.0;
  for (int i = 0; i < n; ++i) {
    AgentSolver& a = agents[i];
    const double own = a.Cost({});
    phi += own;
    for (int j = i + 1; j < n; ++j) {
      const OpponentView v{j, &agents[j].trajectory().p_world};
      phi += a.Cost({&v, 1}) - own;
    }
  }
  return phi;
}

/// A 12-drone head-on (0.3 m apart within a group) with the groups' starts pulled towards each
/// other by `squeeze` (their x times it), so that they interact from the first period.
Scenario DenseHeadOn(const GameParams& g, double squeeze) {
  ScenarioSpec spec;
  spec.kind = ScenarioKind::kHeadOn;
  spec.drones = 12;
  spec.min_separation_m = 0.3;
  Scenario sc = MakeScenario(spec, g);
  for (DroneSetup& d : sc.drones) d.initial.p_world.x() *= squeeze;
  return sc;
}

// Gauss-Seidel over the colouring: Phi decreases at every colour class played, hence at every
// sweep, in a dense 12-drone head-on without faults (with either colouring; on this start both
// give the same classes: SweepsPlayTheColouringAskedFor tells them apart).
void PotentialDescends(Colouring colouring) {
  GameParams g;
  g.proximity_gradient = ProximityGradient::kPaperTables;
  const Scenario sc = DenseHeadOn(g, 0.12);
  const int n = static_cast<int>(sc.drones.size());
  SolverOptions o = Newton(1e-12);
  o.colouring = colouring;
  std::vector<AgentSolver> agents;
  auto model = Euler();
  for (int i = 0; i < n; ++i) agents.emplace_back(g, sc.obstacles, model, SolverMethod::kNewton);
  std::vector<const std::vector<Vec3>*> live(n);
  for (int i = 0; i < n; ++i) {
    agents[i].Begin(sc.drones[i].initial, sc.drones[i].desired, false, 0);
    agents[i].Forward();
    live[i] = &agents[i].trajectory().p_world;
  }
  std::vector<double> phi{Potential(agents)};
  class Players final : public SweepPlayers {
   public:
    Players(std::vector<AgentSolver>* a, const SolverOptions& o, std::vector<double>* phi)
        : a_(a), o_(o), phi_(phi) {}
    void Play(std::span<const int> members, const std::vector<std::vector<OpponentView>>& nb,
              std::vector<ResponseReport>* out) override {
      for (int i : members) {
        const SolveSummary s = (*a_)[i].BestResponse(nb[i], o_);
        (*out)[i] = {s.iterations, s.residual, s.termination};
      }
      phi_->push_back(Potential(*a_));
    }

   private:
    std::vector<AgentSolver>* a_;
    SolverOptions o_;
    std::vector<double>* phi_;
  } players(&agents, o, &phi);
  std::vector<bool> plays(n, true);
  const SweepInputs in{live, &plays, nullptr, agents.front().cost().cutoff_m()};
  const SolveSummary s = RunSweeps(o, 30, in, &players);
  EXPECT_EQ(s.termination, Termination::kConverged);
  EXPECT_GE(s.colours, 2);
  EXPECT_GT(phi.size(), static_cast<std::size_t>(s.colours));
  for (std::size_t q = 1; q < phi.size(); ++q) {
    EXPECT_LE(phi[q], phi[q - 1] + 1e-12 * std::abs(phi[0])) << "colour class " << q;
  }
  EXPECT_LT(phi.back(), phi.front());
}

TEST(NewtonJointSolve, PotentialDecreasesAtEverySweep) {
  for (Colouring colouring : {Colouring::kGreedy, Colouring::kSaturation}) {
    SCOPED_TRACE(ToString(colouring));
    PotentialDescends(colouring);
  }
}

// The sweeps play the classes of the colouring asked for: a star of four hovering drones whose
// centre has the largest id (its leaves are not neighbours of each other) plays the leaves
// first in id order, the centre first by saturation.
TEST(NewtonJointSolve, SweepsPlayTheColouringAskedFor) {
  const int K = 10;
  const std::vector<Vec3> at = {Vec3(1, 0, 1), Vec3(-0.5, 0.87, 1), Vec3(-0.5, -0.87, 1),
                                Vec3(0, 0, 1)};
  std::vector<std::vector<Vec3>> paths;
  for (const Vec3& p : at) paths.emplace_back(K + 1, p);
  std::vector<const std::vector<Vec3>*> live;
  for (const auto& p : paths) live.push_back(&p);
  class Hover final : public SweepPlayers {
   public:
    explicit Hover(std::vector<std::vector<int>>* played) : played_(played) {}
    void Play(std::span<const int> members, const std::vector<std::vector<OpponentView>>&,
              std::vector<ResponseReport>* out) override {
      played_->emplace_back(members.begin(), members.end());
      for (int i : members) (*out)[i] = {1, 0.0, Termination::kConverged};
    }

   private:
    std::vector<std::vector<int>>* played_;
  };
  const std::vector<bool> plays(4, true);
  const double margin = 1.0 / kNeighbourReach;  // reach 1 m: the centre 1 m from each leaf
  for (Colouring colouring : {Colouring::kGreedy, Colouring::kSaturation}) {
    SolverOptions o = Newton(1e-6);
    o.colouring = colouring;
    std::vector<std::vector<int>> played;
    Hover players(&played);
    const SweepInputs in{live, &plays, nullptr, margin * 1.01};
    const SolveSummary s = RunSweeps(o, 5, in, &players);
    EXPECT_EQ(s.colours, 2) << ToString(colouring);
    ASSERT_GE(played.size(), 2u) << ToString(colouring);
    const std::vector<int> leaves{0, 1, 2}, centre{3};
    EXPECT_EQ(played[0], colouring == Colouring::kGreedy ? leaves : centre) << ToString(colouring);
    EXPECT_EQ(played[1], colouring == Colouring::kGreedy ? centre : leaves) << ToString(colouring);
  }
}

/// The game's schedule, except that the period's first call plays `first` sweeps and leaves the
/// rest to the gap check's Resume (the game's own).
class SweepsFirst final : public Schedule {
 public:
  SweepsFirst(Schedule* game, const SolverOptions& options, int first)
      : game_(game), options_(options), first_(first) {}
  SolveSummary Negotiate(Negotiation* n, SweepRecord* record, bool* joint_failed) override {
    *joint_failed = false;
    NegotiationPlayers players(n);
    return RunSweeps(options_, first_, n->Inputs(), &players, record);
  }
  bool MeasuresNashGap() const override { return game_->MeasuresNashGap(); }
  bool KeepsRecord() const override { return game_->KeepsRecord(); }
  bool ChecksBeforeStop(const SolveSummary& s) const override { return game_->ChecksBeforeStop(s); }
  bool Resume(Negotiation* n, SweepRecord* record, std::span<const double> gaps, bool lost,
              SolveSummary* s) override {
    return game_->Resume(n, record, gaps, lost, s);
  }

 private:
  Schedule* game_;
  SolverOptions options_;
  int first_;
};

struct Period {
  SolveSummary summary;
  std::vector<Commitment> plans;
  long best_responses = 0;  // the members of the rounds played (check rounds aside)
  std::vector<int> lost;
  long checks_of_misreported = 0;  // check rounds the misreported drone played in
};

/// The in-process pool, counting the best responses played; it can lose a drone in the first
/// gap check (a planner process that dies then), and misreport one drone's gap in every check
/// (a planner whose gap estimate stays above tolerance while its best response never moves).
class CountingPool final : public ForwardingPool {
 public:
  CountingPool(const PlannerHost::Factory& make, std::span<const DesiredVelocity> desired, int sub)
      : ForwardingPool(make, desired, sub, 1) {}
  void Play(std::span<const int> members, const std::vector<std::vector<OpponentView>>& neighbours,
            const RoundRequest& request) override {
    if (!request.check) played += static_cast<long>(members.size());
    ForwardingPool::Play(members, neighbours, request);
    misreported_ = false;
    if (request.check && misreport >= 0 &&
        std::find(members.begin(), members.end(), misreport) != members.end()) {
      misreported_ = true;
      ++checks_of_misreported;
      wrong_ = inner().report(misreport);
      wrong_.residual = 1.0;
    }
    if (request.check && lose_in_check >= 0) {
      AddLoss(lose_in_check, "died in the gap check");
      lose_in_check = -1;
    }
  }
  const RoundReport& report(int i) const override {
    return misreported_ && i == misreport ? wrong_ : ForwardingPool::report(i);
  }
  long played = 0;
  int lose_in_check = -1;
  int misreport = -1;
  long checks_of_misreported = 0;

 private:
  bool misreported_ = false;  // the last round was a check the misreported drone played in
  RoundReport wrong_;
};

/// One period of a dense 12-drone head-on from its start, three of its drones far from any
/// other, negotiated by the game's schedule (first = 0) or by SweepsFirst around it.
Period NegotiateFirstPeriod(int first, int max_sweeps, int lose_in_check = -1, int misreport = -1) {
  GameParams g;
  g.accel_max_mps2 = 5.0;
  Scenario sc = DenseHeadOn(g, 0.15);
  const int n = static_cast<int>(sc.drones.size());
  for (int i = 3; i < n; i += 4) sc.drones[i].initial.p_world.y() += 20.0 * i;  // each alone
  SolverOptions o = Newton(1e-6);
  o.max_sweeps = max_sweeps;
  const ControlOptions control;
  const PlannerSetup setup = MakePlannerSetup(g, o, sc.obstacles, control);
  const int sub = SubstepsPerPeriod(control, g);
  std::vector<DesiredVelocity> desired;
  std::vector<DroneState> states;
  for (const DroneSetup& d : sc.drones) {
    desired.push_back(d.desired);
    states.push_back(d.initial);
  }
  CountingPool pool(PlannerFactory(AlgorithmOf(control), setup), desired, sub);
  pool.lose_in_check = lose_in_check;
  pool.misreport = misreport;
  Negotiation negotiation(&pool, o, n, RunningCost(g, sc.obstacles).cutoff_m(), sub, g.steps() + 1);
  const std::unique_ptr<Schedule> game = AlgorithmOf(control).make_schedule(setup);
  SweepsFirst short_first(game.get(), o, first);
  Period p;
  // A drone that no longer plays is seen hovering where it started (the control loop's stand-in
  // is its last plan shifted).
  std::vector<std::vector<Vec3>> hover(n);
  for (int i = 0; i < n; ++i) hover[i].assign(g.steps() + 1, states[i].p_world);
  p.summary = negotiation.Run(first > 0 ? &short_first : game.get(), 0, states,
                              std::vector<bool>(n, true), nullptr,
                              [&](int i) { return &hover[i]; });
  for (int i = 0; i < n; ++i) p.plans.push_back(pool.commitment(i));
  p.best_responses = pool.played;
  p.checks_of_misreported = pool.checks_of_misreported;
  for (const PoolLoss& l : negotiation.losses()) p.lost.push_back(l.drone);
  return p;
}

// The sweeps go on where they stopped while a gap check finds a drone above tolerance: sweeps
// stopped after the first or the second (the gaps of drones whose neighbours moved after them
// are then above tolerance) resume from the record and commit the very plans, to the bit, of
// the sweeps run without a stop, in as many sweeps and best responses (the check leaves every
// plan as it is, and the drones that answered already, the lone ones, do not play again). Stopped
// before the last, they resume or their gaps are within tolerance already. With a budget of one
// sweep nothing resumes, and the step counts as unconverged.
TEST(NewtonJointSolve, SweepsResumeWhereAGapCheckStoppedThem) {
  const Period plain = NegotiateFirstPeriod(0, 100);
  ASSERT_GE(plain.summary.sweeps, 4);
  EXPECT_EQ(plain.summary.termination, Termination::kConverged);
  EXPECT_LE(plain.summary.nash_gap, 1e-6);
  EXPECT_LT(plain.best_responses, 12L * plain.summary.sweeps);  // some answered already
  for (int first : {1, 2, plain.summary.sweeps - 1}) {
    SCOPED_TRACE("sweeps first: " + std::to_string(first));
    const Period resumed = NegotiateFirstPeriod(first, 100);
    if (first > 2 && resumed.summary.resumes == plain.summary.resumes) {
      EXPECT_EQ(resumed.summary.sweeps, first);  // every gap within tolerance: no need
      EXPECT_LE(resumed.summary.nash_gap, 1e-6);
      continue;
    }
    EXPECT_EQ(resumed.summary.resumes, plain.summary.resumes + 1);
    EXPECT_EQ(resumed.summary.sweeps, plain.summary.sweeps);
    EXPECT_EQ(resumed.best_responses, plain.best_responses);
    EXPECT_EQ(resumed.summary.iterations, plain.summary.iterations);
    EXPECT_EQ(resumed.summary.termination, Termination::kConverged);
    // (the drones a check found above tolerance are measured again: more gaps, the same plans)
    EXPECT_GE(resumed.summary.nash_gap, plain.summary.nash_gap);
    EXPECT_LE(resumed.summary.nash_gap, 1e-6);
    ASSERT_EQ(resumed.plans.size(), plain.plans.size());
    for (std::size_t i = 0; i < plain.plans.size(); ++i) {
      EXPECT_TRUE(resumed.plans[i].p_world == plain.plans[i].p_world) << "drone " << i;
      EXPECT_TRUE(resumed.plans[i].a_world == plain.plans[i].a_world) << "drone " << i;
    }
  }
  const Period budget = NegotiateFirstPeriod(1, 1);
  EXPECT_EQ(budget.summary.resumes, 0);
  EXPECT_EQ(budget.summary.sweeps, 1);
  EXPECT_EQ(budget.summary.termination, Termination::kMaxIterations);
  EXPECT_GT(budget.summary.nash_gap, 1e-6);
  EXPECT_GT(budget.summary.gap_unconverged_drones, 0);
  EXPECT_TRUE(plain.lost.empty());
}

// A drone lost in the gap check (its planner gone) is seen from then on as the caller predicts
// it (here: hovering), another prediction than the one its neighbours answered: the sweeps
// resume even where every gap measured was within tolerance (the sweeps had ended where they end
// without the loss), those neighbours play again against it, and the period converges.
TEST(NewtonJointSolve, ResumedSweepsGoOnWithoutADroneLostInTheGapCheck) {
  const Period plain = NegotiateFirstPeriod(0, 100);
  for (int first : {1, plain.summary.sweeps}) {
    SCOPED_TRACE("sweeps first: " + std::to_string(first));
    const Period p = NegotiateFirstPeriod(first, 100, 0);
    EXPECT_EQ(p.lost, std::vector<int>{0});
    EXPECT_GE(p.summary.resumes, 1);
    EXPECT_EQ(p.summary.termination, Termination::kConverged);
    EXPECT_LE(p.summary.nash_gap, 1e-6);
    EXPECT_NE(p.plans[1].p_world, plain.plans[1].p_world);  // (drone 1 flew near drone 0)
    // Lost where the sweeps had ended: every best response beyond the plain run's answers it.
    if (first == plain.summary.sweeps) {
      EXPECT_GT(p.best_responses, plain.best_responses);
    }
  }
}

// A drone a gap check found above tolerance is checked again after the sweeps resumed, whatever
// the record says of its answer since (a best response that stops where it started reports
// converged): its gap is never taken as 0 unmeasured. After one sweep drone 1's gap is checked,
// and misreported above tolerance in every check (a gap estimate that stays high while the best
// response never moves); the sweeps resume, drone 1 plays again and none of its neighbours moves
// after it, so only the rule puts it in the next check round: its gap stands and the step is
// unconverged. (Without the rule it is checked once, and the step counts as converged.)
TEST(NewtonJointSolve, ADroneFoundAboveToleranceIsCheckedAgain) {
  const Period honest = NegotiateFirstPeriod(1, 100);
  ASSERT_GE(honest.summary.resumes, 1);  // the others' gaps were above tolerance: a second check
  EXPECT_EQ(honest.summary.termination, Termination::kConverged);
  const Period p = NegotiateFirstPeriod(1, 100, -1, 1);
  EXPECT_GE(p.checks_of_misreported, 2);
  EXPECT_EQ(p.summary.nash_gap, 1.0);
  EXPECT_EQ(p.summary.gap_unconverged_drones, 1);
  EXPECT_EQ(p.summary.termination, Termination::kMaxIterations);
}

TEST(ColourGraph, NeighboursNeverShareAColour) {
  std::mt19937 rng(1);
  const int n = 60;
  std::vector<std::vector<int>> graph(n);
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      if (rng() % 7 == 0) {
        graph[i].push_back(j);
        graph[j].push_back(i);
      }
  for (auto& l : graph) std::sort(l.begin(), l.end());
  std::vector<bool> plays(n, true);
  plays[3] = false;
  for (Colouring order : {Colouring::kGreedy, Colouring::kSaturation}) {
    SCOPED_TRACE(ToString(order));
    std::vector<int> colour;
    const int colours = ColourGraph(graph, plays, &colour, order);
    EXPECT_EQ(colour[3], -1);
    for (int i = 0; i < n; ++i) {
      if (!plays[i]) continue;
      EXPECT_GE(colour[i], 0);
      EXPECT_LT(colour[i], colours);
      for (int j : graph[i]) {
        if (plays[j]) {
          EXPECT_NE(colour[i], colour[j]);
        }
      }
    }
  }
}

// A crown graph (a_q, b_q for q < m; a_q ~ b_r for q != r) in the order a_0, b_0, a_1, b_1, ...
// takes the greedy colouring m colours, one per pair; by saturation, which colours any bipartite
// graph with two, it takes two. The saturation order is deterministic: colour 0 on every a (a_0
// is the first of the largest degree and the smallest id), 1 on every b.
TEST(ColourGraph, SaturationColoursACrownGraphWithTwo) {
  const int m = 8, n = 2 * m;
  std::vector<std::vector<int>> graph(n);
  for (int q = 0; q < m; ++q)
    for (int r = 0; r < m; ++r)
      if (q != r) graph[2 * q].push_back(2 * r + 1), graph[2 * r + 1].push_back(2 * q);
  for (auto& l : graph) std::sort(l.begin(), l.end());
  const std::vector<bool> plays(n, true);
  std::vector<int> colour;
  EXPECT_EQ(ColourGraph(graph, plays, &colour, Colouring::kGreedy), m);
  EXPECT_EQ(ColourGraph(graph, plays, &colour, Colouring::kSaturation), 2);
  for (int q = 0; q < m; ++q) {
    EXPECT_EQ(colour[2 * q], 0) << q;
    EXPECT_EQ(colour[2 * q + 1], 1) << q;
  }
}

// A star whose centre has the largest id: greedy in id order colours the leaves 0 and the centre
// 1; by saturation the centre goes first (all unsaturated, it has the most neighbours), so 0.
TEST(ColourGraph, SaturationTakesTheMostNeighboursFirst) {
  const std::vector<std::vector<int>> graph = {{3}, {3}, {3}, {0, 1, 2}};
  const std::vector<bool> plays(4, true);
  std::vector<int> colour;
  EXPECT_EQ(ColourGraph(graph, plays, &colour, Colouring::kGreedy), 2);
  EXPECT_EQ(colour, (std::vector<int>{0, 0, 0, 1}));
  EXPECT_EQ(ColourGraph(graph, plays, &colour, Colouring::kSaturation), 2);
  EXPECT_EQ(colour, (std::vector<int>{1, 1, 1, 0}));
}

// Candidates carried from an earlier period give exactly the neighbour lists of new ones, over
// periods whose predictions shift along their paths, jitter and turn, with drones that sit out
// some periods and one whose prediction is not finite for a period: the lists each class plays
// against are the new ones', a period carries them exactly when no two drones have moved by more
// than the slack together, and both happen. A record of another margin, a drone seen only now
// or a prediction of another length carries nothing.
TEST(CarryCandidates, ListsFromCarriedCandidatesAreTheExactOnes) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int n = 60, K = 50;
  const double margin = 0.4;  // reach 0.6 m, candidates 0.8 m, slack 0.2 m
  const double slack = (kCandidateReach - kNeighbourReach) * margin;
  std::vector<std::vector<Vec3>> paths(n, std::vector<Vec3>(K + 1));
  std::vector<const std::vector<Vec3>*> live(n);
  for (int i = 0; i < n; ++i) live[i] = &paths[i];
  std::vector<bool> plays(n, true);
  SweepInputs in{live, &plays, nullptr, margin, nullptr};
  // Each class's lists against new ones; then its even members' predictions move a little.
  class Checking final : public SweepPlayers {
   public:
    Checking(const SweepInputs& in, std::vector<std::vector<Vec3>>* paths, std::mt19937* rng)
        : in_(in), paths_(paths), rng_(rng) {}
    void Play(std::span<const int> members, const std::vector<std::vector<OpponentView>>& nb,
              std::vector<ResponseReport>* out) override {
      // A period that carries plays its first class from the candidates carried (RunSweeps
      // found none anew).
      if (carry_from) {
        EXPECT_TRUE(record->candidates.start == *carry_from) << "the carry was not used";
        carry_from = nullptr;
      }
      std::vector<std::vector<OpponentView>> fresh;
      MemberNeighbours(in_, members, &fresh, nullptr);
      std::uniform_real_distribution<double> u(-0.01, 0.01);
      for (int i : members) {
        ASSERT_EQ(nb[i].size(), fresh[i].size()) << "drone " << i;
        for (std::size_t q = 0; q < nb[i].size(); ++q) EXPECT_EQ(nb[i][q].id, fresh[i][q].id);
        pairs += nb[i].size();
        if (i % 2 == 0) {  // (the others keep theirs: unchanged within the period)
          for (Vec3& p : (*paths_)[i]) p += Vec3(u(*rng_), u(*rng_), 0.0);
        }
        (*out)[i] = ResponseReport{};
      }
    }
    std::size_t pairs = 0;
    const SweepRecord* record = nullptr;
    const std::vector<std::vector<Vec3>>* carry_from = nullptr;  // set: the period carries

   private:
    const SweepInputs& in_;
    std::vector<std::vector<Vec3>>* paths_;
    std::mt19937* rng_;
  };
  std::vector<Vec3> origin(n), vel(n);
  for (int i = 0; i < n; ++i) {
    origin[i] = Vec3(4.0 * u(rng), 4.0 * u(rng), 0.3 * u(rng));
    vel[i] = Vec3(u(rng), u(rng), 0.1 * u(rng));
  }
  auto predict = [&](int period) {
    const double jitter = period % 7 == 3 ? 0.05 : 0.002;
    for (int i = 0; i < n; ++i) {
      for (int k = 0; k <= K; ++k) {
        paths[i][k] = origin[i] + vel[i] * (0.02 * (k + period)) +
                      jitter * Vec3(u(rng), u(rng), u(rng));
      }
    }
    if (period % 5 == 4) {  // a third of the plans turn late in the horizon (up to 0.3 m)
      for (int i = 0; i < n; i += 3) {
        const Vec3 turn = Vec3(u(rng), u(rng), 0.0).normalized();
        for (int k = 0; k <= K; ++k) paths[i][k] += (0.3 * k / K) * turn;
      }
    }
    if (period == 21) paths[11][20].x() = std::nan("");  // not finite for one period
    for (int i = 0; i < n; ++i) plays[i] = !(i % 10 == 7 && period >= 12 && period < 15);
  };
  SolverOptions options;
  options.method = SolverMethod::kNewton;
  SweepRecord record;
  Checking players(in, &paths, &rng);
  std::vector<std::vector<Vec3>> found_with;  // the predictions the candidates were found with
  int carried = 0, found = 0;
  for (int period = 0; period < 40; ++period) {
    predict(period);
    if (period > 0) {
      SweepRecord copy = record;
      CarryCandidates(in, &copy);
      double most = 0.0;
      for (int i = 0; i < n; ++i) {
        for (int k = 0; k <= K; ++k) {
          const double d = (paths[i][k] - found_with[i][k]).norm();
          most = std::isnan(d) ? std::numeric_limits<double>::infinity() : std::max(most, d);
          if (std::isnan(d)) break;
        }
        if (most == std::numeric_limits<double>::infinity()) break;
      }
      EXPECT_EQ(copy.has_candidates, 2.0 * most < slack) << "period " << period;
      if (period == 21 || period == 22) {
        EXPECT_FALSE(copy.has_candidates) << "period " << period;
      }
      (copy.has_candidates ? carried : found) += 1;
      players.carry_from = copy.has_candidates ? &found_with : nullptr;
    }
    players.record = &record;
    RunSweeps(options, 3, in, &players, &record);
    EXPECT_EQ(players.carry_from, nullptr) << "period " << period << ": no class played";
    found_with = record.candidates.start;
  }
  EXPECT_GT(carried, 5);
  EXPECT_GT(found, 3);
  EXPECT_GT(players.pairs, 0u);
  // Nothing carries to another margin, a drone seen only now, or predictions of another length.
  SweepRecord other = record;
  SweepInputs wider = in;
  wider.margin = 0.5;
  CarryCandidates(wider, &other);
  EXPECT_FALSE(other.has_candidates);
  predict(40);
  live[5] = nullptr;  // not seen (and not playing) when the candidates are found
  plays[5] = false;
  RunSweeps(options, 1, in, &players, &record);
  live[5] = &paths[5];
  plays[5] = true;
  other = record;
  CarryCandidates(in, &other);
  EXPECT_FALSE(other.has_candidates);
  RunSweeps(options, 1, in, &players, &record);
  other = record;
  CarryCandidates(in, &other);
  EXPECT_TRUE(other.has_candidates);  // (the same predictions, nudged)
  // A drone seen with no prediction (a planner that has not answered yet) when the candidates
  // are found and still now: nobody's neighbour either time, so they carry.
  predict(41);
  const std::vector<Vec3> kept9 = paths[9];
  paths[9].clear();
  RunSweeps(options, 1, in, &players, &record);
  other = record;
  CarryCandidates(in, &other);
  EXPECT_TRUE(other.has_candidates);
  paths[9] = kept9;  // a prediction again: its drone may have new neighbours
  other = record;
  CarryCandidates(in, &other);
  EXPECT_FALSE(other.has_candidates);
  paths[9].pop_back();
  other = record;
  CarryCandidates(in, &other);
  EXPECT_FALSE(other.has_candidates);
}

/// Brute force: the drones j != i within reach of i at some instant both predictions have.
std::vector<int> SameInstantNeighbours(const std::vector<std::vector<Vec3>>& paths, int i, double reach) {
  std::vector<int> out;
  for (int j = 0; j < static_cast<int>(paths.size()); ++j) {
    if (j == i) continue;
    bool near = false;
    const std::size_t m = std::min(paths[i].size(), paths[j].size());
    for (std::size_t k = 0; k < m; ++k) near = near || (paths[i][k] - paths[j][k]).squaredNorm() < reach * reach;
    if (near) out.push_back(j);
  }
  return out;
}

// The grid index finds exactly the pairs within reach at the same instant (brute force).
TEST(NeighbourIndex, MatchesTheBruteForceSameInstantTest) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-6.0, 6.0);
  const int n = 80, K = 20;
  std::vector<std::vector<Vec3>> paths(n);
  for (auto& p : paths) {
    const Vec3 s(u(rng), u(rng), 0.2 * u(rng)), v(0.1 * u(rng), 0.1 * u(rng), 0.0);
    for (int k = 0; k <= K; ++k) p.push_back(s + v * (0.1 * k));
  }
  std::vector<const std::vector<Vec3>*> live(n);
  for (int i = 0; i < n; ++i) live[i] = &paths[i];
  NeighbourIndex index;
  const double reach = 1.3;
  index.Build(live, reach);
  std::vector<int> got;
  for (int i = 0; i < n; ++i) {
    index.Query(i, paths[i], &got);
    EXPECT_EQ(got, SameInstantNeighbours(paths, i, reach)) << "drone " << i;
  }
  // The same lists from two threads querying at once (each thread has its own scratch).
  ParallelFor parallel(2);
  std::vector<std::vector<int>> lists(n);
  parallel.Run(n, [&](int i) { index.Query(i, paths[i], &lists[i]); });
  for (int i = 0; i < n; ++i) {
    index.Query(i, paths[i], &got);
    EXPECT_EQ(lists[i], got) << "drone " << i;
  }
  // An index built on two threads (the boxes in parallel) gives the same lists.
  NeighbourIndex built_in_parallel;
  built_in_parallel.Build(live, reach, &parallel);
  for (int i = 0; i < n; ++i) {
    built_in_parallel.Query(i, paths[i], &got);
    EXPECT_EQ(got, SameInstantNeighbours(paths, i, reach)) << "drone " << i;
  }
}

// Stretches whose boxes are apart are skipped by the index's same-instant test (StretchBoxes):
// paths that cross the same places at other times, meet for one instant, are of other lengths
// or hold a point that is not a number give the brute-force lists all the same.
TEST(NeighbourIndex, SkippedStretchesChangeNoList) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int n = 120, K = 50;
  std::vector<std::vector<Vec3>> paths(n);
  for (int i = 0; i < n; ++i) {
    const Vec3 s(4.0 * u(rng), 4.0 * u(rng), 0.5 * u(rng)), v(u(rng), u(rng), 0.1 * u(rng));
    const double w = 2.0 + u(rng);
    const int points = i % 17 == 0 ? K - 9 : K + 1;  // some shorter predictions
    for (int k = 0; k < points; ++k) {
      const double t = 0.1 * k;
      paths[i].push_back(s + v * t + 0.3 * Vec3(std::sin(w * t), std::cos(w * t), 0.0));
    }
  }
  // Two on one line in opposite directions, the same place 2 s apart: their boxes overlap.
  paths[1].clear();
  paths[2].clear();
  for (int k = 0; k <= K; ++k) {
    paths[1].push_back(Vec3(-2.5 + 0.1 * k, 9.0, 0.0));
    paths[2].push_back(Vec3(4.5 - 0.1 * k, 9.0, 0.0));
  }
  paths[7][23].y() = std::nan("");  // one point not a number: its box may still be finite
  std::vector<const std::vector<Vec3>*> live(n);
  for (int i = 0; i < n; ++i) live[i] = &paths[i];
  const double reach = 0.6;
  NeighbourIndex index;
  index.Build(live, reach);
  std::vector<int> got;
  int pairs = 0;
  for (int i = 0; i < n; ++i) {
    index.Query(i, paths[i], &got);
    const std::vector<int> want = SameInstantNeighbours(paths, i, reach);
    if (i != 7) {  // (7's own box may not be finite: then it is nobody's neighbour)
      EXPECT_EQ(got, want) << "drone " << i;
      // A prediction that is not the indexed one (its stretches computed for the query).
      const std::vector<Vec3> copy = paths[i];
      std::vector<int> again;
      index.Query(i, copy, &again);
      EXPECT_EQ(again, want) << "drone " << i << ", a copy";
    }
    pairs += static_cast<int>(want.size());
  }
  EXPECT_GT(pairs, 2 * n);  // the lists are not all empty
  index.Query(1, paths[1], &got);
  EXPECT_NE(std::find(got.begin(), got.end(), 2), got.end());  // they meet at k = 35
}

}  // namespace
}  // namespace dronegame
