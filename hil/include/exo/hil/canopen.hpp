// hil/include/exo/hil/canopen.hpp: the CiA 301 / CiA 402 vocabulary both ends share: COB-IDs,
// NMT, SDO command bytes and abort codes, the drive state machine's controlword and statusword,
// PDO mapping entries, and the bus budget. Facts from ../shared/CANOPEN.md.
#pragma once
#include <cstdint>
#include <string>

#include "exo/hil/can_bus.hpp"

namespace exo::hil::canopen {

// --- identifiers (11 bit, node id n = 1..127)
inline constexpr canid_t kNmt = 0x000;
inline constexpr canid_t kSync = 0x080;
inline constexpr canid_t kEmcyBase = 0x080;
inline constexpr canid_t kTpdo1 = 0x180, kTpdo2 = 0x280;
inline constexpr canid_t kRpdo1 = 0x200;
inline constexpr canid_t kSdoTx = 0x580;  ///< server (drive) -> client
inline constexpr canid_t kSdoRx = 0x600;  ///< client -> server (drive)
inline constexpr canid_t kHeartbeat = 0x700;
/// the function code part of a COB-ID (its top four bits)
[[nodiscard]] constexpr canid_t function(canid_t id) noexcept { return id & 0x780; }
[[nodiscard]] constexpr std::uint8_t node_of(canid_t id) noexcept { return id & 0x7F; }

// --- NMT
enum class NmtCommand : std::uint8_t {
  kStart = 0x01,
  kStop = 0x02,
  kPreOperational = 0x80,
  kResetNode = 0x81,
  kResetCommunication = 0x82
};
enum class NmtState : std::uint8_t {
  kBootUp = 0x00,
  kStopped = 0x04,
  kOperational = 0x05,
  kPreOperational = 0x7F
};
[[nodiscard]] const char* to_string(NmtState s) noexcept;
[[nodiscard]] can_frame nmt(NmtCommand c, std::uint8_t node) noexcept;
[[nodiscard]] can_frame heartbeat(std::uint8_t node, NmtState s) noexcept;
[[nodiscard]] can_frame sync() noexcept;
[[nodiscard]] can_frame emcy(std::uint8_t node, std::uint16_t code,
                             std::uint8_t error_register) noexcept;

// --- SDO
inline constexpr std::uint32_t kAbortToggle = 0x05030000;
inline constexpr std::uint32_t kAbortTimeout = 0x05040000;
inline constexpr std::uint32_t kAbortCommand = 0x05040001;
inline constexpr std::uint32_t kAbortReadOnly = 0x06010002;
inline constexpr std::uint32_t kAbortWriteOnly = 0x06010001;
inline constexpr std::uint32_t kAbortNoObject = 0x06020000;
inline constexpr std::uint32_t kAbortLength = 0x06070010;
inline constexpr std::uint32_t kAbortNoSubindex = 0x06090011;
inline constexpr std::uint32_t kAbortValueRange = 0x06090030;
inline constexpr std::uint32_t kAbortGeneral = 0x08000000;
inline constexpr std::uint32_t kAbortDeviceState = 0x08000022;
/// What an abort code means (CiA 301 table 22), e.g. "object does not exist".
[[nodiscard]] const char* abort_text(std::uint32_t code) noexcept;
/// "0x06020000 (object does not exist)"
[[nodiscard]] std::string describe_abort(std::uint32_t code);

// --- little-endian fields
inline void put_u16(std::uint8_t* p, std::uint16_t v) noexcept {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
inline void put_u32(std::uint8_t* p, std::uint32_t v) noexcept {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
[[nodiscard]] inline std::uint16_t get_u16(const std::uint8_t* p) noexcept {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
[[nodiscard]] inline std::uint32_t get_u32(const std::uint8_t* p) noexcept {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

/// A PDO mapping entry: (index << 16) | (subindex << 8) | bit length, e.g. 0x60400010.
[[nodiscard]] constexpr std::uint32_t mapping(std::uint16_t index, std::uint8_t sub,
                                              std::uint8_t bits) noexcept {
  return (static_cast<std::uint32_t>(index) << 16) | (static_cast<std::uint32_t>(sub) << 8) | bits;
}
inline constexpr std::uint32_t kCobIdInvalid = 0x80000000;  ///< bit 31 of a PDO's COB-ID: off

// --- objects
inline constexpr std::uint16_t kDeviceType = 0x1000;
inline constexpr std::uint16_t kErrorRegister = 0x1001;
inline constexpr std::uint16_t kCyclePeriod = 0x1006;
inline constexpr std::uint16_t kDeviceName = 0x1008;
inline constexpr std::uint16_t kConsumerHeartbeat = 0x1016;
inline constexpr std::uint16_t kProducerHeartbeat = 0x1017;
inline constexpr std::uint16_t kRpdoComm = 0x1400, kRpdoMap = 0x1600;
inline constexpr std::uint16_t kTpdoComm = 0x1800, kTpdoMap = 0x1A00;
inline constexpr std::uint16_t kJointName = 0x2001;  ///< exohil: the joint the drive moves
inline constexpr std::uint16_t kAbortConnection = 0x6007;
inline constexpr std::uint16_t kControlword = 0x6040;
inline constexpr std::uint16_t kStatusword = 0x6041;
inline constexpr std::uint16_t kModesOfOperation = 0x6060;
inline constexpr std::uint16_t kModesDisplay = 0x6061;
inline constexpr std::uint16_t kPositionActual = 0x6064;
inline constexpr std::uint16_t kVelocityActual = 0x606C;
inline constexpr std::uint16_t kTargetTorque = 0x6071;
inline constexpr std::uint16_t kMaxTorque = 0x6072;
inline constexpr std::uint16_t kRatedTorque = 0x6076;
inline constexpr std::uint16_t kTorqueActual = 0x6077;
inline constexpr std::int8_t kCyclicSynchronousTorque = 10;
inline constexpr std::uint32_t kDeviceTypeCia402 = 0x00020192;  ///< profile 402, servo drive

// --- CiA 402 drive state machine
enum class DriveState : std::uint8_t {
  kNotReady,
  kSwitchOnDisabled,
  kReadyToSwitchOn,
  kSwitchedOn,
  kOperationEnabled,
  kQuickStopActive,
  kFaultReactionActive,
  kFault
};
[[nodiscard]] const char* to_string(DriveState s) noexcept;
/// The state a statusword shows (the masks of CiA 402).
[[nodiscard]] DriveState decode_statusword(std::uint16_t sw) noexcept;
/// The statusword of a state (bits 0-3, 5, 6; the caller adds voltage enabled, remote, warning).
[[nodiscard]] std::uint16_t encode_state(DriveState s) noexcept;
/// The statusword shows a state without voltage on the motor: not ready to switch on, switch on
/// disabled or fault, by their exact patterns (an undefined pattern is not taken as one)
[[nodiscard]] constexpr bool unpowered(std::uint16_t sw) noexcept {
  const auto s = static_cast<std::uint16_t>(sw & 0x4F);
  return s == 0x00 || s == 0x40 || s == 0x08;
}
/// ready to switch on .. quick stop active, fault reaction active: the motor may hold torque
[[nodiscard]] constexpr bool powered(std::uint16_t sw) noexcept { return !unpowered(sw); }

inline constexpr std::uint16_t kCwShutdown = 0x0006;
inline constexpr std::uint16_t kCwSwitchOn = 0x0007;
inline constexpr std::uint16_t kCwEnableOperation = 0x000F;
inline constexpr std::uint16_t kCwDisableVoltage = 0x0000;
inline constexpr std::uint16_t kCwQuickStop = 0x0002;
inline constexpr std::uint16_t kCwFaultReset = 0x0080;

/// The controlword command of CiA 402's device control table.
enum class DriveCommand : std::uint8_t {
  kShutdown,
  kSwitchOn,
  kEnableOperation,
  kDisableOperation,
  kDisableVoltage,
  kQuickStop,
  kNone
};
[[nodiscard]] DriveCommand decode_controlword(std::uint16_t cw) noexcept;

// --- the drive's units (at the motor, CiA 402) and the joint's (SI, after the gear)
struct DriveScale {
  double gear_ratio = 1.0;              ///< motor turns per joint turn
  double rated_torque_nm = 1.0;         ///< 0x6076, motor side
  double encoder_counts_per_rev = 1.0;  ///< position increments per motor turn
  /// joint torque of a value in per mille of the rated torque (0x6071, 0x6072, 0x6077)
  [[nodiscard]] double torque_nm(double per_mille) const noexcept {
    return per_mille / 1000.0 * rated_torque_nm * gear_ratio;
  }
  [[nodiscard]] double per_mille(double joint_torque_nm) const noexcept {
    return joint_torque_nm / (gear_ratio * rated_torque_nm) * 1000.0;
  }
  /// joint angle of one position increment (0x6064, 0x606C per second)
  [[nodiscard]] double rad_per_count() const noexcept {
    return 6.283185307179586 / (encoder_counts_per_rev * gear_ratio);
  }
};

// --- bus budget
/// Bits of a classic data frame with an 11-bit id and n data bytes, interframe space included:
/// nominal (no stuff bits) 47 + 8n; worst case with bit stuffing 47 + 8n + floor((34 + 8n - 1)/4)
/// (Davis et al., 2007): 55 bits for SYNC, 95 for 4 bytes, 135 for 8.
[[nodiscard]] constexpr int frame_bits_nominal(int n) noexcept { return 47 + 8 * n; }
[[nodiscard]] constexpr int frame_bits_worst(int n) noexcept {
  return 47 + 8 * n + (34 + 8 * n - 1) / 4;
}

}  // namespace exo::hil::canopen
