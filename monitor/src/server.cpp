#include "exo/monitor/server.hpp"

#include "exo/monitor/access.hpp"

#include <utility>  // before Boost.Asio, whose awaitable.hpp uses std::exchange

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace exo::monitor {
namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using json = nlohmann::json;

constexpr const char* kFoxgloveSubprotocol = "foxglove.websocket.v1";

const char* content_type(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".html") return "text/html; charset=utf-8";
  if (ext == ".js") return "text/javascript; charset=utf-8";
  if (ext == ".css") return "text/css; charset=utf-8";
  if (ext == ".json" || ext == ".map") return "application/json";
  if (ext == ".svg") return "image/svg+xml";
  if (ext == ".png") return "image/png";
  if (ext == ".urdf") return "application/xml";
  if (ext == ".csv") return "text/csv; charset=utf-8";
  return "application/octet-stream";
}

void put_le(std::string& s, std::uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) s.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}

}  // namespace

/// A WebSocket client: a queue of outgoing frames with a byte limit, one write at a time, and a
/// read loop handing each message to handle().
class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(tcp::socket&& socket, Server::Impl& server);
  virtual ~WsSession() = default;
  WsSession(const WsSession&) = delete;
  WsSession& operator=(const WsSession&) = delete;

  void accept(http::request<http::string_body> req, bool authorized);
  /// Queues a frame. droppable: a batch of samples that a client with over max_lag_bytes unsent
  /// skips (it is behind; it gets the newer ones); anything past the whole limit drops the
  /// client.
  void send(std::shared_ptr<const std::string> frame, bool binary, bool droppable = false);
  void send_text(std::string text) {
    send(std::make_shared<const std::string>(std::move(text)), false);
  }

 protected:
  virtual void on_open() = 0;
  virtual void handle(const std::string& message, bool binary) = 0;
  virtual const char* kind() const noexcept = 0;
  Server::Impl& server_;
  bool authorized_ = false;  ///< the upgrade carried the token

 private:
  void write_next();
  void read_next();
  void close_now();

  websocket::stream<beast::tcp_stream> ws_;
  http::request<http::string_body> req_;
  beast::flat_buffer in_;
  std::deque<std::pair<std::shared_ptr<const std::string>, bool>> queue_;
  std::size_t queued_ = 0;
  bool writing_ = false;
  bool closed_ = false;
  std::string peer_;
};

class DashboardSession;
class FoxgloveSession;

struct Server::Impl {
  ServerOptions opt;
  AccessPolicy policy;
  std::string hello;
  std::vector<FoxgloveChannel> channels;
  CommandHandler on_command;
  std::string server_info, advertise;
  ServerCounters counters;
  // only touched on the server's thread:
  std::vector<std::weak_ptr<DashboardSession>> dashboards;
  std::vector<std::weak_ptr<FoxgloveSession>> foxgloves;
  std::map<std::string, std::string> sticky;
  // last: destroyed first, with the handlers (and sessions) it still holds
  net::io_context ioc{1};
  tcp::acceptor http_acceptor{ioc};
  tcp::acceptor foxglove_acceptor{ioc};
  std::thread thread;

  void listen(tcp::acceptor& a, std::uint16_t port, const char* what);
  void accept(tcp::acceptor& a, bool foxglove);
};

class DashboardSession : public WsSession {
 public:
  using WsSession::WsSession;
  ~DashboardSession() override {
    if (open_) --server_.counters.dashboard_clients;
  }

 protected:
  const char* kind() const noexcept override { return "dashboard"; }
  void on_open() override {
    open_ = true;
    ++server_.counters.dashboard_clients;
    server_.dashboards.push_back(std::static_pointer_cast<DashboardSession>(shared_from_this()));
    send_text(server_.hello);
    for (const auto& [key, text] : server_.sticky) send_text(text);
  }
  void handle(const std::string& message, bool binary) override {
    if (binary) {
      ++server_.counters.bad_messages;
      send_text(json{{"op", "error"}, {"message", "binary messages are not understood"}}.dump());
      return;
    }
    send_text(server_.on_command(message, authorized_));
  }

