// monitor/include/exo/monitor/access.hpp: who may use exo_monitor's dashboard and Foxglove bridge.
// A page from another web site must not drive the person: every WebSocket upgrade with an Origin
// header must come from the dashboard's own origin (or one the user allows); a client that sends
// no Origin (a program, Foxglove Studio's desktop app) is not a web page. Pushes need the
// server's token; bound beyond loopback, everything does. On loopback, a Host header that names
// another machine is refused (a DNS-rebinding page would otherwise be "same origin").
// The token comes with a request as ?token=, the cookie exo_token (set by a request that gave
// it in the query, so the page's own later requests carry it) or "Authorization: Bearer".
// Pure functions of the request's headers: no sockets, tested and fuzzed directly.
#pragma once
#include <string>
#include <string_view>
#include <vector>

namespace exo::monitor {

struct AccessPolicy {
  bool loopback = true;                      ///< the listeners are bound to a loopback address
  std::string token;                         ///< required for pushes (everything beyond loopback)
  std::vector<std::string> allowed_origins;  ///< origins allowed besides the page's own
};

/// The headers of one HTTP request (or WebSocket upgrade) that decide its access.
struct AccessRequest {
  std::string_view target;  ///< the request target, with its query
  std::string_view host;    ///< Host header ("" when absent)
  bool has_origin = false;
  std::string_view origin;         ///< Origin header
  std::string_view cookie;         ///< Cookie header
  std::string_view authorization;  ///< Authorization header
  bool upgrade = false;            ///< a WebSocket upgrade
};

struct AccessDecision {
  int status = 200;         ///< 200: served; 401 (no or wrong token) or 403 (origin, host)
  std::string why;          ///< for a refusal: what was wrong, for the client and the log
  bool authorized = false;  ///< the request carries the token
  bool set_cookie = false;  ///< the token came in the query: answer with the cookie
};

[[nodiscard]] AccessDecision decide_access(const AccessPolicy& policy, const AccessRequest& req);

/// The value of a query parameter of a request target ("" when absent).
[[nodiscard]] std::string query_parameter(std::string_view target, std::string_view name);

/// The target without its query.
[[nodiscard]] std::string_view target_path(std::string_view target);

/// 32 hex digits from the operating system's random source (std::random_device): a secret, not a
/// simulation input, so it is deliberately not seeded from the scenario.
[[nodiscard]] std::string generate_token();

/// The token in FILE (its first line, trimmed): 16 or more characters of [A-Za-z0-9_-].
/// std::runtime_error naming the file and what is wrong.
[[nodiscard]] std::string read_token_file(const std::string& path);

/// True for 127.0.0.0/8 and ::1; false for any other address, 0.0.0.0 and :: included.
[[nodiscard]] bool is_loopback_address(const std::string& address);

/// The Set-Cookie value carrying the token (HttpOnly, SameSite=Strict).
[[nodiscard]] std::string token_cookie(const std::string& token);

}  // namespace exo::monitor
