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
co::DriveScale scale(const AxisConfig& c) noexcept {
  return {c.gear_ratio, c.rated_torque_nm, c.encoder_counts_per_rev};
}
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
    a.sdo.set_node(a.c.node);
    a.steps = configuration(a.c, o_);
    axes_.push_back(std::move(a));
  }
}

std::vector<Cia402Master::Step> Cia402Master::configuration(const AxisConfig& c,
                                                            const MasterOptions& o) {
  using C = Step::Check;
  const std::uint32_t n = c.node;
  std::vector<Step> s;
  const auto up = [&](std::uint16_t i, std::uint8_t sub, C check) {
    s.push_back({true, i, sub, 0, 0, check, {}});
  };
  const auto down = [&](std::uint16_t i, std::uint8_t sub, std::uint32_t v, std::uint8_t bytes) {
    s.push_back({false, i, sub, v, bytes, C::kNone, {}});
  };
  up(co::kDeviceType, 0, C::kDeviceType);
  up(co::kDeviceName, 0, C::kDeviceName);
  up(co::kRatedTorque, 0, C::kRatedTorque);
  s.push_back({false, co::kJointName, 0, 0, 0, C::kOptional, c.joint});
  down(co::kModesOfOperation, 0, static_cast<std::uint32_t>(co::kCyclicSynchronousTorque), 1);
  // the drive's own torque limit at the joint map's (per mille of the rated torque, rounded up)
  down(co::kMaxTorque, 0,
       static_cast<std::uint32_t>(std::min(
           32767.0, std::ceil(co::DriveScale{c.gear_ratio, c.rated_torque_nm, 1.0}.per_mille(
                        c.max_torque_nm)))),
       2);
  down(co::kCyclePeriod, 0, static_cast<std::uint32_t>(std::lround(1e6 / o.rate_hz)), 4);
  // RPDO1: controlword + target torque, taking effect at each SYNC
  down(co::kRpdoComm, 1, co::kCobIdInvalid | (co::kRpdo1 + n), 4);
  down(co::kRpdoMap, 0, 0, 1);
  down(co::kRpdoMap, 1, co::mapping(co::kControlword, 0, 16), 4);
  down(co::kRpdoMap, 2, co::mapping(co::kTargetTorque, 0, 16), 4);
  down(co::kRpdoMap, 0, 2, 1);
  down(co::kRpdoComm, 2, 1, 1);
  down(co::kRpdoComm, 1, co::kRpdo1 + n, 4);
  // TPDO1: statusword + torque actual + position actual, every SYNC
  down(co::kTpdoComm, 1, co::kCobIdInvalid | (co::kTpdo1 + n), 4);
  down(co::kTpdoMap, 0, 0, 1);
  down(co::kTpdoMap, 1, co::mapping(co::kStatusword, 0, 16), 4);
  down(co::kTpdoMap, 2, co::mapping(co::kTorqueActual, 0, 16), 4);
  down(co::kTpdoMap, 3, co::mapping(co::kPositionActual, 0, 32), 4);
  down(co::kTpdoMap, 0, 3, 1);
  down(co::kTpdoComm, 2, 1, 1);
  down(co::kTpdoComm, 1, co::kTpdo1 + n, 4);
  // TPDO2: velocity actual, every SYNC, or off
  down(co::kTpdoComm + 1, 1, co::kCobIdInvalid | (co::kTpdo2 + n), 4);
  if (c.velocity_pdo) {
    down(co::kTpdoMap + 1, 0, 0, 1);
    down(co::kTpdoMap + 1, 1, co::mapping(co::kVelocityActual, 0, 32), 4);
    down(co::kTpdoMap + 1, 0, 1, 1);
    down(co::kTpdoComm + 1, 2, 1, 1);
    down(co::kTpdoComm + 1, 1, co::kTpdo2 + n, 4);
  }
  down(co::kProducerHeartbeat, 0, c.heartbeat_ms, 2);
  // the drive watches the master: a fault when its heartbeat stops for 3 periods
  down(co::kAbortConnection, 0, 1, 2);
  if (o.master_heartbeat_ms > 0)
    down(co::kConsumerHeartbeat, 1,
         (static_cast<std::uint32_t>(o.master_node) << 16) | (3u * o.master_heartbeat_ms), 4);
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
  a.s.state = AxisState::kFault;
  a.s.fault = f;
  a.s.fault_cycle = cycle_;
  a.s.tau_command_nm = 0.0;
  a.target_pm = 0;
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(a.s.detail.data(), a.s.detail.size(), fmt, ap);
  va_end(ap);
  event("%s (bus %s, node %u): %s: %s; zero torque until reset", a.c.joint.c_str(),
        buses_[a.c.bus]->name().c_str(), a.c.node, to_string(f), a.s.detail.data());
}

