// apps/run_log.hpp: the logs of a run that arrives over DDS, as exo_scenario writes them: the
// samples of sim/truth and exo/status paired by tick and recorded by exo::apps::Recorder, the loop
// timing of both processes (timing_sim.csv, timing_controller.csv) and, with CAN drives,
// drives.csv. Shared by exo_record and exo_monitor --csv.
#pragma once
#include <cstdint>
#include <deque>
#include <filesystem>
#include <fstream>
#include <optional>
#include <vector>

#include "exo/controller/controller.hpp"
#include "exo_msgs.h"
#include "recorder.hpp"
#include "scenario.hpp"

namespace exo::apps {

/// One process's loop timing, a line per sample.
class TimingLog {
 public:
  explicit TimingLog(std::filesystem::path path) : path_(std::move(path)) {}
  void write(const msg::LoopTiming& t);

 private:
  std::filesystem::path path_;
  std::ofstream out_;
};

/// drives.csv, when the controller drives joints over CAN (--hardware can | mixed): per tick the
/// state and fault of each CAN joint's drive (exo::hil names), the torque asked of it and the
/// torque it measured, as exo/status carries them. No file without CAN joints.
class DriveLog {
 public:
  explicit DriveLog(std::filesystem::path path) : path_(std::move(path)) {}
  void write(double t, const msg::ControllerStatus& s);

 private:
  std::filesystem::path path_;
  std::ofstream file_;
  std::vector<std::size_t> joints_;
  std::uint64_t rows_ = 0;
};

class RunLog {
 public:
  /// Opens the logs in out (created if missing); realtime: pair as in a real-time run (see
  /// pair()). Throws std::runtime_error if a file cannot be written.
  /// who: the program, for its messages.
  RunLog(const char* who, const Scenario& sc, const std::filesystem::path& out, bool realtime);

  void truth(const msg::SimTruth& m) { truths_.push_back(m); }
  void status(const msg::ControllerStatus& m) { statuses_.push_back(m); }
  /// A simulator timing sample; one with a period means the simulator paces on the wall clock,
  /// which switches the pairing to real time (lockstep publishes its timing once, at the end).
  void sim_timing(const msg::LoopTiming& m);
  void controller_timing(const msg::LoopTiming& m) { ctl_timing_.write(m); }
  /// A sim/poses sample: a row of poses.csv, as it comes (a malformed one is dropped, counted).
  void poses(const msg::BodyPoses& m);
  [[nodiscard]] std::uint64_t poses_invalid() const noexcept { return poses_invalid_; }

  /// Records the truth samples whose status is here; in real time, or with flush, also those
  /// whose status is overdue (more than 70 ticks behind: two batches and 20 ticks), with the newest
  /// status before them.
  void pair(bool flush);
  /// pair(true), then summary.json and the criteria (Recorder::finish).
  RunOutcome finish(double wall_s);

  [[nodiscard]] std::uint64_t recorded() const noexcept { return recorded_; }
  [[nodiscard]] std::uint64_t without_status() const noexcept { return without_status_; }
  [[nodiscard]] double time_s() const noexcept { return truth_.time_s; }
  [[nodiscard]] bool realtime() const noexcept { return realtime_; }
  [[nodiscard]] bool has_truth() const noexcept { return recorded_ > 0 || !truths_.empty(); }

 private:
  const char* who_;
  bool controlled_;
  bool realtime_;
  Recorder recorder_;
  TimingLog sim_timing_, ctl_timing_;
  DriveLog drives_;
  std::deque<msg::SimTruth> truths_;
  std::deque<msg::ControllerStatus> statuses_;
  std::optional<msg::ControllerStatus> last_status_;  // the newest one used
  sim::Truth truth_;
  sim::ExoCommand applied_;
  controller::ControllerStatus status_;
  std::uint64_t recorded_ = 0;
  std::uint64_t without_status_ = 0;
  sim::BodyPoses poses_;
  std::uint64_t poses_invalid_ = 0;
};

}  // namespace exo::apps
