// hil/tests/vcan_test.cpp: the SocketCAN back-end against the Linux CAN stack (vcan0), and the
// CANopen master against exo_drive_emu running as its own process on vcan0: bring-up, cyclic
// torque, a heartbeat-loss fault. Run inside the test VM (tests/vcan/run_in_vm.sh, ctest
// exo_hil_vcan_vm); where the kernel has no CAN support or no vcan0, every test skips.
// EXO_DRIVE_EMU names the exo_drive_emu binary.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <thread>

#include "exo/hil/can_bus.hpp"
#include "exo/hil/canopen.hpp"
#include "exo/hil/master.hpp"

namespace exo::hil {
namespace {

using std::chrono::microseconds;
using std::chrono::milliseconds;
namespace co = canopen;

std::unique_ptr<CanBus> vcan() {
  try {
    return open_bus("socketcan:vcan0");
  } catch (const CanBusError& e) {
    return nullptr;
  }
}

#define NEED_VCAN()                                                      \
  auto probe = vcan();                                                   \
  if (!probe) GTEST_SKIP() << "no SocketCAN vcan0 here (run in the VM)"; \
  probe.reset()

TEST(SocketCan, FramesGoBetweenSocketsOnTheInterface) {
  NEED_VCAN();
  auto a = open_bus("socketcan:vcan0");
  auto b = open_bus("socketcan:vcan0");
  EXPECT_EQ(a->name(), "vcan0");
  ASSERT_TRUE(a->send(make_frame(0x605, {0x40, 0x00, 0x10, 0, 0, 0, 0, 0})));
  can_frame f{};
  ASSERT_TRUE(b->receive(f, microseconds(100000)));
  EXPECT_EQ(f.can_id, 0x605u);
  EXPECT_EQ(f.can_dlc, 8);
  EXPECT_EQ(f.data[2], 0x10);
  EXPECT_FALSE(a->receive(f, microseconds(20000)));  // not its own frame
  EXPECT_EQ(a->counters().sent, 1u);
  EXPECT_EQ(b->counters().received, 1u);
}

TEST(SocketCan, KernelFiltersApply) {
  NEED_VCAN();
  auto a = open_bus("socketcan:vcan0");
  auto b = open_bus("socketcan:vcan0");
  const std::array<can_filter, 1> tpdo1_of_node_3{{{0x183, CAN_SFF_MASK}}};
  b->set_filters(tpdo1_of_node_3);
  (void)a->send(make_frame(0x184, {1}));
  (void)a->send(make_frame(0x183, {2}));
  can_frame f{};
  ASSERT_TRUE(b->receive(f, microseconds(100000)));
  EXPECT_EQ(f.can_id, 0x183u);
  EXPECT_FALSE(b->receive(f, microseconds(20000)));
}

TEST(SocketCan, MissingInterfaceIsNamed) {
  NEED_VCAN();
  try {
    (void)open_bus("socketcan:nosuch7");
    FAIL();
  } catch (const CanBusError& e) {
    EXPECT_NE(std::string(e.what()).find("socketcan:nosuch7: no such CAN interface"),
              std::string::npos)
        << e.what();
  }
}

/// exo_drive_emu as a child process on vcan0.
class EmuProcess {
 public:
  explicit EmuProcess(std::vector<std::string> args) {
    const char* bin = std::getenv("EXO_DRIVE_EMU");
    if (!bin) return;
    args.insert(args.begin(), bin);
    pid_ = ::fork();
    if (pid_ == 0) {
      std::vector<char*> argv;
      argv.reserve(args.size() + 1);
      for (auto& s : args) argv.push_back(s.data());
      argv.push_back(nullptr);
      ::execv(bin, argv.data());
      ::_exit(127);
    }
  }
  ~EmuProcess() {
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      int st = 0;
      ::waitpid(pid_, &st, 0);
    }
  }
  [[nodiscard]] bool started() const { return pid_ > 0; }

