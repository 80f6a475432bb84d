#include "dronegame/dds/ports.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "dronegame/dds/node.h"

namespace dronegame::dds {

namespace {

/// The socket inodes bound to local UDP port `port` (/proc/net/udp and udp6).
std::set<unsigned long> InodesOf(int port) {
  std::set<unsigned long> inodes;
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
      if (std::stoi(local.substr(colon + 1), nullptr, 16) == port) inodes.insert(inode);
    }
  }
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

std::vector<int> FreeParticipantIds(const PortMapping& ports, int domain, int count, int limit) {
  std::vector<int> ids;
  std::string busy;
  int busy_count = 0;
  for (int id = 0; id < limit && static_cast<int>(ids.size()) < count; ++id) {
    std::string holder;
    int port = ports.metatraffic_port(domain, id);
    holder = UdpPortHolder(port);
    if (holder.empty()) {
      port = ports.user_port(domain, id);
      holder = UdpPortHolder(port);
    }
    if (holder.empty()) {
      ids.push_back(id);
      continue;
    }
    if (busy_count++ < 5) {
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
