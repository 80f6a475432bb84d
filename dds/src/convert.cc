#include "dronegame/dds/convert.h"

#include <cmath>
#include <cstring>
#include <set>

namespace dronegame::dds {
static_assert(sizeof(Vec3) == 3 * sizeof(double), "predictions are compared as bytes");

bool SameBits(std::span<const Vec3> a, std::span<const Vec3> b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)) == 0;
}

namespace {
bool Fail(std::string* why, const std::string& m) {
  if (why) *why = m;
  return false;
}
bool Finite(const msg::Vec3& v) {
  return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
}
bool FiniteState(const msg::DroneState& s) { return Finite(s.p_world()) && Finite(s.v_world()); }
bool AllFinite(const std::vector<double>& xyz) {
  for (const double v : xyz) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}
std::string Str(long long v) { return std::to_string(v); }
/// The points in a sequence of x, y, z values (idl/dronegame.idl), or -1 if they are not whole.
long long PointsIn(const std::vector<double>& xyz) {
  return xyz.size() % 3 ? -1 : static_cast<long long>(xyz.size() / 3);
}
/// Their number for a message: "51 points", or "152 values, not a multiple of 3".
std::string PointsText(const std::vector<double>& xyz, const char* noun) {
  if (xyz.size() % 3) return Str(static_cast<long long>(xyz.size())) + " values, not a multiple of 3";
  return Str(static_cast<long long>(xyz.size() / 3)) + " " + noun;
}
}  // namespace

msg::Vec3 ToMsg(const Vec3& v) {
  msg::Vec3 m;
  m.x(v.x());
  m.y(v.y());
  m.z(v.z());
  return m;
}

Vec3 FromMsg(const msg::Vec3& m) { return Vec3(m.x(), m.y(), m.z()); }

namespace {
/// Points as a message sequence (x, y, z of each in turn), and back (out is resized to the
/// message's points; the caller has checked that they are whole).
void ToMsgs(std::span<const Vec3> points, std::vector<double>* m) {
  m->resize(3 * points.size());
  for (std::size_t k = 0; k < points.size(); ++k) {
    (*m)[3 * k] = points[k].x();
    (*m)[3 * k + 1] = points[k].y();
    (*m)[3 * k + 2] = points[k].z();
  }
}
std::vector<double> ToMsgs(std::span<const Vec3> points) {
  std::vector<double> m;
  ToMsgs(points, &m);
  return m;
}
void FromMsgs(const std::vector<double>& m, std::vector<Vec3>* out) {
  out->resize(m.size() / 3);
  for (std::size_t k = 0; k < out->size(); ++k) (*out)[k] = Vec3(m[3 * k], m[3 * k + 1], m[3 * k + 2]);
}
}  // namespace

msg::DroneState ToMsg(int drone, const DroneState& s) {
  msg::DroneState m;
  m.drone(drone);
  m.p_world(ToMsg(s.p_world));
  m.v_world(ToMsg(s.v_world));
  return m;
}

DroneState FromMsg(const msg::DroneState& m) {
  return DroneState{FromMsg(m.p_world()), FromMsg(m.v_world())};
}

msg::Termination ToMsg(Termination t) {
  switch (t) {
    case Termination::kConverged: return msg::TERMINATION_CONVERGED;
    case Termination::kMaxIterations: return msg::TERMINATION_MAX_ITERATIONS;
    case Termination::kDiverged: return msg::TERMINATION_DIVERGED;
  }
  return msg::TERMINATION_DIVERGED;
}

bool FromMsg(msg::Termination m, Termination* out) {
  switch (m) {
    case msg::TERMINATION_CONVERGED: *out = Termination::kConverged; return true;
    case msg::TERMINATION_MAX_ITERATIONS: *out = Termination::kMaxIterations; return true;
    case msg::TERMINATION_DIVERGED: *out = Termination::kDiverged; return true;
  }
  return false;
}

bool ValidAction(msg::Action a) {
  switch (a) {
    case msg::ACTION_BEGIN:
    case msg::ACTION_ITERATE:
    case msg::ACTION_RESTART:
    case msg::ACTION_STOP:
    case msg::ACTION_END:
    case msg::ACTION_CHECK: return true;
  }
  return false;
}

