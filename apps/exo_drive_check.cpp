// exo_drive_check: the first-time checks of a real CiA 402 drive on the bench
// (docs/bench_hil.md, "First time on a real bench"): the sign of its torque, the units of its
// position and velocity, and its reaction to a killed master. It brings one joint of a joint map
// up with exohil's master, runs the check on the wall clock and says what to set in the map.
// Exit 0 the check passed, 1 it found something to fix (said), 2 bad input, 3 the drive did not
// come up or the bus failed.
#include <unistd.h>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "cli.hpp"
#include "exo/controller/types.hpp"
#include "exo/hil/candump.hpp"
#include "exo/hil/joint_map.hpp"
#include "exo/hil/master.hpp"
#include "exo/hil/sdo.hpp"

namespace {

namespace hil = exo::hil;
namespace co = exo::hil::canopen;
using exo::apps::UsageError;
using hil::Clock;

constexpr const char* kUsage =
    "usage: exo_drive_check CHECK --joints FILE [--joint NAME] [options]\n"
    "  The first-time checks of a real CiA 402 drive (docs/bench_hil.md): one joint of the joint\n"
    "  map brought up by exohil's master, the check run on the wall clock, and what to set said.\n"
    "  CHECK:\n"
    "    sign   +P % of the rated torque at the joint for --seconds (0.5), the motor decoupled\n"
    "           (nothing attached that must not turn): the drive's position must follow its\n"
    "           torque, and you see whether the output turned the joint's positive way\n"
    "    units  --seconds (30) at zero torque while you turn the motor shaft --revolutions (1)\n"
    "           by hand: the revolutions the position says, and what the velocity integrates to\n"
    "           (with --percent P the drive turns itself, e.g. on a test bench; --revolutions 0\n"
    "           skips the comparison with a count by hand)\n"
    "    kill   +P % torque, then nothing sent (no SYNC, RPDO, heartbeat), as a crashed\n"
    "           controller: how long until the drive drops its torque (its EMCY, and its\n"
    "           statusword read by SDO every 2 ms), against the joint map's drive_watchdog_ms\n"
    "  --joints FILE          the joint map; --joint NAME its joint (default: the first)\n"
    "  --percent P            of the rated torque at the joint (default 5 for sign and kill, 0 "
    "for\n"
    "                         units), at most 20\n"
    "  --seconds S            how long the check runs\n"
    "  --revolutions N        units: the motor revolutions you turn by hand (default 1)\n"
    "  --log FILE             every frame in candump log format\n"
    "Exit 0 the check passed, 1 it found something to fix, 2 bad input, 3 the drive did not come\n"
    "up or the bus failed.\n";

struct Options {
  std::string check;
  hil::JointMap map;
  std::size_t axis = 0;
  double percent = 5.0;
  double seconds = 0.5;
  double revolutions = 1.0;
  std::string log;
};

Options parse(int argc, char** argv) {
  if (argc < 2 || argv[1][0] == '-')
    throw UsageError("expected a check first: sign, units or kill");
  Options o;
  o.check = argv[1];
  if (o.check != "sign" && o.check != "units" && o.check != "kill")
    throw UsageError("check '" + o.check + "': expected sign, units or kill");
  const exo::apps::Args a(
      argc - 1, argv + 1, {},
      {"--joints", "--joint", "--percent", "--seconds", "--revolutions", "--log"});
  const auto path = a.get("--joints");
  if (!path) throw UsageError("--joints FILE is required");
  o.map = hil::load_joint_map(*path, exo::controller::kJointNames, false);
  if (const auto j = a.get("--joint")) {
    bool found = false;
    for (std::size_t i = 0; i < o.map.axes.size(); ++i) {
      if (o.map.axes[i].joint == *j) {
        o.axis = i;
        found = true;
      }
    }
    if (!found) throw UsageError("--joint " + *j + ": not a joint of " + *path);
  }
  o.percent = a.number("--percent", o.check == "units" ? 0.0 : 5.0, 0.0, 20.0);
  o.seconds = a.number("--seconds",
                       o.check == "units"  ? 30.0
                       : o.check == "sign" ? 0.5
                                           : 1.0,
                       0.01, 600.0);
  o.revolutions = a.number("--revolutions", 1.0, 0.0, 1000.0);
  o.log = a.get("--log").value_or("");
  return o;
}

/// One joint's master on its bus, cycled on the wall clock at the map's rate.
class Bench {
 public:
  explicit Bench(const Options& o) : o_(o), a_(o.map.axes[o.axis]) {
    if (!o.log.empty()) log_ = std::make_unique<hil::CandumpLogger>(o.log);
    bus_ = hil::open_bus(o.map.buses[a_.bus].interface);
    if (log_) bus_ = std::make_unique<hil::LoggedBus>(std::move(bus_), *log_);
    hil::AxisConfig a = a_;
    a.bus = 0;
    master_ = std::make_unique<hil::Cia402Master>(std::vector<hil::CanBus*>{bus_.get()},
                                                  std::vector<hil::AxisConfig>{a}, o.map.master);
    period_ = std::chrono::microseconds(static_cast<long>(std::lround(1e6 / o.map.master.rate_hz)));
  }
  /// Brings the drive up; false (said) when it does not.
  bool up() {
    std::fprintf(stderr, "exo_drive_check: %s (node %u on %s, profile %s): bring-up\n",
                 a_.joint.c_str(), a_.node, o_.map.buses[a_.bus].interface.c_str(),
                 hil::drive_profile(a_.profile).name);
    master_->start(Clock::now());
    next_ = Clock::now();
    for (int k = 0; k < 20000 && !master_->settled() && !exo::apps::g_stop; ++k) cycle(0.0);
    if (master_->status(0).state != hil::AxisState::kOperational) {
      std::fprintf(stderr, "exo_drive_check: %s did not come up: %s: %s\n", a_.joint.c_str(),
                   hil::to_string(master_->status(0).fault), master_->status(0).detail.data());
      return false;
    }
    return true;
  }
  void cycle(double tau) {
    next_ += period_;
    std::this_thread::sleep_until(next_);
    const auto now = Clock::now();
    master_->receive(now);
    master_->set_torque(0, tau);
    master_->transmit(now);
    print_events();
  }
  /// The clean stop (disabled, confirmed, the drive's watch disarmed).
  void stop() {
    master_->shutdown(Clock::now());
    for (int k = 0; k < 2000 && !master_->stopped(); ++k) cycle(0.0);
    print_events();
  }
  void print_events() {
    hil::MasterEvent e;
    while (master_->next_event(e)) std::fprintf(stderr, "exo_drive_check: %s\n", e.text.data());
  }
  [[nodiscard]] const hil::AxisStatus& s() const { return master_->status(0); }
  [[nodiscard]] const hil::AxisConfig& a() const { return a_; }
  [[nodiscard]] hil::CanBus& bus() { return *bus_; }
  [[nodiscard]] double rated_at_joint() const {
    return master_->status(0).rated_torque_drive_nm * a_.gear_ratio;
  }
  [[nodiscard]] std::chrono::microseconds period() const { return period_; }

