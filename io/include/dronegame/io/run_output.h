#pragma once
// Writes a run directory: config.yaml, trajectories.csv (incrementally), crossings.csv and
// summary.json. The formats are documented in docs/outputs.md.

#include <cstdio>
#include <functional>
#include <memory>
#include <string>

#include "dronegame/core/metrics.h"
#include "dronegame/core/simulation.h"
#include "dronegame/io/config.h"
#include "dronegame/io/json.h"

namespace dronegame {

/// Creates the directory (and parents); throws InputError when it cannot.
void MakeDirectories(const std::string& dir);

/// Writes further members into the summary's top-level object (the distributed run's figures).
using SummaryExtra = std::function<void(JsonWriter&)>;

class RunWriter final : public StepObserver {
 public:
  /// Opens the run's files in `dir` (created if needed). With write_trajectories false only
  /// config.yaml and summary.json are written (sweeps).
  RunWriter(const std::string& dir, const Config& config, const Scenario& scenario,
            bool write_trajectories);
  ~RunWriter() override;
  RunWriter(const RunWriter&) = delete;
  RunWriter& operator=(const RunWriter&) = delete;

  void OnStep(const StepView& view) override;
  /// Writes crossings.csv and summary.json.
  void Finish(const std::string& mode, const RunResult& result, const RunMetrics& metrics,
              const SummaryExtra& extra = {});

 private:
  std::string dir_;
  const Config& config_;
  std::FILE* traj_ = nullptr;
  std::FILE* solver_ = nullptr;
  std::vector<int> groups_;
};

/// The summary's JSON text (also used by sweeps).
std::string SummaryJson(const std::string& mode, const Config& config, const RunResult& result,
                        const RunMetrics& metrics, const SummaryExtra& extra = {});

/// Writes text to a file atomically enough for our purposes (write then rename); throws on error.
void WriteFile(const std::string& path, const std::string& text);

}  // namespace dronegame
