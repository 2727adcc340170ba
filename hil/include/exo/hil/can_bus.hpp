// hil/include/exo/hil/can_bus.hpp: one CAN bus interface with three back-ends.
//   socketcan:IFACE  raw AF_CAN socket on a Linux CAN interface (can0, vcan0): non-blocking,
//                    every error class reported (CAN_ERR_MASK), bus-off and restart tracked
//   udp:PORT         a user-space bus between processes on this host: frames tunnelled over
//                    loopback UDP; whichever endpoint binds 127.0.0.1:PORT first relays for the
//                    others, and another takes over when it leaves
//   hub:NAME         a user-space bus inside one process (threads, tests)
// Frames are Linux's struct can_frame in every back-end, so code and logs are the same on all.
// SocketCAN takes no lock in the cycle (one non-blocking syscall per frame). The user-space buses
// are for tests and benches without CAN: their queues take a short mutex shared with the
// transport's thread (never held across a wait or a syscall, except the udp relay's sendto()s).
#pragma once
#include <linux/can.h>
#include <linux/can/error.h>

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace exo::hil {

using Clock = std::chrono::steady_clock;

/// A bus that cannot be opened or is misconfigured; the message names the bus and the cause.
class CanBusError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The controller's error state as the error frames report it (ISO 11898-1 fault confinement).
enum class BusState : std::uint8_t { kActive, kWarning, kPassive, kBusOff };
[[nodiscard]] const char* to_string(BusState s) noexcept;

struct BusCounters {
  std::uint64_t sent = 0;
  std::uint64_t received = 0;
  std::uint64_t send_failed = 0;   ///< the bus could not take a frame (queue full, bus-off)
  std::uint64_t error_frames = 0;  ///< error frames received
  std::uint64_t overflows = 0;     ///< frames lost because the receive queue was full
  std::uint64_t bad_input = 0;     ///< malformed datagrams on a udp bus, dropped
};

class CanBus {
 public:
  explicit CanBus(std::string name) : name_(std::move(name)) {}
  virtual ~CanBus() = default;
  CanBus(const CanBus&) = delete;
  CanBus& operator=(const CanBus&) = delete;

  /// Hands one frame to the bus; false when it cannot take it now (queue full, bus-off, no
  /// peer). Never blocks.
  virtual bool send(const can_frame& f) noexcept = 0;
  /// The next frame: a data frame or, with CAN_ERR_FLAG in can_id, an error frame. Waits up to
  /// timeout for one (zero: only what is already there); false when none came.
  virtual bool receive(can_frame& f, std::chrono::microseconds timeout) noexcept = 0;
  /// Only frames whose (can_id & mask) equals (filter id & mask) for one filter are received, as
  /// CAN_RAW_FILTER; an empty list receives everything. Error frames always pass.
  virtual void set_filters(std::span<const can_filter> filters) = 0;

  [[nodiscard]] BusState state() const noexcept { return state_.load(); }
  /// the interface name, as in candump logs
  [[nodiscard]] const std::string& name() const noexcept { return name_; }
  [[nodiscard]] BusCounters counters() const noexcept;

 protected:
  /// Updates the error state from an error frame (bus-off, restarted, passive, warning).
  void track_error(const can_frame& f) noexcept;
  std::atomic<std::uint64_t> sent_{0}, received_{0}, send_failed_{0}, error_frames_{0},
      overflows_{0}, bad_input_{0};
  std::atomic<BusState> state_{BusState::kActive};

 private:
  std::string name_;
};

/// Opens a bus from its spec (socketcan:IFACE, udp:PORT, hub:NAME); CanBusError naming the spec
/// when it is malformed or the interface cannot be opened.
std::unique_ptr<CanBus> open_bus(const std::string& spec);

/// True when a frame passes a filter list (the rule of CAN_RAW_FILTER).
[[nodiscard]] bool passes(const can_frame& f, std::span<const can_filter> filters) noexcept;

/// A frame from its id and data bytes (at most 8).
[[nodiscard]] can_frame make_frame(canid_t id, std::initializer_list<std::uint8_t> data) noexcept;

/// A user-space bus shares this queue logic: frames delivered by the transport wait in a fixed
/// ring (no allocation after construction) until receive() takes them.
class QueuedBus : public CanBus {
 public:
  explicit QueuedBus(std::string name, std::size_t capacity = 4096);
  bool receive(can_frame& f, std::chrono::microseconds timeout) noexcept override;
  void set_filters(std::span<const can_filter> filters) override;
  /// Called by the transport for every frame on the bus from another endpoint.
  void deliver(const can_frame& f) noexcept;

 private:
  std::mutex m_;
  std::condition_variable cv_;
  std::vector<can_frame> ring_;
  std::size_t head_ = 0;
  std::size_t size_ = 0;
  std::array<can_filter, 64> filters_{};
  std::size_t n_filters_ = 0;
};

class UserBusHub;

/// An endpoint on an in-process hub.
class UserBus final : public QueuedBus {
 public:
  UserBus(std::shared_ptr<UserBusHub> hub, std::string name);
  ~UserBus() override;
  bool send(const can_frame& f) noexcept override;

 private:
  std::shared_ptr<UserBusHub> hub_;
};

/// The in-process bus: every frame sent by one endpoint reaches all the others. Tests can inject
/// error frames (bus-off, restarted) as a controller would report them.
class UserBusHub {
 public:
  /// The hub of this name in this process (made on first use).
  static std::shared_ptr<UserBusHub> named(const std::string& name);
  void attach(QueuedBus* endpoint);
  void detach(QueuedBus* endpoint);
  void broadcast(const QueuedBus* from, const can_frame& f) noexcept;
  /// Delivers an error frame to every endpoint.
  void inject_error(const can_frame& f) noexcept { broadcast(nullptr, f); }

 private:
  std::mutex m_;
  std::vector<QueuedBus*> endpoints_;
};

}  // namespace exo::hil
