#include "dronegame/io/config.h"
#include "dronegame/io/fnv1a.h"

#include "yaml_strict.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <utility>

#include "dronegame/core/error.h"
#include "dronegame/core/planners.h"
#include "dronegame/io/json.h"

namespace dronegame {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// A closed or open interval with a human-readable description.
struct Range {
  double lo = -kInf, hi = kInf;
  bool lo_open = false, hi_open = false;
  bool allow_inf = false;
  const char* text = "";
  bool Contains(double v) const {
    if (std::isinf(v)) return allow_inf && v > 0;  // (.inf where allowed: above any bound)
    if (lo_open ? !(v > lo) : !(v >= lo)) return false;
    if (hi_open ? !(v < hi) : !(v <= hi)) return false;
    return true;
  }
};
// Every finite number of a config is at most 1e9: beyond, a length, speed, time or weight is a
// mistake (game.v0_mps = 1e308 ran, every step diverged, "complete"), and products of them
// overflow.
const Range kPositive{0.0, 1e9, true, false, false, "> 0, <= 1e9"};
const Range kPositiveOrInf{0.0, 1e9, true, false, true, "> 0, <= 1e9 (.inf: unbounded)"};
// The grid step, and with it every time of a run (a period, horizon or duration is a whole
// multiple of it, the monitor's windows at least a period): instants are compared with a 1e-9 s
// tolerance (ControlSteps, the fault model, the checkpoints), so below a microsecond they are
// not told apart (a step of 1e-300 s passed, and the run's checkpoint loop never ended).
const Range kTimeStep{1e-6, 1e9, false, false, false, ">= 1e-6, <= 1e9"};
const Range kNonNegative{0.0, 1e9, false, false, false, ">= 0, <= 1e9"};
const Range kUnitOpenClosed{0.0, 1.0, true, false, false, "in (0, 1]"};
const Range kAboveOne{1.0, 1e9, true, false, false, "> 1, <= 1e9"};

template <class E>
using Names = std::vector<std::pair<const char*, E>>;
const Names<ScenarioKind> kScenarioNames = {{"oneonone", ScenarioKind::kOneOnOne},
                                            {"headon", ScenarioKind::kHeadOn},
                                            {"crossing", ScenarioKind::kCrossing},
                                            {"bottleneck", ScenarioKind::kBottleneck}};
const Names<ProximityGradient> kGradientNames = {{"as_written", ProximityGradient::kAsWritten},
                                                 {"paper_tables", ProximityGradient::kPaperTables}};
const Names<PredictionModel> kPredictionNames = {{"euler", PredictionModel::kEuler},
                                                 {"exact", PredictionModel::kExact}};

const Names<SolverMethod> kSolverMethodNames = {{"newton", SolverMethod::kNewton},
                                                 {"paper", SolverMethod::kPaper}};
const Names<SweepSchedule> kScheduleNames = {{"gauss_seidel", SweepSchedule::kGaussSeidel},
                                              {"jacobi", SweepSchedule::kJacobi}};
const Names<Colouring> kColouringNames = {{"greedy", Colouring::kGreedy},
                                           {"saturation", Colouring::kSaturation}};
const Names<LostFallback> kLostFallbackNames = {{"hover", LostFallback::kHover},
                                               {"hold", LostFallback::kHold}};
const Names<JitterDistribution> kJitterNames = {{"uniform", JitterDistribution::kUniform},
                                                {"exponential", JitterDistribution::kExponential},
                                                {"halfnormal", JitterDistribution::kHalfNormal}};
const Range kProbability{0.0, 1.0, false, false, false, "in [0, 1]"};

/// The numeric keys of one link class's faults: the comm section reads them, and so does every
/// entry of comm.overrides (one list, so the two never disagree on names or ranges).
struct LinkFaultKey {
  const char* key;
  double LinkFaults::*member;
  const Range* range;
};
const LinkFaultKey kLinkFaultKeys[] = {
    {"delay_s", &LinkFaults::delay_s, &kNonNegative},
    {"jitter_s", &LinkFaults::jitter_s, &kNonNegative},
    {"loss", &LinkFaults::loss, &kProbability},
    {"burst_enter", &LinkFaults::burst_enter, &kProbability},
    {"burst_leave", &LinkFaults::burst_leave, &kUnitOpenClosed},
    {"burst_loss", &LinkFaults::burst_loss, &kProbability},
    {"range_m", &LinkFaults::range_m, &kPositiveOrInf},
    {"loss_per_m", &LinkFaults::loss_per_m, &kNonNegative},
};

/// Values quoted in messages are cut to this many characters.
constexpr std::size_t kQuoted = 80;
/// A number in a message (infinity as such, not JSON's null).
std::string Num(double v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "infinity" : "-infinity";
  return FormatDouble(v);
}

std::string Cut(const std::string& v) {
  return v.size() <= kQuoted ? v : v.substr(0, kQuoted) + "... (" + std::to_string(v.size()) + " characters)";
}

/// The one list of every section and key. An archive A provides Section(name, body) and the
/// typed field calls; readers, the writer and the key lister all walk this list.
template <class A>
void Visit(A& a, Config& c) {
  a.Section("scenario", [&] {
    a.Enum("name", &c.scenario.kind, kScenarioNames);
    a.Int("drones", &c.scenario.drones, 1, 100000);
    a.Seed("seed", &c.scenario.seed);
    a.Double("min_separation_m", &c.scenario.min_separation_m, kNonNegative);
    a.Double("perturbation_m", &c.scenario.perturbation_m, kNonNegative);
    a.Double("start_distance_m", &c.scenario.start_distance_m, kPositive);
    a.Double("altitude_m", &c.scenario.altitude_m, kPositive);
    a.Bool("ground", &c.scenario.ground);
    a.Double("box_length_m", &c.scenario.box_length_m, kPositive);
    a.Double("box_width_m", &c.scenario.box_width_m, kPositive);
    a.Double("box_height_m", &c.scenario.box_height_m, kPositive);
    a.Bool("keep_density", &c.scenario.keep_density);
    a.Double("cylinder_radius_m", &c.scenario.cylinder_radius_m, kPositive);
    a.Double("passage_m", &c.scenario.passage_m, kPositive);
  });
  a.Section("game", [&] {
    a.Double("horizon_s", &c.game.horizon_s, kPositive);
    a.Double("step_s", &c.game.step_s, kTimeStep);
    a.Double("alpha", &c.game.alpha, kNonNegative);
    a.Double("beta0", &c.game.beta0, kNonNegative);
    a.Double("d0_m", &c.game.d0_m, kPositive);
    a.Double("beta1", &c.game.beta1, kNonNegative);
    a.Double("d1_m", &c.game.d1_m, kPositive);
    a.Double("v0_mps", &c.game.v0_mps, kNonNegative);
    a.Double("discount", &c.game.discount, kNonNegative);
    a.Enum("proximity_gradient", &c.game.proximity_gradient, kGradientNames);
    a.Enum("prediction", &c.game.prediction, kPredictionNames);
    a.Double("accel_max_mps2", &c.game.accel_max_mps2, kPositiveOrInf);
    a.Double("proximity_cutoff_d0", &c.game.proximity_cutoff_d0, kPositive);
    a.Double("arrival_radius_m", &c.game.arrival_radius_m, kPositive);
  });
  a.Section("control", [&] { a.Double("period_s", &c.control.period_s, kPositive); });
  a.Section("planner", [&] { a.String("algorithm", &c.control.algorithm); });  // ControlOptions
  a.Section("orca", [&] {  // planner.algorithm: orca (ControlOptions::orca)
    OrcaOptions& o = c.control.orca;
    a.Double("radius_m", &o.radius_m, kPositive);
    a.Double("neighbor_dist_m", &o.neighbor_dist_m, kPositive);
    a.Int("max_neighbors", &o.max_neighbors, 1, 1000);
    a.Double("time_horizon_s", &o.time_horizon_s, kPositive);
    a.Double("time_horizon_obstacles_s", &o.time_horizon_obstacles_s, kPositive);
    a.Double("max_speed_mps", &o.max_speed_mps, kPositive);
  });
  a.Section("social_force", [&] {  // planner.algorithm: social_force (ControlOptions::social_force)
    SocialForceOptions& o = c.control.social_force;
    a.Double("relaxation_time_s", &o.relaxation_time_s, kPositive);
    a.Double("strength_mps2", &o.strength_mps2, kNonNegative);
    a.Double("range_m", &o.range_m, kPositive);
    a.Double("radius_m", &o.radius_m, kPositive);
    a.Double("anisotropy", &o.anisotropy, kProbability);
    a.Double("obstacle_strength_mps2", &o.obstacle_strength_mps2, kNonNegative);
    a.Double("obstacle_range_m", &o.obstacle_range_m, kPositive);
    a.Double("neighbor_dist_m", &o.neighbor_dist_m, kPositive);
    a.Double("max_speed_mps", &o.max_speed_mps, kPositive);
  });
  a.Section("solver", [&] {
    a.Enum("method", &c.solver.method, kSolverMethodNames);
    a.Enum("schedule", &c.solver.schedule, kScheduleNames);
    a.Enum("colouring", &c.solver.colouring, kColouringNames);
    a.Int("max_sweeps", &c.solver.max_sweeps, 1, 100000);
    a.Double("relaxation", &c.solver.relaxation, kUnitOpenClosed);
    a.Double("tolerance", &c.solver.tolerance, kPositive);
    a.Int("max_iterations", &c.solver.max_iterations, 1, 1000000);
    a.Bool("warm_start", &c.solver.warm_start);
    a.Double("divergence_ratio", &c.solver.divergence_ratio, kAboveOne);
    a.Int("retries", &c.solver.retries, 0, 20);
    a.Bool("adaptive_relaxation", &c.solver.adaptive_relaxation);
    a.Int("threads", &c.solver.threads, 1, 256);
    a.Double("max_relaxation", &c.solver.max_relaxation, kUnitOpenClosed);
  });
  a.Section("sim", [&] { a.Double("duration_s", &c.sim.duration_s, kPositive); });
  a.Section("swarm", [&] {
    a.IntOrWord("rounds", &c.control.rounds, 1, 100000, "exact", 0);  // ControlOptions
    a.Int("drones_per_process", &c.swarm.drones_per_process, 1, 100000);
    // At most 1e6 s (11.6 days): a wall-clock deadline far beyond would overflow the clock's
    // nanosecond count and pass at once.
    a.Double("planner_timeout_s", &c.swarm.planner_timeout_s, Range{0.1, 1e6, false, false, false, ">= 0.1, <= 1e6"});
    // (sub-second values are refused as mistakes: 100 planner processes match in 4-9 s here)
    a.Double("startup_timeout_s", &c.swarm.startup_timeout_s, Range{1.0, 1e6, false, false, false, ">= 1, <= 1e6"});
    a.Enum("lost_fallback", &c.control.lost_fallback, kLostFallbackNames);  // ControlOptions
    a.String("dds_profile", &c.swarm.dds_profile);
    a.IntOrWord("domain", &c.swarm.domain, 0, 200, "auto", -1);
    a.Bool("security", &c.swarm.security);
    a.String("security_dir", &c.swarm.security_dir);
    a.Bool("keep_keys", &c.swarm.keep_keys);
    a.Bool("plan_feed", &c.swarm.plan_feed);
  });
  a.Section("monitor", [&] {
    MetricsOptions& m = c.monitor.metrics;
    a.Double("separation_m", &m.separation_m, kNonNegative);
    a.Double("flow_window_s", &m.flow_window_s, kPositive);
    a.Double("flow_region_m", &m.flow_region_m, kPositive);
    a.Int("flow_cells", &m.flow_cells, 1, 1000);
    a.Double("lane_window_s", &m.lane_window_s, kPositive);
    a.Double("obstacle_clearance_m", &m.obstacle_clearance_m, kNonNegative);
    a.Double("plans_every_s", &c.monitor.plans_every_s, kNonNegative);
    a.Double("trajectories_every_s", &c.monitor.trajectories_every_s, kNonNegative);
    a.Double("checkpoint_every_s", &c.monitor.checkpoint_every_s, kPositive);
  });
  a.Section("comm", [&] {
    LinkFaults& f = c.comm.faults;
    for (const LinkFaultKey& k : kLinkFaultKeys) a.Double(k.key, &(f.*k.member), *k.range);
    a.Enum("jitter_distribution", &f.jitter, kJitterNames);
    a.Double("position_noise_m", &c.comm.position_noise_m, kNonNegative);
    a.Double("velocity_noise_mps", &c.comm.velocity_noise_mps, kNonNegative);
    a.Double("own_position_noise_m", &c.comm.own_position_noise_m, kNonNegative);
    a.Double("own_velocity_noise_mps", &c.comm.own_velocity_noise_mps, kNonNegative);
    a.Double("max_age_s", &c.comm.max_age_s, kNonNegative);
    a.String("overrides", &c.comm_text.overrides);
    a.String("silent", &c.comm_text.silent);
    a.String("crash", &c.comm_text.crash);
  });
}

/// A double-quoted YAML scalar.
std::string Quoted(const std::string& v) {
  std::string out = "\"";
  for (char ch : v) {
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += ch;
    } else if (ch == '\n') {
      out += "\\n";  // (a line break inside double quotes would be read back as a space)
    } else if (ch == '\t') {
      out += "\\t";
    } else if (ch == '\r') {
      out += "\\r";
    } else if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f) {
      // (any other control byte escaped too: written raw, the run's own config.yaml was refused
      // when read back, "not a text file")
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02X", static_cast<unsigned>(static_cast<unsigned char>(ch)));
      out += hex;
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

std::string Where(const std::string& source, const YAML::Mark& m) {
  std::ostringstream s;
  s << source;
  if (!m.is_null()) s << ":" << m.line + 1 << ":" << m.column + 1;
  return s.str();
}

/// Reads a YAML tree strictly into a Config.
class Reader {
 public:
  Reader(YAML::Node root, std::string source, std::map<std::string, std::string> overridden)
      : root_(std::move(root)), source_(std::move(source)), overridden_(std::move(overridden)) {}

  template <class F>
  void Section(const char* name, F&& body) {
    sections_.insert(name);
    section_ = name;
    // reset, not =: yaml-cpp's assignment writes through to the node node_ referred to (the
    // section before), which an alias shares with other keys (`base: &b ...`, `scenario: *b`,
    // `other: *b` had both unknown sections pass the check).
    // (read through const: a non-const [] of a key not there adds it to the document)
    // (an invalid node, which reset refuses, when the section is not there: then an empty one)
    const YAML::Node section = static_cast<const YAML::Node&>(root_)[name];
    node_.reset(section ? section : YAML::Node());
    visited_.clear();
    known_.clear();
    if (node_ && !node_.IsNull()) {
      if (!node_.IsMap()) {
        throw InputError(Where(source_, node_.Mark()) + ": " + name + ": expected a mapping of keys");
      }
      body();
      for (auto it = node_.begin(); it != node_.end(); ++it) {
        const std::string key = it->first.Scalar();
        if (!visited_.count(key)) {
          Fail(key, it->first, "unknown key (" + KnownKeys() + ")");
        }
      }
    }
  }

  void Double(const char* key, double* v, const Range& r) {
    YAML::Node n = Get(key);
    if (!n) return;
    Unquoted(key, n, "a number");
    double x;
    try {
      x = n.as<double>();
    } catch (const YAML::Exception&) {
      Fail(key, n, "expected a number, got '" + Text(n) + "'");
    }
    if (std::isnan(x)) Fail(key, n, "expected a number, got NaN");
    if (std::isinf(x) && !r.allow_inf) Fail(key, n, std::string("expected a finite number (") + r.text + "), got " + Text(n));
    if (!r.Contains(x)) Fail(key, n, std::string("must be ") + r.text + ", got " + Text(n));
    // (-0 reads as 0: the same value, so the same config, manifest and sweep point)
    *v = x == 0.0 ? 0.0 : x;
  }

  void Int(const char* key, int* v, int lo, int hi) {
    YAML::Node n = Get(key);
    if (!n) return;
    Unquoted(key, n, "a whole number");
    long long x;
    if (!WholeNumber(n, &x)) Fail(key, n, "expected a whole number (in decimal), got '" + Text(n) + "'");
    if (x < lo || x > hi) {
      Fail(key, n, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                       Text(n));
    }
    *v = static_cast<int>(x);
  }

  /// A whole number in [lo, hi], or `word` standing for `word_value`.
  void IntOrWord(const char* key, int* v, int lo, int hi, const char* word, int word_value) {
    YAML::Node n = Get(key);
    if (!n) return;
    const std::string t = Text(n);
    if (t == word) {
      *v = word_value;
      return;
    }
    Unquoted(key, n, "a whole number");
    long long x;
    if (!WholeNumber(n, &x)) {
      Fail(key, n, std::string("expected ") + word + " or a whole number (in decimal), got '" + t + "'");
    }
    if (x < lo || x > hi) {
      Fail(key, n, std::string("must be ") + word + " or in [" + std::to_string(lo) + ", " +
                       std::to_string(hi) + "], got " + t);
    }
    *v = static_cast<int>(x);
  }

  void String(const char* key, std::string* v) {
    YAML::Node n = Get(key);
    if (!n) return;
    if (!n.IsScalar()) Fail(key, n, "expected a string");
    *v = n.Scalar();
  }

  void Seed(const char* key, std::uint64_t* v) {
    YAML::Node n = Get(key);
    if (!n) return;
    Unquoted(key, n, "a whole number");
    const std::string t = Text(n);
    if (t.empty() || t.find_first_not_of("0123456789") != std::string::npos || t.size() > 19) {
      Fail(key, n, "expected a whole number >= 0 (at most 19 digits), got '" + t + "'");
    }
    *v = std::stoull(t);
  }

  void Bool(const char* key, bool* v) {
    YAML::Node n = Get(key);
    if (!n) return;
    Unquoted(key, n, "true or false");
    if (!PlainTruth(n, v)) Fail(key, n, std::string("expected ") + kPlainTruths + ", got '" + Text(n) + "'");
  }

  template <class E>
  void Enum(const char* key, E* v, const Names<E>& names) {
    YAML::Node n = Get(key);
    if (!n) return;
    const std::string t = Text(n);
    for (const auto& [name, value] : names) {
      if (t == name) {
        *v = value;
        return;
      }
    }
    std::string all;
    for (const auto& nv : names) all += std::string(all.empty() ? "" : ", ") + nv.first;
    Fail(key, n, "unknown value '" + t + "' (one of: " + all + ")");
  }

  /// Checks the root holds only known sections; call after Visit().
  void CheckSections() {
    for (auto it = root_.begin(); it != root_.end(); ++it) {
      const std::string name = it->first.Scalar();
      if (!sections_.count(name)) {
        std::string all;
        for (const auto& s : sections_) all += std::string(all.empty() ? "" : ", ") + s;
        const auto o = FindOverrideInSection(name);
        // (a sweep file given where a run's config belongs says so)
        const bool sweep = o.empty() && std::count(kSweepFileKeys.begin(), kSweepFileKeys.end(), name) > 0;
        throw InputError((o.empty() ? Where(source_, it->first.Mark()) : o) + ": unknown section '" +
                         Cut(name) + "' (known: " + all + ")" +
                         (sweep ? "; this looks like a sweep file: dronegame sweep " + source_ : ""));
      }
    }
  }

  const std::set<std::string>& sections() const { return sections_; }

  /// Where each key given was given (the --set or sweep line over the file's).
  std::map<std::string, std::string> Given() const {
    std::map<std::string, std::string> all = locations_;
    for (const auto& [k, v] : overridden_) all[k] = v;
    return all;
  }

  /// Where a key was given, for messages about cross-field checks.
  std::string Location(const std::string& dotted) const {
    auto o = overridden_.find(dotted);
    if (o != overridden_.end()) return o->second;
    auto l = locations_.find(dotted);
    return l != locations_.end() ? l->second : source_ + " (default)";
  }

 private:
  YAML::Node Get(const char* key) {
    visited_.insert(key);
    known_.push_back(key);
    YAML::Node n = static_cast<const YAML::Node&>(node_)[key];
    if (!n) return n;
    const std::string dotted = section_ + "." + key;
    locations_[dotted] = Where(source_, n.Mark());
    if (n.IsNull()) Fail(key, n, "no value (a key left empty, null or ~: give a value or leave the key out)");
    if (!n.IsScalar()) Fail(key, n, "expected a single value (quote a text that holds ': ')");
    return n;
  }

  /// A number or a truth value must be written plain: "10" or 'true' is a text in YAML, and one
  /// read as the number it spells would hide a value meant as something else.
  void Unquoted(const char* key, const YAML::Node& n, const char* what) {
    if (n.Tag() == "!") {
      Fail(key, n, std::string("expected ") + what + ", got the quoted text " + Quoted(Text(n)) +
                       " (write it without quotes)");
    }
  }

  /// A whole number written in decimal, an optional sign and no leading zero (yaml-cpp reads 010
  /// as octal 8 and 0x10 as 16, which no config means), that fits a long long; false otherwise.
  static bool WholeNumber(const YAML::Node& n, long long* x) {
    const std::string& t = n.Scalar();
    const std::size_t i = (!t.empty() && (t[0] == '+' || t[0] == '-')) ? 1 : 0;
    if (i >= t.size() || t.find_first_not_of("0123456789", i) != std::string::npos) return false;
    if (t[i] == '0' && t.size() > i + 1) return false;
    try {
      *x = n.as<long long>();
    } catch (const YAML::Exception&) {
      return false;  // (out of range)
    }
    return true;
  }

  /// A value as messages quote it: cut to kQuoted characters (a 10 MB value gives a short line).
  static std::string Text(const YAML::Node& n) { return n.IsScalar() ? Cut(n.Scalar()) : "?"; }

  std::string KnownKeys() const {
    std::string all = "known keys in " + section_ + ": ";
    bool first = true;
    for (const auto& k : known_) {
      all += std::string(first ? "" : ", ") + k;
      first = false;
    }
    return all;
  }

  std::string FindOverrideInSection(const std::string& section) const {
    for (const auto& [k, v] : overridden_) {
      if (k.rfind(section + ".", 0) == 0) return v;
    }
    return "";
  }

  [[noreturn]] void Fail(const std::string& key, const YAML::Node& n, const std::string& what) {
    const std::string dotted = section_ + "." + key;
    auto o = overridden_.find(dotted);
    const std::string where = o != overridden_.end() ? o->second : Where(source_, n.Mark());
    throw InputError(where + ": " + Cut(dotted) + ": " + what);
  }

  YAML::Node root_;
  std::string source_;
  std::map<std::string, std::string> overridden_;
  std::set<std::string> sections_;
  std::string section_;
  YAML::Node node_;
  std::set<std::string> visited_;
  std::vector<std::string> known_;
  std::map<std::string, std::string> locations_;
};

/// Lists keys and their values as text.
class Lister {
 public:
  template <class F>
  void Section(const char* name, F&& body) {
    section_ = name;
    body();
  }
  void Double(const char* key, double* v, const Range&) {
    Add(key, std::isinf(*v) ? std::string(*v > 0 ? ".inf" : "-.inf") : FormatDouble(*v));
  }
  void Int(const char* key, int* v, int, int) { Add(key, std::to_string(*v)); }
  void IntOrWord(const char* key, int* v, int, int, const char* word, int word_value) {
    Add(key, *v == word_value ? std::string(word) : std::to_string(*v));
  }
  void String(const char* key, std::string* v) { Add(key, Quoted(*v)); }
  void Seed(const char* key, std::uint64_t* v) { Add(key, std::to_string(*v)); }
  void Bool(const char* key, bool* v) { Add(key, *v ? "true" : "false"); }
  template <class E>
  void Enum(const char* key, E* v, const Names<E>& names) {
    for (const auto& [name, value] : names) {
      if (*v == value) Add(key, name);
    }
  }
  std::vector<std::pair<std::string, std::string>> entries;  // ("section.key", value)

 private:
  void Add(const char* key, std::string value) {
    entries.emplace_back(section_ + "." + key, std::move(value));
  }
  std::string section_;
};

std::vector<std::string> Split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char ch : s) {
    if (ch == sep) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += ch;
    }
  }
  out.push_back(cur);
  return out;
}

