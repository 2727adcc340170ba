// controller/include/exo/controller/balance_detector.hpp
#pragma once
#include <Eigen/Core>
#include <cstdint>

namespace exo::controller {

/// 95 % quantile of the chi-square distribution with 2 degrees of freedom.
inline constexpr double kChiSquare95TwoDof = 5.991;

struct BalanceDetectorParams {
  int calibration_samples = 2000;  ///< quiet-standing window, cycles
  double threshold_scale = 4.0;    ///< trigger when m^2 > scale * 5.991
  int trigger_cycles = 10;         ///< ... for this many consecutive cycles
  double release_scale = 0.5;      ///< release when m^2 < release_scale * scale * 5.991
  int release_cycles = 100;        ///< ... for this many consecutive cycles
  double min_std_m = 0.002;        ///< min_std^2 is added to the calibrated variances
  /// After calibration, while balanced and inside the release threshold, the ellipse's mean and
  /// covariance follow the DCM with this time constant, cycles (0: fixed at calibration, the
  /// paper): a stance that drifts slowly, or sways more than in its first seconds, is still
  /// quiet standing.
  int tracking_cycles = 0;
};

enum class DetectorState : std::uint8_t { kCalibrating = 0, kBalanced = 1, kBalanceLost = 2 };

/// Balance-loss detector (paper III "Balance Loss Detection"): the mean and covariance of the DCM
/// relative to the support centre are calibrated over a quiet-standing window; afterwards the
/// squared Mahalanobis distance m^2 = (x - mu)^T S^-1 (x - mu) is compared with the 95 % sway
/// ellipse (5.991, scaled), debounced over consecutive cycles, with hysteresis on release.
class BalanceDetector {
 public:
  explicit BalanceDetector(const BalanceDetectorParams& params = {}) noexcept : params_(params) {}

  /// Restarts calibration.
  void reset() noexcept;

  /// One cycle with the DCM relative to the support centre, m. Returns the state after it.
  DetectorState update(const Eigen::Vector2d& dcm_rel_m) noexcept;

  /// Forces the released state (e.g. after a recovery step); calibration is kept.
  void release() noexcept;

  [[nodiscard]] DetectorState state() const noexcept { return state_; }
  /// Squared Mahalanobis distance of the last sample (0 while calibrating).
  [[nodiscard]] double distance2() const noexcept { return distance2_; }
  [[nodiscard]] double trigger_threshold() const noexcept {
    return params_.threshold_scale * kChiSquare95TwoDof;
  }
  [[nodiscard]] const Eigen::Vector2d& mean() const noexcept { return mean_; }
  [[nodiscard]] const Eigen::Matrix2d& covariance() const noexcept { return covariance_; }

 private:
  void set_covariance() noexcept;

  BalanceDetectorParams params_;
  DetectorState state_ = DetectorState::kCalibrating;
  int samples_ = 0;
  Eigen::Vector2d mean_ = Eigen::Vector2d::Zero();
  Eigen::Matrix2d m2_ = Eigen::Matrix2d::Zero();  // Welford sum of outer products
  Eigen::Matrix2d covariance_ = Eigen::Matrix2d::Identity();
  Eigen::Matrix2d information_ = Eigen::Matrix2d::Identity();
  Eigen::Matrix2d tracked_ = Eigen::Matrix2d::Zero();  // the tracked covariance, before the floor
  double distance2_ = 0.0;
  int above_ = 0;
  int below_ = 0;
};

}  // namespace exo::controller
