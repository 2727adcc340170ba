// apps/can_backend.hpp: the CAN back-ends of exo_controller (--hardware can | mixed).
// The joints of the joint map are CiA 402 drives behind exo::hil's CANopen master; per cycle the
// master takes the drives' TPDOs (begin), their torque and position go into the controller's
// sensor frame (merge), the controller's torques go to the drives and, as JOINT_MEASURED with the
// torque each drive measured, to the simulator (command), and the RPDOs and SYNC go out (end).
//   mixed: positions and velocities of every joint come from the simulator (the bench drive is
//          not on a person: the simulator moves its joint with the torque the drive measured);
//          torque and current of a CAN joint from its drive.
//   can:   every joint is a drive: positions, velocities and torques all from the drives; the
//          IMU and foot loads still come from exo/sensors.
// A drive fault zeroes that joint's torque (the master's RPDO, and the simulator's joint) and is
// reported in exo/status (drive_state, drive_fault) and on stderr; SIGUSR1 asks for a reset.
#pragma once
#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "exo/controller/controller.hpp"
#include "exo/hil/candump.hpp"
#include "exo/hil/drive_backend.hpp"
#include "exo/hil/joint_map.hpp"
#include "exo/hil/master.hpp"
#include "exo_msgs.h"

namespace exo::apps {

/// Set by SIGUSR1: reset the faulted drives (the explicit reset a fault needs).
inline std::atomic<bool> g_drive_reset{false};
inline void request_drive_reset(int /*signal*/) { g_drive_reset = true; }

class CanBackend {
 public:
  CanBackend(const hil::JointMap& map, bool every_joint, const std::string& can_log)
      : map_(map), kinematics_(every_joint) {
    if (!can_log.empty()) log_ = std::make_unique<hil::CandumpLogger>(can_log);
    for (const hil::BusConfig& b : map.buses) {
      std::unique_ptr<hil::CanBus> bus = hil::open_bus(b.interface);
      if (log_) bus = std::make_unique<hil::LoggedBus>(std::move(bus), *log_);
      raw_.push_back(bus.get());
      buses_.push_back(std::move(bus));
    }
    // the buses' protocol (the joint map allows only those with a back-end: CANopen)
    master_ = hil::make_drive_backend(map.buses.front().protocol, raw_, map.axes, map.master);
    (void)std::signal(SIGUSR1, request_drive_reset);
    printer_ = std::thread([this] { print_events(); });
  }
  ~CanBackend() {
    stop();
    stop_ = true;
    printer_.join();
  }
  CanBackend(const CanBackend&) = delete;
  CanBackend& operator=(const CanBackend&) = delete;

  void start() { master_->start(hil::Clock::now()); }

  void begin() noexcept {
    const auto now = hil::Clock::now();
    if (g_drive_reset.exchange(false)) master_->reset(now);
    master_->receive(now);
  }

  /// The drives' feedback into the sensor frame.
  void merge(controller::SensorFrame& f) const noexcept {
    for (std::size_t i = 0; i < master_->size(); ++i) {
      const auto j = static_cast<std::size_t>(master_->config(i).joint_index);
      const hil::AxisStatus& s = master_->status(i);
      f.tau_sensor_nm[j] = measured(i);
      f.motor_current_a[j] = fresh(i) ? s.current_a : 0.0;
      if (kinematics_) {
        f.q_rad[j] = s.q_rad;
        f.qdot_radps[j] = s.qdot_radps;
      }
    }
  }

  /// The controller's torques (scaled by the ramp) to the drives, each ramped in again over 50 ms
  /// when its drive has (re)entered operation, so a reset causes no torque step; the message's
  /// CAN joints carry the measured torque for the simulator.
  void command(const controller::JointCommand& c, double scale, msg::MotorCommand& m) noexcept {
    for (std::size_t i = 0; i < master_->size(); ++i) {
      const auto j = static_cast<std::size_t>(master_->config(i).joint_index);
      double& ramp = ramp_[i];
      ramp = master_->status(i).state == hil::AxisState::kOperational
                 ? std::min(1.0, ramp + 1.0 / (kRampS * map_.master.rate_hz))
                 : 0.0;
      master_->set_torque(i, c.tau_command_nm[j] * scale * ramp);
      m.mode()[j] = msg::JOINT_MEASURED;
      m.torque_nm()[j] = measured(i);
      m.current_a()[j] = 0.0;
    }
  }

  /// Every drive to zero torque (the controller's safe state).
  void off(msg::MotorCommand& m) noexcept {
    for (std::size_t i = 0; i < master_->size(); ++i) {
      const auto j = static_cast<std::size_t>(master_->config(i).joint_index);
      master_->set_torque(i, 0.0);
      m.mode()[j] = msg::JOINT_MEASURED;
      m.torque_nm()[j] = measured(i);
    }
  }

