#include "exo/controller/com_estimator.hpp"

#include <cmath>

namespace exo::controller {

Eigen::Vector2d ComEstimator::lean_offset(double roll, double pitch, double length) noexcept {
  // body z axis in the world for R = Ry(pitch) Rx(roll): (cos r sin p, -sin r, cos r cos p)
  return {length * std::cos(roll) * std::sin(pitch), -length * std::sin(roll)};
}

void ComEstimator::rebase(const Eigen::Vector2d& base) noexcept {
  com_ += base - base_;
  base_ = base;
}

void ComEstimator::update(double roll, double pitch, const Eigen::Vector2d& base,
                          double dt) noexcept {
  const Eigen::Vector2d com = base + lean_offset(roll, pitch, params_.pendulum_length_m);
  if (!initialised_) {
    com_ = com;
    base_ = base;
    velocity_.setZero();
    initialised_ = true;
    return;
  }
  // a moved base shifts the previous estimate with it: no spurious velocity
  const Eigen::Vector2d previous = com_ + (base - base_);
  base_ = base;
  filter_velocity((com - previous) / dt, dt);
  com_ = com;
}

void ComEstimator::filter_velocity(const Eigen::Vector2d& raw, double dt) noexcept {
  const double rc = 1.0 / (2.0 * M_PI * params_.velocity_cutoff_hz);
  velocity_ += dt / (rc + dt) * (raw - velocity_);
}

void ComEstimator::update_point(const Eigen::Vector2d& com, double dt) noexcept {
  if (!initialised_) {
    com_ = com;
    velocity_.setZero();
    initialised_ = true;
    return;
  }
  filter_velocity((com - com_) / dt, dt);
  com_ = com;
}

}  // namespace exo::controller
