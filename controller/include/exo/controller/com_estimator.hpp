// controller/include/exo/controller/com_estimator.hpp
#pragma once
#include <Eigen/Core>

namespace exo::controller {

struct ComEstimatorParams {
  double pendulum_length_m = 0.95;   ///< base -> CoM, the LIPM height (paper III-B)
  double velocity_cutoff_hz = 15.0;  ///< first-order low-pass on the CoM velocity
};

/// CoM of a rigid pendulum of fixed length over the support point (paper III-B "Center of Mass
/// Estimation"; the controller uses the stance foot during a step and the centre of both feet in
/// double support): the whole body leans with the trunk, so the CoM is at
/// base + L (cos(roll) sin(pitch), -sin(roll)) horizontally. The velocity is the finite difference
/// through a first-order low-pass. A change of the base point is carried into the stored
/// previous position, so moving the base does not produce a velocity spike.
class ComEstimator {
 public:
  explicit ComEstimator(const ComEstimatorParams& params = {}) noexcept : params_(params) {}

  void reset() noexcept { initialised_ = false; }

  /// One update. base_m: support point, world horizontal, m.
  void update(double roll_rad, double pitch_rad, const Eigen::Vector2d& base_m,
              double dt_s) noexcept;

  /// One update from a CoM position measured another way (ComModel::kLegKinematics): the same
  /// low-passed finite-difference velocity, no base.
  void update_point(const Eigen::Vector2d& com_m, double dt_s) noexcept;

  /// Moves the pendulum's base to a new support point at once (velocity kept, CoM moved with it).
  void rebase(const Eigen::Vector2d& base_m) noexcept;

  [[nodiscard]] const Eigen::Vector2d& com() const noexcept { return com_; }
  [[nodiscard]] const Eigen::Vector2d& velocity() const noexcept { return velocity_; }

  /// Horizontal CoM offset of the pendulum relative to its base for a trunk tilt, m.
  [[nodiscard]] static Eigen::Vector2d lean_offset(double roll_rad, double pitch_rad,
                                                   double length_m) noexcept;

 private:
  /// first-order low-pass of the finite-difference velocity at velocity_cutoff_hz
  void filter_velocity(const Eigen::Vector2d& raw, double dt) noexcept;

  ComEstimatorParams params_;
  Eigen::Vector2d com_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d velocity_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d base_ = Eigen::Vector2d::Zero();
  bool initialised_ = false;
};

}  // namespace exo::controller
