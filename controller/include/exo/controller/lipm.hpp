// controller/include/exo/controller/lipm.hpp
#pragma once
#include <Eigen/Core>

namespace exo::controller {

/// Linear inverted pendulum (paper Sec. II-A, II-B). All vectors are horizontal (x, y), world, m.
/// Natural frequency omega = sqrt(g / dz), 1/s (eq. 1). Requires g > 0, dz > 0.
[[nodiscard]] double lipm_omega(double gravity_m_per_s2, double com_height_m) noexcept;

/// DCM xi = x + xdot / omega (eq. 2).
[[nodiscard]] Eigen::Vector2d dcm(const Eigen::Vector2d& com_m,
                                  const Eigen::Vector2d& com_velocity_mps, double omega) noexcept;

/// LIPM state: CoM and DCM, world, m.
struct LipmState {
  Eigen::Vector2d com_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d dcm_m = Eigen::Vector2d::Zero();
};

/// Closed-form propagation over t seconds with a constant CoP:
/// xi(t) = (xi0 - cop) e^{omega t} + cop (eq. 6) and the CoM from eq. 3 driven by that DCM.
/// Eq. 5 of the paper, x = (x0 - xi0) e^{-omega t} + xi0, is the special case cop = xi0;
/// for a general CoP the exact solution is
/// x(t) = cop + (xi0 - cop) sinh(omega t) + (x0 - cop) e^{-omega t}.
[[nodiscard]] LipmState lipm_propagate(const LipmState& state, const Eigen::Vector2d& cop_m,
                                       double omega, double t_s) noexcept;

/// CoM velocity from the DCM (eq. 3): xdot = omega (xi - x).
[[nodiscard]] Eigen::Vector2d lipm_com_velocity(const LipmState& state, double omega) noexcept;

}  // namespace exo::controller
