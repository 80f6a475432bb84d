#include "dronegame/core/solver.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "dronegame/core/error.h"

namespace dronegame {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

void ShiftInto(const Costates& from, int shift, Costates* to) {
  const int n = from.steps();
  for (int k = 0; k < n; ++k) {
    const bool in = k + shift < n;
    to->lambda_r[k] = in ? from.lambda_r[k + shift] : Vec3::Zero();
    to->lambda_v[k] = in ? from.lambda_v[k + shift] : Vec3::Zero();
  }
}

/// The attempt loop shared by the single-drone and the joint solve. `iterate(a)` performs one
/// iteration with relaxation a and returns its residual; `restart()` restores the starting guess.
template <class Iterate, class Restart>
SolveSummary IterateWithRetries(const SolverOptions& options, Iterate&& iterate,
                                Restart&& restart) {
  IterationControl control(options);
  for (;;) {
    const IterationControl::Action action = control.Record(iterate(control.relaxation()));
    if (action == IterationControl::Action::kStop) break;
    if (action == IterationControl::Action::kRestart) restart();
  }
  return control.summary();
}

}  // namespace

bool SolverOptions::IsValid(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (!(relaxation > 0.0 && relaxation <= 1.0)) return fail("relaxation must be in (0, 1]");
  if (!(tolerance > 0.0)) return fail("tolerance must be > 0");
  if (max_iterations < 1) return fail("max_iterations must be >= 1");
  if (!(divergence_ratio > 1.0)) return fail("divergence_ratio must be > 1");
  if (retries < 0) return fail("retries must be >= 0");
  if (threads < 1) return fail("threads must be >= 1");
  if (adaptive_relaxation && !(max_relaxation >= relaxation && max_relaxation <= 1.0))
    return fail("max_relaxation must be in [relaxation, 1]");
  if (max_sweeps < 1) return fail("max_sweeps must be >= 1");
  return true;
}

const char* ToString(SweepSchedule s) {
  switch (s) {
    case SweepSchedule::kGaussSeidel: return "gauss_seidel";
    case SweepSchedule::kJacobi: return "jacobi";
  }
  return "?";
}

const char* ToString(Colouring c) {
  switch (c) {
    case Colouring::kGreedy: return "greedy";
    case Colouring::kSaturation: return "saturation";
  }
  return "?";
}

const char* ToString(SolverMethod m) {
  switch (m) {
    case SolverMethod::kNewton: return "newton";
    case SolverMethod::kPaper: return "paper";
  }
  return "?";
}

IterationControl::IterationControl(const SolverOptions& options) : options_(options) {
  a_ = options.relaxation;
  BeginAttempt();
}

void IterationControl::BeginAttempt() {
  s_.attempts = attempt_ + 1;
  s_.relaxation = a_;
  s_.termination = Termination::kMaxIterations;
  it_ = 0;
  a_it_ = a_;
  best_ = kInf;
  prev_ = kInf;
}

IterationControl::Action IterationControl::Record(double r) {
  ++it_;
  ++s_.iterations;
  s_.residual = r;
  if (options_.adaptive_relaxation) {
    a_it_ = r < prev_ ? std::min(a_it_ * 1.1, std::max(a_, options_.max_relaxation))
                      : std::max(a_it_ * 0.5, a_ / 16.0);
    prev_ = r;
  }
  if (!std::isfinite(r) || (std::isfinite(best_) && r > options_.divergence_ratio * best_)) {
    s_.termination = Termination::kDiverged;
    s_.residual = kInf;
    if (attempt_ >= options_.retries) return Action::kStop;
    ++attempt_;
    a_ *= 0.5;
    BeginAttempt();
    return Action::kRestart;
  }
  best_ = std::min(best_, r);
  if (r < options_.tolerance) {
    s_.termination = Termination::kConverged;
    return Action::kStop;
  }
  return it_ >= options_.max_iterations ? Action::kStop : Action::kContinue;
}

const char* ToString(Termination t) {
  switch (t) {
    case Termination::kConverged: return "converged";
    case Termination::kMaxIterations: return "max_iterations";
    case Termination::kDiverged: return "diverged";
  }
  return "?";
}

// ---------------------------------------------------------------------------------------------
// AgentSolver

