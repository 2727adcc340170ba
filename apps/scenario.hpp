// apps/scenario.hpp: a scenario file (models/scenarios/*.yaml) and the controller
// configuration it implies. Shared by exo_scenario and, later, the DDS processes and the recorder.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "exo/common/yaml_reader.hpp"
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
inline constexpr Range kPushTorqueNm{0.0, 2000.0};
inline constexpr Range kStepLengthGain{0.1, 2.0};
inline constexpr Range kSwingDurationS{0.1, 2.0};
inline constexpr Range kMaxSteps{0.0, 100.0};
inline constexpr Range kStanceWidthM{0.0, 0.6};
inline constexpr Range kStanceLengthM{0.0, 0.8};
inline constexpr Range kStanceAngleDeg{0.0, 90.0};
}  // namespace limits

/// m g h of the reference subject (1.68 m, 67.7 kg: the CoM 0.83 m above the ankles), N m/rad:
/// the unit of human.ankle_stiffness_mgh
inline constexpr double kReferenceMghNm = 67.7 * 9.81 * 0.83;

namespace limits {}  // namespace limits

/// The names of the exo modes (exo.mode) and of the weight presets (exo.preset).
inline const std::vector<std::string> kExoModeNames = {"none", "zero_torque", "assist"};
inline const std::vector<std::string> kPresetNames = {"w1", "w2", "w3"};
inline const std::vector<std::string> kComModelNames = {"trunk_pendulum", "leg_kinematics",
                                                        "fused"};
/// The kinds of initial stance (a scenario's stance.kind).
inline const std::vector<std::string> kStanceKinds = {"side_by_side", "staggered", "tandem",
                                                      "angled"};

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
  std::string controller = "default";    ///< the controller.yaml preset (default, paper)
  std::vector<sim::Push> pushes;
  Criteria criteria;
  /// the stance as given (kind, sizes, lead foot); sim.stance holds the feet it makes
  std::string stance_kind = "side_by_side";
  double stance_length_m = 0.0;
  double stance_width_m = 0.18;
  bool stance_left_leads = true;
};

/// Feet parallel, heading +x: the lead foot length_m / 2 ahead of the middle, the other as far
/// behind, width_m apart (sole centres).
[[nodiscard]] sim::Stance stance_of(const std::string& kind, double length_m, double width_m,
                                    bool left_leads);
/// A scenario's stance: {kind: side_by_side, width_m}, {kind: staggered, length_m, width_m, lead},
/// {kind: tandem, length_m, lead} or {kind: angled, angle_deg, distance_m, lead} (the line between
/// the feet turned angle_deg from side by side).
[[nodiscard]] sim::Stance load_stance(common::Section s, struct Scenario& sc);

/// Loads and validates a scenario; throws common::ConfigError naming the file, key and value.
[[nodiscard]] Scenario load_scenario(const std::string& path);

/// The controller configuration of a scenario: models/controller.yaml (or EXO_CONTROLLER_CONFIG)
/// in the scenario's controller preset, with its weight preset and CoM model; in zero-torque mode
/// without stiffness.
[[nodiscard]] controller::ControllerConfig controller_config_for(const Scenario& sc);

/// The controller configuration of a file in a controller preset ("default", "paper") with a
/// weight preset, an optional CoM model and the mode (zero torque: no stiffness).
[[nodiscard]] controller::ControllerConfig controller_config(
    const std::string& path, ExoMode mode, const std::string& preset,
    const std::optional<std::string>& com_model, const std::string& controller = "default");

/// "none", "zero_torque" or "assist".
[[nodiscard]] const char* to_string(ExoMode mode) noexcept;

}  // namespace exo::apps
