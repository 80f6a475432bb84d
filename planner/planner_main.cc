// dronegame-planner: the planners of one or more drones (swarm.drones_per_process), each its own
// agent of the algorithm planner.algorithm selects (core/planner.h), driven by the world's
// negotiation rounds (docs/distributed.md). A thin shell: core's PlannerHost does what each
// message asks, exactly as the in-process pool does; this file checks the messages
// (dds/convert.h), answers them and publishes the commands, and begins the next period at a
// stop that asks for it (begin_next, dds/planner_pool.h ChainBegins), or makes each command and
// that begin ahead of the stop, with its answers (commit_ahead), and adopts them when the next
// period's first message comes instead of a stop.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "dronegame/core/control_loop.h"
#include "dronegame/core/error.h"
#include "dronegame/core/parallel.h"
#include "dronegame/core/scenario.h"
#include "dronegame/dds/members.h"
#include "dronegame/dds/planner_pool.h"
#include "dronegame/dds/protocol.h"
#include "dronegame/io/config.h"

namespace dronegame {
namespace {

using namespace dds;

class PlannerProcess {
 public:
  PlannerProcess(const Config& config, const ChildArgs& args)
      : config_(config),
        scenario_(MakeScenario(config.scenario, config.game)),
        layout_{static_cast<int>(scenario_.drones.size()), config.swarm.drones_per_process},
        process_(CheckedProcess(args.process)),
        name_(PlannerName(args.process)),
        sub_(SubstepsPerPeriod(config.control, config.game)),
        points_(PredictionPoints(config.control, config.game)),
        setup_(MakePlannerSetup(config.game, config.solver, scenario_.obstacles, config.control)),
        host_(layout_.first(process_), layout_.end(process_),
              PlannerFactory(AlgorithmOf(config.control), setup_), Desired()),
        gate_(name_),
        members_(layout_, args.run, ConfigHash(config)),
        node_({args.domain, args.profile, name_, args.ParticipantId(PlannerParticipantId(args.process)), args.hubs, args.security}),
        negotiation_in_(node_, NegotiationTopic(args.process), kControlReader),
        traj_out_(node_, kTrajectoryTopic, kControlWriter),
        command_out_(node_, kCommandTopic, kControlWriter),
        status_in_(node_, kStatusTopic, kStatusReader),
        status_out_(node_, kStatusTopic, kStatusWriter) {
    // The world may wait planner_timeout_s for another planner before it answers us.
    world_timeout_s_ = std::max(30.0, 3.0 * config.swarm.planner_timeout_s);
    if (config.swarm.plan_feed) plan_out_.emplace(node_, kPlanTopic, kFeedWriter);
    x0_.resize(host_.end() - host_.first());
    ahead_.resize(host_.end() - host_.first());
    ahead_round_.assign(host_.end() - host_.first(), 0);
    adopted_plans_.process(process_);
    answers_.process(process_);
    plans_.process(process_);
    commands_.process(process_);
    if (const char* at = std::getenv("DRONEGAME_TEST_SKEW_BEGIN_AT_STEP")) skew_begin_at_ = std::atoll(at);
    if (const char* k = std::getenv("DRONEGAME_TEST_LOSE_EVERY")) lose_every_ = std::atoll(k);
  }

  Node& node() { return node_; }

