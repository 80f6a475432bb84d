#include "dronegame/dds/ports.h"

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "dronegame/dds/node.h"

namespace dronegame::dds {

namespace {

/// fn(local port, socket inode) for every UDP socket of this host (/proc/net/udp and udp6).
template <class Fn>
void ForEachUdpSocket(Fn fn) {
  for (const char* table : {"/proc/net/udp", "/proc/net/udp6"}) {
    std::ifstream in(table);
    std::string line;
    std::getline(in, line);  // header
    while (std::getline(in, line)) {
      // sl local_address rem_address st tx_queue:rx_queue tr:tm->when retrnsmt uid timeout inode
      std::istringstream f(line);
      std::string sl, local, remote, st, queues, timer, retr, uid, timeout;
      unsigned long inode = 0;
      if (!(f >> sl >> local >> remote >> st >> queues >> timer >> retr >> uid >> timeout >> inode)) continue;
      const std::size_t colon = local.rfind(':');
      if (colon == std::string::npos) continue;
      fn(std::stoi(local.substr(colon + 1), nullptr, 16), inode);
    }
  }
}

/// The socket inodes bound to local UDP port `port`.
std::set<unsigned long> InodesOf(int port) {
  std::set<unsigned long> inodes;
  ForEachUdpSocket([&](int p, unsigned long inode) {
    if (p == port) inodes.insert(inode);
  });
  return inodes;
}

/// Whether process directory `proc` (/proc/PID) has a descriptor on one of the sockets.
bool HasSocket(const std::filesystem::path& proc, const std::set<unsigned long>& inodes) {
  std::error_code ec;
  for (std::filesystem::directory_iterator it(proc / "fd", ec), end; !ec && it != end; it.increment(ec)) {
    const std::string target = std::filesystem::read_symlink(it->path(), ec).string();
    if (ec || target.rfind("socket:[", 0) != 0) {
      ec.clear();
      continue;
    }
    if (inodes.count(std::stoul(target.substr(8)))) return true;
  }
  return false;
}

}  // namespace

std::string UdpPortHolder(int port) {
  const std::set<unsigned long> inodes = InodesOf(port);
  if (inodes.empty()) return "";
  std::error_code ec;
  for (std::filesystem::directory_iterator it("/proc", ec), end; !ec && it != end; it.increment(ec)) {
    const std::string pid = it->path().filename().string();
    if (pid.find_first_not_of("0123456789") != std::string::npos) continue;
    if (!HasSocket(it->path(), inodes)) continue;
    std::string comm;
    std::ifstream(it->path() / "comm") >> comm;
    return "pid " + pid + " (" + comm + ")";
  }
  return "a process this user cannot see";
}

bool UdpPortHeldBySelf(int port) {
  const std::set<unsigned long> inodes = InodesOf(port);
  return !inodes.empty() && HasSocket("/proc/self", inodes);
}

std::string IdPortHolder(const PortMapping& ports, int domain, int id, int* port) {
  for (const int p : {ports.metatraffic_port(domain, id), ports.user_port(domain, id)}) {
    std::string holder = UdpPortHolder(p);
    if (!holder.empty()) {
      *port = p;
      return holder;
    }
  }
  return "";
}

std::vector<int> FreeParticipantIds(const PortMapping& ports, int domain, int count, int limit) {
  // The bound ports once (not /proc read again for each id); a holder is looked up by name only
  // for the few that are reported.
  std::set<int> bound;
  ForEachUdpSocket([&](int p, unsigned long) { bound.insert(p); });
  std::vector<int> ids;
  std::string busy;
  int busy_count = 0;
  for (int id = 0; id < limit && static_cast<int>(ids.size()) < count; ++id) {
    if (!bound.count(ports.metatraffic_port(domain, id)) && !bound.count(ports.user_port(domain, id))) {
      ids.push_back(id);
      continue;
    }
    if (busy_count++ < 5) {
      int port = ports.metatraffic_port(domain, id);
      std::string holder = IdPortHolder(ports, domain, id, &port);
      if (holder.empty()) holder = "a process gone since";
      busy += (busy.empty() ? "" : "; ") + std::string("participant id ") + std::to_string(id) +
              ": UDP port " + std::to_string(port) + " held by " + holder;
    }
  }
  if (static_cast<int>(ids.size()) < count) {
    throw DdsError("DDS domain " + std::to_string(domain) + " has " + std::to_string(ids.size()) +
                   " free participant ids of the " + std::to_string(count) + " the run needs (" +
                   busy + (busy_count > 5 ? "; ..." : "") + ")");
  }
  return ids;
}

}  // namespace dronegame::dds
