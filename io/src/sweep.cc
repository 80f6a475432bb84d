#include "dronegame/io/sweep.h"

#include "dronegame/io/fnv1a.h"

#include "yaml_strict.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "dronegame/core/error.h"
#include "dronegame/core/paths.h"
#include "dronegame/core/metrics.h"
#include "dronegame/core/simulation.h"
#include "dronegame/io/json.h"
#include "dronegame/io/manifest.h"
#include "dronegame/io/run_output.h"
#include "dronegame/io/version.h"

namespace dronegame {

namespace fs = std::filesystem;

namespace {

std::string At(const std::string& file, const YAML::Node& n) {
  const YAML::Mark m = n.Mark();
  return m.is_null() ? file : file + ":" + std::to_string(m.line + 1);
}

/// A scalar of the sweep file as the value of a --set: one written quoted (or as a | or > block)
/// as a quoted text, so that the run's config reads the text it is (`"group=1: loss=0.3"` bare
/// would be a mapping, and ` #` would start a comment); a plain one as written, so that a
/// number stays a number.
std::string SetValue(const YAML::Node& v) { return v.Tag() == "!" ? QuotedYaml(v.Scalar()) : v.Scalar(); }

/// Whether `key` is a config key (section.key).
bool IsConfigKey(const std::string& key) {
  static const std::set<std::string> known = [] {
    const auto keys = ConfigKeys();
    return std::set<std::string>(keys.begin(), keys.end());
  }();
  return known.count(key) > 0;
}

/// How a case's overrides are told apart in SweepSpec::written_at (a case name holds no NUL).
std::string CaseKey(const std::string& name) { return name.empty() ? std::string() : name + '\0'; }

/// A mapping of key: value overrides (`set`, one case) as --set texts; `what` names it;
/// written_at gets where each is written, under written_as + the text.
std::vector<std::string> ReadSets(const YAML::Node& n, const std::string& file, const std::string& what,
                                  std::map<std::string, std::string>* written_at, const std::string& written_as = "") {
  std::vector<std::string> sets;
  for (auto kv = n.begin(); kv != n.end(); ++kv) {
    const std::string key = kv->first.Scalar();
    if (!IsConfigKey(key)) throw InputError(At(file, kv->first) + ": " + what + ": unknown config key '" + key + "'");
    if (!kv->second.IsScalar()) throw InputError(At(file, kv->second) + ": " + what + "." + key + ": expected a scalar");
    sets.push_back(key + "=" + SetValue(kv->second));
    written_at->emplace(written_as + sets.back(), At(file, kv->second));
  }
  return sets;
}

std::vector<std::pair<std::string, std::vector<std::string>>> ReadAxes(const YAML::Node& n,
                                                                      const std::string& file,
                                                                      const char* what,
                                                                      std::map<std::string, std::string>* written_at) {
  std::vector<std::pair<std::string, std::vector<std::string>>> axes;
  if (!n) return axes;
  if (!n.IsMap()) throw InputError(At(file, n) + ": " + what + ": expected key: [values]");
  if (n.size() == 0) throw InputError(At(file, n) + ": " + what + ": no keys (expected key: [values]; leave it out for none)");
  for (auto it = n.begin(); it != n.end(); ++it) {
    const std::string key = it->first.Scalar();
    if (!IsConfigKey(key)) {
      throw InputError(At(file, it->first) + ": " + what + ": unknown config key '" + key + "'");
    }
    if (!it->second.IsSequence() || it->second.size() == 0) {
      throw InputError(At(file, it->second) + ": " + what + "." + key +
                       ": expected a non-empty list of values");
    }
    std::vector<std::string> values;
    for (const auto& v : it->second) {
      if (!v.IsScalar()) throw InputError(At(file, v) + ": " + what + "." + key + ": expected scalars");
      values.push_back(SetValue(v));
      written_at->emplace(key + "=" + values.back(), At(file, v));
    }
    axes.emplace_back(key, values);
  }
  return axes;
}

/// Counted before anything is built (grid product x one-at-a-time values x seeds): more than
/// kMaxSweepRuns is refused.
void CheckSweepSize(const SweepSpec& spec) {
  double count = std::max<double>(1.0, static_cast<double>(spec.cases.size()));
  for (const auto& [key, values] : spec.grid) count *= static_cast<double>(values.size());
  double singles_count = 0.0;
  for (const auto& [key, values] : spec.vary) singles_count += static_cast<double>(values.size());
  count *= std::max(1.0, singles_count) * std::max<double>(1.0, static_cast<double>(spec.seeds.size()));
  if (count > kMaxSweepRuns) {
    throw InputError(spec.source + ": the sweep has " + FormatDouble(count) + " runs (grid x vary x seeds), at most " +
                     FormatDouble(kMaxSweepRuns) + "; split it (docs/config.md, Sweeps)");
  }
}

}  // namespace

SweepSpec LoadSweep(const std::string& path) {
  const std::string text = ReadTextFile(path, "sweep file");
  const YAML::Node root = LoadStrictYaml(text, path);
  if (!root.IsMap()) throw InputError(path + ": expected a mapping at the top");
  const std::set<std::string> top(kSweepFileKeys.begin(), kSweepFileKeys.end());
  for (auto it = root.begin(); it != root.end(); ++it) {
    if (!top.count(it->first.Scalar())) {
      const std::string& k = it->first.Scalar();
      const std::vector<std::string> sections = ConfigSections();
      const bool config = std::count(sections.begin(), sections.end(), k) > 0;
      std::string known;
      for (const std::string& t : kSweepFileKeys) known += (known.empty() ? "" : ", ") + t;
      throw InputError(At(path, it->first) + ": unknown key '" + k + "' (known: " + known + ")" +
                       (config ? "; this looks like a run's config: dronegame run " + path +
                                     " (a sweep names it as its base)" : ""));
    }
  }
  SweepSpec s;
  s.source = path;
  {
    // The text's hash: which sweep file a shard came from (shard.json).
    Fnv1a h;
    h.Add(text);
    s.hash = h.Hex();
  }
  if (!root["base"] || !root["base"].IsScalar()) throw InputError(path + ": base: required, the base config");
  s.base = (fs::path(path).parent_path() / root["base"].Scalar()).lexically_normal().string();
  if (root["seeds"]) {
    if (!root["seeds"].IsSequence() || root["seeds"].size() == 0) {
      throw InputError(At(path, root["seeds"]) + ": seeds: expected a non-empty list");
    }
    std::set<unsigned long long> seen;
    for (const auto& v : root["seeds"]) {
      const std::string t = v.IsScalar() ? v.Scalar() : "";
      if (v.IsScalar() && v.Tag() == "!") {
        // (as scenario.seed refuses it: a quoted number is text)
        throw InputError(At(path, v) + ": seeds: expected whole numbers >= 0, got the quoted text \"" + t.substr(0, 40) + "\"");
      }
      if (t.empty() || t.find_first_not_of("0123456789") != std::string::npos || t.size() > 19) {
        throw InputError(At(path, v) + ": seeds: expected whole numbers >= 0, got '" + t + "'");
      }
      const unsigned long long seed = std::stoull(t);
      if (!seen.insert(seed).second) {
        throw InputError(At(path, v) + ": seeds: " + t + " is listed twice (its runs would be the same runs)");
      }
      s.seeds.push_back(seed);
    }
  }
  if (root["set"]) {
    if (!root["set"].IsMap()) throw InputError(At(path, root["set"]) + ": set: expected key: value");
    s.set = ReadSets(root["set"], path, "set", &s.written_at);
  }
  s.vary = ReadAxes(root["vary"], path, "vary", &s.written_at);
  if (const YAML::Node cases = root["cases"]) {
    if (!cases.IsMap() || cases.size() == 0) throw InputError(At(path, cases) + ": cases: expected name: {key: value, ...}");
    for (auto it = cases.begin(); it != cases.end(); ++it) {
      const std::string name = it->first.Scalar();
      if (name.empty() || name.find_first_of(",\n\"") != std::string::npos) {
        throw InputError(At(path, it->first) + ": cases: a name without commas or quotes, got '" + name.substr(0, 40) + "'");
      }
      if (!it->second.IsMap()) throw InputError(At(path, it->second) + ": cases." + name + ": expected key: value");
      // (keyed by the case too: the cases may all give the same key=value, each on its line)
      s.cases.emplace_back(name, ReadSets(it->second, path, "cases." + name, &s.written_at, CaseKey(name)));
    }
  }
  s.grid = ReadAxes(root["grid"], path, "grid", &s.written_at);
  // A key is given in one place only (set, grid, vary, or the cases, which may all give it):
  // else one place would silently override the other.
  {
    std::map<std::string, std::string> given;  // key -> where
    const auto give = [&](const std::string& key, const std::string& where) {
      const auto [at, fresh] = given.emplace(key, where);
      if (!fresh && !(at->second == "cases" && where == "cases")) {
        throw InputError(path + ": " + key + " is given in " + at->second + " and in " + where +
                         " (one would override the other: give it in one place)");
      }
    };
    for (const std::string& kv : s.set) give(kv.substr(0, kv.find('=')), "set");
    for (const auto& [name, sets] : s.cases) {
      for (const std::string& kv : sets) give(kv.substr(0, kv.find('=')), "cases");
    }
    for (const auto& [key, values] : s.grid) give(key, "grid");
    for (const auto& [key, values] : s.vary) give(key, "vary");
    if (!s.seeds.empty()) give("scenario.seed", "seeds");
  }
  // (its size first: the check below loads the base config once per axis value, 52 s for a
  // vary axis of 120,000 values before the refusal)
  CheckSweepSize(s);
  // No axis holds one value twice, as the config reads it (5 and 5.0 for a number, yes and true,
  // 0x10 and 16): each value resolved against the base and `set`; one the config refuses alone
  // is compared as written (ExpandSweep names its error).
  for (const auto* axes : {&s.grid, &s.vary}) {
    const char* what = axes == &s.grid ? "grid" : "vary";
    for (const auto& [key, values] : *axes) {
      std::map<std::string, std::string> seen;  // resolved -> as written
      for (const std::string& v : values) {
        std::string resolved;
        try {
          std::vector<std::string> sets = s.set;
          sets.push_back(key + "=" + v);
          resolved = "=" + ConfigValue(LoadConfig(s.base, sets), key);
        } catch (const InputError&) {
          resolved = "text " + v;
        }
        const auto [at, fresh] = seen.emplace(resolved, v);
        if (!fresh) {
          throw InputError(path + ": " + what + "." + key + ": the value '" + v.substr(0, 40) + "' is listed twice" +
                           (at->second == v ? "" : " (as '" + at->second.substr(0, 40) + "')") +
                           " (its runs would be the same runs)");
        }
      }
    }
  }
  if (root["keep_runs"] && !PlainTruth(root["keep_runs"], &s.keep_runs)) {
    const YAML::Node& k = root["keep_runs"];
    throw InputError(At(path, k) + ": keep_runs: expected " + kPlainTruths + ", got " +
                     (k.Tag() == "!" ? "the quoted text '" + k.Scalar() + "' (write it without quotes)"
                                     : "'" + (k.IsScalar() ? k.Scalar() : std::string("a structure")) + "'"));
  }
  return s;
}

std::vector<SweepRun> ExpandSweep(const SweepSpec& spec) {
  CheckSweepSize(spec);
  // The grid's full product...
  std::vector<std::vector<std::string>> points = {{}};
  for (const auto& [key, values] : spec.grid) {
    std::vector<std::vector<std::string>> next;
    for (const auto& p : points) {
      for (const auto& v : values) {
        auto q = p;
        q.push_back(key + "=" + v);
        next.push_back(q);
      }
    }
    points = next;
  }
  // ... crossed with the one-at-a-time list (or the base alone).
  std::vector<std::vector<std::string>> singles;
  for (const auto& [key, values] : spec.vary) {
    for (const auto& v : values) singles.push_back({key + "=" + v});
  }
  if (singles.empty()) singles.push_back({});
  std::vector<std::uint64_t> seeds = spec.seeds;
  const bool own_seed = seeds.empty();
  std::vector<std::pair<std::string, std::vector<std::string>>> cases = spec.cases;
  if (cases.empty()) cases.push_back({});
  std::vector<SweepRun> runs;
  const ConfigFile base = [&] {
    try {
      return ConfigFile(spec.base);
    } catch (const InputError& e) {
      throw InputError(spec.source + ": base: " + e.what());
    }
  }();
  // Runs whose scenario overrides (and game.v0_mps's, the one game key MakeScenario reads) are
  // the same make the same scenario: checked once.
  std::set<std::vector<std::string>> scenarios_made;
  for (const auto& [case_name, case_sets] : cases)
  for (const auto& p : points) {
    for (const auto& one : singles) {
      for (std::size_t si = 0; si < std::max<std::size_t>(1, seeds.size()); ++si) {
        SweepRun r;
        r.case_name = case_name;
        r.overrides = spec.set;
        r.overrides.insert(r.overrides.end(), case_sets.begin(), case_sets.end());
        r.overrides.insert(r.overrides.end(), p.begin(), p.end());
        r.overrides.insert(r.overrides.end(), one.begin(), one.end());
        if (!own_seed) r.overrides.push_back("scenario.seed=" + std::to_string(seeds[si]));
        // Each value named in messages where the sweep file writes it (file:line and the
        // key=value; a case's under its own line), not as the --set it becomes.
        std::vector<std::string> where;
        for (const std::string& o : r.overrides) {
          auto at = spec.written_at.find(CaseKey(r.case_name) + o);
          if (at == spec.written_at.end()) at = spec.written_at.find(o);
          where.push_back(at == spec.written_at.end() ? std::string() : at->second + " (" + o + ")");
        }
        try {
          r.config = base.Resolve(r.overrides, where);
          std::vector<std::string> shaping;  // (the overrides of what MakeScenario reads)
          for (const std::string& o : r.overrides) {
            if (o.rfind("scenario.", 0) == 0 || o.rfind("game.v0_mps=", 0) == 0) shaping.push_back(o);
          }
          if (!scenarios_made.count(shaping)) {
            (void)MakeScenarioOf(r.config);  // fails here, not in a worker
            scenarios_made.insert(std::move(shaping));
          }
        } catch (const InputError& e) {
          throw InputError(spec.source + ": run " + std::to_string(runs.size()) + ": " + e.what());
        }
        r.seed = r.config.scenario.seed;
        runs.push_back(std::move(r));
      }
    }
  }
  return runs;
}

Shard ParseShard(const std::string& text) {
  const auto slash = text.find('/');
  auto number = [&](const std::string& t) {
    if (t.empty() || t.size() > 6 || t.find_first_not_of("0123456789") != std::string::npos) return -1;
    return std::stoi(t);
  };
  const int k = slash == std::string::npos ? -1 : number(text.substr(0, slash));
  const int n = slash == std::string::npos ? -1 : number(text.substr(slash + 1));
  if (k < 1 || n < 1 || k > n || n > 100000) {
    throw InputError("--shard expects K/N with 1 <= K <= N <= 100000, got '" + text.substr(0, 20) + "'");
  }
  return {k, n};
}

namespace {
/// shard.json's fields (as RunSweep writes them).
struct ShardInfo {
  long long k = 0, n = 0, runs = 0;
  std::string sweep;    // the hash of the sweep file's text
  std::string configs;  // the hash of every run's resolved config (ConfigsHash)
  std::string build;    // the build that ran it (ThisBuild; "" in a shard of an older dronegame)
};

/// This binary's identity in shard.json: its version and git commit.
std::string ThisBuild() { return std::string(Version()) + " " + GitCommit(); }

std::string ShardJson(const ShardInfo& s, const std::string& extra = "") {
  return "{\"k\": " + std::to_string(s.k) + ", \"n\": " + std::to_string(s.n) + ", \"runs\": " +
         std::to_string(s.runs) + ", \"sweep\": \"" + s.sweep + "\", \"configs\": \"" + s.configs +
         "\", \"build\": \"" + s.build + "\"" + extra + "}\n";
}

/// A build named in a message: "" (not recorded) said so.
std::string BuildName(const std::string& build) {
  return build.empty() ? "a dronegame that did not record its build" : "dronegame " + build;
}
/// The fields of a table.csv line, split at commas outside double quotes (a swept text value is
/// quoted as ConfigValue quotes it, \" inside), each as written.
std::vector<std::string> SplitFields(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    if (quoted && line[i] == '\\' && i + 1 < line.size()) {
      fields.back() += line.substr(i++, 2);
    } else if (!quoted && line[i] == ',') {
      fields.emplace_back();
    } else {
      if (line[i] == '"') quoted = !quoted;
      fields.back() += line[i];
    }
  }
  return fields;
}

/// FNV-1a of what a sweep's directory holds for each run: its case name and resolved config
/// (DumpConfig), in run order, and whether the runs keep their trajectories (keep_runs): the
/// same for every shard of one sweep, and another as soon as one run's row or files would
/// differ (a renamed case merged two names for one case; keep_runs changed on a resume left
/// half the runs without trajectories).
std::string ConfigsHash(const std::vector<SweepRun>& runs, bool keep_runs) {
  Fnv1a h;
  h.Add(keep_runs ? std::string("keep_runs\n") : std::string("no keep_runs\n"));
  // (a run's profile and security material are where its host has them: shards of one sweep run
  // from other checkouts or hosts, and a resume from another working directory, still agree)
  for (const SweepRun& r : runs) h.Add(r.case_name + '\0' + DumpConfig(WithoutHostPaths(r.config)) + '\0');
  return h.Hex();
}

ShardInfo ReadShardInfo(const std::string& dir) {
  if (const std::string why = NotADirectory(dir); !why.empty()) {
    throw InputError(dir + why + " (merge expects the directories of a sweep's shards)");
  }
  const std::string path = dir + "/shard.json";
  if (!fs::exists(path)) throw InputError(dir + ": no shard.json (not the output of dronegame sweep)");
  const std::string t = ReadTextFile(path, "shard.json");
  auto field = [&](const char* key, bool required = true) -> std::string {
    const std::string k = std::string("\"") + key + "\": ";
    const auto at = t.find(k);
    if (at == std::string::npos) {
      if (!required) return "";
      throw InputError(path + ": no " + key);
    }
    const auto from = at + k.size();
    const auto to = t.find_first_of(",}", from);
    std::string v = t.substr(from, to - from);
    if (!v.empty() && v.front() == '"') v = v.substr(1, v.size() - 2);
    return v;
  };
  auto number = [&](const char* key) {
    const std::string k = std::string("\"") + key + "\": ";
    const std::string v = field(key);
    const bool quoted = t.compare(t.find(k) + k.size(), 1, "\"") == 0;  // "2": text, no count
    if (quoted || v.empty() || v.size() > 9 || v.find_first_not_of("0123456789") != std::string::npos) {
      throw InputError(path + ": " + key + " is no count");
    }
    return std::stoll(v);
  };
  if (t.find("\"configs\": ") == std::string::npos) {
    throw InputError(path + ": no configs hash (a shard of an older dronegame, which named its sweep by the "
                            "sweep file's text only): run the shard again");
  }
  const ShardInfo info{number("k"), number("n"), number("runs"), field("sweep", false), field("configs"),
                       field("build", false)};
  if (info.n < 1 || info.k < 1 || info.k > info.n) {
    throw InputError(path + ": shard " + std::to_string(info.k) + " of " + std::to_string(info.n) +
                     " (K/N with 1 <= K <= N)");
  }
  return info;
}

/// A resumed sweep's run kept as it is: its row.csv (written once it completed) when that is
/// the row of this run (`start`: its number, case, axes and seed) and its summary.json says
/// complete, under `header` (the table's: the same columns by name; a build that changed a
/// figure's definition under the same name is not told apart); else "" (it runs again).
std::string KeptRow(const std::string& dir, const std::string& start, const std::string& header) {
  std::ifstream row(dir + "/row.csv");
  std::string head, line, rest;
  if (!row || !std::getline(row, head) || !std::getline(row, line) || std::getline(row, rest)) return "";
  // (this run's, under this build's columns: another build's figures are run again)
  if (head != header || line.rfind(start + ",true,", 0) != 0 || SplitFields(line).size() != SplitFields(header).size()) {
    return "";
  }
  std::ifstream summary(dir + "/summary.json");
  const std::string text((std::istreambuf_iterator<char>(summary)), std::istreambuf_iterator<char>());
  if (text.find("\"complete\": true") == std::string::npos || text.find("\"checkpoint\": false") == std::string::npos) {
    return "";
  }
  return line;
}
}  // namespace