  int Run() {
    if (!AwaitReadiness()) return StopRequested() ? 1 : 3;
    bool first = true;
    Received<msg::Negotiation> in;  // (taken into again and again: its buffers are reused)
    for (;;) {
      const double wait = first ? config_.swarm.startup_timeout_s + world_timeout_s_ : world_timeout_s_;
      if (!TakeUnlessStopped(negotiation_in_, &in, wait)) {
        if (StopRequested()) return 1;
        std::fprintf(stderr, "%s: no word from the world for %.0f s; giving up\n", name_.c_str(), wait);
        return 3;
      }
      std::string why;
      if (!members_.Is(in.sender, kWorldName)) {
        gate_.Drop(NegotiationTopic(process_), members_.Describe(in.sender), "a negotiation not from the world");
        continue;
      }
      // The control topics are best effort and the world writes a message again while its
      // answer has not come (protocol.h kResendAfter_s): a repeat of the message answered last
      // that came after the answer went out gets that answer again (its work is done: the
      // host's plans moved on); one that came before it was written before the answer could
      // arrive, and is answered by it. An older message gets nothing. `end` (number 0) is taken
      // whenever it comes.
      const std::uint64_t number = in.data.message();
      if (in.data.action() != msg::ACTION_END && number <= answered_) {
        if (number == answered_ && in.arrived > answer_sent_at_) Repeat();
        continue;
      }
      // Tests only: the first copy of every other lose_every-th message is lost on the way.
      if (in.data.action() != msg::ACTION_END && Lost(number, 1) && number != ignored_) {
        ignored_ = number;
        continue;
      }
      if (!FromNegotiation(in.data, layout_.drones, host_.first(), host_.end(), points_, &m_, &why,
                           config_.game.steps() + 1, &held_)) {
        gate_.Drop(NegotiationTopic(process_), "the world", why);
        continue;
      }
      first = false;
      ++received_;
      arrived_ = in.arrived;
      if (m_.action != msg::ACTION_END) answered_ = number;  // (answered below)
      // A figure only (hosts' clocks may differ): never negative.
      relay_age_sum_ += std::max(0.0, SystemSeconds() - in.source_s);
      // A message of the next period, with commands made ahead and no stop: the period ended
      // with the answers that brought them.
      if (ahead_pending_ && m_.seq != ahead_seq_ && m_.action != msg::ACTION_END) Adopt();
      switch (m_.action) {
        case msg::ACTION_BEGIN: Begin(); break;
        case msg::ACTION_ITERATE:
        case msg::ACTION_CHECK: Iterate(); break;  // (a check's request says so)
        case msg::ACTION_RESTART: Restart(); break;
        case msg::ACTION_STOP: Stop(); break;
        case msg::ACTION_END:
          std::printf("%s: end of run after %llu negotiation messages (%llu dropped, %llu repeats answered again); "
                      "%llu plan feed samples written\n",
                      name_.c_str(), received_, static_cast<unsigned long long>(gate_.dropped()), repeats_, feed_written_);
          {
            // What the world waits for before it exits: `end` arrived (the world has answered
            // every trajectory; the control writers are best effort: nothing to wait for).
            std::vector<int> ids;
            for (int i = host_.first(); i < host_.end(); ++i) ids.push_back(i);
            msg::Status st = ToStatus(members_.run(), members_.config(), name_, "planner", ids, true, true, "end");
            status_out_.Write(st);
            FlushUnlessStopped(status_out_, 2.0, 2.0, name_ + ": the end Status");
          }
          return 0;
      }
      // The plan feed's sample of a stop folded into the answers, after this message's answer
      // (off the round trip).
      if (feed_due_) WriteAdoptedFeed();
    }
  }

 private:
  int CheckedProcess(int p) const {
    if (p >= layout_.processes()) {
      throw InputError("--process " + std::to_string(p) + ": the run has only " +
                       std::to_string(layout_.processes()) + " planner processes");
    }
    return p;
  }
  std::vector<DesiredVelocity> Desired() const {
    std::vector<DesiredVelocity> d;
    for (int i = layout_.first(process_); i < layout_.end(process_); ++i) d.push_back(scenario_.drones[i].desired);
    return d;
  }