 private:
  bool open_ = false;
};

class FoxgloveSession : public WsSession {
 public:
  using WsSession::WsSession;
  ~FoxgloveSession() override {
    if (open_) --server_.counters.foxglove_clients;
  }

  void send_batch(const FoxgloveBatch& batch) {
    for (const FoxgloveBatch::Message& m : batch.messages) {
      const auto it = by_channel_.find(m.channel);
      if (it == by_channel_.end()) continue;
      for (const std::uint32_t sub : it->second) {
        auto frame = std::make_shared<std::string>();
        frame->reserve(13 + m.size);
        frame->push_back(0x01);  // message data
        put_le(*frame, sub, 4);
        put_le(*frame, m.time_ns, 8);
        frame->append(batch.data, m.offset, m.size);
        send(std::move(frame), true);
      }
    }
  }

 protected:
  const char* kind() const noexcept override { return "foxglove"; }
  void on_open() override {
    open_ = true;
    ++server_.counters.foxglove_clients;
    server_.foxgloves.push_back(std::static_pointer_cast<FoxgloveSession>(shared_from_this()));
    send_text(server_.server_info);
    send_text(server_.advertise);
  }

  void status(int level, const std::string& message) {
    if (level >= 1) ++server_.counters.bad_messages;
    send_text(json{{"op", "status"}, {"level", level}, {"message", message}}.dump());
  }

  void handle(const std::string& message, bool binary) override {
    if (binary) {
      status(2, "binary client messages are not supported (this server has no clientPublish)");
      return;
    }
    const json j = json::parse(message, nullptr, false);
    if (j.is_discarded() || !j.is_object() || !j.contains("op") || !j["op"].is_string()) {
      status(2, "not a JSON object with an \"op\": " + message.substr(0, 80));
      return;
    }
    const std::string op = j["op"];
    if (op == "subscribe") {
      if (!j.contains("subscriptions") || !j["subscriptions"].is_array()) {
        status(2, "subscribe: expected \"subscriptions\": [{\"id\", \"channelId\"}, ...]");
        return;
      }
      for (const json& s : j["subscriptions"]) {
        if (!s.is_object() || !s.contains("id") || !s["id"].is_number_unsigned() ||
            !s.contains("channelId") || !s["channelId"].is_number_unsigned()) {
          status(2,
                 "subscribe: a subscription needs unsigned \"id\" and \"channelId\": " + s.dump());
          continue;
        }
        const auto id = s["id"].get<std::uint64_t>();
        const auto channel = s["channelId"].get<std::uint64_t>();
        bool known = false;
        for (const FoxgloveChannel& c : server_.channels) known = known || c.id == channel;
        if (!known || id > 0xffffffffu) {
          status(2, "subscribe: unknown channel id " + std::to_string(channel));
          continue;
        }
        if (subs_.count(static_cast<std::uint32_t>(id)) != 0) {
          status(2, "subscribe: subscription id " + std::to_string(id) + " is already in use");
          continue;
        }
        subs_[static_cast<std::uint32_t>(id)] = static_cast<std::uint32_t>(channel);
        by_channel_[static_cast<std::uint32_t>(channel)].push_back(static_cast<std::uint32_t>(id));
      }
    } else if (op == "unsubscribe") {
      if (!j.contains("subscriptionIds") || !j["subscriptionIds"].is_array()) {
        status(2, "unsubscribe: expected \"subscriptionIds\": [...]");
        return;
      }
      for (const json& s : j["subscriptionIds"]) {
        const auto it = s.is_number_unsigned() ? subs_.find(s.get<std::uint32_t>()) : subs_.end();
        if (it == subs_.end()) {
          status(1, "unsubscribe: unknown subscription id " + s.dump());
          continue;
        }
        auto& list = by_channel_[it->second];
        std::erase(list, it->first);
        if (list.empty()) by_channel_.erase(it->second);
        subs_.erase(it);
      }
    } else {
      status(2, "unsupported op \"" + op + "\" (this server takes subscribe and unsubscribe)");
    }
  }

