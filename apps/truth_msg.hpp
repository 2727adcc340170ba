// apps/truth_msg.hpp: the simulator's truth of one tick, with the command the actuators were
// given during it, as the sim/truth message and back, bit for bit. With the apps, not in sim/ or
// dds/: the simulator never depends on DDS, the DDS layer never on the simulator.
#pragma once
#include "exo/sim/simulator.hpp"
#include "exo_msgs.h"

namespace exo::apps {

void to_msg(const sim::Truth& truth, const sim::ExoCommand& applied, const msg::TickHeader& header,
            msg::SimTruth& out) noexcept;
void from_msg(const msg::SimTruth& in, sim::Truth& truth, sim::ExoCommand& applied) noexcept;

/// The exoskeleton's sensor readings as the exo/sensors message (header.tick = sensors.tick), the
/// feet's CoP included: what the controller's in-process frame holds, bit for bit.
void to_msg(const sim::ExoSensors& sensors, msg::SensorFrame& out) noexcept;

/// An exo/command message as the actuators' setpoints: torque per joint, 0 for a joint off. False,
/// with every setpoint 0, when the message is malformed (a non-finite setpoint, an unknown mode, or
/// current mode, which the simulated actuators do not take).
[[nodiscard]] bool from_msg(const msg::MotorCommand& in, sim::ExoCommand& out) noexcept;

/// The bodies' poses as the sim/poses message (header.tick and sim_time_s from poses; at most 16
/// links per body, the models have 13).
void to_msg(const sim::BodyPoses& poses, const msg::TickHeader& header,
            msg::BodyPoses& out) noexcept;
/// A sim/poses message as poses (sized on the first call); false when it is malformed (more than
/// 16 links, a time, position or orientation not finite, an orientation not of unit length within
/// 1e-3).
[[nodiscard]] bool from_msg(const msg::BodyPoses& in, sim::BodyPoses& out);

}  // namespace exo::apps