MergedTable MergeSweepTables(const std::vector<std::string>& shard_dirs) {
  if (shard_dirs.empty()) throw InputError("merge: no shard directories");
  // Every shard of one sweep, each once.
  std::vector<ShardInfo> infos;
  for (const std::string& d : shard_dirs) infos.push_back(ReadShardInfo(d));
  const ShardInfo& first = infos.front();
  std::set<long long> ks;
  for (std::size_t q = 0; q < shard_dirs.size(); ++q) {
    const std::string& d = shard_dirs[q];
    const ShardInfo& s = infos[q];
    if (s.runs != first.runs || s.configs != first.configs) {
      const std::string why = s.runs != first.runs ? std::to_string(s.runs) + " runs, not " + std::to_string(first.runs)
                                                   : "other runs (their resolved configs, case names or keep_runs differ: another sweep file, or its base config changed between the shards)";
      throw InputError(d + ": a shard of another sweep than " + shard_dirs.front() + ": " + why);
    }
    if (s.n != first.n) {
      throw InputError(d + ": shard " + std::to_string(s.k) + "/" + std::to_string(s.n) + " of the sweep " +
                       shard_dirs.front() + " is shard " + std::to_string(first.k) + "/" + std::to_string(first.n) +
                       " of: the same sweep split otherwise (merge the N shards of one split)");
    }
    // (one table, one build's figures: a build that changed a figure's definition under the same
    // name, or fixed a solver, would be merged unseen beside the other's rows)
    if (s.build != first.build) {
      throw InputError(d + ": made by " + BuildName(s.build) + ", " + shard_dirs.front() + " by " +
                       BuildName(first.build) + ": a merged table holds one build's runs (run the shards of "
                       "one build again with it)");
    }
    if (!ks.insert(s.k).second) throw InputError(d + ": shard " + std::to_string(s.k) + " is there twice");
  }
  if (static_cast<long long>(ks.size()) != first.n) {
    std::string missing;
    for (long long k = 1; k <= first.n && missing.size() < 60; ++k) {
      if (!ks.count(k)) missing += (missing.empty() ? "" : ", ") + std::to_string(k) + "/" + std::to_string(first.n);
    }
    throw InputError("merge: " + std::to_string(ks.size()) + " of the " + std::to_string(first.n) +
                     " shards (missing: " + missing + ")");
  }
  std::string header;
  std::map<long long, std::string> rows;
  std::map<long long, std::string> shard_of;  // each run's shard directory
  for (std::size_t q = 0; q < shard_dirs.size(); ++q) {
    const std::string& d = shard_dirs[q];
    const ShardInfo& s = infos[q];
    const std::string path = d + "/table.csv";
    // (shard.json is written as a shard starts, its table as it ends: a shard without one is
    // still running, or was killed)
    if (!fs::exists(path)) {
      throw InputError(d + ": no table.csv: the " + (s.n > 1 ? "shard" : "sweep") +
                       " is still running, or was killed (SIGKILL, a node lost): resume it (dronegame sweep ... " +
                       (s.n > 1 ? "--shard " + std::to_string(s.k) + "/" + std::to_string(s.n) + " " : "") +
                       "--resume), then merge");
    }
    const std::string text = ReadTextFile(path, "shard's table.csv");
    // (written whole, each line ending in a newline: a table without its last is cut short)
    if (!text.empty() && text.back() != '\n') throw InputError(path + ": does not end with a newline (a table cut short?)");
    std::istringstream in(text);
    std::string h;
    if (!std::getline(in, h)) throw InputError(path + ": empty");
    if (header.empty()) header = h;
    if (h != header) throw InputError(path + ": another sweep's header (not a shard of the same sweep)");
    const std::size_t fields = SplitFields(header).size();
    int number = 1;
    for (std::string line; std::getline(in, line);) {
      ++number;
      if (line.empty()) continue;
      const std::string at = path + ":" + std::to_string(number);
      // (a table cut short, by a shard killed while writing it or a partial copy)
      if (const std::size_t n = SplitFields(line).size(); n != fields) {
        throw InputError(at + ": " + std::to_string(n) + " fields where the header has " + std::to_string(fields) +
                         " (a table cut short?)");
      }
      const std::string id = line.substr(0, line.find(','));
      if (id.empty() || id.size() > 9 || id.find_first_not_of("0123456789") != std::string::npos) {
        throw InputError(at + ": a row without a run number");
      }
      const long long run = std::stoll(id);
      if (run % s.n != s.k - 1) {
        throw InputError(at + ": run " + id + " is not one of shard " + std::to_string(s.k) + "/" +
                         std::to_string(s.n) + "'s runs");
      }
      if (!rows.emplace(run, line).second) throw InputError(at + ": run " + id + " is in two shards");
      shard_of[run] = d;
    }
  }
  // The header's `complete` column: which runs did not complete (an interrupted shard's).
  const std::vector<std::string> names = SplitFields(header);
  const auto complete_column = std::find(names.begin(), names.end(), "complete") - names.begin();
  long long expect = 0;
  for (const auto& [run, line] : rows) {
    if (run != expect) throw InputError("merge: run " + std::to_string(expect) + " is in no shard");
    ++expect;
  }
  if (expect != first.runs) throw InputError("merge: run " + std::to_string(expect) + " is in no shard");
  MergedTable m;
  // (the merged directory is a sweep of one shard: a run or sweep into it is refused as into any
  // sweep's, and `sweep --resume` without --shard continues it)
  m.shard_json = ShardJson({1, 1, first.runs, first.sweep, first.configs, first.build},
                           ", \"merged_from\": " + std::to_string(shard_dirs.size()));
  m.table = header + "\n";
  for (const auto& [run, line] : rows) {
    m.table += line + "\n";
    if (complete_column < static_cast<long>(names.size()) && SplitFields(line)[complete_column] == "false") {
      ++m.incomplete;
      if (std::find(m.incomplete_shards.begin(), m.incomplete_shards.end(), shard_of[run]) == m.incomplete_shards.end()) {
        m.incomplete_shards.push_back(shard_of[run]);
      }
    }
    m.run_dirs.push_back(shard_of[run] + "/runs/" + line.substr(0, line.find(',')));
  }
  return m;
}

