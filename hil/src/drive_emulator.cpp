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

void DriveEmulator::build_od() {
  od_ = ObjectDictionary{};
  const std::uint8_t n = p_.node;
  const auto ro = [&](std::uint16_t i, std::uint8_t s, const char* name, std::uint8_t size,
                      std::uint32_t v) -> OdEntry& {
    return od_.add({i, s, name, size, true, false, v, {}, {}, {}});
  };
  const auto rw = [&](std::uint16_t i, std::uint8_t s, const char* name, std::uint8_t size,
                      std::uint32_t v) -> OdEntry& {
    return od_.add({i, s, name, size, true, true, v, {}, {}, {}});
  };
  ro(co::kDeviceType, 0, "device type", 4, co::kDeviceTypeCia402);
  ro(co::kErrorRegister, 0, "error register", 1, 0);
  rw(co::kCyclePeriod, 0, "communication cycle period (us)", 4, 1000).check = [](std::uint32_t v) {
    return (v >= 100 && v <= 100000) ? 0u : co::kAbortValueRange;
  };
  od_.add({co::kDeviceName,
           0,
           "manufacturer device name",
           0,
           true,
           false,
           0,
           "exohil exo_drive_emu (CiA 402 test drive)",
           {},
           {}});
  ro(co::kConsumerHeartbeat, 0, "consumer heartbeat entries", 1, 1);
  rw(co::kConsumerHeartbeat, 1, "consumer heartbeat time", 4, 0).on_write = [this](OdEntry&) {
    master_watched_ = false;  // watching starts with the first heartbeat after the change
  };
  rw(co::kProducerHeartbeat, 0, "producer heartbeat time (ms)", 2, 0);
  for (int k = 0; k < 1; ++k) {
    rw(static_cast<std::uint16_t>(co::kRpdoComm + k), 0, "RPDO comm entries", 1, 2).writable =
        false;
    rw(static_cast<std::uint16_t>(co::kRpdoComm + k), 1, "RPDO COB-ID", 4, co::kRpdo1 + n);
    rw(static_cast<std::uint16_t>(co::kRpdoComm + k), 2, "RPDO transmission type", 1, 1);
    rw(static_cast<std::uint16_t>(co::kRpdoMap + k), 0, "RPDO mapped objects", 1, 2);
    rw(static_cast<std::uint16_t>(co::kRpdoMap + k), 1, "RPDO mapping 1", 4,
       co::mapping(co::kControlword, 0, 16));
    rw(static_cast<std::uint16_t>(co::kRpdoMap + k), 2, "RPDO mapping 2", 4,
       co::mapping(co::kTargetTorque, 0, 16));
    for (std::uint8_t s = 3; s <= 4; ++s)
      rw(static_cast<std::uint16_t>(co::kRpdoMap + k), s, "RPDO mapping", 4, 0);
  }
  for (int k = 0; k < 2; ++k) {
    const auto comm = static_cast<std::uint16_t>(co::kTpdoComm + k);
    const auto map = static_cast<std::uint16_t>(co::kTpdoMap + k);
    ro(comm, 0, "TPDO comm entries", 1, 2);
    rw(comm, 1, "TPDO COB-ID", 4, k == 0 ? co::kTpdo1 + n : (co::kCobIdInvalid | (co::kTpdo2 + n)));
    rw(comm, 2, "TPDO transmission type", 1, 1);
    rw(map, 0, "TPDO mapped objects", 1, k == 0 ? 2 : 0);
    rw(map, 1, "TPDO mapping 1", 4, k == 0 ? co::mapping(co::kStatusword, 0, 16) : 0);
    rw(map, 2, "TPDO mapping 2", 4, k == 0 ? co::mapping(co::kTorqueActual, 0, 16) : 0);
    rw(map, 3, "TPDO mapping 3", 4, 0);
    rw(map, 4, "TPDO mapping 4", 4, 0);
  }
  // a mapping list longer than a frame is refused when its count is written
  for (const std::uint16_t map : {co::kRpdoMap, co::kTpdoMap, std::uint16_t(co::kTpdoMap + 1)}) {
    od_.find(map, 0)->check = [this, map](std::uint32_t count) -> std::uint32_t {
      if (count > 4) return co::kAbortValueRange;
      int bits = 0;
      for (std::uint32_t s = 1; s <= count; ++s) {
        const std::uint32_t m = od_.get(map, static_cast<std::uint8_t>(s));
        const OdEntry* e =
            od_.find(static_cast<std::uint16_t>(m >> 16), static_cast<std::uint8_t>(m >> 8));
        if (!e || e->size == 0 || e->size * 8 != static_cast<int>(m & 0xFF)) return 0x06040041;
        bits += static_cast<int>(m & 0xFF);
      }
      return bits <= 64 ? 0u : 0x06040042u;
    };
  }
  od_.add({co::kJointName, 0, "joint name", 0, true, true, 0, p_.joint, {}, {}});
  ro(0x603F, 0, "error code", 2, 0);
  rw(co::kAbortConnection, 0, "abort connection option code", 2, 1).check = [](std::uint32_t v) {
    return v <= 3 ? 0u : co::kAbortValueRange;
  };
  rw(co::kControlword, 0, "controlword", 2, 0).on_write = [this](OdEntry& e) {
    apply_controlword(static_cast<std::uint16_t>(e.value));
  };
  ro(co::kStatusword, 0, "statusword", 2, 0);
  rw(co::kModesOfOperation, 0, "modes of operation", 1, 0).check = [](std::uint32_t v) {
    return v == static_cast<std::uint32_t>(co::kCyclicSynchronousTorque) ? 0u
                                                                         : co::kAbortValueRange;
  };
  od_.find(co::kModesOfOperation, 0)->on_write = [this](OdEntry& e) {
    od_.set(co::kModesDisplay, 0, e.value);
  };
  ro(co::kModesDisplay, 0, "modes of operation display", 1, 0);
  ro(co::kPositionActual, 0, "position actual value", 4, 0);
  ro(co::kVelocityActual, 0, "velocity actual value", 4, 0);
  rw(co::kTargetTorque, 0, "target torque", 2, 0);
  rw(0x6072, 0, "max torque", 2, 1000);
  ro(co::kRatedTorque, 0, "motor rated torque (mNm)", 4,
     static_cast<std::uint32_t>(std::lround(p_.rated_torque_nm * 1000.0)));
  ro(co::kTorqueActual, 0, "torque actual value", 2, 0);
}

