#include "dronegame/core/metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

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

TEST(RunMetrics, NoCrossingMeansNoPassageSpeed) {
  // Stopped before x = 0: nobody crossed, so the mean passage speed is not applicable (NaN: an
  // empty cell, null), not 0 m/s, which would pull a sweep's mean down. So is the mean delay.
  const Scenario s = TwoDrones();
  RunMetrics m(s);
  for (int k = 0; k <= 5; ++k) {
    const double t = k * 0.1;
    const std::vector<DroneState> x = {{Vec3(-1 + t, 0.5, 1), Vec3(1, 0, 0)},
                                       {Vec3(1 - t, -0.5, 1), Vec3(-1, 0, 0)}};
    m.Observe(t, x);
  }
  EXPECT_TRUE(m.crossings().empty());
  EXPECT_TRUE(std::isnan(m.mean_passage_speed_mps()));
  EXPECT_TRUE(std::isnan(m.mean_delay_s()));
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
  EXPECT_EQ(m.fallback_steps(), 1) << "the diverged step fell back";
}

TEST(RunMetrics, MaxResidualIsNullWhenEverySolveDiverged) {
  // (a probe: with every step diverged, summary.json said max_residual 0, a residual no solve had)
  RunMetrics m(TwoDrones());
  EXPECT_TRUE(std::isnan(m.max_residual())) << "no solve yet";
  SolveSummary bad{Termination::kDiverged, 7, 3, std::numeric_limits<double>::infinity(), 0.005, true, 0};
  m.ObserveSolve(bad);
  m.ObserveSolve(bad);
  EXPECT_TRUE(std::isnan(m.max_residual())) << m.max_residual();
  SolveSummary ok{Termination::kConverged, 10, 1, 0.0, 0.02, false, 0};
  m.ObserveSolve(ok);
  EXPECT_EQ(m.max_residual(), 0.0);
}

// Two drones on parallel lines b apart, head-on at 1 m/s each from x = -+5: the distance is
// sqrt((10 - 2t)^2 + b^2), smallest (= b) at t = 5, below s between 5 -+ sqrt(s^2 - b^2) / 2.
Scenario HeadOnPair(double b) {
  Scenario sc;
  sc.obstacles.ground_plane = false;
  for (int k = 0; k < 2; ++k) {
    const double dir = k == 0 ? 1.0 : -1.0;
    DroneSetup d;
    d.group = k;
    d.desired = DesiredVelocity::Direction(Vec3(dir, 0, 0));
    d.initial = {Vec3(-5 * dir, -dir * b / 2, 1), Vec3(dir, 0, 0)};
    sc.drones.push_back(d);
  }
  return sc;
}

std::vector<DroneState> HeadOnPairAt(double t, double b) {
  return {{Vec3(-5 + t, -b / 2, 1), Vec3(1, 0, 0)}, {Vec3(5 - t, b / 2, 1), Vec3(-1, 0, 0)}};
}

TEST(RunMetrics, ClosedFormClosestApproachAndItsLossOfSeparation) {
  const double b = 0.3, s = 0.45;
  const Scenario sc = HeadOnPair(b);
  RunMetrics m(sc, {.separation_m = s});
  for (int q = 0; q <= 100; ++q) m.Observe(0.1 * q, HeadOnPairAt(0.1 * q, b));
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
  RunMetrics none(sc, {.separation_m = b - 1e-6});
  for (int q = 0; q <= 100; ++q) none.Observe(0.1 * q, HeadOnPairAt(0.1 * q, b));
  EXPECT_TRUE(none.separation_events().empty());
}

