// hil/tests/replay_test.cpp: a recorded candump log read back into the master (hil/replay.hpp),
// with the logs of hil/tests/candump; part of exo_hil_strict_tests (ctest "strict:").
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "exo/controller/types.hpp"
#include "exo/hil/joint_map.hpp"
#include "exo/hil/replay.hpp"
#include "rig.hpp"

namespace exo::hil {
namespace {

using testing::Rig;
namespace co = canopen;

const std::string kCandumpDir = std::string(EXO_HIL_TESTS_DIR) + "/candump/";

/// The bring-up of a joint map's drive on the strict emulator and 200 cycles of 10 Nm, as candump
/// lines stamped with the rig's clock.
std::vector<std::string> record(const JointMap& map) {
  Rig rig({map.axes[0]}, {}, map.master);
  UserBus spy(rig.hub, "can0");
  std::vector<std::string> lines;
  const double t0 = std::chrono::duration<double>(rig.t.time_since_epoch()).count();
  const auto drain = [&] {
    can_frame f{};
    const double t = std::chrono::duration<double>(rig.t.time_since_epoch()).count() - t0;
    while (spy.receive(f, std::chrono::microseconds(0)))
      lines.push_back(format_candump(f, 1.7e9 + t, "can0"));
  };
  rig.master->start(rig.t);  // again, with the spy listening from the NMT reset on
  int operational_for = 0;
  for (int k = 0; k < 5000 && operational_for < 200; ++k) {
    rig.master->receive(rig.t);
    rig.master->set_torque(0, 10.0);
    rig.master->transmit(rig.t);
    drain();
    for (auto& d : rig.drives) d->poll(rig.t);
    drain();
    rig.t += std::chrono::milliseconds(1);
    if (rig.master->all_operational()) ++operational_for;
  }
  return lines;
}

struct Replayed {
  AxisStatus status;
  bool was_operational = false;
  bool diverged = false;
  std::string divergence;
  bool done = false;
  std::size_t matched = 0;
};

Replayed replay(const JointMap& map, std::vector<CandumpLine> log) {
  auto hub = std::make_shared<UserBusHub>();
  UserBus master_bus(hub, "can0"), drive_side(hub, "can0"), tap(hub, "can0");
  Cia402Master m({&master_bus}, map.axes, map.master);
  CandumpReplay r(std::move(log), map.master.master_node);
  Clock::time_point t = Clock::time_point{} + std::chrono::hours(1);
  Replayed out;
  m.start(t);
  for (int k = 0; k < 10000 && !r.done() && !r.diverged(); ++k) {
    m.receive(t);
    m.set_torque(0, 10.0);
    m.transmit(t);
    r.step(tap, drive_side);
    out.was_operational = out.was_operational || m.all_operational();
    t += std::chrono::milliseconds(1);
  }
  m.receive(t);  // the last frames of the log
  out.status = m.status(0);
  out.diverged = r.diverged();
  out.divergence = r.divergence();
  out.done = r.done();
  out.matched = r.requests_matched();
  return out;
}

/// The last TPDO1 of node 1 in a log: its torque (per mille) and position (counts).
std::pair<std::int16_t, std::int32_t> last_tpdo1(const std::vector<CandumpLine>& log) {
  std::pair<std::int16_t, std::int32_t> v{0, 0};
  for (const CandumpLine& l : log)
    if (l.frame.can_id == co::kTpdo1 + 1 && l.frame.can_dlc == 8)
      v = {static_cast<std::int16_t>(co::get_u16(l.frame.data + 2)),
           static_cast<std::int32_t>(co::get_u32(l.frame.data + 4))};
  return v;
}

TEST(StrictReplay, RecordedLogsReplayIntoTheMaster) {
  // every NAME.log in hil/tests/candump with its joint map NAME.yaml: the epos4 one recorded
  // here (EXO_RECORD_CANDUMP=1 writes it again), and any recorded on a real bench
  const JointMap epos4 =
      load_joint_map(kCandumpDir + "epos4_knee.yaml", controller::kJointNames, false);
  if (std::getenv("EXO_RECORD_CANDUMP")) {
    std::ofstream out(kCandumpDir + "epos4_knee.log");
    for (const std::string& l : record(epos4)) out << l << "\n";
  }
  int logs = 0;
  for (const auto& e : std::filesystem::directory_iterator(kCandumpDir)) {
    if (e.path().extension() != ".log") continue;
    ++logs;
    std::filesystem::path yaml = e.path();
    yaml.replace_extension(".yaml");
    SCOPED_TRACE(e.path().string());
    const JointMap map = load_joint_map(yaml.string(), controller::kJointNames, false);
    const std::vector<CandumpLine> log = read_candump(e.path().string());
    const Replayed r = replay(map, log);
    EXPECT_FALSE(r.diverged) << r.divergence;
    EXPECT_TRUE(r.done);
    EXPECT_TRUE(r.was_operational) << r.status.detail.data();
    EXPECT_GT(r.matched, 40u);  // NMT commands and SDO requests, as recorded
    // the master decodes the drive's last feedback as the log has it
    const auto [pm, counts] = last_tpdo1(log);
    const AxisConfig& a = map.axes[0];
    // (the drive's 0x6076 as the log has it: the joint map's 220 mNm; its offset the map's)
    EXPECT_DOUBLE_EQ(r.status.rated_torque_drive_nm, a.rated_torque_nm);
    EXPECT_NEAR(r.status.tau_nm, a.direction * pm / 1000.0 * a.rated_torque_nm * a.gear_ratio,
                1e-9);
    const co::DriveScale sc{a.gear_ratio, a.rated_torque_nm, a.encoder_counts_per_rev};
    EXPECT_NEAR(r.status.q_rad, a.direction * counts * sc.rad_per_count() + a.position_offset_rad,
                1e-9);
  }
  EXPECT_GE(logs, 1);
}

TEST(StrictReplay, AMasterThatAsksOtherwiseDivergesAtTheLineThatDiffers) {
  // the committed log against a master configured otherwise (velocity in TPDO2): its bring-up
  // maps TPDO2, which the recorded one disabled; the replay names where they part
  JointMap map = load_joint_map(kCandumpDir + "epos4_knee.yaml", controller::kJointNames, false);
  const Replayed same = replay(map, read_candump(kCandumpDir + "epos4_knee.log"));
  ASSERT_FALSE(same.diverged) << same.divergence;
  map.axes[0].velocity_pdo = true;
  const Replayed other = replay(map, read_candump(kCandumpDir + "epos4_knee.log"));
  EXPECT_TRUE(other.diverged);
  EXPECT_NE(other.divergence.find(": the log has 601#"), std::string::npos) << other.divergence;
  EXPECT_NE(other.divergence.find(", the master sent 601#2F011A"), std::string::npos)
      << other.divergence;
  EXPECT_THROW((void)read_candump(kCandumpDir + "epos4_knee.yaml"), CanBusError);
}

}  // namespace
}  // namespace exo::hil
