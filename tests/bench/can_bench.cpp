// exo_can_bench: figures of the CAN back-end, printed (never asserted):
//   1. the bus load of 1, 3 and 6 drives at 1 kHz on 1 Mbit/s (frames per cycle, bits, load),
//   2. the master's CPU time per cycle (receive + set torques + transmit) for 1, 3 and 6 drives on
//      the in-process bus, the emulated drives stepped in between and not timed,
//   3. the round trip RPDO + SYNC -> TPDO1 with exo_drive_emu's drive on its own thread, on the
//      in-process bus and on the udp bus (loopback sockets, as between processes).
// Usage: exo_can_bench [--cycles N] [--round-trips N]
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

#include "exo/hil/drive_emulator.hpp"
#include "exo/hil/master.hpp"
#include "version.hpp"

namespace {

namespace hil = exo::hil;
namespace co = exo::hil::canopen;
using Clock = std::chrono::steady_clock;

hil::AxisConfig axis(std::uint8_t node) {
  hil::AxisConfig a;
  a.joint = "joint" + std::to_string(node);
  a.joint_index = node - 1;
  a.node = node;
  a.rated_torque_nm = 0.22;
  a.heartbeat_ms = 100;
  return a;
}

struct Stats {
  double p50 = 0, p99 = 0, max = 0;
};
Stats stats(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  if (v.empty()) return {};
  return {v[v.size() / 2], v[std::min(v.size() - 1, v.size() * 99 / 100)], v.back()};
}

void bus_loads() {
  std::printf(
      "1. bus load at 1000 Hz on 1 Mbit/s (per cycle: SYNC; per drive RPDO1 4 B, TPDO1 8 B, "
      "TPDO2 4 B with velocity; the master's heartbeat 10 ms, the drives' 100 ms)\n");
  std::printf("   %-7s %-9s %8s %10s %9s %10s %9s\n", "drives", "velocity", "frames", "bits nom",
              "load", "bits worst", "load");
  for (const bool vel : {false, true}) {
    for (const int n : {1, 3, 6}) {
      std::vector<hil::AxisConfig> axes;
      for (int i = 0; i < n; ++i) {
        axes.push_back(axis(static_cast<std::uint8_t>(i + 1)));
        axes.back().velocity_pdo = vel;
      }
      std::vector<const hil::AxisConfig*> p;
      p.reserve(axes.size());
      for (auto& a : axes) p.push_back(&a);
      const hil::BusLoad l =
          hil::bus_load(p, 1000.0, 1e6, hil::MasterOptions{}.master_heartbeat_ms);
      std::printf("   %-7d %-9s %8.2f %10.0f %8.1f%% %10.0f %8.1f%%%s\n", n,
                  vel ? "TPDO2" : "derived", l.frames_per_cycle, l.bits_nominal,
                  100 * l.load_nominal, l.bits_worst, 100 * l.load_worst,
                  l.load_worst > 0.8 ? "  refused (> 80 %)" : "");
    }
  }
}

void master_cpu(int cycles) {
  std::printf("2. master CPU time per cycle (receive + set torques + transmit), %d cycles\n",
              cycles);
  for (const int n : {1, 3, 6}) {
    auto hub = std::make_shared<hil::UserBusHub>();
    hil::UserBus mbus(hub, "can0");
    std::vector<std::unique_ptr<hil::UserBus>> dbus;
    std::vector<std::unique_ptr<hil::DriveEmulator>> drives;
    std::vector<hil::AxisConfig> axes;
    auto t = Clock::now();
    for (int i = 0; i < n; ++i) {
      axes.push_back(axis(static_cast<std::uint8_t>(i + 1)));
      dbus.push_back(std::make_unique<hil::UserBus>(hub, "can0"));
      drives.push_back(std::make_unique<hil::DriveEmulator>(
          *dbus.back(), hil::drive_params(axes.back()), hil::DriveFaults{}, t));
    }
    hil::Cia402Master m({&mbus}, axes, hil::MasterOptions{});
    m.start(t);
    const auto step = [&] {
      m.receive(t);
      for (int i = 0; i < n; ++i) m.set_torque(static_cast<std::size_t>(i), 10.0);
      m.transmit(t);
    };
    for (int k = 0; k < 500 && !m.all_operational(); ++k) {
      step();
      for (auto& d : drives) d->poll(t);
      t += std::chrono::milliseconds(1);
    }
    if (!m.all_operational()) {
      std::printf("   %d drives: bring-up failed\n", n);
      continue;
    }
    std::vector<double> us;
    us.reserve(static_cast<std::size_t>(cycles));
    int frames = 0;
    for (int k = 0; k < cycles; ++k) {
      const auto a = Clock::now();
      step();
      us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - a).count());
      frames = m.frames_sent_last_cycle() + m.frames_received_last_cycle();
      for (auto& d : drives) d->poll(t);
      t += std::chrono::milliseconds(1);
    }
    const Stats s = stats(us);
    std::printf(
        "   %d drive%s: p50 %.2f us, p99 %.2f us, max %.1f us; %d frames in the cycle; "
        "state %s\n",
        n, n == 1 ? " " : "s", s.p50, s.p99, s.max, frames,
        m.all_operational() ? "operational" : "FAULT");
  }
}

