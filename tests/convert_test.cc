// Every message <-> domain conversion (dds/convert.h) round-trips, through CDR as well, and every
// class of malformed sample is refused with a reason (no DDS participant involved).
#include "dronegame/dds/convert.h"
#include "dronegame/dds/members.h"
#include "dronegame/dds/planner_pool.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include <fastrtps/rtps/common/SerializedPayload.h>

namespace dronegame::dds {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

/// Serialises and deserialises a message as DDS does.
template <class PubSubType, class T>
T ThroughCdr(T m) {
  PubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&m)());
  EXPECT_TRUE(type.serialize(&m, &payload));
  T back;
  EXPECT_TRUE(type.deserialize(&payload, &back));
  return back;
}

std::vector<Vec3> Line(int points, double y) {
  std::vector<Vec3> p;
  for (int k = 0; k < points; ++k) p.emplace_back(0.1 * k, y, 1.0 + 1e-13 * k);
  return p;
}

TEST(Convert, TerminationAndActionEnumsAreChecked) {
  for (Termination t : {Termination::kConverged, Termination::kMaxIterations, Termination::kDiverged}) {
    Termination back;
    ASSERT_TRUE(FromMsg(ToMsg(t), &back));
    EXPECT_EQ(back, t);
  }
  Termination out;
  EXPECT_FALSE(FromMsg(static_cast<msg::Termination>(7), &out));
  EXPECT_TRUE(ValidAction(msg::ACTION_END));
  EXPECT_TRUE(ValidAction(msg::ACTION_CHECK));
  EXPECT_FALSE(ValidAction(static_cast<msg::Action>(9)));
}

TEST(Convert, TrajectoryRoundTrips) {
  RoundReport r;
  r.has_residual = true;
  r.residual = 3.25e-7;
  r.iterations = 4;
  r.termination = Termination::kMaxIterations;
  const std::vector<Vec3> p = Line(51, -0.5);
  const msg::Trajectory m = ThroughCdr<msg::TrajectoryPubSubType>(ToTrajectory(7, 42, 3, r, p));
  RoundReport back;
  std::vector<Vec3> q;
  std::string why;
  ASSERT_TRUE(FromTrajectory(m, 10, 51, &back, &q, &why)) << why;
  EXPECT_EQ(m.drone(), 7);
  EXPECT_EQ(m.seq(), 42u);
  EXPECT_EQ(m.round(), 3u);
  EXPECT_TRUE(back.has_residual);
  EXPECT_EQ(back.residual, r.residual);
  EXPECT_EQ(back.iterations, 4);
  EXPECT_EQ(back.termination, Termination::kMaxIterations);
  EXPECT_EQ(q, p);  // bit for bit
}

TEST(Convert, MalformedTrajectoriesAreRefused) {
  const std::vector<Vec3> p = Line(51, 0.0);
  RoundReport r;
  RoundReport out;
  std::vector<Vec3> q;
  std::string why;
  EXPECT_FALSE(FromTrajectory(ToTrajectory(10, 0, 0, r, p), 10, 51, &out, &q, &why));  // id
  EXPECT_NE(why.find("out of range"), std::string::npos);
  EXPECT_FALSE(FromTrajectory(ToTrajectory(-1, 0, 0, r, p), 10, 51, &out, &q, &why));
  EXPECT_FALSE(FromTrajectory(ToTrajectory(1, 0, 0, r, Line(50, 0.0)), 10, 51, &out, &q, &why));
  EXPECT_NE(why.find("points"), std::string::npos);
  std::vector<Vec3> bad = p;
  bad[20].y() = kNaN;
  EXPECT_FALSE(FromTrajectory(ToTrajectory(1, 0, 0, r, bad), 10, 51, &out, &q, &why));
  EXPECT_NE(why.find("finite"), std::string::npos);
  // A diverging paper iteration says so by its residual: then the positions may be anything.
  r.has_residual = true;
  r.residual = kInf;
  EXPECT_TRUE(FromTrajectory(ToTrajectory(1, 0, 0, r, bad), 10, 51, &out, &q, &why));
  msg::Trajectory e = ToTrajectory(1, 0, 0, RoundReport{}, p);
  e.termination(static_cast<msg::Termination>(5));
  EXPECT_FALSE(FromTrajectory(e, 10, 51, &out, &q, &why));
  // A gap check's answer carries no positions (the world expects none): one with them is refused.
  RoundReport gap;
  gap.has_residual = true;
  gap.residual = 2e-4;
  EXPECT_TRUE(FromTrajectory(ToTrajectory(1, 0, 0, gap, {}), 10, 0, &out, &q, &why)) << why;
  EXPECT_EQ(out.residual, 2e-4);
  EXPECT_FALSE(FromTrajectory(ToTrajectory(1, 0, 0, gap, p), 10, 0, &out, &q, &why));
  EXPECT_NE(why.find("points"), std::string::npos);
}

