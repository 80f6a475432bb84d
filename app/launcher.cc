#include "launcher.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <sys/statvfs.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <climits>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <map>
#include <optional>
#include <random>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "dronegame/core/control_loop.h"
#include "dronegame/core/error.h"
#include "dronegame/core/paths.h"
#include "dronegame/core/scenario.h"
#include "dronegame/dds/members.h"
#include "dronegame/dds/ports.h"
#include "dronegame/dds/security.h"
#include "dronegame/dds/protocol.h"
#include "dronegame/io/manifest.h"
#include "dronegame/io/run_dir.h"
#include "dronegame/io/run_output.h"
#include "progress_line.h"

extern char** environ;

namespace dronegame {
namespace {
/// Whether summary.json's `lost_drones` (its text) holds a drone lost other than by the fault
/// model's crash (reason kCrashReason).
bool LostBeyondTheFaultModel(const std::string& summary) {
  const std::string head = "\"lost_drones\": [";
  const std::size_t from = summary.find(head);
  if (from == std::string::npos) return false;
  const std::size_t to = summary.find(']', from);
  const std::string list = summary.substr(from, to == std::string::npos ? std::string::npos : to - from);
  const std::string reason = "\"reason\": \"", crash = std::string(kCrashReason) + "\"";
  for (std::size_t at = list.find(reason); at != std::string::npos; at = list.find(reason, at + 1)) {
    if (list.compare(at + reason.size(), crash.size(), crash) != 0) return true;
  }
  return false;
}

using dds::Clock;
using dds::Seconds;

struct Child {
  std::string name;
  std::string log;
  std::string binary;  // the executable started
  pid_t pid = -1;
  bool running = false;
  int status = 0;  // waitpid status once ended
  bool planner = false;
  std::optional<std::chrono::steady_clock::time_point> frozen_since;  // when stopped (SIGSTOP, SIGTSTP) from outside
  double cpu_s = 0.0;   // user + system CPU once ended
  long max_rss_kb = 0;

  bool ExitedWith(int code) const { return !running && WIFEXITED(status) && WEXITSTATUS(status) == code; }
  bool KilledBy(int signal) const { return !running && WIFSIGNALED(status) && WTERMSIG(status) == signal; }
  bool Failed() const { return !running && !ExitedWith(0); }
  /// Failed, and not merely stopped by a signal we sent (exit 1 is a child's "interrupted").
  bool Crashed() const { return Failed() && !ExitedWith(1) && !ExitedWith(4); }
  std::string How() const {
    if (running) return "running";
    if (WIFSIGNALED(status)) return std::string("killed by signal ") + std::to_string(WTERMSIG(status));
    return "exit code " + std::to_string(WEXITSTATUS(status));
  }
};

/// Holds an advisory lock on one DDS domain id for as long as the run lasts, so that concurrent
/// runs on this host (parallel tests, sweeps) never share a domain, and takes the participant
/// ids of the run there: ids whose ports no process holds (a DDS tool on the domain may hold
/// any). `auto` skips domains locked by another run or without enough free ids.
class DomainLock {
 public:
  DomainLock(int requested, const dds::PortMapping& ports, int participants) {
    // Domains whose ports lie in the kernel's ephemeral range can lose a port to any socket
    // bound to port 0 (every DDS participant's sending socket is), after the ids were chosen.
    int ephemeral_lo = 32768, ephemeral_hi = 60999;
    std::ifstream("/proc/sys/net/ipv4/ip_local_port_range") >> ephemeral_lo >> ephemeral_hi;
    auto in_ephemeral = [&](int d) {
      const int first = ports.base + ports.domain_gain * d, last = first + ports.domain_gain - 1;
      return last >= ephemeral_lo && first <= ephemeral_hi;
    };
    if (requested >= 0 && in_ephemeral(requested)) {
      std::fprintf(stderr,
                   "dronegame: warning: DDS domain %d's ports lie in the kernel's ephemeral port range "
                   "(%d-%d): another socket may take one of them; lower domains do not\n",
                   requested, ephemeral_lo, ephemeral_hi);
    }
    const int lo = requested >= 0 ? requested : 1;
    int hi = requested >= 0 ? requested : 200;
    while (requested < 0 && hi > lo && in_ephemeral(hi)) --hi;
    // Ids whose two ports stay inside the domain's range.
    const int limit = ports.ids_per_domain();
    for (int d = lo; d <= hi; ++d) {
      const std::string path = "/tmp/dronegame-dds-domain-" + std::to_string(d) + ".lock";
      // The children inherit the locked descriptor (Spawn), so the domain stays taken until the
      // last process of the run is gone, whatever becomes of the launcher.
      const int fd = ::open(path.c_str(), O_RDWR | O_CREAT, 0666);
      if (fd < 0) continue;
      if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
        ::close(fd);
        continue;
      }
      try {
        ids_ = dds::FreeParticipantIds(ports, d, participants, limit);
      } catch (const dds::DdsError& e) {
        ::close(fd);
        if (requested >= 0) throw InputError(std::string("swarm.domain: ") + e.what());
        continue;
      }
      fd_ = fd;
      domain_ = d;
      return;
    }
    throw InputError(requested >= 0 ? "swarm.domain: DDS domain " + std::to_string(requested) +
                                          " is in use by another dronegame run on this host"
                                    : "no free DDS domain in 1.." + std::to_string(hi) + " on this host");
  }
  ~DomainLock() {
    if (fd_ >= 0) ::close(fd_);
  }
  int domain() const { return domain_; }
  int fd() const { return fd_; }
  /// The run's participant ids: the world, the monitor, the launcher, then planner process p
  /// at 3 + p.
  const std::vector<int>& ids() const { return ids_; }

