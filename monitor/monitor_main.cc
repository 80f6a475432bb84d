// dronegame-monitor: the headless record of a distributed run (docs/distributed.md). It writes
// what the in-process run writes (config.yaml, trajectories.csv, solver.csv, crossings.csv,
// summary.json, plans.csv, planners.csv) from the world's frames, plus the DDS-side figures:
// deliveries per topic, the planners' relay ages and solve times, and the lost-planner events.
// The frames carry what the planners' commands say (solve times, plans): the monitor reads no
// command itself.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "dronegame/core/error.h"
#include "dronegame/core/metrics.h"
#include "dronegame/core/scenario.h"
#include "dronegame/core/simulation.h"
#include "dronegame/dds/members.h"
#include "dronegame/dds/planner_pool.h"
#include "dronegame/dds/protocol.h"
#include "dronegame/io/config.h"
#include "dronegame/io/json.h"
#include "dronegame/io/run_output.h"

namespace dronegame {
namespace {

using dds::Clock;
using dds::After;
using dds::Seconds;
using dds::FrameData;
using dds::WorldCounters;
using dds::kFrameTopic;
using dds::FromFrame;

class Monitor {
 public:
  Monitor(const Config& config, const dds::ChildArgs& args)
      : config_(config),
        scenario_(MakeScenario(config.scenario, config.game)),
        n_(static_cast<int>(scenario_.drones.size())),
        layout_{n_, config.swarm.drones_per_process},
        out_(args.out),
        node_({args.domain, args.profile, dds::kMonitorName, args.ParticipantId(dds::kMonitorParticipantId), args.hubs, args.security}),
        frame_in_(node_, dds::kFrameTopic, dds::kFrameReader),
        status_in_(node_, dds::kStatusTopic, dds::kStatusReader),
        status_out_(node_, dds::kStatusTopic, dds::kStatusWriter),
        metrics_(MakeRunMetrics(config, scenario_)),
        writer_(out_, config, scenario_, metrics_, "distributed", true),
        members_(layout_, args.run, ConfigHash(config)) {
    if (config.swarm.plan_feed) plan_in_.emplace(node_, dds::kPlanTopic, dds::kFeedReader);
    // (at once, as the run's other files: a run that ended before its first frame has it, with
    // its header alone; it had none)
    dds_log_.Open(out_ + "/dds.csv",
                  "step,time_s,trajectories_to_world,commands_to_world,negotiation_messages,"
                  "predictions_relayed,lost_drones,samples_dropped_by_world");
    // (a checkpoint has the section too: a killed monitor's last one is the run's summary)
    writer_.SetCheckpointExtra([this](JsonWriter& j) { Figures(j, ""); });
  }

  dds::Node& node() { return node_; }

