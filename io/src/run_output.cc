#include "dronegame/io/run_output.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "dronegame/core/error.h"
#include "dronegame/io/json.h"

namespace dronegame {

namespace fs = std::filesystem;

void MakeDirectories(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    throw InputError(dir + ": cannot create the output directory (" + ec.message() + ")");
  }
}

void WriteFile(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(path + ": cannot write (" + std::strerror(errno) + ")");
    out << text;
    out.flush();
    if (!out) throw InputError(path + ": write failed");
  }
  fs::rename(tmp, path);
}

RunWriter::RunWriter(const std::string& dir, const Config& config, const Scenario& scenario,
                     bool write_trajectories)
    : dir_(dir), config_(config) {
  for (const DroneSetup& d : scenario.drones) groups_.push_back(d.group);
  MakeDirectories(dir);
  WriteFile(dir + "/config.yaml", DumpConfig(config));
  if (write_trajectories) {
    const std::string path = dir + "/trajectories.csv";
    traj_ = std::fopen(path.c_str(), "w");
    if (!traj_) throw InputError(path + ": cannot write (" + std::strerror(errno) + ")");
    std::fputs("time_s,drone,group,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,ax_mps2,ay_mps2,az_mps2\n",
               traj_);
    const std::string spath = dir + "/solver.csv";
    solver_ = std::fopen(spath.c_str(), "w");
    if (!solver_) throw InputError(spath + ": cannot write (" + std::strerror(errno) + ")");
    std::fputs("step,time_s,termination,iterations,attempts,residual,relaxation,fallback,solve_s\n",
               solver_);
  }
}

RunWriter::~RunWriter() {
  if (traj_) std::fclose(traj_);
  if (solver_) std::fclose(solver_);
}

void RunWriter::OnStep(const StepView& v) {
  if (!traj_) return;
  for (std::size_t i = 0; i < v.states.size(); ++i) {
    const DroneState& x = v.states[i];
    const Vec3& a = v.accel[i];
    std::fprintf(traj_, "%.10g,%zu,%d,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g\n",
                 v.t_s, i, groups_[i], x.p_world.x(), x.p_world.y(), x.p_world.z(),
                 x.v_world.x(), x.v_world.y(), x.v_world.z(), a.x(), a.y(), a.z());
  }
  const SolveSummary& s = *v.solve;
  std::fprintf(solver_, "%d,%.10g,%s,%d,%d,%s,%.6g,%d,%.6g\n", v.step, v.t_s, ToString(s.termination),
               s.iterations, s.attempts, FormatDouble(s.residual).c_str(), s.relaxation,
               s.fallback ? 1 : 0, s.seconds);
  std::fflush(traj_);  // a killed run still leaves every completed step on disk
  std::fflush(solver_);
}

