// The monitor's signals and servers: signal names against values, the dashboard's HTTP and
// WebSocket, the Foxglove protocol's framing, who may connect and push (origin, host, token),
// and the errors of a server that cannot start. The
// clients here are Boost.Beast's synchronous ones; the official clients run in the Node tests.
#include <gtest/gtest.h>

#include <utility>  // before Boost.Asio (std::exchange)

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <thread>

#include "exo/monitor/access.hpp"
#include "exo/monitor/recording.hpp"
#include "exo/monitor/server.hpp"
#include "exo/monitor/topics.hpp"

namespace exo::monitor {
namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using json = nlohmann::json;

std::size_t index_of(Topic t, const std::string& name) {
  const auto& n = signal_names(t);
  const auto it = std::find(n.begin(), n.end(), name);
  EXPECT_NE(it, n.end()) << name;
  return static_cast<std::size_t>(it - n.begin());
}

TEST(MonitorTopics, SignalNamesAreUniqueAndPrefixedByTheirTopic) {
  for (const Topic t : kAllTopics) {
    const auto& names = signal_names(t);
    const std::set<std::string> unique(names.begin(), names.end());
    EXPECT_EQ(unique.size(), names.size()) << topic_name(t);
    for (const auto& n : names) EXPECT_EQ(n.rfind(std::string(topic_name(t)) + "/", 0), 0u) << n;
  }
  // the two timing topics share a type, not names
  EXPECT_EQ(signal_names(Topic::kSimTiming)[2], "sim/timing/period_us");
  EXPECT_EQ(signal_names(Topic::kControllerTiming)[2], "exo/timing/period_us");
}

TEST(MonitorTopics, EachValueLandsUnderItsName) {
  msg::SimTruth t;
  t.header().tick(42);
  t.header().sim_time_s(0.042);
  t.cuff_force_n()[3 * 5 + 2] = 7.5;  // cuff 5 (right shank), z
  t.muscle_torque_nm()[9] = -31.0;    // right knee
  t.foot_contact()[1] = true;
  t.origin_m()[1] = 0.02;
  // a buffer one longer than the names: flatten writes exactly one value per name
  std::vector<double> v(signal_names(Topic::kTruth).size() + 1,
                        std::numeric_limits<double>::quiet_NaN());
  flatten(t, v.data());
  EXPECT_TRUE(std::isnan(v.back()));
  EXPECT_EQ(std::count_if(v.begin(), v.end() - 1, [](double x) { return std::isnan(x); }), 0);
  EXPECT_EQ(v[index_of(Topic::kTruth, "sim/truth/tick")], 42.0);
  EXPECT_EQ(v[index_of(Topic::kTruth, "sim/truth/sim_time_s")], 0.042);
  EXPECT_EQ(v[index_of(Topic::kTruth, "sim/truth/cuff_force_n/right_shank/z")], 7.5);
  EXPECT_EQ(v[index_of(Topic::kTruth, "sim/truth/cuff_force_n/right_shank/y")], 0.0);
  EXPECT_EQ(v[index_of(Topic::kTruth, "sim/truth/muscle_torque_nm/right_knee_flex_ext")], -31.0);
  EXPECT_EQ(v[index_of(Topic::kTruth, "sim/truth/foot_contact/right")], 1.0);
  EXPECT_EQ(v[index_of(Topic::kTruth, "sim/truth/origin_m/y")], 0.02);

  msg::ControllerStatus s;
  s.tau_desired_nm()[5] = 12.25;
  s.balance_covariance_m2()[1] = 3e-6;
  s.mode(2);
  std::vector<double> w(signal_names(Topic::kStatus).size());
  flatten(s, w.data());
  EXPECT_EQ(w[index_of(Topic::kStatus, "exo/status/tau_desired_nm/right_knee_flex_ext")], 12.25);
  EXPECT_EQ(w[index_of(Topic::kStatus, "exo/status/balance_covariance_m2/xy")], 3e-6);
  EXPECT_EQ(w[index_of(Topic::kStatus, "exo/status/mode")], 2.0);

  // sim/poses: each link's position and orientation under its index in the message
  msg::BodyPoses p;
  p.human_links(13);
  p.human()[12].position_m()[2] = 0.05;    // the right foot's height
  p.exo()[0].orientation_xyzw()[3] = 1.0;  // the back module, qw
  std::vector<double> q(signal_names(Topic::kPoses).size() + 1,
                        std::numeric_limits<double>::quiet_NaN());
  flatten(p, q.data());
  EXPECT_TRUE(std::isnan(q.back()));
  EXPECT_EQ(signal_names(Topic::kPoses).size(), 2u + 2u + 2u * 16u * 7u);
  EXPECT_EQ(q[index_of(Topic::kPoses, "sim/poses/human_links")], 13.0);
  EXPECT_EQ(q[index_of(Topic::kPoses, "sim/poses/human/12/z")], 0.05);
  EXPECT_EQ(q[index_of(Topic::kPoses, "sim/poses/exo/0/qw")], 1.0);
  EXPECT_EQ(q[index_of(Topic::kPoses, "sim/poses/exo/15/qx")], 0.0);
}

TEST(MonitorRecording, CdrBytesCarryTheTickAfterTheEncapsulationHeader) {
  CdrSerializer cdr;
  msg::SimTruth t;
  t.header().tick(123456789);
  const auto bytes = cdr(t);
  ASSERT_GT(bytes.size(), 12u);
  EXPECT_EQ(bytes[0], 0x00);  // CDR, little endian
  EXPECT_EQ(bytes[1], 0x01);
  std::uint64_t tick = 0;
  std::memcpy(&tick, bytes.data() + 4, 8);
  EXPECT_EQ(tick, 123456789u);
}

/// A www folder with an index.html, removed at the end.
struct Www {
  std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("exo_www_" + std::to_string(::getpid()));
  Www() {
    std::filesystem::create_directories(dir);
    std::ofstream(dir / "index.html") << "<!doctype html><title>exohil test</title>";
    std::ofstream(dir / "app.js") << "console.log(1);";
  }
  ~Www() { std::filesystem::remove_all(dir); }
};

ServerOptions options(const Www& www) {
  ServerOptions o;
  o.http_port = 0;
  o.foxglove_port = 0;
  o.www_dir = www.dir.string();
  return o;
}

std::vector<FoxgloveChannel> channels() {
  return {{1, "sim/truth", "exo::msg::SimTruth", "module exo { };"},
          {2, "exo/status", "exo::msg::ControllerStatus", "module exo { };"}};
}

http::response<http::string_body> get(std::uint16_t port, const std::string& target) {
  net::io_context ioc;
  beast::tcp_stream stream(ioc);
  stream.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
  http::request<http::empty_body> req(http::verb::get, target, 11);
  req.set(http::field::host, "127.0.0.1");
  http::write(stream, req);
  beast::flat_buffer buf;
  http::response<http::string_body> res;
  http::read(stream, buf, res);
  return res;
}

using Ws = websocket::stream<tcp::socket>;

std::unique_ptr<Ws> connect_ws(net::io_context& ioc, std::uint16_t port, const std::string& target,
                               const char* subprotocol = nullptr) {
  auto ws = std::make_unique<Ws>(ioc);
  ws->next_layer().connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
  if (subprotocol != nullptr)
    ws->set_option(websocket::stream_base::decorator([subprotocol](websocket::request_type& r) {
      r.set(http::field::sec_websocket_protocol, subprotocol);
    }));
  ws->handshake("127.0.0.1", target);
  return ws;
}

std::string read_message(Ws& ws, bool* binary = nullptr) {
  beast::flat_buffer buf;
  ws.read(buf);
  if (binary != nullptr) *binary = ws.got_binary();
  return beast::buffers_to_string(buf.data());
}

TEST(MonitorServer, ServesTheDashboardFilesAndRefusesPathsOutsideIt) {
  const Www www;
  Server server(options(www), R"({"op":"hello"})", channels(),
                [](const std::string&, bool) { return std::string("{}"); });
  const auto index = get(server.http_port(), "/");
  EXPECT_EQ(index.result(), http::status::ok);
  EXPECT_NE(index.body().find("exohil test"), std::string::npos);
  EXPECT_EQ(index[http::field::content_type], "text/html; charset=utf-8");
  const auto js = get(server.http_port(), "/app.js?v=1");
  EXPECT_EQ(js.result(), http::status::ok);
  EXPECT_EQ(js[http::field::content_type], "text/javascript; charset=utf-8");
  EXPECT_EQ(get(server.http_port(), "/missing.css").result(), http::status::not_found);
  EXPECT_EQ(get(server.http_port(), "/../../etc/passwd").result(), http::status::bad_request);
  const auto status = json::parse(get(server.http_port(), "/api/status").body());
  EXPECT_EQ(status["dashboard_clients"], 0);
  EXPECT_GE(status["http_requests"].get<int>(), 4);
  // only the models may be read by pages of other origins (a Foxglove URDF layer)
  EXPECT_EQ(index.count(http::field::access_control_allow_origin), 0u);
}

TEST(MonitorServer, TheModelsAreServedFromMemoryForViewersOfAnyOrigin) {
  const Www www;
  ServerOptions o = options(www);
  o.files["/models/human.urdf"] = "<robot name='h'/>";
  o.files["/replay/truth.csv"] = "time_s\n0\n";
  Server server(o, R"({"op":"hello"})", channels(),
                [](const std::string&, bool) { return std::string("{}"); });
  const auto urdf = get(server.http_port(), "/models/human.urdf");
  EXPECT_EQ(urdf.result(), http::status::ok);
  EXPECT_EQ(urdf.body(), "<robot name='h'/>");
  EXPECT_EQ(urdf[http::field::content_type], "application/xml");
  EXPECT_EQ(urdf[http::field::access_control_allow_origin], "*");
  const auto csv = get(server.http_port(), "/replay/truth.csv");
  EXPECT_EQ(csv.body(), "time_s\n0\n");
  EXPECT_EQ(csv.count(http::field::access_control_allow_origin), 0u);
}

TEST(MonitorServer, DashboardClientsGetTheHelloStickyFramesBroadcastsAndReplies) {
  const Www www;
  Server server(options(www), R"({"op":"hello"})", channels(), [](const std::string& text, bool) {
    return json{{"op", "echo"}, {"got", text}}.dump();
  });
  server.set_sticky("run", R"({"op":"run","run":3})");
  net::io_context ioc;
  auto ws = connect_ws(ioc, server.http_port(), "/ws");
  EXPECT_EQ(read_message(*ws), R"({"op":"hello"})");
  EXPECT_EQ(read_message(*ws), R"({"op":"run","run":3})");
  for (int i = 0; i < 100 && server.counters().dashboard_clients == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_EQ(server.counters().dashboard_clients, 1u);
  server.broadcast_dashboard(std::make_shared<const std::string>("\x01\x00\x00\x00", 4), true);
  bool binary = false;
  EXPECT_EQ(read_message(*ws, &binary), std::string("\x01\x00\x00\x00", 4));
  EXPECT_TRUE(binary);
  ws->text(true);
  ws->write(net::buffer(std::string(R"({"op":"push"})")));
  EXPECT_EQ(json::parse(read_message(*ws))["got"], R"({"op":"push"})");
  ws->close(websocket::close_code::normal);
}

TEST(MonitorServer, FoxgloveSubscriptionsGetMessageDataFramesOfTheirChannelOnly) {
  const Www www;
  Server server(options(www), "{}", channels(),
                [](const std::string&, bool) { return std::string(); });
  net::io_context ioc;
  auto ws = connect_ws(ioc, server.foxglove_port(), "/", "foxglove.websocket.v1");
  const json info = json::parse(read_message(*ws));
  EXPECT_EQ(info["op"], "serverInfo");
  const json adv = json::parse(read_message(*ws));
  ASSERT_EQ(adv["op"], "advertise");
  ASSERT_EQ(adv["channels"].size(), 2u);
  EXPECT_EQ(adv["channels"][0]["topic"], "sim/truth");
  EXPECT_EQ(adv["channels"][0]["encoding"], "cdr");
  EXPECT_EQ(adv["channels"][0]["schemaEncoding"], "omgidl");
  ws->text(true);
  ws->write(net::buffer(
      json{{"op", "subscribe"}, {"subscriptions", {{{"id", 7}, {"channelId", 2}}}}}.dump()));
  // an unknown channel: a status, and the connection stays (its answer also says the subscribe
  // before it has been handled: a client's messages are taken in order)
  ws->write(net::buffer(
      json{{"op", "subscribe"}, {"subscriptions", {{{"id", 8}, {"channelId", 99}}}}}.dump()));
  const json st = json::parse(read_message(*ws));
  EXPECT_EQ(st["op"], "status");
  EXPECT_EQ(st["level"], 2);
  EXPECT_NE(st["message"].get<std::string>().find("unknown channel id 99"), std::string::npos);
  auto batch = std::make_shared<FoxgloveBatch>();
  batch->data = "AAAABBBBB";
  batch->messages.push_back({1, 111, 0, 4});  // channel 1: not subscribed
  batch->messages.push_back({2, 0x0102030405060708ull, 4, 5});
  server.broadcast_foxglove(batch);
  bool binary = false;
  const std::string frame = read_message(*ws, &binary);
  ASSERT_TRUE(binary);
  ASSERT_EQ(frame.size(), 1u + 4u + 8u + 5u);
  EXPECT_EQ(frame[0], 0x01);  // message data
  std::uint32_t sub = 0;
  std::uint64_t time = 0;
  std::memcpy(&sub, frame.data() + 1, 4);
  std::memcpy(&time, frame.data() + 5, 8);
  EXPECT_EQ(sub, 7u);
  EXPECT_EQ(time, 0x0102030405060708ull);
  EXPECT_EQ(frame.substr(13), "BBBBB");
}

TEST(MonitorServer, FoxglovePortWithoutTheSubprotocolIsRefused) {
  const Www www;
  Server server(options(www), "{}", channels(),
                [](const std::string&, bool) { return std::string(); });
  net::io_context ioc;
  EXPECT_THROW(connect_ws(ioc, server.foxglove_port(), "/"), beast::system_error);
}

// ---- access: the origin, the host and the token (issue 22) ----

using Headers = std::vector<std::pair<http::field, std::string>>;

http::response<http::string_body> get_with(std::uint16_t port, const std::string& target,
                                           const Headers& headers) {
  net::io_context ioc;
  beast::tcp_stream stream(ioc);
  stream.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
  http::request<http::empty_body> req(http::verb::get, target, 11);
  req.set(http::field::host, "127.0.0.1:" + std::to_string(port));
  for (const auto& [f, v] : headers) req.set(f, v);
  http::write(stream, req);
  beast::flat_buffer buf;
  http::response<http::string_body> res;
  http::read(stream, buf, res);
  return res;
}

/// A WebSocket upgrade with these headers, sent by hand (a raw client): the HTTP status the
/// server answered (101 when it accepted), and when it did, the socket from a second, Beast-made
/// handshake with the same headers.
std::pair<int, std::unique_ptr<Ws>> upgrade(net::io_context& ioc, std::uint16_t port,
                                            const std::string& target, const Headers& headers,
                                            const char* subprotocol = nullptr) {
  int status = 0;
  {
    beast::tcp_stream stream(ioc);
    stream.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
    http::request<http::empty_body> req(http::verb::get, target, 11);
    req.set(http::field::host, "127.0.0.1:" + std::to_string(port));
    req.set(http::field::upgrade, "websocket");
    req.set(http::field::connection, "Upgrade");
    req.set(http::field::sec_websocket_key, "dGhlIHNhbXBsZSBub25jZQ==");
    req.set(http::field::sec_websocket_version, "13");
    if (subprotocol != nullptr) req.set(http::field::sec_websocket_protocol, subprotocol);
    for (const auto& [f, v] : headers) req.set(f, v);
    http::write(stream, req);
    beast::flat_buffer buf;
    http::response_parser<http::empty_body> res;
    res.skip(true);  // the head only: a 101 has no body, a refusal's body is not needed here
    http::read_header(stream, buf, res);
    status = static_cast<int>(res.get().result_int());
  }
  if (status != 101) return {status, nullptr};
  auto ws = std::make_unique<Ws>(ioc);
  ws->next_layer().connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
  ws->set_option(
      websocket::stream_base::decorator([headers, subprotocol](websocket::request_type& r) {
        if (subprotocol != nullptr) r.set(http::field::sec_websocket_protocol, subprotocol);
        for (const auto& [f, v] : headers) r.set(f, v);
      }));
  ws->handshake("127.0.0.1:" + std::to_string(port), target);
  return {status, std::move(ws)};
}

TEST(MonitorAccess, OriginHostAndTokenDecide) {
  AccessPolicy p;
  p.token = "0123456789abcdef0123";
  AccessRequest r;
  r.target = "/ws";
  r.host = "127.0.0.1:8080";
  r.upgrade = true;
  EXPECT_EQ(decide_access(p, r).status, 200);  // no Origin: a program, not a web page
  EXPECT_FALSE(decide_access(p, r).authorized);
  r.has_origin = true;
  r.origin = "http://evil.example";
  AccessDecision d = decide_access(p, r);
  EXPECT_EQ(d.status, 403);
  EXPECT_NE(d.why.find("'http://evil.example'"), std::string::npos) << d.why;
  r.origin = "null";  // a sandboxed or file:// page
  EXPECT_EQ(decide_access(p, r).status, 403);
  r.origin = "http://127.0.0.1:8081";  // another local server's page
  EXPECT_EQ(decide_access(p, r).status, 403);
  r.origin = "http://127.0.0.1:8080";  // the dashboard's own page
  EXPECT_EQ(decide_access(p, r).status, 200);
  r.origin = "https://app.foxglove.dev";
  EXPECT_EQ(decide_access(p, r).status, 403);
  p.allowed_origins = {"https://app.foxglove.dev/"};
  EXPECT_EQ(decide_access(p, r).status, 200);
  // the token: in the query, the cookie or a bearer header; a wrong or partial one is not it
  r.has_origin = false;
  r.target = "/ws?x=1&token=0123456789abcdef0123";
  EXPECT_TRUE(decide_access(p, r).authorized);
  EXPECT_FALSE(decide_access(p, r).set_cookie);  // no cookie on an upgrade
  r.target = "/ws?token=0123456789abcdef012";
  EXPECT_FALSE(decide_access(p, r).authorized);
  r.target = "/ws";
  r.cookie = "a=b; exo_token=0123456789abcdef0123";
  EXPECT_TRUE(decide_access(p, r).authorized);
  r.cookie = "exo_token=";
  EXPECT_FALSE(decide_access(p, r).authorized);
  r.authorization = "Bearer 0123456789abcdef0123";
  EXPECT_TRUE(decide_access(p, r).authorized);
  r.authorization = "";
  r.upgrade = false;
  r.target = "/?token=0123456789abcdef0123";
  EXPECT_TRUE(decide_access(p, r).set_cookie);
  // on loopback, a Host of another name (DNS rebinding) is refused; loopback names are not
  r.target = "/";
  for (const char* h : {"localhost:8080", "127.0.0.2", "[::1]:8080", "LOCALHOST"}) {
    r.host = h;
    EXPECT_EQ(decide_access(p, r).status, 200) << h;
  }
  for (const char* h : {"evil.example:8080", "192.168.1.5:8080", "localhost.evil.example"}) {
    r.host = h;
    EXPECT_EQ(decide_access(p, r).status, 403) << h;
  }
  // beyond loopback: any host, and every request needs the token
  p.loopback = false;
  r.host = "lab-pc:8080";
  d = decide_access(p, r);
  EXPECT_EQ(d.status, 401);
  EXPECT_NE(d.why.find("token"), std::string::npos);
  r.target = "/?token=0123456789abcdef0123";
  EXPECT_EQ(decide_access(p, r).status, 200);
}

TEST(MonitorAccess, AddressesTokensAndQueries) {
  EXPECT_TRUE(is_loopback_address("127.0.0.1"));
  EXPECT_TRUE(is_loopback_address("127.1.2.3"));
  EXPECT_TRUE(is_loopback_address("::1"));
  EXPECT_FALSE(is_loopback_address("0.0.0.0"));
  EXPECT_FALSE(is_loopback_address("::"));
  EXPECT_FALSE(is_loopback_address("192.168.0.1"));
  EXPECT_FALSE(is_loopback_address("localhost"));
  const std::string a = generate_token(), b = generate_token();
  EXPECT_EQ(a.size(), 32u);
  EXPECT_NE(a, b);
  EXPECT_EQ(query_parameter("/ws?a=1&token=xyz&b", "token"), "xyz");
  EXPECT_EQ(query_parameter("/ws?tokens=1", "token"), "");
  EXPECT_EQ(target_path("/ws?token=1"), "/ws");
  const auto file =
      std::filesystem::temp_directory_path() / ("exo_token_" + std::to_string(::getpid()));
  std::ofstream(file) << "  abcdefABCDEF-_0123456789  \nsecond line\n";
  EXPECT_EQ(read_token_file(file.string()), "abcdefABCDEF-_0123456789");
  std::ofstream(file) << "short\n";
  try {
    (void)read_token_file(file.string());
    FAIL() << "a short token was taken";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(file.string() + ": its first line"), std::string::npos);
  }
  std::filesystem::remove(file);
  EXPECT_THROW((void)read_token_file(file.string()), std::runtime_error);
}

TEST(MonitorServer, WebSocketsFromAnotherWebSiteAreRefusedOnBothPorts) {
  const Www www;
  int commands = 0;
  Server server(options(www), R"({"op":"hello"})", channels(),
                [&commands](const std::string&, bool) {
                  ++commands;
                  return std::string(R"({"op":"push_result","ok":true})");
                });
  net::io_context ioc;
  const std::string port = std::to_string(server.http_port());
  // the issue's case: a page of another origin opens the dashboard's socket to push
  auto [status, ws] =
      upgrade(ioc, server.http_port(), "/ws", {{http::field::origin, "http://evil.example"}});
  EXPECT_EQ(status, 403);
  EXPECT_EQ(ws, nullptr);
  auto [fox_status, fox] =
      upgrade(ioc, server.foxglove_port(), "/", {{http::field::origin, "http://evil.example"}},
              "foxglove.websocket.v1");
  EXPECT_EQ(fox_status, 403);
  EXPECT_EQ(server.counters().refused, 2u);
  EXPECT_EQ(commands, 0);
  // the dashboard's own page, and a client without an Origin, on both ports
  auto own =
      upgrade(ioc, server.http_port(), "/ws", {{http::field::origin, "http://127.0.0.1:" + port}});
  EXPECT_EQ(own.first, 101);
  ASSERT_NE(own.second, nullptr);
  EXPECT_EQ(read_message(*own.second), R"({"op":"hello"})");
  EXPECT_EQ(upgrade(ioc, server.foxglove_port(), "/", {}, "foxglove.websocket.v1").first, 101);
  // a DNS-rebinding page: its own origin, a Host that is not loopback
  auto rebound = upgrade(ioc, server.http_port(), "/ws",
                         {{http::field::host, "evil.example:" + port},
                          {http::field::origin, "http://evil.example:" + port}});
  EXPECT_EQ(rebound.first, 403);
  EXPECT_EQ(
      get_with(server.http_port(), "/", {{http::field::host, "evil.example:" + port}}).result(),
      http::status::forbidden);
}

TEST(MonitorServer, PushesAreAuthorizedOnlyWithTheToken) {
  const Www www;
  ServerOptions o = options(www);
  o.token = "fedcba9876543210fedc";
  Server server(o, R"({"op":"hello"})", channels(), [](const std::string&, bool authorized) {
    return json{{"authorized", authorized}}.dump();
  });
  EXPECT_EQ(server.token(), "fedcba9876543210fedc");
  net::io_context ioc;
  const auto authorized = [&](const std::string& target, const Headers& h) {
    auto [status, ws] = upgrade(ioc, server.http_port(), target, h);
    EXPECT_EQ(status, 101) << target;
    if (!ws) return false;
    (void)read_message(*ws);  // the hello
    ws->text(true);
    ws->write(net::buffer(std::string(R"({"op":"push"})")));
    return json::parse(read_message(*ws))["authorized"].get<bool>();
  };
  EXPECT_FALSE(authorized("/ws", {}));
  EXPECT_FALSE(authorized("/ws?token=fedcba9876543210fedd", {}));
  EXPECT_TRUE(authorized("/ws?token=fedcba9876543210fedc", {}));
  EXPECT_TRUE(authorized("/ws", {{http::field::cookie, "exo_token=fedcba9876543210fedc"}}));
  EXPECT_TRUE(authorized("/ws", {{http::field::authorization, "Bearer fedcba9876543210fedc"}}));
  // the page opened with the token gets it as a cookie, for its own socket
  const auto page = get_with(server.http_port(), "/?token=fedcba9876543210fedc", {});
  EXPECT_EQ(page.result(), http::status::ok);
  EXPECT_EQ(page[http::field::set_cookie],
            "exo_token=fedcba9876543210fedc; Path=/; HttpOnly; SameSite=Strict");
  EXPECT_EQ(get_with(server.http_port(), "/", {})[http::field::set_cookie], "");
}

TEST(MonitorServer, BoundBeyondLoopbackEveryRequestNeedsTheToken) {
  const Www www;
  ServerOptions o = options(www);
  o.bind = "0.0.0.0";
  Server server(o, R"({"op":"hello"})", channels(),
                [](const std::string&, bool) { return std::string("{}"); });
  const std::string& t = server.token();
  ASSERT_EQ(t.size(), 32u);
  const auto host = [](std::uint16_t port) {
    return Headers{{http::field::host, "lab-pc:" + std::to_string(port)}};
  };
  const auto refused = get_with(server.http_port(), "/", host(server.http_port()));
  EXPECT_EQ(refused.result(), http::status::unauthorized);
  EXPECT_NE(refused.body().find("needs its token"), std::string::npos) << refused.body();
  EXPECT_EQ(get_with(server.http_port(), "/api/status", host(server.http_port())).result(),
            http::status::unauthorized);
  EXPECT_EQ(get_with(server.http_port(), "/?token=" + t, host(server.http_port())).result(),
            http::status::ok);
  Headers with_cookie = host(server.http_port());
  with_cookie.emplace_back(http::field::cookie, "exo_token=" + t);
  EXPECT_EQ(get_with(server.http_port(), "/app.js", with_cookie).result(), http::status::ok);
  net::io_context ioc;
  EXPECT_EQ(upgrade(ioc, server.http_port(), "/ws", host(server.http_port())).first, 401);
  EXPECT_EQ(upgrade(ioc, server.http_port(), "/ws?token=" + t, host(server.http_port())).first,
            101);
  EXPECT_EQ(upgrade(ioc, server.foxglove_port(), "/", host(server.foxglove_port()),
                    "foxglove.websocket.v1")
                .first,
            401);
  EXPECT_EQ(upgrade(ioc, server.foxglove_port(), "/?token=" + t, host(server.foxglove_port()),
                    "foxglove.websocket.v1")
                .first,
            101);
}

TEST(MonitorServer, ErrorsNameWhatIsWrong) {
  const Www www;
  ServerOptions o = options(www);
  o.www_dir = "/nonexistent/www";
  try {
    Server s(o, "{}", channels(), [](const std::string&, bool) { return std::string(); });
    FAIL() << "no error without index.html";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/www: no index.html"), std::string::npos);
  }
  Server first(options(www), "{}", channels(),
               [](const std::string&, bool) { return std::string(); });
  o = options(www);
  o.http_port = first.http_port();
  try {
    Server s(o, "{}", channels(), [](const std::string&, bool) { return std::string(); });
    FAIL() << "two servers on one port";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("127.0.0.1:" + std::to_string(first.http_port())),
              std::string::npos)
        << e.what();
  }
  o = options(www);
  o.bind = "localhost:80";
  EXPECT_THROW(Server(o, "{}", channels(), [](const std::string&, bool) { return std::string(); }),
               std::runtime_error);
}

}  // namespace
}  // namespace exo::monitor