// Between control instants a drone flies a parabola (the plant holds each grid step's
// acceleration), and the events follow it, not the straight chord between the instants. A
// drone passes a hovering one on y(t) = 0.15 + (t - 0.75)^2 at 2 m/s along x, observed every
// 0.5 s: the chord between the instants 0.5 and 1.0 passes 0.2125 m from it, above a 0.2 m
// threshold (no event, as before this test); the path comes to 0.15 m at t = 0.75, and is
// below 0.2 m for |t - 0.75| < tau with tau^2 = q, q^2 + 4.3 q - 0.0175 = 0.
TEST(SeparationAccumulator, EventsFollowTheParabolaFlownBetweenInstants) {
  auto at = [](double t) {
    const double u = t - 0.75;
    return std::vector<DroneState>{{Vec3(-1.5 + 2.0 * t, 0.15 + u * u, 1.0), Vec3(2.0, 2.0 * u, 0.0)},
                                   {Vec3(0.0, 0.0, 1.0), Vec3::Zero()}};
  };
  const double s = 0.2;
  const std::vector<DroneState> a = at(0.5), b = at(1.0);
  const Vec3 mid = 0.5 * (a[0].p_world + b[0].p_world) - a[1].p_world;
  ASSERT_GT(mid.norm(), s);  // the chord's closest point misses the threshold
  SeparationAccumulator acc(s);
  std::vector<DroneState> prev;
  for (int q = 0; q <= 3; ++q) {
    const std::vector<DroneState> x = at(0.5 * q);
    acc.Observe(0.5 * q, x, q ? &prev : nullptr, 0.5 * (q - 1));
    prev = x;
  }
  ASSERT_EQ(acc.events().size(), 1u);
  const SeparationEvent& e = acc.events()[0];
  const double qq = (-4.3 + std::sqrt(4.3 * 4.3 + 4 * 0.0175)) / 2, tau = std::sqrt(qq);
  EXPECT_NEAR(e.min_distance_m, 0.15, 1e-12);
  EXPECT_NEAR(e.min_time_s, 0.75, 1e-9);
  EXPECT_NEAR(e.start_s, 0.75 - tau, 1e-12);
  EXPECT_NEAR(e.end_s, 0.75 + tau, 1e-12);
  EXPECT_FALSE(e.open);
}

// Two dips below the threshold in one interval (a period of several grid steps, whose path is
// no parabola): the one away from the lowest sample is found too (only the lowest sample's
// neighbourhood was refined, and this pair's loss of separation was missed; a review's case).
// The smallest distance is the curve's, brute-forced on 200,000 points.
TEST(SeparationAccumulator, TheDipAwayFromTheLowestSampleIsFound) {
  const double dt = 0.1, s = 0.2;
  const Vec3 r0(0.102, -0.160, -0.069), dr(-0.448, 1.636, 0.240), w0(8.37, -9.29, -0.33), w1(-10.09, 0.12, -1.50);
  const std::vector<DroneState> a = {{Vec3(0, 0, 1), Vec3::Zero()}, {Vec3(0, 0, 1) + r0, w0}};
  const std::vector<DroneState> b = {{Vec3(0, 0, 1), Vec3::Zero()}, {Vec3(0, 0, 1) + r0 + dr, w1}};
  const Vec3 c1 = dt * w0, c2 = 3.0 * dr - dt * (2.0 * w0 + w1), c3 = dt * (w0 + w1) - 2.0 * dr;
  double brute = 1e9;
  for (int q = 0; q <= 200000; ++q) {
    const double u = q / 200000.0;
    brute = std::min(brute, (r0 + u * (c1 + u * (c2 + u * c3))).norm());
  }
  ASSERT_LT(brute, s);
  ASSERT_GT(r0.norm(), s);
  ASSERT_GT((r0 + dr).norm(), s);
  SeparationAccumulator acc(s);
  acc.Observe(0.0, a, nullptr, 0.0);
  acc.Observe(dt, b, &a, 0.0);
  ASSERT_EQ(acc.events().size(), 1u);
  EXPECT_NEAR(acc.events()[0].min_distance_m, brute, 1e-9);
  EXPECT_FALSE(acc.events()[0].open);
  EXPECT_LT(acc.events()[0].start_s, acc.events()[0].min_time_s);
  EXPECT_LT(acc.events()[0].min_time_s, acc.events()[0].end_s);
}

// A run gone wild (positions 1e200 m apart within a period: an unbounded acceleration): no
// loss of separation is timed from squares that overflow, and no NaN time is recorded.
TEST(RunMetrics, AMotionWhoseSquareOverflowsTimesNoEvent) {
  const double s = 0.45;
  const Scenario sc = HeadOnPair(0.3);
  RunMetrics m(sc, {.separation_m = s});
  m.Observe(0.0, std::vector<DroneState>{{Vec3(0, 0, 1), Vec3::Zero()}, {Vec3(0.1, 0, 1), Vec3::Zero()}});
  m.Observe(0.1, std::vector<DroneState>{{Vec3(-1e200, 0, 1), Vec3::Zero()}, {Vec3(1e200, 0, 1), Vec3::Zero()}});
  for (const SeparationEvent& e : m.separation_events()) {
    EXPECT_TRUE(std::isfinite(e.start_s)) << "start " << e.start_s;
    EXPECT_TRUE(std::isfinite(e.end_s)) << "end " << e.end_s;
  }
}

