#include "dronegame/io/manifest.h"

#include <ctime>
#include <filesystem>

#include "dronegame/io/json.h"
#include "dronegame/io/run_output.h"
#include "dronegame/io/version.h"

namespace dronegame {

namespace {
std::string UtcNow() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}
}  // namespace

std::string ManifestJson(const std::string& dir, const Config& config, const RunInfo& info) {
  JsonWriter j;
  j.BeginObject();
  j.Field("dronegame_version", Version());
  j.Field("git_commit", GitCommit());
  j.Field("created_utc", UtcNow());
  j.BeginArray("command_line");
  for (const std::string& a : info.command) j.Value(a);
  j.EndArray();
  std::error_code ec;
  j.Field("working_directory", std::filesystem::current_path(ec).string());
  j.Field("mode", info.mode);
  j.Field("scenario", ToString(config.scenario.kind));
  j.Field("seed", std::to_string(config.scenario.seed));
  j.Field("config_file", "config.yaml");
  // config.yaml holds every key resolved (overrides and defaults applied): it alone reruns it.
  const std::string again = std::string("dronegame run ") + dir + "/config.yaml --out " + dir +
                            "-again" + (info.mode == "distributed" ? "" : " --inprocess");
  j.Field("reproduce", again);
  j.Field("config", DumpConfig(config));
  j.EndObject();
  return j.str() + "\n";
}

void WriteManifest(const std::string& dir, const Config& config, const RunInfo& info) {
  WriteFile(dir + "/manifest.json", ManifestJson(dir, config, info));
}

}  // namespace dronegame
