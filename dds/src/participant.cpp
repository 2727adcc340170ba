#include "exo/dds/participant.hpp"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include <cstdlib>
#include <fstream>

#ifndef EXO_DDS_QOS_FILE
#define EXO_DDS_QOS_FILE "dds/qos/exohil_qos.xml"
#endif

namespace exo::dds {
namespace {

using eprosima::fastdds::dds::DomainParticipantFactory;
using eprosima::fastrtps::types::ReturnCode_t;

int parse_domain(const std::string& text, const std::string& where) {
  std::size_t used = 0;
  int value = -1;
  try {
    value = std::stoi(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || value < 0 || value > kMaxDomain) {
    throw DdsError(where + ": value '" + text + "': expected a DDS domain id in [0, " +
                   std::to_string(kMaxDomain) + "]");
  }
  return value;
}

const char* profile(Timing timing, bool writer) {
  switch (timing) {
    case Timing::kLockstep:
      return writer ? "lockstep_writer" : "lockstep_reader";
    case Timing::kRealtime:
      return writer ? "realtime_writer" : "realtime_reader";
    case Timing::kRealtimeDeadline:
      return writer ? "realtime_deadline_writer" : "realtime_deadline_reader";
    case Timing::kEvent:
      return writer ? "event_writer" : "event_reader";
    case Timing::kRecordLockstep:
      return writer ? "record_lockstep_writer" : "record_reader";
    case Timing::kRecordRealtime:
      return writer ? "record_realtime_writer" : "record_reader";
    case Timing::kLogBatchLockstep:
      return writer ? "log_batch_lockstep_writer" : "log_batch_reader";
    case Timing::kLogBatchRealtime:
      return writer ? "log_batch_realtime_writer" : "log_batch_reader";
    case Timing::kMonitor:
      return writer ? "realtime_writer" : "monitor_reader";
  }
  return "";
}

}  // namespace

int resolve_domain(int requested) {
  if (requested >= 0) return parse_domain(std::to_string(requested), "--domain");
  if (const char* env = std::getenv("EXO_DDS_DOMAIN"); env && *env) {
    return parse_domain(env, "EXO_DDS_DOMAIN");
  }
  return 0;
}

std::string default_qos_path() {
  if (const char* env = std::getenv("EXO_DDS_QOS"); env && *env) return env;
  return EXO_DDS_QOS_FILE;
}

Participant::Participant(int domain, const std::string& qos_path, Transport transport,
                         const std::optional<Security>& security)
    : domain_(domain) {
  if (domain < 0 || domain > kMaxDomain)
    throw DdsError("DDS domain " + std::to_string(domain) + ": expected [0, " +
                   std::to_string(kMaxDomain) + "]");
  if (!std::ifstream(qos_path))
    throw DdsError(qos_path + ": cannot open the DDS QoS profiles file");
  DomainParticipantFactory* factory = DomainParticipantFactory::get_instance();
  // loading the same file twice is harmless: profiles already known are kept
  if (factory->load_XML_profiles_file(qos_path) != ReturnCode_t::RETCODE_OK)
    throw DdsError(qos_path + ": not a valid Fast DDS XML profiles file");
  const std::string name = transport == Transport::kUdp        ? "exohil_participant_udp"
                           : transport == Transport::kShm      ? "exohil_participant_shm"
                           : transport == Transport::kMonitor  ? "exohil_participant_monitor"
                           : transport == Transport::kRecorder ? "exohil_participant_recorder"
                                                               : "exohil_participant";
  if (security) {
    // Fast DDS 2.9.1 takes the security properties from the XML only as literal paths, so they
    // are added to the profile's QoS here (../shared/SECURITY.md)
    check_keystore(*security);
    eprosima::fastdds::dds::DomainParticipantQos qos;
    if (factory->get_participant_qos_from_profile(name, qos) != ReturnCode_t::RETCODE_OK)
      throw DdsError(qos_path + ": no participant profile " + name);
    for (const auto& [key, value] : security_properties(*security))
      qos.properties().properties().emplace_back(key, value);
    participant_ = factory->create_participant(domain, qos);
    if (participant_ == nullptr)
      throw DdsError("DDS-Security: Fast DDS refused the identity '" + security->enclave + "' of " +
                     security->keystore + " on domain " + std::to_string(domain) +
                     " (it names no reason; scripts/keystore.sh -k " + security->keystore +
                     " check)");
  } else {
    participant_ = factory->create_participant_with_profile(domain, name);
  }
  if (participant_ == nullptr)
    throw DdsError(qos_path + ": cannot create a DDS participant on domain " +
                   std::to_string(domain) + " with profile " + name);
  publisher_ = participant_->create_publisher(eprosima::fastdds::dds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(eprosima::fastdds::dds::SUBSCRIBER_QOS_DEFAULT);
  if (publisher_ == nullptr || subscriber_ == nullptr) {
    (void)participant_->delete_contained_entities();
    (void)factory->delete_participant(participant_);
    throw DdsError("DDS: cannot create a publisher and a subscriber on domain " +
                   std::to_string(domain));
  }
}

Participant::~Participant() {
  if (participant_ != nullptr) {
    (void)participant_->delete_contained_entities();
    (void)DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
}

eprosima::fastdds::dds::DataWriter& Participant::create_writer(eprosima::fastdds::dds::Topic& topic,
                                                               Timing timing) {
  eprosima::fastdds::dds::DataWriter* w =
      publisher_->create_datawriter_with_profile(&topic, profile(timing, true));
  if (w == nullptr)
    throw DdsError("DDS: cannot create a writer on " + topic.get_name() + " with profile " +
                   profile(timing, true));
  return *w;
}

eprosima::fastdds::dds::DataReader& Participant::create_reader(eprosima::fastdds::dds::Topic& topic,
                                                               Timing timing) {
  eprosima::fastdds::dds::DataReader* r =
      subscriber_->create_datareader_with_profile(&topic, profile(timing, false));
  if (r == nullptr)
    throw DdsError("DDS: cannot create a reader on " + topic.get_name() + " with profile " +
                   profile(timing, false));
  return *r;
}

}  // namespace exo::dds