// The same encounter as a time series: the minimum distance of each instant (timeseries.csv) is
// the closed form at that instant, the event is reported closed at the first instant after it
// ended, and each drone's travel time to x = 0 is its free-flight time (no delay).
TEST(RunMetrics, ClosedFormDistanceSeriesEventClosureAndDelay) {
  const double b = 0.3, s = 0.45;
  const Scenario sc = HeadOnPair(b);
  RunMetrics m(sc, {.separation_m = s, .v0_mps = 1.0});
  int closed_at = -1;
  for (int q = 0; q <= 100; ++q) {
    const double t = 0.1 * q;
    m.Observe(t, HeadOnPairAt(t, b));
    const double expected = std::sqrt((10 - 2 * t) * (10 - 2 * t) + b * b);
    EXPECT_NEAR(m.instant().min_distance_m, expected, 1e-9) << "t = " << t;
    EXPECT_NEAR(m.instant().min_distance_between_groups_m, expected, 1e-9);
    EXPECT_TRUE(std::isnan(m.instant().min_obstacle_distance_m));  // no obstacles
    EXPECT_NEAR(m.instant().mean_speed_mps, 1.0, 1e-12);
    if (!m.new_closed_events().empty()) {
      EXPECT_EQ(closed_at, -1);
      closed_at = q;
    }
  }
  EXPECT_EQ(closed_at, 52);  // the event ends at 5.168 s, between the instants 5.1 and 5.2
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(m.drones()[i].free_flight_time_s, 5.0, 1e-12);
    EXPECT_NEAR(m.travel_time_s(i), 5.0, 1e-9);
    EXPECT_NEAR(m.delay_s(i), 0.0, 1e-9);
    EXPECT_NEAR(m.drones()[i].path_length_m, 10.0, 1e-9);
    EXPECT_NEAR(m.drones()[i].min_distance_m, b, 1e-12);
  }
  EXPECT_NEAR(m.mean_delay_s(), 0.0, 1e-9);
}

/// One cylinder (and the ground or not), a drone for each desired direction given.
Scenario CylinderScenario(bool ground, Cylinder c, std::vector<Vec3> directions) {
  Scenario sc;
  sc.obstacles.ground_plane = ground;
  sc.obstacles.cylinders.push_back(c);
  for (const Vec3& u : directions) {
    DroneSetup d;
    d.desired = DesiredVelocity::Direction(u);
    sc.drones.push_back(d);
  }
  return sc;
}

TEST(RunMetrics, ObstacleDistanceSeriesIsTheSignedDistanceOfTheClosestDrone) {
  const Scenario sc = CylinderScenario(false, {3.0, 0.0, 1.0}, {Vec3(1, 0, 0)});
  RunMetrics m(sc);
  for (int q = 0; q <= 10; ++q) {
    const double t = 0.1 * q;
    m.Observe(t, std::vector<DroneState>{{Vec3(t, 0, 1), Vec3(1, 0, 0)}});
    EXPECT_NEAR(m.instant().min_obstacle_distance_m, 2.0 - t, 1e-12);  // surface at x = 2
  }
  EXPECT_NEAR(m.min_obstacle_distance_m(), 1.0, 1e-12);
  EXPECT_NEAR(m.drones()[0].min_obstacle_distance_m, 1.0, 1e-12);
}

