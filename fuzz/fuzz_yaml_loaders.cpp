// Every YAML loader: a scenario, a sweep spec, a joint map, the controller's configuration and the
// simulator's. Bad input must end in an exception that names the problem (std::exception), never
// a crash. The first byte chooses the loader; the rest is the file.
#include <cstdint>
#include <exception>
#include <string>

#include "exo/controller/config.hpp"
#include "exo/controller/types.hpp"
#include "exo/hil/joint_map.hpp"
#include "exo/sim/sim_config.hpp"
#include "fuzz_util.hpp"
#include "scenario.hpp"
#include "sweep.hpp"

extern "C" int LLVMFuzzerTestOneInput(  // NOLINT(readability-identifier-naming): libFuzzer's
    const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string path = exo::fuzz::write_input(data + 1, size - 1, ".yaml");
  try {
    switch (data[0] % 5) {
      case 0:
        (void)exo::apps::load_scenario(path);
        break;
      case 1:
        (void)exo::apps::load_sweep(path);
        break;
      case 2:
        (void)exo::hil::load_joint_map(path, exo::controller::kJointNames, data[0] & 8);
        break;
      case 3:
        (void)exo::controller::parse_controller_config(
            std::string(reinterpret_cast<const char*>(data) + 1, size - 1), "fuzz",
            (data[0] & 8) != 0 ? "paper" : "default");
        break;
      default: {
        exo::sim::SimParams p;
        exo::sim::load_sim_params(path, p);
      }
    }
  } catch (const std::exception&) {
  }
  return 0;
}
