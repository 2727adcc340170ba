// hil/include/exo/hil/master.hpp: the CANopen master of exohil's CAN back-end. It brings CiA 402
// drives up (NMT reset communication, boot-up with timeout and retries, SDO configuration of the
// mode and PDOs, NMT start, shutdown -> switch on -> enable operation), then runs the cycle:
// receive the TPDOs of the last SYNC, set torques, send each drive's RPDO and one SYNC per bus.
//
// Fault reactions (each puts the axis in kFault: from the cycle it is detected, its RPDO carries
// zero torque with the shutdown controlword and the back-end gives the joint zero torque; it is
// never re-enabled until reset() is called):
//   fault            detected                                              within
//   kPdoTimeout      no TPDO1 for pdo_timeout_cycles SYNCs                 3 cycles (default)
//   kHeartbeatLost   no heartbeat for 1.5 x the drive's heartbeat time     1.5 x heartbeat_ms
//   kEmergency       an EMCY frame with a non-zero error code              1 cycle
//   kDriveFault      the statusword leaves operation enabled               1 cycle
//   kRebooted        a boot-up frame during operation                      1 cycle
//   kBusOff          a bus-off error frame on the axis's bus               1 cycle
//   kSdoTimeout      a configuration transfer unanswered 3 times          3 x sdo_timeout
//   kSdoAbort, kBootTimeout, kEnableTimeout, kWrongDevice, kConfigMismatch: bring-up
//   kPositionLimit   the drive's position outside the joint map's limits   1 cycle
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
};

struct MasterOptions {
  double rate_hz = 1000.0;
  std::uint8_t master_node = 0x7F;  ///< node id of the master's own heartbeat
  std::uint16_t master_heartbeat_ms = 100;
  std::chrono::milliseconds boot_timeout{1000};
  int boot_tries = 3;
  std::chrono::milliseconds sdo_timeout{100};
  std::chrono::milliseconds enable_timeout{500};
  int pdo_timeout_cycles = 3;
};

enum class AxisState : std::uint8_t {
  kIdle,
  kBooting,
  kConfiguring,
  kStarting,
  kEnabling,
  kOperational,
  kFault
};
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
  kPositionLimit
};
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

class Cia402Master {
 public:
  Cia402Master(std::vector<CanBus*> buses, std::vector<AxisConfig> axes, MasterOptions options);

  /// Starts the bring-up of every axis.
  void start(Clock::time_point now) noexcept;
  /// Takes every frame the buses hold, then supervises each axis (timeouts, bring-up steps).
  void receive(Clock::time_point now) noexcept;
  /// The torque for an axis at the joint (clamped to its limit; zero unless it is operational).
  void set_torque(std::size_t axis, double tau_nm) noexcept;
  /// Sends each started axis's RPDO, one SYNC per bus and the master's heartbeat; ends the cycle.
  void transmit(Clock::time_point now) noexcept;
  /// Explicit reset: every faulted axis is brought up again (its drive fault reset on the way).
  void reset(Clock::time_point now) noexcept;
  /// At the end of a run: quick stop (zero torque) on every started drive, one last SYNC, then
  /// NMT pre-operational (no more PDOs); the axes go idle.
  void shutdown(Clock::time_point now) noexcept;

  [[nodiscard]] std::size_t size() const noexcept { return axes_.size(); }
  [[nodiscard]] const AxisStatus& status(std::size_t i) const noexcept { return axes_[i].s; }
  [[nodiscard]] const AxisConfig& config(std::size_t i) const noexcept { return axes_[i].c; }
  [[nodiscard]] bool all_operational() const noexcept;
  /// every axis operational or faulted (bring-up over)
  [[nodiscard]] bool settled() const noexcept;
  [[nodiscard]] std::uint64_t cycle() const noexcept { return cycle_; }
  [[nodiscard]] int frames_sent_last_cycle() const noexcept { return sent_last_; }
  [[nodiscard]] int frames_received_last_cycle() const noexcept { return received_last_; }
  /// The oldest event not read yet; false when there is none. From one reader thread.
  bool next_event(MasterEvent& e) noexcept;
  [[nodiscard]] std::uint64_t events_lost() const noexcept { return events_lost_.load(); }

 private:
  struct Step {
    bool upload = false;
    std::uint16_t index = 0;
    std::uint8_t sub = 0;
    std::uint32_t value = 0;
    std::uint8_t bytes = 0;  ///< download size; 0 with text
    enum class Check : std::uint8_t { kNone, kDeviceType, kRatedTorque, kDeviceName, kOptional };
    Check check = Check::kNone;
    std::string text;  ///< a segmented download's data
  };
  struct Axis {
    AxisConfig c;
    AxisStatus s;
    SdoClient sdo;
    std::vector<Step> steps;
    std::size_t step = 0;
    int tries = 0;
    int sdo_tries = 0;
    Clock::time_point deadline{};
    Clock::time_point last_heartbeat{};
    std::int16_t target_pm = 0;
    bool have_feedback = false;
    std::int32_t last_position = 0;
    bool fresh_tpdo = false;
    bool sent_reset_edge = false;
    bool started = false;   ///< NMT start sent since the last reset: the drive takes PDOs
    int boot_restarts = 0;  ///< boot-up frames that restarted the configuration
    bool reset_noted = false;
  };
  void handle(std::size_t bus, const can_frame& f, Clock::time_point now) noexcept;
  void supervise(Axis& a, Clock::time_point now) noexcept;
  void begin_boot(Axis& a, Clock::time_point now) noexcept;
  void next_step(Axis& a, Clock::time_point now) noexcept;
  void fault(Axis& a, AxisFault f, const char* fmt, ...) noexcept
      __attribute__((format(printf, 4, 5)));
  void event(const char* fmt, ...) noexcept __attribute__((format(printf, 2, 3)));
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
