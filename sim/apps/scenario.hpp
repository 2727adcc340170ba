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

/// The range of a number in a scenario: [lo, hi], or (lo, hi] when lo_open. One table for the
/// scenario files (load_scenario) and for the sweeps that vary them (apply_param).
struct Range {
  double lo = 0.0;
  double hi = 0.0;
  bool lo_open = false;
};
namespace limits {
inline constexpr Range kDurationS{0.0, 600.0, true};
inline constexpr Range kSeed{0.0, 2147483647.0};
inline constexpr Range kHeightM{1.0, 2.3};
inline constexpr Range kMassKg{25.0, 200.0};
inline constexpr Range kStrengthScale{0.0, 2.0, true};
inline constexpr Range kReflexDelayS{0.0, 0.5};
inline constexpr Range kCnsDelayS{0.0, 0.5};
inline constexpr Range kStepReactionDelayS{0.0, 1.0};
inline constexpr Range kPushDurationS{0.0, 5.0, true};
inline constexpr Range kPushForceN{0.0, 5000.0};
inline constexpr Range kPushDirectionDeg{-360.0, 360.0};
}  // namespace limits

/// The names of the exo modes (exo.mode) and of the weight presets (exo.preset).
inline const std::vector<std::string> kExoModeNames = {"none", "zero_torque", "assist"};
inline const std::vector<std::string> kPresetNames = {"w1", "w2", "w3"};
inline const std::vector<std::string> kComModelNames = {"trunk_pendulum", "leg_kinematics"};

/// An exo mode by name (one of kExoModeNames).
[[nodiscard]] ExoMode parse_exo_mode(const std::string& name);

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
