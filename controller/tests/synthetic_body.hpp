// controller/tests/synthetic_body.hpp: a synthetic wearer for controller tests and benchmarks.
#pragma once
#include <algorithm>
#include <cmath>
#include <random>

#include "exo/controller/attitude.hpp"
#include "exo/controller/config.hpp"
#include "exo/controller/controller.hpp"
#include "exo/controller/lipm.hpp"

namespace exo::controller::testing {

inline constexpr double kG = 9.81;

// A synthetic wearer: the body is a rigid inverted pendulum over the support centre (the model
// the controller assumes). Standing, it balances with an ankle strategy on its DCM
// (cop = 2 xi, which makes the DCM converge) and sways a little; a push gives the CoM a velocity
// and switches the ankle strategy off, so it falls as the LIPM of eq. 1 with the CoP held at the
// support centre. The IMU reports the tilt
// with noise; the joints hold the standing posture unless the test moves them.
class SyntheticBody {
 public:
  explicit SyntheticBody(const ControllerConfig& c, std::uint64_t seed = 1)
      : config_(c), omega_(lipm_omega(c.gravity_m_per_s2, c.com_height_m)), rng_(seed) {
    for (int l = 0; l < kLegs; ++l) {
      frame_.q_rad[l * 3 + 0] = 0.0;
      frame_.q_rad[l * 3 + 1] = 0.05;
      frame_.q_rad[l * 3 + 2] = 0.10;
    }
    frame_.foot_force_n = {330.0, 330.0};
  }

  void push(const Eigen::Vector2d& velocity) {
    com_velocity_ += velocity;
    balancing_ = false;
  }

  SensorFrame& step() {
    const double dt = config_.dt_s();
    // LIPM with the CoP at the support centre (the horizontal CoM relative to it)
    const Eigen::Vector2d xi = com_ + com_velocity_ / omega_;
    const Eigen::Vector2d cop = balancing_ ? Eigen::Vector2d(2.0 * xi) : Eigen::Vector2d::Zero();
    const Eigen::Vector2d acc = omega_ * omega_ * (com_ - cop);
    const Eigen::Vector2d sway(sway_(rng_), sway_(rng_));
    const double l = config_.com_height_m;
    const double pitch0 = std::asin(std::clamp(com_.x() / l, -0.9, 0.9));
    const double roll0 = -std::asin(std::clamp(com_.y() / l, -0.9, 0.9));
    com_velocity_ += acc * dt;
    com_ += com_velocity_ * dt + sway * 1e-5;
    const double pitch = std::asin(std::clamp(com_.x() / l, -0.9, 0.9));
    const double roll = -std::asin(std::clamp(com_.y() / l, -0.9, 0.9));
    const Eigen::Matrix3d r = tilt_rotation(roll, pitch);
    frame_.accel_mps2 = r.transpose() * Eigen::Vector3d(0, 0, kG) +
                        Eigen::Vector3d(noise_(rng_), noise_(rng_), noise_(rng_)) * 0.02;
    frame_.gyro_radps =
        Eigen::Vector3d((roll - roll0) / dt, (pitch - pitch0) / dt * std::cos(roll), 0.0) +
        Eigen::Vector3d(noise_(rng_), noise_(rng_), noise_(rng_)) * 0.002;
    frame_.time_s += dt;
    ++frame_.sequence;
    return frame_;
  }

  SensorFrame& frame() { return frame_; }
  const Eigen::Vector2d& com() const { return com_; }

 private:
  ControllerConfig config_;
  double omega_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> noise_{0.0, 1.0};
  std::normal_distribution<double> sway_{0.0, 1.0};
  SensorFrame frame_;
  Eigen::Vector2d com_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d com_velocity_ = Eigen::Vector2d::Zero();
  bool balancing_ = true;
};

}  // namespace exo::controller::testing
