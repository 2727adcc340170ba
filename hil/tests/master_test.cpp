// hil/tests/master_test.cpp: the CANopen master against exo_drive_emu's drive on the in-process
// bus: bring-up, cyclic synchronous torque, and every injected fault with its detection time in
// cycles (1 cycle = 1 ms).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "rig.hpp"

namespace exo::hil {
namespace {

using testing::knee_axis;
using testing::Rig;
namespace co = canopen;

bool operational(const Rig& r) { return r.master->all_operational(); }

TEST(Master, BringsADriveUpIntoCyclicSynchronousTorque) {
  Rig r({knee_axis()});
  const int cycles = r.until([&] { return operational(r); }, 500);
  ASSERT_LE(cycles, 500) << r.master->status(0).detail.data();
  // NMT reset, ~60 SDO transfers (one per cycle) with 0x6061 waited for (the strict drive takes
  // 50 ms), NMT start, three controlwords and the drive's 100 ms to enable
  EXPECT_GE(cycles, 150);
  EXPECT_LE(cycles, 250);
  const DriveEmulator& d = *r.drives[0];
  EXPECT_EQ(d.state(), co::DriveState::kOperationEnabled);
  EXPECT_EQ(d.nmt(), co::NmtState::kOperational);
  EXPECT_EQ(static_cast<std::int8_t>(d.od().get(co::kModesDisplay, 0)),
            co::kCyclicSynchronousTorque);
  EXPECT_EQ(d.od().get(co::kCyclePeriod, 0), 0u);  // no SYNC watchdog unless asked for
  EXPECT_EQ(d.od().get(co::kProducerHeartbeat, 0), 50u);
  EXPECT_EQ(d.od().get(co::kTpdoMap, 3), co::mapping(co::kPositionActual, 0, 32));
  // the segmented upload of the device name
  EXPECT_STREQ(r.master->status(0).device_name.data(),
               "exo_drive_emu, strict generic402 emulation (any CiA 402 drive)");
}

TEST(Master, CyclicTorqueReachesTheJointAndComesBack) {
  Rig r({knee_axis()});
  ASSERT_LE(r.until([&] { return operational(r); }, 500), 500);
  double command = 10.0;
  r.torque = [&](std::size_t) { return command; };
  for (int k = 0; k < 20; ++k) r.cycle();
  // 10 Nm at the joint = 10 / (280.8 x 0.22) = 162 per mille of the rated torque
  EXPECT_EQ(static_cast<std::int16_t>(r.drives[0]->od().get(co::kTargetTorque, 0)), 162);
  const double quantum = 280.8 * 0.22 / 1000.0;  // 0.062 Nm per per mille
  EXPECT_NEAR(r.drives[0]->joint_torque_nm(), 162 * quantum, 1e-3);
  EXPECT_NEAR(r.master->status(0).tau_nm, 10.0, quantum);
  EXPECT_NEAR(r.master->status(0).current_a, 10.0 / 280.8 / 0.018, 0.05);
  command = -25.0;
  for (int k = 0; k < 20; ++k) r.cycle();
  EXPECT_NEAR(r.master->status(0).tau_nm, -25.0, quantum);
  // clamped to the joint map's limit
  command = 500.0;
  for (int k = 0; k < 20; ++k) r.cycle();
  EXPECT_NEAR(r.master->status(0).tau_nm, 60.0, quantum);
  // a frame per axis and SYNC each cycle (plus heartbeats now and then)
  EXPECT_GE(r.master->frames_sent_last_cycle(), 2);
  EXPECT_GE(r.master->frames_received_last_cycle(), 1);
}

TEST(Master, PositionAndVelocityOfAFreeLoad) {
  AxisConfig a = knee_axis();
  a.velocity_pdo = true;
  Rig r({a});
  DriveParams p = drive_params(a);
  p.load_inertia_kg_m2 = 0.5;
  r.replace_drive(p);
  ASSERT_LE(r.until([&] { return operational(r); }, 500), 500);
  r.torque = [](std::size_t) { return 5.0; };
  for (int k = 0; k < 200; ++k) r.cycle();
  // the drive's own position and speed, as the master reads them from TPDO1 and TPDO2
  EXPECT_NEAR(r.master->status(0).q_rad, r.drives[0]->joint_position_rad(), 0.01);
  EXPECT_GT(r.master->status(0).qdot_radps, 0.5);
  EXPECT_GT(r.master->status(0).q_rad, 0.05);
}

TEST(Master, VelocityFromPositionDifferencesWithoutTpdo2) {
  AxisConfig a = knee_axis();
  a.velocity_pdo = false;
  Rig r({a});
  DriveParams p = drive_params(a);
  p.load_inertia_kg_m2 = 0.5;
  r.replace_drive(p);
  ASSERT_LE(r.until([&] { return operational(r); }, 500), 500);
  r.torque = [](std::size_t) { return 5.0; };
  for (int k = 0; k < 300; ++k) r.cycle();
  // the TPDO of the last SYNC: one cycle old; the speed changes by a x 1 ms per cycle
  EXPECT_GT(r.master->status(0).qdot_radps, 1.0);
  EXPECT_NEAR(r.master->status(0).qdot_radps, r.drives[0]->joint_velocity_radps(), 0.05);
  // a 4096-count encoder on 280.8:1: one count is 5.5 urad
  EXPECT_NEAR(r.master->status(0).q_rad, r.drives[0]->joint_position_rad(), 0.01);
}

TEST(Master, ABootUpWhileConfiguringStartsTheConfigurationAgain) {
  Rig r({knee_axis()});
  ASSERT_LE(r.until([&] { return r.master->status(0).state == AxisState::kConfiguring; }, 100),
            100);
  for (int k = 0; k < 5; ++k) r.cycle();
  // a boot-up frame in the middle (the drive had been booting when it got the NMT reset)
  UserBus other(r.hub, "can0");
  ASSERT_TRUE(other.send(co::heartbeat(1, co::NmtState::kBootUp)));
  ASSERT_LE(r.until([&] { return r.master->settled(); }, 500), 500);
  EXPECT_EQ(r.master->status(0).state, AxisState::kOperational)
      << r.master->status(0).detail.data();
  EXPECT_EQ(r.master->status(0).boots, 2u);
}

TEST(Master, SeveralDrivesOnOneBus) {
  Rig r({knee_axis(1), knee_axis(2), knee_axis(3)});
  ASSERT_LE(r.until([&] { return operational(r); }, 500), 500);
  r.torque = [](std::size_t i) { return 5.0 * static_cast<double>(i + 1); };
  for (int k = 0; k < 20; ++k) r.cycle();
  for (std::size_t i = 0; i < 3; ++i)
    EXPECT_NEAR(r.master->status(i).tau_nm, 5.0 * static_cast<double>(i + 1), 0.07);
}

// --- faults: each ends in kFault, zero torque, and stays there until reset()

struct FaultCase {
  Rig rig;
  explicit FaultCase(DriveFaults f, const AxisConfig& a = knee_axis()) : rig({a}, {f}) {
    rig.torque = [](std::size_t) { return 20.0; };
  }
  const AxisStatus& s() const { return rig.master->status(0); }
};

TEST(MasterFaults, HeartbeatLossDetectedWithinOneAndAHalfPeriods) {
  DriveFaults f;
  f.heartbeat_stop_after_s = 0.3;
  FaultCase c(f);
  ASSERT_LE(c.rig.until([&] { return operational(c.rig); }, 500), 500);
  ASSERT_LE(c.rig.until([&] { return c.s().state == AxisState::kFault; }, 2000), 2000);
  EXPECT_EQ(c.s().fault, AxisFault::kHeartbeatLost) << c.s().detail.data();
  // the last heartbeat came at most 50 ms before the stop; detection 75 ms after it (+1 cycle)
  const std::uint64_t since_last = c.s().fault_cycle - c.s().last_heartbeat_cycle;
  EXPECT_GE(since_last, 75u);
  EXPECT_LE(since_last, 77u);
  // zero torque: the RPDO of the detecting cycle has it, and the drive's output follows
  EXPECT_EQ(c.s().tau_command_nm, 0.0);
  // the drive's output falls with its current loop (1 ms lag): under 1 % of 20 Nm in 5 cycles
  for (int k = 0; k < 5; ++k) c.rig.cycle();
  EXPECT_LT(std::abs(c.rig.drives[0]->joint_torque_nm()), 0.2);
  // disable voltage: unpowered
  EXPECT_EQ(c.rig.drives[0]->state(), co::DriveState::kSwitchOnDisabled);
}

TEST(MasterFaults, EmergencyDetectedInOneCycle) {
  DriveFaults f;
  f.emcy_after_s = 0.2;
  FaultCase c(f);
  ASSERT_LE(c.rig.until([&] { return operational(c.rig); }, 500), 500);
  std::uint64_t drive_fault_cycle = 0;
  for (int k = 0; k < 1000 && c.s().state != AxisState::kFault; ++k) {
    c.rig.cycle();
    if (drive_fault_cycle == 0 && c.rig.drives[0]->state() != co::DriveState::kOperationEnabled)
      drive_fault_cycle = c.rig.master->cycle();
  }
  ASSERT_EQ(c.s().state, AxisState::kFault);
  EXPECT_EQ(c.s().fault, AxisFault::kEmergency);
  EXPECT_EQ(c.s().emcy_code, 0x2310);
  EXPECT_NE(std::strstr(c.s().detail.data(), "0x2310"), nullptr) << c.s().detail.data();
  EXPECT_LE(c.s().fault_cycle - drive_fault_cycle, 1u);
  EXPECT_EQ(c.s().tau_command_nm, 0.0);
  for (int k = 0; k < 5; ++k) c.rig.cycle();
  EXPECT_EQ(c.rig.drives[0]->state(), co::DriveState::kFault);
  EXPECT_LT(std::abs(c.rig.drives[0]->joint_torque_nm()), 0.2);
}

TEST(MasterFaults, RebootMidRunIsDetectedAndNeverReEnabledWithoutReset) {
  DriveFaults f;
  f.power_cycle_after_s = 0.2;
  f.power_off_s = 0.1;
  FaultCase c(f);
  ASSERT_LE(c.rig.until([&] { return operational(c.rig); }, 500), 500);
  std::uint64_t off_cycle = 0;
  for (int k = 0; k < 1000 && c.s().state != AxisState::kFault; ++k) {
    c.rig.cycle();
    if (off_cycle == 0 && !c.rig.drives[0]->powered()) off_cycle = c.rig.master->cycle();
  }
  ASSERT_EQ(c.s().state, AxisState::kFault);
  // the silent drive: three cycles without a TPDO
  EXPECT_EQ(c.s().fault, AxisFault::kPdoTimeout);
  EXPECT_LE(c.s().fault_cycle - off_cycle, 3u);
  EXPECT_EQ(c.s().fault_cycle - c.s().feedback_cycle, 3u);
  // then its boot-up frame names the cause
  ASSERT_LE(c.rig.until([&] { return c.s().boots >= 2; }, 500), 500);
  c.rig.cycle();
  EXPECT_EQ(c.s().fault, AxisFault::kRebooted);
  for (int k = 0; k < 1000; ++k) c.rig.cycle();
  EXPECT_EQ(c.s().state, AxisState::kFault);
  EXPECT_NE(c.rig.drives[0]->state(), co::DriveState::kOperationEnabled);
  EXPECT_NEAR(c.rig.drives[0]->joint_torque_nm(), 0.0, 1e-9);
  // an explicit reset brings it back
  c.rig.master->reset(c.rig.t);
  ASSERT_LE(c.rig.until([&] { return operational(c.rig); }, 500), 500);
  for (int k = 0; k < 20; ++k) c.rig.cycle();
  EXPECT_NEAR(c.s().tau_nm, 20.0, 0.07);
}

TEST(MasterFaults, InstantRebootSeenByItsBootUpFrame) {
  DriveFaults f;
  f.power_cycle_after_s = 0.2;
  f.power_off_s = 0.0;
  FaultCase c(f);
  ASSERT_LE(c.rig.until([&] { return operational(c.rig); }, 500), 500);
  std::uint64_t off_cycle = 0;
  for (int k = 0; k < 1000 && c.s().state != AxisState::kFault; ++k) {
    c.rig.cycle();
    if (off_cycle == 0 && c.rig.drives[0]->boots() >= 2) off_cycle = c.rig.master->cycle();
  }
  EXPECT_EQ(c.s().fault, AxisFault::kRebooted) << c.s().detail.data();
  EXPECT_LE(c.s().fault_cycle - off_cycle, 1u);
}

TEST(MasterFaults, SdoTimeoutDuringConfigurationAfterThreeTries) {
  DriveFaults f;
  f.sdo_silent_index = co::kModesOfOperation;
  FaultCase c(f);
  const int cycles = c.rig.until([&] { return c.s().state == AxisState::kFault; }, 1000);
  EXPECT_EQ(c.s().fault, AxisFault::kSdoTimeout);
  // the transfers before it (a few cycles), then three of 100 ms
  EXPECT_GE(cycles, 300);
  EXPECT_LE(cycles, 320);
  EXPECT_NE(std::strstr(c.s().detail.data(), "0x6060"), nullptr) << c.s().detail.data();
  EXPECT_NE(c.rig.drives[0]->nmt(), co::NmtState::kOperational);  // never started
}

TEST(MasterFaults, SdoAbortNamesTheObjectAndTheCode) {
  DriveFaults f;
  f.sdo_abort_index = co::kTpdoMap;
  f.sdo_abort_code = 0x06040041;
  FaultCase c(f);
  ASSERT_LE(c.rig.until([&] { return c.s().state == AxisState::kFault; }, 1000), 1000);
  EXPECT_EQ(c.s().fault, AxisFault::kSdoAbort);
  const std::string d = c.s().detail.data();
  EXPECT_NE(d.find("0x1A00"), std::string::npos) << d;
  EXPECT_NE(d.find("0x06040041 (object cannot be mapped to the PDO)"), std::string::npos) << d;
}

TEST(MasterFaults, LateBootUpIsWaitedForAndMissingBootUpTimesOut) {
  DriveFaults late;
  late.boot_delay_s = 2.5;  // after the first 2 s timeout (generic402's), before the third
  FaultCase a(late);
  const int cycles = a.rig.until([&] { return operational(a.rig); }, 4000);
  EXPECT_GE(cycles, 2500);
  EXPECT_LE(cycles, 2750);

  DriveFaults none;
  none.no_bootup = true;
  FaultCase b(none);
  ASSERT_LE(b.rig.until([&] { return b.s().state == AxisState::kFault; }, 7000), 7000);
  EXPECT_EQ(b.s().fault, AxisFault::kBootTimeout);
  EXPECT_EQ(b.s().fault_cycle, 6000u);  // three tries of 2000 ms
}

TEST(MasterFaults, BusOffStopsEveryAxisOnTheBus) {
  Rig r({knee_axis(1), knee_axis(2)});
  ASSERT_LE(r.until([&] { return operational(r); }, 500), 500);
  can_frame busoff{};
  busoff.can_id = CAN_ERR_FLAG | CAN_ERR_BUSOFF;
  busoff.can_dlc = CAN_ERR_DLC;
  r.hub->inject_error(busoff);
  const std::uint64_t at = r.master->cycle();
  r.cycle();
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(r.master->status(i).fault, AxisFault::kBusOff);
    EXPECT_EQ(r.master->status(i).fault_cycle, at);
  }
  EXPECT_EQ(r.master_bus.state(), BusState::kBusOff);
  EXPECT_FALSE(r.master_bus.send(co::sync()));
}

TEST(MasterFaults, AFaultTheMasterFindsZeroesTheDriveWithoutHeartbeats) {
  // the drive is well (no heartbeat to watch, no fault of its own): only the master's RPDO can
  // take its torque away
  AxisConfig a = knee_axis();
  a.heartbeat_ms = 0;
  a.min_position_rad = -0.05;
  a.max_position_rad = 0.05;
  Rig r({a});
  DriveParams p = drive_params(a);
  p.load_inertia_kg_m2 = 0.5;
  r.replace_drive(p);
  ASSERT_LE(r.until([&] { return operational(r); }, 500), 500);
  r.torque = [](std::size_t) { return 20.0; };
  ASSERT_LE(r.until([&] { return r.master->status(0).state == AxisState::kFault; }, 2000), 2000);
  EXPECT_EQ(r.master->status(0).fault, AxisFault::kPositionLimit)
      << r.master->status(0).detail.data();
  // the motor's torque (its current; the load, still moving, sees friction only)
  const auto motor_pm = [&] {
    return static_cast<std::int16_t>(r.drives[0]->od().get(co::kTorqueActual, 0));
  };
  for (int k = 0; k < 5; ++k) r.cycle();
  EXPECT_EQ(r.drives[0]->state(), co::DriveState::kSwitchOnDisabled);
  EXPECT_LE(std::abs(motor_pm()), 3);  // of the 324 per mille the 20 Nm were
  for (int k = 0; k < 500; ++k) r.cycle();
  EXPECT_EQ(motor_pm(), 0);
  EXPECT_EQ(r.master->status(0).state, AxisState::kFault);
}

TEST(MasterFaults, WrongRatedTorqueInTheJointMapIsRefused) {
  AxisConfig a = knee_axis();
  Rig r({a});
  DriveParams p = drive_params(a);
  p.rated_torque_nm = 0.25;
  r.replace_drive(p);
  ASSERT_LE(r.until([&] { return r.master->status(0).state == AxisState::kFault; }, 500), 500);
  EXPECT_EQ(r.master->status(0).fault, AxisFault::kConfigMismatch);
  EXPECT_NE(std::strstr(r.master->status(0).detail.data(), "250 mNm"), nullptr);
}

TEST(MasterFaults, DroppedAndDelayedFramesBelowTheTimeoutAreRidden) {
  DriveFaults f;
  f.drop_share = 0.02;
  f.delay_share = 0.02;
  f.seed = 7;
  // no heartbeat watch here: one lost heartbeat is a loss (1.5 periods), rightly; this is about
  // the cyclic PDOs, where up to two missing TPDOs in a row are ridden
  AxisConfig a = knee_axis();
  a.heartbeat_ms = 0;
  FaultCase c(f, a);
  // the bring-up retries nothing: a dropped SDO answer times the transfer out, so it may fault;
  // here the seed lets it through, and the cyclic part must then survive 5000 cycles
  const int up =
      c.rig.until([&] { return operational(c.rig) || c.s().state == AxisState::kFault; }, 1000);
  ASSERT_LE(up, 1000);
  ASSERT_EQ(c.s().state, AxisState::kOperational) << c.s().detail.data();
  for (int k = 0; k < 5000; ++k) c.rig.cycle();
  EXPECT_EQ(c.s().state, AxisState::kOperational) << c.s().detail.data();
  EXPECT_GT(c.rig.drives[0]->dropped(), 100u);
  EXPECT_GT(c.rig.drives[0]->delayed(), 100u);
  EXPECT_NEAR(c.s().tau_nm, 20.0, 0.07);
}

TEST(MasterFaults, EveryLostDriveFrameForThreeCyclesIsATimeout) {
  DriveFaults f;
  f.drop_share = 1.0;  // from the start: nothing from the drive but its boot-up frame
  FaultCase c(f);
  ASSERT_LE(c.rig.until([&] { return c.s().state == AxisState::kFault; }, 1000), 1000);
  EXPECT_EQ(c.s().fault, AxisFault::kSdoTimeout);
}

TEST(DriveEmulator, FaultsWhenTheMasterHeartbeatStops) {
  Rig r({knee_axis()});
  ASSERT_LE(r.until([&] { return operational(r); }, 500), 500);
  for (int k = 0; k < 200; ++k) r.cycle();
  // the master stops (no SYNC, no heartbeat): the drive's watch (30 ms) faults it
  int k = 0;
  for (; k < 1000 && r.drives[0]->state() != co::DriveState::kFault; ++k) {
    r.drives[0]->poll(r.t);
    r.t += std::chrono::milliseconds(1);
  }
  EXPECT_GE(k, 20);
  EXPECT_LE(k, 32);
  EXPECT_EQ(r.drives[0]->od().get(0x603F, 0), 0x8130u);
}

TEST(DriveEmulator, StrictStateMachineFollowsCia402) {
  auto hub = std::make_shared<UserBusHub>();
  UserBus bus(hub, "x");
  Clock::time_point t{};
  DriveEmulator d(bus, DriveParams{}, DriveFaults{}, t);
  d.poll(t);
  const auto later = [&](int ms) {
    t += std::chrono::milliseconds(ms);
    d.tick(t);
  };
  // SDO writes of the controlword, as a master without PDOs would
  ObjectDictionary& od = const_cast<ObjectDictionary&>(d.od());
  const auto cw = [&](std::uint16_t v) {
    std::array<std::uint8_t, 2> b{static_cast<std::uint8_t>(v), static_cast<std::uint8_t>(v >> 8)};
    return od.write(co::kControlword, 0, b);
  };
  const auto st = [&] {
    return co::decode_statusword(static_cast<std::uint16_t>(od.get(co::kStatusword, 0)));
  };
  // the mode: only cyclic synchronous torque, shown 50 ms after it is written
  const std::array<std::uint8_t, 1> csp{8}, cst{10};
  EXPECT_EQ(od.write(co::kModesOfOperation, 0, csp), co::kAbortValueRange);
  EXPECT_EQ(od.write(co::kModesOfOperation, 0, cst), 0u);
  EXPECT_EQ(od.get(co::kModesDisplay, 0), 0u);
  later(60);
  EXPECT_EQ(od.get(co::kModesDisplay, 0), 10u);
  EXPECT_EQ(st(), co::DriveState::kSwitchOnDisabled);
  EXPECT_EQ(cw(co::kCwSwitchOn), 0u);
  EXPECT_EQ(st(), co::DriveState::kSwitchOnDisabled);  // switch on needs ready to switch on
  cw(co::kCwShutdown);
  EXPECT_EQ(st(), co::DriveState::kReadyToSwitchOn);
  cw(co::kCwSwitchOn);
  EXPECT_EQ(st(), co::DriveState::kSwitchedOn);
  cw(co::kCwEnableOperation);
  EXPECT_EQ(st(), co::DriveState::kSwitchedOn);  // the enable takes the drive 100 ms
  later(50);
  EXPECT_EQ(st(), co::DriveState::kSwitchedOn);
  later(60);
  EXPECT_EQ(st(), co::DriveState::kOperationEnabled);
  EXPECT_TRUE(od.get(co::kStatusword, 0) & 0x1000);  // bit 12: the target torque is followed
  // quick stop option 6 (the strict default): it stays in quick stop active, energised, and a
  // shutdown word does nothing there
  cw(co::kCwQuickStop);
  later(100);
  EXPECT_EQ(st(), co::DriveState::kQuickStopActive);
  EXPECT_TRUE(d.energised());
  cw(co::kCwShutdown);
  EXPECT_EQ(st(), co::DriveState::kQuickStopActive);
  cw(co::kCwEnableOperation);  // transition 16 (codes 5-8)
  EXPECT_EQ(st(), co::DriveState::kOperationEnabled);
  cw(co::kCwQuickStop);
  cw(co::kCwDisableVoltage);  // transition 12
  EXPECT_EQ(st(), co::DriveState::kSwitchOnDisabled);
  EXPECT_FALSE(d.energised());
  // with 0x605A = 2 the quick stop ends in switch on disabled by itself
  const std::array<std::uint8_t, 2> two{2, 0};
  EXPECT_EQ(od.write(0x605A, 0, two), 0u);
  cw(co::kCwShutdown);
  cw(co::kCwEnableOperation);
  later(110);
  EXPECT_EQ(st(), co::DriveState::kOperationEnabled);
  cw(co::kCwQuickStop);
  later(2);
  EXPECT_EQ(st(), co::DriveState::kSwitchOnDisabled);
  // bit 7 outside a fault does nothing; in a fault only its rising edge resets
  EXPECT_EQ(cw(co::kCwFaultReset), 0u);
  EXPECT_EQ(st(), co::DriveState::kSwitchOnDisabled);
}

TEST(BusLoad, MatchesTheBudgetOfCanopenMd) {
  std::vector<AxisConfig> six(6, knee_axis());
  for (auto& a : six) a.heartbeat_ms = 100;
  std::vector<const AxisConfig*> all, leg;
  for (auto& a : six) all.push_back(&a);
  for (int i = 0; i < 3; ++i) leg.push_back(&six[static_cast<std::size_t>(i)]);
  const BusLoad one = bus_load(all, 1000.0, 1e6, 100);
  // per drive an RPDO of 4 bytes (79 bits) and a TPDO of 8 (111), one SYNC (47): 1187 bits,
  // plus 0.55 bits per heartbeat and cycle
  EXPECT_NEAR(one.load_nominal, 1.191, 0.002);
  EXPECT_NEAR(one.load_worst, 1.439, 0.002);
  EXPECT_EQ(one.max_drives, 3);
  EXPECT_NEAR(one.max_rate_hz, 554.3, 0.1);
  const BusLoad half = bus_load(leg, 1000.0, 1e6, 100);
  EXPECT_NEAR(half.load_nominal, 0.619, 0.002);
  EXPECT_NEAR(half.load_worst, 0.747, 0.002);
  const BusLoad bench = bus_load({&six[0]}, 1000.0, 1e6, 100);
  EXPECT_LT(bench.load_worst, 0.3);
  // velocity in TPDO2 costs a 4-byte frame more per drive
  six[0].velocity_pdo = true;
  EXPECT_NEAR(bus_load({&six[0]}, 1000.0, 1e6, 100).bits_nominal - bench.bits_nominal, 79.0, 1e-9);
}

}  // namespace
}  // namespace exo::hil
