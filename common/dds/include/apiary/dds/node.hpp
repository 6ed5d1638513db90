// One DDS participant of an Apiary process, with its topics, writers and readers.
//
// Owns every entity it creates and deletes them in order. QoS comes from the XML profiles
// (config/dds/apiary_qos.xml); the network is either loopback-only (UDPv4 on 127.0.0.1,
// unicast discovery, no multicast: for the demo and the tests) or Fast DDS's default.
// Every create_* result is checked; a failure throws DdsError naming the entity.
// Listeners must outlive their readers: declare them before the Node, or DeleteReader().
#pragma once

#include <fastdds/dds/domain/DomainParticipant.hpp>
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
#include <stdexcept>
#include <string>
#include <vector>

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
};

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

 private:
  eprosima::fastdds::dds::Topic* TopicFor(const std::string& name,
                                          eprosima::fastdds::dds::TopicDataType* (*make)());
  eprosima::fastdds::dds::DataWriter* MakeWriter(eprosima::fastdds::dds::Topic* t,
                                                 const std::string& profile);
  eprosima::fastdds::dds::DataReader* MakeReader(eprosima::fastdds::dds::Topic* t,
                                                 const std::string& profile,
                                                 eprosima::fastdds::dds::DataReaderListener* l);

  NodeOptions options_;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
  std::vector<eprosima::fastdds::dds::DataWriter*> writers_;
  std::vector<eprosima::fastdds::dds::DataReader*> readers_;
  std::mutex mutex_;
};

}  // namespace apiary::dds