 private:
  int fd_ = -1;
  int domain_ = -1;
  std::vector<int> ids_;
};

/// Starts `argv` (argv[0] a path, or a name looked up in PATH) in a process group of its own,
/// with its output in `log` (mode `log_mode`) and `env_extra` added to the environment. The
/// child inherits the descriptors `keep` (as 3, 4, ...: the domain's and the run directory's
/// locks) and no other of ours: none of the launcher's DDS sockets. Throws if it cannot start.
pid_t Spawn(const std::vector<std::string>& args, const std::string& log, const std::vector<int>& keep,
            const std::vector<std::string>& env_extra = {}, mode_t log_mode = 0644) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  // (not through a link someone planted in logs/; stdin /dev/null: in a process group of its
  // own, a child or tool that read the terminal, openssl asking for a pass phrase, would stop)
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_NOFOLLOW, log_mode);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  // Through high numbers first, so that no dup2 overwrites a descriptor still to be kept.
  const int high = 200;
  for (std::size_t i = 0; i < keep.size(); ++i) posix_spawn_file_actions_adddup2(&fa, keep[i], high + static_cast<int>(i));
  for (std::size_t i = 0; i < keep.size(); ++i) posix_spawn_file_actions_adddup2(&fa, high + static_cast<int>(i), 3 + static_cast<int>(i));
  posix_spawn_file_actions_addclosefrom_np(&fa, 3 + static_cast<int>(keep.size()));
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  // A process group of its own: a terminal's Ctrl-C reaches only the launcher, which then stops
  // the children in order (world and planners first, the monitor last, so it records all).
  posix_spawnattr_setpgroup(&attr, 0);
  sigset_t def;
  sigemptyset(&def);
  sigaddset(&def, SIGINT);
  sigaddset(&def, SIGTERM);  // (SIGHUP as the launcher has it: ignored under nohup)
  sigaddset(&def, SIGPIPE);  // (the launcher ignores it: main.cc main)
  posix_spawnattr_setsigdefault(&attr, &def);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGDEF);
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  // env_extra's entries replace the environment's of the same names (appended both, bash took the
  // environment's: a DRONEGAME_KEYS_RUN_ID of the user's named the run's certificates, not the
  // launcher's run identity).
  std::vector<std::string> env_store(env_extra);
  const auto named = [](const std::string& entry) { return entry.substr(0, entry.find('=') + 1); };
  for (char** e = environ; *e; ++e) {
    const std::string entry = *e;
    const bool replaced = std::any_of(env_extra.begin(), env_extra.end(),
                                      [&](const std::string& x) { return named(x) == named(entry); });
    if (!replaced) env_store.push_back(entry);
  }
  std::vector<char*> envp;
  for (std::string& e : env_store) envp.push_back(e.data());
  envp.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawnp(&pid, args[0].c_str(), &fa, &attr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&fa);
  posix_spawnattr_destroy(&attr);
  if (rc != 0) throw std::runtime_error("cannot start " + args[0] + ": " + std::strerror(rc));
  return pid;
}

