// dronegame: the user-facing command. See `dronegame --help`.

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <set>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <exception>
#include <string>
#include <thread>
#include <vector>

#include "dronegame/core/error.h"
#include "dronegame/core/metrics.h"
#include "dronegame/core/scenario.h"
#include "dronegame/core/simulation.h"
#include "dronegame/dds/node.h"
#include "dronegame/io/config.h"
#include "dronegame/io/run_dir.h"
#include "dronegame/io/manifest.h"
#include "dronegame/io/run_output.h"
#include "dronegame/io/sweep.h"
#include "dronegame/io/version.h"
#include "launcher.h"
#include "progress_line.h"

extern char** environ;

namespace dronegame {
namespace {

/// The console's note of the steps in which a drone flew a fallback instead of a new plan (a
/// diverged solve, a plan or a reactive command not finite): a run completes even when every
/// step did, and the other counts may then say nothing.
std::string FallbackNote(const RunMetrics& m) {
  if (m.fallback_steps() == 0) return "";
  return "; " + std::to_string(m.fallback_steps()) +
         " steps with a drone flying a fallback (summary.json solver.fallback_steps)";
}

constexpr const char* kUsage = R"(usage:
  dronegame run CONFIG [--out DIR] [--replace] [--set section.key=value ...]
      Run a scenario distributed: a world, a monitor and one planner process per drone
      (swarm.drones_per_process per process) over Fast DDS on loopback. Writes the run directory
      DIR (default runs/KIND, KIND the scenario's kind: oneonone, headon, crossing, bottleneck,
      whatever the file is called): manifest.json, config.yaml, summary.json, the CSV logs
      (trajectories, plans, time series, events, flow, solver, ...; docs/outputs.md), DIR/logs/.
      DIR must be new or empty; one holding an earlier run is refused unless --replace, which
      empties it first; one another run is writing into is always refused.
  dronegame run CONFIG --inprocess [--out DIR] [--replace] [--set section.key=value ...]
      The same run with every drone in this process (the centralised reference).
  dronegame sweep SWEEP.yaml [--out DIR] [--replace | --resume] [--jobs N] [--shard K/N] [--check]
      Run a grid of overrides times seeds in-process, N runs at a time (default: all cores).
      Writes DIR (default runs/sweep)/table.csv and DIR/runs/NNNN/. --shard K/N runs only runs i with i % N = K - 1
      (the run numbers stay the unsharded ones), for a batch scheduler (docs/config.md, Sweeps).
      --check: validate every run and list them (number, case, seed, overrides), run none;
      with --out, also check that DIR could be claimed (nothing is created or emptied).
      --resume: continue an interrupted or killed sweep in DIR (the same sweep and shard): the
      runs that completed are kept, the others run anew.
  dronegame merge SHARD_DIR... --out DIR [--replace]
      Assemble DIR/table.csv from the shards' tables: the unsharded sweep's table (the wall-clock
      columns aside), checked to be every shard of one sweep (a refused merge leaves DIR as it was),
      with each run's directory copied to DIR/runs/ as an unsharded sweep has them.
  dronegame check CONFIG [--set section.key=value ...]
      Validate a config and print it fully resolved.
  dronegame plot DIR [--times T1,T2,...]
      PNG figures of a run or sweep directory into DIR/plots/ (headless; Debian's python3 and
      matplotlib). --times: the snapshot instants [s] (default: four over the run).
  dronegame view DIR [--every S]
      A self-contained 3-D replay of a run, DIR/view.html (opens without network access).
      --every: only the instants of every S simulated seconds (a long or large run's page is
      about 85 bytes per drone and instant).
  dronegame --help | --version

Exit codes: 0 success; 1 a run did not complete (interrupted); 2 bad input (config, arguments,
files); 3 internal error (distributed: the world or the monitor failed before the run completed,
or a planner process before the first period); 4 a distributed run completed (summary.json says
so) but a process failed or drones were lost (planners lost, a plan that could not be flown:
summary.json's lost_drones; or the world or the monitor failed after the complete summary); 5 an
output could not be written (a full disk, a file system gone read-only: the file and the reason
are named, the run is incomplete). docs/distributed.md has the details.
)";

/// Bad command-line words: an InputError after which the usage text is shown.
class UsageError : public InputError {
 public:
  using InputError::InputError;
};

std::atomic<bool> g_stop{false};
extern "C" void OnSignal(int) { g_stop = true; }
/// Ctrl-C, SIGTERM and a hang-up (the terminal or ssh session gone) stop a run or sweep cleanly;
/// a hang-up ignored from the start (nohup) stays ignored. (SIGPIPE is ignored from the start:
/// main.)
void StopOnSignals() {
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
    if (std::signal(sig, OnSignal) == SIG_IGN && sig == SIGHUP) std::signal(sig, SIG_IGN);
  }
}

struct Args {
  std::string command;
  std::string file;
  std::string out;
  std::vector<std::string> sets;
  bool inprocess = false;
  bool replace = false;                   ///< --replace: empty an earlier run's --out first
  bool resume = false;                    ///< sweep --resume: continue the sweep in --out
  std::string shard;                      ///< sweep --shard K/N
  std::vector<std::string> more;          ///< merge: the shard directories after the first
  int jobs = 0;
  std::string times;                      ///< plot --times
  std::string every;                      ///< view --every
  bool check = false;                     ///< sweep --check: list the runs, run none
  bool help = false;                      ///< --help or -h after the command (not as a value)
  std::vector<std::string> command_line;  ///< argv as given (manifest.json)
};

Args Parse(int argc, char** argv) {
  Args a;
  if (argc < 2) throw UsageError("missing command");
  a.command = argv[1];
  a.command_line.assign(argv, argv + argc);
  std::set<std::string> given;  // options that take one value: given once
  for (int i = 2; i < argc; ++i) {
    const std::string s = argv[i];
    auto value = [&](const char* flag, bool once = true) -> std::string {
      if (i + 1 >= argc) throw UsageError(std::string(flag) + " needs a value");
      if (once && !given.insert(flag).second) throw UsageError(std::string(flag) + " is given twice");
      const std::string v = argv[++i];
      if (v.empty()) throw UsageError(std::string(flag) + " needs a value, got ''");
      // (`--out --replace` took the option as the directory's name)
      if (v.rfind("--", 0) == 0) throw UsageError(std::string(flag) + " needs a value, got the option '" + v + "'");
      return v;
    };
    if (s == "--out") {
      a.out = value("--out");
    } else if (s == "--set") {
      a.sets.push_back(value("--set", false));
    } else if (s.rfind("--set=", 0) == 0) {
      a.sets.push_back(s.substr(6));
    } else if (s == "--times") {
      a.times = value("--times");
    } else if (s == "--every") {
      a.every = value("--every");
    } else if (s == "--inprocess") {
      a.inprocess = true;
    } else if (s == "--replace") {
      a.replace = true;
    } else if (s == "--resume") {
      a.resume = true;
    } else if (s == "--check") {
      a.check = true;
    } else if (s == "--help" || s == "-h") {
      a.help = true;  // (the rest is not checked: the usage is all that is asked for)
      return a;
    } else if (s == "--shard") {
      a.shard = value("--shard");
    } else if (s == "--jobs") {
      const std::string v = value("--jobs");
      // At most kMaxJobs parallel runs (each a thread with its own solver).
      constexpr int kMaxJobs = 256;
      if (v.empty() || v.size() > 3 || v.find_first_not_of("0123456789") != std::string::npos ||
          std::stoi(v) < 1 || std::stoi(v) > kMaxJobs) {
        throw UsageError("--jobs expects a whole number in [1, " + std::to_string(kMaxJobs) + "], got '" +
                         v.substr(0, 20) + "'");
      }
      a.jobs = std::stoi(v);
    } else if (!s.empty() && s[0] == '-') {
      throw UsageError("unknown option '" + s + "'");
    } else if (a.file.empty()) {
      a.file = s;
    } else if (a.command == "merge") {
      a.more.push_back(s);
    } else {
      throw UsageError("unexpected argument '" + s + "'");
    }
  }
  const bool on_dir = a.command == "plot" || a.command == "view";
  if (a.file.empty()) {
    throw UsageError(a.command + (a.command == "merge" ? ": missing the shard directories"
                                  : on_dir             ? ": missing the run directory"
                                                       : ": missing the config file"));
  }
  if (!a.times.empty() && a.command != "plot") throw UsageError("--times is an option of plot");
  if (!a.every.empty() && a.command != "view") throw UsageError("--every is an option of view");
  if (a.check && a.command != "sweep") throw UsageError("--check is an option of sweep");
  if (a.resume && a.command != "sweep") throw UsageError("--resume is an option of sweep");
  if (a.resume && a.replace) throw UsageError("--resume keeps what --replace empties: give one of them");
  if (a.resume && a.check) throw UsageError("--resume runs, --check runs nothing: give one of them");
  if (a.resume && a.out.empty()) throw UsageError("--resume needs the --out of the sweep to continue");
  // Options a command has no use for are refused, not ignored.
  const bool run = a.command == "run", sweep = a.command == "sweep", merge = a.command == "merge";
  if (a.jobs && !sweep) throw UsageError("--jobs is an option of sweep");
  if (!a.shard.empty() && !sweep) throw UsageError("--shard is an option of sweep");
  if (a.replace && !(run || sweep || merge)) throw UsageError("--replace is an option of run, sweep and merge");
  if (!a.out.empty() && !(run || sweep || merge)) throw UsageError("--out is an option of run, sweep and merge");
  if (a.inprocess && !run) throw UsageError("--inprocess is an option of run");
  return a;
}

/// An in-process run's progress on stderr (progress_line.h, as the launcher shows its own): with
/// the game, the control steps that did not converge so far, and a note at the first of them (a
/// run of such steps is slow, and its plans are no equilibria). Reads the metrics after they saw
/// the step (simulation.cc's Record calls it after them).
class Progress final : public StepObserver {
 public:
  Progress(StepObserver* next, const RunMetrics& metrics, const Config& config)
      : next_(next), metrics_(metrics), config_(config), game_(config.control.algorithm == "game") {}
  /// Before the first period: a large run's first one may take many seconds, which had shown
  /// nothing at all.
  void Begin() {
    char line[200];
    std::snprintf(line, sizeof line, "t %6.1f / %.1f s simulated | the first control period under way", 0.0,
                  config_.sim.duration_s);
    line_.Show(line, -0.5);
  }
  void OnStep(const StepView& v) override {
    next_->OnStep(v);
    const int failed = metrics_.unconverged_steps() + metrics_.diverged_steps();
    if (game_ && !noted_ && failed > 0 && v.solve) Note(v);
    const double t = std::min(v.t_s + config_.control.period_s, config_.sim.duration_s);  // (flown)
    char line[200];
    char unconverged[48] = "";
    if (game_) std::snprintf(unconverged, sizeof unconverged, " | unconverged steps: %d", metrics_.unconverged_steps());
    std::snprintf(line, sizeof line, "t %6.1f / %.1f s simulated%s | %.1f s wall", t, config_.sim.duration_s,
                  unconverged, line_.WallSeconds());
    line_.Show(line, t / config_.sim.duration_s);
  }
  bool WantsPlans(int step) const override { return next_->WantsPlans(step); }
  /// Ends the progress line (before the summary line).
  void End() { line_.End(); }

