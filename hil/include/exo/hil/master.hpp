// hil/include/exo/hil/master.hpp: the CANopen master of exohil's CAN back-end. It brings CiA 402
// drives up the way their profile (drive_profile.hpp) needs: NMT reset communication, boot-up with
// timeout and retries, NMT pre-operational, SDO configuration (identity and CST support checked,
// option codes, mode, torque limit, rated torque checked or written, every PDO disabled, the two
// it uses re-mapped with their mapping read back, heartbeats), 0x6061 waited for, NMT start, then
// shutdown -> switch on -> enable operation until the statusword shows operation enabled, remote
// (bit 9) and the target followed (bit 12). Then the cycle: receive the TPDOs of the last SYNC,
// set torques, send each drive's RPDO and one SYNC per bus.
//
// Fault reactions (each puts the axis in kFault: from the cycle it is detected, its RPDO carries
// zero torque with the disable-voltage controlword, valid in every powered state including quick
// stop active; when no TPDO confirms the drive is unpowered within pdo_timeout_cycles, 0x6040 =
// 0x0000 goes by SDO, which a drive also takes in pre-operational, until 0x6041 confirms it; the
// axis is never re-enabled until reset() is called, which sends one fault reset by SDO):
//   fault            detected                                              within
//   kPdoTimeout      no TPDO1 for pdo_timeout_cycles SYNCs                 3 cycles (default)
//   kHeartbeatLost   no heartbeat for 1.5 x the drive's heartbeat time     1.5 x heartbeat_ms
//   kEmergency       in operation, an EMCY with the generic error bit set  1 cycle
//                    (EMCYs during bring-up and warnings are logged only)
//   kDriveFault      the statusword leaves operation enabled or stops      1 cycle
//                    following the target (bit 12), or shows a fault at bring-up
//   kRebooted        a boot-up frame during operation                      1 cycle
//   kBusOff          a bus-off error frame on the axis's bus               1 cycle
//   kSdoTimeout      a configuration transfer unanswered 3 times          3 x sdo_timeout
//   kSdoAbort, kBootTimeout, kEnableTimeout, kWrongDevice, kConfigMismatch, kWrongMode: bring-up
//   kPositionLimit   the calibrated position outside the joint map's limits  1 cycle
// The drive watches the master too: its heartbeat every master_heartbeat_ms (10), and the drive's
// consumer (0x1016) faults it after drive_watchdog_ms (30) without one, with 0x6007 = 1 and 0x605E
// = 0 (torque off). shutdown() disables every drive, confirms it, and disarms that watch before
// NMT pre-operational, so a clean exit leaves no drive powered and none faulted.
// No allocation and no blocking after construction: the cycle only polls the buses.
#pragma once
#include <array>
#include <atomic>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "exo/hil/can_bus.hpp"
#include "exo/hil/canopen.hpp"
#include "exo/hil/drive_profile.hpp"
#include "exo/hil/sdo.hpp"

