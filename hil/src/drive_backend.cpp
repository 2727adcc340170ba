// hil/src/drive_backend.cpp
#include "exo/hil/drive_backend.hpp"

#include <array>

namespace exo::hil {

namespace {
constexpr std::array<DriveProtocol, 4> kAll{DriveProtocol::kCanopen, DriveProtocol::kCubemarsMit,
                                            DriveProtocol::kOdriveCansimple,
                                            DriveProtocol::kEthercatCoe};
}  // namespace

const char* to_string(DriveProtocol p) noexcept {
  switch (p) {
    case DriveProtocol::kCanopen:
      return "canopen";
    case DriveProtocol::kCubemarsMit:
      return "cubemars_mit";
    case DriveProtocol::kOdriveCansimple:
      return "odrive_cansimple";
    case DriveProtocol::kEthercatCoe:
      return "ethercat_coe";
  }
  return "?";
}

bool parse_drive_protocol(std::string_view name, DriveProtocol& out) noexcept {
  for (const DriveProtocol p : kAll) {
    if (name == to_string(p)) {
      out = p;
      return true;
    }
  }
  return false;
}

bool built(DriveProtocol p) noexcept { return p == DriveProtocol::kCanopen; }

std::unique_ptr<DriveBackend> make_drive_backend(DriveProtocol p, std::vector<CanBus*> buses,
                                                 std::vector<AxisConfig> axes,
                                                 MasterOptions options) {
  if (p != DriveProtocol::kCanopen)
    throw CanBusError(std::string("drive protocol ") + to_string(p) +
                      ": no back-end is built for it (docs/can.md, \"Other drive protocols\")");
  return std::make_unique<Cia402Master>(std::move(buses), std::move(axes), options);
}

}  // namespace exo::hil