AgentSolver::AgentSolver(const GameParams& game, const Obstacles& obstacles,
                         std::shared_ptr<const Dynamics> model, SolverMethod method)
    : model_(std::move(model)), method_(method), cost_(game, obstacles), steps_(game.steps()) {
  std::string why;
  DG_CHECK(game.IsValid(&why), why.c_str());
  DG_CHECK(model_ != nullptr, "no dynamics model");
  guess_.Resize(steps_);
  start_.Resize(steps_);
  accepted_.Resize(steps_);
  sweep_.Resize(steps_);
  traj_.Resize(steps_);
  for (auto* u : {&u_, &u_start_, &u_accepted_, &u_scratch_}) u->assign(steps_, Vec3::Zero());
  newton_ = std::make_unique<NewtonBestResponse>(cost_, model_);
}

AgentSolver::AgentSolver(const AgentSolver& o)
    : model_(o.model_),
      method_(o.method_),
      cost_(o.cost_),
      steps_(o.steps_),
      u_scratch_(o.u_scratch_),
      newton_(std::make_unique<NewtonBestResponse>(cost_, model_)) {
  CopyStateFrom(o);
}

void AgentSolver::CopyStateFrom(const AgentSolver& o) {
  DG_CHECK(o.steps_ == steps_ && o.method_ == method_, "a copy of another drone's kind of solver");
  // (assignments: buffers of the same sizes are reused, nothing is allocated)
  u_ = o.u_;
  u_start_ = o.u_start_;
  u_accepted_ = o.u_accepted_;
  x0_ = o.x0_;
  desired_ = o.desired_;
  guess_ = o.guess_;
  start_ = o.start_;
  accepted_ = o.accepted_;
  sweep_ = o.sweep_;
  has_accepted_ = o.has_accepted_;
  traj_ = o.traj_;
}

void AgentSolver::Begin(const DroneState& x0, const DesiredVelocity& desired, bool warm,
                        int shift) {
  x0_ = x0;
  desired_ = desired;
  if (method_ == SolverMethod::kNewton) {
    for (int k = 0; k < steps_; ++k) {
      u_start_[k] = warm && has_accepted_ && k + shift < steps_ ? u_accepted_[k + shift]
                                                                : Vec3::Zero();
    }
    u_ = u_start_;
    return;
  }
  if (warm && has_accepted_) {
    ShiftInto(accepted_, shift, &start_);
  } else {
    start_.Resize(steps_);
  }
  guess_ = start_;
}

void AgentSolver::Restart() {
  guess_ = start_;
  u_ = u_start_;
}

void AgentSolver::Forward() {
  const GameParams& g = cost_.game();
  const double h = g.step_s;
  DroneState x = x0_;
  traj_.p_world[0] = x.p_world;
  traj_.v_world[0] = x.v_world;
  const bool newton = method_ == SolverMethod::kNewton;
  for (int k = 0; k < steps_; ++k) {
    // newton: the controls are feasible already (the best response projects them; clamping
    // again is not idempotent to the last bit).
    const Vec3 u = newton ? u_[k]
                          : model_->MinimizingControl(x, h, DiscountWeight(g, k),
                                                      guess_.lambda_r[k], guess_.lambda_v[k],
                                                      g.accel_max_mps2);
    x = model_->Step(x, u, h);
    traj_.a_world[k] = u;
    traj_.p_world[k + 1] = x.p_world;
    traj_.v_world[k + 1] = x.v_world;
  }
}

void BackwardSweep(const RunningCost& cost, const Dynamics& model, const DesiredVelocity& desired,
                   const Trajectory& traj, std::span<const OpponentView> opponents, Costates* out) {
  const GameParams& g = cost.game();
  const double h = g.step_s;
  const int steps = traj.steps();
  Vec3 lr = Vec3::Zero();  // lambda_k, starting from lambda_K = 0
  Vec3 lv = Vec3::Zero();
  for (int k = steps; k >= 1; --k) {
    const DroneState x{traj.p_world[k], traj.v_world[k]};
    const Vec3 v_des = desired.At(x.p_world, g.v0_mps, g.arrival_radius_m);
    Vec3 dl_dr, dl_dv;
    cost.Gradient(x, v_des, opponents, k, &dl_dr, &dl_dv);
    Vec3 ar, av;
    const Vec3 u = k < steps ? traj.a_world[k] : Vec3::Zero();
    model.StateVjp(x, u, h, lr, lv, &ar, &av);
    const double hw = h * DiscountWeight(g, k);
    lr = ar + hw * dl_dr;  // lambda_{k-1}
    lv = av + hw * dl_dv;
    out->lambda_r[k - 1] = lr;
    out->lambda_v[k - 1] = lv;
  }
}

