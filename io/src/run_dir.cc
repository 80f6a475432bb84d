#include "dronegame/io/run_dir.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "dronegame/core/error.h"
#include "dronegame/io/run_output.h"

namespace dronegame {

namespace fs = std::filesystem;

namespace {
/// What a finished (or partial) run or sweep leaves: any of these makes a run directory.
bool HoldsARun(const std::string& dir) {
  for (const char* f : {"manifest.json", "summary.json", "table.csv", "config.yaml"}) {
    if (fs::exists(fs::path(dir) / f)) return true;
  }
  return false;
}
}  // namespace

RunDirectory::RunDirectory(const std::string& dir, bool replace) : dir_(dir) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) {
    throw InputError(dir + ": --out exists and is not a directory");
  }
  MakeDirectories(dir);
  const std::string lock = (fs::path(dir) / kLockName).string();
  // Not close-on-exec: a distributed run's processes inherit it and hold the directory too.
  fd_ = ::open(lock.c_str(), O_RDWR | O_CREAT, 0644);
  if (fd_ < 0) throw InputError(lock + ": cannot create the directory's lock (" + std::strerror(errno) + ")");
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    std::string holder;
    std::ifstream(lock) >> holder;
    ::close(fd_);
    fd_ = -1;
    throw InputError(dir + ": another run is writing into this directory (pid " +
                     (holder.empty() ? std::string("?") : holder) + "); choose another --out");
  }
  // Anything but our lock in it?
  bool empty = true;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.path().filename() != kLockName) empty = false;
  }
  if (!empty) {
    if (!HoldsARun(dir)) {
      throw InputError(dir + ": not empty and holds no dronegame run; choose another --out");
    }
    if (!replace) {
      throw InputError(dir + ": holds an earlier run; --replace empties it first, or choose another --out");
    }
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      if (e.path().filename() == kLockName) continue;
      fs::remove_all(e.path(), ec);
      if (ec) throw InputError(e.path().string() + ": cannot remove (" + ec.message() + ")");
    }
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd_, 0) != 0 || ::write(fd_, pid.data(), pid.size()) < 0) {
    // the pid is for messages only
  }
}

RunDirectory::~RunDirectory() {
  if (fd_ >= 0) ::close(fd_);
}

}  // namespace dronegame
