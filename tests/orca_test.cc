// ORCA (core/planners/orca/) and the social force model: the linear programs' solutions satisfy
// every half-space (and, when none can, minimise the largest violation), and on our plant ORCA
// keeps every pair at least 2 r apart whenever the acceleration bound never clips; both respect
// the ground and the bottleneck's cylinders.
#include <gtest/gtest.h>

#include <random>

#include "../core/planners/orca/orca_lp.h"
#include "../core/planners/orca/orca_planner.h"
#include "../core/planners/social_force/social_force_planner.h"
#include "dronegame/core/simulation.h"

namespace dronegame {
namespace {

using orca::HalfSpace;

double Violation(const std::vector<HalfSpace>& h, const Vec3& v, int from = 0) {
  double worst = -1e300;
  for (std::size_t i = from; i < h.size(); ++i) worst = std::max(worst, (h[i].point - v).dot(h[i].normal));
  return worst;
}

Vec3 RandomUnit(std::mt19937& rng) {
  std::normal_distribution<double> g;
  return Vec3(g(rng), g(rng), g(rng)).normalized();
}

TEST(OrcaLinearProgram, FeasibleSolutionSatisfiesEveryHalfSpaceAndIsOptimal) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 2000; ++trial) {
    // Half-spaces that all contain a known point inside the sphere: feasible.
    const Vec3 inside = 0.5 * Vec3(u(rng), u(rng), u(rng));
    std::vector<HalfSpace> h;
    const int m = 1 + trial % 12;
    for (int i = 0; i < m; ++i) {
      const Vec3 n = RandomUnit(rng);
      h.push_back({inside - std::abs(u(rng)) * 0.3 * n, n});
    }
    const Vec3 preferred = 2.0 * Vec3(u(rng), u(rng), u(rng));
    Vec3 v;
    ASSERT_EQ(orca::Solve(h, 1.5, preferred, false, &v), m) << trial;
    EXPECT_LE(Violation(h, v), 1e-9) << trial;
    EXPECT_LE(v.norm(), 1.5 + 1e-9);
    // No feasible point nearer to the preferred velocity (sampled around the solution).
    for (int s = 0; s < 50; ++s) {
      const Vec3 w = v + 0.05 * Vec3(u(rng), u(rng), u(rng));
      if (w.norm() <= 1.5 && Violation(h, w) <= 0.0) {
        EXPECT_GE((w - preferred).norm(), (v - preferred).norm() - 1e-9) << trial;
      }
    }
  }
}

TEST(OrcaLinearProgram, InfeasibleFallbackKeepsTheHardOnesAndMinimisesTheLargestViolation) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int infeasible = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    std::vector<HalfSpace> h;
    // One hard half-space (the ground: v_z >= -0.2), then soft ones that may conflict.
    h.push_back({Vec3(0, 0, -0.2), Vec3::UnitZ()});
    for (int i = 0; i < 2 + trial % 8; ++i) {
      const Vec3 n = RandomUnit(rng);
      h.push_back({0.8 * n + 0.3 * Vec3(u(rng), u(rng), u(rng)), n});
    }
    const Vec3 v = orca::NewVelocity(h, 1, 1.5, Vec3(1, 0, 0));
    EXPECT_LE(v.norm(), 1.5 + 1e-9);
    EXPECT_LE(Violation(h, v, 0), std::max(0.0, Violation(h, v, 1)) + 1e-9);
    EXPECT_LE((h[0].point - v).dot(h[0].normal), 1e-9) << "the hard one holds, " << trial;
    Vec3 probe;
    if (orca::Solve(h, 1.5, Vec3(1, 0, 0), false, &probe) < static_cast<int>(h.size())) {
      ++infeasible;
      // No velocity within the sphere that keeps the hard one violates the soft ones less.
      const double best = Violation(h, v, 1);
      for (int s = 0; s < 400; ++s) {
        const Vec3 w = 1.5 * Vec3(u(rng), u(rng), u(rng));
        if (w.norm() > 1.5 || (h[0].point - w).dot(h[0].normal) > 0.0) continue;
        EXPECT_GE(Violation(h, w, 1), best - 1e-9) << trial;
      }
    }
  }
  EXPECT_GT(infeasible, 50);  // the fallback was exercised
}

