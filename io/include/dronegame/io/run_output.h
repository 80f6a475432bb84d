#pragma once
// Writes a run directory (docs/outputs.md): config.yaml and manifest.json at the start; the CSV
// files row block by row block as the run goes (each block one write(2), so a killed run leaves
// whole rows only); summary.json at the start, every monitor.checkpoint_every_s simulated seconds
// (marked incomplete) and at the end.

#include <functional>
#include <string>
#include <vector>

#include "dronegame/core/metrics.h"
#include "dronegame/core/simulation.h"
#include "dronegame/io/config.h"
#include "dronegame/io/json.h"
#include "dronegame/io/output_sinks.h"

namespace dronegame {

/// Creates the directory (and parents); throws InputError when the path is at fault (a file in
/// the way, no permission), OutputError when the device is (full, read-only, failing).
void MakeDirectories(const std::string& dir);
/// Whether errno `err` is the device's failure (full, out of inodes or quota, read-only, failing),
/// not the path's (a file in the way, no permission).
bool IsDeviceFailure(int err);
/// Throws OutputError (exit 5) for `what` when the device failed or the file is inside an output
/// directory already claimed, else InputError (exit 2).
[[noreturn]] void ThrowFileError(const std::string& what, int err, bool inside_claimed);
/// A directory inside an output directory already claimed (a run's logs/, a sweep's runs/):
/// any failure is the output's (OutputError, exit 5), as a file written there would be.
void MakeOutputSubdirectory(const std::string& dir);

/// Writes text to a file atomically enough for our purposes (write then rename); throws on error.
void WriteFile(const std::string& path, const std::string& text);

/// A CSV file appended to in whole rows: Row() formats into a buffer, Commit() writes the buffer
/// with one write(2).
class CsvFile {
 public:
  CsvFile() = default;
  ~CsvFile();
  CsvFile(const CsvFile&) = delete;
  CsvFile& operator=(const CsvFile&) = delete;
  /// Creates (truncates) the file and writes the header line; throws InputError.
  void Open(const std::string& path, const std::string& header);
  bool is_open() const { return fd_ >= 0; }
  /// Appends one row (printf format, no newline) to the buffer.
  [[gnu::format(printf, 2, 3)]] void Row(const char* format, ...);
  /// The same row field by field, for the large files (trajectories, plans): Num(v, n) is
  /// printf's %.ng (std::to_chars, several times faster), Int(v) its %d; EndRow() ends it.
  void Num(double v, int precision);
  void Int(long long v);
  void EndRow();
  void Commit();
  void Close();

 private:
  int fd_ = -1;
  std::string path_;
  std::string buffer_;
  bool row_started_ = false;  // a field of the current row is written (Num, Int)
};

/// The run's metrics accumulator: the config's monitor options, and every drone's free flight
/// (LoneFlightTimes) as the reference of its delay.
RunMetrics MakeRunMetrics(const Config& config, const Scenario& scenario);

/// Writes further members into the summary's top-level object (the distributed run's figures).
using SummaryExtra = std::function<void(JsonWriter&)>;

/// One flat figure of merit of a run: the sweep's table.csv has a column per figure, and the
/// summary the same value under the same name (nested ones under their section).
struct Figure {
  std::string name;
  double value = 0.0;
  /// A top-level member of summary.json; false: it stands in its section there (solver, comm,
  /// wall_time_s) under its own name.
  bool top_level = true;
};
std::vector<Figure> RunFigures(const RunResult& result, const RunMetrics& metrics);

/// A run directory: config.yaml, obstacles.csv, the CSV sinks (output_sinks.h, drones.csv among
/// them) fed every period, and summary.json (at the start, every monitor.checkpoint_every_s
/// simulated seconds, at the end).
class RunWriter final : public StepObserver {
 public:
  /// Opens the run's files in `dir` (created if needed). With write_trajectories false,
  /// trajectories.csv and plans.csv are not written (sweeps). `metrics` is the accumulator the
  /// run feeds (read after each Observe).
  RunWriter(const std::string& dir, const Config& config, const Scenario& scenario,
            const RunMetrics& metrics, const std::string& mode, bool write_trajectories);
  ~RunWriter() override;
  RunWriter(const RunWriter&) = delete;
  RunWriter& operator=(const RunWriter&) = delete;

  void OnStep(const StepView& view) override;
  bool WantsPlans(int step) const override;
  /// Writes what the last observation added, drones.csv and the final summary.json.
  void Finish(const RunResult& result, const SummaryExtra& extra = {});
  /// What each checkpoint's summary.json adds (the monitor's `distributed` section, as the
  /// final summary has it): a run whose monitor was killed keeps it in its last checkpoint.
  /// The summary written at the start (a run killed before its first checkpoint) is written
  /// again with it.
  void SetCheckpointExtra(SummaryExtra extra);

 private:
  void Checkpoint(const StepView& v);

  std::string dir_;
  Config config_;
  const RunMetrics& metrics_;
  std::string mode_;
  Sinks sinks_;
  double next_checkpoint_s_ = 0.0;
  double wall_start_s_ = 0.0;
  SummaryExtra checkpoint_extra_;
  RunResult start_;  // what the summary of the start says (the fault model's state, no traffic)
  bool checkpointed_ = false;  // a checkpoint's summary.json replaced the one of the start
};

/// What a run's summary says before its first step: not complete, no steps, the fault model
/// on or off with every link class and no traffic (RunWriter's first summary).
RunResult StartResult(const Config& config, const Scenario& scenario);
/// summary.json of a run not begun, marked incomplete: the launcher's, until its monitor writes
/// its own (a distributed run stopped while it was being set up had none).
void WriteStartSummary(const std::string& dir, const std::string& mode, const Config& config, const Scenario& scenario);

/// The summary's JSON text (also used by sweeps). `checkpoint`: written while the run goes on.
std::string SummaryJson(const std::string& mode, const Config& config, const RunResult& result,
                        const RunMetrics& metrics, const SummaryExtra& extra = {},
                        bool checkpoint = false);

}  // namespace dronegame