namespace {
/// CheckSweepResume with the runs' ConfigsHash given (RunSweep has it for its own shard.json).
void CheckResume(const std::string& configs, std::size_t runs, const std::string& out_dir, const Shard& shard) {
  if (!fs::exists(out_dir + "/shard.json")) {
    throw InputError(out_dir + ": no shard.json: not a sweep's directory, or one made by an older dronegame; "
                     "nothing to resume (run the sweep with --replace)");
  }
  const ShardInfo was = ReadShardInfo(out_dir);
  if (was.configs != configs || was.runs != static_cast<long long>(runs)) {
    throw InputError(out_dir + ": holds another sweep (its runs' configs, case names or keep_runs differ: a changed "
                     "sweep file or base config); --resume continues only the same sweep (--replace starts it anew)");
  }
  if (was.k != shard.k || was.n != shard.n) {
    throw InputError(out_dir + ": holds shard " + std::to_string(was.k) + "/" + std::to_string(was.n) +
                     " of this sweep, not " + std::to_string(shard.k) + "/" + std::to_string(shard.n));
  }
  // (the runs kept and the runs made anew would be two builds' in one table)
  if (was.build != ThisBuild()) {
    throw InputError(out_dir + ": its runs were made by " + BuildName(was.build) + ", this is dronegame " +
                     ThisBuild() + ": a resumed sweep's table would hold two builds' runs (resume it with that "
                     "build, or --replace starts it anew)");
  }
}
}  // namespace