std::string Trim(const std::string& s) {
  // Any white space: a YAML block scalar (| or >) keeps its line breaks.
  constexpr const char* kSpace = " \t\n\r\f\v";
  const auto a = s.find_first_not_of(kSpace);
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(kSpace) - a + 1);
}

/// YAML's spellings of +infinity (what the config's own numbers accept).
bool IsYamlInfinity(const std::string& text) {
  return text == ".inf" || text == ".Inf" || text == ".INF" || text == "+.inf" || text == "+.Inf" ||
         text == "+.INF";
}

/// A number of a comm mini-language entry; `what` names it in the message.
double Number(const std::string& text, const std::string& what) {
  // strtod, not stod: a number below the smallest double reads as 0 (or a subnormal), as the
  // config's own YAML numbers do, where stod would refuse it; one above the largest reads as inf
  // and is refused below.
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  const std::size_t used = static_cast<std::size_t>(end - text.c_str());
  // A finite decimal number: not strtod's "inf", "nan" or hexadecimal forms.
  if (used == 0 || used != text.size() || !std::isfinite(v) ||
      text.find_first_of("xXnN") != std::string::npos) {
    throw InputError(what + ": expected a number, got '" + Cut(text) + "'");
  }
  return v;
}

int DroneId(const std::string& text, const std::string& what, int drones) {
  const double v = Number(text, what);
  if (v != std::floor(v) || v < 0 || v >= drones) {
    throw InputError(what + ": expected a drone id in [0, " + std::to_string(drones - 1) + "], got '" + text + "'");
  }
  return static_cast<int>(v);
}

