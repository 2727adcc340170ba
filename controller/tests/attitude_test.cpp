#include "exo/controller/attitude.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "exo/controller/com_estimator.hpp"
#include "exo/controller/config.hpp"

namespace exo::controller {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kG = 9.80665;

// A known tilting motion of the trunk: the body sways as a rigid pendulum of length L over the
// ankles, roll and pitch sinusoids; the IMU sits at the top.
struct Motion {
  double length = 0.92;
  double roll(double t) const { return 3.0 * kDeg * std::sin(2 * M_PI * 0.4 * t); }
  double pitch(double t) const {
    return 2.0 * kDeg + 5.0 * kDeg * std::sin(2 * M_PI * 0.25 * t + 0.5);
  }
  Eigen::Matrix3d rotation(double t) const { return tilt_rotation(roll(t), pitch(t)); }
  Eigen::Vector3d position(double t) const { return length * rotation(t).col(2); }
  // body rates for R = Ry(pitch) Rx(roll): (roll', pitch' cos(roll), -pitch' sin(roll))
  Eigen::Vector3d gyro(double t) const {
    const double h = 1e-6;
    const double rd = (roll(t + h) - roll(t - h)) / (2 * h);
    const double pd = (pitch(t + h) - pitch(t - h)) / (2 * h);
    return {rd, pd * std::cos(roll(t)), -pd * std::sin(roll(t))};
  }
  // specific force: R^T (a + g e_z), with the pendulum's own linear acceleration
  Eigen::Vector3d accel(double t) const {
    const double h = 1e-4;
    const Eigen::Vector3d a = (position(t + h) - 2 * position(t) + position(t - h)) / (h * h);
    return rotation(t).transpose() * (a + Eigen::Vector3d(0, 0, kG));
  }
};

struct Errors {
  double rms_deg = 0.0;
  double max_deg = 0.0;
};

TEST(Attitude, BodyRatesOfTheSyntheticMotionAreConsistent) {
  // R^T dR/dt must be the skew matrix of the body rates used below
  const Motion m;
  for (double t = 0.1; t < 5; t += 0.37) {
    const double h = 1e-6;
    const Eigen::Matrix3d dr = (m.rotation(t + h) - m.rotation(t - h)) / (2 * h);
    const Eigen::Matrix3d w = m.rotation(t).transpose() * dr;
    const Eigen::Vector3d g = m.gyro(t);
    EXPECT_NEAR(w(2, 1), g.x(), 1e-7);
    EXPECT_NEAR(w(0, 2), g.y(), 1e-7);
    EXPECT_NEAR(w(1, 0), g.z(), 1e-7);
  }
}

TEST(Attitude, TracksKnownTiltWithNoiseAndGyroBias) {
  const ControllerConfig config =
      load_controller_config(std::string(EXO_MODELS_DIR) + "/controller.yaml");
  AttitudeFilter filter(config.attitude);
  const Motion m;
  std::mt19937_64 rng(42);
  std::normal_distribution<double> gyro_noise(0.0, 0.005);  // rad/s, MPU6050-class
  std::normal_distribution<double> accel_noise(0.0, 0.05);  // m/s^2
  const Eigen::Vector3d bias(0.01, -0.015, 0.005);          // rad/s (0.6-0.9 deg/s)
  const double dt = 1e-3;
  Errors roll, pitch;
  double gyro_only_roll = m.roll(0.0);  // what integrating the biased gyro alone gives
  int n = 0;
  const Eigen::Vector3d noise_a0(accel_noise(rng), accel_noise(rng), accel_noise(rng));
  filter.reset(m.accel(0.0) + noise_a0);
  for (int k = 1; k <= 30000; ++k) {
    const double t = k * dt;
    const Eigen::Vector3d g =
        m.gyro(t) + bias + Eigen::Vector3d(gyro_noise(rng), gyro_noise(rng), gyro_noise(rng));
    const Eigen::Vector3d a =
        m.accel(t) + Eigen::Vector3d(accel_noise(rng), accel_noise(rng), accel_noise(rng));
    ASSERT_TRUE(filter.update(g, a, dt));
    gyro_only_roll += g.x() * dt;
    if (t < 15.0) continue;  // let the bias estimate converge
    const double er = (filter.roll() - m.roll(t)) / kDeg;
    const double ep = (filter.pitch() - m.pitch(t)) / kDeg;
    roll.rms_deg += er * er;
    pitch.rms_deg += ep * ep;
    roll.max_deg = std::max(roll.max_deg, std::abs(er));
    pitch.max_deg = std::max(pitch.max_deg, std::abs(ep));
    ++n;
  }
  roll.rms_deg = std::sqrt(roll.rms_deg / n);
  pitch.rms_deg = std::sqrt(pitch.rms_deg / n);
  EXPECT_LT(roll.rms_deg, 0.3);
  EXPECT_LT(pitch.rms_deg, 0.3);
  EXPECT_LT(roll.max_deg, 0.7);
  EXPECT_LT(pitch.max_deg, 0.7);
  // the roll/pitch gyro biases are observable and estimated
  EXPECT_NEAR(filter.gyro_bias().x(), bias.x(), 0.003);
  EXPECT_NEAR(filter.gyro_bias().y(), bias.y(), 0.003);
  // while the gyro alone has drifted by degrees
  EXPECT_GT(std::abs(gyro_only_roll - m.roll(30.0)) / kDeg, 10.0);
  RecordProperty("roll_rms_deg", std::to_string(roll.rms_deg));
  RecordProperty("pitch_rms_deg", std::to_string(pitch.rms_deg));
}

TEST(Attitude, InitialisesFromTheAccelerometerAndRejectsNonFinite) {
  AttitudeFilter f;
  const Eigen::Matrix3d r = tilt_rotation(0.1, -0.2);
  f.reset(r.transpose() * Eigen::Vector3d(0, 0, kG));
  EXPECT_NEAR(f.roll(), 0.1, 1e-12);
  EXPECT_NEAR(f.pitch(), -0.2, 1e-12);
  EXPECT_FALSE(f.update(Eigen::Vector3d(NAN, 0, 0), Eigen::Vector3d(0, 0, kG), 1e-3));
  EXPECT_NEAR(f.roll(), 0.1, 1e-12);
}

TEST(Attitude, WaitsForAGravityLikeSampleBeforeInitialising) {
  AttitudeFilter f;
  EXPECT_FALSE(
      f.update(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.02, 0.03, -0.04), 1e-3));  // free fall
  EXPECT_FALSE(f.initialised());
  const Eigen::Matrix3d r = tilt_rotation(0.05, 0.1);
  EXPECT_TRUE(f.update(Eigen::Vector3d::Zero(), r.transpose() * Eigen::Vector3d(0, 0, kG), 1e-3));
  EXPECT_TRUE(f.initialised());
  EXPECT_NEAR(f.roll(), 0.05, 1e-9);
  EXPECT_NEAR(f.pitch(), 0.1, 1e-9);
}

