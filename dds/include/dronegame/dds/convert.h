#pragma once
// Every conversion between the messages (idl/dronegame.idl) and the core's types, in one place,
// and every check a received sample passes before it is used: ids in range, sizes as expected,
// values finite, enums valid. A From*() returns false (with the reason) for a sample that fails;
// the caller drops it, counts it and logs it with its sender (SampleGate).

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "dronegame/core/comm.h"
#include "dronegame/core/control_loop.h"
#include "dronegame/core/planner.h"
#include "dronegame/core/solver.h"
#include "dronegame/core/types.h"
#include "dronegamePubSubTypes.h"

namespace dronegame::dds {

msg::Vec3 ToMsg(const Vec3& v);
Vec3 FromMsg(const msg::Vec3& m);
msg::DroneState ToMsg(int drone, const DroneState& s);
DroneState FromMsg(const msg::DroneState& m);
msg::Termination ToMsg(Termination t);
/// False for a value outside the enum (a malformed or foreign sample).
bool FromMsg(msg::Termination m, Termination* out);
bool ValidAction(msg::Action a);

msg::SolveStats ToMsg(const SolveSummary& s);
bool FromMsg(const msg::SolveStats& m, SolveSummary* out, std::string* why);
msg::CommCounts ToMsg(bool active, const CommStats& c);
bool FromMsg(const msg::CommCounts& m, CommStats* out, std::string* why);
msg::LostEvent ToMsg(const LostDrone& d);
LostDrone FromMsg(const msg::LostEvent& m);

/// planner -> world: one drone's prediction after a round.
msg::Trajectory ToTrajectory(int drone, std::uint64_t seq, unsigned round, const RoundReport& r,
                             std::span<const Vec3> p_world);
/// The same into *t, its buffers reused.
void FillTrajectory(msg::Trajectory* t, int drone, std::uint64_t seq, unsigned round, const RoundReport& r,
                    std::span<const Vec3> p_world);
/// Checks the drone id (in [0, drones)), the point count and the termination; positions must be
/// finite unless the residual says the round diverged (+inf or NaN, as a diverging paper
/// iteration reports it, and as the joint iteration then sees it).
bool FromTrajectory(const msg::Trajectory& m, int drones, int points, RoundReport* r,
                    std::vector<Vec3>* p_world, std::string* why);

/// planner -> world: a drone's commitment of one period.
/// With next_prediction (not empty), also the state the next period begins from, next_state.
/// Without with_plan, no plan positions: a command made ahead whose plan is the prediction its
/// answer brings (FromCommand's `plan`).
msg::Command ToCommand(int drone, std::uint64_t seq, double stamp_s, const Commitment& c,
                       double relay_age_s, std::uint64_t rounds_received,
                       std::span<const Vec3> next_prediction = {}, const DroneState& next_state = {},
                       bool with_plan = true);
/// The same into *m, its buffers reused.
void FillCommand(msg::Command* m, int drone, std::uint64_t seq, double stamp_s, const Commitment& c,
                 double relay_age_s, std::uint64_t rounds_received,
                 std::span<const Vec3> next_prediction, const DroneState& next_state, bool with_plan);

/// Messages of a sample's sequence kept with their buffers when the sequence is cleared
/// (Recycle), for the next ones (Append): a process that writes samples of the same shapes
/// again and again allocates nothing for them.
template <class M>
class Recycler {
 public:
  void Recycle(std::vector<M>* v) {
    for (M& m : *v) spare_.push_back(std::move(m));
    v->clear();
  }
  M* Append(std::vector<M>* v) {
    if (spare_.empty()) return &v->emplace_back();
    v->push_back(std::move(spare_.back()));
    spare_.pop_back();
    return &v->back();
  }

