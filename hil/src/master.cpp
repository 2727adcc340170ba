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
constexpr std::uint16_t kSwRemote = 0x0200;         ///< statusword bit 9
constexpr std::uint16_t kSwFollowsTarget = 0x1000;  ///< bit 12 in the cyclic synchronous modes
}  // namespace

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

void Cia402Master::make_safe(Axis& a, Clock::time_point now) noexcept {
  if (a.s.unpowered) return;
  CanBus& bus = *buses_[a.c.bus];
  const DriveState d = co::decode_statusword(a.s.statusword);
  if (a.fresh_tpdo && a.s.feedback_cycle > a.safe_since_cycle && co::unpowered(a.s.statusword)) {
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
  if (co::unpowered(sw)) {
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