struct Flight {
  std::vector<std::vector<DroneState>> states;
  long clipped = 0;
};
class Trail final : public StepObserver {
 public:
  explicit Trail(Flight* r) : r_(r) {}
  void OnStep(const StepView& v) override {
    r_->states.emplace_back(v.states.begin(), v.states.end());
    r_->clipped += v.solve->clipped_drones;
  }

 private:
  Flight* r_;
};

Flight Fly(const Scenario& sc, const std::string& algorithm, double duration_s, GameParams game = {},
           const CommOptions& comm = {}) {
  SolverOptions solver;
  ControlOptions control;
  control.algorithm = algorithm;
  SimOptions sim;
  sim.duration_s = duration_s;
  RunMetrics m(sc, MetricsOptions{});
  Flight r;
  Trail t(&r);
  RunInProcess(sc, game, solver, control, sim, &m, &t, nullptr, comm);
  return r;
}

double MinPairDistance(const Flight& r) {
  double d = 1e300;
  for (const auto& s : r.states) {
    for (std::size_t i = 0; i < s.size(); ++i) {
      for (std::size_t j = i + 1; j < s.size(); ++j) d = std::min(d, (s[i].p_world - s[j].p_world).norm());
    }
  }
  return d;
}

TEST(Orca, TwoDronesHeadOnStayAtLeastTwoRadiiApart) {
  ScenarioSpec s;
  s.kind = ScenarioKind::kOneOnOne;
  s.drones = 2;
  GameParams g;
  g.v0_mps = 0.5;  // low speed: the plant can follow ORCA's velocities
  g.accel_max_mps2 = 5.0;  // the shipped bound (GameParams{} has none): it must not clip here
  const Scenario sc = MakeScenario(s, g);
  const Flight r = Fly(sc, "orca", 30.0, g);
  EXPECT_EQ(r.clipped, 0);
  EXPECT_GE(MinPairDistance(r), 2 * OrcaOptions{}.radius_m - 1e-6);
  // And they got past each other.
  EXPECT_LT(r.states.back()[0].p_world.x() * r.states.front()[0].p_world.x(), 0.0);
}

TEST(Orca, TwoDronesExactlyHeadOnPassEachOther) {
  // Unperturbed starts: the relative velocity lies on the velocity obstacle's axis, where the
  // cone's side was no direction (both braked along the axis, and met at 0.125 m without
  // passing, 2026-12-17's build). Each now leaves by the side its AxisPerpendicular names.
  ScenarioSpec s;
  s.kind = ScenarioKind::kOneOnOne;
  s.drones = 2;
  s.perturbation_m = 0.0;
  GameParams g;
  g.v0_mps = 0.5;
  g.accel_max_mps2 = 5.0;
  const Flight r = Fly(MakeScenario(s, g), "orca", 30.0, g);
  EXPECT_GE(MinPairDistance(r), 2 * OrcaOptions{}.radius_m - 1e-3);
  EXPECT_LT(r.states.back()[0].p_world.x() * r.states.front()[0].p_world.x(), 0.0) << "they got past each other";
}

TEST(Orca, TwentyDronesHeadOnStayAtLeastTwoRadiiApart) {
  ScenarioSpec s;
  s.kind = ScenarioKind::kHeadOn;
  s.drones = 20;
  s.seed = 3;
  s.min_separation_m = 2 * OrcaOptions{}.radius_m;  // (ScenarioSpec's default is 0)
  GameParams g;
  g.v0_mps = 0.5;
  g.accel_max_mps2 = 50.0;  // the clip never binds: ORCA's guarantee applies
  const Scenario sc = MakeScenario(s, g);
  const Flight r = Fly(sc, "orca", 40.0, g);
  EXPECT_EQ(r.clipped, 0);
  // After the start (drawn at scenario.min_separation_m = 2 r), at every control instant, every
  // pair keeps 2 r, less a thousandth: ORCA's velocity is reached over a control period by the
  // plant, not at once.
  Flight after = r;
  after.states.erase(after.states.begin());
  EXPECT_GE(MinPairDistance(after), 2 * OrcaOptions{}.radius_m - 1e-3);
}

