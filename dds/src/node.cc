#include "dronegame/dds/node.h"

#include <unistd.h>

#include <climits>
#include <filesystem>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

namespace dronegame::dds {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

std::string ExecutableDir() {
  char buf[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  if (n <= 0) throw DdsError("cannot find this executable's directory");
  return std::filesystem::path(std::string(buf, static_cast<std::size_t>(n))).parent_path().string();
}

namespace {
std::string ShareFile(const char* name) {
  return (std::filesystem::path(ExecutableDir()).parent_path() / "share/dronegame/dds" / name).string();
}
}  // namespace

std::string ToString(const ParticipantKey& k) {
  static const char* hex = "0123456789abcdef";
  std::string out;
  for (unsigned char b : k) {
    out += hex[b >> 4];
    out += hex[b & 15];
  }
  return out;
}

std::string DefaultProfileFile() { return ShareFile("loopback.xml"); }
std::string QosProfileFile() { return ShareFile("qos.xml"); }

Node::Node(const NodeOptions& options) : name_(options.name) {
  fdds::DomainParticipantFactory* factory = fdds::DomainParticipantFactory::get_instance();
  // The trap of ../shared/dds-notes.md: the factory loads XML lazily. Load the environment's
  // default file first (so it cannot replace ours later), then our QoS and the participant
  // profile, and create everything from them by name; a library default is never used.
  factory->load_profiles();
  for (const std::string& file : {QosProfileFile(), options.profile_file}) {
    if (factory->load_XML_profiles_file(file) != ReturnCode_t::RETCODE_OK) {
      throw DdsError("cannot load the DDS profile file " + file);
    }
  }
  fdds::DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile("dronegame.participant", qos) !=
      ReturnCode_t::RETCODE_OK) {
    throw DdsError(options.profile_file + " has no participant profile 'dronegame.participant'");
  }
  qos.name(options.name);
  if (options.participant_id >= 0) qos.wire_protocol().participant_id = options.participant_id;
  participant_ = factory->create_participant(static_cast<fdds::DomainId_t>(options.domain), qos);
  if (!participant_) throw DdsError("cannot create the DDS participant " + options.name);
  publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (!publisher_ || !subscriber_) throw DdsError("cannot create a publisher or subscriber");
}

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
