#include "apiary/dds/node.hpp"

#include "apiary/log.hpp"

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <cstdio>
#include <cstdlib>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

namespace apiary::dds {

using namespace eprosima::fastdds::dds;
using eprosima::fastdds::rtps::UDPv4TransportDescriptor;
using eprosima::fastrtps::rtps::IPLocator;
using eprosima::fastrtps::rtps::Locator_t;

std::string DefaultQosFile() {
  if (const char* env = std::getenv("APIARY_QOS_FILE"); env && *env) return env;
  return APIARY_CONFIG_DIR "/dds/apiary_qos.xml";
}

Network ParseNetwork(const std::string& s) {
  if (s == "loopback") return Network::kLoopback;
  if (s == "default") return Network::kDefault;
  throw std::invalid_argument("--network = '" + s + "': must be loopback or default");
}

namespace {

std::mutex g_profiles_mutex;
std::string g_loaded_profiles;

void LoadProfiles(const std::string& file) {
  std::lock_guard<std::mutex> lock(g_profiles_mutex);
  if (g_loaded_profiles == file) return;
  if (DomainParticipantFactory::get_instance()->load_XML_profiles_file(file) !=
      ReturnCode_t::RETCODE_OK) {
    throw DdsError("cannot load the DDS QoS profiles from '" + file +
                   "' (a missing file or invalid XML; see config/dds/apiary_qos.xml)");
  }
  g_loaded_profiles = file;
}

Locator_t Loopback() {
  Locator_t l;
  IPLocator::setIPv4(l, 127, 0, 0, 1);
  return l;
}

}  // namespace

Node::Node(const NodeOptions& options) : options_(options) {
  if (options_.domain < 0 || options_.domain > 232) {
    throw std::invalid_argument("--domain = " + std::to_string(options_.domain) +
                                ": must lie in [0, 232]");
  }
  if (options_.domain > 100) {
    // RTPS ports are 7400 + 250 * domain + ...: above domain 100 they reach Linux's
    // ephemeral range (32768+), where a port taken by any socket silently cuts a
    // participant off (seen here: one agent never heard, every run).
    log::Warning("DDS domain " + std::to_string(options_.domain) +
                 " puts RTPS ports in the ephemeral port range; use a domain <= 100 (docs/dds.md)");
  }
  LoadProfiles(options_.qos_file.empty() ? DefaultQosFile() : options_.qos_file);
  auto* factory = DomainParticipantFactory::get_instance();
  DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile("apiary_participant", qos) !=
      ReturnCode_t::RETCODE_OK) {
    throw DdsError("the QoS file has no participant profile 'apiary_participant'");
  }
  qos.name(options_.name);
  if (options_.network == Network::kLoopback) {
    auto udp = std::make_shared<UDPv4TransportDescriptor>();
    udp->interfaceWhiteList.emplace_back("127.0.0.1");
    udp->maxInitialPeersRange = 64;  // unicast discovery finds only ~4 peers with the default 4
    udp->sendBufferSize = 4 * 1024 * 1024;
    udp->receiveBufferSize = 4 * 1024 * 1024;
    // Shared memory carries the data between processes of this host (no network at
    // all; ~4x faster than UDP for large batches); UDP on 127.0.0.1 carries discovery.
    auto shm = std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>();
    shm->segment_size(8 * 1024 * 1024);
    qos.transport().user_transports.clear();
    qos.transport().user_transports.push_back(shm);
    qos.transport().user_transports.push_back(udp);
    qos.transport().use_builtin_transports = false;
    auto& builtin = qos.wire_protocol().builtin;
    builtin.metatrafficUnicastLocatorList.clear();
    builtin.metatrafficMulticastLocatorList.clear();
    builtin.metatrafficUnicastLocatorList.push_back(Loopback());
    builtin.initialPeersList.clear();
    builtin.initialPeersList.push_back(Loopback());
    qos.wire_protocol().default_unicast_locator_list.clear();
    qos.wire_protocol().default_unicast_locator_list.push_back(Loopback());
    qos.wire_protocol().default_multicast_locator_list.clear();
  }
  participant_ = factory->create_participant(static_cast<DomainId_t>(options_.domain), qos);
  if (!participant_) {
    throw DdsError("cannot create the DDS participant '" + options_.name + "' on domain " +
                   std::to_string(options_.domain));
  }
  publisher_ = participant_->create_publisher(PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(SUBSCRIBER_QOS_DEFAULT);
  if (!publisher_ || !subscriber_) throw DdsError("cannot create the DDS publisher/subscriber");
}

Node::~Node() {
  if (!participant_) return;
  for (auto* r : readers_) {
    r->set_listener(nullptr);
    subscriber_->delete_datareader(r);
  }
  for (auto* w : writers_) publisher_->delete_datawriter(w);
  participant_->delete_publisher(publisher_);
  participant_->delete_subscriber(subscriber_);
  for (auto& [name, t] : topics_) participant_->delete_topic(t);
  DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

Topic* Node::TopicFor(const std::string& name, TopicDataType* (*make)()) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = topics_.find(name);
  if (it != topics_.end()) return it->second;
  TypeSupport type(make());
  // Cyclone DDS rejects endpoints that announce Fast DDS's type information.
  type->auto_fill_type_information(false);
  type->auto_fill_type_object(false);
  const std::string type_name = type.get_type_name();
  if (!participant_->find_type(type_name).empty() ||
      type.register_type(participant_) == ReturnCode_t::RETCODE_OK) {
  } else {
    throw DdsError("cannot register DDS type " + type_name);
  }
  Topic* t = participant_->create_topic(name, type_name, TOPIC_QOS_DEFAULT);
  if (!t) throw DdsError("cannot create DDS topic " + name);
  topics_[name] = t;
  return t;
}

DataWriter* Node::MakeWriter(Topic* t, const std::string& profile) {
  DataWriter* w = publisher_->create_datawriter_with_profile(t, profile);
  if (!w)
    throw DdsError("cannot create a writer for " + t->get_name() + " with QoS profile '" + profile +
                   "'");
  std::lock_guard<std::mutex> lock(mutex_);
  writers_.push_back(w);
  return w;
}

DataReader* Node::MakeReader(Topic* t, const std::string& profile, DataReaderListener* l) {
  DataReader* r = subscriber_->create_datareader_with_profile(t, profile, l);
  if (!r)
    throw DdsError("cannot create a reader for " + t->get_name() + " with QoS profile '" + profile +
                   "'");
  std::lock_guard<std::mutex> lock(mutex_);
  readers_.push_back(r);
  return r;
}

void Node::DeleteWriter(DataWriter* w) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto it = writers_.begin(); it != writers_.end(); ++it) {
    if (*it == w) {
      publisher_->delete_datawriter(w);
      writers_.erase(it);
      return;
    }
  }
}

}  // namespace apiary::dds

namespace apiary::dds {

void Node::DeleteReader(eprosima::fastdds::dds::DataReader* r) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto it = readers_.begin(); it != readers_.end(); ++it) {
    if (*it == r) {
      r->set_listener(nullptr);
      subscriber_->delete_datareader(r);
      readers_.erase(it);
      return;
    }
  }
}

}  // namespace apiary::dds
