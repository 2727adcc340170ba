// exo_record: the logs and the summary of a run on DDS, the same files exo_scenario writes (one
// report script reads both). Takes sim/truth and exo/status in their batches of 25 ticks
// (sim/truth_log, exo/status_log: one DDS sample per 25 ticks costs the loop far less than 25),
// pairs them by tick and records them
// with exo::apps::Recorder, and the bodies' poses of sim/poses into poses.csv; the loop timing of
// both processes (sim/timing, exo/timing) goes to timing_sim.csv and timing_controller.csv. Ends
// when the simulator leaves (or on Ctrl-C), and still writes the summary when the run failed. Exit
// 0 when the scenario's criteria hold, 1 when they do not, 2 on bad input, 3 when no simulator
// came.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <tuple>
#include <type_traits>

#include "cli.hpp"
#include "exo/dds/participant.hpp"
#include "exo/monitor/recording.hpp"
#include "exo_idl_text.hpp"
#include "exo_msgsPubSubTypes.h"
#include "run_log.hpp"
#include "scenario.hpp"

namespace {

namespace msg = exo::msg;
namespace xdds = exo::dds;
using exo::apps::ExoMode;

using exo::apps::g_stop;

constexpr const char* kUsage =
    "usage: exo_record --scenario FILE --out DIR [--domain D] [--secure KEYSTORE] [--realtime]\n"
    "  Records a run on DDS into DIR: the CSV logs and summary.json of exo_scenario (the\n"
    "  bodies' poses of sim/poses in poses.csv), and the loop timing of both processes\n"
    "  (timing_sim.csv, timing_controller.csv). Ends when the simulator leaves, or on Ctrl-C.\n"
    "  --realtime   the run is in real time: a truth sample whose status has not come within\n"
    "               70 ticks is logged with the newest status before it (also chosen by itself\n"
    "               once the simulator's timing shows it pacing on the wall clock)\n"
    "  --wait-s S   how long to wait for the controller (a scenario with one) and the\n"
    "               simulator (default 60); the simulator's --wait-recorder is let go only once\n"
    "               the controller is matched too, so no status of the first ticks is lost\n"
    "  --domain D   DDS domain (default: EXO_DDS_DOMAIN, else 0)\n"
    "  --secure KEYSTORE  DDS-Security (default: EXO_DDS_KEYSTORE; docs/security.md)\n"
    "  --mcap FILE  also record every sample of sim/truth, exo/status, sim/timing, exo/timing\n"
    "               and sim/poses to an MCAP file (CDR bytes, the IDL text as omgidl schema;\n"
    "               chunked, so a killed recorder leaves a file readable up to its last chunk;\n"
    "               exo_monitor --replay FILE replays it in 3D)\n"
    "Exit 0 when the scenario's criteria hold, 1 when they do not, 2 on bad input, 3 when no\n"
    "simulator came.\n";

// the IDL sizes the batches' arrays by hand (fastddsgen cannot by its constant)
static_assert(
    std::tuple_size_v<std::remove_reference_t<decltype(msg::SimTruthBatch{}.samples())>> ==
        msg::LOG_BATCH_TICKS &&
    std::tuple_size_v<std::remove_reference_t<decltype(msg::ControllerStatusBatch{}.samples())>> ==
        msg::LOG_BATCH_TICKS);

int run(const exo::apps::Scenario& sc, const std::filesystem::path& out, int domain, bool realtime,
        double wait_s, const std::string& mcap_path) {
  using exo::monitor::Topic;
  std::optional<exo::monitor::TopicMcap> mcap;
  exo::monitor::CdrSerializer cdr;
  if (!mcap_path.empty()) {
    const Topic topics[] = {Topic::kTruth, Topic::kStatus, Topic::kSimTiming,
                            Topic::kControllerTiming, Topic::kPoses};
    mcap.emplace(mcap_path, exo::apps::kIdlText, topics);
  }
  exo::apps::RunLog log("exo_record", sc, out, realtime);

  const bool controlled = sc.mode != ExoMode::kNone;
  xdds::Participant participant(domain, xdds::default_qos_path(), xdds::Transport::kRecorder);
  xdds::Reader<msg::ControllerStatusBatch, msg::ControllerStatusBatchPubSubType> status_reader(
      participant, xdds::kStatusLogTopic, xdds::Timing::kLogBatchLockstep);
  xdds::Reader<msg::LoopTiming, msg::LoopTimingPubSubType> ctl_timing_reader(
      participant, xdds::kControllerTimingTopic, xdds::Timing::kRecordLockstep);
  std::fprintf(stderr, "exo_record: %s on DDS domain %d into %s\n", sc.name.c_str(), domain,
               out.c_str());
  // the simulator (with --wait-recorder) starts once it has matched this recorder's truth reader,
  // so that reader comes last: once the controller's writers are matched too, no status of the
  // run's first ticks can be lost (a secure join can take 1 s, docs/security.md)
  if (controlled &&
      !xdds::wait_matched(std::chrono::milliseconds(static_cast<long>(1000.0 * wait_s)),
                          status_reader, ctl_timing_reader)) {
    std::fprintf(stderr, "exo_record: no controller on DDS domain %d after %.0f s\n", domain,
                 wait_s);
    return 3;
  }
  xdds::Reader<msg::LoopTiming, msg::LoopTimingPubSubType> sim_timing_reader(
      participant, xdds::kSimTimingTopic, xdds::Timing::kRecordLockstep);
  xdds::Reader<msg::BodyPoses, msg::BodyPosesPubSubType> poses_reader(
      participant, xdds::kPosesTopic, xdds::Timing::kRecordLockstep);
  xdds::Reader<msg::SimTruthBatch, msg::SimTruthBatchPubSubType> truth_reader(
      participant, xdds::kTruthLogTopic, xdds::Timing::kLogBatchLockstep);

  // the batches are large (25 samples): on the heap, once
  const auto t_batch = std::make_unique<msg::SimTruthBatch>();
  const auto s_batch = std::make_unique<msg::ControllerStatusBatch>();
  msg::LoopTiming timing_msg;
  msg::BodyPoses poses_msg;

  // every sample the readers hold: to the run's logs and the MCAP file (its CDR bytes as on the
  // wire, log time the wall clock at take)
  auto take_all = [&] {
    while (truth_reader.take(*t_batch)) {
      for (std::size_t i = 0; i < std::min<std::size_t>(t_batch->count(), msg::LOG_BATCH_TICKS);
           ++i) {
        msg::SimTruth& t = t_batch->samples()[i];
        log.truth(t);
        if (mcap) mcap->write(Topic::kTruth, cdr(t), exo::monitor::wall_ns());
      }
    }
    while (status_reader.take(*s_batch)) {
      for (std::size_t i = 0; i < std::min<std::size_t>(s_batch->count(), msg::LOG_BATCH_TICKS);
           ++i) {
        msg::ControllerStatus& st = s_batch->samples()[i];
        log.status(st);
        if (mcap) mcap->write(Topic::kStatus, cdr(st), exo::monitor::wall_ns());
      }
    }
    while (sim_timing_reader.take(timing_msg)) {
      if (mcap) mcap->write(Topic::kSimTiming, cdr(timing_msg), exo::monitor::wall_ns());
      log.sim_timing(timing_msg);
    }
    while (poses_reader.take(poses_msg)) {
      log.poses(poses_msg);
      if (mcap) mcap->write(Topic::kPoses, cdr(poses_msg), exo::monitor::wall_ns());
    }
    while (ctl_timing_reader.take(timing_msg)) {
      log.controller_timing(timing_msg);
      if (mcap) mcap->write(Topic::kControllerTiming, cdr(timing_msg), exo::monitor::wall_ns());
    }
  };
  const auto started = std::chrono::steady_clock::now();
  std::optional<std::chrono::steady_clock::time_point> first, sim_left;
  std::uint64_t shown = 0;
  while (!g_stop) {
    // polled, not woken per sample: in lockstep the recorder must cost the loop as little CPU as
    // it can (both readers keep every sample until taken)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    take_all();
    if (!first && log.has_truth()) first = std::chrono::steady_clock::now();
    log.pair(false);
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
    if (isatty(2) && log.recorded() / 1000 != shown) {
      shown = log.recorded() / 1000;
      std::fprintf(stderr, "\rexo_record: %.0f s recorded", log.time_s());
    }
  }
  take_all();
  if (mcap) {
    mcap->close();
    std::fprintf(stderr, "exo_record: %llu samples in %u chunks to MCAP\n",
                 static_cast<unsigned long long>(mcap->messages()), mcap->chunks());
  }
  if (isatty(2)) std::fprintf(stderr, "\r");
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - first.value_or(started))
          .count();
  log.pair(true);
  if (log.recorded() == 0) {
    std::fprintf(stderr, "exo_record: nothing recorded\n");
    return 3;
  }
  if (log.without_status() > 0)
    std::fprintf(stderr, "exo_record: %llu of %llu ticks logged with an earlier status\n",
                 static_cast<unsigned long long>(log.without_status()),
                 static_cast<unsigned long long>(log.recorded()));
  const exo::apps::RunOutcome outcome = log.finish(wall);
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
        const exo::apps::Args a(
            argc, argv, {"--realtime"},
            {"--scenario", "--out", "--domain", "--secure", "--wait-s", "--mcap"});
        mcap = a.get("--mcap").value_or("");
        if (!a.get("--scenario") || !a.get("--out"))
          throw exo::apps::UsageError("--scenario FILE and --out DIR are required");
        out = *a.get("--out");
        domain =
            xdds::resolve_domain(static_cast<int>(a.integer("--domain", -1, 0, xdds::kMaxDomain)));
        exo::apps::apply_security(a, "record");
        realtime = a.flag("--realtime");
        wait_s = a.number("--wait-s", 60.0, 0.0, 3600.0);
        sc = exo::apps::load_scenario(*a.get("--scenario"));
      },
      [&] { return run(*sc, out, domain, realtime, wait_s, mcap); });
}
