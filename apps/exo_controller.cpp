// exo_controller: the ExoRecovery controller as a process, behind a hardware back-end.
//   --hardware dds: the exoskeleton is exo_sim on DDS (exo/sensors in, exo/command and exo/status
//   out, exo/status also in batches of 25 ticks on exo/status_log for exo_record). Lockstep
//   (default): each sensor frame is answered, in order; the process ends when the simulator leaves.
//   Real time: 1 kHz on the wall clock with the newest frame; after 3 ticks without a fresh one
//   every joint is switched off and the status says so, and when frames come back the controller
//   starts over from the measured state (calibration) with its torque ramped in, so a restarted
//   controller or simulator causes no torque jump.
//   --hardware can | mixed (real time): the joints of a joint map are CiA 402 drives over CAN
//   (can_backend.hpp); the rest of the exoskeleton, the IMU and the foot loads stay on DDS.
// Exit 0 when the run ended, 2 on bad input, 3 when the simulator never came or a bus failed.
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <optional>
#include <random>
#include <string>

#include "can_backend.hpp"
#include "cli.hpp"
#include "exo/controller/controller.hpp"
#include "exo/dds/convert.hpp"
#include "exo/dds/log_batch.hpp"
#include "exo/dds/loop.hpp"
#include "exo/dds/participant.hpp"
#include "exo_msgsPubSubTypes.h"
#include "scenario.hpp"