  bool AwaitReadiness() {
    // Longer than the world's barrier (startup_timeout_s) and the monitor's (5 s more): a run
    // whose members do not all come is ended by the world, or by the monitor if the world itself
    // is missing, which name who; a planner that gave up first was named as the failed process.
    const auto deadline = After(config_.swarm.startup_timeout_s + kPlannerReadinessGrace_s);
    auto next_log = After(5.0);
    std::vector<int> ids;
    for (int i = host_.first(); i < host_.end(); ++i) ids.push_back(i);
    // Who this process is, before it is ready: a world that refuses it (another run's, another
    // config's: members.h) then names it and why, not a planner never heard from.
    msg::Status hello = ToStatus(members_.run(), members_.config(), name_, "planner", ids, false, false, "starting");
    status_out_.Write(hello);
    // Matched, and the world announced itself (the participant negotiations must come from).
    auto learn = [&] {
      Received<msg::Status> st;
      std::string why;
      while (status_in_.TryTake(&st)) {
        if (!members_.Learn(st, &why)) gate_.Drop(kStatusTopic, ToString(st.sender), why);
      }
      return members_.Knows(kWorldName) && members_.Knows(kMonitorName);
    };
    // Matched with the members themselves (members.h), not with whoever reads the same topics.
    const std::vector<std::string> world{kWorldName}, monitor{kMonitorName};
    int counts[4] = {0, 0, 0, 0};  // negotiation, trajectory, command, plan: 1 each when matched
    // (counted from before the first check on, until readiness ends, however it ends)
    node_.WatchEvents(true);
    struct Unwatch {
      Node& node;
      ~Unwatch() { node.WatchEvents(false); }
    } unwatch{node_};
    auto matched = [&] {
      counts[0] = members_.MatchedMembers(negotiation_in_.matched_participants(), world);
      counts[1] = members_.MatchedMembers(traj_out_.matched_participants(), world);
      counts[2] = members_.MatchedMembers(command_out_.matched_participants(), world);
      counts[3] = plan_out_ ? members_.MatchedMembers(plan_out_->matched_participants(), monitor) : 1;
      return counts[0] == 1 && counts[1] == 1 && counts[2] == 1 && counts[3] == 1;
    };
    for (;;) {
      const std::uint64_t seen = node_.events();  // (before the checks: an event during them ends the wait below)
      const bool known = learn();
      if (matched() && known) break;  // both each time: the log below shows the counts
      if (StopRequested()) return false;
      if (Clock::now() > deadline) {
        // (Refused says nothing of a member that is bound: members.h)
        std::string refused = members_.Refused(kWorldName);
        if (refused.empty()) refused = members_.Refused(kMonitorName);
        // Who is missing: not announced, or announced and not matched (the counts).
        std::string missing;
        const auto add = [&](const std::string& what) { missing += (missing.empty() ? "" : "; ") + what; };
        if (!members_.Knows(kWorldName)) {
          add("the world not announced");
        } else if (!(counts[0] == 1 && counts[1] == 1 && counts[2] == 1)) {
          add("the world announced, not matched (negotiation " + std::to_string(counts[0]) + "/1, trajectory " +
              std::to_string(counts[1]) + "/1, command " + std::to_string(counts[2]) + "/1)");
        }
        if (!members_.Knows(kMonitorName)) {
          add("the monitor not announced");
        } else if (counts[3] != 1) {
          add("the monitor announced, not matched (plan 0/1)");
        }
        // (DDS Security: a hub this process never authenticated with, its material or the hub's
        // not of this run, is silent to it, and Fast DDS 2.9 logs nothing of it)
        if (config_.swarm.security && node_.discovered() > 0 &&
            ((!members_.Knows(kWorldName) && !node_.Authenticated(kWorldName)) ||
             (!members_.Knows(kMonitorName) && !node_.Authenticated(kMonitorName)))) {
          missing += " (never authenticated: is this host's material, ca.pem, governance.p7s and " + name_ +
                     "/, the run's, made for this domain and not expired?)";
        }
        std::fprintf(stderr, "%s: not ready within %g s (swarm.startup_timeout_s + %g): %s%s%s%s\n", name_.c_str(),
                     config_.swarm.startup_timeout_s + kPlannerReadinessGrace_s, kPlannerReadinessGrace_s, missing.c_str(),
                     refused.empty() ? "" : "; refused: ", refused.c_str(), node_.discovered() == 0 ? kNobodyDiscovered : "");
        return false;
      }
      if (Clock::now() > next_log) {
        std::printf("%s: waiting for matches with members: negotiation %d/1, trajectory %d/1, command %d/1, "
                    "plan %s; world %s, monitor %s%s\n",
                    name_.c_str(), counts[0], counts[1], counts[2],
                    plan_out_ ? (counts[3] ? "1/1" : "0/1") : "off (swarm.plan_feed)",
                    members_.Knows(kWorldName) ? "known" : "not yet announced",
                    members_.Knows(kMonitorName) ? "known" : "not yet announced",
                    node_.discovered() == 0 ? kNobodyDiscovered : "");
        std::fflush(stdout);
        next_log = After(5.0);
      }
      // Until a match, a Status or a discovery (Node::AwaitEvent), not a poll every 20 ms (at 100
      // planner processes 42 k wake-ups in a startup: docs/performance.md). At most 0.2 s, for a
      // stop request and the log line.
      node_.AwaitEvent(seen, std::min({deadline, next_log, After(0.2)}));
    }
    strangers_.Note(negotiation_in_, members_, node_);
    strangers_.Note(traj_out_, members_, node_);
    strangers_.Note(command_out_, members_, node_);
    if (plan_out_) strangers_.Note(*plan_out_, members_, node_);
    msg::Status st = ToStatus(members_.run(), members_.config(), name_, "planner", ids, true, false, "");
    status_out_.Write(st);
    std::printf("%s: matched the world and the monitor; ready\n", name_.c_str());
    std::fflush(stdout);
    return true;
  }

