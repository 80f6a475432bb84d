// dronegame-world: owns the clock of a distributed run (docs/distributed.md).
//
// Lockstep: for each control period it sends every planner process its drones' states, runs the
// negotiation rounds (relaying to each process exactly the predictions its drones' next sweep
// needs, and deciding after each round, as the in-process joint solve does), collects the
// commands, integrates the double integrators exactly, and tells the monitor. A planner that does
// not answer within swarm.planner_timeout_s of wall time is declared lost: its drones fly the
// declared fallback and the others see them as predicted under it.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "dronegame/core/comm.h"
#include "dronegame/core/cost.h"
#include "dronegame/core/dynamics.h"
#include "dronegame/core/error.h"
#include "dronegame/core/scenario.h"
#include "dronegame/core/simulation.h"
#include "dronegame/core/solver.h"
#include "dronegame/core/sweeps.h"
#include "dronegame/dds/protocol.h"
#include "dronegame/io/config.h"
#include "dronegame/io/json.h"

namespace dronegame {
namespace {

using dds::Clock;
using dds::After;
using dds::Seconds;
using octet_t = unsigned char;

void Log(const char* fmt, auto... args) {
  std::fprintf(stdout, fmt, args...);
  std::fputc('\n', stdout);
  std::fflush(stdout);
}

/// What a round's reports of one drone said.
struct Report {
  bool present = false;
  bool has_residual = false;
  double residual = 0.0;
  int iterations = 0;
  int termination = 0;
};

class World {
 public:
  World(const Config& config, const dds::ChildArgs& args)
      : config_(config),
        scenario_(MakeScenario(config.scenario, config.game)),
        n_(static_cast<int>(scenario_.drones.size())),
        layout_{n_, config.swarm.drones_per_process},
        sub_(SubstepsPerPeriod(config.control, config.game)),
        steps_(ControlSteps(config.control, config.sim)),
        margin_(RunningCost(config.game, scenario_.obstacles).cutoff_m()),
        medium_(config.comm, scenario_.seed, scenario_, config.game, config.control.period_s),
        node_({args.domain, args.profile, dds::kWorldName, dds::kWorldParticipantId}),
        traj_in_(node_, dds::kTrajectoryTopic, dds::kControlReader),
        command_in_(node_, dds::kCommandTopic, dds::kControlReader),
        status_in_(node_, dds::kStatusTopic, dds::kStatusReader),
        status_out_(node_, dds::kStatusTopic, dds::kStatusWriter),
        frame_out_(node_, dds::kFrameTopic, dds::kFrameWriter),
        progress_out_(node_, dds::kProgressTopic, dds::kProgressWriter) {
    for (int p = 0; p < layout_.processes(); ++p) {
      negotiation_out_.push_back(std::make_unique<dds::NegotiationWriter>(
          node_, dds::NegotiationTopic(p), dds::kControlWriter));
    }
    states_.resize(n_);
    for (int i = 0; i < n_; ++i) states_[i] = scenario_.drones[i].initial;
    lost_.assign(n_, false);
    gone_.assign(n_, false);
    last_accel_.assign(n_, Vec3::Zero());
    plans_.resize(n_);
    committed_.resize(n_);
    drone_solve_s_.assign(n_, 0.0);
    gaps_.assign(n_, 0.0);
    plays_.assign(n_, true);
    predictions_.resize(n_);
    neighbours_.resize(n_);
    reports_.resize(n_);
    initial_side_.resize(n_);
    for (int i = 0; i < n_; ++i) {
      const DroneSetup& d = scenario_.drones[i];
      initial_side_[i] = d.initial.p_world[d.plane_axis] < 0.0 ? -1 : 1;
    }
  }

