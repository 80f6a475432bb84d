#include "dronegame/core/step_pipeline.h"

#include "dronegame/core/error.h"

namespace dronegame {

void PipelinedObserver::Copy::Take(const StepView& v, bool with_plans) {
  step = v.step;
  t_s = v.t_s;
  states.assign(v.states.begin(), v.states.end());
  accel.assign(v.accel.begin(), v.accel.end());
  has_solve = v.solve != nullptr;
  if (has_solve) solve = *v.solve;
  const std::size_t shown = with_plans ? v.plans.size() : 0;
  plans.resize(std::max(plans.size(), shown));  // (kept: their capacity is reused)
  plan_views.assign(shown, nullptr);
  for (std::size_t i = 0; i < shown; ++i) {
    if (!v.plans[i]) continue;
    plans[i].assign(v.plans[i]->begin(), v.plans[i]->end());  // (the capacity stays: no allocation)
    plan_views[i] = &plans[i];
  }
  has_comm = v.comm != nullptr;
  if (has_comm) comm = *v.comm;
  drone_solve_s.assign(v.drone_solve_s.begin(), v.drone_solve_s.end());
  lost_now.assign(v.lost_now.begin(), v.lost_now.end());
}

StepView PipelinedObserver::Copy::View() const {
  return {step,  t_s, states, accel, has_solve ? &solve : nullptr, plan_views,
          has_comm ? &comm : nullptr, drone_solve_s, lost_now};
}

PipelinedObserver::PipelinedObserver(StepObserver* next) : next_(next) {
  DG_CHECK(next_ != nullptr, "no observer to pipeline");
  thread_ = std::thread([this] { Work(); });
}

PipelinedObserver::~PipelinedObserver() {
  {
    std::unique_lock<std::mutex> lock(mu_);
    WaitIdle(lock);
    quit_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void PipelinedObserver::WaitIdle(std::unique_lock<std::mutex>& lock) {
  cv_.wait(lock, [&] { return !pending_; });
}

void PipelinedObserver::OnStep(const StepView& view) {
  {
    std::unique_lock<std::mutex> lock(mu_);
    WaitIdle(lock);
    if (error_) std::rethrow_exception(error_);
    slot_.Take(view, next_->WantsPlans(view.step));  // the observer is idle: the slot is the loop's
    pending_ = true;
  }
  cv_.notify_all();
}

void PipelinedObserver::Drain() {
  std::unique_lock<std::mutex> lock(mu_);
  WaitIdle(lock);
  if (error_) std::rethrow_exception(error_);
}

void PipelinedObserver::Work() {
  std::unique_lock<std::mutex> lock(mu_);
  for (;;) {
    cv_.wait(lock, [&] { return pending_ || quit_; });
    if (!pending_) return;  // quit with nothing in hand
    lock.unlock();
    std::exception_ptr error;
    try {
      next_->OnStep(slot_.View());
    } catch (...) {
      error = std::current_exception();
    }
    lock.lock();
    if (error && !error_) error_ = error;
    pending_ = false;
    cv_.notify_all();
  }
}

}  // namespace dronegame