// ReciprocalHalfSpace, one case per branch, worked by hand (RVO2-3D's computeNewVelocity gives
// the same): the point is v + u / 2, u the smallest change of the relative velocity that leaves
// the velocity obstacle.
TEST(OrcaHalfSpace, OverlappingLeavesWithinOneControlPeriod) {
  // 0.1 m apart, combined radius 0.2, at rest: apart by 0.1 m within dt = 0.1 s, half each.
  const HalfSpace h = ReciprocalHalfSpace({0.1, 0, 0}, Vec3::Zero(), Vec3::Zero(), 0.2, 2.0, 0.1);
  EXPECT_NEAR((h.normal - Vec3(-1, 0, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((h.point - Vec3(-0.5, 0, 0)).norm(), 0.0, 1e-12);
}

TEST(OrcaHalfSpace, TruncationSphere) {
  // rel_p (1, 0, 0), tau 1, r 0.5: closing at 0.8 m/s, the sphere of radius 0.5 around (1, 0, 0)
  // is nearest: close at 0.5 m/s at most; the drone at 0.4 m/s takes half of the 0.3.
  const HalfSpace h = ReciprocalHalfSpace({1, 0, 0}, {0.8, 0, 0}, {0.4, 0, 0}, 0.5, 1.0, 0.1);
  EXPECT_NEAR((h.normal - Vec3(-1, 0, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((h.point - Vec3(0.25, 0, 0)).norm(), 0.0, 1e-12);
}

TEST(OrcaHalfSpace, ConeSide) {
  // The cone's half-angle is 30 degrees (r / |rel_p| = 0.5); (2, 0.5, 0) is nearest to its upper
  // side y = tan(30) x, at distance 2 sin 30 - 0.5 cos 30, along the side's outward normal.
  const HalfSpace h = ReciprocalHalfSpace({1, 0, 0}, {2, 0.5, 0}, Vec3::Zero(), 0.5, 1.0, 0.1);
  const Vec3 n(-0.5, std::sqrt(0.75), 0);
  const double gap = 1.0 - 0.5 * std::sqrt(0.75);
  EXPECT_NEAR((h.normal - n).norm(), 0.0, 1e-12);
  EXPECT_NEAR((h.point - 0.5 * gap * n).norm(), 0.0, 1e-12);
}

TEST(OrcaHalfSpace, OnTheConesAxisLeavesThroughASideReciprocally) {
  // Head-on on the axis, closing at 2 m/s: every side is 2 sin 30 = 1 m/s away; the normal is
  // a side's (tilted back 30 degrees against the axis, never towards it), the same with rounding
  // noise off the axis, and the other drone's is the opposite.
  const Vec3 p(1, 0, 0);
  for (const Vec3& noise : {Vec3(0, 0, 0), Vec3(0, 1e-12, 3e-13), Vec3(0, -2e-13, 1e-12)}) {
    const HalfSpace a = ReciprocalHalfSpace(p, Vec3(2, 0, 0) + noise, Vec3::Zero(), 0.5, 1.0, 0.1);
    const HalfSpace b = ReciprocalHalfSpace(-p, Vec3(-2, 0, 0) - noise, Vec3::Zero(), 0.5, 1.0, 0.1);
    EXPECT_NEAR(a.normal.norm(), 1.0, 1e-12);
    EXPECT_NEAR(a.normal.dot(p), -0.5, 1e-9) << noise.transpose();
    EXPECT_NEAR(a.point.norm(), 0.5, 1e-9) << "half of the 1 m/s";
    EXPECT_NEAR((b.normal + a.normal).norm(), 0.0, 1e-9);
    EXPECT_NEAR((b.point + a.point).norm(), 0.0, 1e-9);
  }
  // Vertical axis too (the perpendicular then is not horizontal).
  const HalfSpace up = ReciprocalHalfSpace({0, 0, 1}, {0, 0, 2}, Vec3::Zero(), 0.5, 1.0, 0.1);
  EXPECT_NEAR(up.normal.dot(Vec3::UnitZ()), -0.5, 1e-9);
  EXPECT_TRUE(up.point.allFinite());
}

/// An ORCA planner's setup on the default game among `obstacles`.
PlannerSetup OrcaSetup(const Obstacles& obstacles) {
  ControlOptions control;
  control.algorithm = "orca";
  return MakePlannerSetup(GameParams{}, SolverOptions{}, obstacles, control);
}

/// Its planner begun at rest at p, flying towards +x.
OrcaPlanner AtRest(const PlannerSetup& setup, const Vec3& p) {
  OrcaPlanner planner(setup);
  planner.Begin({p, Vec3::Zero()}, DesiredVelocity::Direction(Vec3::UnitX()));
  return planner;
}

TEST(OrcaPlanner, DeepInsideTheGroundClimbsOutAtBoundedSpeed) {
  // 0.3 m below the ground (0.4 m inside, with the 0.1 m radius): getting out within one
  // control period would take 4 m/s, more than the 1.5 m/s speed sphere holds. Capped, the
  // ground's plane stays satisfiable and is kept, and a neighbour's half-space with it.
  const PlannerSetup setup = OrcaSetup(Obstacles{});  // the ground
  OrcaPlanner planner = AtRest(setup, Vec3(0, 0, -0.3));
  reactive::Neighbour nb;
  nb.id = 1;
  nb.p = Vec3(0.5, 0, -0.3);
  nb.v = Vec3(-1, 0, 0);
  nb.distance = 0.5;
  const Vec3 v = planner.Velocity({nb});
  ASSERT_TRUE(v.allFinite());
  EXPECT_GE(v.z(), 0.9 * setup.orca.max_speed_mps - 1e-9) << v.transpose();
  EXPECT_LE(v.norm(), setup.orca.max_speed_mps + 1e-9);
}

TEST(OrcaPlanner, InsideTheGroundAndACylinderAtOnceClimbsOutOfBoth) {
  // 0.3 m below the ground and 0.3 m inside a cylinder's wall: the exit speeds share the sphere
  // (0.9 max_speed / sqrt 2 each), so both planes are met (each at 0.9 max_speed was not).
  Obstacles obstacles;
  obstacles.cylinders.push_back({0.0, 1.0, 1.0});  // axis at y = 1, radius 1: the wall at y = 0
  const PlannerSetup setup = OrcaSetup(obstacles);
  OrcaPlanner planner = AtRest(setup, Vec3(0, 0.3, -0.3));
  const Vec3 v = planner.Velocity({});
  const double each = 0.9 * setup.orca.max_speed_mps / std::sqrt(2.0);
  EXPECT_GE(v.z(), each - 1e-9) << v.transpose();
  EXPECT_LE(v.y(), -each + 1e-9) << v.transpose() << " (out of the cylinder: towards -y)";
  EXPECT_LE(v.norm(), setup.orca.max_speed_mps + 1e-9);
}

TEST(SocialForcePlanner, ANeighbourBehindPushesNoFasterThanTheSpeedCap) {
  // A drone at 1.2 m/s with a neighbour touching it from behind: the push (A = 25 m/s^2 at
  // contact, weighted 0.5 from behind) held for the period would reach 2.4 m/s; Helbing and Molnar's cap keeps the
  // period's end at max_speed_mps, along the same direction (a probe: 1.46-1.56 m/s seen, and a
  // drone driven 0.7 m under the ground).
  ControlOptions control;
  control.algorithm = "social_force";
  Obstacles none;
  none.ground_plane = false;
  const PlannerSetup setup = MakePlannerSetup(GameParams{}, SolverOptions{}, none, control);
  SocialForcePlanner planner(setup);
  const Vec3 v(1.2, 0, 0);
  planner.Begin({Vec3::Zero(), v}, DesiredVelocity::Direction(Vec3::UnitX()));
  reactive::Neighbour nb;
  nb.id = 1;
  nb.p = Vec3(-2 * setup.social_force.radius_m, 0, 0);
  nb.v = v;
  nb.distance = 2 * setup.social_force.radius_m;
  const double period = setup.period_steps * setup.game.step_s;
  const Vec3 a = planner.Acceleration({nb});
  const Vec3 v_next = v + period * a;
  EXPECT_NEAR(v_next.norm(), setup.social_force.max_speed_mps, 1e-12) << a.transpose();
  EXPECT_NEAR(v_next.normalized().dot(Vec3::UnitX()), 1.0, 1e-12);
  // Below the cap nothing changes: alone, the drive alone (1 - 1.2) / tau.
  const Vec3 alone = planner.Acceleration({});
  EXPECT_NEAR(alone.x(), (1.0 - 1.2) / setup.social_force.relaxation_time_s, 1e-12);
}

TEST(SocialForcePlanner, AStiffRepulsionPushesAwayAtTheSpeedCapNotNaN) {
  // obstacle_range_m 1e-4 and a drone 1 cm inside the ground's clearance: e^100 is finite, but
  // with range_m 1e-9 for a neighbour as close, e^(1e7) overflowed to inf and inf x 0 (the
  // components of n that are 0) made the acceleration NaN: the drone fell back to constant
  // velocity, into the obstacle (a probe: 1.6 m inside a cylinder). Now: away, at the cap.
  ControlOptions control;
  control.algorithm = "social_force";
  control.social_force.obstacle_range_m = 1e-9;
  control.social_force.range_m = 1e-9;
  control.social_force.strength_mps2 = 1e9;
  Obstacles ground;  // the ground plane alone
  const PlannerSetup setup = MakePlannerSetup(GameParams{}, SolverOptions{}, ground, control);
  SocialForcePlanner planner(setup);
  const Vec3 p(0, 0, setup.social_force.radius_m - 0.01);
  planner.Begin({p, Vec3::Zero()}, DesiredVelocity::Direction(Vec3::UnitX()));
  const double period = setup.period_steps * setup.game.step_s;
  Vec3 a = planner.Acceleration({});
  ASSERT_TRUE(a.allFinite()) << a.transpose();
  EXPECT_NEAR((period * a).norm(), setup.social_force.max_speed_mps, 1e-9);
  EXPECT_GT(a.z(), 0.99 * a.norm()) << "up, out of the ground: " << a.transpose();
  // A neighbour 1 cm inside the contact distance, along +y: pushed along -y.
  reactive::Neighbour nb;
  nb.id = 1;
  nb.p = p + Vec3(0, 2 * setup.social_force.radius_m - 0.01, 0);
  nb.v = Vec3::Zero();
  nb.distance = (nb.p - p).norm();
  a = planner.Acceleration({nb});
  ASSERT_TRUE(a.allFinite()) << a.transpose();
  EXPECT_NEAR((period * a).norm(), setup.social_force.max_speed_mps, 1e-9);
  EXPECT_LT(a.y(), 0.0) << a.transpose();
}

TEST(ReactivePlanners, NearestSkipsANeighbourThatIsNotFinite) {
  const std::vector<Vec3> nan_pred = {Vec3(std::nan(""), 0, 0), Vec3(0, 0, 0)};
  const std::vector<Vec3> far = {Vec3(5, 0, 0), Vec3(5, 0, 0)};
  const std::vector<Vec3> near = {Vec3(1, 0, 0), Vec3(1.1, 0, 0)};
  const std::vector<Vec3> bad_v = {Vec3(0.5, 0, 0), Vec3(std::nan(""), 0, 0)};
  const std::vector<OpponentView> o = {{3, &nan_pred}, {4, &far}, {5, &near}, {6, &bad_v}};
  const std::vector<reactive::Neighbour> n = reactive::Nearest(Vec3::Zero(), o, 0.1, 2.0, 10);
  ASSERT_EQ(n.size(), 1u);
  EXPECT_EQ(n[0].id, 5);
  EXPECT_NEAR((n[0].v - Vec3(1, 0, 0)).norm(), 0.0, 1e-12);
}

TEST(ReactivePlanners, AvoidOnlyWhatTheyHearAndUseStaleStatesAsExtrapolated) {
  // A neighbour never heard of is not seen: two silent drones fly through each other's
  // 2 r; heard with a 0.5 s delay, each avoids the other's state as the fault model
  // extrapolates it (the old plan shifted to now), which is less than what it would with fresh
  // states, but still something.
  ScenarioSpec s;
  s.kind = ScenarioKind::kOneOnOne;
  s.drones = 2;
  GameParams g;
  g.v0_mps = 0.5;
  const Scenario sc = MakeScenario(s, g);
  for (const char* algorithm : {"orca", "social_force"}) {
    CommOptions silent;
    silent.silent = {{0, 0.0, 1e9}, {1, 0.0, 1e9}};
    const double fresh = MinPairDistance(Fly(sc, algorithm, 30.0, g));
    const double unheard = MinPairDistance(Fly(sc, algorithm, 30.0, g, silent));
    CommOptions late;
    late.faults.delay_s = 0.5;
    const double stale = MinPairDistance(Fly(sc, algorithm, 30.0, g, late));
    EXPECT_LT(unheard, 0.5 * fresh) << algorithm << ": unheard drones do not avoid each other";
    EXPECT_GT(stale, unheard) << algorithm << ": a late state is still avoided";
    EXPECT_LT(unheard, 2 * OrcaOptions{}.radius_m) << algorithm << ": unheard, they touch";
  }
}

TEST(ReactivePlanners, RespectTheGroundAndTheCylindersOfTheBottleneck) {
  for (const char* algorithm : {"orca", "social_force"}) {
    ScenarioSpec s;
    s.kind = ScenarioKind::kBottleneck;
    s.drones = 40;
    GameParams g;
    g.accel_max_mps2 = 5.0;  // the shipped plant's bound (GameParams{} has none)
    const Scenario sc = MakeScenario(s, g);
    SolverOptions solver;
    ControlOptions control;
    control.algorithm = algorithm;
    SimOptions sim;
    sim.duration_s = 40.0;
    RunMetrics m(sc, MetricsOptions{});
    RunInProcess(sc, g, solver, control, sim, &m, nullptr, nullptr);
    EXPECT_TRUE(m.obstacle_events().empty()) << algorithm << ": " << m.obstacle_events().size();
    EXPECT_GT(m.min_obstacle_distance_m(), 0.0) << algorithm;
    EXPECT_GT(m.crossings().size(), 10u) << algorithm << " gets through";
  }
}

TEST(ReactivePlanners, SameInputsSameTrajectories) {
  ScenarioSpec s;
  s.kind = ScenarioKind::kHeadOn;
  s.drones = 12;
  const Scenario sc = MakeScenario(s, GameParams{});
  for (const char* algorithm : {"orca", "social_force"}) {
    const Flight a = Fly(sc, algorithm, 10.0), b = Fly(sc, algorithm, 10.0);
    ASSERT_EQ(a.states.size(), b.states.size());
    for (std::size_t k = 0; k < a.states.size(); ++k) {
      for (std::size_t i = 0; i < a.states[k].size(); ++i) EXPECT_EQ(a.states[k][i].p_world, b.states[k][i].p_world);
    }
  }
}

}  // namespace
}  // namespace dronegame
