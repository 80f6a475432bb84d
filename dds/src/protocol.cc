#include "dronegame/dds/protocol.h"

#include <sys/prctl.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <cstdio>
#include <exception>
#include <set>
#include <string>

#include <fastdds/dds/log/Log.hpp>

#include "dronegame/core/error.h"
#include "dronegame/core/paths.h"
#include "dronegame/dds/node.h"
#include "dronegame/dds/ports.h"

namespace dronegame::dds {

namespace {
volatile std::sig_atomic_t g_stop = 0;
extern "C" void OnStopSignal(int) { g_stop = 1; }

std::string ChildUsage(ChildRole role) {
  return std::string("usage: --config FILE --domain D --profile XML") +
         (role == ChildRole::kMonitor ? " --out DIR" : "") + (role == ChildRole::kPlanner ? " --process P" : "") +
         " [--participant-id I] [--hubs W,M,L] [--security DIR]";
}

int ParseInt(const std::string& flag, const std::string& v) {
  std::size_t used = 0;
  int x = 0;
  try {
    x = std::stoi(v, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (v.empty() || used != v.size() || x < 0) throw InputError(flag + ": expected a whole number >= 0, got '" + v + "'");
  return x;
}
}  // namespace

ChildArgs ParseChildArgs(int argc, char** argv, ChildRole role) {
  const bool needs_process = role == ChildRole::kPlanner;
  const bool writes_out = role == ChildRole::kMonitor;
  ChildArgs a;
  const std::set<std::string> known = {"--config", "--domain", "--profile", "--out", "--participant-id",
                                       "--security", "--hubs"};
  std::set<std::string> given;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (!known.count(flag) && !(flag == "--process" && needs_process)) throw InputError("unknown option " + flag);
    // (the world and the planners write no files: an --out given them would be ignored)
    if (flag == "--out" && !writes_out) {
      throw InputError("--out: only the monitor writes a run's files; this process takes no --out");
    }
    if (!given.insert(flag).second) throw InputError(flag + " is given twice");
    if (i + 1 >= argc) throw InputError(flag + ": missing value");
    const std::string v = argv[++i];
    if (flag == "--config") a.config = v;
    else if (flag == "--domain") a.domain = ParseInt(flag, v);
    else if (flag == "--profile") a.profile = v;
    else if (flag == "--out") a.out = v;
    else if (flag == "--process" && needs_process) a.process = ParseInt(flag, v);
    else if (flag == "--participant-id") a.participant_id = ParseInt(flag, v);
    else if (flag == "--security") a.security = v;
    else if (flag == "--hubs") {
      a.hubs.clear();
      std::size_t from = 0;
      for (;;) {
        const std::size_t comma = v.find(',', from);
        a.hubs.push_back(ParseInt(flag, v.substr(from, comma - from)));
        if (comma == std::string::npos) break;
        from = comma + 1;
      }
      if (a.hubs.size() != 3) throw InputError("--hubs: expected three participant ids W,M,L, got '" + v + "'");
    }
    else throw InputError("unknown option " + flag);
  }
  if (const char* run = std::getenv(kRunIdEnv)) a.run = run;
  if (a.config.empty() || a.domain < 0 || a.profile.empty() || (writes_out && a.out.empty()) ||
      (needs_process && a.process < 0)) {
    throw InputError(ChildUsage(role));
  }
  // (what Fast DDS would refuse later, with another exit code than bad input's)
  if (const std::string why = NotAFile(a.profile); !why.empty()) throw InputError("--profile: " + a.profile + why);
  // A file Fast DDS cannot read as a profile (another XML, a YAML file) is bad input too, as the
  // launcher says of it (exit 2; it was exit 3 when the participant was made). The installed QoS
  // file, loaded first, is not the user's input: its failure stays the installation's (exit 3).
  try {
    ProfilePorts(a.profile);
  } catch (const DdsError& e) {
    if (std::string(e.what()).find(QosProfileFile()) != std::string::npos) throw;
    throw InputError(std::string("--profile: ") + e.what());
  }
  return a;
}

void CheckSecurityMatches(bool config_security, const ChildArgs& args, const std::string& name) {
  if (config_security && args.security.empty()) {
    throw InputError("the config (" + args.config + ") says swarm.security: on, but no --security DIR was given: "
                     "this process would run open (docs/distributed.md, DDS Security)");
  }
  if (!config_security && !args.security.empty()) {
    throw InputError("--security " + args.security + " was given, but the config (" + args.config +
                     ") says swarm.security: off: make it with --set swarm.security=on, so that the run's "
                     "config.yaml says what the run was");
  }
  if (config_security) {
    std::printf("%s: DDS Security on, material in %s\n", name.c_str(), args.security.c_str());
    std::fflush(stdout);
  }
}

void InstallStopHandlers() {
  struct sigaction sa {};
  sa.sa_handler = OnStopSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  // (started by hand over ssh: the session gone), unless ignored from the start (nohup)
  struct sigaction hup {};
  if (sigaction(SIGHUP, nullptr, &hup) == 0 && hup.sa_handler != SIG_IGN) sigaction(SIGHUP, &sa, nullptr);
}

bool StopRequested() { return g_stop != 0; }

void EndWithoutTeardown(Node& node, int code) {
  if (node.uses_shared_memory()) return;
  const bool deleted = node.DeleteReaders();
  eprosima::fastdds::dds::Log::Flush();  // Fast DDS's own log lines, queued on its thread
  std::printf("%s: ended without DDS teardown%s\n", node.name().c_str(),
              deleted ? "" : " (its readers could not be deleted: peers may wait out their flushes)");
  std::fflush(stdout);
  std::fflush(stderr);
  ::_exit(code);
}

int RunChild(const char* role, int (*body)(const ChildArgs&), int argc, char** argv, ChildRole kind) {
  InstallStopHandlers();
  // Started by a launcher: die with it (SIGTERM when it goes, whatever ends it), and do not
  // start at all if it is gone already (then this process was re-parented before prctl).
  if (const char* launcher = std::getenv(kLauncherPidEnv)) {
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (std::to_string(::getppid()) != launcher) {
      std::fprintf(stderr, "dronegame-%s: the launcher (pid %s) is gone; not starting\n", role, launcher);
      return 1;
    }
  }
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--help" || std::string(argv[i]) == "-h") {
      std::printf("dronegame-%s: one process of a distributed run (the launcher, `dronegame run`, starts it; "
                  "docs/distributed.md says how to start one by hand)\n%s\n",
                  role, ChildUsage(kind).c_str());
      return 0;
    }
  }
  try {
    return body(ParseChildArgs(argc, argv, kind));
  } catch (const InputError& e) {
    std::fprintf(stderr, "dronegame-%s: %s\n", role, e.what());
    return 2;
  } catch (const Stopped&) {
    return 1;
  } catch (const OutputError& e) {
    std::fprintf(stderr, "dronegame-%s: %s\n", role, e.what());
    return 5;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dronegame-%s: error: %s\n", role, e.what());
    return 3;
  }
}

}  // namespace dronegame::dds
