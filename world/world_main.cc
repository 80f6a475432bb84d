// dronegame-world: owns the clock of a distributed run (docs/distributed.md). A thin shell: the
// control loop is core's (control_loop.h), the planners are the planner processes behind the DDS
// pool (dds/planner_pool.h); this file waits for the run's participants, tells the monitor each
// period (a Frame) and the launcher the progress, and ends the run.

#include <chrono>
#include <cstdio>
#include <set>
#include <string>
#include <thread>

#include "dronegame/core/control_loop.h"
#include "dronegame/core/scenario.h"
#include "dronegame/dds/members.h"
#include "dronegame/dds/planner_pool.h"
#include "dronegame/dds/protocol.h"
#include "dronegame/io/config.h"
#include "dronegame/io/json.h"

namespace dronegame {
namespace {

using namespace dds;

void Log(const char* fmt, auto... args) {
  std::fprintf(stdout, fmt, args...);
  std::fputc('\n', stdout);
  std::fflush(stdout);
}

/// Tells the monitor each period and the launcher the progress.
class Announcer final : public StepObserver {
 public:
  Announcer(Node& node, const Config& config, const Scenario& scenario, const ControlLoop& loop,
            DdsPlannerPool& pool, SampleGate& gate)
      : config_(config), scenario_(scenario), loop_(loop), pool_(pool), gate_(gate),
        frame_out_(node, kFrameTopic, kFrameWriter),
        progress_out_(node, kProgressTopic, kProgressWriter) {
    for (const DroneSetup& d : scenario.drones) initial_side_.push_back(d.initial.p_world[d.plane_axis] < 0.0);
  }
  void OnStep(const StepView& v) override {
    frame_out_.Write(*Stamp(ToFrame(v, loop_.medium().active(), Counters())));
  }
  void Final() {
    msg::Frame f = ToFinalFrame(loop_.step(), loop_.time_s(), loop_.states(), loop_.medium().active(),
                                loop_.medium().stats(), Counters());
    frame_out_.Write(f);
  }
  void Progress() {
    msg::Progress p;
    p.seq(static_cast<unsigned long long>(loop_.step()));
    p.stamp_s(loop_.time_s());
    p.duration_s(config_.sim.duration_s);
    p.drones(static_cast<int>(scenario_.drones.size()));
    int passed = 0, lost = 0;
    for (std::size_t i = 0; i < scenario_.drones.size(); ++i) {
      const DroneSetup& d = scenario_.drones[i];
      passed += (loop_.states()[i].p_world[d.plane_axis] < 0.0) != initial_side_[i];
      lost += loop_.lost_flags()[i];
    }
    p.passed(passed);
    p.lost(lost);
    progress_out_.Write(p);
  }
  int frame_matches() const { return frame_out_.matched(); }
  void Flush() { frame_out_.Flush(10.0); }
  double startup_s = 0.0;