void Cia402Master::begin_boot(Axis& a, Clock::time_point now) noexcept {
  a.s.state = AxisState::kBooting;
  a.s.fault = AxisFault::kNone;
  a.started = false;
  a.boot_restarts = 0;
  a.reset_noted = false;
  a.s.detail[0] = '\0';
  a.s.emcy_code = 0;
  a.step = 0;
  a.sdo_tries = 0;
  a.have_feedback = false;
  a.fresh_tpdo = false;
  a.sdo.clear();
  a.deadline = now + o_.boot_timeout;
  (void)buses_[a.c.bus]->send(co::nmt(co::NmtCommand::kResetCommunication, a.c.node));
  ++sent_;
}

void Cia402Master::start(Clock::time_point now) noexcept {
  next_master_heartbeat_ = now;
  for (Axis& a : axes_) {
    a.tries = 0;
    begin_boot(a, now);
  }
}

void Cia402Master::reset(Clock::time_point now) noexcept {
  for (Axis& a : axes_) {
    if (a.s.state != AxisState::kFault) continue;
    event("%s: reset requested after %s", a.c.joint.c_str(), to_string(a.s.fault));
    a.tries = 0;
    begin_boot(a, now);
  }
}

void Cia402Master::next_step(Axis& a, Clock::time_point now) noexcept {
  CanBus& bus = *buses_[a.c.bus];
  if (a.step >= a.steps.size()) {
    (void)bus.send(co::nmt(co::NmtCommand::kStart, a.c.node));
    ++sent_;
    a.started = true;
    a.s.nmt = co::NmtState::kOperational;
    a.s.state = AxisState::kStarting;
    a.fresh_tpdo = false;
    a.deadline = now + o_.enable_timeout;
    return;
  }
  const Step& s = a.steps[a.step];
  const auto timeout = std::chrono::duration_cast<std::chrono::microseconds>(o_.sdo_timeout);
  a.sdo.clear();
  if (s.upload) {
    (void)a.sdo.upload(bus, s.index, s.sub, now, timeout);
  } else if (!s.text.empty()) {
    (void)a.sdo.download(bus, s.index, s.sub,
                         {reinterpret_cast<const std::uint8_t*>(s.text.data()), s.text.size()}, now,
                         timeout);
  } else {
    (void)a.sdo.download_value(bus, s.index, s.sub, s.value, s.bytes, now, timeout);
  }
  ++sent_;
}

