// hil/include/exo/hil/joint_map.hpp: which joint is a CAN drive (bus, node id, gear ratio, torque
// constant, rated torque, limits) and which is simulated; loaded from YAML, validated, and its
// bus load checked. Format: models/hil/README.md; examples beside it.
#pragma once
#include <array>
#include <string>
#include <vector>

#include "exo/hil/drive_backend.hpp"
#include "exo/hil/master.hpp"

namespace exo::hil {

inline constexpr int kMapJoints = 6;

struct BusConfig {
  std::string name;       ///< as the joints refer to it
  std::string interface;  ///< an open_bus() spec: socketcan:can0, udp:47100, hub:NAME
  double bitrate_bps = 1e6;
  /// what the drives on it speak: one protocol per bus (others' ids collide with CANopen's)
  DriveProtocol protocol = DriveProtocol::kCanopen;
};

struct JointMap {
  std::string source;
  std::vector<BusConfig> buses;
  std::vector<AxisConfig> axes;
  MasterOptions master;
  std::array<int, kMapJoints> axis_of_joint{-1, -1, -1, -1, -1, -1};  ///< -1: simulated
  double load_limit = 0.8;
};

/// Loads and validates a joint map; exo::common::ConfigError naming the file, key and value.
/// joint_names: the controller's joint order. A joint not listed is simulated; with
/// every_joint, each must be listed (--hardware can).
JointMap load_joint_map(const std::string& path,
                        const std::array<const char*, kMapJoints>& joint_names, bool every_joint);

/// The load of each bus; exo::common::ConfigError when one is above the limit, saying the load
/// and what would fit.
std::vector<BusLoad> check_bus_load(const JointMap& map);

/// "bus left (udp:47100, 1000 kbit/s): 3 drives at 1000 Hz, 10.2 frames per cycle, 617 bits
/// (61.7 %) nominal, 745 bits (74.5 %) with worst-case bit stuffing"
std::string describe(const BusConfig& bus, const BusLoad& load);

}  // namespace exo::hil