msg::SolveStats ToMsg(const SolveSummary& s) {
  msg::SolveStats m;
  m.termination(ToMsg(s.termination));
  m.iterations(static_cast<unsigned>(s.iterations));
  m.attempts(static_cast<unsigned>(s.attempts));
  m.residual(s.residual);
  m.relaxation(s.relaxation);
  m.fallback(s.fallback);
  m.solve_s(s.seconds);
  m.unconverged_drones(s.unconverged_drones);
  m.diverged_drones(s.diverged_drones);
  m.max_drone_solve_s(s.max_drone_solve_s);
  m.mean_drone_solve_s(s.mean_drone_solve_s);
  m.nash_gap(s.nash_gap);
  m.gap_unconverged_drones(s.gap_unconverged_drones);
  m.sweeps(static_cast<unsigned>(s.sweeps));
  m.colours(static_cast<unsigned>(s.colours));
  m.clipped_drones(s.clipped_drones);
  m.resumes(static_cast<unsigned>(s.resumes));
  return m;
}

bool FromMsg(const msg::SolveStats& m, SolveSummary* s, std::string* why) {
  if (!FromMsg(m.termination(), &s->termination)) {
    return Fail(why, "termination " + Str(static_cast<int>(m.termination())) + " is no termination");
  }
  if (m.unconverged_drones() < 0 || m.diverged_drones() < 0 || m.gap_unconverged_drones() < 0 ||
      m.clipped_drones() < 0) {
    return Fail(why, "negative drone counts");
  }
  // Residual and relaxation are +inf after a divergence; NaN never.
  if (std::isnan(m.residual()) || std::isnan(m.relaxation()) || !std::isfinite(m.solve_s())) {
    return Fail(why, "residual, relaxation or solve time not a number");
  }
  s->iterations = static_cast<int>(m.iterations());
  s->attempts = static_cast<int>(m.attempts());
  s->residual = m.residual();
  s->relaxation = m.relaxation();
  s->fallback = m.fallback();
  s->seconds = m.solve_s();
  s->unconverged_drones = m.unconverged_drones();
  s->diverged_drones = m.diverged_drones();
  s->max_drone_solve_s = m.max_drone_solve_s();
  s->mean_drone_solve_s = m.mean_drone_solve_s();
  s->nash_gap = m.nash_gap();
  s->gap_unconverged_drones = m.gap_unconverged_drones();
  s->sweeps = static_cast<int>(m.sweeps());
  s->colours = static_cast<int>(m.colours());
  s->clipped_drones = m.clipped_drones();
  s->resumes = static_cast<int>(m.resumes());
  return true;
}

msg::CommCounts ToMsg(bool active, const CommStats& c) {
  msg::CommCounts m;
  m.active(active);
  m.sent(c.sent);
  m.delivered(c.delivered);
  m.dropped(c.dropped);
  m.out_of_range(c.out_of_range);
  m.delayed(c.delayed);
  m.silenced(c.silenced);
  m.uses_live(c.uses_live);
  m.uses_shifted(c.uses_shifted);
  m.uses_state(c.uses_state);
  m.unknown(c.unknown);
  m.age_periods(c.age_periods);
  m.period_s(c.period_s);
  m.age_histogram(std::vector<int64_t>(c.age_histogram.begin(), c.age_histogram.end()));
  for (const LinkClassStats& k : c.classes) {
    msg::LinkClassCounts l;
    l.from_group(k.from_group);
    l.to_group(k.to_group);
    l.sent(k.sent);
    l.delivered(k.delivered);
    l.dropped(k.dropped);
    l.delayed(k.delayed);
    m.classes().push_back(l);
  }
  return m;
}

