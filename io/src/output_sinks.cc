#include "dronegame/io/output_sinks.h"

#include <cmath>
#include <cstdio>

#include "dronegame/io/json.h"
#include "dronegame/io/run_output.h"

namespace dronegame {

namespace {

/// A double for CSV: shortest round-trip text; NaN and infinities as an empty cell.
std::string Cell(double v) { return std::isfinite(v) ? FormatDouble(v) : std::string(); }

/// A sink of one CSV file opened at the start with its header.
class CsvSink : public OutputSink {
 public:
  CsvSink(const SinkSetup& s, const char* name, const char* header) : groups_(s.groups) {
    csv_.Open(s.dir + "/" + name, header);
  }
  void OnFinish(const RunMetrics&, const RunResult&) override { csv_.Close(); }

 protected:
  int group(std::size_t drone) const { return groups_[drone]; }
  CsvFile csv_;
  std::vector<int> groups_;
};

/// A sink of what each observation of the metrics added: written once per observation (the
/// final one included), whatever calls it.
class ObservationSink : public CsvSink {
 public:
  using CsvSink::CsvSink;
  void OnStep(const StepView&, const RunMetrics& m) override { Flush(m); }
  void OnFinish(const RunMetrics& m, const RunResult&) override {
    Flush(m);
    Last(m);
    csv_.Commit();
    csv_.Close();
  }

 protected:
  /// The rows of the last observation.
  virtual void Rows(const RunMetrics& m) = 0;
  /// At the end, after the last observation's rows: what is still open.
  virtual void Last(const RunMetrics& m) { (void)m; }

 private:
  void Flush(const RunMetrics& m) {
    if (m.samples() == flushed_) return;
    flushed_ = m.samples();
    Rows(m);
    csv_.Commit();
  }
  int flushed_ = 0;
};

class TrajectoriesCsv final : public CsvSink {
 public:
  explicit TrajectoriesCsv(const SinkSetup& s)
      : CsvSink(s, "trajectories.csv",
                "time_s,drone,group,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,ax_mps2,ay_mps2,az_mps2"),
        every_s_(s.trajectories_every_s), period_s_(s.period_s) {}
  void OnStep(const StepView& v, const RunMetrics&) override {
    if (!IsTrajectoryStep(every_s_, period_s_, v.step)) return;
    for (std::size_t i = 0; i < v.states.size(); ++i) {
      const DroneState& x = v.states[i];
      const Vec3& a = v.accel[i];
      csv_.Num(v.t_s, 10);
      csv_.Int(static_cast<long long>(i));
      csv_.Int(group(i));
      for (const double c : {x.p_world.x(), x.p_world.y(), x.p_world.z(), x.v_world.x(),
                             x.v_world.y(), x.v_world.z(), a.x(), a.y(), a.z()}) {
        csv_.Num(c, 12);
      }
      csv_.EndRow();
    }
    csv_.Commit();
  }

 private:
  double every_s_, period_s_;
};

class SolverCsv final : public CsvSink {
 public:
  explicit SolverCsv(const SinkSetup& s)
      : CsvSink(s, "solver.csv",
                "step,time_s,termination,iterations,attempts,residual,relaxation,fallback,solve_s,"
                "unconverged_drones,diverged_drones,max_drone_solve_s,mean_drone_solve_s,"
                "nash_gap,gap_unconverged_drones,sweeps,colours,clipped_drones,resumes") {}
  void OnStep(const StepView& v, const RunMetrics&) override {
    const SolveSummary& s = *v.solve;
    csv_.Row("%d,%.10g,%s,%d,%d,%s,%.6g,%d,%.6g,%d,%d,%s,%s,%s,%d,%d,%d,%d,%d", v.step, v.t_s,
             ToString(s.termination), s.iterations, s.attempts, Cell(s.residual).c_str(),
             s.relaxation, s.fallback ? 1 : 0, s.seconds, s.unconverged_drones, s.diverged_drones,
             Cell(s.max_drone_solve_s).c_str(), Cell(s.mean_drone_solve_s).c_str(),
             Cell(s.nash_gap).c_str(), s.gap_unconverged_drones, s.sweeps, s.colours, s.clipped_drones,
             s.resumes);
    csv_.Commit();
  }
};

class TimeseriesCsv final : public ObservationSink {
 public:
  explicit TimeseriesCsv(const SinkSetup& s)
      : ObservationSink(s, "timeseries.csv",
                        "time_s,min_distance_m,min_distance_between_groups_m,min_obstacle_distance_m,"
                        "mean_speed_mps,min_speed_mps,mean_speed_desired_mps,lane_crossings,lane_index,"
                        "separation_open") {}

