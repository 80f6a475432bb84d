#pragma once
// Claiming an output directory (--out) for one run or sweep: a directory another run is writing
// into (its lock is held) is refused; one that holds a finished run or sweep (its lock, or a
// dronegame manifest.json) is refused unless the user asks to replace it (--replace), which
// empties it first; a directory that is not empty and holds no run is never touched, not even by
// the lock. The lock is DIR/.dronegame.lock (flock), held while the claim lives and, inherited, by
// every process the run starts. Claim after every input is checked: a refused input must not cost
// the earlier run.

#include <string>

namespace dronegame {

class RunDirectory {
 public:
  /// Creates `dir` if needed and claims it; InputError (exit 2) when it cannot be claimed.
  /// `keep`: claims a directory that holds an earlier run as it is, emptying nothing (sweep
  /// --resume); one that holds none is refused.
  RunDirectory(const std::string& dir, bool replace, bool keep = false);
  ~RunDirectory();
  RunDirectory(const RunDirectory&) = delete;
  RunDirectory& operator=(const RunDirectory&) = delete;
  const std::string& path() const { return dir_; }
  /// Whether `dir` could be claimed now, creating and changing nothing: InputError as the
  /// constructor's when not, else what it is ("new", "empty", "holds an earlier run, which
  /// --replace empties"). (A run may claim it between this check and the claim.)
  static std::string Check(const std::string& dir, bool replace);
  /// The locked descriptor (children inherit it, so the claim outlives a killed launcher).
  int fd() const { return fd_; }

  /// The name of the lock file in a run directory.
  static constexpr const char* kLockName = ".dronegame.lock";

 private:
  std::string dir_;
  int fd_ = -1;
};

/// Whether `path` is `dir` or lies inside it, both made absolute and resolved as far as they
/// exist (links followed): an input the run reads after its --out is claimed must not be in it
/// (--replace empties it first).
bool PathWithin(const std::string& path, const std::string& dir);

}  // namespace dronegame