 private:
  bool open_ = false;
  std::map<std::uint32_t, std::uint32_t> subs_;  // subscription id -> channel
  std::map<std::uint32_t, std::vector<std::uint32_t>> by_channel_;
};

WsSession::WsSession(tcp::socket&& socket, Server::Impl& server)
    : server_(server), ws_(std::move(socket)) {
  beast::error_code ec;
  const auto ep = beast::get_lowest_layer(ws_).socket().remote_endpoint(ec);
  if (!ec) peer_ = ep.address().to_string() + ":" + std::to_string(ep.port());
}

void WsSession::accept(http::request<http::string_body> req, bool authorized) {
  authorized_ = authorized;
  ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
  ws_.read_message_max(server_.opt.max_message_bytes);
  const bool foxglove = std::string(kind()) == "foxglove";
  ws_.set_option(websocket::stream_base::decorator([foxglove](websocket::response_type& res) {
    res.set(http::field::server, "exo_monitor");
    if (foxglove) res.set(http::field::sec_websocket_protocol, kFoxgloveSubprotocol);
  }));
  req_ = std::move(req);  // kept until the handshake is done
  ws_.async_accept(req_, [self = shared_from_this()](beast::error_code ec) {
    if (ec) return;
    self->on_open();
    self->read_next();
  });
}

void WsSession::send(std::shared_ptr<const std::string> frame, bool binary, bool droppable) {
  if (closed_) return;
  if (droppable && queued_ + frame->size() > server_.opt.max_lag_bytes) {
    ++server_.counters.frames_skipped;
    return;
  }
  if (queued_ + frame->size() > server_.opt.max_queue_bytes) {
    ++server_.counters.dropped_slow;
    std::fprintf(stderr,
                 "exo_monitor: %s client %s is not reading (%zu bytes unsent): disconnected\n",
                 kind(), peer_.c_str(), queued_);
    close_now();
    return;
  }
  queued_ += frame->size();
  queue_.emplace_back(std::move(frame), binary);
  if (!writing_) write_next();
}

void WsSession::write_next() {
  writing_ = true;
  ws_.binary(queue_.front().second);
  ws_.async_write(net::buffer(*queue_.front().first),
                  [self = shared_from_this()](beast::error_code ec, std::size_t n) {
                    self->writing_ = false;
                    if (ec || self->closed_) {
                      self->close_now();
                      return;
                    }
                    self->server_.counters.bytes_sent += n;
                    self->queued_ -= self->queue_.front().first->size();
                    self->queue_.pop_front();
                    if (!self->queue_.empty()) self->write_next();
                  });
}

void WsSession::read_next() {
  ws_.async_read(in_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
    if (ec) {
      if (ec != websocket::error::closed && ec != net::error::operation_aborted &&
          ec != net::error::eof && ec != net::error::connection_reset) {
        ++self->server_.counters.bad_messages;
        std::fprintf(stderr, "exo_monitor: %s client %s: %s: disconnected\n", self->kind(),
                     self->peer_.c_str(), ec.message().c_str());
      }
      self->close_now();
      return;
    }
    const std::string message = beast::buffers_to_string(self->in_.data());
    self->in_.consume(self->in_.size());
    self->handle(message, self->ws_.got_binary());
    if (!self->closed_) self->read_next();
  });
}

void WsSession::close_now() {
  if (closed_) return;
  closed_ = true;
  queue_.clear();
  queued_ = 0;
  beast::error_code ec;
  beast::get_lowest_layer(ws_).socket().shutdown(tcp::socket::shutdown_both, ec);
  beast::get_lowest_layer(ws_).close();
}