bool FromMsg(const msg::CommCounts& m, CommStats* c, std::string* why) {
  if (m.age_histogram().size() != static_cast<std::size_t>(kAgeBins)) {
    return Fail(why, "age histogram of " + Str(static_cast<long long>(m.age_histogram().size())) +
                         " bins, expected " + Str(kAgeBins));
  }
  if (m.age_periods() < 0) return Fail(why, "age sum negative");
  if (!std::isfinite(m.period_s()) || m.period_s() < 0) return Fail(why, "period not finite and >= 0");
  c->sent = m.sent();
  c->delivered = m.delivered();
  c->dropped = m.dropped();
  c->out_of_range = m.out_of_range();
  c->delayed = m.delayed();
  c->silenced = m.silenced();
  c->uses_live = m.uses_live();
  c->uses_shifted = m.uses_shifted();
  c->uses_state = m.uses_state();
  c->unknown = m.unknown();
  c->age_periods = m.age_periods();
  c->period_s = m.period_s();
  c->age_histogram.assign(m.age_histogram().begin(), m.age_histogram().end());
  c->classes.clear();
  for (const msg::LinkClassCounts& l : m.classes()) {
    c->classes.push_back({l.from_group(), l.to_group(), l.sent(), l.delivered(), l.dropped(), l.delayed()});
  }
  return true;
}

msg::LostEvent ToMsg(const LostDrone& d) {
  msg::LostEvent e;
  e.drone(d.drone);
  e.seq(static_cast<unsigned long long>(d.step));
  e.stamp_s(d.t_s);
  e.participant(d.participant);
  e.reason(d.reason);
  return e;
}

LostDrone FromMsg(const msg::LostEvent& e) {
  return {e.drone(), static_cast<int>(e.seq()), e.stamp_s(), e.reason(), e.participant()};
}

void FillTrajectory(msg::Trajectory* t, int drone, std::uint64_t seq, unsigned round, const RoundReport& r,
                    std::span<const Vec3> p_world) {
  t->drone(drone);
  t->seq(seq);
  t->round(round);
  t->has_residual(r.has_residual);
  t->residual(r.residual);
  t->iterations(static_cast<unsigned>(r.iterations));
  t->termination(ToMsg(r.termination));
  t->clipped(r.clipped);
  ToMsgs(p_world, &t->p_world());
}

msg::Trajectory ToTrajectory(int drone, std::uint64_t seq, unsigned round, const RoundReport& r,
                             std::span<const Vec3> p_world) {
  msg::Trajectory t;
  FillTrajectory(&t, drone, seq, round, r, p_world);
  return t;
}

bool FromTrajectory(const msg::Trajectory& m, int drones, int points, RoundReport* r,
                    std::vector<Vec3>* p_world, std::string* why) {
  if (m.drone() < 0 || m.drone() >= drones) return Fail(why, "drone " + Str(m.drone()) + " out of range");
  if (PointsIn(m.p_world()) != points) {
    return Fail(why, "trajectory of " + PointsText(m.p_world(), "points") + ", expected " + Str(points) + " points");
  }
  Termination t;
  if (!FromMsg(m.termination(), &t)) return Fail(why, "termination is no termination");
  const bool diverging = m.has_residual() && !std::isfinite(m.residual());
  if (!diverging && !AllFinite(m.p_world())) return Fail(why, "positions not finite");
  r->has_residual = m.has_residual();
  r->residual = m.residual();
  r->iterations = static_cast<int>(m.iterations());
  r->termination = t;
  r->clipped = m.clipped();
  FromMsgs(m.p_world(), p_world);
  return true;
}

void FillCommand(msg::Command* m, int drone, std::uint64_t seq, double stamp_s, const Commitment& c,
                 double relay_age_s, std::uint64_t rounds_received,
                 std::span<const Vec3> next_prediction, const DroneState& next_state, bool with_plan) {
  m->drone(drone);
  m->seq(seq);
  m->stamp_s(stamp_s);
  ToMsgs(c.a_world, &m->a_world());
  ToMsgs(with_plan ? std::span<const Vec3>(c.p_world) : std::span<const Vec3>(), &m->p_world());
  m->fallback(c.fallback);
  m->solve_s(c.solve_s);
  m->nash_gap(c.nash_gap);
  m->relay_age_s(relay_age_s);
  m->rounds_received(rounds_received);
  ToMsgs(next_prediction, &m->next_prediction());
  m->next_state().clear();
  if (!next_prediction.empty()) m->next_state().push_back(ToMsg(drone, next_state));
}

msg::Command ToCommand(int drone, std::uint64_t seq, double stamp_s, const Commitment& c,
                       double relay_age_s, std::uint64_t rounds_received,
                       std::span<const Vec3> next_prediction, const DroneState& next_state,
                       bool with_plan) {
  msg::Command m;
  FillCommand(&m, drone, seq, stamp_s, c, relay_age_s, rounds_received, next_prediction, next_state, with_plan);
  return m;
}

