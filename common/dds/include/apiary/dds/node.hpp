// One DDS participant of an Apiary process, with its topics, writers and readers.
//
// Owns every entity it creates and deletes them in order. QoS comes from the XML profiles
// (config/dds/apiary_qos.xml); the network is either loopback-only (UDPv4 on 127.0.0.1,
// unicast discovery, no multicast: for the demo and the tests) or Fast DDS's default.
// Every create_* result is checked; a failure throws DdsError naming the entity.
// With a security directory (docs/security.md) the participant authenticates with PKI-DH,
// is access-controlled by its signed permissions and encrypts its data; without one it
// runs in plain mode and says so loudly in the log. The node keeps the remote participants
// it has discovered (name, certificate subject), so roles can check who sent a sample.
// Listeners must outlive their readers: declare them before the Node, or DeleteReader().
#pragma once

#include <fastdds/rtps/common/Guid.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "apiary/log.hpp"

namespace apiary::dds {

class DdsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class Network {
  kLoopback,  // 127.0.0.1 only; every participant of the domain on this host
  kDefault,   // Fast DDS's builtin transports (multicast discovery, SHM + UDP)
};

struct NodeOptions {
  int domain = 0;  // 0 .. 232
  Network network = Network::kLoopback;
  std::string qos_file;  // empty: DefaultQosFile()
  std::string name = "apiary";
  // A process's identity directory (apiary-security.sh): identity_ca.pem,
  // permissions_ca.pem, governance.p7s, cert.pem, key.pem, permissions.p7s. Empty: plain.
  std::string security_dir;
};

// APIARY_SECURITY_DIR if set, else empty (plain mode).
std::string DefaultSecurityDir();

// A remote participant as discovered.
struct Peer {
  std::string name;     // its participant name (anyone can claim any name in plain mode)
  std::string subject;  // its certificate's subject (security on), else empty
  bool alive = true;    // false once it has left or its lease expired
};

// The CN of a certificate subject ("CN=agent3,O=Apiary" -> "agent3"); empty if none.
std::string CommonName(const std::string& subject);

// APIARY_QOS_FILE if set, else the repository's config/dds/apiary_qos.xml.
std::string DefaultQosFile();
// "loopback" or "default"; throws std::invalid_argument naming the flag otherwise.
Network ParseNetwork(const std::string& s);

class Node {
 public:
  explicit Node(const NodeOptions& options);
  ~Node();
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  // Registers the type (once) and creates the topic (once per name).
  template <class PubSubType>
  eprosima::fastdds::dds::Topic* TopicOf(const std::string& name) {
    return TopicFor(
        name, [] { return static_cast<eprosima::fastdds::dds::TopicDataType*>(new PubSubType()); });
  }

  // Creates a writer or reader with the QoS of an XML profile.
  template <class PubSubType>
  eprosima::fastdds::dds::DataWriter* Writer(const std::string& topic, const std::string& profile) {
    return MakeWriter(TopicOf<PubSubType>(topic), profile);
  }
  template <class PubSubType>
  eprosima::fastdds::dds::DataReader* Reader(const std::string& topic, const std::string& profile,
                                             eprosima::fastdds::dds::DataReaderListener* listener) {
    return MakeReader(TopicOf<PubSubType>(topic), profile, listener);
  }
  void DeleteWriter(eprosima::fastdds::dds::DataWriter* w);
  // Detaches the listener and deletes the reader: call it before a listener dies.
  void DeleteReader(eprosima::fastdds::dds::DataReader* r);

  eprosima::fastdds::dds::DomainParticipant* participant() const { return participant_; }
  int domain() const { return options_.domain; }
  bool secure() const { return !options_.security_dir.empty(); }
  // The participant a sample came from (the writer GUID's prefix), if discovered.
  std::optional<Peer> PeerOf(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix) const;
  // This participant's own GUID prefix.
  eprosima::fastrtps::rtps::GuidPrefix_t prefix() const;

 private:
  eprosima::fastdds::dds::Topic* TopicFor(const std::string& name,
                                          eprosima::fastdds::dds::TopicDataType* (*make)());
  eprosima::fastdds::dds::DataWriter* MakeWriter(eprosima::fastdds::dds::Topic* t,
                                                 const std::string& profile);
  eprosima::fastdds::dds::DataReader* MakeReader(eprosima::fastdds::dds::Topic* t,
                                                 const std::string& profile,
                                                 eprosima::fastdds::dds::DataReaderListener* l);

  class Watch : public eprosima::fastdds::dds::DomainParticipantListener {
   public:
    void on_participant_discovery(
        eprosima::fastdds::dds::DomainParticipant*,
        eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override;
    std::optional<Peer> Find(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix) const;

   private:
    mutable std::mutex mutex_;
    std::map<eprosima::fastrtps::rtps::GuidPrefix_t, Peer> peers_;
  };

  NodeOptions options_;
  Watch watch_;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
  std::vector<eprosima::fastdds::dds::DataWriter*> writers_;
  std::vector<eprosima::fastdds::dds::DataReader*> readers_;
  std::mutex mutex_;
};

// DataWriter::write with its result checked: a write that returns false reaches no reader
// (Fast DDS says nothing; with data sharing on, a state writer stalled like this for good:
// docs/dds.md). Logged through `throttle` with `what` named; returns the result.
inline bool CheckedWrite(eprosima::fastdds::dds::DataWriter* writer, void* sample,
                         const std::string& what, log::Throttle& throttle) {
  if (writer->write(sample)) return true;
  throttle.Warning("write " + what, "could not write " + what + " (DataWriter::write failed)");
  return false;
}

}  // namespace apiary::dds
