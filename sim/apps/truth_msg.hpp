// sim/apps/truth_msg.hpp: the simulator's truth of one tick, with the command the actuators were
// given during it, as the sim/truth message and back, bit for bit. With the apps, not in sim/ or
// dds/: the simulator never depends on DDS, the DDS layer never on the simulator.
#pragma once
#include "exo/sim/simulator.hpp"
#include "exo_msgs.h"

namespace exo::apps {

void to_msg(const sim::Truth& truth, const sim::ExoCommand& applied, const msg::TickHeader& header,
            msg::SimTruth& out) noexcept;
void from_msg(const msg::SimTruth& in, sim::Truth& truth, sim::ExoCommand& applied) noexcept;

}  // namespace exo::apps
