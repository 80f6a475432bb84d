#pragma once
// Parameter sweeps: a base config, a grid of overrides (and/or one axis at a time) times a list of
// seeds, run in parallel, one row per run in table.csv. Format: docs/config.md, section Sweeps.

#include <atomic>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "dronegame/io/config.h"

namespace dronegame {

/// At most this many runs in one sweep (a bigger comparison is several sweeps).
inline constexpr double kMaxSweepRuns = 100000;

struct SweepSpec {
  std::string source;  ///< the sweep file
  std::string hash;    ///< of the sweep file's text (shard.json)
  std::string base;    ///< the base config, resolved relative to the sweep file
  std::vector<std::uint64_t> seeds;
  std::vector<std::string> set;  ///< overrides applied to every run
  /// Axes varied one at a time (the others at the base value).
  std::vector<std::pair<std::string, std::vector<std::string>>> vary;
  /// Axes crossed as a full grid (and with the `vary` list).
  std::vector<std::pair<std::string, std::vector<std::string>>> grid;
  /// Named sets of overrides (`cases: {name: {key: value, ...}}`), each crossed with all the
  /// rest: setups that differ in several keys at once (a scenario and its drone count).
  std::vector<std::pair<std::string, std::vector<std::string>>> cases;
  bool keep_runs = false;  ///< write trajectories.csv and plans.csv of every run (the others always)
  /// Where each override ("key=value") is written in the sweep file (file:line), for the
  /// messages about a run's config (a case's own under its name and a NUL first; else the first
  /// place that gives the text).
  std::map<std::string, std::string> written_at;
};

struct SweepRun {
  std::vector<std::string> overrides;  ///< set + this run's values, as --set strings
  std::string case_name;               ///< its case (empty without cases)
  std::uint64_t seed = 0;
  Config config;  ///< resolved (every run is validated before any runs)
};

/// Reads a sweep file strictly (InputError naming file, line and key).
SweepSpec LoadSweep(const std::string& path);
/// Expands and validates every run.
std::vector<SweepRun> ExpandSweep(const SweepSpec& spec);
/// A share of a sweep's runs (`sweep --shard K/N`): run i belongs to shard i % N + 1, so the
/// split is stable and the run numbering is the unsharded one.
struct Shard {
  int k = 1, n = 1;
  bool Holds(std::size_t run) const { return static_cast<int>(run % static_cast<std::size_t>(n)) == k - 1; }
  /// How many of a sweep's `runs` this shard holds.
  std::size_t Count(std::size_t runs) const {
    std::size_t c = 0;
    for (std::size_t i = 0; i < runs; ++i) c += Holds(i) ? 1 : 0;
    return c;
  }
};
/// Parses "K/N" (1 <= K <= N <= 100000); InputError otherwise.
Shard ParseShard(const std::string& text);

/// Whether `out_dir` can be resumed as this shard of this sweep (RunSweep's `resume`): its
/// shard.json names the same runs (configs, case names, keep_runs), the same shard, and this
/// build (a table holds one build's runs). InputError, saying which differs, when not. Returns
/// the runs' configs hash (a DumpConfig a run), for RunSweep's `configs_hash`.
std::string CheckSweepResume(const SweepSpec& spec, const std::vector<SweepRun>& runs, const std::string& out_dir,
                             const Shard& shard);

/// Runs every run of the shard with `jobs` worker threads and writes out_dir/table.csv (its runs'
/// rows, in run order) and out_dir/runs/NNNN/. Returns the number of runs that did not complete.
/// Once *stop is set (a signal), the running runs end at their last whole period and no other
/// begins; the table is written all the same, every run not completed marked so (complete =
/// false; one never begun has no figures). `resume`: out_dir holds an earlier, unfinished
/// run of this shard of this sweep (its shard.json says so: InputError otherwise), and a run
/// whose directory says it completed (its row.csv, written once it did) is kept, not run again.
/// `configs_hash`: the runs' configs hash when the caller has it (CheckSweepResume's), else "".
int RunSweep(const SweepSpec& spec, const std::vector<SweepRun>& runs, const std::string& out_dir,
             int jobs,
             const std::vector<std::string>& command = {}, const Shard& shard = {},
             const std::atomic<bool>* stop = nullptr, bool resume = false, const std::string& configs_hash = "");

/// The table `dronegame merge` assembles from the tables of shard directories: the same header
/// everywhere, every run once, in run order: the unsharded sweep's table (but its wall-clock
/// columns). Each shard's DIR/shard.json (K, N, runs, the hash of every run's resolved config)
/// must say they are the N shards of one split of one sweep, made by one build. InputError when not, when a run appears twice or
/// one is missing, or a table is cut short. Reads only: the caller writes `table` once every
/// shard passed (a refused merge leaves its --out as it was). `incomplete`: how many runs did not
/// complete (complete = false: runs of an interrupted shard, which has a row for each of its runs).
/// `run_dirs`: each run's directory in its shard (SHARD/runs/NNNN), in run order, for the merge
/// to copy beside the table (the reports and plots read them, as in an unsharded sweep's).
struct MergedTable {
  std::string table;
  /// The merged directory's shard.json: shard 1/1 of the sweep (a sweep's directory: resumable,
  /// and no run or sweep goes inside it).
  std::string shard_json;
  int incomplete = 0;
  std::vector<std::string> incomplete_shards;  // the shard directories holding them
  std::vector<std::string> run_dirs;
};
MergedTable MergeSweepTables(const std::vector<std::string>& shard_dirs);

}  // namespace dronegame