 private:
  const Options& o_;
  hil::AxisConfig a_;
  std::unique_ptr<hil::CandumpLogger> log_;
  std::unique_ptr<hil::CanBus> bus_;
  std::unique_ptr<hil::Cia402Master> master_;
  std::chrono::microseconds period_{1000};
  Clock::time_point next_{};
};

/// One cycle with this torque; when the axis leaves operation meanwhile, the clean stop and an
/// error naming its fault (exit 3).
void cycle_check(Bench& b, double tau) {
  b.cycle(tau);
  if (b.s().state == hil::AxisState::kOperational) return;
  const std::string what =
      b.a().joint + " left operation: " + hil::to_string(b.s().fault) + ": " + b.s().detail.data();
  b.stop();
  throw std::runtime_error(what);
}

int sign(const Options& o, Bench& b) {
  const double tau = o.percent / 100.0 * b.rated_at_joint();
  const double q0 = b.s().q_rad;
  const int n = static_cast<int>(o.seconds * o.map.master.rate_hz);
  for (int k = 0; k < n && !exo::apps::g_stop; ++k) cycle_check(b, tau);
  const double dq = b.s().q_rad - q0;
  b.stop();
  const double count = 2.0 * M_PI / (b.a().gear_ratio * b.a().encoder_counts_per_rev);
  std::printf(
      "sign: +%.2f Nm at the joint (%.0f %% of rated) for %.2f s: the joint turned %+.4f rad\n",
      tau, o.percent, o.seconds, dq);
  if (std::abs(dq) < 20.0 * count) {
    std::printf(
        "sign: it did not move (under 20 counts): is the motor decoupled, the brake "
        "released? Try a larger --percent\n");
    return 1;
  }
  if (dq < 0.0) {
    // the drive's encoder counts against its own torque: no direction in the map mends that
    std::printf(
        "sign: the drive's position went against its own torque: its position polarity "
        "(0x607E bit 7, or the drive tool's encoder direction) disagrees with its torque; "
        "set it in the drive, never attach the joint like this\n");
    return 1;
  }
  std::printf(
      "sign: the drive's position follows its torque. Now look: positive is the joint's "
      "positive angle (a knee: flexion). If the output turned the other way, set "
      "direction: %d in the joint map (now %d) and run this again\n",
      -b.a().direction, b.a().direction);
  return 0;
}

int units(const Options& o, Bench& b) {
  const double tau = o.percent / 100.0 * b.rated_at_joint();
  const double q0 = b.s().q_rad;
  double integral = 0.0;
  const double dt = 1.0 / o.map.master.rate_hz;
  const int n = static_cast<int>(o.seconds * o.map.master.rate_hz);
  const bool tty = isatty(STDERR_FILENO) != 0;
  for (int k = 0; k < n && !exo::apps::g_stop; ++k) {
    cycle_check(b, tau);
    integral += b.s().qdot_radps * dt;
    if (k % static_cast<int>(o.map.master.rate_hz) == 0) {
      std::fprintf(stderr,
                   tty ? "\runits: %4.0f s of %.0f: %+.3f motor revolutions   "
                       : "units: %.0f s of %.0f: %+.3f motor revolutions\n",
                   k * dt, o.seconds, (b.s().q_rad - q0) * b.a().gear_ratio / (2.0 * M_PI));
    }
  }
  if (tty) std::fprintf(stderr, "\n");
  b.stop();
  const double dq = b.s().q_rad - q0;
  const double revs = dq * b.a().gear_ratio / (2.0 * M_PI);
  const double revs_v = integral * b.a().gear_ratio / (2.0 * M_PI);
  std::printf(
      "units: the position says %+.3f motor revolutions (%+.4f rad at the joint); the "
      "velocity integrates to %+.3f\n",
      revs, dq, revs_v);
  int rc = 0;
  if (o.revolutions > 0.0 && std::abs(std::abs(revs) - o.revolutions) > 0.05 * o.revolutions) {
    const double cpr = b.a().encoder_counts_per_rev * std::abs(revs) / o.revolutions;
    std::printf(
        "units: you turned %.2f revolutions: encoder_counts_per_rev (or gear_ratio) is "
        "off; encoder_counts_per_rev would be %.0f\n",
        o.revolutions, cpr);
    rc = 1;
  }
  if (std::abs(revs) < 0.05) {
    std::printf("units: too little motion to compare the velocity with\n");
    return 1;
  }
  if (!b.a().velocity_pdo) {
    std::printf(
        "units: the velocity is differentiated from the position (velocity_pdo: false): "
        "consistent by construction\n");
    return rc;
  }
  const double ratio = revs / revs_v;  // the true unit over the one assumed
  if (std::abs(ratio - 1.0) < 0.05) {
    std::printf("units: position and velocity agree (ratio %.3f)\n", ratio);
    return rc;
  }
  const double cpr = b.a().encoder_counts_per_rev;
  const double assumed =
      b.a().velocity_counts_per_unit > 0.0
          ? b.a().velocity_counts_per_unit
          : hil::counts_per_s_per_unit(hil::drive_profile(b.a().profile).velocity_unit, cpr);
  const double factor = assumed * ratio;
  const char* unit = nullptr;
  for (const hil::VelocityUnit u : {hil::VelocityUnit::kCountsPerS, hil::VelocityUnit::kRpm,
                                    hil::VelocityUnit::kTenthCountsPerS})
    if (std::abs(factor / hil::counts_per_s_per_unit(u, cpr) - 1.0) < 0.05)
      unit = hil::to_string(u);
  if (unit) {
    std::printf(
        "units: the velocity is %.2f x what the map assumes: the drive reports %s: set "
        "velocity_unit: %s\n",
        ratio, unit, unit);
  } else {
    std::printf(
        "units: the velocity is %.3f x what the map assumes: set velocity_factor: %.5g "
        "(counts/s per unit of 0x606C)\n",
        ratio, factor);
  }
  return 1;
}

/// The drive off by SDO (0x6040 = 0x0000, then 0x6041 read back), as the master's own fallback
/// would: after a kill check whose drive did not switch its torque off by itself.
void disable_by_sdo(Bench& b, hil::SdoClient& sdo) {
  hil::CanBus& bus = b.bus();
  const auto until = Clock::now() + std::chrono::seconds(2);
  bool written = false;
  sdo.clear();
  while (Clock::now() < until) {
    const auto now = Clock::now();
    if (sdo.state() == hil::SdoClient::State::kIdle ||
        sdo.state() == hil::SdoClient::State::kFailed) {
      sdo.clear();
      if (!written) {
        (void)sdo.download_value(bus, co::kControlword, 0, co::kCwDisableVoltage, 2, now,
                                 std::chrono::milliseconds(50));
      } else {
        (void)sdo.upload(bus, co::kStatusword, 0, now, std::chrono::milliseconds(50));
      }
    }
    can_frame f{};
    while (bus.receive(f, std::chrono::microseconds(200))) (void)sdo.on_frame(bus, f, Clock::now());
    sdo.poll(bus, Clock::now());
    if (sdo.state() != hil::SdoClient::State::kDone) continue;
    if (!written) {
      written = true;
      sdo.clear();
      continue;
    }
    const auto sw = static_cast<std::uint16_t>(sdo.value());
    if (co::unpowered(sw)) {
      std::printf("kill: switched off by SDO now (statusword 0x%04X)\n", sw);
      return;
    }
    written = false;
    sdo.clear();
  }
  std::printf(
      "kill: the drive did not confirm disable voltage by SDO either: switch its power "
      "off\n");
}

int kill(const Options& o, Bench& b) {
  const double tau = o.percent / 100.0 * b.rated_at_joint();
  for (int k = 0; k < 200 && !exo::apps::g_stop; ++k) cycle_check(b, tau);
  const auto killed = Clock::now();
  std::printf("kill: %.2f Nm applied; the master stops sending (no SYNC, RPDO, heartbeat)\n", tau);
  // from here only SDO reads of the statusword, which a drive's heartbeat watch does not count
  hil::SdoClient sdo(b.a().node);
  hil::CanBus& bus = b.bus();
  const auto ms = [&](Clock::time_point t) {
    return std::chrono::duration<double, std::milli>(t - killed).count();
  };
  double emcy_ms = -1.0, off_ms = -1.0;
  std::uint16_t emcy = 0, sw = 0;
  const auto limit = killed + std::chrono::duration_cast<Clock::duration>(
                                  std::chrono::duration<double>(std::max(o.seconds, 0.2)));
  auto next_read = killed;
  while (Clock::now() < limit && off_ms < 0.0 && !exo::apps::g_stop) {
    const auto now = Clock::now();
    can_frame f{};
    while (bus.receive(f, std::chrono::microseconds(200))) {
      if (f.can_id == co::kEmcyBase + b.a().node && f.can_dlc >= 3 && emcy_ms < 0.0 &&
          co::get_u16(f.data) != 0) {
        emcy_ms = ms(Clock::now());
        emcy = co::get_u16(f.data);
      }
      (void)sdo.on_frame(bus, f, Clock::now());
    }
    sdo.poll(bus, now);
    if (sdo.state() == hil::SdoClient::State::kDone) {
      sw = static_cast<std::uint16_t>(sdo.value());
      // off: not ready, switch on disabled or fault (quick stop active and fault reaction
      // active may still hold or brake)
      if (co::unpowered(sw)) off_ms = ms(Clock::now());
      sdo.clear();
    } else if (sdo.state() == hil::SdoClient::State::kFailed) {
      sdo.clear();
    }
    if (sdo.state() == hil::SdoClient::State::kIdle && now >= next_read) {
      (void)sdo.upload(bus, co::kStatusword, 0, now, std::chrono::milliseconds(50));
      next_read = now + std::chrono::milliseconds(2);
    }
  }
  if (off_ms < 0.0) disable_by_sdo(b, sdo);
  const double allowed = o.map.master.drive_watchdog_ms + o.map.master.master_heartbeat_ms + 5.0;
  if (emcy_ms >= 0.0)
    std::printf("kill: EMCY 0x%04X %.1f ms after the master stopped\n", emcy, emcy_ms);
  if (off_ms < 0.0) {
    std::printf(
        "kill: the drive was still powered %.0f ms after the master stopped "
        "(statusword 0x%04X): not fit for a person until its 0x1016 / 0x6007 settings "
        "drop the torque (drive_watchdog_ms is %u)\n",
        ms(Clock::now()), sw, o.map.master.drive_watchdog_ms);
    return 1;
  }
  std::printf(
      "kill: the drive left operation enabled %.1f ms after the master stopped "
      "(statusword 0x%04X, %s; its last heartbeat was up to %u ms before)\n",
      off_ms, sw, co::to_string(co::decode_statusword(sw)), o.map.master.master_heartbeat_ms);
  if (off_ms > allowed) {
    std::printf(
        "kill: that is later than drive_watchdog_ms %u + a heartbeat period: check the "
        "drive's 0x1016 and 0x6007\n",
        o.map.master.drive_watchdog_ms);
    return 1;
  }
  std::printf(
      "kill: within drive_watchdog_ms (%u) and a heartbeat period; the drive is left as it "
      "reacted (a reset of exo_controller, SIGUSR1, or a power cycle clears its fault)\n",
      o.map.master.drive_watchdog_ms);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // --help after the check too (exo_drive_check sign --help)
  for (int i = 2; i < argc; ++i) {
    if (std::string(argv[i]) == "--help" || std::string(argv[i]) == "-h") {
      std::printf("%s  -h, --help: this text; --version: the version and commit\n", kUsage);
      return 0;
    }
  }
  Options o;
  return exo::apps::process_main(
      "exo_drive_check", kUsage, argc, argv, [&] { o = parse(argc, argv); },
      [&] {
        Bench b(o);
        if (!b.up()) {
          b.stop();  // whatever came up of it: disabled, confirmed, its watch disarmed
          return 3;
        }
        if (o.check == "sign") return sign(o, b);
        if (o.check == "units") return units(o, b);
        return kill(o, b);
      });
}
