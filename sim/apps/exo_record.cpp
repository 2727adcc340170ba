// exo_record: the logs and the summary of a run on DDS, the same files exo_scenario writes (one
// report script reads both). Takes sim/truth and exo/status, pairs them by tick and records them
// with exo::apps::Recorder; the loop timing of both processes (sim/timing, exo/timing) goes to
// timing_sim.csv and timing_controller.csv. Ends when the simulator leaves (or on Ctrl-C), and
// still writes the summary when the run failed.
// Exit 0 when the scenario's criteria hold, 1 when they do not, 2 on bad input, 3 when no
// simulator came.
#include <fastdds/rtps/common/SerializedPayload.h>
#include <time.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>

#include "cli.hpp"
#include "exo/dds/convert.hpp"
#include "exo/dds/participant.hpp"
#include "exo/hil/master.hpp"
#include "exo/monitor/mcap_writer.hpp"
#include "exo_idl_text.hpp"
#include "exo_msgsPubSubTypes.h"
#include "recorder.hpp"
#include "scenario.hpp"
#include "truth_msg.hpp"

namespace {

namespace ctl = exo::controller;
namespace sim = exo::sim;
namespace msg = exo::msg;
namespace xdds = exo::dds;
using exo::apps::ExoMode;

using exo::apps::g_stop;

constexpr const char* kUsage =
    "usage: exo_record --scenario FILE --out DIR [--domain D] [--realtime] [--wait-s S]\n"
    "  Records a run on DDS into DIR: the CSV logs and summary.json of exo_scenario, and the\n"
    "  loop timing of both processes (timing_sim.csv, timing_controller.csv). Ends when the\n"
    "  simulator leaves, or on Ctrl-C.\n"
    "  --realtime   the run is in real time: a truth sample whose status has not come within\n"
    "               20 ticks is logged with the newest status before it (also chosen by itself\n"
    "               once the simulator's timing shows it pacing on the wall clock)\n"
    "  --wait-s S   how long to wait for a simulator (default 60)\n"
    "  --mcap FILE  also record every sample of sim/truth, exo/status, sim/timing and exo/timing\n"
    "               to an MCAP file (CDR bytes, the IDL text as omgidl schema; chunked, so a\n"
    "               killed recorder leaves a file readable up to its last chunk)\n"
    "Exit 0 when the scenario's criteria hold, 1 when they do not, 2 on bad input, 3 when no\n"
    "simulator came.\n";

/// --mcap FILE: the samples as their CDR bytes (as on the wire), log time the wall clock at take.
class McapTap {
 public:
  explicit McapTap(const std::string& path) : w_(path) {
    const auto schema = [&](const char* type) {
      return w_.add_schema(std::string("exo::msg::") + type, "omgidl", exo::apps::kIdlText);
    };
    const std::uint16_t timing = schema("LoopTiming");
    truth_ = w_.add_channel(schema("SimTruth"), xdds::kTruthTopic, "cdr");
    status_ = w_.add_channel(schema("ControllerStatus"), xdds::kStatusTopic, "cdr");
    sim_timing_ = w_.add_channel(timing, xdds::kSimTimingTopic, "cdr");
    ctl_timing_ = w_.add_channel(timing, xdds::kControllerTimingTopic, "cdr");
  }
  void truth(msg::SimTruth& m) { put(truth_, truth_type_, m); }
  void status(msg::ControllerStatus& m) { put(status_, status_type_, m); }
  void sim_timing(msg::LoopTiming& m) { put(sim_timing_, timing_type_, m); }
  void ctl_timing(msg::LoopTiming& m) { put(ctl_timing_, timing_type_, m); }
  void close() {
    w_.close();
    std::fprintf(stderr, "exo_record: %llu samples in %u chunks to MCAP\n",
                 static_cast<unsigned long long>(w_.messages()), w_.chunks());
  }

 private:
  template <class Type, class T>
  void put(std::uint16_t channel, Type& type, T& m) {
    if (!type.serialize(&m, &payload_)) return;
    timespec ts{};
    clock_gettime(CLOCK_REALTIME, &ts);
    const auto ns = static_cast<std::uint64_t>(ts.tv_sec) * 1'000'000'000ull +
                    static_cast<std::uint64_t>(ts.tv_nsec);
    w_.write(channel, sequence_++, ns, ns, payload_.data, payload_.length);
  }
  exo::monitor::McapWriter w_;
  std::uint16_t truth_ = 0, status_ = 0, sim_timing_ = 0, ctl_timing_ = 0;
  msg::SimTruthPubSubType truth_type_;
  msg::ControllerStatusPubSubType status_type_;
  msg::LoopTimingPubSubType timing_type_;
  eprosima::fastrtps::rtps::SerializedPayload_t payload_{1 << 16};
  std::uint32_t sequence_ = 0;
};

/// One process's loop timing, a line per sample.
class TimingLog {
 public:
  explicit TimingLog(const std::filesystem::path& path) : path_(path) {}
  void write(const msg::LoopTiming& t) {
    if (!out_.is_open()) {
      out_.open(path_);
      out_ << "tick,sim_time_s,period_us,jitter_us,compute_us,overruns,input_tick,inputs_missed,"
              "inputs_lost,inputs_stale,inputs_invalid,watchdog_active,watchdog_trips\n";
    }
    char line[320];
    std::snprintf(
        line, sizeof line, "%llu,%.6f,%.2f,%.2f,%.2f,%llu,%llu,%llu,%llu,%llu,%llu,%d,%llu\n",
        static_cast<unsigned long long>(t.header().tick()), t.header().sim_time_s(), t.period_us(),
        t.jitter_us(), t.compute_us(), static_cast<unsigned long long>(t.overruns()),
        static_cast<unsigned long long>(t.input_tick()),
        static_cast<unsigned long long>(t.inputs_missed()),
        static_cast<unsigned long long>(t.inputs_lost()),
        static_cast<unsigned long long>(t.inputs_stale()),
        static_cast<unsigned long long>(t.inputs_invalid()), t.watchdog_active() ? 1 : 0,
        static_cast<unsigned long long>(t.watchdog_trips()));
    out_ << line;
  }

