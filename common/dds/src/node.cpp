#include "apiary/dds/node.hpp"

#include "apiary/log.hpp"

#include <fastdds/rtps/common/Token.h>
#include <fastdds/rtps/participant/ParticipantDiscoveryInfo.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <unistd.h>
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

std::string DefaultSecurityDir() {
  if (const char* env = std::getenv("APIARY_SECURITY_DIR"); env && *env) return env;
  return "";
}

std::string CommonName(const std::string& subject) {
  // RFC 2253 ("CN=a,O=b") or OpenSSL's one-line form ("/O=b/CN=a").
  for (std::size_t at = 0; (at = subject.find("CN=", at)) != std::string::npos; at += 3) {
    if (at != 0 && subject[at - 1] != ',' && subject[at - 1] != '/' && subject[at - 1] != ' ')
      continue;
    const std::size_t from = at + 3;
    const std::size_t end = subject.find_first_of(",/", from);
    return subject.substr(from, end == std::string::npos ? std::string::npos : end - from);
  }
  return "";
}

void Node::Watch::on_participant_discovery(
    DomainParticipant*, eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) {
  using Status = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo::DISCOVERY_STATUS;
  const auto& prefix = info.info.m_guid.guidPrefix;
  std::lock_guard<std::mutex> lock(mutex_);
  if (info.status == Status::REMOVED_PARTICIPANT || info.status == Status::DROPPED_PARTICIPANT) {
    auto it = peers_.find(prefix);
    if (it != peers_.end()) it->second.alive = false;
    return;
  }
  Peer p;
  p.name = info.info.m_participantName.to_string();

#if HAVE_SECURITY
  if (const std::string* sn = eprosima::fastrtps::rtps::DataHolderHelper::find_property_value(
          info.info.identity_token_, "dds.cert.sn")) {
    p.subject = *sn;
  }
#endif
  peers_[prefix] = p;
}

std::optional<Peer> Node::Watch::Find(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix) const {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = peers_.find(prefix);
  if (it == peers_.end()) return std::nullopt;
  return it->second;
}

std::optional<Peer> Node::PeerOf(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix) const {
  return watch_.Find(prefix);
}

eprosima::fastrtps::rtps::GuidPrefix_t Node::prefix() const {
  return participant_->guid().guidPrefix;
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

// The DDS Security plugins, with the identity directory's six files (each checked first:
// Fast DDS says only "cannot create the participant" about a missing or bad one).
void ConfigureSecurity(eprosima::fastrtps::rtps::PropertyPolicy& props, const std::string& dir) {
  struct File {
    const char* name;
    const char* property;
  };
  const File files[] = {
      {"identity_ca.pem", "dds.sec.auth.builtin.PKI-DH.identity_ca"},
      {"cert.pem", "dds.sec.auth.builtin.PKI-DH.identity_certificate"},
      {"key.pem", "dds.sec.auth.builtin.PKI-DH.private_key"},
      {"permissions_ca.pem", "dds.sec.access.builtin.Access-Permissions.permissions_ca"},
      {"governance.p7s", "dds.sec.access.builtin.Access-Permissions.governance"},
      {"permissions.p7s", "dds.sec.access.builtin.Access-Permissions.permissions"},
  };
  std::string abs = dir;
  if (char* real = realpath(dir.c_str(), nullptr)) {
    abs = real;
    std::free(real);
  } else {
    throw DdsError("--security = '" + dir +
                   "': no such directory (make one with "
                   "scripts/apiary-security.sh, docs/security.md)");
  }
  auto& p = props.properties();
  p.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
  p.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
  p.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
  for (const File& f : files) {
    const std::string path = abs + "/" + f.name;
    if (access(path.c_str(), R_OK) != 0) {
      throw DdsError("--security = '" + dir + "': " + f.name +
                     " is missing or unreadable: an identity directory holds identity_ca.pem, "
                     "cert.pem, key.pem, permissions_ca.pem, governance.p7s and permissions.p7s");
    }
    p.emplace_back(f.property, "file://" + path);
  }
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
    // User data: left to the transports' defaults, which are the shared-memory locator and
    // UDP on the whitelisted 127.0.0.1 (an explicit 127.0.0.1 list here made every sample
    // travel by UDP, SHM unused: docs/dds.md, "Where the round trip goes").
    qos.wire_protocol().default_unicast_locator_list.clear();
    qos.wire_protocol().default_multicast_locator_list.clear();
  }
  if (secure()) {
    ConfigureSecurity(qos.properties(), options_.security_dir);
  } else {
    log::Warning("DDS Security is OFF (plain mode): '" + options_.name +
                 "' neither authenticates nor encrypts; anyone on the network can read and "
                 "forge Apiary samples. Use --security DIR or APIARY_SECURITY_DIR "
                 "(docs/security.md).");
  }
  participant_ = factory->create_participant(static_cast<DomainId_t>(options_.domain), qos, &watch_,
                                             StatusMask::none());
  if (!participant_) {
    throw DdsError("cannot create the DDS participant '" + options_.name + "' on domain " +
                   std::to_string(options_.domain) +
                   (secure() ? " with the identity in '" + options_.security_dir +
                                   "' (a certificate or permissions not signed by its CAs, "
                                   "expired, or whose subject does not match the grant)"
                             : std::string()));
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
                   "'" +
                   (secure() ? " (security on: does this identity's permissions grant it?)" : ""));
  std::lock_guard<std::mutex> lock(mutex_);
  writers_.push_back(w);
  return w;
}

DataReader* Node::MakeReader(Topic* t, const std::string& profile, DataReaderListener* l) {
  DataReader* r = subscriber_->create_datareader_with_profile(t, profile, l);
  if (!r)
    throw DdsError("cannot create a reader for " + t->get_name() + " with QoS profile '" + profile +
                   "'" +
                   (secure() ? " (security on: does this identity's permissions grant it?)" : ""));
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
