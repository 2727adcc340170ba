#include "exo/controller/attitude.hpp"

#include <algorithm>
#include <cmath>

namespace exo::controller {
namespace {
constexpr double kGravity = 9.80665;
}

Eigen::Matrix3d tilt_rotation(double roll_rad, double pitch_rad) noexcept {
  return (Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

void AttitudeFilter::reset(const Eigen::Vector3d& a) noexcept {
  // gravity reaction in the body frame is R^T (0, 0, g): roll = atan2(ay, az), pitch = atan2(-ax,
  // .)
  const double roll = std::atan2(a.y(), a.z());
  const double pitch = std::atan2(-a.x(), std::hypot(a.y(), a.z()));
  q_ = Eigen::Quaterniond(Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()));
  bias_.setZero();
  rate_.setZero();
  initialised_ = true;
  update_angles();
}

bool AttitudeFilter::update(const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel,
                            double dt) noexcept {
  if (!gyro.allFinite() || !accel.allFinite() || !(dt > 0.0)) return false;
  const double norm = accel.norm();
  const bool gravity_like =
      norm > 0.0 && std::abs(norm - kGravity) < params_.max_accel_error_g * kGravity;
  if (!initialised_) {
    // start from the first sample that looks like gravity (not from a shock or a free fall)
    if (!gravity_like) return false;
    reset(accel);
  }
  Eigen::Vector3d correction = Eigen::Vector3d::Zero();
  if (gravity_like) {
    // measured vs estimated "up" in the body frame; their cross product drives the correction
    const Eigen::Vector3d measured = accel / norm;
    const Eigen::Vector3d estimated = q_.conjugate() * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d error = measured.cross(estimated);
    bias_ -= params_.ki * error * dt;
    correction = params_.kp * error;
  }
  rate_ = gyro - bias_;
  const Eigen::Vector3d w = rate_ + correction;
  // q <- q * exp(w dt / 2)
  const double angle = w.norm() * dt;
  if (angle > 0.0) {
    q_ = q_ * Eigen::Quaterniond(Eigen::AngleAxisd(angle, w.normalized()));
    q_.normalize();
  }
  update_angles();
  return true;
}

Eigen::Matrix3d AttitudeFilter::tilt() const noexcept { return tilt_rotation(roll_, pitch_); }

void AttitudeFilter::update_angles() noexcept {
  // ZYX Euler angles of q; roll and pitch are independent of yaw
  const Eigen::Matrix3d r = q_.toRotationMatrix();
  pitch_ = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  roll_ = std::atan2(r(2, 1), r(2, 2));
}

}  // namespace exo::controller
