#pragma once
// The world process's DDS side around core's control loop, apart from the planners (those are
// dds/planner_pool.h): its Status, the readiness barrier, a Frame to the monitor and the
// Progress to the launcher after every control period, and the run's end.

#include <string>
#include <vector>

#include "dronegame/core/control_loop.h"
#include "dronegame/core/scenario.h"
#include "dronegame/dds/members.h"
#include "dronegame/dds/planner_pool.h"
#include "dronegame/dds/protocol.h"
#include "dronegame/io/config.h"

namespace dronegame {

class WorldShell final : public StepObserver {
 public:
  /// `started`: when the world process started (startup_s and the readiness barrier's
  /// swarm.startup_timeout_s count from it).
  WorldShell(dds::Node& node, const Config& config, const Scenario& scenario,
             dds::DdsPlannerPool& pool, dds::RunMembers& members, dds::SampleGate& gate,
             dds::Clock::time_point started);
  /// The loop whose periods are announced (set before the first period).
  void Attach(const ControlLoop* loop) { loop_ = loop; }
  /// Every planner process and the monitor said ready and every endpoint matched; "" or why not
  /// (then the failure is announced).
  std::string AwaitReadiness();
  void OnStep(const StepView& v) override;
  /// A frame to the monitor; a failed write says what it means (a monitor no longer taking them).
  void WriteFrame(msg::Frame& f, int step);
  /// After a period: the launcher's progress.
  void Progress();
  /// Why the run cannot be recorded any more ("" while it can): the monitor's participant given
  /// up by DDS (nothing heard from it for its lease: killed, frozen or unreachable; one that
  /// left, having ended, is not).
  std::string MonitorGone() const;
  /// The run is over: the final frame, the planners told to exit, flushed, announced.
  void End(bool complete);

 private:
  void Status(bool ready, bool done, const std::string& message);
  /// Waits (up to `normal_s`, or `stopped_s` once a stop is requested) until every planner
  /// process still in the run confirmed `end`.
  void AwaitEnds(double normal_s, double stopped_s);
  dds::WorldCounters Counters() const;
  /// Logs the foreign endpoints matched with the world's (each once).
  void NoteStrangers();

  bool frame_rewritten_ = false;  // (a frame write made again: said once)
  const dds::Node& node_;
  const Config& config_;
  const Scenario& scenario_;
  dds::Layout layout_;
  dds::DdsPlannerPool& pool_;
  dds::RunMembers& members_;
  dds::SampleGate& gate_;
  dds::StrangerLog strangers_{dds::kWorldName};  // foreign endpoints matched with ours
  const ControlLoop* loop_ = nullptr;
  dds::StatusReader status_in_;
  dds::StatusWriter status_out_;
  dds::FrameWriter frame_out_;
  dds::ProgressWriter progress_out_;
  std::vector<bool> initial_side_;
  dds::Clock::time_point started_;
  double startup_s_ = 0.0;
};

}  // namespace dronegame