bool FromCommand(const msg::Command& m, int drones, int period_steps, int points,
                 bool require_finite, Commitment* c, std::string* why, int next_points,
                 NextBegin* next, std::string* next_why, const std::vector<Vec3>* plan) {
  if (m.drone() < 0 || m.drone() >= drones) return Fail(why, "drone " + Str(m.drone()) + " out of range");
  if (PointsIn(m.a_world()) != period_steps) {
    return Fail(why, PointsText(m.a_world(), "accelerations") + ", expected " + Str(period_steps) + " accelerations");
  }
  const bool planned = plan && m.p_world().empty() && static_cast<int>(plan->size()) == points;
  if (!planned && PointsIn(m.p_world()) != points) {
    return Fail(why, PointsText(m.p_world(), "plan positions") + ", expected " + Str(points) + " plan positions");
  }
  if (require_finite && (!AllFinite(m.a_world()) || !AllFinite(m.p_world()))) {
    return Fail(why, "plan not finite");
  }
  if (require_finite && planned) {
    for (const Vec3& p : *plan) {
      if (!p.allFinite()) return Fail(why, "plan not finite");
    }
  }
  if (!std::isfinite(m.solve_s()) || m.solve_s() < 0) return Fail(why, "solve time not finite");
  // A wall-clock figure (hosts' clocks may differ, so it may be negative): finite is all it needs.
  if (!std::isfinite(m.relay_age_s())) return Fail(why, "relay age not finite");
  if (!std::isnan(m.nash_gap()) && !(m.nash_gap() >= 0.0)) return Fail(why, "Nash gap negative");
  if (next) {
    // The next begin: checked apart, a bad one costs the world a begin, not the command.
    next->prediction.clear();
    std::string bad;
    const bool none = m.next_prediction().empty() && m.next_state().empty();
    if (!none) {
      if (PointsIn(m.next_prediction()) != next_points) {
        bad = "next roll-out of " + PointsText(m.next_prediction(), "positions") + ", expected " + Str(next_points) + " positions";
      } else if (!AllFinite(m.next_prediction())) {
        bad = "next roll-out not finite";
      } else if (m.next_state().size() != 1 || m.next_state()[0].drone() != m.drone() ||
                 !FiniteState(m.next_state()[0])) {
        bad = "next state missing, not the drone's or not finite";
      }
    }
    if (!none && bad.empty()) {
      FromMsgs(m.next_prediction(), &next->prediction);
      next->state = FromMsg(m.next_state()[0]);
    }
    if (next_why) *next_why = bad;
  }
  c->answered = true;
  FromMsgs(m.a_world(), &c->a_world);
  if (planned) {
    c->p_world = *plan;
  } else {
    FromMsgs(m.p_world(), &c->p_world);
  }
  c->fallback = m.fallback();
  c->solve_s = m.solve_s();
  c->nash_gap = m.nash_gap();
  return true;
}

namespace {
msg::WorldCounts ToMsg(const WorldCounters& c) {
  msg::WorldCounts m;
  m.trajectories_received(c.trajectories_received);
  m.commands_received(c.commands_received);
  m.trajectory_samples(c.trajectory_samples);
  m.command_samples(c.command_samples);
  m.stops_folded(c.stops_folded);
  m.rounds_sent(c.rounds_sent);
  m.rounds_resent(c.rounds_resent);
  m.answers_repeated(c.answers_repeated);
  m.predictions_relayed(c.predictions_relayed);
  m.samples_dropped(c.samples_dropped);
  m.startup_s(c.startup_s);
  m.relay_age_sum_s(c.relay_age_sum_s);
  return m;
}
WorldCounters FromMsg(const msg::WorldCounts& m) {
  WorldCounters c;
  c.trajectories_received = m.trajectories_received();
  c.commands_received = m.commands_received();
  c.trajectory_samples = m.trajectory_samples();
  c.command_samples = m.command_samples();
  c.stops_folded = m.stops_folded();
  c.rounds_sent = m.rounds_sent();
  c.rounds_resent = m.rounds_resent();
  c.answers_repeated = m.answers_repeated();
  c.predictions_relayed = m.predictions_relayed();
  c.samples_dropped = m.samples_dropped();
  c.startup_s = m.startup_s();
  c.relay_age_sum_s = m.relay_age_sum_s();
  return c;
}
}  // namespace

