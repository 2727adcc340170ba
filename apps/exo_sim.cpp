// exo_sim: the physics and the virtual human of a scenario as a process on DDS. Publishes the
// exoskeleton's sensors (exo/sensors) and the ground truth (sim/truth) of every tick (and in
// batches of 25 ticks on sim/truth_log, for exo_record) and the bodies' poses (sim/poses) at 100
// Hz; applies the commands of exo/command and the pushes of sim/perturbation.
//   lockstep (default): tick k is published and the command of tick k awaited; the same run as
//     exo_scenario's in-process loop, bit for bit, at whatever speed the two processes reach.
//   real time: 1 kHz on the wall clock; the newest command is applied, a command older than one
//     already applied is dropped, and after 3 ticks without a fresh one the torque is zero.
// Exit 0 when the run ended, 2 on bad input, 3 when a peer failed (no controller, too many
// missed commands).
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <optional>
#include <string>

#include "cli.hpp"
#include "exo/dds/convert.hpp"
#include "exo/dds/log_batch.hpp"
#include "exo/dds/loop.hpp"
#include "exo/dds/participant.hpp"
#include "exo/sim/simulator.hpp"
#include "exo_msgsPubSubTypes.h"
#include "recorder.hpp"
#include "scenario.hpp"
#include "truth_msg.hpp"

namespace {

namespace sim = exo::sim;
namespace msg = exo::msg;
namespace xdds = exo::dds;
using exo::apps::ExoMode;

using exo::apps::g_stop;

constexpr const char* kUsage =
    "usage: exo_sim --scenario FILE [--lockstep | --realtime] [options]\n"
    "  The simulator of a scenario (exo and virtual human) on DDS: publishes exo/sensors and\n"
    "  sim/truth each tick (for exo_record also in batches of 25 ticks on sim/truth_log) and\n"
    "  sim/poses at 100 Hz, applies exo/command and the pushes of sim/perturbation.\n"
    "  --lockstep             tick k waits for the command of tick k (default): the run of\n"
    "                         exo_scenario, bit for bit\n"
    "  --realtime             1 kHz on the wall clock; zero torque after 3 ticks without a\n"
    "                         fresh command; also publishes sim/timing each tick\n"
    "  --domain D             DDS domain (default: EXO_DDS_DOMAIN, else 0)\n"
    "  --secure KEYSTORE      DDS-Security (default: EXO_DDS_KEYSTORE; docs/security.md)\n"
    "  --duration-s S         simulated time (default: the scenario's; 0 in real time: until\n"
    "                         Ctrl-C)\n"
    "  --command-timeout-ms T lockstep: how long to wait for a command (default 2000)\n"
    "  --max-missed N         lockstep: stop after N commands missed (default 10)\n"
    "  --wait-s S             how long to wait for the controller (and the recorder) to appear\n"
    "                         (default 30)\n"
    "  --wait-recorder        do not start before a recorder (exo_record) listens\n"
    "  --wait-controller      real time: do not start before a controller listens\n"
    "  --rt-priority P        real time: the loop thread under SCHED_FIFO at priority P,\n"
    "                         the DDS receive threads at P - 1, DDS's other threads at\n"
    "                         nice -10, memory locked (needs root or CAP_SYS_NICE)\n"
    "  --progress             print the simulated time every second (default: when a terminal)\n"
    "  --dds-deadline         real time: a 3 ms DDS deadline QoS on sensors and commands too\n"
    "                         (give it to exo_controller as well); its misses are reported\n"
    "Exit 0 when the run ended, 2 on bad input, 3 when a peer failed.\n";

struct Options {
  long rt_priority = 0;  // SCHED_FIFO priority of the loop (0: the normal scheduler)
  std::string scenario;
  bool realtime = false;
  int domain = 0;
  std::optional<double> duration_s;
  double command_timeout_s = 2.0;
  long max_missed = 10;
  double wait_s = 30.0;
  bool wait_recorder = false;
  bool wait_controller = false;
  bool progress = false;
  bool dds_deadline = false;
};

Options parse(int argc, char** argv) {
  const exo::apps::Args a(argc, argv,
                          {"--lockstep", "--realtime", "--wait-recorder", "--wait-controller",
                           "--progress", "--dds-deadline"},
                          {"--scenario", "--domain", "--secure", "--duration-s",
                           "--command-timeout-ms", "--max-missed", "--wait-s", "--rt-priority"});
  Options o;
  o.rt_priority = a.integer("--rt-priority", 0, 0, 99);
  if (!a.get("--scenario")) throw exo::apps::UsageError("--scenario FILE is required");
  o.scenario = *a.get("--scenario");
  if (a.flag("--lockstep") && a.flag("--realtime"))
    throw exo::apps::UsageError("--lockstep and --realtime: choose one");
  o.realtime = a.flag("--realtime");
  o.domain = xdds::resolve_domain(static_cast<int>(a.integer("--domain", -1, 0, xdds::kMaxDomain)));
  exo::apps::apply_security(a, "sim");
  if (a.get("--duration-s")) o.duration_s = a.number("--duration-s", 0.0, 0.0, 1e6);
  o.command_timeout_s = a.number("--command-timeout-ms", 2000.0, 1.0, 600000.0) * 1e-3;
  o.max_missed = a.integer("--max-missed", 10, 1, 1000000);
  o.wait_s = a.number("--wait-s", 30.0, 0.0, 3600.0);
  o.wait_recorder = a.flag("--wait-recorder");
  o.wait_controller = a.flag("--wait-controller");
  o.progress = a.flag("--progress") || isatty(2) != 0;
  o.dds_deadline = a.flag("--dds-deadline");
  if (o.dds_deadline && !o.realtime)
    throw exo::apps::UsageError("--dds-deadline is for --realtime");
  if (o.duration_s && *o.duration_s == 0.0 && !o.realtime)
    throw exo::apps::UsageError("--duration-s 0 (until Ctrl-C) is for --realtime only");
  return o;
}

/// The processes of one loop on DDS, seen from the simulator.
struct Link {
  Link(int domain, bool realtime, xdds::Timing cyclic)
      : participant(domain),
        sensors(participant, xdds::kSensorsTopic, cyclic),
        truth(participant, xdds::kTruthTopic, xdds::kWatchedTiming),
        truth_log(participant, xdds::kTruthLogTopic,
                  realtime ? xdds::Timing::kLogBatchRealtime : xdds::Timing::kLogBatchLockstep),
        timing(participant, xdds::kSimTimingTopic,
               realtime ? xdds::Timing::kRecordRealtime : xdds::Timing::kRecordLockstep),
        poses(participant, xdds::kPosesTopic,
              realtime ? xdds::Timing::kRecordRealtime : xdds::Timing::kRecordLockstep),
        commands(participant, xdds::kCommandTopic, cyclic),
        pushes(participant, xdds::kPushTopic, xdds::Timing::kEvent) {}