  /// A round's answer: the algorithm's prediction (none for a gap check: the plan is as it
  /// was), into the message's answers (SendAnswers).
  void Publish(int drone, unsigned round, const RoundReport& r) {
    const std::span<const Vec3> p = m_.request.check ? std::span<const Vec3>() : host_.planner(drone).prediction();
    FillTrajectory(trajectories_.Append(&answers_.items()), drone, m_.seq, round, r, p);
  }
  /// The answers to one negotiation message, in one sample (also when no drone answered: the
  /// sample says the message arrived). Kept until the next message, for a repeat.
  void SendAnswers() {
    answers_.answers(answered_);
    answers_.answer_s(std::chrono::duration<double>(Clock::now() - arrived_).count());
    last_sent_ = Answer::kTrajectories;
    if (!Lost(answered_, 0)) traj_out_.Write(answers_);
    answer_sent_at_ = Clock::now();
  }
  /// Tests only (DRONEGAME_TEST_LOSE_EVERY=k, tests/dist_equivalence_test.sh): of the messages
  /// numbered a multiple of k, the odd multiples' first copy is lost on the way (parity 1), the
  /// even multiples' first answer (parity 0); the repeats repair both.
  bool Lost(std::uint64_t number, int parity) const {
    return lose_every_ > 0 && number % lose_every_ == 0 && (number / lose_every_) % 2 == static_cast<std::uint64_t>(parity);
  }
  /// The answer to the message answered last, again.
  void Repeat() {
    ++repeats_;
    if (last_sent_ == Answer::kTrajectories) traj_out_.Write(answers_);
    if (last_sent_ == Answer::kCommands) command_out_.Write(commands_);
    answer_sent_at_ = Clock::now();
  }

  void Begin() {
    trajectories_.Recycle(&answers_.items());
    commands_made_.Recycle(&answers_.commands());
    DropAhead();
    // Only the drones listed fly (one begun at the last stop may not: then the world says so).
    for (int i = host_.first(); i < host_.end(); ++i) host_.Deactivate(i);
    for (const auto& [i, x] : m_.states) {
      x0_[i - host_.first()] = x;
      host_.Begin(i, x);
      Publish(i, m_.round, RoundReport{});
    }
    SendAnswers();
  }

