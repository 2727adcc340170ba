// Real-time factor of the in-process closed loop: the full human + exoskeleton model at 2 kHz
// physics with the ExoRecovery controller at 1 kHz, on one core. One iteration = one 1 ms tick;
// realtime_factor = simulated time / wall time (target >= 10).
#include <benchmark/benchmark.h>

#include "../../apps/hardware_bridge.hpp"
#include "exo/controller/config.hpp"
#include "exo/controller/controller.hpp"
#include "exo/sim/simulator.hpp"

namespace {

using namespace exo;

void closed_loop(benchmark::State& state, bool with_exo, int solver_iterations) {
  sim::SimParams p;
  p.with_exo = with_exo;
  p.solver_iterations = solver_iterations;
  p.settle_s = 0.5;
  sim::Simulator simulator(p);
  const auto config =
      controller::load_controller_config(std::string(EXO_MODELS_DIR) + "/controller.yaml");
  controller::Controller ctl(config);
  sim::ExoCommand command;
  sim::ExoSensors sensors;
  sim::Truth truth;
  controller::SensorFrame frame;
  controller::JointCommand joint;
  controller::ControllerStatus status;
  for (auto _ : state) {
    simulator.step(command, sensors, truth);
    if (with_exo) {
      apps::to_frame(sensors, frame);
      (void)ctl.tick(frame, joint, status);
      apps::to_command(joint, command);
    }
    benchmark::DoNotOptimize(truth);
  }
  state.counters["realtime_factor"] = benchmark::Counter(
      1e-3 * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_ClosedLoopHumanAndExo(benchmark::State& state) { closed_loop(state, true, 10); }
void BM_HumanAlone(benchmark::State& state) { closed_loop(state, false, 10); }
void BM_ClosedLoopHumanAndExoSolver5(benchmark::State& state) { closed_loop(state, true, 5); }
BENCHMARK(BM_ClosedLoopHumanAndExo)->Unit(benchmark::kMicrosecond)->MinTime(2.0);
BENCHMARK(BM_HumanAlone)->Unit(benchmark::kMicrosecond)->MinTime(2.0);
BENCHMARK(BM_ClosedLoopHumanAndExoSolver5)->Unit(benchmark::kMicrosecond)->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