/// An HTTP connection: the dashboard's files, /api/status, and the WebSocket upgrades.
class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket&& socket, Server::Impl& server, bool foxglove)
      : server_(server), stream_(std::move(socket)), foxglove_(foxglove) {}

  void read() {
    parser_.emplace();
    parser_->header_limit(16u * 1024u);
    parser_->body_limit(std::uint64_t{16} * 1024);
    stream_.expires_after(std::chrono::seconds(30));
    http::async_read(
        stream_, buffer_, *parser_,
        [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_read(ec); });
  }

 private:
  void on_read(beast::error_code ec) {
    if (ec == http::error::end_of_stream || ec == beast::error::timeout ||
        ec == net::error::connection_reset || ec == net::error::eof) {
      close();
      return;
    }
    if (ec) {
      ++server_.counters.bad_messages;
      reply(http::status::bad_request, std::string("exo_monitor: bad request: ") + ec.message(),
            false);
      return;
    }
    ++server_.counters.http_requests;
    http::request<http::string_body> req = parser_->release();
    const std::string target(req.target());
    const auto sv = [](beast::string_view v) { return std::string_view(v.data(), v.size()); };
    AccessRequest ar;
    ar.target = sv(req.target());
    ar.host = sv(req[http::field::host]);
    ar.has_origin = req.find(http::field::origin) != req.end();
    ar.origin = sv(req[http::field::origin]);
    ar.cookie = sv(req[http::field::cookie]);
    ar.authorization = sv(req[http::field::authorization]);
    ar.upgrade = websocket::is_upgrade(req);
    const AccessDecision access = decide_access(server_.policy, ar);
    if (access.status != 200) {
      ++server_.counters.refused;
      std::fprintf(stderr, "exo_monitor: refused %s %s: %s\n", ar.upgrade ? "WebSocket" : "request",
                   std::string(target_path(target)).c_str(), access.why.c_str());
      reply(static_cast<http::status>(access.status), "exo_monitor: " + access.why + "\n", false);
      return;
    }
    if (access.set_cookie) cookie_ = token_cookie(server_.policy.token);
    if (foxglove_) {
      const std::string protocols(req[http::field::sec_websocket_protocol]);
      if (!websocket::is_upgrade(req) ||
          protocols.find(kFoxgloveSubprotocol) == std::string::npos) {
        ++server_.counters.bad_messages;
        reply(http::status::bad_request,
              "exo_monitor: this port speaks the Foxglove WebSocket protocol: connect with the "
              "subprotocol foxglove.websocket.v1 (e.g. Foxglove Studio, 'Open connection')\n",
              false);
        return;
      }
      stream_.expires_never();
      std::make_shared<FoxgloveSession>(stream_.release_socket(), server_)
          ->accept(std::move(req), access.authorized);
      return;
    }
    if (websocket::is_upgrade(req)) {
      if (target_path(target) != "/ws") {
        reply(http::status::not_found, "exo_monitor: the WebSocket is at /ws\n", false);
        return;
      }
      stream_.expires_never();
      std::make_shared<DashboardSession>(stream_.release_socket(), server_)
          ->accept(std::move(req), access.authorized);
      return;
    }
    const bool keep = req.keep_alive();
    if (req.method() != http::verb::get && req.method() != http::verb::head) {
      reply(http::status::method_not_allowed, "exo_monitor: GET or HEAD only\n", keep);
      return;
    }
    std::string path(target_path(target));
    if (path == "/api/status") {
      const ServerCounters& c = server_.counters;
      reply(http::status::ok,
            json{{"dashboard_clients", c.dashboard_clients.load()},
                 {"foxglove_clients", c.foxglove_clients.load()},
                 {"dropped_slow_clients", c.dropped_slow.load()},
                 {"frames_skipped", c.frames_skipped.load()},
                 {"bad_messages", c.bad_messages.load()},
                 {"http_requests", c.http_requests.load()},
                 {"refused_requests", c.refused.load()},
                 {"bytes_sent", c.bytes_sent.load()}}
                .dump(),
            keep, "application/json", req.method() == http::verb::head);
      return;
    }
    if (path == "/") path = "/index.html";
    if (path.empty() || path[0] != '/' || path.find("..") != std::string::npos ||
        path.find('\\') != std::string::npos) {
      reply(http::status::bad_request, "exo_monitor: bad path\n", keep);
      return;
    }
    if (const auto f = server_.opt.files.find(path); f != server_.opt.files.end()) {
      // the bodies' models are for any viewer to read, e.g. a URDF layer of Foxglove's web app
      // (https://app.foxglove.dev) fetching them across origins; they hold no secret
      any_origin_ = path.starts_with("/models/");
      reply(http::status::ok, f->second, keep, content_type(path),
            req.method() == http::verb::head);
      return;
    }
    std::ifstream in(server_.opt.www_dir + path, std::ios::binary);
    if (!in || std::filesystem::is_directory(server_.opt.www_dir + path)) {
      reply(http::status::not_found, "exo_monitor: no such file: " + path + "\n", keep);
      return;
    }
    std::ostringstream body;
    body << in.rdbuf();
    reply(http::status::ok, body.str(), keep, content_type(path), req.method() == http::verb::head);
  }

  void reply(http::status status, std::string body, bool keep_alive,
             const char* type = "text/plain; charset=utf-8", bool head = false) {
    auto res = std::make_shared<http::response<http::string_body>>(status, 11);
    res->set(http::field::server, "exo_monitor");
    res->set(http::field::content_type, type);
    res->set(http::field::cache_control, "no-store");
    if (!cookie_.empty()) res->set(http::field::set_cookie, std::exchange(cookie_, std::string()));
    if (std::exchange(any_origin_, false)) res->set(http::field::access_control_allow_origin, "*");
    res->keep_alive(keep_alive);
    if (head) {
      res->content_length(body.size());
    } else {
      res->body() = std::move(body);
      res->prepare_payload();
    }
    http::async_write(stream_, *res,
                      [self = shared_from_this(), res](beast::error_code ec, std::size_t) {
                        if (ec || !res->keep_alive()) {
                          self->close();
                          return;
                        }
                        self->read();
                      });
  }

  void close() {
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
    stream_.close();
  }

  Server::Impl& server_;
  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  bool foxglove_;
  std::string cookie_;       ///< a Set-Cookie for the next reply
  bool any_origin_ = false;  ///< the next reply may be read by pages of any origin
};

