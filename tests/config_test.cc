#include "dronegame/io/config.h"

#include <gtest/gtest.h>

#include <cmath>

#include "dronegame/core/error.h"

namespace dronegame {
namespace {

std::string ErrorOf(const std::string& yaml, const std::vector<std::string>& sets = {}) {
  try {
    ParseConfig(yaml, "test.yaml", sets);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Config, EmptyFileGivesTheDocumentedDefaults) {
  const Config c = ParseConfig("", "empty.yaml", {});
  EXPECT_EQ(c.game.horizon_s, 5.0);
  EXPECT_EQ(c.game.proximity_gradient, ProximityGradient::kAsWritten);
  EXPECT_EQ(c.scenario.kind, ScenarioKind::kHeadOn);
}

TEST(Config, UnknownKeyNamesKeyAndLine) {
  const std::string e = ErrorOf("game:\n  horizon_s: 5\n  horizonn_s: 4\n");
  EXPECT_NE(e.find("test.yaml:3"), std::string::npos) << e;
  EXPECT_NE(e.find("game.horizonn_s"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;
}

TEST(Config, UnknownSectionIsAnError) {
  const std::string e = ErrorOf("gmae:\n  alpha: 1\n");
  EXPECT_NE(e.find("unknown section 'gmae'"), std::string::npos) << e;
}

TEST(Config, ASectionThatIsNoMappingIsNamedAlone) {
  EXPECT_EQ(ErrorOf("scenario: [1, 2]\n"), "test.yaml:1:11: scenario: expected a mapping of keys");
  EXPECT_EQ(ErrorOf("game: 3\n"), "test.yaml:1:7: game: expected a mapping of keys");
}

TEST(Config, WrongTypeNamesTheKey) {
  const std::string e = ErrorOf("game:\n  alpha: fast\n");
  EXPECT_NE(e.find("test.yaml:2"), std::string::npos) << e;
  EXPECT_NE(e.find("game.alpha: expected a number"), std::string::npos) << e;
  EXPECT_NE(ErrorOf("scenario:\n  drones: 2.5\n").find("scenario.drones"), std::string::npos);
  EXPECT_NE(ErrorOf("solver:\n  warm_start: maybe\n").find("solver.warm_start"), std::string::npos);
}

TEST(Config, OutOfRangeAndNaNAreErrors) {
  EXPECT_NE(ErrorOf("game:\n  horizon_s: -1\n").find("game.horizon_s: must be > 0"), std::string::npos);
  EXPECT_NE(ErrorOf("solver:\n  relaxation: 1.5\n").find("solver.relaxation: must be in (0, 1]"),
            std::string::npos);
  EXPECT_NE(ErrorOf("solver:\n  relaxation: 0\n").find("solver.relaxation"), std::string::npos);
  EXPECT_NE(ErrorOf("scenario:\n  drones: 0\n").find("scenario.drones"), std::string::npos);
  for (const char* empty : {"", " ~", " null"}) {
    EXPECT_NE(ErrorOf(std::string("scenario:\n  drones:") + empty + "\n").find("scenario.drones: no value"),
              std::string::npos)
        << "'" << empty << "'";
  }
  // An infinity where none is allowed: "must be >= 0, got .inf" read as if .inf were below 0.
  EXPECT_NE(ErrorOf("game:\n  alpha: .inf\n").find("game.alpha: expected a finite number (>= 0, <= 1e9), got .inf"),
            std::string::npos);
  // A finite number beyond any sensible magnitude: game.v0_mps = 1e308 ran, every step diverged.
  for (const char* big : {"game:\n  v0_mps: 1e308\n", "game:\n  alpha: 1e10\n", "scenario:\n  box_length_m: 1e300\n",
                          "comm:\n  range_m: 1e12\n"}) {
    EXPECT_NE(ErrorOf(big).find("<= 1e9"), std::string::npos) << big << " -> " << ErrorOf(big);
  }
  EXPECT_EQ(ErrorOf("game:\n  accel_max_mps2: .inf\n"), "");  // where .inf is allowed, it stays
  EXPECT_EQ(ErrorOf("game:\n  alpha: 1e9\n"), "");
  EXPECT_NE(ErrorOf("sim:\n  duration_s: -.inf\n").find("sim.duration_s: expected a finite number"),
            std::string::npos);
  EXPECT_NE(ErrorOf("game:\n  beta0: .nan\n").find("game.beta0: expected a number, got NaN"),
            std::string::npos);
  EXPECT_NE(ErrorOf("game:\n  alpha: .inf\n").find("game.alpha"), std::string::npos);
  EXPECT_NE(ErrorOf("game:\n  proximity_gradient: sideways\n").find("one of: as_written, paper_tables"),
            std::string::npos);
}

TEST(Config, InconsistentValuesAreErrors) {
  // A monitor key left at its default that a period from the command line made too short: the
  // message says where the period came from.
  EXPECT_NE(ErrorOf("", {"control.period_s=5", "game.horizon_s=10"})
                .find("at least control.period_s (5, --set control.period_s=5)"),
            std::string::npos);
  // Named where it was set (it was blamed on solver.relaxation's line of the file), and the
  // other key with where it came from (a --set of relaxation was blamed on max_relaxation alone).
  EXPECT_NE(ErrorOf("solver:\n  relaxation: 0.5\n  adaptive_relaxation: true\n", {"solver.max_relaxation=0.1"})
                .find("--set solver.max_relaxation=0.1: solver.max_relaxation = 0.1: must be at least solver.relaxation = 0.5 (test.yaml:2:15)"),
            std::string::npos);
  EXPECT_NE(ErrorOf("solver:\n  max_relaxation: 0.5\n  adaptive_relaxation: true\n", {"solver.relaxation=0.6"})
                .find("solver.max_relaxation = 0.5: must be at least solver.relaxation = 0.6 (--set solver.relaxation=0.6)"),
            std::string::npos);
  // Keys of DDS Security without it (found by `dronegame run` alone before; `check` passed them).
  EXPECT_NE(ErrorOf("swarm:\n  keep_keys: true\n").find("swarm.keep_keys is set, but swarm.security is off"),
            std::string::npos);
  EXPECT_NE(ErrorOf("swarm:\n  security_dir: /keys\n").find("swarm.security_dir is set, but swarm.security is off"),
            std::string::npos);
  EXPECT_EQ(ErrorOf("swarm:\n  security: on\n  keep_keys: true\n"), "");
  // keep_keys with material made beforehand, whose keys are never touched, would do nothing.
  EXPECT_NE(ErrorOf("swarm:\n  security: on\n  domain: 7\n  security_dir: /keys\n  keep_keys: true\n")
                .find("test.yaml:5:14: swarm.keep_keys: the keys of swarm.security_dir are never removed"),
            std::string::npos);
  EXPECT_NE(ErrorOf("game:\n  horizon_s: 5.05\n").find("whole multiple of game.step_s"),
            std::string::npos);
  EXPECT_NE(ErrorOf("control:\n  period_s: 0.15\n").find("control.period_s"), std::string::npos);
  // A run of 1.04 s would run 10 periods of 0.1 s; 1.06 s 11 (it was rounded, silently).
  for (const char* d : {"1.04", "1.06", "0.25"}) {
    EXPECT_NE(ErrorOf(std::string("sim:\n  duration_s: ") + d + "\n")
                  .find(std::string("sim.duration_s = ") + d + ": must be a whole multiple of control.period_s = 0.1"),
              std::string::npos)
        << d;
  }
  EXPECT_EQ(ErrorOf("sim:\n  duration_s: 0.3\n"), "");  // 0.3 / 0.1 is 2.9999999999999996
  EXPECT_NE(ErrorOf("sim:\n  duration_s: 1.1\ncontrol:\n  period_s: 0.2\n")
                .find("test.yaml:2:15: sim.duration_s = 1.1: must be a whole multiple of control.period_s = 0.2 (test.yaml:4:13)"),
            std::string::npos);
  // A --set of one key that clashes with the other names the --set and both values (it was
  // blamed on control.period_s's line, with no values).
  EXPECT_NE(ErrorOf("control:\n  period_s: 0.1\n", {"game.step_s=0.2"})
                .find("test.yaml:2:13: control.period_s = 0.1: must be a whole multiple of game.step_s = 0.2 (--set game.step_s=0.2)"),
            std::string::npos)
      << ErrorOf("control:\n  period_s: 0.1\n", {"game.step_s=0.2"});
  EXPECT_NE(ErrorOf("", {"sim.duration_s=0.05"}).find("--set sim.duration_s=0.05: sim.duration_s = 0.05: must be at least one control.period_s = 0.1 (test.yaml (default))"),
            std::string::npos)
      << ErrorOf("", {"sim.duration_s=0.05"});
  // Material made beforehand names its domain: auto cannot match it (found by `run` alone before).
  EXPECT_NE(ErrorOf("swarm:\n  security: on\n  security_dir: /keys\n").find("needs a fixed swarm.domain"),
            std::string::npos);
  EXPECT_EQ(ErrorOf("swarm:\n  security: on\n  security_dir: /keys\n  domain: 7\n"), "");
  EXPECT_EQ(ErrorOf("sim:\n  duration_s: 1.2\ncontrol:\n  period_s: 0.2\n"), "");
  EXPECT_NE(ErrorOf("scenario:\n  name: oneonone\n  drones: 3\n").find("exactly 2"), std::string::npos);
  // ORCA's speed sphere below v0, as the social force model's cap (RVO2 allowed it: every drone
  // flew below its desired speed).
  EXPECT_NE(ErrorOf("planner:\n  algorithm: orca\norca:\n  max_speed_mps: 0.9\n")
                .find("test.yaml:4:18: orca.max_speed_mps = 0.9: would keep every drone below its desired speed: must be at least game.v0_mps = 1"),
            std::string::npos)
      << ErrorOf("planner:\n  algorithm: orca\norca:\n  max_speed_mps: 0.9\n");
  EXPECT_EQ(ErrorOf("orca:\n  max_speed_mps: 0.9\n"), "");  // (the default algorithm does not use it)
}

// A number or a truth value in quotes is a text in YAML: refused, in a file and in a --set (it
// was read as the number it spells). Texts and names may be quoted.
// An override's label (a sweep file's line) names it in messages instead of its --set, in
// a key's own check and in a clash that names it as the other key.
TEST(Config, AnOverridesLabelNamesItInMessages) {
  auto error = [](const std::vector<std::string>& sets, const std::vector<std::string>& where) {
    try {
      ParseConfig("", "test.yaml", sets, where);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(error({"game.beta0=.nan"}, {"s.yaml:4 (game.beta0=.nan)"}), "s.yaml:4 (game.beta0=.nan): game.beta0: expected a number, got NaN");
  EXPECT_EQ(error({"game.beta0=.nan"}, {}), "--set game.beta0=.nan: game.beta0: expected a number, got NaN");
  EXPECT_NE(error({"solver.adaptive_relaxation=true", "solver.relaxation=0.6"}, {"", "s.yaml:3 (solver.relaxation=0.6)"})
                .find("must be at least solver.relaxation = 0.6 (s.yaml:3 (solver.relaxation=0.6))"),
            std::string::npos);
}

TEST(Config, QuotedNumbersAndTruthValuesAreRefused) {
  EXPECT_EQ(ErrorOf("scenario:\n  drones: \"10\"\n"),
            "test.yaml:2:11: scenario.drones: expected a whole number, got the quoted text \"10\" (write it without quotes)");
  EXPECT_NE(ErrorOf("game:\n  v0_mps: '1.5'\n").find("game.v0_mps: expected a number, got the quoted text \"1.5\""),
            std::string::npos);
  EXPECT_NE(ErrorOf("scenario:\n  ground: \"true\"\n").find("scenario.ground: expected true or false, got the quoted text"),
            std::string::npos);
  EXPECT_NE(ErrorOf("scenario:\n  seed: '3'\n").find("scenario.seed: expected a whole number, got the quoted text"),
            std::string::npos);
  EXPECT_NE(ErrorOf("", {"swarm.drones_per_process='5'"}).find("--set swarm.drones_per_process='5': swarm.drones_per_process: expected"),
            std::string::npos);
  EXPECT_EQ(ErrorOf("scenario:\n  name: \"headon\"\nsolver:\n  method: 'newton'\n"), "");
  EXPECT_EQ(ErrorOf("scenario:\n  drones: 10\n  ground: true\n"), "");
}

// The sections a config has, as the loader knows them (the sweep loader's hint that a run's
// config was given as a sweep uses this list, not a copy).
TEST(Config, ConfigSectionsAreTheLoadersOwn) {
  const std::vector<std::string> s = ConfigSections();
  for (const char* name : {"scenario", "game", "control", "planner", "solver", "sim", "swarm", "monitor", "comm",
                           "orca", "social_force"}) {
    EXPECT_EQ(std::count(s.begin(), s.end(), name), 1) << name;
  }
  EXPECT_EQ(s.size(), 11u);
  // ... and a sweep file's keys are not among them.
  for (const std::string& k : kSweepFileKeys) EXPECT_EQ(std::count(s.begin(), s.end(), k), 0) << k;
}

// An explicit YAML tag would be dropped and the value read as spelled (!!str 10 as the number 10,
// !!int 1.5 as 1.5): refused, in a file and in --set.
TEST(Config, ExplicitYamlTagsAreRefused) {
  EXPECT_EQ(ErrorOf("scenario:\n  drones: !!str 10\n"),
            "test.yaml:2:11: a YAML tag (!!str) is not read: write the value without it");
  EXPECT_NE(ErrorOf("game:\n  v0_mps: !!int 1.5\n").find("a YAML tag (!!int)"), std::string::npos);
  EXPECT_NE(ErrorOf("game: !!map\n  v0_mps: 1\n").find("a YAML tag (!!map)"), std::string::npos);
  EXPECT_NE(ErrorOf("scenario:\n  ground: !custom true\n").find("a YAML tag (!custom)"), std::string::npos);
  EXPECT_NE(ErrorOf("", {"scenario.drones=!!str 10"}).find("a YAML tag (!!str)"), std::string::npos);
}

TEST(Config, OverridesApplyAndErrorsNameTheSet) {
  const Config c = ParseConfig("game:\n  beta0: 10\n", "t.yaml", {"game.beta0=100", "sim.duration_s=3"});
  EXPECT_EQ(c.game.beta0, 100.0);
  EXPECT_EQ(c.sim.duration_s, 3.0);
  const std::string e = ErrorOf("", {"game.horizon_s=-2"});
  EXPECT_NE(e.find("--set game.horizon_s=-2"), std::string::npos) << e;
  EXPECT_NE(ErrorOf("", {"game.nope=1"}).find("game.nope"), std::string::npos);
  EXPECT_NE(ErrorOf("", {"nosection.key=1"}).find("unknown section"), std::string::npos);
  EXPECT_NE(ErrorOf("", {"justakey"}).find("section.key=value"), std::string::npos);
}

// The hash the members of a distributed run compare (members.h): the same for the launcher's
// config and the config.yaml its children read, another for any key that changes the game, the
// same whatever the per-host keys say.
TEST(Config, ConfigHashTellsGamesApartButNotHosts) {
  const Config c = ParseConfig("", "t.yaml", {"scenario.drones=20"});
  EXPECT_EQ(ConfigHash(c).size(), 16u);
  EXPECT_EQ(ConfigHash(ParseConfig(DumpConfig(c), "dump.yaml", {})), ConfigHash(c));
  EXPECT_NE(ConfigHash(ParseConfig("", "t.yaml", {"scenario.drones=20", "game.beta0=20"})), ConfigHash(c));
  EXPECT_NE(ConfigHash(ParseConfig("", "t.yaml", {"scenario.drones=20", "swarm.rounds=3"})), ConfigHash(c));
  EXPECT_EQ(ConfigHash(ParseConfig("", "t.yaml", {"scenario.drones=20", "swarm.dds_profile=/b/two-hosts.xml",
                                                 "swarm.domain=7"})),
            ConfigHash(c));
}

TEST(Config, DumpReadsBackToTheSameConfig) {
  Config c = ParseConfig("game:\n  accel_max_mps2: .inf\n  step_s: 0.05\nsolver:\n  tolerance: 1.0e-7\n",
                         "t.yaml", {"scenario.seed=1234567890123456789"});
  const std::string text = DumpConfig(c);
  const Config d = ParseConfig(text, "dump.yaml", {});
  EXPECT_EQ(DumpConfig(d), text);
  EXPECT_TRUE(std::isinf(d.game.accel_max_mps2));
  EXPECT_EQ(d.game.step_s, 0.05);
  EXPECT_EQ(d.scenario.seed, 1234567890123456789ull);
  EXPECT_EQ(ConfigValue(d, "solver.tolerance"), "1e-07");
}

// Control bytes in a text (a YAML escape) are written escaped: the run's own config.yaml was
// refused when read back ("not a text file (control byte 1)"), and with it manifest.json's
// reproduce line.
TEST(Config, DumpEscapesControlBytes) {
  const Config c = ParseConfig("", "t.yaml", {"swarm.dds_profile=\"/tmp/x\\x01\\x7f\""});
  const std::string text = DumpConfig(c);
  EXPECT_NE(text.find("\\x01\\x7F"), std::string::npos) << text;
  EXPECT_EQ(text.find('\x01'), std::string::npos);
  EXPECT_EQ(DumpConfig(ParseConfig(text, "dump.yaml", {})), text);
}

// Times below a microsecond are refused (instants are compared to 1e-9 s): a step of 1e-300 s
// passed and the run's checkpoint loop never ended; a period of five steps of 1e-13 s passed a
// horizon of one (an absolute tolerance) and the run aborted.
TEST(Config, TimesBelowAMicrosecondAreRefused) {
  EXPECT_NE(ErrorOf("", {"game.step_s=1e-13", "game.horizon_s=1e-13", "control.period_s=5e-13"})
                .find("game.step_s: must be >= 1e-6"),
            std::string::npos);
  EXPECT_NE(ErrorOf("", {"game.step_s=1e-300"}).find("game.step_s: must be >= 1e-6"), std::string::npos);
  EXPECT_EQ(ErrorOf("", {"game.step_s=1e-6", "game.horizon_s=1e-4", "control.period_s=1e-6", "sim.duration_s=1e-3",
                         "monitor.checkpoint_every_s=1e-3", "monitor.flow_window_s=1e-3", "monitor.lane_window_s=1e-3",
                         "monitor.plans_every_s=0", "comm.max_age_s=0.01"}),
            "");
}

// A bound on a product or ratio of keys names each with where it came from: a --set of the
// step was not named when the file's horizon was blamed.
TEST(Config, ABoundOfTwoKeysNamesBoth) {
  const std::string e = ErrorOf("game:\n  horizon_s: 5\n", {"game.step_s=0.0001"});
  EXPECT_NE(e.find("game.horizon_s = 5 (test.yaml:2:14) / game.step_s = 1e-04 (--set game.step_s=0.0001)"), std::string::npos)
      << e;
  const std::string d = ErrorOf("sim:\n  duration_s: 100000\n", {"control.period_s=0.05", "game.step_s=0.05"});
  EXPECT_NE(d.find("control.period_s = 0.05 (--set control.period_s=0.05)"), std::string::npos) << d;
}

// Values quoted in messages are cut to 80 characters, names too (1 MB messages on stderr).
TEST(Config, LongNamesInMessagesAreCut) {
  const std::string big(100000, 'a');
  for (const std::string& e : {ErrorOf("planner:\n  algorithm: " + big + "\n"), ErrorOf("game:\n  ? " + big + "\n  : 1\n"),
                               ErrorOf("? " + big + "\n: {x: 1}\n")}) {
    EXPECT_LT(e.size(), 2000u) << e.substr(0, 200);
    EXPECT_NE(e.find(" characters)"), std::string::npos) << e.substr(0, 200);
  }
}

TEST(Config, TheKeysScriptsReadExist) {
  const auto keys = ConfigKeys();
  for (const char* k : {"scenario.name", "scenario.drones", "scenario.seed", "game.horizon_s",
                        "game.step_s", "game.alpha", "game.beta0", "game.d0_m", "game.beta1",
                        "game.d1_m", "game.v0_mps", "game.discount", "game.proximity_gradient",
                        "control.period_s", "solver.relaxation", "solver.tolerance",
                        "solver.max_iterations", "solver.warm_start", "sim.duration_s"}) {
    EXPECT_NE(std::find(keys.begin(), keys.end(), k), keys.end()) << k;
  }
}

TEST(Config, ColouringIsGreedyOrSaturation) {
  EXPECT_EQ(ParseConfig("", "empty.yaml", {}).solver.colouring, Colouring::kGreedy);
  EXPECT_EQ(ParseConfig("", "x.yaml", {"solver.colouring=saturation"}).solver.colouring,
            Colouring::kSaturation);
  const std::string e = ErrorOf("", {"solver.colouring=dsatur"});
  EXPECT_NE(e.find("solver.colouring: unknown value 'dsatur'"), std::string::npos) << e;
}

// Bad fault configs name the key (and the entry of a comm mini-language string).
TEST(Config, BadCommConfigsNameTheKey) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"comm.loss=1.5", "comm.loss: must be in [0, 1]"},
      {"comm.loss=-0.1", "comm.loss"},
      {"comm.delay_s=-1", "comm.delay_s: must be >= 0"},
      {"comm.jitter_distribution=cauchy", "comm.jitter_distribution: unknown value 'cauchy'"},
      {"comm.burst_leave=0", "comm.burst_leave"},
      {"comm.range_m=0", "comm.range_m"},
      {"comm.max_age_s=nan", "comm.max_age_s"},
      {"comm.overrides=group=3: loss=0.5", "comm.overrides"},
      {"comm.overrides=drone=1:loss=2", "loss must be in [0, 1]"},
      {"comm.overrides=drone=1:speed=2", "unknown key 'speed'"},
      {"comm.overrides=drone=1: loss=0.5", "comm.overrides: expected a single value (quote"},
      {"comm.overrides=loss=0.5", "expected"},
      {"comm.silent=3@5", "comm.silent"},
      {"comm.silent=300@1-2", "drone id"},
      {"comm.silent=1@4-2", "from_s < to_s"},
      {"comm.crash=x@4", "comm.crash"},
      // What could never apply: a second entry of one selector (the first that matches
      // applies), an entry that sets nothing, a drone crashing twice.
      {"comm.overrides='group=1: loss=0.3; group=1: loss=0.5'", "group 1 has an entry already"},
      {"comm.overrides='drone=2: loss=0.3; group=1: loss=0.1; drone=2: delay_s=1'", "drone 2 has an entry already"},
      {"comm.overrides='group=1:'", "no key=value after ':'"},
      {"comm.overrides='group=1: loss=0.1, loss=0.2'", "loss is given twice"},
      {"comm.crash='1@1, 1@2'", "drone 1 crashes already"},
      {"comm.silent='1@1-5, 2@1-5, 1@4-6'", "comm.silent '1@4-6': drone 1 is silent already from 1 s to 5 s"},
      {"comm.silent='1@3-.inf, 1@1-4'", "drone 1 is silent already from 3 s to the end of the run"},
      // Numbers are finite decimals: strtod's infinity (a crash that never comes), NaN and
      // hexadecimal spellings were taken.
      {"comm.crash=3@inf", "expected a number, got 'inf'"},
      {"comm.silent=3@inf-8", "expected a number, got 'inf'"},
      {"comm.overrides='group=1: loss=0x1p-2'", "expected a number, got '0x1p-2'"},
      {"comm.overrides='group=1: range_m=nan'", "expected a number, got 'nan'"},
      // At most 1e9, as every number of a config (a crash at 1e300 s was taken).
      {"comm.crash=3@1e300", "at_s must be >= 0, <= 1e9"},
      {"comm.crash=3@1e10", "at_s must be >= 0, <= 1e9"},
      {"comm.silent=3@1-1e300", "times must be >= 0, <= 1e9 s"},
      {"comm.silent=3@2e9-.inf", "times must be >= 0, <= 1e9 s"},
      {"comm.nope=1", "comm.nope"},
      // A fault no control instant reaches (0 to 39.9 s every 0.1 s): it would change nothing.
      {"comm.crash=1@39.95", "comm.crash '1@39.95': after the last control instant (the run's control instants are 0 to 39.9 s"},
      {"comm.silent=1@40-50", "comm.silent '1@40-50': holds no control instant"},
      {"comm.silent='1@0.51-0.59'", "holds no control instant"},
      {"comm.silent='1@0.41-0.5'", "holds no control instant"},
  };
  for (const auto& [set, want] : cases) {
    const std::string e = ErrorOf("scenario:\n  drones: 10\n", {set});
    EXPECT_NE(e.find(want), std::string::npos) << set << " -> " << e;
  }
  // ... and the last instant, or an interval that holds one, is reached.
  for (const char* set : {"comm.crash=1@39.9", "comm.silent='1@39.9-40'", "comm.silent='1@0.41-0.51'"}) {
    EXPECT_EQ(ErrorOf("scenario:\n  drones: 10\n", {set}), "") << set;
  }
}

// max_age_s is the fault model's: with the model off a period's bound on it does not apply (a
// config of a 1 us period was refused for the default max_age_s); with it on, the bound names
// the period and where that was given (the message named neither).
TEST(Config, TheAgeBoundIsTheFaultModelsAndNamesThePeriod) {
  const std::string base = "control:\n  period_s: 0.01\ngame:\n  step_s: 0.01\ncomm:\n  max_age_s: 2000\n";
  EXPECT_EQ(ErrorOf(base), "");
  const std::string e = ErrorOf(base + "  loss: 0.1\n");
  EXPECT_NE(e.find("comm.max_age_s: at most 1000 s (1e+05 control periods of control.period_s = 0.01, test.yaml:2:13)"),
            std::string::npos)
      << e;
}

// An override's delay beyond its bound is named as the override's, not as the ring of plans it
// would also overflow (whose check names the delay's source as well).
TEST(Config, AnOverridesDelayIsNamedBeforeTheRingItOverflows) {
  const std::string e = ErrorOf("scenario:\n  drones: 100\n", {"comm.overrides='group=1: delay_s=20000'"});
  EXPECT_NE(e.find("comm.overrides, the entry for group 1: delay_s: at most"), std::string::npos) << e;
  const std::string jitter = ErrorOf("scenario:\n  drones: 100\n", {"comm.overrides='drone=3: jitter_s=20000'"});
  EXPECT_NE(jitter.find("--set comm.overrides='drone=3: jitter_s=20000': comm.overrides, the entry for drone 3: jitter_s: at most"),
            std::string::npos)
      << jitter;
  const std::string ring = ErrorOf("scenario:\n  drones: 100\n", {"comm.delay_s=1e4"});
  EXPECT_NE(ring.find("plan points"), std::string::npos) << ring;
  EXPECT_NE(ring.find("from comm.delay_s (--set comm.delay_s=1e4)"), std::string::npos) << ring;
}

// An unknown section sharing its node with a known one through an alias is still unknown (the
// reader's node assignment once wrote through to the aliased node and hid both).
TEST(Config, AnAliasedUnknownSectionIsRefused) {
  const std::string e = ErrorOf("base: &b\n  drones: 4\nscenario: *b\nother: *b\n", {});
  EXPECT_NE(e.find("unknown section"), std::string::npos) << e;
  EXPECT_NE(e.find("base"), std::string::npos) << e;
  // The alias itself is fine where the section is known.
  const Config c = ParseConfig("scenario: &b\n  drones: 4\n", "t.yaml", {});
  EXPECT_EQ(c.scenario.drones, 4);
}

// Brackets nested deeper than yaml-cpp reads: its "bad file" is said to be that (it was all the
// message said).
TEST(Config, NestingTooDeepForYamlCppIsSaidSo) {
  const std::string e = ErrorOf("game: " + std::string(600, '[') + std::string(600, ']') + "\n");
  EXPECT_NE(e.find("YAML syntax error: bad file (nested deeper than yaml-cpp reads?)"), std::string::npos) << e;
}

// An override changes the key it names only, where the file shares the value or the section
// with others through an alias (yaml-cpp's node assignment wrote through to every alias: a
// --set of game.d0_m set game.d1_m too, and one of orca.radius_m social_force's).
TEST(Config, AnOverrideChangesOnlyItsKeyThroughAliases) {
  // A value shared by two keys, and one shared across sections.
  const std::string shared = "game:\n  d0_m: &x 0.3\n  d1_m: *x\nscenario: {drones: &n 10}\n"
                             "orca:\n  radius_m: 0.2\n  max_neighbors: *n\n";
  Config c = ParseConfig(shared, "t.yaml", {"game.d0_m=0.5", "scenario.drones=12"});
  EXPECT_EQ(c.game.d0_m, 0.5);
  EXPECT_EQ(c.game.d1_m, 0.3);
  EXPECT_EQ(c.scenario.drones, 12);
  EXPECT_EQ(c.control.orca.max_neighbors, 10);
  c = ParseConfig(shared, "t.yaml", {"game.d1_m=0.05"});
  EXPECT_EQ(c.game.d0_m, 0.3);
  EXPECT_EQ(c.game.d1_m, 0.05);
  // A whole section shared by two: orca's override leaves social_force's radius as written.
  const std::string two = "orca: &o\n  radius_m: 0.25\n  max_speed_mps: 2\nsocial_force: *o\n";
  c = ParseConfig(two, "t.yaml", {"orca.radius_m=0.5"});
  EXPECT_EQ(c.control.orca.radius_m, 0.5);
  EXPECT_EQ(c.control.social_force.radius_m, 0.25);
  EXPECT_EQ(c.control.social_force.max_speed_mps, 2.0);
  // A bad override is still named as the --set it came from.
  const std::string e = ErrorOf(two, {"orca.radius_m=-1"});
  EXPECT_NE(e.find("--set orca.radius_m=-1"), std::string::npos) << e;
  // The key keeps its place: of two unknown keys the one the --set names is reported, first in
  // the file (it went to the end of its section, and the other was named).
  const std::string order = ErrorOf("scenario:\n  zz1: 1\n  zz2: 2\n", {"scenario.zz1=3"});
  EXPECT_NE(order.find("--set scenario.zz1=3: scenario.zz1: unknown key"), std::string::npos) << order;
  // A null section that an alias shares stays null for the other key (it became a map).
  const std::string null = ErrorOf("solver: {threads: &z}\ncomm: *z\n", {"comm.delay_s=0.1"});
  EXPECT_NE(null.find("test.yaml:1:19: solver.threads: no value"), std::string::npos) << null;
}

/// A 10-drone config with this comm section's body (indented keys).
Config WithComm(const std::string& comm) {
  return ParseConfig("scenario:\n  drones: 10\ncomm:\n" + comm, "t.yaml", {});
}

TEST(Config, CommListsParse) {
  const Config c = WithComm("  delay_s: 0.1\n"
                            "  overrides: \"group=1: loss=0.3, jitter_distribution=exponential; drone=2: range_m=5\"\n"
                            "  silent: \"3@5-8, 4@1-2\"\n  crash: \"7@6.5\"\n");
  ASSERT_EQ(c.comm.overrides.size(), 2u);
  EXPECT_EQ(c.comm.overrides[0].group, 1);
  EXPECT_EQ(c.comm.overrides[0].faults.loss, 0.3);
  EXPECT_EQ(c.comm.overrides[0].faults.delay_s, 0.1);  // inherited from the section
  EXPECT_EQ(c.comm.overrides[0].faults.jitter, JitterDistribution::kExponential);
  EXPECT_EQ(c.comm.overrides[1].drone, 2);
  EXPECT_EQ(c.comm.overrides[1].faults.range_m, 5.0);
  ASSERT_EQ(c.comm.silent.size(), 2u);
  EXPECT_EQ(c.comm.silent[0].drone, 3);
  EXPECT_EQ(c.comm.silent[0].to_s, 8.0);
  ASSERT_EQ(c.comm.crash.size(), 1u);
  EXPECT_EQ(c.comm.crash[0].at_s, 6.5);
  // The resolved config reads back the same.
  const Config back = ParseConfig(DumpConfig(c), "dump.yaml", {});
  EXPECT_EQ(back.comm.overrides.size(), 2u);
  EXPECT_EQ(back.comm_text.silent, c.comm_text.silent);
}

TEST(Config, CommListsAsYamlBlocksAndInfinity) {
  // A | or > block keeps its line breaks: they are white space like any other (they were
  // refused as part of a number or a selector).
  const Config c = WithComm("  overrides: |\n    group=1: loss=0.3;\n"
                            "    drone=5: loss=1, range_m=+.Inf\n  silent: >\n    0@1-2,\n    3@4-.inf\n"
                            "  crash: |\n    7@6.5\n");
  ASSERT_EQ(c.comm.overrides.size(), 2u);
  EXPECT_EQ(c.comm.overrides[1].drone, 5);
  EXPECT_TRUE(std::isinf(c.comm.overrides[1].faults.range_m));
  ASSERT_EQ(c.comm.silent.size(), 2u);
  EXPECT_EQ(c.comm.silent[0].to_s, 2.0);
  EXPECT_TRUE(std::isinf(c.comm.silent[1].to_s));  // silent to the end of the run
  // An exponent's minus is no separator (0@1e-3-2 was refused).
  const Config e = WithComm("  silent: \"0@1e-3-2, 1@2E-1-5e-1\"\n");
  ASSERT_EQ(e.comm.silent.size(), 2u);
  EXPECT_EQ(e.comm.silent[0].from_s, 1e-3);
  EXPECT_EQ(e.comm.silent[0].to_s, 2.0);
  EXPECT_EQ(e.comm.silent[1].from_s, 0.2);
  EXPECT_EQ(e.comm.silent[1].to_s, 0.5);
  ASSERT_EQ(c.comm.crash.size(), 1u);
  EXPECT_EQ(c.comm.crash[0].at_s, 6.5);
  // A number below the smallest double reads as the section's YAML numbers read it (stod
  // refused it as no number).
  const Config tiny = WithComm("  loss: 1e-400\n  overrides: \"group=1: delay_s=1e-400\"\n");
  EXPECT_EQ(tiny.comm.faults.loss, 0.0);
  ASSERT_EQ(tiny.comm.overrides.size(), 1u);
  EXPECT_EQ(tiny.comm.overrides[0].faults.delay_s, 0.0);
  // The dump quotes the line breaks, and reads back to the same lists.
  const Config back = ParseConfig(DumpConfig(c), "dump.yaml", {});
  EXPECT_EQ(back.comm_text.overrides, c.comm_text.overrides);
  EXPECT_EQ(back.comm_text.silent, c.comm_text.silent);
  EXPECT_EQ(back.comm.overrides.size(), 2u);
}

TEST(Config, SetIntoASectionWrittenEmpty) {
  // `comm:` with only comments under it is an empty section, for --set as for the file.
  const Config c = ParseConfig("comm:\n  # loss: 0.1\nsim:\n  duration_s: 2\n", "t.yaml", {"comm.loss=0.1"});
  EXPECT_EQ(c.comm.faults.loss, 0.1);
  EXPECT_NE(ErrorOf("comm: 3\n", {"comm.loss=0.1"}).find("section 'comm' is not a mapping"), std::string::npos);
}

TEST(Config, TimeoutsAndTheStartBoxes) {
  // A deadline past ~9.2e9 s overflows the clock's nanoseconds and passes at once.
  EXPECT_NE(ErrorOf("", {"swarm.planner_timeout_s=1e10"}).find("swarm.planner_timeout_s: must be >= 0.1, <= 1e6"),
            std::string::npos)
      << ErrorOf("", {"swarm.planner_timeout_s=1e10"});
  EXPECT_NE(ErrorOf("", {"swarm.startup_timeout_s=1e7"}).find("swarm.startup_timeout_s: must be >= 1, <= 1e6"),
            std::string::npos)
      << ErrorOf("", {"swarm.startup_timeout_s=1e7"});
  EXPECT_EQ(ErrorOf("", {"swarm.planner_timeout_s=1e6"}), "");
  // A nanosecond's timeout lost every planner in the first period (accepted, exit 4).
  EXPECT_NE(ErrorOf("", {"swarm.planner_timeout_s=1e-9"}).find("must be >= 0.1"), std::string::npos);
  EXPECT_EQ(ErrorOf("", {"swarm.planner_timeout_s=0.1"}), "");
  // The social force model's relaxation, held for a period, overshoots without bound below half
  // of it and without decaying at half (a probe: vx 0, 2, 0, 2 m/s for a whole run).
  const std::string sf = ErrorOf("", {"planner.algorithm=social_force", "social_force.relaxation_time_s=0.04"});
  EXPECT_NE(sf.find("social_force.relaxation_time_s = 0.04: overshoots without decaying (the acceleration is held for a "
                    "period) unless more than half of control.period_s = 0.1"),
            std::string::npos) << sf;
  EXPECT_NE(ErrorOf("", {"planner.algorithm=social_force", "social_force.relaxation_time_s=0.05"}).find("unless more than half of"),
            std::string::npos);
  // Its speed cap below the desired speed (a review: the cap is a speed, not a factor of v0).
  const std::string cap = ErrorOf("", {"planner.algorithm=social_force", "game.v0_mps=2"});
  EXPECT_NE(cap.find("social_force.max_speed_mps = 1.3: would keep every drone below its desired speed: must be at least "
                     "game.v0_mps = 2"),
            std::string::npos) << cap;
  EXPECT_EQ(ErrorOf("", {"planner.algorithm=social_force", "game.v0_mps=2", "social_force.max_speed_mps=2.6"}), "");
  EXPECT_EQ(ErrorOf("", {"planner.algorithm=social_force", "social_force.relaxation_time_s=0.051"}), "");
  EXPECT_EQ(ErrorOf("", {"social_force.relaxation_time_s=0.04"}), "") << "another algorithm: the key is unused";
  // ORCA's horizons at least a period: its velocity is held that long (a probe: 1e-160 s overflowed
  // into the infinite horizon's branch, and 0.01 s lost separation 22 times).
  for (const char* key : {"orca.time_horizon_s", "orca.time_horizon_obstacles_s"}) {
    const std::string e = ErrorOf("", {"planner.algorithm=orca", std::string(key) + "=1e-160"});
    EXPECT_NE(e.find(std::string(key) + " = 1e-160: leaves collisions within a period unguarded (the velocity is held "
                                        "that long) unless at least control.period_s = 0.1"),
              std::string::npos) << e;
    EXPECT_EQ(ErrorOf("", {"planner.algorithm=orca", std::string(key) + "=0.1"}), "");
    EXPECT_EQ(ErrorOf("", {std::string(key) + "=0.01"}), "") << "another algorithm: the key is unused";
  }
  // The group boxes are centred at altitude_m: half the box height below it is the ground.
  const std::string e = ErrorOf("", {"scenario.altitude_m=0.4"});
  EXPECT_NE(e.find("--set scenario.altitude_m=0.4: scenario.altitude_m = 0.4: with scenario.box_height_m = 1"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("reach down to z = -0.1"), std::string::npos) << e;
  EXPECT_EQ(ErrorOf("", {"scenario.altitude_m=0.4", "scenario.ground=false"}), "");
  EXPECT_EQ(ErrorOf("scenario:\n  name: oneonone\n  drones: 2\n", {"scenario.altitude_m=0.4"}), "");
}

TEST(Config, MissingFileIsAnInputError) {
  EXPECT_THROW(LoadConfig("/nonexistent/x.yaml", {}), InputError);
}

}  // namespace
}  // namespace dronegame
