#pragma once
// Who is in the run: the participants of this run (its identity, from the launcher) by name (the world, the monitor, planner-0 ..
// planner-(P-1)), each bound to the DDS participant that announced it first on the Status topic.
// A sample counts only when its writer's participant is bound to the member that may send it
// (the world for negotiations and frames, the hosting planner process for a drone's trajectories
// and commands); anything else is a foreign or misdirected sample, dropped and counted.

#include <map>
#include <set>
#include <string>

#include "dronegame/dds/node.h"
#include "dronegame/dds/protocol.h"

namespace dronegame::dds {

class RunMembers {
 public:
  /// The members of run `run` (ChildArgs::run; statuses of other runs are refused).
  RunMembers(const Layout& layout, std::string run) : layout_(layout), run_(std::move(run)) {}
  const std::string& run() const { return run_; }
  /// Learns from a Status sample. False (with the reason) for a name the run does not have, or a
  /// name already bound to another participant.
  bool Learn(const Received<msg::Status>& s, std::string* why);
  bool Knows(const std::string& name) const { return by_name_.count(name) > 0; }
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

 private:
  Layout layout_;
  std::string run_;
  std::map<std::string, ParticipantKey> by_name_;
  std::map<ParticipantKey, std::string> by_key_;
};

}  // namespace dronegame::dds
