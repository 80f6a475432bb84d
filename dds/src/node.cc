#include "dronegame/dds/node.h"

#include "dronegame/core/error.h"
#include "dronegame/dds/protocol.h"

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <net/if.h>
#include <netinet/in.h>
#include <unistd.h>

#include <climits>
#include <filesystem>
#include <set>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/rtps/participant/ParticipantDiscoveryInfo.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>

#include "dronegame/dds/ports.h"
#include "dronegame/dds/security.h"

namespace dronegame::dds {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

namespace {
/// The IPv4 addresses of this host's interfaces that are running, as Fast DDS 2.9.1 lists them
/// for a whitelist (IPFinder: IFF_RUNNING); empty if getifaddrs fails.
std::set<std::string> RunningAddresses() {
  std::set<std::string> local;
  ifaddrs* list = nullptr;
  if (::getifaddrs(&list) != 0) return local;
  for (ifaddrs* a = list; a; a = a->ifa_next) {
    if (!a->ifa_addr || a->ifa_addr->sa_family != AF_INET || !(a->ifa_flags & IFF_RUNNING)) continue;
    char text[INET_ADDRSTRLEN];
    const auto* in = reinterpret_cast<const sockaddr_in*>(a->ifa_addr);
    if (::inet_ntop(AF_INET, &in->sin_addr, text, sizeof(text))) local.insert(text);
  }
  ::freeifaddrs(list);
  return local;
}

/// A UDPv4 transport whose interfaceWhiteList holds no address of a running interface of this
/// host: Fast DDS 2.9.1 filters every entry out ("All whitelist interfaces were filtered out";
/// it compares the entries with the addresses only: an interface's name never matches) and
/// still makes the participant, which binds nothing and hears nobody (the example
/// two-hosts.xml used as it is: the port check then blamed "another process"). InputError
/// naming both lists.
void CheckWhitelist(const fdds::DomainParticipantQos& qos, const std::string& profile_file) {
  const std::set<std::string> local = RunningAddresses();
  if (local.empty()) return;  // (nothing to compare with: Fast DDS decides)
  for (const auto& t : qos.transport().user_transports) {
    const auto udp = std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(t);
    if (!udp || udp->interfaceWhiteList.empty()) continue;
    bool any = false;
    std::string wanted;
    for (const std::string& w : udp->interfaceWhiteList) {
      any = any || local.count(w) > 0;
      wanted += (wanted.empty() ? "" : ", ") + w;
    }
    if (any) continue;
    std::string here;
    for (const std::string& a : local) here += (here.empty() ? "" : ", ") + a;
    throw InputError(profile_file + ": none of its UDPv4 transport's interfaceWhiteList entries (" + wanted +
                     ") is the address of a running interface of this host (" + here +
                     "; Fast DDS 2.9 takes addresses only, not interface names): the participant could bind "
                     "nothing; put this host's own address in the profile (docs/distributed.md, \"Several hosts\")");
  }
}
}  // namespace


std::string ExecutableDir() {
  char buf[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  if (n <= 0) throw DdsError("cannot find this executable's directory");
  return std::filesystem::path(std::string(buf, static_cast<std::size_t>(n))).parent_path().string();
}

std::string ShareFile(const std::string& relative) {
  return (std::filesystem::path(ExecutableDir()).parent_path() / "share/dronegame" / relative).string();
}

std::string ToString(const ParticipantKey& k) {
  static const char* hex = "0123456789abcdef";
  std::string out;
  for (unsigned char b : k) {
    out += hex[b >> 4];
    out += hex[b & 15];
  }
  return out;
}

std::string DefaultProfileFile() { return ShareFile("dds/loopback.xml"); }
std::string QosProfileFile() { return ShareFile("dds/qos.xml"); }

namespace {

fdds::DomainParticipantQos LoadParticipantQos(const std::string& profile_file) {
  fdds::DomainParticipantFactory* factory = fdds::DomainParticipantFactory::get_instance();
  // The trap of ../shared/dds-notes.md: the factory loads XML lazily. Load the environment's
  // default file first (so it cannot replace ours later), then our QoS and the participant
  // profile, and create everything from them by name; a library default is never used.
  factory->load_profiles();
  for (const std::string& file : {QosProfileFile(), profile_file}) {
    if (factory->load_XML_profiles_file(file) != ReturnCode_t::RETCODE_OK) {
      throw DdsError("cannot load the DDS profile file " + file);
    }
  }
  fdds::DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile("dronegame.participant", qos) !=
      ReturnCode_t::RETCODE_OK) {
    throw DdsError(profile_file + " has no participant profile 'dronegame.participant'");
  }
  return qos;
}

PortMapping MappingOf(const fdds::DomainParticipantQos& qos) {
  const auto& p = qos.wire_protocol().port;
  PortMapping m;
  m.base = p.portBase;
  m.domain_gain = p.domainIDGain;
  m.participant_gain = p.participantIDGain;
  m.metatraffic_unicast_offset = p.offsetd1;
  m.user_unicast_offset = p.offsetd3;
  return m;
}

}  // namespace

PortMapping ProfilePorts(const std::string& profile_file) { return MappingOf(LoadParticipantQos(profile_file)); }

void CheckProfileInterfaces(const std::string& profile_file) {
  CheckWhitelist(LoadParticipantQos(profile_file), profile_file);
}

Node::Node(const NodeOptions& options) : name_(options.name) {
  fdds::DomainParticipantFactory* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos qos = LoadParticipantQos(options.profile_file);
  qos.name(options.name);
  uses_shared_memory_ = qos.transport().use_builtin_transports;
  for (const auto& t : qos.transport().user_transports) {
    if (std::dynamic_pointer_cast<eprosima::fastdds::rtps::SharedMemTransportDescriptor>(t)) uses_shared_memory_ = true;
  }
  const PortMapping ports = MappingOf(qos);
  // Initial peers without a port: announced to the hubs' ports only (not to whoever holds
  // participant ids 0, 1, 2 of the domain).
  auto& peers = qos.wire_protocol().builtin.initialPeersList;
  eprosima::fastrtps::rtps::LocatorList_t resolved;
  for (const auto& peer : peers) {
    if (peer.port != 0 || options.hub_ids.empty()) {
      resolved.push_back(peer);
      continue;
    }
    for (int hub : options.hub_ids) {
      auto l = peer;
      l.port = static_cast<uint32_t>(ports.metatraffic_port(options.domain, hub));
      resolved.push_back(l);
    }
  }
  peers = resolved;
  CheckWhitelist(qos, options.profile_file);
  secured_ = !options.security_dir.empty();
  if (!options.security_dir.empty()) {
    // Material of another domain makes Fast DDS refuse the first endpoint with a message about a
    // topic's access rule: name the domain instead (the signed file's clear text; Fast DDS checks
    // the signature itself).
    const SecurityFiles files = SecurityFilesOf(options.security_dir, options.name);
    const std::string granted = GovernanceDomainOf(files.governance);
    if (!granted.empty() && granted != std::to_string(options.domain)) {
      throw InputError(files.governance + " grants DDS domain " + granted + ", and this participant is on domain " +
                       std::to_string(options.domain) + " (--domain): use the material made for this domain");
    }
    for (auto& [key, value] : SecurityProperties(files)) {
      qos.properties().properties().emplace_back(key, value);
    }
  }
  auto port_error = [&](int port, const std::string& what) {
    return DdsError("participant id " + std::to_string(options.participant_id) + " of DDS domain " +
                    std::to_string(options.domain) + ": UDP port " + std::to_string(port) + " " + what);
  };
  int meta_port = -1;
  // (in 64 bits: a domain or id from the command line may be near INT_MAX)
  const long long highest = static_cast<long long>(ports.base) + static_cast<long long>(ports.domain_gain) * options.domain +
                            ports.user_unicast_offset +
                            static_cast<long long>(ports.participant_gain) * std::max(0, options.participant_id);
  if (highest > 65535) {
    // (the flags of a child started by hand: --domain, --participant-id)
    throw InputError((options.participant_id >= 0 ? "participant id " + std::to_string(options.participant_id) + " of " : std::string()) +
                     "DDS domain " + std::to_string(options.domain) +
                     ": its UDP ports would be above 65535 with the profile's port mapping");
  }
  if (options.participant_id >= 0) {
    qos.wire_protocol().participant_id = options.participant_id;
    // A port another process holds would make Fast DDS take the next one silently, where no
    // peer announces itself: fail instead, naming the holder.
    meta_port = ports.metatraffic_port(options.domain, options.participant_id);
    int port = meta_port;
    const std::string holder = IdPortHolder(ports, options.domain, options.participant_id, &port);
    if (!holder.empty()) throw port_error(port, "is held by " + holder);
  }
  participant_ = factory->create_participant(static_cast<fdds::DomainId_t>(options.domain), qos, this,
                                             fdds::StatusMask::none());
  if (!participant_ && !options.security_dir.empty()) {
    // Fast DDS logs no reason for a governance or permissions file it refuses.
    const SecurityFiles f = SecurityFilesOf(options.security_dir, options.name);
    throw DdsError("cannot create the DDS participant " + options.name + " with DDS Security: one of " + f.ca +
                   ", " + f.certificate + ", " + f.private_key + ", " + f.governance + ", " + f.permissions +
                   " is missing or refused (check: openssl verify -CAfile " + f.ca + " " + f.certificate +
                   "; openssl smime -verify -text -CAfile " + f.ca + " -in " + f.permissions +
                   " -out /dev/null; the certificates signed ecdsa-with-SHA256, sha256WithRSAEncryption or sha1WithRSAEncryption)");
  }
  if (!participant_) throw DdsError("cannot create the DDS participant " + options.name);
  if (meta_port >= 0 && !UdpPortHeldBySelf(meta_port)) {
    const std::string holder = UdpPortHolder(meta_port);
    factory->delete_participant(participant_);
    // (no holder: the participant bound nothing, e.g. a whitelist Fast DDS filtered out)
    throw port_error(meta_port, holder.empty() ? "is held by no process: the participant bound no socket on it (are the "
                                                 "profile's interfaceWhiteList addresses this host's, and up?)"
                                               : "was taken by " + holder + " as this participant started");
  }
  publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (!publisher_ || !subscriber_) {
    participant_->delete_contained_entities();
    factory->delete_participant(participant_);
    throw DdsError("cannot create a publisher or subscriber");
  }
}

bool Node::Dropped(const ParticipantKey& k) const {
  std::lock_guard<std::mutex> lock(names_mutex_);
  return dropped_.count(k) > 0;
}

std::optional<Clock::time_point> Node::SilentSince(const ParticipantKey& k) const {
  std::lock_guard<std::mutex> lock(names_mutex_);
  const auto it = silent_since_.find(k);
  if (it == silent_since_.end()) return std::nullopt;
  return it->second;
}

std::size_t Node::discovered() const {
  std::lock_guard<std::mutex> lock(names_mutex_);
  return names_.size();
}

std::string Node::DiscoveredName(const ParticipantKey& k) const {
  std::lock_guard<std::mutex> lock(names_mutex_);
  const auto it = names_.find(k);
  return it == names_.end() ? std::string() : it->second;
}

bool Node::Authenticated(const std::string& name) const {
  if (!secured_) return true;
  std::lock_guard<std::mutex> lock(names_mutex_);
  for (const auto& [k, n] : names_) {
    if (n == name && authorized_.count(k)) return true;
  }
  return false;
}

std::vector<std::string> Node::AwaitNames(const std::vector<std::string>& names, Clock::time_point deadline,
                                          const std::function<bool()>& stop) const {
  std::unique_lock<std::mutex> lock(names_mutex_);
  for (;;) {
    std::set<std::string> seen;
    for (const auto& entry : names_) {
      if (!secured_ || authorized_.count(entry.first)) seen.insert(entry.second);
    }
    std::vector<std::string> missing;
    for (const std::string& n : names) {
      if (!seen.count(n)) missing.push_back(n);
    }
    if (missing.empty() || Clock::now() >= deadline || stop()) return missing;
    names_changed_.wait_until(lock, std::min(deadline, Clock::now() + std::chrono::milliseconds(50)));
  }
}

std::uint64_t Node::events() const {
  std::lock_guard<std::mutex> lock(events_mutex_);
  return events_;
}

void Node::AwaitEvent(std::uint64_t seen, Clock::time_point until) const {
  std::unique_lock<std::mutex> lock(events_mutex_);
  events_changed_.wait_until(lock, until, [&] { return events_ != seen; });
}

void Node::Notify() {
  if (!watching_.load(std::memory_order_acquire)) return;
  {
    std::lock_guard<std::mutex> lock(events_mutex_);
    ++events_;
  }
  events_changed_.notify_all();
}

void Node::on_participant_discovery(fdds::DomainParticipant*,
                                    eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) {
  using Status = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;
  ParticipantKey k;
  const auto& prefix = info.info.m_guid.guidPrefix.value;
  std::copy(std::begin(prefix), std::end(prefix), k.begin());
  if (info.status == Status::DROPPED_PARTICIPANT || info.status == Status::REMOVED_PARTICIPANT) {
    // (dropped: nothing heard for its lease; removed: it said goodbye)
    const auto silent = info.status == Status::DROPPED_PARTICIPANT
                            ? Clock::now() - std::chrono::nanoseconds(std::max<std::int64_t>(0, info.info.m_leaseDuration.to_ns()))
                            : Clock::now();
    std::string who;
    {
      std::lock_guard<std::mutex> lock(names_mutex_);
      silent_since_[k] = silent;
      if (info.status == Status::DROPPED_PARTICIPANT) dropped_.insert(k);
      const auto it = names_.find(k);
      who = it != names_.end() ? it->second : info.info.m_participantName.to_string();
    }
    // (a participant given up is worth a line in the world's log, which acts on it: a planner
    // process lost, the monitor gone; one that left, as every process does at a run's end, is
    // not; the others outlive their peers by seconds and would log a line per peer)
    if (info.status == Status::DROPPED_PARTICIPANT && name_ == kWorldName) {
      std::fprintf(stderr, "%s: DDS gave up participant %s (%s): nothing heard for its lease\n", name_.c_str(),
                   who.empty() ? "?" : who.c_str(), ToString(k).c_str());
    }
    Notify();
    return;
  }
  if (info.status != Status::DISCOVERED_PARTICIPANT) return;
  {
    std::lock_guard<std::mutex> lock(names_mutex_);
    names_[k] = info.info.m_participantName.to_string();
    silent_since_.erase(k);
    dropped_.erase(k);
  }
  names_changed_.notify_all();
  Notify();
}

#if HAVE_SECURITY
void Node::onParticipantAuthentication(fdds::DomainParticipant*,
                                       eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) {
  if (info.status != eprosima::fastrtps::rtps::ParticipantAuthenticationInfo::AUTHORIZED_PARTICIPANT) return;
  ParticipantKey k;
  const auto& prefix = info.guid.guidPrefix.value;
  std::copy(std::begin(prefix), std::end(prefix), k.begin());
  {
    std::lock_guard<std::mutex> lock(names_mutex_);
    authorized_.insert(k);
  }
  names_changed_.notify_all();
  Notify();
}
#endif

void MatchSet::Update(const eprosima::fastrtps::rtps::InstanceHandle_t& handle, int change) {
  std::array<unsigned char, 16> guid;
  const auto& value = handle.value;  // const: reading does not mark it set
  for (std::size_t i = 0; i < guid.size(); ++i) guid[i] = value[i];
  std::lock_guard<std::mutex> lock(mutex_);
  if (change > 0) {
    ParticipantKey k;
    std::copy(guid.begin(), guid.begin() + 12, k.begin());
    endpoints_[guid] = k;
  } else if (change < 0) {
    endpoints_.erase(guid);
  }
}

std::vector<ParticipantKey> MatchSet::participants() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<ParticipantKey> out;
  for (const auto& [guid, k] : endpoints_) {
    if (std::find(out.begin(), out.end(), k) == out.end()) out.push_back(k);
  }
  return out;
}

bool Node::DeleteReaders() { return subscriber_->delete_contained_entities() == ReturnCode_t::RETCODE_OK; }

Node::~Node() {
  // Writers and readers belong to their owners, destroyed before the node.
  participant_->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

fdds::Topic* Node::FindOrCreateTopic(const std::string& name, fdds::TopicDataType* type) {
  fdds::TypeSupport support(type);
  if (fdds::TopicDescription* d = participant_->lookup_topicdescription(name)) {
    return static_cast<fdds::Topic*>(d);
  }
  if (!participant_->find_type(support.get_type_name())) {
    if (support.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
      throw DdsError("cannot register type " + support.get_type_name());
    }
  }
  fdds::Topic* t = participant_->create_topic(name, support.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  if (!t) throw DdsError("cannot create topic " + name);
  return t;
}

}  // namespace dronegame::dds
