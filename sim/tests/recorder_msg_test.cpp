// The messages carry everything a run's logs and summary are made of: one closed-loop run recorded
// directly and, at the same time, through the sim/truth and exo/status messages and their CDR
// serialisation (as DDS sends them) gives byte-identical CSV logs and the same summary. This is
// what makes a recorder behind DDS write the logs of exo_scenario.
#include <gtest/gtest.h>

#include <fastdds/rtps/common/SerializedPayload.h>

#include <filesystem>
#include <fstream>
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
  const long ticks = std::lround(sc.duration_s * sc.sim.control_rate_hz);
  for (long k = 0; k < ticks && !direct.done(); ++k) {
    simulator.step(command, sensors, truth);
    const sim::ExoCommand applied = command;
    to_frame(sensors, frame);
    (void)ctl.tick(frame, joint_command, status);
    to_command(joint_command, command);
    direct.record(truth, applied, &status);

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
  }
  // 4.5 s: before the fall the scenario's criteria expect, so both fail them, alike
  const RunOutcome ra = direct.finish(1.0);
  const RunOutcome rb = over_messages.finish(1.0);
  EXPECT_EQ(ra.passed, rb.passed);
  for (const char* f : {"truth.csv", "human.csv", "cuffs.csv", "exo.csv", "controller.csv"}) {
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

}  // namespace
}  // namespace exo::apps
