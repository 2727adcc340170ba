// Real-time factor of the in-process closed loop: the full human + exoskeleton model at 2 kHz
// physics with the ExoRecovery controller at 1 kHz, on one core. One iteration = one 1 ms tick;
// realtime_factor = simulated time / wall time (target >= 10).
// Built with libmujoco-dev (Debian; a benchmark dependency only), BM_MuJoCoHumanAlone steps the
// same human in MuJoCo (mujoco_reference.hpp) and the end of the run prints exohil's figures as
// ratios of it (issue 26's goals: the human alone >= 1.0x, the closed loop >= 0.7x).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "../../apps/hardware_bridge.hpp"
#include "exo/controller/config.hpp"
#include "exo/controller/controller.hpp"
#include "exo/sim/simulator.hpp"
#ifdef EXO_HAVE_MUJOCO
#include "mujoco_reference.hpp"
#endif

namespace {

using namespace exo;

/// The console's report, which also keeps each benchmark's real-time factor per repetition
/// (iterations of 1 ms over the CPU time of the run reported, as the realtime_factor counter: on
/// one core, the wall time of an idle machine), for the medians and ratios at the
/// end.
class Recorder : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs)
      if (r.run_type == Run::RT_Iteration && !r.error_occurred && r.cpu_accumulated_time > 0)
        factors_[r.run_name.function_name].push_back(1e-3 * static_cast<double>(r.iterations) /
                                                     r.cpu_accumulated_time);
    ConsoleReporter::ReportRuns(runs);
  }
  /// The median real-time factor of a benchmark (0 when it did not run or failed).
  [[nodiscard]] double median(const std::string& name) const {
    const auto it = factors_.find(name);
    if (it == factors_.end()) return 0.0;
    std::vector<double> v = it->second;
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  }
  [[nodiscard]] const std::map<std::string, std::vector<double>>& factors() const {
    return factors_;
  }

 private:
  std::map<std::string, std::vector<double>> factors_;
};

