#include "dronegame/io/run_dir.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "dronegame/core/error.h"
#include "dronegame/io/run_output.h"

namespace dronegame {

namespace fs = std::filesystem;

namespace {
/// A dronegame run or sweep left this: its lock, or a manifest that says dronegame wrote it.
bool HoldsARun(const std::string& dir) {
  if (fs::is_regular_file(fs::symlink_status(fs::path(dir) / RunDirectory::kLockName))) return true;
  if (fs::is_regular_file(fs::symlink_status(fs::path(dir) / "shard.json"))) return true;  // a sweep's
  std::ifstream m(fs::path(dir) / "manifest.json");
  std::string head(512, '\0');
  m.read(head.data(), 512);
  return head.find("\"dronegame_version\"") != std::string::npos;
}

/// Opens (creating it) the lock file, never through a symlink, and only a regular file.
int OpenLock(const std::string& lock) {
  const int fd = ::open(lock.c_str(), O_RDWR | O_CREAT | O_NOFOLLOW, 0644);
  if (fd < 0) {
    const int err = errno;
    ThrowFileError(lock + ": cannot open the directory's lock (" + std::strerror(err) + ")", err, false);
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    throw InputError(lock + ": not a regular file");
  }
  return fd;
}

/// The checks of a claim, creating nothing: throws InputError when `dir` cannot be claimed.
/// Returns whether it holds an earlier run (to be emptied); *fd: the lock, when one existed and
/// was free (locked now), else -1.
bool Vet(const std::string& dir, bool replace, int* fd) {
  *fd = -1;
  std::error_code ec;
  // Not inside a sweep's directory: its runs/NNNN are the sweep's own (a run or a sweep written
  // into one with --replace emptied that run, and the sweep's table.csv named a run no longer
  // there; `merge` refused its shards' insides already, `run` and `sweep` did not).
  fs::path full = fs::absolute(dir, ec).lexically_normal();
  if (full.filename().empty()) full = full.parent_path();  // ("SWEEP/": the sweep itself, resumed)
  for (fs::path p = full.parent_path(); !p.empty() && p != p.root_path(); p = p.parent_path()) {
    if (fs::is_regular_file(fs::symlink_status(p / "shard.json", ec))) {
      throw InputError(dir + ": inside the sweep directory " + p.string() + " (its runs are the sweep's own); choose "
                       "another --out");
    }
  }
  if (fs::exists(fs::symlink_status(dir, ec)) && !fs::is_directory(dir, ec)) {
    throw InputError(dir + ": --out exists and is not a directory");
  }
  const std::string lock = (fs::path(dir) / RunDirectory::kLockName).string();
  if (!fs::is_directory(dir, ec)) return false;
  // The lock taken is given back when a check below refuses the directory.
  struct Release {
    int* fd;
    bool keep = false;
    ~Release() {
      if (!keep && *fd >= 0) ::close(*fd), *fd = -1;
    }
  } release{fd};
  // Held by a running run?
  if (fs::exists(fs::symlink_status(lock, ec))) {
    *fd = OpenLock(lock);
    if (::flock(*fd, LOCK_EX | LOCK_NB) != 0) {
      std::string holder;
      std::ifstream(lock) >> holder;
      ::close(*fd);
      *fd = -1;
      // The lock is inherited by the run's child processes: they may hold it after the pid
      // that claimed the directory has gone.
      throw InputError(dir + ": another run is writing into this directory (claimed by pid " +
                       (holder.empty() ? std::string("?") : holder) +
                       "; held by it or by the processes it started); choose another --out");
    }
  }
  bool empty = true;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.path().filename() != RunDirectory::kLockName) empty = false;
  }
  if (!empty) {
    // Nothing is created, let alone removed, in a directory that holds no run of ours.
    if (!HoldsARun(dir)) throw InputError(dir + ": not empty and holds no dronegame run; choose another --out");
    if (!replace) {
      // (an interrupted sweep is continued, not emptied: --replace would lose its runs)
      if (fs::is_regular_file(fs::symlink_status(fs::path(dir) / "shard.json", ec))) {
        throw InputError(dir + ": holds an earlier sweep; `dronegame sweep --resume` continues it (the same sweep file and "
                         "shard), --replace empties it first, or choose another --out");
      }
      throw InputError(dir + ": holds an earlier run; --replace empties it first, or choose another --out");
    }
  }
  release.keep = true;
  return !empty;
}
}  // namespace

RunDirectory::RunDirectory(const std::string& dir, bool replace, bool keep) : dir_(dir) {
  const bool earlier = Vet(dir, replace || keep, &fd_);
  if (keep && !earlier) {
    if (fd_ >= 0) ::close(fd_), fd_ = -1;
    throw InputError(dir + ": holds no earlier run of this sweep to resume (new or empty)");
  }
  const std::string lock = (fs::path(dir) / kLockName).string();
  std::error_code ec;
  MakeDirectories(dir);
  if (fd_ < 0) {
    fd_ = OpenLock(lock);
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd_);
      fd_ = -1;
      throw InputError(dir + ": another run is writing into this directory (it claimed it a moment ago); choose another --out");
    }
  }
  // Empty it (an earlier run, --replace): entries are removed as links, never followed.
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (keep) break;
    if (e.path().filename() == kLockName) continue;
    fs::remove_all(e.path(), ec);
    if (ec) ThrowFileError(e.path().string() + ": cannot remove (" + ec.message() + ")", ec.value(), false);
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd_, 0) != 0 || ::write(fd_, pid.data(), pid.size()) < 0) {
    // the pid is for messages only
  }
}

std::string RunDirectory::Check(const std::string& dir, bool replace) {
  int fd = -1;
  const bool earlier = Vet(dir, replace, &fd);
  if (fd >= 0) ::close(fd);
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(dir, ec))) return "new";
  return earlier ? "holds an earlier run, which --replace empties" : "empty";
}

RunDirectory::~RunDirectory() {
  if (fd_ >= 0) ::close(fd_);
}

bool PathWithin(const std::string& path, const std::string& dir) {
  const auto resolved = [](const std::string& s) {
    std::error_code ec;
    fs::path p = fs::weakly_canonical(fs::absolute(s), ec);
    if (ec) p = fs::absolute(s).lexically_normal();
    if (p.filename().empty()) p = p.parent_path();  // ("DIR/")
    return p;
  };
  const fs::path p = resolved(path), d = resolved(dir);
  return std::mismatch(d.begin(), d.end(), p.begin(), p.end()).first == d.end();
}

}  // namespace dronegame
