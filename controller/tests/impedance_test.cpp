#include "exo/controller/impedance.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "exo/controller/config.hpp"

namespace exo::controller {
namespace {

constexpr double kDeg = M_PI / 180.0;

class ImpedanceTest : public ::testing::Test {
 protected:
  ControllerConfig config =
      load_controller_config(std::string(EXO_MODELS_DIR) + "/controller.yaml");
  const ImpedanceParams& p = config.impedance;
  JointArray q{}, qdot{}, q_des{}, qdot_des{}, tau{};
  JointCommand out;
  void SetUp() override {
    for (int i = 0; i < kJoints; ++i) q[i] = q_des[i] = 10 * kDeg;
  }
};

TEST_F(ImpedanceTest, PaperStiffnessesPerDegree) {
  // 10 deg of error on every left joint: 1.5 / 0.4 / 0.4 Nm/deg
  for (int j = 0; j < 3; ++j) q_des[j] = q[j] + 10 * kDeg;
  EXPECT_EQ(impedance_control(p, {true, false}, q_des, qdot_des, q, qdot, tau, out),
            ImpedanceStatus::kOk);
  EXPECT_NEAR(out.tau_desired_nm[0], 15.0, 1e-12);
  EXPECT_NEAR(out.tau_desired_nm[1], 4.0, 1e-12);
  EXPECT_NEAR(out.tau_desired_nm[2], 4.0, 1e-12);
}

TEST_F(ImpedanceTest, ZeroTorqueModeRendersNoStiffnessButKeepsTheTorqueLoop) {
  for (int i = 0; i < kJoints; ++i) {
    q_des[i] = q[i] + 20 * kDeg;
    tau[i] = 2.0;  // the wearer drags the exo: the sensors feel 2 Nm
  }
  (void)impedance_control(p, {false, false}, q_des, qdot_des, q, qdot, tau, out);
  for (int i = 0; i < kJoints; ++i) {
    EXPECT_EQ(out.tau_desired_nm[i], 0.0);
    const int j = i % 3;
    // flex/ext: the P torque loop drives the measured torque towards zero; abd/add has no sensor
    EXPECT_NEAR(out.tau_command_nm[i], j == 0 ? 0.0 : -p.torque_loop_kp[j] * 2.0, 1e-12) << i;
  }
}

TEST_F(ImpedanceTest, InnerTorqueLoopAndCurrentCommand) {
  q_des[1] = q[1] + 10 * kDeg;  // 4 Nm desired on the left hip flex/ext
  tau[1] = 1.0;
  q_des[0] = q[0] + 2 * kDeg;  // 3 Nm desired on the left hip abd/add, open loop through current
  tau[0] = 100.0;              // ignored: no torque sensor there
  (void)impedance_control(p, {true, false}, q_des, qdot_des, q, qdot, tau, out);
  EXPECT_NEAR(out.tau_command_nm[1], 4.0 + p.torque_loop_kp[1] * (4.0 - 1.0), 1e-12);
  EXPECT_NEAR(out.current_command_a[1], out.tau_command_nm[1] / p.torque_per_amp_nm[1], 1e-12);
  EXPECT_NEAR(out.tau_command_nm[0], 3.0, 1e-12);
  EXPECT_NEAR(out.current_command_a[0], 3.0 / p.torque_per_amp_nm[0], 1e-12);
}

TEST_F(ImpedanceTest, DampingActsOnTheVelocityError) {
  ImpedanceParams pd = p;
  pd.damping_nm_s_per_rad = {2.0, 3.0, 4.0};
  qdot_des[5] = 1.0;
  (void)impedance_control(pd, {false, true}, q_des, qdot_des, q, qdot, tau, out);
  EXPECT_NEAR(out.tau_desired_nm[5], 4.0, 1e-12);
}

TEST_F(ImpedanceTest, TorqueAndRangeOfMotionLimitsComeLast) {
  q_des[1] = q[1] + 500 * kDeg;  // 200 Nm asked of the hip flex/ext
  EXPECT_EQ(impedance_control(p, {true, false}, q_des, qdot_des, q, qdot, tau, out),
            ImpedanceStatus::kLimited);
  EXPECT_DOUBLE_EQ(out.tau_desired_nm[1], p.max_torque_nm[1]);
  EXPECT_DOUBLE_EQ(out.tau_command_nm[1], p.max_torque_nm[1]);
  // a knee beyond its range: no torque pushing further out, torque back in is allowed
  q[2] = p.max_position_rad[2] + 1 * kDeg;
  q_des[2] = q[2] + 5 * kDeg;
  (void)impedance_control(p, {true, false}, q_des, qdot_des, q, qdot, tau, out);
  EXPECT_EQ(out.tau_command_nm[2], 0.0);
  q_des[2] = q[2] - 5 * kDeg;
  (void)impedance_control(p, {true, false}, q_des, qdot_des, q, qdot, tau, out);
  EXPECT_NEAR(out.tau_desired_nm[2], -2.0, 1e-12);
}

TEST_F(ImpedanceTest, NonFiniteInputGivesZeroTorqueEverywhere) {
  q_des[0] = q[0] + 10 * kDeg;
  qdot[4] = NAN;
  EXPECT_EQ(impedance_control(p, {true, true}, q_des, qdot_des, q, qdot, tau, out),
            ImpedanceStatus::kInvalidInput);
  for (int i = 0; i < kJoints; ++i) {
    EXPECT_EQ(out.tau_command_nm[i], 0.0);
    EXPECT_EQ(out.current_command_a[i], 0.0);
  }
}

}  // namespace
}  // namespace exo::controller
