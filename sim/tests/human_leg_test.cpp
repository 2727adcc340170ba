// The virtual human's leg inverse kinematics (used by its stepping reflex): IK and FK agree, FK
// agrees with the Bullet model built from the generated URDF, and the sole is kept level.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "exo/sim/models.hpp"
#include "exo/sim/multibody.hpp"
#include "exo/sim/world.hpp"

namespace exo::sim {
namespace {

TEST(HumanLeg, InverseThenForwardKinematicsReturnsTheTarget) {
  const Anthropometry a = anthropometry(Subject{});
  int n = 0;
  for (int side : {1, -1}) {
    for (double x = -0.4; x <= 0.41; x += 0.1) {
      for (double y = -0.2; y <= 0.21; y += 0.1) {
        for (double z = -0.80; z <= -0.39; z += 0.1) {
          const Eigen::Vector3d p(x, y, z);
          HumanLegAngles q;
          if (human_leg_ik(a, side, p, 0.0, 0.0, q)) continue;  // out of reach: clamped
          EXPECT_LT((human_leg_fk(a, side, q) - p).norm(), 1e-9) << p.transpose();
          EXPECT_GE(q.knee, 0.0);  // the knee bends backward only
          ++n;
        }
      }
    }
  }
  EXPECT_GT(n, 300);
}

TEST(HumanLeg, OutOfReachIsFlaggedAndPulledInAlongTheSameDirection) {
  const Anthropometry a = anthropometry(Subject{});
  const Eigen::Vector3d far(0.6, 0.0, -0.9);
  HumanLegAngles q;
  EXPECT_TRUE(human_leg_ik(a, 1, far, 0.0, 0.0, q));
  const Eigen::Vector3d p = human_leg_fk(a, 1, q);
  EXPECT_NEAR(p.norm(), 0.999 * (a.thigh_length + a.shank_length), 1e-9);
  EXPECT_LT((p.normalized() - far.normalized()).norm(), 1e-9);
}

// The analytic chain is the one of the URDF: set the IK angles on the Bullet model of the human
// and read the ankle and the foot's orientation back.
TEST(HumanLeg, MatchesTheBulletModelAndKeepsTheSoleLevel) {
  const Subject subject;
  const Anthropometry a = anthropometry(subject);
  World world;
  MultiBody human(world, human_urdf(subject), "human model", BuildOptions{});
  human.set_root_pose(Eigen::Isometry3d::Identity());
  const char* names[2] = {"left", "right"};
  for (int leg = 0; leg < 2; ++leg) {
    const int side = leg == 0 ? 1 : -1;
    const std::string s = names[leg];
    const Eigen::Vector3d hip(0.0, side * a.hip_half_width, 0.0);
    for (const Eigen::Vector3d& target :
         {Eigen::Vector3d(0.3, side * 0.12, -0.75), Eigen::Vector3d(-0.2, -side * 0.02, -0.7),
          Eigen::Vector3d(0.05, side * 0.2, -0.6)}) {
      HumanLegAngles q;
      ASSERT_FALSE(human_leg_ik(a, side, target, 0.0, 0.0, q));
      human.bullet().setJointPos(human.joint(s + "_hip_abd_add"), q.abd_add);
      human.bullet().setJointPos(human.joint(s + "_hip_flex_ext"), q.flex_ext);
      human.bullet().setJointPos(human.joint(s + "_hip_rotation"), 0.0);
      human.bullet().setJointPos(human.joint(s + "_knee_flex_ext"), q.knee);
      human.bullet().setJointPos(human.joint(s + "_ankle_plantar_dorsi"), q.ankle_pd);
      human.bullet().setJointPos(human.joint(s + "_ankle_inv_ev"), q.ankle_ie);
      human.update_kinematics();
      const Eigen::Isometry3d foot = human.link_pose(human.link(s + "_foot"));
      EXPECT_LT((foot.translation() - hip - target).norm(), 1e-9) << s << " " << target.transpose();
      EXPECT_LT((foot.linear() * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitZ()).norm(), 1e-9)
          << "sole not level for " << s << " " << target.transpose();
    }
  }
}

// The human's support polygon (its stepping trigger and post-step CoM target): the convex hull of
// two soles, checked against a brute-force hull membership test.
TEST(SupportRegion, SideBySideFeetGiveTheirBoundingBox) {
  const Eigen::Vector2d half(0.1, 0.03), c0(0.0, 0.09), c1(0.0, -0.09);
  Eigen::Vector2d n;
  EXPECT_TRUE(support_region(c0, c1, half, {0.09, 0.0}, n));
  EXPECT_TRUE(support_region(c0, c1, half, {-0.09, 0.11}, n));
  EXPECT_FALSE(support_region(c0, c1, half, {0.11, 0.0}, n));
  EXPECT_NEAR(n.x(), 0.1, 1e-9);
  EXPECT_LE(std::abs(n.y()), 0.03 + 1e-9);  // any point of the front edge near p
  EXPECT_FALSE(support_region(c0, c1, half, {0.0, -0.13}, n));
  EXPECT_NEAR(n.y(), -0.12, 1e-6);
}

TEST(SupportRegion, DiagonalStanceIsABandNotTheBoundingBox) {
  // after a long diagonal step: left foot behind, right foot 0.35 m ahead and 0.36 m to the right
  const Eigen::Vector2d half(0.1, 0.03), c0(0.05, 0.05), c1(0.40, -0.31);
  // the convex hull of the 8 sole corners, by brute force: p is inside when no edge direction
  // separates it (point-in-convex-hull as "left of every hull edge" of the gift-wrapped corners)
  std::vector<Eigen::Vector2d> corners;
  for (const auto& c : {c0, c1})
    for (double sx : {-1.0, 1.0})
      for (double sy : {-1.0, 1.0})
        corners.emplace_back(c + Eigen::Vector2d(sx * half.x(), sy * half.y()));
  const auto cross = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() * b.y() - a.y() * b.x();
  };
  const auto in_hull = [&](const Eigen::Vector2d& p) {
    // inside iff for every pair of corners whose line has all corners on one side, p is on it too
    for (const auto& a : corners) {
      for (const auto& b : corners) {
        if ((b - a).norm() < 1e-12) continue;
        bool left = true;
        for (const auto& c : corners) left = left && cross(b - a, c - a) >= -1e-12;
        if (left && cross(b - a, p - a) < -1e-9) return false;
      }
    }
    return true;
  };
  int inside = 0, outside = 0;
  for (double x = -0.1025; x <= 0.56; x += 0.01) {
    for (double y = -0.4025; y <= 0.14; y += 0.01) {
      const Eigen::Vector2d p(x, y);
      Eigen::Vector2d n;
      const bool in = support_region(c0, c1, half, p, n);
      ASSERT_EQ(in, in_hull(p)) << p.transpose();
      EXPECT_TRUE(in_hull(n)) << "the nearest point lies in the region: " << n.transpose();
      if (in) {
        EXPECT_LT((n - p).norm(), 1e-12);
        ++inside;
      } else {
        ++outside;
      }
    }
  }
  EXPECT_GT(inside, 100);
  EXPECT_GT(outside, 1000);
  // the middle of the feet's bounding box, off the band, is outside: the old box test took it in
  Eigen::Vector2d n;
  EXPECT_FALSE(support_region(c0, c1, half, {0.05, -0.31}, n));
}

}  // namespace
}  // namespace exo::sim
