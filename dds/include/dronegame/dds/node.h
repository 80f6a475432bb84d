#pragma once
// The thin Fast DDS adapter every process of the distributed simulator uses: one participant made
// from the project's XML profile (never the library's defaults), typed writers, and readers whose
// samples are taken by the middleware thread into an inbox the process's own loop drains with a
// wall-clock deadline. Nothing here knows the game.

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

namespace dronegame::dds {

/// A DDS entity could not be created or used (exit 3: not the user's input).
struct DdsError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

using Clock = std::chrono::steady_clock;
using Seconds = std::chrono::duration<double>;

/// The wall-clock deadline `seconds` from now.
inline Clock::time_point After(double seconds) {
  return Clock::now() + std::chrono::duration_cast<Clock::duration>(Seconds(seconds));
}

struct NodeOptions {
  int domain = 0;
  /// The participant profile file: it must define `dronegame.participant`.
  std::string profile_file;
  /// Participant name as other processes see it ("planner-3").
  std::string name;
  /// RTPS participant id (fixes this process's ports; see configs/dds/loopback.xml), or -1.
  /// Its two unicast ports must be free: a holder is named in the DdsError, never worked around.
  int participant_id = -1;
  /// The participant ids of the world, the monitor and the launcher (ChildArgs::hubs): an
  /// initial peer of the profile without a port is announced to these ids' ports at its address.
  /// Empty: the profile's initial peers as they are (its maxInitialPeersRange).
  std::vector<int> hub_ids = {};
  /// DDS Security material (dds/security.h) for participant `name`, or "" for an open one.
  std::string security_dir = "";
};

struct PortMapping;
/// The RTPS port mapping of a participant profile file (the launcher takes free ids with it).
PortMapping ProfilePorts(const std::string& profile_file);

/// InputError when the profile's UDPv4 transport has an interfaceWhiteList of which no entry is
/// the address of a running interface of this host (every Node checks it too; the launcher
/// before it claims anything).
void CheckProfileInterfaces(const std::string& profile_file);
/// The directory of the running executable (the launcher starts the other binaries from it).
std::string ExecutableDir();
/// A file installed with the binaries: share/dronegame/`relative` next to their directory.
std::string ShareFile(const std::string& relative);

/// The project's default participant profile (configs/dds/loopback.xml as installed next to the
/// binaries, in share/dronegame/dds/).
std::string DefaultProfileFile();
/// The QoS of every topic (configs/dds/qos.xml, installed likewise); always loaded.
std::string QosProfileFile();

/// The DDS participant a sample's writer belongs to (its GUID prefix).
using ParticipantKey = std::array<unsigned char, 12>;
/// The key as hex text, for messages.
std::string ToString(const ParticipantKey& k);

class Node final : public eprosima::fastdds::dds::DomainParticipantListener {
 public:
  explicit Node(const NodeOptions& options);
  ~Node() override;
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  const std::string& name() const { return name_; }
  /// Whether the participant has a shared-memory transport (a profile's built-in transports
  /// or an SHM descriptor): its segments in /dev/shm go only with the participant's teardown.
  bool uses_shared_memory() const { return uses_shared_memory_; }
  eprosima::fastdds::dds::Publisher* publisher() { return publisher_; }
  eprosima::fastdds::dds::Subscriber* subscriber() { return subscriber_; }
  /// The topic of that name, created on first use with the type T's support.
  template <class PubSubType>
  eprosima::fastdds::dds::Topic* topic(const std::string& topic_name) {
    return FindOrCreateTopic(topic_name, new PubSubType());
  }
  /// The name a participant announced in discovery ("" if none was seen), for log lines.
  std::string DiscoveredName(const ParticipantKey& k) const;
  /// How many other participants were discovered so far (any: members, the launcher, strangers).
  std::size_t discovered() const;
  /// Since when participant `k` has been silent, if DDS gave it up (its lease expired: that
  /// long before the drop; or it left: the drop's time), until it is discovered again.
  std::optional<Clock::time_point> SilentSince(const ParticipantKey& k) const;
  /// Whether DDS gave participant `k` up for its lease (not: it left), until it is discovered again.
  bool Dropped(const ParticipantKey& k) const;
  /// Whether a participant announcing `name` was authenticated by DDS Security (always true
  /// for an open participant), for the readiness barrier's failure message.
  bool Authenticated(const std::string& name) const;
  /// Waits until a participant announcing each of `names` was discovered (and, with DDS
  /// Security, authenticated), `deadline` passes or `stop()` is true (asked every 50 ms); returns
  /// the names not discovered. A name in discovery is no identity (members.h): this only times
  /// when endpoints are made (world_main.cc).
  std::vector<std::string> AwaitNames(const std::vector<std::string>& names, Clock::time_point deadline,
                                      const std::function<bool()>& stop) const;
  /// Counts the node's events from now on (true) or no more (false): a match or unmatch of one
  /// of its endpoints, a sample arrived at one of its readers, a participant discovered (or,
  /// secured, authorized). Off, Notify costs one atomic load: the run's samples are not counted.
  void WatchEvents(bool on) { watching_.store(on, std::memory_order_release); }
  /// The count of events while watched.
  std::uint64_t events() const;
  /// Waits until the count of events passes `seen` (events()) or `until` passes: a loop that
  /// waits for matches and Status samples (a planner's readiness) sleeps until one comes instead
  /// of polling every 20 ms (docs/performance.md, "A sixteenth session's measurements").
  void AwaitEvent(std::uint64_t seen, Clock::time_point until) const;
  /// Counts an event and wakes AwaitEvent, while watched (the endpoints' listeners call it).
  void Notify();