 private:
  msg::Frame* Stamp(msg::Frame f) {
    frame_ = std::move(f);
    return &frame_;
  }
  WorldCounters Counters() const {
    WorldCounters c = pool_.counters();
    c.samples_dropped = gate_.dropped();
    c.startup_s = startup_s;
    return c;
  }
  const Config& config_;
  const Scenario& scenario_;
  const ControlLoop& loop_;
  DdsPlannerPool& pool_;
  SampleGate& gate_;
  FrameWriter frame_out_;
  ProgressWriter progress_out_;
  std::vector<bool> initial_side_;
  msg::Frame frame_;
};

void PublishStatus(StatusWriter& out, bool ready, bool done, const std::string& message) {
  msg::Status st;
  st.participant(kWorldName);
  st.role("world");
  st.ready(ready);
  st.done(done);
  st.message(message);
  out.Write(st);
}

/// The readiness barrier: every planner process and the monitor said ready, and every endpoint
/// matched its peers. Returns "" or why not.
std::string AwaitReadiness(const Config& config, const Layout& layout, StatusReader& status_in,
                           const DdsPlannerPool& pool, const Announcer& announcer,
                           RunMembers* members, SampleGate* gate) {
  std::set<std::string> expected{kMonitorName};
  for (int p = 0; p < layout.processes(); ++p) expected.insert(PlannerName(p));
  std::set<std::string> ready;
  const auto deadline = After(config.swarm.startup_timeout_s);
  auto last_log = Clock::now();
  for (;;) {
    Received<msg::Status> st;
    while (status_in.TryTake(&st)) {
      std::string why;
      if (!members->Learn(st, &why)) {
        gate->Drop(kStatusTopic, ToString(st.sender), why);
        continue;
      }
      if (st.data.ready() && expected.count(st.data.participant())) ready.insert(st.data.participant());
    }
    std::string unmatched;
    const bool matched = pool.Matched(&unmatched) && announcer.frame_matches() >= 1;
    if (ready.size() == expected.size() && matched) {
      Log("world: all %d participants ready and matched", static_cast<int>(expected.size()));
      return "";
    }
    if (StopRequested()) return "stopped";
    if (Clock::now() > deadline) {
      std::string missing;
      int shown = 0, count = 0;
      for (const std::string& e : expected) {
        if (ready.count(e)) continue;
        ++count;
        if (shown++ < 20) missing += (missing.empty() ? "" : ", ") + e;
      }
      if (count > shown) missing += ", ... (" + std::to_string(count) + " in all)";
      return "readiness barrier timed out after " + FormatDouble(config.swarm.startup_timeout_s) +
             " s: " + (count ? "not ready: " + missing
                             : "all ready but not all matched (" + unmatched + ", frame " +
                                   std::to_string(announcer.frame_matches()) + "/1)");
    }
    if (Clock::now() - last_log > std::chrono::seconds(5)) {
      Log("world: waiting, %d of %d participants ready", static_cast<int>(ready.size()),
          static_cast<int>(expected.size()));
      last_log = Clock::now();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

/// Returns the exit code: 0 complete, 1 stopped by a signal, 3 failure.
int Main(const ChildArgs& args) {
  const auto started = Clock::now();
  const Config config = LoadConfig(args.config, {});
  const Scenario scenario = MakeScenario(config.scenario, config.game);
  const Layout layout{static_cast<int>(scenario.drones.size()), config.swarm.drones_per_process};
  Node node({args.domain, args.profile, kWorldName, kWorldParticipantId});
  SampleGate gate("world");
  RunMembers members(layout);
  DdsPlannerPool pool(node, layout, config.game.steps() + 1,
                      SubstepsPerPeriod(config.control, config.game), config.control.period_s,
                      config.swarm.planner_timeout_s, &members, &gate);
  StatusReader status_in(node, kStatusTopic, kStatusReader);
  StatusWriter status_out(node, kStatusTopic, kStatusWriter);
  PublishStatus(status_out, false, false, "starting");  // who the world is, for the others
  ControlLoop loop(scenario, config.game, config.solver, config.control, config.sim, config.comm, &pool);
  Announcer announcer(node, config, scenario, loop, pool, gate);

  const std::string not_ready = AwaitReadiness(config, layout, status_in, pool, announcer, &members, &gate);
  if (!not_ready.empty()) {
    if (StopRequested()) return 1;
    std::fprintf(stderr, "world: %s\n", not_ready.c_str());
    PublishStatus(status_out, false, true, not_ready);
    status_out.Flush(2.0);
    return 3;
  }
  announcer.startup_s = Seconds(Clock::now() - started).count();
  PublishStatus(status_out, true, false, "running");
  const auto t0 = Clock::now();
  while (!loop.done() && !StopRequested()) {
    const int s = loop.step();
    loop.Step(&announcer);
    for (const LostDrone& d : loop.lost()) {
      if (d.step == s) Log("world: step %d: drone %d (%s) declared lost: %s", s, d.drone, d.participant.c_str(), d.reason.c_str());
    }
    announcer.Progress();
  }
  // The state the last period led to closes the monitor's last interval.
  announcer.Final();
  announcer.Progress();
  pool.End(loop.step());
  announcer.Flush();
  pool.Flush(2.0);
  const bool complete = loop.done();
  PublishStatus(status_out, true, true, complete ? "complete" : "stopped");
  status_out.Flush(2.0);
  Log("world: %s after %d of %d steps, %.2f s wall", complete ? "complete" : "stopped", loop.step(),
      loop.steps(), Seconds(Clock::now() - t0).count());
  return complete ? 0 : 1;
}

}  // namespace
}  // namespace dronegame

int main(int argc, char** argv) {
  return dronegame::dds::RunChild("world", dronegame::Main, argc, argv, false);
}
