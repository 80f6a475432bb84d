#pragma once
// The planners of a distributed run as the world's control loop sees them (core/planner.h
// PlannerPool): each call becomes one negotiation message per planner process (on its own topic)
// and waits, up to swarm.planner_timeout_s of wall time, for its drones' answers (one sample per
// process and message, which it writes again while the answer has not come: the control topics
// are best effort, protocol.h kResendAfter_s); a begin the
// planners made themselves at the last stop needs no message (ChainBegins). A process that
// misses the deadline is lost with all its drones: nothing is sent to it any more. Every sample
// taken is checked (convert.h) and a bad one dropped, counted and logged with its sender.

#include <cstdint>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "dronegame/core/planner.h"
#include "dronegame/dds/members.h"
#include "dronegame/dds/protocol.h"

namespace dronegame::dds {

/// Counts and logs (once per reason and sender) the samples a process refuses.
class SampleGate {
 public:
  explicit SampleGate(std::string process) : process_(std::move(process)) {}
  void Drop(const std::string& topic, const std::string& sender, const std::string& why);
  std::uint64_t dropped() const { return dropped_; }

 private:
  std::string process_;
  std::uint64_t dropped_ = 0;
  std::set<std::string> logged_;
};

/// Whether `sender` is the run's planner process that hosts `drone` (members.h). Otherwise the
/// item (`what`: "a trajectory", "a command", "a plan") is dropped, counted and logged on `topic`.
bool HostedBy(const RunMembers& members, SampleGate* gate, const std::string& topic,
              const ParticipantKey& sender, int drone, const char* what);

/// Whether the planners of drones [first, end) began this period themselves at the last stop as
/// the world would have them begin it (DdsPlannerPool::ChainBegins): a drone begun (its command
/// brought a roll-out of prediction_points positions) if and only if it plays now, and each from
/// exactly the world's state (bit for bit; the planner computed it with its own plant).
bool BegunAtStop(int first, int end, std::span<const NextBegin> next, int prediction_points,
                 std::span<const DroneState> states, const std::vector<bool>& plays);

class DdsPlannerPool final : public PlannerPool {
 public:
  /// `drones` drones in `layout`'s processes, K+1 = points per prediction, period_steps
  /// accelerations per command.
  /// Samples count only from the planner process that hosts their drone (`members`). Plans have
  /// `points` positions (K+1), predictions `prediction_points`.
  DdsPlannerPool(Node& node, const Layout& layout, int points, int prediction_points,
                 int period_steps, double period_s, double timeout_s, const RunMembers* members,
                 SampleGate* gate);
  /// From now on each stop but the last of `steps` periods asks the planners to begin the next
  /// period themselves, from the state their commands lead to, and to send that state and the
  /// roll-out each drone begins with in its command. Begin() then sends no begin where those are
  /// the world's states (exactly) and the same drones fly (BegunAtStop), and otherwise sends
  /// every process a begin. For a run without the fault model (whose observed states are not
  /// the true ones). With commit_ahead, every round played (not a check) but in the run's last
  /// period asks its players to
  /// answer their commands too, as the stop would bring them (Negotiation.commit_ahead); a stop
  /// that asks for nothing more (no failed joint iteration, no Nash gap) then sends no message to
  /// a process all of whose playing drones answered so: the next period's first message tells it
  /// the period ended (docs/distributed.md "Stops folded into answers").
  void ChainBegins(int steps, bool commit_ahead = false);
  void Begin(int step, std::span<const DroneState> states, const std::vector<bool>& plays) override;
  void Play(std::span<const int> members, const std::vector<std::vector<OpponentView>>& neighbours,
            const RoundRequest& request) override;
  void Restart() override;
  void Stop(const StopRequest& request) override;
  const RoundReport& report(int i) const override { return reports_[i]; }
  const Commitment& commitment(int i) const override { return commitments_[i]; }
  const std::vector<Vec3>& prediction(int i) const override { return predictions_[i]; }
  std::vector<PoolLoss> TakeLosses() override;
  std::string participant(int i) const override { return PlannerName(layout_.process_of(i)); }

