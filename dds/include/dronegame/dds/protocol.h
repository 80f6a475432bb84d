#pragma once
// What the processes of a distributed run agree on: topic names, profile names, who hosts which
// drone and the command line every child takes (conversions between core and message types:
// convert.h).
// The protocol itself (who sends what when) is described in docs/distributed.md.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "dronegame/core/types.h"
#include "dronegame/dds/convert.h"
#include "dronegame/dds/node.h"
#include "dronegamePubSubTypes.h"

namespace dronegame::dds {

// Topics.
inline const std::string kTrajectoryTopic = "dronegame/trajectory";  // planner -> world: Trajectories
inline const std::string kCommandTopic = "dronegame/command";        // planner -> world: Commands
inline const std::string kFrameTopic = "dronegame/frame";            // world -> monitor
inline const std::string kProgressTopic = "dronegame/progress";      // world -> launcher
inline const std::string kStatusTopic = "dronegame/status";          // world, monitor, planners -> each other, launcher
/// planner -> anyone (the monitor): each drone's committed plan, once per control period (one
/// Trajectories sample per planner process), best effort: a feed for observers, never used for decisions; its losses are what a lossy network
/// does to samples (the monitor measures them).
inline const std::string kPlanTopic = "dronegame/plan";
/// world -> planner process p: each process has a topic of its own, so a bundle of predictions
/// is delivered to the one process that needs it.
inline std::string NegotiationTopic(int process) {
  return "dronegame/negotiation/" + std::to_string(process);
}

/// The control topics (negotiation, trajectory, command) are best effort (configs/dds/qos.xml):
/// the lockstep protocol repairs them itself. The world writes a negotiation message again to a
/// process whose answer has not come within kResendAfter_s (or twice as long as processes took
/// lately to answer, Trajectories.answer_s, or a quarter of swarm.planner_timeout_s if that is
/// less), then after twice that,
/// and so on up to kResendMost_s (or that first wait) between repeats; a planner process answers a repeat of the
/// message it answered last, if it came after that answer went out, with the same sample, and
/// ignores an older one (planner_pool.h, docs/distributed.md "Repairs"). The first wait is the
/// 100 ms heartbeat period that revealed a loss to Fast DDS's reliable writers before.
inline constexpr double kResendAfter_s = 0.1;
inline constexpr double kResendMost_s = 1.6;

/// How much longer than swarm.startup_timeout_s the monitor and a planner process wait for the
/// members they need (their readiness): longer than the world's barrier, the monitor's shorter
/// than a planner's, so that the world names a member that never came, or, when the world itself
/// never came, the monitor does; never a planner that could name nobody.
inline constexpr double kMonitorReadinessGrace_s = 5.0;
inline constexpr double kPlannerReadinessGrace_s = 10.0;
static_assert(0.0 < kMonitorReadinessGrace_s && kMonitorReadinessGrace_s < kPlannerReadinessGrace_s,
              "the world ends a failed startup first, then the monitor, then a planner");

/// How long the monitor waits for the world's next frame before it fails the run (the world may
/// wait out a lost planner, swarm.planner_timeout_s, between two frames); the first frame may take
/// swarm.startup_timeout_s longer. The launcher fails a world or monitor stopped from outside
/// (SIGSTOP) 10 s beyond it.
inline double FrameTimeout(double planner_timeout_s) { return std::max(60.0, 4.0 * planner_timeout_s); }

/// What a readiness failure adds when a process discovered no other participant at all: most
/// often a profile that does not reach the others (the default one is loopback only).
inline constexpr const char kNobodyDiscovered[] =
    " (no other participant discovered at all: across hosts, --profile must be one for that network, as "
    "configs/dds/two-hosts.xml; the default profile reaches this host only)";

// QoS profiles of the writers and readers (configs/dds/qos.xml).
inline const std::string kControlWriter = "dronegame.control.writer";
inline const std::string kControlReader = "dronegame.control.reader";
inline const std::string kFrameWriter = "dronegame.frame.writer";
inline const std::string kFrameReader = "dronegame.frame.reader";
inline const std::string kStatusWriter = "dronegame.status.writer";
inline const std::string kStatusReader = "dronegame.status.reader";
inline const std::string kProgressWriter = "dronegame.progress.writer";
inline const std::string kProgressReader = "dronegame.progress.reader";
inline const std::string kFeedWriter = "dronegame.feed.writer";
inline const std::string kFeedReader = "dronegame.feed.reader";

// Typed endpoints.
// A planner process's trajectories (answers, plans) and commands go in one sample per message
// (msg::Trajectories, msg::Commands), never one per drone.
using TrajectoriesWriter = Writer<msg::Trajectories, msg::TrajectoriesPubSubType>;
using TrajectoriesReader = Reader<msg::Trajectories, msg::TrajectoriesPubSubType>;
using CommandsWriter = Writer<msg::Commands, msg::CommandsPubSubType>;
using CommandsReader = Reader<msg::Commands, msg::CommandsPubSubType>;
using NegotiationWriter = Writer<msg::Negotiation, msg::NegotiationPubSubType>;
using NegotiationReader = Reader<msg::Negotiation, msg::NegotiationPubSubType>;
using FrameWriter = Writer<msg::Frame, msg::FramePubSubType>;
using FrameReader = Reader<msg::Frame, msg::FramePubSubType>;
using ProgressWriter = Writer<msg::Progress, msg::ProgressPubSubType>;
using ProgressReader = Reader<msg::Progress, msg::ProgressPubSubType>;
using StatusWriter = Writer<msg::Status, msg::StatusPubSubType>;
using StatusReader = Reader<msg::Status, msg::StatusPubSubType>;

/// Which drones each planner process hosts: consecutive blocks of drones_per_process.
struct Layout {
  int drones = 0;
  int per_process = 1;
  int processes() const { return (drones + per_process - 1) / per_process; }
  int process_of(int drone) const { return drone / per_process; }
  int first(int process) const { return process * per_process; }
  int end(int process) const { return std::min(drones, (process + 1) * per_process); }
};

inline std::string PlannerName(int process) { return "planner-" + std::to_string(process); }
/// RTPS participant ids when processes are started by hand: the world, the monitor and the
/// launcher are the hubs every process announces itself to (NodeOptions::hub_ids); planner
/// process p is 3 + p. The launcher takes free ids instead (ports.h) and passes them on.
constexpr int kWorldParticipantId = 0;
constexpr int kMonitorParticipantId = 1;
constexpr int kLauncherParticipantId = 2;
inline int PlannerParticipantId(int process) { return 3 + process; }
/// A secured run's planner processes start in waves of kSecuredWave, each once the launcher
/// has authenticated the one before or after kSecuredWaveWait_s (launcher.cc; Fast DDS 2.9.1
/// holds at most 100 handshakes in flight per participant), and the world waits for every
/// member's authentication as long as the waves may take (kSecuredWaveWait_s between two) and
/// 20 s more (SecuredDiscoveryWait: 20 s up to one wave, 50 s at four).
constexpr int kSecuredWave = 25;
constexpr double kSecuredWaveWait_s = 10.0;
inline double SecuredDiscoveryWait(int processes) {
  const int waves = (processes + kSecuredWave - 1) / kSecuredWave;
  return kSecuredWaveWait_s * std::max(0, waves - 1) + 20.0;
}
inline const std::string kWorldName = "world";
inline const std::string kMonitorName = "monitor";
inline const std::string kLauncherName = "launcher";

/// Which child process a command line is for: the monitor alone writes files (--out DIR), a
/// planner process alone hosts drones (--process P).
enum class ChildRole { kWorld, kMonitor, kPlanner };

/// The command line of every child process: --config FILE --domain D --profile XML, the
/// monitor's --out DIR, a planner's --process P, [--participant-id I] [--hubs W,M,L]
/// [--security DIR]. Throws InputError on anything else (an --out given the world or a planner
/// too: they would ignore it).
struct ChildArgs {
  /// The run's identity, from the environment (DRONEGAME_RUN_ID: the launcher sets it; "" when
  /// unset, so processes started by hand need one exported per run).
  std::string run;
  std::string config;
  int domain = -1;
  std::string profile;
  /// The run directory (the monitor's; "" for the others).
  std::string out;
  int process = -1;
  /// This process's RTPS participant id (-1: the conventional one above).
  int participant_id = -1;
  /// The participant ids of the world, the monitor and the launcher.
  std::vector<int> hubs = {kWorldParticipantId, kMonitorParticipantId, kLauncherParticipantId};
  /// DDS Security material (dds/security.h), or "" for an open run.
  std::string security;
  /// The participant id to take: participant_id, or `conventional` when none was given.
  int ParticipantId(int conventional) const { return participant_id >= 0 ? participant_id : conventional; }
};
ChildArgs ParseChildArgs(int argc, char** argv, ChildRole role);
/// The config's swarm.security and the --security flag agree (InputError when not: a process
/// started by hand without --security would run open under a config that says secured, and one
/// with it would leave a config.yaml that says open); says so on stdout when secured.
void CheckSecurityMatches(bool config_security, const ChildArgs& args, const std::string& name);

/// The environment the launcher gives its children: the run's identity, and its own pid (a child
/// asks the kernel for SIGTERM when the launcher dies, and exits at once if it is gone already).
inline constexpr const char* kRunIdEnv = "DRONEGAME_RUN_ID";
inline constexpr const char* kLauncherPidEnv = "DRONEGAME_LAUNCHER_PID";

/// A wait of the world's was cut short by a stop signal: the run ends where it is.
struct Stopped : std::runtime_error {
  Stopped() : std::runtime_error("stopped") {}
};

/// SIGINT, SIGTERM and SIGHUP set a flag the process's loop polls (installed by InstallStopHandlers()).
void InstallStopHandlers();
bool StopRequested();

/// Waits up to `seconds` for a sample, waking every 0.2 s to see whether the process was asked
/// to stop; once it was, returns only what is already there.
template <class T, class PubSubType>
bool TakeUnlessStopped(Reader<T, PubSubType>& reader, Received<T>* out, double seconds) {
  const auto deadline = After(seconds);
  while (Clock::now() < deadline) {
    if (StopRequested()) return reader.TryTake(out);
    if (reader.Take(out, std::min(deadline, After(0.2)))) return true;
  }
  return false;
}

/// Flushes `writer` (Writer::Flush) for up to `normal_s`, or `stopped_s` from the start once the
/// process is asked to stop, also during the flush (a peer that is gone never acknowledges, and
/// the launcher gives a stopped child 8 s). On a timeout says so on stdout ("WHAT was not
/// acknowledged by every reader within N s") and returns false.
template <class W>
bool FlushUnlessStopped(W& writer, double normal_s, double stopped_s, const std::string& what) {
  const auto t0 = Clock::now();
  for (;;) {
    const double limit = StopRequested() ? stopped_s : normal_s;
    const double elapsed = Seconds(Clock::now() - t0).count();
    if (elapsed >= limit) break;
    const double slice = std::min(0.25, limit - elapsed);
    const auto slice_start = Clock::now();
    if (writer.Flush(slice)) return true;
    // (a flush that fails at once, not by its timeout, must not spin a core)
    const double left = slice - Seconds(Clock::now() - slice_start).count();
    if (left > 0.0) std::this_thread::sleep_for(std::chrono::duration<double>(left));
  }
  std::printf("%s was not acknowledged by every reader within %g s\n", what.c_str(),
              StopRequested() ? stopped_s : normal_s);
  std::fflush(stdout);
  return false;
}

/// Ends a child whose part of the run is over (its files written and closed, its last Status
/// acknowledged) without tearing its DDS participant down: its readers deleted (so that no
/// peer's writer waits for their acknowledgements), a line in its log, stdout and stderr
/// flushed, then _exit(code); the kernel closes the sockets. Debian's Fast DDS 2.9.1 is not
/// safe to tear down at the end of a run (docs/distributed.md, "How a process ends"): a
/// reliable writer's periodic heartbeat can loop for ever in a writer being deleted, and a
/// participant's announced removal can race its lease timer in every peer, which then aborts
/// on an assertion. A participant with shared memory is torn down as usual (this returns):
/// only its teardown removes its segments.
void EndWithoutTeardown(Node& node, int code);

/// Runs a child's main body and returns its exit code. On an exception it returns 1 (stopped,
/// silently: a stop is no error) or prints the error and returns 2 (bad input), 5 (an output
/// could not be written) or 3 (a DDS or internal failure).
int RunChild(const char* role, int (*body)(const ChildArgs&), int argc, char** argv, ChildRole kind);

}  // namespace dronegame::dds
