// hil/include/exo/hil/candump.hpp: frames in the candump log format of can-utils,
//   (1700000000.000000) can0 601#4041600000000000
// so that candump/canplayer/cansniffer users and scripts read exohil's bus logs as they are.
// CandumpLogger writes them off the control path: log() copies the frame into a fixed ring and a
// background thread writes the file, so the cycle never waits on the disk.
#pragma once
#include <array>
#include <atomic>
#include <cstdio>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "exo/hil/can_bus.hpp"

namespace exo::hil {

/// One line without the newline: "(sec.usec) iface ID#DATA"; ID has 3 hex digits for a standard
/// frame, 8 for an extended or error frame; a remote frame is ID#R.
[[nodiscard]] std::string format_candump(const can_frame& f, double unix_time_s,
                                         std::string_view iface);

struct CandumpLine {
  double time_s = 0.0;
  std::string iface;
  can_frame frame{};
};
/// Parses one line; nullopt when it is not in the format.
[[nodiscard]] std::optional<CandumpLine> parse_candump(std::string_view line);

/// Wall-clock seconds (CLOCK_REALTIME), as candump stamps its lines.
[[nodiscard]] double unix_time_s() noexcept;

class CandumpLogger {
 public:
  /// Opens (truncates) the file; CanBusError naming it when that fails.
  explicit CandumpLogger(const std::string& path, std::size_t capacity = 1 << 16);
  ~CandumpLogger();
  CandumpLogger(const CandumpLogger&) = delete;
  CandumpLogger& operator=(const CandumpLogger&) = delete;

  /// From one thread (the cycle's): records the frame with the current wall time. Never blocks;
  /// when the ring is full the frame is counted as dropped.
  void log(const can_frame& f, const std::string& iface) noexcept;
  [[nodiscard]] std::uint64_t dropped() const noexcept { return dropped_.load(); }
  [[nodiscard]] std::uint64_t written() const noexcept { return written_.load(); }

 private:
  struct Entry {
    double t = 0.0;
    std::array<char, 16> iface{};  ///< a copy (IFNAMSIZ): the bus may be gone when it is written
    can_frame frame{};
  };
  void run();
  void drain();

  std::FILE* file_ = nullptr;
  std::vector<Entry> ring_;
  std::atomic<std::size_t> head_{0};  // written by the thread (consumer)
  std::atomic<std::size_t> tail_{0};  // written by log() (producer)
  std::atomic<std::uint64_t> dropped_{0};
  std::atomic<std::uint64_t> written_{0};
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

/// A bus that logs every frame it sends and receives (error frames too) to a CandumpLogger.
class LoggedBus final : public CanBus {
 public:
  LoggedBus(std::unique_ptr<CanBus> bus, CandumpLogger& log)
      : CanBus(bus->name()), bus_(std::move(bus)), log_(log) {}
  bool send(const can_frame& f) noexcept override {
    if (!bus_->send(f)) {
      ++send_failed_;
      return false;
    }
    ++sent_;
    log_.log(f, name());
    return true;
  }
  bool receive(can_frame& f, std::chrono::microseconds timeout) noexcept override {
    if (!bus_->receive(f, timeout)) return false;
    if (f.can_id & CAN_ERR_FLAG) {
      track_error(f);
    } else {
      ++received_;
    }
    log_.log(f, name());
    return true;
  }
  void set_filters(std::span<const can_filter> filters) override { bus_->set_filters(filters); }
  [[nodiscard]] CanBus& inner() noexcept { return *bus_; }

 private:
  std::unique_ptr<CanBus> bus_;
  CandumpLogger& log_;
};

}  // namespace exo::hil
