// exo_monitor: watches a running loop on DDS and keeps what it saw.
//  - subscribes to every exohil topic; starts before or after the other processes and keeps
//    going when they restart (a new run is told by the simulator's tick starting over);
//  - serves the dashboard (monitor/web, bundled by the build) on http://127.0.0.1:8080 with every
//    sample in batches every 20 ms over a WebSocket, and takes pushes from the page;
//  - a Foxglove WebSocket server (foxglove.websocket.v1) on port 8765 with the same topics;
//  - --mcap FILE: every sample of every topic as CDR with the IDL as omgidl schema;
//  - --csv DIR: each run's logs in the CSV format of exo_scenario, in DIR/run_001, run_002, ...
// Every topic is read best-effort, so that a monitor short of CPU never has the loop's processes
// send anything again (exo_record is the complete, reliable log). The samples of sensors, truth and
// sim/timing that do not arrive are counted from their ticks.
// Exit 0 on Ctrl-C (or after --duration-s), 2 on bad input, 3 when a port cannot be opened.
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <thread>
#include <type_traits>
#include <vector>

#include "cli.hpp"
#include "exo/controller/controller.hpp"
#include "exo/controller/step_qp.hpp"
#include "exo/dds/participant.hpp"
#include "exo/hil/master.hpp"
#include "exo/monitor/access.hpp"
#include "exo/monitor/foxglove_scene.hpp"
#include "exo/monitor/recording.hpp"
#include "exo/monitor/server.hpp"
#include "exo/monitor/topics.hpp"
#include "exo/sim/simulator.hpp"
#include "exo_idl_text.hpp"
#include "exo_msgsPubSubTypes.h"
#include "monitor_setup.hpp"
#include "run_log.hpp"
#include "scenario.hpp"

#ifndef EXO_MONITOR_WWW_DIR
#define EXO_MONITOR_WWW_DIR "monitor/www"
#endif