void Cia402Master::handle(std::size_t b, const can_frame& f, Clock::time_point now) noexcept {
  CanBus& bus = *buses_[b];
  if (f.can_id & CAN_ERR_FLAG) {
    if (f.can_id & CAN_ERR_BUSOFF) {
      for (Axis& a : axes_)
        if (a.c.bus == b && a.s.state != AxisState::kIdle)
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
      if (a.s.state == AxisState::kBooting) {
        a.s.state = AxisState::kConfiguring;
        a.step = 0;
        next_step(a, now);
      } else if ((a.s.state == AxisState::kConfiguring || a.s.state == AxisState::kStarting) &&
                 a.boot_restarts < 3) {
        // a second boot-up while configuring (the drive was booting when it got the NMT reset):
        // its settings are gone, configure again from the start
        ++a.boot_restarts;
        event("%s (node %u): boot-up frame while %s: configuring again", a.c.joint.c_str(),
              a.c.node, to_string(a.s.state));
        a.started = false;
        a.s.state = AxisState::kConfiguring;
        a.step = 0;
        a.sdo_tries = 0;
        a.sdo.clear();
        next_step(a, now);
      } else if (a.s.state == AxisState::kFault) {
        if (a.s.fault == AxisFault::kPdoTimeout || a.s.fault == AxisFault::kHeartbeatLost) {
          a.s.fault = AxisFault::kRebooted;
          event("%s: boot-up frame: the drive restarted (it stays off until reset)",
                a.c.joint.c_str());
        }
      } else if (a.s.state != AxisState::kIdle) {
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
    a.s.tau_nm = scale(a.c).torque_nm(pm);
    a.s.current_a = a.s.tau_nm / a.c.gear_ratio / a.c.torque_constant_nm_per_a;
    const double per_count = scale(a.c).rad_per_count();
    if (!a.c.velocity_pdo) {
      // one TPDO1 per SYNC (transmission type 1): the difference of two is one period; the
      // counter may wrap, so the difference is taken modulo 2^32
      const auto diff = static_cast<std::int32_t>(static_cast<std::uint32_t>(pos) -
                                                  static_cast<std::uint32_t>(a.last_position));
      a.s.qdot_radps = a.have_feedback ? diff * per_count * o_.rate_hz : 0.0;
    }
    a.last_position = pos;
    a.s.q_rad = pos * per_count;
    a.s.feedback_cycle = cycle_;
    a.have_feedback = true;
    a.fresh_tpdo = true;
    return;
  }
  if (fn == co::kTpdo2 && f.can_dlc >= 4 && a.c.velocity_pdo) {
    const auto vel = static_cast<std::int32_t>(co::get_u32(f.data));
    a.s.qdot_radps = vel * scale(a.c).rad_per_count();
    return;
  }
  if (fn == co::kEmcyBase && f.can_id != co::kSync && f.can_dlc >= 3) {
    const std::uint16_t code = co::get_u16(f.data);
    if (code == 0) {
      event("%s: EMCY error reset", a.c.joint.c_str());
      return;
    }
    a.s.emcy_code = code;
    if (a.s.state != AxisState::kIdle)
      fault(a, AxisFault::kEmergency, "EMCY 0x%04X, error register 0x%02X", code, f.data[2]);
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
                a.tries, static_cast<long long>(o_.boot_timeout.count()));
        } else {
          event("%s (node %u): no boot-up frame after %lld ms; NMT reset again (try %d of %d)",
                a.c.joint.c_str(), a.c.node, static_cast<long long>(o_.boot_timeout.count()),
                a.tries + 1, o_.boot_tries);
          const int tries = a.tries;
          begin_boot(a, now);
          a.tries = tries;
        }
      }
      break;
    case AxisState::kConfiguring: {
      if (a.sdo.state() == SdoClient::State::kBusy) break;
      const Step& s = a.steps[a.step];
      if (a.sdo.state() == SdoClient::State::kFailed) {
        char what[32];
        (void)a.sdo.describe(what, sizeof what);
        if (s.check == Step::Check::kOptional) {
          ++a.step;
          next_step(a, now);
          break;
        }
        if (a.sdo.timed_out() && ++a.sdo_tries < kSdoTries) {
          event("%s (node %u): %s: no answer in %lld ms; again (try %d of %d)", a.c.joint.c_str(),
                a.c.node, what, static_cast<long long>(o_.sdo_timeout.count()), a.sdo_tries + 1,
                kSdoTries);
          next_step(a, now);
          break;
        }
        if (a.sdo.timed_out()) {
          fault(a, AxisFault::kSdoTimeout, "%s: no answer in %d tries of %lld ms", what, kSdoTries,
                static_cast<long long>(o_.sdo_timeout.count()));
        } else {
          fault(a, AxisFault::kSdoAbort, "%s aborted: 0x%08X (%s)", what, a.sdo.abort_code(),
                co::abort_text(a.sdo.abort_code()));
        }
        break;
      }
      if (a.sdo.state() != SdoClient::State::kDone) break;
      const std::uint32_t v = a.sdo.value();
      if (s.check == Step::Check::kDeviceType && (v & 0xFFFF) != 402) {
        fault(a, AxisFault::kWrongDevice, "device type 0x%08X is not a CiA 402 drive", v);
        break;
      }
      if (s.check == Step::Check::kRatedTorque) {
        const auto want = static_cast<std::uint32_t>(std::lround(a.c.rated_torque_nm * 1000.0));
        if (v != want) {
          fault(a, AxisFault::kConfigMismatch,
                "the drive's rated torque (0x6076) is %u mNm, the joint map says %u mNm", v, want);
          break;
        }
      }
      if (s.check == Step::Check::kDeviceName) {
        const auto d = a.sdo.data();
        const std::size_t n = std::min(d.size(), a.s.device_name.size() - 1);
        std::copy_n(d.begin(), n, a.s.device_name.begin());
        a.s.device_name[n] = '\0';
      }
      ++a.step;
      a.sdo_tries = 0;
      next_step(a, now);
      break;
    }
    case AxisState::kStarting:
      if (a.fresh_tpdo) {
        a.s.state = AxisState::kEnabling;
        a.deadline = now + o_.enable_timeout;
        a.last_heartbeat = now;
      } else if (now >= a.deadline) {
        fault(a, AxisFault::kEnableTimeout, "no TPDO in %lld ms after NMT start",
              static_cast<long long>(o_.enable_timeout.count()));
      }
      break;
    case AxisState::kEnabling: {
      const DriveState d = co::decode_statusword(a.s.statusword);
      if (d == DriveState::kOperationEnabled) {
        a.s.state = AxisState::kOperational;
        a.last_heartbeat = now;
        event("%s (bus %s, node %u, \"%s\"): operation enabled, cyclic synchronous torque",
              a.c.joint.c_str(), bus.name().c_str(), a.c.node, a.s.device_name.data());
      } else if (now >= a.deadline) {
        fault(a, AxisFault::kEnableTimeout, "still %s (statusword 0x%04X) after %lld ms",
              co::to_string(d), a.s.statusword, static_cast<long long>(o_.enable_timeout.count()));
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
      if (a.s.q_rad < a.c.min_position_rad || a.s.q_rad > a.c.max_position_rad)
        fault(a, AxisFault::kPositionLimit, "position %.3f rad outside [%.3f, %.3f]", a.s.q_rad,
              a.c.min_position_rad, a.c.max_position_rad);
      break;
    }
    case AxisState::kIdle:
    case AxisState::kFault:
      break;
  }
}