/// comm.overrides, comm.silent, comm.crash (docs/comm.md), checked against the scenario.
void ResolveComm(Config& c, const Reader& r) {
  const int drones = c.scenario.drones;
  auto where = [&](const char* key) { return r.Location(std::string("comm.") + key) + ": comm." + key; };
  c.comm.overrides.clear();
  for (const std::string& raw : Split(c.comm_text.overrides, ';')) {
    const std::string entry = Trim(raw);
    if (entry.empty()) continue;
    const std::string what = where("overrides") + " '" + Cut(entry) + "'";
    const auto colon = entry.find(':');
    if (colon == std::string::npos) throw InputError(what + ": expected 'group=G: key=value, ...' or 'drone=D: ...'");
    LinkOverride o;
    o.faults = c.comm.faults;  // what it does not name stays as the section says
    const std::string sel = Trim(entry.substr(0, colon));
    if (sel.rfind("group=", 0) == 0) {
      const double g = Number(Trim(sel.substr(6)), what);
      if (g != 0 && g != 1) throw InputError(what + ": group must be 0 or 1");
      o.group = static_cast<int>(g);
    } else if (sel.rfind("drone=", 0) == 0) {
      o.drone = DroneId(Trim(sel.substr(6)), what, drones);
    } else {
      throw InputError(what + ": expected group=G or drone=D before ':'");
    }
    // (a link takes its drones' entries, else their groups' (CommMedium::FaultsOf): a second
    // entry of the same selector would never apply)
    for (const LinkOverride& earlier : c.comm.overrides) {
      if (earlier.group == o.group && earlier.drone == o.drone) {
        throw InputError(what + ": " + (o.group >= 0 ? "group " + std::to_string(o.group) : "drone " + std::to_string(o.drone)) +
                         " has an entry already (only the first would apply; merge the two)");
      }
    }
    int settings = 0;
    std::set<std::string> named;
    for (const std::string& kv_raw : Split(entry.substr(colon + 1), ',')) {
      const std::string kv = Trim(kv_raw);
      if (kv.empty()) continue;
      ++settings;
      const auto eq = kv.find('=');
      if (eq == std::string::npos) throw InputError(what + ": expected key=value, got '" + kv + "'");
      const std::string k = Trim(kv.substr(0, eq)), v = Trim(kv.substr(eq + 1));
      if (!named.insert(k).second) throw InputError(what + ": " + k + " is given twice (one value per key)");
      LinkFaults& f = o.faults;
      const LinkFaultKey* key = nullptr;
      for (const LinkFaultKey& lk : kLinkFaultKeys) {
        if (k == lk.key) key = &lk;
      }
      if (key) {
        const double x = IsYamlInfinity(v) ? kInf : Number(v, what + " " + k);
        if (!key->range->Contains(x)) {
          throw InputError(what + ": " + k + " must be " + key->range->text + ", got " + v);
        }
        f.*key->member = x;
      } else if (k == "jitter_distribution") {
        bool found = false;
        std::string names;
        for (const auto& [name, value] : kJitterNames) {
          names += std::string(names.empty() ? "" : ", ") + name;
          if (v == name) {
            f.jitter = value;
            found = true;
          }
        }
        if (!found) throw InputError(what + ": unknown jitter_distribution '" + Cut(v) + "' (one of: " + names + ")");
      } else {
        std::string names = "jitter_distribution";
        for (const LinkFaultKey& lk : kLinkFaultKeys) names += std::string(", ") + lk.key;
        throw InputError(what + ": unknown key '" + Cut(k) + "' (" + names + ")");
      }
    }
    if (settings == 0) throw InputError(what + ": no key=value after ':' (the entry would change nothing)");
    c.comm.overrides.push_back(o);
  }
  // "drone@from-to, ..." and "drone@at, ..."
  c.comm.silent.clear();
  for (const std::string& raw : Split(c.comm_text.silent, ',')) {
    const std::string e = Trim(raw);
    if (e.empty()) continue;
    const std::string what = where("silent") + " '" + Cut(e) + "'";
    // The '-' between from_s and to_s: the first after '@' that is no exponent's sign (1e-3).
    const auto at = e.find('@');
    auto dash = at == std::string::npos ? std::string::npos : e.find('-', at + 2);
    while (dash != std::string::npos && (e[dash - 1] == 'e' || e[dash - 1] == 'E')) dash = e.find('-', dash + 1);
    if (at == std::string::npos || dash == std::string::npos) throw InputError(what + ": expected drone@from_s-to_s");
    SilentInterval q;
    q.drone = DroneId(Trim(e.substr(0, at)), what, drones);
    q.from_s = Number(Trim(e.substr(at + 1, dash - at - 1)), what);
    const std::string to = Trim(e.substr(dash + 1));
    q.to_s = IsYamlInfinity(to) ? kInf : Number(to, what);  // .inf: to the end of the run
    if (!(q.from_s >= 0 && q.to_s > q.from_s)) throw InputError(what + ": expected 0 <= from_s < to_s");
    // (as every number of a config: docs/config.md, "Bounds"; .inf is the end of the run)
    if (!kNonNegative.Contains(q.from_s) || (std::isfinite(q.to_s) && !kNonNegative.Contains(q.to_s))) {
      throw InputError(what + ": times must be " + kNonNegative.text + " s (.inf: to the end of the run)");
    }
    for (const SilentInterval& earlier : c.comm.silent) {
      if (earlier.drone == q.drone && q.from_s < earlier.to_s && earlier.from_s < q.to_s) {
        throw InputError(what + ": drone " + std::to_string(q.drone) + " is silent already from " +
                         FormatDouble(earlier.from_s) + " s " +
                         (std::isinf(earlier.to_s) ? std::string("to the end of the run") : "to " + FormatDouble(earlier.to_s) + " s") +
                         " (intervals of one drone must not overlap: merge the two)");
      }
    }
    c.comm.silent.push_back(q);
  }
  c.comm.crash.clear();
  for (const std::string& raw : Split(c.comm_text.crash, ',')) {
    const std::string e = Trim(raw);
    if (e.empty()) continue;
    const std::string what = where("crash") + " '" + Cut(e) + "'";
    const auto at = e.find('@');
    if (at == std::string::npos) throw InputError(what + ": expected drone@at_s");
    CrashEvent ce;
    ce.drone = DroneId(Trim(e.substr(0, at)), what, drones);
    ce.at_s = Number(Trim(e.substr(at + 1)), what);
    if (!kNonNegative.Contains(ce.at_s)) throw InputError(what + ": at_s must be " + kNonNegative.text);
    for (const CrashEvent& earlier : c.comm.crash) {
      if (earlier.drone == ce.drone) {
        throw InputError(what + ": drone " + std::to_string(ce.drone) + " crashes already (a planner stops once)");
      }
    }
    c.comm.crash.push_back(ce);
  }
}

