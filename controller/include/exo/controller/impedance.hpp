// controller/include/exo/controller/impedance.hpp
#pragma once
#include <cstdint>

#include "exo/controller/types.hpp"

namespace exo::controller {

/// Joint impedance and torque-loop parameters (paper III "Impedance Controller"), per joint of a
/// leg (hip abd/add, hip flex/ext, knee flex/ext); the same values are used for both legs.
struct ImpedanceParams {
  LegArray stiffness_nm_per_rad{};  ///< virtual spring; paper: 1.5 / 0.4 / 0.4 Nm/deg
  LegArray damping_nm_s_per_rad{};  ///< optional virtual damper
  LegArray torque_loop_kp{};        ///< inner P loop on the torque sensor (0 = open loop)
  std::array<bool, kJointsPerLeg> has_torque_sensor{false, true, true};
  LegArray torque_per_amp_nm{};  ///< joint torque per motor current (kt * ratio * efficiency)
  LegArray max_torque_nm{};      ///< symmetric torque limit, > 0
  LegArray min_position_rad{};   ///< range of motion
  LegArray max_position_rad{};
  /// The stance hip takes the swing hip's reaction (impedance.stance_hip_reaction): while one
  /// leg is assisted, the other leg's hip renders the opposite torque about the same world axis,
  /// so the two hip motors together put no torque on the exo's pelvis (and through its cuff on
  /// the person's trunk). false: the paper's, the stance leg is transparent.
  bool stance_hip_reaction = false;
};

/// Joint command of the whole exoskeleton.
struct JointCommand {
  JointArray tau_desired_nm{};  ///< impedance output, after limits
  JointArray tau_command_nm{};  ///< after the inner torque loop and limits: the actuator's setpoint
  JointArray current_command_a{};  ///< tau_command / torque_per_amp
};

enum class ImpedanceStatus : std::uint8_t {
  kOk = 0,
  kLimited = 1,       ///< a torque or range-of-motion limit was applied
  kInvalidInput = 2,  ///< a non-finite input: every torque is zero
};

/// tau_des = K (q_des - q) + B (qdot_des - qdot) on the joints whose leg is assisted (stiffness
/// 0 otherwise: zero-torque mode); the inner P torque loop adds kp (tau_des - tau_measured) on
/// joints with a torque sensor, the others are controlled open loop through the motor current.
/// Limits come last: |tau| <= max, and no torque pushes a joint further past its range of motion.
[[nodiscard]] ImpedanceStatus impedance_control(
    const ImpedanceParams& params, const std::array<bool, kLegs>& assisted,
    const JointArray& q_desired_rad, const JointArray& qdot_desired_radps, const JointArray& q_rad,
    const JointArray& qdot_radps, const JointArray& tau_measured_nm, JointCommand& out) noexcept;

}  // namespace exo::controller