namespace exo::hil {

struct AxisConfig {
  std::string joint;                        ///< e.g. right_knee_flex_ext
  int joint_index = -1;                     ///< in the controller's joint order
  std::size_t bus = 0;                      ///< index into the master's buses
  std::uint8_t node = 1;                    ///< CANopen node id, 1..127
  double gear_ratio = 280.8;                ///< motor turns per joint turn
  double torque_constant_nm_per_a = 0.018;  ///< motor side
  double rated_torque_nm = 0.2;             ///< motor side; must match the drive's 0x6076
  double encoder_counts_per_rev = 4096.0;   ///< position increments per motor revolution
  double max_torque_nm = 60.0;              ///< at the joint: commands are clamped to it
  double min_position_rad = -std::numeric_limits<double>::infinity();
  double max_position_rad = std::numeric_limits<double>::infinity();
  std::uint16_t heartbeat_ms = 100;  ///< the drive's producer heartbeat time (0x1017)
  bool velocity_pdo = false;  ///< velocity actual in TPDO2; else differentiated from position
  DriveProfileId profile = DriveProfileId::kGeneric402;
  /// +1, or -1 where the drive's positive torque turns the joint the negative way
  int direction = 1;
  /// joint angle = direction x the drive's angle (0x6064 at the joint) + this
  double position_offset_rad = 0.0;
  /// homing: the first position the drive reports is this joint angle (the power-on pose, e.g.
  /// the exoskeleton standing straight in its frame); position_offset_rad is then computed
  bool home_at_power_on = false;
  double home_position_rad = 0.0;
  /// position increments per second of one unit of 0x606C; 0: the profile's unit
  double velocity_counts_per_unit = 0.0;
  /// writes 0x1006 = the cycle period, arming the drive's SYNC watchdog; else 0x1006 = 0
  bool sync_watchdog = false;
};

struct MasterOptions {
  double rate_hz = 1000.0;
  std::uint8_t master_node = 0x7F;  ///< node id of the master's own heartbeat
  std::uint16_t master_heartbeat_ms = 10;
  /// the drives' heartbeat consumer time (0x1016): a drive faults itself (0x6007) this long after
  /// the master's last heartbeat; 0: not watched
  std::uint16_t drive_watchdog_ms = 30;
  /// 0: each drive profile's own
  std::chrono::milliseconds boot_timeout{0};
  int boot_tries = 3;
  std::chrono::milliseconds sdo_timeout{100};
  std::chrono::milliseconds enable_timeout{0};  ///< 0: the profile's
  std::chrono::milliseconds mode_timeout{0};    ///< 0: the profile's
  std::chrono::milliseconds stop_timeout{500};  ///< shutdown(): the drives' confirmation
  int pdo_timeout_cycles = 3;
};

enum class AxisState : std::uint8_t {
  kIdle,
  kBooting,
  kConfiguring,
  kStarting,
  kEnabling,
  kOperational,
  kFault,
  kStopping  ///< shutdown(): disabling, confirming, disarming the drive's watch
};
inline constexpr int kAxisStates = 8;
enum class AxisFault : std::uint8_t {
  kNone,
  kBootTimeout,
  kWrongDevice,
  kConfigMismatch,
  kSdoTimeout,
  kSdoAbort,
  kEnableTimeout,
  kPdoTimeout,
  kHeartbeatLost,
  kEmergency,
  kDriveFault,
  kRebooted,
  kBusOff,
  kPositionLimit,
  kWrongMode  ///< no CST (0x6502 bit 9), 0x6061 never 10, or the target ignored (bit 12)
};
inline constexpr int kAxisFaults = 15;
[[nodiscard]] const char* to_string(AxisState s) noexcept;
[[nodiscard]] const char* to_string(AxisFault f) noexcept;

struct AxisStatus {
  AxisState state = AxisState::kIdle;
  AxisFault fault = AxisFault::kNone;
  std::array<char, 160> detail{};  ///< what happened, for the log
  std::uint64_t fault_cycle = 0;   ///< the cycle the fault was detected in
  std::uint16_t statusword = 0;
  std::uint16_t emcy_code = 0;
  canopen::NmtState nmt = canopen::NmtState::kBootUp;
  // feedback of the last TPDO, at the joint
  double q_rad = 0.0;
  double qdot_radps = 0.0;
  double tau_nm = 0.0;
  double current_a = 0.0;            ///< motor current the torque implies
  std::uint64_t feedback_cycle = 0;  ///< the cycle the last TPDO1 arrived in
  std::uint64_t last_heartbeat_cycle = 0;
  double tau_command_nm = 0.0;  ///< what the last RPDO asked for
  std::uint64_t boots = 0;      ///< boot-up frames seen
  std::array<char, 64> device_name{};
  std::uint32_t vendor_id = 0;         ///< 0x1018:01
  double rated_torque_drive_nm = 0.0;  ///< 0x6076 as the drive has it: the unit of 0x6071/0x6077
  double position_offset_rad = 0.0;    ///< in use (the joint map's, or found by homing)
  std::uint64_t emcys = 0;             ///< EMCY frames seen (logged or acted on)
  /// after a fault or a shutdown: the drive confirmed unpowered (switch on disabled, not ready,
  /// fault) by a TPDO or by an SDO read of 0x6041
  bool unpowered = false;
  bool disabled_by_sdo = false;  ///< the confirmation needed the SDO fallback
};

/// Something the log should say; the master keeps the last ones in a ring that another thread
/// reads (next_event), so the cycle never writes to a terminal or a file.
struct MasterEvent {
  std::uint64_t cycle = 0;
  std::array<char, 200> text{};
};

/// Bits per cycle on one bus, and what would fit (see ../shared/CANOPEN.md, "Bus budget").
struct BusLoad {
  int drives = 0;
  double rate_hz = 0.0;
  double bitrate_bps = 0.0;
  double frames_per_cycle = 0.0;
  double bits_nominal = 0.0;  ///< per cycle, without stuff bits
  double bits_worst = 0.0;    ///< per cycle, with worst-case bit stuffing
  double load_nominal = 0.0;  ///< fraction of the cycle's bit time
  double load_worst = 0.0;
  int max_drives = 0;        ///< like these, at this rate, under the limit (worst case)
  double max_rate_hz = 0.0;  ///< for these drives, under the limit (worst case)
};
/// The load of these drives on one bus: per cycle one SYNC, per drive an RPDO (4 bytes), TPDO1
/// (8 bytes) and TPDO2 (4 bytes) when it carries the velocity, plus the heartbeats averaged over
/// the cycle.
[[nodiscard]] BusLoad bus_load(const std::vector<const AxisConfig*>& drives, double rate_hz,
                               double bitrate_bps, std::uint16_t master_heartbeat_ms,
                               double limit = 0.8);

/// The seam between exo_controller's CAN back-end and a drive protocol (drive_backend.hpp lists
/// the protocols that would fit; Cia402Master is the one built).
class DriveBackend {
 public:
  virtual ~DriveBackend() = default;
  /// Starts the bring-up of every axis.
  virtual void start(Clock::time_point now) noexcept = 0;
  /// The cycle: take the drives' frames and supervise, set each axis's torque at the joint,
  /// send the commands (and whatever the protocol sends each cycle).
  virtual void receive(Clock::time_point now) noexcept = 0;
  virtual void set_torque(std::size_t axis, double tau_nm) noexcept = 0;
  virtual void transmit(Clock::time_point now) noexcept = 0;
  /// Brings the faulted axes up again (the explicit request a fault needs).
  virtual void reset(Clock::time_point now) noexcept = 0;
  /// Starts the clean stop; the cycle goes on until stopped().
  virtual void shutdown(Clock::time_point now) noexcept = 0;
  [[nodiscard]] virtual bool stopped() const noexcept = 0;

