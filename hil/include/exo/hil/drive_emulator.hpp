// hil/include/exo/hil/drive_emulator.hpp: a CiA 402 servo drive on any CanBus, the device side
// of exohil's CAN back-end (exo_drive_emu). It has the object dictionary a CSP/CST drive of the
// Faulhaber MC 5004 class has for the objects exohil uses, NMT with boot-up and a heartbeat
// producer, a heartbeat consumer watching the master, EMCY, configurable PDOs, the CiA 402 state
// machine in cyclic synchronous torque mode (0x6060 = 10), and the simulator's actuator model
// (exo::common::ActuatorModel) driving a locked output or a free inertia. Faults can be injected
// for testing the master's reactions. A named test tool: never presented as a real drive.
//
// Object dictionary (index:sub, type, access, default):
//   1000:00 u32 ro 0x00020192 device type (CiA 402 servo)   1001:00 u8 ro error register
//   1006:00 u32 rw 1000 communication cycle period, us      1008:00 str ro device name
//   1016:01 u32 rw 0 consumer heartbeat (node << 16 | ms)    1017:00 u16 rw 0 producer heartbeat,
//   ms 1400:01 u32 rw 0x200+n RPDO1 COB-ID  1400:02 u8 rw 1 transmission type (1-240 sync, 254/255)
//   1600:00-02 RPDO1 mapping (default 0x60400010 controlword, 0x60710010 target torque)
//   1800:01 u32 rw 0x180+n TPDO1 COB-ID  1800:02 u8 rw 1 (every SYNC)
//   1801:01 u32 rw 0x80000280+n TPDO2 (off until configured) 1801:02 u8 rw 1
//   1A00:00-04 TPDO1 mapping (default statusword, torque actual); 1A01:00-04 TPDO2 mapping
//   2001:00 str rw joint name (exohil)
//   603F:00 u16 ro error code   6007:00 i16 rw 1 abort connection option (0 none, 1 fault,
//   2 disable voltage, 3 quick stop)
//   6040:00 u16 rw controlword  6041:00 u16 ro statusword  6060:00 i8 rw 0 modes of operation
//   (only 10, cyclic synchronous torque, is accepted)  6061:00 i8 ro modes display
//   6064:00 i32 ro position actual, motor increments   606C:00 i32 ro velocity actual, increments/s
//   6071:00 i16 rw target torque, per mille of 6076     6072:00 u16 rw 1000 max torque, per mille
//   6076:00 u32 ro motor rated torque, mNm             6077:00 i16 ro torque actual, per mille
#pragma once
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "exo/common/actuator.hpp"
#include "exo/hil/canopen.hpp"
#include "exo/hil/master.hpp"
#include "exo/hil/sdo.hpp"

namespace exo::hil {

struct DriveParams {
  std::uint8_t node = 1;
  std::string joint = "right_knee_flex_ext";
  double gear_ratio = 280.8;                ///< motor turns per joint turn (108:1 x 2.6:1 cable)
  double rated_torque_nm = 0.2;             ///< motor side (object 0x6076, in mNm on the bus)
  double torque_constant_nm_per_a = 0.018;  ///< motor side
  double encoder_counts_per_rev = 4096.0;   ///< increments per motor revolution
  common::ActuatorLimits actuator{60.0, 6.0, 0.001, 0.5, 0.2};  ///< at the joint
  double reflected_inertia_kg_m2 = 0.32;                        ///< at the joint
  double load_inertia_kg_m2 = 0.0;  ///< 0: the output is locked (torque bench)
};

/// The drive a joint map's axis describes (node, gear, torque constant, rated torque, encoder,
/// torque limit), with a free load inertia at its output (0: locked).
[[nodiscard]] DriveParams drive_params(const AxisConfig& axis, double load_inertia_kg_m2 = 0.0);

/// Faults to inject; times count from the first entry into operation enabled.
struct DriveFaults {
  double boot_delay_s = 0.0;          ///< each boot-up frame this late after power-on / reset
  bool no_bootup = false;             ///< never send a boot-up frame (nor anything else)
  std::uint16_t sdo_abort_index = 0;  ///< SDO access to this object is aborted...
  std::uint32_t sdo_abort_code = canopen::kAbortGeneral;  ///< ...with this code
  std::uint16_t sdo_silent_index = 0;  ///< SDO requests for this object get no answer
  double heartbeat_stop_after_s = -1.0;
  double emcy_after_s = -1.0;
  std::uint16_t emcy_code = 0x2310;  ///< continuous over-current
  double power_cycle_after_s = -1.0;
  double power_off_s = 0.2;  ///< silent this long before booting again
  double drop_share = 0.0;   ///< of the frames the drive sends
  double delay_share = 0.0;  ///< of the frames the drive sends: one cycle late, after newer ones
  std::uint64_t seed = 1;
};

class DriveEmulator {
 public:
  DriveEmulator(CanBus& bus, DriveParams params, DriveFaults faults, Clock::time_point now);