  /// The run is over: every process still there is told to exit (each confirms with a Status:
  /// WorldShell::AwaitEnds).
  void End(int step);
  /// Tells process p (again) that the run is over (after End; a repeat is harmless).
  void EndProcess(int p);
  /// Whether every planner process's endpoints are matched with ours (the readiness barrier, by
  /// identity: members.h).
  bool Matched(std::string* missing) const;
  /// Logs the foreign participants matched with the pool's endpoints (once each).
  void NoteStrangers(StrangerLog* log, const Node& node) const;
  const WorldCounters& counters() const { return counters_; }
  WorldCounters& counters() { return counters_; }
  /// Whether planner process p was declared lost (it is told nothing more).
  bool ProcessGone(int p) const { return gone_[p]; }

 private:
  msg::Negotiation Message(msg::Action action) const;
  /// Sends m to process p (not gone) as its next message (Negotiation.message), kept for repeats.
  void Send(int p, msg::Negotiation& m);
  /// Waits until every process sent a message answered it (one sample carrying its number) and
  /// `missing` (the drones whose answers are still due, counted down by `take`) is 0, each
  /// process's first answer to its last message passed to `take`; writes a message again to each
  /// process whose answer has not come after kResendAfter_s, then after twice that, and so on
  /// (protocol.h). False when swarm.planner_timeout_s passed first.
  template <class T, class P, class Take>
  bool AwaitAnswers(Reader<T, P>& reader, const int& missing, Take take);
  /// Declares lost every process that did not answer its last message (after AwaitAnswers).
  void LoseUnanswered();
  /// Whether every process of the round that has not answered is one DDS gave up as silent for
  /// the timeout (Node::SilentSince): dead or unreachable, as the timeout would find it.
  bool AllSilent(Clock::time_point now) const;
  /// The reason process `p` is lost: `what`, and whether the timeout passed or AllSilent ended
  /// the wait (for a process that had not answered).
  std::string NoAnswer(const std::string& what, int p) const;
  /// Waits for the trajectories of the current round from the drones marked in `expect`; with
  /// `check` (a gap check) their reports only, the predictions held staying as they are.
  /// With `ahead` (the round asked for commit_ahead), each answer's command too.
  void CollectTrajectories(std::vector<char> expect, bool check = false, bool ahead = false);
  void LoseProcess(int p, const std::string& reason);
  /// Whether every live process began this period by itself at the last stop, from `states`
  /// and with the drones that play (ChainBegins).
  bool BegunByPlanners(std::span<const DroneState> states, const std::vector<bool>& plays) const;

  Layout layout_;
  int n_, points_, prediction_points_, period_steps_;
  double period_s_, timeout_s_;
  const Node* node_;  // (whose discovery says which participants DDS gave up: AllSilent)
  bool ended_silent_ = false;  // (the last AwaitAnswers ended by AllSilent)
  const RunMembers* members_;
  SampleGate* gate_;
  TrajectoriesReader traj_in_;
  CommandsReader command_in_;
  std::vector<std::unique_ptr<NegotiationWriter>> out_;
  int step_ = 0;
  unsigned round_ = 0;
  std::vector<bool> plays_;
  std::vector<bool> gone_;       // per process: timed out, told nothing more
  std::vector<std::uint64_t> serial_;  // per process: the number of the message sent last
  std::vector<char> answered_;         // per process: that message's answer came
  std::vector<msg::Negotiation> last_; // per process: that message (for repeats)
  double slow_s_ = 0.0;                // how long processes took lately to answer (answer_s, halved per round)
  std::vector<RoundReport> reports_;
  std::vector<Commitment> commitments_;
  std::vector<std::vector<Vec3>> predictions_;
  std::vector<PoolLoss> losses_;
  WorldCounters counters_;
  int chain_steps_ = 0;                // ChainBegins; 0: the planners never begin by themselves
  bool chained_ = false;               // the last stop asked every process to begin the next period
  std::vector<HeldPredictions> held_;  // per process: the predictions it holds (convert.h)
  std::vector<NextBegin> next_;        // per drone: the begin its last command brought
  bool commit_ahead_ = false;          // ChainBegins
  // Per drone: a command made ahead of the stop came with its last answer this period (and
  // nothing it played since), that command, its relay age and the begin it brought.
  std::vector<char> ahead_ok_;
  std::vector<Commitment> ahead_;
  std::vector<double> ahead_age_;
  std::vector<NextBegin> ahead_next_;
};

}  // namespace dronegame::dds