/// What a run may imply at most (docs/config.md, "Bounds"): checked before anything runs, so a
/// config never hangs, never exhausts memory and never overflows a count.
constexpr double kMaxHorizonSteps = 10000;          // K = horizon_s / step_s
constexpr double kMaxControlSteps = 1e6;            // sim.duration_s / control.period_s
// drones x (K + 1): the horizon buffers, about 2.2 KB each (docs/config.md, Bounds: a 1000-drone
// run took 136 MB at K + 1 = 51 and 467 MB at 201): about 11 GB at this bound
constexpr double kMaxHorizonPoints = 5e6;
// the fault model's plans kept, drones x (K + 1) x ring slots, 24 B each: 4.8 GB at this bound
constexpr double kMaxPlanPoints = 2e8;
constexpr double kMaxDiscountHorizon = 50;          // discount x horizon_s: weights within e^-50
constexpr double kMaxFlowWindows = 1e7;             // windows x groups x cells over the run
constexpr double kMaxDelaySteps = 1e5;              // delay_s, jitter_s, max_age_s in control periods
// drones^2 with the fault model on: each link keeps its newest message's state and its
// messages in flight (about 80 B, plus 64 B per message in flight), and each receiver a view of
// each sender (24 B, and vector slack): 2.8 GB at this bound (5000 drones), the three bounds 19 GB
// together. (With sensing noise each receiver's fallback view of a sender is its own: the plan
// points' bound counts drones^2 x (K + 1) of them then.)
constexpr double kMaxLinks = 2.5e7;

/// Whether `a` is a whole multiple of `b` (> 0), up to rounding (0 is one): horizons, periods,
/// runs and plan snapshots are counted in grid steps or control periods, so 1.04 s with a period
/// of 0.1 s would mean 1.0 s.
bool WholeMultiple(double a, double b) {
  const double k = a / b;
  return std::fabs(k - std::round(k)) <= 1e-9 * std::max(1.0, k);
}