// A drone along y = 0.5 at 1 m/s through a cylinder of radius 1 at the origin: the signed distance
// sqrt(x^2 + 0.25) - 1 is negative for |x| < sqrt(0.75), x = -3 + t, deepest (-0.5) at t = 3.
// The ground, 1 m below, is one event with clearance 1.5 m (the whole run), none with 0.
TEST(RunMetrics, ObstacleEventsOfAPenetrationAndOfTheClearance) {
  const Scenario sc = CylinderScenario(true, {0.0, 0.0, 1.0}, {Vec3(1, 0, 0)});
  RunMetrics inside(sc), clearance(sc, {.obstacle_clearance_m = 1.5});
  int closed_at = -1;
  for (int q = 0; q <= 60; ++q) {
    const double t = 0.1 * q;
    const std::vector<DroneState> x = {{Vec3(-3 + t, 0.5, 1), Vec3(1, 0, 0)}};
    inside.Observe(t, x);
    clearance.Observe(t, x);
    if (!inside.new_closed_obstacle_events().empty()) closed_at = q;
  }
  ASSERT_EQ(inside.obstacle_events().size(), 1u);
  const ObstacleEvent& e = inside.obstacle_events()[0];
  const double half = std::sqrt(0.75);
  EXPECT_EQ(sc.obstacles.Name(e.obstacle), "cylinder 0");
  EXPECT_NEAR(e.start_s, 3.0 - half, 1e-9);  // on the path (it was linear between instants, 2e-3 off)
  EXPECT_NEAR(e.end_s, 3.0 + half, 1e-9);
  EXPECT_NEAR(e.min_distance_m, -0.5, 1e-12);
  EXPECT_NEAR(e.min_time_s, 3.0, 1e-9);
  EXPECT_FALSE(e.open);
  EXPECT_EQ(closed_at, 39);  // out again at 3.866 s, seen at the instant 3.9 s
  // Clearance 1.5: the ground (1 m away all along) is one open event from t = 0; the cylinder one
  // longer event (|x| < sqrt(2.5^2 - 0.25)).
  ASSERT_EQ(clearance.obstacle_events().size(), 2u);
  const ObstacleEvent& g = clearance.obstacle_events()[0];
  EXPECT_EQ(sc.obstacles.Name(g.obstacle), "ground");
  EXPECT_DOUBLE_EQ(g.start_s, 0.0);
  EXPECT_TRUE(g.open);
  EXPECT_NEAR(g.min_distance_m, 1.0, 1e-12);
  const ObstacleEvent& c = clearance.obstacle_events()[1];
  EXPECT_NEAR(c.start_s, 3.0 - std::sqrt(6.0), 1e-9);
  EXPECT_NEAR(c.end_s, 3.0 + std::sqrt(6.0), 1e-9);
}

// A dip into the ground between two instants, out at both: z = 0.012 m at t = 0 with vz = -0.6
// m/s and the plant's 10 m/s^2 held over the period, z(t) = 0.012 - 0.6 t + 5 t^2: 2 mm up at
// 0.1 s, 6 mm deep at t = 0.06 s (between two of the path's samples, found by its slope), below 0
// for t in (0.06 -+ sqrt(0.0012)): one event, seen (the instants alone had none). A cylinder is
// grazed the same way (its signed distance 4 - y along x = 0).
TEST(RunMetrics, ObstacleEventsOnThePathBetweenInstants) {
  const Scenario sc = CylinderScenario(true, {0.0, 5.0, 1.0}, {Vec3(1, 0, 0), Vec3(0, 1, 0)});
  RunMetrics m(sc);
  m.Observe(0.0, std::vector<DroneState>{{Vec3(0, 0, 0.012), Vec3(1, 0, -0.6)}, {Vec3(0, 3.988, 1), Vec3(0, 0.6, 0)}});
  m.Observe(0.1, std::vector<DroneState>{{Vec3(0.1, 0, 0.002), Vec3(1, 0, 0.4)}, {Vec3(0, 3.998, 1), Vec3(0, -0.4, 0)}});
  EXPECT_GT(m.min_obstacle_distance_m(), 0.0);  // (the instants' figure: out at both)
  ASSERT_EQ(m.obstacle_events().size(), 2u);
  const double half = std::sqrt(0.0012);
  for (const ObstacleEvent& e : m.obstacle_events()) {
    EXPECT_EQ(sc.obstacles.Name(e.obstacle), e.drone == 0 ? "ground" : "cylinder 0");
    EXPECT_NEAR(e.min_distance_m, -0.006, 1e-12);
    EXPECT_NEAR(e.min_time_s, 0.06, 1e-9);
    EXPECT_NEAR(e.start_s, 0.06 - half, 1e-9);
    EXPECT_NEAR(e.end_s, 0.06 + half, 1e-9);
    EXPECT_FALSE(e.open);
  }
}

