// dronegame-world: owns the clock of a distributed run (docs/distributed.md): core's control
// loop (control_loop.h) with the planner processes behind the DDS pool (dds/planner_pool.h), and
// the world's own DDS side (world_shell.h). Exit code: 0 complete; 4 complete, but a drone was
// lost other than by the fault model (a planner process lost, or a plan that could not be
// flown); 1 stopped by a signal; 3 failure (the readiness barrier not met, a DDS error such as
// a frame write blocked for 30 s); from RunChild: 2 bad input, 5 an output could not be
// written.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "dronegame/core/control_loop.h"
#include "dronegame/core/scenario.h"
#include "dronegame/dds/members.h"
#include "dronegame/dds/planner_pool.h"
#include "dronegame/dds/protocol.h"
#include "dronegame/io/config.h"
#include "world_shell.h"

namespace dronegame {
namespace {

/// Waits until the participants of every member (the planner processes, the monitor) are
/// discovered (secured: authenticated), or `wait_s` after `started`, logging the progress every
/// 5 s and the outcome; the world makes its endpoints after it. Each peer then learns them as
/// they are made, not as a late joiner whose announcements the world repairs reader by reader:
/// Fast DDS 2.9 sends each repair's heartbeat to every matched reader, and at 100 planner
/// processes their answers (43-70 k) overflowed the world's discovery socket and took 3-4 s of
/// the startup (docs/performance.md, "The startup's heartbeat storm"). The bound, min(10 s, half
/// of swarm.startup_timeout_s), keeps a run started by hand, its planners first, working: they
/// wait startup_timeout_s from their own start for the world's endpoints. Secured it is as long
/// as the launcher's waves may take and 20 s more (SecuredDiscoveryWait: 20 s up to 25 planner
/// processes, 50 s at 100), at most half of startup_timeout_s: endpoints made before the last
/// wave is authenticated were a storm of key exchanges again.
void AwaitMembers(const dds::Node& node, const dds::Layout& layout, dds::Clock::time_point started, double wait_s) {
  std::vector<std::string> names{dds::kMonitorName};
  for (int p = 0; p < layout.processes(); ++p) names.push_back(dds::PlannerName(p));
  const auto wait_until = started + std::chrono::duration_cast<dds::Clock::duration>(dds::Seconds(wait_s));
  const auto since_start = [&] { return dds::Seconds(dds::Clock::now() - started).count(); };
  std::vector<std::string> missing;
  for (;;) {
    missing = node.AwaitNames(names, std::min(wait_until, dds::After(5.0)), [] { return dds::StopRequested(); });
    if (missing.empty() || dds::StopRequested() || dds::Clock::now() >= wait_until) break;
    std::printf("world: %d of %d members discovered after %.1f s (waiting for %s%s)\n",
                static_cast<int>(names.size() - missing.size()), static_cast<int>(names.size()), since_start(),
                missing.front().c_str(), missing.size() > 1 ? " and others" : "");
    std::fflush(stdout);
  }
  if (dds::StopRequested()) return;
  if (missing.empty()) {
    std::printf("world: all %d members discovered after %.2f s\n", static_cast<int>(names.size()), since_start());
  } else {
    std::printf("world: %d of %d members not discovered within %g s (first: %s); making the endpoints without them\n",
                static_cast<int>(missing.size()), static_cast<int>(names.size()), wait_s, missing.front().c_str());
  }
  std::fflush(stdout);
}

int Main(const dds::ChildArgs& args) {
  const auto started = dds::Clock::now();
  const Config config = LoadConfig(args.config, {});
  dds::CheckSecurityMatches(config.swarm.security, args, dds::kWorldName);
  const Scenario scenario = MakeScenario(config.scenario, config.game);
  const dds::Layout layout{static_cast<int>(scenario.drones.size()), config.swarm.drones_per_process};
  dds::Node node({args.domain, args.profile, dds::kWorldName, args.ParticipantId(dds::kWorldParticipantId), args.hubs, args.security});
  dds::SampleGate gate(dds::kWorldName);
  dds::RunMembers members(layout, args.run, ConfigHash(config));
  AwaitMembers(node, layout, started,
               std::min(config.swarm.security ? dds::SecuredDiscoveryWait(layout.processes()) : 10.0,
                        0.5 * config.swarm.startup_timeout_s));
  if (dds::StopRequested()) return 1;
  dds::DdsPlannerPool pool(node, layout, config.game.steps() + 1,
                           PredictionPoints(config.control, config.game),
                           SubstepsPerPeriod(config.control, config.game), config.control.period_s,
                           config.swarm.planner_timeout_s, &members, &gate);
  WorldShell shell(node, config, scenario, pool, members, gate, started);
  ControlLoop loop(scenario, config.game, config.solver, config.control, config.sim, config.comm, &pool);
  shell.Attach(&loop);
  // Without the fault model each planner observes its drones' true states, which it can compute
  // itself from its commands: it begins each next period at the stop (one round trip less), and
  // where the stop usually asks for nothing but the plans, the planners make them ahead with
  // their answers and the stop needs no message (another round trip less).
  if (!loop.medium().active()) pool.ChainBegins(loop.steps(), loop.schedule().StopUsuallyBare());
  if (!shell.AwaitReadiness().empty()) return dds::StopRequested() ? 1 : 3;
  const auto t0 = dds::Clock::now();
  std::string monitor_gone;
  try {
    while (!loop.done() && !dds::StopRequested() && monitor_gone.empty()) {
      loop.Step(&shell);
      shell.Progress();
      monitor_gone = shell.MonitorGone();
    }
  } catch (const dds::Stopped&) {
    // A signal cut a wait short: the run ends at the last whole period.
  }
  // (the planners are told the run ended, End, also when the monitor is gone: nothing would
  // record the periods computed on; started by hand, the world went on and exited 0)
  shell.End(loop.done() && monitor_gone.empty());
  std::printf("world: %s after %d of %d steps, %.2f s wall\n", loop.done() && monitor_gone.empty() ? "complete" : "stopped",
              loop.step(), loop.steps(), dds::Seconds(dds::Clock::now() - t0).count());
  int code = 0;
  if (!monitor_gone.empty()) {
    std::fprintf(stderr, "world: %s\n", monitor_gone.c_str());
    code = 3;
  } else if (!loop.done()) {
    code = 1;
  } else {
    // Complete, but a drone was lost on the way (a planner process lost, or a plan that could
    // not be flown; not a crash of the fault model): exit 4.
    for (const LostDrone& d : loop.lost()) {
      if (!d.by_fault_model) code = 4;
    }
  }
  // The final frame and the last Status flushed, every `end` confirmed or waited out (End): no
  // DDS teardown (protocol.h).
  dds::EndWithoutTeardown(node, code);
  return code;
}

}  // namespace
}  // namespace dronegame

int main(int argc, char** argv) {
  return dronegame::dds::RunChild("world", dronegame::Main, argc, argv, dronegame::dds::ChildRole::kWorld);
}