  void Iterate() {
    trajectories_.Recycle(&answers_.items());
    commands_made_.Recycle(&answers_.commands());
    members_of_round_.clear();
    for (const auto& [i, opponents] : m_.lists) {
      if (!host_.active(i)) {
        gate_.Drop(NegotiationTopic(process_), "the world", "neighbours of drone " + std::to_string(i) + ", which does not fly");
        continue;
      }
      members_of_round_.push_back({i, &opponents});
    }
    // The drones of a round on the process's threads (each its own planner, as in-process),
    // their answers in list order.
    reports_.resize(members_of_round_.size());
    const bool ahead = m_.commit_ahead && !m_.request.check;
    parallel_.Run(static_cast<int>(members_of_round_.size()), [&](int q) {
      const int i = members_of_round_[q].first;
      reports_[q] = host_.Play(i, *members_of_round_[q].second, m_.request);
      if (!ahead) return;
      // The command the stop would bring now, and the next period begun from it, on a copy of
      // the drone's planner (which stays as it is: it may play again, or the stop come after all).
      PlannerHost::Ahead& a = ahead_[i - host_.first()];
      host_.CommitAhead(i, sub_, &a);
      DroneState x;
      if (BeginsNext(i, a.commitment, &x)) host_.BeginAhead(i, x, &a);
    });
    for (std::size_t q = 0; q < members_of_round_.size(); ++q) {
      const int i = members_of_round_[q].first;
      Publish(i, m_.round + 1, reports_[q]);
      if (!ahead) continue;
      const PlannerHost::Ahead& a = ahead_[i - host_.first()];
      const std::span<const Vec3> next = a.begun ? a.planner->prediction() : std::span<const Vec3>();
      // A plan that is the prediction just answered goes without its positions (the world takes
      // them from the answer).
      const bool same = SameBits(host_.planner(i).prediction(), a.commitment.p_world);
      FillCommand(commands_made_.Append(&answers_.commands()), i, m_.seq, m_.stamp_s, a.commitment, RelayAge(),
                  received_, next, a.x0, !same);
    }
    if (ahead && !members_of_round_.empty()) {
      ahead_pending_ = true;
      ahead_seq_ = m_.seq;
      ahead_answer_ = answered_;
      for (const auto& [i, lists] : members_of_round_) ahead_round_[i - host_.first()] = m_.round + 1;
    }
    SendAnswers();
  }

  /// The mean relay age so far (Command.relay_age_s).
  double RelayAge() const { return received_ ? relay_age_sum_ / static_cast<double>(received_) : 0.0; }

  /// Whether drone i begins the next period at this stop, and from which state (*x): with a plan
  /// that can be flown, from the state it leads to (FlyPeriod, what the world does). A drone
  /// whose plan cannot be flown is lost to the world (planner.h Negotiation): it does not begin.
  bool BeginsNext(int i, const Commitment& c, DroneState* x) const {
    if (!Unusable(c, sub_, config_.game.steps() + 1).empty()) return false;
    *x = FlyPeriod(*plant_, x0_[i - host_.first()], c.a_world, config_.game.step_s);
    // Tests only: begin as a planner whose plant rounds otherwise would (one ulp off), so that
    // the world's check fails and it sends a begin (tests/dist_equivalence_test.sh).
    if (skew_begin_at_ == static_cast<long long>(m_.seq)) x->v_world.x() = std::nextafter(x->v_world.x(), 1e300);
    return true;
  }

  /// The period ended with the commands made ahead (no stop came): each drone's planner is the
  /// copy that committed and began the next period (or, not begun, inactive), as after a stop
  /// with begin_next. The plan feed's sample of that stop is made now and written after this
  /// message's answer (WriteAdoptedFeed).
  void Adopt() {
    trajectories_.Recycle(&adopted_plans_.items());
    for (int i = host_.first(); i < host_.end(); ++i) {
      PlannerHost::Ahead& a = ahead_[i - host_.first()];
      if (!a.made) {
        // (the world folds a stop only where every playing drone made its command ahead)
        host_.Deactivate(i);
        continue;
      }
      if (plan_out_) {
        FillTrajectory(trajectories_.Append(&adopted_plans_.items()), i, ahead_seq_, ahead_round_[i - host_.first()],
                       RoundReport{}, a.commitment.p_world);
      }
      if (a.begun) x0_[i - host_.first()] = a.x0;
      host_.Adopt(i, &a);  // (a keeps the planner replaced, for the next copy)
    }
    ahead_pending_ = false;
    feed_due_ = plan_out_ && !adopted_plans_.items().empty();
    adopted_plans_.answers(ahead_answer_);
  }

