// hil/src/drive_emulator.cpp
#include "exo/hil/drive_emulator.hpp"

#include <algorithm>
#include <cmath>

namespace exo::hil {

using canopen::DriveCommand;
using canopen::DriveState;
using canopen::NmtState;
namespace co = canopen;

namespace {
std::uint32_t u32(std::int64_t v) { return static_cast<std::uint32_t>(v); }
Clock::duration after(double seconds) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
}
}  // namespace

DriveParams drive_params(const AxisConfig& axis, double load_inertia_kg_m2) {
  DriveParams p;
  p.node = axis.node;
  p.joint = axis.joint;
  p.gear_ratio = axis.gear_ratio;
  p.rated_torque_nm = axis.rated_torque_nm;
  p.torque_constant_nm_per_a = axis.torque_constant_nm_per_a;
  p.encoder_counts_per_rev = axis.encoder_counts_per_rev;
  p.actuator.max_torque_nm = axis.max_torque_nm;
  p.load_inertia_kg_m2 = load_inertia_kg_m2;
  p.profile = axis.profile;
  // the emulated drive is the one the map describes: mounted as its direction says, and at
  // power-on where its offset puts the joint at 0 (with homing, anywhere)
  p.inverted = axis.direction < 0;
  if (!axis.home_at_power_on) {
    const canopen::DriveScale sc{axis.gear_ratio, axis.rated_torque_nm,
                                 axis.encoder_counts_per_rev};
    p.power_on_counts = static_cast<std::int32_t>(
        std::lround(-axis.position_offset_rad / (axis.direction * sc.rad_per_count())));
  }
  return p;
}

DriveEmulator::DriveEmulator(CanBus& bus, DriveParams params, DriveFaults faults,
                             Clock::time_point now)
    : bus_(bus), p_(std::move(params)), faults_(faults), sdo_(od_, p_.node), rng_(faults.seed) {
  held_.reserve(64);
  sdo_.intercept = [this](std::uint16_t index, std::uint8_t) -> std::uint32_t {
    if (faults_.sdo_silent_index != 0 && index == faults_.sdo_silent_index) return 0xFFFFFFFF;
    if (faults_.sdo_abort_index != 0 && index == faults_.sdo_abort_index)
      return faults_.sdo_abort_code;
    return 0;
  };
  power_on(now);
}

void DriveEmulator::power_on(Clock::time_point now) {
  powered_ = true;
  sign_ = p_.inverted ? -1.0 : 1.0;
  // an incremental encoder reads wherever it starts at power-on, the joint staying where it is
  std::int32_t counts = 0;
  if (p_.power_on_counts) {
    counts = *p_.power_on_counts;
  } else if (strict()) {
    std::mt19937_64 g(faults_.seed * 7919u + p_.node + boots_ * 104729u);
    counts = static_cast<std::int32_t>(g() % 2000001u) - 1000000;
  }
  const co::DriveScale joint{p_.gear_ratio, p_.rated_torque_nm, p_.encoder_counts_per_rev};
  const double enc = p_.encoder_inverted ? -sign_ : sign_;
  offset_counts_ =
      counts - static_cast<std::int32_t>(std::llround(enc * q_ / joint.rad_per_count()));
  build_od();
  sdo_.reset();
  actuator_.reset();
  state_ = DriveState::kSwitchOnDisabled;
  last_cw_ = 0;
  enabled_once_ = false;
  joint_torque_ = command_nm_ = 0.0;
  v_ = 0.0;
  rpdo_pending_ = false;
  needs_comm_reset_ = false;
  persistent_fault_ = false;
  mode_pending_ = enable_pending_ = false;
  initialise_communication(now);
}

void DriveEmulator::initialise_communication(Clock::time_point now) {
  master_watched_ = false;
  tpdo_count_ = {};
  sync_seen_ = false;
  sync_fault_ = false;
  update_status();
  nmt_ = NmtState::kBootUp;  // silent until the boot-up frame
  boot_at_ = now + after(faults_.boot_delay_s);
}

