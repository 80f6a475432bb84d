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
/// A word for a POSIX shell: as it is when it holds only characters no shell treats specially,
/// else in single quotes (a quote inside as '\'').
std::string ShellWord(const std::string& w) {
  if (!w.empty() && w.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_-+./:=@%,") ==
                        std::string::npos) {
    return w;
  }
  std::string q = "'";
  for (char c : w) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}
/// This binary's absolute path (`reproduce` names it: a source build's is on no PATH), or
/// "dronegame" when the kernel does not say.
std::string ThisExecutable() {
  std::error_code ec;
  std::string exe = std::filesystem::read_symlink("/proc/self/exe", ec).string();
  // (a binary replaced while it runs, by a rebuild during a sweep: the kernel adds this)
  const std::string deleted = " (deleted)";
  if (exe.size() > deleted.size() && exe.compare(exe.size() - deleted.size(), deleted.size(), deleted) == 0) {
    exe.resize(exe.size() - deleted.size());
  }
  return ec || exe.empty() ? std::string("dronegame") : exe;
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
  // config.yaml holds every key resolved (overrides and defaults applied): it alone reruns it,
  // from any working directory (an absolute path; "DIR/" names DIR, so its rerun goes beside it
  // as DIR-again, not into it).
  std::filesystem::path at = std::filesystem::absolute(dir, ec).lexically_normal();
  if (ec) at = std::filesystem::path(dir).lexically_normal();
  if (!at.has_filename() && at.has_parent_path()) at = at.parent_path();
  const std::string here = at.string();
  // A sweep's run (SWEEP/runs/NNNN): beside the sweep, SWEEP-NNNN-again, since an --out inside a
  // sweep's directory is refused (its runs are the sweep's own).
  std::string rerun = here + "-again";
  if (info.mode == "sweep" && at.parent_path().filename() == "runs" && at.parent_path().has_parent_path()) {
    rerun = at.parent_path().parent_path().string() + "-" + at.filename().string() + "-again";
  }
  const std::string again = ShellWord(ThisExecutable()) + " run " + ShellWord(here + "/config.yaml") + " --out " + ShellWord(rerun) +
                            (info.mode == "distributed" ? "" : " --inprocess");
  j.Field("reproduce", again);
  j.Field("config", DumpConfig(config));
  j.EndObject();
  return j.str() + "\n";
}

void WriteManifest(const std::string& dir, const Config& config, const RunInfo& info) {
  WriteFile(dir + "/manifest.json", ManifestJson(dir, config, info));
}

}  // namespace dronegame