  int Run() {
    const auto t0 = Clock::now();
    RunResult result;
    std::string failure;
    bool ready = AwaitReadiness(&failure);
    // The world may wait out a lost planner (planner_timeout_s) between two frames.
    const double frame_timeout = dds::FrameTimeout(config_.swarm.planner_timeout_s);
    bool first = true;
    dds::Received<msg::Frame> f;  // (taken into again and again: its buffers are reused)
    while (ready) {
      const double wait = first ? config_.swarm.startup_timeout_s + frame_timeout : frame_timeout;
      // Stopped: what is already here is kept, then the summary is written.
      if (!dds::TakeUnlessStopped(frame_in_, &f, wait)) {
        if (!dds::StopRequested()) {
          failure = "no frame from the world for " + std::to_string(static_cast<int>(wait)) + " s";
        }
        break;
      }
      first = false;
      DrainPlans();
      FrameData& m = frame_;
      std::string why;
      if (!members_.Is(f.sender, dds::kWorldName)) {
        gate_.Drop(kFrameTopic, members_.Describe(f.sender), "a frame not from the world");
        continue;
      }
      if (!FromFrame(f.data, n_, config_.game.steps() + 1, &m, &why)) {
        gate_.Drop(kFrameTopic, "the world", why);
        continue;
      }
      ++frames_;
      if (static_cast<long long>(m.seq) != expected_seq_) {
        failure = "frame " + std::to_string(m.seq) + " arrived, expected " + std::to_string(expected_seq_);
        break;
      }
      DdsRow(m);
      world_ = m.counters;
      comm_active_ = m.comm_active;
      if (m.final_frame) {
        // (not its comm counters: a world stopped mid-period counted that period's messages
        // there, and the summary's counts are of the steps recorded, as comm.csv's rows)
        metrics_.Observe(m.t_s, m.states);
        result.complete = static_cast<int>(m.seq) == ControlSteps(config_.control, config_.sim);
        break;
      }
      comm_ = m.comm;
      metrics_.Observe(m.t_s, m.states);
      metrics_.ObserveSolve(m.solve);
      plan_views_.assign(n_, nullptr);
      for (int i = 0; i < n_; ++i) {
        if (!m.plans[i].empty()) plan_views_[i] = &m.plans[i];
      }
      for (const double s : m.solve_s) {
        if (std::isnan(s)) continue;
        ++solves_;
        solve_sum_ += s;
        max_solve_ = std::max(max_solve_, s);
      }
      writer_.OnStep({static_cast<int>(m.seq), m.t_s, m.states, m.accel, &m.solve, plan_views_,
                      m.comm_active ? &m.comm : nullptr, m.solve_s, m.lost});
      for (const LostDrone& e : m.lost) lost_.push_back(e);
      ++expected_seq_;
      result.steps = static_cast<int>(expected_seq_);
    }
    DrainPlans();
    result.comm_active = comm_active_;
    result.comm = comm_;
    result.lost = lost_;
    result.wall_time_s = Seconds(Clock::now() - t0).count();
    result.sim_time_s = result.steps * config_.control.period_s;
    // dds.csv closed first: a write that fails there (exit 5) must not leave a summary that
    // says the run's files are complete.
    dds_log_.Close();
    writer_.Finish(result, [&](JsonWriter& j) { Figures(j, failure); });
    msg::Status st = dds::ToStatus(members_.run(), members_.config(), dds::kMonitorName, "monitor", {}, ready, true,
                                   result.complete ? "complete" : failure.empty() ? "incomplete" : failure);
    status_out_.Write(st);
    dds::FlushUnlessStopped(status_out_, 1.0, 1.0, "monitor: the last Status");
    std::printf("monitor: %s, %d steps recorded\n", result.complete ? "complete" : "incomplete",
                result.steps);
    if (!failure.empty()) std::fprintf(stderr, "monitor: %s\n", failure.c_str());
    if (!ready) return dds::StopRequested() ? 1 : 3;
    return result.complete ? 0 : failure.empty() ? 1 : 3;
  }