namespace {

namespace msg = exo::msg;
namespace mon = exo::monitor;
namespace xdds = exo::dds;
using json = nlohmann::json;
using exo::apps::g_stop;
using mon::Topic;
using Options = exo::apps::MonitorOptions;
using exo::apps::hello_json;
using exo::apps::push_command;
using exo::apps::serve_models;

constexpr const char* kUsage =
    "usage: exo_monitor [--port P] [--foxglove-port P] [--bind ADDR] [--domain D] [options]\n"
    "  Watches the loop on DDS domain D: a live dashboard at http://ADDR:P (default\n"
    "  127.0.0.1:8080), a Foxglove WebSocket server (foxglove.websocket.v1) on port 8765, and\n"
    "  recordings. Start it before or after the loop; it follows restarts. Foxglove gets every\n"
    "  topic, and for its 3D panel sim/frames (foxglove.FrameTransforms: every link of both\n"
    "  bodies) and sim/scene (foxglove.SceneUpdate: support polygon, CoP, DCM, balance-loss\n"
    "  ellipse, planned and landed steps, the push); add a URDF layer of\n"
    "  http://ADDR:P/models/human.urdf and .../exo.urdf to see the bodies.\n"
    "  --port P            dashboard port (default 8080; 0: any free port, printed)\n"
    "  --foxglove-port P   Foxglove bridge port (default 8765; 0: any free port)\n"
    "  --no-foxglove       no Foxglove bridge\n"
    "  --bind ADDR         address of both (default 127.0.0.1; e.g. 0.0.0.0 for every\n"
    "                      interface: then every request needs the token)\n"
    "  --token-file FILE   the token, the first line of FILE (default: a new random one,\n"
    "                      printed at start in the dashboard's address, ?token=...)\n"
    "  --allow-origin O,.. web origins besides the dashboard's own allowed to open a\n"
    "                      WebSocket (e.g. https://app.foxglove.dev); clients that send no\n"
    "                      Origin (programs, Foxglove Studio's desktop app) are not web pages\n"
    "  --domain D          DDS domain (default: EXO_DDS_DOMAIN, else 0)\n"
    "  --secure KEYSTORE   DDS-Security (default: EXO_DDS_KEYSTORE; docs/security.md)\n"
    "  --mcap FILE         record every sample it gets of every topic to an MCAP file (CDR,\n"
    "                      the IDL as omgidl schema; sim/frames and sim/scene as JSON; a killed\n"
    "                      monitor leaves a readable file)\n"
    "  --csv DIR           each run's logs as exo_scenario writes them, in DIR/run_001, ...\n"
    "  --scenario FILE     the scenario of the runs, for --csv's summary criteria (default: none)\n"
    "  --www DIR           the dashboard files (default: the build's bundle)\n"
    "  --replay DIR|FILE   the 3D view replays a run folder (exo_scenario run, exo_record:\n"
    "                      its poses.csv, truth.csv, controller.csv, summary.json and URDFs)\n"
    "                      or an MCAP recording (--mcap: each run in it, the bodies of\n"
    "                      --scenario's subject) with a time slider, play / pause and speed;\n"
    "                      the live view goes on\n"
    "  --client-queue-mb N unsent data per client before it is dropped as not reading (default 8)\n"
    "  --duration-s S      stop after S seconds (default: run until Ctrl-C)\n"
    "  --nice N            scheduling niceness (default 0)\n"
    "Every topic is read best-effort: a monitor short of CPU loses samples (those of sensors,\n"
    "truth and sim/timing are counted from their ticks) but never makes the loop send again;\n"
    "exo_record keeps the complete log.\n"
    "Pushes need the token (open the printed address, or ?token= on /ws); a WebSocket from a web\n"
    "page of another origin is refused, and on loopback a Host that is not this machine's.\n"
    "Exit 0 when stopped, 2 on bad input, 3 when a port cannot be opened.\n";

/// The samples of one topic gathered over a 20 ms poll.
class Batch {
 public:
  explicit Batch(Topic t) : topic_(t), signals_(mon::signal_names(t).size()) {}
  template <class M>
  void add(const M& m) {
    rows_.resize(rows_.size() + signals_);
    mon::flatten(m, rows_.data() + rows_.size() - signals_);
  }
  [[nodiscard]] std::size_t samples() const noexcept { return rows_.size() / signals_; }
  /// Appends its section to a frame and empties the batch: u8 topic, 3 bytes 0, u32 sample
  /// count, then the values signal by signal (float64, little endian; the section stays 8-aligned).
  void append_to(std::string& frame) {
    const std::size_t n = samples();
    const std::size_t at = frame.size();
    frame.resize(at + 8 + n * signals_ * 8, '\0');
    char* p = frame.data() + at;
    p[0] = static_cast<char>(topic_);
    const auto n32 = static_cast<std::uint32_t>(n);
    std::memcpy(p + 4, &n32, 4);
    std::vector<double> column(n);
    for (std::size_t s = 0; s < signals_; ++s) {
      for (std::size_t i = 0; i < n; ++i) column[i] = rows_[i * signals_ + s];
      std::memcpy(p + 8 + s * n * 8, column.data(), n * 8);
    }
    rows_.clear();
  }

 private:
  Topic topic_;
  std::size_t signals_;
  std::vector<double> rows_;
};

/// The Foxglove channel ids of the frames and the scene, after the DDS topics'.
constexpr std::uint32_t kFramesChannel = mon::kTopics + 1, kSceneChannel = mon::kTopics + 2;
/// Whether the build has @foxglove/schemas' JSON Schemas (else the two channels are not offered).
bool have_scene_schemas() {
  return !mon::frame_transforms_schema().empty() && !mon::scene_update_schema().empty();
}

/// Every topic's reader, with what is done with each sample.
class Watch {
 public:
  Watch(const Options& o, xdds::Participant& p, mon::Server& server)
      : o_(o),
        server_(server),
        sensors_(p, xdds::kSensorsTopic, xdds::Timing::kMonitor),
        command_(p, xdds::kCommandTopic, xdds::Timing::kMonitor),
        // best-effort on the logged topics too: a reliable reader that lags has the loop's
        // processes send again, from Fast DDS's flow-controller thread at normal priority, which
        // then holds the participant's send mutex while chromium or node take its CPU, and the
        // loop's thread waits for it in its own writes (traced for exo_record's readers, see
        // exohil_udp_monitor in the QoS file); the monitor is the reader most often short of
        // CPU. exo_record stays the complete, reliable log
        status_(p, xdds::kStatusTopic, xdds::Timing::kMonitor),
        truth_(p, xdds::kTruthTopic, xdds::Timing::kMonitor),
        sim_timing_(p, xdds::kSimTimingTopic, xdds::Timing::kMonitor),
        ctl_timing_(p, xdds::kControllerTimingTopic, xdds::Timing::kMonitor),
        push_(p, xdds::kPushTopic, xdds::Timing::kEvent),
        poses_(p, xdds::kPosesTopic, xdds::Timing::kMonitor) {
    for (const Topic t : mon::kAllTopics) batches_.emplace_back(t);
    if (!o.mcap.empty()) {
      mcap_.emplace(o.mcap, exo::apps::kIdlText, mon::kAllTopics);
      if (have_scene_schemas()) {
        mcap_frames_ = mcap_->add_json_channel(mon::kFramesTopic, mon::kFrameTransformsSchema,
                                               mon::frame_transforms_schema());
        mcap_scene_ = mcap_->add_json_channel(mon::kSceneTopic, mon::kSceneUpdateSchema,
                                              mon::scene_update_schema());
      }
    }
    fox_ = std::make_shared<mon::FoxgloveBatch>();
  }

