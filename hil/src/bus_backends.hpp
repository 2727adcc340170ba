// hil/src/bus_backends.hpp: the back-ends open_bus() makes (private to the library).
#pragma once
#include <cstdint>
#include <memory>
#include <string>

#include "exo/hil/can_bus.hpp"

namespace exo::hil {

std::unique_ptr<CanBus> open_socketcan(const std::string& iface);
std::unique_ptr<CanBus> open_udp(std::uint16_t port);

}  // namespace exo::hil
