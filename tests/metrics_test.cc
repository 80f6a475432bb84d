#include "dronegame/core/metrics.h"

#include <gtest/gtest.h>

#include <cmath>

namespace dronegame {
namespace {

Scenario TwoDrones() {
  Scenario s;
  s.obstacles.ground_plane = false;
  DroneSetup a;
  a.initial = {Vec3(-1, 0.5, 1), Vec3(1, 0, 0)};
  a.desired = DesiredVelocity::Direction(Vec3(1, 0, 0));
  a.group = 0;
  DroneSetup b;
  b.initial = {Vec3(1, -0.5, 1), Vec3(-1, 0, 0)};
  b.desired = DesiredVelocity::Direction(Vec3(-1, 0, 0));
  b.group = 1;
  s.drones = {a, b};
  return s;
}

TEST(RunMetrics, StraightPassGivesTheClosedFormClosestApproachAndCrossings) {
  // Two drones on parallel lines 1 m apart at 1 m/s towards each other: the closest approach is
  // 1 m at t = 1 s, both cross x = 0 at t = 1 s at speed 1 along their desired direction.
  const Scenario s = TwoDrones();
  RunMetrics m(s);
  const double dt = 0.1;
  for (int k = 0; k <= 20; ++k) {
    const double t = k * dt;
    std::vector<DroneState> x = {{Vec3(-1 + t, 0.5, 1), Vec3(1, 0, 0)},
                                 {Vec3(1 - t, -0.5, 1), Vec3(-1, 0, 0)}};
    m.Observe(t, x);
  }
  EXPECT_NEAR(m.min_distance_m(), 1.0, 1e-12);
  EXPECT_NEAR(m.min_distance_time_s(), 1.0, 1e-12);
  EXPECT_EQ(m.min_distance_pair(), std::make_pair(0, 1));
  EXPECT_NEAR(m.avg_speed_desired_mps(), 1.0, 1e-12);
  ASSERT_EQ(m.crossings().size(), 2u);
  for (const Crossing& c : m.crossings()) {
    EXPECT_NEAR(c.time_s, 1.0, 1e-9);
    EXPECT_NEAR(c.p_world.x(), 0.0, 1e-12);
    EXPECT_NEAR(std::abs(c.p_world.y()), 0.5, 1e-12);
    EXPECT_NEAR(c.speed_desired_mps, 1.0, 1e-12);
  }
  EXPECT_NEAR(m.mean_passage_speed_mps(), 1.0, 1e-12);
}

TEST(RunMetrics, CrossingIsInterpolatedBetweenSamples) {
  Scenario s = TwoDrones();
  s.drones.pop_back();
  RunMetrics m(s);
  m.Observe(0.0, std::vector<DroneState>{{Vec3(-0.25, 0, 1), Vec3(0.5, 0, 0)}});
  m.Observe(1.0, std::vector<DroneState>{{Vec3(0.75, 0, 1), Vec3(1.5, 0, 0)}});
  ASSERT_EQ(m.crossings().size(), 1u);
  EXPECT_NEAR(m.crossings()[0].time_s, 0.25, 1e-12);
  EXPECT_NEAR(m.crossings()[0].speed_desired_mps, 0.75, 1e-12);
}

TEST(RunMetrics, BackwardMotionIsNotAPassage) {
  Scenario s = TwoDrones();
  s.drones.pop_back();
  RunMetrics m(s);
  m.Observe(0.0, std::vector<DroneState>{{Vec3(0.5, 0, 1), Vec3(-1, 0, 0)}});
  m.Observe(1.0, std::vector<DroneState>{{Vec3(-0.5, 0, 1), Vec3(-1, 0, 0)}});
  EXPECT_TRUE(m.crossings().empty());
  EXPECT_NEAR(m.avg_speed_desired_mps(), -1.0, 1e-12);
}

TEST(RunMetrics, SolverCountsSeparateDivergedFromUnconverged) {
  RunMetrics m(TwoDrones());
  SolveSummary ok{Termination::kConverged, 10, 1, 1e-7, 0.02, false, 0};
  SolveSummary slow{Termination::kMaxIterations, 100, 1, 1e-3, 0.02, false, 0};
  SolveSummary bad{Termination::kDiverged, 7, 3, std::numeric_limits<double>::infinity(), 0.005, true, 0};
  m.ObserveSolve(ok);
  m.ObserveSolve(slow);
  m.ObserveSolve(bad);
  EXPECT_EQ(m.unconverged_steps(), 1);
  EXPECT_EQ(m.diverged_steps(), 1);
  EXPECT_DOUBLE_EQ(m.max_residual(), 1e-3);  // finite: diverged solves are counted, not maxed
  EXPECT_NEAR(m.mean_iterations(), 39.0, 1e-12);
}

// Two drones on parallel lines b apart, head-on at 1 m/s each: the distance is
// sqrt((10 - 2t)^2 + b^2), smallest (= b) at t = 5, below s between 5 -+ sqrt(s^2 - b^2) / 2.
TEST(RunMetrics, ClosedFormClosestApproachAndItsLossOfSeparation) {
  const double b = 0.3, s = 0.45;
  Scenario sc;
  sc.obstacles.ground_plane = false;
  for (int k = 0; k < 2; ++k) {
    DroneSetup d;
    d.group = k;
    d.desired = DesiredVelocity::Direction(Vec3(k == 0 ? 1 : -1, 0, 0));
    sc.drones.push_back(d);
  }
  RunMetrics m(sc, s);
  for (int q = 0; q <= 100; ++q) {
    const double t = 0.1 * q;
    const std::vector<DroneState> x = {{Vec3(-5 + t, -b / 2, 1), Vec3(1, 0, 0)},
                                       {Vec3(5 - t, b / 2, 1), Vec3(-1, 0, 0)}};
    m.Observe(t, x);
  }
  EXPECT_NEAR(m.min_distance_m(), b, 1e-12);
  EXPECT_NEAR(m.min_distance_time_s(), 5.0, 1e-9);
  ASSERT_EQ(m.separation_events().size(), 1u);
  const SeparationEvent& e = m.separation_events()[0];
  const double half = std::sqrt(s * s - b * b) / 2;  // 0.1677: between control instants
  EXPECT_EQ(e.drone_a, 0);
  EXPECT_EQ(e.drone_b, 1);
  EXPECT_NEAR(e.start_s, 5.0 - half, 1e-9);
  EXPECT_NEAR(e.end_s, 5.0 + half, 1e-9);
  EXPECT_NEAR(e.min_distance_m, b, 1e-12);
  EXPECT_NEAR(e.min_time_s, 5.0, 1e-9);
  EXPECT_FALSE(e.open);
  // A threshold below the closest approach: no event.
  RunMetrics none(sc, b - 1e-6);
  for (int q = 0; q <= 100; ++q) {
    const double t = 0.1 * q;
    const std::vector<DroneState> x = {{Vec3(-5 + t, -b / 2, 1), Vec3(1, 0, 0)},
                                       {Vec3(5 - t, b / 2, 1), Vec3(-1, 0, 0)}};
    none.Observe(t, x);
  }
  EXPECT_TRUE(none.separation_events().empty());
}

}  // namespace
}  // namespace dronegame