void DriveEmulator::reset_communication(Clock::time_point now) {
  // the communication objects (0x1000-0x1FFF) back to their defaults, 0x1006 included; the
  // application's objects and state kept
  std::vector<OdEntry> kept;
  for (const OdEntry& e : od_.entries())
    if (e.index >= 0x2000) kept.push_back(e);
  const DriveState s = state_;
  build_od();
  for (const OdEntry& e : kept) {
    if (OdEntry* x = od_.find(e.index, e.sub)) {
      x->value = e.value;
      x->text = e.text;
    }
  }
  state_ = s;
  needs_comm_reset_ = false;  // a heartbeat fault may now be reset
  initialise_communication(now);
}

bool DriveEmulator::energised() const noexcept {
  return state_ == DriveState::kReadyToSwitchOn || state_ == DriveState::kSwitchedOn ||
         state_ == DriveState::kOperationEnabled || state_ == DriveState::kQuickStopActive;
}

void DriveEmulator::update_status() {
  std::uint16_t sw = co::encode_state(state_);
  if (energised()) sw |= 0x0010;
  sw |= 0x0200;  // remote: the drive follows the bus
  if (std::abs(command_nm_) > p_.actuator.max_torque_nm) sw |= 0x0800;  // internal limit active
  // bit 12 in CST: the drive follows the target torque
  if (state_ == DriveState::kOperationEnabled &&
      static_cast<std::int8_t>(od_.get(co::kModesDisplay, 0)) == co::kCyclicSynchronousTorque)
    sw |= 0x1000;
  od_.set(co::kStatusword, 0, sw);
}

void DriveEmulator::emit_emcy(std::uint16_t code, std::uint8_t reg, Clock::time_point now) {
  ++emcys_;
  send(co::emcy(p_.node, code, reg), now);
}

void DriveEmulator::enter_fault(std::uint16_t code, std::uint8_t reg_bits) {
  if (state_ == DriveState::kFault || state_ == DriveState::kFaultReactionActive) return;
  state_ = DriveState::kFaultReactionActive;  // torque off; fault at the next SYNC
  command_nm_ = 0.0;
  joint_torque_ = 0.0;
  actuator_.reset();
  enable_pending_ = false;
  const auto reg = static_cast<std::uint8_t>(od_.get(co::kErrorRegister, 0) | 0x01 | reg_bits);
  od_.set(co::kErrorRegister, 0, reg);
  od_.set(0x603F, 0, code);
  if (code == 0x8130 && strict()) needs_comm_reset_ = true;
  update_status();
  pending_emcy_ = co::emcy(p_.node, code, reg);
  emcy_pending_ = true;
}