  void on_participant_discovery(eprosima::fastdds::dds::DomainParticipant* participant,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override;
#if HAVE_SECURITY
  /// Fast DDS 2.9 reports a participant discovered when its announcement arrives, before the
  /// handshake; a secured participant's endpoints are exchanged only once it is authorized.
  void onParticipantAuthentication(eprosima::fastdds::dds::DomainParticipant* participant,
                                   eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) override;
#endif

 private:
  friend void EndWithoutTeardown(Node& node, int code);
  /// Deletes every reader of the node (the writers and the participant stay), so that the
  /// peers' writers stop waiting for its acknowledgements; false if some could not be. Only
  /// EndWithoutTeardown (protocol.h), which exits next: the Reader objects hold their deleted
  /// readers after it.
  bool DeleteReaders();
  eprosima::fastdds::dds::Topic* FindOrCreateTopic(const std::string& name,
                                                   eprosima::fastdds::dds::TopicDataType* type);
  std::string name_;
  bool uses_shared_memory_ = false;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  mutable std::mutex names_mutex_;
  mutable std::condition_variable names_changed_;
  std::map<ParticipantKey, std::string> names_;
  bool secured_ = false;
  std::set<ParticipantKey> authorized_;  // secured: the participants authenticated
  std::map<ParticipantKey, Clock::time_point> silent_since_;  // (SilentSince)
  std::set<ParticipantKey> dropped_;                           // (Dropped)
  std::atomic<bool> watching_{false};
  mutable std::mutex events_mutex_;
  mutable std::condition_variable events_changed_;
  std::uint64_t events_ = 0;
};

/// The remote endpoints an endpoint is matched with, by participant: what readiness counts (a
/// match count alone is no identity: any reader of the same topic and type matches; members.h
/// says which participants are the run's).
class MatchSet {
 public:
  /// A matched (change > 0) or unmatched remote endpoint, by its instance handle (its GUID).
  void Update(const eprosima::fastrtps::rtps::InstanceHandle_t& handle, int change);
  /// The participants with at least one matched endpoint, each once.
  std::vector<ParticipantKey> participants() const;

