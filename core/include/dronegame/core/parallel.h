#pragma once
// A fixed pool of worker threads running one index range at a time. Each index is processed by
// exactly one thread (whichever is free takes the next) and the caller combines per-index
// results in index order, so results do not depend on the thread count (determinism,
// ../shared/STYLE.md 11). Between ranges the threads poll for a few tens of microseconds before
// they sleep: a negotiation runs dozens of short ranges per control period.

#include <atomic>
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
  void Work();

  std::vector<std::thread> workers_;
  std::mutex mu_;
  std::condition_variable start_, done_;
  const std::function<void(int)>* fn_ = nullptr;
  int n_ = 0;
  std::atomic<long> generation_{0};  // a new range (or quit): changed under mu_
  std::atomic<int> pending_{0};      // workers not done with the range
  std::atomic<int> next_{0};  // the next index to take
  bool quit_ = false;
};

/// fn(i) for i in [0, n): on the pool's threads if there is one, else on the caller's.
inline void ForEach(ParallelFor* parallel, int n, const std::function<void(int)>& fn) {
  if (parallel) {
    parallel->Run(n, fn);
  } else {
    for (int i = 0; i < n; ++i) fn(i);
  }
}

}  // namespace dronegame