 protected:
  void Rows(const RunMetrics& m) override {
    const InstantFigures& f = m.instant();
    // (separation_open empty with monitor.separation_m = 0: off)
    csv_.Row("%.10g,%s,%s,%s,%s,%s,%s,%d,%s,%s", f.t_s, Cell(f.min_distance_m).c_str(),
             Cell(f.min_distance_between_groups_m).c_str(), Cell(f.min_obstacle_distance_m).c_str(),
             Cell(f.mean_speed_mps).c_str(), Cell(f.min_speed_mps).c_str(),
             Cell(f.mean_speed_desired_mps).c_str(), f.lane_crossings, Cell(f.lane_index).c_str(),
             m.separation_m() > 0.0 ? std::to_string(f.separation_open).c_str() : "");
  }
};

class CrossingsCsv final : public ObservationSink {
 public:
  explicit CrossingsCsv(const SinkSetup& s)
      : ObservationSink(s, "crossings.csv", "drone,group,plane,time_s,x_m,y_m,z_m,speed_desired_mps") {}

 protected:
  void Rows(const RunMetrics& m) override {
    for (const Crossing& x : m.new_crossings()) {
      csv_.Row("%d,%d,%s,%.10g,%.10g,%.10g,%.10g,%.10g", x.drone, x.group,
               x.plane_axis == 0 ? "x=0" : "y=0", x.time_s, x.p_world.x(), x.p_world.y(),
               x.p_world.z(), x.speed_desired_mps);
    }
  }
};

class EventsCsv final : public ObservationSink {
 public:
  explicit EventsCsv(const SinkSetup& s)
      : ObservationSink(s, "events.csv",
                        "drone_a,drone_b,group_a,group_b,start_s,end_s,duration_s,min_distance_m,"
                        "min_time_s,open") {}

 protected:
  void Rows(const RunMetrics& m) override {
    for (int e : m.new_closed_events()) Row(m.separation_events()[e]);
  }
  void Last(const RunMetrics& m) override {
    for (const SeparationEvent& x : m.separation_events()) {
      if (x.open) Row(x);  // still too close at the end: written last
    }
  }

 private:
  void Row(const SeparationEvent& x) {
    csv_.Row("%d,%d,%d,%d,%.10g,%.10g,%.10g,%.10g,%.10g,%d", x.drone_a, x.drone_b,
             group(x.drone_a), group(x.drone_b), x.start_s, x.end_s, x.end_s - x.start_s,
             x.min_distance_m, x.min_time_s, x.open ? 1 : 0);
  }
};

class ObstacleEventsCsv final : public ObservationSink {
 public:
  explicit ObstacleEventsCsv(const SinkSetup& s)
      : ObservationSink(s, "obstacle_events.csv",
                        "drone,group,obstacle,start_s,end_s,duration_s,min_distance_m,min_time_s,open"),
        names_(s.obstacle_names) {}

 protected:
  void Rows(const RunMetrics& m) override {
    for (int e : m.new_closed_obstacle_events()) Row(m.obstacle_events()[e]);
  }
  void Last(const RunMetrics& m) override {
    for (const ObstacleEvent& x : m.obstacle_events()) {
      if (x.open) Row(x);
    }
  }

 private:
  void Row(const ObstacleEvent& x) {
    csv_.Row("%d,%d,%s,%.10g,%.10g,%.10g,%.10g,%.10g,%d", x.drone, group(x.drone),
             names_[x.obstacle].c_str(), x.start_s, x.end_s, x.end_s - x.start_s,
             x.min_distance_m, x.min_time_s, x.open ? 1 : 0);
  }
  std::vector<std::string> names_;
};

class FlowCsv final : public ObservationSink {
 public:
  explicit FlowCsv(const SinkSetup& s)
      : ObservationSink(s, "flow.csv",
                        "window_start_s,window_end_s,group,cell,cell_start_m,region_m,density_per_m,"
                        "flow_per_s,space_mean_speed_mps,crossings,throughput_per_s,partial") {}

 protected:
  void Rows(const RunMetrics& m) override {
    for (const FlowWindow& w : m.new_flow_windows()) Row(w);
  }
  void Last(const RunMetrics& m) override {
    for (const FlowWindow& w : m.open_flow_windows()) Row(w);
  }