/// The loop of a benchmark, its real-time factor (1 ms per iteration) as a counter.
template <class Tick>
void timed(benchmark::State& state, Tick&& tick) {
  for (auto _ : state) tick();
  state.counters["realtime_factor"] = benchmark::Counter(
      1e-3 * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void closed_loop(benchmark::State& state, bool with_exo, int solver_iterations,
                 double physics_rate_hz = 2000.0, bool implicit_damping = false,
                 bool implicit_coulomb = false) {
  sim::SimParams p;
  p.with_exo = with_exo;
  p.solver_iterations = solver_iterations;
  p.physics_rate_hz = physics_rate_hz;
  p.human.implicit_damping = implicit_damping;
  p.implicit_coulomb = implicit_coulomb;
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
  timed(state, [&] {
    simulator.step(command, sensors, truth);
    if (with_exo) {
      apps::to_frame(sensors, frame);
      (void)ctl.tick(frame, joint, status);
      apps::to_command(joint, command);
    }
    benchmark::DoNotOptimize(truth);
  });
  // standing still at the end (a variant whose physics does not hold the person says so here)
  state.counters["fell"] = truth.fell ? 1.0 : 0.0;
}

void BM_ClosedLoopHumanAndExo(benchmark::State& state) { closed_loop(state, true, 10); }
void BM_HumanAlone(benchmark::State& state) { closed_loop(state, false, 10); }
void BM_ClosedLoopHumanAndExoSolver5(benchmark::State& state) { closed_loop(state, true, 5); }
// what the candidates of docs/benchmarks.md ("Where the time goes") would give, as measures only:
// their physics is not validated (the human model's tests and yardsticks are run at 2 kHz)
void BM_HumanAlonePhysics1kHz(benchmark::State& state) { closed_loop(state, false, 10, 1000.0); }
void BM_HumanAloneSolver5(benchmark::State& state) { closed_loop(state, false, 5); }
// the muscles' damping in the solver (physics.muscle_damping: implicit), at 2 and 1 kHz
void BM_HumanAloneImplicitDamping(benchmark::State& state) {
  closed_loop(state, false, 10, 2000.0, true);
}
void BM_HumanAlonePhysics1kHzImplicitDamping(benchmark::State& state) {
  closed_loop(state, false, 10, 1000.0, true);
}
void BM_ClosedLoopHumanAndExoPhysics1kHzImplicitDamping(benchmark::State& state) {
  closed_loop(state, true, 10, 1000.0, true);
}
// the actuators' Coulomb friction in the solver (physics.actuator_coulomb: implicit): six rows
void BM_ClosedLoopHumanAndExoImplicitCoulomb(benchmark::State& state) {
  closed_loop(state, true, 10, 2000.0, false, true);
}
BENCHMARK(BM_ClosedLoopHumanAndExo)->Unit(benchmark::kMicrosecond)->MinTime(2.0);
BENCHMARK(BM_HumanAlonePhysics1kHz)->Unit(benchmark::kMicrosecond)->MinTime(2.0);
BENCHMARK(BM_HumanAloneSolver5)->Unit(benchmark::kMicrosecond)->MinTime(2.0);
BENCHMARK(BM_HumanAlone)->Unit(benchmark::kMicrosecond)->MinTime(2.0);
BENCHMARK(BM_ClosedLoopHumanAndExoSolver5)->Unit(benchmark::kMicrosecond)->MinTime(2.0);
BENCHMARK(BM_ClosedLoopHumanAndExoImplicitCoulomb)->Unit(benchmark::kMicrosecond)->MinTime(2.0);
BENCHMARK(BM_HumanAloneImplicitDamping)->Unit(benchmark::kMicrosecond)->MinTime(2.0);
BENCHMARK(BM_HumanAlonePhysics1kHzImplicitDamping)->Unit(benchmark::kMicrosecond)->MinTime(2.0);
BENCHMARK(BM_ClosedLoopHumanAndExoPhysics1kHzImplicitDamping)
    ->Unit(benchmark::kMicrosecond)
    ->MinTime(2.0);

#ifdef EXO_HAVE_MUJOCO
void BM_MuJoCoHumanAlone(benchmark::State& state) {
  bench::MujocoHuman human;
  for (int i = 0; i < 500; ++i) human.tick();  // settled on its feet, as exohil's settle_s
  timed(state, [&] {
    human.tick();
    benchmark::DoNotOptimize(human);
  });
  state.counters["contacts"] = human.contacts();
  state.counters["pelvis_height_m"] = human.pelvis_height();
  state.counters["dofs"] = human.dofs();
  state.counters["instabilities"] = human.instabilities();
  // a reference that fell or went unstable is no reference: no figure, no ratios
  const char* wrong = human.instabilities() > 0     ? "MuJoCo found the simulation unstable"
                      : human.pelvis_height() < 0.8 ? "the MuJoCo human did not stay standing"
                                                    : nullptr;
  if (wrong != nullptr) {
    state.SkipWithError(wrong);
  }
}
BENCHMARK(BM_MuJoCoHumanAlone)->Unit(benchmark::kMicrosecond)->MinTime(2.0);
#endif

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  Recorder report;
  benchmark::RunSpecifiedBenchmarks(&report);
  benchmark::Shutdown();
  const double mujoco = report.median("BM_MuJoCoHumanAlone");
  if (mujoco <= 0.0) {
#ifndef EXO_HAVE_MUJOCO
    std::printf("(no MuJoCo reference: built without libmujoco-dev)\n");
#endif
    return 0;
  }
  // medians over the repetitions (--benchmark_repetitions=N), from this one run
  std::printf("MuJoCo human alone: %.1fx real time (%.1f us per 1 ms tick)\n", mujoco,
              1e3 / mujoco);
  for (const auto& [name, runs] : report.factors())
    if (name != "BM_MuJoCoHumanAlone")
      std::printf("%-34s %5.1fx real time = %.2f x MuJoCo's human alone (%zu runs)\n", name.c_str(),
                  report.median(name), report.median(name) / mujoco, runs.size());
  return 0;
}