void CheckBounds(const Config& c, const Reader& r) {
  auto fail = [&](const char* key, const std::string& what) {
    throw InputError(r.Location(key) + ": " + key + ": " + what);
  };
  // A bound on a product or ratio of keys names each with its value and where it came from
  // (the key blamed may be the file's, the cause a --set of the other).
  const auto given_text = [&](const char* key, const std::string& v) { return std::string(key) + " = " + v + " (" + r.Location(key) + ")"; };
  const auto given = [&](const char* key, double v) { return given_text(key, Num(v)); };
  const double k = c.game.horizon_s / c.game.step_s;
  if (k > kMaxHorizonSteps) {
    fail("game.horizon_s", "the horizon is " + Num(k) + " grid steps (" + given("game.horizon_s", c.game.horizon_s) + " / " +
                               given("game.step_s", c.game.step_s) + "), at most " + Num(kMaxHorizonSteps));
  }
  const double steps = c.sim.duration_s / c.control.period_s;
  if (steps > kMaxControlSteps) {
    fail("sim.duration_s", "the run is " + Num(steps) + " control periods (" + given("sim.duration_s", c.sim.duration_s) +
                               " / " + given("control.period_s", c.control.period_s) + "), at most " + Num(kMaxControlSteps));
  }
  if (static_cast<double>(c.scenario.drones) * (k + 1) > kMaxHorizonPoints) {
    fail("scenario.drones", "drones x horizon points = " + Num(c.scenario.drones * (k + 1)) + " (" +
                                given_text("scenario.drones", std::to_string(c.scenario.drones)) + ", " + Num(k + 1) + " points: " +
                                given("game.horizon_s", c.game.horizon_s) + " / " + given("game.step_s", c.game.step_s) +
                                " + 1), at most " + Num(kMaxHorizonPoints) + " (the planners' horizon buffers, about 2.2 KB "
                                "of memory each)");
  }
  if (c.game.discount * c.game.horizon_s > kMaxDiscountHorizon) {
    fail("game.discount", "game.discount x game.horizon_s = " + Num(c.game.discount * c.game.horizon_s) + " (" +
                              given("game.horizon_s", c.game.horizon_s) + "), at most " + Num(kMaxDiscountHorizon) +
                              " (the weights of a horizon would span more than e^" + Num(kMaxDiscountHorizon) +
                              ": the backward sweep's conditioning)");
  }
  // The period as given, and where (the monitor's keys may be defaults that a period set on the
  // command line made too short).
  const std::string period = Num(c.control.period_s) + ", " + r.Location("control.period_s");
  if (c.monitor.checkpoint_every_s < c.control.period_s) {
    fail("monitor.checkpoint_every_s", "must be at least control.period_s (" + period + ")");
  }
  if (c.monitor.metrics.flow_window_s < c.control.period_s) {
    fail("monitor.flow_window_s", "must be at least control.period_s (" + period + ")");
  }
  if (c.monitor.metrics.lane_window_s < c.control.period_s) {
    fail("monitor.lane_window_s", "must be at least control.period_s (" + period + ")");
  }
  if (c.monitor.plans_every_s > 0 && c.monitor.plans_every_s < c.control.period_s) {
    fail("monitor.plans_every_s", "must be 0 (none) or at least control.period_s (" + period + ")");
  }
  // Plans are written at control instants: 0.25 s with a period of 0.1 s would write every 0.3 s.
  if (c.monitor.plans_every_s > 0 && !WholeMultiple(c.monitor.plans_every_s, c.control.period_s)) {
    fail("monitor.plans_every_s", "must be a whole multiple of control.period_s (" + period + ")");
  }
  // So are the states (0: every control instant).
  if (c.monitor.trajectories_every_s > 0 && (c.monitor.trajectories_every_s < c.control.period_s ||
                                             !WholeMultiple(c.monitor.trajectories_every_s, c.control.period_s))) {
    fail("monitor.trajectories_every_s",
         "must be 0 (every control instant) or a whole multiple of control.period_s (" + period + ")");
  }
  const double windows = c.sim.duration_s / c.monitor.metrics.flow_window_s * 2.0 * c.monitor.metrics.flow_cells;
  if (windows > kMaxFlowWindows) {
    fail("monitor.flow_window_s", "the run has " + Num(windows) + " flow windows x cells (" +
                                      given("sim.duration_s", c.sim.duration_s) + ", " +
                                      given_text("monitor.flow_cells", std::to_string(c.monitor.metrics.flow_cells)) + "), at most " +
                                      Num(kMaxFlowWindows));
  }
  // A delayed message waits in the relay for delay / period control periods.
  const double max_delay_s = kMaxDelaySteps * c.control.period_s;
  // (the bound named with the period it comes from, and where that was given: a period set on
  // the command line may be what made a file's value too long)
  const std::string most = "at most " + Num(std::round(max_delay_s * 1e9) / 1e9) + " s (" + Num(kMaxDelaySteps) +
                           " control periods of control.period_s = " + period + ")";
  // (key: where the value was given; label: what the message names)
  auto check_delay = [&](const LinkFaults& f, const char* delay_key, const char* jitter_key, const std::string& label) {
    if (f.delay_s > max_delay_s) throw InputError(r.Location(delay_key) + ": " + label + (label.empty() ? delay_key : "delay_s") + ": " + most);
    if (f.jitter_s > max_delay_s) throw InputError(r.Location(jitter_key) + ": " + label + (label.empty() ? jitter_key : "jitter_s") + ": " + most);
  };
  check_delay(c.comm.faults, "comm.delay_s", "comm.jitter_s", "");
  // (max_age_s matters only to the fault model: with it off every prediction is the latest)
  if (c.comm.Active() && c.comm.max_age_s > max_delay_s) fail("comm.max_age_s", most);
  // (before the ring's check, which an override's delay may be what overflows)
  for (const LinkOverride& o : c.comm.overrides) {
    check_delay(o.faults, "comm.overrides", "comm.overrides",
                std::string("comm.overrides, the entry for ") +
                    (o.group >= 0 ? "group " + std::to_string(o.group) : "drone " + std::to_string(o.drone)) + ": ");
  }
  // The fault model keeps every link (drones^2) and, per drone, plans over the ring of
  // max_age_s + delay + 10 jitter.
  if (c.comm.Active()) {
    double longest = c.comm.faults.delay_s + 10.0 * c.comm.faults.jitter_s;
    std::string longest_from = "comm.delay_s (" + r.Location("comm.delay_s") + ") + 10 comm.jitter_s (" +
                               r.Location("comm.jitter_s") + ")";
    for (const LinkOverride& o : c.comm.overrides) {
      const double d = o.faults.delay_s + 10.0 * o.faults.jitter_s;
      if (d > longest) {
        longest = d;
        longest_from = "an entry of comm.overrides (" + r.Location("comm.overrides") + ")";
      }
    }
    const double n = c.scenario.drones;
    const double ring = (c.comm.max_age_s + longest) / c.control.period_s + 2.0;
    // With sensing noise a constant-velocity view is the receiver's own (CommMedium::StaleView):
    // at worst one per link, K + 1 points each.
    const bool noisy = c.comm.position_noise_m > 0 || c.comm.velocity_noise_mps > 0;
    const double points = ring * n * (k + 1) + (noisy ? n * n * (k + 1) : 0.0);
    if (n * n > kMaxLinks) {
      fail("scenario.drones", "with the fault model on, drones^2 = " + Num(n * n) + " links, at most " + Num(kMaxLinks) +
                                  " (its messages are all to all: about 110 B of memory a link)");
    }
    if (points > kMaxPlanPoints) {
      fail("comm.max_age_s", "the fault model would keep " + Num(points) + " plan points (drones x horizon x (max_age_s + delay + 10 jitter) / period" +
                                 std::string(noisy ? ", and with comm.position_noise_m or velocity_noise_mps drones^2 x horizon: each receiver's own views" : "") +
                                 "; max_age_s = " + Num(c.comm.max_age_s) + ", the longest delay + 10 jitter " + Num(longest) + " s from " + longest_from +
                                 "), at most " + Num(kMaxPlanPoints));
    }
  }
}

