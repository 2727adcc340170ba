// hil/include/exo/hil/drive_emulator.hpp: a CiA 402 servo drive on any CanBus, the device side
// of exohil's CAN back-end (exo_drive_emu). A named test tool: never presented as a real drive.
// It has NMT with boot-up and a heartbeat producer, a heartbeat consumer watching the master, EMCY,
// SDO, four RPDOs and four TPDOs, the CiA 402 state machine in cyclic synchronous torque mode
// (0x6060 = 10), and the simulator's actuator model (exo::common::ActuatorModel) driving a locked
// output or a free inertia. Faults can be injected for testing the master's reactions.
//
// Strict (the default) it behaves as ../shared/DRIVES.md section 2 specifies for its profile
// (generic402, epos4, elmo, copley), like real hardware:
//   - objects the profile lacks abort 0x06020000 (EPOS4: no 0x6072; its 0x2001 is the u16 CAN
//     bit rate, so a string there aborts 0x06070010); 0x1018 reports the profile's vendor;
//   - PDO rules: mapping written only while the PDO is disabled (COB-ID bit 31) and sub 0 = 0
//     (else 0x06090030, Copley 0x06010000); no COB-ID change while valid; TPDOs need bit 30 (no
//     RTR); no PDO configuration in NMT operational (0x08000022); all four RPDOs and TPDOs enabled
//     from the factory, the TPDOs event-driven every 10 ms;
//   - units: 0x6076 computed from 0x3001 (EPOS4) or 0 until written (Elmo); 0x606C in rpm
//     (EPOS4) or 0.1 counts/s (Copley); a power-on position offset (seeded) and optionally an
//     inverted motor;
//   - EMCY 0x8110 right after boot-up (cleared 5 ms later); with 0x1006 set, EMCY 0x8100 and a
//     fault on a SYNC gap longer than 1.5 periods;
//   - 0x6061 follows 0x6060 after mode_delay_s, operation enabled follows the command after
//     enable_delay_s; statusword bit 12 only in operation enabled in CST;
//   - quick stop option 0x605A = 5..8 (6 by default) stays in quick stop active, energised; a
//     heartbeat fault (0x8130) can be reset only after an NMT reset communication; a fault whose
//     cause persists cannot be reset; NMT start is refused while 0x1001 has an error latched.
// Lenient (DriveParams::lenient, exo_drive_emu --lenient) is the forgiving drive exohil's master
// first met: 0x6072 and a string 0x2001, any PDO write accepted, instant transitions, no boot
// EMCY; kept only for tests that need it, named so.
#pragma once
#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "exo/common/actuator.hpp"
#include "exo/hil/canopen.hpp"
#include "exo/hil/drive_profile.hpp"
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
  DriveProfileId profile = DriveProfileId::kGeneric402;
  bool lenient = false;   ///< the forgiving drive (see above); only where a test needs it
  bool inverted = false;  ///< the motor mounted the other way: its positive turns the joint back
  /// the encoder's polarity against the torque's (0x607E bit 7 set wrong): the position and
  /// velocity it reports go the other way than its torque turns the motor
  bool encoder_inverted = false;
  /// 0x6064 at power-on (strict: a random offset from the seed when not given; lenient: 0)
  std::optional<std::int32_t> power_on_counts;
  double mode_delay_s = 0.05;    ///< strict: 0x6060 written -> 0x6061 shows it
  double enable_delay_s = 0.10;  ///< strict: enable operation -> operation enabled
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
  /// the drive's own quick stop, held (its quick-stop input): no way back to operation enabled
  double quick_stop_after_s = -1.0;
  double preop_after_s = -1.0;  ///< the drive goes NMT pre-operational by itself, still enabled
  bool fault_persists = false;  ///< the injected EMCY's fault cannot be reset (its cause stays)
  bool no_cst = false;          ///< 0x6502 without bit 9: no cyclic synchronous torque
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
  /// 0x6064 minus the joint's angle in counts: what the encoder read at the last power-on, less
  /// where the joint was then
  [[nodiscard]] std::int32_t power_on_counts() const noexcept { return offset_counts_; }
  /// a strict drive's voltage is on (ready to switch on .. quick stop active): it can hold torque
  [[nodiscard]] bool energised() const noexcept;
  /// EMCY frames sent, SDO aborts answered
  [[nodiscard]] std::uint64_t emcys() const noexcept { return emcys_; }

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
  void send_pdo_frame(int k, Clock::time_point now);
  [[nodiscard]] bool strict() const noexcept { return !p_.lenient; }
  /// strict PDO rules: 0 to accept, else the abort code
  [[nodiscard]] std::uint32_t pdo_cob_check(int k, bool tpdo, std::uint32_t v) const;
  [[nodiscard]] std::uint32_t pdo_map_check(int k, bool tpdo, std::uint8_t sub,
                                            std::uint32_t v) const;
  void emit_emcy(std::uint16_t code, std::uint8_t reg, Clock::time_point now);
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
  std::array<int, 4> tpdo_count_{};
  std::array<Clock::time_point, 4> tpdo_event_at_{};
  std::int32_t offset_counts_ = 0;
  double sign_ = 1.0;
  Clock::time_point boot_emcy_clear_at_{};
  bool boot_emcy_active_ = false;
  Clock::time_point last_sync_{};
  bool sync_seen_ = false;
  bool sync_fault_ = false;
  bool mode_pending_ = false;
  Clock::time_point mode_at_{};
  bool enable_pending_ = false;
  Clock::time_point enable_at_{};
  bool needs_comm_reset_ = false;  ///< a heartbeat fault: reset communication before a reset
  bool persistent_fault_ = false;
  bool quick_stop_done_ = false;
  bool preop_done_ = false;
  std::uint64_t emcys_ = 0;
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
