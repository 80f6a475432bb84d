#pragma once
// Strict YAML for every file we read (configs, sweeps): one document, no duplicate keys anywhere
// (YAML forbids them; yaml-cpp keeps the first silently). Private to io/.

#include <string>

#include <yaml-cpp/yaml.h>

namespace dronegame {

/// Parses `text` (named `source` in messages); InputError on a syntax error, a second document
/// or a duplicate key, with the line and column.
YAML::Node LoadStrictYaml(const std::string& text, const std::string& source);

/// A truth value written plainly: true or false, on or off, yes or no (each also Capitalised or
/// in capitals), not quoted. yaml-cpp's as<bool> also takes y and n, which a slip of a key or
/// a value makes too easily. False when `n` is no such value (*v untouched).
bool PlainTruth(const YAML::Node& n, bool* v);
/// What PlainTruth takes, for messages.
inline constexpr const char* kPlainTruths = "true or false (or on/off, yes/no)";

}  // namespace dronegame