TEST(Convert, CommandRoundTripsAndMalformedOnesAreRefused) {
  Commitment c;
  c.a_world = {Vec3(0.5, -0.25, 0.0), Vec3(0.1, 0.2, 0.3)};
  c.p_world = Line(51, 2.0);
  c.fallback = true;
  c.solve_s = 1.5e-4;
  c.nash_gap = 2e-9;
  const msg::Command m = ThroughCdr<msg::CommandPubSubType>(ToCommand(3, 9, 0.9, c, 0.01, 17));
  Commitment back;
  std::string why;
  ASSERT_TRUE(FromCommand(m, 5, 2, 51, true, &back, &why)) << why;
  EXPECT_TRUE(back.answered);
  EXPECT_EQ(back.a_world, c.a_world);
  EXPECT_EQ(back.p_world, c.p_world);
  EXPECT_TRUE(back.fallback);
  EXPECT_EQ(back.solve_s, c.solve_s);
  EXPECT_EQ(back.nash_gap, c.nash_gap);
  EXPECT_EQ(m.rounds_received(), 17u);
  // Not asked for a gap: NaN is fine.
  c.nash_gap = kNaN;
  EXPECT_TRUE(FromCommand(ToCommand(3, 9, 0.9, c, 0.0, 0), 5, 2, 51, true, &back, &why));
  EXPECT_FALSE(FromCommand(ToCommand(5, 9, 0.9, c, 0.0, 0), 5, 2, 51, true, &back, &why));  // id
  EXPECT_FALSE(FromCommand(ToCommand(3, 9, 0.9, c, 0.0, 0), 5, 3, 51, true, &back, &why));  // size
  EXPECT_FALSE(FromCommand(ToCommand(3, 9, 0.9, c, 0.0, 0), 5, 2, 50, true, &back, &why));
  Commitment nan = c;
  nan.a_world[1].z() = kNaN;
  EXPECT_FALSE(FromCommand(ToCommand(3, 9, 0.9, nan, 0.0, 0), 5, 2, 51, true, &back, &why));
  EXPECT_NE(why.find("finite"), std::string::npos);
  // The world passes it on: the control loop loses the drone, as in-process.
  EXPECT_TRUE(FromCommand(ToCommand(3, 9, 0.9, nan, 0.0, 0), 5, 2, 51, false, &back, &why));
  EXPECT_TRUE(std::isnan(back.a_world[1].z()));
  EXPECT_FALSE(FromCommand(ToCommand(3, 9, 0.9, c, std::nan(""), 0), 5, 2, 51, false, &back, &why));
  Commitment neg = c;
  neg.nash_gap = -1.0;
  EXPECT_FALSE(FromCommand(ToCommand(3, 9, 0.9, neg, 0.0, 0), 5, 2, 51, true, &back, &why));
  Commitment slow = c;
  slow.solve_s = kInf;
  EXPECT_FALSE(FromCommand(ToCommand(3, 9, 0.9, slow, 0.0, 0), 5, 2, 51, true, &back, &why));
  // The begin of the next period (a stop's begin_next): none, or the prediction's points and
  // the state, finite; a bad one is said apart and leaves the command as it is.
  const std::vector<Vec3> next = Line(51, 3.0);
  const DroneState x{Vec3(1, 2, 3), Vec3(0.5, 0, 0)};
  NextBegin begun;
  std::string next_why;
  const msg::Command with = ThroughCdr<msg::CommandPubSubType>(ToCommand(3, 9, 0.9, c, 0.0, 0, next, x));
  ASSERT_TRUE(FromCommand(with, 5, 2, 51, false, &back, &why, 51, &begun, &next_why)) << why;
  EXPECT_EQ(next_why, "");
  EXPECT_EQ(begun.prediction, next);
  EXPECT_EQ(begun.state.p_world, x.p_world);
  EXPECT_EQ(begun.state.v_world, x.v_world);
  ASSERT_TRUE(FromCommand(ToCommand(3, 9, 0.9, c, 0.0, 0), 5, 2, 51, false, &back, &why, 51, &begun, &next_why));
  EXPECT_TRUE(begun.prediction.empty());
  EXPECT_EQ(next_why, "");
  auto next_refused = [&](const msg::Command& cmd, int points, const char* what) {
    ASSERT_TRUE(FromCommand(cmd, 5, 2, 51, false, &back, &why, points, &begun, &next_why)) << what;
    EXPECT_TRUE(begun.prediction.empty()) << what;
    EXPECT_NE(next_why, "") << what;
    EXPECT_EQ(back.a_world, c.a_world) << what;
  };
  next_refused(with, 2, "the wrong number of points");
  std::vector<Vec3> bad_next = next;
  bad_next[7].x() = kInf;
  next_refused(ToCommand(3, 9, 0.9, c, 0.0, 0, bad_next, x), 51, "a roll-out not finite");
  msg::Command bad_state = with;
  bad_state.next_state()[0].v_world().y(kNaN);
  next_refused(bad_state, 51, "a state not finite");
  bad_state = with;
  bad_state.next_state()[0].drone(2);
  next_refused(bad_state, 51, "another drone's state");
  bad_state = with;
  bad_state.next_state().clear();
  next_refused(bad_state, 51, "no state");
  // A command made ahead whose plan is the prediction its answer brings goes without positions:
  // the world gives it those (of the plan's length only); without them it is refused.
  const msg::Command bare = ThroughCdr<msg::CommandPubSubType>(ToCommand(3, 9, 0.9, c, 0.0, 0, next, x, false));
  EXPECT_TRUE(bare.p_world().empty());
  EXPECT_FALSE(FromCommand(bare, 5, 2, 51, false, &back, &why));
  const std::vector<Vec3> answered = Line(51, 4.0);
  ASSERT_TRUE(FromCommand(bare, 5, 2, 51, false, &back, &why, 51, &begun, &next_why, &answered)) << why;
  EXPECT_EQ(back.p_world, answered);
  EXPECT_EQ(back.a_world, c.a_world);
  const std::vector<Vec3> state_only = Line(2, 4.0);
  EXPECT_FALSE(FromCommand(bare, 5, 2, 51, false, &back, &why, 51, &begun, &next_why, &state_only));
  // ... and a command with its positions keeps them.
  ASSERT_TRUE(FromCommand(with, 5, 2, 51, false, &back, &why, 51, &begun, &next_why, &answered)) << why;
  EXPECT_EQ(back.p_world, c.p_world);
  std::vector<Vec3> bad_plan = answered;
  bad_plan[3].z() = kNaN;
  EXPECT_FALSE(FromCommand(bare, 5, 2, 51, true, &back, &why, 51, &begun, &next_why, &bad_plan));
}