double AgentSolver::BackwardRelax(std::span<const OpponentView> opponents, double relaxation) {
  DG_CHECK(method_ == SolverMethod::kPaper, "BackwardRelax is the paper scheme's");
  BackwardSweep(cost_, *model_, desired_, traj_, opponents, &sweep_);
  double residual = 0.0;
  bool finite = true;
  for (int k = 0; k < steps_; ++k) {
    Vec3& gr = guess_.lambda_r[k];
    Vec3& gv = guess_.lambda_v[k];
    const Vec3& lr = sweep_.lambda_r[k];
    const Vec3& lv = sweep_.lambda_v[k];
    const double diff = std::max((gr - lr).lpNorm<Eigen::Infinity>(),
                                 (gv - lv).lpNorm<Eigen::Infinity>());
    if (!std::isfinite(diff)) finite = false;
    residual = std::max(residual, diff);
    gr = (1.0 - relaxation) * gr + relaxation * lr;
    gv = (1.0 - relaxation) * gv + relaxation * lv;
  }
  return finite ? residual : kInf;
}

namespace {
/// The newton best response's options from the solver's (solver.h: kNewtonToleranceRatio).
NewtonOptions NewtonOptionsOf(const SolverOptions& options) {
  NewtonOptions no;
  no.tolerance = kNewtonToleranceRatio * options.tolerance;
  no.final_step_tolerance = options.tolerance;
  no.max_iterations = options.max_iterations;
  return no;
}
}  // namespace

SolveSummary AgentSolver::BestResponse(std::span<const OpponentView> opponents,
                                       const SolverOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  if (method_ == SolverMethod::kNewton) {
    const NewtonResult r =
        newton_->Solve(x0_, desired_, opponents, NewtonOptionsOf(options), &u_, &traj_);
    SolveSummary s;
    s.attempts = 1;
    s.iterations = r.iterations;
    // (a stall within the tolerance: converged to the precision J_i is defined at; NashGap)
    const bool done = r.converged || (r.stalled && !r.StalledAbove(options.tolerance));
    s.termination = done ? Termination::kConverged : Termination::kMaxIterations;
    s.residual = r.decrease;
    if (!r.finite || !std::isfinite(r.cost_end) || !TrajectoryFinite()) {
      Fallback();
      s.fallback = true;
      s.termination = Termination::kDiverged;
      s.residual = kInf;
    }
    s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return s;
  }
  SolveSummary s = IterateWithRetries(
      options,
      [&](double a) {
        Forward();
        return BackwardRelax(opponents, a);
      },
      [&] { Restart(); });
  if (s.termination == Termination::kDiverged) {
    Fallback();
    s.fallback = true;
  } else {
    Forward();
  }
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return s;
}

double AgentSolver::Cost(std::span<const OpponentView> opponents) {
  return newton_->Cost(x0_, desired_, opponents, traj_.a_world);
}

double AgentSolver::NashGap(std::span<const OpponentView> opponents, const SolverOptions& options) {
  u_scratch_ = traj_.a_world;
  NewtonOptions no = NewtonOptionsOf(options);
  no.max_iterations = std::max(options.max_iterations, 50);
  no.refreeze = false;  // J_i with v0_i at the plan's positions: one fixed function
  // Nearly a best response already: the Newton decrement is the gap's second-order estimate.
  no.estimate_tolerance = kSweepStopRatio * options.tolerance;
  const NewtonResult r = newton_->Solve(x0_, desired_, opponents, no, &u_scratch_, nullptr);
  if (!r.finite || !std::isfinite(r.cost_end)) return kInf;
  // A descent that stalled with its model predicting more than the tolerance found less than
  // the gap may be: that prediction counts. Within the tolerance a stall is the precision J_i
  // has at the cutoff's kinks (docs/method-notes.md item 8), and the gap is what the descent
  // found, as for a converged solve.
  return r.StalledAbove(options.tolerance) ? r.decrease + r.stalled_decrement : r.decrease;
}

