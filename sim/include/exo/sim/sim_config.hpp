// sim/include/exo/sim/sim_config.hpp
#pragma once
#include <string>

#include "exo/sim/simulator.hpp"

namespace exo::sim {

/// Loads and validates models/sim.yaml into params (the subject and the seed are left as they
/// are). Throws exo::common::ConfigError naming the file, key and value.
void load_sim_params(const std::string& path, SimParams& params);

/// models/sim.yaml of the source tree, or EXO_SIM_CONFIG when set.
[[nodiscard]] std::string default_sim_config_path();

}  // namespace exo::sim