 private:
  std::filesystem::path path_;
  std::ofstream out_;
};

/// drives.csv, when the controller drives joints over CAN (--hardware can | mixed): per tick the
/// state and fault of each CAN joint's drive (exo::hil names), the torque asked of it and the
/// torque it measured, as exo/status carries them.
class DriveLog {
 public:
  explicit DriveLog(std::filesystem::path path) : path_(std::move(path)) {}
  void write(double t, const msg::ControllerStatus& s) {
    if (!file_) {
      for (std::size_t j = 0; j < 6; ++j)
        if (s.drive_state()[j] != 0) joints_.push_back(j);
      if (joints_.empty()) return;
      file_.open(path_);
      file_ << "time_s";
      for (const std::size_t j : joints_)
        file_ << ',' << ctl::kJointNames[j] << "_drive," << ctl::kJointNames[j] << "_fault,"
              << ctl::kJointNames[j] << "_torque_command_nm," << ctl::kJointNames[j]
              << "_torque_measured_nm";
      file_ << '\n';
    }
    file_ << t;
    for (const std::size_t j : joints_) {
      const int st = s.drive_state()[j];
      const char* state = st >= 1 && st <= 7
                              ? exo::hil::to_string(static_cast<exo::hil::AxisState>(st - 1))
                              : "sim";
      file_ << ',' << state << ','
            << exo::hil::to_string(static_cast<exo::hil::AxisFault>(s.drive_fault()[j])) << ','
            << s.drive_torque_command_nm()[j] << ',' << s.drive_torque_measured_nm()[j];
    }
    file_ << '\n';
    if (++rows_ % 1000 == 0) file_.flush();
  }