/// A silent interval or a crash that no control instant reaches would change nothing: refused as
/// any entry that sets nothing. The instants are s x control.period_s, s = 0 .. steps - 1
/// (ControlLoop::time_s, ControlSteps), and the fault model compares them with a 1e-9 s tolerance
/// (CommMedium: from - 1e-9 <= t < to - 1e-9 silent, t >= at - 1e-9 crashed). After
/// CheckConsistency: the duration is a whole number of periods, and within the bounds, there.
void CheckCommInstants(const Config& c, const Reader& r) {
  const double period = c.control.period_s;
  const double last_s = static_cast<double>(ControlSteps(c.control, c.sim) - 1) * period;
  const std::string instants = "the run's control instants are 0 to " + FormatDouble(std::round(last_s * 1e9) / 1e9) +
                               " s, every " + FormatDouble(period) + " s (sim.duration_s, control.period_s)";
  // The first instant at or after t, for t - 1e-9 <= last_s.
  const auto first_instant = [&](double t) {
    double s = std::max(0.0, std::ceil((t - 1e-9) / period));
    if (s > 0 && (s - 1) * period >= t - 1e-9) s -= 1;
    if (s * period < t - 1e-9) s += 1;
    return s * period;
  };
  const auto time = [](double t) { return std::isinf(t) ? std::string(".inf") : FormatDouble(t); };
  for (const SilentInterval& q : c.comm.silent) {
    if (q.from_s - 1e-9 > last_s || !(first_instant(q.from_s) < q.to_s - 1e-9)) {
      throw InputError(r.Location("comm.silent") + ": comm.silent '" + std::to_string(q.drone) + "@" + time(q.from_s) +
                       "-" + time(q.to_s) + "': holds no control instant (" + instants + "): it would silence nothing");
    }
  }
  for (const CrashEvent& ce : c.comm.crash) {
    if (ce.at_s - 1e-9 > last_s) {
      throw InputError(r.Location("comm.crash") + ": comm.crash '" + std::to_string(ce.drone) + "@" + time(ce.at_s) +
                       "': after the last control instant (" + instants + "): the planner would never stop");
    }
  }
}

void CheckConsistency(const Config& c, const Reader& r) {
  std::string why;
  const GameParams& g = c.game;
  // A check between two keys names both, each with its value and where it came from (either
  // may be the one to change: a --set of one clashes with the file's other).
  const auto clash = [&](const char* a, double va, const std::string& rule, const char* b, double vb) {
    throw InputError(r.Location(a) + ": " + a + " = " + FormatDouble(va) + ": " + rule + " " + b + " = " +
                     FormatDouble(vb) + " (" + r.Location(b) + ")");
  };
  if (!WholeMultiple(g.horizon_s, g.step_s) || std::round(g.horizon_s / g.step_s) < 1) {
    clash("game.horizon_s", g.horizon_s, "must be a whole multiple of", "game.step_s", g.step_s);
  }
  if (!WholeMultiple(c.control.period_s, g.step_s) || std::round(c.control.period_s / g.step_s) < 1) {
    clash("control.period_s", c.control.period_s, "must be a whole multiple of", "game.step_s", g.step_s);
  }
  // (in grid steps, as the loop counts them; an absolute tolerance, before game.step_s had its
  // lower bound, let a period of five steps of 1e-13 s past a horizon of one: the run aborted)
  if (std::lround(c.control.period_s / g.step_s) > std::lround(g.horizon_s / g.step_s)) {
    clash("control.period_s", c.control.period_s, "must not exceed", "game.horizon_s", g.horizon_s);
  }
  if (c.sim.duration_s < c.control.period_s) {
    clash("sim.duration_s", c.sim.duration_s, "must be at least one", "control.period_s", c.control.period_s);
  }
  // The social force model's acceleration is held for a period: its relaxation (v_des - v) / tau
  // then changes the velocity by period / tau of the difference, which grows without bound once
  // that is above 2 (unbounded acceleration: 1e299 m/s within a second, NaN in events.csv) and
  // at 2 flips its sign every period without decaying.
  if (c.control.algorithm == "social_force" && c.control.social_force.relaxation_time_s <= 0.5 * c.control.period_s) {
    clash("social_force.relaxation_time_s", c.control.social_force.relaxation_time_s,
          "overshoots without decaying (the acceleration is held for a period) unless more than half of",
          "control.period_s", c.control.period_s);
  }
  // Its speed cap below the desired speed would brake every drone short of it.
  if (c.control.algorithm == "social_force" && c.control.social_force.max_speed_mps < g.v0_mps) {
    clash("social_force.max_speed_mps", c.control.social_force.max_speed_mps,
          "would keep every drone below its desired speed: must be at least", "game.v0_mps", g.v0_mps);
  }
  // Its speed sphere below the desired speed likewise (RVO2 allows it; no drone would fly v0).
  if (c.control.algorithm == "orca" && c.control.orca.max_speed_mps < g.v0_mps) {
    clash("orca.max_speed_mps", c.control.orca.max_speed_mps,
          "would keep every drone below its desired speed: must be at least", "game.v0_mps", g.v0_mps);
  }
  // ORCA's velocity is held for a period: a horizon shorter than that leaves the collisions
  // within the period unguarded (and below ~1e-154 s its squares overflowed into the infinite
  // horizon's branch).
  if (c.control.algorithm == "orca") {
    for (const auto& [key, value] : {std::pair{"orca.time_horizon_s", c.control.orca.time_horizon_s},
                                     std::pair{"orca.time_horizon_obstacles_s", c.control.orca.time_horizon_obstacles_s}}) {
      if (value < c.control.period_s) {
        clash(key, value, "leaves collisions within a period unguarded (the velocity is held that long) unless at least",
              "control.period_s", c.control.period_s);
      }
    }
  }
  // A run is a whole number of control periods: 1.04 s would run 1.0 s and 1.06 s 1.1 s, with
  // the value given in the run's config.yaml.
  if (!WholeMultiple(c.sim.duration_s, c.control.period_s)) {
    clash("sim.duration_s", c.sim.duration_s, "must be a whole multiple of", "control.period_s", c.control.period_s);
  }
  if (c.solver.adaptive_relaxation && c.solver.max_relaxation < c.solver.relaxation) {
    // (both named with where each came from: a --set of either may be the cause)
    clash("solver.max_relaxation", c.solver.max_relaxation, "must be at least", "solver.relaxation", c.solver.relaxation);
  }
  if (!c.swarm.security && (!c.swarm.security_dir.empty() || c.swarm.keep_keys)) {
    const char* key = c.swarm.keep_keys ? "swarm.keep_keys" : "swarm.security_dir";
    throw InputError(r.Location(key) + ": " + key + " is set, but swarm.security is off");
  }
  // The launcher never touches material made beforehand: keep_keys would do nothing there.
  if (c.swarm.security && !c.swarm.security_dir.empty() && c.swarm.keep_keys) {
    throw InputError(r.Location("swarm.keep_keys") +
                     ": swarm.keep_keys: the keys of swarm.security_dir are never removed (only the material the "
                     "launcher makes is): leave keep_keys out (" + r.Location("swarm.security_dir") + ")");
  }
  // Material made elsewhere names the domain its governance allows, so the run needs one.
  if (c.swarm.security && !c.swarm.security_dir.empty() && c.swarm.domain < 0) {
    throw InputError(r.Location("swarm.security_dir") +
                     ": swarm.security_dir: material made beforehand needs a fixed swarm.domain (its governance names "
                     "one), not auto (" + r.Location("swarm.domain") + ")");
  }
  // The group scenarios' boxes are centred at altitude_m: none may reach into the ground.
  if (c.scenario.ground && c.scenario.kind != ScenarioKind::kOneOnOne &&
      c.scenario.altitude_m - 0.5 * c.scenario.box_height_m <= 0.0) {
    throw InputError(r.Location("scenario.altitude_m") + ": scenario.altitude_m = " + FormatDouble(c.scenario.altitude_m) +
                     ": with scenario.box_height_m = " + FormatDouble(c.scenario.box_height_m) + " (" +
                     r.Location("scenario.box_height_m") + ") the start boxes reach down to z = " +
                     FormatDouble(std::round(1e9 * (c.scenario.altitude_m - 0.5 * c.scenario.box_height_m)) / 1e9) +
                     ", into the ground (scenario.ground is on): raise altitude_m above half the box height");
  }
  if (c.scenario.kind == ScenarioKind::kOneOnOne && c.scenario.drones != 2) {
    throw InputError(r.Location("scenario.drones") +
                     ": scenario.drones: the oneonone scenario has exactly 2 drones, got " +
                     std::to_string(c.scenario.drones));
  }
  if (c.scenario.kind != ScenarioKind::kOneOnOne && c.scenario.drones < 2) {
    throw InputError(r.Location("scenario.drones") +
                     ": scenario.drones: a group scenario needs at least 2 drones");
  }
  CheckBounds(c, r);
  // Core invariants double-checked, so a config that passes never trips a DG_CHECK.
  if (!c.game.IsValid(&why)) throw InputError(r.Location("game.horizon_s") + ": game: " + why);
  if (!c.solver.IsValid(&why)) throw InputError(r.Location("solver.relaxation") + ": solver: " + why);
}

}  // namespace

