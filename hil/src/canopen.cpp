// hil/src/canopen.cpp
#include "exo/hil/canopen.hpp"

#include <cstdio>

namespace exo::hil::canopen {

const char* to_string(NmtState s) noexcept {
  switch (s) {
    case NmtState::kBootUp:
      return "boot-up";
    case NmtState::kStopped:
      return "stopped";
    case NmtState::kOperational:
      return "operational";
    case NmtState::kPreOperational:
      return "pre-operational";
  }
  return "?";
}

can_frame nmt(NmtCommand c, std::uint8_t node) noexcept {
  return make_frame(kNmt, {static_cast<std::uint8_t>(c), node});
}
can_frame heartbeat(std::uint8_t node, NmtState s) noexcept {
  return make_frame(kHeartbeat + node, {static_cast<std::uint8_t>(s)});
}
can_frame sync() noexcept { return make_frame(kSync, {}); }
can_frame emcy(std::uint8_t node, std::uint16_t code, std::uint8_t reg) noexcept {
  return make_frame(kEmcyBase + node, {static_cast<std::uint8_t>(code),
                                       static_cast<std::uint8_t>(code >> 8), reg, 0, 0, 0, 0, 0});
}

const char* abort_text(std::uint32_t code) noexcept {
  switch (code) {
    case 0x05030000:
      return "toggle bit not alternated";
    case 0x05040000:
      return "SDO protocol timed out";
    case 0x05040001:
      return "client/server command specifier not valid or unknown";
    case 0x06010000:
      return "unsupported access to an object";
    case 0x06010001:
      return "attempt to read a write only object";
    case 0x06010002:
      return "attempt to write a read only object";
    case 0x06020000:
      return "object does not exist in the object dictionary";
    case 0x06040041:
      return "object cannot be mapped to the PDO";
    case 0x06040042:
      return "the number and length of the objects to be mapped would exceed PDO length";
    case 0x06070010:
      return "data type does not match, length of service parameter does not match";
    case 0x06090011:
      return "sub-index does not exist";
    case 0x06090030:
      return "invalid value for parameter (download only)";
    case 0x08000000:
      return "general error";
    case 0x08000020:
      return "data cannot be transferred or stored to the application";
    case 0x08000022:
      return "data cannot be transferred because of the present device state";
  }
  return "unknown abort code";
}

std::string describe_abort(std::uint32_t code) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "0x%08X", code);
  return std::string(buf) + " (" + abort_text(code) + ")";
}

const char* to_string(DriveState s) noexcept {
  switch (s) {
    case DriveState::kNotReady:
      return "not ready to switch on";
    case DriveState::kSwitchOnDisabled:
      return "switch on disabled";
    case DriveState::kReadyToSwitchOn:
      return "ready to switch on";
    case DriveState::kSwitchedOn:
      return "switched on";
    case DriveState::kOperationEnabled:
      return "operation enabled";
    case DriveState::kQuickStopActive:
      return "quick stop active";
    case DriveState::kFaultReactionActive:
      return "fault reaction active";
    case DriveState::kFault:
      return "fault";
  }
  return "?";
}

DriveState decode_statusword(std::uint16_t sw) noexcept {
  switch (sw & 0x4F) {
    case 0x00:
      return DriveState::kNotReady;
    case 0x40:
      return DriveState::kSwitchOnDisabled;
    case 0x0F:
      return DriveState::kFaultReactionActive;
    case 0x08:
      return DriveState::kFault;
    default:
      break;
  }
  switch (sw & 0x6F) {
    case 0x21:
      return DriveState::kReadyToSwitchOn;
    case 0x23:
      return DriveState::kSwitchedOn;
    case 0x27:
      return DriveState::kOperationEnabled;
    case 0x07:
      return DriveState::kQuickStopActive;
    default:
      break;
  }
  return DriveState::kNotReady;
}

std::uint16_t encode_state(DriveState s) noexcept {
  switch (s) {
    case DriveState::kNotReady:
      return 0x0000;
    case DriveState::kSwitchOnDisabled:
      return 0x0040;
    case DriveState::kReadyToSwitchOn:
      return 0x0021;
    case DriveState::kSwitchedOn:
      return 0x0023;
    case DriveState::kOperationEnabled:
      return 0x0027;
    case DriveState::kQuickStopActive:
      return 0x0007;
    case DriveState::kFaultReactionActive:
      return 0x000F;
    case DriveState::kFault:
      return 0x0008;
  }
  return 0;
}

DriveCommand decode_controlword(std::uint16_t cw) noexcept {
  // CiA 402 device control commands (bits 0-3 and 7; fault reset, bit 7, is an edge handled by
  // the caller)
  if ((cw & 0x02) == 0) return DriveCommand::kDisableVoltage;      // x x 0 x
  if ((cw & 0x06) == 0x02) return DriveCommand::kQuickStop;        // x 0 1 x
  if ((cw & 0x87) == 0x06) return DriveCommand::kShutdown;         // 0 x 1 1 0
  if ((cw & 0x8F) == 0x07) return DriveCommand::kSwitchOn;         // 0 0 1 1 1
  if ((cw & 0x8F) == 0x0F) return DriveCommand::kEnableOperation;  // 0 1 1 1 1
  return DriveCommand::kNone;
}

}  // namespace exo::hil::canopen