std::string CheckSweepResume(const SweepSpec& spec, const std::vector<SweepRun>& runs, const std::string& out_dir,
                             const Shard& shard) {
  std::string configs = ConfigsHash(runs, spec.keep_runs);
  CheckResume(configs, runs.size(), out_dir, shard);
  return configs;
}

int RunSweep(const SweepSpec& spec, const std::vector<SweepRun>& runs, const std::string& out_dir,
             int jobs, const std::vector<std::string>& command, const Shard& shard,
             const std::atomic<bool>* stop, bool resume, const std::string& configs_hash) {
  // Who this shard is, for dronegame merge and for --resume: written first (a sweep killed
  // before its table can be resumed).
  // (configs: which runs, whatever the sweep file's words: a base config changed between two
  // shards is another sweep, a comment added to the sweep file is not)
  // (a DumpConfig a run: once, here or in the caller's CheckSweepResume)
  const std::string configs = configs_hash.empty() ? ConfigsHash(runs, spec.keep_runs) : configs_hash;
  const std::string shard_json =
      ShardJson({shard.k, shard.n, static_cast<long long>(runs.size()), spec.hash, configs, ThisBuild()});
  if (resume) {
    CheckResume(configs, runs.size(), out_dir, shard);
    // (the earlier attempt's table is stale from here on: merged after a resume killed in turn,
    // it would pair its rows with run directories that completed since)
    std::error_code ec;
    fs::remove(out_dir + "/table.csv", ec);
  }
  WriteFile(out_dir + "/shard.json", shard_json);
  MakeOutputSubdirectory(out_dir + "/runs");
  std::vector<std::string> rows(runs.size());
  std::vector<char> complete(runs.size(), 0);
  std::atomic<std::size_t> next{0};
  std::mutex print;
  std::vector<std::string> axes;
  for (const auto& [k, v] : spec.grid) axes.push_back(k);
  for (const auto& [k, v] : spec.vary) axes.push_back(k);
  const std::size_t held = shard.Count(runs.size());
  std::size_t done = 0;  // the shard's runs ended so far
  const auto stopped = [stop] { return stop && stop->load(); };
  // A run's number as its directory and row name it, and its row up to its figures: number,
  // case, axes, seed.
  const auto run_name = [](std::size_t i) {
    char name[32];
    std::snprintf(name, sizeof name, "%04zu", i);
    return std::string(name);
  };
  const auto row_start = [&](std::size_t i) {
    std::ostringstream row;
    row << run_name(i);
    if (!spec.cases.empty()) row << "," << runs[i].case_name;
    for (const auto& k : axes) row << "," << ConfigValue(runs[i].config, k);
    row << "," << runs[i].seed;
    return row.str();
  };

  // The table's header: number, case, axes, seed, complete, the figures (a run's row.csv has it
  // too, and --resume keeps a row only under this build's header).
  std::string header = spec.cases.empty() ? "run" : "run,case";
  for (const auto& k : axes) header += "," + k;
  header += ",seed,complete";
  const Scenario no_drones;
  const std::vector<Figure> names = RunFigures({}, RunMetrics(no_drones));
  for (const Figure& f : names) header += "," + f.name;
  std::string error;
  bool output_failed = false;  // a full disk is exit 5, not bad input
  auto worker = [&] {
    for (std::size_t i = next++; i < runs.size(); i = next++) try {
      if (!shard.Holds(i)) continue;
      const SweepRun& run = runs[i];
      const std::string name = run_name(i);
      const std::string dir = out_dir + "/runs/" + name;
      if (resume) {
        // Kept when it completed: its row (written last, only then) and its summary say so.
        const std::string kept = KeptRow(dir, row_start(i), header);
        if (!kept.empty()) {
          rows[i] = kept;
          complete[i] = 1;
          std::lock_guard<std::mutex> lock(print);
          ++done;
          std::printf("sweep: run %s kept, it completed before (%zu/%zu)\n", name.c_str(), done, held);
          std::fflush(stdout);
          continue;
        }
      }
      if (stopped()) continue;  // (a signal: no run is begun after it; a completed one is still kept, above)
      std::error_code ec;
      fs::remove_all(dir, ec);  // (a resumed sweep's unfinished run: it runs anew; else there is none)
      if (ec) ThrowFileError(dir + ": cannot remove the unfinished run (" + ec.message() + ")", ec.value(), false);
      const Scenario scenario = MakeScenario(run.config.scenario, run.config.game);
      RunMetrics metrics = MakeRunMetrics(run.config, scenario);
      RunWriter writer(dir, run.config, scenario, metrics, "inprocess", spec.keep_runs);
      WriteManifest(dir, run.config, {"sweep", command});
      const RunResult result = RunInProcess(scenario, run.config.game, run.config.solver,
                                            run.config.control, run.config.sim, &metrics,
                                            &writer, stop, run.config.comm);
      writer.Finish(result);
      std::ostringstream row;
      row << row_start(i) << "," << (result.complete ? "true" : "false");
      for (const Figure& f : RunFigures(result, metrics)) {
        row << "," << (std::isfinite(f.value) ? FormatDouble(f.value) : std::string());
      }
      rows[i] = row.str();
      complete[i] = result.complete;
      if (result.complete) WriteFile(dir + "/row.csv", header + "\n" + rows[i] + "\n");  // (what --resume keeps)
      std::lock_guard<std::mutex> lock(print);
      ++done;
      if (result.complete) {
        std::printf("sweep: run %s done (%zu/%zu): min_distance_m=%.4g\n", name.c_str(), done, held,
                    metrics.min_distance_m());
      } else {
        std::printf("sweep: run %s %s after %.1f s simulated (%zu/%zu)\n", name.c_str(),
                    stopped() ? "interrupted" : "incomplete", result.sim_time_s, done, held);
      }
      std::fflush(stdout);
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(print);
      if (error.empty()) {
        error = e.what();
        output_failed = dynamic_cast<const OutputError*>(&e) != nullptr;
      }
      next = runs.size();
    }
  };
  std::vector<std::thread> threads;
  for (int t = 0; t < std::max(1, jobs); ++t) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  if (!error.empty()) {
    if (output_failed) throw OutputError(error);
    throw InputError(error);
  }

  std::string table = header + "\n";
  const std::size_t figures = names.size();
  int incomplete = 0;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (!shard.Holds(i)) continue;
    // A run a signal kept from starting: its row with complete = false and no figures.
    if (rows[i].empty()) rows[i] = row_start(i) + ",false" + std::string(figures, ',');
    table += rows[i] + "\n";
    incomplete += complete[i] ? 0 : 1;
  }
  WriteFile(out_dir + "/table.csv", table);
  return incomplete;
}

}  // namespace dronegame
