#pragma once
// `dronegame run CONFIG` without --inprocess: starts the world, the monitor and the planner
// processes of a distributed run on a DDS domain of its own, shows progress, and stops every
// child (by pid) on Ctrl-C, SIGTERM or a failure. docs/distributed.md.

#include <atomic>
#include <string>
#include <vector>

#include "dronegame/io/config.h"

namespace dronegame {

struct LaunchOptions {
  std::string out;                           ///< run directory (logs in out/logs/)
  const std::atomic<bool>* stop = nullptr;   ///< set by SIGINT/SIGTERM
  std::vector<std::string> command;          ///< the command line, for manifest.json
  bool replace = false;                      ///< --replace: an earlier run's out may be emptied
};

/// Exit codes: 0 complete; 1 interrupted or incomplete; 3 the world or the monitor failed;
/// 4 the run completed but a planner process failed (its drones were declared lost).
/// Throws InputError for a config the distributed mode cannot run.
int RunDistributed(const Config& config, const LaunchOptions& options);

}  // namespace dronegame