void Cia402Master::receive(Clock::time_point now) noexcept {
  can_frame f{};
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
  const co::DriveScale sc = scale(a.c);
  a.target_pm =
      static_cast<std::int16_t>(std::clamp(std::lround(sc.per_mille(tau)), -32767L, 32767L));
  a.s.tau_command_nm = sc.torque_nm(a.target_pm);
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
          case DriveState::kFault:
            // fault reset: bit 7 rises from the shutdown word of the cycle before (a start or
            // a reset() is the request for it)
            if (!a.reset_noted) {
              a.reset_noted = true;
              event("%s: the drive is in fault (statusword 0x%04X): fault reset", a.c.joint.c_str(),
                    a.s.statusword);
            }
            cw = a.sent_reset_edge ? co::kCwShutdown : co::kCwFaultReset;
            a.sent_reset_edge = !a.sent_reset_edge;
            break;
          case DriveState::kSwitchOnDisabled:
            cw = co::kCwShutdown;
            break;
          case DriveState::kReadyToSwitchOn:
            cw = co::kCwSwitchOn;
            break;
          case DriveState::kSwitchedOn:
          case DriveState::kOperationEnabled:
            cw = co::kCwEnableOperation;
            break;
          case DriveState::kQuickStopActive:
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
        // zero torque and shutdown, whatever the drive says: harmless where it takes no PDOs
        if (!a.started) continue;
        cw = co::kCwShutdown;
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

void Cia402Master::shutdown(Clock::time_point /*now*/) noexcept {
  for (Axis& a : axes_) {
    if (a.s.state == AxisState::kIdle) continue;
    can_frame f = make_frame(co::kRpdo1 + a.c.node, {0, 0, 0, 0});
    co::put_u16(f.data, co::kCwQuickStop);
    (void)buses_[a.c.bus]->send(f);
  }
  for (CanBus* bus : buses_) (void)bus->send(co::sync());
  for (Axis& a : axes_) {
    if (a.s.state == AxisState::kIdle) continue;
    (void)buses_[a.c.bus]->send(co::nmt(co::NmtCommand::kPreOperational, a.c.node));
    a.s.state = AxisState::kIdle;
    a.s.tau_command_nm = 0.0;
    a.target_pm = 0;
    event("%s: quick stop, NMT pre-operational (end of run)", a.c.joint.c_str());
  }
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