  /// Takes every waiting sample and sends it on; once per poll.
  void poll() {
    const bool dashboard = server_.counters().dashboard_clients > 0;
    const bool foxglove = server_.counters().foxglove_clients > 0;
    now_ns_ = mon::wall_ns();
    drain(sensors_, Topic::kSensors, s_, dashboard, foxglove);
    drain(command_, Topic::kCommand, c_, dashboard, foxglove);
    drain(status_, Topic::kStatus, st_, dashboard, foxglove);
    drain(truth_, Topic::kTruth, t_, dashboard, foxglove);
    drain(sim_timing_, Topic::kSimTiming, tm_, dashboard, foxglove);
    drain(ctl_timing_, Topic::kControllerTiming, tm_, dashboard, foxglove);
    drain(push_, Topic::kPush, p_, dashboard, foxglove);
    drain(poses_, Topic::kPoses, po_, dashboard, foxglove);
    if (dashboard) {
      // one frame per poll with every topic's new samples: u8 kind (1), u8 sections, 6 bytes 0,
      // then the sections (Batch::append_to)
      auto frame = std::make_shared<std::string>(8, '\0');
      for (Batch& b : batches_)
        if (b.samples() > 0) {
          b.append_to(*frame);
          ++(*frame)[1];
        }
      (*frame)[0] = 1;
      if ((*frame)[1] != 0) server_.broadcast_dashboard(std::move(frame), true);
    }
    if (!fox_->messages.empty()) {
      server_.broadcast_foxglove(std::move(fox_));
      fox_ = std::make_shared<mon::FoxgloveBatch>();
    }
    if (log_) log_->pair(false);
    // the simulator has left: the run is over
    if (log_ && truth_.matched() == 0) end_run();
  }

  /// Simulators seen (writers of sim/truth); from any thread.
  [[nodiscard]] int simulators() const { return truth_.matched(); }

  void progress(double elapsed_s) {
    std::string rates;
    json hz = json::object();
    for (const Topic t : mon::kAllTopics) {
      const auto i = static_cast<std::size_t>(t);
      const double r = static_cast<double>(count_[i] - shown_[i]) / elapsed_s;
      shown_[i] = count_[i];
      hz[mon::topic_name(t)] = r;
      if (t != Topic::kPush) {
        char part[48];
        std::snprintf(part, sizeof part, " %s %.0f/s", mon::topic_name(t), r);
        rates += part;
      }
    }
    const mon::ServerCounters& c = server_.counters();
    std::fprintf(stderr, "exo_monitor: run %u,%s; %llu dashboard, %llu Foxglove clients; %s\n",
                 run_, rates.c_str(), static_cast<unsigned long long>(c.dashboard_clients.load()),
                 static_cast<unsigned long long>(c.foxglove_clients.load()), lost().c_str());
    server_.set_sticky("stats", json{{"op", "stats"},
                                     {"run", run_},
                                     {"rates_hz", hz},
                                     {"simulators", truth_.matched()},
                                     {"controllers", status_.matched()},
                                     {"dropped_slow_clients", c.dropped_slow.load()},
                                     {"frames_skipped", c.frames_skipped.load()}}
                                    .dump());
  }

  /// Samples of the per-tick topics that did not arrive, so far.
  [[nodiscard]] std::string lost() const {
    char b[160];
    std::snprintf(b, sizeof b, "not received: %llu sensor frames, %llu truth, %llu sim timing",
                  static_cast<unsigned long long>(lost_[0]),
                  static_cast<unsigned long long>(lost_[3]),
                  static_cast<unsigned long long>(lost_[4]));
    return b;
  }

