// hil/src/master_bringup.cpp: the bring-up half of the CANopen master (master.hpp): the names of
// its states and faults, the bus budget, the configuration's SDO steps for a drive profile, and
// their checks as the answers come in. The cycle, the fault reactions and the stop are in
// master.cpp.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "exo/hil/master.hpp"

namespace exo::hil {

namespace co = canopen;
using co::DriveState;

namespace {
constexpr std::uint32_t kCobIdNoRtr = 0x40000000;  ///< bit 30 of a TPDO's COB-ID: no RTR
constexpr std::uint16_t kQuickStopOption = 0x605A, kShutdownOption = 0x605B,
                        kFaultReactionOption = 0x605E, kSupportedModes = 0x6502, kIdentity = 0x1018,
                        kInterpolationPeriod = 0x60C2;
}  // namespace

const char* to_string(AxisState s) noexcept {
  switch (s) {
    case AxisState::kIdle:
      return "idle";
    case AxisState::kBooting:
      return "booting";
    case AxisState::kConfiguring:
      return "configuring";
    case AxisState::kStarting:
      return "starting";
    case AxisState::kEnabling:
      return "enabling";
    case AxisState::kOperational:
      return "operational";
    case AxisState::kFault:
      return "fault";
    case AxisState::kStopping:
      return "stopping";
  }
  return "?";
}

const char* to_string(AxisFault f) noexcept {
  switch (f) {
    case AxisFault::kNone:
      return "none";
    case AxisFault::kBootTimeout:
      return "boot-up timeout";
    case AxisFault::kWrongDevice:
      return "not a CiA 402 drive";
    case AxisFault::kConfigMismatch:
      return "drive does not match the joint map";
    case AxisFault::kSdoTimeout:
      return "SDO timeout";
    case AxisFault::kSdoAbort:
      return "SDO abort";
    case AxisFault::kEnableTimeout:
      return "enable timeout";
    case AxisFault::kPdoTimeout:
      return "TPDO timeout";
    case AxisFault::kHeartbeatLost:
      return "heartbeat lost";
    case AxisFault::kEmergency:
      return "EMCY";
    case AxisFault::kDriveFault:
      return "drive fault";
    case AxisFault::kRebooted:
      return "drive rebooted";
    case AxisFault::kBusOff:
      return "bus-off";
    case AxisFault::kPositionLimit:
      return "position limit";
    case AxisFault::kWrongMode:
      return "not in cyclic synchronous torque";
  }
  return "?";
}

BusLoad bus_load(const std::vector<const AxisConfig*>& drives, double rate_hz, double bitrate,
                 std::uint16_t master_heartbeat_ms, double limit) {
  BusLoad b;
  b.drives = static_cast<int>(drives.size());
  b.rate_hz = rate_hz;
  b.bitrate_bps = bitrate;
  // cyclic frames scale with the rate, heartbeats with time
  double cyc_n = 0.0, cyc_w = 0.0, hb_n = 0.0, hb_w = 0.0;  // bits per cycle / per second
  double per_drive_w = 0.0;
  const auto cyclic = [&](int bytes) {
    cyc_n += co::frame_bits_nominal(bytes);
    cyc_w += co::frame_bits_worst(bytes);
    b.frames_per_cycle += 1.0;
  };
  const auto heartbeat = [&](std::uint16_t ms) {
    if (ms == 0) return;
    hb_n += 1000.0 / ms * co::frame_bits_nominal(1);
    hb_w += 1000.0 / ms * co::frame_bits_worst(1);
    b.frames_per_cycle += 1000.0 / ms / rate_hz;
  };
  cyclic(0);  // SYNC
  heartbeat(master_heartbeat_ms);
  const double sync_w = cyc_w, master_hb_w = hb_w;
  for (const AxisConfig* d : drives) {
    cyclic(4);                       // RPDO1: controlword + target torque
    cyclic(8);                       // TPDO1: statusword + torque actual + position actual
    if (d->velocity_pdo) cyclic(4);  // TPDO2: velocity actual
    heartbeat(d->heartbeat_ms);
  }
  b.bits_nominal = cyc_n + hb_n / rate_hz;
  b.bits_worst = cyc_w + hb_w / rate_hz;
  const double cycle_bits = bitrate / rate_hz;
  b.load_nominal = b.bits_nominal / cycle_bits;
  b.load_worst = b.bits_worst / cycle_bits;
  if (!drives.empty())
    per_drive_w =
        (b.bits_worst - sync_w - master_hb_w / rate_hz) / static_cast<double>(drives.size());
  b.max_drives =
      per_drive_w > 0.0
          ? std::max(0, static_cast<int>(std::floor(
                            (limit * cycle_bits - sync_w - master_hb_w / rate_hz) / per_drive_w)))
          : 0;
  b.max_rate_hz = std::max(0.0, (limit * bitrate - hb_w) / cyc_w);
  return b;
}

// The bring-up's SDO transfers, in order (../shared/DRIVES.md section 4). What the profile lacks
// is left out; what CiA 402 leaves optional is tried and its absence logged.
std::vector<Cia402Master::Step> Cia402Master::configuration(const AxisConfig& c,
                                                            const MasterOptions& o) {
  using C = Step::Check;
  const DriveProfile& p = drive_profile(c.profile);
  const std::uint32_t n = c.node;
  std::vector<Step> s;
  const auto up = [&](std::uint16_t i, std::uint8_t sub, C check, bool optional = false,
                      std::uint32_t expect = 0) {
    s.push_back({true, i, sub, expect, 0, check, optional, 0});
  };
  const auto down = [&](std::uint16_t i, std::uint8_t sub, std::uint32_t v, std::uint8_t bytes,
                        bool optional = false, C check = C::kNone) {
    s.push_back({false, i, sub, v, bytes, check, optional, 0});
  };
  const auto rmw = [&](std::uint16_t i, std::uint8_t sub, std::uint32_t keep, std::uint32_t set,
                       bool optional) {
    s.push_back({false, i, sub, set, 4, C::kRmw, optional, keep});
  };
  // identity: a CiA 402 drive of the profile's vendor, and the modes it supports
  up(co::kDeviceType, 0, C::kDeviceType);
  up(kIdentity, 1, C::kVendor);
  up(co::kDeviceName, 0, C::kDeviceName, true);  // optional in CiA 301
  up(kSupportedModes, 0, C::kModes, true);
  // a drive in fault: one fault reset, on request (reset()), after the NMT reset communication
  // of the bring-up (an EPOS4's heartbeat fault 0x8130 needs both)
  // a drive still powered (a run that ended without confirming it off) is disabled first: in
  // pre-operational it would hold its last torque through the whole configuration
  up(co::kStatusword, 0, C::kFaultCheck);
  down(co::kControlword, 0, co::kCwDisableVoltage, 2, false, C::kIfFaultOrPowered);
  down(co::kControlword, 0, co::kCwFaultReset, 2, false, C::kIfFault);
  up(co::kStatusword, 0, C::kFaultPersists);
  // what the drive does on a quick stop, a shutdown, a fault and a lost master: torque off
  const OptionCodes& oc = p.options;
  const auto i16 = [](std::int16_t v) {
    return static_cast<std::uint32_t>(static_cast<std::uint16_t>(v));
  };
  down(kQuickStopOption, 0, i16(oc.quick_stop), 2, p.options_optional);
  down(kShutdownOption, 0, i16(oc.shutdown), 2, p.options_optional);
  down(kFaultReactionOption, 0, i16(oc.fault_reaction), 2, p.options_optional);
  down(co::kAbortConnection, 0, i16(oc.abort_connection), 2, p.options_optional);
  down(co::kModesOfOperation, 0, static_cast<std::uint32_t>(co::kCyclicSynchronousTorque), 1);
  // the drive's own torque limit at the joint map's (per mille of the rated torque, rounded up),
  // or its current limit in mA where the profile has no 0x6072
  if (p.has_max_torque)
    down(co::kMaxTorque, 0,
         static_cast<std::uint32_t>(std::min(
             32767.0, std::ceil(co::DriveScale{c.gear_ratio, c.rated_torque_nm, 1.0}.per_mille(
                          c.max_torque_nm)))),
         2);
  if (p.current_limit_index != 0)
    down(p.current_limit_index, p.current_limit_sub,
         static_cast<std::uint32_t>(
             std::ceil(c.max_torque_nm / c.gear_ratio / c.torque_constant_nm_per_a * 1000.0)),
         4);
  const auto period_us = static_cast<std::uint32_t>(std::lround(1e6 / o.rate_hz));
  if (p.interpolation_period) {
    // 0x60C2: value (u8) x 10^index s, exact: 1 ms = 1 x 10^-3, 250 us = 250 x 10^-6
    std::uint32_t value = period_us;
    int exponent = -6;
    while (value % 10 == 0 && exponent < -3) {
      value /= 10;
      ++exponent;
    }
    while (value > 255) {  // (a period with more than 3 significant digits: rounded)
      value = (value + 5) / 10;
      ++exponent;
    }
    down(kInterpolationPeriod, 1, value, 1);
    down(kInterpolationPeriod, 2, static_cast<std::uint32_t>(static_cast<std::uint8_t>(exponent)),
         1);
  }
  const auto mnm = static_cast<std::uint32_t>(std::lround(c.rated_torque_nm * 1000.0));
  if (p.rated_torque == RatedTorqueRule::kWrite) down(co::kRatedTorque, 0, mnm, 4);
  up(co::kRatedTorque, 0, C::kRatedTorque);
  // 0x1006 arms the drive's SYNC watchdog (CiA 301): a host stall longer than 1.5 periods faults
  // it, so it is written only on request; else 0 (off) where the drive has the object
  down(co::kCyclePeriod, 0, c.sync_watchdog ? period_us : 0, 4, !c.sync_watchdog);
  // PDOs: every one disabled (read-modify-write of bit 31), the two used mapped (sub 0 = 0, the
  // entries, the count), read back, and enabled with their COB-ID (TPDOs with bit 30 set: no RTR)
  const auto pdo = [&](std::uint16_t comm, std::uint16_t map, bool tpdo, bool used, canid_t id,
                       std::initializer_list<std::uint32_t> entries) {
    up(comm, 1, C::kRmwBase, !used);
    rmw(comm, 1, 0xFFFFFFFF, co::kCobIdInvalid, !used);
    if (!used) return;
    down(map, 0, 0, 1);
    std::uint8_t k = 0;
    for (const std::uint32_t e : entries) down(map, ++k, e, 4);
    down(map, 0, k, 1);
    down(comm, 2, 1, 1);  // every SYNC
    up(map, 0, C::kExpect, false, k);
    k = 0;
    for (const std::uint32_t e : entries) up(map, ++k, C::kExpect, false, e);
    rmw(comm, 1, tpdo ? 0u : kCobIdNoRtr, (tpdo ? kCobIdNoRtr : 0u) | id, false);
  };
  for (std::uint16_t k = 0; k < 4; ++k)
    pdo(static_cast<std::uint16_t>(co::kRpdoComm + k), static_cast<std::uint16_t>(co::kRpdoMap + k),
        false, k == 0, co::kRpdo1 + n,
        {co::mapping(co::kControlword, 0, 16), co::mapping(co::kTargetTorque, 0, 16)});
  pdo(co::kTpdoComm, co::kTpdoMap, true, true, co::kTpdo1 + n,
      {co::mapping(co::kStatusword, 0, 16), co::mapping(co::kTorqueActual, 0, 16),
       co::mapping(co::kPositionActual, 0, 32)});
  pdo(co::kTpdoComm + 1, co::kTpdoMap + 1, true, c.velocity_pdo, co::kTpdo2 + n,
      {co::mapping(co::kVelocityActual, 0, 32)});
  for (std::uint16_t k = 2; k < 4; ++k)
    pdo(static_cast<std::uint16_t>(co::kTpdoComm + k), static_cast<std::uint16_t>(co::kTpdoMap + k),
        true, false, 0, {});
  down(co::kProducerHeartbeat, 0, c.heartbeat_ms, 2);
  up(co::kModesDisplay, 0, C::kModeDisplay);
  up(co::kErrorRegister, 0, C::kErrorRegister);
  // last: the drive watches the master (0x6007 acts when its heartbeat stops for
  // drive_watchdog_ms), so a configuration refused before leaves no watch armed
  if (o.master_heartbeat_ms > 0 && o.drive_watchdog_ms > 0)
    down(co::kConsumerHeartbeat, 1,
         (static_cast<std::uint32_t>(o.master_node) << 16) | o.drive_watchdog_ms, 4);
  return s;
}

void Cia402Master::configure(Axis& a, Clock::time_point now) noexcept {
  using C = Step::Check;
  if (a.sdo.state() == SdoClient::State::kBusy) return;
  const Step& s = a.steps[a.step];
  char what[32];
  (void)a.sdo.describe(what, sizeof what);
  if (a.sdo.state() == SdoClient::State::kFailed) {
    if (a.sdo.timed_out() && ++a.sdo_tries < kSdoTries) {
      event("%s (node %u): %s: no answer in %lld ms; again (try %d of %d)", a.c.joint.c_str(),
            a.c.node, what, static_cast<long long>(o_.sdo_timeout.count()), a.sdo_tries + 1,
            kSdoTries);
      next_step(a, now);
      return;
    }
    if (s.optional && !a.sdo.timed_out()) {
      if (s.check == C::kRmwBase) a.rmw_valid = false;
      // an unused PDO the drive does not have, an optional object: fine, and logged
      if (s.check != C::kRmwBase && s.check != C::kRmw)
        event("%s (node %u): %s aborted: 0x%08X (%s): skipped (optional)", a.c.joint.c_str(),
              a.c.node, what, a.sdo.abort_code(), co::abort_text(a.sdo.abort_code()));
      ++a.step;
      a.sdo_tries = 0;
      next_step(a, now);
      return;
    }
    if (a.sdo.timed_out()) {
      fault(a, AxisFault::kSdoTimeout, "%s: no answer in %d tries of %lld ms", what, kSdoTries,
            static_cast<long long>(o_.sdo_timeout.count()));
    } else {
      fault(a, AxisFault::kSdoAbort, "%s aborted: 0x%08X (%s)", what, a.sdo.abort_code(),
            co::abort_text(a.sdo.abort_code()));
    }
    return;
  }
  if (a.sdo.state() != SdoClient::State::kDone) return;
  const std::uint32_t v = a.sdo.value();
  switch (s.check) {
    case C::kDeviceType:
      if ((v & 0xFFFF) != 402) {
        fault(a, AxisFault::kWrongDevice, "device type 0x%08X is not a CiA 402 drive", v);
        return;
      }
      break;
    case C::kVendor:
      a.s.vendor_id = v;
      if (a.p->vendor_id != 0 && v != a.p->vendor_id) {
        fault(a, AxisFault::kWrongDevice,
              "the joint map says profile %s (%s, vendor 0x%08X); the drive's vendor id "
              "(0x1018:01) is 0x%08X",
              a.p->name, a.p->family, a.p->vendor_id, v);
        return;
      }
      break;
    case C::kDeviceName: {
      const auto d = a.sdo.data();
      const std::size_t n = std::min(d.size(), a.s.device_name.size() - 1);
      std::copy_n(d.begin(), n, a.s.device_name.begin());
      a.s.device_name[n] = '\0';
      break;
    }
    case C::kModes:
      if (!(v & (1u << 9))) {
        fault(a, AxisFault::kWrongMode,
              "the drive does not support cyclic synchronous torque (0x6502 = 0x%08X, bit 9 "
              "clear)",
              v);
        return;
      }
      break;
    case C::kFaultCheck:
      a.persist_deadline = {};
      if (co::powered(static_cast<std::uint16_t>(v))) {
        a.powered_at_bringup = true;
        event("%s: the drive is powered at bring-up (statusword 0x%04X): disable voltage first",
              a.c.joint.c_str(), v);
      }
      if (co::decode_statusword(static_cast<std::uint16_t>(v)) == DriveState::kFault) {
        if (!a.reset_requested) {
          fault(a, AxisFault::kDriveFault,
                "the drive is in fault at bring-up (statusword 0x%04X, last EMCY 0x%04X); "
                "reset() (SIGUSR1) sends one fault reset",
                v, a.s.emcy_code);
          return;
        }
        a.fault_at_bringup = true;
        event("%s: the drive is in fault (statusword 0x%04X): one fault reset (requested)",
              a.c.joint.c_str(), v);
      }
      break;
    case C::kFaultPersists: {
      const auto sw = static_cast<std::uint16_t>(v);
      const bool still = co::decode_statusword(sw) == DriveState::kFault || co::powered(sw);
      if (still) {
        // the drive takes its time: read again until the mode timeout
        if (a.persist_deadline == Clock::time_point{}) a.persist_deadline = now + mode_timeout(a);
        if (now < a.persist_deadline) {
          next_step(a, now);
          return;
        }
      }
      if (co::powered(sw)) {
        fault(a, AxisFault::kDriveFault,
              "the drive stays powered after disable voltage (statusword 0x%04X)", sw);
        return;
      }
      if (co::decode_statusword(sw) == DriveState::kFault) {
        fault(a, AxisFault::kDriveFault,
              "the drive is still in fault after one fault reset (statusword 0x%04X): its cause "
              "persists",
              v);
        return;
      }
      break;
    }
    case C::kRatedTorque: {
      const double drive = v / 1000.0;
      const double map = a.c.rated_torque_nm;
      if (std::abs(drive - map) > a.p->rated_torque_tolerance * map) {
        fault(a, AxisFault::kConfigMismatch,
              "the drive's rated torque (0x6076) is %u mNm, the joint map says %.0f mNm (more "
              "than %.0f %% apart)",
              v, map * 1000.0, 100.0 * a.p->rated_torque_tolerance);
        return;
      }
      // the drive's value is the unit of its torques
      a.s.rated_torque_drive_nm = drive;
      break;
    }
    case C::kRmwBase:
      a.rmw_base = v;
      a.rmw_valid = true;
      break;
    case C::kExpect:
      if (v != s.value) {
        fault(a, AxisFault::kConfigMismatch, "%s reads back 0x%08X, 0x%08X was written", what, v,
              s.value);
        return;
      }
      break;
    case C::kModeDisplay:
      if (static_cast<std::int8_t>(v) != co::kCyclicSynchronousTorque) {
        if (a.mode_deadline == Clock::time_point{}) a.mode_deadline = now + mode_timeout(a);
        if (now < a.mode_deadline) {
          next_step(a, now);  // the same upload again: the mode change takes time
          return;
        }
        fault(a, AxisFault::kWrongMode,
              "0x6061 shows mode %d, not 10 (cyclic synchronous torque), %lld ms after 0x6060 "
              "was written",
              static_cast<int>(static_cast<std::int8_t>(v)),
              static_cast<long long>(mode_timeout(a).count()));
        return;
      }
      break;
    case C::kErrorRegister:
      if (v != 0)
        event("%s (node %u): error register 0x%02X latched before NMT start", a.c.joint.c_str(),
              a.c.node, v);
      break;
    case C::kNone:
    case C::kIfFault:
    case C::kIfFaultOrPowered:
    case C::kRmw:
      break;
  }
  ++a.step;
  a.sdo_tries = 0;
  next_step(a, now);
}

}  // namespace exo::hil