TEST(Convert, FrameRoundTripsEverythingTheMonitorReads) {
  const std::vector<DroneState> states = {{Vec3(1, 2, 3), Vec3(0.1, 0, 0)}, {Vec3(-1, 0, 1), Vec3(0, 0.2, 0)}};
  const std::vector<Vec3> accel = {Vec3(0.3, 0, 0), Vec3(0, -0.3, 0)};
  SolveSummary s;
  s.termination = Termination::kDiverged;
  s.iterations = 12;
  s.attempts = 3;
  s.residual = kInf;
  s.relaxation = 0.005;
  s.fallback = true;
  s.seconds = 0.25;
  s.unconverged_drones = 1;
  s.diverged_drones = 2;
  s.max_drone_solve_s = 0.1;
  s.mean_drone_solve_s = 0.05;
  s.nash_gap = 1e-3;
  s.gap_unconverged_drones = 1;
  s.sweeps = 4;
  s.colours = 3;
  s.resumes = 2;
  CommStats c;
  c.sent = 10;
  c.delivered = 8;
  c.dropped = 2;
  c.age_periods = 7;
  c.period_s = 0.1;
  c.age_histogram[2] = 5;
  c.classes.push_back({0, 1, 5, 4, 1, 2});
  c.classes.push_back({1, 0, 5, 4, 1, 0});
  const std::vector<LostDrone> lost = {{1, 4, 0.4, "crash (comm.crash)", "planner-1"}};
  const std::vector<Vec3> plan1 = {Vec3(-1, 0, 1), Vec3(-1.5, 0, 1), Vec3(-2, 0, 1)};
  const std::vector<const std::vector<Vec3>*> plans = {nullptr, &plan1};
  const std::vector<double> solve_s = {kNaN, 0.125};
  StepView v{4, 0.4, states, accel, &s, plans, &c, solve_s, lost};
  WorldCounters w{100, 20, 50, 300, 2, 1.5, 0.75, 40, 9};
  w.stops_folded = 11;
  const msg::Frame m = ThroughCdr<msg::FramePubSubType>(ToFrame(v, true, w, true));
  FrameData f;
  std::string why;
  ASSERT_TRUE(FromFrame(m, 2, 3, &f, &why)) << why;
  ASSERT_EQ(f.plans.size(), 2u);
  EXPECT_TRUE(f.plans[0].empty());
  EXPECT_EQ(f.plans[1], plan1);
  ASSERT_EQ(f.solve_s.size(), 2u);
  EXPECT_TRUE(std::isnan(f.solve_s[0]));
  EXPECT_EQ(f.solve_s[1], 0.125);
  EXPECT_EQ(f.counters.relay_age_sum_s, 0.75);
  // Not a plan step: the plans stay with the world.
  ASSERT_TRUE(FromFrame(ThroughCdr<msg::FramePubSubType>(ToFrame(v, true, w, false)), 2, 3, &f, &why)) << why;
  EXPECT_TRUE(f.plans[1].empty());
  ASSERT_TRUE(FromFrame(m, 2, 3, &f, &why)) << why;
  EXPECT_EQ(f.seq, 4u);
  EXPECT_EQ(f.t_s, 0.4);
  EXPECT_FALSE(f.final_frame);
  ASSERT_EQ(f.states.size(), 2u);
  EXPECT_EQ(f.states[1].p_world, states[1].p_world);
  EXPECT_EQ(f.states[1].v_world, states[1].v_world);
  EXPECT_EQ(f.accel, accel);
  EXPECT_EQ(f.solve.termination, s.termination);
  EXPECT_EQ(f.solve.iterations, 12);
  EXPECT_EQ(f.solve.attempts, 3);
  EXPECT_EQ(f.solve.residual, kInf);
  EXPECT_EQ(f.solve.relaxation, 0.005);
  EXPECT_TRUE(f.solve.fallback);
  EXPECT_EQ(f.solve.seconds, 0.25);
  EXPECT_EQ(f.solve.unconverged_drones, 1);
  EXPECT_EQ(f.solve.diverged_drones, 2);
  EXPECT_EQ(f.solve.max_drone_solve_s, 0.1);
  EXPECT_EQ(f.solve.mean_drone_solve_s, 0.05);
  EXPECT_EQ(f.solve.nash_gap, 1e-3);
  EXPECT_EQ(f.solve.gap_unconverged_drones, 1);
  EXPECT_EQ(f.solve.sweeps, 4);
  EXPECT_EQ(f.solve.colours, 3);
  EXPECT_EQ(f.solve.resumes, 2);
  ASSERT_EQ(f.lost.size(), 1u);
  EXPECT_EQ(f.lost[0].drone, 1);
  EXPECT_EQ(f.lost[0].step, 4);
  EXPECT_EQ(f.lost[0].reason, "crash (comm.crash)");
  EXPECT_EQ(f.lost[0].participant, "planner-1");
  EXPECT_TRUE(f.comm_active);
  EXPECT_EQ(f.comm.sent, 10);
  EXPECT_EQ(f.comm.dropped, 2);
  EXPECT_EQ(f.comm.age_periods, 7);
  EXPECT_EQ(f.comm.period_s, 0.1);
  EXPECT_EQ(f.comm.age_histogram, c.age_histogram);
  ASSERT_EQ(f.comm.classes.size(), 2u);
  EXPECT_EQ(f.comm.classes[0].from_group, 0);
  EXPECT_EQ(f.comm.classes[0].to_group, 1);
  EXPECT_EQ(f.comm.classes[0].delayed, 2);
  EXPECT_EQ(f.comm.classes[1].from_group, 1);
  EXPECT_EQ(f.counters.trajectories_received, 100u);
  EXPECT_EQ(f.counters.samples_dropped, 2u);
  EXPECT_EQ(f.counters.startup_s, 1.5);
  EXPECT_EQ(f.counters.trajectory_samples, 40u);
  EXPECT_EQ(f.counters.command_samples, 9u);
  EXPECT_EQ(f.counters.stops_folded, 11u);

  const msg::Frame last = ThroughCdr<msg::FramePubSubType>(ToFinalFrame(5, 0.5, states, true, c, w));
  ASSERT_TRUE(FromFrame(last, 2, 3, &f, &why)) << why;
  EXPECT_TRUE(f.final_frame);
  EXPECT_EQ(f.seq, 5u);
  EXPECT_EQ(f.comm.sent, 10);
}

