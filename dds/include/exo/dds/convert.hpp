// dds/include/exo/dds/convert.hpp
#pragma once
#include <array>
#include <cstdint>

#include "exo/controller/controller.hpp"
#include "exo/dds/loop.hpp"
#include "exo_msgs.h"

namespace exo::dds {

/// An Eigen vector's N first components into a message's array.
template <std::size_t N, class Vector>
void to_array(const Vector& v, std::array<double, N>& out) noexcept {
  for (std::size_t i = 0; i < N; ++i) out[i] = v[static_cast<Eigen::Index>(i)];
}

/// Nanoseconds of the steady clock: the publish_time_ns of a TickHeader.
[[nodiscard]] std::uint64_t steady_now_ns() noexcept;

/// The controller's sensor frame as a message: header.tick = sequence, header.sim_time_s = time_s.
/// The feet's CoP (not in the controller's frame) is left as it is in out.
void to_msg(const controller::SensorFrame& in, msg::SensorFrame& out) noexcept;
/// ... and back (bit for bit: NaN stays NaN).
void from_msg(const msg::SensorFrame& in, controller::SensorFrame& out) noexcept;

/// The controller's command for the tick of header as a message: every joint in torque mode with
/// tau_command_nm, the current it implies alongside.
void to_msg(const controller::JointCommand& in, const msg::TickHeader& header,
            msg::MotorCommand& out) noexcept;

/// The controller's status after a tick, with the desired torques of that tick's command, as a
/// message (the fields the IDL names).
void to_msg(const controller::ControllerStatus& in, const controller::JointCommand& command,
            const msg::TickHeader& header, double tick_compute_us,
            msg::ControllerStatus& out) noexcept;

/// ... and back: the fields the message carries (the rest of out is left as it was).
void from_msg(const msg::ControllerStatus& in, controller::ControllerStatus& out) noexcept;

/// One loop's timing message: its figures, the gate of its input stream (last tick, lost, stale,
/// invalid plus extra_invalid: inputs the process refused after the gate), the ticks without a
/// fresh input and its watchdog.
void to_msg(const LoopFigures& loop, const SequenceGate& inputs, std::uint64_t missed,
            std::uint64_t extra_invalid, bool watchdog_active, std::uint64_t watchdog_trips,
            const msg::TickHeader& header, msg::LoopTiming& out) noexcept;

}  // namespace exo::dds