  xdds::Participant participant;
  xdds::Writer<msg::SensorFrame, msg::SensorFramePubSubType> sensors;
  xdds::Writer<msg::SimTruth, msg::SimTruthPubSubType> truth;  ///< each tick, for watchers
  /// the same in batches, for exo_record
  xdds::BatchWriter<msg::SimTruthBatch, msg::SimTruth, msg::SimTruthBatchPubSubType> truth_log;
  xdds::Writer<msg::LoopTiming, msg::LoopTimingPubSubType> timing;
  xdds::Writer<msg::BodyPoses, msg::BodyPosesPubSubType> poses;
  xdds::Reader<msg::MotorCommand, msg::MotorCommandPubSubType> commands;
  xdds::Reader<msg::PushRequest, msg::PushRequestPubSubType> pushes;
};

/// Polls until cond() holds or the wait runs out (or Ctrl-C); true when it holds.
template <class Cond>
bool wait_for(double seconds, Cond cond) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!cond()) {
    if (g_stop || std::chrono::steady_clock::now() >= end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

class SimProcess {
 public:
  SimProcess(const Options& o, const exo::apps::Scenario& sc)
      : o_(o),
        sc_(sc),
        simulator_(sc.sim),
        link_(o.domain, o.realtime,
              !o.realtime      ? xdds::Timing::kLockstep
              : o.dds_deadline ? xdds::Timing::kRealtimeDeadline
                               : xdds::Timing::kRealtime) {
    for (const auto& p : sc.pushes) (void)simulator_.add_push(p);
    dt_ = 1.0 / sc.sim.control_rate_hz;
    const double duration = o.duration_s.value_or(sc.duration_s);
    ticks_ = duration > 0.0 ? std::lround(duration / dt_) : -1;
    pose_every_ = exo::apps::pose_every(sc.sim.control_rate_hz);
    simulator_.poses(poses_);  // sized here, so that the loop allocates nothing for them
    exo::apps::to_msg(poses_, header_, poses_msg_);
  }

  int run() {
    const bool need_controller = !o_.realtime ? sc_.mode != ExoMode::kNone : o_.wait_controller;
    if (need_controller && !wait_for(o_.wait_s, [&] {
          return link_.commands.matched() > 0 && link_.sensors.matched() > 0;
        })) {
      if (g_stop) return 0;
      std::fprintf(stderr,
                   "exo_sim: no controller on DDS domain %d after %.0f s (start exo_controller "
                   "--hardware dds with the same --domain)\n",
                   o_.domain, o_.wait_s);
      return 3;
    }
    if (o_.wait_recorder && !wait_for(o_.wait_s, [&] {
          // exo_record (the batches) or a watcher standing in for one (exo_monitor --csv)
          return link_.truth_log.matched() > 0 || link_.truth.matched() > 0;
        })) {
      if (g_stop) return 0;
      std::fprintf(stderr,
                   "exo_sim: no recorder on DDS domain %d after %.0f s (start exo_record)\n",
                   o_.domain, o_.wait_s);
      return 3;
    }
    std::fprintf(stderr, "exo_sim: %s, %s, DDS domain %d, %s\n", sc_.name.c_str(),
                 o_.realtime ? "real time" : "lockstep", o_.domain,
                 ticks_ < 0 ? "until Ctrl-C"
                            : (std::to_string(static_cast<double>(ticks_) * dt_) + " s").c_str());
    const auto wall0 = std::chrono::steady_clock::now();
    const int rc = o_.realtime ? run_realtime() : run_lockstep();
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    xdds::LoopFigures end;  // the last sample: the counts, no period (lockstep: its only one)
    end.overruns = pacer_overruns_;
    publish_timing(end);
    // nothing in flight is lost: the recorder acknowledges every sample before we leave
    if (!link_.truth_log.drain(std::chrono::seconds(10)) && link_.truth_log.matched() > 0)
      std::fprintf(stderr, "exo_sim: the recorder did not acknowledge the last of sim/truth_log\n");
    if (link_.truth_log.refused() > 0)
      std::fprintf(stderr, "exo_sim: DDS refused %llu batches of sim/truth_log\n",
                   static_cast<unsigned long long>(link_.truth_log.refused()));
    (void)link_.timing.wait_acknowledged(std::chrono::seconds(2));
    (void)link_.poses.wait_acknowledged(std::chrono::seconds(2));
    if (o_.progress) std::fprintf(stderr, "\n");
    const std::uint64_t invalid = gate_.invalid() + malformed_;
    std::fprintf(
        stderr,
        "exo_sim: %llu ticks, %.2f s simulated in %.2f s (%.1fx real time); commands: "
        "%llu applied, %llu missed, %llu stale, %llu lost, %llu invalid; frames sent "
        "again %llu; watchdog trips %llu\n",
        static_cast<unsigned long long>(tick_), simulator_.time_s(), wall,
        simulator_.time_s() / wall, static_cast<unsigned long long>(gate_.fresh()),
        static_cast<unsigned long long>(missed_), static_cast<unsigned long long>(gate_.stale()),
        static_cast<unsigned long long>(gate_.lost()), static_cast<unsigned long long>(invalid),
        static_cast<unsigned long long>(resent_), static_cast<unsigned long long>(watchdog_trips_));
    if (o_.dds_deadline)
      std::fprintf(stderr, "exo_sim: DDS deadline (3 ms) missed %d times on exo/command\n",
                   link_.commands.deadline_missed());
    return rc;
  }

 private:
  // one tick of physics with the command of the previous one; publishes its sensors and truth
  void step_and_publish() {
    simulator_.step(command_, sensors_, truth_);
    tick_ = sensors_.tick;
    exo::apps::to_msg(sensors_, sensors_msg_);
    publish_.timed([&] { (void)link_.sensors.write(sensors_msg_); });
    header_.tick(sensors_.tick);
    header_.sim_time_s(sensors_.time_s);
    header_.publish_time_ns(xdds::steady_now_ns());
    exo::apps::to_msg(truth_, command_, header_, truth_msg_);
    publish_.timed([&] {
      (void)link_.truth.write(truth_msg_);
      link_.truth_log.add(truth_msg_);
    });
    if (sensors_.tick % pose_every_ == 0) {
      simulator_.poses(poses_);
      exo::apps::to_msg(poses_, header_, poses_msg_);
      publish_.timed([&] { (void)link_.poses.write(poses_msg_); });
    }
    if (o_.progress && sensors_.tick % static_cast<std::uint64_t>(sc_.sim.control_rate_hz) == 0) {
      std::fprintf(stderr, "\rexo_sim: %.0f s simulated", truth_.time_s);
    }
  }

  // a command taken from the topic: applied if it is the newest and well-formed
  bool admit(const msg::MotorCommand& m, std::uint64_t newest_allowed) {
    if (gate_.admit(m.header().tick(), newest_allowed) != xdds::Admission::kFresh) return false;
    if (!exo::apps::from_msg(m, command_)) {
      ++malformed_;
      return true;  // fresh but malformed: zero torque this tick (from_msg zeroed it)
    }
    return true;
  }

  void take_pushes() {
    while (link_.pushes.take(push_msg_)) {
      sim::Push p;
      p.start_s = simulator_.time_s() + push_msg_.delay_s();
      p.duration_s = push_msg_.duration_s();
      p.force_n = push_msg_.force_n();
      p.direction_deg = push_msg_.direction_deg();
      p.height_m = push_msg_.height_m();
      p.profile = push_msg_.profile() == msg::PUSH_STEP   ? sim::PushProfile::kStep
                  : push_msg_.profile() == msg::PUSH_RAMP ? sim::PushProfile::kRamp
                                                          : sim::PushProfile::kHalfSine;
      const bool ok = std::isfinite(p.start_s) && p.duration_s > 0.0 && p.duration_s <= 10.0 &&
                      std::isfinite(p.force_n) && std::abs(p.force_n) <= 5000.0 &&
                      std::isfinite(p.direction_deg) && std::isfinite(p.height_m) &&
                      std::abs(p.height_m) <= 1.5 && push_msg_.delay_s() >= 0.0;
      if (!ok) {
        std::fprintf(stderr, "\nexo_sim: push %llu refused: a value out of range\n",
                     static_cast<unsigned long long>(push_msg_.id()));
      } else if (!simulator_.add_push(p)) {
        std::fprintf(stderr, "\nexo_sim: push %llu refused: %zu pushes already held\n",
                     static_cast<unsigned long long>(push_msg_.id()), sim::Simulator::kMaxPushes);
      } else {
        std::fprintf(stderr,
                     "\nexo_sim: push %llu: %.0f N at %.0f deg for %.3f s from t = %.3f s\n",
                     static_cast<unsigned long long>(push_msg_.id()), p.force_n, p.direction_deg,
                     p.duration_s, p.start_s);
      }
    }
  }

  void publish_timing(const xdds::LoopFigures& loop) {
    xdds::to_msg(loop, gate_, missed_, malformed_, watchdog_, watchdog_trips_, header_,
                 timing_msg_);
    (void)link_.timing.write(timing_msg_);
  }

  int run_lockstep() {
    const bool controlled = sc_.mode != ExoMode::kNone;
    const auto timeout = std::chrono::duration<double>(o_.command_timeout_s);
    for (long k = 0; k < ticks_ && !end_.done() && !g_stop; ++k) {
      take_pushes();
      step_and_publish();
      (void)end_.update(truth_);
      if (!controlled) continue;
      // the command of this tick; older ones (answers that came after their timeout) are dropped
      const auto t0 = std::chrono::steady_clock::now();
      const auto deadline =
          t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(timeout);
      auto resend_at = t0 + kResendAfter;
      bool got = false;
      while (!got) {
        while (!got && link_.commands.take(command_msg_)) got = admit(command_msg_, tick_);
        if (got) break;
        // the answer takes some tens of microseconds: polling that long saves the wake-up of a
        // blocking wait, which costs as much again on these machines
        const auto now = std::chrono::steady_clock::now();
        if (now - t0 < kSpin) continue;
        if (now >= deadline || g_stop) break;
        // sensors and commands go best-effort: a frame not answered in time is sent again (the
        // controller answers a repeated frame with the command it has already computed)
        if (now >= resend_at) {
          (void)link_.sensors.write(sensors_msg_);
          ++resent_;
          resend_at = now + kResendAfter;
        }
        (void)link_.commands.wait(std::chrono::duration_cast<std::chrono::nanoseconds>(
            std::min(deadline, resend_at) - now));
      }
      if (got) continue;
      if (g_stop) break;
      ++missed_;
      command_ = sim::ExoCommand{};  // zero torque for the next tick
      std::fprintf(stderr, "\nexo_sim: no command for tick %llu within %.0f ms (%llu missed)\n",
                   static_cast<unsigned long long>(tick_), o_.command_timeout_s * 1e3,
                   static_cast<unsigned long long>(missed_));
      if (static_cast<long>(missed_) >= o_.max_missed) {
        std::fprintf(stderr,
                     "exo_sim: stopping: %llu commands missed, the limit of --max-missed (%ld); "
                     "is exo_controller running on DDS domain %d?\n",
                     static_cast<unsigned long long>(missed_), o_.max_missed, o_.domain);
        return 3;
      }
      if (link_.commands.matched() == 0) {
        std::fprintf(stderr, "exo_sim: stopping: the controller has left DDS domain %d\n",
                     o_.domain);
        return 3;
      }
    }
    return 0;
  }

  int run_realtime() {
    xdds::Pacer pacer(sc_.sim.control_rate_hz);
    int since_fresh = 0;
    for (long k = 0; (ticks_ < 0 || k < ticks_) && !g_stop; ++k) {
      pacer.wait_next();
      take_pushes();
      // the newest command that answers a frame already sent
      bool fresh = false;
      while (link_.commands.take(command_msg_)) fresh = admit(command_msg_, tick_) || fresh;
      if (fresh) {
        since_fresh = 0;
        watchdog_ = false;
      } else if (gate_.fresh() > 0 && ++since_fresh >= xdds::kWatchdogTicks) {
        if (!watchdog_) {
          ++watchdog_trips_;
          std::fprintf(stderr,
                       "\nexo_sim: no fresh command for %d ticks at t = %.3f s: zero torque\n",
                       xdds::kWatchdogTicks, simulator_.time_s());
        }
        watchdog_ = true;
        command_ = sim::ExoCommand{};
      }
      if (!fresh && gate_.fresh() > 0) ++missed_;
      step_and_publish();
      pacer.work_done();
      xdds::LoopFigures figures = pacer.figures();
      figures.publish_us = publish_.take_us();
      publish_timing(figures);
    }
    pacer_overruns_ = pacer.overruns();
    return 0;
  }

  static constexpr std::chrono::microseconds kSpin{150};
  static constexpr std::chrono::milliseconds kResendAfter{20};

  Options o_;
  exo::apps::Scenario sc_;
  sim::Simulator simulator_;
  Link link_;
  double dt_ = 1e-3;
  long ticks_ = 0;
  exo::apps::RunEnd end_;
  xdds::SequenceGate gate_;
  std::uint64_t tick_ = 0;
  std::uint64_t missed_ = 0;
  std::uint64_t malformed_ = 0;
  std::uint64_t resent_ = 0;  // lockstep: sensor frames sent again
  std::uint64_t watchdog_trips_ = 0;
  xdds::PublishTimer publish_;  // this tick's DDS writes (sensors, truth)
  std::uint64_t pacer_overruns_ = 0;
  bool watchdog_ = false;

  sim::ExoCommand command_;
  sim::ExoSensors sensors_;
  sim::Truth truth_;
  msg::TickHeader header_;
  msg::SensorFrame sensors_msg_;
  msg::SimTruth truth_msg_;
  msg::MotorCommand command_msg_;
  msg::PushRequest push_msg_;
  msg::LoopTiming timing_msg_;
  std::uint64_t pose_every_ = 10;
  sim::BodyPoses poses_;
  msg::BodyPoses poses_msg_;
};

}  // namespace

int main(int argc, char** argv) {
  Options o;
  std::optional<exo::apps::Scenario> sc;
  return exo::apps::process_main(
      "exo_sim", kUsage, argc, argv,
      [&] {
        o = parse(argc, argv);
        sc = exo::apps::load_scenario(o.scenario);
      },
      [&] {
        if (!exo::apps::apply_loop_rt("exo_sim", o.rt_priority, true)) return 2;
        SimProcess p(o, *sc);
        if (!exo::apps::apply_loop_rt("exo_sim", o.rt_priority, false)) return 2;
        return p.run();
      });
}
