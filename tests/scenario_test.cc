#include "dronegame/core/scenario.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "dronegame/core/error.h"

namespace dronegame {
namespace {

TEST(Scenario, HeadOnBoxesAsInTheMethod) {
  ScenarioSpec s;
  s.kind = ScenarioKind::kHeadOn;
  s.drones = 100;
  const Scenario sc = MakeScenario(s, GameParams{});
  ASSERT_EQ(sc.drones.size(), 100u);
  int left = 0;
  for (const DroneSetup& d : sc.drones) {
    const Vec3 c = d.group == 0 ? Vec3(-12.5, 0, 1) : Vec3(12.5, 0, 1);
    EXPECT_LE(std::abs(d.initial.p_world.x() - c.x()), 2.5);
    EXPECT_LE(std::abs(d.initial.p_world.y() - c.y()), 1.0);
    EXPECT_LE(std::abs(d.initial.p_world.z() - c.z()), 0.5);
    EXPECT_EQ(d.initial.v_world, Vec3::Zero());
    EXPECT_EQ(d.desired.UnitAt(d.initial.p_world), d.group == 0 ? Vec3(1, 0, 0) : Vec3(-1, 0, 0));
    left += d.group == 0;
  }
  EXPECT_EQ(left, 50);
  EXPECT_TRUE(sc.obstacles.cylinders.empty());
}

TEST(Scenario, CrossingGroupsFlyAtNinetyDegrees) {
  ScenarioSpec s;
  s.kind = ScenarioKind::kCrossing;
  s.drones = 20;
  const Scenario sc = MakeScenario(s, GameParams{});
  for (const DroneSetup& d : sc.drones) {
    if (d.group == 0) {
      EXPECT_EQ(d.desired.direction, Vec3(0, -1, 0));
      EXPECT_EQ(d.plane_axis, 1);
      EXPECT_GT(d.initial.p_world.y(), 9.9);
    } else {
      EXPECT_EQ(d.desired.direction, Vec3(-1, 0, 0));
      EXPECT_EQ(d.plane_axis, 0);
      EXPECT_GT(d.initial.p_world.x(), 9.9);
    }
  }
}

TEST(Scenario, BottleneckLeavesAOneMetrePassage) {
  ScenarioSpec s;
  s.kind = ScenarioKind::kBottleneck;
  s.drones = 10;
  const Scenario sc = MakeScenario(s, GameParams{});
  ASSERT_EQ(sc.obstacles.cylinders.size(), 2u);
  const Cylinder& a = sc.obstacles.cylinders[0];
  const Cylinder& b = sc.obstacles.cylinders[1];
  EXPECT_DOUBLE_EQ(a.radius_m, 2.0);
  EXPECT_DOUBLE_EQ(a.y_m, -2.5);
  EXPECT_DOUBLE_EQ(b.y_m, 2.5);
  EXPECT_DOUBLE_EQ((b.y_m - b.radius_m) - (a.y_m + a.radius_m), 1.0);
}

TEST(Scenario, OneOnOneStartsAtSpeedTowardsTheOthersStart) {
  ScenarioSpec s;
  s.kind = ScenarioKind::kOneOnOne;
  s.drones = 2;
  GameParams g;
  const Scenario sc = MakeScenario(s, g);
  EXPECT_NEAR(sc.drones[0].initial.p_world.x(), -5.0, 0.05);
  EXPECT_NEAR(sc.drones[1].initial.p_world.x(), 5.0, 0.05);
  EXPECT_NEAR(sc.drones[0].initial.v_world.norm(), g.v0_mps, 1e-12);
  EXPECT_GT(sc.drones[0].initial.v_world.x(), 0.9);
  EXPECT_NE(sc.drones[0].initial.p_world.y(), sc.drones[1].initial.p_world.y());  // symmetry broken
}

/// The smallest distance between two starts, every pair tested.
double SmallestGapBruteForce(const Scenario& sc) {
  double best = INFINITY;
  for (std::size_t i = 0; i < sc.drones.size(); ++i)
    for (std::size_t j = i + 1; j < sc.drones.size(); ++j)
      best = std::min(best, (sc.drones[i].initial.p_world - sc.drones[j].initial.p_world).norm());
  return best;
}

TEST(Scenario, MinimumSeparationIsHonoured) {
  ScenarioSpec s;
  s.kind = ScenarioKind::kHeadOn;
  s.drones = 100;
  s.min_separation_m = 0.3;
  EXPECT_GE(SmallestGapBruteForce(MakeScenario(s, GameParams{})), 0.3);
}

// The placement's grid against every pair: boxes crowded enough that most draws are refused
// (a near position the grid missed would be a start closer than min_separation_m), in every
// group scenario, the density kept or not.
TEST(Scenario, TheGridMissesNoNearStartOfACrowdedBox) {
  for (const ScenarioKind kind : {ScenarioKind::kHeadOn, ScenarioKind::kCrossing, ScenarioKind::kBottleneck}) {
    for (const bool keep : {false, true}) {
      ScenarioSpec s;
      s.kind = kind;
      s.drones = 600;
      s.keep_density = keep;
      s.min_separation_m = 0.27;  // (0.3 cannot place 600 head-on drones in 10,000 draws each)
      const Scenario sc = MakeScenario(s, GameParams{});
      ASSERT_EQ(sc.drones.size(), 600u);
      EXPECT_GE(SmallestGapBruteForce(sc), 0.27) << ToString(kind) << (keep ? ", density kept" : "");
    }
  }
}

// A tiny min_separation_m refuses no draw, so it places the drones where 0 does: the grid's cells
// of at least 1 um (1e-300 had put every start into one cell, a quadratic search: `dronegame
// check` of 100,000 drones 4.8 s, 0.33 s since) change no decision. (This checks the decisions,
// not the time, which no unit test here measures.)
TEST(Scenario, ATinyMinimumSeparationPlacesAsZeroDoes) {
  ScenarioSpec s;
  s.kind = ScenarioKind::kHeadOn;
  s.drones = 20000;
  s.min_separation_m = 0.0;
  const Scenario zero = MakeScenario(s, GameParams{});
  s.min_separation_m = 1e-300;
  const Scenario tiny = MakeScenario(s, GameParams{});
  ASSERT_EQ(zero.drones.size(), tiny.drones.size());
  for (std::size_t i = 0; i < zero.drones.size(); ++i)
    ASSERT_EQ(zero.drones[i].initial.p_world, tiny.drones[i].initial.p_world) << "drone " << i;
}

/// MakeScenario(s) refuses s with an InputError whose message holds `want`.
void ExpectRefused(const ScenarioSpec& s, const std::string& want) {
  try {
    MakeScenario(s, GameParams{});
    ADD_FAILURE() << "expected InputError with '" << want << "'";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(want), std::string::npos) << e.what();
  }
}

TEST(Scenario, OverfullBoxIsAClearInputError) {
  ScenarioSpec s;
  s.kind = ScenarioKind::kHeadOn;
  s.drones = 400;
  s.min_separation_m = 1.0;
  ExpectRefused(s, "scenario.min_separation_m");
}

// A start inside a cylinder is refused, as a box reaching into the ground is (it was accepted:
// a radius of 1e6 m had 5 drones start up to 0.35 m inside).
TEST(Scenario, AStartInsideACylinderIsAClearInputError) {
  ScenarioSpec s;
  s.kind = ScenarioKind::kBottleneck;
  s.drones = 20;
  s.cylinder_radius_m = 1e6;
  ExpectRefused(s, "would start inside the cylinder");
  s.cylinder_radius_m = 2.0;  // the shipped bottleneck's
  EXPECT_NO_THROW(MakeScenario(s, GameParams{}));
}

// Crossing boxes 20 m wide or more would meet (the inner faces are 10 m from the planes): the
// two groups started mixed, accepted (a probe, 30 m: 31 drones of both groups where x, y > 10).
TEST(Scenario, CrossingBoxesThatWouldMeetAreAClearInputError) {
  ScenarioSpec s;
  s.kind = ScenarioKind::kCrossing;
  s.drones = 20;
  for (const bool keep : {false, true}) {
    s.keep_density = keep;
    s.box_width_m = 20.0;
    ExpectRefused(s, "the crossing groups' boxes would meet");
    s.box_width_m = 19.0;
    EXPECT_NO_THROW(MakeScenario(s, GameParams{}));
  }
}

TEST(Scenario, SameSeedSameScenarioOtherSeedOther) {
  ScenarioSpec s;
  s.drones = 10;
  const Scenario a = MakeScenario(s, GameParams{});
  const Scenario b = MakeScenario(s, GameParams{});
  s.seed = 2;
  const Scenario c = MakeScenario(s, GameParams{});
  EXPECT_EQ(a.drones[3].initial.p_world, b.drones[3].initial.p_world);
  EXPECT_NE(a.drones[3].initial.p_world, c.drones[3].initial.p_world);
}

// keep_density: the boxes of 1000 drones hold them as sparsely as 5 x 2 x 1 m boxes hold 100, and
// the gap between the groups is kept: head-on, the inner faces stay 10 m from the plane; crossing,
// they move out by the width's growth / 2, so that the boxes' nearest corners stay sqrt 2 x 9 m
// apart (a probe: 9.7 m at 1000 drones, overlapping boxes above ~10,000).
TEST(MakeScenario, KeepDensityGrowsTheBoxesAndKeepsTheGap) {
  for (ScenarioKind kind : {ScenarioKind::kHeadOn, ScenarioKind::kCrossing}) {
    std::array<Vec3, 2> los, his;
    ScenarioSpec s;
    s.kind = kind;
    s.drones = 1000;
    s.keep_density = true;
    const Scenario sc = MakeScenario(s, GameParams{});
    ASSERT_EQ(sc.drones.size(), 1000u);
    for (int group = 0; group < 2; ++group) {
      Vec3 lo = Vec3::Constant(1e9), hi = Vec3::Constant(-1e9);
      for (const DroneSetup& d : sc.drones) {
        if (d.group != group) continue;
        lo = lo.cwiseMin(d.initial.p_world);
        hi = hi.cwiseMax(d.initial.p_world);
      }
      const Vec3 extent = hi - lo;
      const double grow = std::sqrt(10.0);
      const int along = sc.drones[group == 0 ? 0 : 999].plane_axis;
      const int across = 1 - along;
      EXPECT_NEAR(extent[along], 5.0 * grow, 0.2);  // 500 uniform draws fill the box
      EXPECT_NEAR(extent[across], 2.0 * grow, 0.2);
      EXPECT_NEAR(extent.z(), 1.0, 0.05);
      // The face nearest the plane: 10 m from it, crossing 10 m + the width's growth / 2.
      const double face = kind == ScenarioKind::kCrossing ? 10.0 + 0.5 * (2.0 * grow - 2.0) : 10.0;
      EXPECT_NEAR(std::min(std::abs(lo[along]), std::abs(hi[along])), face, 0.1);
      los[group] = lo;
      his[group] = hi;
    }
    if (kind == ScenarioKind::kCrossing) {
      // group 0 above (y > 0) flying -y, group 1 right (x > 0) flying -x: the nearest corners
      const double gap = std::hypot(los[1].x() - his[0].x(), los[0].y() - his[1].y());
      EXPECT_NEAR(gap, std::sqrt(2.0) * 9.0, 0.3);
    }
  }
  // The boxes as built, which summary.json reports (config.yaml holds the keys as given).
  ScenarioSpec big;
  big.drones = 1000;
  big.keep_density = true;
  EXPECT_NEAR(StartBoxSize(big).x(), 5.0 * std::sqrt(10.0), 1e-12);
  EXPECT_NEAR(StartBoxSize(big).y(), 2.0 * std::sqrt(10.0), 1e-12);
  EXPECT_EQ(StartBoxSize(big).z(), 1.0);
  big.keep_density = false;
  EXPECT_EQ(StartBoxSize(big), Vec3(5.0, 2.0, 1.0));
  ScenarioSpec small;
  small.drones = 100;
  small.keep_density = true;
  ScenarioSpec plain;
  plain.drones = 100;
  EXPECT_EQ(MakeScenario(small, GameParams{}).drones[7].initial.p_world,
            MakeScenario(plain, GameParams{}).drones[7].initial.p_world);
}

TEST(Rng, SequenceIsFixedAcrossPlatforms) {
  // mt19937_64's 10000th output is fixed by the C++ standard; our mapping takes its top 53 bits.
  std::mt19937_64 e(5489u);
  e.discard(9999);
  EXPECT_EQ(e(), 9981545732273789042ull);
  Rng r(1);
  const double u = r.Uniform01();
  EXPECT_GE(u, 0.0);
  EXPECT_LT(u, 1.0);
}

}  // namespace
}  // namespace dronegame