void DriveEmulator::apply_controlword(std::uint16_t cw) {
  const bool reset_edge = (cw & co::kCwFaultReset) && !(last_cw_ & co::kCwFaultReset);
  last_cw_ = cw;
  if (state_ == DriveState::kFault || state_ == DriveState::kFaultReactionActive) {
    const bool refused = strict() && (needs_comm_reset_ || persistent_fault_);
    if (reset_edge && state_ == DriveState::kFault && !refused) {
      state_ = DriveState::kSwitchOnDisabled;
      od_.set(co::kErrorRegister, 0, 0);
      od_.set(0x603F, 0, 0);
      pending_emcy_ = co::emcy(p_.node, 0x0000, 0);  // error reset
      emcy_pending_ = true;
    }
    update_status();
    return;
  }
  const DriveCommand c = co::decode_controlword(cw);
  const DriveState before = state_;
  // quick stop option code: lenient 2 (ends in switch on disabled), strict as 0x605A says
  const auto qs = strict() ? static_cast<std::int16_t>(od_.get(0x605A, 0)) : std::int16_t{2};
  const auto enable = [&] {
    if (!strict() || p_.enable_delay_s <= 0.0) {
      state_ = DriveState::kOperationEnabled;
    } else if (!enable_pending_) {
      enable_pending_ = true;  // the drive takes its time (brake release, commutation)
      enable_at_ = last_now_ + after(p_.enable_delay_s);
    }
  };
  if (c != DriveCommand::kEnableOperation) enable_pending_ = false;
  switch (state_) {
    case DriveState::kSwitchOnDisabled:
      if (c == DriveCommand::kShutdown) state_ = DriveState::kReadyToSwitchOn;
      break;
    case DriveState::kReadyToSwitchOn:
      if (c == DriveCommand::kSwitchOn) state_ = DriveState::kSwitchedOn;
      if (c == DriveCommand::kEnableOperation) {
        state_ = DriveState::kSwitchedOn;
        enable();
      }
      if (c == DriveCommand::kDisableVoltage || c == DriveCommand::kQuickStop)
        state_ = DriveState::kSwitchOnDisabled;
      break;
    case DriveState::kSwitchedOn:
      if (c == DriveCommand::kEnableOperation) enable();
      if (c == DriveCommand::kShutdown) state_ = DriveState::kReadyToSwitchOn;
      if (c == DriveCommand::kDisableVoltage || c == DriveCommand::kQuickStop)
        state_ = DriveState::kSwitchOnDisabled;
      break;
    case DriveState::kOperationEnabled:
      if (c == DriveCommand::kSwitchOn) state_ = DriveState::kSwitchedOn;  // disable operation
      if (c == DriveCommand::kShutdown) state_ = DriveState::kReadyToSwitchOn;
      if (c == DriveCommand::kDisableVoltage) state_ = DriveState::kSwitchOnDisabled;
      if (c == DriveCommand::kQuickStop) state_ = DriveState::kQuickStopActive;
      break;
    case DriveState::kQuickStopActive:
      // codes 0-4: the stop ends in switch on disabled (tick()); 5-8: the drive stays here,
      // energised, until disable voltage (transition 12) or enable operation (16); a shutdown
      // word is not valid here and does nothing
      if (c == DriveCommand::kDisableVoltage) state_ = DriveState::kSwitchOnDisabled;
      if (c == DriveCommand::kEnableOperation && qs >= 5 && !quick_stop_done_)
        state_ = DriveState::kOperationEnabled;  // (not while its own quick-stop input holds)
      break;
    default:
      break;
  }
  if (state_ == DriveState::kQuickStopActive && before != DriveState::kQuickStopActive)
    quick_stop_at_ = last_now_;
  if (state_ != DriveState::kOperationEnabled && before == DriveState::kOperationEnabled) {
    command_nm_ = 0.0;  // the current loop off: no torque
    joint_torque_ = 0.0;
    actuator_.reset();
  }
  if (state_ == DriveState::kOperationEnabled && !enabled_once_) {
    enabled_once_ = true;
    enabled_at_ = last_now_;
  }
  update_status();
}

void DriveEmulator::send(const can_frame& f, Clock::time_point now) {
  if (faults_.drop_share > 0.0 || faults_.delay_share > 0.0) {
    const double u = u_(rng_);
    if (u < faults_.drop_share) {
      ++dropped_;
      return;
    }
    if (u < faults_.drop_share + faults_.delay_share && held_.size() < held_.capacity()) {
      ++delayed_;
      // one cycle late (0x1006, or 1 ms where it is 0)
      const std::uint32_t period = od_.get(co::kCyclePeriod, 0);
      held_.push_back({f, now + std::chrono::microseconds(period > 0 ? period : 1000)});
      return;
    }
  }
  (void)bus_.send(f);
}

void DriveEmulator::store_rpdo(const can_frame& f) {
  std::copy_n(f.data, 8, rpdo_.begin());
  rpdo_len_ = f.can_dlc;
  const std::uint32_t type = od_.get(co::kRpdoComm, 2);
  if (type <= 240) {
    rpdo_pending_ = true;  // synchronous: takes effect at the next SYNC
  } else {
    apply_rpdo();
  }
}