  /// Returns the exit code: 0 complete, 1 stopped by a signal, 3 failure.
  int Run() {
    const auto started = Clock::now();
    if (!AwaitReadiness()) return dds::StopRequested() ? 1 : 3;
    startup_s_ = Seconds(Clock::now() - started).count();
    PublishStatus(true, false, "running");
    const auto t0 = Clock::now();
    int s = 0;
    for (; s < steps_; ++s) {
      if (dds::StopRequested()) break;
      Step(s);
    }
    const bool complete = s == steps_;
    // The state the last period led to closes the monitor's last interval.
    msg::Frame last;
    last.seq(static_cast<unsigned long long>(s));
    last.stamp_s(s * config_.control.period_s);
    last.final_frame(true);
    for (int i = 0; i < n_; ++i) last.states().push_back(dds::ToMsg(i, states_[i]));
    FillCounters(&last);
    frame_out_.Write(last);
    PublishProgress(s);
    msg::Negotiation end;
    end.seq(static_cast<unsigned long long>(s));
    end.action(msg::kEnd);
    for (int p = 0; p < layout_.processes(); ++p) {
      if (!ProcessLost(p)) negotiation_out_[p]->Write(end);
    }
    frame_out_.Flush(10.0);
    for (auto& w : negotiation_out_) w->Flush(2.0);
    PublishStatus(true, true, complete ? "complete" : "stopped");
    status_out_.Flush(2.0);
    Log("world: %s after %d of %d steps, %.2f s wall", complete ? "complete" : "stopped", s,
        steps_, Seconds(Clock::now() - t0).count());
    return complete ? 0 : 1;
  }

 private:
  /// Every drone of process p timed out: the process is gone, nothing is sent to it any more.
  /// (A drone crashed by the fault model is lost too, but its process still listens.)
  bool ProcessLost(int p) const {
    for (int i = layout_.first(p); i < layout_.end(p); ++i) {
      if (!gone_[i]) return false;
    }
    return true;
  }

  void PublishStatus(bool ready, bool done, const std::string& message) {
    msg::Status st;
    st.participant(dds::kWorldName);
    st.role("world");
    st.ready(ready);
    st.done(done);
    st.message(message);
    status_out_.Write(st);
  }