 private:
  void Row(const FlowWindow& w) {
    csv_.Row("%.10g,%.10g,%d,%d,%.10g,%.10g,%s,%s,%s,%s,%s,%d", w.start_s, w.end_s, w.group, w.cell,
             w.cell_start_m, w.region_m, Cell(w.density_per_m()).c_str(), Cell(w.flow_per_s()).c_str(),
             Cell(w.space_mean_speed_mps()).c_str(),
             w.crossings >= 0 ? std::to_string(w.crossings).c_str() : "",
             Cell(w.throughput_per_s()).c_str(), w.partial ? 1 : 0);
  }
};

/// comm.csv: the fault model's counters of each period; written only when the model is on
/// (opened at once then, as the other files: a run that ended before its first step had none).
class CommCsv final : public OutputSink {
 public:
  explicit CommCsv(const SinkSetup& s) {
    if (s.comm_active) {
      csv_.Open(s.dir + "/comm.csv",
                "step,time_s,sent,delivered,dropped,out_of_range,delayed,silenced,uses_live,"
                "uses_shifted,uses_constant_velocity,mean_prediction_age_s");
    }
  }
  void OnStep(const StepView& v, const RunMetrics&) override {
    if (!v.comm || !csv_.is_open()) return;
    const CommStats& c = *v.comm;
    const CommStats& b = last_;
    const long long uses = (c.uses_live - b.uses_live) + (c.uses_shifted - b.uses_shifted) +
                           (c.uses_state - b.uses_state);
    csv_.Row("%d,%.10g,%lld,%lld,%lld,%lld,%lld,%lld,%lld,%lld,%lld,%s", v.step, v.t_s,
             c.sent - b.sent, c.delivered - b.delivered, c.dropped - b.dropped,
             c.out_of_range - b.out_of_range, c.delayed - b.delayed, c.silenced - b.silenced,
             c.uses_live - b.uses_live, c.uses_shifted - b.uses_shifted, c.uses_state - b.uses_state,
             uses ? FormatDouble(MeanAgeSeconds(c.age_periods - b.age_periods, uses, c.period_s)).c_str() : "");
    csv_.Commit();
    last_ = c;
  }
  void OnFinish(const RunMetrics&, const RunResult&) override { csv_.Close(); }

 private:
  CsvFile csv_;
  CommStats last_;
};

/// drones.csv: each drone's figures over the run, rewritten whole at the start, at every
/// checkpoint and at the end (with when it was lost).
class DronesCsv final : public OutputSink {
 public:
  explicit DronesCsv(const SinkSetup& s, const RunMetrics& m) : path_(s.dir + "/drones.csv"), groups_(s.groups) {
    Write(m, {});
  }
  void OnStep(const StepView&, const RunMetrics&) override {}
  void OnCheckpoint(const RunMetrics& m) override { Write(m, {}); }
  void OnFinish(const RunMetrics& m, const RunResult& r) override { Write(m, r.lost); }