 private:
  std::filesystem::path path_;
  std::ofstream file_;
  std::vector<std::size_t> joints_;
  std::uint64_t rows_ = 0;
};

int run(const exo::apps::Scenario& sc, const std::filesystem::path& out, int domain, bool realtime,
        double wait_s, const std::string& mcap_path) {
  std::optional<McapTap> mcap;
  if (!mcap_path.empty()) mcap.emplace(mcap_path);
  const bool controlled = sc.mode != ExoMode::kNone;
  const ctl::ControllerConfig cc = exo::apps::controller_config_for(sc);
  exo::apps::Recorder recorder(sc, out, controlled ? std::optional(cc.com_model) : std::nullopt);
  TimingLog sim_timing(out / "timing_sim.csv");
  TimingLog ctl_timing(out / "timing_controller.csv");
  DriveLog drives(out / "drives.csv");

  xdds::Participant participant(domain);
  xdds::Reader<msg::SimTruth, msg::SimTruthPubSubType> truth_reader(participant, xdds::kTruthTopic,
                                                                    xdds::Timing::kRecordLockstep);
  xdds::Reader<msg::ControllerStatus, msg::ControllerStatusPubSubType> status_reader(
      participant, xdds::kStatusTopic, xdds::Timing::kRecordLockstep);
  xdds::Reader<msg::LoopTiming, msg::LoopTimingPubSubType> sim_timing_reader(
      participant, xdds::kSimTimingTopic, xdds::Timing::kRecordLockstep);
  xdds::Reader<msg::LoopTiming, msg::LoopTimingPubSubType> ctl_timing_reader(
      participant, xdds::kControllerTimingTopic, xdds::Timing::kRecordLockstep);
  std::fprintf(stderr, "exo_record: %s on DDS domain %d into %s\n", sc.name.c_str(), domain,
               out.c_str());

  std::deque<msg::SimTruth> truths;
  std::deque<msg::ControllerStatus> statuses;
  std::optional<msg::ControllerStatus> last_status;  // the newest one used
  msg::SimTruth t_msg;
  msg::ControllerStatus s_msg;
  msg::LoopTiming timing_msg;
  sim::Truth truth;
  sim::ExoCommand applied;
  ctl::ControllerStatus status;
  std::uint64_t recorded = 0;
  std::uint64_t without_status = 0;
  constexpr std::uint64_t kRealtimeLagTicks = 20;

  // records the truth samples whose status is here (or, in real time or at the end, overdue)
  auto pair = [&](bool flush) {
    while (!truths.empty()) {
      const msg::SimTruth& tm = truths.front();
      const std::uint64_t k = tm.header().tick();
      if (controlled) {
        while (!statuses.empty() && statuses.front().header().tick() < k) {
          last_status = statuses.front();
          statuses.pop_front();
        }
        const bool exact = !statuses.empty() && statuses.front().header().tick() == k;
        const bool overdue =
            flush || (realtime && truths.back().header().tick() - k > kRealtimeLagTicks);
        if (!exact && !overdue) return;
        if (exact) {
          last_status = statuses.front();
          statuses.pop_front();
        } else {
          ++without_status;
        }
        status = ctl::ControllerStatus{};
        if (last_status) xdds::from_msg(*last_status, status);
      }
      exo::apps::from_msg(tm, truth, applied);
      recorder.record(truth, applied, controlled ? &status : nullptr);
      if (controlled && last_status) drives.write(tm.header().sim_time_s(), *last_status);
      ++recorded;
      truths.pop_front();
    }
  };

  // every sample the readers hold: to the pairing queues, the timing logs and the MCAP file
  auto take_all = [&] {
    while (truth_reader.take(t_msg)) {
      truths.push_back(t_msg);
      if (mcap) mcap->truth(t_msg);
    }
    while (status_reader.take(s_msg)) {
      statuses.push_back(s_msg);
      if (mcap) mcap->status(s_msg);
    }
    while (sim_timing_reader.take(timing_msg)) {
      if (mcap) mcap->sim_timing(timing_msg);
      // a simulator pacing on the wall clock (lockstep publishes its timing once, at the end)
      if (!realtime && timing_msg.period_us() > 0.0) {
        realtime = true;
        std::fprintf(stderr,
                     "exo_record: the simulator runs in real time: pairing as --realtime\n");
      }
      sim_timing.write(timing_msg);
    }
    while (ctl_timing_reader.take(timing_msg)) {
      ctl_timing.write(timing_msg);
      if (mcap) mcap->ctl_timing(timing_msg);
    }
  };
  const auto started = std::chrono::steady_clock::now();
  std::optional<std::chrono::steady_clock::time_point> first, sim_left;
  while (!g_stop) {
    // polled, not woken per sample: in lockstep the recorder must cost the loop as little CPU as
    // it can (both readers keep every sample until taken)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    take_all();
    if (!first && !truths.empty()) first = std::chrono::steady_clock::now();
    pair(false);
    const auto now = std::chrono::steady_clock::now();
    if (!first && truth_reader.matched() == 0 &&
        now - started > std::chrono::duration<double>(wait_s)) {
      std::fprintf(stderr, "exo_record: no simulator on DDS domain %d after %.0f s\n", domain,
                   wait_s);
      return 3;
    }
    if (first && truth_reader.matched() == 0) {
      // the simulator has left: its samples are all here; the controller's last status follows
      if (!sim_left) sim_left = now;
      if (status_reader.matched() == 0 || !controlled || now - *sim_left > std::chrono::seconds(5))
        break;
    }
    if (isatty(2) && recorded % 1000 == 0 && recorded > 0)
      std::fprintf(stderr, "\rexo_record: %.0f s recorded", truth.time_s);
  }
  take_all();
  if (mcap) mcap->close();
  pair(true);
  if (isatty(2)) std::fprintf(stderr, "\r");
  if (recorded == 0) {
    std::fprintf(stderr, "exo_record: nothing recorded\n");
    return 3;
  }
  if (without_status > 0)
    std::fprintf(stderr, "exo_record: %llu of %llu ticks logged with an earlier status\n",
                 static_cast<unsigned long long>(without_status),
                 static_cast<unsigned long long>(recorded));
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - first.value_or(started))
          .count();
  const exo::apps::RunOutcome outcome = recorder.finish(wall);
  std::fputs(outcome.report.c_str(), stdout);
  return outcome.passed ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  std::optional<exo::apps::Scenario> sc;
  std::string out;
  int domain = 0;
  bool realtime = false;
  double wait_s = 60.0;
  std::string mcap;
  return exo::apps::process_main(
      "exo_record", kUsage, argc, argv,
      [&] {
        const exo::apps::Args a(argc, argv, {"--realtime"},
                                {"--scenario", "--out", "--domain", "--wait-s", "--mcap"});
        mcap = a.get("--mcap").value_or("");
        if (!a.get("--scenario") || !a.get("--out"))
          throw exo::apps::UsageError("--scenario FILE and --out DIR are required");
        out = *a.get("--out");
        domain =
            xdds::resolve_domain(static_cast<int>(a.integer("--domain", -1, 0, xdds::kMaxDomain)));
        realtime = a.flag("--realtime");
        wait_s = a.number("--wait-s", 60.0, 0.0, 3600.0);
        sc = exo::apps::load_scenario(*a.get("--scenario"));
      },
      [&] { return run(*sc, out, domain, realtime, wait_s, mcap); });
}
