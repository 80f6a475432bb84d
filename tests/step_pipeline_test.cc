// The observer one period behind the loop (core/step_pipeline.h): every period reaches the
// observer in order with the data of its view although the loop's buffers change right after
// OnStep returns; the plans only where it reads them; what the observer throws comes back to the
// loop; nothing handed over is lost.
#include "dronegame/core/step_pipeline.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <thread>

namespace dronegame {
namespace {

/// What a period's view held, flattened into numbers the test can compare.
struct Seen {
  int step = 0;
  double t_s = 0.0;
  double x0 = 0.0, a0 = 0.0, plan_last = 0.0, solve_s = 0.0;
  bool plan1_null = false;
  int plans = 0;
  long long sent = -1;
  double drone_solve0 = 0.0;
  int lost = 0;
};

class Recorder final : public StepObserver {
 public:
  void OnStep(const StepView& v) override {
    std::this_thread::sleep_for(std::chrono::microseconds(delay_us));  // slower than the loop
    if (v.step == throw_at) throw std::runtime_error("disk full");
    Seen s;
    s.step = v.step;
    s.t_s = v.t_s;
    s.x0 = v.states[0].p_world.x();
    s.a0 = v.accel[0].y();
    s.plans = static_cast<int>(v.plans.size());
    if (!v.plans.empty()) {
      s.plan_last = v.plans[0]->back().z();
      s.plan1_null = v.plans[1] == nullptr;
    }
    s.solve_s = v.solve ? v.solve->seconds : std::nan("");
    s.sent = v.comm ? v.comm->sent : -1;
    s.drone_solve0 = v.drone_solve_s[0];
    s.lost = static_cast<int>(v.lost_now.size());
    seen.push_back(s);
  }
  bool WantsPlans(int step) const override { return step % plans_every == 0; }
  std::vector<Seen> seen;
  int delay_us = 0;
  int throw_at = -1;
  int plans_every = 1;  // the steps it reads the plans at
};

/// The loop's side: buffers it reuses every period, filled with the period's numbers.
struct Loop {
  std::vector<DroneState> states = std::vector<DroneState>(2);
  std::vector<Vec3> accel = std::vector<Vec3>(2, Vec3::Zero());
  std::vector<std::vector<Vec3>> plans = std::vector<std::vector<Vec3>>(2, std::vector<Vec3>(3));
  std::vector<const std::vector<Vec3>*> plan_views = {nullptr, nullptr};
  SolveSummary solve;
  CommStats comm;
  std::vector<double> drone_solve_s = std::vector<double>(2);
  std::vector<LostDrone> lost;
  StepView Period(int s) {
    states[0].p_world.x() = 10.0 * s;
    accel[0].y() = 0.5 * s;
    plans[0].back().z() = 3.0 * s;
    plan_views[0] = &plans[0];
    plan_views[1] = s % 2 ? nullptr : &plans[1];
    solve.seconds = 0.01 * s;
    comm.sent = 7 * s;
    drone_solve_s[0] = 0.001 * s;
    lost.assign(s % 3, LostDrone{});
    return {s, 0.1 * s, states, accel, &solve, plan_views, s % 2 ? nullptr : &comm, drone_solve_s, lost};
  }
  /// Overwrites every buffer, as the next period's planning does.
  void Scribble() {
    states[0].p_world.x() = -1.0;
    accel[0].y() = -1.0;
    plans[0].back().z() = -1.0;
    solve.seconds = -1.0;
    comm.sent = -1;
    drone_solve_s[0] = -1.0;
    lost.clear();
  }
};

void ExpectPeriod(const Seen& s, int k) {
  EXPECT_EQ(s.step, k);
  EXPECT_DOUBLE_EQ(s.t_s, 0.1 * k);
  EXPECT_DOUBLE_EQ(s.x0, 10.0 * k);
  EXPECT_DOUBLE_EQ(s.a0, 0.5 * k);
  ASSERT_EQ(s.plans, 2);
  EXPECT_DOUBLE_EQ(s.plan_last, 3.0 * k);
  EXPECT_EQ(s.plan1_null, k % 2 == 1);
  EXPECT_DOUBLE_EQ(s.solve_s, 0.01 * k);
  EXPECT_EQ(s.sent, k % 2 ? -1 : 7 * k);
  EXPECT_DOUBLE_EQ(s.drone_solve0, 0.001 * k);
  EXPECT_EQ(s.lost, k % 3);
}

TEST(PipelinedObserver, EveryPeriodArrivesInOrderWithItsOwnData) {
  for (int delay : {0, 300}) {
    Recorder r;
    r.delay_us = delay;
    Loop loop;
    {
      PipelinedObserver p(&r);
      for (int s = 0; s < 40; ++s) {
        p.OnStep(loop.Period(s));
        loop.Scribble();  // the observer may still be on this period: it must hold a copy
      }
      p.Drain();
      ASSERT_EQ(r.seen.size(), 40u) << "delay " << delay;
    }
    for (int k = 0; k < 40; ++k) ExpectPeriod(r.seen[k], k);
  }
}

// The plans are copied only for the periods whose plans the observer reads (WantsPlans); the
// others show none, and the rest of their view is whole.
TEST(PipelinedObserver, PlansOnlyWhereTheObserverReadsThem) {
  Recorder r;
  r.plans_every = 3;
  r.delay_us = 100;
  Loop loop;
  {
    PipelinedObserver p(&r);
    EXPECT_TRUE(p.WantsPlans(3));
    EXPECT_FALSE(p.WantsPlans(4));
    for (int s = 0; s < 12; ++s) {
      p.OnStep(loop.Period(s));
      loop.Scribble();
    }
    p.Drain();
  }
  ASSERT_EQ(r.seen.size(), 12u);
  for (int k = 0; k < 12; ++k) {
    const Seen& s = r.seen[k];
    if (k % 3 == 0) {
      ExpectPeriod(s, k);
      continue;
    }
    EXPECT_EQ(s.plans, 0) << "period " << k;
    EXPECT_DOUBLE_EQ(s.x0, 10.0 * k);
    EXPECT_DOUBLE_EQ(s.solve_s, 0.01 * k);
    EXPECT_EQ(s.lost, k % 3);
  }
}

TEST(PipelinedObserver, WhatTheObserverThrowsComesBackToTheLoop) {
  Recorder r;
  r.throw_at = 5;
  Loop loop;
  PipelinedObserver p(&r);
  int thrown_at = -1;
  for (int s = 0; s < 20 && thrown_at < 0; ++s) {
    try {
      p.OnStep(loop.Period(s));
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "disk full");
      thrown_at = s;
    }
  }
  EXPECT_EQ(thrown_at, 6);  // the period after the one that failed
  EXPECT_THROW(p.OnStep(loop.Period(7)), std::runtime_error);  // and from then on
  EXPECT_THROW(p.Drain(), std::runtime_error);
  ASSERT_EQ(r.seen.size(), 5u);  // periods 0-4; nothing after the failure reached it
  for (int k = 0; k < 5; ++k) ExpectPeriod(r.seen[k], k);
}

TEST(PipelinedObserver, ThePeriodInHandIsFinishedWhenTheLoopUnwinds) {
  Recorder r;
  r.delay_us = 20000;
  Loop loop;
  try {
    PipelinedObserver p(&r);
    p.OnStep(loop.Period(0));
    p.OnStep(loop.Period(1));
    throw std::runtime_error("the solver failed");  // no Drain: the destructor waits
  } catch (const std::runtime_error&) {
  }
  ASSERT_EQ(r.seen.size(), 2u);
  ExpectPeriod(r.seen[1], 1);
}

}  // namespace
}  // namespace dronegame
