// The messages carry everything a run's logs and summary are made of: one closed-loop run recorded
// directly and, at the same time, through the sim/truth and exo/status messages and their CDR
// serialisation (as DDS sends them) gives byte-identical CSV logs and the same summary. This is
// what makes a recorder behind DDS write the logs of exo_scenario.
#include <gtest/gtest.h>

#include <fastdds/rtps/common/SerializedPayload.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "exo/controller/controller.hpp"
#include "exo/dds/convert.hpp"
#include "exo_msgsPubSubTypes.h"
#include "hardware_bridge.hpp"
#include "recorder.hpp"
#include "scenario.hpp"
#include "truth_msg.hpp"

namespace exo::apps {
namespace {

namespace fs = std::filesystem;

// serialise and deserialise through the generated type support
template <class T, class PubSubType>
T through_cdr(T& m) {
  PubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.m_typeSize);
  EXPECT_TRUE(type.serialize(&m, &payload));
  T back;
  EXPECT_TRUE(type.deserialize(&payload, &back));
  return back;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(CommandMessage, MeasuredJointsReachTheSimulatorAsMeasured) {
  msg::MotorCommand m;
  m.mode().fill(msg::JOINT_TORQUE);
  m.torque_nm().fill(1.0);
  m.mode()[5] = msg::JOINT_MEASURED;
  m.torque_nm()[5] = 3.5;
  m.mode()[0] = msg::JOINT_OFF;
  sim::ExoCommand c;
  ASSERT_TRUE(from_msg(m, c));
  EXPECT_TRUE(c.measured[5]);
  EXPECT_EQ(c.torque_nm[5], 3.5);
  EXPECT_FALSE(c.measured[1]);
  EXPECT_EQ(c.torque_nm[0], 0.0);
  m.torque_nm()[5] = std::nan("");  // a measured torque must be a number too
  EXPECT_FALSE(from_msg(m, c));
  EXPECT_FALSE(c.measured[5]);
}

TEST(RecorderOverMessages, GivesTheLogsAndTheSummaryOfTheDirectRun) {
  Scenario sc = load_scenario(std::string(EXO_MODELS_DIR) +
                              "/scenarios/forward_push_500n_impaired_exo_assist_falls.yaml");
  sc.duration_s = 4.5;  // calibration, the push, the assisted step and its landing
  const controller::ControllerConfig cc = controller_config_for(sc);
  sim::Simulator simulator(sc.sim);
  for (const auto& p : sc.pushes) simulator.add_push(p);
  controller::Controller ctl(cc);
  const fs::path dir = fs::path(::testing::TempDir()) / "recorder_msg_test";
  fs::remove_all(dir);
  Recorder direct(sc, dir / "direct", cc.com_model);
  Recorder over_messages(sc, dir / "messages", cc.com_model);

  sim::ExoCommand command;
  sim::ExoSensors sensors;
  sim::Truth truth;
  controller::SensorFrame frame;
  controller::JointCommand joint_command;
  controller::ControllerStatus status;
  msg::SimTruth truth_msg;
  msg::ControllerStatus status_msg;
  sim::BodyPoses poses, poses_in;
  msg::BodyPoses poses_msg;
  const long ticks = std::lround(sc.duration_s * sc.sim.control_rate_hz);
  for (long k = 0; k < ticks && !direct.done(); ++k) {
    simulator.step(command, sensors, truth);
    const sim::ExoCommand applied = command;
    to_frame(sensors, frame);
    (void)ctl.tick(frame, joint_command, status);
    to_command(joint_command, command);
    direct.record(truth, applied, &status);
    const bool pose_tick = sensors.tick % pose_every(sc.sim.control_rate_hz) == 0;
    if (pose_tick) {
      simulator.poses(poses);
      direct.poses(poses);
    }

    msg::TickHeader h;
    h.tick(sensors.tick);
    h.sim_time_s(sensors.time_s);
    to_msg(truth, applied, h, truth_msg);
    dds::to_msg(status, joint_command, h, 0.0, status_msg);
    const msg::SimTruth truth_in = through_cdr<msg::SimTruth, msg::SimTruthPubSubType>(truth_msg);
    const msg::ControllerStatus status_in =
        through_cdr<msg::ControllerStatus, msg::ControllerStatusPubSubType>(status_msg);
    sim::Truth t;
    sim::ExoCommand a;
    controller::ControllerStatus s;
    from_msg(truth_in, t, a);
    dds::from_msg(status_in, s);
    over_messages.record(t, a, &s);
    if (pose_tick) {
      to_msg(poses, h, poses_msg);
      ASSERT_TRUE(
          from_msg(through_cdr<msg::BodyPoses, msg::BodyPosesPubSubType>(poses_msg), poses_in));
      over_messages.poses(poses_in);
    }
  }
  // 4.5 s: before the fall the scenario's criteria expect, so both fail them, alike
  const RunOutcome ra = direct.finish(1.0);
  const RunOutcome rb = over_messages.finish(1.0);
  EXPECT_EQ(ra.passed, rb.passed);
  for (const char* f :
       {"truth.csv", "human.csv", "cuffs.csv", "exo.csv", "controller.csv", "poses.csv"}) {
    const std::string a = slurp(dir / "direct" / f);
    ASSERT_GT(a.size(), 100000u) << f;
    EXPECT_TRUE(a == slurp(dir / "messages" / f)) << f << " differs";
  }
  auto sa = nlohmann::json::parse(slurp(dir / "direct" / "summary.json"));
  auto sb = nlohmann::json::parse(slurp(dir / "messages" / "summary.json"));
  EXPECT_EQ(sa.size(), sb.size());
  EXPECT_EQ(sa["steps"], sb["steps"]);
  EXPECT_EQ(sa["controller_steps"], sb["controller_steps"]);
  EXPECT_GE(sa["controller_steps"].size(), 1u);
  EXPECT_EQ(sa, sb);
}

// sim/poses: a sample that is not a pose of the bodies is refused, not drawn.
TEST(PosesMessage, AMalformedPoseIsRefused) {
  sim::BodyPoses poses;
  poses.tick = 20;
  poses.time_s = 0.02;
  poses.human.resize(2);
  poses.exo.resize(1);
  poses.human[1].position_m = {0.1, -0.2, 0.9};
  poses.human[1].orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()));
  msg::TickHeader h;
  msg::BodyPoses m;
  to_msg(poses, h, m);
  EXPECT_EQ(m.header().tick(), 20u);
  sim::BodyPoses back;
  ASSERT_TRUE(from_msg(m, back));
  ASSERT_EQ(back.human.size(), 2u);
  ASSERT_EQ(back.exo.size(), 1u);
  EXPECT_EQ(back.human[1].position_m, poses.human[1].position_m);
  EXPECT_TRUE(back.human[1].orientation.isApprox(poses.human[1].orientation, 1e-15));
  msg::BodyPoses bad = m;
  bad.exo()[0].position_m()[2] = std::nan("");
  EXPECT_FALSE(from_msg(bad, back));
  bad = m;
  bad.human()[1].orientation_xyzw({0.0, 0.0, 0.0, 0.5});  // not a rotation
  EXPECT_FALSE(from_msg(bad, back));
  bad = m;
  bad.human_links(17);  // more than the message holds
  EXPECT_FALSE(from_msg(bad, back));
  bad = m;
  bad.header().sim_time_s(std::numeric_limits<double>::infinity());
  EXPECT_FALSE(from_msg(bad, back));
}

