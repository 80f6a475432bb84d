// The communication fault model on its own (no DDS, no solver): every decision is a seeded
// function of (seed, sender, receiver, step), and the statistics follow the configured model.
#include "dronegame/core/comm.h"

#include <gtest/gtest.h>

#include <cmath>

namespace dronegame {
namespace {

/// n drones on a line, 1 m apart, at rest, in two groups (first half group 0).
Scenario Line(int n) {
  Scenario sc;
  for (int i = 0; i < n; ++i) {
    DroneSetup d;
    d.initial.p_world = Vec3(i, 0, 1);
    d.initial.v_world = Vec3(0.5, 0, 0);
    d.group = i < n / 2 ? 0 : 1;
    sc.drones.push_back(d);
  }
  sc.seed = 7;
  return sc;
}

struct Network {
  GameParams game;
  Scenario sc;
  CommMedium medium;
  std::vector<DroneState> states;
  std::vector<std::vector<Vec3>> plans;
  Network(const CommOptions& o, int n, std::uint64_t seed = 7, double period_s = 0.1)
      : sc(Line(n)), medium(o, seed, sc, game, period_s) {
    for (const DroneSetup& d : sc.drones) states.push_back(d.initial);
    plans.resize(n);
  }
  /// One step: plan of drone j at step s is a straight line at its velocity, tagged by s in z.
  /// `lost_during`: the drones alive at the step's start that commit no plan at its end.
  const LinkViews& Step(int s, const std::vector<bool>& dead, const std::vector<bool>& lost_during = {}) {
    const LinkViews& v = medium.BeginStep(s, states, dead);
    std::vector<const std::vector<Vec3>*> ptr(states.size());
    for (std::size_t j = 0; j < states.size(); ++j) {
      plans[j].resize(game.steps() + 1);
      for (int k = 0; k <= game.steps(); ++k) {
        plans[j][k] = states[j].p_world + states[j].v_world * (k * game.step_s) + Vec3(0, 0, s);
      }
      ptr[j] = dead[j] || (j < lost_during.size() && lost_during[j]) ? nullptr : &plans[j];
    }
    medium.EndStep(s, ptr);
    return v;
  }
};

/// `o` with the links of group 1 losing `loss` (everything else as `o` says).
CommOptions WithBadGroupOne(CommOptions o, double loss) {
  LinkOverride bad;
  bad.group = 1;
  bad.faults = o.faults;
  bad.faults.loss = loss;
  o.overrides.push_back(bad);
  return o;
}

TEST(Comm, NoFaultsIsInactiveAndAnyFaultActivates) {
  CommOptions o;
  EXPECT_FALSE(o.Active());
  o.faults.range_m = 1e9;
  EXPECT_TRUE(o.Active());
  CommOptions p;
  p.silent.push_back({0, 1.0, 2.0});
  EXPECT_TRUE(p.Active());
}

TEST(Comm, SameSeedSameDecisionsOtherSeedOthers) {
  CommOptions o;
  o.faults.loss = 0.3;
  auto pattern = [&](std::uint64_t seed) {
    Network r(o, 6, seed);
    std::vector<bool> dead(6, false);
    std::string bits;
    for (int s = 0; s < 30; ++s) {
      for (const auto& list : r.Step(s, dead)) {
        for (const LinkView& v : list) bits += v.live ? '1' : '0';
        bits += '|';
      }
    }
    return bits;
  };
  EXPECT_EQ(pattern(7), pattern(7));
  EXPECT_NE(pattern(7), pattern(8));
}

TEST(Comm, IndependentLossDropsItsShare) {
  CommOptions o;
  o.faults.loss = 0.2;
  Network r(o, 20, 3);
  std::vector<bool> dead(20, false);
  for (int s = 0; s < 200; ++s) r.Step(s, dead);
  const CommStats& st = r.medium.stats();
  EXPECT_EQ(st.sent, 20LL * 19 * 200);
  EXPECT_EQ(st.sent, st.delivered + st.dropped);
  EXPECT_NEAR(st.dropped_share(), 0.2, 0.01);  // 76000 draws: std 0.0015
  // A dropped link falls back on the message of the step before, one period old.
  EXPECT_GT(st.uses_shifted, 0);
  EXPECT_NEAR(st.mean_prediction_age_s(true), 0.1 * 0.2 / 0.8, 0.01);  // geometric ages
}

TEST(Comm, GilbertElliottBurstsHaveTheirSteadyStateLossAndLength) {
  CommOptions o;
  o.faults.burst_enter = 0.05;
  o.faults.burst_leave = 0.25;
  o.faults.burst_loss = 1.0;
  Network r(o, 10, 5);
  std::vector<bool> dead(10, false);
  std::vector<std::vector<int>> lost(90);
  for (int s = 0; s < 2000; ++s) {
    const LinkViews& v = r.Step(s, dead);
    int q = 0;
    for (int i = 0; i < 10; ++i) {
      for (int j = 0; j < 10; ++j) {
        if (i == j) continue;
        bool live = false;
        for (const LinkView& lv : v[i]) live = live || (lv.id == j && lv.live);
        lost[q++].push_back(live ? 0 : 1);
      }
    }
  }
  // Steady state P(bad) = enter / (enter + leave) = 1/6; bursts last 1/leave = 4 messages.
  EXPECT_NEAR(r.medium.stats().dropped_share(), 1.0 / 6.0, 0.02);
  long long bursts = 0, in_bursts = 0;
  for (const auto& l : lost) {
    for (std::size_t s = 0; s < l.size(); ++s) {
      if (l[s] && (s == 0 || !l[s - 1])) ++bursts;
      in_bursts += l[s];
    }
  }
  EXPECT_NEAR(static_cast<double>(in_bursts) / static_cast<double>(bursts), 4.0, 0.4);
}

TEST(Comm, DelayedMessagesArriveLateAndAreUsedShifted) {
  CommOptions o;
  o.faults.delay_s = 0.25;  // arrives 2.5 periods later: first usable 3 steps on
  Network r(o, 2);
  std::vector<bool> dead(2, false);
  for (int s = 0; s < 3; ++s) {
    const LinkViews& v = r.Step(s, dead);
    EXPECT_TRUE(v[0].empty()) << "nothing has arrived at step " << s;
  }
  const LinkViews& v = r.Step(3, dead);
  ASSERT_EQ(v[0].size(), 1u);
  EXPECT_FALSE(v[0][0].live);
  // Drone 1's plan of step 0, advanced by 3 periods (3 grid steps) to t = 0.3 s.
  const Vec3 expect = r.sc.drones[1].initial.p_world + Vec3(0.5, 0, 0) * 0.3 + Vec3(0, 0, 0);
  EXPECT_NEAR(((*v[0][0].p_world)[0] - expect).norm(), 0.0, 1e-12);
  EXPECT_EQ(r.medium.stats().delayed, 2 * 4);
}

TEST(Comm, AnyPositiveDelayIsAtLeastOnePeriod) {
  // A delay below the arrival margin (1e-9 s) once delivered the message in the step it was sent,
  // before its plan was committed: the receiver read a ring slot of an older step (or nothing)
  // and counted it age 0.
  CommOptions o;
  o.faults.delay_s = 1e-10;
  Network r(o, 2);
  std::vector<bool> dead(2, false);
  EXPECT_TRUE(r.Step(0, dead)[0].empty()) << "nothing has arrived in the step it was sent";
  for (int s = 1; s < 20; ++s) {
    const LinkViews& v = r.Step(s, dead);
    ASSERT_EQ(v[0].size(), 1u);
    EXPECT_FALSE(v[0][0].live);
    // Drone 1's plan of step s - 1 (z tag s - 1), advanced by one period.
    const Vec3 expect = r.sc.drones[1].initial.p_world + Vec3(0.5, 0, 0) * 0.1 + Vec3(0, 0, s - 1);
    EXPECT_NEAR(((*v[0][0].p_world)[0] - expect).norm(), 0.0, 1e-12) << "step " << s;
  }
  EXPECT_EQ(r.medium.stats().uses_shifted, 2 * 19);
  EXPECT_EQ(r.medium.stats().age_periods, 2 * 19);
  // Ages are whole periods, so their mean is exact: 0.1 s, not 0.1 plus rounding.
  EXPECT_EQ(r.medium.stats().mean_prediction_age_s(true), 0.1);
}

TEST(Comm, SilentWindowsHoldAtInstantsWithinRounding) {
  // At a period of 0.3 s, 3 * 0.3 = 0.8999999999999999 and 6 * 0.3 = 1.7999999999999998: the
  // window [0.9, 1.8) is the instants 0.9, 1.2 and 1.5 (steps 3-5), as the crash at 0.9 is step 3.
  CommOptions o;
  o.silent.push_back({1, 0.9, 1.8});
  Network r(o, 2, 7, 0.3);
  std::vector<bool> dead(2, false);
  for (int s = 0; s < 8; ++s) {
    const long long before = r.medium.stats().silenced;
    const LinkViews& v = r.Step(s, dead);
    const bool silent = s >= 3 && s <= 5;
    EXPECT_EQ(r.medium.stats().silenced - before, silent ? 1 : 0) << "step " << s;
    ASSERT_EQ(v[0].size(), 1u);
    EXPECT_EQ(v[0][0].live, !silent) << "step " << s;
  }
}

TEST(Comm, OldPredictionsGiveWayToConstantVelocityFromTheLastState) {
  CommOptions o;
  o.max_age_s = 0.15;
  o.silent.push_back({1, 0.1, 10.0});  // drone 1 heard at step 0 only
  Network r(o, 2);
  std::vector<bool> dead(2, false);
  r.Step(0, dead);
  r.Step(1, dead);                         // age 0.1: the plan, shifted
  EXPECT_EQ(r.medium.stats().uses_shifted, 1);
  const LinkViews& v = r.Step(2, dead);    // age 0.2 > 0.15: constant velocity from step 0's state
  EXPECT_EQ(r.medium.stats().uses_state, 1);
  ASSERT_EQ(v[0].size(), 1u);
  const Vec3 expect = r.sc.drones[1].initial.p_world + Vec3(0.5, 0, 0) * 0.2;
  EXPECT_NEAR(((*v[0][0].p_world)[0] - expect).norm(), 0.0, 1e-12);  // z: the state, not the plan tag
  EXPECT_EQ(r.medium.stats().silenced, 2);
}

TEST(Comm, AStoppedPlannerIsNoReceiver) {
  // Drone 1 of 3 is dead from step 2 on (its planner crashed or was lost): from then on neither
  // its messages to the others nor theirs to it are sent, delivered or used; the others' links
  // to each other are counted as before.
  CommOptions o;
  o.faults.range_m = 1e6;  // (the model on, nothing lost)
  Network r(o, 3);
  std::vector<bool> dead(3, false);
  r.Step(0, dead);
  r.Step(1, dead);
  const CommStats before = r.medium.stats();
  EXPECT_EQ(before.sent, 2 * 6);
  dead[1] = true;
  const LinkViews& v = r.Step(2, dead);
  const CommStats& after = r.medium.stats();
  EXPECT_TRUE(v[1].empty());
  EXPECT_EQ(after.sent - before.sent, 2);          // 0 -> 2 and 2 -> 0 only
  EXPECT_EQ(after.silenced - before.silenced, 2);  // 1 -> 0 and 1 -> 2
  EXPECT_EQ(after.uses_live - before.uses_live, 2);
}

// A planner lost during step 2 (distributed: its process given up mid-negotiation, so it was
// alive when the step's messages were decided and committed no plan) sent nothing at step 2:
// from then on its receivers see what they see after a crash at step 2, its newest message with
// a plan, shifted, and the counts are the crash's (the step's uses aside: the negotiation had it
// live). Before, its empty step-2 message was taken for its newest, and constant velocity came a
// period after the loss.
TEST(Comm, APlannerLostDuringAStepSentNothingThen) {
  CommOptions o;
  o.faults.loss = 0.3;
  o.faults.delay_s = 0.1;
  Network lost(o, 4), crashed(o, 4);
  std::vector<bool> alive(4, false), dead1(4, false);
  dead1[1] = true;
  for (int s = 0; s < 2; ++s) {
    lost.Step(s, alive);
    crashed.Step(s, alive);
  }
  // Step 2: `lost` decides drone 1's messages as alive, then it commits no plan.
  lost.Step(2, alive, dead1);
  crashed.Step(2, dead1);
  auto same_counts = [](const CommStats& a, const CommStats& b) {
    EXPECT_EQ(a.sent, b.sent);
    EXPECT_EQ(a.delivered, b.delivered);
    EXPECT_EQ(a.dropped, b.dropped);
    EXPECT_EQ(a.delayed, b.delayed);
    EXPECT_EQ(a.out_of_range, b.out_of_range);
    EXPECT_EQ(a.silenced, b.silenced);
    ASSERT_EQ(a.classes.size(), b.classes.size());
    for (std::size_t c = 0; c < a.classes.size(); ++c) {
      EXPECT_EQ(a.classes[c].sent, b.classes[c].sent);
      EXPECT_EQ(a.classes[c].delivered, b.classes[c].delivered);
      EXPECT_EQ(a.classes[c].dropped, b.classes[c].dropped);
      EXPECT_EQ(a.classes[c].delayed, b.classes[c].delayed);
    }
  };
  same_counts(lost.medium.stats(), crashed.medium.stats());
  EXPECT_GT(lost.medium.stats().silenced, 0);
  for (int s = 3; s < 8; ++s) {
    const CommStats lb = lost.medium.stats(), cb = crashed.medium.stats();
    const LinkViews& lv = lost.Step(s, dead1);
    const LinkViews& cv = crashed.Step(s, dead1);
    for (int i = 0; i < 4; ++i) {
      ASSERT_EQ(lv[i].size(), cv[i].size()) << "step " << s << " receiver " << i;
      for (std::size_t k = 0; k < lv[i].size(); ++k) {
        EXPECT_EQ(lv[i][k].id, cv[i][k].id);
        EXPECT_EQ(lv[i][k].live, cv[i][k].live);
        if (!lv[i][k].live) {
          EXPECT_EQ(*lv[i][k].p_world, *cv[i][k].p_world) << "step " << s << " " << i;
        }
      }
    }
    same_counts(lost.medium.stats(), crashed.medium.stats());
    EXPECT_EQ(lost.medium.stats().uses_shifted - lb.uses_shifted, crashed.medium.stats().uses_shifted - cb.uses_shifted);
    EXPECT_EQ(lost.medium.stats().uses_state - lb.uses_state, crashed.medium.stats().uses_state - cb.uses_state);
  }
}

TEST(Comm, NoPredictionUsedMeansNoMeanAge) {
  // Every message lost: no prediction was used, so there is no mean age (NaN: null, an empty
  // cell), not a perfectly fresh 0; with the model off every counter is 0, the mean age too.
  CommOptions o;
  o.faults.loss = 1.0;
  Network lost(o, 2);
  std::vector<bool> dead(2, false);
  for (int s = 0; s < 3; ++s) lost.Step(s, dead);
  EXPECT_EQ(lost.medium.stats().uses_live + lost.medium.stats().uses_shifted + lost.medium.stats().uses_state, 0);
  EXPECT_TRUE(std::isnan(lost.medium.stats().mean_prediction_age_s(true)));
  EXPECT_EQ(CommStats{}.mean_prediction_age_s(false), 0.0);
  // Every planner crashed at once: nothing is sent, received or used, the model on: not
  // applicable either (it read 0, as with the model off).
  EXPECT_TRUE(std::isnan(CommStats{}.mean_prediction_age_s(true)));
}

TEST(Comm, RangeAndGroupOverrides) {
  CommOptions base;
  base.faults.range_m = 2.5;
  const CommOptions o = WithBadGroupOne(base, 1.0);
  Network r(o, 6);  // group 0: drones 0-2, group 1: 3-5
  std::vector<bool> dead(6, false);
  const LinkViews& v = r.Step(0, dead);
  // Drone 0 hears 1 and 2 (within 2.5 m); 3 is beyond range, and group 1's links lose all.
  ASSERT_EQ(v[0].size(), 2u);
  EXPECT_EQ(v[0][0].id, 1);
  EXPECT_EQ(v[0][1].id, 2);
  EXPECT_TRUE(v[3].empty());
  EXPECT_TRUE(v[1].size() == 2u);  // 0 and 2; 3 is in group 1
  EXPECT_GT(r.medium.stats().out_of_range, 0);
}

// A drone's entry comes before its group's, whatever their order in comm.overrides: drone 1
// (group 0) losing everything loses its links to group 1 too, which has an entry of its own
// (with the first entry matching the receiver, group 1's kept those links; a drone of group 1
// had its own entry ignored).
TEST(Comm, ADronesOverrideComesBeforeAGroups) {
  LinkOverride group1;
  group1.group = 1;  // group 1: drones 3-5, no faults
  LinkOverride drone1;
  drone1.drone = 1;
  drone1.faults.loss = 1.0;
  LinkOverride drone4 = drone1;
  drone4.drone = 4;
  for (const bool group_first : {true, false}) {
    CommOptions o;
    o.overrides = group_first ? std::vector<LinkOverride>{group1, drone1, drone4}
                              : std::vector<LinkOverride>{drone1, drone4, group1};
    Network r(o, 6);
    std::vector<bool> dead(6, false);
    r.Step(0, dead);
    const LinkViews& v = r.Step(1, dead);
    auto hears = [&](int i, int j) {
      for (const auto& view : v[i]) {
        if (view.id == j) return true;
      }
      return false;
    };
    for (int i = 0; i < 6; ++i) {
      for (int j = 0; j < 6; ++j) {
        if (i == j) continue;
        const bool cut = i == 1 || j == 1 || i == 4 || j == 4;
        EXPECT_EQ(hears(i, j), !cut) << i << " hears " << j << (group_first ? ", group entry first" : ", drone entries first");
      }
    }
  }
}

TEST(Comm, PerLinkClassCountsAndTheAgeHistogram) {
  CommOptions base;
  base.faults.loss = 0.1;
  const CommOptions o = WithBadGroupOne(base, 0.6);
  Network r(o, 20, 9);
  std::vector<bool> dead(20, false);
  for (int s = 0; s < 100; ++s) r.Step(s, dead);
  const CommStats& st = r.medium.stats();
  ASSERT_EQ(st.classes.size(), 4u);  // (0,0), (0,1), (1,0), (1,1)
  long long sent = 0;
  for (const LinkClassStats& k : st.classes) {
    sent += k.sent;
    const double share = static_cast<double>(k.dropped) / static_cast<double>(k.sent);
    const bool touches_group_1 = k.from_group == 1 || k.to_group == 1;
    EXPECT_NEAR(share, touches_group_1 ? 0.6 : 0.1, 0.04) << k.from_group << "->" << k.to_group;
  }
  EXPECT_EQ(sent, st.sent);
  long long uses = 0;
  for (long long c : st.age_histogram) uses += c;
  EXPECT_EQ(uses, st.uses_live + st.uses_shifted + st.uses_state);
  EXPECT_EQ(st.age_histogram[0], st.uses_live);
}

TEST(Comm, OwnStateNoiseIsSeededAndZeroWhenOff) {
  CommOptions o;
  Network off(o, 2);
  const DroneState x = off.states[0];
  EXPECT_EQ(off.medium.ObserveOwn(0, 3, x).p_world, x.p_world);
  o.own_position_noise_m = 0.1;
  Network a(o, 2), b(o, 2);
  EXPECT_EQ(a.medium.ObserveOwn(0, 3, x).p_world, b.medium.ObserveOwn(0, 3, x).p_world);
  EXPECT_NE(a.medium.ObserveOwn(0, 3, x).p_world, a.medium.ObserveOwn(0, 4, x).p_world);
  EXPECT_EQ(a.medium.ObserveOwn(0, 3, x).v_world, x.v_world);
}

// Mean ages read as the periods they are: 3 periods of 0.1 s are 0.3 s (comm.csv had
// 0.30000000000000004, the product 3 x 0.1), 1.5 periods 0.15 s.
TEST(Comm, MeanAgesAreWholePeriodsAsTheyRead) {
  EXPECT_EQ(MeanAgeSeconds(213, 71, 0.1), 0.3);
  EXPECT_EQ(MeanAgeSeconds(3, 2, 0.1), 0.15);
  EXPECT_EQ(MeanAgeSeconds(7, 1, 0.1), 0.7);
  EXPECT_EQ(MeanAgeSeconds(3, 1, 0.05), 0.15);
  EXPECT_NEAR(MeanAgeSeconds(2, 3, 0.3), 0.2, 1e-15);
}

// A fixed view carries its prediction's bounding box (the neighbour culling's, computed once for
// every receiver that shares the view): the box of its points, whether the view is shared (no
// sensing noise) or each receiver's own (noise).
TEST(Comm, FixedViewsCarryTheirPredictionsBoxes) {
  for (const double noise : {0.0, 0.05}) {
    CommOptions o;
    o.faults.loss = 0.5;
    o.max_age_s = 0.15;  // shifted plans, then constant velocity
    o.position_noise_m = noise;
    Network r(o, 6);
    std::vector<bool> dead(6, false);
    int fixed = 0;
    for (int s = 0; s < 12; ++s) {
      const LinkViews& v = r.Step(s, dead);
      for (const auto& list : v) {
        for (const LinkView& lv : list) {
          if (lv.live) {
            EXPECT_EQ(lv.box, nullptr);
            continue;
          }
          ++fixed;
          ASSERT_NE(lv.box, nullptr);
          const Box b = BoundingBox(*lv.p_world);
          EXPECT_EQ(lv.box->lo, b.lo) << "noise " << noise << ", step " << s;
          EXPECT_EQ(lv.box->hi, b.hi) << "noise " << noise << ", step " << s;
        }
      }
    }
    EXPECT_GT(fixed, 20) << "noise " << noise;
  }
}

}  // namespace
}  // namespace dronegame
