#include "dronegame/core/dynamics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace dronegame {
namespace {

TEST(DoubleIntegrator, ExactStepMatchesClosedForm) {
  const DroneState x{Vec3(1, 2, 3), Vec3(0.5, -1, 0)};
  const Vec3 u(0.2, 0.4, -9.81);
  const double dt = 0.7;
  const DroneState y = DoubleIntegrator::ExactStep(x, u, dt);
  EXPECT_TRUE(y.p_world.isApprox(x.p_world + dt * x.v_world + 0.5 * dt * dt * u, 1e-15));
  EXPECT_TRUE(y.v_world.isApprox(x.v_world + dt * u, 1e-15));
  // Two half steps equal one whole step: exact for constant acceleration.
  const DroneState h = DoubleIntegrator::ExactStep(DoubleIntegrator::ExactStep(x, u, dt / 2), u, dt / 2);
  EXPECT_NEAR((h.p_world - y.p_world).norm(), 0.0, 1e-14);
}

TEST(DoubleIntegrator, EulerStepIsThePapers) {
  const DoubleIntegrator m(PredictionModel::kEuler);
  const DroneState x{Vec3(1, 2, 3), Vec3(0.5, -1, 0)};
  const Vec3 u(1, 1, 1);
  const DroneState y = m.Step(x, u, 0.1);
  EXPECT_TRUE(y.p_world.isApprox(x.p_world + 0.1 * x.v_world));
  EXPECT_TRUE(y.v_world.isApprox(x.v_world + 0.1 * u));
}

TEST(DoubleIntegrator, MinimizingControlIsMinusLambdaVAndRespectsBound) {
  const DoubleIntegrator m(PredictionModel::kEuler);
  const Vec3 lv(0.3, -0.4, 0.0);
  EXPECT_TRUE(m.MinimizingControl({}, 0.1, 1.0, Vec3::Zero(), lv, 1e9).isApprox(-lv));
  const Vec3 c = m.MinimizingControl({}, 0.1, 1.0, Vec3::Zero(), 10 * lv, 2.0);
  EXPECT_NEAR(c.norm(), 2.0, 1e-12);
  EXPECT_TRUE(c.normalized().isApprox(-lv.normalized()));
}

TEST(ClampNorm, AHugeVectorIsClippedToTheBoundNotToZero) {
  // Its squared norm overflows (|u| above ~1.3e154): it was scaled by u_max / inf, to 0.
  const Vec3 u(3e200, -4e200, 0.0);
  const Vec3 c = ClampNorm(u, 5.0);
  EXPECT_NEAR(c.norm(), 5.0, 1e-12);
  EXPECT_NEAR(c.x(), 3.0, 1e-12);
  EXPECT_NEAR(c.y(), -4.0, 1e-12);
  // A non-finite one stays as it is: its plan is refused as not finite.
  const Vec3 inf(std::numeric_limits<double>::infinity(), 0.0, 0.0);
  EXPECT_TRUE(std::isinf(ClampNorm(inf, 5.0).x()));
}

TEST(ClampNorm, InfinityLeavesTheVectorAlone) {
  const Vec3 u(3, 4, 0);
  EXPECT_EQ(ClampNorm(u, std::numeric_limits<double>::infinity()), u);
  EXPECT_NEAR(ClampNorm(u, 1.0).norm(), 1.0, 1e-15);
}

}  // namespace
}  // namespace dronegame