// Only the feet touch the ground: a body that has fallen sinks through it and may blow up while
// lying there. The fall decided the outcome before that, so the run stands as a fall (with the
// divergence noted); a state that blows up before any fall is an invalid run.
TEST(Recorder, ADivergenceAfterTheFallKeepsTheFallOneBeforeItIsAnError) {
  Scenario sc = load_scenario(std::string(EXO_MODELS_DIR) +
                              "/scenarios/forward_push_400n_human_no_stepping_falls.yaml");
  const fs::path dir = fs::path(::testing::TempDir()) / "recorder_divergence_test";
  fs::remove_all(dir);
  auto run = [&](const std::string& name, double fall_s, double diverge_s) {
    Recorder rec(sc, dir / name, std::nullopt, false);
    sim::Truth t;
    t.foot_centre_m = {Eigen::Vector2d(0, 0.09), Eigen::Vector2d(0, -0.09)};
    t.foot_cop_m = t.foot_centre_m;
    t.com_m = Eigen::Vector3d(0, 0, 0.9);
    t.foot_force_n = {340.0, 340.0};
    for (long k = 0; k < 10000 && !rec.done(); ++k) {
      t.time_s = 0.001 * static_cast<double>(k);
      t.fell = t.time_s >= fall_s;
      t.diverged = t.time_s >= diverge_s;
      if (t.diverged) t.com_m.z() = 4.0;
      rec.record(t, sim::ExoCommand{}, nullptr);
    }
    const RunOutcome out = rec.finish(1.0);
    return std::make_pair(out, nlohmann::json::parse(slurp(dir / name / "summary.json")));
  };
  const auto [after, s_after] = run("after", 1.0, 1.2);
  EXPECT_TRUE(s_after["fell"]);
  EXPECT_NEAR(s_after["fall_time_s"].get<double>(), 1.0, 1e-9);
  EXPECT_FALSE(s_after["diverged"]);
  EXPECT_NEAR(s_after["diverged_after_fall_s"].get<double>(), 0.2, 1e-9);
  EXPECT_NE(after.report.find("diverged 0.200 s after the fall"), std::string::npos)
      << after.report;
  EXPECT_THROW(run("before", 99.0, 1.2), std::runtime_error);
  EXPECT_THROW(run("same_tick", 1.2, 1.2), std::runtime_error);  // a fall only by diverging
  const auto s_before = nlohmann::json::parse(slurp(dir / "before" / "summary.json"));
  EXPECT_TRUE(s_before["diverged"]) << "the summary of an invalid run is still written";
  EXPECT_TRUE(s_before["diverged_after_fall_s"].is_null());
}

}  // namespace
}  // namespace exo::apps
