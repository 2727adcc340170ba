// hil/tests/joint_map_test.cpp: the joint map files: the shipped examples load, the bus budget is
// enforced with a message that says what fits, bad files name what is wrong.
#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>

#include "exo/common/yaml_reader.hpp"
#include "exo/controller/types.hpp"
#include "exo/hil/joint_map.hpp"

namespace exo::hil {
namespace {

const std::string kDir = std::string(EXO_MODELS_DIR) + "/hil/";

/// Writes text to a file of this test and process: ctest runs each test as its own process, two
/// at a time, so a name from a per-process counter alone is written by two tests at once.
std::string write(const std::string& text) {
  static int n = 0;
  const ::testing::TestInfo* test = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string path = ::testing::TempDir() + "/jm_" + test->test_suite_name() + "_" + test->name() +
                     "_" + std::to_string(::getpid()) + "_" + std::to_string(n++) + ".yaml";
  std::ofstream(path) << text;
  return path;
}

std::string error_of(const std::string& path, bool every = false) {
  try {
    const JointMap m = load_joint_map(path, controller::kJointNames, every);
    (void)check_bus_load(m);
  } catch (const common::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(JointMap, BenchExampleLoads) {
  const JointMap m = load_joint_map(kDir + "bench_right_knee.yaml", controller::kJointNames, false);
  ASSERT_EQ(m.axes.size(), 1u);
  EXPECT_EQ(m.axes[0].joint_index, 5);
  EXPECT_EQ(m.axis_of_joint[5], 0);
  EXPECT_EQ(m.axis_of_joint[0], -1);
  EXPECT_EQ(m.buses[0].interface, "udp:47100");
  EXPECT_EQ(m.master.master_heartbeat_ms, 10);
  EXPECT_EQ(m.master.drive_watchdog_ms, 30);
  EXPECT_EQ(m.axes[0].profile, DriveProfileId::kGeneric402);
  EXPECT_EQ(m.axes[0].direction, 1);
  const auto loads = check_bus_load(m);
  EXPECT_LT(loads[0].load_worst, 0.3);
  EXPECT_NE(error_of(kDir + "bench_right_knee.yaml", true).find("missing: left_hip_abd_add"),
            std::string::npos);
}

TEST(JointMap, OneBusPerLegFitsSixDrivesOnOneDoNot) {
  const JointMap two = load_joint_map(kDir + "exo_two_buses.yaml", controller::kJointNames, true);
  const auto loads = check_bus_load(two);
  ASSERT_EQ(loads.size(), 2u);
  // (the master's heartbeat every 10 ms adds 0.5 %)
  EXPECT_NEAR(loads[0].load_nominal, 0.624, 0.002);
  const std::string e = error_of(kDir + "exo_one_bus_too_many.yaml", true);
  EXPECT_NE(e.find("6 drives at 1000 Hz"), std::string::npos) << e;
  EXPECT_NE(e.find("(119.6 %) nominal"), std::string::npos) << e;
  EXPECT_NE(e.find("(144.5 %) with worst-case bit stuffing"), std::string::npos) << e;
  EXPECT_NE(e.find("fits 3 such drives at 1000 Hz"), std::string::npos) << e;
  EXPECT_NE(e.find("up to 550 Hz"), std::string::npos) << e;
}

TEST(JointMap, BadFilesNameTheKeyAndValue) {
  const std::string head =
      "rate_hz: 1000\nbuses:\n  - {name: b, interface: \"udp:47100\"}\njoints:\n";
  const std::string knee =
      "gear_ratio: 280.8, torque_constant_nm_per_a: 0.018, rated_torque_nm: 0.22, "
      "encoder_counts_per_rev: 4096, max_torque_nm: 60, heartbeat_ms: 50";
  EXPECT_NE(error_of(write(head + "  - {joint: right_ankle, bus: b, node: 1, " + knee + "}\n"))
                .find("'right_ankle': expected one of left_hip_abd_add"),
            std::string::npos);
  EXPECT_NE(
      error_of(write(head + "  - {joint: right_knee_flex_ext, bus: c, node: 1, " + knee + "}\n"))
          .find("the name of a bus"),
      std::string::npos);
  EXPECT_NE(error_of(write(head + "  - {joint: right_knee_flex_ext, bus: b, node: 1, " + knee +
                           "}\n  - {joint: left_knee_flex_ext, bus: b, node: 1, " + knee + "}\n"))
                .find("not used on bus b already (by right_knee_flex_ext)"),
            std::string::npos);
  EXPECT_NE(
      error_of(write(head + "  - {joint: right_knee_flex_ext, bus: b, node: 128, " + knee + "}\n"))
          .find("node"),
      std::string::npos);
  EXPECT_NE(error_of(write(head + "  - {joint: right_knee_flex_ext, bus: b, node: 1}\n"))
                .find("gear_ratio"),
            std::string::npos);
  EXPECT_NE(
      error_of(write(head + "  - {joint: right_knee_flex_ext, bus: b, node: 1, colour: red, " +
                     knee + "}\n"))
          .find("colour"),
      std::string::npos);
  EXPECT_NE(
      error_of(write("rate_hz: 1000\nbuses:\n  - {name: b, interface: \"can0\"}\njoints: []\n"))
          .find("socketcan:IFACE"),
      std::string::npos);
}

TEST(JointMapProfile, DirectionOffsetHomingUnitsAndProfileAreRead) {
  const std::string head =
      "rate_hz: 1000\nbuses:\n  - {name: b, interface: \"udp:47100\"}\njoints:\n"
      "  - {joint: right_knee_flex_ext, bus: b, node: 1, gear_ratio: 280.8, "
      "torque_constant_nm_per_a: 0.018, rated_torque_nm: 0.22, encoder_counts_per_rev: 4096, "
      "max_torque_nm: 60, heartbeat_ms: 50";
  const JointMap m =
      load_joint_map(write(head + ", profile: epos4, direction: -1, home_position_rad: 0.1}\n"),
                     controller::kJointNames, false);
  EXPECT_EQ(m.axes[0].profile, DriveProfileId::kEpos4);
  EXPECT_EQ(m.axes[0].direction, -1);
  EXPECT_TRUE(m.axes[0].home_at_power_on);
  EXPECT_DOUBLE_EQ(m.axes[0].home_position_rad, 0.1);
  EXPECT_DOUBLE_EQ(m.axes[0].velocity_counts_per_unit, 0.0);  // the profile's: rpm
  const JointMap u = load_joint_map(
      write(head + ", profile: copley, position_offset_rad: -0.2, velocity_unit: rpm}\n"),
      controller::kJointNames, false);
  EXPECT_DOUBLE_EQ(u.axes[0].position_offset_rad, -0.2);
  EXPECT_DOUBLE_EQ(u.axes[0].velocity_counts_per_unit, 4096.0 / 60.0);  // overrides 0.1 counts/s
  EXPECT_NE(error_of(write(head + ", profile: maxon}\n"))
                .find("'maxon': expected one of generic402, epos4, elmo, copley"),
            std::string::npos);
  EXPECT_NE(error_of(write(head + ", direction: 0}\n")).find("direction"), std::string::npos);
  EXPECT_NE(error_of(write(head + ", position_offset_rad: 0.1, home_position_rad: 0}\n"))
                .find("either position_offset_rad or home_position_rad"),
            std::string::npos);
  EXPECT_NE(error_of(write(head + ", velocity_unit: rps}\n"))
                .find("counts_per_s, rpm or 0.1_counts_per_s"),
            std::string::npos);
  EXPECT_NE(error_of(write("rate_hz: 1000\nmaster: {heartbeat_ms: 20, drive_watchdog_ms: 30}\n" +
                           head.substr(14) + "}\n"))
                .find("at least 2 x master.heartbeat_ms (20 ms)"),
            std::string::npos);
}

TEST(JointMapProfile, OtherDriveProtocolsAreNamedButNotBuilt) {
  const std::string joints =
      "joints:\n  - {joint: right_knee_flex_ext, bus: b, node: 1, gear_ratio: 280.8, "
      "torque_constant_nm_per_a: 0.018, rated_torque_nm: 0.22, encoder_counts_per_rev: 4096, "
      "max_torque_nm: 60, heartbeat_ms: 50}\n";
  const auto map = [&](const std::string& protocol) {
    return write("rate_hz: 1000\nbuses:\n  - {name: b, interface: \"udp:47100\", protocol: " +
                 protocol + "}\n" + joints);
  };
  EXPECT_EQ(load_joint_map(map("canopen"), controller::kJointNames, false).buses[0].protocol,
            DriveProtocol::kCanopen);
  EXPECT_NE(error_of(map("odrive_cansimple"))
                .find("no back-end for odrive_cansimple yet, and such drives need a bus of their "
                      "own"),
            std::string::npos);
  EXPECT_NE(error_of(map("j1939")).find("canopen (or, not built yet, cubemars_mit"),
            std::string::npos);
  EXPECT_THROW((void)make_drive_backend(DriveProtocol::kCubemarsMit, {}, {}, MasterOptions{}),
               CanBusError);
}

}  // namespace
}  // namespace exo::hil
