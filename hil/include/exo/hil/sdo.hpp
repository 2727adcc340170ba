// hil/include/exo/hil/sdo.hpp: SDO, both ends (CiA 301 7.2.4): expedited and segmented transfers,
// abort codes, timeouts. The client is non-blocking: a transfer is started, advanced by the frames
// the cycle receives and by poll(), and read out when it is done, so a drive can be configured
// again in the middle of a run without stopping the loop. The server serves an ObjectDictionary.
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "exo/hil/can_bus.hpp"

namespace exo::hil {

/// One entry of a drive's object dictionary.
struct OdEntry {
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
  std::string name;
  std::uint8_t size = 4;  ///< bytes: 1, 2 or 4; 0 for a visible string
  bool readable = true;
  bool writable = false;
  std::uint32_t value = 0;
  std::string text;  ///< value of a string entry
  /// validates a write (numeric entries): 0 to accept, else the abort code
  std::function<std::uint32_t(std::uint32_t)> check;
  /// called after an accepted write
  std::function<void(OdEntry&)> on_write;
};

class ObjectDictionary {
 public:
  OdEntry& add(OdEntry e);
  [[nodiscard]] OdEntry* find(std::uint16_t index, std::uint8_t sub);
  [[nodiscard]] const OdEntry* find(std::uint16_t index, std::uint8_t sub) const;
  /// The value of a numeric entry (0 when there is none).
  [[nodiscard]] std::uint32_t get(std::uint16_t index, std::uint8_t sub) const;
  /// Sets a numeric entry from the device side (no check, no hook).
  void set(std::uint16_t index, std::uint8_t sub, std::uint32_t value);
  /// SDO access: 0, or the abort code.
  std::uint32_t read(std::uint16_t index, std::uint8_t sub, std::vector<std::uint8_t>& out) const;
  std::uint32_t write(std::uint16_t index, std::uint8_t sub, std::span<const std::uint8_t> data);
  [[nodiscard]] const std::vector<OdEntry>& entries() const { return entries_; }

 private:
  std::vector<OdEntry> entries_;
};

/// The server side: answers each request frame (0x600 + node) with its response (0x580 + node).
class SdoServer {
 public:
  SdoServer(ObjectDictionary& od, std::uint8_t node) : od_(od), node_(node) {}
  /// The response to a request, or nothing (not a request for this node).
  std::optional<can_frame> handle(const can_frame& request);
  void reset() { mode_ = Mode::kIdle; }
  /// When set, a request for this object is answered with this abort code (fault injection).
  std::function<std::uint32_t(std::uint16_t index, std::uint8_t sub)> intercept;

 private:
  enum class Mode : std::uint8_t { kIdle, kUpload, kDownload };
  can_frame abort(std::uint16_t index, std::uint8_t sub, std::uint32_t code);
  ObjectDictionary& od_;
  std::uint8_t node_;
  Mode mode_ = Mode::kIdle;
  std::uint16_t index_ = 0;
  std::uint8_t sub_ = 0;
  bool toggle_ = false;
  std::vector<std::uint8_t> buffer_;
  std::size_t offset_ = 0;
  std::size_t expected_ = 0;
};

/// The client side, for one node at a time; no allocation once constructed.
class SdoClient {
 public:
  enum class State : std::uint8_t { kIdle, kBusy, kDone, kFailed };
  static constexpr std::size_t kMaxData = 256;

  explicit SdoClient(std::uint8_t node = 0) : node_(node) {}
  void set_node(std::uint8_t node) noexcept { node_ = node; }

  /// Starts writing data (1-4 bytes expedited, more segmented); false if a transfer is running
  /// or the data is longer than kMaxData.
  bool download(CanBus& bus, std::uint16_t index, std::uint8_t sub,
                std::span<const std::uint8_t> data, Clock::time_point now,
                std::chrono::microseconds timeout) noexcept;
  bool download_value(CanBus& bus, std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                      int bytes, Clock::time_point now, std::chrono::microseconds timeout) noexcept;
  /// Starts reading an object.
  bool upload(CanBus& bus, std::uint16_t index, std::uint8_t sub, Clock::time_point now,
              std::chrono::microseconds timeout) noexcept;
  /// Feeds a received frame; true when it was this client's response.
  bool on_frame(CanBus& bus, const can_frame& f, Clock::time_point now) noexcept;
  /// Times the transfer out (an abort 0x05040000 goes to the server).
  void poll(CanBus& bus, Clock::time_point now) noexcept;
  /// Back to idle after reading a result.
  void clear() noexcept { state_ = State::kIdle; }

  [[nodiscard]] State state() const noexcept { return state_; }
  [[nodiscard]] bool timed_out() const noexcept { return timed_out_; }
  /// the abort code of a failed transfer (the server's, or 0x05040000 on a timeout)
  [[nodiscard]] std::uint32_t abort_code() const noexcept { return abort_; }
  [[nodiscard]] std::span<const std::uint8_t> data() const noexcept {
    return {data_.data(), size_};
  }
  /// an uploaded value of up to 4 bytes, little-endian
  [[nodiscard]] std::uint32_t value() const noexcept;
  [[nodiscard]] std::uint16_t index() const noexcept { return index_; }
  [[nodiscard]] std::uint8_t sub() const noexcept { return sub_; }
  [[nodiscard]] bool uploading() const noexcept { return upload_; }
  /// "download 0x6060:00" / "upload 0x1008:00" (into a buffer: no allocation)
  const char* describe(char* buf, std::size_t size) const noexcept;

 private:
  void begin(std::uint16_t index, std::uint8_t sub, Clock::time_point now,
             std::chrono::microseconds timeout) noexcept;
  void fail(CanBus& bus, std::uint32_t code, bool tell_server) noexcept;
  void send_segment(CanBus& bus) noexcept;
  std::uint8_t node_;
  State state_ = State::kIdle;
  bool upload_ = false;
  bool segmented_ = false;
  bool toggle_ = false;
  bool timed_out_ = false;
  std::uint16_t index_ = 0;
  std::uint8_t sub_ = 0;
  std::uint32_t abort_ = 0;
  std::array<std::uint8_t, kMaxData> data_{};
  std::size_t size_ = 0;
  std::size_t offset_ = 0;
  std::size_t expected_ = 0;  ///< a segmented upload's announced size
  Clock::time_point deadline_{};
  std::chrono::microseconds timeout_{0};
};

}  // namespace exo::hil
