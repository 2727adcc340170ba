// The virtual human's leg inverse kinematics (used by its stepping reflex): IK and FK agree, FK
// agrees with the Bullet model built from the generated URDF, and the sole is kept level.
#include <gtest/gtest.h>

#include <cmath>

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

}  // namespace
}  // namespace exo::sim