namespace {

namespace ctl = exo::controller;
namespace msg = exo::msg;
namespace xdds = exo::dds;
using exo::apps::ExoMode;

using exo::apps::g_stop;

constexpr const char* kUsage =
    "usage: exo_controller --hardware dds|can|mixed [--joints FILE] [--scenario FILE | --config "
    "FILE]\n"
    "                      [options]\n"
    "  The ExoRecovery controller behind a hardware back-end.\n"
    "  --hardware dds         the exoskeleton is exo_sim on DDS\n"
    "  --hardware mixed       the joints of --joints are CiA 402 drives over CAN, the others\n"
    "                         simulated; joint positions from the simulator, which applies the\n"
    "                         torque each drive measured (bench HIL; needs --realtime)\n"
    "  --hardware can         every joint is a CAN drive (positions, velocities, torques from\n"
    "                         the drives); IMU and foot loads from exo/sensors (--realtime)\n"
    "  --joints FILE          the joint map: buses, node ids, gear ratios, torque constants,\n"
    "                         rated torques, limits (models/hil/*.yaml); refused when a bus\n"
    "                         would be loaded above its limit (80 %)\n"
    "  --can-log FILE         write every CAN frame in candump log format\n"
    "  --scenario FILE        take the mode, weight preset and CoM model of a scenario\n"
    "  --config FILE          controller configuration (default: models/controller.yaml)\n"
    "  --preset w1|w2|w3      weight preset (default w1; with --config)\n"
    "  --controller NAME      the configuration's preset: default, or paper (the controller\n"
    "                         as published); with --config\n"
    "  --mode assist|zero_torque  (default assist; with --config)\n"
    "  --lockstep             answer every sensor frame in order (default)\n"
    "  --realtime             1 kHz in real time: each tick on the arrival of a sensor frame\n"
    "                         (at most 1.5 ms after the last: a frame that does not come is a\n"
    "                         tick without one); joints off after 3 ticks without a fresh\n"
    "                         sensor frame; publishes exo/timing each tick\n"
    "  --free-running         real time: tick on this process's own 1 kHz clock instead (out\n"
    "                         of phase with the simulator's: some ticks see no fresh frame)\n"
    "  --domain D             DDS domain (default: EXO_DDS_DOMAIN, else 0)\n"
    "  --secure KEYSTORE      DDS-Security (default: EXO_DDS_KEYSTORE; docs/security.md)\n"
    "  --wait-s S             lockstep: how long to wait for the simulator (default 60)\n"
    "  --rt-priority P        real time: the loop thread under SCHED_FIFO at priority P,\n"
    "                         the DDS receive threads at P - 1, DDS's other threads at\n"
    "                         nice -10, memory locked (needs root or CAP_SYS_NICE)\n"
    "  --dds-deadline         real time: a 3 ms DDS deadline QoS on sensors and commands too\n"
    "                         (give it to exo_sim as well); its misses are reported\n"
    "  --exit-with-sim        real time: stop when the simulator leaves (default: wait for\n"
    "                         the next one)\n"
    "  test tool, for the sequence checks of exo_sim (real time):\n"
    "  --test-drop-share P    drop this share of the commands before they are sent\n"
    "  --test-delay-share P   send this share of the commands three ticks late (out of order)\n"
    "  --test-seed N          seed of both (default 1)\n"
    "A faulted drive stays at zero torque until reset: kill -USR1 <pid> resets the faulted ones.\n"
    "Exit 0 when the run ended, 2 on bad input, 3 when the simulator never came or a bus failed.\n";

struct Options {
  long rt_priority = 0;  // SCHED_FIFO priority of the loop (0: the normal scheduler)
  ctl::ControllerConfig config;
  std::string source;  // what the configuration came from, for the start-up line
  bool realtime = false;
  int domain = 0;
  double wait_s = 60.0;
  bool exit_with_sim = false;
  double drop_share = 0.0;
  double delay_share = 0.0;
  std::uint64_t seed = 1;
  bool dds_deadline = false;
  bool free_running = false;  // real time on its own clock, not on the sensor frames' arrival
  std::string hardware = "dds";
  std::optional<exo::hil::JointMap> joints;
  std::string can_log;
};

Options parse(int argc, char** argv) {
  const exo::apps::Args a(
      argc, argv,
      {"--lockstep", "--realtime", "--exit-with-sim", "--dds-deadline", "--free-running"},
      {"--hardware", "--scenario", "--config", "--preset", "--controller", "--mode", "--domain",
       "--secure", "--wait-s", "--rt-priority", "--test-drop-share", "--test-delay-share",
       "--test-seed", "--joints", "--can-log"});
  const std::string hw = a.choice("--hardware", "", {"dds", "can", "mixed"});
  if (hw.empty()) throw exo::apps::UsageError("--hardware dds|can|mixed is required");
  Options o;
  o.hardware = hw;
  o.rt_priority = a.integer("--rt-priority", 0, 0, 99);
  if (a.get("--scenario") &&
      (a.get("--config") || a.get("--preset") || a.get("--mode") || a.get("--controller")))
    throw exo::apps::UsageError(
        "--scenario takes the place of --config, --preset, --controller and --mode");
  if (a.flag("--lockstep") && a.flag("--realtime"))
    throw exo::apps::UsageError("--lockstep and --realtime: choose one");
  o.realtime = a.flag("--realtime");
  o.domain = xdds::resolve_domain(static_cast<int>(a.integer("--domain", -1, 0, xdds::kMaxDomain)));
  exo::apps::apply_security(a, "controller");
  o.wait_s = a.number("--wait-s", 60.0, 0.0, 3600.0);
  o.exit_with_sim = a.flag("--exit-with-sim") || !o.realtime;
  o.dds_deadline = a.flag("--dds-deadline");
  o.free_running = a.flag("--free-running");
  if (o.free_running && !o.realtime)
    throw exo::apps::UsageError("--free-running is for --realtime");
  if (o.dds_deadline && !o.realtime)
    throw exo::apps::UsageError("--dds-deadline is for --realtime");
  o.drop_share = a.number("--test-drop-share", 0.0, 0.0, 1.0);
  o.delay_share = a.number("--test-delay-share", 0.0, 0.0, 1.0);
  if (o.drop_share + o.delay_share > 1.0)
    throw exo::apps::UsageError("--test-drop-share + --test-delay-share: expected at most 1");
  o.seed = static_cast<std::uint64_t>(a.integer("--test-seed", 1, 0, 1L << 62));
  if (hw == "dds" && (a.get("--joints") || a.get("--can-log")))
    throw exo::apps::UsageError("--joints and --can-log are for --hardware can or mixed");
  if (hw != "dds") {
    if (!o.realtime)
      throw exo::apps::UsageError("--hardware " + hw + " runs in real time only: add --realtime");
    const auto map = a.get("--joints");
    if (!map) throw exo::apps::UsageError("--hardware " + hw + " needs --joints FILE");
    o.joints = exo::hil::load_joint_map(*map, ctl::kJointNames, hw == "can");
    o.can_log = a.get("--can-log").value_or("");
  }
  if (const auto path = a.get("--scenario")) {
    const exo::apps::Scenario sc = exo::apps::load_scenario(*path);
    if (sc.mode == ExoMode::kNone)
      throw exo::apps::UsageError(*path + ": exo.mode is none: this scenario has no controller");
    o.config = exo::apps::controller_config_for(sc);
    o.source = sc.name;
  } else {
    const std::string mode = a.choice("--mode", "assist", {"assist", "zero_torque"});
    o.config = exo::apps::controller_config(
        a.get("--config").value_or(ctl::default_controller_config_path()),
        mode == "assist" ? ExoMode::kAssist : ExoMode::kZeroTorque,
        a.choice("--preset", "w1", {"w1", "w2", "w3"}), std::nullopt,
        a.get("--controller").value_or("default"));
    o.source = a.get("--config").value_or("models/controller.yaml") + ", " + mode;
  }
  if (o.joints) {
    if (std::abs(o.joints->master.rate_hz - o.config.rate_hz) > 1e-9)
      throw exo::apps::UsageError(
          o.joints->source + ": rate_hz " + std::to_string(o.joints->master.rate_hz) +
          " differs from the controller's " + std::to_string(o.config.rate_hz) + " Hz");
    const std::vector<exo::hil::BusLoad> loads = exo::hil::check_bus_load(*o.joints);
    for (std::size_t b = 0; b < loads.size(); ++b)
      std::fprintf(stderr, "exo_controller: %s\n",
                   exo::hil::describe(o.joints->buses[b], loads[b]).c_str());
  }
  return o;
}

/// Test tool: loses a share of the commands on their way out and sends another share two ticks
/// late, after newer ones, so exo_sim's sequence checks can be exercised on a real DDS link.
class CommandFaults {
 public:
  CommandFaults(double drop, double delay, std::uint64_t seed)
      : drop_(drop), delay_(delay), rng_(seed) {}
  [[nodiscard]] bool active() const noexcept { return drop_ > 0.0 || delay_ > 0.0; }

