#include "dronegame/core/parallel.h"

#include <chrono>
#include <thread>

namespace dronegame {

namespace {
/// How long a thread polls for the next range (workers) or for the others to finish (caller)
/// before it sleeps: ranges follow each other within microseconds during a negotiation, and a
/// sleep and wake-up costs more than that.
constexpr std::chrono::microseconds kSpin{50};

/// Polls `done` for up to kSpin, yielding the core between polls: with more threads than cores
/// (a sweep's parallel jobs, a distributed run's processes) a poll must not take the core from
/// the thread it waits for.
template <class Done>
bool SpinUntil(const Done& done) {
  const auto until = std::chrono::steady_clock::now() + kSpin;
  for (int i = 0;; ++i) {
    if (done()) return true;
    std::this_thread::yield();
    if ((i & 7) == 7 && std::chrono::steady_clock::now() >= until) return false;
  }
}
}  // namespace

ParallelFor::ParallelFor(int threads) {
  for (int w = 1; w < threads; ++w) workers_.emplace_back([this] { Work(); });
}

ParallelFor::~ParallelFor() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    quit_ = true;
    generation_.fetch_add(1, std::memory_order_release);
  }
  start_.notify_all();
  for (std::thread& t : workers_) t.join();
}

void ParallelFor::Run(int n, const std::function<void(int)>& fn) {
  if (workers_.empty()) {
    for (int i = 0; i < n; ++i) fn(i);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mu_);
    fn_ = &fn;
    n_ = n;
    next_.store(0, std::memory_order_relaxed);
    pending_.store(static_cast<int>(workers_.size()), std::memory_order_relaxed);
    generation_.fetch_add(1, std::memory_order_release);
  }
  start_.notify_all();
  // Indexes are taken one at a time, by whichever thread is free (each is independent).
  for (int i; (i = next_.fetch_add(1, std::memory_order_relaxed)) < n;) fn(i);
  if (!SpinUntil([&] { return pending_.load(std::memory_order_acquire) == 0; })) {
    std::unique_lock<std::mutex> lock(mu_);
    done_.wait(lock, [&] { return pending_.load(std::memory_order_acquire) == 0; });
  }
  fn_ = nullptr;
}

void ParallelFor::Work() {
  long seen = 0;
  for (;;) {
    const std::function<void(int)>* fn;
    int n;
    {
      auto fresh = [&] { return generation_.load(std::memory_order_acquire) != seen; };
      SpinUntil(fresh);
      std::unique_lock<std::mutex> lock(mu_);
      start_.wait(lock, fresh);
      if (quit_) return;
      seen = generation_.load(std::memory_order_relaxed);
      fn = fn_;
      n = n_;
    }
    for (int i; (i = next_.fetch_add(1, std::memory_order_relaxed)) < n;) (*fn)(i);
    if (pending_.fetch_sub(1, std::memory_order_acq_rel) == 1) {
      std::lock_guard<std::mutex> lock(mu_);  // the caller may be about to sleep
      done_.notify_one();
    }
  }
}

}  // namespace dronegame