  [[nodiscard]] virtual std::size_t size() const noexcept = 0;
  [[nodiscard]] virtual const AxisStatus& status(std::size_t i) const noexcept = 0;
  [[nodiscard]] virtual const AxisConfig& config(std::size_t i) const noexcept = 0;
  [[nodiscard]] virtual std::uint64_t cycle() const noexcept = 0;
  /// The oldest log event not read yet, from one reader thread.
  virtual bool next_event(MasterEvent& e) noexcept = 0;
};

class Cia402Master final : public DriveBackend {
 public:
  Cia402Master(std::vector<CanBus*> buses, std::vector<AxisConfig> axes, MasterOptions options);

  /// Starts the bring-up of every axis.
  void start(Clock::time_point now) noexcept override;
  /// Takes every frame the buses hold, then supervises each axis (timeouts, bring-up steps).
  void receive(Clock::time_point now) noexcept override;
  /// The torque for an axis at the joint (clamped to its limit; zero unless it is operational).
  void set_torque(std::size_t axis, double tau_nm) noexcept override;
  /// Sends each started axis's RPDO, one SYNC per bus and the master's heartbeat; ends the cycle.
  void transmit(Clock::time_point now) noexcept override;
  /// Explicit reset: every faulted axis is brought up again (its drive fault reset on the way).
  void reset(Clock::time_point now) noexcept override;
  /// At the end of a run: every started drive gets zero torque and disable voltage; once its
  /// statusword confirms it is unpowered (by TPDO, else by SDO), its heartbeat consumer is
  /// disarmed (0x1016:01 = 0) and it goes NMT pre-operational; then the axis is idle. The cycle
  /// (receive, transmit) goes on until stopped(); an unconfirmed drive keeps its watch armed and
  /// goes pre-operational after stop_timeout.
  void shutdown(Clock::time_point now) noexcept override;
  [[nodiscard]] bool stopped() const noexcept override;

  [[nodiscard]] std::size_t size() const noexcept override { return axes_.size(); }
  [[nodiscard]] const AxisStatus& status(std::size_t i) const noexcept override {
    return axes_[i].s;
  }
  [[nodiscard]] const AxisConfig& config(std::size_t i) const noexcept override {
    return axes_[i].c;
  }
  [[nodiscard]] bool all_operational() const noexcept;
  /// every axis operational or faulted (bring-up over)
  [[nodiscard]] bool settled() const noexcept;
  [[nodiscard]] std::uint64_t cycle() const noexcept override { return cycle_; }
  [[nodiscard]] int frames_sent_last_cycle() const noexcept { return sent_last_; }
  [[nodiscard]] int frames_received_last_cycle() const noexcept { return received_last_; }
  /// The oldest event not read yet; false when there is none. From one reader thread.
  bool next_event(MasterEvent& e) noexcept override;
  [[nodiscard]] std::uint64_t events_lost() const noexcept { return events_lost_.load(); }

