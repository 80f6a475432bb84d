#pragma once
// FNV-1a over texts, as 16 hex digits: shard.json's hashes (sweep.cc) and a run's config hash
// (ConfigHash, config.h). A fingerprint for telling texts apart, not a cryptographic hash.

#include <cstdint>
#include <cstdio>
#include <string>

namespace dronegame {

class Fnv1a {
 public:
  void Add(const std::string& text) {
    for (const char ch : text) h_ = (h_ ^ static_cast<unsigned char>(ch)) * 1099511628211ULL;
  }
  std::string Hex() const {
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h_));
    return buf;
  }

 private:
  std::uint64_t h_ = 1469598103934665603ULL;
};

}  // namespace dronegame