  template <class Writer>
  void send(Writer& w, const msg::MotorCommand& m) {
    const double u = uniform_(rng_);
    if (held_ticks_ > 0 && --held_ticks_ == 0) {  // the held one goes now, after three newer
      (void)w.write(m);
      (void)w.write(held_);
      return;
    }
    if (u < drop_) {
      ++dropped_;
      return;
    }
    if (u < drop_ + delay_ && held_ticks_ == 0) {
      held_ = m;
      held_ticks_ = 3;
      ++delayed_;
      return;
    }
    (void)w.write(m);
  }
  [[nodiscard]] std::uint64_t dropped() const noexcept { return dropped_; }
  [[nodiscard]] std::uint64_t delayed() const noexcept { return delayed_; }

 private:
  double drop_;
  double delay_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  msg::MotorCommand held_;
  int held_ticks_ = 0;
  std::uint64_t dropped_ = 0;
  std::uint64_t delayed_ = 0;
};

// the QoS of sensors and commands
xdds::Timing cyclic(const Options& o) {
  if (!o.realtime) return xdds::Timing::kLockstep;
  return o.dds_deadline ? xdds::Timing::kRealtimeDeadline : xdds::Timing::kRealtime;
}

class ControllerProcess {
 public:
  explicit ControllerProcess(const Options& o)
      : o_(o),
        controller_(o.config),
        participant_(o.domain),
        sensors_(participant_, xdds::kSensorsTopic, cyclic(o)),
        commands_(participant_, xdds::kCommandTopic, cyclic(o)),
        status_(participant_, xdds::kStatusTopic, xdds::kWatchedTiming),
        status_log_(participant_, xdds::kStatusLogTopic,
                    o.realtime ? xdds::Timing::kLogBatchRealtime : xdds::Timing::kLogBatchLockstep),
        timing_(participant_, xdds::kControllerTimingTopic,
                o.realtime ? xdds::Timing::kRecordRealtime : xdds::Timing::kRecordLockstep),
        faults_(o.drop_share, o.delay_share, o.seed) {
    ramp_ticks_ = std::max(1.0, kRampS * o.config.rate_hz);
    if (o.joints)
      can_ = std::make_unique<exo::apps::CanBackend>(*o.joints, o.hardware == "can", o.can_log);
  }

