// apps/recorder.hpp: the logs and the summary of a run, tick by tick. Takes what the simulator
// and the controller report each tick, writes the CSV logs and, at the end, summary.json with the
// scenario's pass criteria. The same recorder serves the in-process loop (exo_scenario) and, over
// DDS, the recorder process, so one report script reads both.
#pragma once
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "exo/controller/controller.hpp"
#include "exo/sim/simulator.hpp"
#include "scenario.hpp"

namespace exo::apps {

struct RunOutcome {
  bool passed = false;
  std::string report;  ///< one line per run and one per failed criterion, for the terminal
};

/// When a run has nothing more to show: the person has been on the ground for 0.5 s. The loop
/// (in one process or the simulator over DDS) and the recorder stop on the same tick.
class RunEnd {
 public:
  /// One tick's truth; true from the tick on which the run is over.
  bool update(const sim::Truth& truth) noexcept;
  [[nodiscard]] bool done() const noexcept { return done_; }
  [[nodiscard]] std::optional<double> fall_time_s() const noexcept { return fall_time_; }

 private:
  std::optional<double> fall_time_;
  bool done_ = false;
};

/// The rate of the bodies' poses in a run's logs (poses.csv) and on sim/poses: for viewing.
inline constexpr double kPoseRateHz = 100.0;
/// Poses are logged at the ticks that are multiples of this (10 at 1 kHz).
[[nodiscard]] std::uint64_t pose_every(double control_rate_hz) noexcept;

class Recorder {
 public:
  /// Opens the CSV logs in out_dir (created if missing; none when csv_logs is false: a sweep's
  /// runs keep their summaries only). com_model: the controller's CoM model, or nullopt without a
  /// controller (mode none). Throws std::runtime_error if a file cannot be written.
  Recorder(const Scenario& scenario, const std::filesystem::path& out_dir,
           std::optional<controller::ComModel> com_model, bool csv_logs = true);
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  /// One control tick: the simulator's truth, the command the actuators were given during the
  /// tick, and the controller's status after it (nullptr without a controller).
  void record(const sim::Truth& truth, const sim::ExoCommand& applied,
              const controller::ControllerStatus* status);

  /// The bodies' poses at one tick (one of pose_every's): a row of poses.csv, whose columns are
  /// time_s, then per link of the human and then of the exoskeleton (their URDFs, human.urdf and
  /// exo.urdf beside it) the link frame's x, y, z (m) and orientation qx, qy, qz, qw, world.
  /// Nothing without CSV logs. Throws std::runtime_error when the links are not the models'.
  void poses(const sim::BodyPoses& poses);

  /// True once the person has been on the ground for 0.5 s: the rest would only be lying there.
  [[nodiscard]] bool done() const noexcept;

  /// Writes summary.json (wall_s: the run's wall time, for the real-time factor) and checks the
  /// criteria. Throws std::runtime_error if the simulation diverged (the logs stay).
  RunOutcome finish(double wall_s);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace exo::apps
