// sim/apps/scenario.hpp: a scenario file (models/scenarios/*.yaml) and the controller
// configuration it implies. Shared by exo_scenario and, later, the DDS processes and the recorder.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "exo/controller/config.hpp"
#include "exo/sim/simulator.hpp"

namespace exo::apps {

enum class ExoMode { kNone, kZeroTorque, kAssist };

struct Criteria {
  std::optional<bool> fell;
  std::optional<double> max_com_drift_m;
  std::optional<double> max_dcm_excursion_m;
  std::optional<int> min_steps;  ///< landed steps of the person (feet leaving and regaining ground)
  std::optional<int> max_steps;
  std::optional<int> min_controller_steps;
  std::optional<int> max_controller_steps;
};

struct Scenario {
  std::string name;
  std::string description;
  double duration_s = 10.0;
  std::uint64_t seed = 1;
  sim::SimParams sim;
  ExoMode mode = ExoMode::kNone;
  std::string preset;
  std::optional<std::string> com_model;  ///< overrides the controller's estimator.com_model
  std::vector<sim::Push> pushes;
  Criteria criteria;
};

/// Loads and validates a scenario; throws common::ConfigError naming the file, key and value.
[[nodiscard]] Scenario load_scenario(const std::string& path);

/// The controller configuration of a scenario: models/controller.yaml (or EXO_CONTROLLER_CONFIG)
/// with the scenario's weight preset and CoM model; in zero-torque mode without stiffness.
[[nodiscard]] controller::ControllerConfig controller_config_for(const Scenario& sc);

/// The controller configuration of a file with a weight preset, an optional CoM model and the
/// mode (zero torque: no stiffness).
[[nodiscard]] controller::ControllerConfig controller_config(
    const std::string& path, ExoMode mode, const std::string& preset,
    const std::optional<std::string>& com_model);

/// "none", "zero_torque" or "assist".
[[nodiscard]] const char* to_string(ExoMode mode) noexcept;

}  // namespace exo::apps