/// Runs a tool from PATH (openssl, bash) to its end, its output in `log` (private); its exit
/// code (-1 if it could not start or died by a signal).
int RunTool(const std::vector<std::string>& args, const std::string& log,
            const std::vector<std::string>& env_extra = {}) {
  pid_t pid = -1;
  try {
    pid = Spawn(args, log, {}, env_extra, 0600);
  } catch (const std::runtime_error&) {
    return -1;
  }
  int st = 0;
  while (::waitpid(pid, &st, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

/// The first line of a file ("" if none).
std::string FirstLine(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  return line;
}

/// The last line of a file that is not empty ("" if none).
std::string LastLine(const std::string& path) {
  std::ifstream in(path);
  std::string last;
  for (std::string line; std::getline(in, line);) {
    if (!line.empty()) last = line;
  }
  return last;
}

/// What a tool's log says went wrong: its first line that names an error (openssl verify prints
/// the certificate's subject first, "error 10 at 0 depth lookup: certificate has expired" after),
/// else its first line.
std::string ErrorLine(const std::string& path) {
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    if (line.find("error") != std::string::npos || line.find("Error") != std::string::npos) return line;
  }
  return FirstLine(path);
}

/// A file's text ("" if none).
std::string FileText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

/// The names of a run's participants, as the security material has them.
std::vector<std::string> ParticipantNames(int planner_processes) {
  std::vector<std::string> names = {dds::kWorldName, dds::kMonitorName, dds::kLauncherName};
  for (int p = 0; p < planner_processes; ++p) names.push_back(dds::PlannerName(p));
  return names;
}

/// A temporary file of our own (mkstemp), removed with the object.
class TempFile {
 public:
  TempFile() {
    std::string t = (std::filesystem::temp_directory_path() / "dronegame-XXXXXX").string();
    const int fd = ::mkstemp(t.data());
    if (fd < 0) throw std::runtime_error("cannot make a temporary file: " + std::string(std::strerror(errno)));
    ::close(fd);
    path_ = t;
  }
  ~TempFile() { std::filesystem::remove(path_); }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

/// Checks security material made beforehand (swarm.security_dir) the way Fast DDS will, which
/// itself says only "Cannot create participant": every file there and private, every
/// certificate issued by the material's CA and valid now (openssl verify), governance and
/// permissions signed by it (openssl smime -verify), the signed governance for this domain.
void CheckSecurityMaterial(const std::string& dir, int domain, int planner_processes) {
  const std::string key = "swarm.security_dir: ";
  if (const std::string why = NotADirectory(dir); !why.empty()) throw InputError(key + dir + why);
  const TempFile log, signed_text;
  // openssl on `file`, its output into `to`; its text when it succeeds.
  auto openssl = [&](const std::vector<std::string>& args, const std::string& to, const std::string& file,
                     const std::string& what) {
    const int rc = RunTool(args, to);
    if (rc == -1) throw InputError(key + "cannot run openssl to check " + file);
    if (rc != 0) throw InputError(key + file + ": " + what + " (openssl: " + ErrorLine(to) + ")");
    return FileText(to);
  };
  auto run = [&](const std::vector<std::string>& args, const std::string& file, const std::string& what) {
    openssl(args, log.path(), file, what);
  };
  const TempFile out_a, out_b;  // tools' outputs, for the comparisons below
  auto verify = [&](const std::string& ca, const std::string& file, const std::string& out) {
    run({"openssl", "smime", "-verify", "-text", "-CAfile", ca, "-in", file, "-out", out}, file,
        "its signature does not check against " + ca);
  };
  // Fast DDS 2.9 takes only certificates signed ecdsa-with-SHA256, sha256WithRSAEncryption or
  // sha1WithRSAEncryption, the CA's too (get_signature_algorithm, in load_ca and in the
  // identity's validation); another (ecdsa-with-SHA384) fails the participant's creation.
  // `text`: openssl x509 -text's lines about the file, its signature algorithm among them.
  const auto check_signature = [&](const std::string& file, const std::string& text) {
    std::smatch sig;
    const std::string algorithm =
        std::regex_search(text, sig, std::regex("Signature Algorithm: *([^\\s]+)")) ? std::string(sig[1]) : std::string();
    if (algorithm != "ecdsa-with-SHA256" && algorithm != "sha256WithRSAEncryption" &&
        algorithm != "sha1WithRSAEncryption") {
      throw InputError(key + file + ": signed " + (algorithm.empty() ? std::string("how, openssl does not say") : algorithm) +
                       ", which Fast DDS 2.9 does not accept (ecdsa-with-SHA256, sha256WithRSAEncryption or "
                       "sha1WithRSAEncryption; openssl's -sha256)");
    }
  };
  // (-text without all it would print but the signature algorithm)
  const std::string only_signature =
      "no_header,no_version,no_serial,no_validity,no_subject,no_issuer,no_pubkey,no_extensions,no_aux,no_sigdump";
  const std::vector<std::string> names = ParticipantNames(planner_processes);
  // The CA and the governance are the run's, the same files for every participant.
  const dds::SecurityFiles run_files = dds::SecurityFilesOf(dir, names.front());
  for (const std::string& file : {run_files.ca, run_files.governance}) {
    if (const std::string why = NotAFile(file); !why.empty()) throw InputError(key + file + why);
  }
  check_signature(run_files.ca, openssl({"openssl", "x509", "-noout", "-text", "-certopt", only_signature, "-in", run_files.ca},
                                        out_a.path(), run_files.ca, "not a certificate"));
  verify(run_files.ca, run_files.governance, signed_text.path());
  // The domain from the signed text, not from the unsigned copy next to it.
  const std::string granted = dds::GovernanceDomainOf(signed_text.path());
  const bool join_controlled = dds::GovernanceControlsJoin(signed_text.path());
  if (domain < 0 || granted != std::to_string(domain)) {
    throw InputError(key + run_files.governance + " grants DDS domain '" + granted + "': set swarm.domain to it" +
                     (domain < 0 ? "" : " (it is " + std::to_string(domain) + ")"));
  }
  for (const std::string& name : names) {
    const dds::SecurityFiles f = dds::SecurityFilesOf(dir, name);
    for (const std::string& file : {f.certificate, f.private_key, f.permissions}) {
      if (const std::string why = NotAFile(file); !why.empty()) throw InputError(key + file + why);
    }
    const auto perms = std::filesystem::status(f.private_key).permissions();
    using P = std::filesystem::perms;
    if ((perms & (P::group_all | P::others_all)) != P::none) {
      throw InputError(key + f.private_key + ": a private key others may read (chmod 600 it)");
    }
    run({"openssl", "verify", "-CAfile", f.ca, f.certificate}, f.certificate,
        "not a valid certificate of " + f.ca + " now");
    // The key is the certificate's, the certificate the participant's (CN = its name), and
    // the grant names that certificate and holds now: Fast DDS would refuse each of these with
    // "Cannot create participant" or a participant that never matches.
    // One call for the certificate's subject (its first line), public key (the PEM block) and
    // signature algorithm (the -text line after it, nothing else of the text).
    const std::string cert = openssl({"openssl", "x509", "-noout", "-subject", "-nameopt", "RFC2253", "-pubkey", "-text",
                                      "-certopt", only_signature, "-in", f.certificate},
                                     out_a.path(), f.certificate, "not a certificate");
    const std::size_t eol = cert.find('\n');
    std::string subject = cert.substr(0, eol);
    const std::string end_key = "-----END PUBLIC KEY-----\n";
    const std::size_t key_end = cert.find(end_key);
    const std::string cert_key =
        eol == std::string::npos || key_end == std::string::npos ? std::string()
                                                                 : cert.substr(eol + 1, key_end + end_key.size() - eol - 1);
    check_signature(f.certificate, key_end == std::string::npos ? std::string() : cert.substr(key_end));
    // (-passin: an encrypted key fails here instead of asking for its pass phrase; Fast DDS
    // could not read it either)
    const std::string key_key = openssl({"openssl", "pkey", "-pubout", "-passin", "pass:", "-in", f.private_key},
                                        out_b.path(), f.private_key, "not a private key without a pass phrase");
    if (cert_key != key_key) throw InputError(key + f.private_key + ": not the key of " + f.certificate);
    if (!subject.empty() && subject.back() == '\r') subject.pop_back();
    if (subject.rfind("subject=", 0) == 0) subject = subject.substr(8);
    if (subject != "CN=" + name && subject.rfind("CN=" + name + ",", 0) != 0) {
      throw InputError(key + f.certificate + ": the certificate of '" + subject + "', not of " + name +
                       " (CN=" + name + ")");
    }
    verify(f.ca, f.permissions, signed_text.path());
    // The grant Fast DDS takes: the one naming the certificate's subject.
    const std::vector<dds::PermissionsGrant> grants = dds::GrantsOf(signed_text.path());
    const auto g_it = std::find_if(grants.begin(), grants.end(),
                                   [&](const dds::PermissionsGrant& g) { return g.subject == subject; });
    if (g_it == grants.end()) {
      throw InputError(key + f.permissions + ": grants " +
                       (grants.empty() ? std::string("nothing") : "'" + grants.front().subject + "'" +
                                                                    (grants.size() > 1 ? " and others" : "")) +
                       ", not the certificate's subject '" + subject + "' (" + f.certificate + ")");
    }
    const dds::PermissionsGrant& g = *g_it;
    const long long from = dds::GrantTime(g.not_before), to = dds::GrantTime(g.not_after);
    const long long now = static_cast<long long>(std::time(nullptr));
    if (from < 0 || to < 0 || now < from || now > to) {
      throw InputError(key + f.permissions + ": its grant holds from " + g.not_before + " to " + g.not_after +
                       " (local time, as Fast DDS reads it), not now");
    }
    if (join_controlled && !g.Allows(domain)) {
      throw InputError(key + f.permissions + ": its grant's allow rules name no DDS domain " + std::to_string(domain) +
                       " (swarm.domain): the other participants would refuse " + name +
                       " (Fast DDS: \"Not found a rule allowing to use the domain_id\")");
    }
  }
}

/// Removes the private keys of the material the launcher made, when the run is over (unless
/// swarm.keep_keys): the certificates and signed documents stay for the record.
class KeyRemover {
 public:
  KeyRemover() = default;
  KeyRemover(const KeyRemover&) = delete;
  KeyRemover& operator=(const KeyRemover&) = delete;
  void Arm(std::string dir) { dir_ = std::move(dir); }
  /// Where the removal is recorded (the run's logs/security.log): a run whose launcher was
  /// killed has no such line, and its keys are still there.
  void RecordIn(std::string log) { log_ = std::move(log); }
  ~KeyRemover() {
    if (dir_.empty()) return;
    std::error_code ec;
    int removed = 0;
    for (std::filesystem::directory_iterator it(dir_, ec), end; !ec && it != end; it.increment(ec)) {
      std::error_code e;
      removed += std::filesystem::remove(it->path() / "key.pem", e) ? 1 : 0;
    }
    removed += std::filesystem::remove(std::filesystem::path(dir_) / "ca.key", ec) ? 1 : 0;
    if (!log_.empty()) {
      if (std::FILE* f = std::fopen(log_.c_str(), "a")) {
        std::fprintf(f, "dronegame: the run is over: %d private keys removed from %s (the certificates and signed "
                        "documents kept)\n", removed, dir_.c_str());
        std::fclose(f);
      }
    }
  }

 private:
  std::string dir_, log_;
};

/// Whether a log line is a child's last words that say nothing of why it ended (protocol.cc
/// EndWithoutTeardown's "NAME: ended without DDS teardown").
bool ClosingLine(const std::string& line) {
  return line.find(": ended without DDS teardown") != std::string::npos;
}

std::string Tail(const std::string& path, int lines) {
  std::ifstream in(path);
  std::vector<std::string> all;
  for (std::string l; std::getline(in, l);) {
    if (!ClosingLine(l)) all.push_back(l);
  }
  std::string out;
  for (std::size_t i = all.size() > static_cast<std::size_t>(lines) ? all.size() - lines : 0;
       i < all.size(); ++i) {
    out += "    " + all[i] + "\n";
  }
  return out;
}

class Launcher {
 public:
  Launcher(const Config& config, const LaunchOptions& options)
      : config_(config), options_(options) {}
  ~Launcher() {
    // Whatever happened, nothing we started outlives us.
    for (Child& c : children_) {
      if (!c.running) continue;
      ::kill(c.pid, SIGKILL);
      int st = 0;
      ::waitpid(c.pid, &st, 0);
    }
  }
  Launcher(const Launcher&) = delete;
  Launcher& operator=(const Launcher&) = delete;

  int Run() {
    const Scenario scenario = MakeScenarioOf(config_);  // bad input: exit 2
    const dds::Layout layout{static_cast<int>(scenario.drones.size()),
                             config_.swarm.drones_per_process};
    const int participants = layout.processes() + 3;
    std::string profile = config_.swarm.dds_profile.empty() ? dds::DefaultProfileFile()
                                                            : config_.swarm.dds_profile;
    profile = std::filesystem::absolute(profile).string();
    if (const std::string why = NotAFile(profile); !why.empty()) {
      throw InputError("swarm.dds_profile: " + profile + why + " (expected a Fast DDS XML profile)");
    }
    const std::string out = std::filesystem::absolute(options_.out).string();
    dds::PortMapping ports;
    try {
      ports = dds::ProfilePorts(profile);
      // (before --out is claimed and any material made: a refusal changes nothing)
      dds::CheckProfileInterfaces(profile);
    } catch (const dds::DdsError& e) {
      if (config_.swarm.dds_profile.empty()) throw;
      throw InputError(std::string("swarm.dds_profile: ") + e.what());
    }
    // The profile's port mapping leaves room for so many participants per domain on one host.
    if (const int room = ports.ids_per_domain(); room < 4) {
      throw InputError("swarm.dds_profile: its port mapping leaves room for " + std::to_string(room) +
                       " participants per domain; a run needs at least 4 (world, monitor, launcher, a planner)");
    } else if (participants > room) {
      const int per = (layout.drones + room - 4) / (room - 3);
      throw InputError("swarm.drones_per_process: " + std::to_string(layout.processes()) +
                       " planner processes are more DDS participants than one domain holds on one "
                       "host (" + std::to_string(room) + " with the profile's port mapping, 3 of them the world, "
                       "the monitor and the launcher); set swarm.drones_per_process to " + std::to_string(per) +
                       " or more");
    }
    const SwarmOptions& swarm = config_.swarm;
    // What the children read once --out is claimed must not lie in it: --replace empties it first
    // (material given in an earlier run's RUN/security was deleted, and the launcher's
    // participant then failed on a missing ca.pem).
    const auto outside_out = [&](const char* key, const std::string& path) {
      if (PathWithin(path, out)) {
        throw InputError(std::string(key) + ": " + path + " lies inside --out " + out +
                         ", which the run claims (--replace empties it first): keep it outside the run directory");
      }
    };
    if (!swarm.dds_profile.empty()) outside_out("swarm.dds_profile", profile);
    if (!swarm.security_dir.empty()) outside_out("swarm.security_dir", swarm.security_dir);  // (absolute: config.cc)
    if (swarm.security && !swarm.security_dir.empty()) {
      CheckSecurityMaterial(std::filesystem::absolute(swarm.security_dir).string(), swarm.domain,
                            layout.processes());
    }
    if (swarm.security && swarm.security_dir.empty()) {
      // The script's settings (DRONEGAME_* in the environment) and openssl, before anything is
      // claimed: a refusal there is bad input, and leaves no half-made run directory.
      const TempFile log;
      const int rc = RunTool({"bash", dds::SecurityScript(), "--check"}, log.path());
      if (rc == 2) throw InputError("swarm.security: " + LastLine(log.path()));
      if (rc != 0) {
        throw std::runtime_error("cannot check the DDS Security script " + dds::SecurityScript() + ": " +
                                 (rc == -1 ? std::string("bash did not run it") : LastLine(log.path())));
      }
    }
    DomainLock domain(config_.swarm.domain, ports, participants);
    // A Ctrl-C during the checks (openssl runs in a process group of its own): nothing claimed.
    if (options_.stop && options_.stop->load()) {
      std::fprintf(stderr, "dronegame: interrupted before the run started\n");
      return 1;
    }
    // Everything checked: only now --out is claimed (and, with --replace, emptied).
    const RunDirectory claim(out, options_.replace);
    inherited_ = {domain.fd(), claim.fd()};
    // A secured run's directory holds its material: no one else may write to it or to its logs,
    // whatever the umask (another user could rename RUN/security away and put material of their
    // own in its place, or plant a link among the logs). Before anything is made in it.
    const auto no_others_write = [&](const std::string& dir) {
      std::error_code ec;
      std::filesystem::permissions(dir, std::filesystem::perms::group_write | std::filesystem::perms::others_write,
                                   std::filesystem::perm_options::remove, ec);
      if (ec) throw OutputError(dir + ": cannot make it private to this user for DDS Security: " + ec.message());
    };
    if (swarm.security) no_others_write(out);
    MakeOutputSubdirectory(out + "/logs");
    if (swarm.security) no_others_write(out + "/logs");
    WriteFile(out + "/config.yaml", DumpConfig(config_));
    WriteManifest(out, config_, {"distributed", options_.command});
    // Never an earlier run's summary, nor none: one that says the run has not begun, until the
    // monitor writes its own (a run stopped while its security material was made had none).
    WriteStartSummary(out, "distributed", config_, scenario);

    // The run's identity and the launcher's pid, for every child (dds/protocol.h).
    std::random_device rd;
    char id[40];
    std::snprintf(id, sizeof id, "%d-%08x%08x", static_cast<int>(::getpid()), rd(), rd());
    run_id_ = id;
    ::setenv(dds::kRunIdEnv, run_id_.c_str(), 1);
    ::setenv(dds::kLauncherPidEnv, std::to_string(::getpid()).c_str(), 1);

    // DDS Security: the run's own material under OUT/security, or the one given.
    std::string security;
    if (swarm.security) {
      security = swarm.security_dir.empty() ? out + "/security" : std::filesystem::absolute(swarm.security_dir).string();
    }
    if (swarm.security && swarm.security_dir.empty()) {
      const auto k0 = Clock::now();
      if (!swarm.keep_keys) keys_.Arm(security);
      const std::string log = out + "/logs/security.log";
      keys_.RecordIn(log);
      const int rc = RunTool({"bash", dds::SecurityScript(), security, std::to_string(layout.processes()),
                              std::to_string(domain.domain())},
                             log, {"DRONEGAME_KEYS_RUN_ID=" + run_id_});
      if (rc != 0) {
        throw std::runtime_error("cannot make the run's DDS Security material: " + LastLine(log) + " (" + log + ")");
      }
      // (the script's line names the directory, the identities and the protection levels)
      std::fprintf(stderr, "dronegame: DDS Security, made in %.2f s: %s; %s\n", Seconds(Clock::now() - k0).count(),
                   FirstLine(log).c_str(),
                   swarm.keep_keys ? "the private keys are kept after the run (swarm.keep_keys)"
                                   : "the private keys are removed when the run ends (logs/security.log says so)");
      // A Ctrl-C while the material was made (the script runs in a process group of its own):
      // no child is started for it (its keys go with keys_).
      if (options_.stop && options_.stop->load()) {
        std::fprintf(stderr, "dronegame: interrupted before the run started\n");
        return 1;
      }
    }
    if (swarm.security && !swarm.security_dir.empty()) {
      // (checked above: CheckSecurityMaterial)
      std::fprintf(stderr, "dronegame: DDS Security: the material given in %s (its CA, governance for DDS domain %d, "
                           "%d identities and permissions; kept)\n",
                   security.c_str(), domain.domain(), layout.processes() + 3);
    }

    const std::string bin = dds::ExecutableDir();
    const std::vector<int>& ids = domain.ids();
    const std::vector<int> hubs(ids.begin(), ids.begin() + 3);
    const std::string hub_list =
        std::to_string(hubs[0]) + "," + std::to_string(hubs[1]) + "," + std::to_string(hubs[2]);
    std::vector<std::string> common = {"--config", out + "/config.yaml", "--domain",
                                             std::to_string(domain.domain()), "--profile", profile,
                                             "--hubs", hub_list};
    if (!security.empty()) {
      common.push_back("--security");
      common.push_back(security);
    }
    auto with_id = [&](std::vector<std::string> args, int participant_id) {
      args.push_back("--participant-id");
      args.push_back(std::to_string(participant_id));
      return args;
    };
    std::fprintf(stderr,
                 "dronegame: distributed %s, %d drones in %d planner processes, DDS domain %d -> %s\n",
                 ToString(config_.scenario.kind), layout.drones, layout.processes(),
                 domain.domain(), out.c_str());
    const auto t0 = Clock::now();
    // The launcher's own participant shows progress; it is made before the children so the
    // world's first progress samples find it.
    // It also proves the profile loads before any child depends on it.
    std::unique_ptr<dds::Node> node_ptr;
    try {
      node_ptr = std::make_unique<dds::Node>(dds::NodeOptions{
          domain.domain(), profile, dds::kLauncherName, hubs[2], hubs, security});
    } catch (const dds::DdsError& e) {
      // A failure with security material names its files itself (node.cc).
      if (config_.swarm.dds_profile.empty() || !security.empty()) throw;
      throw InputError(std::string("swarm.dds_profile: ") + e.what());
    }
    dds::Node& node = *node_ptr;
    dds::ProgressReader progress(node, dds::kProgressTopic, dds::kProgressReader);
    dds::StatusReader status(node, dds::kStatusTopic, dds::kStatusReader);

    std::vector<std::string> monitor_args = with_id(common, hubs[1]);
    monitor_args.push_back("--out");
    monitor_args.push_back(out);
    Start(bin + "/dronegame-monitor", dds::kMonitorName, monitor_args, out, false);
    Start(bin + "/dronegame-world", dds::kWorldName, with_id(common, hubs[0]), out, false);
    // Secured, the planners start in waves (kSecuredWave): Fast DDS 2.9.1 keeps each
    // handshake in flight in a history of at most 100 changes per participant, and the world,
    // the monitor and the launcher each shake hands with every planner process. 100 started at
    // once overflowed it ("WriterHistory cannot add the CacheChange_t"): the overflowed
    // handshakes waited for the next announcement, the start took a minute or more or timed
    // out, and once an assertion in its handshake code aborted the launcher
    // (docs/distributed.md, "How many processes"). Each wave starts once the launcher has
    // authenticated the one before, or after kSecuredWaveWait_s (dds/protocol.h).
    const int wave = security.empty() ? layout.processes() : dds::kSecuredWave;
    if (!security.empty() && layout.processes() > 60) {
      std::fprintf(stderr, "dronegame: warning: DDS Security with %d planner processes on one host: 100 started in "
                           "23-43 s on a quiet 2-core machine, but 2 of 3 attempts did not start on one loaded with "
                           "other work (docs/distributed.md, \"How many processes\"); swarm.drones_per_process "
                           "lowers the count\n",
                   layout.processes());
    }
    if (wave < layout.processes()) {
      std::fprintf(stderr, "dronegame: DDS Security: starting the %d planner processes %d at a time, each wave once the one "
                           "before is authenticated (Fast DDS 2.9's handshakes; docs/distributed.md, \"How many "
                           "processes\")\n",
                   layout.processes(), wave);
    }
    const auto stop = [&] { return options_.stop && options_.stop->load(); };
    // (a child that ended already is Supervise's to name, at once: no more waves or waits)
    const auto child_ended = [&] {
      Reap();
      for (const Child& c : children_) {
        if (!c.running) return true;
      }
      return false;
    };
    // (a child that ended is looked for at each planner started without reaping it, one
    // system call: a world or monitor that failed at once is not followed by every planner)
    const auto any_child_ended = [] {
      siginfo_t si{};
      return ::waitid(P_ALL, 0, &si, WEXITED | WNOHANG | WNOWAIT) == 0 && si.si_pid != 0;
    };
    std::vector<std::string> this_wave;
    bool ended = false;
    int started = 0;
    for (int p = 0; p < layout.processes() && !stop() && !ended; ++p) {
      if (any_child_ended() && child_ended()) {
        ended = true;
        break;
      }
      ++started;
      std::vector<std::string> args = with_id(common, ids[3 + p]);
      args.push_back("--process");
      args.push_back(std::to_string(p));
      Start(bin + "/dronegame-planner", dds::PlannerName(p), args, out, true);
      this_wave.push_back(dds::PlannerName(p));
      if (static_cast<int>(this_wave.size()) == wave && p + 1 < layout.processes()) {
        node.AwaitNames(this_wave, dds::After(dds::kSecuredWaveWait_s), [&] { return child_ended() || stop(); });
        this_wave.clear();
        ended = child_ended();
      }
    }

    if (started < layout.processes() && !stop()) {
      std::fprintf(stderr, "dronegame: a process ended while the planner processes were being started: %d of %d not "
                           "started\n",
                   layout.processes() - started, layout.processes());
    }
    dds::RunMembers members(layout, run_id_, ConfigHash(config_));
    const int code = Supervise(progress, status, participants - 1, &members);
    EndLine();
    const double wall = Seconds(Clock::now() - t0).count();
    Report(code, out, wall);
    return code;
  }

 private:
  void Start(const std::string& exe, const std::string& name, const std::vector<std::string>& args,
             const std::string& out, bool planner) {
    Child c;
    c.name = name;
    c.log = out + "/logs/" + name + ".log";
    c.binary = exe;
    c.planner = planner;
    std::vector<std::string> argv{exe};
    argv.insert(argv.end(), args.begin(), args.end());
    c.pid = Spawn(argv, c.log, inherited_);
    c.running = true;
    children_.push_back(c);
  }

  Child& Get(const std::string& name) {
    for (Child& c : children_) {
      if (c.name == name) return c;
    }
    throw std::logic_error("no child " + name);
  }

  static void Ended(Child& c, int st, const rusage& ru) {
    c.running = false;
    c.status = st;
    c.cpu_s = static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
              1e-6 * static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
    c.max_rss_kb = ru.ru_maxrss;
  }

  void Reap() {
    for (Child& c : children_) {
      if (!c.running) continue;
      int st = 0;
      rusage ru{};
      // (WUNTRACED, WCONTINUED: a child stopped from outside is noted, not taken for ended)
      while (::wait4(c.pid, &st, WNOHANG | WUNTRACED | WCONTINUED, &ru) == c.pid) {
        if (WIFSTOPPED(st)) {
          if (!c.frozen_since) c.frozen_since = Clock::now();
        } else if (WIFCONTINUED(st)) {
          c.frozen_since.reset();
        } else {
          Ended(c, st, ru);
          break;
        }
      }
    }
  }

  /// Sends SIGTERM to the named children still running and waits up to `seconds` for them.
  /// `for_another`: they are stopped because another child failed (their exit 1 then is no
  /// failure of theirs), not because they did not end by themselves.
  void StopChildren(bool planners_and_world, double seconds, bool for_another) {
    auto selected = [&](const Child& c) { return (c.name != dds::kMonitorName) == planners_and_world; };
    for (Child& c : children_) {
      if (c.running && selected(c)) {
        // (a child stopped from outside is the likely cause of a failure named after another
        // process that waited for it: Report says so)
        if (c.frozen_since && !frozen_notes_.count(c.name)) {
          char note[160];
          std::snprintf(note, sizeof note, "%s (pid %d) had been stopped from outside (SIGSTOP) for %.0f s", c.name.c_str(),
                        static_cast<int>(c.pid), Seconds(Clock::now() - *c.frozen_since).count());
          frozen_notes_[c.name] = note;
        }
        ::kill(c.pid, SIGTERM);
        // (a child stopped from outside, SIGSTOP, acts on SIGTERM only once continued: its files
        // are then finished instead of it being killed after the wait)
        ::kill(c.pid, SIGCONT);
        if (for_another) stopped_.insert(c.name);
      }
    }
    const auto deadline = Clock::now() + std::chrono::milliseconds(static_cast<int>(seconds * 1000));
    for (;;) {
      Reap();
      bool any = false;
      for (const Child& c : children_) any = any || (c.running && selected(c));
      if (!any) return;
      if (Clock::now() > deadline) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    for (Child& c : children_) {
      if (c.running && selected(c)) {
        ::kill(c.pid, SIGKILL);
        int st = 0;
        rusage ru{};
        ::wait4(c.pid, &st, 0, &ru);
        Ended(c, st, ru);
        killed_.insert(c.name);
      }
    }
  }

  /// Stops everything: the world and the planners first, then the monitor, so it records all.
  void StopAll(double monitor_seconds, bool for_another) {
    // (the world, stopped, flushes its final frame and Status for up to 4.5 s: world_shell.cc)
    StopChildren(true, 8.0, for_another);
    StopChildren(false, monitor_seconds, for_another);
  }

  int Supervise(dds::ProgressReader& progress, dds::StatusReader& status, int expected_ready,
                dds::RunMembers* members) {
    std::set<std::string> ready;
    dds::ProgressData last;
    bool have_progress = false;
    for (;;) {
      Reap();
      // Only the run's own members count (dds/members.h); anything else is ignored.
      dds::Received<msg::Status> s;
      while (status.TryTake(&s)) {
        if (members->Learn(s, nullptr) && s.data.ready()) ready.insert(s.data.participant());
      }
      dds::Received<msg::Progress> p;
      dds::ProgressData checked;
      while (progress.TryTake(&p)) {
        if (!members->Is(p.sender, dds::kWorldName) || !dds::FromMsg(p.data, members->drones(), &checked, nullptr)) continue;
        last = checked;
        have_progress = true;
      }
      if (options_.stop && options_.stop->load()) {
        interrupted_ = true;
        StopAll(10.0, true);
        return InterruptedCode();
      }
      const Child& world = Get(dds::kWorldName);
      // (begun: the world said it is running, once its barrier passed, or its progress came)
      if (!world.running) return AfterWorld(have_progress || ready.count(dds::kWorldName) > 0);
      // A monitor stopped from outside while the world runs (a SIGTERM not from this launcher:
      // its exit 1) records nothing more: the run is interrupted, as when the world is stopped
      // so, and the world is not left computing periods nobody writes. The monitor also ends
      // with exit 1, by itself, when a world stopped from outside sent its last frame: that
      // world is then still ending (its flushes, up to 4.5 s), so the world is given 6 s to end
      // on its own first (then AfterWorld, as for any world that ended), unless its progress
      // shows it computing on: two more periods than at the first progress seen once the
      // monitor was seen ended (it writes one each period; a world that ends repeats its last
      // step's). Before, a run with less than those 6 s to go completed unrecorded and the
      // monitor was called failed.
      const Child& monitor = Get(dds::kMonitorName);
      if (!monitor.running && monitor.ExitedWith(1) && !monitor_ended_) monitor_ended_ = Clock::now();
      if (monitor_ended_ && have_progress && !monitor_ended_seq_) monitor_ended_seq_ = last.seq;
      const bool world_goes_on = monitor_ended_seq_ && last.seq >= *monitor_ended_seq_ + 2;
      if (monitor_ended_ && (world_goes_on || Clock::now() - *monitor_ended_ > std::chrono::seconds(6)) &&
          !(options_.stop && options_.stop->load())) {
        std::fprintf(stderr, "dronegame: the monitor (pid %d) stopped before the run ended (exit 1: a signal not from "
                     "this launcher); stopping the run\n", static_cast<int>(monitor.pid));
        interrupted_ = true;
        StopAll(10.0, true);
        return InterruptedCode();
      }
      // A planner that fails before the clock started (a bad profile, a crash at start) would
      // only be named after startup_timeout_s by the world: name it now.
      for (const Child& c : children_) {
        const bool fatal = (c.planner && !have_progress && c.Failed()) ||
                           (c.name == dds::kMonitorName && c.Crashed());
        if (fatal) {
          failed_ = c.name;
          WriteStopReason(c);
          StopAll(5.0, true);
          return FailureCode(c);
        }
      }
      // The world or the monitor stopped from outside (SIGSTOP) longer than the others wait for
      // it (the monitor's frame timeout, 10 s more): nobody else would end the run (with both
      // stopped the launcher waited for ever), so it is failed here, named.
      const double frozen_limit = dds::FrameTimeout(config_.swarm.planner_timeout_s) + 10.0;
      for (const Child* hub : {&world, &monitor}) {
        if (hub->running && hub->frozen_since && Seconds(Clock::now() - *hub->frozen_since).count() > frozen_limit) {
          failed_ = hub->name;
          const std::string line = "the " + hub->name + " process was stopped from outside (SIGSTOP) for more than " +
                                   FormatDouble(frozen_limit) + " s";
          std::fprintf(stderr, "dronegame: %s (pid %d); stopping the run\n", line.c_str(), static_cast<int>(hub->pid));
          WriteStopLine(line);
          StopAll(10.0, true);
          return FailureCode(*hub);
        }
      }
      ShowProgress(have_progress ? &last : nullptr, ready.size(), expected_ready);
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }

  /// Why the run is stopped, for the monitor's summary (distributed.stop_reason): the failed
  /// process, how it ended and its log's last line. Written before the others are stopped; a
  /// log that cannot be written costs only this line.
  void WriteStopReason(const Child& failed) const {
    std::ifstream in(failed.log);
    std::string last, l;
    while (std::getline(in, l)) {
      if (l.find_first_not_of(" \t\r") != std::string::npos && !ClosingLine(l)) last = l;
    }
    std::string line = "the " + failed.name + " process failed (" + failed.How() + ")";
    if (!last.empty()) line += "; its log ends: " + last;
    WriteStopLine(line);
  }
  /// logs/stop_reason.txt, the monitor's distributed.stop_reason (a log that cannot be written
  /// costs only this line).
  void WriteStopLine(const std::string& line) const {
    try {
      WriteFile(options_.out + "/logs/stop_reason.txt", line + "\n");
    } catch (const OutputError& e) {
      std::fprintf(stderr, "dronegame: %s\n", e.what());
    }
  }

  /// The run's summary.json as the monitor left it ("" if none).
  std::string SummaryText() const { return FileText((std::filesystem::path(options_.out) / "summary.json").string()); }
  /// Whether the monitor wrote the run's final summary.json, complete (not a checkpoint).
  bool SummaryComplete() const {
    const std::string t = SummaryText();
    return t.find("\"complete\": true") != std::string::npos && t.find("\"checkpoint\": false") != std::string::npos;
  }

  /// The code of a run whose world or monitor (or a planner before the clock) failed: 5 when it
  /// could not write its outputs, 4 when the failure came after the monitor wrote the complete
  /// summary (the run's results are whole, as summary.json says), else 3.
  int FailureCode(const Child& failed) const {
    if (failed.ExitedWith(5)) return 5;
    return SummaryComplete() ? 4 : 3;
  }

  /// A stop was requested and every child stopped: 1, unless the run had completed by then (the
  /// world ended the run and the monitor recorded the end: the summary says complete), when the
  /// code is the completed run's, so that the exit code and summary.json agree.
  int InterruptedCode() {
    if (!SummaryComplete()) return 1;
    // Complete: 4 when planners were lost (the world's own 4) or the monitor failed after the
    // summary, else 0. (A child this launcher had to kill in the teardown did not fail.)
    return Get(dds::kWorldName).ExitedWith(4) || Get(dds::kMonitorName).Crashed() ? 4 : 0;
  }

  /// The world has exited: wait for the others to finish on their own, then decide the code.
  /// `began`: the world said it is running (its barrier passed) or its progress was seen.
  int AfterWorld(bool began) {
    const Child& world = Get(dds::kWorldName);
    if (world.Crashed()) {
      failed_ = dds::kWorldName;
      WriteStopReason(world);
      StopAll(10.0, true);
      return FailureCode(world);
    }
    // Stopped from outside before its clock started, the world told nobody to end (it sends
    // `end` from its run's end): the planners would wait for it, the launcher 30 s for them,
    // and then call them failed. The run is interrupted: the others are stopped now.
    if (world.ExitedWith(1) && !began) {
      WriteStopLine("the world process was stopped from outside (exit code 1: a signal not from this launcher) "
                    "before the run began");
      StopAll(10.0, true);  // (the world is named in the report: not interrupted_)
      return InterruptedCode();
    }
    // The monitor writes the summary; the planners were told to exit.
    const auto deadline = Clock::now() + std::chrono::seconds(30);
    while (Clock::now() < deadline) {
      if (options_.stop && options_.stop->load()) {  // Ctrl-C while the others finish
        interrupted_ = true;
        StopAll(10.0, true);
        return InterruptedCode();
      }
      Reap();
      bool any = false;
      for (const Child& c : children_) any = any || c.running;
      if (!any) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    StopAll(5.0, false);  // (those that did not end by themselves: reported as failed)
    if (Get(dds::kMonitorName).Crashed()) {
      failed_ = dds::kMonitorName;
      return FailureCode(Get(dds::kMonitorName));
    }
    if (world.ExitedWith(1)) return 1;
    // The world completed, but the monitor stopped before it recorded the end: incomplete.
    if (Get(dds::kMonitorName).ExitedWith(1)) return 1;
    if (world.ExitedWith(4)) return 4;  // complete, but planners were lost (the world knows)
    for (const Child& c : children_) {
      if (c.planner && c.Failed()) return 4;
    }
    return 0;
  }

  /// The progress line (progress_line.h): the simulated time once the world reports it, the
  /// processes ready before.
  void ShowProgress(const dds::ProgressData* last, std::size_t ready, int expected_ready) {
    const double wall = line_.WallSeconds();
    char line[256];
    if (last) {
      std::snprintf(line, sizeof(line), "t %6.1f / %.1f s simulated | %ld/%ld drones passed | %ld lost | %.1f s wall",
                    last->t_s, last->duration_s, static_cast<long>(last->passed),
                    static_cast<long>(last->drones), static_cast<long>(last->lost), wall);
    } else if (ready < static_cast<std::size_t>(expected_ready)) {
      std::snprintf(line, sizeof(line), "starting: %zu of %d processes ready | %.1f s wall", ready, expected_ready,
                    wall);
    } else {
      // (a large run's first period may take many seconds: it had read as a startup that hung)
      std::snprintf(line, sizeof(line), "all %d processes ready; the first control period under way | %.1f s wall",
                    expected_ready, wall);
    }
    line_.Show(line, last ? last->t_s / last->duration_s : -0.5);
  }

  void EndLine() { line_.End(); }

  /// DIR/logs/processes.csv: what each process was and cost (the scaling benchmark reads it).
  void WriteProcessTable(const std::string& out) {
    std::string t = "name,pid,end,cpu_s,max_rss_kb,binary\n";
    rusage self{};
    ::getrusage(RUSAGE_SELF, &self);
    Child me;
    me.name = dds::kLauncherName;
    me.pid = ::getpid();
    me.binary = dds::ExecutableDir() + "/dronegame";
    Ended(me, 0, self);
    std::vector<Child> all = children_;
    all.push_back(me);
    for (const Child& c : all) {
      char line[256];
      std::snprintf(line, sizeof(line), "%s,%d,%s,%.3f,%ld,", c.name.c_str(), static_cast<int>(c.pid),
                    c.name == dds::kLauncherName ? "running" : c.How().c_str(), c.cpu_s, c.max_rss_kb);
      t += line + c.binary + "\n";
    }
    WriteFile(out + "/logs/processes.csv", t);
  }

  void Report(int code, const std::string& out, double wall) {
    // The table is a log of the launcher's: on a full disk it is skipped, said, not fatal.
    try {
      WriteProcessTable(out);
    } catch (const OutputError& e) {
      std::fprintf(stderr, "dronegame: %s\n", e.what());
    }
    for (const Child& c : children_) {
      // (a child this launcher stopped and that says so, exit 1, did not fail: another did)
      // (or one that this launcher's SIGTERM reached before its handlers were installed: a
      // planner just started when another process failed)
      const bool during_teardown =
          interrupted_ || killed_.count(c.name) ||
          (stopped_.count(c.name) && (c.ExitedWith(1) || c.KilledBy(SIGTERM)));
      // (the world's exit 4 is its documented "complete, planners lost", not a failure of its own)
      const bool world_lost_planners = c.name == dds::kWorldName && c.ExitedWith(4);
      // Exit 1 of the world or the monitor is its "stopped": by a signal not from this launcher,
      // or, the monitor's, by itself once a world stopped so sent its last frame (the world
      // is named then, the monitor not). A planner's exit 1 is reported as any failure.
      const bool world_stopped_first = c.name == dds::kMonitorName && Get(dds::kWorldName).ExitedWith(1);
      const bool stopped_from_outside = (c.name == dds::kWorldName || c.name == dds::kMonitorName) && c.ExitedWith(1);
      if (c.Failed() && !during_teardown && stopped_from_outside) {
        if (!world_stopped_first) {
          std::fprintf(stderr, "dronegame: %s (pid %d) was stopped from outside (exit code 1: a signal not from this launcher)\n",
                       c.name.c_str(), static_cast<int>(c.pid));
        }
      } else if (c.Failed() && !during_teardown && !world_lost_planners) {
        std::fprintf(stderr, "dronegame: %s (pid %d) failed: %s; its log %s ends:\n%s", c.name.c_str(),
                     static_cast<int>(c.pid), c.How().c_str(), c.log.c_str(), Tail(c.log, 5).c_str());
      } else if (killed_.count(c.name) && !interrupted_) {
        std::fprintf(stderr, "dronegame: %s (pid %d) did not stop and was killed\n", c.name.c_str(),
                     static_cast<int>(c.pid));
      }
    }
    // (exit 4's words from the summary: drones lost or not, whatever process failed; the fault
    // model's crashes, comm.crash, are the experiment's and do not count)
    const bool lost = LostBeyondTheFaultModel(SummaryText());
    const char* what = code == 0   ? "complete"
                       : code == 1 ? "INCOMPLETE (interrupted)"
                       : code == 4 && lost ? "complete, but drones were lost (summary.json's lost_drones)"
                       : code == 4 ? "complete, but a process failed (no drone was lost by it)"
                       : code == 5 ? "INCOMPLETE (an output could not be written)"
                                   : "FAILED";
    // (there is one from the claim on, the launcher's start summary until the monitor wrote its own)
    std::printf("%s: %s in %.2f s wall; summary %s/summary.json, logs %s/logs/\n", out.c_str(), what, wall, out.c_str(),
                out.c_str());
    if (code == 3) std::fprintf(stderr, "dronegame: the %s process failed\n", failed_.c_str());
    if (code != 0) {
      for (const auto& [name, note] : frozen_notes_) std::fprintf(stderr, "dronegame: note: %s\n", note.c_str());
    }
    if (code == 5) {
      // Its own log may be on the full disk too: say what is known here.
      struct statvfs fs {};
      const bool full = ::statvfs(out.c_str(), &fs) == 0 && fs.f_bavail == 0;
      std::fprintf(stderr, "dronegame: the monitor could not write the run directory %s%s (exit 5)\n",
                   out.c_str(), full ? ": no space left on device" : "");
    }
  }

  const Config& config_;
  LaunchOptions options_;
  std::string run_id_;  // this run's identity (members.h), in every child's environment
  std::vector<int> inherited_;  // the domain's and the run directory's locks, for every child
  KeyRemover keys_;   // the private keys of the run's own security material, at the end
  std::optional<Clock::time_point> monitor_ended_;  // when the monitor was seen ended with exit 1
  std::optional<std::uint64_t> monitor_ended_seq_;  // the world's progress first seen after that
  bool interrupted_ = false;
  std::string failed_;
  std::set<std::string> killed_;
  std::set<std::string> stopped_;  // stopped because another child failed (StopChildren)
  std::map<std::string, std::string> frozen_notes_;  // children found stopped from outside at the teardown
  std::vector<Child> children_;
  ProgressLine line_;
};

}  // namespace

int RunDistributed(const Config& config, const LaunchOptions& options) {
  Launcher launcher(config, options);
  return launcher.Run();
}

}  // namespace dronegame