 private:
  pid_t pid_ = -1;
};

AxisConfig axis() {
  AxisConfig a;
  a.joint = "right_knee_flex_ext";
  a.joint_index = 5;
  a.node = 3;
  a.rated_torque_nm = 0.22;
  a.heartbeat_ms = 50;
  a.profile = DriveProfileId::kEpos4;  // against the strict EPOS4 emulation
  return a;
}

/// The VM emulates its CPUs (no KVM): its processes stall for milliseconds now and then, so
/// the TPDO timeout here is 20 cycles instead of 3 (the detection of each fault in exact cycles
/// is hil/tests/master_test.cpp's, on a simulated clock).
MasterOptions vm_options() {
  MasterOptions o;
  o.pdo_timeout_cycles = 20;
  // and the drive's watch of the master 200 ms instead of 30 (its cycles stall as the master's)
  o.master_heartbeat_ms = 50;
  o.drive_watchdog_ms = 200;
  return o;
}

/// The master's cycle at 1 kHz on the wall clock.
template <class Pred>
int cycle_until(Cia402Master& m, double tau, Pred pred, int max) {
  auto next = Clock::now();
  for (int k = 0; k < max; ++k) {
    if (pred()) return k;
    next += milliseconds(1);
    std::this_thread::sleep_until(next);
    const auto now = Clock::now();
    m.receive(now);
    m.set_torque(0, tau);
    m.transmit(now);
  }
  return max + 1;
}

TEST(VcanMaster, BringsUpExoDriveEmuAndRunsCyclicTorque) {
  NEED_VCAN();
  EmuProcess emu({"--bus", "socketcan:vcan0", "--node", "3", "--rated-torque-nm", "0.22",
                  "--profile", "epos4"});
  if (!emu.started()) GTEST_SKIP() << "EXO_DRIVE_EMU is not set";
  std::this_thread::sleep_for(milliseconds(300));  // the emulator's start (its boot-up is missed)
  auto bus = open_bus("socketcan:vcan0");
  Cia402Master m({bus.get()}, {axis()}, vm_options());
  m.start(Clock::now());
  const int up = cycle_until(
      m, 0.0, [&] { return m.settled(); }, 3000);
  ASSERT_EQ(m.status(0).state, AxisState::kOperational) << m.status(0).detail.data();
  EXPECT_LT(up, 1000);
  EXPECT_STREQ(m.status(0).device_name.data(),
               "exo_drive_emu, strict epos4 emulation (Maxon EPOS4)");
  EXPECT_EQ(m.status(0).vendor_id, 0x000000FBu);
  (void)cycle_until(
      m, 12.0, [] { return false; }, 200);
  EXPECT_EQ(m.status(0).state, AxisState::kOperational) << m.status(0).detail.data();
  EXPECT_NEAR(m.status(0).tau_nm, 12.0, 0.07);
  (void)cycle_until(
      m, -30.0, [] { return false; }, 200);
  EXPECT_NEAR(m.status(0).tau_nm, -30.0, 0.07);
  std::printf(
      "vcan: bring-up in %d cycles; torque -30 Nm measured %.3f Nm; %d frames sent, %d "
      "received in the last cycle\n",
      up, m.status(0).tau_nm, m.frames_sent_last_cycle(), m.frames_received_last_cycle());
  // the clean exit: disabled, confirmed, the drive's watch disarmed, pre-operational
  m.shutdown(Clock::now());
  const int stop = cycle_until(
      m, 0.0, [&] { return m.stopped(); }, 2000);
  EXPECT_LT(stop, 2000);
  EXPECT_TRUE(m.status(0).unpowered);
}

TEST(VcanMaster, HeartbeatLossOfTheEmulatorIsDetected) {
  NEED_VCAN();
  EmuProcess emu({"--bus", "socketcan:vcan0", "--node", "3", "--rated-torque-nm", "0.22",
                  "--profile", "epos4", "--heartbeat-stop-after-s", "0.5"});
  if (!emu.started()) GTEST_SKIP() << "EXO_DRIVE_EMU is not set";
  std::this_thread::sleep_for(milliseconds(300));
  auto bus = open_bus("socketcan:vcan0");
  Cia402Master m({bus.get()}, {axis()}, vm_options());
  m.start(Clock::now());
  (void)cycle_until(
      m, 0.0, [&] { return m.settled(); }, 3000);
  ASSERT_EQ(m.status(0).state, AxisState::kOperational) << m.status(0).detail.data();
  (void)cycle_until(
      m, 10.0, [&] { return m.status(0).state == AxisState::kFault; }, 3000);
  ASSERT_EQ(m.status(0).state, AxisState::kFault);
  EXPECT_EQ(m.status(0).fault, AxisFault::kHeartbeatLost) << m.status(0).detail.data();
  // 1.5 x 50 ms after the last heartbeat; cycles on a loaded VM may run late, never early
  const std::uint64_t since = m.status(0).fault_cycle - m.status(0).last_heartbeat_cycle;
  EXPECT_GE(since, 60u);
  EXPECT_LE(since, 100u);
  EXPECT_EQ(m.status(0).tau_command_nm, 0.0);
  std::printf("vcan: heartbeat loss detected %llu cycles after the last heartbeat (%s)\n",
              static_cast<unsigned long long>(since), m.status(0).detail.data());
}

}  // namespace
}  // namespace exo::hil