  void fill(msg::ControllerStatus& s) const noexcept {
    for (std::size_t i = 0; i < master_->size(); ++i) {
      const auto j = static_cast<std::size_t>(master_->config(i).joint_index);
      s.drive_state()[j] =
          static_cast<std::uint8_t>(static_cast<int>(master_->status(i).state) + 1);
      s.drive_fault()[j] = static_cast<std::uint8_t>(master_->status(i).fault);
      s.drive_torque_command_nm()[j] = master_->status(i).tau_command_nm;
      s.drive_torque_measured_nm()[j] = measured(i);
    }
  }

  void end() noexcept { master_->transmit(hil::Clock::now()); }

  /// --hardware can: the joint angles and speeds come from the drives, so the controller may act
  /// only while every drive is operational with fresh feedback; else it switches off, as when the
  /// simulator's frames stop (mixed: the angles come from the simulator, a faulted drive only
  /// loses its own joint).
  [[nodiscard]] bool kinematics_ok() const noexcept {
    if (!kinematics_) return true;
    for (std::size_t i = 0; i < master_->size(); ++i)
      if (master_->status(i).state != hil::AxisState::kOperational || !fresh(i)) return false;
    return true;
  }

  /// The run is over (once): every drive gets zero torque and disable voltage, is confirmed
  /// unpowered, its watch of the master disarmed, then NMT pre-operational. The master's cycle
  /// goes on for this (SYNC and heartbeat included) until it is done, at most stop_timeout and
  /// an SDO timeout: the end of the run, no longer the control path.
  void stop() noexcept {
    if (stopped_) return;
    stopped_ = true;
    auto now = hil::Clock::now();
    master_->shutdown(now);
    const auto until = now + map_.master.stop_timeout + 2 * map_.master.sdo_timeout;
    auto next = now;
    while (!master_->stopped() && now < until) {
      next += std::chrono::microseconds(static_cast<long>(1e6 / map_.master.rate_hz));
      std::this_thread::sleep_until(next);
      now = hil::Clock::now();
      master_->receive(now);
      master_->transmit(now);
    }
  }

  void summary() const {
    for (std::size_t i = 0; i < master_->size(); ++i) {
      const hil::AxisStatus& s = master_->status(i);
      std::fprintf(stderr, "exo_controller: %s (bus %s, node %u): %s%s%s%s, %llu boot-ups seen\n",
                   master_->config(i).joint.c_str(),
                   map_.buses[master_->config(i).bus].name.c_str(), master_->config(i).node,
                   hil::to_string(s.state), s.fault != hil::AxisFault::kNone ? " (" : "",
                   s.fault != hil::AxisFault::kNone ? hil::to_string(s.fault) : "",
                   s.fault != hil::AxisFault::kNone ? ")" : "",
                   static_cast<unsigned long long>(s.boots));
    }
    for (const auto& b : buses_) {
      const hil::BusCounters c = b->counters();
      std::fprintf(stderr,
                   "exo_controller: bus %s: %llu frames sent, %llu received, %llu send failures, "
                   "%llu error frames, state %s\n",
                   b->name().c_str(), static_cast<unsigned long long>(c.sent),
                   static_cast<unsigned long long>(c.received),
                   static_cast<unsigned long long>(c.send_failed),
                   static_cast<unsigned long long>(c.error_frames), hil::to_string(b->state()));
    }
    if (log_)
      std::fprintf(stderr, "exo_controller: candump log: %llu frames written, %llu dropped\n",
                   static_cast<unsigned long long>(log_->written()),
                   static_cast<unsigned long long>(log_->dropped()));
  }

  [[nodiscard]] const hil::DriveBackend& master() const noexcept { return *master_; }

 private:
  /// feedback of the last TPDO when it is recent; none (zero) after the TPDO timeout
  [[nodiscard]] bool fresh(std::size_t i) const noexcept {
    const hil::AxisStatus& s = master_->status(i);
    return s.feedback_cycle > 0 && master_->cycle() - s.feedback_cycle <
                                       static_cast<std::uint64_t>(map_.master.pdo_timeout_cycles);
  }
  [[nodiscard]] double measured(std::size_t i) const noexcept {
    return fresh(i) ? master_->status(i).tau_nm : 0.0;
  }

  void print_events() {
    const auto drain = [this] {
      hil::MasterEvent e;
      while (master_->next_event(e))
        std::fprintf(stderr, "exo_controller: CAN cycle %llu: %s\n",
                     static_cast<unsigned long long>(e.cycle), e.text.data());
    };
    while (!stop_) {
      drain();
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    drain();  // what the end of the run said
  }

  hil::JointMap map_;
  bool kinematics_;
  std::unique_ptr<hil::CandumpLogger> log_;
  std::vector<std::unique_ptr<hil::CanBus>> buses_;
  std::vector<hil::CanBus*> raw_;
  std::unique_ptr<hil::DriveBackend> master_;
  static constexpr double kRampS = 0.05;
  std::vector<double> ramp_ = std::vector<double>(6, 0.0);
  bool stopped_ = false;
  std::atomic<bool> stop_{false};
  std::thread printer_;
};

}  // namespace exo::apps
