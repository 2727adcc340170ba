#include "exo/controller/balance_detector.hpp"

#include <Eigen/LU>
#include <cmath>

namespace exo::controller {

void BalanceDetector::reset() noexcept {
  state_ = DetectorState::kCalibrating;
  samples_ = 0;
  mean_.setZero();
  m2_.setZero();
  covariance_.setIdentity();
  information_.setIdentity();
  distance2_ = 0.0;
  above_ = 0;
  below_ = 0;
}

void BalanceDetector::release() noexcept {
  if (state_ == DetectorState::kCalibrating) return;
  state_ = DetectorState::kBalanced;
  above_ = 0;
  below_ = 0;
}

DetectorState BalanceDetector::update(const Eigen::Vector2d& x) noexcept {
  if (!x.allFinite()) return state_;
  if (state_ == DetectorState::kCalibrating) {
    // Welford's online mean and covariance
    ++samples_;
    const Eigen::Vector2d delta = x - mean_;
    mean_ += delta / static_cast<double>(samples_);
    m2_ += delta * (x - mean_).transpose();
    if (samples_ >= params_.calibration_samples) {
      covariance_ = m2_ / static_cast<double>(samples_ > 1 ? samples_ - 1 : 1);
      // floor the variances so that a perfectly still stance does not give a singular ellipse
      const double floor = params_.min_std_m * params_.min_std_m;
      covariance_ += Eigen::Matrix2d::Identity() * floor;
      information_ = covariance_.inverse();
      state_ = DetectorState::kBalanced;
    }
    return state_;
  }
  const Eigen::Vector2d dx = x - mean_;
  distance2_ = dx.dot(information_ * dx);
  const double trigger = trigger_threshold();
  if (state_ == DetectorState::kBalanced) {
    above_ = distance2_ > trigger ? above_ + 1 : 0;
    if (above_ >= params_.trigger_cycles) {
      state_ = DetectorState::kBalanceLost;
      below_ = 0;
    }
  } else {
    below_ = distance2_ < params_.release_scale * trigger ? below_ + 1 : 0;
    if (below_ >= params_.release_cycles) {
      state_ = DetectorState::kBalanced;
      above_ = 0;
    }
  }
  return state_;
}

}  // namespace exo::controller