std::string SummaryJson(const std::string& mode, const Config& config, const RunResult& result,
                        const RunMetrics& m, const SummaryExtra& extra) {
  JsonWriter j;
  j.BeginObject();
  j.Field("mode", mode);
  j.Field("scenario", ToString(config.scenario.kind));
  j.Field("drones", config.scenario.drones);
  j.Field("seed", std::to_string(config.scenario.seed));
  j.Field("complete", result.complete);
  j.Field("steps", result.steps);
  j.Field("sim_time_s", result.sim_time_s);
  j.Field("wall_time_s", result.wall_time_s);
  j.Field("sim_seconds_per_wall_second",
          result.wall_time_s > 0 ? result.sim_time_s / result.wall_time_s : 0.0);
  j.Field("min_distance_m", m.min_distance_m());
  j.Field("min_distance_time_s", m.min_distance_time_s());
  j.BeginArray("min_distance_pair")
      .Value(static_cast<long long>(m.min_distance_pair().first))
      .Value(static_cast<long long>(m.min_distance_pair().second))
      .EndArray();
  if (std::isfinite(m.min_distance_between_groups_m())) {
    j.Field("min_distance_between_groups_m", m.min_distance_between_groups_m());
  } else {
    j.Null("min_distance_between_groups_m");
  }
  if (std::isfinite(m.min_obstacle_distance_m())) {
    j.Field("min_obstacle_distance_m", m.min_obstacle_distance_m());
  } else {
    j.Null("min_obstacle_distance_m");
  }
  j.Field("avg_speed_desired_mps", m.avg_speed_desired_mps());
  j.Field("mean_passage_speed_mps", m.mean_passage_speed_mps());
  j.Field("crossings", static_cast<long long>(m.crossings().size()));
  j.BeginObject("solver");
  j.Field("solves", m.solves());
  j.Field("mean_iterations", m.mean_iterations());
  j.Field("max_residual", m.max_residual());
  j.Field("unconverged_steps", m.unconverged_steps());
  j.Field("diverged_steps", m.diverged_steps());
  j.EndObject();
  // The communication fault model (docs/comm.md); all zero when it is off.
  const CommStats& c = result.comm;
  j.BeginObject("comm");
  j.Field("active", result.comm_active);
  j.Field("sent", c.sent);
  j.Field("delivered", c.delivered);
  j.Field("dropped", c.dropped);
  j.Field("dropped_share", c.dropped_share());
  j.Field("out_of_range", c.out_of_range);
  j.Field("delayed", c.delayed);
  j.Field("silenced", c.silenced);
  j.Field("uses_live", c.uses_live);
  j.Field("uses_shifted", c.uses_shifted);
  j.Field("uses_constant_velocity", c.uses_state);
  j.Field("unknown_pairs", c.unknown);
  j.Field("mean_prediction_age_s", c.mean_prediction_age_s());
  j.BeginObject("prediction_age_histogram");
  j.BeginArray("upper_edges_s");
  for (double e : kAgeEdges) j.Value(e);
  j.EndArray();
  j.BeginArray("counts");  // the last bin: above the last edge
  for (long long n : c.age_histogram) j.Value(n);
  j.EndArray();
  j.EndObject();
  j.BeginArray("by_link_class");
  for (const LinkClassStats& k : c.classes) {
    j.BeginObject();
    j.Field("from_group", k.from_group);
    j.Field("to_group", k.to_group);
    j.Field("sent", k.sent);
    j.Field("delivered", k.delivered);
    j.Field("dropped", k.dropped);
    j.Field("dropped_share", k.sent ? static_cast<double>(k.dropped) / static_cast<double>(k.sent) : 0.0);
    j.Field("delayed", k.delayed);
    j.EndObject();
  }
  j.EndArray();
  j.EndObject();
  // Loss of separation (monitor.separation_m; events.csv has every event).
  const auto& events = m.separation_events();
  j.BeginObject("separation");
  j.Field("threshold_m", m.separation_m());
  j.Field("events", static_cast<long long>(events.size()));
  double total = 0.0;
  const SeparationEvent* worst = nullptr;
  for (const SeparationEvent& e : events) {
    total += e.end_s - e.start_s;
    if (!worst || e.min_distance_m < worst->min_distance_m) worst = &e;
  }
  j.Field("total_duration_s", total);
  if (worst) {
    j.BeginObject("worst");
    j.BeginArray("pair").Value(static_cast<long long>(worst->drone_a)).Value(static_cast<long long>(worst->drone_b)).EndArray();
    j.Field("min_distance_m", worst->min_distance_m);
    j.Field("min_time_s", worst->min_time_s);
    j.Field("start_s", worst->start_s);
    j.Field("end_s", worst->end_s);
    j.EndObject();
  } else {
    j.Null("worst");
  }
  j.EndObject();
  j.BeginArray("lost_drones");
  for (const LostDrone& l : result.lost) {
    j.BeginObject();
    j.Field("drone", l.drone);
    j.Field("step", l.step);
    j.Field("time_s", l.t_s);
    j.Field("reason", l.reason);
    j.EndObject();
  }
  j.EndArray();
  if (extra) extra(j);
  j.EndObject();
  return j.str();
}

void RunWriter::Finish(const std::string& mode, const RunResult& result, const RunMetrics& m,
                       const SummaryExtra& extra) {
  if (traj_) {
    std::fclose(traj_);
    std::fclose(solver_);
    traj_ = solver_ = nullptr;
    std::string c = "drone,group,plane,time_s,x_m,y_m,z_m,speed_desired_mps\n";
    char buf[256];
    for (const Crossing& x : m.crossings()) {
      std::snprintf(buf, sizeof buf, "%d,%d,%s,%.10g,%.10g,%.10g,%.10g,%.10g\n", x.drone, x.group,
                    x.plane_axis == 0 ? "x=0" : "y=0", x.time_s, x.p_world.x(), x.p_world.y(),
                    x.p_world.z(), x.speed_desired_mps);
      c += buf;
    }
    WriteFile(dir_ + "/crossings.csv", c);
    std::string e =
        "drone_a,drone_b,group_a,group_b,start_s,end_s,duration_s,min_distance_m,min_time_s,open\n";
    for (const SeparationEvent& x : m.separation_events()) {
      std::snprintf(buf, sizeof buf, "%d,%d,%d,%d,%.10g,%.10g,%.10g,%.10g,%.10g,%d\n", x.drone_a,
                    x.drone_b, groups_[x.drone_a], groups_[x.drone_b], x.start_s, x.end_s,
                    x.end_s - x.start_s, x.min_distance_m, x.min_time_s, x.open ? 1 : 0);
      e += buf;
    }
    WriteFile(dir_ + "/events.csv", e);
  }
  WriteFile(dir_ + "/summary.json", SummaryJson(mode, config_, result, m, extra));
}

}  // namespace dronegame