 private:
  void Write(const RunMetrics& m, const std::vector<LostDrone>& lost) const {
    std::string t =
        "drone,group,crossed,travel_time_s,free_flight_time_s,straight_time_s,delay_s,passage_speed_mps,"
        "mean_speed_desired_mps,path_length_m,min_distance_m,min_obstacle_distance_m,lost_at_s\n";
    std::vector<double> lost_at(groups_.size(), std::nan(""));
    for (const LostDrone& l : lost) {
      if (l.drone >= 0 && l.drone < static_cast<int>(lost_at.size())) lost_at[l.drone] = AsLoggedTime(l.t_s);
    }
    std::vector<double> passage(groups_.size(), std::nan(""));
    for (const Crossing& c : m.crossings()) passage[c.drone] = c.speed_desired_mps;
    char buf[512];
    const std::vector<DroneFigures> figures = m.drones();
    for (std::size_t i = 0; i < groups_.size(); ++i) {
      const DroneFigures& f = figures[i];
      const int d = static_cast<int>(i);
      const double travel = m.travel_time_s(d);
      std::snprintf(buf, sizeof buf, "%zu,%d,%d,%s,%s,%s,%s,%s,%s,%s,%s,%s,%s\n", i, groups_[i],
                    std::isnan(travel) ? 0 : 1, Cell(travel).c_str(), Cell(f.free_flight_time_s).c_str(),
                    Cell(f.straight_time_s).c_str(), Cell(m.delay_s(d)).c_str(), Cell(passage[i]).c_str(),
                    Cell(f.samples ? f.speed_desired_sum / f.samples : std::nan("")).c_str(),
                    Cell(f.path_length_m).c_str(), Cell(f.min_distance_m).c_str(),
                    Cell(f.min_obstacle_distance_m).c_str(), Cell(lost_at[i]).c_str());
      t += buf;
    }
    WriteFile(path_, t);
  }
  std::string path_;
  std::vector<int> groups_;
};

}  // namespace

SinkSetup MakeSinkSetup(const std::string& dir, const Config& config, const Scenario& scenario,
                        bool write_trajectories) {
  SinkSetup s;
  s.dir = dir;
  for (const DroneSetup& d : scenario.drones) s.groups.push_back(d.group);
  for (int k = 0; k < scenario.obstacles.count(); ++k) s.obstacle_names.push_back(scenario.obstacles.Name(k));
  s.step_s = config.game.step_s;
  s.period_s = config.control.period_s;
  s.plans_every_s = config.monitor.plans_every_s;
  s.trajectories_every_s = config.monitor.trajectories_every_s;
  s.write_trajectories = write_trajectories;
  s.comm_active = config.comm.Active();
  return s;
}

namespace {
/// Whether control step `step` is one of every `every_s` (> 0, a whole multiple of the period:
/// config.cc) simulated seconds.
bool EveryStep(double every_s, double period_s, long long step) {
  const long long every = std::max(1L, std::lround(every_s / period_s));
  return step % every == 0;
}
}  // namespace

bool IsPlanStep(double plans_every_s, double period_s, long long step) {
  return plans_every_s > 0.0 && EveryStep(plans_every_s, period_s, step);
}

bool IsTrajectoryStep(double trajectories_every_s, double period_s, long long step) {
  return !(trajectories_every_s > 0.0) || EveryStep(trajectories_every_s, period_s, step);
}

PlansCsv::PlansCsv(const SinkSetup& s)
    : csv_(std::make_unique<CsvFile>()), groups_(s.groups), step_s_(s.step_s),
      plans_every_s_(s.plans_every_s), period_s_(s.period_s) {
  csv_->Open(s.dir + "/plans.csv", "time_s,drone,group,k,t_k_s,x_m,y_m,z_m");
}
PlansCsv::~PlansCsv() = default;
void PlansCsv::OnFinish(const RunMetrics&, const RunResult&) { csv_->Close(); }

bool PlansCsv::WantsPlans(int step) const { return IsPlanStep(plans_every_s_, period_s_, step); }

void PlansCsv::OnStep(const StepView& v, const RunMetrics&) {
  if (!WantsPlans(v.step) || v.plans.empty()) return;
  for (std::size_t i = 0; i < v.plans.size(); ++i) {
    if (!v.plans[i]) continue;
    const std::vector<Vec3>& p = *v.plans[i];
    for (std::size_t k = 0; k < p.size(); ++k) {
      csv_->Num(v.t_s, 10);
      csv_->Int(static_cast<long long>(i));
      csv_->Int(groups_[i]);
      csv_->Int(static_cast<long long>(k));
      for (const double c : {v.t_s + static_cast<double>(k) * step_s_, p[k].x(), p[k].y(), p[k].z()}) {
        csv_->Num(c, 10);
      }
      csv_->EndRow();
    }
  }
  csv_->Commit();
}

// (opened at once, as the other files: a run that ended before its first step had none)
PlannersCsv::PlannersCsv(const SinkSetup& s) : csv_(std::make_unique<CsvFile>()) {
  csv_->Open(s.dir + "/planners.csv", "step,time_s,drone,solve_s");
}
PlannersCsv::~PlannersCsv() = default;
void PlannersCsv::OnFinish(const RunMetrics&, const RunResult&) { csv_->Close(); }

void PlannersCsv::OnStep(const StepView& v, const RunMetrics&) {
  if (v.drone_solve_s.empty()) return;
  for (std::size_t i = 0; i < v.drone_solve_s.size(); ++i) {
    const double solve_s = v.drone_solve_s[i];
    if (!std::isnan(solve_s)) csv_->Row("%d,%.10g,%zu,%.6g", v.step, v.t_s, i, solve_s);
  }
  csv_->Commit();
}

Sinks MakeSinks(const SinkSetup& setup, const RunMetrics& metrics) {
  Sinks s;
  if (setup.write_trajectories) {
    s.all.push_back(std::make_unique<TrajectoriesCsv>(setup));
    if (setup.plans_every_s > 0.0) s.all.push_back(std::make_unique<PlansCsv>(setup));
  }
  s.all.push_back(std::make_unique<SolverCsv>(setup));
  s.all.push_back(std::make_unique<TimeseriesCsv>(setup));
  s.all.push_back(std::make_unique<CrossingsCsv>(setup));
  s.all.push_back(std::make_unique<EventsCsv>(setup));
  s.all.push_back(std::make_unique<ObstacleEventsCsv>(setup));
  s.all.push_back(std::make_unique<FlowCsv>(setup));
  s.all.push_back(std::make_unique<CommCsv>(setup));
  s.all.push_back(std::make_unique<PlannersCsv>(setup));
  s.all.push_back(std::make_unique<DronesCsv>(setup, metrics));
  return s;
}

}  // namespace dronegame
