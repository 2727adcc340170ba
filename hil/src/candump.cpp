// hil/src/candump.cpp
#include "exo/hil/candump.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <ctime>

namespace exo::hil {

double unix_time_s() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

std::string format_candump(const can_frame& f, double t, std::string_view iface) {
  char buf[96];
  const auto sec = static_cast<long long>(t);
  auto usec = std::llround((t - static_cast<double>(sec)) * 1e6);
  long long s = sec;
  if (usec >= 1000000) {
    ++s;
    usec -= 1000000;
  }
  int n = std::snprintf(buf, sizeof buf, "(%lld.%06lld) %.*s ", s, usec,
                        static_cast<int>(iface.size()), iface.data());
  const bool wide = (f.can_id & (CAN_EFF_FLAG | CAN_ERR_FLAG)) != 0;
  const canid_t id = (f.can_id & CAN_ERR_FLAG)   ? (f.can_id & (CAN_ERR_MASK | CAN_ERR_FLAG))
                     : (f.can_id & CAN_EFF_FLAG) ? (f.can_id & CAN_EFF_MASK)
                                                 : (f.can_id & CAN_SFF_MASK);
  n += std::snprintf(buf + n, sizeof buf - static_cast<std::size_t>(n), wide ? "%08X#" : "%03X#",
                     id);
  if (f.can_id & CAN_RTR_FLAG) {
    buf[n++] = 'R';
  } else {
    for (int i = 0; i < f.can_dlc && i < 8; ++i)
      n += std::snprintf(buf + n, sizeof buf - static_cast<std::size_t>(n), "%02X", f.data[i]);
  }
  return {buf, static_cast<std::size_t>(n)};
}

std::optional<CandumpLine> parse_candump(std::string_view line) {
  CandumpLine out;
  if (line.size() < 4 || line.front() != '(') return std::nullopt;
  const auto close = line.find(')');
  if (close == std::string_view::npos) return std::nullopt;
  // the stamp is seconds.fraction in decimal digits, as candump writes it (strtod alone would
  // also take " 1", "-1", "inf", "0x1p3")
  const std::string stamp(line.substr(1, close - 1));
  const auto dot = stamp.find('.');
  const auto digits = [](std::string_view d) {
    return !d.empty() &&
           std::all_of(d.begin(), d.end(), [](char c) { return c >= '0' && c <= '9'; });
  };
  // at most 10 digits of seconds (found by fuzz_candump: 1.8e21 s did not survive being written
  // back) and 9 of fraction
  if (!digits(std::string_view(stamp).substr(0, dot)) || std::min(dot, stamp.size()) > 10 ||
      (dot != std::string::npos &&
       (!digits(std::string_view(stamp).substr(dot + 1)) || stamp.size() - dot - 1 > 9)))
    return std::nullopt;
  out.time_s = std::strtod(stamp.c_str(), nullptr);
  std::string_view rest = line.substr(close + 1);
  if (rest.empty() || rest.front() != ' ') return std::nullopt;
  rest.remove_prefix(1);
  const auto space = rest.find(' ');
  if (space == std::string_view::npos || space == 0) return std::nullopt;
  // an interface name: at most 15 characters (IFNAMSIZ), printable, no '/' (found by
  // fuzz_candump: a name with NUL bytes was taken, and could not be written back)
  const std::string_view iface = rest.substr(0, space);
  if (iface.size() > 15 || !std::all_of(iface.begin(), iface.end(),
                                        [](char c) { return c > ' ' && c < 0x7f && c != '/'; }))
    return std::nullopt;
  out.iface = std::string(iface);
  rest.remove_prefix(space + 1);
  const auto hash = rest.find('#');
  if (hash != 3 && hash != 8) return std::nullopt;
  std::uint32_t id = 0;
  if (std::from_chars(rest.data(), rest.data() + hash, id, 16).ptr != rest.data() + hash)
    return std::nullopt;
  if (hash == 8) {
    // 29 bits, or an error frame's class bits with its flag; no other flag bits (found by
    // fuzz_candump: 60000081 set the remote-request flag of an error frame)
    if ((id & ~(CAN_EFF_MASK | CAN_ERR_FLAG)) != 0) return std::nullopt;
    out.frame.can_id = (id & CAN_ERR_FLAG) ? id : (id & CAN_EFF_MASK) | CAN_EFF_FLAG;
  } else {
    if (id > CAN_SFF_MASK) return std::nullopt;
    out.frame.can_id = id;
  }
  std::string_view data = rest.substr(hash + 1);
  if (data == "R") {
    out.frame.can_id |= CAN_RTR_FLAG;
    return out;
  }
  if (data.size() % 2 != 0 || data.size() > 16) return std::nullopt;
  out.frame.can_dlc = static_cast<std::uint8_t>(data.size() / 2);
  for (std::size_t i = 0; i < out.frame.can_dlc; ++i) {
    std::uint8_t b = 0;
    if (std::from_chars(data.data() + 2 * i, data.data() + 2 * i + 2, b, 16).ptr !=
        data.data() + 2 * i + 2)
      return std::nullopt;
    out.frame.data[i] = b;
  }
  return out;
}

CandumpLogger::CandumpLogger(const std::string& path, std::size_t capacity) : ring_(capacity) {
  file_ = std::fopen(path.c_str(), "w");
  if (!file_) throw CanBusError(path + ": cannot write the candump log: " + std::strerror(errno));
  thread_ = std::thread([this] { run(); });
}

CandumpLogger::~CandumpLogger() {
  stop_ = true;
  thread_.join();
  drain();
  std::fclose(file_);
}

void CandumpLogger::log(const can_frame& f, const std::string& iface) noexcept {
  const std::size_t tail = tail_.load(std::memory_order_relaxed);
  const std::size_t next = (tail + 1) % ring_.size();
  if (next == head_.load(std::memory_order_acquire)) {
    ++dropped_;
    return;
  }
  Entry& e = ring_[tail];
  e.t = unix_time_s();
  const std::size_t n = std::min(iface.size(), e.iface.size() - 1);
  std::copy_n(iface.data(), n, e.iface.begin());
  e.iface[n] = '\0';
  e.frame = f;
  tail_.store(next, std::memory_order_release);
}

void CandumpLogger::drain() {
  std::size_t head = head_.load(std::memory_order_relaxed);
  const std::size_t tail = tail_.load(std::memory_order_acquire);
  while (head != tail) {
    const Entry& e = ring_[head];
    const std::string line = format_candump(e.frame, e.t, e.iface.data());
    std::fputs(line.c_str(), file_);
    std::fputc('\n', file_);
    ++written_;
    head = (head + 1) % ring_.size();
    head_.store(head, std::memory_order_release);
  }
  std::fflush(file_);
}

void CandumpLogger::run() {
  while (!stop_) {
    drain();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

}  // namespace exo::hil