TEST(Attitude, IgnoresTheAccelerometerDuringImpacts) {
  AttitudeFilter f;
  f.reset(Eigen::Vector3d(0, 0, kG));
  // a 2 g shock sideways for 50 ms: with the gate the estimate stays level
  for (int k = 0; k < 50; ++k)
    f.update(Eigen::Vector3d::Zero(), Eigen::Vector3d(2 * kG, 0, kG), 1e-3);
  EXPECT_NEAR(f.pitch(), 0.0, 1e-12);
}

TEST(ComEstimator, PendulumOverTheBaseAndFilteredVelocity) {
  ComEstimator est(ComEstimatorParams{0.92, 15.0});
  const Eigen::Vector2d base(0.05, 0.0);
  // a forward lean of 5 deg puts the CoM L sin(5 deg) ahead of the base
  est.update(0.0, 5 * kDeg, base, 1e-3);
  EXPECT_NEAR(est.com().x(), 0.05 + 0.92 * std::sin(5 * kDeg), 1e-12);
  EXPECT_NEAR(est.com().y(), 0.0, 1e-12);
  // rolling right (positive roll) moves the CoM to -y
  EXPECT_LT(ComEstimator::lean_offset(0.1, 0.0, 0.92).y(), -0.09);
  // a constant pitch rate gives a CoM velocity of L cos(pitch) pitch' once the filter settles
  ComEstimator e2(ComEstimatorParams{0.92, 15.0});
  const double rate = 0.2;
  for (int k = 0; k <= 500; ++k) e2.update(0.0, rate * k * 1e-3, base, 1e-3);
  EXPECT_NEAR(e2.velocity().x(), 0.92 * std::cos(0.1) * rate, 2e-3);
  // moving the base does not produce a velocity spike
  const double vx = e2.velocity().x();
  e2.update(0.0, rate * 501e-3, base + Eigen::Vector2d(0.0, 0.2), 1e-3);
  EXPECT_NEAR(e2.velocity().x(), vx, 1e-3);
  EXPECT_NEAR(e2.velocity().y(), 0.0, 1e-9);
}

}  // namespace
}  // namespace exo::controller
