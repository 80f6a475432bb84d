#pragma once
// The communication fault model (docs/comm.md): which predicted trajectories reach which drone,
// when, and what a planner uses instead when nothing fresh arrived. Every decision is a seeded
// function of (seed, sender, receiver, control step) in simulation time, so the in-process run
// and the world process of a distributed run (which relays every prediction) make the same ones.
//
// A drone's message of control step s is its plan of that step. It reaches drone i:
//  - live, when it is delivered with no delay: i negotiates against j's current predictions,
//    round after round, as without faults (loss 0 and delay 0 is exactly the fault-free run);
//  - late, when delayed: from t_s + delay on, i uses it shifted to the current time while it is
//    at most max_age_s old;
//  - never, when lost (independent loss, Gilbert-Elliott bursts, range, loss growing with
//    distance, a silent or crashed sender). Then i keeps using the newest message it has, and
//    once that is older than max_age_s predicts j at constant velocity from the state the
//    message carried, as i observed it (with sensing noise).

#include <cmath>
#include <cstdint>
#include <deque>
#include <limits>
#include <span>
#include <string>
#include <map>
#include <tuple>
#include <vector>

#include "dronegame/core/params.h"
#include "dronegame/core/scenario.h"
#include "dronegame/core/types.h"

namespace dronegame {

enum class JitterDistribution { kUniform, kExponential, kHalfNormal };

/// One link class's faults.
struct LinkFaults {
  double delay_s = 0.0;    ///< constant delay [s], >= 0
  double jitter_s = 0.0;   ///< jitter scale [s], >= 0: uniform on [0, j], exponential of mean j, |N(0, j)|
  JitterDistribution jitter = JitterDistribution::kUniform;
  double loss = 0.0;          ///< independent loss probability, [0, 1]
  double burst_enter = 0.0;   ///< Gilbert-Elliott: P(good -> bad) per message, [0, 1]
  double burst_leave = 1.0;   ///< P(bad -> good) per message, (0, 1]
  double burst_loss = 1.0;    ///< loss probability in the bad state, [0, 1]
  double range_m = std::numeric_limits<double>::infinity();  ///< nothing arrives beyond, > 0
  double loss_per_m = 0.0;    ///< extra loss probability per metre of distance, >= 0
};

/// Overrides for the links one drone or one group sends or receives on (docs/comm.md).
struct LinkOverride {
  int group = -1;  ///< this group's links, or
  int drone = -1;  ///< this drone's links
  LinkFaults faults;
};

struct SilentInterval {
  int drone = 0;
  double from_s = 0.0, to_s = 0.0;  ///< publishes nothing in [from, to)
};
struct CrashEvent {
  int drone = 0;
  double at_s = 0.0;  ///< its planner stops for good at the first control instant >= at_s
};

struct CommOptions {
  LinkFaults faults;
  std::vector<LinkOverride> overrides;  ///< the most specific applies (CommMedium::FaultsOf)
  double position_noise_m = 0.0;   ///< std dev of the observed position of another drone
  double velocity_noise_mps = 0.0; ///< std dev of the observed velocity of another drone
  double own_position_noise_m = 0.0;
  double own_velocity_noise_mps = 0.0;
  double max_age_s = 1.0;  ///< older predictions give way to constant velocity from the last state
  std::vector<SilentInterval> silent;
  std::vector<CrashEvent> crash;

  /// False when nothing above differs from a perfect network (the fault-free code path runs).
  bool Active() const;
};

/// What drone i knows of drone j during one control step's negotiation.
struct LinkView {
  int id = -1;
  bool live = false;                          ///< j's current predictions, round by round
  const std::vector<Vec3>* p_world = nullptr;  ///< otherwise this fixed prediction
  const Box* box = nullptr;                    ///< and its bounding box (receivers share both)
};
/// Per receiver, the senders it knows of, ids ascending.
using LinkViews = std::vector<std::vector<LinkView>>;

/// Messages of one link class: from drones of one group to drones of another (or the same).
struct LinkClassStats {
  int from_group = 0, to_group = 0;
  long long sent = 0, delivered = 0, dropped = 0, delayed = 0;
};

/// Upper edges [s] of the prediction-age histogram bins; bin 0 holds the live ones (age 0), the
/// last everything above the last edge.
inline constexpr double kAgeEdges[] = {0.0, 0.1, 0.2, 0.5, 1.0, 2.0};
inline constexpr int kAgeBins = 7;

/// A mean age of `uses` views whose ages sum to `age_periods` control periods, in seconds: the
/// mean in periods over the control frequency, so that whole and half periods come out as they
/// read (3 periods of 0.1 s: 0.3 s, where 3 x 0.1 is 0.30000000000000004).
inline double MeanAgeSeconds(long long age_periods, long long uses, double period_s) {
  return static_cast<double>(age_periods) / static_cast<double>(uses) / (1.0 / period_s);
}

struct CommStats {
  long long sent = 0;          ///< link messages (sender, receiver, step) between live planners
  long long delivered = 0;
  long long dropped = 0;       ///< lost (independent, burst, distance, range)
  long long out_of_range = 0;  ///< of which beyond range_m
  long long delayed = 0;       ///< delivered with a delay > 0
  long long silenced = 0;      ///< not sent: silent or crashed sender
  long long uses_live = 0;     ///< views: live
  long long uses_shifted = 0;  ///< a late or older message, shifted to the current time
  long long uses_state = 0;    ///< constant velocity from the last known state
  long long unknown = 0;       ///< pair-steps (receiver, sender, step) with nothing received yet
  /// The views' ages summed in control periods (live ones count 0): whole numbers, so the mean
  /// is exact (a sum of 0.1 s ages in seconds read 0.1000000000003638 where every age was 0.1).
  long long age_periods = 0;
  double period_s = 0.0;       ///< control.period_s (set by CommMedium)
  std::vector<LinkClassStats> classes;  ///< per (sender group, receiver group)
  std::vector<long long> age_histogram = std::vector<long long>(kAgeBins, 0);  ///< kAgeEdges
  double dropped_share() const { return sent ? static_cast<double>(dropped) / static_cast<double>(sent) : 0.0; }
  /// With `model_on` (the fault model was active): no prediction used (every message lost, or
  /// every planner crashed at once, when nothing is even sent) is not applicable, NaN; with the
  /// model off, zero, as every counter.
  double mean_prediction_age_s(bool model_on) const {
    const long long n = uses_live + uses_shifted + uses_state;
    return n ? MeanAgeSeconds(age_periods, n, period_s) : (model_on ? std::nan("") : 0.0);
  }
};

/// A run's statistics before its first message: every ordered pair of the scenario's groups,
/// nothing sent (the summary written at a run's start).
CommStats NoTrafficYet(const Scenario& scenario, double period_s);

/// The simulated network between the drones' planners.
class CommMedium {
 public:
  CommMedium(const CommOptions& options, std::uint64_t seed, const Scenario& scenario,
             const GameParams& game, double period_s);