void Server::Impl::listen(tcp::acceptor& a, std::uint16_t port, const char* what) {
  beast::error_code ec;
  const auto address = net::ip::make_address(opt.bind, ec);
  if (ec) throw std::runtime_error("exo_monitor: --bind " + opt.bind + ": not an IP address");
  const tcp::endpoint ep(address, port);
  a.open(ep.protocol(), ec);
  if (!ec) a.set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) a.bind(ep, ec);
  if (!ec) a.listen(net::socket_base::max_listen_connections, ec);
  if (ec)
    throw std::runtime_error(std::string("exo_monitor: cannot listen for the ") + what + " on " +
                             opt.bind + ":" + std::to_string(port) + ": " + ec.message());
}

void Server::Impl::accept(tcp::acceptor& a, bool foxglove) {
  a.async_accept(net::make_strand(ioc),
                 [this, &a, foxglove](beast::error_code ec, tcp::socket socket) {
                   if (ec == net::error::operation_aborted) return;
                   if (!ec) {
                     socket.set_option(tcp::no_delay(true), ec);
                     std::make_shared<HttpSession>(std::move(socket), *this, foxglove)->read();
                   }
                   accept(a, foxglove);
                 });
}

Server::Server(ServerOptions options, std::string dashboard_hello,
               std::vector<FoxgloveChannel> channels, CommandHandler on_command)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.opt = std::move(options);
  s.hello = std::move(dashboard_hello);
  s.channels = std::move(channels);
  s.on_command = std::move(on_command);
  s.policy.loopback = is_loopback_address(s.opt.bind);
  s.policy.token = s.opt.token.empty() ? generate_token() : s.opt.token;
  s.policy.allowed_origins = s.opt.allowed_origins;
  if (!std::filesystem::exists(std::filesystem::path(s.opt.www_dir) / "index.html"))
    throw std::runtime_error("exo_monitor: " + s.opt.www_dir +
                             ": no index.html (the dashboard is bundled by the build: "
                             "cmake --build; or give --www DIR)");
  s.server_info =
      json{{"op", "serverInfo"},
           {"name", "exo_monitor"},
           {"capabilities", json::array()},
           {"supportedEncodings", json::array()},
           {"metadata", json::object()},
           {"sessionId",
            std::to_string(std::chrono::system_clock::now().time_since_epoch().count())}}
          .dump();
  json list = json::array();
  for (const FoxgloveChannel& c : s.channels)
    list.push_back({{"id", c.id},
                    {"topic", c.topic},
                    {"encoding", c.encoding},
                    {"schemaName", c.schema_name},
                    {"schema", c.schema},
                    {"schemaEncoding", c.schema_encoding}});
  s.advertise = json{{"op", "advertise"}, {"channels", list}}.dump();
  s.listen(s.http_acceptor, s.opt.http_port, "dashboard");
  if (s.opt.foxglove) s.listen(s.foxglove_acceptor, s.opt.foxglove_port, "Foxglove bridge");
  s.accept(s.http_acceptor, false);
  if (s.opt.foxglove) s.accept(s.foxglove_acceptor, true);
  s.thread = std::thread([&s] { s.ioc.run(); });
}

