// sim/include/exo/sim/human/statics.hpp
#pragma once
#include <Eigen/Core>
#include <array>

namespace exo::sim::human {

inline constexpr int kLegJoints = 6;  ///< hip abd/add, flex/ext, rotation, knee, ankle pd, ankle ie
inline constexpr int kLegSegments = 3;  ///< thigh, shank, foot

/// One leg's joints and segments as they are now, world frame: what the statics need.
struct LegFrames {
  std::array<Eigen::Vector3d, kLegJoints> axis{};    ///< unit joint axes (+ = the joint's + sense)
  std::array<Eigen::Vector3d, kLegJoints> origin{};  ///< points on the axes (joint centres), m
  std::array<Eigen::Vector3d, kLegSegments> segment_com{};  ///< thigh, shank, foot, m
  std::array<double, kLegSegments> segment_mass_kg{};       ///< what hangs on them (exo included)
};

/// The first segment below each joint (the hip's three joints carry the thigh, shank and foot;
/// the knee the shank and foot; the ankle the foot).
inline constexpr std::array<int, kLegJoints> kFirstSegmentBelow = {0, 0, 0, 1, 2, 2};

/// Joint torques that hold a stance leg in static equilibrium while the ground pushes its foot
/// with `force_n` at the CoP `cop` (plus a free moment about the vertical), and carry the leg's
/// own weight: tau = -J^T w + g(q) (HUMAN_MODEL.md B3), written per joint as
/// tau_k = -a_k . [(cop - o_k) x F + M_free + sum_(segments below k) (c_s - o_k) x m_s g].
/// With force_n zero it is the gravity compensation of a swing leg. N m, allocation-free.
void leg_torques(const LegFrames& leg, const Eigen::Vector3d& force_n, const Eigen::Vector3d& cop,
                 double free_moment_z_nm, std::array<double, kLegJoints>& tau_nm) noexcept;

/// What a leg's hip torques do to the thigh: the world torque vector sum_k tau_k a_k over its
/// first three (hip) joints, N m; the pelvis takes the opposite.
[[nodiscard]] Eigen::Vector3d hip_torque_vector(
    const LegFrames& leg, const std::array<double, kLegJoints>& tau_nm) noexcept;

}  // namespace exo::sim::human
