#include "dronegame/core/comm.h"

#include <algorithm>
#include <cmath>

#include "dronegame/core/error.h"

namespace dronegame {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Streams of the counter-based generator: one per kind of decision.
enum Stream : std::uint64_t { kLoss = 1, kBurst, kJitter, kNoise, kOwnNoise, kDistance };

std::uint64_t Mix(std::uint64_t x) {  // splitmix64's finaliser
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

bool Differs(const LinkFaults& f) {
  const LinkFaults none;
  return f.delay_s != none.delay_s || f.jitter_s != none.jitter_s || f.loss != none.loss ||
         f.burst_enter != none.burst_enter || std::isfinite(f.range_m) || f.loss_per_m != none.loss_per_m;
}

}  // namespace

bool CommOptions::Active() const {
  if (Differs(faults) || !silent.empty() || !crash.empty()) return true;
  if (position_noise_m > 0 || velocity_noise_mps > 0 || own_position_noise_m > 0 ||
      own_velocity_noise_mps > 0)
    return true;
  for (const LinkOverride& o : overrides) {
    if (Differs(o.faults)) return true;
  }
  return false;
}

CommStats NoTrafficYet(const Scenario& scenario, double period_s) {
  CommStats stats;
  stats.period_s = period_s;
  int groups = 0;
  for (const DroneSetup& d : scenario.drones) groups = std::max(groups, d.group + 1);
  for (int a = 0; a < groups; ++a) {
    for (int b = 0; b < groups; ++b) stats.classes.push_back({a, b, 0, 0, 0, 0});
  }
  return stats;
}

CommMedium::CommMedium(const CommOptions& options, std::uint64_t seed, const Scenario& scenario,
                       const GameParams& game, double period_s)
    : options_(options),
      seed_(Mix(seed ^ 0xC0AA5EEDULL)),
      active_(options.Active()),
      n_(static_cast<int>(scenario.drones.size())),
      steps_(game.steps()),
      sub_(static_cast<int>(std::lround(period_s / game.step_s))),
      h_(game.step_s),
      period_s_(period_s) {
  stats_ = NoTrafficYet(scenario, period_s);
  for (const DroneSetup& d : scenario.drones) {
    group_.push_back(d.group);
    groups_ = std::max(groups_, d.group + 1);
  }
  views_.resize(n_);
  if (!active_) return;  // off: nothing of it runs, nothing is kept
  links_.resize(static_cast<std::size_t>(n_) * n_);
  live_.assign(static_cast<std::size_t>(n_) * n_, false);
  // Plans are kept as long as they may be used shifted: max_age_s, plus the longest delay.
  double longest = options.faults.delay_s + 10.0 * options.faults.jitter_s;
  for (const LinkOverride& o : options.overrides) {
    longest = std::max(longest, o.faults.delay_s + 10.0 * o.faults.jitter_s);
  }
  ring_ = static_cast<int>(std::ceil((options.max_age_s + longest) / period_s)) + 2;
  plans_.assign(ring_, std::vector<std::vector<Vec3>>(n_));
}

double CommMedium::Uniform(std::uint64_t stream, std::uint64_t a, std::uint64_t b,
                           std::uint64_t c) const {
  std::uint64_t x = Mix(seed_ ^ Mix(stream));
  x = Mix(x ^ a);
  x = Mix(x ^ (b + 0x100000000ULL));
  x = Mix(x ^ (c + 0x200000000ULL));
  return static_cast<double>(x >> 11) * 0x1.0p-53;
}

double CommMedium::Normal(std::uint64_t stream, std::uint64_t a, std::uint64_t b,
                          std::uint64_t c) const {
  // Box-Muller from two draws of the same counter with distinct sub-streams.
  const double u1 = 1.0 - Uniform(stream, a, b, c);       // (0, 1]
  const double u2 = Uniform(stream + 1000, a, b, c);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

const LinkFaults& CommMedium::FaultsOf(int sender, int receiver) const {
  // The most specific entry: the receiver's drone, the sender's drone, the receiver's group,
  // the sender's group. (The first entry matching the receiver, else the sender, let a group
  // entry shadow a drone's: with `group=1: ...; drone=5: loss=1`, drone 5's links to group 1
  // kept group 1's faults, and a drone of group 1 had its entry ignored altogether.)
  for (int end : {receiver, sender}) {
    for (const LinkOverride& o : options_.overrides) {
      if (o.drone == end) return o.faults;
    }
  }
  for (int end : {receiver, sender}) {
    for (const LinkOverride& o : options_.overrides) {
      if (o.drone < 0 && o.group == group_[end]) return o.faults;
    }
  }
  return options_.faults;
}

bool CommMedium::Silent(int j, double t_s) const {
  for (const SilentInterval& q : options_.silent) {
    // The margin of Crashed: a control instant s * period lands within rounding of the bounds
    // (3 * 0.3 = 0.8999999999999999), and [from, to) is of instants.
    if (q.drone == j && t_s >= q.from_s - 1e-9 && t_s < q.to_s - 1e-9) return true;
  }
  return false;
}

bool CommMedium::Crashed(int i, double t_s) const {
  for (const CrashEvent& c : options_.crash) {
    if (c.drone == i && t_s >= c.at_s - 1e-9) return true;
  }
  return false;
}

DroneState CommMedium::ObserveOwn(int i, int s, const DroneState& truth) const {
  if (options_.own_position_noise_m <= 0 && options_.own_velocity_noise_mps <= 0) return truth;
  DroneState x = truth;
  for (int a = 0; a < 3; ++a) {
    x.p_world[a] += options_.own_position_noise_m * Normal(kOwnNoise, i, s, a);
    x.v_world[a] += options_.own_velocity_noise_mps * Normal(kOwnNoise, i, s, 3 + a);
  }
  return x;
}

void CommMedium::CountAge(double age) {
  int bin = 0;
  while (bin < kAgeBins - 1 && age > kAgeEdges[bin] + 1e-9) ++bin;
  ++stats_.age_histogram[bin];
}

LinkView CommMedium::StaleView(int i, int j, const Link& link, int s) {
  const int stamp = link.newest;
  const double age = (s - stamp) * period_s_;
  const std::vector<Vec3>& plan = plans_[stamp % ring_][j];
  const bool shifted = age <= options_.max_age_s + 1e-9 && s - stamp < ring_ && !plan.empty();
  const bool noisy = options_.position_noise_m > 0 || options_.velocity_noise_mps > 0;
  stats_.age_periods += s - stamp;
  CountAge(age);
  ++(shifted ? stats_.uses_shifted : stats_.uses_state);
  // Shared between receivers when it does not depend on them (no sensing noise involved).
  const bool per_receiver = noisy && !shifted;
  const std::tuple<int, int, int> key{j, stamp, per_receiver ? i : -1};
  if (auto it = view_index_.find(key); it != view_index_.end()) return it->second;
  std::vector<Vec3> p(steps_ + 1);
  if (shifted) {
    // The plan of step `stamp`, advanced to t_s; beyond its end at its last velocity.
    const int off = (s - stamp) * sub_;
    const Vec3 v_end = (plan[steps_] - plan[steps_ - 1]) / h_;
    for (int k = 0; k <= steps_; ++k) {
      const int q = k + off;
      p[k] = q <= steps_ ? plan[q] : plan[steps_] + v_end * ((q - steps_) * h_);
    }
  } else {
    // Constant velocity from the state the newest message carried, as drone i observed it.
    DroneState x = link.newest_state;
    for (int a = 0; a < 3; ++a) {
      x.p_world[a] += options_.position_noise_m * Normal(kNoise, i, j, static_cast<std::uint64_t>(stamp) * 8 + a);
      x.v_world[a] += options_.velocity_noise_mps * Normal(kNoise, i, j, static_cast<std::uint64_t>(stamp) * 8 + 3 + a);
    }
    for (int k = 0; k <= steps_; ++k) p[k] = x.p_world + x.v_world * (age + k * h_);
  }
  view_boxes_.push_back(BoundingBox(p));
  view_store_.push_back(std::move(p));
  const LinkView view{j, false, &view_store_.back(), &view_boxes_.back()};
  view_index_.emplace(key, view);
  return view;
}

const LinkViews& CommMedium::BeginStep(int s, std::span<const DroneState> states,
                                       const std::vector<bool>& dead) {
  DG_CHECK(static_cast<int>(states.size()) == n_ && static_cast<int>(dead.size()) == n_,
           "state count does not match the medium");
  DG_CHECK(s == next_step_, "steps must come in order");
  ++next_step_;
  states_.assign(states.begin(), states.end());
  dead_at_begin_ = dead;
  const double t = s * period_s_;
  view_store_.clear();
  view_boxes_.clear();
  view_index_.clear();
  for (int i = 0; i < n_; ++i) {
    views_[i].clear();
    if (dead[i]) {
      // A stopped planner receives nothing and negotiates with nobody: its links are not counted
      // (sent, delivered, uses), as a silent or crashed sender's are not sent.
      for (int j = 0; j < n_; ++j) {
        live_[static_cast<std::size_t>(i) * n_ + j] = false;
        links_[static_cast<std::size_t>(i) * n_ + j].now = kNotSent;
      }
      continue;
    }
    for (int j = 0; j < n_; ++j) {
      if (j == i) continue;
      Link& link = links_[static_cast<std::size_t>(i) * n_ + j];
      bool live = false;
      link.now = kNotSent;
      // This step's message of j to i.
      if (dead[j] || Silent(j, t)) {
        ++stats_.silenced;
      } else {
        const LinkFaults& f = FaultsOf(j, i);
        LinkClassStats& cls = stats_.classes[static_cast<std::size_t>(group_[j] * groups_ + group_[i])];
        ++stats_.sent;
        ++cls.sent;
        link.now = kSent;
        const double d = (states[j].p_world - states[i].p_world).norm();
        bool lost = false;
        if (d > f.range_m) {
          lost = true;
          ++stats_.out_of_range;
          link.now |= kOutOfRange;
        }
        if (f.burst_enter > 0.0) {  // the link's state moves with every message
          const double u = Uniform(kBurst, j, i, s);
          link.bad = link.bad ? !(u < f.burst_leave) : u < f.burst_enter;
          if (link.bad && Uniform(kBurst + 100, j, i, s) < f.burst_loss) lost = true;
        }
        if (f.loss > 0.0 && Uniform(kLoss, j, i, s) < f.loss) lost = true;
        if (f.loss_per_m > 0.0 && Uniform(kDistance, j, i, s) < std::min(1.0, f.loss_per_m * d)) lost = true;
        if (lost) {
          ++stats_.dropped;
          ++cls.dropped;
          link.now |= kDropped;
        } else {
          ++stats_.delivered;
          ++cls.delivered;
          link.now |= kDelivered;
          double delay = f.delay_s;
          if (f.jitter_s > 0.0) {
            const double u = Uniform(kJitter, j, i, s);
            switch (f.jitter) {
              case JitterDistribution::kUniform: delay += f.jitter_s * u; break;
              case JitterDistribution::kExponential: delay += -f.jitter_s * std::log(1.0 - u); break;
              case JitterDistribution::kHalfNormal: delay += f.jitter_s * std::abs(Normal(kJitter + 7, j, i, s)); break;
            }
          }
          if (delay > 0.0) {
            ++stats_.delayed;
            ++cls.delayed;
            link.now |= kDelayed;
            link.pending.push_back({s, t + delay, states[j]});
          } else {
            live = true;
          }
        }
      }
      // What has arrived by now. A message sent this step is not among it, however short its
      // delay: its plan is committed only at the step's end (EndStep), and a positive delay
      // means at least one control period of age.
      for (std::size_t q = 0; q < link.pending.size();) {
        const Pending& m = link.pending[q];
        if (m.stamp < s && m.arrival_s <= t + 1e-9) {
          if (m.stamp > link.newest) {
            link.newest = m.stamp;
            link.newest_state = m.state;
          }
          link.pending[q] = link.pending.back();
          link.pending.pop_back();
        } else {
          ++q;
        }
      }
      live_[static_cast<std::size_t>(i) * n_ + j] = live;
      if (live) {
        ++stats_.uses_live;
        CountAge(0.0);
        views_[i].push_back({j, true, nullptr});
      } else if (link.newest >= 0) {
        views_[i].push_back(StaleView(i, j, link, s));
      } else {
        ++stats_.unknown;
      }
    }
  }
  return views_;
}

void CommMedium::TakeBack(std::size_t q, int s, bool counted_silenced) {
  Link& link = links_[q];
  if (!(link.now & kSent)) return;  // (not sent, or taken back already: both drones lost)
  const int i = static_cast<int>(q / static_cast<std::size_t>(n_)), j = static_cast<int>(q % static_cast<std::size_t>(n_));
  LinkClassStats& cls = stats_.classes[static_cast<std::size_t>(group_[j] * groups_ + group_[i])];
  --stats_.sent;
  --cls.sent;
  if (counted_silenced) ++stats_.silenced;  // (a message to a stopped planner is not counted at all)
  if (link.now & kOutOfRange) --stats_.out_of_range;
  if (link.now & kDropped) {
    --stats_.dropped;
    --cls.dropped;
  }
  if (link.now & kDelivered) {
    --stats_.delivered;
    --cls.delivered;
  }
  if (link.now & kDelayed) {
    --stats_.delayed;
    --cls.delayed;
    std::erase_if(link.pending, [s](const Pending& m) { return m.stamp == s; });
  }
  link.now = kNotSent;
  live_[q] = false;
}

void CommMedium::EndStep(int s, std::span<const std::vector<Vec3>* const> plans) {
  DG_CHECK(static_cast<int>(plans.size()) == n_, "plan count does not match the medium");
  DG_CHECK(s == next_step_ - 1, "EndStep must close the step BeginStep opened");
  std::vector<std::vector<Vec3>>& slot = plans_[s % ring_];
  for (int j = 0; j < n_; ++j) {
    if (plans[j]) slot[j] = *plans[j];
    else slot[j].clear();
  }
  // A planner alive at the step's start that committed no plan sent nothing this step and was
  // sent nothing, as a crashed one (the uses of this step's negotiation stay as they were):
  // without this, its receivers took a message without a plan for its newest and fell to
  // constant velocity a period after the loss, not max_age_s after its last plan.
  for (int j = 0; j < n_; ++j) {
    if (plans[j] || dead_at_begin_[j]) continue;
    for (int i = 0; i < n_; ++i) {
      if (i == j) continue;
      TakeBack(static_cast<std::size_t>(i) * n_ + j, s, plans[i] != nullptr);  // its messages
      TakeBack(static_cast<std::size_t>(j) * n_ + i, s, false);                // and those to it
    }
  }
  // A live message of this step is also the newest one its receiver holds from now on.
  for (int i = 0; i < n_; ++i) {
    for (int j = 0; j < n_; ++j) {
      if (live_[static_cast<std::size_t>(i) * n_ + j]) {
        Link& link = links_[static_cast<std::size_t>(i) * n_ + j];
        if (s > link.newest) {
          link.newest = s;
          link.newest_state = states_[j];
        }
      }
    }
  }
}

}  // namespace dronegame
