#include "exo/controller/balance_detector.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>
#include <random>

namespace exo::controller {
namespace {

// Quiet-standing sway of the DCM: an AR(1) process (correlated like real sway, ~1 Hz) with a
// given stationary covariance, around a mean offset from the support centre.
class Sway {
 public:
  Sway(std::uint64_t seed, const Eigen::Vector2d& mean, const Eigen::Matrix2d& cov)
      : rng_(seed), mean_(mean), chol_(cov.llt().matrixL()) {}
  Eigen::Vector2d next() {
    const double a = 0.995;  // 1 kHz, time constant 0.2 s
    const Eigen::Vector2d w(n_(rng_), n_(rng_));
    state_ = a * state_ + std::sqrt(1 - a * a) * w;
    return mean_ + chol_ * state_;
  }
  Eigen::Vector2d white() { return mean_ + chol_ * Eigen::Vector2d(n_(rng_), n_(rng_)); }

 private:
  std::mt19937_64 rng_;
  std::normal_distribution<double> n_{0.0, 1.0};
  Eigen::Vector2d mean_;
  Eigen::Matrix2d chol_;
  Eigen::Vector2d state_ = Eigen::Vector2d::Zero();
};

Eigen::Matrix2d sway_covariance() {
  // 6 mm anteroposterior, 3 mm mediolateral, slightly correlated
  Eigen::Matrix2d c;
  c << 36e-6, 4e-6, 4e-6, 9e-6;
  return c;
}

BalanceDetectorParams params() {
  BalanceDetectorParams p;
  p.calibration_samples = 20000;  // 20 s of correlated sway for a good estimate
  p.threshold_scale = 4.0;
  p.trigger_cycles = 10;
  p.release_scale = 0.5;
  p.release_cycles = 100;
  p.min_std_m = 1e-4;
  return p;
}

TEST(BalanceDetector, CalibratesMeanAndCovarianceOfTheSway) {
  const Eigen::Vector2d mean(0.03, -0.004);
  Sway sway(1, mean, sway_covariance());
  BalanceDetector d(params());
  for (int k = 0; k < params().calibration_samples - 1; ++k) {
    EXPECT_EQ(d.update(sway.next()), DetectorState::kCalibrating);
  }
  EXPECT_EQ(d.update(sway.next()), DetectorState::kBalanced);
  EXPECT_NEAR(d.mean().x(), mean.x(), 0.0015);
  EXPECT_NEAR(d.mean().y(), mean.y(), 0.0008);
  const Eigen::Matrix2d c = d.covariance();
  EXPECT_NEAR(c(0, 0), 36e-6, 36e-6 * 0.25);
  EXPECT_NEAR(c(1, 1), 9e-6, 9e-6 * 0.25);
}

TEST(BalanceDetector, NinetyFivePercentOfSwayLiesInsideTheEllipse) {
  // with white samples of the calibrated distribution, m^2 <= 5.991 for 95 % of them
  const Eigen::Vector2d mean(0.0, 0.0);
  Sway sway(2, mean, sway_covariance());
  BalanceDetectorParams p = params();
  p.calibration_samples = 100000;
  p.min_std_m = 1e-9;
  BalanceDetector d(p);
  for (int k = 0; k < p.calibration_samples; ++k) (void)d.update(sway.white());
  int inside = 0;
  const int n = 100000;
  for (int k = 0; k < n; ++k) {
    (void)d.update(sway.white());
    inside += d.distance2() <= kChiSquare95TwoDof;
  }
  EXPECT_NEAR(static_cast<double>(inside) / n, 0.95, 0.005);
}

TEST(BalanceDetector, QuietStandingNeverTriggers) {
  Sway sway(3, {0.02, 0.0}, sway_covariance());
  BalanceDetector d(params());
  for (int k = 0; k < params().calibration_samples; ++k) (void)d.update(sway.next());
  for (int k = 0; k < 120000; ++k) ASSERT_EQ(d.update(sway.next()), DetectorState::kBalanced) << k;
}

TEST(BalanceDetector, PushesInEightDirectionsTriggerWhenTheEllipseIsLeft) {
  const Eigen::Matrix2d cov = sway_covariance();
  for (int dir = 0; dir < 8; ++dir) {
    const double angle = dir * M_PI / 4;
    const Eigen::Vector2d u(std::cos(angle), std::sin(angle));
    Sway sway(10 + dir, {0.02, 0.0}, cov);
    BalanceDetector d(params());
    for (int k = 0; k < params().calibration_samples; ++k) (void)d.update(sway.next());
    // the push moves the DCM away at 0.3 m/s from where the sway had it, much faster than the
    // sway itself, which is frozen at its value at push onset (plus 0.2 mm of sensor noise)
    const double speed = 0.3e-3;  // m per cycle
    const Eigen::Vector2d onset = sway.next() - d.mean();
    const Eigen::Matrix2d info = d.covariance().inverse();
    // m^2(k) = (onset + speed k u)' S^-1 (onset + speed k u) crosses the threshold at k*
    const double qa = speed * speed * u.dot(info * u);
    const double qb = 2.0 * speed * u.dot(info * onset);
    const double qc = onset.dot(info * onset) - d.trigger_threshold();
    const double k_star = (-qb + std::sqrt(qb * qb - 4 * qa * qc)) / (2 * qa);
    std::mt19937_64 rng(dir);
    std::normal_distribution<double> noise(0.0, 0.2e-3);
    int detected = -1;
    for (int k = 1; k < 2000; ++k) {
      const Eigen::Vector2d x =
          d.mean() + onset + speed * k * u + Eigen::Vector2d(noise(rng), noise(rng));
      if (d.update(x) == DetectorState::kBalanceLost) {
        detected = k;
        break;
      }
    }
    ASSERT_GT(detected, 0) << "direction " << dir;
    // 10 consecutive cycles after the crossing, give or take the sensor noise
    EXPECT_NEAR(detected, std::ceil(k_star) + params().trigger_cycles - 1, 3.0)
        << "direction " << dir;
  }
}

TEST(BalanceDetector, ShortExcursionsAreDebounced) {
  Sway sway(4, {0.0, 0.0}, sway_covariance());
  BalanceDetector d(params());
  for (int k = 0; k < params().calibration_samples; ++k) (void)d.update(sway.next());
  const Eigen::Vector2d far(0.05, 0.0);  // far outside the ellipse
  for (int k = 0; k < 9; ++k) EXPECT_EQ(d.update(far), DetectorState::kBalanced);
  EXPECT_EQ(d.update(Eigen::Vector2d::Zero()), DetectorState::kBalanced);
  for (int k = 0; k < 9; ++k) EXPECT_EQ(d.update(far), DetectorState::kBalanced);
  EXPECT_EQ(d.update(far), DetectorState::kBalanceLost);
}

TEST(BalanceDetector, HysteresisHoldsBetweenTheThresholdsAndReleasesAfterTheCount) {
  Sway sway(5, {0.0, 0.0}, sway_covariance());
  BalanceDetector d(params());
  for (int k = 0; k < params().calibration_samples; ++k) (void)d.update(sway.next());
  const Eigen::Vector2d far(0.05, 0.0);
  for (int k = 0; k < 10; ++k) (void)d.update(far);
  ASSERT_EQ(d.state(), DetectorState::kBalanceLost);
  // between release and trigger thresholds: stays lost
  const double sx = std::sqrt(1.0 / d.covariance().inverse()(0, 0));
  const Eigen::Vector2d mid(d.mean().x() + sx * std::sqrt(0.75 * d.trigger_threshold()),
                            d.mean().y());
  for (int k = 0; k < 1000; ++k) ASSERT_EQ(d.update(mid), DetectorState::kBalanceLost);
  // back at the mean: released after exactly release_cycles
  for (int k = 0; k < params().release_cycles - 1; ++k) {
    ASSERT_EQ(d.update(d.mean()), DetectorState::kBalanceLost);
  }
  EXPECT_EQ(d.update(d.mean()), DetectorState::kBalanced);
}

TEST(BalanceDetector, NonFiniteSamplesAreIgnored) {
  Sway sway(6, {0.0, 0.0}, sway_covariance());
  BalanceDetector d(params());
  for (int k = 0; k < params().calibration_samples; ++k) (void)d.update(sway.next());
  const Eigen::Matrix2d before = d.covariance();
  EXPECT_EQ(d.update(Eigen::Vector2d(NAN, 0.0)), DetectorState::kBalanced);
  EXPECT_EQ(d.covariance(), before);
}

// Quiet standing over minutes: the 2 s calibration sees less sway than there is later (it grows
// to twice its first seconds' size over a minute) and the stance drifts 1 cm. With the ellipse
// fixed at calibration (the paper) that is a balance loss; tracking the sway, 10 minutes pass
// without one.
TEST(BalanceDetector, TrackingTheSwayKeepsTenMinutesOfDriftingStandingQuiet) {
  auto first_trigger_s = [](int tracking_cycles) {
    BalanceDetectorParams p = params();
    p.calibration_samples = 2000;
    p.min_std_m = 0.002;
    p.tracking_cycles = tracking_cycles;
    BalanceDetector d(p);
    Sway sway(7, {0.0, 0.0}, sway_covariance());
    const Eigen::Vector2d centre(0.02, 0.0);
    for (int k = 0; k < p.calibration_samples; ++k) (void)d.update(centre + 0.5 * sway.next());
    for (int k = 0; k < 600000; ++k) {
      const double ramp = std::min(1.0, k / 60000.0);  // over the first minute
      const Eigen::Vector2d x =
          centre + (0.5 + 0.5 * ramp) * sway.next() + 0.01 * ramp * Eigen::Vector2d(1.0, 0.5);
      if (d.update(x) == DetectorState::kBalanceLost) return k * 1e-3;
    }
    return -1.0;
  };
  EXPECT_GT(first_trigger_s(0), 0.0) << "the fixed ellipse must trigger, or the test shows nothing";
  EXPECT_EQ(first_trigger_s(20000), -1.0) << "tracked over 20 s: no balance loss in 10 min";
}

// The tracking learns only from samples well inside the ellipse, slowly: a push is detected on the
// same cycle as without it.
TEST(BalanceDetector, TrackingDoesNotDelayTheDetectionOfAPush) {
  auto detected_at = [](int tracking_cycles) {
    BalanceDetectorParams p = params();
    p.tracking_cycles = tracking_cycles;
    BalanceDetector d(p);
    Sway sway(9, {0.02, 0.0}, sway_covariance());
    for (int k = 0; k < p.calibration_samples + 30000; ++k) (void)d.update(sway.next());
    const Eigen::Vector2d onset = sway.next();
    for (int k = 1; k < 2000; ++k) {
      if (d.update(onset + 0.3e-3 * k * Eigen::Vector2d(0.0, 1.0)) == DetectorState::kBalanceLost)
        return k;
    }
    return -1;
  };
  const int fixed = detected_at(0), tracked = detected_at(20000);
  ASSERT_GT(fixed, 0);
  ASSERT_GT(tracked, 0);
  EXPECT_NEAR(tracked, fixed, 3) << "a 0.3 m/s DCM runaway, cycles after onset";
}

}  // namespace
}  // namespace exo::controller
