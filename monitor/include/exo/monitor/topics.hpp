// monitor/include/exo/monitor/topics.hpp: exohil's DDS topics as the monitor sees them: a name, a
// type, and each numeric field of a sample as a named signal. Signal names are stable across runs
// (a saved dashboard layout stays valid): "<topic>/<field>" for a scalar and
// "<topic>/<field>/<element>" for an array, the element named after the joint, cuff or axis of
// idl/exo_msgs.idl (e.g. "sim/truth/cuff_force_n/right_shank/x",
// "exo/status/tau_desired_nm/right_knee_flex_ext"); sim/poses' links by their index in the
// message ("sim/poses/human/0/x", ".../qw": the URDFs give the names, exo_monitor's hello too).
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "exo_msgs.h"

namespace exo::monitor {

enum class Topic : std::uint8_t {
  kSensors = 0,
  kCommand,
  kStatus,
  kTruth,
  kSimTiming,
  kControllerTiming,
  kPush,
  kPoses,
};
inline constexpr std::size_t kTopics = 8;
inline constexpr std::array<Topic, kTopics> kAllTopics = {
    Topic::kSensors,   Topic::kCommand,          Topic::kStatus, Topic::kTruth,
    Topic::kSimTiming, Topic::kControllerTiming, Topic::kPush,   Topic::kPoses};

/// The DDS topic name (exo::dds::k*Topic).
[[nodiscard]] const char* topic_name(Topic t) noexcept;
/// The IDL type's full name, as an omgidl schema names it ("exo::msg::SimTruth").
[[nodiscard]] const char* type_name(Topic t) noexcept;

/// The signals of a topic's samples, in the order flatten() writes their values.
[[nodiscard]] const std::vector<std::string>& signal_names(Topic t);

/// A sample's values in the order of signal_names (out: at least signal_names(t).size()). M: one
/// of the seven message types (instantiated in topics.cpp).
template <class M>
void flatten(const M& m, double* out) noexcept;

/// The topic's Foxglove channel id (1, 2, ...: the bridge and the samples sent on it agree).
[[nodiscard]] constexpr std::uint32_t channel_id(Topic t) noexcept {
  return static_cast<std::uint32_t>(t) + 1;
}

}  // namespace exo::monitor
