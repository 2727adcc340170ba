#include "exo/controller/controller.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "exo/controller/lipm.hpp"
#include "synthetic_body.hpp"

namespace exo::controller {
namespace {

using testing::SyntheticBody;

// The paper's rules (preset paper): the step begins at the balance loss.
class ControllerTest : public ::testing::Test {
 protected:
  explicit ControllerTest(const std::string& preset = "paper")
      : config(load_controller_config(std::string(EXO_MODELS_DIR) + "/controller.yaml", preset)) {}
  ControllerConfig config;
  Controller controller{config};
  SyntheticBody body{config};
  JointCommand command;
  ControllerStatus status;
  int ticks_before_calibrated = 0;

  void run(double seconds) {
    const int n = static_cast<int>(std::lround(seconds * config.rate_hz));
    for (int k = 0; k < n; ++k)
      ASSERT_EQ(controller.tick(body.step(), command, status), TickResult::kOk);
  }
  // ticks until the mode changes; returns the number of ticks (or -1)
  int run_until_mode_changes(int max_ticks) {
    const Mode m = status.mode;
    for (int k = 1; k <= max_ticks; ++k) {
      EXPECT_EQ(controller.tick(body.step(), command, status), TickResult::kOk);
      if (status.mode != m) return k;
    }
    return -1;
  }
  // calibrates a controller of another configuration, then 0.5 s of standing
  void calibrate_on(Controller& c, SyntheticBody& b) {
    status = ControllerStatus{};
    ASSERT_EQ(status.mode, Mode::kCalibrating);
    for (int k = 0; k < 3000 && status.mode != Mode::kZeroTorque; ++k)
      ASSERT_EQ(c.tick(b.step(), command, status), TickResult::kOk);
    ASSERT_EQ(status.mode, Mode::kZeroTorque);
    for (int k = 0; k < 500; ++k) ASSERT_EQ(c.tick(b.step(), command, status), TickResult::kOk);
  }
  // calibrate_on, then a forward push: ticks until the controller is in its recovery step
  void arm_on(Controller& c, SyntheticBody& b) {
    calibrate_on(c, b);
    b.push({0.5, 0.0});
    for (int k = 0; k < 200 && status.mode != Mode::kRecoveryStep; ++k)
      ASSERT_EQ(c.tick(b.step(), command, status), TickResult::kOk);
    ASSERT_EQ(status.mode, Mode::kRecoveryStep) << "no balance loss detected";
  }
  void calibrate() {
    const int k = run_until_mode_changes(3000);
    ASSERT_EQ(k + ticks_before_calibrated, config.balance.calibration_samples);
    ASSERT_EQ(status.mode, Mode::kZeroTorque);
    ASSERT_EQ(status.reason, Reason::kCalibrationDone);
    run(0.5);
    ASSERT_EQ(status.mode, Mode::kZeroTorque);
  }
};

TEST_F(ControllerTest, CalibratesInZeroTorqueAndStaysTransparentWhileStanding) {
  for (int k = 0; k < 100; ++k) {
    ASSERT_EQ(controller.tick(body.step(), command, status), TickResult::kOk);
    EXPECT_EQ(status.mode, Mode::kCalibrating);
    for (double t : command.tau_desired_nm) EXPECT_EQ(t, 0.0);
  }
  ticks_before_calibrated = 100;
  calibrate();
  run(5.0);  // quiet standing: no step
  EXPECT_EQ(status.mode, Mode::kZeroTorque);
  EXPECT_EQ(status.transitions, 1u);
  for (double t : command.tau_desired_nm) EXPECT_EQ(t, 0.0);
  // the feet are where the standing kinematics put them, the support centre between them
  EXPECT_NEAR(status.foot_centre_m[0].y(), -status.foot_centre_m[1].y(), 1e-6);
  EXPECT_NEAR(status.foot_centre_m[0].y(), config.legs.l0_m + config.legs.l1_m, 0.01);
  EXPECT_NEAR(status.support_centre_m.y(), 0.0, 1e-6);
}

TEST_F(ControllerTest, ForwardPushTriggersARecoveryStepThatTouchesDown) {
  calibrate();
  body.push({0.5, 0.0});
  const int detect = run_until_mode_changes(200);
  ASSERT_GT(detect, 0) << "no balance loss detected";
  EXPECT_LE(detect, 40) << "detected within 40 ms of the push";
  EXPECT_EQ(status.mode, Mode::kRecoveryStep);
  EXPECT_EQ(status.reason, Reason::kBalanceLoss);
  EXPECT_EQ(status.plan.swing_leg, config.step.preferred_leg) << "a straight forward push";
  EXPECT_EQ(status.plan.qp_status, QpStatus::kOptimal);
  const int sw = static_cast<int>(status.plan.swing_leg);
  // a forward step, within the duration bounds
  EXPECT_GT(status.plan.cop_target_m.x(), status.foot_centre_m[sw].x() + 0.15);
  EXPECT_GE(status.plan.duration_s, config.step.duration_min_s - 1e-9);
  EXPECT_LE(status.plan.duration_s, config.step.duration_max_s + 1e-9);

  // lift-off: the swing foot unloads. It is assisted (the hip flexes forward), the stance leg
  // stays transparent
  body.frame().foot_force_n[sw] = 0.0;
  body.frame().foot_force_n[1 - sw] = 660.0;
  JointArray q_prev = status.q_desired_rad;
  double max_jump = 0.0;
  double max_hip_flex_torque = 0.0;
  double duration = status.plan.duration_s;
  int ticks = 0;
  while (status.plan.elapsed_s < 0.8 * duration) {
    ASSERT_EQ(controller.tick(body.step(), command, status), TickResult::kOk);
    ASSERT_EQ(status.mode, Mode::kRecoveryStep);
    for (int j = 0; j < kJointsPerLeg; ++j) {
      max_jump =
          std::max(max_jump, std::abs(status.q_desired_rad[sw * 3 + j] - q_prev[sw * 3 + j]));
      EXPECT_EQ(command.tau_desired_nm[(1 - sw) * 3 + j], 0.0) << "stance leg transparent";
    }
    max_hip_flex_torque = std::max(max_hip_flex_torque, command.tau_desired_nm[sw * 3 + 1]);
    q_prev = status.q_desired_rad;
    duration = status.plan.duration_s;
    ++ticks;
    ASSERT_LT(ticks, 2000);
  }
  EXPECT_LT(max_jump, 0.01) << "desired joint angles move less than 0.6 deg per tick";
  EXPECT_GT(max_hip_flex_torque, 2.0) << "the hip flexion spring pulls the leg forward";
  EXPECT_TRUE(status.plan.frozen) << "the last 0.1 s run on a frozen plan";

  // touchdown: the swing foot is loaded again
  body.frame().foot_force_n[sw] = 300.0;
  ASSERT_EQ(controller.tick(body.step(), command, status), TickResult::kOk);
  EXPECT_EQ(status.mode, Mode::kZeroTorque);
  EXPECT_EQ(status.reason, Reason::kTouchdown);
  for (double t : command.tau_desired_nm) EXPECT_EQ(t, 0.0);
}

TEST_F(ControllerTest, ContactEarlyInTheSwingIsNotATouchdown) {
  calibrate();
  body.push({0.5, 0.0});
  ASSERT_GT(run_until_mode_changes(200), 0);
  const int sw = static_cast<int>(status.plan.swing_leg);
  body.frame().foot_force_n[sw] = 300.0;  // still loaded at lift-off
  run(0.1);
  EXPECT_EQ(status.mode, Mode::kRecoveryStep);
}

// A controller of one CoM model that never steps (only its estimate is compared), calibrated and
// in zero torque on a still synthetic body.
struct StandingEstimate {
  explicit StandingEstimate(ComModel model) : config(make(model)), c(config), body(config, 3) {
    for (int k = 0; k < 3000; ++k) EXPECT_EQ(c.tick(body.step(), command, status), TickResult::kOk);
    EXPECT_EQ(status.mode, Mode::kZeroTorque);
  }
  static ControllerConfig make(ComModel model) {
    ControllerConfig cfg = load_controller_config(std::string(EXO_MODELS_DIR) + "/controller.yaml");
    cfg.com_model = model;
    cfg.balance.threshold_scale = 1e9;
    return cfg;
  }
  ControllerConfig config;
  Controller c;
  SyntheticBody body;
  JointCommand command;
  ControllerStatus status;
};

// The trunk bends forward at the hips while the legs stay vertical (the hips flex by as much as
// the back module pitches): the paper's rigid pendulum reads a leaning body, the legs' kinematics
// see the pelvis stay over the feet. Fused, the pendulum's lean reaches the detector and the legs'
// estimate is the one reported and planned with.
TEST(ControllerComModel, LegKinematicsSeeTheTrunkBendAtTheHipsAsNoLean) {
  std::array<double, 3> distance2{};
  for (const ComModel model :
       {ComModel::kTrunkPendulum, ComModel::kLegKinematics, ComModel::kFused}) {
    StandingEstimate e(model);
    ASSERT_EQ(e.status.mode, Mode::kZeroTorque);
    const ControllerConfig& config = e.config;
    Controller& c = e.c;
    SyntheticBody& body = e.body;
    JointCommand& command = e.command;
    ControllerStatus& status = e.status;
    const Eigen::Vector2d before = status.com_m;
    SensorFrame f = body.frame();
    const double dt = config.dt_s(), bend = 0.15, ramp_s = 0.3;
    const LegArray hip0{f.q_rad[1], f.q_rad[4], 0.0};
    for (int k = 1; k <= 800; ++k) {
      const double s = std::min(1.0, k * dt / ramp_s);
      const double pitch = bend * s;
      f.gyro_radps = Eigen::Vector3d(0.0, k * dt <= ramp_s ? bend / ramp_s : 0.0, 0.0);
      f.accel_mps2 = tilt_rotation(0.0, pitch).transpose() * Eigen::Vector3d(0, 0, 9.81);
      f.q_rad[1] = hip0[0] + pitch;
      f.q_rad[4] = hip0[1] + pitch;
      f.qdot_radps[1] = f.qdot_radps[4] = f.gyro_radps.y();
      f.time_s += dt;
      ++f.sequence;
      ASSERT_EQ(c.tick(f, command, status), TickResult::kOk);
    }
    const double moved = status.com_m.x() - before.x();
    if (model == ComModel::kTrunkPendulum) {
      EXPECT_NEAR(moved, config.com_height_m * std::sin(bend), 0.01) << to_string(model);
    } else {
      EXPECT_NEAR(moved, 0.0, 0.01) << to_string(model);
    }
    EXPECT_NEAR(status.com_velocity_mps.norm(), 0.0, 0.02) << to_string(model);
    // the detector's distance: the pendulum's 0.13 m lean lies outside the 95 % sway ellipse;
    // fused, the detector sees exactly the pendulum's
    distance2[static_cast<int>(model)] = status.balance_distance2;
  }
  const double pendulum = distance2[static_cast<int>(ComModel::kTrunkPendulum)];
  EXPECT_GT(pendulum, 5.991);
  EXPECT_LT(distance2[static_cast<int>(ComModel::kLegKinematics)], 0.2 * pendulum);
  EXPECT_DOUBLE_EQ(distance2[static_cast<int>(ComModel::kFused)], pendulum);
}

// The legs' estimate reaches the pelvis from one foot, the anchor. When the two feet's kinematics
// disagree (a foot slid, the cuffs gave) and the load swings between them as at an impact, the
// estimate stays continuous: averaging the two by their loads made a velocity of every swing.
TEST(ControllerComModel, LegsEstimateStaysContinuousWhileTheLoadSwingsBetweenFeetThatDisagree) {
  for (const ComModel model : {ComModel::kLegKinematics, ComModel::kFused}) {
    StandingEstimate e(model);
    ASSERT_EQ(e.status.mode, Mode::kZeroTorque);
    const ControllerConfig& config = e.config;
    Controller& c = e.c;
    SyntheticBody& body = e.body;
    JointCommand& command = e.command;
    ControllerStatus& status = e.status;
    SensorFrame f = body.frame();
    const double dt = config.dt_s();
    auto tick = [&](double left_n, double right_n) {
      f.foot_force_n = {left_n, right_n};
      f.time_s += dt;
      ++f.sequence;
      ASSERT_EQ(c.tick(f, command, status), TickResult::kOk);
    };
    // the right hip flexes by 0.1 rad while the left foot carries the body: the right foot's
    // kinematics now put it 8 cm ahead of where it was set down
    for (int k = 1; k <= 100; ++k) {
      f.q_rad[4] += 0.001;
      tick(600.0, 60.0);
    }
    for (int k = 0; k < 200; ++k) tick(600.0, 60.0);  // the velocity filter settles
    const Eigen::Vector2d before = status.com_m;
    double max_speed = 0.0;
    for (int k = 0; k < 200; ++k) {  // the load swings every 10 ms
      const bool left = (k / 10) % 2 == 0;
      tick(left ? 550.0 : 110.0, left ? 110.0 : 550.0);
      max_speed = std::max(max_speed, status.com_velocity_mps.norm());
    }
    EXPECT_LT(max_speed, 0.05) << to_string(model);
    EXPECT_LT((status.com_m - before).norm(), 0.005) << to_string(model);
  }
}

// Outside a recovery step (zero-torque, the user stepping by itself) a foot that is lifted follows
// the loaded one through the legs' kinematics, and the support is the new pair of feet once it is
// loaded again.
TEST_F(ControllerTest, AUserStepOutsideARecoveryStepMovesTheFootAndTheSupport) {
  calibrate();
  const Eigen::Vector2d right0 = status.foot_centre_m[1];
  const Eigen::Vector2d support0 = status.support_centre_m;
  const LegAngles right_leg(body.frame().q_rad[3], body.frame().q_rad[4], body.frame().q_rad[5]);
  const LegAngles stepped(right_leg[0], right_leg[1] + 0.35, right_leg[2]);
  const Eigen::Vector3d moved =
      leg_fk(config.legs, Leg::kRight, stepped) - leg_fk(config.legs, Leg::kRight, right_leg);
  body.frame().foot_force_n = {660.0, 0.0};
  for (int k = 1; k <= 300; ++k) {
    body.frame().q_rad[4] = right_leg[1] + 0.35 * k / 300.0;
    ASSERT_EQ(controller.tick(body.step(), command, status), TickResult::kOk);
  }
  EXPECT_NEAR(status.support_centre_m.x(), support0.x(), 1e-9);  // not before it lands
  body.frame().foot_force_n = {330.0, 330.0};
  ASSERT_EQ(controller.tick(body.step(), command, status), TickResult::kOk);
  ASSERT_GT(moved.x(), 0.1);
  // the body's small sway tilts the legs' vectors: a few mm
  EXPECT_NEAR(status.foot_centre_m[1].x() - right0.x(), moved.x(), 0.01);
  EXPECT_NEAR(status.support_centre_m.x() - support0.x(), 0.5 * moved.x(), 0.01);
}

TEST_F(ControllerTest, AFootThatNeverLiftsIsNotATouchdown) {
  calibrate();
  body.push({0.5, 0.0});
  ASSERT_GT(run_until_mode_changes(200), 0);
  const int sw = static_cast<int>(status.plan.swing_leg);
  body.frame().foot_force_n[sw] = 300.0;  // the user keeps standing on the foot
  const int k = run_until_mode_changes(3000);
  ASSERT_GT(k, 0);
  EXPECT_EQ(status.mode, Mode::kZeroTorque);
  EXPECT_EQ(status.reason, Reason::kNoLiftOff) << "not a touchdown: the foot never left";
  EXPECT_FALSE(status.plan.lifted);
  // the exo lets go at touchdown_min_fraction of the step instead of dragging the loaded leg
  EXPECT_NEAR(k * 0.001, config.step.touchdown_min_fraction * status.plan.duration_s, 0.003);
  for (double t : command.tau_desired_nm) EXPECT_EQ(t, 0.0);
}

TEST_F(ControllerTest, AStepWithoutContactEndsByTimeout) {
  calibrate();
  body.push({0.4, 0.0});
  ASSERT_GT(run_until_mode_changes(200), 0);
  const int sw = static_cast<int>(status.plan.swing_leg);
  body.frame().foot_force_n[sw] = 0.0;
  const int k = run_until_mode_changes(3000);
  ASSERT_GT(k, 0);
  EXPECT_EQ(status.reason, Reason::kStepTimeout);
  EXPECT_EQ(status.mode, Mode::kZeroTorque);
}

TEST_F(ControllerTest, LateralPushesSwingTheLegOnThatSide) {
  for (const double sign : {1.0, -1.0}) {
    Controller c(config);
    SyntheticBody b(config, 7);
    for (int k = 0; k < 2500; ++k) ASSERT_EQ(c.tick(b.step(), command, status), TickResult::kOk);
    ASSERT_EQ(status.mode, Mode::kZeroTorque);
    b.push({0.0, sign * 0.4});
    for (int k = 0; k < 200 && status.mode != Mode::kRecoveryStep; ++k) {
      ASSERT_EQ(c.tick(b.step(), command, status), TickResult::kOk);
    }
    ASSERT_EQ(status.mode, Mode::kRecoveryStep);
    EXPECT_EQ(status.plan.swing_leg, sign > 0 ? Leg::kLeft : Leg::kRight);
    const int sw = static_cast<int>(status.plan.swing_leg);
    // the plan is re-solved every tick as the filtered CoM velocity catches up with the push
    b.frame().foot_force_n[sw] = 0.0;
    for (int k = 0; k < 50; ++k) ASSERT_EQ(c.tick(b.step(), command, status), TickResult::kOk);
    ASSERT_EQ(status.mode, Mode::kRecoveryStep);
    EXPECT_GT(sign * (status.plan.cop_target_m.y() - status.foot_centre_m[sw].y()), 0.2);
    EXPECT_LT(std::abs(status.plan.cop_target_m.x() - status.foot_centre_m[sw].x()), 0.03);
    // abduction on the swing side: the hip abd/add spring pulls outward
    for (int k = 0; k < 50; ++k) ASSERT_EQ(c.tick(b.step(), command, status), TickResult::kOk);
    EXPECT_GT(command.tau_desired_nm[sw * 3 + 0], 1.0);
  }
}

TEST_F(ControllerTest, InvalidSensorFrameGivesZeroTorqueAndAbortsTheStep) {
  calibrate();
  body.push({0.5, 0.0});
  ASSERT_GT(run_until_mode_changes(200), 0);
  run(0.05);
  SensorFrame bad = body.step();
  bad.q_rad[4] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(controller.tick(bad, command, status), TickResult::kInvalidSensor);
  for (int i = 0; i < kJoints; ++i) {
    EXPECT_EQ(command.tau_command_nm[i], 0.0);
    EXPECT_EQ(command.current_command_a[i], 0.0);
  }
  EXPECT_EQ(status.mode, Mode::kZeroTorque);
  EXPECT_EQ(status.reason, Reason::kInvalidSensor);
  EXPECT_EQ(status.invalid_sensor_frames, 1u);
  // the next valid frame is processed normally
  EXPECT_EQ(controller.tick(body.step(), command, status), TickResult::kOk);
}

TEST_F(ControllerTest, SameInputsGiveIdenticalOutputs) {
  Controller a(config), b(config);
  SyntheticBody ba(config, 3), bb(config, 3);
  JointCommand ca, cb;
  ControllerStatus sa, sb;
  for (int k = 0; k < 4000; ++k) {
    if (k == 2600) {
      ba.push({0.45, 0.1});
      bb.push({0.45, 0.1});
    }
    (void)a.tick(ba.step(), ca, sa);
    (void)b.tick(bb.step(), cb, sb);
    ASSERT_EQ(ca.tau_command_nm, cb.tau_command_nm) << k;
    ASSERT_EQ(sa.dcm_m, sb.dcm_m) << k;
  }
  EXPECT_GE(sa.transitions, 2u);
}

// The shipped default (step.start: lift_off): the balance loss arms the step, the person's lift-off
// begins it, with the leg they lift.
class ControllerLiftOffTest : public ControllerTest {
 protected:
  ControllerLiftOffTest() : ControllerTest("default") {}
};

TEST_F(ControllerLiftOffTest, TheArmedStepWaitsTransparentlyAndAssistsTheLegThePersonLifts) {
  ASSERT_EQ(config.step.start, StepConfig::Start::kLiftOff);
  calibrate();
  body.push({0.5, 0.0});
  ASSERT_GT(run_until_mode_changes(200), 0) << "no balance loss detected";
  EXPECT_EQ(status.mode, Mode::kRecoveryStep);
  EXPECT_TRUE(status.plan.waiting);
  // 0.2 s with both feet down: armed, transparent
  for (int k = 0; k < 200; ++k) {
    ASSERT_EQ(controller.tick(body.step(), command, status), TickResult::kOk);
    ASSERT_TRUE(status.plan.waiting) << k;
    for (double t : command.tau_desired_nm) ASSERT_EQ(t, 0.0) << "transparent while armed";
  }
  // the person lifts the leg the paper's rule would not take (the other than the preferred)
  const int sw = 1 - static_cast<int>(config.step.preferred_leg);
  body.frame().foot_force_n[sw] = 0.0;
  body.frame().foot_force_n[1 - sw] = 660.0;
  ASSERT_EQ(controller.tick(body.step(), command, status), TickResult::kOk);
  EXPECT_FALSE(status.plan.waiting);
  EXPECT_EQ(static_cast<int>(status.plan.swing_leg), sw) << "the leg the person lifted";
  EXPECT_TRUE(status.plan.lifted);
  EXPECT_NEAR(status.plan.elapsed_s, 0.0, 1e-9) << "its clock starts at the lift-off";
  EXPECT_EQ(status.plan.qp_status, QpStatus::kOptimal);
  EXPECT_GT(status.plan.cop_target_m.x(), status.foot_centre_m[sw].x() + 0.15) << "forward";
  double max_hip_flex_torque = 0.0;
  while (status.plan.elapsed_s < 0.8 * status.plan.duration_s) {
    ASSERT_EQ(controller.tick(body.step(), command, status), TickResult::kOk);
    ASSERT_EQ(status.mode, Mode::kRecoveryStep);
    max_hip_flex_torque = std::max(max_hip_flex_torque, command.tau_desired_nm[sw * 3 + 1]);
    for (int j = 0; j < kJointsPerLeg; ++j)
      ASSERT_EQ(command.tau_desired_nm[(1 - sw) * 3 + j], 0.0) << "stance leg transparent";
  }
  EXPECT_GT(max_hip_flex_torque, 2.0) << "the lifted leg is assisted forward";
  body.frame().foot_force_n[sw] = 300.0;
  ASSERT_EQ(controller.tick(body.step(), command, status), TickResult::kOk);
  EXPECT_EQ(status.mode, Mode::kZeroTorque);
  EXPECT_EQ(status.reason, Reason::kTouchdown);
}

TEST_F(ControllerLiftOffTest, NoLiftOffWithinTheWaitLetsTheStepGoWithoutATorque) {
  calibrate();
  body.push({0.5, 0.0});
  ASSERT_GT(run_until_mode_changes(200), 0);
  double most = 0.0;
  int k = 0;
  for (; k < 3000 && status.mode == Mode::kRecoveryStep; ++k) {
    ASSERT_EQ(controller.tick(body.step(), command, status), TickResult::kOk);
    for (double t : command.tau_desired_nm) most = std::max(most, std::abs(t));
  }
  EXPECT_EQ(status.mode, Mode::kZeroTorque);
  EXPECT_EQ(status.reason, Reason::kNoLiftOff);
  EXPECT_NEAR(k * 0.001, config.step.lift_off_wait_s, 0.003) << "after the wait";
  EXPECT_EQ(most, 0.0) << "nothing drags a leg the person does not lift";
}

// step.lead_after_s below the wait: a person who has not lifted a foot that long after the
// balance loss gets the paper's step, led by the exo with the leg its rule picks from the DCM and
// the loads of then (here, a forward push: the less loaded foot), its clock from then; a foot
// still down at touchdown_min_fraction of T ends it (no_lift_off)
TEST_F(ControllerLiftOffTest, ALateLiftOffIsLedWithTheLegTheRulePicksThen) {
  ControllerConfig c = config;
  c.step.lead_after_s = 0.2;
  ASSERT_LT(c.step.lead_after_s, c.step.lift_off_wait_s);
  Controller led{c};
  SyntheticBody b{c};
  auto tick = [&] { ASSERT_EQ(led.tick(b.step(), command, status), TickResult::kOk); };
  arm_on(led, b);
  ASSERT_EQ(status.plan.swing_leg, c.step.preferred_leg) << "equal loads at the detection";
  // while armed the other foot becomes the less loaded, but neither is unloaded
  const Leg side = c.step.preferred_leg == Leg::kRight ? Leg::kLeft : Leg::kRight;
  const int sw = static_cast<int>(side);
  b.frame().foot_force_n[sw] = 200.0;
  b.frame().foot_force_n[1 - sw] = 460.0;
  ASSERT_GT(200.0, c.step.unloading_force_n);
  int waited = 0;
  while (status.plan.waiting && waited < 1000) {
    for (double t : command.tau_desired_nm) ASSERT_EQ(t, 0.0) << "transparent while armed";
    tick();
    ++waited;
  }
  EXPECT_NEAR(waited * 0.001, c.step.lead_after_s, 0.002) << "led after lead_after_s";
  EXPECT_EQ(status.plan.swing_leg, side)
      << "the leg the rule picks at the lead, not at the detection";
  EXPECT_FALSE(status.plan.lifted);
  EXPECT_NEAR(status.plan.elapsed_s, 0.0, 1e-9) << "its clock starts when it is led";
  double most = 0.0;
  while (status.mode == Mode::kRecoveryStep && status.plan.elapsed_s < 1.0) {
    tick();
    for (int j = 0; j < kJointsPerLeg; ++j)
      most = std::max(most, std::abs(command.tau_desired_nm[sw * 3 + j]));
  }
  EXPECT_GT(most, 1.0) << "the exo drives the leg it leads";
  EXPECT_EQ(status.reason, Reason::kNoLiftOff) << "a foot that stays down is let go";
}

// step.unloading_force_n above liftoff_force_n: the armed step begins while the person unloads the
// less loaded foot, before it lifts; the foot counts as lifted only below liftoff_force_n
TEST_F(ControllerLiftOffTest, TheArmedStepBeginsAtTheUnloadingOfTheLessLoadedFoot) {
  ControllerConfig c = config;
  c.step.unloading_force_n = 150.0;
  ASSERT_GT(c.step.unloading_force_n, c.step.liftoff_force_n);
  Controller early{c};
  SyntheticBody b{c};
  auto tick = [&] { ASSERT_EQ(early.tick(b.step(), command, status), TickResult::kOk); };
  arm_on(early, b);
  ASSERT_TRUE(status.plan.waiting);
  const int sw = static_cast<int>(Leg::kRight);  // the second foot a loop over the legs finds
  // both feet above the unloading threshold: still armed
  b.frame().foot_force_n[sw] = 200.0;
  b.frame().foot_force_n[1 - sw] = 460.0;
  tick();
  EXPECT_TRUE(status.plan.waiting) << "200 N is no unloading at 150 N";
  // the other foot less loaded but not carrying the body: still armed
  b.frame().foot_force_n[sw] = 95.0;
  b.frame().foot_force_n[1 - sw] = 80.0;
  ASSERT_LT(95.0, c.step.touchdown_force_n);
  tick();
  EXPECT_TRUE(status.plan.waiting) << "neither foot carries touchdown_force_n";
  // both below it and both carrying touchdown_force_n: the less loaded one
  b.frame().foot_force_n[sw] = 110.0;
  b.frame().foot_force_n[1 - sw] = 120.0;
  tick();
  EXPECT_FALSE(status.plan.waiting) << "the unloading begins the step";
  EXPECT_EQ(static_cast<int>(status.plan.swing_leg), sw) << "the foot being unloaded";
  EXPECT_FALSE(status.plan.lifted) << "110 N is not a lift-off at 50 N";
  b.frame().foot_force_n[sw] = 0.0;
  b.frame().foot_force_n[1 - sw] = 660.0;
  tick();
  EXPECT_TRUE(status.plan.lifted);
  EXPECT_EQ(status.mode, Mode::kRecoveryStep);

  // the same frames with the threshold at liftoff_force_n do not begin it until the foot lifts
  ControllerConfig d = config;
  d.step.unloading_force_n = d.step.liftoff_force_n;
  ASSERT_LT(d.step.unloading_force_n, 120.0);
  Controller late{d};
  SyntheticBody b2{d};
  arm_on(late, b2);
  b2.frame().foot_force_n[sw] = 120.0;
  b2.frame().foot_force_n[1 - sw] = 540.0;
  ASSERT_EQ(late.tick(b2.step(), command, status), TickResult::kOk);
  EXPECT_TRUE(status.plan.waiting) << "at liftoff_force_n 120 N still waits";
}

}  // namespace
}  // namespace exo::controller