// x, y, z of each point in turn (idl/dronegame.idl): one value more than whole points is refused
// (a floor division would have taken it for the right number).
TEST(Convert, SequencesThatAreNotWholePointsAreRefused) {
  std::string why;
  RoundReport r;
  std::vector<Vec3> q;
  msg::Trajectory t = ToTrajectory(1, 0, 0, r, Line(51, 0.0));
  ASSERT_TRUE(FromTrajectory(t, 10, 51, &r, &q, &why)) << why;
  t.p_world().push_back(0.0);
  EXPECT_FALSE(FromTrajectory(t, 10, 51, &r, &q, &why));
  EXPECT_NE(why.find("not a multiple of 3"), std::string::npos) << why;

  Commitment c, back;
  c.a_world = {Vec3(0.5, -0.25, 0.0), Vec3(0.1, 0.2, 0.3)};
  c.p_world = Line(51, 2.0);
  const DroneState x{Vec3(1, 2, 3), Vec3(0.5, 0, 0)};
  const msg::Command good = ToCommand(3, 9, 0.9, c, 0.0, 0, Line(51, 3.0), x);
  NextBegin next;
  std::string next_why;
  ASSERT_TRUE(FromCommand(good, 5, 2, 51, true, &back, &why, 51, &next, &next_why)) << why;
  ASSERT_EQ(next_why, "");
  msg::Command m = good;
  m.a_world().push_back(0.0);
  EXPECT_FALSE(FromCommand(m, 5, 2, 51, true, &back, &why, 51, &next, &next_why));
  EXPECT_NE(why.find("not a multiple of 3"), std::string::npos) << why;
  m = good;
  m.p_world().push_back(0.0);
  EXPECT_FALSE(FromCommand(m, 5, 2, 51, true, &back, &why, 51, &next, &next_why));
  m = good;
  m.next_prediction().push_back(0.0);
  ASSERT_TRUE(FromCommand(m, 5, 2, 51, true, &back, &why, 51, &next, &next_why)) << why;
  EXPECT_NE(next_why.find("not a multiple of 3"), std::string::npos) << next_why;
  EXPECT_TRUE(next.prediction.empty());
  // Frames: MalformedFramesAreRefused; negotiations: NegotiationListsRoundTripAndMalformedOnesAreRefused.
}

