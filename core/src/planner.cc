#include "dronegame/core/planner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "dronegame/core/error.h"
#include "dronegame/core/parallel.h"

namespace dronegame {

namespace {
double SecondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

std::string Unusable(const Commitment& c, int period_steps, int points) {
  if (!c.answered) return "committed no plan";
  if (static_cast<int>(c.a_world.size()) != period_steps || static_cast<int>(c.p_world.size()) != points) {
    return "committed a plan of the wrong size";
  }
  for (const Vec3& a : c.a_world) {
    if (!a.allFinite()) return "committed accelerations that are not finite";
  }
  for (const Vec3& p : c.p_world) {
    if (!p.allFinite()) return "committed positions that are not finite";
  }
  return "";
}

// ---------------------------------------------------------------------------------------------
// PlannerHost

PlannerHost::PlannerHost(int first, int end, const Factory& make,
                         std::span<const DesiredVelocity> desired)
    : first_(first) {
  DG_CHECK(end > first && static_cast<int>(desired.size()) == end - first,
           "a host needs one desired velocity per drone");
  drones_.reserve(end - first);
  for (int i = first; i < end; ++i) {
    Hosted h;
    h.planner = make(i);
    DG_CHECK(h.planner != nullptr, "the planner factory made no planner");
    h.desired = desired[i - first];
    drones_.push_back(std::move(h));
  }
}

void PlannerHost::Begin(int drone, const DroneState& x0) {
  const auto t0 = std::chrono::steady_clock::now();
  Hosted& h = at(drone);
  h.active = true;
  h.planner->Begin(x0, h.desired);
  h.solve_s = SecondsSince(t0);
}

RoundReport PlannerHost::Play(int drone, std::span<const OpponentView> opponents,
                              const RoundRequest& request) {
  Hosted& h = at(drone);
  if (request.check) {
    RoundReport r;
    r.answered = true;
    r.has_residual = true;
    r.residual = h.planner->NashGap(opponents);
    return r;
  }
  const auto t0 = std::chrono::steady_clock::now();
  RoundReport r = h.planner->Play(opponents, request);
  r.answered = true;
  h.solve_s += SecondsSince(t0);
  return r;
}

void PlannerHost::Restart() {
  for (Hosted& h : drones_) {
    if (h.active) h.planner->Restart();
  }
}

namespace {
// What `planner` commits to (Commit), with the time spent on its drone this period; no gap.
void CommitOn(DronePlanner& planner, bool joint_failed, int period_steps, double solve_s, Commitment* c) {
  c->answered = true;
  c->fallback = planner.Commit(joint_failed);
  const Trajectory& t = planner.trajectory();
  c->a_world.assign(t.a_world.begin(), t.a_world.begin() + period_steps);
  c->p_world = t.p_world;
  c->solve_s = solve_s;
  c->nash_gap = std::nan("");
}
}  // namespace

Commitment PlannerHost::Commit(int drone, bool joint_failed, int period_steps,
                               const std::span<const OpponentView>* gap_opponents) {
  Hosted& h = at(drone);
  Commitment c;
  CommitOn(*h.planner, joint_failed, period_steps, h.solve_s, &c);
  if (gap_opponents) c.nash_gap = h.planner->NashGap(*gap_opponents);
  h.active = false;
  return c;
}

void PlannerHost::CommitAhead(int drone, int period_steps, Ahead* a) const {
  const Hosted& h = at(drone);
  if (a->planner) {
    a->planner->CopyStateFrom(*h.planner);
  } else {
    a->planner = h.planner->Clone();
    DG_CHECK(a->planner != nullptr, "a planner made no copy of itself");
  }
  CommitOn(*a->planner, false, period_steps, h.solve_s, &a->commitment);
  a->begun = false;
  a->made = true;
}

void PlannerHost::BeginAhead(int drone, const DroneState& x0, Ahead* ahead) const {
  // (as Begin: the begin's time is the next period's solve time so far)
  const auto t0 = std::chrono::steady_clock::now();
  ahead->planner->Begin(x0, at(drone).desired);
  ahead->begin_s = SecondsSince(t0);
  ahead->x0 = x0;
  ahead->begun = true;
}

void PlannerHost::Adopt(int drone, Ahead* ahead) {
  Hosted& h = at(drone);
  DG_CHECK(ahead->made && ahead->planner != nullptr, "no commitment made ahead to adopt");
  ahead->planner->TakeScratch(*h.planner);
  std::swap(h.planner, ahead->planner);
  h.active = ahead->begun;
  h.solve_s = ahead->begun ? ahead->begin_s : 0.0;
  ahead->made = false;
}

// ---------------------------------------------------------------------------------------------
// InMemoryPool

InMemoryPool::InMemoryPool(const PlannerHost::Factory& make,
                           std::span<const DesiredVelocity> desired, int period_steps, int threads)
    : host_(0, static_cast<int>(desired.size()), make, desired),
      period_steps_(period_steps),
      reports_(desired.size()),
      commitments_(desired.size()),
      predictions_(desired.size()),
      staged_(desired.size()),
      pool_(std::make_unique<ParallelFor>(std::max(1, std::min(threads, static_cast<int>(desired.size()))))) {}

InMemoryPool::~InMemoryPool() = default;

void InMemoryPool::Begin(int, std::span<const DroneState> states, const std::vector<bool>& plays) {
  const int n = static_cast<int>(reports_.size());
  DG_CHECK(static_cast<int>(states.size()) == n && static_cast<int>(plays.size()) == n,
           "state count does not match the pool");
  active_.clear();
  for (int i = 0; i < n; ++i) {
    reports_[i] = RoundReport{};
    commitments_[i].answered = false;
    if (plays[i]) active_.push_back(i);
  }
  pool_->Run(static_cast<int>(active_.size()), [&](int q) {
    const int i = active_[q];
    host_.Begin(i, states[i]);
    reports_[i].answered = true;
    Stage(i);
  });
  Publish(active_);
}

void InMemoryPool::Stage(int i) {
  const std::span<const Vec3> p = host_.planner(i).prediction();
  staged_[i].assign(p.begin(), p.end());
}

void InMemoryPool::Publish(std::span<const int> drones) {
  for (int i : drones) predictions_[i].swap(staged_[i]);
}

void InMemoryPool::Play(std::span<const int> members,
                        const std::vector<std::vector<OpponentView>>& neighbours,
                        const RoundRequest& request) {
  for (RoundReport& r : reports_) r = RoundReport{};
  pool_->Run(static_cast<int>(members.size()), [&](int q) {
    const int i = members[q];
    reports_[i] = host_.Play(i, neighbours[i], request);
    if (!request.check) Stage(i);  // (a check leaves the plan as it is)
  });
  if (!request.check) Publish(members);
}

void InMemoryPool::Restart() {
  host_.Restart();
  for (int i = 0; i < static_cast<int>(reports_.size()); ++i) {
    reports_[i] = RoundReport{};
    reports_[i].answered = host_.active(i);
  }
  for (int i : active_) Stage(i);
  Publish(active_);
}

void InMemoryPool::Stop(const StopRequest& request) {
  pool_->Run(static_cast<int>(active_.size()), [&](int q) {
    const int i = active_[q];
    const bool gap = request.gap_check && (*request.gap_check)[i];
    const std::span<const OpponentView> lists =
        gap ? std::span<const OpponentView>((*request.gap_lists)[i]) : std::span<const OpponentView>();
    commitments_[i] = host_.Commit(i, request.joint_failed, period_steps_, gap ? &lists : nullptr);
  });
}

// ---------------------------------------------------------------------------------------------
// Negotiation

Negotiation::Negotiation(PlannerPool* pool, const SolverOptions& options, int drones, double margin,
                         int period_steps, int points)
    : pool_(pool),
      options_(options),
      n_(drones),
      margin_(margin),
      period_steps_(period_steps),
      points_(points),
      live_(drones, nullptr) {}

int Negotiation::playing() const {
  return static_cast<int>(std::count(plays_.begin(), plays_.end(), true));
}

void Negotiation::Absorb() {
  for (PoolLoss& l : pool_->TakeLosses()) {
    if (l.drone < 0 || l.drone >= n_ || !plays_[l.drone]) continue;
    plays_[l.drone] = false;
    losses_.push_back(std::move(l));
  }
}

SweepInputs Negotiation::Inputs() {
  for (int i = 0; i < n_; ++i) {
    if (plays_[i]) {
      live_[i] = &pool_->prediction(i);
    } else if (views_) {
      // With the fault model the views say what each drone knows: a drone that does not play is
      // never seen live. Its last prediction stays readable, for a member of a colour class
      // that was lost earlier in the sweep (its list is computed, it is not played).
      live_[i] = &pool_->prediction(i);
    } else {
      // Without the fault model a drone that does not play is still heard, as the caller
      // predicts it.
      live_[i] = unseen_ && *unseen_ ? (*unseen_)(i) : nullptr;
    }
  }
  return SweepInputs{live_, &plays_, views_, margin_, pool_->parallel()};
}

void Negotiation::Play(std::span<const int> members,
                       const std::vector<std::vector<OpponentView>>& neighbours,
                       const RoundRequest& request) {
  pool_->Play(members, neighbours, request);
  Absorb();
  Inputs();  // a drone lost this round is seen as the caller predicts it from now on
}

void NegotiationPlayers::Play(std::span<const int> members,
                              const std::vector<std::vector<OpponentView>>& neighbours,
                              std::vector<ResponseReport>* out) {
  n_->Play(members, neighbours, {});
  for (int i : members) {
    const RoundReport& r = n_->pool().report(i);
    if (r.answered) (*out)[i] = {r.iterations, r.residual, r.termination};
  }
}

void Negotiation::Restart() {
  pool_->Restart();
  Absorb();
  Inputs();
}

void Negotiation::BoxNeighbours(std::vector<std::vector<OpponentView>>* out) {
  const SweepInputs in = Inputs();
  if (!views_) {
    FindNeighbourIds(in.live, margin_, &ids_);
    out->resize(n_);
    for (int i = 0; i < n_; ++i) {
      (*out)[i].clear();
      if (!plays_[i]) continue;  // it plays no more, but the others still avoid it
      for (int j : ids_[i]) (*out)[i].push_back({j, in.live[j]});
    }
    return;
  }
  // Under the fault model: each drone's box against its own view of each other (comm.h).
  for (int i = 0; i < n_; ++i) live_[i] = plays_[i] ? &pool_->prediction(i) : nullptr;
  CullViews(live_, *views_, plays_, margin_, out);
}

void Negotiation::NeighboursWithin(double reach, std::vector<std::vector<OpponentView>>* out) {
  const SweepInputs in = Inputs();
  out->assign(n_, {});
  const double reach_sq = reach * reach;
  for (int i = 0; i < n_; ++i) {
    if (!plays_[i]) continue;
    const Vec3& p = (*in.live[i])[0];
    auto consider = [&](int j, const std::vector<Vec3>* q) {
      if (q && !q->empty() && ((*q)[0] - p).squaredNorm() <= reach_sq) (*out)[i].push_back({j, q});
    };
    if (views_) {
      for (const LinkView& v : (*views_)[i]) {
        if (v.live && !plays_[v.id]) continue;  // a live view of a drone that plays no more
        consider(v.id, v.live ? in.live[v.id] : v.p_world);
      }
    } else {
      for (int j = 0; j < n_; ++j) {
        if (j != i) consider(j, in.live[j]);
      }
    }
  }
}

SolveSummary Negotiation::Run(Schedule* schedule, int step, std::span<const DroneState> states,
                              const std::vector<bool>& plays, const LinkViews* views,
                              const std::function<const std::vector<Vec3>*(int)>& unseen) {
  DG_CHECK(static_cast<int>(plays.size()) == n_ && static_cast<int>(states.size()) == n_,
           "drone count does not match the negotiation");
  plays_ = plays;
  views_ = views;
  unseen_ = &unseen;
  losses_.clear();
  pool_->Begin(step, states, plays_);
  Absorb();

  // The record is kept across periods: the sweeps start from its candidates while they hold.
  bool joint_failed = false;
  SolveSummary s = schedule->Negotiate(this, &record_, &joint_failed);

  // The Nash gap of every playing drone against the final predictions (those the record shows
  // answered them already count 0: GapChecks): in check rounds of their own while the schedule
  // may resume its rounds on a gap above tolerance, else (paper, or its budget spent) by Stop.
  const bool gap = schedule->MeasuresNashGap();
  bool before_stop = gap && schedule->ChecksBeforeStop(s);
  check_.assign(n_, 0);
  int resumes = 0;
  const auto find_checks = [&] {
    members_.clear();
    for (int i = 0; i < n_; ++i) {
      if (plays_[i]) members_.push_back(i);
    }
    const bool kept = schedule->KeepsRecord();
    MemberNeighbours(Inputs(), members_, &lists_,
                     kept && record_.has_candidates ? &record_.candidates : nullptr);
    GapChecks(kept ? &record_ : nullptr, lists_, plays_, &check_, pool_->parallel());
  };
  if (gap) find_checks();
  while (before_stop) {
    members_.clear();
    for (int i = 0; i < n_; ++i) {
      if (check_[i]) members_.push_back(i);
    }
    gaps_.assign(n_, 0.0);
    if (members_.empty()) break;
    const int playing_before = playing();
    Play(members_, lists_, RoundRequest{0.0, true});
    for (int i : members_) {
      const RoundReport& r = pool_->report(i);
      gaps_[i] = r.answered ? r.residual : std::numeric_limits<double>::infinity();
    }
    const int sweeps = record_.sweeps;
    const bool moved = schedule->Resume(this, &record_, gaps_, playing() < playing_before, &s);
    if (record_.sweeps > sweeps) ++resumes;
    if (!moved) break;  // (nothing resumed, or nothing moved: the gaps stand)
    find_checks();
    // A drone found above tolerance is checked again, whatever the record says of its answer
    // since (a best response that stopped where it started reports converged).
    for (int i = 0; i < n_; ++i) {
      if (plays_[i] && !(gaps_[i] <= options_.tolerance)) check_[i] = 1;
    }
    // (the budget spent: Stop measures the gaps)
    before_stop = schedule->ChecksBeforeStop(s);
  }
  s.resumes = resumes;
  pool_->Stop({joint_failed, before_stop ? nullptr : &check_, &lists_});
  Absorb();
  if (!before_stop) gaps_.assign(n_, 0.0);  // (Stop's, below)

  bool fallback = false;
  int live = 0;
  double solve_sum = 0.0, solve_max = 0.0;
  // A plan the plant cannot fly (none, wrong size, not finite) is never flown: its drone is lost.
  unusable_.resize(n_);
  const auto test = [&](int i) {
    unusable_[i].clear();
    if (plays_[i]) unusable_[i] = Unusable(pool_->commitment(i), period_steps_, points_);
  };
  ForEach(pool_->parallel(), n_, test);
  for (int i = 0; i < n_; ++i) {
    if (!plays_[i] || unusable_[i].empty()) continue;
    plays_[i] = false;
    losses_.push_back({i, unusable_[i]});
  }
  for (int i = 0; i < n_; ++i) {
    if (!plays_[i]) continue;
    const Commitment& c = pool_->commitment(i);
    fallback = fallback || c.fallback;
    ++live;
    solve_sum += c.solve_s;
    solve_max = std::max(solve_max, c.solve_s);
    if (check_[i] && !before_stop) gaps_[i] = c.nash_gap;
  }
  s.fallback = s.fallback || fallback;
  schedule->Finish(live, &s);
  if (live > 0) {
    s.max_drone_solve_s = solve_max;
    s.mean_drone_solve_s = solve_sum / live;
  }
  if (gap) RecordNashGap(gaps_, plays_, options_, &s);
  views_ = nullptr;  // the caller's, valid during Run() only
  unseen_ = nullptr;
  return s;
}

}  // namespace dronegame
