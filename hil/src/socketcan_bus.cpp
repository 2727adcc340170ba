// hil/src/socketcan_bus.cpp: the real back-end, a raw AF_CAN socket (Linux SocketCAN).
// Non-blocking; ppoll() for receive timeouts; every error class is received (CAN_ERR_MASK) so
// bus-off, restarts and the passive / warning levels reach the master. A bus-off controller is
// restarted by the kernel when the interface has restart-ms set (ip link set can0 type can
// restart-ms 100) or by hand (ip link set can0 type can restart); the CAN_ERR_RESTARTED frame then
// sets the state back to active. Sending on a bus-off interface fails and is counted.
#include <fcntl.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "bus_backends.hpp"

namespace exo::hil {
namespace {

class SocketCanBus final : public CanBus {
 public:
  explicit SocketCanBus(const std::string& iface) : CanBus(iface) {
    if (iface.size() >= IFNAMSIZ) throw CanBusError("socketcan:" + iface + ": name too long");
    fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
    if (fd_ < 0) {
      const int e = errno;
      throw CanBusError("socketcan:" + iface + ": socket(AF_CAN): " + std::strerror(e) +
                        (e == EAFNOSUPPORT
                             ? " (this kernel has no CAN support: load the can and can-raw "
                               "modules, or use a udp:PORT bus)"
                             : ""));
    }
    ifreq ifr{};
    std::strncpy(ifr.ifr_name, iface.c_str(), IFNAMSIZ - 1);
    if (::ioctl(fd_, SIOCGIFINDEX, &ifr) < 0) {
      const int e = errno;
      ::close(fd_);
      throw CanBusError("socketcan:" + iface + ": no such CAN interface (" + std::strerror(e) +
                        "); create it, e.g. ip link add dev vcan0 type vcan && ip link set up "
                        "vcan0");
    }
    sockaddr_can addr{};
    addr.can_family = AF_CAN;
    addr.can_ifindex = ifr.ifr_ifindex;
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) {
      const int e = errno;
      ::close(fd_);
      throw CanBusError("socketcan:" + iface + ": bind: " + std::strerror(e));
    }
    const can_err_mask_t all = CAN_ERR_MASK;
    if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &all, sizeof all) < 0) {
      const int e = errno;
      ::close(fd_);
      throw CanBusError("socketcan:" + iface + ": CAN_RAW_ERR_FILTER: " + std::strerror(e));
    }
  }
  ~SocketCanBus() override { ::close(fd_); }

  bool send(const can_frame& f) noexcept override {
    const ssize_t n = ::write(fd_, &f, sizeof f);
    if (n != static_cast<ssize_t>(sizeof f)) {  // EAGAIN / ENOBUFS: the queue is full; ENETDOWN
      ++send_failed_;
      return false;
    }
    ++sent_;
    return true;
  }

  bool receive(can_frame& f, std::chrono::microseconds timeout) noexcept override {
    for (;;) {
      const ssize_t n = ::read(fd_, &f, sizeof f);
      if (n == static_cast<ssize_t>(sizeof f)) {
        if (f.can_id & CAN_ERR_FLAG) {
          track_error(f);
        } else {
          ++received_;
        }
        return true;
      }
      if (n >= 0 || (errno != EAGAIN && errno != EINTR)) {
        ++bad_input_;
        return false;
      }
      if (errno == EINTR) continue;
      if (timeout.count() <= 0) return false;
      pollfd p{fd_, POLLIN, 0};
      const timespec ts{static_cast<time_t>(timeout.count() / 1000000),
                        static_cast<long>(timeout.count() % 1000000) * 1000};
      if (::ppoll(&p, 1, &ts, nullptr) <= 0) return false;
      timeout = std::chrono::microseconds(0);
    }
  }

  void set_filters(std::span<const can_filter> filters) override {
    const can_filter* data = filters.empty() ? nullptr : filters.data();
    if (filters.empty()) {  // everything: one filter with mask 0
      static const can_filter all{0, 0};
      data = &all;
    }
    const auto len =
        static_cast<socklen_t>(std::max<std::size_t>(1, filters.size()) * sizeof(can_filter));
    if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, data, len) < 0)
      throw CanBusError("socketcan:" + name() + ": CAN_RAW_FILTER: " + std::strerror(errno));
  }

 private:
  int fd_ = -1;
};

}  // namespace

std::unique_ptr<CanBus> open_socketcan(const std::string& iface) {
  return std::make_unique<SocketCanBus>(iface);
}

}  // namespace exo::hil