// What a process holds is of the current step only: a new step forgets it, also when an older
// step comes back.
TEST(Convert, HeldPredictionsAreOfTheCurrentStepOnly) {
  HeldPredictions h;
  const std::vector<Vec3> p = Line(11, 1.0);
  h.Start(3);
  h.Hold(2, p);
  ASSERT_NE(h.Find(3, 2), nullptr);
  EXPECT_EQ(*h.Find(3, 2), p);
  EXPECT_EQ(h.Find(3, 1), nullptr);
  EXPECT_EQ(h.Find(3, 99), nullptr);
  h.Start(4);
  EXPECT_EQ(h.Find(4, 2), nullptr);
  EXPECT_EQ(h.Find(3, 2), nullptr);
  h.Start(3);  // back to the older step: nothing of it is held any more
  EXPECT_EQ(h.Find(3, 2), nullptr);
  h.Hold(5, p);
  ASSERT_NE(h.Find(3, 5), nullptr);
  EXPECT_EQ(*h.Find(3, 5), p);
}

TEST(Convert, MalformedFramesAreRefused) {
  const std::vector<DroneState> states = {{Vec3(1, 2, 3), Vec3::Zero()}, {Vec3(-1, 0, 1), Vec3::Zero()}};
  const std::vector<Vec3> accel = {Vec3::Zero(), Vec3::Zero()};
  const std::vector<Vec3> plan = {Vec3(1, 2, 3), Vec3(1.5, 2, 3)};
  const std::vector<const std::vector<Vec3>*> plans = {&plan, &plan};
  const std::vector<double> solve_s = {0.5, kNaN};
  SolveSummary s;
  s.residual = 0.0;
  StepView v{0, 0.0, states, accel, &s, plans, nullptr, solve_s, {}};
  auto frame = [&] { return ToFrame(v, false, {}, true); };
  FrameData f;
  std::string why;
  ASSERT_TRUE(FromFrame(frame(), 2, 2, &f, &why)) << why;
  EXPECT_FALSE(FromFrame(frame(), 3, 2, &f, &why));  // drone count
  EXPECT_FALSE(FromFrame(frame(), 2, 3, &f, &why));  // plan length
  msg::Frame ragged = frame();
  ragged.a_world().push_back(0.0);  // one value over whole accelerations
  EXPECT_FALSE(FromFrame(ragged, 2, 2, &f, &why));
  EXPECT_NE(why.find("not a multiple of 3"), std::string::npos) << why;
  ragged = frame();
  ragged.plans()[1].p_world().push_back(0.0);
  EXPECT_FALSE(FromFrame(ragged, 2, 2, &f, &why));
  EXPECT_NE(why.find("plan of drone 1"), std::string::npos) << why;
  msg::Frame m = frame();
  m.states()[1].drone(0);
  EXPECT_FALSE(FromFrame(m, 2, 2, &f, &why));  // ids out of order
  m = frame();
  m.states()[0].p_world().x(kNaN);
  EXPECT_FALSE(FromFrame(m, 2, 2, &f, &why));
  m = frame();
  m.solve().termination(static_cast<msg::Termination>(3));
  EXPECT_FALSE(FromFrame(m, 2, 2, &f, &why));
  m = frame();
  m.comm().age_histogram().pop_back();
  EXPECT_FALSE(FromFrame(m, 2, 2, &f, &why));
  m = frame();
  msg::LostEvent e;
  e.drone(9);
  m.lost().push_back(e);
  EXPECT_FALSE(FromFrame(m, 2, 2, &f, &why));
  m = frame();
  m.solve_s().pop_back();
  EXPECT_FALSE(FromFrame(m, 2, 2, &f, &why));  // a solve time missing
  m = frame();
  m.solve_s()[0] = -1.0;
  EXPECT_FALSE(FromFrame(m, 2, 2, &f, &why));
  m = frame();
  m.solve_s()[0] = kInf;
  EXPECT_FALSE(FromFrame(m, 2, 2, &f, &why));
  m = frame();
  m.plans()[1].drone(0);
  EXPECT_FALSE(FromFrame(m, 2, 2, &f, &why));  // two plans of one drone
  m = frame();
  m.plans()[1].drone(2);
  EXPECT_FALSE(FromFrame(m, 2, 2, &f, &why));  // out of range
  m = frame();
  m.plans()[0].p_world()[3 * 1 + 2] = kInf;  // point 1's z
  EXPECT_FALSE(FromFrame(m, 2, 2, &f, &why));
}

