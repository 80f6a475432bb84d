#pragma once
// A fixed pool of worker threads running one index range at a time. Each index is processed by
// exactly one thread and the caller combines per-index results in index order, so results do not
// depend on the thread count (determinism, ../shared/STYLE.md 11).

#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace dronegame {

class ParallelFor {
 public:
  /// threads <= 1 runs everything on the caller's thread.
  explicit ParallelFor(int threads);
  ~ParallelFor();
  ParallelFor(const ParallelFor&) = delete;
  ParallelFor& operator=(const ParallelFor&) = delete;

  /// Calls fn(i) for i in [0, n), spread over the pool; returns when all are done.
  void Run(int n, const std::function<void(int)>& fn);
  int threads() const { return static_cast<int>(workers_.size()) + 1; }

 private:
  void Work(int worker);

  std::vector<std::thread> workers_;
  std::mutex mu_;
  std::condition_variable start_, done_;
  const std::function<void(int)>* fn_ = nullptr;
  int n_ = 0;
  long generation_ = 0;
  int pending_ = 0;
  bool quit_ = false;
};

}  // namespace dronegame
