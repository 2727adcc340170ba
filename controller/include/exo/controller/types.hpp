// controller/include/exo/controller/types.hpp
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>

namespace exo::controller {

/// Legs of the exoskeleton. Index into per-leg arrays.
enum class Leg : std::uint8_t { kLeft = 0, kRight = 1 };

inline constexpr int kLegs = 2;
inline constexpr int kJointsPerLeg = 3;
inline constexpr int kJoints = kLegs * kJointsPerLeg;

/// Actuated joints of one leg, in the order of every per-leg array.
enum class LegJoint : std::uint8_t { kHipAbdAdd = 0, kHipFlexExt = 1, kKneeFlexExt = 2 };

using LegArray = std::array<double, kJointsPerLeg>;
/// Per-joint array over both legs: index = leg * 3 + joint (left leg first).
using JointArray = std::array<double, kJoints>;

/// Index of a joint in a JointArray.
[[nodiscard]] constexpr std::size_t joint_index(Leg leg, LegJoint joint) noexcept {
  return static_cast<std::size_t>(leg) * kJointsPerLeg + static_cast<std::size_t>(joint);
}

/// +1 for the left leg (y left), -1 for the right leg.
[[nodiscard]] constexpr double side_sign(Leg leg) noexcept {
  return leg == Leg::kLeft ? 1.0 : -1.0;
}

[[nodiscard]] constexpr Leg other_leg(Leg leg) noexcept {
  return leg == Leg::kLeft ? Leg::kRight : Leg::kLeft;
}

/// Stable joint names, as in models/ and in every log.
inline constexpr std::array<const char*, kJoints> kJointNames = {
    "left_hip_abd_add",  "left_hip_flex_ext",  "left_knee_flex_ext",
    "right_hip_abd_add", "right_hip_flex_ext", "right_knee_flex_ext"};

[[nodiscard]] constexpr const char* leg_name(Leg leg) noexcept {
  return leg == Leg::kLeft ? "left" : "right";
}

}  // namespace exo::controller
