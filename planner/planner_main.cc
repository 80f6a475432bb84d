// dronegame-planner: the planners of one or more drones (swarm.drones_per_process), each its own
// agent of the game, driven by the world's negotiation rounds (docs/distributed.md).
//
// Exact mode (swarm.rounds: exact): each round is one iteration of the joint solve for our drones
// (backward sweep against the relayed predictions, relaxation, roll-out), so the fixed point and
// every intermediate value equal the in-process run's. Practical mode (swarm.rounds: n): each
// round is a whole local best response against the predictions of the round before.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "dronegame/core/dynamics.h"
#include "dronegame/core/error.h"
#include "dronegame/core/scenario.h"
#include "dronegame/core/simulation.h"
#include "dronegame/core/solver.h"
#include "dronegame/dds/protocol.h"
#include "dronegame/io/config.h"

namespace dronegame {
namespace {

using dds::Clock;
using dds::After;
using dds::Seconds;

class Planner {
 public:
  Planner(const Config& config, const dds::ChildArgs& args)
      : config_(config),
        scenario_(MakeScenario(config.scenario, config.game)),
        layout_{static_cast<int>(scenario_.drones.size()), config.swarm.drones_per_process},
        process_(args.process),
        name_(dds::PlannerName(args.process)),
        sub_(SubstepsPerPeriod(config.control, config.game)),
        paper_exact_(config.solver.method == SolverMethod::kPaper && config.control.rounds == 0),
        node_({args.domain, args.profile, name_, dds::PlannerParticipantId(args.process)}),
        negotiation_in_(node_, dds::NegotiationTopic(args.process), dds::kControlReader),
        traj_out_(node_, dds::kTrajectoryTopic, dds::kControlWriter),
        command_out_(node_, dds::kCommandTopic, dds::kControlWriter),
        plan_out_(node_, dds::kPlanTopic, dds::kFeedWriter),
        status_out_(node_, dds::kStatusTopic, dds::kStatusWriter) {
    if (process_ >= layout_.processes()) {
      throw InputError("--process " + std::to_string(process_) + ": the run has only " +
                       std::to_string(layout_.processes()) + " planner processes");
    }
    auto model = std::make_shared<DoubleIntegrator>(config.game.prediction);
    for (int i = layout_.first(process_); i < layout_.end(process_); ++i) {
      drones_.push_back(
          Drone{i, AgentSolver(config.game, scenario_.obstacles, model, config.solver.method)});
    }
    // The world may wait planner_timeout_s for another planner before it answers us.
    world_timeout_s_ = std::max(30.0, 3.0 * config.swarm.planner_timeout_s);
  }

  int Run() {
    if (!AwaitReadiness()) return dds::StopRequested() ? 1 : 3;
    for (;;) {
      dds::Received<msg::Negotiation> in;
      const double wait = first_ ? config_.swarm.startup_timeout_s + world_timeout_s_ : world_timeout_s_;
      if (!dds::TakeUnlessStopped(negotiation_in_, &in, wait)) {
        if (dds::StopRequested()) return 1;
        std::fprintf(stderr, "%s: no word from the world for %.0f s; giving up\n", name_.c_str(), wait);
        return 3;
      }
      first_ = false;
      ++received_;
      relay_age_sum_ += dds::SystemSeconds() - in.source_s;
      const msg::Negotiation& m = in.data;
      switch (m.action()) {
        case msg::kBegin: Begin(m); break;
        case msg::kIterate: Iterate(m); break;
        case msg::kRestart: Restart(m); break;
        case msg::kStop: Stop(m); break;
        case msg::kEnd:
          std::printf("%s: end of run after %llu negotiation messages\n", name_.c_str(), received_);
          traj_out_.Flush(2.0);
          command_out_.Flush(2.0);
          return 0;
        default: throw std::runtime_error("unknown negotiation action " + std::to_string(m.action()));
      }
    }
  }

 private:
  struct Drone {
    int id;
    AgentSolver agent;
    bool active = false;      // a state arrived for it this step
    bool fell_back = false;   // its last best response fell back (practical mode)
    double solve_s = 0.0;     // time spent on it this step
  };