void DriveEmulator::power_on(Clock::time_point now) {
  powered_ = true;
  build_od();
  sdo_.reset();
  actuator_.reset();
  state_ = DriveState::kSwitchOnDisabled;
  last_cw_ = 0;
  enabled_once_ = false;
  joint_torque_ = command_nm_ = 0.0;
  v_ = 0.0;
  rpdo_pending_ = false;
  initialise_communication(now);
}

void DriveEmulator::initialise_communication(Clock::time_point now) {
  master_watched_ = false;
  tpdo_count_ = {};
  update_status();
  nmt_ = NmtState::kBootUp;  // silent until the boot-up frame
  boot_at_ = now + after(faults_.boot_delay_s);
}

void DriveEmulator::reset_communication(Clock::time_point now) {
  // communication objects back to their defaults, the application's state kept
  const std::uint32_t period = od_.get(co::kCyclePeriod, 0);
  const std::uint32_t mode = od_.get(co::kModesOfOperation, 0);
  const std::string name = od_.find(co::kJointName, 0)->text;
  const DriveState s = state_;
  build_od();
  od_.set(co::kCyclePeriod, 0, period);
  od_.set(co::kModesOfOperation, 0, mode);
  od_.set(co::kModesDisplay, 0, mode);
  od_.find(co::kJointName, 0)->text = name;
  state_ = s;
  initialise_communication(now);
}

void DriveEmulator::update_status() {
  std::uint16_t sw = co::encode_state(state_);
  const bool voltage =
      state_ == DriveState::kReadyToSwitchOn || state_ == DriveState::kSwitchedOn ||
      state_ == DriveState::kOperationEnabled || state_ == DriveState::kQuickStopActive;
  if (voltage) sw |= 0x0010;
  sw |= 0x0200;  // remote: the drive follows the bus
  if (std::abs(command_nm_) > p_.actuator.max_torque_nm) sw |= 0x0800;  // internal limit active
  od_.set(co::kStatusword, 0, sw);
}

void DriveEmulator::enter_fault(std::uint16_t code, std::uint8_t reg_bits) {
  if (state_ == DriveState::kFault || state_ == DriveState::kFaultReactionActive) return;
  state_ = DriveState::kFaultReactionActive;  // torque off; fault at the next SYNC
  command_nm_ = 0.0;
  const auto reg = static_cast<std::uint8_t>(od_.get(co::kErrorRegister, 0) | 0x01 | reg_bits);
  od_.set(co::kErrorRegister, 0, reg);
  od_.set(0x603F, 0, code);
  update_status();
  pending_emcy_ = co::emcy(p_.node, code, reg);
  emcy_pending_ = true;
}

