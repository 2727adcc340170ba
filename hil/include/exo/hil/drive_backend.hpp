// hil/include/exo/hil/drive_backend.hpp: the seam between exo_controller's CAN back-end
// (apps/can_backend.hpp) and a drive protocol. A protocol brings its drives up on its own buses,
// runs one cycle (receive, set torques, transmit), reacts to faults, and stops them; the
// controller sees axes with a state, a fault and joint feedback, whatever the wire says.
// CANopen CiA 402 (Cia402Master) is the one built. Others fit behind the same calls, each on a
// bus of its own (docs/can.md, "Other drive protocols"):
//   cubemars_mit      CubeMars/T-Motor AK series, MIT mode (enter/exit/zero FF..FC/FD/FE; an
//                     8-byte p, v, kp, kd, tau command to the motor id; the reply to the master
//                     id, commonly 0x000, the NMT id); master loss only by the motor's timeout
//   odrive_cansimple  ODrive S1/Pro CANSimple (id = node << 5 | cmd, float SI values, its own
//                     heartbeat and watchdog); node 0 is 0x000 (NMT), node 4 0x080-0x09F (SYNC,
//                     EMCY), node 56 the heartbeats
//   ethercat_coe      Synapticon SOMANET: the same CiA 402 objects over EtherCAT CoE, which needs
//                     an EtherCAT master (SOEM or IgH) and distributed clocks, not SocketCAN
#pragma once
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string_view>
#include <vector>

#include "exo/hil/master.hpp"

namespace exo::hil {

enum class DriveProtocol : std::uint8_t { kCanopen, kCubemarsMit, kOdriveCansimple, kEthercatCoe };
[[nodiscard]] const char* to_string(DriveProtocol p) noexcept;
[[nodiscard]] bool parse_drive_protocol(std::string_view name, DriveProtocol& out) noexcept;
/// Whether exohil has a back-end for it (only CANopen today).
[[nodiscard]] bool built(DriveProtocol p) noexcept;

// DriveBackend, the interface, is in master.hpp beside its CANopen implementation.

/// The back-end of a protocol over its buses; CanBusError naming the protocol when none is built.
[[nodiscard]] std::unique_ptr<DriveBackend> make_drive_backend(DriveProtocol p,
                                                               std::vector<CanBus*> buses,
                                                               std::vector<AxisConfig> axes,
                                                               MasterOptions options);

}  // namespace exo::hil
