// hil/src/master.cpp
#include "exo/hil/master.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>

namespace exo::hil {

namespace co = canopen;
using co::DriveState;

namespace {
constexpr std::uint32_t kCobIdNoRtr = 0x40000000;  ///< bit 30 of a TPDO's COB-ID: no RTR
constexpr std::uint16_t kQuickStopOption = 0x605A, kShutdownOption = 0x605B,
                        kFaultReactionOption = 0x605E, kSupportedModes = 0x6502, kIdentity = 0x1018,
                        kInterpolationPeriod = 0x60C2;
constexpr std::uint16_t kSwRemote = 0x0200;         ///< statusword bit 9
constexpr std::uint16_t kSwFollowsTarget = 0x1000;  ///< bit 12 in the cyclic synchronous modes
/// The statusword shows a state without voltage on the motor: not ready to switch on, switch on
/// disabled or fault, by their exact CiA 402 patterns (an undefined pattern is not taken as one)
bool unpowered(std::uint16_t sw) noexcept {
  const std::uint16_t s = sw & 0x4F;
  return s == 0x00 || s == 0x40 || s == 0x08;
}
/// ready to switch on .. quick stop active, fault reaction active: the motor may hold torque
bool powered(std::uint16_t sw) noexcept { return !unpowered(sw); }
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

Cia402Master::Cia402Master(std::vector<CanBus*> buses, std::vector<AxisConfig> axes,
                           MasterOptions options)
    : buses_(std::move(buses)), o_(options) {
  period_ = std::chrono::microseconds(static_cast<long>(std::lround(1e6 / o_.rate_hz)));
  axes_.reserve(axes.size());
  for (AxisConfig& c : axes) {
    Axis a;
    a.c = std::move(c);
    a.p = &drive_profile(a.c.profile);
    a.s.rated_torque_drive_nm = a.c.rated_torque_nm;
    a.s.position_offset_rad = a.c.position_offset_rad;
    a.sdo.set_node(a.c.node);
    a.steps = configuration(a.c, o_);
    axes_.push_back(std::move(a));
  }
}

std::chrono::milliseconds Cia402Master::boot_timeout(const Axis& a) const noexcept {
  return o_.boot_timeout.count() > 0 ? o_.boot_timeout : a.p->boot_timeout;
}
std::chrono::milliseconds Cia402Master::enable_timeout(const Axis& a) const noexcept {
  return o_.enable_timeout.count() > 0 ? o_.enable_timeout : a.p->enable_timeout;
}
std::chrono::milliseconds Cia402Master::mode_timeout(const Axis& a) const noexcept {
  return o_.mode_timeout.count() > 0 ? o_.mode_timeout : a.p->mode_timeout;
}

co::DriveScale Cia402Master::scale(const Axis& a) noexcept {
  return {a.c.gear_ratio, a.s.rated_torque_drive_nm, a.c.encoder_counts_per_rev};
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

void Cia402Master::event(const char* fmt, ...) noexcept {
  const std::size_t tail = ev_tail_.load(std::memory_order_relaxed);
  const std::size_t next = (tail + 1) % events_.size();
  if (next == ev_head_.load(std::memory_order_acquire)) {
    ++events_lost_;
    return;
  }
  MasterEvent& e = events_[tail];
  e.cycle = cycle_;
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(e.text.data(), e.text.size(), fmt, ap);
  va_end(ap);
  ev_tail_.store(next, std::memory_order_release);
}

bool Cia402Master::next_event(MasterEvent& e) noexcept {
  const std::size_t head = ev_head_.load(std::memory_order_relaxed);
  if (head == ev_tail_.load(std::memory_order_acquire)) return false;
  e = events_[head];
  ev_head_.store((head + 1) % events_.size(), std::memory_order_release);
  return true;
}

void Cia402Master::fault(Axis& a, AxisFault f, const char* fmt, ...) noexcept {
  if (a.s.state == AxisState::kFault) return;
  // still booting (nothing has answered): nothing to switch off; else the drive is confirmed
  // unpowered by a TPDO or by SDO (make_safe), whether or not it was NMT-started
  a.s.unpowered = a.s.state == AxisState::kBooting;
  a.s.state = AxisState::kFault;
  a.s.fault = f;
  a.s.fault_cycle = cycle_;
  a.s.tau_command_nm = 0.0;
  a.s.disabled_by_sdo = false;
  a.target_pm = 0;
  a.safe_since_cycle = cycle_;
  a.sdo_fallback = false;
  a.sdo_fallback_noted = false;
  a.sdo.clear();
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(a.s.detail.data(), a.s.detail.size(), fmt, ap);
  va_end(ap);
  event("%s (bus %s, node %u): %s: %s; zero torque, disable voltage, until reset",
        a.c.joint.c_str(), buses_[a.c.bus]->name().c_str(), a.c.node, to_string(f),
        a.s.detail.data());
}

void Cia402Master::begin_boot(Axis& a, Clock::time_point now) noexcept {
  a.s.state = AxisState::kBooting;
  a.s.fault = AxisFault::kNone;
  a.started = false;
  a.boot_restarts = 0;
  a.s.detail[0] = '\0';
  a.s.emcy_code = 0;
  a.s.unpowered = false;
  a.s.disabled_by_sdo = false;
  a.step = 0;
  a.sdo_tries = 0;
  a.have_feedback = false;
  a.fresh_tpdo = false;
  a.fault_at_bringup = false;
  a.powered_at_bringup = false;
  a.rmw_valid = false;
  a.mode_deadline = {};
  a.sdo.clear();
  a.deadline = now + boot_timeout(a);
  (void)buses_[a.c.bus]->send(co::nmt(co::NmtCommand::kResetCommunication, a.c.node));
  ++sent_;
}

void Cia402Master::start(Clock::time_point now) noexcept {
  next_master_heartbeat_ = now;
  for (Axis& a : axes_) {
    a.tries = 0;
    a.reset_requested = false;
    a.homed = false;
    a.homing_lost = false;
    a.rehome_on_reset = false;
    begin_boot(a, now);
  }
}

void Cia402Master::reset(Clock::time_point now) noexcept {
  for (Axis& a : axes_) {
    if (a.s.state != AxisState::kFault) continue;
    event(
        "%s: reset requested after %s: NMT reset communication, one fault reset if the drive "
        "is in fault, bring-up",
        a.c.joint.c_str(), to_string(a.s.fault));
    if (a.rehome_on_reset) {
      a.rehome_on_reset = false;
      a.homing_lost = false;
      a.homed = false;
      event("%s: homing again: the joint must be in its home pose (%.4f rad) now",
            a.c.joint.c_str(), a.c.home_position_rad);
    }
    a.tries = 0;
    a.reset_requested = true;
    begin_boot(a, now);
  }
}

void Cia402Master::start_nmt(Axis& a, Clock::time_point now) noexcept {
  (void)buses_[a.c.bus]->send(co::nmt(co::NmtCommand::kStart, a.c.node));
  ++sent_;
  a.started = true;
  a.s.nmt = co::NmtState::kOperational;
  a.s.state = AxisState::kStarting;
  a.fresh_tpdo = false;
  a.deadline = now + enable_timeout(a);
}

void Cia402Master::next_step(Axis& a, Clock::time_point now) noexcept {
  using C = Step::Check;
  CanBus& bus = *buses_[a.c.bus];
  // steps that do not apply in this bring-up
  while (a.step < a.steps.size()) {
    const Step& s = a.steps[a.step];
    const bool either = a.fault_at_bringup || a.powered_at_bringup;
    const bool skip =
        (s.check == C::kIfFault && !a.fault_at_bringup) ||
        ((s.check == C::kIfFaultOrPowered || s.check == C::kFaultPersists) && !either) ||
        (s.check == C::kRmw && !a.rmw_valid);
    if (!skip) break;
    ++a.step;
  }
  if (a.step >= a.steps.size()) {
    start_nmt(a, now);
    return;
  }
  const Step& s = a.steps[a.step];
  const auto timeout = std::chrono::duration_cast<std::chrono::microseconds>(o_.sdo_timeout);
  a.sdo.clear();
  if (s.upload) {
    (void)a.sdo.upload(bus, s.index, s.sub, now, timeout);
  } else {
    const std::uint32_t v = s.check == C::kRmw ? (a.rmw_base & s.keep) | s.value : s.value;
    (void)a.sdo.download_value(bus, s.index, s.sub, v, s.bytes, now, timeout);
  }
  ++sent_;
}

void Cia402Master::handle(std::size_t b, const can_frame& f, Clock::time_point now) noexcept {
  CanBus& bus = *buses_[b];
  if (f.can_id & CAN_ERR_FLAG) {
    if (f.can_id & CAN_ERR_BUSOFF) {
      for (Axis& a : axes_)
        if (a.c.bus == b && a.s.state != AxisState::kIdle && a.s.state != AxisState::kStopping)
          fault(a, AxisFault::kBusOff, "bus %s went bus-off", bus.name().c_str());
    } else if (f.can_id & CAN_ERR_RESTARTED) {
      event("bus %s: controller restarted after bus-off", bus.name().c_str());
    }
    return;
  }
  if (f.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG)) return;
  const canid_t fn = co::function(f.can_id);
  const std::uint8_t node = co::node_of(f.can_id);
  Axis* ap = nullptr;
  for (Axis& a : axes_)
    if (a.c.bus == b && a.c.node == node) ap = &a;
  if (!ap || node == 0) return;
  Axis& a = *ap;
  if (fn == co::kHeartbeat) {
    if (f.can_dlc < 1) return;
    const auto st = static_cast<co::NmtState>(f.data[0] & 0x7F);
    if (st == co::NmtState::kBootUp) {
      ++a.s.boots;
      a.s.nmt = co::NmtState::kPreOperational;
      const bool restart =
          (a.s.state == AxisState::kConfiguring || a.s.state == AxisState::kStarting) &&
          a.boot_restarts < 3;
      if (a.s.state == AxisState::kBooting || restart) {
        if (restart) {
          // a second boot-up while configuring (the drive was booting when it got the NMT
          // reset): its settings are gone, configure again from the start
          ++a.boot_restarts;
          if (a.homed) a.homing_lost = true;
          event("%s (node %u): boot-up frame while %s: configuring again", a.c.joint.c_str(),
                a.c.node, to_string(a.s.state));
          a.started = false;
        }
        // a self-starting drive (0x1F80) may be operational already, and refuse PDO
        // configuration there (0x08000022): pre-operational first
        (void)bus.send(co::nmt(co::NmtCommand::kPreOperational, a.c.node));
        ++sent_;
        a.s.state = AxisState::kConfiguring;
        a.step = 0;
        a.sdo_tries = 0;
        a.fault_at_bringup = false;
        a.powered_at_bringup = false;
        a.mode_deadline = {};
        a.have_feedback = false;
        a.sdo.clear();
        next_step(a, now);
      } else if (a.s.state == AxisState::kFault) {
        if (a.homed) a.homing_lost = true;
        if (a.s.fault == AxisFault::kPdoTimeout || a.s.fault == AxisFault::kHeartbeatLost) {
          a.s.fault = AxisFault::kRebooted;
          event("%s: boot-up frame: the drive restarted (it stays off until reset)",
                a.c.joint.c_str());
        }
      } else if (a.s.state != AxisState::kIdle && a.s.state != AxisState::kStopping) {
        if (a.homed) a.homing_lost = true;
        fault(a, AxisFault::kRebooted, "boot-up frame in state %s: the drive restarted",
              to_string(a.s.state));
      }
      return;
    }
    a.s.nmt = st;
    a.last_heartbeat = now;
    a.s.last_heartbeat_cycle = cycle_;
    if (a.s.state == AxisState::kOperational && st != co::NmtState::kOperational)
      fault(a, AxisFault::kDriveFault, "drive left NMT operational (heartbeat says %s)",
            co::to_string(st));
    return;
  }
  if (fn == co::kSdoTx) {
    (void)a.sdo.on_frame(bus, f, now);
    return;
  }
  if (fn == co::kTpdo1 && f.can_dlc == 8) {
    a.s.statusword = co::get_u16(f.data);
    const auto pm = static_cast<std::int16_t>(co::get_u16(f.data + 2));
    const auto pos = static_cast<std::int32_t>(co::get_u32(f.data + 4));
    const co::DriveScale sc = scale(a);
    const double dir = a.c.direction < 0 ? -1.0 : 1.0;
    a.s.tau_nm = dir * sc.torque_nm(pm);
    a.s.current_a = a.s.tau_nm / a.c.gear_ratio / a.c.torque_constant_nm_per_a;
    const double per_count = sc.rad_per_count();
    if (a.homing_lost && a.s.state == AxisState::kStarting) {
      // the drive rebooted since it was homed: an incremental encoder starts over, so the
      // offset is stale; homing again needs the joint in its home pose, which only the person
      // at the bench knows: a second reset() says so
      a.rehome_on_reset = true;
      fault(a, AxisFault::kConfigMismatch,
            "the drive rebooted since it was homed: its position is lost; put the joint in its "
            "home pose (%.4f rad), then reset again to home it there",
            a.c.home_position_rad);
      return;
    }
    if (a.c.home_at_power_on && !a.homed) {
      // homing: this first position is the joint map's home pose
      a.homed = true;
      a.s.position_offset_rad = a.c.home_position_rad - dir * pos * per_count;
      event("%s: homed: drive position %d counts is %.4f rad (offset %.4f rad)", a.c.joint.c_str(),
            pos, a.c.home_position_rad, a.s.position_offset_rad);
    }
    if (!a.c.velocity_pdo) {
      // one TPDO1 per SYNC (transmission type 1): the difference of two over the cycles between
      // them (a lost one spans two); the counter may wrap, so the difference is modulo 2^32
      const auto diff = static_cast<std::int32_t>(static_cast<std::uint32_t>(pos) -
                                                  static_cast<std::uint32_t>(a.last_position));
      const std::uint64_t cycles = std::max<std::uint64_t>(1, cycle_ - a.s.feedback_cycle);
      a.s.qdot_radps =
          a.have_feedback ? dir * diff * per_count * o_.rate_hz / static_cast<double>(cycles) : 0.0;
    }
    a.last_position = pos;
    a.s.q_rad = dir * pos * per_count + a.s.position_offset_rad;
    a.s.feedback_cycle = cycle_;
    a.have_feedback = true;
    a.fresh_tpdo = true;
    return;
  }
  if (fn == co::kTpdo2 && f.can_dlc >= 4 && a.c.velocity_pdo) {
    const auto vel = static_cast<std::int32_t>(co::get_u32(f.data));
    const double unit = a.c.velocity_counts_per_unit > 0.0
                            ? a.c.velocity_counts_per_unit
                            : counts_per_s_per_unit(a.p->velocity_unit, a.c.encoder_counts_per_rev);
    a.s.qdot_radps = (a.c.direction < 0 ? -1.0 : 1.0) * vel * unit * scale(a).rad_per_count();
    return;
  }
  if (fn == co::kEmcyBase && f.can_id != co::kSync && f.can_dlc >= 3) {
    const std::uint16_t code = co::get_u16(f.data);
    const std::uint8_t reg = f.data[2];
    ++a.s.emcys;
    if (code == 0) {
      event("%s: EMCY error reset (error register 0x%02X)", a.c.joint.c_str(), reg);
      return;
    }
    a.s.emcy_code = code;
    // before operation an EMCY is logged: a drive may send one at boot (Ingenia: 0x8110); a
    // fault it stands for shows in the statusword read at bring-up. In operation the generic
    // error bit of the error register (0x1001) switches the joint off; a warning is logged.
    if (a.s.state == AxisState::kOperational && (reg & 0x01)) {
      fault(a, AxisFault::kEmergency, "EMCY 0x%04X, error register 0x%02X", code, reg);
    } else {
      event("%s (node %u): EMCY 0x%04X, error register 0x%02X, while %s: logged", a.c.joint.c_str(),
            a.c.node, code, reg, to_string(a.s.state));
    }
  }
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
      if (powered(static_cast<std::uint16_t>(v))) {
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
      const bool still = co::decode_statusword(sw) == DriveState::kFault || powered(sw);
      if (still) {
        // the drive takes its time: read again until the mode timeout
        if (a.persist_deadline == Clock::time_point{}) a.persist_deadline = now + mode_timeout(a);
        if (now < a.persist_deadline) {
          next_step(a, now);
          return;
        }
      }
      if (powered(sw)) {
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

void Cia402Master::make_safe(Axis& a, Clock::time_point now) noexcept {
  if (a.s.unpowered) return;
  CanBus& bus = *buses_[a.c.bus];
  const DriveState d = co::decode_statusword(a.s.statusword);
  if (a.fresh_tpdo && a.s.feedback_cycle > a.safe_since_cycle && unpowered(a.s.statusword)) {
    a.s.unpowered = true;
    event("%s: the drive is unpowered: %s (statusword 0x%04X)", a.c.joint.c_str(), co::to_string(d),
          a.s.statusword);
    return;
  }
  // no TPDO confirms it: the PDO path is lost (a drive in pre-operational, a dead link), so the
  // controlword goes by SDO, which a drive also serves in pre-operational
  if (cycle_ - a.safe_since_cycle < static_cast<std::uint64_t>(o_.pdo_timeout_cycles)) return;
  if (a.sdo.state() == SdoClient::State::kBusy) return;
  const auto timeout = std::chrono::duration_cast<std::chrono::microseconds>(o_.sdo_timeout);
  if (!a.sdo_fallback_noted) {
    a.sdo_fallback_noted = true;
    event("%s: no TPDO confirms the drive is off: disable voltage by SDO (0x6040 = 0x0000)",
          a.c.joint.c_str());
  }
  if (!a.sdo_fallback || a.sdo.state() == SdoClient::State::kFailed) {
    // (again after a failed transfer: a drive that answers nothing is unpowered or gone)
    a.sdo_fallback = true;
    a.sdo.clear();
    (void)a.sdo.download_value(bus, co::kControlword, 0, co::kCwDisableVoltage, 2, now, timeout);
    ++sent_;
    return;
  }
  if (a.sdo.state() != SdoClient::State::kDone) return;
  if (!a.sdo.uploading()) {
    a.sdo.clear();
    (void)a.sdo.upload(bus, co::kStatusword, 0, now, timeout);
    ++sent_;
    return;
  }
  const auto sw = static_cast<std::uint16_t>(a.sdo.value());
  a.sdo.clear();
  if (unpowered(sw)) {
    a.s.statusword = sw;
    a.s.unpowered = true;
    a.s.disabled_by_sdo = true;
    event("%s: disabled by SDO: the drive is %s (statusword 0x%04X)", a.c.joint.c_str(),
          co::to_string(co::decode_statusword(sw)), sw);
  } else {
    a.sdo_fallback = false;  // write it again
  }
}

void Cia402Master::stopping(Axis& a, Clock::time_point now) noexcept {
  CanBus& bus = *buses_[a.c.bus];
  const auto idle = [&](const char* how) {
    (void)bus.send(co::nmt(co::NmtCommand::kPreOperational, a.c.node));
    ++sent_;
    a.s.state = AxisState::kIdle;
    a.started = false;
    event("%s: %s, NMT pre-operational (end of run)", a.c.joint.c_str(), how);
  };
  if (a.stop_phase == 0) {
    make_safe(a, now);
    if (a.s.unpowered) {
      a.stop_phase = 1;
      a.stop_deadline = now + 2 * o_.sdo_timeout;
      a.sdo.clear();
      // the drive's watch of the master off, or it faults when the heartbeat stops
      (void)a.sdo.download_value(
          bus, co::kConsumerHeartbeat, 1, 0, 4, now,
          std::chrono::duration_cast<std::chrono::microseconds>(o_.sdo_timeout));
      ++sent_;
    } else if (now >= a.stop_deadline) {
      idle("not confirmed unpowered: its heartbeat watch left armed");
    }
    return;
  }
  if (a.sdo.state() == SdoClient::State::kBusy && now < a.stop_deadline) return;
  if (a.sdo.state() == SdoClient::State::kDone) {
    idle("disabled (confirmed), heartbeat watch off (0x1016:01 = 0)");
  } else {
    idle("disabled (confirmed); the heartbeat watch could not be turned off");
  }
}

void Cia402Master::supervise(Axis& a, Clock::time_point now) noexcept {
  CanBus& bus = *buses_[a.c.bus];
  a.sdo.poll(bus, now);
  switch (a.s.state) {
    case AxisState::kBooting:
      if (now >= a.deadline) {
        if (++a.tries >= o_.boot_tries) {
          fault(a, AxisFault::kBootTimeout, "no boot-up frame after %d NMT resets, %lld ms each",
                a.tries, static_cast<long long>(boot_timeout(a).count()));
        } else {
          event("%s (node %u): no boot-up frame after %lld ms; NMT reset again (try %d of %d)",
                a.c.joint.c_str(), a.c.node, static_cast<long long>(boot_timeout(a).count()),
                a.tries + 1, o_.boot_tries);
          const int tries = a.tries;
          begin_boot(a, now);
          a.tries = tries;
        }
      }
      break;
    case AxisState::kConfiguring:
      configure(a, now);
      break;
    case AxisState::kStarting:
      if (a.fresh_tpdo) {
        a.s.state = AxisState::kEnabling;
        a.deadline = now + enable_timeout(a);
        a.last_heartbeat = now;
      } else if (now >= a.deadline) {
        fault(a, AxisFault::kEnableTimeout, "no TPDO in %lld ms after NMT start",
              static_cast<long long>(enable_timeout(a).count()));
      }
      break;
    case AxisState::kEnabling: {
      const DriveState d = co::decode_statusword(a.s.statusword);
      const bool follows =
          (a.s.statusword & (kSwRemote | kSwFollowsTarget)) == (kSwRemote | kSwFollowsTarget);
      if (d == DriveState::kOperationEnabled && follows) {
        a.s.state = AxisState::kOperational;
        a.last_heartbeat = now;
        event("%s (bus %s, node %u, \"%s\", %s): operation enabled, cyclic synchronous torque",
              a.c.joint.c_str(), bus.name().c_str(), a.c.node, a.s.device_name.data(), a.p->name);
      } else if (d == DriveState::kFault) {
        fault(a, AxisFault::kDriveFault,
              "the drive went to fault while enabling (statusword "
              "0x%04X, last EMCY 0x%04X)",
              a.s.statusword, a.s.emcy_code);
      } else if (now >= a.deadline) {
        if (d == DriveState::kOperationEnabled) {
          fault(a, AxisFault::kWrongMode,
                "operation enabled but %s (statusword 0x%04X) after %lld ms",
                (a.s.statusword & kSwRemote) ? "the target torque ignored (bit 12 clear)"
                                             : "not remote (bit 9 clear)",
                a.s.statusword, static_cast<long long>(enable_timeout(a).count()));
        } else {
          fault(a, AxisFault::kEnableTimeout, "still %s (statusword 0x%04X) after %lld ms",
                co::to_string(d), a.s.statusword,
                static_cast<long long>(enable_timeout(a).count()));
        }
      }
      break;
    }
    case AxisState::kOperational: {
      if (cycle_ - a.s.feedback_cycle >= static_cast<std::uint64_t>(o_.pdo_timeout_cycles)) {
        fault(a, AxisFault::kPdoTimeout, "no TPDO1 for %d cycles (last in cycle %llu)",
              o_.pdo_timeout_cycles, static_cast<unsigned long long>(a.s.feedback_cycle));
        break;
      }
      if (a.c.heartbeat_ms > 0 &&
          now - a.last_heartbeat > std::chrono::microseconds(a.c.heartbeat_ms * 1500)) {
        fault(a, AxisFault::kHeartbeatLost, "no heartbeat for %.0f ms (its period is %u ms)",
              std::chrono::duration<double, std::milli>(now - a.last_heartbeat).count(),
              a.c.heartbeat_ms);
        break;
      }
      const DriveState d = co::decode_statusword(a.s.statusword);
      if (d != DriveState::kOperationEnabled) {
        fault(a, AxisFault::kDriveFault, "the drive is %s (statusword 0x%04X)", co::to_string(d),
              a.s.statusword);
        break;
      }
      if (!(a.s.statusword & kSwFollowsTarget)) {
        fault(a, AxisFault::kWrongMode,
              "the drive stopped following the target torque (statusword 0x%04X, bit 12 clear)",
              a.s.statusword);
        break;
      }
      if (a.s.q_rad < a.c.min_position_rad || a.s.q_rad > a.c.max_position_rad)
        fault(a, AxisFault::kPositionLimit, "position %.3f rad outside [%.3f, %.3f]", a.s.q_rad,
              a.c.min_position_rad, a.c.max_position_rad);
      break;
    }
    case AxisState::kFault:
      make_safe(a, now);
      break;
    case AxisState::kStopping:
      stopping(a, now);
      break;
    case AxisState::kIdle:
      break;
  }
}

void Cia402Master::receive(Clock::time_point now) noexcept {
  can_frame f{};
  for (Axis& a : axes_) a.fresh_tpdo = false;
  for (std::size_t b = 0; b < buses_.size(); ++b) {
    while (buses_[b]->receive(f, std::chrono::microseconds(0))) {
      ++received_;
      handle(b, f, now);
    }
  }
  for (Axis& a : axes_) supervise(a, now);
}

void Cia402Master::set_torque(std::size_t i, double tau_nm) noexcept {
  Axis& a = axes_[i];
  if (a.s.state != AxisState::kOperational || !std::isfinite(tau_nm)) {
    a.s.tau_command_nm = 0.0;
    a.target_pm = 0;
    return;
  }
  const double tau = std::clamp(tau_nm, -a.c.max_torque_nm, a.c.max_torque_nm);
  const co::DriveScale sc = scale(a);
  const double dir = a.c.direction < 0 ? -1.0 : 1.0;
  a.target_pm =
      static_cast<std::int16_t>(std::clamp(std::lround(dir * sc.per_mille(tau)), -32767L, 32767L));
  a.s.tau_command_nm = dir * sc.torque_nm(a.target_pm);
}

void Cia402Master::transmit(Clock::time_point now) noexcept {
  for (Axis& a : axes_) {
    std::uint16_t cw = co::kCwShutdown;
    std::int16_t target = 0;
    switch (a.s.state) {
      case AxisState::kStarting:
        cw = co::kCwShutdown;
        break;
      case AxisState::kEnabling:
        switch (co::decode_statusword(a.s.statusword)) {
          case DriveState::kReadyToSwitchOn:
            cw = co::kCwSwitchOn;
            break;
          case DriveState::kSwitchedOn:
          case DriveState::kOperationEnabled:
            cw = co::kCwEnableOperation;
            break;
          case DriveState::kQuickStopActive:
          case DriveState::kFault:
            // (a fault is reset only on request, by SDO in pre-operational: supervise() ends
            // the bring-up)
            cw = co::kCwDisableVoltage;
            break;
          default:
            cw = co::kCwShutdown;
            break;
        }
        break;
      case AxisState::kOperational:
        cw = co::kCwEnableOperation;
        target = a.target_pm;
        break;
      case AxisState::kFault:
      case AxisState::kStopping:
        // zero torque and disable voltage: valid from every powered state, quick stop active
        // included (a shutdown word is not, and a drive with 0x605A = 5..8 stays energised)
        if (!a.started) continue;
        cw = co::kCwDisableVoltage;
        break;
      default:
        continue;
    }
    can_frame f = make_frame(co::kRpdo1 + a.c.node, {0, 0, 0, 0});
    co::put_u16(f.data, cw);
    co::put_u16(f.data + 2, static_cast<std::uint16_t>(target));
    (void)buses_[a.c.bus]->send(f);
    ++sent_;
  }
  const bool heartbeat = o_.master_heartbeat_ms > 0 && now >= next_master_heartbeat_;
  if (heartbeat) next_master_heartbeat_ = now + std::chrono::milliseconds(o_.master_heartbeat_ms);
  for (CanBus* bus : buses_) {
    (void)bus->send(co::sync());
    ++sent_;
    if (heartbeat) {
      (void)bus->send(co::heartbeat(o_.master_node, co::NmtState::kOperational));
      ++sent_;
    }
  }
  sent_last_ = sent_;
  received_last_ = received_;
  sent_ = received_ = 0;
  ++cycle_;
}

void Cia402Master::shutdown(Clock::time_point now) noexcept {
  for (Axis& a : axes_) {
    if (a.s.state == AxisState::kIdle || a.s.state == AxisState::kStopping) continue;
    a.s.tau_command_nm = 0.0;
    a.target_pm = 0;
    if (!a.started) {
      a.s.state = AxisState::kIdle;
      continue;
    }
    const bool was_safe = a.s.state == AxisState::kFault && a.s.unpowered;
    a.s.state = AxisState::kStopping;
    a.stop_phase = 0;
    a.stop_deadline = now + o_.stop_timeout;
    a.s.unpowered = was_safe;
    a.safe_since_cycle = cycle_;
    a.sdo_fallback = false;
    a.sdo_fallback_noted = false;
    a.sdo.clear();
    event("%s: end of run: zero torque, disable voltage", a.c.joint.c_str());
  }
}

bool Cia402Master::stopped() const noexcept {
  return std::all_of(axes_.begin(), axes_.end(),
                     [](const Axis& a) { return a.s.state == AxisState::kIdle; });
}

bool Cia402Master::all_operational() const noexcept {
  return std::all_of(axes_.begin(), axes_.end(),
                     [](const Axis& a) { return a.s.state == AxisState::kOperational; });
}

bool Cia402Master::settled() const noexcept {
  return std::all_of(axes_.begin(), axes_.end(), [](const Axis& a) {
    return a.s.state == AxisState::kOperational || a.s.state == AxisState::kFault;
  });
}

}  // namespace exo::hil
