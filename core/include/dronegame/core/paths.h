#pragma once
// Why a path given by the user is not what it should be, in the words every message uses
// ("FILE: no such file", "DIR: not a directory"): one wording for the config, the launcher's
// profile and security material, the child processes' flags and merge's shard directories.

#include <filesystem>
#include <string>

namespace dronegame {

/// "" when `path` is a regular file, else ": no such file", ": is a directory" or ": not a regular file".
inline std::string NotAFile(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_regular_file(path, ec)) return "";
  if (std::filesystem::is_directory(path, ec)) return ": is a directory";
  return std::filesystem::exists(path, ec) ? ": not a regular file" : ": no such file";
}

/// "" when `path` is a directory, else ": no such directory" or ": not a directory".
inline std::string NotADirectory(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return "";
  return std::filesystem::exists(path, ec) ? ": not a directory" : ": no such directory";
}

}  // namespace dronegame
