#include "dronegame/io/run_output.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "dronegame/core/error.h"
#include "dronegame/io/json.h"

namespace dronegame {

namespace fs = std::filesystem;

bool IsDeviceFailure(int err) {
  return err == ENOSPC || err == EROFS || err == EIO || err == EDQUOT;
}

void ThrowFileError(const std::string& what, int err, bool inside_claimed) {
  if (inside_claimed || IsDeviceFailure(err)) throw OutputError(what);
  throw InputError(what);
}

namespace {
void Make(const std::string& dir, bool inside_claimed) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    ThrowFileError(dir + ": cannot create the " + (inside_claimed ? "directory" : "output directory") + " (" +
                       (ec ? ec.message() : "not a directory") + ")",
                   ec ? ec.value() : ENOTDIR, inside_claimed);
  }
}
}  // namespace

void MakeDirectories(const std::string& dir) { Make(dir, false); }
void MakeOutputSubdirectory(const std::string& dir) { Make(dir, true); }

namespace {
/// A write that failed: the disk (or the device) is the cause, not the user's input.
[[noreturn]] void WriteFailed(const std::string& path, int err) {
  throw OutputError(path + ": write failed (" + std::strerror(err) + ")");
}
}  // namespace

void WriteFile(const std::string& path, const std::string& text) {
  // Written whole to PATH.tmp, then renamed: a reader (or a full disk) never sees half a file.
  const std::string tmp = path + ".tmp";
  // (every file is written into a directory claimed before, so a refusal here is the disk's or
  // the file system's, not the input's: a full disk, a file system remounted read-only, a
  // directory made immutable under the run)
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) WriteFailed(path, errno);
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t w = ::write(fd, text.data() + done, text.size() - done);
    if (w < 0 && errno == EINTR) continue;
    if (w < 0) {
      const int err = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      WriteFailed(path, err);
    }
    done += static_cast<std::size_t>(w);
  }
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    WriteFailed(path, err);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) WriteFailed(path, errno);
}

CsvFile::~CsvFile() {
  // Never throws: a run that failed to write is being unwound already.
  try {
    Close();
  } catch (const std::exception&) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
}

void CsvFile::Open(const std::string& path, const std::string& header) {
  Close();
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) WriteFailed(path, errno);  // (in a claimed directory, as WriteFile's)
  path_ = path;
  row_started_ = false;
  buffer_ = header + "\n";
  Commit();
}

void CsvFile::Row(const char* format, ...) {
  if (fd_ < 0) return;
  DG_CHECK(!row_started_, "CSV row started field by field and not ended");
  char buf[1024];
  std::va_list args;
  va_start(args, format);
  const int len = std::vsnprintf(buf, sizeof buf, format, args);
  va_end(args);
  DG_CHECK(len >= 0 && len < static_cast<int>(sizeof buf), "CSV row too long");
  buffer_.append(buf, static_cast<std::size_t>(len));
  buffer_ += '\n';
}

void CsvFile::Num(double v, int precision) {
  if (fd_ < 0) return;
  if (row_started_) buffer_ += ',';
  row_started_ = true;
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, precision);
  DG_CHECK(r.ec == std::errc(), "CSV number does not fit");
  buffer_.append(buf, r.ptr);
}

void CsvFile::Int(long long v) {
  if (fd_ < 0) return;
  if (row_started_) buffer_ += ',';
  row_started_ = true;
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  buffer_.append(buf, r.ptr);
}

void CsvFile::EndRow() {
  if (fd_ < 0) return;
  buffer_ += '\n';
  row_started_ = false;
}

void CsvFile::Commit() {
  if (fd_ < 0) return;
  std::size_t done = 0;
  while (done < buffer_.size()) {
    const ssize_t w = ::write(fd_, buffer_.data() + done, buffer_.size() - done);
    if (w < 0 && errno == EINTR) continue;
    if (w < 0) {
      buffer_.clear();  // what could not be written is lost; the run ends incomplete
      WriteFailed(path_, errno);
    }
    done += static_cast<std::size_t>(w);
  }
  buffer_.clear();
}

void CsvFile::Close() {
  if (fd_ < 0) return;
  Commit();
  ::close(fd_);
  fd_ = -1;
}