  bool AwaitReadiness() {
    const auto deadline = After(config_.swarm.startup_timeout_s);
    auto next_log = After(5.0);
    while (!(negotiation_in_.matched() >= 1 && traj_out_.matched() >= 1 &&
             command_out_.matched() >= 2 && plan_out_.matched() >= 1)) {
      if (dds::StopRequested()) return false;
      if (Clock::now() > deadline) {
        std::fprintf(stderr, "%s: the world and the monitor were not matched within %.0f s\n",
                     name_.c_str(), config_.swarm.startup_timeout_s);
        return false;
      }
      if (Clock::now() > next_log) {
        std::printf("%s: waiting for matches: negotiation %d/1, trajectory %d/1, command %d/2\n",
                    name_.c_str(), negotiation_in_.matched(), traj_out_.matched(),
                    command_out_.matched());
        std::fflush(stdout);
        next_log = After(5.0);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    msg::Status st;
    st.participant(name_);
    st.role("planner");
    for (const Drone& d : drones_) st.drones().push_back(d.id);
    st.ready(true);
    status_out_.Write(st);
    std::printf("%s: matched the world and the monitor; ready\n", name_.c_str());
    std::fflush(stdout);
    return true;
  }

  Drone* Find(int id) {
    const int k = id - layout_.first(process_);
    return k >= 0 && k < static_cast<int>(drones_.size()) ? &drones_[k] : nullptr;
  }

  void Publish(const Drone& d, const msg::Negotiation& m, unsigned round, bool has_residual,
               double residual, int iterations, Termination termination,
               dds::TrajectoryWriter* to = nullptr) {
    msg::Trajectory t;
    t.drone(d.id);
    t.seq(m.seq());
    t.round(round);
    t.has_residual(has_residual);
    t.residual(residual);
    t.iterations(static_cast<unsigned>(iterations));
    t.termination(static_cast<unsigned char>(termination));
    const std::vector<Vec3>& p = d.agent.trajectory().p_world;
    t.p_world().reserve(p.size());
    for (const Vec3& v : p) t.p_world().push_back(dds::ToMsg(v));
    (to ? *to : traj_out_).Write(t);
  }

  void Begin(const msg::Negotiation& m) {
    for (Drone& d : drones_) d.active = false;
    for (const msg::DroneState& s : m.states()) {
      Drone* d = Find(s.drone());
      if (!d) throw std::runtime_error("state of drone " + std::to_string(s.drone()) + " sent to " + name_);
      const auto t0 = Clock::now();
      d->active = true;
      d->fell_back = false;
      d->agent.Begin(dds::FromMsg(s), scenario_.drones[d->id].desired, config_.solver.warm_start, sub_);
      d->agent.Forward();
      d->solve_s = Seconds(Clock::now() - t0).count();
      Publish(*d, m, 0, false, 0.0, 0, Termination::kConverged);
    }
  }

  /// The relayed predictions; each list names its own by slot, in ascending id order.
  void ReadPredictions(const msg::Negotiation& m) {
    predictions_.resize(m.predictions().size());
    for (std::size_t q = 0; q < predictions_.size(); ++q) {
      const msg::Prediction& pr = m.predictions()[q];
      std::vector<Vec3>& p = predictions_[q];
      p.resize(pr.p_world().size());
      for (std::size_t k = 0; k < p.size(); ++k) p[k] = dds::FromMsg(pr.p_world()[k]);
    }
  }

  /// The drone a neighbour list is for, with opponents_ set to its opponents.
  Drone* Opponents(const msg::NeighbourList& nl) {
    Drone* d = Find(nl.drone());
    if (!d || !d->active) throw std::runtime_error("neighbours of a drone " + name_ + " does not fly");
    opponents_.clear();
    if (nl.slots().size() != nl.ids().size()) throw std::runtime_error("neighbour list without slots");
    for (std::size_t q = 0; q < nl.ids().size(); ++q) {
      const int slot = nl.slots()[q];
      if (slot < 0 || slot >= static_cast<int>(predictions_.size())) {
        throw std::runtime_error("prediction slot " + std::to_string(slot) + " missing");
      }
      opponents_.push_back({nl.ids()[q], &predictions_[slot]});
    }
    return d;
  }

  void Iterate(const msg::Negotiation& m) {
    ReadPredictions(m);
    for (const msg::NeighbourList& nl : m.neighbours()) {
      const auto t0 = Clock::now();
      Drone* d = Opponents(nl);
      if (paper_exact_) {
        const double r = d->agent.BackwardRelax(opponents_, m.relaxation());
        d->agent.Forward();
        d->solve_s += Seconds(Clock::now() - t0).count();
        Publish(*d, m, m.round() + 1, true, r, 1, Termination::kConverged);
      } else {
        const SolveSummary s = d->agent.BestResponse(opponents_, config_.solver);
        d->fell_back = s.fallback;
        d->solve_s += Seconds(Clock::now() - t0).count();
        Publish(*d, m, m.round() + 1, true, s.residual, s.iterations, s.termination);
      }
    }
  }

  void Restart(const msg::Negotiation& m) {
    for (Drone& d : drones_) {
      if (!d.active) continue;
      d.agent.Restart();
      d.agent.Forward();
      Publish(d, m, m.round() + 1, false, 0.0, 0, Termination::kConverged);
    }
  }

  void Stop(const msg::Negotiation& m) {
    // Exact mode: a diverged joint iteration sends every drone back to its previous plan, as in
    // JointSolver::Solve. Practical mode: each best response fell back (or not) by itself, as in
    // JointSolver::SolveRounds.
    const bool diverged = paper_exact_ &&
                          static_cast<Termination>(m.termination()) == Termination::kDiverged;
    // Each drone's Nash gap is measured against the predictions and lists the stop carries.
    ReadPredictions(m);
    std::map<int, const msg::NeighbourList*> lists;
    for (const msg::NeighbourList& nl : m.neighbours()) lists[nl.drone()] = &nl;
    for (Drone& d : drones_) {
      if (!d.active) continue;
      bool fallback = diverged;
      if (diverged) {
        d.agent.Fallback();
      } else {
        fallback = !d.agent.FinishOrFallback() || d.fell_back;
      }
      d.agent.Accept();
      double gap = std::nan("");
      if (auto it = lists.find(d.id); it != lists.end()) {
        Opponents(*it->second);
        gap = d.agent.NashGap(opponents_, config_.solver);
      }
      msg::Command c;
      c.drone(d.id);
      c.seq(m.seq());
      c.stamp_s(m.stamp_s());
      for (int k = 0; k < sub_; ++k) c.a_world().push_back(dds::ToMsg(d.agent.trajectory().a_world[k]));
      for (const Vec3& p : d.agent.trajectory().p_world) c.p_world().push_back(dds::ToMsg(p));
      c.fallback(fallback);
      c.solve_s(d.solve_s);
      c.nash_gap(gap);
      c.relay_age_s(received_ ? relay_age_sum_ / static_cast<double>(received_) : 0.0);
      c.rounds_received(received_);
      command_out_.Write(c);
      Publish(d, m, m.round(), false, 0.0, 0, Termination::kConverged, &plan_out_);
    }
  }

  const Config& config_;
  Scenario scenario_;
  dds::Layout layout_;
  int process_;
  std::string name_;
  int sub_;
  bool paper_exact_;  // one round = one iteration of the paper's joint iteration
  double world_timeout_s_ = 30.0;
  bool first_ = true;
  unsigned long long received_ = 0;
  double relay_age_sum_ = 0.0;
  dds::Node node_;
  dds::NegotiationReader negotiation_in_;
  dds::TrajectoryWriter traj_out_;
  dds::CommandWriter command_out_;
  dds::TrajectoryWriter plan_out_;
  dds::StatusWriter status_out_;
  std::vector<Drone> drones_;
  std::vector<std::vector<Vec3>> predictions_;
  std::vector<OpponentView> opponents_;
};

int Main(const dds::ChildArgs& args) {
  const Config config = LoadConfig(args.config, {});
  Planner planner(config, args);
  return planner.Run();
}

}  // namespace
}  // namespace dronegame

int main(int argc, char** argv) {
  return dronegame::dds::RunChild("planner", dronegame::Main, argc, argv, true);
}
