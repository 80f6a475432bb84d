// A foreign participant for tests/dist_foreign_test.sh: joins a run's DDS domain and, for a few
// seconds, publishes well-formed samples on the run's topics as if it were one of the run's
// processes (commands and trajectories of drone 0, negotiations to planner process 0, frames to
// the monitor). A run must drop and count every one of them and write what it writes alone.
//   rogue_participant DOMAIN PROFILE_XML SECONDS DRONES POINTS PERIOD_STEPS
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

#include "dronegame/dds/convert.h"
#include "dronegame/dds/protocol.h"

using namespace dronegame;
using namespace dronegame::dds;

int main(int argc, char** argv) {
  if (argc != 7) {
    std::fprintf(stderr, "usage: rogue_participant DOMAIN PROFILE SECONDS DRONES POINTS PERIOD_STEPS\n");
    return 2;
  }
  const int domain = std::atoi(argv[1]);
  const double seconds = std::atof(argv[3]);
  const int drones = std::atoi(argv[4]), points = std::atoi(argv[5]), period = std::atoi(argv[6]);
  Node node({domain, argv[2], "rogue", -1});
  CommandWriter commands(node, kCommandTopic, kControlWriter);
  TrajectoryWriter trajectories(node, kTrajectoryTopic, kControlWriter);
  NegotiationWriter negotiation(node, NegotiationTopic(0), kControlWriter);
  FrameWriter frames(node, kFrameTopic, kFrameWriter);
  const auto end = After(seconds);
  long sent = 0;
  for (unsigned long long seq = 0; Clock::now() < end; ++seq) {
    Commitment c;
    c.a_world.assign(period, Vec3(3.0, 0.0, 0.0));
    c.p_world.assign(points, Vec3(0.0, 0.0, 1.0));
    for (unsigned long long s : {seq % 400, 0ull}) {
      msg::Command m = ToCommand(0, s, 0.0, c, 0.0, 0);
      commands.Write(m);
      RoundReport r;
      msg::Trajectory t = ToTrajectory(0, s, 0, r, c.p_world);
      trajectories.Write(t);
      sent += 2;
    }
    msg::Negotiation n;
    n.seq(seq);
    n.action(msg::ACTION_END);  // were it obeyed, planner-0 would quit
    negotiation.Write(n);
    std::vector<DroneState> states(drones, DroneState{Vec3::Zero(), Vec3::Zero()});
    msg::Frame f = ToFinalFrame(static_cast<int>(seq), 0.0, states, false, CommStats{}, WorldCounters{});
    frames.Write(f);
    sent += 2;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::printf("rogue: %ld samples sent\n", sent);
  return 0;
}