std::string QuotedYaml(const std::string& text) { return Quoted(text); }

namespace {
/// Deeper than this is no config (and an alias that refers to itself is infinitely deep).
constexpr int kMaxYamlDepth = 64;

/// Nodes visited at most (aliases are walked at every reference: a few hundred bytes of nested
/// aliases make billions of nodes).
constexpr long kMaxYamlNodes = 1000000;

/// A quoted scalar must end on the line it begins: yaml-cpp reads a quote that is never closed
/// to the end of the file, folding the lines into the value, so one missing closing quote
/// swallowed every key after it (they were left at their defaults). No value of ours spans lines.
void CheckQuoteEnds(const YAML::Node& n, const std::string& text, std::size_t offset, const std::string& source) {
  const YAML::Mark m = n.Mark();
  if (m.pos < 0) return;
  const std::size_t at = static_cast<std::size_t>(m.pos) + offset;
  if (at >= text.size() || (text[at] != '"' && text[at] != '\'')) return;
  const char q = text[at];
  for (std::size_t i = at + 1; i < text.size() && text[i] != '\n'; ++i) {
    if (q == '"' && text[i] == '\\') {
      ++i;  // an escape ("\\" at the end of a line continues it: refused too)
      continue;
    }
    if (text[i] != q) continue;
    if (q == '\'' && i + 1 < text.size() && text[i + 1] == '\'') {
      ++i;  // '' inside single quotes
      continue;
    }
    return;
  }
  throw InputError(Where(source, m) + ": a quoted value that does not end on its line (a closing " +
                   std::string(1, q) + " missing?)");
}

/// Every node of the tree (`text` is its source, yaml-cpp's positions `offset` bytes into it):
/// no duplicate keys (YAML forbids them, yaml-cpp keeps the first silently), no quoted scalar
/// that does not end on its line (CheckQuoteEnds), within the size and depth bounds.
void CheckNodes(const YAML::Node& n, const std::string& source, int depth, long* visited,
                const std::string& text, std::size_t offset) {
  if (n.IsScalar()) CheckQuoteEnds(n, text, offset, source);
  // An explicit tag (!!str 10, !!int 1.5, !custom) would be dropped silently and the value read
  // as it is spelled: refused ("?": a plain value, "!": a quoted one, "": none).
  if (const std::string& tag = n.Tag(); !tag.empty() && tag != "?" && tag != "!") {
    std::string shown = tag;
    if (shown.rfind("tag:yaml.org,2002:", 0) == 0) shown = "!!" + shown.substr(18);
    throw InputError(Where(source, n.Mark()) + ": a YAML tag (" + Cut(shown) +
                     ") is not read: write the value without it");
  }
  if (++*visited > kMaxYamlNodes) {
    throw InputError(Where(source, n.Mark()) + ": more than " + std::to_string(kMaxYamlNodes) +
                     " YAML nodes (aliases that multiply?)");
  }
  if (depth > kMaxYamlDepth) {
    throw InputError(Where(source, n.Mark()) + ": nested deeper than " + std::to_string(kMaxYamlDepth) +
                     " levels (or an alias that refers to itself)");
  }
  if (n.IsMap()) {
    std::set<std::string> seen;
    for (auto it = n.begin(); it != n.end(); ++it) {
      const std::string key = it->first.IsScalar() ? it->first.Scalar() : "?";
      if (!seen.insert(key).second) {
        throw InputError(Where(source, it->first.Mark()) + ": duplicate key '" + Cut(key) + "'");
      }
      if (it->first.IsScalar()) CheckQuoteEnds(it->first, text, offset, source);
      if (const std::string& tag = it->first.Tag(); !tag.empty() && tag != "?" && tag != "!") {
        throw InputError(Where(source, it->first.Mark()) + ": a YAML tag on a key is not read: write the key without it");
      }
      CheckNodes(it->second, source, depth + 1, visited, text, offset);
    }
  } else if (n.IsSequence()) {
    for (const YAML::Node& e : n) CheckNodes(e, source, depth + 1, visited, text, offset);
  }
}
}  // namespace

bool PlainTruth(const YAML::Node& n, bool* v) {
  if (!n.IsScalar() || n.Tag() == "!") return false;
  static const char* const kTrue[] = {"true", "True", "TRUE", "on", "On", "ON", "yes", "Yes", "YES"};
  static const char* const kFalse[] = {"false", "False", "FALSE", "off", "Off", "OFF", "no", "No", "NO"};
  for (const char* t : kTrue) {
    if (n.Scalar() == t) return *v = true, true;
  }
  for (const char* f : kFalse) {
    if (n.Scalar() == f) return *v = false, true;
  }
  return false;
}

/// One YAML document without duplicate keys (io/src/yaml_strict.h).
YAML::Node LoadStrictYaml(const std::string& text, const std::string& source) {
  // Text only: a control byte (NUL above all) is binary data, and sends yaml-cpp's LoadAll into
  // an endless loop of documents (found by fuzz/config_fuzzer.cc).
  constexpr std::size_t kMaxYamlBytes = 64u << 20;
  if (text.size() > kMaxYamlBytes) {
    throw InputError(source + ": more than 64 MB, more than a config can be");
  }
  int line = 1;
  for (const char ch : text) {
    const auto b = static_cast<unsigned char>(ch);
    if (b == '\n') ++line;
    if ((b < 0x20 && b != '\n' && b != '\r' && b != '\t') || b == 0x7f) {
      throw InputError(source + ":" + std::to_string(line) + ": not a text file (control byte " +
                       std::to_string(b) + ")");
    }
  }
  // One document, checked on the text (yaml-cpp's LoadAll loops forever on some inputs, a lone
  // ',' among them): "---" after content, or anything after "...", begins another. Directives
  // (%YAML) and comments are no content; a UTF-8 byte-order mark is skipped.
  bool content = false;
  std::string meaningful;  // the content without comments, for the null check below
  {
    bool ended = false;
    int n = 0;
    std::size_t pos = text.rfind("\xEF\xBB\xBF", 0) == 0 ? 3 : 0;
    while (pos <= text.size()) {
      const std::size_t eol = std::min(text.find('\n', pos), text.size());
      const std::string l = text.substr(pos, eol - pos);
      ++n;
      auto is_marker = [&](const char* m) {
        return l.rfind(m, 0) == 0 && (l.size() == 3 || l[3] == ' ' || l[3] == '\t' || l[3] == '\r');
      };
      const std::size_t first = l.find_first_not_of(" \t\r");
      const bool blank = first == std::string::npos || l[first] == '#';
      if (is_marker("---")) {
        if (content || ended) {
          throw InputError(source + ":" + std::to_string(n) + ":1: a second YAML document (one config per file)");
        }
      } else if (is_marker("...")) {
        ended = true;
      } else if (!blank && l[0] != '%') {
        if (ended) throw InputError(source + ":" + std::to_string(n) + ":1: content after the end of the document (...)");
        content = true;
        meaningful += l.substr(0, l.find(" #")) + "\n";
      }
      pos = eol + 1;
    }
  }
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    // ("bad file" is what yaml-cpp 0.7 says of brackets or blocks nested some 500 deep)
    throw InputError(Where(source, e.mark) + ": YAML syntax error: " + e.msg +
                     (e.msg == "bad file" ? " (nested deeper than yaml-cpp reads?)" : ""));
  }
  // yaml-cpp reads some junk (a lone ',') as nothing at all: only a null spelled out is null.
  if (root.IsNull() && content) {
    std::string t = meaningful;
    t.erase(std::remove_if(t.begin(), t.end(), [](char ch) { return std::isspace(static_cast<unsigned char>(ch)); }), t.end());
    if (t != "null" && t != "Null" && t != "NULL" && t != "~") {
      throw InputError(source + ": YAML syntax error: no value could be read from the text");
    }
  }
  long visited = 0;
  // (yaml-cpp's positions count from after a byte-order mark)
  CheckNodes(root, source, 0, &visited, text, text.rfind("\xEF\xBB\xBF", 0) == 0 ? 3 : 0);
  return root;
}