msg::Frame ToFrame(const StepView& v, bool comm_active, const WorldCounters& counters, bool plan_step) {
  msg::Frame f;
  f.seq(static_cast<unsigned long long>(v.step));
  f.stamp_s(v.t_s);
  f.final_frame(false);
  const int n = static_cast<int>(v.states.size());
  f.states().reserve(n);
  for (int i = 0; i < n; ++i) f.states().push_back(ToMsg(i, v.states[i]));
  f.a_world(ToMsgs(v.accel.first(static_cast<std::size_t>(n))));
  f.solve_s(std::vector<double>(v.drone_solve_s.begin(), v.drone_solve_s.end()));
  if (plan_step) {
    for (int i = 0; i < static_cast<int>(v.plans.size()); ++i) {
      if (!v.plans[i]) continue;
      msg::Prediction p;
      p.drone(i);
      p.p_world(ToMsgs(*v.plans[i]));
      f.plans().push_back(std::move(p));
    }
  }
  f.solve(ToMsg(*v.solve));
  for (const LostDrone& d : v.lost_now) f.lost().push_back(ToMsg(d));
  f.world(ToMsg(counters));
  f.comm(ToMsg(comm_active, v.comm ? *v.comm : CommStats{}));
  return f;
}

msg::Frame ToFinalFrame(int step, double t_s, std::span<const DroneState> states,
                        bool comm_active, const CommStats& comm, const WorldCounters& counters) {
  msg::Frame f;
  f.seq(static_cast<unsigned long long>(step));
  f.stamp_s(t_s);
  f.final_frame(true);
  for (int i = 0; i < static_cast<int>(states.size()); ++i) f.states().push_back(ToMsg(i, states[i]));
  f.solve(ToMsg(SolveSummary{}));
  f.world(ToMsg(counters));
  f.comm(ToMsg(comm_active, comm));
  return f;
}

bool FromFrame(const msg::Frame& m, int drones, int points, FrameData* out, std::string* why) {
  if (static_cast<int>(m.states().size()) != drones) {
    return Fail(why, Str(static_cast<long long>(m.states().size())) + " states, expected " + Str(drones));
  }
  if (!m.final_frame() && PointsIn(m.a_world()) != drones) {
    return Fail(why, PointsText(m.a_world(), "accelerations") + ", expected " + Str(drones) + " accelerations");
  }
  if (!std::isfinite(m.stamp_s())) return Fail(why, "time not finite");
  out->seq = m.seq();
  out->t_s = m.stamp_s();
  out->final_frame = m.final_frame();
  out->states.resize(drones);
  for (int i = 0; i < drones; ++i) {
    const msg::DroneState& s = m.states()[i];
    if (s.drone() != i) return Fail(why, "state " + Str(i) + " is of drone " + Str(s.drone()));
    if (!FiniteState(s)) return Fail(why, "state of drone " + Str(i) + " not finite");
    out->states[i] = FromMsg(s);
  }
  out->accel.clear();
  if (!m.final_frame()) {
    if (!AllFinite(m.a_world())) return Fail(why, "accelerations not finite");
    FromMsgs(m.a_world(), &out->accel);
    if (!FromMsg(m.solve(), &out->solve, why)) return false;
  }
  if (!m.final_frame() && static_cast<int>(m.solve_s().size()) != drones) {
    return Fail(why, Str(static_cast<long long>(m.solve_s().size())) + " solve times, expected " + Str(drones));
  }
  out->solve_s.assign(m.solve_s().begin(), m.solve_s().end());
  for (const double s : out->solve_s) {
    if (!std::isnan(s) && !(std::isfinite(s) && s >= 0.0)) return Fail(why, "solve time not finite");
  }
  out->plans.assign(drones, {});
  for (const msg::Prediction& p : m.plans()) {
    if (p.drone() < 0 || p.drone() >= drones) return Fail(why, "plan of drone " + Str(p.drone()) + " out of range");
    std::vector<Vec3>& plan = out->plans[p.drone()];
    if (!plan.empty()) return Fail(why, "two plans of drone " + Str(p.drone()));
    if (PointsIn(p.p_world()) != points || points < 1) {
      return Fail(why, "plan of drone " + Str(p.drone()) + ": " + PointsText(p.p_world(), "positions") + ", expected " + Str(points) + " positions");
    }
    if (!AllFinite(p.p_world())) return Fail(why, "plan of drone " + Str(p.drone()) + " not finite");
    FromMsgs(p.p_world(), &plan);
  }
  out->lost.clear();
  for (const msg::LostEvent& e : m.lost()) {
    if (e.drone() < 0 || e.drone() >= drones) return Fail(why, "lost drone " + Str(e.drone()) + " out of range");
    out->lost.push_back(FromMsg(e));
  }
  out->comm_active = m.comm().active();
  if (!FromMsg(m.comm(), &out->comm, why)) return false;
  out->counters = FromMsg(m.world());
  return true;
}

