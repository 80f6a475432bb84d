#pragma once
// A run's configuration: plain structs of the core, read strictly from YAML (config.cc is the only
// place that knows YAML). Every key, its unit and valid range: docs/config.md.

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "dronegame/core/comm.h"
#include "dronegame/core/metrics.h"
#include "dronegame/core/params.h"
#include "dronegame/core/scenario.h"
#include "dronegame/core/simulation.h"
#include "dronegame/core/solver.h"

namespace dronegame {

/// How the distributed simulator runs (issue 3; docs/distributed.md). The in-process run ignores it.
struct SwarmOptions {
  /// Drone planners hosted by one planner process, >= 1.
  int drones_per_process = 1;
  /// Wall-clock time the world waits for a planner's answer before declaring its drones lost [s].
  double planner_timeout_s = 10.0;
  /// Wall-clock time for every process to start and match before the clock starts [s].
  double startup_timeout_s = 120.0;
  /// Fast DDS XML profile file; empty means the project's loopback-only profile.
  std::string dds_profile;
  /// DDS domain id, or -1 (`auto`): the launcher takes a free one on this host.
  int domain = -1;
  /// DDS Security (authentication, access control, encryption; docs/distributed.md).
  bool security = false;
  /// The security material to use (made by share/dronegame/security/make-run-keys.sh, e.g.
  /// shared between hosts); empty: the launcher makes the run's own under RUN/security.
  std::string security_dir;
  /// Keep the private keys the launcher made after the run (they are removed by default).
  bool keep_keys = false;
  /// The plan feed (dronegame/plan): each planner process writes its drones' committed plans
  /// once a period for observers, and the monitor counts what arrives (plan_loss_share). Nothing
  /// in the run uses it; off, a sample less per planner process and period.
  bool plan_feed = false;
};

/// What the monitor records beyond the figures every run has (docs/outputs.md).
struct MonitorOptions {
  /// separation_m, flow_window_s, flow_region_m, lane_window_s (core/metrics.h); its v0_mps is
  /// not a key: MetricsOptionsOf() takes game.v0_mps.
  MetricsOptions metrics{.separation_m = 0.1};
  /// Every this many simulated seconds, each drone's planned trajectory goes to plans.csv (the
  /// snapshots and the viewer's trails); 0: none.
  double plans_every_s = 1.0;
  /// Every this many simulated seconds, each drone's state goes to trajectories.csv; 0: at every
  /// control instant (long or large runs thin the largest file with it; the metrics observe every
  /// instant whatever it is).
  double trajectories_every_s = 0.0;
  /// Every this many simulated seconds, summary.json (marked incomplete) and drones.csv are
  /// rewritten, so a killed run leaves figures up to that moment.
  double checkpoint_every_s = 5.0;
};

struct Config {
  ScenarioSpec scenario;
  GameParams game;
  ControlOptions control;
  SolverOptions solver;
  SimOptions sim;
  SwarmOptions swarm;
  CommOptions comm;
  MonitorOptions monitor;
  /// comm.overrides, comm.silent and comm.crash as written (parsed into comm; docs/comm.md).
  struct CommText {
    std::string overrides, silent, crash;
  } comm_text;
  /// Where each key given was given (file:line, or the --set or sweep line that set it), and the
  /// file: for messages about the config found after it was read (MakeScenarioOf).
  std::map<std::string, std::string> where;
  std::string source;
};

/// The sections a run's config has (scenario, game, ...), as the loader knows them.
std::vector<std::string> ConfigSections();
/// The top-level keys of a sweep file (io/sweep.h LoadSweep): named here too, so that a sweep
/// file given as a run's config is said to be one.
inline const std::vector<std::string> kSweepFileKeys = {"base", "seeds", "set", "vary", "grid", "cases", "keep_runs"};

/// MakeScenario(c.scenario, c.game), a refusal of it (an InputError naming a scenario key: a box
/// too small, crossing boxes that would meet, a start inside a cylinder) named by where that key
/// was given, or by the file when it was not.
Scenario MakeScenarioOf(const Config& c);

/// Reads `path` strictly and applies `overrides` ("section.key=value", as from --set) on top.
/// Throws InputError naming the file, line and key (or the --set) of the first problem: a missing
/// file, YAML syntax, an unknown section or key, a wrong type, NaN, a value out of range, or
/// inconsistent values (for instance a horizon that is not a multiple of the step).
/// The metrics' options of a config (monitor section, game.v0_mps).
MetricsOptions MetricsOptionsOf(const Config& c);

/// `where[i]`, if given, names overrides[i] in messages (a sweep file's line); else "--set ...".
Config LoadConfig(const std::string& path, const std::vector<std::string>& overrides,
                  const std::vector<std::string>& where = {});

/// `text` as a double-quoted YAML scalar, which a --set value reads back as the same text (a
/// sweep passes a value that was quoted in its file so, not as the bare text YAML would read
/// anew: `group=1: loss=0.3` bare is a mapping).
std::string QuotedYaml(const std::string& text);
/// A text file's contents; InputError naming `what` for a directory or a file that cannot be read.
std::string ReadTextFile(const std::string& path, const char* what);

/// Same, from YAML text; `source` names it in messages.
Config ParseConfig(const std::string& yaml_text, const std::string& source,
                   const std::vector<std::string>& overrides, const std::vector<std::string>& where = {});

/// A config file read once, resolved against many sets of overrides (a sweep's runs): Resolve(o,
/// w) is LoadConfig(path, o, w) without reading the file again.
class ConfigFile {
 public:
  explicit ConfigFile(const std::string& path);
  ~ConfigFile();
  Config Resolve(const std::vector<std::string>& overrides, const std::vector<std::string>& where = {}) const;

 private:
  struct Source;
  std::shared_ptr<const Source> source_;
};

/// The fully resolved config as YAML; ParseConfig(DumpConfig(c)) == c.
std::string DumpConfig(const Config& c);
/// FNV-1a of DumpConfig(c), 16 hex digits: the processes of a distributed run compare it
/// (members.h), so that one started with another config is refused, not silently mixed in.
std::string ConfigHash(const Config& c);
/// The config with the keys that name this host's files cleared (swarm.dds_profile,
/// swarm.security_dir: absolute paths of the working directory they were given in), for hashes
/// that must agree between hosts and checkouts (ConfigHash, a sweep's shard.json).
Config WithoutHostPaths(const Config& c);

/// The value of one key of a resolved config as text ("game.horizon_s" -> "5").
std::string ConfigValue(const Config& c, const std::string& dotted_key);

/// All keys, in file order ("scenario.name", ...).
std::vector<std::string> ConfigKeys();

}  // namespace dronegame