// A platoon at spacing 0.5 m and 1 m/s through the 2 m region: density 2 /m, flow 2 /s,
// space-mean speed 1 m/s, 2 crossings per second (Edie's definitions, a steady stream).
TEST(RunMetrics, EdieFlowWindowsOfASteadyPlatoon) {
  Scenario sc;
  sc.obstacles.ground_plane = false;
  const int n = 60;
  const double spacing = 0.5, v = 1.0;
  for (int i = 0; i < n; ++i) {
    DroneSetup d;
    d.desired = DesiredVelocity::Direction(Vec3(1, 0, 0));
    d.initial = {Vec3(-2.05 - spacing * i, 0, 1), Vec3(v, 0, 0)};
    sc.drones.push_back(d);
  }
  DroneSetup other;  // a second group far away: its windows are empty
  other.group = 1;
  other.desired = DesiredVelocity::Direction(Vec3(-1, 0, 0));
  other.initial = {Vec3(100, 50, 1), Vec3(0, 0, 0)};
  sc.drones.push_back(other);
  RunMetrics m(sc, {.flow_window_s = 5.0, .flow_region_m = 2.0});
  const double dt = 0.1;
  std::vector<DroneState> x(n + 1);
  for (int q = 0; q <= 270; ++q) {  // 27 s: the end falls inside the sixth window
    const double t = q * dt;
    for (int i = 0; i < n; ++i) x[i] = {sc.drones[i].initial.p_world + Vec3(v * t, 0, 0), Vec3(v, 0, 0)};
    x[n] = {other.initial.p_world, Vec3::Zero()};
    m.Observe(t, x);
  }
  ASSERT_EQ(m.flow_windows().size(), 10u);  // 5 windows x 2 groups
  // The platoon fills the region from t = 1.05 s to 32 s: windows 2..5 ([5, 25) s) are steady.
  for (const FlowWindow& w : m.flow_windows()) {
    if (w.group == 1) {
      EXPECT_EQ(w.time_in_region_s, 0.0);
      EXPECT_TRUE(std::isnan(w.space_mean_speed_mps()));
      continue;
    }
    if (w.start_s < 5.0) continue;
    EXPECT_NEAR(w.density_per_m(), 1.0 / spacing, 0.02) << w.start_s;
    EXPECT_NEAR(w.flow_per_s(), v / spacing, 0.02) << w.start_s;
    EXPECT_NEAR(w.space_mean_speed_mps(), v, 1e-12);
    EXPECT_NEAR(w.throughput_per_s(), v / spacing, 1e-12);
  }
  const std::vector<FlowWindow> open = m.open_flow_windows();
  ASSERT_EQ(open.size(), 2u);
  EXPECT_TRUE(open[0].partial);
  EXPECT_DOUBLE_EQ(open[0].start_s, 25.0);
  EXPECT_NEAR(open[0].end_s, 27.0, 1e-9);
  const std::vector<double> q = m.throughput_per_group();
  EXPECT_NEAR(q[0], v / spacing, 1e-9);
  EXPECT_TRUE(std::isnan(q[1]));
}

// The same platoon over three 2 m cells from x = -3 to 3: every cell sees the steady stream; only
// the middle one (holding the plane) counts crossings.
TEST(RunMetrics, FlowCellsAlongTheDirectionOfTravel) {
  Scenario sc;
  sc.obstacles.ground_plane = false;
  for (int i = 0; i < 60; ++i) {
    DroneSetup d;
    d.desired = DesiredVelocity::Direction(Vec3(1, 0, 0));
    d.initial = {Vec3(-2.05 - 0.5 * i, 0, 1), Vec3(1, 0, 0)};
    sc.drones.push_back(d);
  }
  RunMetrics m(sc, {.flow_window_s = 5.0, .flow_region_m = 2.0, .flow_cells = 3});
  std::vector<DroneState> x(60);
  for (int q = 0; q <= 250; ++q) {
    const double t = 0.1 * q;
    for (int i = 0; i < 60; ++i) x[i] = {sc.drones[i].initial.p_world + Vec3(t, 0, 0), Vec3(1, 0, 0)};
    m.Observe(t, x);
  }
  ASSERT_EQ(m.flow_windows().size(), 15u);  // 5 windows x 1 group x 3 cells
  for (const FlowWindow& w : m.flow_windows()) {
    EXPECT_DOUBLE_EQ(w.cell_start_m, -3.0 + 2.0 * w.cell);
    EXPECT_EQ(w.crossings >= 0, w.cell == 1);
    if (w.start_s < 5.0) continue;
    EXPECT_NEAR(w.density_per_m(), 2.0, 0.02) << w.cell << " " << w.start_s;
    EXPECT_NEAR(w.flow_per_s(), 2.0, 0.02);
    if (w.cell == 1) {
      EXPECT_NEAR(w.throughput_per_s(), 2.0, 1e-12);
    } else {
      EXPECT_TRUE(std::isnan(w.throughput_per_s()));
    }
  }
}