msg::Status ToStatus(const std::string& run, const std::string& config, const std::string& participant,
                     const std::string& role, std::span<const int> drones, bool ready, bool done,
                     const std::string& message) {
  msg::Status st;
  st.participant(participant);
  st.run(run);
  st.config(config);
  st.role(role);
  st.drones(std::vector<int32_t>(drones.begin(), drones.end()));
  st.ready(ready);
  st.done(done);
  st.message(message);
  return st;
}

msg::Progress ToMsg(const ProgressData& p) {
  msg::Progress m;
  m.seq(p.seq);
  m.stamp_s(p.t_s);
  m.duration_s(p.duration_s);
  m.drones(p.drones);
  m.passed(p.passed);
  m.lost(p.lost);
  return m;
}

bool FromMsg(const msg::Progress& m, int drones, ProgressData* out, std::string* why) {
  if (!std::isfinite(m.stamp_s()) || m.stamp_s() < 0 || !(m.duration_s() > 0) || !std::isfinite(m.duration_s())) {
    return Fail(why, "progress times not finite");
  }
  if (m.drones() != drones || m.passed() < 0 || m.passed() > drones || m.lost() < 0 || m.lost() > drones) {
    return Fail(why, "progress counts out of range");
  }
  *out = {m.seq(), m.stamp_s(), m.duration_s(), m.drones(), m.passed(), m.lost()};
  return true;
}

int AppendLists(std::span<const int> drones, const std::vector<std::vector<OpponentView>>& lists,
                msg::Negotiation* m, HeldPredictions* held) {
  // Each distinct prediction once; the lists point at it by slot.
  std::map<const std::vector<Vec3>*, int> slot_of;
  const int before = static_cast<int>(m->predictions().size());
  std::vector<std::pair<int, const std::vector<Vec3>*>> now_held;  // sent with points, in order
  int sent = 0;
  std::size_t entries = 0;
  for (int i : drones) entries += lists[i].size();
  m->predictions().reserve(m->predictions().size() + entries);
  m->neighbours().reserve(m->neighbours().size() + drones.size());
  for (int i : drones) {
    msg::NeighbourList nl;
    nl.drone(i);
    nl.ids().reserve(lists[i].size());
    nl.slots().reserve(lists[i].size());
    for (const OpponentView& o : lists[i]) {
      auto [it, fresh] = slot_of.emplace(o.p_world, static_cast<int>(before + slot_of.size()));
      if (fresh) {
        msg::Prediction pr;
        pr.drone(o.id);
        // Held means the same bits.
        const std::vector<Vec3>* has = held ? held->Find(m->seq(), o.id) : nullptr;
        if (!has || !SameBits(*has, *o.p_world)) {
          pr.p_world(ToMsgs(*o.p_world));
          now_held.emplace_back(o.id, o.p_world);
          ++sent;
        }
        m->predictions().push_back(std::move(pr));
      }
      nl.ids().push_back(o.id);
      nl.slots().push_back(it->second);
    }
    m->neighbours().push_back(std::move(nl));
  }
  if (held) {
    held->Start(m->seq());
    for (const auto& [j, p] : now_held) held->Hold(j, *p);
  }
  return sent;
}