  void finish() {
    poll();
    end_run();
    std::fprintf(stderr, "exo_monitor: %s\n", lost().c_str());
    if (mcap_) {
      mcap_->close();
      std::fprintf(stderr, "exo_monitor: %llu samples in %u chunks to %s\n",
                   static_cast<unsigned long long>(mcap_->messages()), mcap_->chunks(),
                   o_.mcap.c_str());
    }
  }

 private:
  template <class R, class M>
  void drain(R& reader, Topic t, M& m, bool dashboard, bool foxglove) {
    const auto i = static_cast<std::size_t>(t);
    while (reader.take(m)) {
      ++count_[i];
      if constexpr (!std::is_same_v<M, msg::PushRequest>) {
        // the simulator publishes sensors, truth and its timing every tick: a gap in the ticks
        // is samples that did not reach the monitor (best-effort: never resent)
        const std::uint64_t k = m.header().tick();
        if (t == Topic::kSensors || t == Topic::kTruth || t == Topic::kSimTiming) {
          if (k > last_[i] + 1 && last_[i] != 0) lost_[i] += k - last_[i] - 1;
          last_[i] = k;
        }
      }
      on_sample(t, m);
      if constexpr (std::is_same_v<M, msg::SimTruth>) scene_.truth(m);
      if constexpr (std::is_same_v<M, msg::ControllerStatus>) scene_.status(m);
      if constexpr (std::is_same_v<M, msg::PushRequest>) scene_.push(m);
      if constexpr (std::is_same_v<M, msg::BodyPoses>) {
        if ((mcap_ || foxglove) && have_scene_schemas()) send_scene(m, foxglove);
      }
      if (dashboard) batches_[i].add(m);
      if (mcap_ || foxglove) {
        const std::span<const std::uint8_t> bytes = cdr_(m);
        if (mcap_) mcap_->write(t, bytes, now_ns_);
        if (foxglove && !bytes.empty()) {
          fox_->messages.push_back({mon::channel_id(t), now_ns_,
                                    static_cast<std::uint32_t>(fox_->data.size()),
                                    static_cast<std::uint32_t>(bytes.size())});
          fox_->data.append(reinterpret_cast<const char*>(bytes.data()), bytes.size());
        }
      }
    }
  }

  /// Foxglove's frames and scene of a poses sample, to the clients and the MCAP file.
  void send_scene(const msg::BodyPoses& m, bool foxglove) {
    const auto send = [&](std::uint32_t channel, std::uint16_t mcap_channel) {
      if (mcap_) mcap_->write_json(mcap_channel, json_, now_ns_);
      if (foxglove) {
        fox_->messages.push_back({channel, now_ns_, static_cast<std::uint32_t>(fox_->data.size()),
                                  static_cast<std::uint32_t>(json_.size())});
        fox_->data += json_;
      }
    };
    scene_.frame_transforms(m, now_ns_, json_);
    send(kFramesChannel, mcap_frames_);
    scene_.scene_update(m, now_ns_, json_);
    send(kSceneChannel, mcap_scene_);
  }

  void on_sample(Topic, const msg::SimTruth& m) {
    // a tick that goes back: the simulator started again
    if (m.header().tick() <= last_tick_ || run_ == 0) {
      new_run();
      scene_.reset();
      for (auto& l : last_) l = 0;
    }
    last_tick_ = m.header().tick();
    if (log_) log_->truth(m);
  }
  void on_sample(Topic, const msg::ControllerStatus& m) {
    if (log_) log_->status(m);
  }
  void on_sample(Topic t, const msg::LoopTiming& m) {
    if (!log_) return;
    if (t == Topic::kSimTiming)
      log_->sim_timing(m);
    else
      log_->controller_timing(m);
  }
  void on_sample(Topic, const msg::BodyPoses& m) {
    if (log_) log_->poses(m);
  }
  template <class M>
  void on_sample(Topic, const M&) {}

  void new_run() {
    end_run();
    ++run_;
    run_started_ = std::chrono::steady_clock::now();
    std::fprintf(stderr, "exo_monitor: run %u started\n", run_);
    server_.set_sticky("run", json{{"op", "run"}, {"run", run_}}.dump());
    if (!o_.csv.empty() && !csv_failed_) {
      char name[32];
      std::snprintf(name, sizeof name, "run_%03u", run_);
      log_dir_ = (std::filesystem::path(o_.csv) / name).string();
      try {
        log_.emplace("exo_monitor", o_.scenario.value_or(default_scenario()), log_dir_, true);
      } catch (const std::exception& e) {
        // the monitor goes on watching; the recording is what failed
        std::fprintf(stderr, "exo_monitor: --csv %s: %s: no CSV logs from now on\n",
                     log_dir_.c_str(), e.what());
        csv_failed_ = true;
      }
    }
  }

