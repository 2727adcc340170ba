// hil/src/can_bus.cpp: the bus interface's shared parts, the in-process hub and open_bus().
#include "exo/hil/can_bus.hpp"

#include <algorithm>
#include <cstring>
#include <map>

#include "bus_backends.hpp"

namespace exo::hil {

const char* to_string(BusState s) noexcept {
  switch (s) {
    case BusState::kActive:
      return "error-active";
    case BusState::kWarning:
      return "error-warning";
    case BusState::kPassive:
      return "error-passive";
    case BusState::kBusOff:
      return "bus-off";
  }
  return "?";
}

BusCounters CanBus::counters() const noexcept {
  return {sent_.load(),         received_.load(),  send_failed_.load(),
          error_frames_.load(), overflows_.load(), bad_input_.load()};
}

void CanBus::track_error(const can_frame& f) noexcept {
  ++error_frames_;
  const canid_t cls = f.can_id & CAN_ERR_MASK;
  if (cls & CAN_ERR_BUSOFF) {
    state_ = BusState::kBusOff;
  } else if (cls & CAN_ERR_RESTARTED) {
    state_ = BusState::kActive;
  } else if (cls & CAN_ERR_CRTL) {
    const std::uint8_t c = f.data[1];
    if (c & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) {
      state_ = BusState::kPassive;
    } else if (c & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) {
      state_ = BusState::kWarning;
    } else if (c & 0x40) {  // CAN_ERR_CRTL_ACTIVE (Linux 5.x): back to error-active
      state_ = BusState::kActive;
    }
  }
}

bool passes(const can_frame& f, std::span<const can_filter> filters) noexcept {
  if (filters.empty() || (f.can_id & CAN_ERR_FLAG)) return true;
  return std::any_of(filters.begin(), filters.end(), [&](const can_filter& k) {
    const bool inverted = (k.can_id & CAN_INV_FILTER) != 0;
    const bool hit = ((f.can_id & k.can_mask) == ((k.can_id & ~CAN_INV_FILTER) & k.can_mask));
    return hit != inverted;
  });
}

can_frame make_frame(canid_t id, std::initializer_list<std::uint8_t> data) noexcept {
  can_frame f{};
  f.can_id = id;
  f.can_dlc = static_cast<std::uint8_t>(std::min<std::size_t>(data.size(), 8));
  std::copy_n(data.begin(), f.can_dlc, f.data);
  return f;
}

// --- QueuedBus

QueuedBus::QueuedBus(std::string name, std::size_t capacity)
    : CanBus(std::move(name)), ring_(capacity) {}

void QueuedBus::deliver(const can_frame& f) noexcept {
  {
    const std::lock_guard<std::mutex> lock(m_);
    if (!passes(f, {filters_.data(), n_filters_})) return;
    if (size_ == ring_.size()) {
      ++overflows_;
      return;
    }
    ring_[(head_ + size_) % ring_.size()] = f;
    ++size_;
  }
  cv_.notify_one();
}

bool QueuedBus::receive(can_frame& f, std::chrono::microseconds timeout) noexcept {
  std::unique_lock<std::mutex> lock(m_);
  if (size_ == 0) {
    if (timeout.count() <= 0) return false;
    if (!cv_.wait_for(lock, timeout, [&] { return size_ > 0; })) return false;
  }
  f = ring_[head_];
  head_ = (head_ + 1) % ring_.size();
  --size_;
  lock.unlock();
  if (f.can_id & CAN_ERR_FLAG) {
    track_error(f);
  } else {
    ++received_;
  }
  return true;
}

void QueuedBus::set_filters(std::span<const can_filter> filters) {
  if (filters.size() > filters_.size())
    throw CanBusError(name() + ": at most " + std::to_string(filters_.size()) + " filters");
  const std::lock_guard<std::mutex> lock(m_);
  std::copy(filters.begin(), filters.end(), filters_.begin());
  n_filters_ = filters.size();
}

// --- in-process hub

std::shared_ptr<UserBusHub> UserBusHub::named(const std::string& name) {
  static std::mutex m;
  static std::map<std::string, std::weak_ptr<UserBusHub>> hubs;
  const std::lock_guard<std::mutex> lock(m);
  auto hub = hubs[name].lock();
  if (!hub) {
    hub = std::make_shared<UserBusHub>();
    hubs[name] = hub;
  }
  return hub;
}

void UserBusHub::attach(QueuedBus* endpoint) {
  const std::lock_guard<std::mutex> lock(m_);
  endpoints_.push_back(endpoint);
}

void UserBusHub::detach(QueuedBus* endpoint) {
  const std::lock_guard<std::mutex> lock(m_);
  std::erase(endpoints_, endpoint);
}

void UserBusHub::broadcast(const QueuedBus* from, const can_frame& f) noexcept {
  const std::lock_guard<std::mutex> lock(m_);
  for (QueuedBus* e : endpoints_)
    if (e != from) e->deliver(f);
}

UserBus::UserBus(std::shared_ptr<UserBusHub> hub, std::string name)
    : QueuedBus(std::move(name)), hub_(std::move(hub)) {
  hub_->attach(this);
}

UserBus::~UserBus() { hub_->detach(this); }

bool UserBus::send(const can_frame& f) noexcept {
  if (state_ == BusState::kBusOff) {
    ++send_failed_;
    return false;
  }
  hub_->broadcast(this, f);
  ++sent_;
  return true;
}

// --- open_bus

std::unique_ptr<CanBus> open_bus(const std::string& spec) {
  const auto colon = spec.find(':');
  const std::string kind = spec.substr(0, colon);
  const std::string arg = colon == std::string::npos ? "" : spec.substr(colon + 1);
  if (colon == std::string::npos || arg.empty())
    throw CanBusError("bus '" + spec +
                      "': expected socketcan:IFACE (e.g. socketcan:can0), udp:PORT (e.g. "
                      "udp:47000) or hub:NAME");
  if (kind == "socketcan") return open_socketcan(arg);
  if (kind == "hub") return std::make_unique<UserBus>(UserBusHub::named(arg), arg);
  if (kind == "udp") {
    char* end = nullptr;
    const long port = std::strtol(arg.c_str(), &end, 10);
    if (*end != '\0' || port < 1024 || port > 65535)
      throw CanBusError("bus '" + spec + "': expected a UDP port from 1024 to 65535");
    return open_udp(static_cast<std::uint16_t>(port));
  }
  throw CanBusError("bus '" + spec + "': unknown kind '" + kind +
                    "' (expected socketcan, udp or hub)");
}

}  // namespace exo::hil