TEST(Convert, NegotiationListsRoundTripAndMalformedOnesAreRefused) {
  // Drone 2 and 3 of a 6-drone run live in this process ([2, 4)); 2 sees 1 and 5, 3 sees 5 (the
  // same prediction of 5, sent once).
  const std::vector<Vec3> p1 = Line(11, 1.0), p5 = Line(11, 5.0);
  std::vector<std::vector<OpponentView>> lists(6);
  lists[2] = {{1, &p1}, {5, &p5}};
  lists[3] = {{5, &p5}};
  msg::Negotiation m;
  m.seq(3);
  m.stamp_s(0.3);
  m.round(2);
  m.action(msg::ACTION_ITERATE);
  m.relaxation(0.02);
  const std::vector<int> ours = {2, 3};
  EXPECT_EQ(AppendLists(ours, lists, &m), 2);  // two distinct predictions
  m.states().push_back(ToMsg(3, DroneState{Vec3(1, 1, 1), Vec3(0, 1, 0)}));
  const msg::Negotiation back = ThroughCdr<msg::NegotiationPubSubType>(m);
  NegotiationData d;
  std::string why;
  ASSERT_TRUE(FromNegotiation(back, 6, 2, 4, 11, &d, &why)) << why;
  EXPECT_EQ(d.seq, 3u);
  EXPECT_EQ(d.round, 2u);
  EXPECT_EQ(d.action, msg::ACTION_ITERATE);
  EXPECT_EQ(d.request.relaxation, 0.02);
  EXPECT_FALSE(d.request.check);
  ASSERT_EQ(d.states.size(), 1u);
  EXPECT_EQ(d.states[0].first, 3);
  EXPECT_EQ(d.states[0].second.v_world, Vec3(0, 1, 0));
  ASSERT_EQ(d.lists.size(), 2u);
  EXPECT_EQ(d.lists[0].first, 2);
  ASSERT_EQ(d.lists[0].second.size(), 2u);
  EXPECT_EQ(d.lists[0].second[0].id, 1);
  EXPECT_EQ(*d.lists[0].second[0].p_world, p1);
  EXPECT_EQ(*d.lists[0].second[1].p_world, p5);
  EXPECT_EQ(d.lists[1].second[0].p_world, d.lists[0].second[1].p_world);  // one copy of 5's
  // A gap check is a round whose request says so.
  msg::Negotiation check = back;
  check.action(msg::ACTION_CHECK);
  NegotiationData dc;
  ASSERT_TRUE(FromNegotiation(check, 6, 2, 4, 11, &dc, &why)) << why;
  EXPECT_TRUE(dc.request.check);
  EXPECT_EQ(dc.lists.size(), 2u);
  // Commands made ahead of the stop are asked for by a round played only (not a check: the plans
  // stay as they are).
  EXPECT_FALSE(d.commit_ahead);
  msg::Negotiation ahead = back;
  ahead.commit_ahead(true);
  NegotiationData da;
  ASSERT_TRUE(FromNegotiation(ThroughCdr<msg::NegotiationPubSubType>(ahead), 6, 2, 4, 11, &da, &why)) << why;
  EXPECT_TRUE(da.commit_ahead);
  ahead.action(msg::ACTION_CHECK);
  ASSERT_TRUE(FromNegotiation(ahead, 6, 2, 4, 11, &da, &why)) << why;
  EXPECT_FALSE(da.commit_ahead);

  auto refused = [&](msg::Negotiation bad, const char* what) {
    EXPECT_FALSE(FromNegotiation(bad, 6, 2, 4, 11, &d, &why)) << what;
  };
  msg::Negotiation bad = back;
  bad.states()[0].drone(4);
  refused(bad, "a state of a drone another process hosts");
  bad = back;
  bad.neighbours()[0].drone(0);
  refused(bad, "a list for a drone another process hosts");
  bad = back;
  bad.neighbours()[0].slots()[1] = 7;
  refused(bad, "a slot naming no prediction");
  bad = back;
  bad.neighbours()[0].ids()[0] = 2;
  refused(bad, "a drone its own neighbour");
  bad = back;
  bad.neighbours()[0].ids()[0] = 6;
  refused(bad, "a neighbour out of range");
  bad = back;
  bad.neighbours()[0].slots().pop_back();
  refused(bad, "a list without a slot each");
  bad = back;
  bad.predictions()[0].p_world().push_back(0.0);  // 34 values: 11 points and one over
  refused(bad, "a prediction that is not whole points");
  bad = back;
  bad.predictions()[0].p_world().resize(bad.predictions()[0].p_world().size() - 3);
  refused(bad, "a prediction of the wrong length");
  bad = back;
  bad.predictions()[1].p_world()[3 * 3 + 2] = kNaN;  // point 3's z
  refused(bad, "a prediction that is not finite");
  bad = back;
  bad.states()[0].v_world().x(kInf);
  refused(bad, "a state that is not finite");
  bad = back;
  bad.action(static_cast<msg::Action>(11));
  refused(bad, "no action");
  bad = back;
  bad.neighbours().push_back(bad.neighbours()[0]);
  refused(bad, "two lists of one drone");
  // The stop of a failed joint iteration may carry the diverged predictions.
  msg::Negotiation stop = back;
  stop.action(msg::ACTION_STOP);
  stop.joint_failed(true);
  stop.predictions()[1].p_world()[3 * 3 + 2] = kNaN;
  EXPECT_TRUE(FromNegotiation(stop, 6, 2, 4, 11, &d, &why)) << why;
}

}  // namespace
}  // namespace dronegame::dds

