// monitor/include/exo/monitor/server.hpp: exo_monitor's network side, on one Boost.Asio thread
// (Boost.Beast for HTTP and WebSocket):
//  - the dashboard: the bundled files of monitor/web over HTTP, and a WebSocket at /ws that sends
//    each new client the hello (the signal names) and then every broadcast frame (binary batches
//    of samples, JSON events), and hands the client's JSON commands to a handler;
//  - the Foxglove WebSocket protocol (foxglove.websocket.v1): serverInfo and advertise on connect,
//    subscribe / unsubscribe, and each sample of a subscribed channel as a binary message data
//    frame (opcode 1, subscription id, receive time, the CDR bytes); status messages for what the
//    client got wrong.
// Broadcasts are posted from any thread and never block it. A dashboard client behind by
// max_lag_bytes skips sample batches until it catches up; a client whose unsent data pass the
// whole limit (a Foxglove client that does not read) is disconnected; a client message over the
// size limit, a malformed frame or bad JSON ends or answers only that client.
#pragma once
#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace exo::monitor {

struct ServerOptions {
  std::string bind = "127.0.0.1";          ///< address of both listeners
  std::uint16_t http_port = 8080;          ///< 0: any free port
  std::uint16_t foxglove_port = 8765;      ///< 0: any free port
  bool foxglove = true;                    ///< serve the Foxglove protocol at all
  std::string www_dir;                     ///< the bundled dashboard files
  std::size_t max_queue_bytes = 8u << 20;  ///< unsent bytes per client before it is dropped
  /// unsent bytes past which a dashboard client skips sample batches (~0.25 s of a 1 kHz loop's
  /// samples): a page that cannot keep up sees gaps, never a growing delay
  std::size_t max_lag_bytes = 512u << 10;
  std::size_t max_message_bytes = 64u << 10;  ///< largest message taken from a client
  /// the token pushes need (everything, bound beyond loopback); "": a new random one
  std::string token;
  /// web origins allowed to open a WebSocket besides the dashboard's own (access.hpp)
  std::vector<std::string> allowed_origins;
  /// files served from memory at their path, before www_dir (e.g. "/models/human.urdf", the
  /// models of the bodies whose poses sim/poses carries)
  std::map<std::string, std::string> files;
};

/// A Foxglove channel: a DDS topic, CDR-encoded, with its omgidl schema; or a JSON channel of a
/// JSON Schema (foxglove_scene.hpp's frames and scene).
struct FoxgloveChannel {
  std::uint32_t id = 0;
  std::string topic;
  std::string schema_name;
  std::string schema;  ///< the IDL text, or the JSON Schema
  std::string encoding = "cdr";
  std::string schema_encoding = "omgidl";
};

/// Samples for the Foxglove clients: each message's channel, receive time and its bytes within
/// data.
struct FoxgloveBatch {
  struct Message {
    std::uint32_t channel = 0;
    std::uint64_t time_ns = 0;
    std::uint32_t offset = 0, size = 0;
  };
  std::vector<Message> messages;
  std::string data;
};

struct ServerCounters {
  std::atomic<std::uint64_t> dashboard_clients{0}, foxglove_clients{0};
  std::atomic<std::uint64_t> dropped_slow{0};  ///< clients disconnected for not reading
  /// sample batches a dashboard client behind by max_lag_bytes did not get
  std::atomic<std::uint64_t> frames_skipped{0};
  std::atomic<std::uint64_t> bad_messages{
      0};  ///< client messages refused or answered with an error
  std::atomic<std::uint64_t> http_requests{0};
  /// requests refused for their origin, host or a missing token (access.hpp)
  std::atomic<std::uint64_t> refused{0};
  std::atomic<std::uint64_t> bytes_sent{0};
};

class Server {
 public:
  /// Answers a dashboard client's text message (the parsed JSON is the handler's business): the
  /// reply's JSON text, sent to that client only. authorized: the client's upgrade carried the
  /// token (a push needs it). Called on the server's thread.
  using CommandHandler = std::function<std::string(const std::string& text, bool authorized)>;

  /// Listens on both ports and starts the thread; std::runtime_error naming the address and port
  /// when a listener cannot bind, or the www folder when it has no index.html.
  Server(ServerOptions options, std::string dashboard_hello, std::vector<FoxgloveChannel> channels,
         CommandHandler on_command);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  [[nodiscard]] std::uint16_t http_port() const noexcept;
  [[nodiscard]] std::uint16_t foxglove_port() const noexcept;
  /// The token (the one given, or the one made at start).
  [[nodiscard]] const std::string& token() const noexcept;

  /// To every dashboard client; binary: a WebSocket binary frame, else text. From any thread.
  void broadcast_dashboard(std::shared_ptr<const std::string> frame, bool binary);
  /// A text frame every dashboard client gets now, and every later one right after the hello
  /// (the newest per key: e.g. the run under way).
  void set_sticky(const std::string& key, std::string text);
  /// To every Foxglove client, each message on its subscription of the channel. From any thread.
  void broadcast_foxglove(std::shared_ptr<const FoxgloveBatch> batch);

  [[nodiscard]] const ServerCounters& counters() const noexcept;

  struct Impl;  ///< the server's state (server.cpp); public only for its sessions there

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace exo::monitor
