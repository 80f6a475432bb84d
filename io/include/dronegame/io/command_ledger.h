#pragma once
// The monitor's record of the planners' commands (plans.csv, planners.csv through RunWriter).
// Commands arrive after the frame of their step, in any order and possibly with gaps (a planner
// lost on the way): a step is written once every live drone's command of it is here, or `lag`
// frames later, or at the end, always in step order and each step once. No DDS: the monitor
// feeds it what it took and checked.

#include <map>
#include <vector>

#include "dronegame/core/types.h"
#include "dronegame/io/run_output.h"

namespace dronegame {

class CommandLedger {
 public:
  CommandLedger(int drones, double period_s, RunWriter* writer, int lag = 5);
  /// Drone `drone`'s command of control step `step`: its solve time and, when `step` is a plan
  /// step, its plan (may be null). A second command of the same drone and step replaces the
  /// first; one of a step already written is counted but not written.
  void Add(long long step, int drone, double solve_s, const std::vector<Vec3>* plan);
  /// After the frame of step `frame_step`, with `live` drones still planned: writes every step
  /// that is complete or `lag` frames old; with `all`, every step held.
  void Write(long long frame_step, int live, bool all);
  long long commands() const { return commands_; }
  /// Commands missing from a drone's sequence of steps (between two it sent).
  long long missed() const { return missed_; }

 private:
  struct Step {
    std::vector<std::vector<Vec3>> plans;  // plan steps only
    std::vector<double> solve_s;           // NaN: no command yet
    int have = 0;
  };
  int n_;
  double period_s_;
  RunWriter* writer_;
  int lag_;
  std::map<long long, Step> pending_;
  long long written_to_ = 0;
  std::vector<long long> last_step_;
  long long commands_ = 0, missed_ = 0;
};

}  // namespace dronegame