void DriveEmulator::apply_controlword(std::uint16_t cw) {
  const bool reset_edge = (cw & co::kCwFaultReset) && !(last_cw_ & co::kCwFaultReset);
  last_cw_ = cw;
  if (state_ == DriveState::kFault || state_ == DriveState::kFaultReactionActive) {
    if (reset_edge && state_ == DriveState::kFault) {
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
  switch (state_) {
    case DriveState::kSwitchOnDisabled:
      if (c == DriveCommand::kShutdown) state_ = DriveState::kReadyToSwitchOn;
      break;
    case DriveState::kReadyToSwitchOn:
      if (c == DriveCommand::kSwitchOn) state_ = DriveState::kSwitchedOn;
      if (c == DriveCommand::kEnableOperation) state_ = DriveState::kOperationEnabled;
      if (c == DriveCommand::kDisableVoltage || c == DriveCommand::kQuickStop)
        state_ = DriveState::kSwitchOnDisabled;
      break;
    case DriveState::kSwitchedOn:
      if (c == DriveCommand::kEnableOperation) state_ = DriveState::kOperationEnabled;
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
      // quick stop option code 2 (the default): the stop ends in switch on disabled (tick()); no
      // way back to operation enabled from here (transition 16 is for codes 5-8)
      if (c == DriveCommand::kDisableVoltage) state_ = DriveState::kSwitchOnDisabled;
      break;
    default:
      break;
  }
  if (state_ == DriveState::kQuickStopActive && before != DriveState::kQuickStopActive)
    quick_stop_at_ = last_now_;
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
      const auto cycle = std::chrono::microseconds(od_.get(co::kCyclePeriod, 0));
      held_.push_back({f, now + cycle});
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
      static_cast<std::int8_t>(od_.get(co::kModesOfOperation, 0)) == co::kCyclicSynchronousTorque;
  const auto target = static_cast<std::int16_t>(od_.get(co::kTargetTorque, 0));
  const double max_pm = od_.get(0x6072, 0);
  const double pm = std::clamp(static_cast<double>(target), -max_pm, max_pm);
  const co::DriveScale sc{p_.gear_ratio, p_.rated_torque_nm, p_.encoder_counts_per_rev};
  command_nm_ = torque_on ? sc.torque_nm(pm) : 0.0;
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
  od_.set(co::kPositionActual, 0, u32(std::llround(q_ / sc.rad_per_count())));
  od_.set(co::kVelocityActual, 0, u32(std::llround(v_ / sc.rad_per_count())));
  const double actual_pm = sc.per_mille(actuator_.motor_nm());
  od_.set(co::kTorqueActual, 0,
          static_cast<std::uint16_t>(
              static_cast<std::int16_t>(std::clamp(std::lround(actual_pm), -32768L, 32767L))));
}

void DriveEmulator::send_tpdo(int k, Clock::time_point now) {
  const auto comm = static_cast<std::uint16_t>(co::kTpdoComm + k);
  const auto map = static_cast<std::uint16_t>(co::kTpdoMap + k);
  const std::uint32_t cob = od_.get(comm, 1);
  if (cob & co::kCobIdInvalid) return;
  const std::uint32_t type = od_.get(comm, 2);
  if (type == 0 || type > 240) return;
  auto& count = tpdo_count_[static_cast<std::size_t>(k)];
  if (++count < static_cast<int>(type)) return;
  count = 0;
  can_frame f{};
  f.can_id = cob & CAN_SFF_MASK;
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

void DriveEmulator::on_sync(Clock::time_point now) {
  ++syncs_;
  if (state_ == DriveState::kFaultReactionActive) state_ = DriveState::kFault;
  if (rpdo_pending_) apply_rpdo();
  step_motor(static_cast<double>(od_.get(co::kCyclePeriod, 0)) * 1e-6);
  update_status();
  send_tpdo(0, now);
  send_tpdo(1, now);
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
  }
  for (std::size_t i = 0; i < held_.size();) {
    if (now >= held_[i].at) {
      (void)bus_.send(held_[i].f);
      held_.erase(held_.begin() + static_cast<std::ptrdiff_t>(i));
    } else {
      ++i;
    }
  }
  if (state_ == DriveState::kQuickStopActive &&
      now - quick_stop_at_ >= std::chrono::microseconds(od_.get(co::kCyclePeriod, 0))) {
    state_ = DriveState::kSwitchOnDisabled;  // the quick stop is done (zero torque at once)
    update_status();
  }
  if (state_ == DriveState::kFaultReactionActive && !emcy_pending_) {
    state_ = DriveState::kFault;  // the reaction (torque off) is done
    update_status();
  }
  if (emcy_pending_) {
    emcy_pending_ = false;
    send(pending_emcy_, now);
  }
  const std::uint32_t hb_ms = od_.get(co::kProducerHeartbeat, 0);
  if (hb_ms > 0 && !heartbeat_stopped_ && now >= next_heartbeat_) {
    send(co::heartbeat(p_.node, nmt_), now);
    next_heartbeat_ = now + std::chrono::milliseconds(hb_ms);
  }
  // the master's heartbeat, watched once it has been seen (CiA 301 7.2.8.3.2.1)
  const std::uint32_t consumer = od_.get(co::kConsumerHeartbeat, 1);
  if (master_watched_ && (consumer & 0xFFFF) != 0 &&
      now - master_seen_ > std::chrono::milliseconds(consumer & 0xFFFF)) {
    master_watched_ = false;
    const std::uint32_t option = od_.get(co::kAbortConnection, 0);
    if (option == 1) enter_fault(0x8130, 0x10);  // life guard / heartbeat error
    if (option == 2 && state_ != DriveState::kFault) state_ = DriveState::kSwitchOnDisabled;
    if (option == 3 && state_ == DriveState::kOperationEnabled) {
      state_ = DriveState::kQuickStopActive;
      quick_stop_at_ = now;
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
      send(pending_emcy_, now);
      emcy_pending_ = false;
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