std::string ReadTextFile(const std::string& path, const char* what) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw InputError(path + ": is a directory, expected a " + what);
  }
  // A regular file only (not /dev/zero, not a FIFO, whose open would block), checked before it
  // is opened; read up to the 64 MB a config may have.
  if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec)) {
    throw InputError(path + ": not a regular file, expected a " + what);
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    // "cannot open the config file (No such file or directory)"
    const int err = errno;
    throw InputError(path + ": cannot open the " + what + (err ? std::string(" (") + std::strerror(err) + ")" : ""));
  }
  // In pieces: a buffer of the whole 64 MB, zeroed, cost every process of a run ~30 ms at start.
  constexpr std::size_t kMax = (64u << 20) + 1;
  std::string text;
  char piece[1 << 16];
  while (text.size() < kMax && in) {
    in.read(piece, static_cast<std::streamsize>(std::min(sizeof piece, kMax - text.size())));
    text.append(piece, static_cast<std::size_t>(in.gcount()));
  }
  return text;
}

namespace {
/// A new map of `map`'s key and value nodes in their order (their positions kept for messages),
/// with `key`'s value `value` (appended if `map` has no such key). Nothing is assigned to: an
/// alias may share any of `map`'s nodes, and yaml-cpp's assignment writes through to them.
YAML::Node WithEntry(const YAML::Node& map, const std::string& key, const YAML::Node& value) {
  YAML::Node out(YAML::NodeType::Map);
  bool found = false;
  for (auto it = map.begin(); it != map.end(); ++it) {
    const bool here = it->first.Scalar() == key;
    out.force_insert(it->first, here ? value : it->second);
    found = found || here;
  }
  if (!found) out.force_insert(key, value);
  return out;
}
}  // namespace

namespace {
/// A config's parsed top: a mapping (an empty document is an empty one).
YAML::Node ParsedTop(const std::string& yaml_text, const std::string& source) {
  YAML::Node root = LoadStrictYaml(yaml_text, source);
  if (root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  if (!root.IsMap()) throw InputError(source + ": expected a mapping of sections at the top");
  return root;
}

Config ResolveConfig(YAML::Node root, const std::string& source, const std::vector<std::string>& overrides,
                     const std::vector<std::string>& where) {
  std::map<std::string, std::string> overridden;
  for (std::size_t i = 0; i < overrides.size(); ++i) {
    const std::string& o = overrides[i];
    // How messages name it: where it was written (a sweep file's line), else the --set itself.
    const std::string label = i < where.size() && !where[i].empty() ? where[i] : "--set " + o;
    const auto eq = o.find('=');
    const std::string key = o.substr(0, eq);
    const auto dot = key.find('.');
    if (eq == std::string::npos || dot == std::string::npos || dot == 0 ||
        key.find('.', dot + 1) != std::string::npos || dot + 1 == key.size() ||
        eq + 1 == o.size()) {
      throw InputError(label + ": expected section.key=value");
    }
    YAML::Node value;
    try {
      value = LoadStrictYaml(o.substr(eq + 1), i < where.size() && !where[i].empty() ? where[i] : "--set " + Cut(o));
    } catch (const YAML::Exception& e) {
      throw InputError(label + ": cannot read the value: " + e.msg);
    }
    const std::string section = key.substr(0, dot);
    const std::string name = key.substr(dot + 1);
    // The override changes the key it names, nothing else, also where an alias shares the value
    // or the section (`d0_m: &x 0.1` with `d1_m: *x`; `social_force: *o` with `orca: &o ...`):
    // the section and the root are made anew (WithEntry). A section written with nothing under
    // it (`comm:` and comments) is an empty one.
    const YAML::Node old = static_cast<const YAML::Node&>(root)[section];  // (const: adds nothing)
    if (old && !old.IsNull() && !old.IsMap()) {
      throw InputError(label + ": section '" + section + "' is not a mapping in " + source);
    }
    const YAML::Node keys = old && old.IsMap() ? old : YAML::Node(YAML::NodeType::Map);
    root.reset(WithEntry(root, section, WithEntry(keys, name, value)));
    overridden[key] = label;
  }

  Config c;
  Reader r(root, source, overridden);
  Visit(r, c);
  r.CheckSections();
  // A relative path is the working directory's (docs/config.md): held absolute from here on, so
  // that the run's config.yaml, written with it, reruns the run from any working directory
  // (manifest.json's `reproduce`). (Not normalised: "link/.." is the kernel's to resolve.)
  for (std::string* path : {&c.swarm.dds_profile, &c.swarm.security_dir}) {
    if (path->empty() || std::filesystem::path(*path).is_absolute()) continue;
    std::error_code ec;
    const std::filesystem::path at = std::filesystem::absolute(*path, ec);
    if (!ec) *path = at.string();
  }
  ResolveComm(c, r);
  CheckConsistency(c, r);
  CheckCommInstants(c, r);
  if (!FindPlannerAlgorithm(c.control.algorithm)) {
    throw InputError(r.Location("planner.algorithm") + ": planner.algorithm: unknown algorithm '" +
                     Cut(c.control.algorithm) + "' (one of: " + PlannerAlgorithmNames() + ")");
  }
  c.where = r.Given();
  c.source = source;
  return c;
}
}  // namespace

Config ParseConfig(const std::string& yaml_text, const std::string& source,
                   const std::vector<std::string>& overrides, const std::vector<std::string>& where) {
  return ResolveConfig(ParsedTop(yaml_text, source), source, overrides, where);
}

struct ConfigFile::Source {
  std::string path;
  std::string text;
};

ConfigFile::ConfigFile(const std::string& path) : source_(std::make_shared<const Source>(Source{path, ReadTextFile(path, "config file")})) {
  (void)ParsedTop(source_->text, path);  // (a file that is no config fails here, once)
}
ConfigFile::~ConfigFile() = default;

Config ConfigFile::Resolve(const std::vector<std::string>& overrides, const std::vector<std::string>& where) const {
  // (parsed anew each time, not shared: nodes of one document put into another's merge their
  // memories, so every resolution grew the first's, quadratically; and YAML::Clone drops the
  // marks, the lines messages name)
  return ResolveConfig(ParsedTop(source_->text, source_->path), source_->path, overrides, where);
}

std::vector<std::string> ConfigSections() {
  // (the sections an empty config visits: the loader's own list, not a copy of it)
  Config c;
  Reader r(YAML::Node(YAML::NodeType::Map), "", {});
  Visit(r, c);
  return {r.sections().begin(), r.sections().end()};
}

Scenario MakeScenarioOf(const Config& c) {
  try {
    return MakeScenario(c.scenario, c.game);
  } catch (const InputError& e) {
    const std::string what = e.what();
    const std::size_t colon = what.find(':');
    const std::string key = what.rfind("scenario.", 0) == 0 && colon != std::string::npos ? what.substr(0, colon) : "";
    auto it = c.where.find(key);
    // (a key at its default: the drone count, where it was given, is what the scenario grew by)
    if (it == c.where.end()) it = c.where.find("scenario.drones");
    if (it != c.where.end()) throw InputError(it->second + ": " + what);
    throw InputError((c.source.empty() ? std::string("the config") : c.source) + ": " + what);
  }
}

MetricsOptions MetricsOptionsOf(const Config& c) {
  MetricsOptions m = c.monitor.metrics;
  m.v0_mps = c.game.v0_mps;
  return m;
}

Config LoadConfig(const std::string& path, const std::vector<std::string>& overrides,
                  const std::vector<std::string>& where) {
  return ParseConfig(ReadTextFile(path, "config file"), path, overrides, where);
}

Config WithoutHostPaths(const Config& config) {
  Config c = config;
  c.swarm.dds_profile.clear();
  c.swarm.security_dir.clear();
  return c;
}

std::string ConfigHash(const Config& config) {
  // (what may differ between the hosts of one run: where their profile and material are, and
  // the launcher's own keys)
  Config c = WithoutHostPaths(config);
  c.swarm.domain = Config{}.swarm.domain;
  c.swarm.keep_keys = false;
  Fnv1a h;
  h.Add(DumpConfig(c));
  return h.Hex();
}

std::string DumpConfig(const Config& config) {
  Config c = config;
  Lister l;
  Visit(l, c);
  std::string out = "# Fully resolved dronegame config: every key, defaults included.\n";
  std::string section;
  for (const auto& [key, value] : l.entries) {
    const auto dot = key.find('.');
    const std::string s = key.substr(0, dot);
    if (s != section) {
      out += s + ":\n";
      section = s;
    }
    out += "  " + key.substr(dot + 1) + ": " + value + "\n";
  }
  return out;
}

std::string ConfigValue(const Config& config, const std::string& dotted_key) {
  Config c = config;
  Lister l;
  Visit(l, c);
  for (const auto& [key, value] : l.entries) {
    if (key == dotted_key) return value;
  }
  throw InputError("unknown config key '" + dotted_key + "'");
}

std::vector<std::string> ConfigKeys() {
  Config c;
  Lister l;
  Visit(l, c);
  std::vector<std::string> keys;
  for (const auto& e : l.entries) keys.push_back(e.first);
  return keys;
}

}  // namespace dronegame
