#include "dronegame/dds/planner_pool.h"

#include <algorithm>
#include <cstdio>

namespace dronegame::dds {

namespace {
std::string SecondsText(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", s);
  return b;
}
}  // namespace

bool BegunAtStop(int first, int end, std::span<const NextBegin> next, int prediction_points,
                 std::span<const DroneState> states, const std::vector<bool>& plays) {
  for (int i = first; i < end; ++i) {
    const bool begun = static_cast<int>(next[i].prediction.size()) == prediction_points;
    if (begun != plays[i]) return false;
    if (!begun) continue;
    const DroneState& x = next[i].state;
    const Vec3 begun_from[2] = {x.p_world, x.v_world}, flown[2] = {states[i].p_world, states[i].v_world};
    if (!SameBits(begun_from, flown)) return false;
  }
  return true;
}

bool HostedBy(const RunMembers& members, SampleGate* gate, const std::string& topic,
              const ParticipantKey& sender, int drone, const char* what) {
  if (members.Hosts(sender, drone)) return true;
  gate->Drop(topic, members.Describe(sender),
             std::string(what) + " of drone " + std::to_string(drone) + ", which it does not host");
  return false;
}

void SampleGate::Drop(const std::string& topic, const std::string& sender, const std::string& why) {
  ++dropped_;
  if (logged_.insert(topic + "|" + sender + "|" + why).second) {
    std::fprintf(stderr, "%s: dropped a sample on %s from %s: %s (logged once)\n", process_.c_str(),
                 topic.c_str(), sender.c_str(), why.c_str());
  }
}

namespace {
// How often a round that waits looks for processes DDS gave up (AllSilent): a round that is
// answered within it pays nothing.
constexpr double kSilentLook_s = 0.2;
}  // namespace

DdsPlannerPool::DdsPlannerPool(Node& node, const Layout& layout, int points, int prediction_points,
                               int period_steps,
                               double period_s, double timeout_s, const RunMembers* members,
                               SampleGate* gate)
    : layout_(layout),
      n_(layout.drones),
      points_(points),
      prediction_points_(prediction_points),
      period_steps_(period_steps),
      period_s_(period_s),
      timeout_s_(timeout_s),
      node_(&node),
      members_(members),
      gate_(gate),
      traj_in_(node, kTrajectoryTopic, kControlReader),
      command_in_(node, kCommandTopic, kControlReader) {
  for (int p = 0; p < layout_.processes(); ++p) {
    out_.push_back(std::make_unique<NegotiationWriter>(node, NegotiationTopic(p), kControlWriter));
  }
  plays_.assign(n_, false);
  gone_.assign(layout_.processes(), false);
  serial_.assign(layout_.processes(), 0);
  answered_.assign(layout_.processes(), 1);
  last_.resize(layout_.processes());
  held_.resize(layout_.processes());
  next_.resize(n_);
  ahead_ok_.assign(n_, 0);
  ahead_.resize(n_);
  ahead_age_.assign(n_, 0.0);
  ahead_next_.resize(n_);
  reports_.resize(n_);
  commitments_.resize(n_);
  predictions_.resize(n_);
}

bool DdsPlannerPool::Matched(std::string* missing) const {
  const int P = layout_.processes();
  std::vector<std::string> planners;
  int unmatched = 0;
  for (int p = 0; p < P; ++p) {
    planners.push_back(PlannerName(p));
    unmatched += members_->MatchedMembers(out_[p]->matched_participants(), {planners.back()}) < 1;
  }
  const int traj = members_->MatchedMembers(traj_in_.matched_participants(), planners);
  const int command = members_->MatchedMembers(command_in_.matched_participants(), planners);
  if (unmatched == 0 && traj == P && command == P) return true;
  if (missing) {
    *missing = std::to_string(unmatched) + " negotiation topics unmatched, trajectory " +
               std::to_string(traj) + "/" + std::to_string(P) + ", command " +
               std::to_string(command) + "/" + std::to_string(P) + " planner processes";
  }
  return false;
}

void DdsPlannerPool::NoteStrangers(StrangerLog* log, const Node& node) const {
  for (const auto& w : out_) log->Note(*w, *members_, node);
  log->Note(traj_in_, *members_, node);
  log->Note(command_in_, *members_, node);
}

msg::Negotiation DdsPlannerPool::Message(msg::Action action) const {
  msg::Negotiation m;
  m.message(0);  // (Send numbers it; `end` keeps 0)
  m.seq(static_cast<unsigned long long>(step_));
  m.stamp_s(step_ * period_s_);
  m.round(round_);
  m.action(action);
  m.relaxation(0.0);
  m.joint_failed(false);
  return m;
}

void DdsPlannerPool::Send(int p, msg::Negotiation& m) {
  m.message(++serial_[p]);
  out_[p]->Write(m);
  ++counters_.rounds_sent;
  answered_[p] = 0;
  last_[p] = std::move(m);  // for a repeat (AwaitAnswers)
}

template <class T, class P, class Take>
bool DdsPlannerPool::AwaitAnswers(Reader<T, P>& reader, const int& missing, Take take) {
  const auto deadline = After(timeout_s_);
  double slowest = 0.0;  // the longest answer_s of this round's answers
  // The first repeat after kResendAfter_s, or twice as long as the processes took lately to
  // answer (answer_s: a round that only takes long is no loss, its repeats would be written for
  // nothing), at most a quarter of the timeout (protocol.h); the next ones twice as far apart
  // each, up to kResendMost_s or that.
  double wait = std::min(std::max(kResendAfter_s, 2.0 * slow_s_), 0.25 * timeout_s_);
  const double most = std::max(kResendMost_s, wait);
  auto resend = After(wait);
  auto look = After(kSilentLook_s);  // (AllSilent)
  ended_silent_ = false;
  const int processes = layout_.processes();
  Received<T> in;
  for (;;) {
    int unanswered = 0;
    for (int p = 0; p < processes; ++p) unanswered += !gone_[p] && !answered_[p];
    if (unanswered == 0 && missing <= 0) {
      slow_s_ = std::max(slowest, 0.5 * slow_s_);
      return true;
    }
    if (StopRequested()) throw Stopped();
    // What has come first: an answer there is neither late nor in need of a repeat.
    if (!reader.TryTake(&in)) {
      const auto now = Clock::now();
      if (now >= deadline) return false;
      // Processes that died together (a host lost) were each waited for the timeout in its
      // own round, one colour class after another: 6 x 10 s in a period, and the monitor's
      // frame timeout ended the run first. A round whose every unanswered process DDS gave up
      // as silent for the timeout ends now, as at its deadline.
      if (now >= look) {
        if (AllSilent(now)) {
          ended_silent_ = true;
          return false;
        }
        look = After(kSilentLook_s);
      }
      if (now >= resend) {
        // Best effort (protocol.h kResendAfter_s): the message or its answer may have been lost.
        for (int p = 0; p < processes; ++p) {
          if (gone_[p] || answered_[p]) continue;
          out_[p]->Write(last_[p]);
          ++counters_.rounds_resent;
        }
        wait = std::min(2.0 * wait, most);
        resend = After(wait);
      }
      // (every 0.2 s at least, to see whether the world was asked to stop)
      if (!reader.Take(&in, std::min({deadline, resend, After(0.2)}))) continue;
    }
    // A member's answer to another message than the one sent last (a repeat's answer, or one
    // that came late), or its answer again: nothing new. A sample not from the member it names
    // is not an answer; its items are refused one by one (take).
    const int p = in.data.process();
    const bool member = p >= 0 && p < processes && members_->Is(in.sender, PlannerName(p));
    if (member) {
      if (in.data.answers() != serial_[p] || answered_[p]) {
        ++counters_.answers_repeated;
        continue;
      }
      answered_[p] = 1;
      // (a figure of the member's clock; a value that is no time is no hint)
      const double a = in.data.answer_s();
      if (a >= 0.0 && a <= timeout_s_) slowest = std::max(slowest, a);
    }
    take(in);
  }
}

std::string DdsPlannerPool::NoAnswer(const std::string& what, int p) const {
  return what + (ended_silent_ && !answered_[p] ? ", its participant silent for over " + SecondsText(timeout_s_) + " s (given up by DDS)"
                                                : " within " + SecondsText(timeout_s_) + " s");
}

bool DdsPlannerPool::AllSilent(Clock::time_point now) const {
  int unanswered = 0;
  for (int p = 0; p < layout_.processes(); ++p) {
    if (gone_[p] || answered_[p]) continue;
    ++unanswered;
    const auto key = members_->KeyOf(PlannerName(p));
    const auto since = key ? node_->SilentSince(*key) : std::nullopt;
    if (!since || now - *since < std::chrono::duration_cast<Clock::duration>(Seconds(timeout_s_))) return false;
  }
  return unanswered > 0;
}

void DdsPlannerPool::LoseUnanswered() {
  for (int p = 0; p < layout_.processes(); ++p) {
    if (gone_[p] || answered_[p]) continue;
    bool flies = false;
    for (int i = layout_.first(p); i < layout_.end(p); ++i) flies = flies || plays_[i];
    const std::string why = NoAnswer("no answer to negotiation message " + std::to_string(serial_[p]), p);
    // (a lost drone is reported with its reason by the control loop; a process none of whose
    // drones flies now has none to report it)
    if (!flies) std::fprintf(stderr, "world: %s lost: %s (none of its drones flies now)\n", PlannerName(p).c_str(), why.c_str());
    LoseProcess(p, why);
  }
}

void DdsPlannerPool::LoseProcess(int p, const std::string& reason) {
  gone_[p] = true;
  // It is told nothing more: a process that was only slow (frozen for a while) would wait for
  // the world until its silence timer gave up (exit 3, a failure). `end` now lets it exit 0
  // (best effort: WorldShell::AwaitEnds says it again at the end of the run).
  EndProcess(p);
  for (int i = layout_.first(p); i < layout_.end(p); ++i) {
    if (plays_[i]) losses_.push_back({i, reason});
    plays_[i] = false;
  }
}

std::vector<PoolLoss> DdsPlannerPool::TakeLosses() {
  std::vector<PoolLoss> out;
  out.swap(losses_);
  return out;
}

void DdsPlannerPool::CollectTrajectories(std::vector<char> expect, bool check, bool ahead) {
  for (RoundReport& r : reports_) r = RoundReport{};
  int missing = 0;
  for (int i = 0; i < n_; ++i) {
    expect[i] = expect[i] && plays_[i];
    missing += expect[i];
    // A drone that plays again: the command it made ahead before is void.
    if (expect[i] && !check) ahead_ok_[i] = 0;
  }
  RoundReport r;
  std::vector<Vec3> p;
  Commitment c;
  NextBegin next;
  std::string next_why;
  std::vector<int> now;  // the drones whose answers this sample brought
  const bool answered = AwaitAnswers(traj_in_, missing, [&](const Received<msg::Trajectories>& t) {
    // Each trajectory of the sample is checked on its own, as if it had come alone.
    bool own = false;
    now.clear();
    for (const msg::Trajectory& m : t.data.items()) {
      std::string why;
      // (a check's answer carries its gap and no prediction: the plan is as it was)
      if (!FromTrajectory(m, n_, check ? 0 : prediction_points_, &r, &p, &why)) {
        gate_->Drop(kTrajectoryTopic, members_->Describe(t.sender), why);
        continue;
      }
      if (!HostedBy(*members_, gate_, kTrajectoryTopic, t.sender, m.drone(), "a trajectory")) continue;
      ++counters_.trajectories_received;  // of the run's own planners only
      own = true;
      const int i = m.drone();
      // A late sample of a lost planner, or of an earlier round: not an answer.
      if (!expect[i] || reports_[i].answered || m.seq() != static_cast<unsigned long long>(step_) ||
          m.round() != round_) {
        continue;
      }
      reports_[i] = r;
      reports_[i].answered = true;
      if (!check) predictions_[i].swap(p);
      --missing;
      now.push_back(i);
    }
    counters_.trajectory_samples += own;
    // The commands made ahead of the stop: each checked on its own, and taken only from a drone
    // whose answer came in this sample (the stop would have brought it now).
    for (const msg::Command& m : t.data.commands()) {
      std::string why;
      if (!ahead) {
        gate_->Drop(kTrajectoryTopic, members_->Describe(t.sender), "a command made ahead, not asked for");
        continue;
      }
      // (without plan positions: the prediction this answer brought, where predictions are plans)
      const int d = m.drone();
      const bool answered_now = std::find(now.begin(), now.end(), d) != now.end();
      const std::vector<Vec3>* plan = answered_now && prediction_points_ == points_ ? &predictions_[d] : nullptr;
      if (!FromCommand(m, n_, period_steps_, points_, false, &c, &why, prediction_points_, &next, &next_why, plan)) {
        gate_->Drop(kTrajectoryTopic, members_->Describe(t.sender), "a command made ahead: " + why);
        continue;
      }
      if (!HostedBy(*members_, gate_, kTrajectoryTopic, t.sender, m.drone(), "a command")) continue;
      const int i = m.drone();
      if (!answered_now || ahead_ok_[i] || m.seq() != static_cast<unsigned long long>(step_)) {
        gate_->Drop(kTrajectoryTopic, members_->Describe(t.sender),
                    "a command made ahead for drone " + std::to_string(i) + ", whose answer it does not go with");
        continue;
      }
      std::swap(ahead_[i], c);  // (c's buffers are reused by the next one)
      ahead_age_[i] = m.relay_age_s();
      std::swap(ahead_next_[i], next);
      if (!next_why.empty()) gate_->Drop(kTrajectoryTopic, members_->Describe(t.sender), "drone " + std::to_string(i) + "'s next begin: " + next_why);
      ahead_ok_[i] = 1;
    }
  });
  if (answered) return;
  for (int i = 0; i < n_; ++i) {
    if (expect[i] && !reports_[i].answered && plays_[i]) {
      LoseProcess(layout_.process_of(i), NoAnswer("no trajectory for round " + std::to_string(round_), layout_.process_of(i)));
    }
  }
  LoseUnanswered();
}

void DdsPlannerPool::ChainBegins(int steps, bool commit_ahead) {
  chain_steps_ = steps;
  commit_ahead_ = commit_ahead;
}

bool DdsPlannerPool::BegunByPlanners(std::span<const DroneState> states,
                                     const std::vector<bool>& plays) const {
  if (!chained_) return false;
  for (int p = 0; p < layout_.processes(); ++p) {
    if (gone_[p]) continue;
    if (!BegunAtStop(layout_.first(p), layout_.end(p), next_, prediction_points_, states, plays)) {
      return false;
    }
  }
  return true;
}

void DdsPlannerPool::Begin(int step, std::span<const DroneState> states,
                           const std::vector<bool>& plays) {
  const bool chained = BegunByPlanners(states, plays);
  step_ = step;
  round_ = 0;
  for (int i = 0; i < n_; ++i) {
    plays_[i] = plays[i] && !gone_[layout_.process_of(i)];
    commitments_[i].answered = false;
  }
  chained_ = false;
  ahead_ok_.assign(n_, 0);
  // Chained: every planner began the period at the last stop, its roll-outs came with the
  // commands. Either way the next begins are used up.
  for (int i = 0; i < n_; ++i) {
    if (chained) {
      reports_[i] = RoundReport{};
      reports_[i].answered = plays_[i];
      if (plays_[i]) predictions_[i].swap(next_[i].prediction);
    }
    next_[i].prediction.clear();
  }
  if (chained) return;
  // A begin to each process (one that began by itself begins again, from these states).
  for (int p = 0; p < layout_.processes(); ++p) {
    if (gone_[p]) continue;
    msg::Negotiation m = Message(msg::ACTION_BEGIN);
    for (int i = layout_.first(p); i < layout_.end(p); ++i) {
      if (plays_[i]) m.states().push_back(ToMsg(i, states[i]));
    }
    Send(p, m);
  }
  CollectTrajectories(std::vector<char>(n_, 1));
}

void DdsPlannerPool::Play(std::span<const int> members,
                          const std::vector<std::vector<OpponentView>>& neighbours,
                          const RoundRequest& request) {
  std::vector<char> marked(n_, 0);
  for (int i : members) {
    if (plays_[i]) marked[i] = 1;
  }
  std::vector<int> mine;
  // (a check leaves the plans as they are: the commands made ahead hold)
  const bool ahead = commit_ahead_ && !request.check && step_ + 1 < chain_steps_;
  for (int p = 0; p < layout_.processes(); ++p) {
    if (gone_[p]) continue;
    mine.clear();
    for (int i = layout_.first(p); i < layout_.end(p); ++i) {
      if (marked[i]) mine.push_back(i);
    }
    if (mine.empty()) continue;  // only processes with a drone that plays this round
    msg::Negotiation m = Message(request.check ? msg::ACTION_CHECK : msg::ACTION_ITERATE);
    m.relaxation(request.relaxation);
    m.commit_ahead(ahead);
    counters_.predictions_relayed += AppendLists(mine, neighbours, &m, &held_[p]);
    Send(p, m);
  }
  ++round_;
  CollectTrajectories(marked, request.check, ahead);
}

void DdsPlannerPool::Restart() {
  for (int p = 0; p < layout_.processes(); ++p) {
    if (gone_[p]) continue;
    msg::Negotiation m = Message(msg::ACTION_RESTART);
    Send(p, m);
  }
  ++round_;
  ahead_ok_.assign(n_, 0);  // (back to the begin: no plan made ahead holds)
  std::vector<char> all(n_, 1);
  CollectTrajectories(all);
}

void DdsPlannerPool::Stop(const StopRequest& request) {
  std::vector<int> mine;
  chained_ = step_ + 1 < chain_steps_;
  std::vector<char> folded(layout_.processes(), 0);
  for (int p = 0; p < layout_.processes(); ++p) {
    if (gone_[p]) continue;
    // A stop that asks for nothing but the plans, to a process whose playing drones all made
    // their commands ahead with their last answers: no message (the next period's first one
    // tells it the period ended). A process none of whose drones plays gets its stop, as its
    // answer says it is there.
    bool fold = commit_ahead_ && chained_ && !request.joint_failed;
    int playing = 0;
    for (int i = layout_.first(p); fold && i < layout_.end(p); ++i) {
      if (!plays_[i]) continue;
      ++playing;
      fold = ahead_ok_[i] && !(request.gap_check && (*request.gap_check)[i]);
    }
    if (fold && playing > 0) {
      folded[p] = 1;
      ++counters_.stops_folded;
      for (int i = layout_.first(p); i < layout_.end(p); ++i) {
        if (!plays_[i]) continue;
        std::swap(commitments_[i], ahead_[i]);
        std::swap(next_[i], ahead_next_[i]);
        ++counters_.commands_received;
        counters_.relay_age_sum_s += ahead_age_[i];
      }
      continue;
    }
    msg::Negotiation m = Message(msg::ACTION_STOP);
    m.joint_failed(request.joint_failed);
    m.begin_next(chained_);
    mine.clear();
    for (int i = layout_.first(p); i < layout_.end(p); ++i) {
      if (plays_[i] && request.gap_check && (*request.gap_check)[i]) mine.push_back(i);
    }
    counters_.predictions_relayed += AppendLists(mine, *request.gap_lists, &m, &held_[p]);
    Send(p, m);
  }
  ahead_ok_.assign(n_, 0);
  // The commands of every playing drone not taken already.
  int missing = 0;
  for (int i = 0; i < n_; ++i) missing += plays_[i] && !folded[layout_.process_of(i)];
  Commitment c;
  NextBegin next;
  std::string next_why;
  const bool answered = AwaitAnswers(command_in_, missing, [&](const Received<msg::Commands>& in) {
    // Each command of the sample is checked on its own, as if it had come alone.
    bool own = false;
    for (const msg::Command& m : in.data.items()) {
      std::string why;
      if (!FromCommand(m, n_, period_steps_, points_, false, &c, &why, prediction_points_, &next, &next_why)) {
        gate_->Drop(kCommandTopic, members_->Describe(in.sender), why);
        continue;
      }
      if (!HostedBy(*members_, gate_, kCommandTopic, in.sender, m.drone(), "a command")) continue;
      ++counters_.commands_received;  // of the run's own planners only
      own = true;
      counters_.relay_age_sum_s += m.relay_age_s();
      const int i = m.drone();
      if (!plays_[i] || commitments_[i].answered || m.seq() != static_cast<unsigned long long>(step_)) continue;
      commitments_[i] = std::move(c);
      c = Commitment{};
      std::swap(next_[i], next);
      // A malformed next begin costs a begin from the world (Begin), not the command.
      if (!next_why.empty()) gate_->Drop(kCommandTopic, members_->Describe(in.sender), "drone " + std::to_string(i) + "'s next begin: " + next_why);
      --missing;
    }
    counters_.command_samples += own;
  });
  if (answered) return;
  for (int i = 0; i < n_; ++i) {
    if (plays_[i] && !commitments_[i].answered) {
      LoseProcess(layout_.process_of(i), NoAnswer("no command", layout_.process_of(i)));
    }
  }
  LoseUnanswered();
}

void DdsPlannerPool::End(int step) {
  step_ = step;
  // Also to processes declared lost: one that still runs (frozen for a while, or slow) learns the
  // run has ended and exits, instead of waiting out its silence timer (30 s or more) while the
  // launcher waits for it. (Only those not lost are waited for: WorldShell::AwaitEnds.)
  for (int p = 0; p < layout_.processes(); ++p) EndProcess(p);
}

void DdsPlannerPool::EndProcess(int p) {
  msg::Negotiation m = Message(msg::ACTION_END);
  out_[p]->Write(m);
}

}  // namespace dronegame::dds
