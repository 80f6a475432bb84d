#include "dronegame/io/command_ledger.h"

#include <algorithm>
#include <cmath>

namespace dronegame {

CommandLedger::CommandLedger(int drones, double period_s, RunWriter* writer, int lag)
    : n_(drones), period_s_(period_s), writer_(writer), lag_(lag), last_step_(drones, -1) {}

void CommandLedger::Add(long long step, int drone, double solve_s, const std::vector<Vec3>* plan) {
  ++commands_;
  // Commands are one per drone and step: a gap in a drone's sequence is a missed one.
  long long& last = last_step_[drone];
  if (last >= 0 && step > last + 1) missed_ += step - last - 1;
  last = std::max(last, step);
  if (step < written_to_) return;
  Step& s = pending_[step];
  if (s.solve_s.empty()) {
    s.solve_s.assign(n_, std::nan(""));
    s.plans.resize(n_);
  }
  if (std::isnan(s.solve_s[drone])) ++s.have;
  s.solve_s[drone] = solve_s;
  if (plan) s.plans[drone] = *plan;
}

void CommandLedger::Write(long long frame_step, int live, bool all) {
  while (!pending_.empty()) {
    auto it = pending_.begin();
    const Step& s = it->second;
    if (!all && s.have < live && frame_step < it->first + lag_) break;
    std::vector<const std::vector<Vec3>*> views(n_, nullptr);
    for (int i = 0; i < n_; ++i) {
      if (!s.plans[i].empty()) views[i] = &s.plans[i];
    }
    const double t = static_cast<double>(it->first) * period_s_;
    writer_->WritePlans(static_cast<int>(it->first), t, views);
    writer_->WriteDroneSolves(static_cast<int>(it->first), t, s.solve_s);
    written_to_ = it->first + 1;
    pending_.erase(it);
  }
}

}  // namespace dronegame