  void end_run() {
    if (!log_) return;
    const exo::apps::RunOutcome outcome = log_->finish(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - run_started_).count());
    std::fprintf(stderr, "exo_monitor: run %u: %llu ticks logged to %s\n%s", run_,
                 static_cast<unsigned long long>(log_->recorded()), log_dir_.c_str(),
                 outcome.report.c_str());
    log_.reset();
  }

  static exo::apps::Scenario default_scenario() {
    exo::apps::Scenario sc;
    sc.name = "monitored";
    sc.mode = exo::apps::ExoMode::kAssist;
    sc.preset = "w1";
    return sc;
  }

  const Options& o_;
  mon::Server& server_;
  xdds::Reader<msg::SensorFrame, msg::SensorFramePubSubType> sensors_;
  xdds::Reader<msg::MotorCommand, msg::MotorCommandPubSubType> command_;
  xdds::Reader<msg::ControllerStatus, msg::ControllerStatusPubSubType> status_;
  xdds::Reader<msg::SimTruth, msg::SimTruthPubSubType> truth_;
  xdds::Reader<msg::LoopTiming, msg::LoopTimingPubSubType> sim_timing_;
  xdds::Reader<msg::LoopTiming, msg::LoopTimingPubSubType> ctl_timing_;
  xdds::Reader<msg::PushRequest, msg::PushRequestPubSubType> push_;
  xdds::Reader<msg::BodyPoses, msg::BodyPosesPubSubType> poses_;
  msg::SensorFrame s_;
  msg::MotorCommand c_;
  msg::ControllerStatus st_;
  msg::SimTruth t_;
  msg::LoopTiming tm_;
  msg::PushRequest p_;
  msg::BodyPoses po_;
  std::vector<Batch> batches_;
  std::optional<mon::TopicMcap> mcap_;
  std::uint16_t mcap_frames_ = 0, mcap_scene_ = 0;
  mon::FoxgloveScene scene_{o_.links.human_tree, o_.links.exo_tree};
  std::string json_;  ///< the frames or the scene being sent
  mon::CdrSerializer cdr_;
  std::shared_ptr<mon::FoxgloveBatch> fox_;
  std::uint64_t now_ns_ = 0;
  std::array<std::uint64_t, mon::kTopics> count_{}, shown_{}, last_{}, lost_{};
  std::uint64_t last_tick_ = 0;
  unsigned run_ = 0;
  std::optional<exo::apps::RunLog> log_;
  std::string log_dir_;
  bool csv_failed_ = false;
  std::chrono::steady_clock::time_point run_started_;
};

