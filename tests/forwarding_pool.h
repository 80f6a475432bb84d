#pragma once
// A pool of in-memory planners that tests wrap to inject what a pool of remote planners would
// show (a misreported gap, a planner lost mid-round, a forged commitment): ForwardingPool passes
// the calls of the planners (not parallel(): no threads of its own) to the InMemoryPool it owns,
// and a test's pool overrides only what it changes.
// Losses a test injects go through AddLoss and come out of TakeLosses with the inner pool's.

#include <span>
#include <string>
#include <utility>
#include <vector>

#include "dronegame/core/planner.h"

namespace dronegame {

class ForwardingPool : public PlannerPool {
 public:
  template <typename... Args>
  explicit ForwardingPool(Args&&... args) : inner_(std::forward<Args>(args)...) {}
  void Begin(int step, std::span<const DroneState> states, const std::vector<bool>& plays) override {
    inner_.Begin(step, states, plays);
  }
  void Play(std::span<const int> members, const std::vector<std::vector<OpponentView>>& neighbours,
            const RoundRequest& request) override {
    inner_.Play(members, neighbours, request);
  }
  void Restart() override { inner_.Restart(); }
  void Stop(const StopRequest& request) override { inner_.Stop(request); }
  const RoundReport& report(int i) const override { return inner_.report(i); }
  const Commitment& commitment(int i) const override { return inner_.commitment(i); }
  const std::vector<Vec3>& prediction(int i) const override { return inner_.prediction(i); }
  std::vector<PoolLoss> TakeLosses() override {
    std::vector<PoolLoss> out = inner_.TakeLosses();
    out.insert(out.end(), losses_.begin(), losses_.end());
    losses_.clear();
    return out;
  }

 protected:
  void AddLoss(int drone, std::string why) { losses_.push_back({drone, std::move(why)}); }
  InMemoryPool& inner() { return inner_; }
  const InMemoryPool& inner() const { return inner_; }

 private:
  InMemoryPool inner_;
  std::vector<PoolLoss> losses_;
};

}  // namespace dronegame
