// hil/tests/rig.hpp: a master and emulated drives on one in-process bus, stepped on a simulated
// clock in one thread (cycle k: the master takes the TPDOs of SYNC k-1, sends RPDOs and SYNC k;
// then each drive handles what it received), so every detection time is exact and repeatable.
#pragma once
#include <functional>
#include <memory>
#include <vector>

#include "exo/hil/drive_emulator.hpp"
#include "exo/hil/master.hpp"

namespace exo::hil::testing {

inline AxisConfig knee_axis(std::uint8_t node = 1) {
  AxisConfig a;
  a.joint = "right_knee_flex_ext";
  a.joint_index = 5;
  a.node = node;
  a.gear_ratio = 280.8;
  a.torque_constant_nm_per_a = 0.018;
  a.rated_torque_nm = 0.22;
  a.encoder_counts_per_rev = 4096;
  a.max_torque_nm = 60.0;
  a.heartbeat_ms = 50;
  return a;
}

struct Rig {
  explicit Rig(std::vector<AxisConfig> axes, std::vector<DriveFaults> faults = {},
               MasterOptions options = {})
      : hub(std::make_shared<UserBusHub>()), master_bus(hub, "can0") {
    faults.resize(axes.size());
    for (std::size_t i = 0; i < axes.size(); ++i) {
      buses.push_back(std::make_unique<UserBus>(hub, "can0"));
      drives.push_back(
          std::make_unique<DriveEmulator>(*buses.back(), drive_params(axes[i]), faults[i], t));
    }
    master =
        std::make_unique<Cia402Master>(std::vector<CanBus*>{&master_bus}, std::move(axes), options);
    master->start(t);
  }
  /// The one drive again, as p describes it (a free load, another rated torque), and the master
  /// starting over.
  void replace_drive(const DriveParams& p) {
    drives.clear();
    buses.clear();
    buses.push_back(std::make_unique<UserBus>(hub, "can0"));
    drives.push_back(std::make_unique<DriveEmulator>(*buses[0], p, DriveFaults{}, t));
    master->start(t);
  }
  /// One cycle; torque(i) gives each axis's command.
  void cycle() {
    master->receive(t);
    for (std::size_t i = 0; i < master->size(); ++i)
      master->set_torque(i, torque ? torque(i) : 0.0);
    master->transmit(t);
    for (auto& d : drives) d->poll(t);
    t += std::chrono::milliseconds(1);
  }
  /// Cycles until pred() holds, at most max; the cycles it took (max + 1 when it never did).
  int until(const std::function<bool()>& pred, int max) {
    for (int k = 0; k < max; ++k) {
      if (pred()) return k;
      cycle();
    }
    return pred() ? max : max + 1;
  }

  Clock::time_point t = Clock::time_point{} + std::chrono::hours(1);
  std::shared_ptr<UserBusHub> hub;
  UserBus master_bus;
  std::vector<std::unique_ptr<UserBus>> buses;
  std::vector<std::unique_ptr<DriveEmulator>> drives;
  std::unique_ptr<Cia402Master> master;
  std::function<double(std::size_t)> torque;
};

}  // namespace exo::hil::testing
