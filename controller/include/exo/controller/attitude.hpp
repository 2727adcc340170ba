// controller/include/exo/controller/attitude.hpp
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace exo::controller {

/// Gains of the Mahony complementary filter (paper III-B: trunk roll and pitch from the
/// accelerometer and gyroscope of the back-module IMU).
struct AttitudeParams {
  double kp = 0.3;                 ///< proportional gain on the accelerometer direction error, 1/s
  double ki = 0.1;                 ///< integral gain (gyro bias estimate), 1/s^2
  double max_accel_error_g = 0.2;  ///< accelerometer ignored when | |a| - g | exceeds this, in g
};

/// Mahony filter on SO(3) with gyro-bias integral. The accelerometer only observes roll and pitch;
/// yaw integrates freely and is not used. Gyro in rad/s and accelerometer in m/s^2, body frame.
class AttitudeFilter {
 public:
  explicit AttitudeFilter(const AttitudeParams& params = {}) noexcept : params_(params) {}

  /// Initialises roll and pitch from one accelerometer sample (yaw 0, bias 0).
  void reset(const Eigen::Vector3d& accel_mps2) noexcept;

  /// One update over dt_s. Non-finite input is ignored (state kept) and returns false; before the
  /// first gravity-like accelerometer sample the filter stays uninitialised and returns false.
  bool update(const Eigen::Vector3d& gyro_radps, const Eigen::Vector3d& accel_mps2,
              double dt_s) noexcept;

  [[nodiscard]] bool initialised() const noexcept { return initialised_; }
  /// Roll about x and pitch about y (ZYX convention, yaw removed), rad.
  [[nodiscard]] double roll() const noexcept { return roll_; }
  [[nodiscard]] double pitch() const noexcept { return pitch_; }
  /// Bias-corrected angular velocity of the last update, body frame, rad/s.
  [[nodiscard]] const Eigen::Vector3d& rate() const noexcept { return rate_; }
  [[nodiscard]] const Eigen::Vector3d& gyro_bias() const noexcept { return bias_; }
  /// Rotation from body to a yaw-free world frame: Ry(pitch) Rx(roll).
  [[nodiscard]] Eigen::Matrix3d tilt() const noexcept;

 private:
  void update_angles() noexcept;

  AttitudeParams params_;
  Eigen::Quaterniond q_ = Eigen::Quaterniond::Identity();  // body -> world
  Eigen::Vector3d bias_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d rate_ = Eigen::Vector3d::Zero();
  double roll_ = 0.0;
  double pitch_ = 0.0;
  bool initialised_ = false;
};

/// Tilt rotation Ry(pitch) Rx(roll) (yaw 0).
[[nodiscard]] Eigen::Matrix3d tilt_rotation(double roll_rad, double pitch_rad) noexcept;

}  // namespace exo::controller