  /// The plan feed's sample of the stop folded last (Adopt).
  void WriteAdoptedFeed() {
    feed_due_ = false;
    plan_out_->Write(adopted_plans_);
    ++feed_written_;
  }

  /// The commands made ahead are void (a stop came, or the period begins again); their copies
  /// are kept for the next ones.
  void DropAhead() {
    for (PlannerHost::Ahead& a : ahead_) a.made = false;
    ahead_pending_ = false;
  }

  void Restart() {
    trajectories_.Recycle(&answers_.items());
    commands_made_.Recycle(&answers_.commands());
    DropAhead();
    host_.Restart();
    for (int i = host_.first(); i < host_.end(); ++i) {
      if (host_.active(i)) Publish(i, m_.round + 1, RoundReport{});
    }
    SendAnswers();
  }

  void Stop() {
    DropAhead();
    // Each drone's Nash gap against the predictions and lists the stop carries.
    std::vector<const std::vector<OpponentView>*> gap(host_.end() - host_.first(), nullptr);
    for (const auto& [i, opponents] : m_.lists) gap[i - host_.first()] = &opponents;
    active_.clear();
    for (int i = host_.first(); i < host_.end(); ++i) {
      if (host_.active(i)) active_.push_back(i);
    }
    commits_.resize(active_.size());
    begun_.assign(active_.size(), 0);
    parallel_.Run(static_cast<int>(active_.size()), [&](int q) {
      const int i = active_[q];
      const std::vector<OpponentView>* g = gap[i - host_.first()];
      const std::span<const OpponentView> lists = g ? std::span<const OpponentView>(*g) : std::span<const OpponentView>();
      commits_[q] = host_.Commit(i, m_.joint_failed, sub_, g ? &lists : nullptr);
      // With begin_next the next period begins here, without a begin from the world; that
      // state and its roll-out go with the command.
      DroneState x;
      if (m_.begin_next && BeginsNext(i, commits_[q], &x)) {
        x0_[i - host_.first()] = x;
        host_.Begin(i, x);
        begun_[q] = 1;
      }
    });
    // The commands in one sample, and the plan feed (the committed plans) in another.
    commands_made_.Recycle(&commands_.items());
    trajectories_.Recycle(&plans_.items());
    for (std::size_t q = 0; q < active_.size(); ++q) {
      const int i = active_[q];
      const Commitment& c = commits_[q];
      const std::span<const Vec3> next = begun_[q] ? host_.planner(i).prediction() : std::span<const Vec3>();
      FillCommand(commands_made_.Append(&commands_.items()), i, m_.seq, m_.stamp_s, c, RelayAge(), received_, next,
                  x0_[i - host_.first()], true);
      if (plan_out_) FillTrajectory(trajectories_.Append(&plans_.items()), i, m_.seq, m_.round, RoundReport{}, c.p_world);
    }
    // The commands' sample also when none of the process's drones flies: it says the stop
    // arrived (Repeat sends it again; the plan feed is not repeated).
    commands_.answers(answered_);
    commands_.answer_s(std::chrono::duration<double>(Clock::now() - arrived_).count());
    last_sent_ = Answer::kCommands;
    if (!Lost(answered_, 0)) command_out_.Write(commands_);
    answer_sent_at_ = Clock::now();
    if (plan_out_ && !active_.empty()) {
      plans_.answers(answered_);
      plan_out_->Write(plans_);
      ++feed_written_;
    }
  }