// A drone that leaves the region at an instant on a window's boundary leaves nothing in the next
// window: instants are step x period (150 x 0.1 is 15.000000000000002, 171 x 0.1 is
// 17.1 where 57 x 0.3 is 17.099999999999998), and the boundary's rounding put 2e-15 s of the
// state before it into the next window, an empty one then read as occupied (density 5.9e-15).
TEST(RunMetrics, AnEmptyWindowAfterABoundaryInstantHoldsNothing) {
  for (const auto& [window_s, leave_q] : {std::pair{5.0, 150}, std::pair{0.3, 171}, std::pair{0.7, 7 * 23}}) {
    Scenario sc;
    sc.obstacles.ground_plane = false;
    DroneSetup d;
    d.desired = DesiredVelocity::Direction(Vec3(1, 0, 0));
    d.initial = {Vec3(0.5, 0, 1), Vec3::Zero()};
    sc.drones.push_back(d);
    RunMetrics m(sc, {.flow_window_s = window_s, .flow_region_m = 2.0});
    std::vector<DroneState> x(1);
    for (int q = 0; q <= leave_q + 20; ++q) {
      x[0] = {q < leave_q ? d.initial.p_world : Vec3(50, 0, 1), Vec3::Zero()};
      m.Observe(q * 0.1, x);
    }
    double total = 0.0;
    for (const FlowWindow& f : m.flow_windows()) {
      total += f.time_in_region_s;
      if (f.start_s >= leave_q * 0.1 - 1e-9) {
        EXPECT_EQ(f.time_in_region_s, 0.0) << window_s << " " << f.start_s;
      }
    }
    EXPECT_NEAR(total, leave_q * 0.1, 1e-9) << window_s;
  }
}

TEST(LaneIndex, LanesOneMixedBelowZeroSingleLabelUndefined) {
  std::vector<Vec2> points;
  std::vector<int> lanes, alternating;
  for (int i = 0; i < 10; ++i) {
    points.emplace_back(0.1 * i + (i < 5 ? 0.0 : 1.0), 0.0);  // two bands 1 m apart
    lanes.push_back(i < 5 ? 0 : 1);
  }
  // Bands: all 10 nearest neighbours share the label (f = 1) -> 1.
  EXPECT_NEAR(LaneIndex(points, lanes), 1.0, 1e-12);
  for (int i = 0; i < 10; ++i) {
    points[i] = Vec2(0.1 * i + 0.001 * i * i, 0.0);  // no ties: the left neighbour is nearer
    alternating.push_back(i % 2);                     // every neighbour of the other group
  }
  // Alternating: f = 0, f0 = 2 * 5 * 4 / (10 * 9) = 4/9 -> (0 - 4/9) / (5/9) = -0.8.
  EXPECT_NEAR(LaneIndex(points, alternating), -0.8, 1e-12);
  EXPECT_TRUE(std::isnan(LaneIndex(points, std::vector<int>(10, 0))));
}

TEST(RunMetrics, LaneIndexAtTheCrossingsOfTwoBands) {
  // Group 0 crosses x = 0 at y < 0, group 1 at y > 0: perfect lanes at the crossings.
  Scenario sc;
  sc.obstacles.ground_plane = false;
  for (int i = 0; i < 8; ++i) {
    DroneSetup d;
    d.group = i % 2;
    const double dir = d.group == 0 ? 1.0 : -1.0;
    d.desired = DesiredVelocity::Direction(Vec3(dir, 0, 0));
    d.initial = {Vec3(-dir * (1.0 + 0.1 * i), (d.group == 0 ? -1.0 : 1.0) * (0.2 + 0.1 * i), 1),
                 Vec3(dir, 0, 0)};
    sc.drones.push_back(d);
  }
  RunMetrics m(sc, {.lane_window_s = 100.0});      // every crossing so far
  RunMetrics recent(sc, {.lane_window_s = 0.25});  // only the last 0.25 s of crossings
  std::vector<DroneState> x(8);
  for (int q = 0; q <= 40; ++q) {
    const double t = 0.1 * q;
    for (int i = 0; i < 8; ++i) {
      const Vec3 v = sc.drones[i].initial.v_world;
      x[i] = {sc.drones[i].initial.p_world + v * t, v};
    }
    m.Observe(t, x);
    recent.Observe(t, x);
    // Drone i crosses at t = 1 + 0.1 i: the crossings so far, and those of the window.
    int so_far = 0, in_window = 0;
    for (int i = 0; i < 8; ++i) {
      const double tc = 1.0 + 0.1 * i;
      so_far += tc <= t + 1e-9;
      in_window += tc <= t + 1e-9 && tc > t - 0.25 + 1e-9;
    }
    EXPECT_EQ(m.instant().lane_crossings, so_far) << t;
    EXPECT_EQ(recent.instant().lane_crossings, in_window) << t;
    // Both groups present: the groups' y bands do not interleave, every nearest neighbour in the
    // plane is of the own group.
    if (so_far >= 4) {
      EXPECT_NEAR(m.instant().lane_index, 1.0, 1e-12) << t;
    }
  }
  ASSERT_EQ(m.crossings().size(), 8u);
  EXPECT_NEAR(m.lane_index_at_crossings(), 1.0, 1e-12);
}

