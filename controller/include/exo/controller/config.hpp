// controller/include/exo/controller/config.hpp
#pragma once
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "exo/common/yaml_reader.hpp"
#include "exo/controller/attitude.hpp"
#include "exo/controller/balance_detector.hpp"
#include "exo/controller/impedance.hpp"
#include "exo/controller/leg_kinematics.hpp"
#include "exo/controller/step_qp.hpp"
#include "exo/controller/swing_trajectory.hpp"
#include "exo/controller/types.hpp"

namespace exo::controller {

/// Thrown on a bad configuration; the message names the file, the key, the value and what was
/// expected.
using ConfigError = common::ConfigError;

/// Step planning: nominal step, bounds and timing (paper Sec. II-C and III).
struct StepConfig {
  StepWeights weights;  ///< the selected preset
  std::string weight_preset = "w3";
  std::vector<std::pair<std::string, StepWeights>> weight_presets;
  double nominal_length_m = 0.25;    ///< nominal step from the swing foot, along the DCM direction
  double nominal_duration_s = 0.45;  ///< T_nom
  double nominal_offset_m = 0.0;     ///< |gamma_nom|, placed against the DCM direction
  double duration_min_s = 0.25;      ///< T_min (maximum achievable velocity)
  double duration_max_s = 0.8;       ///< T_max
  double min_remaining_s = 0.1;      ///< below this remaining time the plan is frozen
  double max_forward_m = 0.5;        ///< cop_T bounds relative to the stance foot centre
  double max_backward_m = 0.3;
  double min_width_m = 0.12;
  double max_width_m = 0.5;
  double lateral_deadband_m = 0.02;  ///< |DCM y| below this: the swing leg is the less loaded one
  Leg preferred_leg = Leg::kRight;   ///< ... and when both are equally loaded
  double touchdown_min_fraction = 0.6;  ///< contact before this fraction of T is not a touchdown
  double touchdown_force_n = 100.0;     ///< swing-foot load that counts as contact
  double liftoff_force_n = 50.0;        ///< swing-foot load below which the foot has lifted
  double touchdown_timeout_s = 0.2;     ///< the step ends this long after T without contact
  double rearm_delay_s = 0.3;           ///< after touchdown, no new step for this long
  /// When a recovery step begins. kDetection (the paper): at the balance loss, with the leg the
  /// DCM's side picks, and it ends (no_lift_off) if the foot has not lifted by
  /// touchdown_min_fraction of T. kLiftOff: the balance loss arms it and it begins when the
  /// person unloads a foot (below unloading_force_n; by default when it lifts: that leg, its clock
  /// from then), or when the exo leads it (lead_after_s), or ends no_lift_off after
  /// lift_off_wait_s.
  enum class Start : std::uint8_t { kDetection, kLiftOff } start = Start::kDetection;
  double lift_off_wait_s = 0.45;
  /// start: lift_off. The step begins when a foot's load falls below this (the person unloading
  /// it) while the other carries touchdown_force_n or more; at liftoff_force_n, when it lifts.
  double unloading_force_n = 50.0;
  /// start: lift_off. No lift-off this long after the balance loss: the exo leads the step as the
  /// paper's controller does at the detection (the leg the DCM's side picks, its clock from then,
  /// no_lift_off if the foot has not lifted by touchdown_min_fraction of T). At most
  /// lift_off_wait_s; equal to it, it never leads.
  double lead_after_s = 0.45;
  /// A swing leg whose DCM lies beyond the stance foot (the fall goes to the stance side) crosses
  /// over in front of it: its target's width bounds mirror to the fall's side, at least
  /// crossover_ahead_m ahead of the stance foot. false (the paper): it stays on its own side, at
  /// min_width_m or more.
  bool crossover = false;
  double crossover_ahead_m = 0.15;
};

/// Where the CoM estimate comes from (models/controller.yaml estimator.com_model).
enum class ComModel : std::uint8_t {
  /// the paper's (III-B): a rigid pendulum of length com_height_m over the support, tilted by the
  /// back module's roll and pitch, so a trunk that bends at the hips counts as a leaning body
  kTrunkPendulum,
  /// the pelvis reached from the supporting ankles through the legs' joint encoders and the IMU
  /// tilt: the trunk may bend at the hips without moving the estimate
  kLegKinematics,
  /// both: the pendulum's DCM for the balance-loss detection (it moves first), the legs' for the
  /// swing-leg choice and the step's plan (closer to the true DCM)
  kFused,
};

[[nodiscard]] const char* to_string(ComModel model) noexcept;
/// "trunk_pendulum", "leg_kinematics" or "fused"; throws ConfigError naming them otherwise.
[[nodiscard]] ComModel parse_com_model(const std::string& name);

/// The whole controller configuration (models/controller.yaml). Immutable after loading.
struct ControllerConfig {
  /// the file's preset: "default" (the file as it is) or one of its `presets` (e.g. "paper", the
  /// controller as published), which set some of its keys otherwise
  std::string preset = "default";
  double rate_hz = 1000.0;
  double gravity_m_per_s2 = 9.81;
  double com_height_m = 0.93;
  double calibration_s = 2.0;
  AttitudeParams attitude;
  double com_velocity_cutoff_hz = 15.0;
  ComModel com_model = ComModel::kTrunkPendulum;
  BalanceDetectorParams balance;
  StepConfig step;
  SwingParams swing;
  LegGeometry legs;
  double foot_centre_forward_m = 0.05;  ///< foot centre (CoP target) ahead of the ankle
  ImpedanceParams impedance;

  [[nodiscard]] double dt_s() const noexcept { return 1.0 / rate_hz; }
};

/// Loads and validates a controller configuration file. Every key is required, unknown keys are
/// rejected. preset: "default" (the file as it is) or a name under the file's `presets`, whose
/// section.key entries replace the file's values. Throws ConfigError.
[[nodiscard]] ControllerConfig load_controller_config(const std::string& path,
                                                      const std::string& preset = "default");

/// Same, from YAML text; source names the origin in error messages.
[[nodiscard]] ControllerConfig parse_controller_config(const std::string& yaml_text,
                                                       const std::string& source,
                                                       const std::string& preset = "default");

/// Looks up a weight preset by name; throws ConfigError naming the known presets.
[[nodiscard]] StepWeights find_weight_preset(const StepConfig& step, const std::string& name);

/// The shipped default configuration file (models/controller.yaml of the source tree), or the
/// value of the environment variable EXO_CONTROLLER_CONFIG when set.
[[nodiscard]] std::string default_controller_config_path();

}  // namespace exo::controller
