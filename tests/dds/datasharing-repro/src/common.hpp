// Shared set-up for the reproduction: a participant configured like
// common/dds/src/node.cpp (--network loopback), QoS from Apiary's
// config/dds/apiary_qos.xml, data sharing overridden per run.
#pragma once
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#ifndef REPRO_QOS_FILE
#define REPRO_QOS_FILE "config/apiary_qos.xml"
#endif

namespace repro {
using namespace eprosima::fastdds::dds;

inline double now_s() {
  using namespace std::chrono;
  return duration<double>(system_clock::now().time_since_epoch()).count();
}
inline double mono_s() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

// Tiny "--key value" parser.
struct Args {
  std::vector<std::string> v;
  Args(int argc, char** argv) : v(argv + 1, argv + argc) {}
  std::string get(const std::string& k, const std::string& def) const {
    for (size_t i = 0; i + 1 < v.size(); ++i)
      if (v[i] == k) return v[i + 1];
    return def;
  }
  int geti(const std::string& k, int def) const { return std::stoi(get(k, std::to_string(def))); }
  double getd(const std::string& k, double def) const {
    return std::stod(get(k, std::to_string(def)));
  }
};

// transport: "shm" = Apiary loopback (SHM + UDPv4 on 127.0.0.1), "udp" = UDPv4 127.0.0.1 only.
inline DomainParticipant* make_participant(int domain, const std::string& name,
                                           const std::string& transport) {
  auto* factory = DomainParticipantFactory::get_instance();
  const char* qf = std::getenv("REPRO_QOS_FILE");
  std::string file = qf && *qf ? qf : REPRO_QOS_FILE;
  if (factory->load_XML_profiles_file(file) != ReturnCode_t::RETCODE_OK)
    throw std::runtime_error("cannot load " + file);
  DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile("apiary_participant", qos) !=
      ReturnCode_t::RETCODE_OK)
    throw std::runtime_error("no apiary_participant profile");
  qos.name(name);
  eprosima::fastrtps::rtps::Locator_t lo;
  eprosima::fastrtps::rtps::IPLocator::setIPv4(lo, 127, 0, 0, 1);
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList.emplace_back("127.0.0.1");
  udp->maxInitialPeersRange = 64;
  udp->sendBufferSize = 4 * 1024 * 1024;
  udp->receiveBufferSize = 4 * 1024 * 1024;
  qos.transport().user_transports.clear();
  if (transport == "shm") {
    auto shm = std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>();
    shm->segment_size(8 * 1024 * 1024);
    qos.transport().user_transports.push_back(shm);
  } else if (transport != "udp") {
    throw std::runtime_error("--transport must be shm or udp");
  }
  qos.transport().user_transports.push_back(udp);
  qos.transport().use_builtin_transports = false;
  auto& b = qos.wire_protocol().builtin;
  b.metatrafficUnicastLocatorList.clear();
  b.metatrafficMulticastLocatorList.clear();
  b.metatrafficUnicastLocatorList.push_back(lo);
  b.initialPeersList.clear();
  b.initialPeersList.push_back(lo);
  qos.wire_protocol().default_unicast_locator_list.clear();
  // Apiary's node.cpp sets the user-data unicast locators to UDPv4 127.0.0.1.
  // REPRO_NO_DEFAULT_UNICAST=1 leaves the list empty instead (Fast DDS then picks locators for
  // every transport, SHM included) to check which transport really carries the data.
  const char* nd = std::getenv("REPRO_NO_DEFAULT_UNICAST");
  if (!(nd && std::string(nd) == "1"))
    qos.wire_protocol().default_unicast_locator_list.push_back(lo);
  qos.wire_protocol().default_multicast_locator_list.clear();
  auto* p = factory->create_participant(static_cast<DomainId_t>(domain), qos);
  if (!p) throw std::runtime_error("cannot create participant");
  return p;
}

inline Topic* make_topic(DomainParticipant* p, TypeSupport type, const std::string& name) {
  type->auto_fill_type_information(false);  // as Apiary's Node::TopicFor
  type->auto_fill_type_object(false);
  if (p->find_type(type.get_type_name()).empty() &&
      type.register_type(p) != ReturnCode_t::RETCODE_OK)
    throw std::runtime_error("register_type failed");
  Topic* t = p->create_topic(name, type.get_type_name(), TOPIC_QOS_DEFAULT);
  if (!t) throw std::runtime_error("create_topic failed " + name);
  return t;
}

// ds: "auto" (Fast DDS default, AUTOMATIC), "off", "on" (ON: fails if impossible), "xml" (as the
// profile says = OFF in Apiary's file).
inline void apply_ds(DataSharingQosPolicy& d, const std::string& ds) {
  if (ds == "auto")
    d.automatic();
  else if (ds == "off")
    d.off();
  else if (ds == "on")
    d.on("");
  else if (ds != "xml")
    throw std::runtime_error("--ds must be auto|off|on|xml");
}
inline const char* ds_kind_name(const DataSharingQosPolicy& d) {
  switch (d.kind()) {
    case DataSharingKind::AUTO:
      return "AUTO";
    case DataSharingKind::ON:
      return "ON";
    case DataSharingKind::OFF:
      return "OFF";
  }
  return "?";
}

inline DataWriterQos writer_qos(Publisher* pub, const std::string& profile, const std::string& ds) {
  DataWriterQos q;
  if (pub->get_datawriter_qos_from_profile(profile, q) != ReturnCode_t::RETCODE_OK)
    throw std::runtime_error("no writer profile " + profile);
  apply_ds(q.data_sharing(), ds);
  return q;
}
inline DataReaderQos reader_qos(Subscriber* sub, const std::string& profile,
                                const std::string& ds) {
  DataReaderQos q;
  if (sub->get_datareader_qos_from_profile(profile, q) != ReturnCode_t::RETCODE_OK)
    throw std::runtime_error("no reader profile " + profile);
  apply_ds(q.data_sharing(), ds);
  return q;
}

inline std::string state_topic(int uav) { return "rt/apiary/uav" + std::to_string(uav) + "/state"; }

}  // namespace repro
