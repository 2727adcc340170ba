// controller/include/exo/controller/swing_trajectory.hpp
#pragma once
#include <Eigen/Core>
#include <array>

namespace exo::controller {

/// Position, velocity and acceleration of one coordinate.
struct Pva {
  double p = 0.0;
  double v = 0.0;
  double a = 0.0;
};

/// A quintic polynomial over [t0, t0 + duration] that joins two (p, v, a) boundary states.
/// Outside the interval it holds the end state (v = a = 0 beyond the end only if the end has them).
class Quintic {
 public:
  Quintic() = default;
  /// duration_s > 0; a non-positive duration makes a step to the end state.
  Quintic(double t0_s, double duration_s, const Pva& start, const Pva& end) noexcept;
  [[nodiscard]] Pva eval(double t_s) const noexcept;
  [[nodiscard]] double t0() const noexcept { return t0_; }
  [[nodiscard]] double t1() const noexcept { return t0_ + duration_; }

 private:
  double t0_ = 0.0;
  double duration_ = 0.0;
  std::array<double, 6> c_{};  // p(tau) = sum c_k tau^k, tau = t - t0
  Pva end_{};
};

/// Swing-foot trajectory parameters (paper Sec. III "Foot Trajectory Design").
struct SwingParams {
  double apex_height_m = 0.07;  ///< peak foot clearance
  double apex_fraction = 0.4;   ///< time of the peak as a fraction of the step duration, (0, 1)
};

/// Foot position, velocity and acceleration in the horizontal world frame plus clearance z.
struct FootState {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();  ///< x, y world (m); z clearance above ground (m)
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
};

/// Swing-foot trajectory of fifth-order splines: in plane, one quintic from lift-off to the
/// planned CoP; vertically, two quintics, up to apex_height at apex_fraction of the duration and
/// down to the ground, with zero velocity and acceleration at lift-off, apex and touchdown.
/// A changed plan re-plans every spline from the current position, velocity and acceleration, so
/// nothing jumps. Time is measured from lift-off. No allocation.
class SwingTrajectory {
 public:
  explicit SwingTrajectory(const SwingParams& params = {}) noexcept : params_(params) {}

  /// Starts a swing at t = 0 from a resting foot at lift_off (x, y; z = 0 on the ground).
  void start(const Eigen::Vector2d& lift_off_m, const Eigen::Vector2d& target_m,
             double duration_s) noexcept;

  /// Shortest spline segment a re-plan creates, s: closer to touchdown or to the apex than this,
  /// the current splines are kept (a shorter quintic would ask for unbounded velocity).
  static constexpr double kMinSegmentS = 0.02;

  /// Re-plans at time t_s (since lift-off) to a new target and total duration (from lift-off).
  /// Returns false (nothing changed) when less than kMinSegmentS would remain.
  bool replan(double t_s, const Eigen::Vector2d& target_m, double duration_s) noexcept;

  [[nodiscard]] FootState eval(double t_s) const noexcept;

  [[nodiscard]] double duration() const noexcept { return duration_; }
  [[nodiscard]] const Eigen::Vector2d& target() const noexcept { return target_; }

 private:
  SwingParams params_;
  double duration_ = 0.0;
  Eigen::Vector2d target_ = Eigen::Vector2d::Zero();
  std::array<Quintic, 2> plane_{};
  Quintic rise_{};
  Quintic fall_{};
};

}  // namespace exo::controller