 private:
  /// False if stopped, or (with `failure` saying who was missing) when the run's members were
  /// not all announced and matched in time.
  bool AwaitReadiness(std::string* failure) {
    // Longer than the world's barrier (started just after the monitor, with the same timeout),
    // so that a run whose members do not all come is ended by the world, which names who is
    // missing ("not ready: planner-3, ..."), and not by a monitor that cannot.
    const auto deadline = After(config_.swarm.startup_timeout_s + dds::kMonitorReadinessGrace_s);
    // Who the monitor is, for the planners, which wait to be matched with it (members.h).
    msg::Status hello = dds::ToStatus(members_.run(), members_.config(), dds::kMonitorName, "monitor", {}, false, false, "starting");
    status_out_.Write(hello);
    // Matched, and the world and every planner process announced themselves (the participants
    // frames and plans must come from).
    auto learn = [&] {
      dds::Received<msg::Status> st;
      std::string why;
      while (status_in_.TryTake(&st)) {
        if (!members_.Learn(st, &why)) gate_.Drop(dds::kStatusTopic, dds::ToString(st.sender), why);
      }
      if (!members_.Knows(dds::kWorldName)) return false;
      for (int p = 0; p < layout_.processes(); ++p) {
        if (!members_.Knows(dds::PlannerName(p))) return false;
      }
      return true;
    };
    // Matched with the members themselves, not with whoever writes the same topics.
    std::vector<std::string> planners;
    for (int p = 0; p < layout_.processes(); ++p) planners.push_back(dds::PlannerName(p));
    const int P = layout_.processes();
    auto matched = [&] {
      return members_.MatchedMembers(frame_in_.matched_participants(), {dds::kWorldName}) == 1 &&
             (!plan_in_ || members_.MatchedMembers(plan_in_->matched_participants(), planners) == P);
    };
    while (!(learn() && matched())) {
      if (dds::StopRequested()) return false;
      if (Clock::now() > deadline) {
        std::vector<std::string> missing;
        // (a member whose Status was refused: why, as the world says it)
        const auto absent = [&](const std::string& name) {
          const std::string why = members_.Refused(name);
          missing.push_back(why.empty() ? name + " (not announced)" : "refused: " + why);
        };
        if (!members_.Knows(dds::kWorldName)) absent(dds::kWorldName);
        for (const std::string& p : planners) {
          if (!members_.Knows(p)) absent(p);
        }
        if (missing.empty()) missing.push_back("announced, not matched: the frames' or the plans' endpoints");
        std::string list;
        for (std::size_t i = 0; i < missing.size() && i < 4; ++i) list += (i ? ", " : "") + missing[i];
        if (missing.size() > 4) list += " and " + std::to_string(missing.size() - 4) + " more";
        *failure = "not ready within " + FormatDouble(config_.swarm.startup_timeout_s + dds::kMonitorReadinessGrace_s) + " s: " + list;
        return false;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    dds::StrangerLog strangers(dds::kMonitorName);
    strangers.Note(frame_in_, members_, node_);
    if (plan_in_) strangers.Note(*plan_in_, members_, node_);
    msg::Status st = dds::ToStatus(members_.run(), members_.config(), dds::kMonitorName, "monitor", {}, true, false, "");
    status_out_.Write(st);
    return true;
  }

  /// The plan feed: counted (its losses are the network's), checked for its sender.
  void DrainPlans() {
    if (!plan_in_) return;
    dds::Received<msg::Trajectories> p;
    while (plan_in_->TryTake(&p)) {
      for (const msg::Trajectory& t : p.data.items()) {
        plans_received_ += dds::HostedBy(members_, &gate_, dds::kPlanTopic, p.sender, t.drone(), "a plan");
      }
    }
  }

  /// dds.csv: the world-side DDS deliveries of each control period (the frames carry them
  /// cumulatively); wall-clock dependent only through repairs, not in the in-process run.
  void DdsRow(const FrameData& m) {
    if (m.final_frame) return;
    const WorldCounters& b = world_;
    const WorldCounters& c = m.counters;
    const bool first = m.seq == 0;
    auto delta = [first](std::uint64_t now, std::uint64_t before) {
      return static_cast<long long>(first ? now : now - before);
    };
    dds_log_.Row("%llu,%.10g,%lld,%lld,%lld,%lld,%zu,%lld", static_cast<unsigned long long>(m.seq),
                 m.t_s, delta(c.trajectories_received, b.trajectories_received),
                 delta(c.commands_received, b.commands_received), delta(c.rounds_sent, b.rounds_sent),
                 delta(c.predictions_relayed, b.predictions_relayed), lost_.size() + m.lost.size(),
                 delta(c.samples_dropped, b.samples_dropped));
    dds_log_.Commit();
  }

  /// DIR/logs/stop_reason.txt's line when stopped, else "".
  std::string StopReason() const {
    if (!dds::StopRequested()) return "";
    std::ifstream in(out_ + "/logs/stop_reason.txt");
    std::string line;
    std::getline(in, line);
    return line;
  }

  void Figures(JsonWriter& j, const std::string& failure) {
    j.BeginObject("distributed");
    j.Field("rounds", config_.control.rounds == 0 ? std::string("exact") : std::to_string(config_.control.rounds));
    j.Field("planner_processes", layout_.processes());
    j.Field("drones_per_process", layout_.per_process);
    j.Field("failure", failure);
    // Why the launcher stopped the run, when it did for a process that failed (launcher.cc
    // WriteStopReason): the monitor, stopped with the others, could not know it.
    j.Field("stop_reason", StopReason());
    j.Field("startup_s", world_.startup_s);
    j.BeginObject("deliveries");
    j.Field("frames", frames_);
    j.Field("trajectories_to_world", static_cast<long long>(world_.trajectories_received));
    j.Field("commands_to_world", static_cast<long long>(world_.commands_received));
    // The samples they came in: one per planner process and negotiation message.
    j.Field("trajectory_samples", static_cast<long long>(world_.trajectory_samples));
    j.Field("command_samples", static_cast<long long>(world_.command_samples));
    // Stops of a planner process that needed no message: its commands came ahead, with its last
    // answers (docs/distributed.md "Stops folded into answers").
    j.Field("stops_folded", static_cast<long long>(world_.stops_folded));
    j.Field("negotiation_messages", static_cast<long long>(world_.rounds_sent));
    // The best-effort control topics' repairs (protocol.h kResendAfter_s): messages written
    // again for want of an answer, and answers that came again. They depend on timing.
    j.Field("negotiations_resent", static_cast<long long>(world_.rounds_resent));
    j.Field("answers_repeated", static_cast<long long>(world_.answers_repeated));
    j.Field("predictions_relayed", static_cast<long long>(world_.predictions_relayed));
    // Malformed samples refused (convert.h): by the world, and by this monitor.
    j.Field("samples_dropped_by_world", static_cast<long long>(world_.samples_dropped));
    j.Field("samples_dropped_by_monitor", static_cast<long long>(gate_.dropped()));
    // The best-effort plan feed: one plan per command the world received (one sample per planner
    // process and stop); what is missing was lost on the way (a lossy network), nothing repairs it.
    // Null with swarm.plan_feed off (no feed: nothing to count).
    const long long expected = static_cast<long long>(world_.commands_received);
    if (plan_in_) {
      j.Field("plans_received", plans_received_);
      j.Field("plans_expected", expected);
      j.Field("plan_loss_share",
              expected ? 1.0 - static_cast<double>(std::min(plans_received_, expected)) / static_cast<double>(expected) : 0.0);
    } else {
      j.Null("plans_received");
      j.Null("plans_expected");
      j.Null("plan_loss_share");
    }
    j.EndObject();
    j.Field("mean_relay_age_s", world_.commands_received ? world_.relay_age_sum_s / static_cast<double>(world_.commands_received) : 0.0);
    j.Field("mean_planner_solve_s", solves_ ? solve_sum_ / static_cast<double>(solves_) : 0.0);
    j.Field("max_planner_solve_s", max_solve_);
    j.EndObject();
  }

  const Config& config_;
  Scenario scenario_;
  int n_;
  dds::Layout layout_;
  std::string out_;
  dds::Node node_;
  dds::FrameReader frame_in_;
  std::optional<dds::TrajectoriesReader> plan_in_;  // swarm.plan_feed
  dds::StatusReader status_in_;
  dds::StatusWriter status_out_;
  RunMetrics metrics_;
  RunWriter writer_;
  CsvFile dds_log_;
  dds::SampleGate gate_{dds::kMonitorName};
  dds::RunMembers members_;
  dds::FrameData frame_;
  std::vector<const std::vector<Vec3>*> plan_views_;
  std::vector<LostDrone> lost_;
  dds::WorldCounters world_;
  bool comm_active_ = false;
  CommStats comm_;
  long long expected_seq_ = 0, frames_ = 0;
  long long plans_received_ = 0, solves_ = 0;
  double solve_sum_ = 0.0, max_solve_ = 0.0;
};

int Main(const dds::ChildArgs& args) {
  const Config config = LoadConfig(args.config, {});
  dds::CheckSecurityMatches(config.swarm.security, args, dds::kMonitorName);
  Monitor monitor(config, args);
  const int code = monitor.Run();
  // Every file written and closed, the last Status acknowledged: no DDS teardown (protocol.h).
  dds::EndWithoutTeardown(monitor.node(), code);
  return code;
}

}  // namespace
}  // namespace dronegame

int main(int argc, char** argv) {
  return dronegame::dds::RunChild("monitor", dronegame::Main, argc, argv, dronegame::dds::ChildRole::kMonitor);
}
