#pragma once
// An observer on its own thread, one control period behind the loop: the metrics and the run's
// files of period s are computed and written while period s + 1 is planned. The observer sees
// every period, in order, exactly as it would on the loop's thread (a copy of the view), so the
// outputs do not depend on it; on two cores the planning threads and the writing share them.

#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#include "dronegame/core/control_loop.h"

namespace dronegame {

class PipelinedObserver final : public StepObserver {
 public:
  explicit PipelinedObserver(StepObserver* next);
  /// Waits for the period in hand (its outputs are kept when the loop unwinds) and ends the
  /// thread; an exception the observer threw then is dropped (one is unwinding already).
  ~PipelinedObserver() override;
  PipelinedObserver(const PipelinedObserver&) = delete;
  PipelinedObserver& operator=(const PipelinedObserver&) = delete;

  /// Copies the view and returns once the observer has finished the period before: at most one
  /// period is in hand. Rethrows what the observer threw on an earlier period (and from then on).
  void OnStep(const StepView& view) override;
  bool WantsPlans(int step) const override { return next_->WantsPlans(step); }
  /// Waits until the observer has finished every period handed to it; rethrows as OnStep.
  void Drain();

 private:
  /// The view's data, owned (the loop's buffers change with the next period).
  struct Copy {
    int step = 0;
    double t_s = 0.0;
    std::vector<DroneState> states;
    std::vector<Vec3> accel;
    SolveSummary solve;
    bool has_solve = false;
    std::vector<std::vector<Vec3>> plans;
    std::vector<const std::vector<Vec3>*> plan_views;
    CommStats comm;
    bool has_comm = false;
    std::vector<double> drone_solve_s;
    std::vector<LostDrone> lost_now;
    /// With plans false the copy shows no plans (the observer reads none this period).
    void Take(const StepView& v, bool plans);
    StepView View() const;
  };
  void Work();
  void WaitIdle(std::unique_lock<std::mutex>& lock);

  StepObserver* next_;
  Copy slot_;
  std::mutex mu_;
  std::condition_variable cv_;
  bool pending_ = false;  // slot_ holds a period the observer has not finished
  bool quit_ = false;
  std::exception_ptr error_;
  std::thread thread_;
};

}  // namespace dronegame
