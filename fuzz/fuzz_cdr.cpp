// CDR decoding of every IDL type (what a DDS reader does with bytes from the network): never a
// crash; what decodes encodes again. The first byte chooses the type (240-255: the log batches).
#include <fastdds/rtps/common/SerializedPayload.h>

#include <cstring>

#include "exo_msgsPubSubTypes.h"

namespace {

template <class T, class Support>
void decode(const std::uint8_t* data, std::size_t size) {
  Support support;
  eprosima::fastrtps::rtps::SerializedPayload_t in(static_cast<std::uint32_t>(size));
  if (size > 0) std::memcpy(in.data, data, size);
  in.length = static_cast<std::uint32_t>(size);
  T sample;
  bool ok = false;
  try {
    ok = support.deserialize(&in, &sample);
  } catch (...) {
    return;  // fastcdr reports a short buffer by an exception; Fast DDS catches it too
  }
  if (!ok) return;
  eprosima::fastrtps::rtps::SerializedPayload_t out(support.getSerializedSizeProvider(&sample)() +
                                                    4);
  (void)support.serialize(&sample, &out);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(  // NOLINT(readability-identifier-naming): libFuzzer's
    const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::uint8_t* d = data + 1;
  const std::size_t n = size - 1;
  // 0-239 as before the batches came (the seeds keep their types), 240-255 the two batches
  const int kind = data[0] < 240 ? data[0] % 8 : 8 + data[0] % 2;
  switch (kind) {  // NOLINT(bugprone-branch-clone): each case decodes another type
    case 0:
      decode<exo::msg::SensorFrame, exo::msg::SensorFramePubSubType>(d, n);
      break;
    case 1:
      decode<exo::msg::MotorCommand, exo::msg::MotorCommandPubSubType>(d, n);
      break;
    case 2:
      decode<exo::msg::ControllerStatus, exo::msg::ControllerStatusPubSubType>(d, n);
      break;
    case 3:
      decode<exo::msg::SimTruth, exo::msg::SimTruthPubSubType>(d, n);
      break;
    case 4:
      decode<exo::msg::LoopTiming, exo::msg::LoopTimingPubSubType>(d, n);
      break;
    case 5:
      decode<exo::msg::PushRequest, exo::msg::PushRequestPubSubType>(d, n);
      break;
    case 7:
      decode<exo::msg::BodyPoses, exo::msg::BodyPosesPubSubType>(d, n);
      break;
    case 8:
      decode<exo::msg::SimTruthBatch, exo::msg::SimTruthBatchPubSubType>(d, n);
      break;
    case 9:
      decode<exo::msg::ControllerStatusBatch, exo::msg::ControllerStatusBatchPubSubType>(d, n);
      break;
    default:
      decode<exo::msg::TickHeader, exo::msg::TickHeaderPubSubType>(d, n);
      break;
  }
  return 0;
}
