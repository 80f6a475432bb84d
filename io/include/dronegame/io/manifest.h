#pragma once
// manifest.json: what a run directory needs to be reproduced from itself alone (docs/outputs.md).

#include <string>
#include <vector>

#include "dronegame/io/config.h"

namespace dronegame {

struct RunInfo {
  std::string mode;                   ///< inprocess | distributed | sweep
  std::vector<std::string> command;   ///< the command line as given
};

/// The manifest's JSON text: version and commit, command line, working directory, creation time
/// (UTC), mode, seed, the resolved config (also in config.yaml) and the command that reproduces
/// the run from the directory.
std::string ManifestJson(const std::string& dir, const Config& config, const RunInfo& info);
/// Writes dir/manifest.json.
void WriteManifest(const std::string& dir, const Config& config, const RunInfo& info);

}  // namespace dronegame