  /// The readiness barrier: every planner process and the monitor said ready, and every one of
  /// our endpoints matched its peers.
  bool AwaitReadiness() {
    const int P = layout_.processes();
    std::set<std::string> expected{dds::kMonitorName};
    for (int p = 0; p < P; ++p) expected.insert(dds::PlannerName(p));
    std::set<std::string> ready;
    const auto deadline = After(config_.swarm.startup_timeout_s);
    auto last_log = Clock::now();
    for (;;) {
      dds::Received<msg::Status> st;
      while (status_in_.TryTake(&st)) {
        if (st.data.ready() && expected.count(st.data.participant())) ready.insert(st.data.participant());
      }
      int unmatched = 0;
      for (auto& w : negotiation_out_) unmatched += w->matched() < 1;
      const bool matched = unmatched == 0 && traj_in_.matched() >= P && command_in_.matched() >= P &&
                           frame_out_.matched() >= 1;
      if (ready.size() == expected.size() && matched) {
        Log("world: all %d participants ready and matched", static_cast<int>(expected.size()));
        return true;
      }
      if (dds::StopRequested()) return false;
      if (Clock::now() > deadline) {
        std::string missing;
        int shown = 0, count = 0;
        for (const std::string& e : expected) {
          if (ready.count(e)) continue;
          ++count;
          if (shown++ < 20) missing += (missing.empty() ? "" : ", ") + e;
        }
        if (count > shown) missing += ", ... (" + std::to_string(count) + " in all)";
        std::string msg = "readiness barrier timed out after " +
                          FormatDouble(config_.swarm.startup_timeout_s) + " s: ";
        msg += count ? "not ready: " + missing
                     : "all ready but not all matched (" + std::to_string(unmatched) +
                           " negotiation topics unmatched, trajectory " +
                           std::to_string(traj_in_.matched()) + "/" + std::to_string(P) +
                           ", command " + std::to_string(command_in_.matched()) + "/" +
                           std::to_string(P) + ", frame " + std::to_string(frame_out_.matched()) + "/1)";
        std::fprintf(stderr, "world: %s\n", msg.c_str());
        PublishStatus(false, true, msg);
        status_out_.Flush(2.0);
        return false;
      }
      if (Clock::now() - last_log > std::chrono::seconds(5)) {
        Log("world: waiting, %d of %d participants ready", static_cast<int>(ready.size()),
            static_cast<int>(expected.size()));
        last_log = Clock::now();
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }


  /// The fallback acceleration of a lost drone.
  Vec3 FallbackAccel(int i, const DroneState& x) const {
    return dronegame::FallbackAccel(config_.control.lost_fallback, x, last_accel_[i], config_.game);
  }

  /// A lost drone's prediction: its fallback rolled out over the horizon.
  void PredictLost(int i) {
    std::vector<Vec3>& p = predictions_[i];
    p.resize(config_.game.steps() + 1);
    DroneState x = states_[i];
    p[0] = x.p_world;
    for (int k = 0; k < config_.game.steps(); ++k) {
      x = DoubleIntegrator::ExactStep(x, FallbackAccel(i, x), config_.game.step_s);
      p[k + 1] = x.p_world;
    }
  }

  void DeclareDroneLost(int i, int s, const std::string& reason) {
    if (lost_[i]) return;
    lost_[i] = true;
    const std::string who = dds::PlannerName(layout_.process_of(i));
    msg::LostEvent e;
    e.drone(i);
    e.seq(static_cast<unsigned long long>(s));
    e.stamp_s(s * config_.control.period_s);
    e.participant(who);
    e.reason(reason);
    lost_now_.push_back(e);
    Log("world: step %d: drone %d (%s) declared lost: %s", s, i, who.c_str(), reason.c_str());
  }

  /// Process p did not answer in time: all its drones are lost and it is gone.
  void DeclareLost(int p, int s, const std::string& reason) {
    for (int i = layout_.first(p); i < layout_.end(p); ++i) {
      DeclareDroneLost(i, s, reason);
      gone_[i] = true;
    }
  }

  /// Waits for the trajectories of round `round` of every live drone (with `only`, of the live
  /// drones it marks); a process that misses the deadline is declared lost.
  void CollectTrajectories(int s, int round, const std::vector<char>* only = nullptr) {
    for (auto& r : reports_) r = Report{};
    int missing = 0;
    for (int i = 0; i < n_; ++i) missing += !lost_[i] && (!only || (*only)[i]);
    const auto deadline = After(config_.swarm.planner_timeout_s);
    while (missing > 0) {
      dds::Received<msg::Trajectory> t;
      if (!traj_in_.Take(&t, deadline)) {
        for (int i = 0; i < n_; ++i) {
          if (!lost_[i] && !reports_[i].present && (!only || (*only)[i])) {
            DeclareLost(layout_.process_of(i), s,
                        "no trajectory for round " + std::to_string(round) + " within " +
                            FormatDouble(config_.swarm.planner_timeout_s) + " s");
          }
        }
        return;
      }
      ++trajectories_received_;
      const msg::Trajectory& m = t.data;
      const int i = m.drone();
      if (i < 0 || i >= n_ || lost_[i] || m.seq() != static_cast<unsigned long long>(s) ||
          m.round() != static_cast<unsigned>(round) || reports_[i].present ||
          (only && !(*only)[i])) {
        continue;  // a late sample of a lost planner, or of an earlier round
      }
      if (static_cast<int>(m.p_world().size()) != config_.game.steps() + 1) {
        throw std::runtime_error("drone " + std::to_string(i) + " sent a trajectory of " +
                                 std::to_string(m.p_world().size()) + " points, expected " +
                                 std::to_string(config_.game.steps() + 1));
      }
      Report& r = reports_[i];
      r.present = true;
      r.has_residual = m.has_residual();
      r.residual = m.residual();
      r.iterations = static_cast<int>(m.iterations());
      r.termination = m.termination();
      std::vector<Vec3>& p = predictions_[i];
      p.resize(m.p_world().size());
      for (std::size_t k = 0; k < p.size(); ++k) p[k] = dds::FromMsg(m.p_world()[k]);
      --missing;
    }
  }

  /// Sends `action` to every process that is not gone; with kIterate and kStop, each live drone
  /// marked in `lists` (all live drones when null) gets its neighbour list and the predictions it
  /// names, and a kIterate goes only to processes with a marked drone.
  void Send(int s, int round, octet_t action, double relaxation, Termination termination,
            const std::vector<char>* lists = nullptr) {
    for (int p = 0; p < layout_.processes(); ++p) {
      if (ProcessLost(p)) continue;
      if (action == msg::kIterate && lists) {
        bool any = false;
        for (int i = layout_.first(p); i < layout_.end(p); ++i) any = any || (!lost_[i] && (*lists)[i]);
        if (!any) continue;
      }
      msg::Negotiation m;
      m.seq(static_cast<unsigned long long>(s));
      m.stamp_s(s * config_.control.period_s);
      m.round(static_cast<unsigned>(round));
      m.action(action);
      m.relaxation(relaxation);
      m.termination(static_cast<octet_t>(termination));
      if (action == msg::kBegin) {
        for (int i = layout_.first(p); i < layout_.end(p); ++i) {
          if (!lost_[i]) m.states().push_back(dds::ToMsg(i, medium_.active() ? medium_.ObserveOwn(i, s, states_[i]) : states_[i]));
        }
      }
      if (action == msg::kIterate || action == msg::kStop) {
        // Each distinct prediction once; the lists point at it by slot.
        std::map<const std::vector<Vec3>*, int> slot_of;
        for (int i = layout_.first(p); i < layout_.end(p); ++i) {
          if (lost_[i] || (lists && !(*lists)[i])) continue;
          msg::NeighbourList nl;
          nl.drone(i);
          for (const OpponentView& o : neighbours_[i]) {
            auto [it, fresh] = slot_of.emplace(o.p_world, static_cast<int>(slot_of.size()));
            if (fresh) {
              msg::Prediction pr;
              pr.drone(o.id);
              pr.p_world().reserve(o.p_world->size());
              for (const Vec3& v : *o.p_world) pr.p_world().push_back(dds::ToMsg(v));
              m.predictions().push_back(std::move(pr));
            }
            nl.ids().push_back(o.id);
            nl.slots().push_back(it->second);
          }
          m.neighbours().push_back(std::move(nl));
        }
        predictions_relayed_ += m.predictions().size();
      }
      negotiation_out_[p]->Write(m);
      ++rounds_sent_;
    }
  }

  /// What the sweeps and the Nash gap read (sweeps.h): every drone's prediction (a lost drone's
  /// under its fallback, seen as the in-process run sees it), who plays, the views.
  SweepInputs Inputs() {
    live_.resize(n_);
    plays_.assign(n_, false);
    for (int i = 0; i < n_; ++i) {
      if (lost_[i] && !views_) PredictLost(i);
      live_[i] = &predictions_[i];
      plays_[i] = !lost_[i];
    }
    return SweepInputs{live_, &plays_, views_, margin_};
  }

  /// The neighbour lists for the Nash gap at kStop, of the live drones GapChecks names (all of
  /// them without a sweep record).
  void ListsForStop(const SweepRecord* record) {
    const SweepInputs in = Inputs();
    std::vector<int> members;
    for (int i = 0; i < n_; ++i) {
      if (plays_[i]) members.push_back(i);
    }
    MemberNeighbours(in, members, &neighbours_);
    GapChecks(record, neighbours_, plays_, &gap_check_);
  }

  /// newton: the Gauss-Seidel sweeps of the period (sweeps.h), each colour class one round.
  class RemotePlayers final : public SweepPlayers {
   public:
    RemotePlayers(World* w, int s) : w_(w), s_(s) {}
    void Play(std::span<const int> members, const std::vector<std::vector<OpponentView>>& neighbours,
              std::vector<ResponseReport>* out) override {
      World& w = *w_;
      std::vector<char> marked(w.n_, 0);
      for (int i : members) marked[i] = 1;
      w.neighbours_ = neighbours;
      w.Send(s_, round_, msg::kIterate, 0.0, Termination::kConverged, &marked);
      ++round_;
      w.CollectTrajectories(s_, round_, &marked);
      for (int i : members) {
        const Report& r = w.reports_[i];
        if (!r.present) {
          // Lost this round: it plays no more, and the others see it under its fallback.
          if (w.lost_[i] && !w.views_) w.PredictLost(i);
          continue;
        }
        (*out)[i] = {r.iterations, r.residual, static_cast<Termination>(r.termination)};
      }
      for (int i = 0; i < w.n_; ++i) w.plays_[i] = !w.lost_[i];
    }
    int round() const { return round_; }

   private:
    World* w_;
    int s_;
    int round_ = 0;
  };

  /// The neighbours of every live drone, with the prediction of each it uses: the same culling
  /// as the in-process joint solve (JointSolver::FindNeighbours).
  void FindNeighbours() {
    for (auto& l : neighbours_) l.clear();
    if (!views_) {
      std::vector<const std::vector<Vec3>*> positions(n_);
      for (int i = 0; i < n_; ++i) {
        // Without the fault model a lost drone is still heard: predicted under its fallback.
        if (lost_[i]) PredictLost(i);
        positions[i] = &predictions_[i];
      }
      FindNeighbourIds(positions, margin_, &neighbour_ids_);
      for (int i = 0; i < n_; ++i) {
        if (lost_[i]) continue;  // lost drones play no more, but the others still avoid them
        for (int j : neighbour_ids_[i]) neighbours_[i].push_back({j, &predictions_[j]});
      }
      return;
    }
    // Under the fault model: each drone's box against its own view of each other (comm.h).
    std::vector<const std::vector<Vec3>*> live(n_);
    std::vector<bool> plays(n_);
    for (int i = 0; i < n_; ++i) {
      live[i] = &predictions_[i];
      plays[i] = !lost_[i];
    }
    CullViews(live, *views_, plays, margin_, &neighbours_);
  }

  void Step(int s) {
    const auto t0 = Clock::now();
    const bool exact = config_.control.rounds == 0;
    IterationControl control(config_.solver);
    RoundsSummary practical(n_, config_.solver.relaxation);

    views_ = nullptr;
    if (medium_.active()) {
      for (int i = 0; i < n_; ++i) {
        if (medium_.Crashed(i, s * config_.control.period_s)) DeclareDroneLost(i, s, "crash (comm.crash)");
      }
      views_ = &medium_.BeginStep(s, states_, lost_);
    }
    int round = 0;
    Send(s, round, msg::kBegin, 0.0, Termination::kConverged);
    Termination termination = Termination::kConverged;
    const bool newton = config_.solver.method == SolverMethod::kNewton;
    SolveSummary swept;
    SweepRecord record;
    if (newton) {
      CollectTrajectories(s, round);
      RemotePlayers players(this, s);
      const int max_sweeps = exact ? config_.solver.max_sweeps : config_.control.rounds;
      swept = RunSweeps(config_.solver, max_sweeps, Inputs(), &players, &record);
      round = players.round();
      termination = swept.termination;
    }
    for (; !newton;) {
      CollectTrajectories(s, round);
      IterationControl::Action action = IterationControl::Action::kContinue;
      if (exact) {
        bool any = false;
        double r = 0.0;
        for (int i = 0; i < n_; ++i) {
          if (lost_[i] || !reports_[i].has_residual) continue;
          any = true;
          r = CombineResidual(r, reports_[i].residual);
        }
        if (any) action = control.Record(r);
        termination = control.summary().termination;
      } else {
        practical.BeginRound();
        for (int i = 0; i < n_; ++i) {
          if (lost_[i] || !reports_[i].has_residual) continue;
          practical.Add(i, reports_[i].iterations, reports_[i].residual,
                        static_cast<Termination>(reports_[i].termination));
        }
        if (round >= config_.control.rounds) action = IterationControl::Action::kStop;
        termination = practical.summary().termination;
      }
      int live = 0;
      for (int i = 0; i < n_; ++i) live += !lost_[i];
      if (action == IterationControl::Action::kStop || live == 0) break;
      ++round;
      if (action == IterationControl::Action::kRestart) {
        Send(s, round - 1, msg::kRestart, control.relaxation(), termination);
        continue;
      }
      FindNeighbours();
      Send(s, round - 1, msg::kIterate, exact ? control.relaxation() : 0.0, termination);
    }
    ListsForStop(newton ? &record : nullptr);
    Send(s, round, msg::kStop, 0.0, termination, &gap_check_);
    CollectCommands(s);

    SolveSummary summary = newton ? swept : exact ? control.summary() : practical.summary();
    summary.fallback = summary.fallback || any_fallback_;
    summary.seconds = Seconds(Clock::now() - t0).count();
    int live = 0;
    double solve_sum = 0.0, solve_max = 0.0;
    for (int i = 0; i < n_; ++i) {
      if (lost_[i]) continue;
      ++live;
      solve_sum += drone_solve_s_[i];
      solve_max = std::max(solve_max, drone_solve_s_[i]);
    }
    if (exact && !newton) ShareJointOutcome(live, &summary);
    if (live > 0) {
      summary.max_drone_solve_s = solve_max;
      summary.mean_drone_solve_s = solve_sum / live;
    }
    for (int i = 0; i < n_; ++i) {
      plays_[i] = !lost_[i];
      if (!gap_check_[i]) gaps_[i] = 0.0;  // answered the final predictions already (GapChecks)
    }
    RecordNashGap(gaps_, plays_, config_.solver, &summary);
    if (medium_.active()) {
      std::vector<const std::vector<Vec3>*> plans(n_, nullptr);
      for (int i = 0; i < n_; ++i) {
        if (!lost_[i]) plans[i] = &committed_[i];
      }
      medium_.EndStep(s, plans);
    }
    PublishFrame(s, summary);
    Integrate();
    PublishProgress(s + 1);
  }

  void CollectCommands(int s) {
    std::vector<bool> got(n_, false);
    gaps_.assign(n_, std::nan(""));
    any_fallback_ = false;
    int missing = 0;
    for (int i = 0; i < n_; ++i) missing += !lost_[i];
    const auto deadline = After(config_.swarm.planner_timeout_s);
    while (missing > 0) {
      dds::Received<msg::Command> c;
      if (!command_in_.Take(&c, deadline)) {
        for (int i = 0; i < n_; ++i) {
          if (!lost_[i] && !got[i]) {
            DeclareLost(layout_.process_of(i), s,
                        "no command within " + FormatDouble(config_.swarm.planner_timeout_s) + " s");
          }
        }
        break;
      }
      ++commands_received_;
      const msg::Command& m = c.data;
      const int i = m.drone();
      if (i < 0 || i >= n_ || lost_[i] || got[i] || m.seq() != static_cast<unsigned long long>(s)) continue;
      if (static_cast<int>(m.a_world().size()) != sub_) {
        throw std::runtime_error("drone " + std::to_string(i) + " sent " +
                                 std::to_string(m.a_world().size()) + " accelerations, expected " +
                                 std::to_string(sub_));
      }
      plans_[i].resize(sub_);
      for (int k = 0; k < sub_; ++k) plans_[i][k] = dds::FromMsg(m.a_world()[k]);
      committed_[i].resize(m.p_world().size());
      for (std::size_t k = 0; k < m.p_world().size(); ++k) committed_[i][k] = dds::FromMsg(m.p_world()[k]);
      any_fallback_ = any_fallback_ || m.fallback();
      drone_solve_s_[i] = m.solve_s();
      gaps_[i] = m.nash_gap();
      got[i] = true;
      --missing;
    }
  }

  void FillCounters(msg::Frame* f) const {
    f->trajectories_received(trajectories_received_);
    f->commands_received(commands_received_);
    f->rounds_sent(rounds_sent_);
    f->predictions_relayed(predictions_relayed_);
    f->startup_s(startup_s_);
    const CommStats& c = medium_.stats();
    f->comm_active(medium_.active());
    f->comm_sent(c.sent);
    f->comm_delivered(c.delivered);
    f->comm_dropped(c.dropped);
    f->comm_out_of_range(c.out_of_range);
    f->comm_delayed(c.delayed);
    f->comm_silenced(c.silenced);
    f->comm_uses_live(c.uses_live);
    f->comm_uses_shifted(c.uses_shifted);
    f->comm_uses_state(c.uses_state);
    f->comm_unknown(c.unknown);
    f->comm_age_sum_s(c.age_sum_s);
    f->comm_age_histogram(std::vector<int64_t>(c.age_histogram.begin(), c.age_histogram.end()));
    std::vector<int64_t> classes;
    for (const LinkClassStats& k : c.classes) {
      classes.insert(classes.end(), {k.from_group, k.to_group, k.sent, k.delivered, k.dropped, k.delayed});
    }
    f->comm_classes(classes);
  }

  void PublishFrame(int s, const SolveSummary& summary) {
    msg::Frame f;
    f.seq(static_cast<unsigned long long>(s));
    f.stamp_s(s * config_.control.period_s);
    f.final_frame(false);
    for (int i = 0; i < n_; ++i) {
      f.states().push_back(dds::ToMsg(i, states_[i]));
      f.a_world().push_back(dds::ToMsg(lost_[i] ? FallbackAccel(i, states_[i]) : plans_[i][0]));
    }
    f.termination(static_cast<octet_t>(summary.termination));
    f.iterations(static_cast<unsigned>(summary.iterations));
    f.attempts(static_cast<unsigned>(summary.attempts));
    f.residual(summary.residual);
    f.relaxation(summary.relaxation);
    f.fallback(summary.fallback);
    f.solve_s(summary.seconds);
    f.unconverged_drones(summary.unconverged_drones);
    f.diverged_drones(summary.diverged_drones);
    f.max_drone_solve_s(summary.max_drone_solve_s);
    f.mean_drone_solve_s(summary.mean_drone_solve_s);
    f.nash_gap(summary.nash_gap);
    f.gap_unconverged_drones(summary.gap_unconverged_drones);
    f.sweeps(static_cast<unsigned>(summary.sweeps));
    f.colours(static_cast<unsigned>(summary.colours));
    f.lost(lost_now_);
    lost_now_.clear();
    FillCounters(&f);
    frame_out_.Write(f);
  }

  void Integrate() {
    const double h = config_.game.step_s;
    for (int i = 0; i < n_; ++i) {
      for (int k = 0; k < sub_; ++k) {
        const Vec3 a = lost_[i] ? FallbackAccel(i, states_[i]) : plans_[i][k];
        states_[i] = DoubleIntegrator::ExactStep(states_[i], a, h);
        last_accel_[i] = a;
      }
    }
  }

  void PublishProgress(int steps_done) {
    msg::Progress p;
    p.seq(static_cast<unsigned long long>(steps_done));
    p.stamp_s(steps_done * config_.control.period_s);
    p.duration_s(config_.sim.duration_s);
    p.drones(n_);
    int passed = 0, lost = 0;
    for (int i = 0; i < n_; ++i) {
      const DroneSetup& d = scenario_.drones[i];
      const int side = states_[i].p_world[d.plane_axis] < 0.0 ? -1 : 1;
      passed += side != initial_side_[i];
      lost += lost_[i];
    }
    p.passed(passed);
    p.lost(lost);
    progress_out_.Write(p);
  }

  const Config& config_;
  Scenario scenario_;
  int n_;
  dds::Layout layout_;
  int sub_;
  int steps_;
  double margin_;
  CommMedium medium_;
  dds::Node node_;
  dds::TrajectoryReader traj_in_;
  dds::CommandReader command_in_;
  dds::StatusReader status_in_;
  dds::StatusWriter status_out_;
  dds::FrameWriter frame_out_;
  dds::ProgressWriter progress_out_;
  std::vector<std::unique_ptr<dds::NegotiationWriter>> negotiation_out_;

  std::vector<DroneState> states_;
  std::vector<bool> lost_;
  std::vector<bool> gone_;
  std::vector<Vec3> last_accel_;
  std::vector<std::vector<Vec3>> plans_;
  std::vector<std::vector<Vec3>> predictions_;
  std::vector<std::vector<int>> neighbour_ids_;
  std::vector<std::vector<OpponentView>> neighbours_;
  std::vector<std::vector<Vec3>> committed_;  // each drone's committed plan (positions)
  std::vector<double> drone_solve_s_;  // each drone's reported solve time of the step
  std::vector<double> gaps_;           // each drone's reported Nash gap of the step
  std::vector<const std::vector<Vec3>*> live_;  // Inputs()
  std::vector<bool> plays_;
  std::vector<char> gap_check_;
  const LinkViews* views_ = nullptr;
  std::vector<Report> reports_;
  std::vector<int> initial_side_;
  std::vector<msg::LostEvent> lost_now_;
  bool any_fallback_ = false;
  double startup_s_ = 0.0;
  unsigned long long trajectories_received_ = 0, commands_received_ = 0, rounds_sent_ = 0,
                     predictions_relayed_ = 0;
};

int Main(const dds::ChildArgs& args) {
  const Config config = LoadConfig(args.config, {});
  World world(config, args);
  return world.Run();
}

}  // namespace
}  // namespace dronegame

int main(int argc, char** argv) {
  return dronegame::dds::RunChild("world", dronegame::Main, argc, argv, false);
}