 private:
  /// The first step that did not converge (or diverged), as it comes.
  void Note(const StepView& v) {
    const SolveSummary& s = *v.solve;
    std::string what;
    char buf[160];
    if (s.termination == Termination::kDiverged) {
      what = "diverged";
    } else if (std::isfinite(s.nash_gap) && s.nash_gap > config_.solver.tolerance) {
      std::snprintf(buf, sizeof buf, "did not converge (Nash gap %.3g, above solver.tolerance %.3g)", s.nash_gap,
                    config_.solver.tolerance);
      what = buf;
    } else {
      // (the paper scheme: its co-state residual, not the gap, stopped above the tolerance)
      std::snprintf(buf, sizeof buf, "did not converge within its iteration budget (solver.tolerance %.3g)",
                    config_.solver.tolerance);
      what = buf;
    }
    line_.End();
    std::fprintf(stderr,
                 "dronegame: note: control step %d (t = %.1f s) %s after %.2f s: its plans are no "
                 "equilibrium, and a run of such steps is slow (docs/config.md: solver.tolerance, "
                 "game.arrival_radius_m)\n",
                 v.step, v.t_s, what.c_str(), s.seconds);
    noted_ = true;
  }

  StepObserver* next_;
  const RunMetrics& metrics_;
  const Config& config_;
  const bool game_;  // (the game has a solver whose steps may not converge)
  ProgressLine line_;
  bool noted_ = false;
};

int Run(const Args& a) {
  const Config config = LoadConfig(a.file, a.sets);
  const std::string out = a.out.empty() ? "runs/" + std::string(ToString(config.scenario.kind)) : a.out;
  if (!a.inprocess) {
    StopOnSignals();
    // The launcher claims --out once it has checked everything else.
    return RunDistributed(config, LaunchOptions{out, &g_stop, a.command_line, a.replace});
  }
  const Scenario scenario = MakeScenarioOf(config);
  const RunDirectory claim(out, a.replace);  // after every check: a refusal costs no earlier run
  RunMetrics metrics = MakeRunMetrics(config, scenario);
  RunWriter writer(out, config, scenario, metrics, "inprocess", true);
  WriteManifest(out, config, {"inprocess", a.command_line});
  StopOnSignals();
  std::fprintf(stderr, "dronegame: %s, %d drones, seed %llu, %.1f s simulated -> %s\n",
               ToString(config.scenario.kind), config.scenario.drones,
               static_cast<unsigned long long>(config.scenario.seed), config.sim.duration_s,
               out.c_str());
  Progress progress(&writer, metrics, config);
  progress.Begin();
  const RunResult result = RunInProcess(scenario, config.game, config.solver, config.control,
                                        config.sim, &metrics, &progress, &g_stop, config.comm);
  progress.End();  // (before the summary line)
  writer.Finish(result);
  // The solver's counts for the game; a reactive planner has no solver, only its clipped commands.
  char planning[160];
  if (config.control.algorithm == "game") {
    std::snprintf(planning, sizeof planning, "solver mean %.1f iterations, %d unconverged, %d diverged steps",
                  metrics.mean_iterations(), metrics.unconverged_steps(), metrics.diverged_steps());
  } else {
    std::snprintf(planning, sizeof planning, "%s: %ld drone-steps clipped by the acceleration bound",
                  config.control.algorithm.c_str(), metrics.clipped_drone_steps());
  }
  // The group scenarios' start spacing (scenario.min_separation_m) is often the smallest
  // distance of all; between the groups is the encounter's (the paper's tables' figure).
  char between[64] = "";
  if (const double g = metrics.min_distance_between_groups_m(); std::isfinite(g)) {
    std::snprintf(between, sizeof between, " (between groups %.4f m)", g);
  }
  // Simulated times to a tenth of a second, and a run shorter than that as it is (1 ms had read
  // "after 0.0 s simulated").
  const auto sim_time = [](double t) {
    char s[32];
    std::snprintf(s, sizeof s, t > 0.0 && t < 0.1 ? "%g" : "%.1f", t);
    return std::string(s);
  };
  std::printf("%s: %s after %s s simulated in %.2f s wall; min distance %.4f m at t = %s s%s; "
              "avg speed along desired %.3f m/s; %zu of %d drones crossed their plane; %s%s\n",
              out.c_str(), result.complete ? "complete" : "INCOMPLETE", sim_time(result.sim_time_s).c_str(),
              result.wall_time_s, metrics.min_distance_m(), sim_time(metrics.min_distance_time_s()).c_str(), between,
              metrics.avg_speed_desired_mps(), metrics.crossings().size(),
              static_cast<int>(scenario.drones.size()), planning, FallbackNote(metrics).c_str());
  return result.complete ? 0 : 1;
}

int Sweep(const Args& a) {
  if (!a.sets.empty() || a.inprocess) throw UsageError("sweep takes --out, --replace, --resume, --jobs, --shard and --check only");
  const Shard shard = a.shard.empty() ? Shard{} : ParseShard(a.shard);
  const SweepSpec spec = LoadSweep(a.file);
  const std::vector<SweepRun> runs = ExpandSweep(spec);
  const std::size_t held = shard.Count(runs.size());
  // (not refused: a batch scheduler may split into more shards than a sweep has runs)
  if (held == 0) {
    std::fprintf(stderr, "dronegame: note: shard %s holds none of the sweep's %zu runs\n", a.shard.c_str(), runs.size());
  }
  if (a.check) {
    // Every run validated (ExpandSweep) and listed, none run, no directory claimed.
    const std::set<std::string> every(spec.set.begin(), spec.set.end());
    std::string common;
    for (const std::string& kv : spec.set) common += " " + kv;
    // With --out: whether the sweep could claim it (checked, nothing created or emptied).
    const std::string out_state = a.out.empty() ? "" : RunDirectory::Check(a.out, a.replace);
    std::printf("# %s: %zu runs%s; every run:%s\n", a.file.c_str(), runs.size(),
                a.shard.empty() ? "" : (", shard " + a.shard + " listed").c_str(),
                common.empty() ? " the base config" : common.c_str());
    if (!out_state.empty()) std::printf("# --out %s: %s\n", a.out.c_str(), out_state.c_str());
    for (std::size_t i = 0; i < runs.size(); ++i) {
      if (!shard.Holds(i)) continue;
      std::string own;
      // Each override as the run's config resolved it, in YAML (`dronegame check`'s form: a
      // text quoted); the seed is shown first.
      for (const std::string& kv : runs[i].overrides) {
        if (every.count(kv) || kv.rfind("scenario.seed=", 0) == 0) continue;
        const std::string key = kv.substr(0, kv.find('='));
        own += " " + key + "=" + ConfigValue(runs[i].config, key);
      }
      const std::string& c = runs[i].case_name;
      std::printf("%04zu%s seed=%llu%s\n", i,
                  c.empty() ? "" : (" case=" + (c.find(' ') == std::string::npos ? c : "\"" + c + "\"")).c_str(),
                  static_cast<unsigned long long>(runs[i].seed), own.c_str());
    }
    return 0;
  }
  const int jobs = a.jobs > 0 ? a.jobs : std::max(1u, std::thread::hardware_concurrency());
  const std::string out = a.out.empty() ? "runs/sweep" : a.out;
  const RunDirectory claim(out, a.replace, a.resume);
  // (refused before the start is announced; RunSweep checks again, as its contract says, with
  // the runs' configs hash made here)
  const std::string configs_hash = a.resume ? CheckSweepResume(spec, runs, out, shard) : "";
  const std::string of_shard =
      a.shard.empty() ? "" : ", shard " + a.shard + ": " + std::to_string(held) + (held == 1 ? " run" : " runs");
  std::fprintf(stderr, "dronegame: sweep of %zu runs%s, %d at a time -> %s\n", runs.size(), of_shard.c_str(), jobs,
               out.c_str());
  StopOnSignals();
  const int incomplete = RunSweep(spec, runs, out, jobs, a.command_line, shard, &g_stop, a.resume, configs_hash);
  std::printf("%s/table.csv: %zu runs, %d incomplete%s\n", out.c_str(), held, incomplete,
              g_stop && incomplete > 0 ? " (interrupted)" : "");
  return incomplete == 0 ? 0 : 1;
}

int Check(const Args& a) {
  const Config config = LoadConfig(a.file, a.sets);
  (void)MakeScenarioOf(config);
  std::fputs(DumpConfig(config).c_str(), stdout);
  return 0;
}

/// Runs one of the Python helpers installed next to the binaries (share/dronegame/) under
/// Debian's /usr/bin/python3 and returns its exit code (2: bad input, reported by the helper).
int RunHelper(const std::string& script, const std::vector<std::string>& args) {
  constexpr const char* kPython = "/usr/bin/python3";
  const std::string path = dds::ShareFile(script);
  if (::access(kPython, X_OK) != 0) {
    std::fprintf(stderr, "dronegame: error: %s not found; run scripts/install-deps.sh\n", kPython);
    return 3;
  }
  if (::access(path.c_str(), R_OK) != 0) {
    std::fprintf(stderr, "dronegame: error: %s not found (rebuild: scripts/build.sh)\n", path.c_str());
    return 3;
  }
  std::vector<std::string> words = {kPython, "-I", path};  // -I: no user site, no PYTHON* variables
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  if (posix_spawn(&pid, kPython, nullptr, nullptr, argv.data(), environ) != 0) {
    std::fprintf(stderr, "dronegame: error: cannot start %s: %s\n", kPython, std::strerror(errno));
    return 3;
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFEXITED(status)) {
    const int rc = WEXITSTATUS(status);
    if (rc == 0 || rc == 2 || rc == 3) return rc;  // done, bad input, not installed
    std::fprintf(stderr, "dronegame: internal error: %s failed (exit %d)\n", script.c_str(), rc);
    return 3;
  }
  std::fprintf(stderr, "dronegame: error: %s ended by signal %d\n", script.c_str(), WTERMSIG(status));
  return 3;
}

int Plot(const Args& a) {
  if (!a.sets.empty() || a.inprocess || !a.out.empty()) throw UsageError("plot takes DIR and --times only");
  std::vector<std::string> args = {a.file};
  if (!a.times.empty()) args.insert(args.end(), {"--times", a.times});
  return RunHelper("plot.py", args);
}

int Merge(const Args& a) {
  if (a.out.empty()) throw UsageError("merge needs --out DIR");
  if (!a.sets.empty() || a.inprocess || a.jobs || !a.shard.empty() || !a.times.empty()) {
    throw UsageError("merge takes shard directories, --out and --replace only");
  }
  std::vector<std::string> shards = {a.file};
  shards.insert(shards.end(), a.more.begin(), a.more.end());
  // --out must be none of the shards, nor hold one (--replace would empty it before it is read),
  // nor be inside one (--replace emptied a shard's run directory, and the copy of the shard's
  // runs into itself went on until a name was too long).
  namespace fs = std::filesystem;
  for (const std::string& d : shards) {
    // (the command line is well formed: a one-line refusal, as every other merge refusal)
    if (PathWithin(d, a.out)) throw InputError("merge: --out " + a.out + " is or holds the shard " + d);
    if (PathWithin(a.out, d)) throw InputError("merge: --out " + a.out + " is inside the shard " + d);
  }
  const fs::path out = fs::weakly_canonical(a.out);
  // Every check before the claim: a refused merge leaves --out as it was (--replace emptied it
  // first, and a failed merge lost the table merged before).
  RunDirectory::Check(a.out, a.replace);
  const MergedTable merged = MergeSweepTables(shards);
  const RunDirectory claim(a.out, a.replace);
  // The runs' directories beside the table, as an unsharded sweep has them (the reports read
  // their summaries), copied first: the table last, once they are there. A run directory a
  // shard does not have (deleted, or a run that never began) is said, and the merge exits 1.
  int copied = 0, absent = 0;
  std::string first_absent;
  fs::create_directories(out / "runs");
  for (const std::string& dir : merged.run_dirs) {
    const fs::path from(dir);
    if (!fs::is_directory(from)) {
      if (absent++ == 0) first_absent = dir;
      continue;
    }
    std::error_code e;
    fs::copy(from, out / "runs" / from.filename(), fs::copy_options::recursive, e);
    if (e) throw OutputError("merge: copying " + dir + " to " + (out / "runs").string() + ": " + e.message());
    ++copied;
  }
  WriteFile(a.out + "/shard.json", merged.shard_json);
  WriteFile(a.out + "/table.csv", merged.table);
  std::printf("%s/table.csv: merged from %zu shards, %d run directories copied to %s/runs/\n", a.out.c_str(),
              shards.size(), copied, a.out.c_str());
  if (absent > 0) {
    std::fprintf(stderr, "dronegame: merge: %d run directories are not in their shards (first: %s): the merge has their rows only\n",
                 absent, first_absent.c_str());
  }
  const int incomplete = merged.incomplete;
  if (incomplete > 0) {
    // (an interrupted shard's runs: its table has them, marked; resume that shard)
    std::string where;
    for (const std::string& d : merged.incomplete_shards) where += (where.empty() ? "" : ", ") + d;
    std::fprintf(stderr,
                 "dronegame: merge: %d runs did not complete (complete = false in the table), in %s: resume %s "
                 "(dronegame sweep SWEEP.yaml --out SHARD_DIR --shard K/N --resume), then merge again with --replace\n",
                 incomplete, where.c_str(), merged.incomplete_shards.size() == 1 ? "that shard" : "those shards");
    return 1;
  }
  return absent > 0 ? 1 : 0;
}

int View(const Args& a) {
  if (!a.sets.empty() || a.inprocess || !a.out.empty()) throw UsageError("view takes DIR and --every only");
  std::vector<std::string> args = {a.file};
  if (!a.every.empty()) args.insert(args.end(), {"--every", a.every});
  return RunHelper("view.py", args);
}

int Main(int argc, char** argv) {
  if (argc >= 2 && (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0)) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  if (argc >= 2 && std::strcmp(argv[1], "--version") == 0) {
    std::printf("dronegame %s (%s)\n", Version(), GitCommit());
    return 0;
  }
  try {
    // The command before its words: a misspelt one is named as such, not as a missing file.
    static const std::pair<const char*, int (*)(const Args&)> kCommands[] = {
        {"run", Run}, {"sweep", Sweep}, {"check", Check}, {"plot", Plot}, {"view", View}, {"merge", Merge}};
    const auto command = std::find_if(std::begin(kCommands), std::end(kCommands),
                                      [&](const auto& c) { return argc >= 2 && std::strcmp(c.first, argv[1]) == 0; });
    if (argc >= 2 && command == std::end(kCommands)) throw UsageError(std::string("unknown command '") + argv[1] + "'");
    const Args a = Parse(argc, argv);
    if (a.help) {  // (after a command: `dronegame run --help`)
      std::fputs(kUsage, stdout);
      return 0;
    }
    return command->second(a);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "dronegame: error: %s\n%s", e.what(), kUsage);
    return 2;
  } catch (const InputError& e) {
    std::fprintf(stderr, "dronegame: error: %s\n", e.what());
    return 2;
  } catch (const OutputError& e) {
    std::fprintf(stderr, "dronegame: error: %s; the run is incomplete (what was written before stays)\n", e.what());
    return 5;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dronegame: internal error: %s\n", e.what());
    return 3;
  }
}

}  // namespace
}  // namespace dronegame

int main(int argc, char** argv) {
  // A reader of the output that goes away (`| head`, a `| tee` whose session dropped) stops
  // nothing: the lines that cannot be written are lost and the command goes on to its files (and
  // an error message to such a reader is no reason to die of SIGPIPE either).
  std::signal(SIGPIPE, SIG_IGN);
  // Started with stdin, stdout or stderr closed (`>&-`, `<&-`), the next file opened would take
  // that descriptor: the domain's or the directory's lock, which the children inherit, would then
  // be replaced by their /dev/null or log when they are started (app/launcher.cc Spawn), and a
  // run's lock freed while its processes live. /dev/null holds each closed one instead.
  for (int fd = 0; fd <= 2; ++fd) {
    if (::fcntl(fd, F_GETFD) == -1 && errno == EBADF) {
      const int opened = ::open("/dev/null", fd == 0 ? O_RDONLY : O_WRONLY);
      if (opened != fd && opened >= 0) ::close(opened);  // (lowest free descriptor: it is fd)
    }
  }
  return dronegame::Main(argc, argv);
}