void DriveEmulator::apply_rpdo() {
  rpdo_pending_ = false;
  const std::uint32_t count = od_.get(co::kRpdoMap, 0);
  int total = 0;
  for (std::uint32_t s = 1; s <= count; ++s)
    total += static_cast<int>(od_.get(co::kRpdoMap, static_cast<std::uint8_t>(s)) & 0xFF);
  if (total > rpdo_len_ * 8) return;  // shorter than its mapping: discarded whole (CiA 301)
  int bit = 0;
  for (std::uint32_t s = 1; s <= count; ++s) {
    const std::uint32_t m = od_.get(co::kRpdoMap, static_cast<std::uint8_t>(s));
    const int bits = static_cast<int>(m & 0xFF);
    std::uint32_t v = 0;
    for (int b = 0; b < bits / 8; ++b)
      v |= static_cast<std::uint32_t>(
               rpdo_[static_cast<std::size_t>(bit / 8) + static_cast<std::size_t>(b)])
           << (8 * b);
    bit += bits;
    const auto index = static_cast<std::uint16_t>(m >> 16);
    const auto sub = static_cast<std::uint8_t>(m >> 8);
    od_.set(index, sub, v);
    if (index == co::kControlword) apply_controlword(static_cast<std::uint16_t>(v));
  }
}

void DriveEmulator::step_motor(double dt) {
  const bool torque_on =
      state_ == DriveState::kOperationEnabled &&
      static_cast<std::int8_t>(od_.get(co::kModesDisplay, 0)) == co::kCyclicSynchronousTorque;
  const auto target = static_cast<std::int16_t>(od_.get(co::kTargetTorque, 0));
  const OdEntry* max = od_.find(co::kMaxTorque, 0);
  const double max_pm = max ? max->value : 32767.0;
  const double pm = std::clamp(static_cast<double>(target), -max_pm, max_pm);
  // the drive's units: its own 0x6076 (an Elmo's is 0 until written: no torque)
  const double rated = od_.get(co::kRatedTorque, 0) / 1000.0;
  const co::DriveScale sc{p_.gear_ratio, rated, p_.encoder_counts_per_rev};
  const co::DriveScale joint{p_.gear_ratio, p_.rated_torque_nm, p_.encoder_counts_per_rev};
  command_nm_ = torque_on ? sign_ * sc.torque_nm(pm) : 0.0;
  // the simulator's actuator, in substeps of at most 0.25 ms
  const int n = std::max(1, static_cast<int>(std::ceil(dt / 0.00025)));
  const double h = dt / n;
  for (int i = 0; i < n; ++i) {
    const double tau = actuator_.step(p_.actuator, command_nm_, v_, h);
    if (p_.load_inertia_kg_m2 > 0.0) {
      v_ += h * tau / (p_.load_inertia_kg_m2 + p_.reflected_inertia_kg_m2);
      q_ += h * v_;
    } else {
      v_ = 0.0;
    }
    joint_torque_ = tau;
  }
  // what the drive reports is the motor's: its sign, its power-on position, its velocity unit
  const double rpc = joint.rad_per_count();
  const double enc = p_.encoder_inverted ? -sign_ : sign_;
  od_.set(co::kPositionActual, 0, u32(std::llround(enc * q_ / rpc) + offset_counts_));
  double vel = enc * v_ / rpc;  // counts/s
  if (strict())
    vel /=
        counts_per_s_per_unit(drive_profile(p_.profile).velocity_unit, p_.encoder_counts_per_rev);
  od_.set(co::kVelocityActual, 0, u32(std::llround(vel)));
  const double actual_pm = rated > 0.0 ? sc.per_mille(sign_ * actuator_.motor_nm()) : 0.0;
  od_.set(co::kTorqueActual, 0,
          static_cast<std::uint16_t>(
              static_cast<std::int16_t>(std::clamp(std::lround(actual_pm), -32768L, 32767L))));
}

