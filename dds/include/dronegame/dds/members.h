#pragma once
// Who is in the run: the participants of this run (its identity, from the launcher) by name (the world, the monitor, planner-0 ..
// planner-(P-1)), each bound to the DDS participant that announced it first on the Status topic.
// A sample counts only when its writer's participant is bound to the member that may send it
// (the world for negotiations and frames, the hosting planner process for a drone's trajectories
// and commands); anything else is a foreign or misdirected sample, dropped and counted.

#include <cstdio>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "dronegame/dds/node.h"
#include "dronegame/dds/protocol.h"

namespace dronegame::dds {

class RunMembers {
 public:
  /// The members of run `run` (ChildArgs::run; statuses of other runs are refused), each with the
  /// config whose ConfigHash is `config` (a member that runs another is refused).
  RunMembers(const Layout& layout, std::string run, std::string config)
      : layout_(layout), run_(std::move(run)), config_(std::move(config)) {}
  const std::string& run() const { return run_; }
  const std::string& config() const { return config_; }
  /// Why a Status claiming to be member `name` was refused (another run's, another config's), or
  /// "" (always once `name` is bound): the readiness barrier's failure names it for a member it
  /// never bound.
  std::string Refused(const std::string& name) const {
    const auto it = refused_.find(name);
    return it == refused_.end() ? std::string() : it->second;
  }
  /// Learns from a Status sample. False (with the reason) for a name the run does not have, or a
  /// name already bound to another participant.
  bool Learn(const Received<msg::Status>& s, std::string* why);
  bool Knows(const std::string& name) const { return by_name_.count(name) > 0; }
  /// The participant whose Status of this run named `name` was refused for another config (none
  /// taken for it since): while it is heard from, that member cannot become ready (the
  /// readiness barrier gives up).
  std::optional<ParticipantKey> Misconfigured(const std::string& name) const {
    const auto it = misconfigured_.find(name);
    if (Knows(name) || it == misconfigured_.end()) return std::nullopt;
    return it->second;
  }
  int drones() const { return layout_.drones; }
  /// Whether every planner process, the world and the monitor are bound.
  bool All() const { return static_cast<int>(by_name_.size()) == layout_.processes() + 2; }
  /// "" when the participant is no member.
  std::string NameOf(const ParticipantKey& k) const;
  /// Whether the sample's sender is the member `name`.
  bool Is(const ParticipantKey& k, const std::string& name) const;
  /// Whether the sender hosts the drone (its planner process).
  bool Hosts(const ParticipantKey& k, int drone) const;
  /// Who a sender is, for a log line: the member name or the participant's key.
  std::string Describe(const ParticipantKey& k) const;
  /// How many of the members `names` are among the `matched` participants (an endpoint's
  /// matched_participants()): readiness counts members, never bare matches.
  int MatchedMembers(const std::vector<ParticipantKey>& matched, const std::vector<std::string>& names) const;
  /// The participant bound to member `name`, if one is.
  std::optional<ParticipantKey> KeyOf(const std::string& name) const {
    const auto it = by_name_.find(name);
    if (it == by_name_.end()) return std::nullopt;
    return it->second;
  }
  /// The matched participants that are no member of the run.
  std::vector<ParticipantKey> Strangers(const std::vector<ParticipantKey>& matched) const;

 private:
  Layout layout_;
  std::string run_, config_;
  std::map<std::string, ParticipantKey> by_name_;
  std::map<std::string, ParticipantKey> misconfigured_;  // (Misconfigured)
  std::map<std::string, std::string> refused_;  // a member's name: why its Status was refused
  std::map<ParticipantKey, std::string> by_key_;
};

/// Logs, once per participant, the foreign participants an endpoint of ours is matched with:
/// they are ignored (their samples are dropped by the checks above; they are not waited for).
class StrangerLog {
 public:
  explicit StrangerLog(std::string process) : process_(std::move(process)) {}
  /// Notes the strangers among `endpoint`'s matches (call once the members are all known, so a
  /// member whose Status has not arrived yet is never taken for one).
  template <class Endpoint>
  void Note(const Endpoint& endpoint, const RunMembers& members, const Node& node) {
    for (const ParticipantKey& k : members.Strangers(endpoint.matched_participants())) {
      if (!logged_.insert(k).second) continue;
      std::string who = ToString(k);
      const std::string name = node.DiscoveredName(k);
      if (!name.empty()) who += " ('" + name.substr(0, 60) + "')";
      std::fprintf(stderr, "%s: ignoring participant %s, matched on %s: no member of this run (logged once)\n",
                   process_.c_str(), who.c_str(), endpoint.topic_name().c_str());
    }
  }

 private:
  std::string process_;
  std::set<ParticipantKey> logged_;
};

}  // namespace dronegame::dds
