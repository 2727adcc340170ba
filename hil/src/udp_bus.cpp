// hil/src/udp_bus.cpp: the user-space bus between processes, frames tunnelled over loopback UDP.
// Star topology with an elected relay: the endpoint that binds 127.0.0.1:PORT is the relay; the
// others bind an ephemeral port and say hello every 200 ms. The relay answers each hello
// (welcome), hands every frame from one endpoint to all the others and to its own queue, and
// forgets an endpoint silent for 2 s. An endpoint that hears no welcome for 1 s tries to bind the
// port itself, so the bus survives its relay leaving. A datagram is 24 bytes: "EXCN", version 1,
// kind (1 hello, 2 welcome, 3 frame), two zero bytes, the can_frame; anything else is counted as
// bad input and dropped.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <thread>

#include "bus_backends.hpp"

namespace exo::hil {
namespace {

struct Datagram {
  std::array<char, 4> magic{'E', 'X', 'C', 'N'};
  std::uint8_t version = 1;
  std::uint8_t kind = 0;
  std::array<std::uint8_t, 2> zero{};
  can_frame frame{};
};
static_assert(sizeof(Datagram) == 24);
constexpr std::uint8_t kHello = 1, kWelcome = 2, kFrame = 3;

bool same(const sockaddr_in& a, const sockaddr_in& b) {
  return a.sin_port == b.sin_port && a.sin_addr.s_addr == b.sin_addr.s_addr;
}

class UdpBus final : public QueuedBus {
 public:
  explicit UdpBus(std::uint16_t port) : QueuedBus("udp" + std::to_string(port)) {
    hub_addr_.sin_family = AF_INET;
    hub_addr_.sin_port = htons(port);
    hub_addr_.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    open_socket();
    thread_ = std::thread([this] { run(); });
  }
  ~UdpBus() override {
    stop_ = true;
    thread_.join();
    ::close(fd_.load());
  }

  bool send(const can_frame& f) noexcept override {
    Datagram d;
    d.kind = kFrame;
    d.frame = f;
    const std::lock_guard<std::mutex> lock(peers_m_);
    bool ok = false;
    if (relay_) {
      for (const Peer& p : peers_) ok = transmit(d, p.addr) || ok;
    } else {
      ok = transmit(d, hub_addr_);
    }
    if (ok) ++sent_;
    return ok;  // false: no endpoint took it (as a frame no node acknowledges)
  }

 private:
  struct Peer {
    sockaddr_in addr{};
    Clock::time_point seen;
  };

  void open_socket() {
    const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (fd < 0) throw CanBusError(name() + ": socket: " + std::strerror(errno));
    sockaddr_in a = hub_addr_;
    if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0) {
      relay_ = true;
    } else {
      a.sin_port = 0;
      if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) < 0) {
        const int e = errno;
        ::close(fd);
        throw CanBusError(name() + ": bind: " + std::strerror(e));
      }
      relay_ = false;
    }
    const int old = fd_.exchange(fd);
    if (old >= 0) ::close(old);
  }

  bool transmit(const Datagram& d, const sockaddr_in& to) noexcept {
    if (::sendto(fd_.load(), &d, sizeof d, 0, reinterpret_cast<const sockaddr*>(&to), sizeof to) !=
        static_cast<ssize_t>(sizeof d)) {
      ++send_failed_;
      return false;
    }
    return true;
  }

  void run() {
    Clock::time_point last_hello{}, last_welcome = Clock::now();
    Datagram d;
    while (!stop_) {
      const auto now = Clock::now();
      if (!relay_) {
        if (now - last_hello > std::chrono::milliseconds(200)) {
          Datagram h;
          h.kind = kHello;
          (void)transmit(h, hub_addr_);
          last_hello = now;
        }
        if (now - last_welcome > std::chrono::seconds(1)) {
          // the relay has gone: try to take its place (or find the one that did)
          try_take_over();
          last_welcome = now;
        }
      } else {
        const std::lock_guard<std::mutex> lock(peers_m_);
        std::erase_if(peers_,
                      [&](const Peer& p) { return now - p.seen > std::chrono::seconds(2); });
      }
      pollfd p{fd_.load(), POLLIN, 0};
      if (::poll(&p, 1, 50) <= 0) continue;
      for (;;) {
        sockaddr_in from{};
        socklen_t len = sizeof from;
        const ssize_t n =
            ::recvfrom(fd_.load(), &d, sizeof d, 0, reinterpret_cast<sockaddr*>(&from), &len);
        if (n < 0) break;
        if (n != static_cast<ssize_t>(sizeof d) || std::memcmp(d.magic.data(), "EXCN", 4) != 0 ||
            d.version != 1 || d.frame.can_dlc > 8) {
          ++bad_input_;
          continue;
        }
        if (d.kind == kWelcome) {
          last_welcome = Clock::now();
        } else if (d.kind == kHello && relay_) {
          note_peer(from);
          Datagram w;
          w.kind = kWelcome;
          (void)transmit(w, from);
        } else if (d.kind == kFrame) {
          if (relay_) {
            note_peer(from);
            const std::lock_guard<std::mutex> lock(peers_m_);
            for (const Peer& q : peers_)
              if (!same(q.addr, from)) (void)transmit(d, q.addr);
          }
          deliver(d.frame);
        } else {
          ++bad_input_;
        }
      }
    }
  }

  void note_peer(const sockaddr_in& from) {
    const std::lock_guard<std::mutex> lock(peers_m_);
    for (Peer& p : peers_) {
      if (same(p.addr, from)) {
        p.seen = Clock::now();
        return;
      }
    }
    if (peers_.size() < 64) peers_.push_back({from, Clock::now()});
  }

  void try_take_over() {
    const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (fd < 0) return;
    sockaddr_in a = hub_addr_;
    if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0) {
      const std::lock_guard<std::mutex> lock(peers_m_);
      const int old = fd_.exchange(fd);
      ::close(old);
      relay_ = true;
      peers_.clear();
    } else {
      ::close(fd);
    }
  }

  sockaddr_in hub_addr_{};
  std::atomic<int> fd_{-1};
  std::atomic<bool> relay_{false};
  std::atomic<bool> stop_{false};
  std::mutex peers_m_;
  std::vector<Peer> peers_;
  std::thread thread_;
};

}  // namespace

std::unique_ptr<CanBus> open_udp(std::uint16_t port) { return std::make_unique<UdpBus>(port); }

}  // namespace exo::hil
