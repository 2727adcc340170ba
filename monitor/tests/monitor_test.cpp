// The monitor's signals and servers: signal names against values, the dashboard's HTTP and
// WebSocket, the Foxglove protocol's framing, and the errors of a server that cannot start. The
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
                [](const std::string&) { return std::string("{}"); });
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
}

TEST(MonitorServer, DashboardClientsGetTheHelloStickyFramesBroadcastsAndReplies) {
  const Www www;
  Server server(options(www), R"({"op":"hello"})", channels(), [](const std::string& text) {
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
  Server server(options(www), "{}", channels(), [](const std::string&) { return std::string(); });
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
  Server server(options(www), "{}", channels(), [](const std::string&) { return std::string(); });
  net::io_context ioc;
  EXPECT_THROW(connect_ws(ioc, server.foxglove_port(), "/"), beast::system_error);
}

TEST(MonitorServer, ErrorsNameWhatIsWrong) {
  const Www www;
  ServerOptions o = options(www);
  o.www_dir = "/nonexistent/www";
  try {
    Server s(o, "{}", channels(), [](const std::string&) { return std::string(); });
    FAIL() << "no error without index.html";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/www: no index.html"), std::string::npos);
  }
  Server first(options(www), "{}", channels(), [](const std::string&) { return std::string(); });
  o = options(www);
  o.http_port = first.http_port();
  try {
    Server s(o, "{}", channels(), [](const std::string&) { return std::string(); });
    FAIL() << "two servers on one port";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("127.0.0.1:" + std::to_string(first.http_port())),
              std::string::npos)
        << e.what();
  }
  o = options(www);
  o.bind = "localhost:80";
  EXPECT_THROW(Server(o, "{}", channels(), [](const std::string&) { return std::string(); }),
               std::runtime_error);
}

}  // namespace
}  // namespace exo::monitor
