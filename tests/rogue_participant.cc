// A foreign participant for tests/dist_foreign_test.sh: joins a run's DDS domain and, for SECONDS
// or until SIGTERM, publishes samples on every topic of the run as if it were one of its processes, well-
// formed and malformed in turn (NaN, 1e300, 7 accelerations, a 3-point plan, a one-point
// prediction, 50 empty predictions): a Status claiming to be planner-0 (and one of a process the run does not have),
// commands, trajectories and plans of drone 0, negotiations to every planner process, frames to
// the monitor, progress to the launcher. A run must drop every one of them and write what it
// writes alone.
//   rogue_participant DOMAIN PROFILE_XML SECONDS DRONES POINTS PERIOD_STEPS
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <memory>
#include <thread>
#include <vector>

#include "dronegame/dds/convert.h"
#include "dronegame/dds/protocol.h"

using namespace dronegame;
using namespace dronegame::dds;

namespace {
// SIGTERM: stop writing, report what was sent (an atomic: the handler may run on any of the
// process's threads, Fast DDS's included).
std::atomic<bool> g_stop{false};
}  // namespace

int main(int argc, char** argv) {
  std::signal(SIGTERM, [](int) { g_stop = true; });  // first: the test may stop it at any time
  if (argc != 7) {
    std::fprintf(stderr, "usage: rogue_participant DOMAIN PROFILE SECONDS DRONES POINTS PERIOD_STEPS\n");
    return 2;
  }
  const int domain = std::atoi(argv[1]);
  const double seconds = std::atof(argv[3]);
  const int drones = std::atoi(argv[4]), points = std::atoi(argv[5]), period = std::atoi(argv[6]);
  Node node({domain, argv[2], "rogue", -1});
  CommandsWriter commands(node, kCommandTopic, kControlWriter);
  TrajectoriesWriter trajectories(node, kTrajectoryTopic, kControlWriter);
  FrameWriter frames(node, kFrameTopic, kFrameWriter);
  TrajectoriesWriter plans(node, kPlanTopic, kFeedWriter);
  ProgressWriter progress(node, kProgressTopic, kProgressWriter);
  StatusWriter status(node, kStatusTopic, kStatusWriter);
  std::vector<std::unique_ptr<NegotiationWriter>> to_planners;
  for (int p = 0; p < drones; ++p) {
    to_planners.push_back(std::make_unique<NegotiationWriter>(node, NegotiationTopic(p), kControlWriter));
  }
  std::printf("ready\n");  // its writers exist: the test waits for this line
  std::fflush(stdout);
  const auto end = After(seconds);
  long sent = 0;
  for (unsigned long long seq = 0; Clock::now() < end && !g_stop; ++seq) {
    // Well-formed samples, then the malformed classes in turn: NaN, 1e300, wrong sizes.
    const double nan = std::nan("");
    const int variant = static_cast<int>(seq % 5);
    Commitment c;
    c.a_world.assign(variant == 3 ? 7 : period, Vec3(variant == 1 ? nan : variant == 2 ? 1e300 : 3.0, 0.0, 3.0));
    c.p_world.assign(variant == 4 ? 3 : points, Vec3(0.0, 0.0, variant == 1 ? nan : 1.0));
    // As planner process 0 would send them: drone 0's, in samples of process 0.
    for (unsigned long long s : {seq % 400, 0ull}) {
      msg::Commands m;
      m.process(0);
      m.items().push_back(ToCommand(0, s, 0.0, c, 0.0, 0));
      commands.Write(m);
      RoundReport r;
      msg::Trajectories t;
      t.process(0);
      t.items().push_back(ToTrajectory(0, s, 0, r, c.p_world));
      trajectories.Write(t);
      sent += 2;
    }
    msg::Negotiation n;
    n.seq(seq);
    n.action(msg::ACTION_END);  // were it obeyed, the planner would quit
    for (auto& w : to_planners) w->Write(n);
    // An iterate with a one-point prediction, and one with 50 empty predictions.
    msg::Negotiation it;
    it.seq(seq);
    it.action(msg::ACTION_ITERATE);
    msg::NeighbourList nl;
    nl.drone(0);
    nl.ids({1});
    nl.slots({0});
    it.neighbours().push_back(nl);
    msg::Prediction pr1;
    pr1.drone(1);
    pr1.p_world().resize(variant % 2 ? 3 : 0);  // x, y, z of one point, or none
    for (int k = 0; k < (variant % 2 ? 1 : 50); ++k) it.predictions().push_back(pr1);
    for (auto& w : to_planners) w->Write(it);
    msg::Trajectories plan;
    plan.process(0);
    plan.items().push_back(ToTrajectory(0, seq, 0, RoundReport{}, c.p_world));
    plans.Write(plan);
    msg::Progress pr = ToMsg(ProgressData{seq, 1e6, 1.0, drones, drones, drones});
    progress.Write(pr);
    for (const char* name : {"planner-0", "planner-99"}) {
      msg::Status st = ToStatus("", "", name, "planner", {}, true, true, "rogue");
      status.Write(st);
    }
    std::vector<DroneState> states(drones, DroneState{Vec3::Zero(), Vec3::Zero()});
    msg::Frame f = ToFinalFrame(static_cast<int>(seq), 0.0, states, false, CommStats{}, WorldCounters{});
    frames.Write(f);
    sent += 2;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::printf("rogue: %ld samples sent\n", sent);
  return 0;
}