  int run() {
    std::fprintf(stderr, "exo_controller: %s, %s, DDS domain %d, hardware %s\n", o_.source.c_str(),
                 o_.realtime ? "real time" : "lockstep", o_.domain, o_.hardware.c_str());
    const int rc = o_.realtime ? run_realtime() : run_lockstep();
    if (can_) {
      can_->summary();  // the drives' state as the run left them, then zero torque at once
      can_->stop();
    }
    if (!status_log_.drain(std::chrono::seconds(10)) && status_log_.matched() > 0)
      std::fprintf(stderr,
                   "exo_controller: the recorder did not acknowledge the last of exo/status_log\n");
    if (status_log_.refused() > 0)
      std::fprintf(stderr, "exo_controller: DDS refused %llu batches of exo/status_log\n",
                   static_cast<unsigned long long>(status_log_.refused()));
    (void)commands_.wait_acknowledged(std::chrono::seconds(1));
    std::fprintf(
        stderr,
        "exo_controller: %llu sensor frames answered, %llu stale, %llu lost, %llu "
        "invalid; %llu commands sent again; %llu ticks without a fresh frame; watchdog trips %llu",
        static_cast<unsigned long long>(gate_.fresh()),
        static_cast<unsigned long long>(gate_.stale()),
        static_cast<unsigned long long>(gate_.lost()),
        static_cast<unsigned long long>(gate_.invalid()), static_cast<unsigned long long>(resent_),
        static_cast<unsigned long long>(missed_), static_cast<unsigned long long>(watchdog_trips_));
    if (faults_.active())
      std::fprintf(stderr, "; test faults: %llu commands dropped, %llu sent late",
                   static_cast<unsigned long long>(faults_.dropped()),
                   static_cast<unsigned long long>(faults_.delayed()));
    std::fprintf(stderr, "\n");
    if (o_.dds_deadline)
      std::fprintf(stderr, "exo_controller: DDS deadline (3 ms) missed %d times on exo/sensors\n",
                   sensors_.deadline_missed());
    return rc;
  }

 private:
  // one control cycle on a fresh frame: the command (the simulator waits for it), then the status
  void answer(double scale) {
    xdds::from_msg(frame_msg_, frame_);
    if (can_) can_->merge(frame_);
    const auto t0 = std::chrono::steady_clock::now();
    (void)controller_.tick(frame_, command_, status_ctl_);
    const double us =
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
    if (scale < 1.0) {
      for (std::size_t i = 0; i < ctl::kJoints; ++i) {
        command_.tau_command_nm[i] *= scale;
        command_.current_command_a[i] *= scale;
      }
    }
    header_ = frame_msg_.header();
    header_.publish_time_ns(xdds::steady_now_ns());
    xdds::to_msg(status_ctl_, command_, header_, us, status_msg_);
    status_msg_.sensor_timeout(false);
    if (can_) can_->fill(status_msg_);
    xdds::to_msg(command_, header_, command_msg_);
    if (can_) can_->command(command_, 1.0, command_msg_);
    publish_.timed([&] { send(command_msg_); });
    publish_status();
  }

