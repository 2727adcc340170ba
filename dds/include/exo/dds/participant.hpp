// dds/include/exo/dds/participant.hpp
#pragma once
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <chrono>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>

#include "exo/dds/security.hpp"

namespace exo::dds {

/// A DDS set-up that cannot go on (bad domain, unreadable QoS file, an entity DDS refuses to
/// create).
class DdsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The topics of ../shared/DESIGN.md.
inline constexpr const char* kSensorsTopic = "exo/sensors";
inline constexpr const char* kCommandTopic = "exo/command";
inline constexpr const char* kStatusTopic = "exo/status";
inline constexpr const char* kTruthTopic = "sim/truth";
inline constexpr const char* kPushTopic = "sim/perturbation";
inline constexpr const char* kSimTimingTopic = "sim/timing";
inline constexpr const char* kControllerTimingTopic = "exo/timing";
inline constexpr const char* kPosesTopic = "sim/poses";
/// sim/truth and exo/status in batches of up to msg::LOG_BATCH_TICKS ticks, for exo_record
inline constexpr const char* kTruthLogTopic = "sim/truth_log";
inline constexpr const char* kStatusLogTopic = "exo/status_log";

/// The highest domain id whose RTPS ports fit the UDP port range with the default port mapping.
inline constexpr int kMaxDomain = 232;

/// The DDS domain: requested if >= 0 (a --domain option), else EXO_DDS_DOMAIN, else 0. Two runs on
/// one host in different domains do not see each other. Throws DdsError naming the bad value.
[[nodiscard]] int resolve_domain(int requested = -1);

/// The QoS profiles file: EXO_DDS_QOS if set, else the one shipped in dds/qos/.
[[nodiscard]] std::string default_qos_path();

/// Which QoS profile pair of the XML file a reader or writer takes.
enum class Timing {
  /// best-effort, keep-last 8: the lockstep processes resend a frame whose answer is late (cheaper
  /// on these machines than DDS's reliable protocol; see the QoS file)
  kLockstep,
  kRealtime,  ///< best-effort, keep-last 1: the newest sample (the watchdogs are in the processes)
  kRealtimeDeadline,  ///< kRealtime with a 3 ms DDS deadline on writer and reader
  kEvent,             ///< reliable, transient-local: every push, also to a late reader
  /// logged topics (poses, timing): a writer keeps every sample and blocks when a reader
  /// lags; readers (both record kinds) keep every sample
  kRecordLockstep,
  kRecordRealtime,  ///< logged topics in real time: the writer keeps the last 512, never blocks
  /// the batches of sim/truth_log and exo/status_log (kRecordLockstep's, sized for samples of
  /// 25 ticks: the writer keeps 64 of them, 1.6 s; the reader every one)
  kLogBatchLockstep,
  kLogBatchRealtime,  ///< the batches in real time: the writer keeps the last 32, never blocks
  /// a watcher (exo_monitor, on every topic): best-effort, keep-last 1024 (it takes every 20 ms);
  /// the writer side is kRealtime's. A watcher that lags never makes the loop's processes send
  /// anything again (see exo_monitor.cpp)
  kMonitor,
};

/// The writers of the per-tick sim/truth and exo/status, which only watchers read (exo_record
/// reads the batches): best-effort, as their readers are. A reliable Fast DDS 2.9 writer allocates
/// about 10 times per write on the loop's thread, with a best-effort reader too (alloc_test.cpp).
inline constexpr Timing kWatchedTiming = Timing::kRealtime;

/// The transports a participant uses.
enum class Transport {
  kDefault,   ///< the processes' own: UDPv4 (see the QoS file: shared memory and kill -9)
  kUdp,       ///< UDPv4 only
  kShm,       ///< shared memory only
  kMonitor,   ///< UDPv4 with a 4 MiB receive buffer: exo_monitor, which does not run in real time
  kRecorder,  ///< the same for exo_record (a reliable reader that overflows makes the loop resend)
};

/// One DomainParticipant with its publisher and subscriber, on a domain, with the project's QoS
/// profiles loaded. Creates topics on demand (one per name); not copyable.
class Participant {
 public:
  /// security: the identity it joins with (DDS-Security; security.hpp), by default the
  /// process's (set_process_security), none: plain DDS. A bad keystore throws DdsError naming
  /// the file.
  explicit Participant(int domain, const std::string& qos_path = default_qos_path(),
                       Transport transport = Transport::kDefault,
                       const std::optional<Security>& security = process_security());
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  [[nodiscard]] int domain() const noexcept { return domain_; }

  /// The topic of this name and type (PubSubType: a fastddsgen type support class).
  template <class PubSubType>
  eprosima::fastdds::dds::Topic& topic(const std::string& name) {
    auto it = topics_.find(name);
    if (it != topics_.end()) return *it->second;
    eprosima::fastdds::dds::TypeSupport type(new PubSubType());
    const std::string& type_name = type.get_type_name();
    if (participant_->find_type(type_name).empty() &&
        type.register_type(participant_) != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK)
      throw DdsError("DDS: cannot register type " + type_name);
    eprosima::fastdds::dds::Topic* t =
        participant_->create_topic(name, type_name, eprosima::fastdds::dds::TOPIC_QOS_DEFAULT);
    if (t == nullptr) throw DdsError("DDS: cannot create topic " + name);
    topics_.emplace(name, t);
    return *t;
  }