bool FromNegotiation(const msg::Negotiation& m, int drones, int first, int end, int points,
                     NegotiationData* out, std::string* why, int plan_points, HeldPredictions* held) {
  if (!ValidAction(m.action())) return Fail(why, "action " + Str(static_cast<int>(m.action())) + " is no action");
  if (!std::isfinite(m.relaxation()) || !std::isfinite(m.stamp_s())) return Fail(why, "relaxation or time not finite");
  out->seq = m.seq();
  out->stamp_s = m.stamp_s();
  out->round = m.round();
  out->action = m.action();
  out->request.relaxation = m.relaxation();
  out->request.check = m.action() == msg::ACTION_CHECK;
  out->joint_failed = m.joint_failed();
  out->begin_next = m.action() == msg::ACTION_STOP && m.begin_next();
  out->commit_ahead = m.action() == msg::ACTION_ITERATE && m.commit_ahead();
  std::set<int> seen;
  out->states.clear();
  for (const msg::DroneState& s : m.states()) {
    const int i = s.drone();
    if (i < first || i >= end) return Fail(why, "state of drone " + Str(i) + ", not one of ours");
    if (!seen.insert(i).second) return Fail(why, "two states of drone " + Str(i));
    if (!FiniteState(s)) return Fail(why, "state of drone " + Str(i) + " not finite");
    out->states.emplace_back(i, FromMsg(s));
  }
  const bool may_diverge = m.action() == msg::ACTION_STOP && m.joint_failed();
  out->predictions.resize(m.predictions().size());
  for (std::size_t q = 0; q < m.predictions().size(); ++q) {
    const msg::Prediction& pr = m.predictions()[q];
    if (pr.drone() < 0 || pr.drone() >= drones) return Fail(why, "prediction of drone " + Str(pr.drone()) + " out of range");
    const long long size = PointsIn(pr.p_world());
    if (size == 0 && held) {
      // A reference: the prediction of this drone the process holds from this step's messages.
      const std::vector<Vec3>* h = held->Find(m.seq(), pr.drone());
      if (!h) return Fail(why, "a prediction of drone " + Str(pr.drone()) + " referred to, none held");
      out->predictions[q] = *h;
      continue;
    }
    if (size != points && !(plan_points > 0 && size == plan_points)) {
      return Fail(why, "prediction of drone " + Str(pr.drone()) + ": " + PointsText(pr.p_world(), "points") + ", expected " + Str(points) + " points");
    }
    if (!may_diverge && !AllFinite(pr.p_world())) return Fail(why, "prediction of drone " + Str(pr.drone()) + " not finite");
    FromMsgs(pr.p_world(), &out->predictions[q]);
  }
  seen.clear();
  out->lists.clear();
  for (const msg::NeighbourList& nl : m.neighbours()) {
    const int i = nl.drone();
    if (i < first || i >= end) return Fail(why, "neighbours of drone " + Str(i) + ", not one of ours");
    if (!seen.insert(i).second) return Fail(why, "two neighbour lists of drone " + Str(i));
    if (nl.slots().size() != nl.ids().size()) return Fail(why, "neighbour list without a slot each");
    std::vector<OpponentView> opponents;
    int last = -1;
    for (std::size_t q = 0; q < nl.ids().size(); ++q) {
      const int j = nl.ids()[q];
      const int slot = nl.slots()[q];
      if (j < 0 || j >= drones || j == i || j <= last) return Fail(why, "neighbour " + Str(j) + " of drone " + Str(i) + " out of order or range");
      if (slot < 0 || slot >= static_cast<int>(out->predictions.size())) return Fail(why, "prediction slot " + Str(slot) + " missing");
      if (m.predictions()[slot].drone() != j) return Fail(why, "slot " + Str(slot) + " is not drone " + Str(j) + "'s");
      last = j;
      opponents.push_back({j, &out->predictions[slot]});
    }
    out->lists.emplace_back(i, std::move(opponents));
  }
  if (held) {
    held->Start(m.seq());
    for (std::size_t q = 0; q < m.predictions().size(); ++q) {
      if (!m.predictions()[q].p_world().empty()) held->Hold(m.predictions()[q].drone(), out->predictions[q]);
    }
  }
  return true;
}

}  // namespace dronegame::dds
