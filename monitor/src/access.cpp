#include "exo/monitor/access.hpp"

#include <arpa/inet.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <fstream>
#include <random>
#include <stdexcept>

namespace exo::monitor {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

// Compares in time independent of where the strings differ (the token is a secret).
bool same_secret(std::string_view a, std::string_view b) {
  if (a.size() != b.size() || a.empty()) return false;
  unsigned char diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    diff = static_cast<unsigned char>(
        diff | (static_cast<unsigned char>(a[i]) ^ static_cast<unsigned char>(b[i])));
  return diff == 0;
}

// The host name of a Host header: "[::1]:8080" -> "::1", "localhost:8080" -> "localhost".
std::string host_name(std::string_view host) {
  host = trim(host);
  if (!host.empty() && host.front() == '[') {
    const auto end = host.find(']');
    return lower(host.substr(1, end == std::string_view::npos ? host.size() - 1 : end - 1));
  }
  return lower(host.substr(0, host.find(':')));
}

bool local_name(const std::string& name) {
  if (name == "localhost" || (name.size() > 10 && name.ends_with(".localhost"))) return true;
  return is_loopback_address(name);
}

std::string cookie_value(std::string_view cookies, std::string_view name) {
  while (!cookies.empty()) {
    const auto semi = cookies.find(';');
    const std::string_view part = trim(cookies.substr(0, semi));
    const auto eq = part.find('=');
    if (eq != std::string_view::npos && trim(part.substr(0, eq)) == name)
      return std::string(trim(part.substr(eq + 1)));
    if (semi == std::string_view::npos) break;
    cookies.remove_prefix(semi + 1);
  }
  return {};
}

std::string bearer(std::string_view authorization) {
  authorization = trim(authorization);
  if (authorization.size() < 7 || lower(authorization.substr(0, 7)) != "bearer ") return {};
  return std::string(trim(authorization.substr(7)));
}

bool valid_token_text(std::string_view t) {
  return t.size() >= 16 && std::all_of(t.begin(), t.end(), [](unsigned char c) {
           return std::isalnum(c) || c == '-' || c == '_';
         });
}

}  // namespace

std::string_view target_path(std::string_view target) { return target.substr(0, target.find('?')); }

std::string query_parameter(std::string_view target, std::string_view name) {
  const auto q = target.find('?');
  if (q == std::string_view::npos) return {};
  std::string_view query = target.substr(q + 1);
  while (!query.empty()) {
    const auto amp = query.find('&');
    const std::string_view part = query.substr(0, amp);
    const auto eq = part.find('=');
    if (part.substr(0, eq) == name)
      return eq == std::string_view::npos ? std::string() : std::string(part.substr(eq + 1));
    if (amp == std::string_view::npos) break;
    query.remove_prefix(amp + 1);
  }
  return {};
}

AccessDecision decide_access(const AccessPolicy& policy, const AccessRequest& req) {
  AccessDecision d;
  const std::string host = host_name(req.host);
  if (policy.loopback && !host.empty() && !local_name(host)) {
    d.status = 403;
    d.why = "Host '" + std::string(trim(req.host)) +
            "' is not this machine's loopback, where exo_monitor listens (a web page that "
            "points its own name at 127.0.0.1?)";
    return d;
  }
  if (req.upgrade && req.has_origin) {
    std::string origin = lower(trim(req.origin));
    while (origin.ends_with('/')) origin.pop_back();
    const bool own = !req.host.empty() && origin == "http://" + lower(trim(req.host));
    const bool allowed = std::any_of(policy.allowed_origins.begin(), policy.allowed_origins.end(),
                                     [&](const std::string& a) {
                                       std::string x = lower(a);
                                       while (x.ends_with('/')) x.pop_back();
                                       return x == origin;
                                     });
    if (!own && !allowed) {
      d.status = 403;
      d.why = "a WebSocket from the web page at '" + std::string(trim(req.origin)) +
              "' is refused: only the dashboard's own page may connect (exo_monitor "
              "--allow-origin ORIGIN allows another)";
      return d;
    }
  }
  const std::string from_query = query_parameter(req.target, "token");
  d.authorized = same_secret(from_query, policy.token) ||
                 same_secret(cookie_value(req.cookie, "exo_token"), policy.token) ||
                 same_secret(bearer(req.authorization), policy.token);
  d.set_cookie = !req.upgrade && same_secret(from_query, policy.token);
  if (!policy.loopback && !d.authorized) {
    d.status = 401;
    d.why =
        "exo_monitor listens beyond loopback: every request needs its token (open the "
        "address it printed at start, with ?token=, or send 'Authorization: Bearer TOKEN')";
    return d;
  }
  return d;
}

std::string generate_token() {
  std::random_device rd;
  static constexpr char kHex[] = "0123456789abcdef";
  std::string t;
  for (int i = 0; i < 4; ++i) {
    const std::uint32_t v = rd();
    for (int k = 0; k < 8; ++k) t.push_back(kHex[(v >> (4 * k)) & 0xf]);
  }
  return t;
}

std::string read_token_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("--token-file " + path + ": cannot be read");
  std::string line;
  std::getline(in, line);
  std::string token(trim(line));
  if (!valid_token_text(token))
    throw std::runtime_error("--token-file " + path +
                             ": its first line must be a token of 16 or more letters, digits, "
                             "'-' or '_' (e.g. openssl rand -hex 16 > " +
                             path + ")");
  return token;
}

bool is_loopback_address(const std::string& address) {
  std::array<unsigned char, 16> buf{};
  if (inet_pton(AF_INET, address.c_str(), buf.data()) == 1) return buf[0] == 127;
  if (inet_pton(AF_INET6, address.c_str(), buf.data()) == 1) {
    static constexpr std::array<unsigned char, 16> kLoop{0, 0, 0, 0, 0, 0, 0, 0,
                                                         0, 0, 0, 0, 0, 0, 0, 1};
    return buf == kLoop;
  }
  return false;
}

std::string token_cookie(const std::string& token) {
  return "exo_token=" + token + "; Path=/; HttpOnly; SameSite=Strict";
}

}  // namespace exo::monitor