void DriveEmulator::send_pdo_frame(int k, Clock::time_point now) {
  const auto comm = static_cast<std::uint16_t>(co::kTpdoComm + k);
  const auto map = static_cast<std::uint16_t>(co::kTpdoMap + k);
  can_frame f{};
  f.can_id = od_.get(comm, 1) & CAN_SFF_MASK;
  int bit = 0;
  const std::uint32_t n = od_.get(map, 0);
  for (std::uint32_t s = 1; s <= n; ++s) {
    const std::uint32_t m = od_.get(map, static_cast<std::uint8_t>(s));
    const int bits = static_cast<int>(m & 0xFF);
    const std::uint32_t v =
        od_.get(static_cast<std::uint16_t>(m >> 16), static_cast<std::uint8_t>(m >> 8));
    for (int b = 0; b < bits / 8 && bit / 8 + b < 8; ++b)
      f.data[bit / 8 + b] = static_cast<std::uint8_t>(v >> (8 * b));
    bit += bits;
  }
  f.can_dlc = static_cast<std::uint8_t>(std::min(8, bit / 8));
  send(f, now);
}

void DriveEmulator::send_tpdo(int k, Clock::time_point now) {
  const auto comm = static_cast<std::uint16_t>(co::kTpdoComm + k);
  if (!od_.find(comm, 1)) return;
  if (od_.get(comm, 1) & co::kCobIdInvalid) return;
  const std::uint32_t type = od_.get(comm, 2);
  if (type == 0 || type > 240) return;
  auto& count = tpdo_count_[static_cast<std::size_t>(k)];
  if (++count < static_cast<int>(type)) return;
  count = 0;
  send_pdo_frame(k, now);
}

void DriveEmulator::on_sync(Clock::time_point now) {
  ++syncs_;
  // the motor steps by the time since the last SYNC (0x1006 says what it should be, and is 0
  // unless the master arms the SYNC watchdog), within 0.05-20 ms
  const double since = sync_seen_ ? std::chrono::duration<double>(now - last_sync_).count() : 0.0;
  const std::uint32_t period = od_.get(co::kCyclePeriod, 0);
  const double dt =
      sync_seen_ ? std::clamp(since, 5e-5, 0.02) : (period > 0 ? period * 1e-6 : 0.001);
  last_sync_ = now;
  sync_seen_ = true;
  sync_fault_ = false;
  if (state_ == DriveState::kFaultReactionActive) state_ = DriveState::kFault;
  if (rpdo_pending_) apply_rpdo();
  step_motor(dt);
  update_status();
  for (int k = 0; k < 4; ++k) send_tpdo(k, now);
}

void DriveEmulator::handle(const can_frame& f, Clock::time_point now) {
  last_now_ = now;
  if (!powered_ || nmt_ == NmtState::kBootUp) return;  // off, or initialising: deaf
  if (f.can_id & (CAN_ERR_FLAG | CAN_RTR_FLAG | CAN_EFF_FLAG)) return;
  const canid_t id = f.can_id;
  if (id == co::kNmt) {
    if (f.can_dlc < 2 || (f.data[1] != 0 && f.data[1] != p_.node)) return;
    switch (static_cast<co::NmtCommand>(f.data[0])) {
      case co::NmtCommand::kStart:
        // CANopenNode-like: no NMT start while an error is latched in 0x1001
        if (strict() && od_.get(co::kErrorRegister, 0) != 0) break;
        if (nmt_ != NmtState::kOperational) {
          const auto at = now + std::chrono::milliseconds(od_.get(co::kTpdoComm, 5));
          tpdo_event_at_ = {at, at, at, at};
        }
        nmt_ = NmtState::kOperational;
        break;
      case co::NmtCommand::kStop:
        nmt_ = NmtState::kStopped;
        break;
      case co::NmtCommand::kPreOperational:
        nmt_ = NmtState::kPreOperational;
        break;
      case co::NmtCommand::kResetNode:
        power_on(now);
        break;
      case co::NmtCommand::kResetCommunication:
        reset_communication(now);
        break;
    }
    return;
  }
  const std::uint32_t consumer = od_.get(co::kConsumerHeartbeat, 1);
  if ((consumer & 0xFFFF) != 0 && id == co::kHeartbeat + ((consumer >> 16) & 0x7F)) {
    master_watched_ = true;
    master_seen_ = now;
    return;
  }
  if (nmt_ == NmtState::kStopped) return;
  if (id == co::kSdoRx + p_.node) {
    if (auto r = sdo_.handle(f)) send(*r, now);
    return;
  }
  if (nmt_ != NmtState::kOperational) return;
  if (id == co::kSync) {
    on_sync(now);
    return;
  }
  const std::uint32_t rcob = od_.get(co::kRpdoComm, 1);
  if (!(rcob & co::kCobIdInvalid) && id == (rcob & CAN_SFF_MASK)) store_rpdo(f);
}

