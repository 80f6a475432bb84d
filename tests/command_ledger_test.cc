// The monitor's command ledger (io/command_ledger.h), no DDS: commands out of order, missing,
// doubled, late; steps written once each, in order, complete or after the lag.
#include "dronegame/io/command_ledger.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "dronegame/core/scenario.h"

namespace dronegame {
namespace {

std::vector<std::string> Lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

struct Dir {
  std::string path;
  Dir() {
    path = std::filesystem::temp_directory_path() / ("ledger_test_" + std::to_string(::getpid()) + "_" +
                                                     ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(path);
  }
  ~Dir() { std::filesystem::remove_all(path); }
};

TEST(CommandLedger, StepsAreWrittenOnceInOrderWhenCompleteOrLate) {
  const Dir dir;
  Config config;
  config.scenario.kind = ScenarioKind::kHeadOn;
  config.scenario.drones = 3;
  config.monitor.plans_every_s = config.control.period_s;  // every step is a plan step
  const Scenario scenario = MakeScenario(config.scenario, config.game);
  RunMetrics metrics(scenario, MetricsOptionsOf(config));
  RunWriter writer(dir.path, config, scenario, metrics, "distributed", true);
  CommandLedger ledger(3, config.control.period_s, &writer, /*lag=*/2);
  const std::vector<Vec3> plan = {Vec3(1, 2, 3), Vec3(1.5, 2, 3)};
  // Step 0: drones 2 and 0 (out of order); step 1: drone 1, then drone 1 again (replaces).
  ledger.Add(0, 2, 0.25, &plan);
  ledger.Add(0, 0, 0.125, nullptr);
  ledger.Add(1, 1, 0.5, &plan);
  ledger.Add(1, 1, 0.75, &plan);
  ledger.Write(0, 3, false);  // step 0 lacks drone 1 and is not late yet: nothing written
  EXPECT_EQ(Lines(dir.path + "/planners.csv").size(), 0u);
  ledger.Add(0, 1, 0.375, nullptr);
  ledger.Write(0, 3, false);  // step 0 complete: written; step 1 not
  ledger.Write(3, 3, false);  // step 1 is 2 frames late: written with what it has
  ledger.Add(1, 0, 0.0625, nullptr);  // too late: counted, not written
  ledger.Add(4, 0, 0.1, nullptr);     // drone 0 skipped steps 2 and 3
  ledger.Write(4, 3, true);           // the end: everything held
  writer.Finish(RunResult{});
  const std::vector<std::string> solves = Lines(dir.path + "/planners.csv");
  const std::vector<std::string> want = {"step,time_s,drone,solve_s", "0,0,0,0.125", "0,0,1,0.375",
                                         "0,0,2,0.25", "1,0.1,1,0.75", "4,0.4,0,0.1"};
  EXPECT_EQ(solves, want);
  const std::vector<std::string> plans = Lines(dir.path + "/plans.csv");
  ASSERT_EQ(plans.size(), 5u);  // header, drone 2's plan at step 0, drone 1's at step 1
  EXPECT_EQ(plans[1], "0,2,1,0,0,1,2,3");
  EXPECT_EQ(plans[3].substr(0, 6), "0.1,1,");
  EXPECT_EQ(ledger.commands(), 7);
  EXPECT_EQ(ledger.missed(), 2);
}

}  // namespace
}  // namespace dronegame
