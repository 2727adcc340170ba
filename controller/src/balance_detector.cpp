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
  tracked_.setZero();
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
      tracked_ = m2_ / static_cast<double>(samples_ > 1 ? samples_ - 1 : 1);
      set_covariance();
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
    // quiet standing drifts and sways more over minutes than in its first seconds: an
    // exponentially weighted mean and covariance of the samples well inside the ellipse
    if (params_.tracking_cycles > 0 && state_ == DetectorState::kBalanced &&
        distance2_ < params_.release_scale * trigger) {
      const double a = 1.0 / static_cast<double>(params_.tracking_cycles);
      mean_ += a * dx;
      const Eigen::Vector2d d = x - mean_;
      tracked_ = (1.0 - a) * tracked_ + a * (d * d.transpose());
      set_covariance();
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

void BalanceDetector::set_covariance() noexcept {
  // floor the variances so that a perfectly still stance does not give a singular ellipse
  const double floor = params_.min_std_m * params_.min_std_m;
  covariance_ = tracked_ + Eigen::Matrix2d::Identity() * floor;
  information_ = covariance_.inverse();
}

}  // namespace exo::controller