void DriveEmulator::tick(Clock::time_point now) {
  last_now_ = now;
  const auto since = [&](Clock::time_point t) {
    return std::chrono::duration<double>(now - t).count();
  };
  if (!powered_) {
    if (now >= boot_at_) power_on(now);
    return;
  }
  if (nmt_ == NmtState::kBootUp) {
    if (faults_.no_bootup || now < boot_at_) return;
    nmt_ = NmtState::kPreOperational;
    ++boots_;
    (void)bus_.send(co::heartbeat(p_.node, NmtState::kBootUp));  // the boot-up frame
    next_heartbeat_ = now;
    // a strict drive reports a CAN overrun right after boot (as Ingenia drives do), gone 5 ms
    // later
    if (strict()) {
      od_.set(co::kErrorRegister, 0, 0x11);
      emit_emcy(0x8110, 0x11, now);
      boot_emcy_active_ = true;
      boot_emcy_clear_at_ = now + std::chrono::milliseconds(5);
    }
  }
  if (boot_emcy_active_ && now >= boot_emcy_clear_at_) {
    boot_emcy_active_ = false;
    if (state_ != DriveState::kFault && state_ != DriveState::kFaultReactionActive) {
      od_.set(co::kErrorRegister, 0, 0);
      emit_emcy(0x0000, 0x00, now);
    }
  }
  for (std::size_t i = 0; i < held_.size();) {
    if (now >= held_[i].at) {
      (void)bus_.send(held_[i].f);
      held_.erase(held_.begin() + static_cast<std::ptrdiff_t>(i));
    } else {
      ++i;
    }
  }
  if (mode_pending_ && now >= mode_at_) {
    mode_pending_ = false;
    od_.set(co::kModesDisplay, 0, od_.get(co::kModesOfOperation, 0));
    update_status();
  }
  if (enable_pending_ && now >= enable_at_) {
    enable_pending_ = false;
    if (state_ == DriveState::kSwitchedOn) {
      state_ = DriveState::kOperationEnabled;
      if (!enabled_once_) {
        enabled_once_ = true;
        enabled_at_ = now;
      }
      update_status();
    }
  }
  const auto qs = strict() ? static_cast<std::int16_t>(od_.get(0x605A, 0)) : std::int16_t{2};
  if (state_ == DriveState::kQuickStopActive && qs < 5 &&
      now - quick_stop_at_ >= std::chrono::milliseconds(1)) {
    state_ = DriveState::kSwitchOnDisabled;  // the quick stop is done (zero torque at once)
    update_status();
  }
  if (emcy_pending_) {
    emcy_pending_ = false;
    ++emcys_;
    send(pending_emcy_, now);
  } else if (state_ == DriveState::kFaultReactionActive) {
    state_ = DriveState::kFault;  // the reaction (torque off) is done, its EMCY sent
    update_status();
  }
  const std::uint32_t hb_ms = od_.get(co::kProducerHeartbeat, 0);
  if (hb_ms > 0 && !heartbeat_stopped_ && now >= next_heartbeat_) {
    send(co::heartbeat(p_.node, nmt_), now);
    next_heartbeat_ = now + std::chrono::milliseconds(hb_ms);
  }
  // event-driven TPDOs (transmission type 254/255) every event timer in operational
  if (nmt_ == NmtState::kOperational) {
    for (int k = 0; k < 4; ++k) {
      const auto comm = static_cast<std::uint16_t>(co::kTpdoComm + k);
      if (!od_.find(comm, 5)) continue;
      const std::uint32_t ms = od_.get(comm, 5);
      if ((od_.get(comm, 1) & co::kCobIdInvalid) || od_.get(comm, 2) < 254 || ms == 0) continue;
      auto& at = tpdo_event_at_[static_cast<std::size_t>(k)];
      if (now < at) continue;
      at = now + std::chrono::milliseconds(ms);
      send_pdo_frame(k, now);
    }
  }
  // the SYNC watchdog 0x1006 arms: a gap longer than 1.5 periods is an EMCY and a fault
  const std::uint32_t period_us = od_.get(co::kCyclePeriod, 0);
  if (strict() && period_us > 0 && sync_seen_ && !sync_fault_ && nmt_ == NmtState::kOperational &&
      now - last_sync_ > std::chrono::microseconds(period_us * 3 / 2)) {
    sync_fault_ = true;
    enter_fault(0x8100, 0x10);
  }
  // the master's heartbeat, watched once it has been seen (CiA 301 7.2.8.3.2.1)
  const std::uint32_t consumer = od_.get(co::kConsumerHeartbeat, 1);
  if (master_watched_ && (consumer & 0xFFFF) != 0 &&
      now - master_seen_ > std::chrono::milliseconds(consumer & 0xFFFF)) {
    master_watched_ = false;
    const std::uint32_t option = od_.get(co::kAbortConnection, 0);
    if (option == 1) enter_fault(0x8130, 0x10);  // life guard / heartbeat error
    if (option == 2 && state_ != DriveState::kFault) {
      if (state_ == DriveState::kOperationEnabled) joint_torque_ = command_nm_ = 0.0;
      state_ = DriveState::kSwitchOnDisabled;
    }
    if (option == 3 && state_ == DriveState::kOperationEnabled) {
      state_ = DriveState::kQuickStopActive;
      quick_stop_at_ = now;
      joint_torque_ = command_nm_ = 0.0;
    }
    update_status();
  }
  if (enabled_once_) {
    const double t = since(enabled_at_);
    if (faults_.heartbeat_stop_after_s >= 0.0 && t >= faults_.heartbeat_stop_after_s)
      heartbeat_stopped_ = true;
    if (faults_.emcy_after_s >= 0.0 && !emcy_done_ && t >= faults_.emcy_after_s) {
      emcy_done_ = true;
      enter_fault(faults_.emcy_code, (faults_.emcy_code >> 12) == 2 ? 0x02 : 0x00);
      persistent_fault_ = faults_.fault_persists;
      ++emcys_;
      send(pending_emcy_, now);
      emcy_pending_ = false;
    }
    if (faults_.quick_stop_after_s >= 0.0 && !quick_stop_done_ && t >= faults_.quick_stop_after_s &&
        state_ == DriveState::kOperationEnabled) {
      quick_stop_done_ = true;
      state_ = DriveState::kQuickStopActive;
      quick_stop_at_ = now;
      joint_torque_ = command_nm_ = 0.0;
      update_status();
    }
    if (faults_.preop_after_s >= 0.0 && !preop_done_ && t >= faults_.preop_after_s) {
      preop_done_ = true;
      nmt_ = NmtState::kPreOperational;  // no PDOs any more; still enabled, last torque held
    }
    if (faults_.power_cycle_after_s >= 0.0 && !power_cycle_done_ &&
        t >= faults_.power_cycle_after_s) {
      power_cycle_done_ = true;
      powered_ = false;
      nmt_ = NmtState::kBootUp;
      held_.clear();
      joint_torque_ = command_nm_ = 0.0;
      actuator_.reset();
      boot_at_ = now + after(faults_.power_off_s);
    }
  }
}

void DriveEmulator::poll(Clock::time_point now) {
  can_frame f{};
  while (bus_.receive(f, std::chrono::microseconds(0))) handle(f, now);
  tick(now);
}

}  // namespace exo::hil