 private:
  struct Step {
    bool upload = false;
    std::uint16_t index = 0;
    std::uint8_t sub = 0;
    std::uint32_t value = 0;  ///< a download's value; an upload's expected value (kExpect)
    std::uint8_t bytes = 0;   ///< download size
    enum class Check : std::uint8_t {
      kNone,
      kDeviceType,        ///< 0x1000: profile 402
      kVendor,            ///< 0x1018:01: the profile's vendor
      kDeviceName,        ///< 0x1008: kept for the log
      kModes,             ///< 0x6502: bit 9, cyclic synchronous torque
      kFaultCheck,        ///< 0x6041: in fault? (then the next kIfFault steps, on request)
      kIfFault,           ///< done only when kFaultCheck found a fault
      kIfFaultOrPowered,  ///< done when kFaultCheck found a fault or a powered drive
      kFaultPersists,     ///< 0x6041 after the one fault reset (only when kFaultCheck found one)
      kRatedTorque,       ///< 0x6076: within the profile's tolerance of the joint map's
      kRmwBase,           ///< an upload whose value the next kRmw downloads modify
      kRmw,               ///< download (base & keep) | value
      kExpect,            ///< an upload that must read back value (a PDO mapping)
      kModeDisplay,       ///< 0x6061: 10, waited for up to the mode timeout
      kErrorRegister,     ///< 0x1001 before NMT start: logged when an error is latched
    };
    Check check = Check::kNone;
    bool optional = false;   ///< an abort skips the step (logged); a timeout is retried
    std::uint32_t keep = 0;  ///< kRmw: the bits of the base kept
  };
  struct Axis {
    AxisConfig c;
    const DriveProfile* p = nullptr;
    AxisStatus s;
    SdoClient sdo;
    std::vector<Step> steps;
    std::size_t step = 0;
    int tries = 0;
    int sdo_tries = 0;
    Clock::time_point deadline{};
    Clock::time_point mode_deadline{};
    Clock::time_point last_heartbeat{};
    std::int16_t target_pm = 0;
    bool have_feedback = false;
    std::int32_t last_position = 0;
    bool fresh_tpdo = false;
    bool started = false;   ///< NMT start sent since the last reset: the drive takes PDOs
    int boot_restarts = 0;  ///< boot-up frames that restarted the configuration
    std::uint32_t rmw_base = 0;
    bool rmw_valid = false;
    bool fault_at_bringup = false;  ///< kFaultCheck found the drive in fault
    bool reset_requested = false;   ///< reset(): one fault reset allowed in this bring-up
    bool homed = false;
    bool homing_lost = false;         ///< a reboot since the homing: the position is lost
    bool rehome_on_reset = false;     ///< the next reset() homes again (the joint is at home)
    bool powered_at_bringup = false;  ///< kFaultCheck found the drive powered: disabled first
    Clock::time_point persist_deadline{};
    // after a fault, and in kStopping: the confirmation that the drive is unpowered
    std::uint64_t safe_since_cycle = 0;  ///< the cycle the reaction began
    bool sdo_fallback = false;           ///< 0x6040 by SDO under way
    bool sdo_fallback_noted = false;
    int stop_phase = 0;  ///< kStopping: 0 disable, 1 disarm the watch, 2 done
    Clock::time_point stop_deadline{};
  };
  void handle(std::size_t bus, const can_frame& f, Clock::time_point now) noexcept;
  void supervise(Axis& a, Clock::time_point now) noexcept;
  void configure(Axis& a, Clock::time_point now) noexcept;
  void begin_boot(Axis& a, Clock::time_point now) noexcept;
  void next_step(Axis& a, Clock::time_point now) noexcept;
  void start_nmt(Axis& a, Clock::time_point now) noexcept;
  /// kFault and kStopping: drive the axis to unpowered, by PDO, else by SDO
  void make_safe(Axis& a, Clock::time_point now) noexcept;
  void stopping(Axis& a, Clock::time_point now) noexcept;
  void fault(Axis& a, AxisFault f, const char* fmt, ...) noexcept
      __attribute__((format(printf, 4, 5)));
  void event(const char* fmt, ...) noexcept __attribute__((format(printf, 2, 3)));
  [[nodiscard]] std::chrono::milliseconds boot_timeout(const Axis& a) const noexcept;
  [[nodiscard]] std::chrono::milliseconds enable_timeout(const Axis& a) const noexcept;
  [[nodiscard]] std::chrono::milliseconds mode_timeout(const Axis& a) const noexcept;
  [[nodiscard]] static canopen::DriveScale scale(const Axis& a) noexcept;
  static constexpr int kSdoTries = 3;  ///< a configuration transfer that times out is repeated
  static std::vector<Step> configuration(const AxisConfig& c, const MasterOptions& o);

  std::vector<CanBus*> buses_;
  std::vector<Axis> axes_;
  MasterOptions o_;
  std::uint64_t cycle_ = 0;
  std::chrono::microseconds period_{1000};
  Clock::time_point next_master_heartbeat_{};
  int sent_ = 0, received_ = 0, sent_last_ = 0, received_last_ = 0;
  std::array<MasterEvent, 256> events_{};
  std::atomic<std::size_t> ev_head_{0}, ev_tail_{0};
  std::atomic<std::uint64_t> events_lost_{0};
};

}  // namespace exo::hil