namespace dronegame::dds {
namespace {

TEST(Convert, StatusAndProgressRoundTrip) {
  const std::vector<int> ids = {3, 4, 5};
  const msg::Status st = ThroughCdr<msg::StatusPubSubType>(ToStatus("run-7", "0123456789abcdef", "planner-1", "planner", ids, true, false, "ok"));
  EXPECT_EQ(st.run(), "run-7");
  EXPECT_EQ(st.config(), "0123456789abcdef");
  EXPECT_EQ(st.participant(), "planner-1");
  EXPECT_EQ(st.role(), "planner");
  EXPECT_EQ(st.drones(), (std::vector<int32_t>{3, 4, 5}));
  EXPECT_TRUE(st.ready());
  EXPECT_FALSE(st.done());
  EXPECT_EQ(st.message(), "ok");
  const ProgressData p{12, 1.2, 40.0, 6, 2, 1};
  ProgressData back;
  std::string why;
  ASSERT_TRUE(FromMsg(ThroughCdr<msg::ProgressPubSubType>(ToMsg(p)), 6, &back, &why)) << why;
  EXPECT_EQ(back.seq, 12u);
  EXPECT_EQ(back.t_s, 1.2);
  EXPECT_EQ(back.passed, 2);
  EXPECT_EQ(back.lost, 1);
  EXPECT_FALSE(FromMsg(ToMsg(p), 5, &back, &why));  // another run's drone count
  ProgressData bad = p;
  bad.passed = 7;
  EXPECT_FALSE(FromMsg(ToMsg(bad), 6, &back, &why));
  bad = p;
  bad.t_s = kNaN;
  EXPECT_FALSE(FromMsg(ToMsg(bad), 6, &back, &why));
}

Received<msg::Status> StatusFrom(const std::string& name, unsigned char who,
                                 const std::string& run = "run-1", const std::string& config = "cfg-1") {
  Received<msg::Status> r;
  r.data = ToStatus(run, config, name, "x", {}, true, false, "");
  r.sender.fill(0);
  r.sender[11] = who;
  return r;
}

TEST(RunMembers, BindsEachNameToTheFirstParticipantAndChecksWhoHostsADrone) {
  const Layout layout{6, 3};  // planner-0 hosts 0..2, planner-1 3..5
  RunMembers m(layout, "run-1", "cfg-1");
  std::string why;
  EXPECT_TRUE(m.Learn(StatusFrom("world", 1), &why));
  EXPECT_TRUE(m.Learn(StatusFrom("planner-0", 2), &why));
  EXPECT_TRUE(m.Learn(StatusFrom("planner-1", 3), &why));
  EXPECT_TRUE(m.Learn(StatusFrom("planner-1", 3), &why));  // again: fine
  EXPECT_FALSE(m.Learn(StatusFrom("planner-1", 9), &why));  // a second participant claims it
  EXPECT_NE(why.find("claims to be planner-1"), std::string::npos);
  EXPECT_FALSE(m.Learn(StatusFrom("planner-2", 4), &why));  // no such process in this run
  EXPECT_FALSE(m.Learn(StatusFrom("monitor", 2), &why));    // planner-0 is not the monitor
  EXPECT_FALSE(m.Learn(StatusFrom("monitor", 6, "run-2"), &why));  // a process of another run
  EXPECT_NE(why.find("of another run"), std::string::npos);
  EXPECT_NE(m.Refused("monitor").find("of another run"), std::string::npos) << "kept for the barrier's message";
  // A member of this run started from another config (a probe: a host with another beta0 ran
  // to "complete" with other trajectories): refused, and why kept for the barrier's message.
  EXPECT_FALSE(m.Learn(StatusFrom("monitor", 7, "run-1", "cfg-2"), &why));
  EXPECT_NE(why.find("'monitor' runs another config (its resolved config's hash cfg-2, this process's cfg-1)"),
            std::string::npos) << why;
  EXPECT_EQ(m.Refused("monitor"), why);
  EXPECT_EQ(m.Refused("world"), "") << "bound: nothing refused";
  EXPECT_FALSE(m.All());
  EXPECT_TRUE(m.Learn(StatusFrom("monitor", 5), &why));
  EXPECT_EQ(m.Refused("monitor"), "") << "bound at last: the impostors' refusals are no longer why it is missing";
  EXPECT_TRUE(m.All());
  const ParticipantKey p0 = StatusFrom("", 2).sender, p1 = StatusFrom("", 3).sender,
                       stranger = StatusFrom("", 9).sender;
  EXPECT_TRUE(m.Hosts(p0, 2));
  EXPECT_FALSE(m.Hosts(p0, 3));  // an answer for a drone another process owns
  EXPECT_TRUE(m.Hosts(p1, 3));
  EXPECT_FALSE(m.Hosts(stranger, 3));
  EXPECT_FALSE(m.Hosts(p1, 6));
  EXPECT_TRUE(m.Is(StatusFrom("", 1).sender, kWorldName));
  EXPECT_FALSE(m.Is(p0, kWorldName));
  EXPECT_EQ(m.Describe(p1), "planner-1");
  EXPECT_NE(m.Describe(stranger).find("no member of this run"), std::string::npos);
}

TEST(SampleGate, CountsEveryDropAndLogsEachReasonOnce) {
  SampleGate gate("test");
  testing::internal::CaptureStderr();
  gate.Drop("t", "planner-3", "bad size");
  gate.Drop("t", "planner-3", "bad size");
  gate.Drop("t", "planner-4", "bad size");
  const std::string log = testing::internal::GetCapturedStderr();
  EXPECT_EQ(gate.dropped(), 3u);
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 2);
  EXPECT_NE(log.find("from planner-4: bad size"), std::string::npos);
}

TEST(Convert, PredictionsHeldAlreadyAreSentAsReferencesWithinAStep) {
  // Drone 2 of a 6-drone run ([2, 4) in this process) sees 1 and 5; two rounds of step 3, where
  // only 5 moved between them, then a round of step 4.
  std::vector<Vec3> p1 = Line(11, 1.0), p5 = Line(11, 5.0);
  std::vector<std::vector<OpponentView>> lists(6);
  lists[2] = {{1, &p1}, {5, &p5}};
  const std::vector<int> ours = {2};
  HeldPredictions world, planner;
  auto round = [&](std::uint64_t seq, int expect_sent) {
    msg::Negotiation m;
    m.seq(seq);
    m.action(msg::ACTION_ITERATE);
    EXPECT_EQ(AppendLists(ours, lists, &m, &world), expect_sent);
    const msg::Negotiation back = ThroughCdr<msg::NegotiationPubSubType>(m);
    NegotiationData d;
    std::string why;
    EXPECT_TRUE(FromNegotiation(back, 6, 2, 4, 11, &d, &why, 0, &planner)) << why;
    EXPECT_EQ(*d.lists.at(0).second.at(0).p_world, p1);
    EXPECT_EQ(*d.lists.at(0).second.at(1).p_world, p5);
    return back;
  };
  round(3, 2);
  p5[4].z() += 1e-12;  // 5 moved (by any amount): sent again; 1 is a reference
  const msg::Negotiation second = round(3, 1);
  EXPECT_TRUE(second.predictions()[0].p_world().empty());
  EXPECT_EQ(second.predictions()[1].p_world().size(), 3u * 11u);
  round(3, 0);
  round(4, 2);  // a new step: nothing held
  // A reference to a prediction not held (another step's, or never sent) is refused, and what is
  // held stays as it was.
  msg::Negotiation bad = second;
  bad.seq(5);
  NegotiationData d;
  std::string why;
  EXPECT_FALSE(FromNegotiation(bad, 6, 2, 4, 11, &d, &why, 0, &planner));
  EXPECT_EQ(planner.seq, 4u);
  HeldPredictions none;
  EXPECT_FALSE(FromNegotiation(second, 6, 2, 4, 11, &d, &why, 0, &none));
  EXPECT_FALSE(FromNegotiation(second, 6, 2, 4, 11, &d, &why));  // without a record: no reference
}

TEST(BegunAtStop, HoldsExactlyWhenThePlannersBeganFromTheWorldsStatesWithTheDronesThatFly) {
  // Drones 0..2 of one process; 0 and 1 began (a roll-out of 3 points each), 2 did not.
  std::vector<NextBegin> next(3);
  const std::vector<DroneState> states = {{Vec3(0, 0, 1), Vec3(1, 0, 0)}, {Vec3(1, 2, 1), Vec3(0, -1, 0)}, {}};
  for (int i = 0; i < 2; ++i) {
    next[i].prediction.assign(3, Vec3::Zero());
    next[i].state = states[i];
  }
  std::vector<bool> plays = {true, true, false};
  auto holds = [&] { return BegunAtStop(0, 3, next, 3, states, plays); };
  EXPECT_TRUE(holds());
  // The planner's state differs in its last bit (another plant, another compiler's rounding).
  next[1].state.v_world.y() = std::nextafter(next[1].state.v_world.y(), 1.0);
  EXPECT_FALSE(holds());
  next[1].state.v_world.y() = std::nextafter(next[1].state.v_world.y(), -1.0);
  EXPECT_TRUE(holds());
  next[0].state.p_world.x() = -0.0;  // equal to 0.0 as a number, not as the state computed
  EXPECT_FALSE(holds());
  next[0].state.p_world.x() = 0.0;
  // A drone that flies now but did not begin, or one that began and does not fly (lost).
  plays[2] = true;
  EXPECT_FALSE(holds());
  plays[2] = false;
  plays[0] = false;
  EXPECT_FALSE(holds());
  plays[0] = true;
  next[0].prediction.assign(2, Vec3::Zero());  // a roll-out of the wrong length is none
  EXPECT_FALSE(holds());
}

}  // namespace
}  // namespace dronegame::dds
