// sim/include/exo/sim/human/params.hpp
#pragma once
#include <Eigen/Core>
#include <array>
#include <cmath>

namespace exo::sim::human {

/// One joint group of the muscle model (HUMAN_MODEL.md), SI units, for the reference subject
/// (1.68 m, 67.7 kg): torques, stiffnesses and dampings scale with mass x height.
struct MuscleJoint {
  double tau_max_nm = 100.0;   ///< strength (symmetric)
  double k_intrinsic = 100.0;  ///< undelayed stiffness, Nm/rad
  double b_intrinsic = 5.0;    ///< undelayed damping, Nm s/rad
  double k_reflex = 100.0;     ///< delayed stiffness, Nm/rad
  double b_reflex = 10.0;      ///< delayed damping, Nm s/rad
  double q_min_rad = -1.0;     ///< passive range of motion
  double q_max_rad = 1.0;
};

/// Joint groups of a leg, in the order of MuscleJoint arrays and of each leg's joints.
enum JointGroup : int {
  kHipAbdAdd = 0,
  kHipFlexExt = 1,
  kHipRotation = 2,
  kKnee = 3,
  kAnklePlantarDorsi = 4,
  kAnkleInvEv = 5,
};

/// Defaults per joint group (models/sim.yaml holds the values used and why).
inline std::array<MuscleJoint, 6> default_muscles() {
  constexpr double kDeg = M_PI / 180.0;
  return {{
      {100.0, 100.0, 20.0, 30.0, 3.0, -30 * kDeg, 45 * kDeg},   // hip abd/add
      {150.0, 100.0, 20.0, 40.0, 4.0, -30 * kDeg, 120 * kDeg},  // hip flex/ext
      {60.0, 100.0, 6.0, 10.0, 1.0, -40 * kDeg, 40 * kDeg},     // hip rotation
      {200.0, 150.0, 20.0, 60.0, 4.0, 0.0, 140 * kDeg},         // knee flex/ext
      {150.0, 700.0, 20.0, 40.0, 4.0, -50 * kDeg, 30 * kDeg},   // ankle plantar/dorsiflexion
      {80.0, 200.0, 2.0, 20.0, 1.0, -30 * kDeg, 30 * kDeg},     // ankle inversion/eversion
  }};
}

/// Where the feet stand at t = 0: the sole centres relative to the point between them, x forward,
/// y left, both feet heading +x. Not given: side by side under the hips.
struct Stance {
  bool given = false;
  Eigen::Vector2d left_m{0.0, 0.09};
  Eigen::Vector2d right_m{0.0, -0.09};
};

/// Parts of the model that a test can switch off to show what each one does (never off in a
/// shipped configuration).
struct Ablation {
  bool cns_across_gain = true;      ///< off: no CNS DCM feedback across the foot line (version 1's)
  bool load_unload = true;          ///< off: the load split stays even, whatever the CoP target
  bool trunk_cop = true;            ///< off: the trunk's moment does not move the CoP (B4)
  bool gravity_feedforward = true;  ///< off: no -J^T w + g(q); the springs carry the body
  bool capture_hysteresis = true;   ///< off: stepping stops as soon as the capture test passes
};

/// The virtual human, version 2 (HUMAN_MODEL.md): muscles with delays and activation, a balance
/// layer that holds any two-foot stance, and a stepping state machine.
struct HumanParams {
  std::array<MuscleJoint, 6> joints = default_muscles();
  double strength_scale = 1.0;  ///< s: 1 healthy, < 1 impaired; scales strength and impedance
  double reflex_delay_s = 0.04;
  double cns_delay_s = 0.10;
  double load_delay_s = 0.035;  ///< load receptors (the feet's share of the weight)
  double activation_time_s = 0.04;
  double limit_stiffness_nm_per_rad = 300.0;
  double limit_damping_nm_s_per_rad = 2.0;
  /// the intrinsic damping solved by Bullet's constraint solver with the contacts (JointDamper:
  /// implicit, stable at any step) rather than added as an explicit torque each substep
  bool implicit_damping = false;
  // posture (B1)
  double stand_knee_rad = 5.0 * M_PI / 180.0;  ///< knee flexion of the standing posture
  double stand_cop_ahead_of_ankle_m = 0.05;    ///< reference subject; scales with height
  double posture_rate_radps = 1.0;             ///< references move toward their targets this fast
  double cocontraction_scale = 3.0;            ///< hip and knee impedance during a step
  double cocontraction_ramp_s = 0.5;           ///< ... ramped back to 1 after touchdown over this
  double swing_stiffness_scale = 9.0;          ///< the swing leg's hip and knee impedance
  // balance (B2, B4)
  /// the balance layer feeds back the CoM as its internal model predicts it now (the delayed view
  /// run on over the delay with the CMPs it commanded), not the delayed view itself
  bool predict_over_delay = true;
  double dcm_gain_across = 1.5;
  double dcm_gain_along = 0.8;
  double sole_margin_m = 0.01;
  /// motor noise on the CMP: standard deviation along and across the heading, m (0: none)
  double sway_cmp_ap_m = 0.005;
  double sway_cmp_ml_m = 0.002;
  double sway_time_s = 0.5;  ///< ... and its correlation time
  double com_ref_margin_m = 0.03;
  double com_ref_speed_mps = 0.1;
  double trunk_kp_nm_per_rad = 150.0;
  double trunk_kd_nm_s_per_rad = 40.0;
  double trunk_yaw_scale = 0.1;
  double hip_strategy_fraction = 0.3;  ///< of the hips' strength
  double hip_strategy_max_trunk_rad = 25.0 * M_PI / 180.0;
  double hip_strategy_max_s = 0.3;
  // stepping (B5)
  bool stepping = true;
  double step_reaction_delay_s = 0.06;  ///< capture test failed -> unloading starts (first step)
  double prepare_s = 0.07;              ///< the swing foot is unloaded over this
  double prepare_max_s = 0.12;          ///< ... and lifted by then whatever its load
  double swing_duration_s = 0.35;
  double load_accept_s = 0.12;
  double step_margin_m = 0.04;      ///< b: the foot lands this far beyond the xCoM
  double capture_horizon_s = 0.10;  ///< T_h = cns_delay_s + this
  double capture_margin_on_m = 0.02;
  double capture_margin_off_m = 0.03;
  double capture_hold_s = 0.3;
  double capture_speed_mps = 0.1;
  double swing_clearance_m = 0.05;
  double max_step_length_m = 0.7;
  double step_length_gain = 1.0;  ///< < 1: shorter steps than the xCoM asks (impairment)
  int max_steps = 4;              ///< steps in one recovery
  double lunge_fraction = 0.7;
  Ablation ablation;
};

}  // namespace exo::sim::human
