#pragma once
// The CSV files of a run directory (docs/outputs.md), one class each: its header and its row are
// defined together, it holds by value what it needs beyond the step and the metrics, and adding
// a file is one class in io/src/output_sinks.cc and one line in its MakeSinks().

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "dronegame/core/control_loop.h"
#include "dronegame/core/metrics.h"
#include "dronegame/io/config.h"

namespace dronegame {

class CsvFile;

/// What every sink of a run may need, by value.
struct SinkSetup {
  std::string dir;
  std::vector<int> groups;                  ///< each drone's group
  std::vector<std::string> obstacle_names;  ///< Obstacles::Name of each obstacle index
  double step_s = 0.1;                      ///< game.step_s (the horizon grid)
  double period_s = 0.1;                    ///< control.period_s
  double plans_every_s = 0.0;               ///< monitor.plans_every_s (0: no plans.csv)
  double trajectories_every_s = 0.0;        ///< monitor.trajectories_every_s (0: every instant)
  bool write_trajectories = true;           ///< trajectories.csv and plans.csv
  bool comm_active = false;                 ///< the fault model is on (comm.csv)
};
SinkSetup MakeSinkSetup(const std::string& dir, const Config& config, const Scenario& scenario,
                        bool write_trajectories);

class OutputSink {
 public:
  virtual ~OutputSink() = default;
  /// One control period, after the metrics observed its instant.
  virtual void OnStep(const StepView& v, const RunMetrics& m) = 0;
  /// The run is over and the metrics observed the final state: the last rows, then close.
  virtual void OnFinish(const RunMetrics& m, const RunResult& r) = 0;
  /// A checkpoint of a run still going (monitor.checkpoint_every_s): files that are rewritten
  /// whole (drones.csv) write what they have.
  virtual void OnCheckpoint(const RunMetrics& m) { (void)m; }
  /// Whether OnStep reads v.plans at control step `step` (StepObserver::WantsPlans): only a sink
  /// that does says so.
  virtual bool WantsPlans(int step) const {
    (void)step;
    return false;
  }
};

/// Whether control step `step` is a plan step: one whose committed plans go to plans.csv every
/// plans_every_s (monitor.plans_every_s; 0: none). The world sends plans to the monitor at these.
bool IsPlanStep(double plans_every_s, double period_s, long long step);

/// Whether control step `step`'s states go to trajectories.csv: every step with
/// trajectories_every_s 0 (monitor.trajectories_every_s), else every that many seconds.
bool IsTrajectoryStep(double trajectories_every_s, double period_s, long long step);

/// plans.csv: each drone's committed plan every monitor.plans_every_s.
class PlansCsv final : public OutputSink {
 public:
  explicit PlansCsv(const SinkSetup& s);
  ~PlansCsv() override;
  void OnStep(const StepView& v, const RunMetrics& m) override;
  void OnFinish(const RunMetrics& m, const RunResult& r) override;
  bool WantsPlans(int step) const override;

 private:
  std::unique_ptr<CsvFile> csv_;
  std::vector<int> groups_;
  double step_s_, plans_every_s_, period_s_;
};

/// planners.csv: each drone's planner's solve time of each period.
class PlannersCsv final : public OutputSink {
 public:
  explicit PlannersCsv(const SinkSetup& s);
  ~PlannersCsv() override;
  void OnStep(const StepView& v, const RunMetrics& m) override;
  void OnFinish(const RunMetrics& m, const RunResult& r) override;

 private:
  std::unique_ptr<CsvFile> csv_;
};

/// Every sink of a run directory, in the order of docs/outputs.md (drones.csv is written at once,
/// from `metrics` as they are).
struct Sinks {
  std::vector<std::unique_ptr<OutputSink>> all;
};
Sinks MakeSinks(const SinkSetup& setup, const RunMetrics& metrics);

}  // namespace dronegame