  const Config& config_;
  Scenario scenario_;
  Layout layout_;
  int process_;
  std::string name_;
  int sub_, points_;
  PlannerSetup setup_;
  PlannerHost host_;
  SampleGate gate_;
  RunMembers members_;
  StrangerLog strangers_{name_};
  double world_timeout_s_ = 30.0;
  unsigned long long received_ = 0;
  std::uint64_t answered_ = 0;          // the number of the message answered last (Negotiation.message)
  unsigned long long repeats_ = 0;      // repeats of it answered again
  unsigned long long feed_written_ = 0;  // plan feed samples (swarm.plan_feed)
  enum class Answer { kNone, kTrajectories, kCommands };
  Answer last_sent_ = Answer::kNone;    // its answer: answers_ or commands_
  Clock::time_point answer_sent_at_{};  // when it was written (Repeat)
  Clock::time_point arrived_{};         // when that message arrived (its answer's answer_s)
  double relay_age_sum_ = 0.0;
  std::shared_ptr<const Dynamics> plant_ = MakePlant();
  std::vector<DroneState> x0_;        // each hosted drone's state at the period's start
  // Each hosted drone's command made ahead of the stop with its last answer (commit_ahead), and
  // whether any is pending for step ahead_seq_.
  std::vector<PlannerHost::Ahead> ahead_;
  std::vector<unsigned> ahead_round_;  // the round of each one's answer
  bool ahead_pending_ = false;
  std::uint64_t ahead_seq_ = 0;
  std::uint64_t ahead_answer_ = 0;     // the message answered last with commands made ahead
  bool feed_due_ = false;              // adopted_plans_ is yet to be written (WriteAdoptedFeed)
  HeldPredictions held_;              // the predictions the world sent this step (convert.h)
  long long skew_begin_at_ = -1;      // tests only: DRONEGAME_TEST_SKEW_BEGIN_AT_STEP
  std::uint64_t lose_every_ = 0;      // tests only: DRONEGAME_TEST_LOSE_EVERY (Lost)
  std::uint64_t ignored_ = 0;         // tests only: the message whose first copy was lost
  // The hosted drones' work of a round or stop on solver.threads threads (one drone: none).
  ParallelFor parallel_{std::min(config_.solver.threads, host_.end() - host_.first())};
  std::vector<std::pair<int, const std::vector<OpponentView>*>> members_of_round_;
  std::vector<RoundReport> reports_;
  std::vector<int> active_;
  std::vector<Commitment> commits_;
  std::vector<char> begun_;
  Node node_;
  NegotiationReader negotiation_in_;
  TrajectoriesWriter traj_out_;
  CommandsWriter command_out_;
  std::optional<TrajectoriesWriter> plan_out_;  // swarm.plan_feed
  StatusReader status_in_;
  StatusWriter status_out_;
  NegotiationData m_;
  // The samples this process writes (their key: this process).
  msg::Trajectories answers_, plans_, adopted_plans_;
  Recycler<msg::Trajectory> trajectories_;  // their items' buffers, reused
  Recycler<msg::Command> commands_made_;
  msg::Commands commands_;
};

int Main(const ChildArgs& args) {
  const Config config = LoadConfig(args.config, {});
  CheckSecurityMatches(config.swarm.security, args, PlannerName(args.process));
  PlannerProcess planner(config, args);
  const int code = planner.Run();
  // Tests only (tests/dist_teardown_test.sh): a planner that ends late, until stopped.
  if (const char* s = std::getenv("DRONEGAME_TEST_LINGER_S"); s && code == 0) {
    const auto until = After(std::atof(s));
    while (!StopRequested() && Clock::now() < until) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  // Nothing is left to send or to be repaired (after `end` the world has every command and the
  // end Status is flushed; a stopped or abandoned planner has nothing to deliver): no DDS
  // teardown (protocol.h).
  EndWithoutTeardown(planner.node(), code);
  return code;
}

}  // namespace
}  // namespace dronegame

int main(int argc, char** argv) {
  return dronegame::dds::RunChild("planner", dronegame::Main, argc, argv, dronegame::dds::ChildRole::kPlanner);
}
