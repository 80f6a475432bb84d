#include "world_shell.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <set>
#include <thread>

#include "dronegame/dds/convert.h"
#include "dronegame/io/json.h"
#include "dronegame/io/output_sinks.h"

namespace dronegame {

using namespace dds;

namespace {
// The frame writer's own blocking (configs/dds/qos.xml max_blocking_time), kept by WriteWithin
// when Fast DDS refuses a write early.
constexpr double kFrameWriteWithin_s = 30.0;
// How long a member refused for another config is waited for before the barrier gives up (it
// may be started again from the right one meanwhile).
constexpr double kRefusedFor_s = 5.0;

void Log(const char* fmt, auto... args) {
  std::fprintf(stdout, fmt, args...);
  std::fputc('\n', stdout);
  std::fflush(stdout);
}
}  // namespace

WorldShell::WorldShell(Node& node, const Config& config, const Scenario& scenario,
                       DdsPlannerPool& pool, RunMembers& members, SampleGate& gate,
                       Clock::time_point started)
    : node_(node),
      config_(config),
      scenario_(scenario),
      layout_{static_cast<int>(scenario.drones.size()), config.swarm.drones_per_process},
      pool_(pool),
      members_(members),
      gate_(gate),
      status_in_(node, kStatusTopic, kStatusReader),
      status_out_(node, kStatusTopic, kStatusWriter),
      frame_out_(node, kFrameTopic, kFrameWriter),
      progress_out_(node, kProgressTopic, kProgressWriter),
      started_(started) {
  for (const DroneSetup& d : scenario.drones) initial_side_.push_back(d.initial.p_world[d.plane_axis] < 0.0);
  Status(false, false, "starting");  // who the world is, for the others (members.h)
}

void WorldShell::Status(bool ready, bool done, const std::string& message) {
  msg::Status st = ToStatus(members_.run(), members_.config(), kWorldName, "world", {}, ready, done, message);
  status_out_.Write(st);
}

void WorldShell::AwaitEnds(double normal_s, double stopped_s) {
  // `end` went out best effort (configs/dds/qos.xml): each planner process that is still in the
  // run confirms it with its last Status (done). Without it a lost `end` would leave a planner
  // waiting for a world that is gone. A process declared lost may still run (frozen for a
  // while, or slow): it is told again too, for at most kLostEnd_s, but not waited for.
  constexpr double kLostEnd_s = 1.0;
  std::set<std::string> waiting, lost;
  for (int p = 0; p < layout_.processes(); ++p) {
    (pool_.ProcessGone(p) ? lost : waiting).insert(PlannerName(p));
  }
  // (stopped_s from the start once a stop is requested, also one that comes while it waits)
  const auto normal = After(normal_s), stopped = After(stopped_s), lost_until = After(kLostEnd_s);
  const auto deadline = [&] { return StopRequested() ? stopped : normal; };
  const auto more = [&] {
    return !waiting.empty() || (!lost.empty() && !StopRequested() && Clock::now() < lost_until);
  };
  auto resend = After(0.2);
  while (more() && Clock::now() < deadline()) {
    Received<msg::Status> st;
    if (status_in_.Take(&st, std::min({deadline(), resend, lost.empty() ? resend : lost_until}))) {
      if (st.data.done() && members_.Is(st.sender, st.data.participant())) {
        waiting.erase(st.data.participant());
        lost.erase(st.data.participant());
      }
    }
    if (!more() || Clock::now() < resend) continue;
    // An `end` lost for good (nothing repairs a best-effort sample): say it again.
    for (int p = 0; p < layout_.processes(); ++p) {
      if (waiting.count(PlannerName(p)) || lost.count(PlannerName(p))) pool_.EndProcess(p);
    }
    resend = After(0.2);
  }
  if (!waiting.empty()) {
    Log("world: %d planner processes did not confirm the end within %g s (first: %s)",
        static_cast<int>(waiting.size()), StopRequested() ? stopped_s : normal_s, waiting.begin()->c_str());
  }
}

void WorldShell::NoteStrangers() {
  pool_.NoteStrangers(&strangers_, node_);
  strangers_.Note(frame_out_, members_, node_);
}

WorldCounters WorldShell::Counters() const {
  WorldCounters c = pool_.counters();
  c.samples_dropped = gate_.dropped();
  c.startup_s = startup_s_;
  return c;
}

std::string WorldShell::AwaitReadiness() {
  std::set<std::string> expected{kMonitorName};
  for (int p = 0; p < layout_.processes(); ++p) expected.insert(PlannerName(p));
  std::set<std::string> ready;
  // (from the world's start, not from here: its wait for the members came first, world_main.cc)
  const auto deadline =
      started_ + std::chrono::duration_cast<Clock::duration>(Seconds(config_.swarm.startup_timeout_s));
  auto last_log = Clock::now();
  std::string failure;
  // Since when a member of this run has been refused for another config (Misconfigured): it
  // cannot become ready, so the barrier gives up kRefusedFor_s later instead of at
  // startup_timeout_s (120 s by default; a host started from another config was refused by
  // name within 0.2 s).
  constexpr Clock::time_point kNever = Clock::time_point::max();
  Clock::time_point refused_since = kNever;
  for (;;) {
    Received<msg::Status> st;
    while (status_in_.TryTake(&st)) {
      std::string why;
      if (!members_.Learn(st, &why)) {
        gate_.Drop(kStatusTopic, ToString(st.sender), why);
        continue;
      }
      if (st.data.ready() && expected.count(st.data.participant())) ready.insert(st.data.participant());
    }
    std::string unmatched;
    const int frame = members_.MatchedMembers(frame_out_.matched_participants(), {kMonitorName});
    const bool matched = pool_.Matched(&unmatched) && frame == 1;
    if (ready.size() == expected.size() && matched) {
      NoteStrangers();
      Log("world: all %d participants ready and matched", static_cast<int>(expected.size()));
      startup_s_ = Seconds(Clock::now() - started_).count();
      Status(true, false, "running");
      return "";
    }
    if (StopRequested()) return "stopped";
    bool misconfigured = false;
    for (const std::string& e : expected) {
      // (a refused participant no longer heard from, an earlier process's, is not held against
      // the member, which may still come)
      const auto by = members_.Misconfigured(e);
      misconfigured = misconfigured || (by && !node_.SilentSince(*by));
    }
    if (!misconfigured) refused_since = kNever;
    else if (refused_since == kNever) refused_since = Clock::now();
    const bool refused_out = refused_since != kNever && Clock::now() - refused_since >
                                                            std::chrono::duration_cast<Clock::duration>(Seconds(kRefusedFor_s));
    if (Clock::now() > deadline || refused_out) {
      // Those never heard from first: a member that announced itself and waits for the others
      // (the monitor waits for every planner) is not the cause.
      std::string silent, waiting, refused;
      int silent_count = 0, waiting_count = 0, refused_count = 0;
      int unauthenticated = 0;  // of the silent, those DDS Security never authenticated
      const auto add = [](std::string* list, int* count, const std::string& e) {
        if ((*count)++ < 20) *list += (list->empty() ? "" : ", ") + e;
      };
      for (const std::string& e : expected) {
        if (ready.count(e)) continue;
        if (members_.Knows(e)) add(&waiting, &waiting_count, e);
        else if (const std::string why = members_.Refused(e); !why.empty()) add(&refused, &refused_count, why);
        else {
          add(&silent, &silent_count, e);
          if (!node_.Authenticated(e)) ++unauthenticated;
        }
      }
      const auto all = [](std::string list, int count) {
        return count > 20 ? list + ", ... (" + std::to_string(count) + " in all)" : list;
      };
      std::string missing;
      if (refused_count) missing = "refused: " + all(refused, refused_count);
      if (silent_count) {
        missing += (missing.empty() ? "not ready: " : "; not ready: ") + all(silent, silent_count) + " (never heard from)";
        if (node_.discovered() == 0) missing += kNobodyDiscovered;
        // (DDS Security: a member whose material is not of this run's CA, or has expired, is never
        // authenticated, and Fast DDS 2.9 logs nothing of it)
        if (unauthenticated > 0) {
          missing += " (" + std::to_string(unauthenticated) + " of them never authenticated: does its host have this "
                     "run's ca.pem, governance and its own participants' material, made for this domain and not expired?)";
        } else if (config_.swarm.security) {
          missing += " (authenticated, but no Status of theirs arrived)";
        }
      }
      if (waiting_count) {
        missing += (missing.empty() ? "not ready: " : "; announced but not ready: ") + all(waiting, waiting_count);
      }
      char when[96];
      std::snprintf(when, sizeof when, "%.2f s after the world's start (swarm.startup_timeout_s %s)",
                    Seconds(Clock::now() - started_).count(), FormatDouble(config_.swarm.startup_timeout_s).c_str());
      failure = std::string(refused_out ? "readiness barrier given up (a member refused for another config for " +
                                              FormatDouble(kRefusedFor_s) + " s) "
                                        : "readiness barrier timed out ") +
                when + ": " + (!missing.empty() ? missing
                                           : "all ready but not all matched (" + unmatched + ", frame " +
                                                 std::to_string(frame) + "/1)");
      std::fprintf(stderr, "world: %s\n", failure.c_str());
      // The planner processes that are ready wait for the world's first message: `end` lets
      // them exit now (they waited startup_timeout_s and more, holding their ports, so that a
      // host's planners could not be started again meanwhile).
      // (best effort, as the run's own end: said again for half a second)
      for (int i = 0; i < 5; ++i) {
        pool_.End(0);
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
      Status(false, true, failure);
      status_out_.Flush(2.0);
      return failure;
    }
    if (Clock::now() - last_log > std::chrono::seconds(5)) {
      Log("world: waiting, %d of %d participants ready", static_cast<int>(ready.size()),
          static_cast<int>(expected.size()));
      last_log = Clock::now();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

void WorldShell::WriteFrame(msg::Frame& f, int step) {
  try {
    if (frame_out_.WriteWithin(f, kFrameWriteWithin_s) && !frame_rewritten_) {
      frame_rewritten_ = true;
      Log("world: a frame write was refused at once (Fast DDS, its writer momentarily without matched readers) and made "
          "again at step %d (said once)", step);
    }
  } catch (const DdsError& e) {
    // The frame writer keeps every frame until the monitor acknowledges it (configs/dds/qos.xml):
    // a write fails when the monitor stopped taking them, paused or gone past its participant's
    // lease, or for the writer's 30 s of blocking.
    throw DdsError(std::string(e.what()) + " at step " + std::to_string(step) +
                   ": most likely the monitor stopped taking frames (paused or gone: no acknowledgement within "
                   "the frame writer's 30 s, or its participant's lease expired)");
  }
}

void WorldShell::OnStep(const StepView& v) {
  // The fault model's counters also when it is off (all zero, a link class per ordered pair of
  // groups), as the in-process run's summary has them.
  StepView with_comm = v;
  if (!with_comm.comm) with_comm.comm = &loop_->medium().stats();
  msg::Frame f = ToFrame(with_comm, loop_->medium().active(), Counters(),
                         IsPlanStep(config_.monitor.plans_every_s, config_.control.period_s, v.step));
  WriteFrame(f, v.step);
  for (const LostDrone& d : v.lost_now) {
    Log("world: step %d: drone %d (%s) declared lost: %s", v.step, d.drone, d.participant.c_str(),
        d.reason.c_str());
  }
}

void WorldShell::Progress() {
  ProgressData p;
  p.seq = static_cast<std::uint64_t>(loop_->step());
  p.t_s = loop_->time_s();
  p.duration_s = config_.sim.duration_s;
  p.drones = static_cast<int>(scenario_.drones.size());
  for (std::size_t i = 0; i < scenario_.drones.size(); ++i) {
    const DroneSetup& d = scenario_.drones[i];
    p.passed += (loop_->states()[i].p_world[d.plane_axis] < 0.0) != initial_side_[i];
    p.lost += loop_->lost_flags()[i];
  }
  msg::Progress m = ToMsg(p);
  progress_out_.Write(m);
}

std::string WorldShell::MonitorGone() const {
  const auto key = members_.KeyOf(kMonitorName);
  // (given up for its lease only: a monitor that ended, its outputs failed or stopped by a
  // signal, is the launcher's to name, with its own exit code; started by hand, it said why)
  if (!key || !node_.Dropped(*key)) return "";
  return "the monitor is gone at step " + std::to_string(loop_->step()) +
         " (DDS gave up its participant: nothing heard from it for its lease): nothing records the run; stopped";
}

void WorldShell::End(bool complete) {
  NoteStrangers();  // those that matched ours during the run
  // The state the last period led to closes the monitor's last interval.
  msg::Frame f = ToFinalFrame(loop_->step(), loop_->time_s(), loop_->states(), loop_->medium().active(),
                              loop_->medium().stats(), Counters());
  WriteFrame(f, loop_->step());
  Progress();
  pool_.End(loop_->step());
  // Stopped (also during these waits), the world ends within 3 + 0.5 + 1 s of the launcher's 8.
  FlushUnlessStopped(frame_out_, 10.0, 3.0, "world: the final frame");
  AwaitEnds(5.0, 0.5);
  Status(true, true, complete ? "complete" : "stopped");
  FlushUnlessStopped(status_out_, 2.0, 1.0, "world: the last Status");
}

}  // namespace dronegame
