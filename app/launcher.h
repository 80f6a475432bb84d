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

/// Exit codes (docs/distributed.md, "Failures, teardown, exit codes"): 0 complete; 1
/// interrupted or incomplete; 3 the world or the monitor failed before the run completed, or a
/// planner process failed before the first Progress sample; 4 the run completed (summary.json
/// says so), but a planner process failed later, a planner was lost or a drone's plan could not
/// be flown (the world's own exit 4), or the world or the monitor failed after the monitor had
/// written the complete summary; 5 an output could not be written (a child exited 5).
/// Throws InputError for a config the distributed mode cannot run (exit 2).
int RunDistributed(const Config& config, const LaunchOptions& options);

}  // namespace dronegame