 private:
  mutable std::mutex mutex_;
  std::map<std::array<unsigned char, 16>, ParticipantKey> endpoints_;
};

template <class T, class PubSubType>
class Writer final : public eprosima::fastdds::dds::DataWriterListener {
 public:
  Writer(Node& node, const std::string& topic_name, const std::string& profile) : node_(node) {
    writer_ = node.publisher()->create_datawriter_with_profile(
        node.topic<PubSubType>(topic_name), profile, this);
    if (!writer_) throw DdsError("cannot create a writer on " + topic_name + " with profile " + profile);
  }
  ~Writer() override {
    writer_->set_listener(nullptr);
    node_.publisher()->delete_datawriter(writer_);
  }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  void Write(T& sample) {
    if (!writer_->write(&sample)) {
      throw DdsError("write on " + writer_->get_topic()->get_name() + " failed");
    }
  }
  /// Write, for a reliable writer whose history keeps every sample until it is acknowledged:
  /// a write refused with a timeout before its max_blocking_time passed is made again, until
  /// `seconds` have.
  /// Fast DDS 2.9.1 refused a frame at once with RETCODE_TIMEOUT (not after the writer's
  /// max_blocking_time), its writer momentarily without matched readers, thousands of periods
  /// after a planner process's participant had been dropped; the next write went through.
  /// Returns whether a write had to be made again.
  bool WriteWithin(T& sample, double seconds) {
    using eprosima::fastrtps::types::ReturnCode_t;
    const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
    for (bool again = false;; again = true) {
      const auto at = Clock::now();
      const ReturnCode_t rc = writer_->write(&sample, eprosima::fastrtps::rtps::c_InstanceHandle_Unknown);
      if (rc == ReturnCode_t::RETCODE_OK) return again;
      // (a write that waited out its blocking time is a real timeout: not made again; one that
      // returned before, as when the reader it waited for was given up, is)
      const auto& block = writer_->get_qos().reliability().max_blocking_time;
      const bool early = Clock::now() - at < std::chrono::duration<double>(0.9 * (block.seconds + 1e-9 * block.nanosec));
      if (rc != ReturnCode_t::RETCODE_TIMEOUT || !early || Clock::now() >= deadline) {
        throw DdsError("write on " + writer_->get_topic()->get_name() + " failed");
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  /// Waits (up to `seconds`) until every matched reader acknowledged what was written. A
  /// best-effort writer (the control topics, configs/dds/qos.xml) hears nothing back, so there
  /// is nothing to wait for: it returns at once, and the protocol confirms what must arrive
  /// (docs/distributed.md "Repairs"; the world's `end`: each planner's last Status). False if
  /// some matched reader had not acknowledged everything within `seconds`.
  bool Flush(double seconds) {
    if (writer_->get_qos().reliability().kind != eprosima::fastdds::dds::RELIABLE_RELIABILITY_QOS) return true;
    return writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(seconds)) ==
           eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
  }
  /// The participants of the readers this writer is matched with.
  std::vector<ParticipantKey> matched_participants() const { return matches_.participants(); }
  const std::string& topic_name() const { return writer_->get_topic()->get_name(); }

  void on_publication_matched(eprosima::fastdds::dds::DataWriter*,
                              const eprosima::fastdds::dds::PublicationMatchedStatus& info) override {
    matches_.Update(info.last_subscription_handle, info.current_count_change);
    node_.Notify();
  }

 private:
  Node& node_;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
  MatchSet matches_;
};

/// A received sample, when it arrived, when the writer wrote it (system clock, seconds since the
/// epoch; processes on one host share it; for age figures only, never for decisions) and the
/// participant that wrote it.
template <class T>
struct Received {
  T data;
  Clock::time_point arrived;
  double source_s = 0.0;
  ParticipantKey sender{};
};

/// The system clock as seconds since the epoch (the scale of Received::source_s).
inline double SystemSeconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

template <class T, class PubSubType>
class Reader final : public eprosima::fastdds::dds::DataReaderListener {
 public:
  Reader(Node& node, const std::string& topic_name, const std::string& profile) : node_(node) {
    reader_ = node.subscriber()->create_datareader_with_profile(
        node.topic<PubSubType>(topic_name), profile, this);
    if (!reader_) throw DdsError("cannot create a reader on " + topic_name + " with profile " + profile);
  }
  ~Reader() override {
    reader_->set_listener(nullptr);
    node_.subscriber()->delete_datareader(reader_);
  }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  /// Waits until a sample is there or the deadline passes; false on timeout. What *out held
  /// before is kept for a later sample to be read into (its buffers reused: a caller that takes
  /// into the same object each time allocates nothing for samples of the sizes it has seen).
  bool Take(Received<T>* out, Clock::time_point deadline) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (!ready_.wait_until(lock, deadline, [&] { return !inbox_.empty(); })) return false;
    std::swap(*out, inbox_.front());
    if (spare_.size() < kSpares) spare_.push_back(std::move(inbox_.front()));
    inbox_.pop_front();
    return true;
  }
  bool TryTake(Received<T>* out) { return Take(out, Clock::time_point::min()); }
  /// The participants of the writers this reader is matched with.
  std::vector<ParticipantKey> matched_participants() const { return matches_.participants(); }
  const std::string& topic_name() const { return reader_->get_topicdescription()->get_name(); }

  void on_subscription_matched(eprosima::fastdds::dds::DataReader*,
                               const eprosima::fastdds::dds::SubscriptionMatchedStatus& info) override {
    matches_.Update(info.last_publication_handle, info.current_count_change);
    node_.Notify();
  }

  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override {
    eprosima::fastdds::dds::SampleInfo info;
    Received<T> r;
    int taken = 0;
    // (each sample is read into an object a Take gave back, when there is one: no allocations)
    const auto reuse = [&] {
      std::lock_guard<std::mutex> lock(mutex_);
      if (spare_.empty()) return;
      r = std::move(spare_.back());
      spare_.pop_back();
    };
    reuse();
    while (reader->take_next_sample(&r.data, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      r.arrived = Clock::now();
      r.source_s = info.source_timestamp.seconds() + 1e-9 * info.source_timestamp.nanosec();
      const auto& prefix = info.sample_identity.writer_guid().guidPrefix.value;
      std::copy(std::begin(prefix), std::end(prefix), r.sender.begin());
      {
        std::lock_guard<std::mutex> lock(mutex_);
        inbox_.push_back(std::move(r));
      }
      ++taken;
      reuse();
    }
    {
      // (the object last made ready took no sample: kept for the next callback)
      std::lock_guard<std::mutex> lock(mutex_);
      if (spare_.size() < kSpares) spare_.push_back(std::move(r));
    }
    if (taken) {
      ready_.notify_all();
      node_.Notify();
    }
  }

 private:
  using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;
  Node& node_;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<Received<T>> inbox_;
  static constexpr std::size_t kSpares = 4;
  std::vector<Received<T>> spare_;  // objects taken samples were read into, for the next ones
  MatchSet matches_;
};

}  // namespace dronegame::dds
