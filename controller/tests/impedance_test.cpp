#include "exo/controller/impedance.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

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

// The axis (xyz) of a joint of models/exo.urdf, read from the file the simulator loads.
std::array<double, 3> urdf_axis(const std::string& joint) {
  std::ifstream in(std::string(EXO_MODELS_DIR) + "/exo.urdf");
  std::stringstream text;
  text << in.rdbuf();
  const std::regex re("<joint name='" + joint + "'[^>]*>.*?<axis xyz='([^']*)'");
  std::smatch m;
  const std::string s = text.str();
  EXPECT_TRUE(std::regex_search(s, m, re)) << joint;
  std::array<double, 3> a{};
  std::istringstream(m[1].str()) >> a[0] >> a[1] >> a[2];
  return a;
}

TEST_F(ImpedanceTest, StanceHipReactionLeavesNoTorqueOnThePelvis) {
  // a swing of the left leg: 10 deg of abd/add and hip flex/ext error
  q_des[0] = q[0] + 10 * kDeg;
  q_des[1] = q[1] - 10 * kDeg;
  (void)impedance_control(p, {true, false}, q_des, qdot_des, q, qdot, tau, out);
  for (int j = 0; j < 3; ++j) EXPECT_EQ(out.tau_desired_nm[3 + j], 0.0);  // the paper's
  ImpedanceParams cancel = p;
  cancel.stance_hip_reaction = true;
  for (const bool left_swings : {true, false}) {
    const int sw = left_swings ? 0 : 3, st = left_swings ? 3 : 0;
    JointArray qd = q;
    qd[sw] = q[sw] + 10 * kDeg;
    qd[sw + 1] = q[sw + 1] - 10 * kDeg;
    (void)impedance_control(cancel, {left_swings, !left_swings}, qd, qdot_des, q, qdot, tau, out);
    EXPECT_NEAR(std::abs(out.tau_desired_nm[sw]), 15.0, 1e-9);
    EXPECT_EQ(out.tau_desired_nm[st + 2], 0.0);  // the stance knee stays transparent
    // the hip motors' torques on the pelvis (the parent of both hip chains), about the URDF axes
    std::array<double, 3> net{};
    const char* names[] = {"exo_left_hip_abd_add", "exo_left_hip_flex_ext", "exo_right_hip_abd_add",
                           "exo_right_hip_flex_ext"};
    const int index[] = {0, 1, 3, 4};
    for (int k = 0; k < 4; ++k) {
      const std::array<double, 3> a = urdf_axis(names[k]);
      for (int d = 0; d < 3; ++d) net[d] += out.tau_desired_nm[index[k]] * a[d];
    }
    for (int d = 0; d < 3; ++d) EXPECT_NEAR(net[d], 0.0, 1e-9) << "axis " << d;
  }
}

}  // namespace
}  // namespace exo::controller