  bool active() const { return active_; }
  /// Whether drone i's planner has crashed by time t.
  bool Crashed(int i, double t_s) const;
  /// Start of control step s: decides every link's message of this step (the true states give
  /// the distances; `dead[j]`: j sends nothing), delivers what has arrived by t_s, and returns
  /// the views every drone negotiates with.
  const LinkViews& BeginStep(int s, std::span<const DroneState> states,
                             const std::vector<bool>& dead);
  /// The state drone i's planner observes of itself at step s (own-state noise).
  DroneState ObserveOwn(int i, int s, const DroneState& truth) const;
  /// End of step s: the plan (predicted positions) each drone committed to; null for dead ones.
  /// A drone alive at BeginStep that committed none (its planner lost during the step: a
  /// distributed planner process given up) sent nothing this step and was sent nothing, as one
  /// crashed at its start: those messages are taken back (its own counted as silenced), so that
  /// its receivers keep its newest message with a plan (comm.md).
  void EndStep(int s, std::span<const std::vector<Vec3>* const> plans);
  const CommStats& stats() const { return stats_; }

 private:
  // A message in flight: the step it was sent at, when it arrives, and the sender's true state
  // then (what a constant-velocity prediction starts from).
  struct Pending {
    int stamp;
    double arrival_s;
    DroneState state;
  };
  // What became of a link's message of the current step (EndStep takes it back when its sender
  // or its receiver commits no plan).
  enum Outcome : std::uint8_t { kNotSent = 0, kSent = 1, kOutOfRange = 2, kDropped = 4, kDelivered = 8, kDelayed = 16 };
  struct Link {
    bool bad = false;         // Gilbert-Elliott state
    std::uint8_t now = kNotSent;  // this step's message: Outcome flags
    int newest = -1;          // newest stamp arrived
    DroneState newest_state;  // the sender's true state at that stamp
    std::vector<Pending> pending;  // in flight
  };
  const LinkFaults& FaultsOf(int sender, int receiver) const;
  double Uniform(std::uint64_t stream, std::uint64_t a, std::uint64_t b, std::uint64_t c) const;
  double Normal(std::uint64_t stream, std::uint64_t a, std::uint64_t b, std::uint64_t c) const;
  bool Silent(int j, double t_s) const;
  LinkView StaleView(int i, int j, const Link& link, int s);
  /// Undoes what BeginStep decided of link q's message of step s (EndStep, a planner lost in it).
  void TakeBack(std::size_t q, int s, bool counted_silenced);
  void CountAge(double age);
  int groups_ = 1;

  CommOptions options_;
  std::uint64_t seed_;
  bool active_;
  int n_;
  int steps_;     // grid steps K
  int sub_;       // grid steps per control period
  double h_, period_s_;
  std::vector<int> group_;
  std::vector<Link> links_;                       // [receiver * n + sender]
  // This step's true states (a live message carries its sender's). Each link keeps the state of
  // its newest message, so memory does not grow with the run's steps.
  std::vector<DroneState> states_;
  int next_step_ = 0;
  std::vector<std::vector<std::vector<Vec3>>> plans_;  // ring of plans, [s % ring][j]
  int ring_ = 1;
  std::vector<bool> live_;                        // [receiver * n + sender], this step
  std::vector<bool> dead_at_begin_;               // this step's `dead` (EndStep: who was lost in it)
  std::deque<std::vector<Vec3>> view_store_;      // this step's stale views (stable addresses)
  std::deque<Box> view_boxes_;                    // and their boxes (the neighbour culling's)
  std::map<std::tuple<int, int, int>, LinkView> view_index_;  // (sender, stamp, receiver or -1) -> view
  LinkViews views_;
  CommStats stats_;
};

}  // namespace dronegame
