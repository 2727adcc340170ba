#include "exo/controller/leg_kinematics.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include <cmath>
#include <random>

namespace exo::controller {
namespace {

LegGeometry geometry() {
  LegGeometry g;
  g.l0_m = 0.05;
  g.l1_m = 0.04;
  g.l2_m = 0.41;
  g.l3_m = 0.41;
  g.min_knee_rad = 2.0 * M_PI / 180.0;
  g.max_knee_rad = 110.0 * M_PI / 180.0;
  return g;
}

constexpr double kDeg = M_PI / 180.0;

TEST(LegKinematics, StandingPoseIsBelowTheHip) {
  const LegGeometry g = geometry();
  const Eigen::Vector3d p = leg_fk(g, Leg::kLeft, LegAngles::Zero());
  EXPECT_NEAR(p.x(), 0.0, 1e-15);
  EXPECT_NEAR(p.y(), g.l0_m + g.l1_m, 1e-15);
  EXPECT_NEAR(p.z(), -(g.l2_m + g.l3_m), 1e-15);
  const Eigen::Vector3d r = leg_fk(g, Leg::kRight, LegAngles::Zero());
  EXPECT_NEAR(r.y(), -(g.l0_m + g.l1_m), 1e-15);
  // hip flexion moves the foot forward; abduction moves it outward on both sides
  EXPECT_GT(leg_fk(g, Leg::kLeft, LegAngles(0, 0.3, 0)).x(), 0.1);
  EXPECT_GT(leg_fk(g, Leg::kLeft, LegAngles(0.2, 0, 0)).y(), p.y() + 0.1);
  EXPECT_LT(leg_fk(g, Leg::kRight, LegAngles(0.2, 0, 0)).y(), r.y() - 0.1);
  // knee flexion lifts the foot and brings it back
  const Eigen::Vector3d k = leg_fk(g, Leg::kLeft, LegAngles(0, 0, 0.5));
  EXPECT_LT(k.x(), -0.1);
  EXPECT_GT(k.z(), p.z() + 0.04);
}

TEST(LegKinematics, IkInvertsFkOverTheReachableWorkspaceOfBothLegs) {
  const LegGeometry g = geometry();
  int checked = 0;
  for (const Leg leg : {Leg::kLeft, Leg::kRight}) {
    for (double a = -20; a <= 30; a += 5) {
      for (double f = -30; f <= 100; f += 10) {
        for (double k = 3; k <= 108; k += 7) {
          const LegAngles q(a * kDeg, f * kDeg, k * kDeg);
          // the IK branch has the ankle below the hip flexion axis in the leg plane
          const double h = g.l2_m * std::cos(q[1]) + g.l3_m * std::cos(q[1] - q[2]);
          if (h < 0.05) continue;
          const Eigen::Vector3d p = leg_fk(g, leg, q);
          const IkResult ik = leg_ik(g, leg, p);
          ASSERT_EQ(ik.status, IkStatus::kOk) << a << " " << f << " " << k;
          EXPECT_LT((leg_fk(g, leg, ik.q) - p).norm(), 1e-9);
          EXPECT_LT((ik.q - q).norm(), 1e-7) << "the same branch (knee flexed forward)";
          ++checked;
        }
      }
    }
  }
  EXPECT_GT(checked, 3000);
}

TEST(LegKinematics, AnalyticJacobianMatchesNumericalDifferentiation) {
  const LegGeometry g = geometry();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> ua(-0.3, 0.5), uf(-0.5, 1.6), uk(0.1, 1.8);
  const double h = 1e-6;
  for (const Leg leg : {Leg::kLeft, Leg::kRight}) {
    for (int n = 0; n < 200; ++n) {
      const LegAngles q(ua(rng), uf(rng), uk(rng));
      const Eigen::Matrix3d j = leg_jacobian(g, leg, q);
      for (int c = 0; c < 3; ++c) {
        LegAngles qp = q, qm = q;
        qp[c] += h;
        qm[c] -= h;
        const Eigen::Vector3d num = (leg_fk(g, leg, qp) - leg_fk(g, leg, qm)) / (2 * h);
        EXPECT_LT((num - j.col(c)).norm(), 1e-8);
      }
      // the IK Jacobian dq/dp is the inverse: check it through the IK itself
      const Eigen::Vector3d p = leg_fk(g, leg, q);
      const Eigen::Matrix3d jinv = j.inverse();
      for (int c = 0; c < 3; ++c) {
        Eigen::Vector3d pp = p, pm = p;
        pp[c] += h;
        pm[c] -= h;
        const IkResult a = leg_ik(g, leg, pp);
        const IkResult b = leg_ik(g, leg, pm);
        if (a.status != IkStatus::kOk || b.status != IkStatus::kOk) continue;
        EXPECT_LT(((a.q - b.q) / (2 * h) - jinv.col(c)).norm(), 1e-5 * (1.0 + jinv.norm()));
      }
    }
  }
}

TEST(LegKinematics, UnreachableTargetsAreClampedAndFlagged) {
  const LegGeometry g = geometry();
  // straight down, further than the leg reaches
  const IkResult far = leg_ik(g, Leg::kLeft, Eigen::Vector3d(0.0, 0.09, -1.2));
  EXPECT_EQ(far.status, IkStatus::kClamped);
  EXPECT_GE(far.q[2], g.min_knee_rad - 1e-12);
  EXPECT_TRUE(far.q.allFinite());
  EXPECT_LT(far.reached_m.z(), -0.8);
  EXPECT_LT((leg_fk(g, Leg::kLeft, far.q) - far.reached_m).norm(), 1e-12);
  // far forward and down: clamped to the reach boundary in the same direction
  const IkResult fwd = leg_ik(g, Leg::kLeft, Eigen::Vector3d(1.0, 0.09, -1.0));
  EXPECT_EQ(fwd.status, IkStatus::kClamped);
  EXPECT_GT(fwd.reached_m.x(), 0.4);
  EXPECT_NEAR(std::atan2(fwd.reached_m.x(), -fwd.reached_m.z()), M_PI / 4, 0.05);
  // too close to the hip for the knee range
  const IkResult close = leg_ik(g, Leg::kRight, Eigen::Vector3d(0.0, -0.09, -0.1));
  EXPECT_EQ(close.status, IkStatus::kClamped);
  EXPECT_LE(close.q[2], g.max_knee_rad + 1e-12);
  // inside the abd/add offset cylinder
  const IkResult inside = leg_ik(g, Leg::kLeft, Eigen::Vector3d(0.3, 0.05, -0.01));
  EXPECT_EQ(inside.status, IkStatus::kClamped);
  EXPECT_TRUE(inside.q.allFinite());
  // non-finite input
  const IkResult bad = leg_ik(g, Leg::kLeft, Eigen::Vector3d(NAN, 0.0, -0.8));
  EXPECT_EQ(bad.status, IkStatus::kInvalidInput);
  EXPECT_TRUE(bad.q.allFinite());
}

}  // namespace
}  // namespace exo::controller
