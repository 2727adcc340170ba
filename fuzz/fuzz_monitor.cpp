// exo_monitor's network side: the access decision (origin, host, token) on arbitrary headers, and
// a running Server fed arbitrary HTTP requests and WebSocket messages (the dashboard's commands
// and the Foxglove protocol's client messages) over real sockets. Never a crash; the server keeps
// answering. The first byte chooses: access fields, a raw HTTP request, or a Foxglove or dashboard
// message after a valid upgrade.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "exo/monitor/access.hpp"
#include "exo/monitor/server.hpp"
#include "fuzz_util.hpp"

namespace {

using namespace exo::monitor;

Server& server() {
  static const std::string www = [] {
    const auto d =
        std::filesystem::temp_directory_path() / ("exo_fuzz_www_" + std::to_string(getpid()));
    std::filesystem::create_directories(d);
    std::ofstream(d / "index.html") << "<!doctype html><title>fuzz</title>";
    return d.string();
  }();
  static Server s(
      [] {
        ServerOptions o;
        o.http_port = 0;
        o.foxglove_port = 0;
        o.www_dir = www;
        o.token = "0123456789abcdef0123";
        return o;
      }(),
      R"({"op":"hello"})", {{1, "sim/truth", "exo::msg::SimTruth", "module exo { };"}},
      [](const std::string& text, bool) {
        return std::string(R"({"op":"echo","n":)") + std::to_string(text.size()) + "}";
      });
  return s;
}

int connect_to(std::uint16_t port) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    close(fd);
    return -1;
  }
  return fd;
}

// Reads what comes: up to first_ms for the first bytes, then until the peer closes or has been
// quiet for quiet_ms.
std::string drain(int fd, int first_ms, int quiet_ms) {
  std::string got;
  char buf[4096];
  pollfd p{fd, POLLIN, 0};
  while (poll(&p, 1, got.empty() ? first_ms : quiet_ms) > 0) {
    const ssize_t n = recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;
    got.append(buf, static_cast<std::size_t>(n));
  }
  return got;
}

void send_all(int fd, const std::string& s) {
  std::size_t off = 0;
  while (off < s.size()) {
    const ssize_t n = send(fd, s.data() + off, s.size() - off, MSG_NOSIGNAL);
    if (n <= 0) return;
    off += static_cast<std::size_t>(n);
  }
}

std::string masked_text(std::string_view payload) {
  std::string f;
  f.push_back(static_cast<char>(0x81));
  const std::size_t n = payload.size();
  if (n < 126) {
    f.push_back(static_cast<char>(0x80 | n));
  } else if (n < 65536) {
    f.push_back(static_cast<char>(0x80 | 126));
    f.push_back(static_cast<char>(n >> 8));
    f.push_back(static_cast<char>(n & 0xff));
  } else {
    f.push_back(static_cast<char>(0x80 | 127));
    for (int i = 7; i >= 0; --i) f.push_back(static_cast<char>((n >> (8 * i)) & 0xff));
  }
  const char mask[4] = {0x12, 0x34, 0x56, 0x78};
  f.append(mask, 4);
  for (std::size_t i = 0; i < n; ++i) f.push_back(static_cast<char>(payload[i] ^ mask[i % 4]));
  return f;
}

void websocket_message(std::uint16_t port, const char* path, const char* extra,
                       std::string_view message) {
  const int fd = connect_to(port);
  if (fd < 0) return;
  send_all(fd, std::string("GET ") + path +
                   " HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
                   "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n" +
                   extra + "\r\n");
  const std::string head = drain(fd, 200, 2);
  if (head.rfind("HTTP/1.1 101", 0) == 0) {
    send_all(fd, masked_text(message));
    (void)drain(fd, 20, 2);
  }
  close(fd);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(  // NOLINT(readability-identifier-naming): libFuzzer's
    const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string_view rest(reinterpret_cast<const char*>(data) + 1, size - 1);
  switch (data[0] % 4) {
    case 0: {
      const auto f = exo::fuzz::fields(rest, 6);
      AccessPolicy p;
      p.token = "0123456789abcdef0123";
      p.allowed_origins = {std::string(f[5])};
      AccessRequest r;
      r.target = f[0];
      r.host = f[1];
      r.has_origin = !f[2].empty();
      r.origin = f[2];
      r.cookie = f[3];
      r.authorization = f[4];
      r.upgrade = (data[0] & 16) != 0;
      for (const bool loopback : {true, false}) {
        p.loopback = loopback;
        const AccessDecision d = decide_access(p, r);
        if (d.status != 200 && d.status != 401 && d.status != 403) std::abort();
        if (d.status != 200 && d.why.empty()) std::abort();
      }
      (void)query_parameter(f[0], "token");
      (void)is_loopback_address(std::string(f[1]));
      break;
    }
    case 1: {
      const int fd = connect_to(server().http_port());
      if (fd < 0) break;
      send_all(fd, std::string(rest));
      (void)shutdown(fd, SHUT_WR);
      (void)drain(fd, 200, 2);
      close(fd);
      break;
    }
    case 2:
      websocket_message(server().foxglove_port(), "/",
                        "Sec-WebSocket-Protocol: foxglove.websocket.v1\r\n", rest);
      break;
    default:
      websocket_message(server().http_port(), "/ws?token=0123456789abcdef0123", "", rest);
  }
  return 0;
}
