#include "dronegame/dds/members.h"

#include <algorithm>

namespace dronegame::dds {

bool RunMembers::Learn(const Received<msg::Status>& s, std::string* why) {
  const std::string& name = s.data.participant();
  bool member = name == kWorldName || name == kMonitorName;
  for (int p = 0; !member && p < layout_.processes(); ++p) member = name == PlannerName(p);
  std::string refused;
  if (s.data.run() != run_) {
    // (an empty identity: a process started by hand without DRONEGAME_RUN_ID, protocol.h)
    const auto identity = [](const std::string& r) {
      return r.empty() ? std::string("no DRONEGAME_RUN_ID") : "run " + r.substr(0, 40);
    };
    refused = "status of '" + name.substr(0, 40) + "' of another run (" + identity(s.data.run()) + "; this process's: " +
              identity(run_) + ")";
  } else if (member && s.data.config() != config_) {
    // (a host started by hand from another config.yaml, or another build's: its plans would be
    // another game's, mixed in silently)
    refused = "'" + name + "' runs another config (its resolved config's hash " + s.data.config().substr(0, 16) +
              ", this process's " + config_ + "): start every process of the run from the same config.yaml and build";
  }
  if (!refused.empty()) {
    if (member && !by_name_.count(name)) refused_[name] = refused;
    if (member && !by_name_.count(name) && s.data.run() == run_) misconfigured_[name] = s.sender;
    if (why) *why = refused;
    return false;
  }
  if (!member) {
    if (why) *why = "status of '" + name.substr(0, 40) + "', no participant of this run";
    return false;
  }
  const auto it = by_name_.find(name);
  if (it != by_name_.end()) {
    if (it->second == s.sender) return true;
    if (why) *why = "a second participant (" + ToString(s.sender) + ") claims to be " + name;
    return false;
  }
  if (by_key_.count(s.sender)) {
    if (why) *why = "participant " + ToString(s.sender) + " is " + by_key_[s.sender] + ", not " + name;
    return false;
  }
  by_name_[name] = s.sender;
  by_key_[s.sender] = name;
  refused_.erase(name);  // (an earlier impostor's refusal is no longer why it is missing)
  return true;
}

std::string RunMembers::NameOf(const ParticipantKey& k) const {
  const auto it = by_key_.find(k);
  return it == by_key_.end() ? std::string() : it->second;
}

bool RunMembers::Is(const ParticipantKey& k, const std::string& name) const {
  const auto it = by_name_.find(name);
  return it != by_name_.end() && it->second == k;
}

bool RunMembers::Hosts(const ParticipantKey& k, int drone) const {
  return drone >= 0 && drone < layout_.drones && Is(k, PlannerName(layout_.process_of(drone)));
}

std::string RunMembers::Describe(const ParticipantKey& k) const {
  const std::string name = NameOf(k);
  return name.empty() ? "participant " + ToString(k) + " (no member of this run)" : name;
}

int RunMembers::MatchedMembers(const std::vector<ParticipantKey>& matched,
                               const std::vector<std::string>& names) const {
  int n = 0;
  for (const std::string& name : names) {
    const auto it = by_name_.find(name);
    if (it != by_name_.end() && std::find(matched.begin(), matched.end(), it->second) != matched.end()) ++n;
  }
  return n;
}

std::vector<ParticipantKey> RunMembers::Strangers(const std::vector<ParticipantKey>& matched) const {
  std::vector<ParticipantKey> out;
  for (const ParticipantKey& k : matched) {
    if (!by_key_.count(k)) out.push_back(k);
  }
  return out;
}

}  // namespace dronegame::dds