  eprosima::fastdds::dds::DataWriter& create_writer(eprosima::fastdds::dds::Topic& topic,
                                                    Timing timing);
  eprosima::fastdds::dds::DataReader& create_reader(eprosima::fastdds::dds::Topic& topic,
                                                    Timing timing);

 private:
  int domain_;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
};

/// A typed writer of one topic (T: the generated type, PubSubType: its type support).
template <class T, class PubSubType>
class Writer {
 public:
  Writer(Participant& participant, const std::string& topic, Timing timing)
      : writer_(&participant.create_writer(participant.topic<PubSubType>(topic), timing)) {}

  /// Publishes one sample; false when DDS refuses it (e.g. a reliable history full for too long).
  bool write(const T& sample) { return writer_->write(const_cast<T*>(&sample)); }
  /// Blocks until every matched reliable reader has acknowledged every sample written, or the
  /// timeout passes; true when all have (call before leaving, so nothing in flight is lost).
  bool wait_acknowledged(std::chrono::milliseconds timeout) {
    const auto s = std::chrono::duration_cast<std::chrono::seconds>(timeout);
    const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(timeout - s);
    return writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(
               static_cast<std::int32_t>(s.count()), static_cast<std::uint32_t>(ns.count()))) ==
           eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
  }
  /// Readers currently matched.
  [[nodiscard]] int matched() const {
    eprosima::fastdds::dds::PublicationMatchedStatus s;
    (void)writer_->get_publication_matched_status(s);
    return s.current_count;
  }

 private:
  eprosima::fastdds::dds::DataWriter* writer_;
};

/// A typed reader of one topic, with a wait on data availability.
template <class T, class PubSubType>
class Reader {
 public:
  Reader(Participant& participant, const std::string& topic, Timing timing)
      : reader_(&participant.create_reader(participant.topic<PubSubType>(topic), timing)) {
    reader_->get_statuscondition().set_enabled_statuses(
        eprosima::fastdds::dds::StatusMask::data_available());
    (void)waitset_.attach_condition(reader_->get_statuscondition());
    active_.reserve(4);  // wait() fills it: nothing allocated per call
  }

  /// The next valid sample, if one is waiting (never blocks).
  bool take(T& sample) {
    eprosima::fastdds::dds::SampleInfo info;
    while (reader_->take_next_sample(&sample, &info) ==
           eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) return true;
    }
    return false;
  }
  /// The next valid sample and which writer sent it (info.publication_handle), if one is waiting.
  bool take(T& sample, eprosima::fastdds::dds::SampleInfo& info) {
    while (reader_->take_next_sample(&sample, &info) ==
           eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) return true;
    }
    return false;
  }
  /// Blocks until data is available or the timeout passes; true when data is available.
  bool wait(std::chrono::nanoseconds timeout) {
    if (reader_->get_unread_count() > 0) return true;
    const auto s = std::chrono::duration_cast<std::chrono::seconds>(timeout);
    const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(timeout - s);
    (void)waitset_.wait(active_,
                        eprosima::fastrtps::Duration_t(static_cast<std::int32_t>(s.count()),
                                                       static_cast<std::uint32_t>(ns.count())));
    return reader_->get_unread_count() > 0;
  }
  /// Times the reader's DDS deadline passed without a sample (0 without a deadline QoS).
  [[nodiscard]] int deadline_missed() const {
    eprosima::fastdds::dds::RequestedDeadlineMissedStatus s;
    (void)reader_->get_requested_deadline_missed_status(s);
    return s.total_count;
  }
  /// Writers currently matched.
  [[nodiscard]] int matched() const {
    eprosima::fastdds::dds::SubscriptionMatchedStatus s;
    (void)reader_->get_subscription_matched_status(s);
    return s.current_count;
  }

 private:
  eprosima::fastdds::dds::DataReader* reader_;
  eprosima::fastdds::dds::WaitSet waitset_;
  eprosima::fastdds::dds::ConditionSeq active_;
};

/// Polls until every given reader and writer has matched at least `peers` peers (discovery done),
/// or the timeout passes; true when all have.
template <class... Endpoints>
bool wait_matched_peers(std::chrono::milliseconds timeout, int peers,
                        const Endpoints&... endpoints) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (((endpoints.matched() < peers) || ...)) {
    if (std::chrono::steady_clock::now() >= end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

/// wait_matched_peers with one peer each.
template <class... Endpoints>
bool wait_matched(std::chrono::milliseconds timeout, const Endpoints&... endpoints) {
  return wait_matched_peers(timeout, 1, endpoints...);
}

}  // namespace exo::dds
