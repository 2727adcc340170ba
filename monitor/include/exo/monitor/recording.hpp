// monitor/include/exo/monitor/recording.hpp: samples as their CDR bytes (as DDS carries them, with
// the encapsulation header) and an MCAP file of chosen topics, each channel with its message type
// as an omgidl schema of the IDL text. Shared by exo_record --mcap and exo_monitor (which also
// sends the same bytes to its Foxglove clients).
#pragma once
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "exo/monitor/mcap_writer.hpp"
#include "exo/monitor/topics.hpp"
#include "exo_msgsPubSubTypes.h"

namespace exo::monitor {

/// Serializes samples into one reused buffer; the bytes stay valid until the next call.
class CdrSerializer {
 public:
  std::span<const std::uint8_t> operator()(msg::SensorFrame& m) { return run(sensors_, m); }
  std::span<const std::uint8_t> operator()(msg::MotorCommand& m) { return run(command_, m); }
  std::span<const std::uint8_t> operator()(msg::ControllerStatus& m) { return run(status_, m); }
  std::span<const std::uint8_t> operator()(msg::SimTruth& m) { return run(truth_, m); }
  std::span<const std::uint8_t> operator()(msg::LoopTiming& m) { return run(timing_, m); }
  std::span<const std::uint8_t> operator()(msg::PushRequest& m) { return run(push_, m); }
  std::span<const std::uint8_t> operator()(msg::BodyPoses& m) { return run(poses_, m); }

 private:
  template <class Type, class T>
  std::span<const std::uint8_t> run(Type& type, T& m) {
    if (!type.serialize(&m, &payload_)) return {};
    return {payload_.data, payload_.length};
  }
  msg::SensorFramePubSubType sensors_;
  msg::MotorCommandPubSubType command_;
  msg::ControllerStatusPubSubType status_;
  msg::SimTruthPubSubType truth_;
  msg::LoopTimingPubSubType timing_;
  msg::PushRequestPubSubType push_;
  msg::BodyPosesPubSubType poses_;
  eprosima::fastrtps::rtps::SerializedPayload_t payload_{1 << 16};
};

/// An MCAP file with one "cdr" channel per topic given, each with its type's omgidl schema.
class TopicMcap {
 public:
  TopicMcap(const std::string& path, const std::string& idl_text, std::span<const Topic> topics);
  /// One sample's CDR bytes; time: when it was received (ns since the epoch). A topic not given
  /// to the constructor is ignored.
  void write(Topic topic, std::span<const std::uint8_t> cdr, std::uint64_t time_ns);
  /// A channel of JSON messages with a JSON Schema (e.g. foxglove.SceneUpdate); its id.
  std::uint16_t add_json_channel(const std::string& topic, const std::string& schema_name,
                                 std::string_view json_schema);
  /// One JSON message on a channel of add_json_channel.
  void write_json(std::uint16_t channel, std::string_view text, std::uint64_t time_ns);
  void close() { w_.close(); }
  [[nodiscard]] std::uint64_t messages() const noexcept { return w_.messages(); }
  [[nodiscard]] std::uint32_t chunks() const noexcept { return w_.chunks(); }

 private:
  McapWriter w_;
  std::vector<int> channel_;  // per Topic: its channel id, -1 when not recorded
  std::uint32_t sequence_ = 0;
};

/// The wall clock, ns since the epoch (MCAP log times, Foxglove receive times).
[[nodiscard]] std::uint64_t wall_ns() noexcept;

}  // namespace exo::monitor