  void send(const msg::MotorCommand& m) {
    if (faults_.active()) {
      faults_.send(commands_, m);
    } else {
      (void)commands_.write(m);
    }
  }

  int run_lockstep() {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(o_.wait_s);
    while (sensors_.matched() == 0) {
      if (g_stop) return 0;
      if (std::chrono::steady_clock::now() >= end) {
        std::fprintf(stderr,
                     "exo_controller: no simulator on DDS domain %d after %.0f s (start exo_sim "
                     "with the same --domain)\n",
                     o_.domain, o_.wait_s);
        return 3;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    while (!g_stop) {
      if (!sensors_.wait(std::chrono::milliseconds(100))) {
        if (sensors_.matched() == 0) break;  // the simulator has left: the run is over
        continue;
      }
      while (sensors_.take(frame_msg_)) {
        const std::uint64_t k = frame_msg_.header().tick();
        if (gate_.admit(k) == xdds::Admission::kFresh) {
          answer(1.0);
        } else if (k == gate_.last() && k == command_msg_.header().tick()) {
          // the simulator sent the frame again: its command was lost on the way
          send(command_msg_);
          ++resent_;
        }
      }
    }
    return 0;
  }

  int run_realtime() {
    xdds::Pacer pacer(o_.config.rate_hz);
    bool sim_seen = false;
    int since_fresh = 0;
    eprosima::fastdds::dds::SampleInfo info;
    if (can_) can_->start();
    while (!g_stop) {
      // the tick on the sensor frame's arrival, in phase with the simulator (its answer reaches
      // the simulator's next tick); on this clock before the first frame and while none come
      // (the drives' SYNC keeps its 1 kHz), or with --free-running
      if (o_.free_running || !sim_seen || watchdog_)
        pacer.wait_next();
      else
        (void)pacer.wait_input([this](std::chrono::nanoseconds t) { return sensors_.wait(t); });
      if (can_) can_->begin();
      bool fresh = false;
      while (sensors_.take(frame_msg_, info)) {
        if (sim_seen && info.publication_handle != sim_writer_) {
          // another simulator (restarted): its ticks count from 1 again
          sim_writer_ = info.publication_handle;
          gate_.restart();
          start_over();
        }
        if (!sim_seen) sim_writer_ = info.publication_handle;
        sim_seen = true;
        if (gate_.admit(frame_msg_.header().tick()) == xdds::Admission::kFresh) fresh = true;
      }
      if (fresh) {
        if (watchdog_) {
          watchdog_ = false;
          // a short gap (a stalled process, a lost frame): go on from where the estimate was, the
          // torque ramped in again; a long one: the person has moved, calibrate again
          const bool long_gap = since_fresh >= kRecalibrateTicks;
          std::fprintf(stderr,
                       "exo_controller: sensor frames again at tick %llu after %d ticks%s\n",
                       static_cast<unsigned long long>(gate_.last()), since_fresh,
                       long_gap ? ": calibrating" : "");
          if (long_gap) start_over();
          ramp_ = 0.0;
        }
        since_fresh = 0;
        if (can_ && !can_->kinematics_ok()) {
          switch_off();  // --hardware can: a drive without fresh feedback
          ramp_ = 0.0;
        } else {
          if (status_ctl_.mode != ctl::Mode::kCalibrating)
            ramp_ = std::min(1.0, ramp_ + 1.0 / ramp_ticks_);
          answer(ramp_);
        }
      } else if (sim_seen) {
        ++missed_;
        if (++since_fresh >= xdds::kWatchdogTicks) {
          if (!watchdog_) {
            ++watchdog_trips_;
            std::fprintf(stderr,
                         "exo_controller: no fresh sensor frame for %d ticks after tick %llu: "
                         "every joint off\n",
                         xdds::kWatchdogTicks, static_cast<unsigned long long>(gate_.last()));
          }
          watchdog_ = true;
          switch_off();
        }
        if (o_.exit_with_sim && sensors_.matched() == 0) break;
      }
      if (can_) can_->end();
      pacer.work_done();
      publish_timing(pacer);
    }
    return 0;
  }

  void start_over() {
    status_log_.flush();  // the statuses of the run before, whole
    controller_.reset();
    ramp_ = 0.0;
  }

  // safe state: every joint off, and the status flags why
  void switch_off() {
    command_msg_.header(header_);
    command_msg_.mode().fill(msg::JOINT_OFF);
    command_msg_.torque_nm().fill(0.0);
    command_msg_.current_a().fill(0.0);
    if (can_) can_->off(command_msg_);
    publish_.timed([&] { (void)commands_.write(command_msg_); });
    status_msg_.sensor_timeout(true);
    status_msg_.tau_desired_nm().fill(0.0);
    if (can_) can_->fill(status_msg_);
    publish_status();
  }

  // exo/status each tick (for watchers) and in batches on exo/status_log (for exo_record)
  void publish_status() {
    publish_.timed([&] {
      (void)status_.write(status_msg_);
      status_log_.add(status_msg_);
    });
  }

  void publish_timing(const xdds::Pacer& pacer) {
    xdds::LoopFigures figures = pacer.figures();
    figures.publish_us = publish_.take_us();
    xdds::to_msg(figures, gate_, missed_, 0, watchdog_, watchdog_trips_, header_, timing_msg_);
    (void)timing_.write(timing_msg_);
  }

  static constexpr int kRecalibrateTicks = 250;  ///< a sensor gap this long restarts calibration
  static constexpr double kRampS = 0.05;         ///< torque ramp after a (re)start or a sensor gap

  Options o_;
  ctl::Controller controller_;
  xdds::Participant participant_;
  xdds::Reader<msg::SensorFrame, msg::SensorFramePubSubType> sensors_;
  xdds::Writer<msg::MotorCommand, msg::MotorCommandPubSubType> commands_;
  xdds::Writer<msg::ControllerStatus, msg::ControllerStatusPubSubType> status_;
  xdds::BatchWriter<msg::ControllerStatusBatch, msg::ControllerStatus,
                    msg::ControllerStatusBatchPubSubType>
      status_log_;
  xdds::Writer<msg::LoopTiming, msg::LoopTimingPubSubType> timing_;
  CommandFaults faults_;
  std::unique_ptr<exo::apps::CanBackend> can_;
  xdds::SequenceGate gate_;
  eprosima::fastdds::dds::InstanceHandle_t sim_writer_;
  std::uint64_t missed_ = 0;
  std::uint64_t resent_ = 0;  // lockstep: commands sent again for a repeated frame
  std::uint64_t watchdog_trips_ = 0;
  xdds::PublishTimer publish_;  // this tick's DDS writes (status, command)
  bool watchdog_ = false;
  double ramp_ = 0.0;
  double ramp_ticks_ = 200.0;

  ctl::SensorFrame frame_;
  ctl::JointCommand command_;
  ctl::ControllerStatus status_ctl_;
  msg::TickHeader header_;
  msg::SensorFrame frame_msg_;
  msg::MotorCommand command_msg_;
  msg::ControllerStatus status_msg_;
  msg::LoopTiming timing_msg_;
};

}  // namespace

int main(int argc, char** argv) {
  Options o;
  return exo::apps::process_main(
      "exo_controller", kUsage, argc, argv, [&] { o = parse(argc, argv); },
      [&] {
        if (!exo::apps::apply_loop_rt("exo_controller", o.rt_priority, true)) return 2;
        ControllerProcess p(o);
        if (!exo::apps::apply_loop_rt("exo_controller", o.rt_priority, false)) return 2;
        return p.run();
      });
}