// The separation events' pairs by a grid (NearPairs): every pair that the per-pair test would
// look at further is in it, in the all-pairs order, each once; drones that move far (a large
// cell) and clusters of coincident drones included. Where the grid cannot hold the positions
// (not finite, far out) it says so, and the caller tests every pair.
TEST(NearPairs, HoldsEveryPairThatCanComeWithinReachInAllPairsOrder) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> pos(-6.0, 6.0), unit(-1.0, 1.0);
  std::vector<std::pair<long long, int>> cells;
  std::vector<std::pair<int, int>> pairs;
  int cases_with_pairs = 0;
  for (int c = 0; c < 60; ++c) {
    const int n = 50 + c * 5;
    const double reach = 0.05 + 0.02 * c, step = c % 3 == 0 ? 2.0 : 0.2;
    std::vector<DroneState> prev(n), now(n);
    for (int i = 0; i < n; ++i) {
      prev[i].p_world = Vec3(pos(rng), pos(rng), 0.2 * pos(rng));
      if (c % 5 == 0 && i % 7 == 0) prev[i].p_world = Vec3(1.0, 1.0, 0.0);  // coincident drones
      now[i].p_world = prev[i].p_world + step * Vec3(unit(rng), unit(rng), unit(rng));
      if (c % 2 == 1) {  // velocities that bend the paths away from the chords
        prev[i].v_world = 3.0 * step * Vec3(unit(rng), unit(rng), unit(rng));
        now[i].v_world = 3.0 * step * Vec3(unit(rng), unit(rng), unit(rng));
      }
    }
    if (c == 7) now[3].p_world.x() += 40.0;  // one drone that moves far: a large cell
    const double dt = 0.1 * (1 + c % 4);
    const bool used = NearPairs(now, prev, dt, reach, &cells, &pairs);
    // Long moves or a wide reach make large cells: the grid may give up there (more than 64
    // pairs a drone).
    if (!used) {
      EXPECT_TRUE(pairs.empty());
      continue;
    }
    std::set<std::pair<int, int>> got(pairs.begin(), pairs.end());
    EXPECT_EQ(got.size(), pairs.size()) << "a pair twice";
    EXPECT_TRUE(std::is_sorted(pairs.begin(), pairs.end()));
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j) {
        const Vec3 r0 = prev[j].p_world - prev[i].p_world;
        const Vec3 dr = (now[j].p_world - now[i].p_world) - r0;
        const Vec3 w0 = prev[j].v_world - prev[i].v_world, w1 = now[j].v_world - now[i].v_world;
        if (r0.norm() - HermiteReach(dr, w0, w1, dt) >= reach) continue;  // the accumulator's first test
        EXPECT_TRUE(got.count({i, j})) << "case " << c << " misses " << i << "-" << j;
      }
    }
    for (const auto& [i, j] : pairs) ASSERT_LT(i, j);
    cases_with_pairs += pairs.empty() ? 0 : 1;
    // Far fewer pairs than all of them where the moves are short.
    if (c % 3 != 0 && c != 7 && n >= 200) {
      EXPECT_LT(pairs.size(), static_cast<std::size_t>(n) * (n - 1) / 2 / 4);
    }
  }
  EXPECT_GT(cases_with_pairs, 35);  // most cases use the grid

  std::vector<DroneState> prev(3), now(3);
  for (int i = 0; i < 3; ++i) prev[i].p_world = now[i].p_world = Vec3(i, 0.0, 0.0);
  now[1].p_world.y() = std::nan("");
  EXPECT_FALSE(NearPairs(now, prev, 0.1, 0.5, &cells, &pairs));
  now[1].p_world.y() = 0.0;
  prev[2].p_world.x() = now[2].p_world.x() = 1e9;  // beyond the grid's index range
  EXPECT_FALSE(NearPairs(now, prev, 0.1, 0.5, &cells, &pairs));
  prev[2].p_world.x() = now[2].p_world.x() = 6e5;  // 6e5 cells of about 1 m: still beyond it
  EXPECT_FALSE(NearPairs(now, prev, 0.1, 1.0, &cells, &pairs));

  // Near the edges of the index range on both sides (cells of about 1 m, 2^19 = 524288 cells):
  // two clusters far apart whose keys must not meet, each with its own pairs.
  std::vector<DroneState> edge(8);
  for (int i = 0; i < 8; ++i) {
    const double x = (i < 4 ? 524280.0 : -524280.0) + 0.3 * (i % 4);
    edge[i].p_world = Vec3(x, -524280.0 + 0.2 * (i % 2), 524280.0);
  }
  ASSERT_TRUE(NearPairs(edge, edge, 0.1, 1.0, &cells, &pairs));
  const std::vector<std::pair<int, int>> want = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3},
                                                 {4, 5}, {4, 6}, {4, 7}, {5, 6}, {5, 7}, {6, 7}};
  EXPECT_EQ(pairs, want);

  // A drone that moves far makes the cells hold everyone: more than 64 pairs a drone, so the
  // caller tests every pair instead.
  std::vector<DroneState> crowd_prev(300), crowd_now(300);
  for (int i = 0; i < 300; ++i) crowd_prev[i].p_world = crowd_now[i].p_world = Vec3(0.1 * i, 0.0, 0.0);
  crowd_now[5].p_world.x() += 100.0;
  EXPECT_FALSE(NearPairs(crowd_now, crowd_prev, 0.1, 0.2, &cells, &pairs));
  EXPECT_TRUE(pairs.empty());
}

