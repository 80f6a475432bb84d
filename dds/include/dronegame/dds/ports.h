#pragma once
// Who holds a UDP port on this host, from /proc (no DDS): the launcher takes participant ids
// whose ports are free, and a process names the holder of a port it cannot have. A participant
// id's ports follow the RTPS mapping (PortMapping); the parameters come from the profile.

#include <string>
#include <vector>

namespace dronegame::dds {

/// The RTPS port mapping's parameters (Fast DDS's defaults unless a profile changes them).
struct PortMapping {
  int base = 7400;
  int domain_gain = 250;
  int participant_gain = 2;
  int metatraffic_unicast_offset = 10;  // offsetd1
  int user_unicast_offset = 11;         // offsetd3
  int metatraffic_port(int domain, int id) const {
    return base + domain_gain * domain + metatraffic_unicast_offset + participant_gain * id;
  }
  int user_port(int domain, int id) const {
    return base + domain_gain * domain + user_unicast_offset + participant_gain * id;
  }
  /// How many participant ids have both ports inside their domain's range (120 by default).
  int ids_per_domain() const { return (domain_gain - user_unicast_offset - 1) / participant_gain + 1; }
};

/// Who holds UDP port `port` on any local address (IPv4 or IPv6): "" when nobody does, else
/// e.g. "pid 4242 (ddsperf)", or "a process this user cannot see" when /proc does not tell.
std::string UdpPortHolder(int port);
/// Whether this process holds UDP port `port`.
bool UdpPortHeldBySelf(int port);

/// Who holds one of participant id `id`'s two unicast ports of `domain` ("" when nobody does);
/// *port is then the one held.
std::string IdPortHolder(const PortMapping& ports, int domain, int id, int* port);

/// The first `count` participant ids of `domain` (from 0, below `limit`) whose two unicast ports
/// are both free. Throws DdsError when there are fewer, naming the holders of the busy ones.
std::vector<int> FreeParticipantIds(const PortMapping& ports, int domain, int count, int limit);

}  // namespace dronegame::dds
