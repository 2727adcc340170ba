// exo_scenario: the simulator and the ExoRecovery controller in one process, deterministic and
// faster than real time.
//   exo_scenario run models/scenarios/NAME.yaml --out DIR
// Exit 0 when the scenario's pass criteria hold, 1 when they do not, 2 on bad input.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>

#include "exo/controller/controller.hpp"
#include "exo/sim/simulator.hpp"
#include "hardware_bridge.hpp"
#include "recorder.hpp"
#include "scenario.hpp"

namespace {

namespace ctl = exo::controller;
namespace sim = exo::sim;
using exo::apps::ExoMode;

int run(const std::string& scenario_path, const std::filesystem::path& out_dir) {
  const exo::apps::Scenario sc = exo::apps::load_scenario(scenario_path);
  const ctl::ControllerConfig cc = exo::apps::controller_config_for(sc);
  sim::Simulator simulator(sc.sim);
  for (const auto& p : sc.pushes) simulator.add_push(p);
  std::optional<ctl::Controller> controller;
  if (sc.mode != ExoMode::kNone) controller.emplace(cc);
  exo::apps::Recorder recorder(sc, out_dir,
                               controller ? std::optional(cc.com_model) : std::nullopt);

  sim::ExoCommand command;
  sim::ExoSensors sensors;
  sim::Truth truth;
  ctl::SensorFrame frame;
  ctl::JointCommand joint_command;
  ctl::ControllerStatus status;
  const double dt = 1.0 / sc.sim.control_rate_hz;
  const long ticks = std::lround(sc.duration_s / dt);
  const auto wall0 = std::chrono::steady_clock::now();
  for (long k = 0; k < ticks && !recorder.done(); ++k) {
    simulator.step(command, sensors, truth);
    const sim::ExoCommand applied = command;  // what the actuators were given during this tick
    if (controller) {
      exo::apps::to_frame(sensors, frame);
      (void)controller->tick(frame, joint_command, status);
      exo::apps::to_command(joint_command, command);
    }
    recorder.record(truth, applied, controller ? &status : nullptr);
    if ((k + 1) % static_cast<long>(sc.sim.control_rate_hz * 5) == 0 && isatty(2)) {
      std::fprintf(stderr, "\r%s: %.0f / %.0f s simulated", sc.name.c_str(), truth.time_s,
                   sc.duration_s);
    }
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const exo::apps::RunOutcome outcome = recorder.finish(wall);
  if (isatty(2)) std::fprintf(stderr, "\r");
  std::fputs(outcome.report.c_str(), stdout);
  return outcome.passed ? 0 : 1;
}

constexpr const char* kUsage =
    "usage: exo_scenario run SCENARIO.yaml --out DIR\n"
    "  Runs the simulator and the controller in one process (deterministic, faster than real\n"
    "  time) and writes DIR/summary.json and CSV logs (truth, human, cuffs, exo, controller).\n"
    "  Exit 0 when the scenario's criteria hold, 1 when they do not, 2 on bad input.\n";

}  // namespace

int main(int argc, char** argv) {
  if (argc == 2 && (std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h")) {
    std::cout << kUsage;
    return 0;
  }
  if (argc != 5 || std::string(argv[1]) != "run" || std::string(argv[3]) != "--out") {
    std::cerr << kUsage;
    return 2;
  }
  try {
    return run(argv[2], argv[4]);
  } catch (const std::exception& e) {
    std::cerr << "exo_scenario: " << e.what() << '\n';
    return 2;
  }
}