int run(const Options& o) {
  // before any thread exists (Fast DDS's inherit it)
  errno = 0;
  if (o.nice != 0 && ::nice(o.nice) == -1 && errno != 0)
    std::fprintf(stderr, "exo_monitor: --nice %d: %s (going on)\n", o.nice, std::strerror(errno));
  xdds::Participant participant(o.domain, xdds::default_qos_path(), xdds::Transport::kMonitor);
  xdds::Writer<msg::PushRequest, msg::PushRequestPubSubType> push_writer(
      participant, xdds::kPushTopic, xdds::Timing::kEvent);
  std::uint64_t pushes = 0;
  std::vector<mon::FoxgloveChannel> channels;
  channels.reserve(mon::kTopics);
  for (const Topic t : mon::kAllTopics)
    channels.push_back(
        {mon::channel_id(t), mon::topic_name(t), mon::type_name(t), exo::apps::kIdlText});
  // the bodies' frames and the scene for Foxglove's 3D panel (with the URDFs at /models/)
  if (have_scene_schemas()) {
    channels.push_back({kFramesChannel, mon::kFramesTopic, mon::kFrameTransformsSchema,
                        std::string(mon::frame_transforms_schema()), "json", "jsonschema"});
    channels.push_back({kSceneChannel, mon::kSceneTopic, mon::kSceneUpdateSchema,
                        std::string(mon::scene_update_schema()), "json", "jsonschema"});
  }
  std::optional<mon::Server> server;
  std::atomic<const class Watch*> watch_ptr{nullptr};
  try {
    server.emplace(o.server, hello_json(o.links, o.replay, o.replay_mcap), channels,
                   [&](const std::string& text, bool authorized) {
                     const Watch* w = watch_ptr.load();
                     return push_command(text, authorized, push_writer,
                                         w != nullptr ? w->simulators() : 0, pushes);
                   });
  } catch (const std::runtime_error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 3;
  }
  const bool loopback = mon::is_loopback_address(o.server.bind);
  const std::string host =
      o.server.bind.find(':') != std::string::npos ? "[" + o.server.bind + "]" : o.server.bind;
  std::fprintf(stderr, "exo_monitor: dashboard at http://%s:%u/?token=%s (DDS domain %d)\n",
               host.c_str(), server->http_port(), server->token().c_str(), o.domain);
  if (o.server.foxglove)
    std::fprintf(stderr, "exo_monitor: Foxglove bridge at ws://%s:%u (foxglove.websocket.v1)%s\n",
                 host.c_str(), server->foxglove_port(),
                 loopback ? "" : ": add ?token=... to the address");
  if (!loopback)
    std::fprintf(stderr,
                 "exo_monitor: listening on %s beyond loopback: every request needs the token "
                 "(keep it secret: whoever has it can push the simulated person)\n",
                 o.server.bind.c_str());
  Watch watch(o, participant, *server);
  watch_ptr = &watch;
  const auto started = std::chrono::steady_clock::now();
  auto shown = started;
  while (!g_stop) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    watch.poll();
    const auto now = std::chrono::steady_clock::now();
    if (now - shown >= std::chrono::seconds(5)) {
      watch.progress(std::chrono::duration<double>(now - shown).count());
      shown = now;
    }
    if (o.duration_s > 0.0 && now - started >= std::chrono::duration<double>(o.duration_s)) break;
  }
  watch.finish();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  return exo::apps::process_main(
      "exo_monitor", kUsage, argc, argv,
      [&] {
        const exo::apps::Args a(
            argc, argv, {"--no-foxglove"},
            {"--port", "--foxglove-port", "--bind", "--domain", "--secure", "--mcap", "--csv",
             "--scenario", "--www", "--client-queue-mb", "--duration-s", "--nice", "--token-file",
             "--allow-origin", "--replay"});
        o.server.http_port = static_cast<std::uint16_t>(a.integer("--port", 8080, 0, 65535));
        o.server.foxglove_port =
            static_cast<std::uint16_t>(a.integer("--foxglove-port", 8765, 0, 65535));
        o.server.foxglove = !a.flag("--no-foxglove");
        o.server.bind = a.get("--bind").value_or("127.0.0.1");
        o.server.www_dir = a.get("--www").value_or(EXO_MONITOR_WWW_DIR);
        if (const auto f = a.get("--token-file")) {
          try {
            o.server.token = mon::read_token_file(*f);
          } catch (const std::runtime_error& e) {
            throw exo::apps::UsageError(e.what());
          }
        }
        if (const auto list = a.get("--allow-origin")) {
          std::string_view rest = *list;
          while (!rest.empty()) {
            const auto comma = rest.find(',');
            const std::string origin(rest.substr(0, comma));
            if (!origin.starts_with("http://") && !origin.starts_with("https://"))
              throw exo::apps::UsageError("--allow-origin: '" + origin +
                                          "' is not an origin (http://HOST[:PORT] or https://...)");
            o.server.allowed_origins.push_back(origin);
            if (comma == std::string_view::npos) break;
            rest.remove_prefix(comma + 1);
          }
        }
        o.server.max_queue_bytes =
            static_cast<std::size_t>(a.integer("--client-queue-mb", 8, 1, 1024)) << 20;
        o.domain =
            xdds::resolve_domain(static_cast<int>(a.integer("--domain", -1, 0, xdds::kMaxDomain)));
        exo::apps::apply_security(a, "monitor");
        o.mcap = a.get("--mcap").value_or("");
        o.csv = a.get("--csv").value_or("");
        if (a.get("--scenario")) o.scenario = exo::apps::load_scenario(*a.get("--scenario"));
        serve_models(o, a.get("--replay"));
        o.duration_s = a.number("--duration-s", 0.0, 0.0, 1e6);
        o.nice = static_cast<int>(a.integer("--nice", 0, 0, 19));
      },
      [&] { return run(o); });
}
