// hil/tests/strict_test.cpp: the CANopen master against the strict emulator of each drive
// profile (../shared/DRIVES.md sections 2-4). Each test names the finding it covers; each fails
// on the master before drive profiles (commit 82074f0), which the comments say how.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>

#include "rig.hpp"

namespace exo::hil {
namespace {

using testing::knee_axis;
using testing::Rig;
namespace co = canopen;

AxisConfig axis(DriveProfileId p) {
  AxisConfig a = knee_axis();
  a.profile = p;
  return a;
}

/// The rig with one strict drive as p describes it (on the axis's profile unless p says).
struct OneDrive {
  Rig rig;
  explicit OneDrive(const AxisConfig& a, const DriveParams& p, DriveFaults f = {},
                    MasterOptions o = {})
      : rig({a}, {f}, o) {
    rig.drives.clear();
    rig.buses.clear();
    rig.buses.push_back(std::make_unique<UserBus>(rig.hub, "can0"));
    rig.drives.push_back(std::make_unique<DriveEmulator>(*rig.buses[0], p, f, rig.t));
    rig.master->start(rig.t);
  }
  explicit OneDrive(const AxisConfig& a, DriveFaults f = {}, MasterOptions o = {})
      : OneDrive(a, drive_params(a), f, o) {}
  [[nodiscard]] const AxisStatus& s() const { return rig.master->status(0); }
  [[nodiscard]] DriveEmulator& d() const { return *rig.drives[0]; }
  int up(int max = 3000) {
    return rig.until([&] { return rig.master->settled(); }, max);
  }
  /// every event the master logged so far, one per line
  std::string events() {
    MasterEvent e;
    while (rig.master->next_event(e)) log += std::string(e.text.data()) + "\n";
    return log;
  }
  std::string log;
};

// --- 1. profiles: bring-up, identity, units (findings 1, 2, 3, 12, 16)

TEST(StrictProfile, Epos4ComesUpWithItsProfileWithout6072Or2001) {
  // finding 1: today's master downloads 0x6072, which an EPOS4 lacks: abort 0x06020000
  OneDrive c(axis(DriveProfileId::kEpos4));
  ASSERT_LE(c.up(), 3000);
  ASSERT_EQ(c.s().state, AxisState::kOperational) << c.s().detail.data();
  EXPECT_EQ(c.s().vendor_id, 0x000000FBu);
  // the torque limit went to the current limit (0x3001:02, mA) instead: 60 Nm / 280.8 / 0.018
  EXPECT_EQ(c.d().od().get(0x3001, 2), 11871u);
  // 0x2001 (the EPOS4's CAN bit rate) untouched; option codes set explicitly
  EXPECT_EQ(c.d().od().get(co::kJointName, 0), 0u);
  EXPECT_EQ(c.d().od().get(co::kAbortConnection, 0), 1u);  // fault, not the 3 (quick-stop ramp)
  EXPECT_EQ(c.d().od().get(0x605E, 0), 0u);                // fault reaction: torque off
  EXPECT_EQ(c.d().od().get(0x605A, 0), 2u);
  // the drive computed 0x6076 from its motor data (12222 mA x 18000 uNm/A): 220 mNm
  EXPECT_DOUBLE_EQ(c.s().rated_torque_drive_nm, 0.220);
  c.rig.torque = [](std::size_t) { return 10.0; };
  for (int k = 0; k < 20; ++k) c.rig.cycle();
  EXPECT_NEAR(c.d().joint_torque_nm(), 10.0, 0.07);
}

TEST(StrictProfile, TheVendorIdMustMatchTheProfile) {
  // an EPOS4 map on a drive of another vendor, and a generic402 map (which writes 0x6072) on an
  // EPOS4: both named
  OneDrive wrong(axis(DriveProfileId::kEpos4), drive_params(axis(DriveProfileId::kCopley)));
  ASSERT_LE(wrong.up(), 3000);
  EXPECT_EQ(wrong.s().fault, AxisFault::kWrongDevice);
  EXPECT_NE(std::strstr(wrong.s().detail.data(), "vendor id (0x1018:01) is 0x000000AB"), nullptr)
      << wrong.s().detail.data();
  OneDrive generic(axis(DriveProfileId::kGeneric402), drive_params(axis(DriveProfileId::kEpos4)));
  ASSERT_LE(generic.up(), 3000);
  EXPECT_EQ(generic.s().fault, AxisFault::kSdoAbort);
  EXPECT_NE(std::strstr(generic.s().detail.data(), "0x6072:00 aborted: 0x06020000"), nullptr)
      << generic.s().detail.data();
}

TEST(StrictProfile, ElmoRatedTorqueIsWrittenAndItsInterpolationPeriodSet) {
  // finding 2: a fresh Elmo reports 0x6076 = 0; today's master refuses it (kConfigMismatch)
  OneDrive c(axis(DriveProfileId::kElmo));
  ASSERT_LE(c.up(), 5000);
  ASSERT_EQ(c.s().state, AxisState::kOperational) << c.s().detail.data();
  EXPECT_EQ(c.d().od().get(co::kRatedTorque, 0), 220u);
  EXPECT_EQ(c.d().od().get(0x60C2, 1), 1u);     // 1 x 10^-3 s
  EXPECT_EQ(c.d().od().get(0x60C2, 2), 0xFDu);  // -3
}

TEST(StrictProfile, RatedTorqueWithinTwoPercentIsTheDrivesUnitBeyondIsRefused) {
  // the drive's 0x6076 is 1 % above the joint map's: accepted, and its torques scale by it
  AxisConfig a = axis(DriveProfileId::kGeneric402);
  DriveParams p = drive_params(a);
  p.rated_torque_nm = 0.2222;
  OneDrive c(a, p);
  ASSERT_LE(c.up(), 3000);
  ASSERT_EQ(c.s().state, AxisState::kOperational) << c.s().detail.data();
  EXPECT_DOUBLE_EQ(c.s().rated_torque_drive_nm, 0.222);
  c.rig.torque = [](std::size_t) { return 10.0; };
  for (int k = 0; k < 20; ++k) c.rig.cycle();
  // in the drive's unit: 160 per mille of 0.222 Nm x 280.8 = 9.97 Nm (the joint map's unit
  // would send 162, 10.1 Nm)
  EXPECT_NEAR(c.d().joint_torque_nm(), 10.0, 280.8 * 0.222 / 1000.0);
  // 5 % off: refused, both values named
  p.rated_torque_nm = 0.231;
  OneDrive off(a, p);
  ASSERT_LE(off.up(), 3000);
  EXPECT_EQ(off.s().fault, AxisFault::kConfigMismatch);
  EXPECT_NE(std::strstr(off.s().detail.data(), "231 mNm, the joint map says 220 mNm"), nullptr)
      << off.s().detail.data();
}

/// The master's velocity of a free load against the drive's own, for a profile's unit.
double velocity_ratio(DriveProfileId id) {
  AxisConfig a = axis(id);
  a.velocity_pdo = true;
  DriveParams p = drive_params(a);
  p.load_inertia_kg_m2 = 0.5;
  OneDrive c(a, p);
  if (c.up() > 3000 || c.s().state != AxisState::kOperational) return 0.0;
  c.rig.torque = [](std::size_t) { return 5.0; };
  for (int k = 0; k < 300; ++k) c.rig.cycle();
  return c.s().qdot_radps / c.d().joint_velocity_radps();
}

TEST(StrictProfile, VelocityInRpmAndTenthCountsPerSecondIsScaled) {
  // finding 3: today's master reads 0x606C as counts/s: an EPOS4's rpm 68x too small, a Copley's
  // 0.1 counts/s 10x too large (and 4096 counts / 60 s = 68.3)
  EXPECT_NEAR(velocity_ratio(DriveProfileId::kGeneric402), 1.0, 0.01);
  // rpm: one unit is 68 counts/s, so the drive's rounding costs up to 0.5 rpm
  EXPECT_NEAR(velocity_ratio(DriveProfileId::kEpos4), 1.0, 0.03);
  EXPECT_NEAR(velocity_ratio(DriveProfileId::kCopley), 1.0, 0.01);
}

// --- 2. joint map: direction, offset, homing (finding 4)

TEST(StrictJointMap, AnInvertedMotorWithDirectionMinusOneTurnsTheJointTheRightWay) {
  // today's master has no direction: +5 Nm asked turns the joint the negative way, and the
  // angle it reports has the wrong sign (torque control becomes positive feedback)
  AxisConfig a = knee_axis();
  a.direction = -1;
  DriveParams p = drive_params(a);  // inverted, as the map says
  ASSERT_TRUE(p.inverted);
  p.load_inertia_kg_m2 = 0.5;
  OneDrive c(a, p);
  ASSERT_LE(c.up(), 3000);
  ASSERT_EQ(c.s().state, AxisState::kOperational) << c.s().detail.data();
  c.rig.torque = [](std::size_t) { return 5.0; };
  for (int k = 0; k < 200; ++k) c.rig.cycle();
  EXPECT_GT(c.d().joint_velocity_radps(), 0.5);
  EXPECT_GT(c.d().joint_position_rad(), 0.05);
  EXPECT_NEAR(c.s().q_rad, c.d().joint_position_rad(), 0.01);
  EXPECT_GT(c.s().qdot_radps, 0.5);
  EXPECT_NEAR(c.s().tau_nm, 5.0, 0.07);  // measured torque in the joint's sense
}

TEST(StrictJointMap, HomingMakesThePowerOnPoseTheGivenAngleAndTheLimitsUseIt) {
  // the strict drive powers on at a random position (an incremental encoder); the joint map says
  // the power-on pose is 0.3 rad, and its limits are around it
  AxisConfig a = knee_axis();
  a.home_at_power_on = true;
  a.home_position_rad = 0.3;
  a.min_position_rad = 0.2;
  a.max_position_rad = 0.4;
  DriveParams p = drive_params(a);
  ASSERT_FALSE(p.power_on_counts.has_value());
  OneDrive c(a, p);
  ASSERT_LE(c.up(), 3000);
  ASSERT_EQ(c.s().state, AxisState::kOperational) << c.s().detail.data();
  EXPECT_NE(c.d().power_on_counts(), 0);
  EXPECT_NEAR(c.s().q_rad, 0.3, 1e-9);
  for (int k = 0; k < 100; ++k) c.rig.cycle();
  EXPECT_EQ(c.s().state, AxisState::kOperational);  // raw counts would be far outside
  // the same drive without homing: its raw angle is outside the limits
  a.home_at_power_on = false;
  OneDrive raw(a, p);
  ASSERT_LE(raw.up(), 3000);
  for (int k = 0; k < 10; ++k) raw.rig.cycle();
  EXPECT_EQ(raw.s().fault, AxisFault::kPositionLimit) << raw.s().detail.data();
}

/// The knee homed at power-on: its first position is 0.3 rad.
AxisConfig homed_knee() {
  AxisConfig a = knee_axis();
  a.home_at_power_on = true;
  a.home_position_rad = 0.3;
  return a;
}

TEST(StrictJointMap, ADriveThatRebootedMustBeHomedAgainOnRequest) {
  // its incremental encoder starts over at power-on: the old offset would put the joint
  // elsewhere, so the bring-up after the reboot refuses, and a second reset homes it where it is
  const AxisConfig a = homed_knee();
  DriveParams p = drive_params(a);
  p.load_inertia_kg_m2 = 0.5;
  DriveFaults f;
  f.power_cycle_after_s = 0.3;
  f.power_off_s = 0.05;
  OneDrive c(a, p, f);
  ASSERT_LE(c.up(), 3000);
  c.rig.torque = [](std::size_t) { return 2.0; };
  ASSERT_LE(c.rig.until([&] { return c.s().state == AxisState::kFault; }, 2000), 2000);
  ASSERT_LE(c.rig.until([&] { return c.s().boots >= 2; }, 2000), 2000);
  c.rig.torque = [](std::size_t) { return 0.0; };
  c.rig.master->reset(c.rig.t);
  ASSERT_LE(c.up(), 3000);
  EXPECT_EQ(c.s().fault, AxisFault::kConfigMismatch);
  EXPECT_NE(std::strstr(c.s().detail.data(), "its position is lost"), nullptr)
      << c.s().detail.data();
  c.rig.master->reset(c.rig.t);  // the joint is in its home pose now
  ASSERT_LE(c.up(), 3000);
  ASSERT_EQ(c.s().state, AxisState::kOperational) << c.s().detail.data();
  EXPECT_NEAR(c.s().q_rad, 0.3, 1e-3);
  EXPECT_NE(c.events().find("homing again: the joint must be in its home pose"), std::string::npos)
      << c.log;
}

TEST(StrictJointMap, AFaultAndResetWithoutARebootKeepTheHoming) {
  // an NMT reset communication keeps the drive's position: the offset found at power-on stays
  const AxisConfig a = homed_knee();
  DriveParams p = drive_params(a);
  p.load_inertia_kg_m2 = 0.5;
  DriveFaults f;
  f.emcy_after_s = 0.3;
  OneDrive c(a, p, f);
  ASSERT_LE(c.up(), 3000);
  const double offset = c.s().position_offset_rad;
  c.rig.torque = [](std::size_t) { return 2.0; };
  ASSERT_LE(c.rig.until([&] { return c.s().state == AxisState::kFault; }, 2000), 2000);
  c.rig.torque = [](std::size_t) { return 0.0; };
  c.rig.master->reset(c.rig.t);
  ASSERT_LE(c.up(), 3000);
  ASSERT_EQ(c.s().state, AxisState::kOperational) << c.s().detail.data();
  EXPECT_DOUBLE_EQ(c.s().position_offset_rad, offset);
  EXPECT_NEAR(c.s().q_rad, c.d().joint_position_rad() + 0.3, 1e-3);  // it moved since
  EXPECT_GT(c.d().joint_position_rad(), 0.01);
}

// --- 3. safe fault reactions (findings 5, 6, 7, 15)

TEST(StrictFaultReaction, ADriveHoldingInQuickStopActiveIsDisabled) {
  // finding 5: the drive stops itself into quick stop active and stays there (0x605A = 6, here
  // because it refuses the master's 0x605A); today's master answers with the shutdown word,
  // invalid there: the drive stays energised while the master reports zero torque
  DriveFaults f;
  f.sdo_abort_index = 0x605A;
  f.sdo_abort_code = co::kAbortNoObject;
  f.quick_stop_after_s = 0.2;
  OneDrive c(knee_axis(), f);
  ASSERT_LE(c.up(), 3000);
  ASSERT_EQ(c.s().state, AxisState::kOperational) << c.s().detail.data();
  EXPECT_EQ(c.d().od().get(0x605A, 0), 6u);
  c.rig.torque = [](std::size_t) { return 20.0; };
  ASSERT_LE(c.rig.until([&] { return c.s().state == AxisState::kFault; }, 1000), 1000);
  EXPECT_EQ(c.s().fault, AxisFault::kDriveFault) << c.s().detail.data();
  ASSERT_LE(c.rig.until([&] { return !c.d().energised(); }, 5), 5);
  EXPECT_EQ(c.d().state(), co::DriveState::kSwitchOnDisabled);
  ASSERT_LE(c.rig.until([&] { return c.s().unpowered; }, 5), 5);
  EXPECT_FALSE(c.s().disabled_by_sdo);  // the RPDO did it
}

TEST(StrictFaultReaction, ADriveStillEnabledInPreOperationalIsDisabledBySdo) {
  // finding 6: the drive leaves NMT operational by itself, still enabled, holding its last
  // torque; it ignores RPDOs there. Today's master keeps sending RPDOs: the torque stays on.
  DriveFaults f;
  f.preop_after_s = 0.2;
  OneDrive c(knee_axis(), f);
  ASSERT_LE(c.up(), 3000);
  c.rig.torque = [](std::size_t) { return 20.0; };
  ASSERT_LE(c.rig.until([&] { return c.s().state == AxisState::kFault; }, 1000), 1000);
  EXPECT_NEAR(c.d().joint_torque_nm(), 20.0, 0.1);  // still held at the detection
  const std::uint64_t at = c.rig.master->cycle();
  ASSERT_LE(c.rig.until([&] { return !c.d().energised(); }, 20), 20);
  EXPECT_EQ(c.d().nmt(), co::NmtState::kPreOperational);
  EXPECT_EQ(c.d().joint_torque_nm(), 0.0);
  ASSERT_LE(c.rig.until([&] { return c.s().unpowered; }, 10), 10);
  EXPECT_TRUE(c.s().disabled_by_sdo);
  // the SDO fallback starts after pdo_timeout_cycles without a confirming TPDO
  EXPECT_LE(c.rig.master->cycle() - at, 12u);
  EXPECT_NE(c.events().find("disabled by SDO"), std::string::npos) << c.log;
}

TEST(StrictFaultReaction, AKilledMasterLeavesNoTorqueAfter30Ms) {
  // finding 7: today's master asks the drive to watch its heartbeat for 300 ms, while CST keeps
  // the last 0x6071
  OneDrive c(knee_axis());
  ASSERT_LE(c.up(), 3000);
  c.rig.torque = [](std::size_t) { return 20.0; };
  for (int k = 0; k < 100; ++k) c.rig.cycle();
  ASSERT_NEAR(c.d().joint_torque_nm(), 20.0, 0.1);
  int ms = 0;
  for (; ms < 1000 && c.d().joint_torque_nm() != 0.0; ++ms) {
    c.d().poll(c.rig.t);  // the master is gone: no SYNC, no heartbeat, nothing
    c.rig.t += std::chrono::milliseconds(1);
  }
  EXPECT_LE(ms, 31);
  for (int k = 0; k < 2; ++k) c.d().poll(c.rig.t);  // its EMCY, its fault reaction done
  EXPECT_EQ(c.d().state(), co::DriveState::kFault);
  EXPECT_EQ(c.d().od().get(0x603F, 0), 0x8130u);
}

TEST(StrictShutdown, ACleanExitLeavesTheDriveUnpoweredAndNotFaulted) {
  // finding 15: today's master quick-stops (which a 0x605A = 6 drive holds, energised), goes
  // pre-operational and leaves the heartbeat watch armed: the drive faults (0x8130) 300 ms later
  OneDrive c(knee_axis());
  ASSERT_LE(c.up(), 3000);
  c.rig.torque = [](std::size_t) { return 15.0; };
  for (int k = 0; k < 50; ++k) c.rig.cycle();
  c.rig.master->shutdown(c.rig.t);
  ASSERT_LE(c.rig.until([&] { return c.rig.master->stopped(); }, 600), 600);
  EXPECT_EQ(c.s().state, AxisState::kIdle);
  EXPECT_EQ(c.d().od().get(co::kConsumerHeartbeat, 1), 0u);
  for (int k = 0; k < 1000; ++k) {  // the master process is gone
    c.d().poll(c.rig.t);
    c.rig.t += std::chrono::milliseconds(1);
  }
  EXPECT_EQ(c.d().state(), co::DriveState::kSwitchOnDisabled);
  EXPECT_FALSE(c.d().energised());
  EXPECT_EQ(c.d().nmt(), co::NmtState::kPreOperational);
  EXPECT_EQ(c.d().od().get(0x603F, 0), 0u);
  EXPECT_NE(c.events().find("heartbeat watch off"), std::string::npos) << c.log;
}

// --- 4. EMCY triage (findings 8, 14)

TEST(StrictEmcy, TheBootEmcyIsLoggedNotFatal) {
  // finding 8: the strict drive sends EMCY 0x8110 right after boot-up (as Ingenia drives do);
  // today's master faults the axis on it
  OneDrive c(knee_axis());
  ASSERT_LE(c.up(), 3000);
  EXPECT_EQ(c.s().state, AxisState::kOperational) << c.s().detail.data();
  EXPECT_GE(c.s().emcys, 2u);  // 0x8110, then its reset
  EXPECT_NE(c.events().find("EMCY 0x8110, error register 0x11, while configuring: logged"),
            std::string::npos)
      << c.log;
}

TEST(StrictEmcy, InOperationAWarningIsLoggedAnErrorSwitchesTheJointOff) {
  OneDrive c(knee_axis());
  ASSERT_LE(c.up(), 3000);
  UserBus other(c.rig.hub, "can0");
  ASSERT_TRUE(other.send(co::emcy(1, 0x4210, 0x00)));  // temperature warning, no error bit
  for (int k = 0; k < 5; ++k) c.rig.cycle();
  EXPECT_EQ(c.s().state, AxisState::kOperational);     // today's master: kEmergency
  ASSERT_TRUE(other.send(co::emcy(1, 0x2310, 0x03)));  // over-current, generic + current bits
  c.rig.cycle();
  EXPECT_EQ(c.s().fault, AxisFault::kEmergency);
  EXPECT_EQ(c.s().emcy_code, 0x2310);
}

/// Fault-reset edges (controlword bit 7 rising) the drive received, by RPDO or SDO.
struct ResetCounter {
  explicit ResetCounter(const std::shared_ptr<UserBusHub>& hub) : bus(hub, "can0") {}
  int poll() {
    can_frame f{};
    while (bus.receive(f, std::chrono::microseconds(0))) {
      const bool rpdo = f.can_id == co::kRpdo1 + 1 && f.can_dlc >= 2;
      const bool sdo = f.can_id == co::kSdoRx + 1 && (f.data[0] & 0xE0) == 0x20 &&
                       co::get_u16(f.data + 1) == co::kControlword;
      if (!rpdo && !sdo) continue;
      const bool bit7 = ((rpdo ? f.data[0] : f.data[4]) & 0x80) != 0;
      if (bit7 && !last) ++edges;
      last = bit7;
    }
    return edges;
  }
  UserBus bus;
  int edges = 0;
  bool last = false;
};

TEST(StrictEmcy, AFaultIsResetOnceAndOnlyOnRequest) {
  // finding 14: today's master toggles bit 7 every 2 ms while the drive is in fault (~250
  // unrequested resets in its enable timeout), and an EPOS4's heartbeat fault needs reset
  // communication first
  OneDrive c(knee_axis());
  ResetCounter resets(c.rig.hub);
  ASSERT_LE(c.up(), 3000);
  // the master stalls 60 ms: the drive's watch faults it (0x8130); the master sees the fault
  for (int k = 0; k < 60; ++k) {
    c.d().poll(c.rig.t);
    c.rig.t += std::chrono::milliseconds(1);
  }
  ASSERT_EQ(c.d().state(), co::DriveState::kFault);
  ASSERT_LE(c.rig.until([&] { return c.s().state == AxisState::kFault; }, 20), 20);
  for (int k = 0; k < 500; ++k) c.rig.cycle();
  EXPECT_EQ(resets.poll(), 0);  // none unrequested
  EXPECT_EQ(c.d().state(), co::DriveState::kFault);
  // the request: NMT reset communication, then one fault reset by SDO in pre-operational
  c.rig.master->reset(c.rig.t);
  ASSERT_LE(c.up(), 3000);
  EXPECT_EQ(c.s().state, AxisState::kOperational) << c.s().detail.data();
  EXPECT_EQ(resets.poll(), 1);
}

TEST(StrictEmcy, APersistingFaultGetsOneResetThenStaysOff) {
  DriveFaults f;
  f.emcy_after_s = 0.1;
  f.fault_persists = true;
  OneDrive c(knee_axis(), f);
  ResetCounter resets(c.rig.hub);
  ASSERT_LE(c.up(), 3000);
  ASSERT_LE(c.rig.until([&] { return c.s().state == AxisState::kFault; }, 1000), 1000);
  c.rig.master->reset(c.rig.t);
  ASSERT_LE(c.up(), 3000);
  EXPECT_EQ(c.s().fault, AxisFault::kDriveFault);
  EXPECT_NE(std::strstr(c.s().detail.data(), "still in fault after one fault reset"), nullptr)
      << c.s().detail.data();
  for (int k = 0; k < 500; ++k) c.rig.cycle();
  EXPECT_EQ(resets.poll(), 1);
  // a fresh start (no request) finds the fault and sends no reset at all
  c.rig.master->start(c.rig.t);
  ASSERT_LE(c.up(), 3000);
  EXPECT_EQ(c.s().fault, AxisFault::kDriveFault);
  EXPECT_NE(std::strstr(c.s().detail.data(), "in fault at bring-up"), nullptr)
      << c.s().detail.data();
  EXPECT_EQ(resets.poll(), 1);
}

// --- 5. PDO hygiene and mode checks (findings 9, 10, 11, 13)

TEST(StrictPdo, UnusedPdosAreOffTpdosHaveNoRtrAndNoUnbudgetedFramesFlow) {
  // finding 10: the strict drive refuses a TPDO COB-ID with bit 30 clear, as today's master
  // writes it (abort 0x06090030); finding 11: its factory PDOs are enabled and event-driven
  OneDrive c(knee_axis());
  ASSERT_LE(c.up(), 3000);
  ASSERT_EQ(c.s().state, AxisState::kOperational) << c.s().detail.data();
  const ObjectDictionary& od = c.d().od();
  EXPECT_EQ(od.get(co::kTpdoComm, 1), 0x40000181u);
  EXPECT_EQ(od.get(co::kRpdoComm, 1), 0x00000201u);
  for (std::uint16_t k = 1; k < 4; ++k) {
    EXPECT_TRUE(od.get(static_cast<std::uint16_t>(co::kRpdoComm + k), 1) & co::kCobIdInvalid);
    EXPECT_TRUE(od.get(static_cast<std::uint16_t>(co::kTpdoComm + k), 1) & co::kCobIdInvalid);
  }
  UserBus spy(c.rig.hub, "can0");
  int unbudgeted = 0, tpdo1 = 0;
  for (int k = 0; k < 200; ++k) {
    c.rig.cycle();
    can_frame f{};
    while (spy.receive(f, std::chrono::microseconds(0))) {
      const canid_t fn = f.can_id & 0x780;
      if (f.can_id == co::kTpdo1 + 1) ++tpdo1;
      if (fn == 0x280 || fn == 0x380 || fn == 0x480 || fn == 0x300 || fn == 0x400 || fn == 0x500)
        ++unbudgeted;
    }
  }
  EXPECT_EQ(unbudgeted, 0);
  EXPECT_EQ(tpdo1, 200);
}

TEST(StrictPdo, TheEmulatorEnforcesTheMappingProcedure) {
  // what a Copley answers a master that maps a valid PDO, and what every strict drive answers
  // PDO configuration in operational
  auto hub = std::make_shared<UserBusHub>();
  UserBus bus(hub, "x");
  DriveParams p;
  p.profile = DriveProfileId::kCopley;
  DriveEmulator d(bus, p, DriveFaults{}, Clock::time_point{});
  d.poll(Clock::time_point{});
  auto& od = const_cast<ObjectDictionary&>(d.od());
  const auto w32 = [&](std::uint16_t i, std::uint8_t s, std::uint32_t v) {
    std::array<std::uint8_t, 4> b{};
    co::put_u32(b.data(), v);
    return od.write(i, s, b);
  };
  const auto w8 = [&](std::uint16_t i, std::uint8_t s, std::uint8_t v) {
    const std::array<std::uint8_t, 1> b{v};
    return od.write(i, s, b);
  };
  EXPECT_EQ(w32(co::kTpdoMap, 1, co::mapping(co::kStatusword, 0, 16)), 0x06010000u);  // valid
  EXPECT_EQ(w32(co::kTpdoComm, 1, 0x40000181u | co::kCobIdInvalid), 0u);
  EXPECT_EQ(w32(co::kTpdoMap, 1, co::mapping(co::kStatusword, 0, 16)), 0x06010000u);  // sub 0
  EXPECT_EQ(w8(co::kTpdoMap, 0, 0), 0u);
  EXPECT_EQ(w32(co::kTpdoMap, 1, co::mapping(co::kStatusword, 0, 16)), 0u);
  EXPECT_EQ(w8(co::kTpdoMap, 0, 1), 0u);
  EXPECT_EQ(w32(co::kTpdoComm, 1, 0x00000181u), co::kAbortValueRange);  // bit 30: no RTR
  EXPECT_EQ(w32(co::kTpdoComm, 1, 0x40000181u), 0u);
  EXPECT_EQ(w32(co::kTpdoComm, 1, 0x40000191u), co::kAbortValueRange);  // a new id while valid
}

TEST(StrictPdo, TheLenientDriveAcceptsWhatAStrictOneRefuses) {
  // --lenient, the drive exohil's master first met, kept for what needs it: it takes a TPDO
  // COB-ID without bit 30 and a mapping written while the PDO is valid, and has 0x6072 and a
  // string 0x2001; the master brings it up all the same
  auto hub = std::make_shared<UserBusHub>();
  UserBus bus(hub, "x");
  DriveParams p;
  p.lenient = true;
  DriveEmulator d(bus, p, DriveFaults{}, Clock::time_point{});
  auto& od = const_cast<ObjectDictionary&>(d.od());
  std::array<std::uint8_t, 4> b{};
  co::put_u32(b.data(), 0x00000181u);
  EXPECT_EQ(od.write(co::kTpdoComm, 1, b), 0u);
  co::put_u32(b.data(), co::mapping(co::kStatusword, 0, 16));
  EXPECT_EQ(od.write(co::kTpdoMap, 1, b), 0u);
  EXPECT_NE(od.find(co::kMaxTorque, 0), nullptr);
  EXPECT_EQ(od.find(co::kJointName, 0)->size, 0);  // a string
  AxisConfig a = knee_axis();
  DriveParams lp = drive_params(a);
  lp.lenient = true;
  OneDrive c(a, lp);
  ASSERT_LE(c.up(), 3000);
  EXPECT_EQ(c.s().state, AxisState::kOperational) << c.s().detail.data();
  EXPECT_EQ(c.s().emcys, 0u);  // no boot EMCY
}

TEST(StrictMode, NoCstOrAModeNeverShownIsRefusedASlowModeIsWaitedFor) {
  // finding 13: today's master never reads 0x6502, 0x6061 or statusword bit 12, and calls an
  // axis operational whose drive ignores 0x6071
  DriveFaults no_cst;
  no_cst.no_cst = true;
  OneDrive a(knee_axis(), no_cst);
  ASSERT_LE(a.up(), 3000);
  EXPECT_EQ(a.s().fault, AxisFault::kWrongMode);
  EXPECT_NE(std::strstr(a.s().detail.data(), "0x6502"), nullptr) << a.s().detail.data();
  DriveParams slow = drive_params(knee_axis());
  slow.mode_delay_s = 0.3;  // under the 500 ms of generic402
  OneDrive b(knee_axis(), slow);
  ASSERT_LE(b.up(), 3000);
  EXPECT_EQ(b.s().state, AxisState::kOperational) << b.s().detail.data();
  slow.mode_delay_s = 0.8;
  OneDrive c(knee_axis(), slow);
  ASSERT_LE(c.up(), 3000);
  EXPECT_EQ(c.s().fault, AxisFault::kWrongMode);
  EXPECT_NE(std::strstr(c.s().detail.data(), "0x6061 shows mode 0, not 10"), nullptr)
      << c.s().detail.data();
}

TEST(StrictSync, TheSyncWatchdogIsArmedOnlyOnRequestAndAStallThenFaults) {
  // finding 9: today's master always writes 0x1006, so a 3 ms host stall faults the drive
  // (EMCY 0x8100) and with it the joint
  const auto stall = [](OneDrive& c) {
    for (int k = 0; k < 3; ++k) {  // the host stalls 3 ms: no SYNC
      c.d().poll(c.rig.t);
      c.rig.t += std::chrono::milliseconds(1);
    }
    for (int k = 0; k < 5; ++k) c.rig.cycle();
  };
  OneDrive off(knee_axis());
  ASSERT_LE(off.up(), 3000);
  EXPECT_EQ(off.d().od().get(co::kCyclePeriod, 0), 0u);
  stall(off);
  EXPECT_EQ(off.s().state, AxisState::kOperational) << off.s().detail.data();
  AxisConfig a = knee_axis();
  a.sync_watchdog = true;
  OneDrive on(a);
  ASSERT_LE(on.up(), 3000);
  EXPECT_EQ(on.d().od().get(co::kCyclePeriod, 0), 1000u);
  stall(on);
  EXPECT_EQ(on.s().fault, AxisFault::kEmergency) << on.s().detail.data();
  EXPECT_EQ(on.s().emcy_code, 0x8100);
}

TEST(StrictTiming, ASlowEnableAndBootAreWaitedForWithTheProfilesTimeouts) {
  // finding 16: today's master waits 1 s for the boot-up and 500 ms for the enable; an Elmo's
  // commutation search takes longer
  AxisConfig a = axis(DriveProfileId::kElmo);
  DriveParams p = drive_params(a);
  p.enable_delay_s = 1.5;
  DriveFaults f;
  f.boot_delay_s = 1.2;
  OneDrive c(a, p, f);
  ASSERT_LE(c.up(), 6000);
  EXPECT_EQ(c.s().state, AxisState::kOperational) << c.s().detail.data();
  EXPECT_EQ(c.d().boots(), 1u);  // one NMT reset was enough
}

TEST(StrictTiming, ALostTpdoGivesNoVelocitySpike) {
  // finding 17: without TPDO2 the velocity is the position's difference over the cycles since the
  // last TPDO1; today's master divides by one cycle, so a lost TPDO doubles the velocity
  DriveFaults f;
  f.drop_share = 0.05;
  f.seed = 3;
  AxisConfig a = knee_axis();
  a.heartbeat_ms = 0;  // a lost heartbeat is not the point here
  DriveParams p = drive_params(a);
  p.load_inertia_kg_m2 = 0.5;
  OneDrive c(a, p, f);
  ASSERT_LE(c.up(), 3000);
  ASSERT_EQ(c.s().state, AxisState::kOperational) << c.s().detail.data();
  c.rig.torque = [](std::size_t) { return 2.0; };
  double worst = 0.0;
  std::uint64_t gaps = 0, last = c.s().feedback_cycle;
  for (int k = 0; k < 400; ++k) {
    c.rig.cycle();
    if (c.s().feedback_cycle != c.rig.master->cycle() - 1) continue;  // no TPDO this cycle
    if (c.s().feedback_cycle - last > 1) ++gaps;
    last = c.s().feedback_cycle;
    // the TPDO is of the SYNC before: the drive's speed then, within a cycle's acceleration
    worst = std::max(worst, std::abs(c.s().qdot_radps - c.d().joint_velocity_radps()) /
                                std::max(0.1, std::abs(c.d().joint_velocity_radps())));
  }
  EXPECT_GT(gaps, 5u);
  // (a gap counted as one cycle would be twice the speed: 100 % off; what is left is the lag of
  // a difference over two cycles while the load accelerates)
  EXPECT_LT(worst, 0.2);
}

}  // namespace
}  // namespace exo::hil