 private:
  std::vector<M> spare_;
};

/// The next period as a planner began it at the stop (a command's next_prediction, next_state).
struct NextBegin {
  std::vector<Vec3> prediction;  ///< empty: the planner did not begin the drone
  DroneState state;
};
/// Checks the drone id, the sizes (period_steps accelerations, points positions), that the
/// solve time is finite and >= 0, the relay age finite, and the Nash gap is NaN (not asked), +inf or
/// >= 0. With require_finite, also that the plan is finite; without (the world), a plan that is
/// not finite is passed on, so that the control loop decides about it as in-process (its drone
/// is lost, planner.h Negotiation).
/// With `next`, the next period's begin too: none, or next_points finite positions and one finite
/// state. A malformed one does not refuse the command: *next is then empty and *next_why says why.
/// With `plan` (points positions), a command without plan positions has these.
bool FromCommand(const msg::Command& m, int drones, int period_steps, int points,
                 bool require_finite, Commitment* c, std::string* why, int next_points = 0,
                 NextBegin* next = nullptr, std::string* next_why = nullptr,
                 const std::vector<Vec3>* plan = nullptr);

/// The world's delivery counters a frame carries.
struct WorldCounters {
  std::uint64_t trajectories_received = 0, commands_received = 0, rounds_sent = 0,
                predictions_relayed = 0, samples_dropped = 0;
  double startup_s = 0.0;
  double relay_age_sum_s = 0.0;  ///< sum of the commands' relay ages
  /// The samples the run's own trajectories and commands came in (one per planner process and
  /// negotiation message, msg::Trajectories and msg::Commands).
  std::uint64_t trajectory_samples = 0, command_samples = 0;
  /// Stops of a planner process for which no message was sent: its commands came with its last
  /// answers (made ahead of the stop, Negotiation.commit_ahead).
  std::uint64_t stops_folded = 0;
  /// Negotiation messages written again for want of an answer, and answer samples that came
  /// again (planner_pool.h): what the best-effort control topics' repairs cost.
  std::uint64_t rounds_resent = 0, answers_repeated = 0;
};

/// world -> monitor: one control period as the loop's observer saw it, with each drone's solve
/// time and, with plan_step (monitor.plans_every_s), the committed plans.
msg::Frame ToFrame(const StepView& v, bool comm_active, const WorldCounters& counters, bool plan_step);
/// The frame after the last period: the states and counters only.
msg::Frame ToFinalFrame(int step, double t_s, std::span<const DroneState> states,
                        bool comm_active, const CommStats& comm, const WorldCounters& counters);

/// What a frame says, as the monitor uses it.
struct FrameData {
  std::uint64_t seq = 0;
  double t_s = 0.0;
  bool final_frame = false;
  std::vector<DroneState> states;
  std::vector<Vec3> accel;
  std::vector<double> solve_s;             ///< per drone (NaN: not planned); empty when final
  std::vector<std::vector<Vec3>> plans;    ///< per drone, empty: none in this frame
  SolveSummary solve;
  std::vector<LostDrone> lost;
  bool comm_active = false;
  CommStats comm;
  WorldCounters counters;
};
/// Checks the drone count (states, accelerations, solve times), ids, finiteness and enums, and
/// that each plan is of a distinct drone and has `points` finite positions.
bool FromFrame(const msg::Frame& m, int drones, int points, FrameData* out, std::string* why);

/// every process -> world, launcher: who it is, whether it is ready, whether it is done.
msg::Status ToStatus(const std::string& run, const std::string& config, const std::string& participant,
                     const std::string& role, std::span<const int> drones, bool ready, bool done,
                     const std::string& message);

/// world -> launcher: how far the run is.
struct ProgressData {
  std::uint64_t seq = 0;
  double t_s = 0.0, duration_s = 0.0;
  int drones = 0, passed = 0, lost = 0;
};
msg::Progress ToMsg(const ProgressData& p);
/// Checks the times (finite, >= 0) and the counts (within the run's drones).
bool FromMsg(const msg::Progress& m, int drones, ProgressData* out, std::string* why);

/// What one planner process holds of each drone's prediction within a control step: the last
/// one the world sent it of that drone (the world keeps the same record of each process). A
/// prediction the process holds already is sent as a reference, a Prediction without points, so
/// that a neighbour that did not move between two rounds is not sent again. Both sides update
/// the record only with a message that was sent and accepted whole; what was held from another
/// control step counts as not held.
struct HeldPredictions {
  std::uint64_t seq = ~std::uint64_t{0};
  /// By drone id: whether its prediction is held in step `seq`, and the prediction. An entry
  /// not held keeps its storage, so that holding the next step's prediction allocates nothing.
  struct Entry {
    bool held = false;
    std::vector<Vec3> p;
  };
  std::vector<Entry> of;
  /// The prediction of `drone` held from the messages of step `step`, or null (none, or held
  /// from another step).
  const std::vector<Vec3>* Find(std::uint64_t step, int drone) const {
    if (seq != step || drone < 0 || drone >= static_cast<int>(of.size()) || !of[drone].held) return nullptr;
    return &of[drone].p;
  }
  /// Before recording what a message of step `step` holds: a new step forgets every entry
  /// (none is found again, whichever step comes next). The storage of drones held in the step
  /// that ends is kept for the next one, the others' is given back (the memory stays that of
  /// about one step's neighbours, not of every drone ever held).
  void Start(std::uint64_t step) {
    if (seq == step) return;
    for (Entry& e : of) {
      if (!e.held && e.p.capacity() > 0) std::vector<Vec3>().swap(e.p);
      e.held = false;
    }
    seq = step;
  }
  /// Records that `drone`'s prediction `p` is held from the step Start named.
  void Hold(int drone, std::span<const Vec3> p) {
    if (drone >= static_cast<int>(of.size())) of.resize(static_cast<std::size_t>(drone) + 1);
    of[drone].held = true;
    of[drone].p.assign(p.begin(), p.end());
  }
};

/// Whether a and b are the same bits (-0.0 is not 0.0 here, and a NaN equals itself).
bool SameBits(std::span<const Vec3> a, std::span<const Vec3> b);

/// Appends to `m` the neighbour lists of `drones` (a list each, from lists[i]) and each distinct
/// prediction they name once, by slot; with `held`, one the receiving process holds (exactly) as a
/// reference, and `held` then records what it holds after the message. Returns the number of
/// predictions sent with their points.
int AppendLists(std::span<const int> drones, const std::vector<std::vector<OpponentView>>& lists,
                msg::Negotiation* m, HeldPredictions* held = nullptr);

/// What a negotiation message tells a planner process, checked.
struct NegotiationData {
  std::uint64_t seq = 0;
  double stamp_s = 0.0;
  unsigned round = 0;
  msg::Action action = msg::ACTION_END;
  RoundRequest request;
  bool joint_failed = false;
  bool begin_next = false;
  bool commit_ahead = false;  ///< ACTION_ITERATE: answer each player's command too (Negotiation)
  std::vector<std::pair<int, DroneState>> states;
  std::vector<std::vector<Vec3>> predictions;
  /// (drone, its opponents), opponents pointing into predictions.
  std::vector<std::pair<int, std::vector<OpponentView>>> lists;
};
/// Checks the action, that every state and list is for a drone of [first, end) (once each), that
/// list ids are in [0, drones) and not the drone itself, ascending, that slots name predictions,
/// that predictions have `points` points and states are finite. Predictions are finite too,
/// except in the stop of a failed joint iteration (the diverged predictions the Nash gap is then
/// measured against, as in-process).
/// `plan_points` (when > 0) is a second length a prediction may have: what the fault model
/// relays of a drone not heard live is a committed plan (K+1 points) even where live predictions
/// are states (2 points).
/// With `held`, a prediction without points is the one of its drone held (an error if none is),
/// and `held` is updated when the message is accepted (AppendLists).
bool FromNegotiation(const msg::Negotiation& m, int drones, int first, int end, int points,
                     NegotiationData* out, std::string* why, int plan_points = 0,
                     HeldPredictions* held = nullptr);

}  // namespace dronegame::dds