  /// Handles the frames on the bus now and the drive's timers.
  void poll(Clock::time_point now);
  /// Handles one frame (poll() does this for each it receives).
  void handle(const can_frame& f, Clock::time_point now);
  /// Timers: boot-up, heartbeat, consumer heartbeat, injected faults, delayed frames.
  void tick(Clock::time_point now);

  [[nodiscard]] canopen::DriveState state() const noexcept { return state_; }
  [[nodiscard]] canopen::NmtState nmt() const noexcept { return nmt_; }
  [[nodiscard]] bool powered() const noexcept { return powered_; }
  /// the torque at the joint output now (what a torque sensor there reads)
  [[nodiscard]] double joint_torque_nm() const noexcept { return joint_torque_; }
  [[nodiscard]] double joint_position_rad() const noexcept { return q_; }
  [[nodiscard]] double joint_velocity_radps() const noexcept { return v_; }
  [[nodiscard]] std::uint64_t syncs() const noexcept { return syncs_; }
  [[nodiscard]] std::uint64_t boots() const noexcept { return boots_; }
  [[nodiscard]] std::uint64_t dropped() const noexcept { return dropped_; }
  [[nodiscard]] std::uint64_t delayed() const noexcept { return delayed_; }
  [[nodiscard]] const ObjectDictionary& od() const noexcept { return od_; }
  [[nodiscard]] const DriveParams& params() const noexcept { return p_; }

 private:
  void power_on(Clock::time_point now);
  void build_od();
  void reset_communication(Clock::time_point now);
  /// NMT initialisation: silent, the boot-up frame due after the injected delay
  void initialise_communication(Clock::time_point now);
  void apply_controlword(std::uint16_t cw);
  void enter_fault(std::uint16_t code, std::uint8_t reg_bits);
  void on_sync(Clock::time_point now);
  void step_motor(double dt);
  void send(const can_frame& f, Clock::time_point now);
  void send_tpdo(int k, Clock::time_point now);
  void update_status();
  void store_rpdo(const can_frame& f);
  void apply_rpdo();

  CanBus& bus_;
  DriveParams p_;
  DriveFaults faults_;
  ObjectDictionary od_;
  SdoServer sdo_;
  common::ActuatorModel actuator_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> u_{0.0, 1.0};

  bool powered_ = true;
  Clock::time_point boot_at_{};
  canopen::NmtState nmt_ = canopen::NmtState::kBootUp;  ///< kBootUp: initialising, silent
  canopen::DriveState state_ = canopen::DriveState::kSwitchOnDisabled;
  std::uint16_t last_cw_ = 0;
  Clock::time_point next_heartbeat_{};
  Clock::time_point master_seen_{};
  bool master_watched_ = false;
  bool enabled_once_ = false;
  Clock::time_point enabled_at_{};
  bool heartbeat_stopped_ = false;
  bool emcy_done_ = false;
  bool power_cycle_done_ = false;
  std::array<std::uint8_t, 8> rpdo_{};
  std::uint8_t rpdo_len_ = 0;
  bool rpdo_pending_ = false;
  std::array<int, 2> tpdo_count_{};
  struct Held {
    can_frame f{};
    Clock::time_point at{};
  };
  std::vector<Held> held_;
  can_frame pending_emcy_{};
  bool emcy_pending_ = false;
  Clock::time_point last_now_{};
  Clock::time_point quick_stop_at_{};

  double q_ = 0.0;
  double v_ = 0.0;
  double joint_torque_ = 0.0;
  double command_nm_ = 0.0;
  std::uint64_t syncs_ = 0;
  std::uint64_t boots_ = 0;
  std::uint64_t dropped_ = 0;
  std::uint64_t delayed_ = 0;
};

}  // namespace exo::hil