void AgentSolver::Accept() {
  accepted_ = guess_;
  u_accepted_ = traj_.a_world;
  has_accepted_ = true;
}

void AgentSolver::Fallback() {
  guess_ = start_;
  u_ = u_start_;
  Forward();
}

bool AgentSolver::FinishOrFallback() {
  // paper: the guess may have moved since the last roll-out. newton: the trajectory is the
  // roll-out of the controls already (Begin's caller, BestResponse and Fallback keep it so).
  if (method_ == SolverMethod::kPaper) Forward();
  return KeepOrFallback();
}

bool AgentSolver::KeepOrFallback() {
  if (TrajectoryFinite()) return true;
  Fallback();
  return false;
}

bool AgentSolver::TrajectoryFinite() const {
  for (int k = 0; k <= steps_; ++k) {
    if (!traj_.p_world[k].allFinite() || !traj_.v_world[k].allFinite()) return false;
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// Neighbour culling

void FindNeighbourIds(std::span<const std::vector<Vec3>* const> positions, double margin,
                      std::vector<std::vector<int>>* out) {
  const int n = static_cast<int>(positions.size());
  out->resize(n);
  std::vector<Box> boxes(n);
  for (int i = 0; i < n; ++i) {
    (*out)[i].clear();
    if (positions[i]) boxes[i] = BoundingBox(*positions[i]);
  }
  // Culling only: a pair outside each other's inflated boxes has every proximity term beyond the
  // cutoff, so leaving it out changes nothing. Each list comes out in ascending id order: ids
  // below i arrive while the outer loop is below i, ids above i from i's own pass.
  for (int i = 0; i < n; ++i) {
    if (!positions[i]) continue;
    for (int j = i + 1; j < n; ++j) {
      if (positions[j] && boxes[i].Overlaps(boxes[j], margin)) {
        (*out)[i].push_back(j);
        (*out)[j].push_back(i);
      }
    }
  }
}

void CullViews(std::span<const std::vector<Vec3>* const> live, const LinkViews& views,
               const std::vector<bool>& plays, double margin,
               std::vector<std::vector<OpponentView>>* out) {
  // Per receiver: drone i's box against its own view of each j.
  const int n = static_cast<int>(live.size());
  std::vector<Box> boxes(n);
  for (int i = 0; i < n; ++i) {
    if (plays[i]) boxes[i] = BoundingBox(*live[i]);
  }
  out->resize(n);
  for (int i = 0; i < n; ++i) {
    (*out)[i].clear();
    if (!plays[i]) continue;
    for (const LinkView& v : views[i]) {
      if (v.live && !plays[v.id]) continue;
      const std::vector<Vec3>* p = v.live ? live[v.id] : v.p_world;
      const Box& b = v.live ? boxes[v.id] : *v.box;
      if (boxes[i].Overlaps(b, margin)) (*out)[i].push_back({v.id, p});
    }
  }
}

RoundsSummary::RoundsSummary(int drones, double relaxation)
    : iterations_(drones, 0), last_(drones, -1) {
  s_.attempts = 1;
  s_.relaxation = relaxation;
  s_.termination = Termination::kConverged;
}

void RoundsSummary::Add(int drone, int iterations, double residual, Termination termination) {
  iterations_[drone] += iterations;
  s_.iterations = std::max(s_.iterations, iterations_[drone]);
  s_.residual = CombineResidual(first_in_round_ ? 0.0 : s_.residual, residual);
  first_in_round_ = false;
  s_.termination = Worse(s_.termination, termination);
  // Per drone, the outcome of its last best response counts.
  auto tally = [&](int t, int sign) {
    if (t == static_cast<int>(Termination::kMaxIterations)) s_.unconverged_drones += sign;
    if (t == static_cast<int>(Termination::kDiverged)) s_.diverged_drones += sign;
  };
  tally(last_[drone], -1);
  last_[drone] = static_cast<int>(termination);
  tally(last_[drone], +1);
}

Termination Worse(Termination a, Termination b) {
  auto rank = [](Termination t) {
    return t == Termination::kDiverged ? 2 : t == Termination::kMaxIterations ? 1 : 0;
  };
  return rank(a) >= rank(b) ? a : b;
}

}  // namespace dronegame