void round_trip(const std::string& spec, int n) {
  auto mbus = hil::open_bus(spec);
  auto dbus = hil::open_bus(spec);
  std::this_thread::sleep_for(std::chrono::milliseconds(400));  // a udp bus: the hellos
  const hil::AxisConfig a = axis(1);
  std::atomic<bool> stop{false};
  std::thread emu([&] {
    hil::DriveEmulator d(*dbus, hil::drive_params(a), hil::DriveFaults{}, Clock::now());
    can_frame f{};
    while (!stop) {
      if (dbus->receive(f, std::chrono::microseconds(500))) d.handle(f, Clock::now());
      d.tick(Clock::now());
    }
  });
  hil::Cia402Master m({mbus.get()}, {a}, hil::MasterOptions{});
  m.start(Clock::now());
  auto next = Clock::now();
  for (int k = 0; k < 3000 && !m.all_operational(); ++k) {
    next += std::chrono::milliseconds(1);
    std::this_thread::sleep_until(next);
    m.receive(Clock::now());
    m.transmit(Clock::now());
  }
  if (!m.all_operational()) {
    std::printf("   %s: bring-up failed: %s\n", spec.c_str(), m.status(0).detail.data());
    stop = true;
    emu.join();
    return;
  }
  // each cycle: RPDO1 + SYNC out, then wait for this SYNC's TPDO1 (the master's own receive
  // path is bypassed to time the frame itself)
  std::vector<double> us;
  std::vector<double> send_us;
  us.reserve(static_cast<std::size_t>(n));
  send_us.reserve(static_cast<std::size_t>(n));
  int lost = 0;
  for (int k = 0; k < n; ++k) {
    can_frame rpdo = hil::make_frame(co::kRpdo1 + 1, {0x0F, 0, 100, 0});
    const auto t0 = Clock::now();
    (void)mbus->send(rpdo);
    (void)mbus->send(co::sync());
    send_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
    can_frame f{};
    bool got = false;
    while (Clock::now() - t0 < std::chrono::milliseconds(5)) {
      if (mbus->receive(f, std::chrono::microseconds(2000)) && f.can_id == co::kTpdo1 + 1) {
        got = true;
        break;
      }
    }
    if (got) {
      us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
    } else {
      ++lost;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  stop = true;
  emu.join();
  const Stats s = stats(us);
  const Stats w = stats(send_us);
  std::printf(
      "   %-10s p50 %7.1f us, p99 %7.1f us, max %7.1f us over %zu round trips (%d lost); "
      "sending the 2 frames: p50 %.1f us, p99 %.1f us\n",
      spec.c_str(), s.p50, s.p99, s.max, us.size(), lost, w.p50, w.p99);
}

}  // namespace

int main(int argc, char** argv) {
  int cycles = 20000, trips = 5000;
  constexpr const char* kUsage =
      "usage: exo_can_bench [--cycles N] [--round-trips N]\n"
      "  CAN: the bus load of each joint map, the master's CPU per cycle (--cycles, default\n"
      "  20000) and the round trip RPDO1 + SYNC -> TPDO1 (--round-trips, default 5000).\n"
      "  -h, --help: this text; --version: the version and commit.\n";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    }
    if (a == "--version") {
      exo::print_version("exo_can_bench");
      return 0;
    }
  }
  for (int i = 1; i < argc; i += 2) {
    const std::string k = argv[i];
    if (i + 1 >= argc) {
      std::fprintf(stderr, "exo_can_bench: %s needs a value\n%s", k.c_str(), kUsage);
      return 2;
    }
    if (k == "--cycles")
      cycles = std::max(10, std::atoi(argv[i + 1]));
    else if (k == "--round-trips")
      trips = std::max(10, std::atoi(argv[i + 1]));
    else {
      std::fprintf(stderr, "exo_can_bench: unknown argument '%s'\n%s", k.c_str(), kUsage);
      return 2;
    }
  }
  bus_loads();
  master_cpu(cycles);
  std::printf("3. round trip RPDO1 + SYNC -> TPDO1, the drive on its own thread\n");
  round_trip("hub:bench", trips);
  round_trip("udp:" + std::to_string(47900 + (::getpid() % 50)), trips);
  return 0;
}
