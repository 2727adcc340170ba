// exo_drive_emu: CiA 402 drives emulated on a CAN bus (a named test tool, not a real drive): the
// object dictionary, NMT, heartbeat, EMCY, PDOs and state machine of hil/drive_emulator.hpp, with
// the simulator's actuator model, and faults injected from the command line. Strict by default:
// it behaves as a real drive of its profile (generic402, epos4, elmo, copley) would.
// Exit 0 after the run, 2 on bad input, 3 when the bus fails.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "cli.hpp"
#include "exo/controller/types.hpp"
#include "exo/hil/candump.hpp"
#include "exo/hil/drive_emulator.hpp"
#include "exo/hil/joint_map.hpp"

namespace {

namespace hil = exo::hil;
using exo::apps::UsageError;

constexpr const char* kUsage =
    "usage: exo_drive_emu --joints FILE [--joint NAME] [options]\n"
    "       exo_drive_emu --bus SPEC --node N [drive options] [options]\n"
    "  Emulates CiA 402 drives (cyclic synchronous torque) on a CAN bus, for tests and benches\n"
    "  without the real drive. With --joints, every drive of the joint map (or the one of "
    "--joint)\n"
    "  on its bus with its parameters; else one drive.\n"
    "  --bus SPEC             socketcan:IFACE, udp:PORT (the user-space bus between processes)\n"
    "  --node N               node id 1..127\n"
    "  drive (without --joints): --joint NAME, --gear-ratio G (280.8), --rated-torque-nm T\n"
    "    (0.2, motor side), --torque-constant K (0.018 Nm/A), --encoder-counts C (4096 per motor\n"
    "    revolution), --max-torque-nm M (60, at the joint)\n"
    "  --profile P            generic402 (default; with --joints, each joint's), epos4, elmo,\n"
    "                         copley: the strict emulation of that drive (DRIVES.md section 2)\n"
    "  --lenient              the forgiving drive exohil's master first met (0x6072 and a string\n"
    "                         0x2001, any PDO write, instant transitions, no boot EMCY)\n"
    "  --inverted             the motor mounted the other way (with --joints: direction -1)\n"
    "  --encoder-inverted     its position polarity against its torque's (0x607E set wrong)\n"
    "  --power-on-counts N    0x6064 at power-on (strict default: as the joint map's offset says,\n"
    "                         or random from --seed where the map homes, or without --joints)\n"
    "  --mode-delay-s S       0x6060 -> 0x6061 (0.05)   --enable-delay-s S  the enable (0.1)\n"
    "  --load-inertia J       a free inertia at the output, kg m^2 (default 0: output locked)\n"
    "  --duration-s S         stop after S seconds (default 0: until Ctrl-C)\n"
    "  --log FILE             write every frame in candump log format\n"
    "  --rt-priority P        run under SCHED_FIFO at priority P, memory locked (a drive is its\n"
    "                         own device: beside a real-time loop on the same host it needs it)\n"
    "  faults (on every drive, or on --fault-joint NAME only); times count from operation\n"
    "  enabled:\n"
    "  --boot-delay-s S       each boot-up frame S late      --no-bootup  never boot\n"
    "  --sdo-abort IDX[:CODE] abort SDO access to object IDX (hex; code default 0x08000000)\n"
    "  --sdo-silent IDX       never answer SDO access to object IDX\n"
    "  --heartbeat-stop-after-s S   --emcy-after-s S [--emcy-code C (0x2310)]\n"
    "  --power-cycle-after-s S [--power-off-s S (0.2)]  reboot: silent, then a boot-up frame\n"
    "  --drop-share P         drop this share of the frames the drive sends\n"
    "  --delay-share P        send this share one cycle late, after newer ones\n"
    "  --quick-stop-after-s S the drive's own quick stop, held (its quick-stop input)\n"
    "  --preop-after-s S      the drive goes NMT pre-operational by itself, still enabled\n"
    "  --fault-persists       the --emcy-after-s fault cannot be reset    --no-cst  no CST mode\n"
    "  --seed N               seed of drop, delay and the power-on position (default 1)\n"
    "Exit 0 after the run, 2 on bad input, 3 when the bus fails.\n";

struct Drive {
  hil::DriveParams params;
  std::string bus_spec;
};

struct Options {
  std::vector<Drive> drives;
  hil::DriveFaults faults;
  std::string fault_joint;
  double duration_s = 0.0;
  std::string log;
  long rt_priority = 0;
};

std::uint32_t hex(const std::string& name, const std::string& v) {
  char* end = nullptr;
  const unsigned long x = std::strtoul(v.c_str(), &end, 16);
  if (v.empty() || *end != '\0' || x > 0xFFFFFFFFul)
    throw UsageError(name + " '" + v + "': expected a hexadecimal number (e.g. 0x6060)");
  return static_cast<std::uint32_t>(x);
}

Options parse(int argc, char** argv) {
  const exo::apps::Args a(argc, argv,
                          {"--no-bootup", "--lenient", "--inverted", "--encoder-inverted",
                           "--fault-persists", "--no-cst"},
                          {"--joints",
                           "--joint",
                           "--bus",
                           "--node",
                           "--gear-ratio",
                           "--rated-torque-nm",
                           "--torque-constant",
                           "--encoder-counts",
                           "--max-torque-nm",
                           "--load-inertia",
                           "--duration-s",
                           "--log",
                           "--fault-joint",
                           "--boot-delay-s",
                           "--sdo-abort",
                           "--sdo-silent",
                           "--heartbeat-stop-after-s",
                           "--emcy-after-s",
                           "--emcy-code",
                           "--power-cycle-after-s",
                           "--power-off-s",
                           "--drop-share",
                           "--delay-share",
                           "--seed",
                           "--profile",
                           "--power-on-counts",
                           "--mode-delay-s",
                           "--enable-delay-s",
                           "--quick-stop-after-s",
                           "--preop-after-s",
                           "--rt-priority"});
  Options o;
  const double inertia = a.number("--load-inertia", 0.0, 0.0, 100.0);
  if (const auto map_path = a.get("--joints")) {
    if (a.get("--bus") || a.get("--node"))
      throw UsageError("--joints takes the place of --bus and --node");
    const hil::JointMap m = hil::load_joint_map(*map_path, exo::controller::kJointNames, false);
    const auto only = a.get("--joint");
    for (const hil::AxisConfig& c : m.axes) {
      if (only && c.joint != *only) continue;
      o.drives.push_back({hil::drive_params(c, inertia), m.buses[c.bus].interface});
    }
    if (o.drives.empty())
      throw UsageError("--joint " + only.value_or("") + ": not a joint of " + *map_path);
  } else {
    if (!a.get("--bus") || !a.get("--node"))
      throw UsageError("--joints FILE, or --bus SPEC and --node N, is required");
    Drive d;
    d.bus_spec = *a.get("--bus");
    d.params.node = static_cast<std::uint8_t>(a.integer("--node", 1, 1, 127));
    d.params.joint = a.get("--joint").value_or(d.params.joint);
    d.params.gear_ratio = a.number("--gear-ratio", 280.8, 1e-3, 1e5);
    d.params.rated_torque_nm = a.number("--rated-torque-nm", 0.2, 1e-6, 1e3);
    d.params.torque_constant_nm_per_a = a.number("--torque-constant", 0.018, 1e-6, 100.0);
    d.params.encoder_counts_per_rev = a.number("--encoder-counts", 4096.0, 1.0, 1e9);
    d.params.actuator.max_torque_nm = a.number("--max-torque-nm", 60.0, 1e-3, 1e3);
    d.params.load_inertia_kg_m2 = inertia;
    o.drives.push_back(d);
  }
  hil::DriveFaults& f = o.faults;
  o.fault_joint = a.get("--fault-joint").value_or("");
  f.boot_delay_s = a.number("--boot-delay-s", 0.0, 0.0, 3600.0);
  f.no_bootup = a.flag("--no-bootup");
  if (const auto v = a.get("--sdo-abort")) {
    const auto colon = v->find(':');
    f.sdo_abort_index = static_cast<std::uint16_t>(hex("--sdo-abort", v->substr(0, colon)));
    if (colon != std::string::npos) f.sdo_abort_code = hex("--sdo-abort", v->substr(colon + 1));
  }
  if (const auto v = a.get("--sdo-silent"))
    f.sdo_silent_index = static_cast<std::uint16_t>(hex("--sdo-silent", *v));
  f.heartbeat_stop_after_s = a.number("--heartbeat-stop-after-s", -1.0, 0.0, 1e6);
  f.emcy_after_s = a.number("--emcy-after-s", -1.0, 0.0, 1e6);
  if (const auto v = a.get("--emcy-code"))
    f.emcy_code = static_cast<std::uint16_t>(hex("--emcy-code", *v));
  f.power_cycle_after_s = a.number("--power-cycle-after-s", -1.0, 0.0, 1e6);
  f.power_off_s = a.number("--power-off-s", 0.2, 0.0, 60.0);
  f.drop_share = a.number("--drop-share", 0.0, 0.0, 1.0);
  f.delay_share = a.number("--delay-share", 0.0, 0.0, 1.0);
  if (f.drop_share + f.delay_share > 1.0)
    throw UsageError("--drop-share + --delay-share: expected at most 1");
  f.seed = static_cast<std::uint64_t>(a.integer("--seed", 1, 0, 1L << 62));
  f.quick_stop_after_s = a.number("--quick-stop-after-s", -1.0, 0.0, 1e6);
  f.preop_after_s = a.number("--preop-after-s", -1.0, 0.0, 1e6);
  f.fault_persists = a.flag("--fault-persists");
  f.no_cst = a.flag("--no-cst");
  // the drive itself
  const hil::DriveProfile* profile = nullptr;
  if (const auto v = a.get("--profile")) {
    profile = hil::find_drive_profile(*v);
    if (!profile)
      throw UsageError("--profile '" + *v + "': expected one of " + hil::drive_profile_names());
  }
  for (Drive& d : o.drives) {
    hil::DriveParams& p = d.params;
    if (profile) p.profile = profile->id;
    p.lenient = a.flag("--lenient");
    if (a.flag("--inverted")) p.inverted = true;
    p.encoder_inverted = a.flag("--encoder-inverted");
    if (a.get("--power-on-counts"))
      p.power_on_counts =
          static_cast<std::int32_t>(a.integer("--power-on-counts", 0, -2147483647L, 2147483647L));
    p.mode_delay_s = a.number("--mode-delay-s", p.mode_delay_s, 0.0, 60.0);
    p.enable_delay_s = a.number("--enable-delay-s", p.enable_delay_s, 0.0, 60.0);
  }
  o.duration_s = a.number("--duration-s", 0.0, 0.0, 1e6);
  o.log = a.get("--log").value_or("");
  o.rt_priority = a.integer("--rt-priority", 0, 0, 99);
  return o;
}

int run(const Options& o) {
  std::unique_ptr<hil::CandumpLogger> log;
  if (!o.log.empty()) log = std::make_unique<hil::CandumpLogger>(o.log);
  // one endpoint per bus; every drive on it sees every frame
  std::vector<std::string> specs;
  std::vector<std::unique_ptr<hil::CanBus>> buses;
  std::vector<std::size_t> bus_of;
  for (const Drive& d : o.drives) {
    std::size_t b = 0;
    while (b < specs.size() && specs[b] != d.bus_spec) ++b;
    if (b == specs.size()) {
      specs.push_back(d.bus_spec);
      auto bus = hil::open_bus(d.bus_spec);
      if (log) bus = std::make_unique<hil::LoggedBus>(std::move(bus), *log);
      buses.push_back(std::move(bus));
    }
    bus_of.push_back(b);
  }
  const auto start = hil::Clock::now();
  std::vector<std::unique_ptr<hil::DriveEmulator>> drives;
  for (std::size_t i = 0; i < o.drives.size(); ++i) {
    const Drive& d = o.drives[i];
    const bool faulty = o.fault_joint.empty() || o.fault_joint == d.params.joint;
    drives.push_back(std::make_unique<hil::DriveEmulator>(
        *buses[bus_of[i]], d.params, faulty ? o.faults : hil::DriveFaults{}, start));
    std::fprintf(stderr,
                 "exo_drive_emu: %s: node %u on %s (%s %s%s, gear %.1f:1, rated %.3f Nm, power-on "
                 "position %d counts)\n",
                 d.params.joint.c_str(), d.params.node, d.bus_spec.c_str(),
                 d.params.lenient ? "lenient" : "strict", hil::drive_profile(d.params.profile).name,
                 d.params.inverted ? ", inverted" : "", d.params.gear_ratio,
                 d.params.rated_torque_nm, drives.back()->power_on_counts());
  }
  const auto wait = std::chrono::microseconds(buses.size() == 1 ? 500 : 100);
  can_frame f{};
  while (!exo::apps::g_stop) {
    const auto now = hil::Clock::now();
    if (o.duration_s > 0.0 && std::chrono::duration<double>(now - start).count() >= o.duration_s)
      break;
    for (std::size_t b = 0; b < buses.size(); ++b) {
      bool first = true;
      while (buses[b]->receive(f, first ? wait : std::chrono::microseconds(0))) {
        first = false;
        const auto t = hil::Clock::now();
        for (std::size_t i = 0; i < drives.size(); ++i)
          if (bus_of[i] == b) drives[i]->handle(f, t);
      }
    }
    const auto t = hil::Clock::now();
    for (auto& d : drives) d->tick(t);
  }
  for (const auto& d : drives)
    std::fprintf(stderr,
                 "exo_drive_emu: %s: %s, NMT %s, %llu SYNCs, %llu boot-ups, %llu frames dropped, "
                 "%llu delayed\n",
                 d->params().joint.c_str(), hil::canopen::to_string(d->state()),
                 hil::canopen::to_string(d->nmt()), static_cast<unsigned long long>(d->syncs()),
                 static_cast<unsigned long long>(d->boots()),
                 static_cast<unsigned long long>(d->dropped()),
                 static_cast<unsigned long long>(d->delayed()));
  for (const auto& b : buses)
    if (b->counters().bad_input > 0)
      std::fprintf(stderr, "exo_drive_emu: bus %s: %llu malformed datagrams dropped\n",
                   b->name().c_str(), static_cast<unsigned long long>(b->counters().bad_input));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  return exo::apps::process_main(
      "exo_drive_emu", kUsage, argc, argv, [&] { o = parse(argc, argv); },
      [&] {
        // before the buses open, so that their receive threads inherit the policy
        if (!exo::apps::apply_rt_priority("exo_drive_emu", o.rt_priority)) return 2;
        return run(o);
      });
}
