// controller/include/exo/controller/leg_kinematics.hpp
#pragma once
#include <Eigen/Core>
#include <cstdint>

#include "exo/controller/types.hpp"

namespace exo::controller {

/// Leg geometry of eq. IK (paper Sec. III "Inverse Kinematics of autonomyo"), m.
/// Trunk frame: origin at the middle of the trunk connection, x forward, y left, z up.
struct LegGeometry {
  double l0_m = 0.10;         ///< trunk middle -> hip abd/add axis, lateral
  double l1_m = 0.05;         ///< abd/add axis -> flex/ext joint, lateral offset (the paper's d)
  double l2_m = 0.42;         ///< thigh: flex/ext axis -> knee
  double l3_m = 0.42;         ///< shank: knee -> ankle
  double min_knee_rad = 0.0;  ///< knee flexion lower limit used by the workspace clamp
  double max_knee_rad = 2.0;  ///< knee flexion upper limit
};

/// Joint angles of one leg, rad: theta1 hip abduction (+ = foot away from the midline),
/// theta2 hip flexion (+ = knee forward), theta3 knee flexion (0 = straight, + = flexed).
using LegAngles = Eigen::Vector3d;

/// Forward kinematics: ankle position in the trunk frame, m.
[[nodiscard]] Eigen::Vector3d leg_fk(const LegGeometry& geometry, Leg leg,
                                     const LegAngles& q) noexcept;

/// d(ankle position) / d(q), trunk frame.
[[nodiscard]] Eigen::Matrix3d leg_jacobian(const LegGeometry& geometry, Leg leg,
                                           const LegAngles& q) noexcept;

enum class IkStatus : std::uint8_t {
  kOk = 0,
  kClamped = 1,       ///< target outside the workspace: the nearest reachable point was used
  kInvalidInput = 2,  ///< non-finite target: q is left unchanged
};

struct IkResult {
  LegAngles q = LegAngles::Zero();
  IkStatus status = IkStatus::kOk;
  Eigen::Vector3d reached_m = Eigen::Vector3d::Zero();  ///< FK of q (the target if kOk)
};

/// Analytic inverse kinematics of eq. IK. The construction is the paper's:
/// r^2 = y^2 + z^2 (relative to the abd/add axis), d = l1, leg-plane height sqrt(r^2 - d^2),
/// D = (r^2 - l1^2 + x^2 - l2^2 - l3^2) / (2 l2 l3) = cos(theta3). The paper writes theta3 as
/// atan(-D / sqrt(1 - D^2)), i.e. measured from a knee bent 90 deg; here theta3 = 0 is a straight
/// knee and theta2 = 0 a vertical thigh, with the signs above. The solution is the branch with the
/// knee flexed forward and the ankle below the hip flexion axis (the leg-plane height >= 0).
/// Targets out of reach (beyond l2 + l3 or closer than the knee limit allows, or inside the l1
/// offset cylinder) are clamped to the workspace boundary along the same direction and flagged.
[[nodiscard]] IkResult leg_ik(const LegGeometry& geometry, Leg leg,
                              const Eigen::Vector3d& ankle_trunk_m) noexcept;

}  // namespace exo::controller
