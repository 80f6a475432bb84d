// Co-states are the gradient of the discrete cost: finite differences of J against lambda, for a
// drone with neighbours, a cylinder and the ground. This pins the signs of docs/method.md section 3.
#include <gtest/gtest.h>

#include "dronegame/core/cost.h"
#include "dronegame/core/scenario.h"
#include "dronegame/core/solver.h"

namespace dronegame {
namespace {

struct GradCase {
  GameParams game;
  Obstacles obstacles;
  DesiredVelocity desired = DesiredVelocity::Direction(Vec3(1, 0, 0));
  DroneState x0{Vec3(-1.0, 0.05, 0.4), Vec3(0.8, 0.1, 0.0)};
  std::vector<std::vector<Vec3>> opponent_paths;
  std::vector<OpponentView> opponents;
  std::vector<Vec3> u;
};

GradCase MakeSetup(ProximityGradient g, PredictionModel m, double discount) {
  GradCase s;
  s.game.horizon_s = 2.0;
  s.game.step_s = 0.1;
  s.game.d0_m = 0.3;
  s.game.d1_m = 0.2;
  s.game.beta1 = 2.0;
  s.game.discount = discount;
  s.game.proximity_gradient = g;
  s.game.prediction = m;
  s.obstacles.ground_plane = true;
  s.obstacles.cylinders.push_back({0.5, 0.9, 0.5});
  const int k = s.game.steps();
  Rng rng(7);
  s.opponent_paths.resize(2);
  for (int j = 0; j < 2; ++j) {
    for (int i = 0; i <= k; ++i) {
      const double t = i * s.game.step_s;
      s.opponent_paths[j].push_back(Vec3(1.0 - (0.7 + 0.2 * j) * t, 0.2 - 0.3 * j + 0.05 * t, 0.5));
    }
  }
  for (int j = 0; j < 2; ++j) s.opponents.push_back({j + 1, &s.opponent_paths[j]});
  for (int i = 0; i < k; ++i) s.u.push_back(Vec3(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1)));
  return s;
}

class CostateGradient : public ::testing::TestWithParam<std::tuple<ProximityGradient, PredictionModel, double>> {};

TEST_P(CostateGradient, MatchesFiniteDifferencesOfTheCost) {
  const auto [grad, model_kind, discount] = GetParam();
  GradCase s = MakeSetup(grad, model_kind, discount);
  const DoubleIntegrator model(model_kind);
  const RunningCost cost(s.game, s.obstacles);
  Trajectory traj;
  EvaluateCost(s.game, s.obstacles, model, s.desired, s.x0, s.u, s.opponents, &traj);
  Costates lambda;
  lambda.Resize(s.game.steps());
  BackwardSweep(cost, model, s.desired, traj, s.opponents, &lambda);

  auto J = [&](const DroneState& x0, const std::vector<Vec3>& u) {
    return EvaluateCost(s.game, s.obstacles, model, s.desired, x0, u, s.opponents);
  };
  const double eps = 1e-6;
  const double h = s.game.step_s;
  // dJ/dx0 = (df/dx)^T lambda_0: the co-state is the gradient of the cost-to-go.
  Vec3 expect_r, expect_v;
  model.StateVjp(s.x0, s.u[0], h, lambda.lambda_r[0], lambda.lambda_v[0], &expect_r, &expect_v);
  for (int a = 0; a < 3; ++a) {
    DroneState p = s.x0, m = s.x0;
    p.p_world[a] += eps;
    m.p_world[a] -= eps;
    EXPECT_NEAR((J(p, s.u) - J(m, s.u)) / (2 * eps), expect_r[a], 1e-6 * (1 + std::abs(expect_r[a])));
    p = m = s.x0;
    p.v_world[a] += eps;
    m.v_world[a] -= eps;
    EXPECT_NEAR((J(p, s.u) - J(m, s.u)) / (2 * eps), expect_v[a], 1e-6 * (1 + std::abs(expect_v[a])));
  }
  // dJ/du_k = h w_k u_k + B^T lambda_k, for every k.
  for (int k = 0; k < s.game.steps(); ++k) {
    for (int a = 0; a < 3; ++a) {
      auto up = s.u, um = s.u;
      up[k][a] += eps;
      um[k][a] -= eps;
      double bt = h * lambda.lambda_v[k][a];
      if (model_kind == PredictionModel::kExact) bt += 0.5 * h * h * lambda.lambda_r[k][a];
      const double expect = h * DiscountWeight(s.game, k) * s.u[k][a] + bt;
      EXPECT_NEAR((J(s.x0, up) - J(s.x0, um)) / (2 * eps), expect, 1e-6 * (1 + std::abs(expect)))
          << "k=" << k << " axis=" << a;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    AllVariants, CostateGradient,
    ::testing::Values(std::make_tuple(ProximityGradient::kAsWritten, PredictionModel::kEuler, 0.0),
                      std::make_tuple(ProximityGradient::kPaperTables, PredictionModel::kEuler, 0.0),
                      std::make_tuple(ProximityGradient::kAsWritten, PredictionModel::kExact, 0.0),
                      std::make_tuple(ProximityGradient::kAsWritten, PredictionModel::kEuler, 0.3)));

TEST(RunningCost, ProximityGradientPointsTowardsTheOtherDrone) {
  // dL/dr_i = (beta0/d0) exp(-d/d0) n_ij with n_ij from i towards j: the co-state lambda_r grows
  // towards the neighbour, so u = -lambda_v pushes away from it.
  GameParams g;
  Obstacles none;
  none.ground_plane = false;
  const RunningCost cost(g, none);
  const std::vector<Vec3> other = {Vec3(0.2, 0, 0)};
  const OpponentView view{1, &other};
  Vec3 dr, dv;
  cost.Gradient({Vec3::Zero(), Vec3(1, 0, 0)}, Vec3(1, 0, 0), std::span(&view, 1), 0, &dr, &dv);
  EXPECT_NEAR(dr.x(), g.beta0 / g.d0_m * std::exp(-0.2 / g.d0_m), 1e-12);
  EXPECT_NEAR(dr.y(), 0.0, 1e-15);
  EXPECT_NEAR(dv.norm(), 0.0, 1e-15);  // at the desired velocity
}

TEST(RunningCost, StrayGradientHasTheCorrectedSign) {
  // dL/dv = -alpha (v0 - v): a drone slower than v0 gets a negative lambda_v, hence u > 0.
  GameParams g;
  Obstacles none;
  none.ground_plane = false;
  const RunningCost cost(g, none);
  Vec3 dr, dv;
  cost.Gradient({Vec3::Zero(), Vec3(0.5, 0, 0)}, Vec3(1, 0, 0), {}, 0, &dr, &dv);
  EXPECT_LT(dv.x(), 0.0);
}

TEST(RunningCost, CostStaysFiniteDeepInsideAnObstacle) {
  GameParams g;
  Obstacles ground;
  const RunningCost cost(g, ground);
  Vec3 dr, dv;
  const DroneState deep{Vec3(0, 0, -500), Vec3::Zero()};
  EXPECT_TRUE(std::isfinite(cost.Value(deep, Vec3::Zero(), {}, 0)));
  cost.Gradient(deep, Vec3::Zero(), {}, 0, &dr, &dv);
  EXPECT_NEAR(dr.z(), -g.beta1 / g.d1_m, 1e-12);  // the contact slope, pushing up
}

}  // namespace
}  // namespace dronegame