namespace {
double WallSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

RunMetrics MakeRunMetrics(const Config& config, const Scenario& scenario) {
  RunMetrics m(scenario, MetricsOptionsOf(config));
  // Free flight up to the run's end (a later crossing would not be seen anyway), plus a margin
  // for a drone pushed ahead of its lone flight: 10 s, or the run's duration if shorter. (The
  // lone flights run before anything else, without a word: with 10 s always, a run of 1 ms
  // simulated at a period of 1e-6 s flew 10^7 periods first and seemed to hang.)
  m.SetFreeFlightTimes(LoneFlightTimes(scenario, config.game, config.solver, config.control,
                                       config.sim.duration_s + std::min(10.0, config.sim.duration_s)));
  return m;
}

RunWriter::RunWriter(const std::string& dir, const Config& config, const Scenario& scenario,
                     const RunMetrics& metrics, const std::string& mode, bool write_trajectories)
    : dir_(dir), config_(config), metrics_(metrics), mode_(mode), wall_start_s_(WallSeconds()) {
  MakeOutputSubdirectory(dir);  // (claimed already: a run's --out, or a sweep's runs/NNNN)
  WriteFile(dir + "/config.yaml", DumpConfig(config));
  std::string o = "kind,x_m,y_m,z_m,radius_m\n";
  if (scenario.obstacles.ground_plane) o += "ground,,,0,\n";
  for (const Cylinder& c : scenario.obstacles.cylinders) {
    o += "cylinder," + FormatDouble(c.x_m) + "," + FormatDouble(c.y_m) + ",," + FormatDouble(c.radius_m) + "\n";
  }
  WriteFile(dir + "/obstacles.csv", o);
  sinks_ = MakeSinks(MakeSinkSetup(dir, config, scenario, write_trajectories), metrics);
  // A run killed before its first checkpoint still says it did not complete, and whether its
  // fault model is on (it said off, every link class missing, until the first checkpoint).
  start_ = StartResult(config, scenario);
  WriteFile(dir + "/summary.json", SummaryJson(mode_, config_, start_, metrics_, {}, true));
  next_checkpoint_s_ = config.monitor.checkpoint_every_s;
}

RunWriter::~RunWriter() = default;

RunResult StartResult(const Config& config, const Scenario& scenario) {
  RunResult r;
  r.comm_active = config.comm.Active();
  r.comm = NoTrafficYet(scenario, config.control.period_s);
  return r;
}

void WriteStartSummary(const std::string& dir, const std::string& mode, const Config& config, const Scenario& scenario) {
  // (no lone flights solved: a run not begun has no delays to refer to them)
  const RunMetrics metrics(scenario, MetricsOptionsOf(config));
  WriteFile(dir + "/summary.json", SummaryJson(mode, config, StartResult(config, scenario), metrics, {}, true));
}

void RunWriter::SetCheckpointExtra(SummaryExtra extra) {
  checkpoint_extra_ = std::move(extra);
  if (!checkpointed_) {
    WriteFile(dir_ + "/summary.json", SummaryJson(mode_, config_, start_, metrics_, checkpoint_extra_, true));
  }
}

void RunWriter::OnStep(const StepView& v) {
  for (const auto& sink : sinks_.all) sink->OnStep(v, metrics_);
  if (v.t_s + 1e-9 >= next_checkpoint_s_) Checkpoint(v);
}

bool RunWriter::WantsPlans(int step) const {
  for (const auto& sink : sinks_.all) {
    if (sink->WantsPlans(step)) return true;
  }
  return false;
}

void RunWriter::Checkpoint(const StepView& v) {
  RunResult r;
  r.complete = false;
  r.steps = v.step + 1;
  // (as the final summary's: the steps' periods, steps x period; v.t_s is the last one's start)
  r.sim_time_s = r.steps * config_.control.period_s;
  r.wall_time_s = WallSeconds() - wall_start_s_;
  if (v.comm) {
    r.comm_active = true;
    r.comm = *v.comm;
  }
  WriteFile(dir_ + "/summary.json", SummaryJson(mode_, config_, r, metrics_, checkpoint_extra_, true));
  checkpointed_ = true;
  for (const auto& sink : sinks_.all) sink->OnCheckpoint(metrics_);
  while (next_checkpoint_s_ <= v.t_s + 1e-9) next_checkpoint_s_ += config_.monitor.checkpoint_every_s;
}


std::vector<Figure> RunFigures(const RunResult& result, const RunMetrics& m) {
  const SeparationEvent* worst = Worst(m.separation_events());
  double throughput = 0.0;
  bool any = false;
  for (double q : m.throughput_per_group()) {
    if (std::isnan(q)) continue;
    throughput += q;
    any = true;
  }
  return {
      {"min_distance_m", m.min_distance_m()},
      {"min_distance_time_s", AsLoggedTime(m.min_distance_time_s())},
      {"min_distance_between_groups_m", m.min_distance_between_groups_m()},
      {"min_obstacle_distance_m", m.min_obstacle_distance_m()},
      {"avg_speed_desired_mps", m.avg_speed_desired_mps()},
      {"mean_passage_speed_mps", m.mean_passage_speed_mps()},
      {"crossings", static_cast<double>(m.crossings().size())},
      {"mean_delay_s", m.mean_delay_s()},
      {"max_delay_s", m.max_delay_s()},
      {"throughput_per_s", any ? throughput : std::nan("")},
      {"lane_index_at_crossings", m.lane_index_at_crossings()},
      // (null with monitor.separation_m = 0: no events are looked for, so none is no figure)
      {"separation_events", m.separation_m() > 0.0 ? static_cast<double>(m.separation_events().size()) : std::nan("")},
      {"separation_total_s", m.separation_m() > 0.0 ? TotalDuration(m.separation_events()) : std::nan("")},
      {"worst_separation_m", worst ? worst->min_distance_m : std::nan("")},
      // (summary.json: the obstacle_events object's `events`; a flat member of that name would
      // be a second key obstacle_events)
      {"obstacle_events", static_cast<double>(m.obstacle_events().size()), false},
      {"mean_iterations", m.mean_iterations(), false},
      {"max_residual", m.max_residual(), false},
      {"unconverged_steps", static_cast<double>(m.unconverged_steps()), false},
      {"max_nash_gap", m.max_nash_gap(), false},
      {"gap_unconverged_steps", static_cast<double>(m.gap_unconverged_steps()), false},
      {"clipped_drone_steps", static_cast<double>(m.clipped_drone_steps()), false},
      {"peak_accel_mps2", m.peak_accel_mps2()},
      {"wall_us_per_drone_step", m.planning_us_per_drone_step()},
      {"diverged_steps", static_cast<double>(m.diverged_steps()), false},
      {"wall_time_s", result.wall_time_s, false},
      {"comm_dropped_share", result.comm.dropped_share(), false},
      {"comm_mean_prediction_age_s", result.comm.mean_prediction_age_s(result.comm_active), false},
  };
}

std::string SummaryJson(const std::string& mode, const Config& config, const RunResult& result,
                        const RunMetrics& m, const SummaryExtra& extra, bool checkpoint) {
  JsonWriter j;
  j.BeginObject();
  j.Field("mode", mode);
  j.Field("scenario", ToString(config.scenario.kind));
  j.Field("drones", config.scenario.drones);
  j.Field("seed", std::to_string(config.scenario.seed));
  // The group scenarios' start boxes as built (keep_density grows them; config.yaml holds the
  // keys as given).
  if (config.scenario.kind == ScenarioKind::kOneOnOne) {
    j.Null("start_box_m");
  } else {
    const Vec3 box = StartBoxSize(config.scenario);
    j.BeginObject("start_box_m");
    j.Field("length", box.x());
    j.Field("width", box.y());
    j.Field("height", box.z());
    j.EndObject();
  }
  j.Field("complete", result.complete);
  // true while the run goes on (or when it was killed): figures of the states observed so far,
  // up to the last step's start, a period before sim_time_s (steps x period; the final summary
  // observes the end state too).
  j.Field("checkpoint", checkpoint);
  j.Field("steps", result.steps);
  j.Field("sim_time_s", AsLoggedTime(result.sim_time_s));
  j.Field("wall_time_s", result.wall_time_s);
  j.Field("sim_seconds_per_wall_second",
          result.wall_time_s > 0 ? result.sim_time_s / result.wall_time_s : 0.0);
  // The flat figures (the sweep's table.csv columns), non-finite ones as null; the solver's and
  // the fault model's are in their sections below.
  for (const Figure& f : RunFigures(result, m)) {
    if (f.top_level) j.Field(f.name.c_str(), f.value);
  }
  j.BeginArray("min_distance_pair")
      .Value(static_cast<long long>(m.min_distance_pair().first))
      .Value(static_cast<long long>(m.min_distance_pair().second))
      .EndArray();
  j.BeginObject("flow");
  j.Field("window_s", m.options().flow_window_s);
  j.Field("region_m", m.options().flow_region_m);
  j.Field("cells", m.options().flow_cells);
  j.BeginArray("throughput_per_s_by_group");
  for (double q : m.throughput_per_group()) j.Value(q);
  j.EndArray();
  j.EndObject();
  j.BeginObject("solver");
  j.Field("solves", m.solves());
  j.Field("mean_iterations", m.mean_iterations());
  j.Field("max_residual", m.max_residual());
  j.Field("unconverged_steps", m.unconverged_steps());
  j.Field("diverged_steps", m.diverged_steps());
  // (the game's solver; another algorithm uses none of it, the paper scheme no sweeps, Jacobi
  // sweeps no colouring: null, not the keys' defaults)
  const bool game = config.control.algorithm == "game";
  const bool sweeps = game && config.solver.method == SolverMethod::kNewton;
  const bool colours = sweeps && config.solver.schedule == SweepSchedule::kGaussSeidel;
  if (game) j.Field("method", ToString(config.solver.method));
  else j.Null("method");
  if (sweeps) j.Field("schedule", ToString(config.solver.schedule));
  else j.Null("schedule");
  if (colours) j.Field("colouring", ToString(config.solver.colouring));
  else j.Null("colouring");
  j.Field("max_nash_gap", m.max_nash_gap());
  j.Field("mean_nash_gap", m.mean_nash_gap());
  j.Field("gap_unconverged_steps", m.gap_unconverged_steps());
  // newton: control steps whose gap check found a drone above tolerance and resumed the sweeps.
  j.Field("resumed_steps", m.resumed_steps());
  j.Field("fallback_steps", m.fallback_steps());
  j.Field("tolerance", config.solver.tolerance);
  j.Field("algorithm", config.control.algorithm);
  // orca, social_force: drone-steps whose acceleration command the bound clipped.
  j.Field("clipped_drone_steps", static_cast<long long>(m.clipped_drone_steps()));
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
  j.Field("mean_prediction_age_s", c.mean_prediction_age_s(result.comm_active));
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
  if (m.separation_m() > 0.0) {
    j.Field("events", static_cast<long long>(events.size()));
    j.Field("total_duration_s", TotalDuration(events));
  } else {  // (monitor.separation_m = 0: off)
    j.Null("events");
    j.Null("total_duration_s");
  }
  // Between the groups only: the encounter's, without the start formation's own pairs (drawn
  // scenario.min_separation_m apart, which a threshold above that counts from t = 0).
  std::vector<SeparationEvent> between;
  for (const SeparationEvent& e : events) {
    if (m.group_of(e.drone_a) != m.group_of(e.drone_b)) between.push_back(e);
  }
  j.BeginObject("between_groups");
  if (m.separation_m() > 0.0 && m.groups() > 1) {
    j.Field("events", static_cast<long long>(between.size()));
    j.Field("total_duration_s", TotalDuration(between));
    const SeparationEvent* w = Worst(between);
    if (w) j.Field("worst_min_distance_m", w->min_distance_m);
    else j.Null("worst_min_distance_m");
  } else {  // (off, or one group)
    j.Null("events");
    j.Null("total_duration_s");
    j.Null("worst_min_distance_m");
  }
  j.EndObject();
  const SeparationEvent* worst = Worst(events);
  if (worst) {
    j.BeginObject("worst");
    j.BeginArray("pair").Value(static_cast<long long>(worst->drone_a)).Value(static_cast<long long>(worst->drone_b)).EndArray();
    j.Field("min_distance_m", worst->min_distance_m);
    j.Field("min_time_s", AsLoggedTime(worst->min_time_s));
    j.Field("start_s", AsLoggedTime(worst->start_s));
    j.Field("end_s", AsLoggedTime(worst->end_s));
    j.EndObject();
  } else {
    j.Null("worst");
  }
  j.EndObject();
  // Drones closer to an obstacle than monitor.obstacle_clearance_m (obstacle_events.csv).
  j.BeginObject("obstacle_events");
  j.Field("clearance_m", m.options().obstacle_clearance_m);
  j.Field("events", static_cast<long long>(m.obstacle_events().size()));
  j.Field("total_duration_s", TotalDuration(m.obstacle_events()));
  const ObstacleEvent* deepest = Worst(m.obstacle_events());
  if (deepest) {
    j.BeginObject("worst");
    j.Field("drone", deepest->drone);
    j.Field("obstacle", m.obstacles().Name(deepest->obstacle));
    j.Field("min_distance_m", deepest->min_distance_m);
    j.Field("min_time_s", AsLoggedTime(deepest->min_time_s));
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
    j.Field("time_s", AsLoggedTime(l.t_s));
    j.Field("reason", l.reason);
    j.Field("participant", l.participant);
    j.EndObject();
  }
  j.EndArray();
  if (extra) extra(j);
  j.EndObject();
  return j.str();
}

void RunWriter::Finish(const RunResult& result, const SummaryExtra& extra) {
  // The state the last period led to, what is still open, then every file closed.
  for (const auto& sink : sinks_.all) sink->OnFinish(metrics_, result);
  WriteFile(dir_ + "/summary.json", SummaryJson(mode_, config_, result, metrics_, extra));
}

}  // namespace dronegame