Server::~Server() {
  impl_->ioc.stop();
  if (impl_->thread.joinable()) impl_->thread.join();
}

std::uint16_t Server::http_port() const noexcept {
  beast::error_code ec;
  return impl_->http_acceptor.local_endpoint(ec).port();
}

const std::string& Server::token() const noexcept { return impl_->policy.token; }

std::uint16_t Server::foxglove_port() const noexcept {
  if (!impl_->opt.foxglove) return 0;
  beast::error_code ec;
  return impl_->foxglove_acceptor.local_endpoint(ec).port();
}

void Server::broadcast_dashboard(std::shared_ptr<const std::string> frame, bool binary) {
  net::post(impl_->ioc, [s = impl_.get(), frame = std::move(frame), binary] {
    std::erase_if(s->dashboards, [](const auto& w) { return w.expired(); });
    for (const auto& w : s->dashboards)
      if (auto d = w.lock()) d->send(frame, binary, binary);
  });
}

void Server::set_sticky(const std::string& key, std::string text) {
  net::post(impl_->ioc, [s = impl_.get(), key, text = std::move(text)] {
    s->sticky[key] = text;
    auto frame = std::make_shared<const std::string>(text);
    std::erase_if(s->dashboards, [](const auto& w) { return w.expired(); });
    for (const auto& w : s->dashboards)
      if (auto d = w.lock()) d->send(frame, false);
  });
}

void Server::broadcast_foxglove(std::shared_ptr<const FoxgloveBatch> batch) {
  net::post(impl_->ioc, [s = impl_.get(), batch = std::move(batch)] {
    std::erase_if(s->foxgloves, [](const auto& w) { return w.expired(); });
    for (const auto& w : s->foxgloves)
      if (auto f = w.lock()) f->send_batch(*batch);
  });
}

const ServerCounters& Server::counters() const noexcept { return impl_->counters; }

}  // namespace exo::monitor
