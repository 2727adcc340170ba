#include "scenario_run.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>

#include "exo/controller/controller.hpp"
#include "exo/sim/simulator.hpp"
#include "hardware_bridge.hpp"

namespace exo::apps {

namespace ctl = exo::controller;

RunOutcome run_scenario(const Scenario& sc, const std::filesystem::path& out_dir,
                        const RunOptions& options) {
  const ctl::ControllerConfig cc = controller_config_for(sc);
  sim::Simulator simulator(sc.sim);
  for (const auto& p : sc.pushes) simulator.add_push(p);
  std::optional<ctl::Controller> controller;
  if (sc.mode != ExoMode::kNone) controller.emplace(cc);
  Recorder recorder(sc, out_dir, controller ? std::optional(cc.com_model) : std::nullopt,
                    options.keep_logs);

  sim::ExoCommand command;
  sim::ExoSensors sensors;
  sim::Truth truth;
  ctl::SensorFrame frame;
  ctl::JointCommand joint_command;
  ctl::ControllerStatus status;
  sim::BodyPoses poses;
  simulator.poses(poses);  // sized here: the loop allocates nothing for them
  const std::uint64_t pose_every = exo::apps::pose_every(sc.sim.control_rate_hz);
  const double dt = 1.0 / sc.sim.control_rate_hz;
  const long ticks = std::lround(sc.duration_s / dt);
  double com_height0 = 0.0;
  const auto wall0 = std::chrono::steady_clock::now();
  for (long k = 0; k < ticks && !recorder.done(); ++k) {
    simulator.step(command, sensors, truth);
    if (options.keep_logs && sensors.tick % pose_every == 0) {
      simulator.poses(poses);
      recorder.poses(poses);
    }
    if (k == 0) com_height0 = truth.com_m.z();
    const sim::ExoCommand applied = command;  // what the actuators were given during this tick
    if (controller) {
      to_frame(sensors, frame);
      (void)controller->tick(frame, joint_command, status);
      to_command(joint_command, command);
    }
    recorder.record(truth, applied, controller ? &status : nullptr);
    if (options.progress && (k + 1) % static_cast<long>(sc.sim.control_rate_hz * 5) == 0) {
      std::fprintf(stderr, "\r%s: %.0f / %.0f s simulated", sc.name.c_str(), truth.time_s,
                   sc.duration_s);
    }
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  {
    const nlohmann::json info = {{"total_mass_kg", simulator.total_mass_kg()},
                                 {"com_height_m", com_height0},
                                 {"wall_s", wall}};
    std::ofstream out(out_dir / "run_info.json");
    out << info.dump(2) << '\n';
  }
  RunOutcome outcome = recorder.finish(wall);
  if (options.progress) std::fprintf(stderr, "\r");
  return outcome;
}

}  // namespace exo::apps
