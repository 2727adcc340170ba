// CAN frames from the bus into the CiA 402 master (with its SDO client) and an emulated drive
// (with its SDO server), as a faulty or hostile node would send them: never a crash, and the
// master's state stays describable. The input is frames of 11 bytes (2: id, 1: length, 8: data),
// injected between 1 ms cycles of a master bringing one drive up; then the SDO server of an
// object dictionary alone answers the same frames as requests.
#include <array>
#include <chrono>
#include <cstring>
#include <memory>

#include "exo/hil/canopen.hpp"
#include "exo/hil/drive_emulator.hpp"
#include "exo/hil/master.hpp"
#include "exo/hil/sdo.hpp"
#include "rig.hpp"  // hil/tests: the knee axis of the master tests

namespace {

using namespace exo::hil;
using exo::hil::testing::knee_axis;

can_frame frame_of(const std::uint8_t* p) {
  can_frame f{};
  f.can_id = (static_cast<canid_t>(p[0]) | (static_cast<canid_t>(p[1]) << 8)) & 0x7ff;
  if ((p[1] & 0x80) != 0) f.can_id |= CAN_RTR_FLAG;
  f.len = static_cast<std::uint8_t>(p[2] % 9);
  std::memcpy(f.data, p + 3, 8);
  return f;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(  // NOLINT(readability-identifier-naming): libFuzzer's
    const std::uint8_t* data, std::size_t size) {
  constexpr std::size_t kFrame = 11;
  auto hub = std::make_shared<UserBusHub>();
  UserBus master_bus(hub, "can0"), drive_bus(hub, "can0"), injector(hub, "can0");
  Clock::time_point t = Clock::time_point{} + std::chrono::hours(1);
  DriveEmulator drive(drive_bus, drive_params(knee_axis()), DriveFaults{}, t);
  Cia402Master master(std::vector<CanBus*>{&master_bus}, {knee_axis()}, MasterOptions{});
  master.start(t);
  const std::size_t frames = size / kFrame;
  // up to 255 cycles of bring-up first (the strict drive is operational after ~180), so frames
  // also meet the later states
  const int lead = frames > 0 ? data[0] : 0;
  for (int k = 0; k < lead + static_cast<int>(frames) + 20; ++k) {
    const int i = k - lead;
    if (i >= 0 && static_cast<std::size_t>(i) < frames)
      (void)injector.send(frame_of(data + static_cast<std::size_t>(i) * kFrame));
    master.receive(t);
    master.set_torque(0, 1.0);
    master.transmit(t);
    drive.poll(t);
    t += std::chrono::milliseconds(1);
    MasterEvent e;
    while (master.next_event(e)) {
    }
  }
  // the clean stop, with whatever the frames left behind
  master.shutdown(t);
  for (int k = 0; k < 40 && !master.stopped(); ++k) {
    master.receive(t);
    master.transmit(t);
    drive.poll(t);
    t += std::chrono::milliseconds(1);
  }
  (void)master.status(0);
  // the SDO server alone: each frame as a request to node 1
  ObjectDictionary od;
  OdEntry name;
  name.index = 0x1008;
  name.name = "device name";
  name.size = 0;
  name.text = "exohil fuzz";
  od.add(name);
  OdEntry joint = name;
  joint.index = 0x2001;
  joint.writable = true;
  od.add(joint);
  OdEntry word;
  word.index = 0x6040;
  word.size = 2;
  word.writable = true;
  od.add(word);
  OdEntry dword;
  dword.index = 0x1017;
  dword.writable = true;
  dword.check = [](std::uint32_t v) { return v > 60000 ? 0x06090030u : 0u; };
  od.add(dword);
  SdoServer server(od, 1);
  for (std::size_t i = 0; i < frames; ++i) {
    can_frame f = frame_of(data + i * kFrame);
    f.can_id = 0x601;
    f.len = 8;
    (void)server.handle(f);
  }
  return 0;
}
