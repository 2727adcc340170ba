#include "exo/controller/swing_trajectory.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace exo::controller {
namespace {

TEST(Quintic, MeetsItsBoundaryConditions) {
  const Pva a{0.1, -0.4, 2.0};
  const Pva b{0.7, 0.3, -1.0};
  const Quintic q(0.2, 0.5, a, b);
  const Pva s = q.eval(0.2);
  EXPECT_NEAR(s.p, a.p, 1e-14);
  EXPECT_NEAR(s.v, a.v, 1e-13);
  EXPECT_NEAR(s.a, a.a, 1e-12);
  const Pva e = q.eval(0.7 - 1e-12);
  EXPECT_NEAR(e.p, b.p, 1e-9);
  EXPECT_NEAR(e.v, b.v, 1e-8);
  EXPECT_NEAR(e.a, b.a, 1e-6);
}

TEST(Quintic, DerivativesAreConsistent) {
  const Quintic q(0.0, 1.0, Pva{0.0, 0.5, 0.0}, Pva{1.0, 0.0, 0.0});
  const double h = 1e-6;
  for (double t = 0.05; t < 0.95; t += 0.1) {
    EXPECT_NEAR((q.eval(t + h).p - q.eval(t - h).p) / (2 * h), q.eval(t).v, 1e-7);
    EXPECT_NEAR((q.eval(t + h).v - q.eval(t - h).v) / (2 * h), q.eval(t).a, 1e-6);
  }
}

class SwingTest : public ::testing::Test {
 protected:
  SwingParams params{0.07, 0.4};
  Eigen::Vector2d start{0.0, -0.09};
  Eigen::Vector2d target{0.35, -0.15};
  double duration = 0.5;
};

TEST_F(SwingTest, RestsAtLiftOffAndTouchdown) {
  SwingTrajectory s(params);
  s.start(start, target, duration);
  const FootState a = s.eval(0.0);
  EXPECT_NEAR((a.p.head<2>() - start).norm(), 0.0, 1e-15);
  EXPECT_NEAR(a.p.z(), 0.0, 1e-15);
  EXPECT_NEAR(a.v.norm(), 0.0, 1e-15);
  EXPECT_NEAR(a.a.norm(), 0.0, 1e-15);
  const FootState b = s.eval(duration * (1 - 1e-12));  // the polynomial itself, not the held end
  EXPECT_NEAR((b.p.head<2>() - target).norm(), 0.0, 1e-12);
  EXPECT_NEAR(b.p.z(), 0.0, 1e-12);
  EXPECT_NEAR(b.v.norm(), 0.0, 1e-12);
  EXPECT_NEAR(b.a.norm(), 0.0, 1e-9);  // jerk x 1e-12 of the duration
  // and just before touchdown it is already nearly at rest
  const FootState c = s.eval(duration - 1e-4);
  EXPECT_LT(c.v.norm(), 1e-5);
}

TEST_F(SwingTest, PeaksAtSevenCentimetresAtFortyPercent) {
  SwingTrajectory s(params);
  s.start(start, target, duration);
  double best_t = 0.0;
  double best_z = -1.0;
  for (int i = 0; i <= 10000; ++i) {
    const double t = duration * i / 10000.0;
    const double z = s.eval(t).p.z();
    if (z > best_z) {
      best_z = z;
      best_t = t;
    }
    EXPECT_GE(z, -1e-12);
    EXPECT_LE(z, 0.07 + 1e-12);
  }
  EXPECT_NEAR(best_z, 0.07, 1e-12);
  EXPECT_NEAR(best_t / duration, 0.4, 0.01);
  const FootState apex = s.eval(0.4 * duration);
  EXPECT_NEAR(apex.v.z(), 0.0, 1e-12);
  // monotone rise and fall
  for (int i = 1; i < 100; ++i) {
    const double t = duration * i / 100.0;
    if (t < 0.4 * duration - 1e-9) {
      EXPECT_GT(s.eval(t).v.z(), 0.0) << t;
    } else if (t > 0.4 * duration + 1e-9) {
      EXPECT_LT(s.eval(t).v.z(), 0.0) << t;
    }
  }
}

TEST_F(SwingTest, InPlaneMotionGoesStraightToTheTarget) {
  SwingTrajectory s(params);
  s.start(start, target, duration);
  const Eigen::Vector2d dir = (target - start).normalized();
  for (int i = 0; i <= 50; ++i) {
    const Eigen::Vector2d p = s.eval(duration * i / 50.0).p.head<2>() - start;
    EXPECT_NEAR(p.x() * dir.y() - p.y() * dir.x(), 0.0, 1e-12);
  }
}

void expect_continuous(const SwingTrajectory& before, const SwingTrajectory& after, double t) {
  const FootState a = before.eval(t);
  const FootState b = after.eval(t);
  EXPECT_NEAR((a.p - b.p).norm(), 0.0, 1e-12);
  EXPECT_NEAR((a.v - b.v).norm(), 0.0, 1e-10);
  EXPECT_NEAR((a.a - b.a).norm(), 0.0, 1e-8);
}

TEST_F(SwingTest, ReplanMidSwingHasNoJumpBeforeTheApex) {
  SwingTrajectory s(params);
  s.start(start, target, duration);
  const SwingTrajectory before = s;
  const double t = 0.1;
  s.replan(t, {0.5, -0.3}, 0.42);
  expect_continuous(before, s, t);
  // the new plan still ends at rest at the new target and still peaks at 0.07 m
  const FootState e = s.eval(0.42);
  EXPECT_NEAR((e.p.head<2>() - Eigen::Vector2d(0.5, -0.3)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(e.p.z(), 0.0, 1e-12);
  EXPECT_NEAR(e.v.norm(), 0.0, 1e-12);
  EXPECT_NEAR(s.eval(0.4 * 0.42).p.z(), 0.07, 1e-12);
}

TEST_F(SwingTest, ReplanAfterTheApexComesDownSmoothly) {
  SwingTrajectory s(params);
  s.start(start, target, duration);
  const SwingTrajectory before = s;
  const double t = 0.3;
  s.replan(t, {0.3, -0.1}, 0.6);
  expect_continuous(before, s, t);
  const FootState e = s.eval(0.6);
  EXPECT_NEAR(e.p.z(), 0.0, 1e-12);
  EXPECT_NEAR(e.v.norm(), 0.0, 1e-12);
  EXPECT_NEAR(e.a.norm(), 0.0, 1e-12);
}

TEST_F(SwingTest, RepeatedReplansEveryTickStayContinuous) {
  // the controller re-plans every cycle while the QP moves the target
  SwingTrajectory s(params);
  s.start(start, target, duration);
  const double dt = 1e-3;
  FootState prev = s.eval(0.0);
  for (int k = 1; k < 400; ++k) {
    const double t = k * dt;
    const SwingTrajectory before = s;
    const Eigen::Vector2d tgt = target + Eigen::Vector2d(0.1 * std::sin(5 * t), 0.05 * t);
    s.replan(t, tgt, duration + 0.05 * std::sin(3 * t));
    expect_continuous(before, s, t);
    const FootState now = s.eval(t);
    EXPECT_LT((now.p - prev.p).norm(), 0.01) << "t=" << t;
    prev = now;
  }
}

}  // namespace
}  // namespace exo::controller