// The events are the same from the grid's pairs and from every pair: the same swarm with one more
// drone far out (so that the grid cannot be used; it comes last, so the others' pairs keep their
// numbers and order) gives the same events, one after the other.
TEST(SeparationAccumulator, GridEventsAreTheAllPairsEvents) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> pos(-3.0, 3.0), step(-0.15, 0.15);
  const int n = 150;
  std::vector<DroneState> states(n);
  for (DroneState& x : states) x.p_world = Vec3(pos(rng), pos(rng), 0.3 * pos(rng));
  SeparationAccumulator grid(0.4), every(0.4);
  std::vector<DroneState> prev, with_far, prev_with_far;
  std::vector<std::pair<long long, int>> cells;
  std::vector<std::pair<int, int>> pairs;
  for (int s = 0; s <= 40; ++s) {
    if (s > 0) {
      for (DroneState& x : states) x.p_world += Vec3(step(rng), step(rng), step(rng));
      ASSERT_TRUE(NearPairs(states, prev, 0.1, 0.4, &cells, &pairs)) << "instant " << s;
    }
    with_far = states;
    with_far.push_back(DroneState{});
    with_far.back().p_world = Vec3(1e9, 0.0, 0.0);
    const double t = 0.1 * s;
    grid.Observe(t, states, s ? &prev : nullptr, t - 0.1);
    every.Observe(t, with_far, s ? &prev_with_far : nullptr, t - 0.1);
    prev = states;
    prev_with_far = with_far;
  }
  ASSERT_EQ(grid.events().size(), every.events().size());
  EXPECT_GT(grid.events().size(), 30u);
  for (std::size_t e = 0; e < grid.events().size(); ++e) {
    const SeparationEvent &a = grid.events()[e], &b = every.events()[e];
    EXPECT_EQ(a.drone_a, b.drone_a) << e;
    EXPECT_EQ(a.drone_b, b.drone_b) << e;
    EXPECT_EQ(a.start_s, b.start_s) << e;
    EXPECT_EQ(a.end_s, b.end_s) << e;
    EXPECT_EQ(a.min_distance_m, b.min_distance_m) << e;
    EXPECT_EQ(a.min_time_s, b.min_time_s) << e;
    EXPECT_EQ(a.open, b.open) << e;
  }
}

}  // namespace
}  // namespace dronegame
